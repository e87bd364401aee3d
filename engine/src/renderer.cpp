#include <texview/renderer.h>

#include <texview/camera.h>
#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/model.h>

#include "clip.h"
#include "debug_views.h"
#include "displace.h"
#include "parallel.h"
#include "pipeline.h"
#include "raster.h"
#include "setup.h"
#include "shade.h"
#include "shade_simd.h"
#include "shadow.h"
#include "surface_detail.h"

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <thread>

namespace texview {
namespace {

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

static_assert(kMaxThreads <= kMaxBatches, "batches by screen region hold to kMaxThreads threads");
// Up to this many batches the index keeps 27 bits or more, enough for any frame: each of the
// kMaxSceneTriangles makes at most kMaxClipVertices - 2 triangles.
constexpr int kBatchesForAnyFrame = 31;
static_assert(kMaxSceneTriangles * (kMaxClipVertices - 2) <= std::size_t(1) << 27);
}  // namespace

// How a frame's geometry is cut into batches: what the tile stage needs to read them back.
struct BatchPlan {
    int count = 1;
    bool byRegion = false;  // batches by screen region (planRegions): a tile merges them back in order
    int idShift = 0;        // the triangle id's split into batch and index (idShiftFor)
};

namespace {

// A tile's pixels, [x0, x1) x [y0, y1).
struct TileRect {
    int x0, y0, x1, y1;
};
TileRect tileRect(const FrameConstants& fc, int tile) {
    const int x0 = (tile % fc.tilesX) * kTileSize, y0 = (tile / fc.tilesX) * kTileSize;
    return {x0, y0, std::min(x0 + kTileSize, fc.width), std::min(y0 + kTileSize, fc.height)};
}

// The fused tile stage and batches by screen region serve the shaded views; the depth, overdraw
// and uv views colour by frame-wide ranges and need the whole frame's depth first.
bool shadesPerTile(DebugView debug) { return debug == DebugView::None || debug == DebugView::Normals; }

// Anisotropic filtering with one probe is trilinear by definition; the kernels take trilinear's
// own path for it, so that the two settings give the same pixels (the SIMD trilinear sampler
// blends with fused arithmetic, the anisotropic one with the scalar sampler's).
Filter shadingFilter(const RenderSettings& rs) {
    return rs.filter == Filter::Anisotropic && rs.maxAnisotropy <= 1 ? Filter::Trilinear : rs.filter;
}

// Debug views draw on black; the depth view stretches the frame's own depth range.
glm::vec3 backgroundOf(const RenderSettings& rs) { return rs.debug == DebugView::None ? rs.background : glm::vec3(0); }

// The fused tile stage's busy time in rasterizing and in shading, summed over the workers: the
// stage's wall time is split between the two in that proportion.
struct TileStageTimes {
    std::atomic<std::int64_t> rasterNs{0}, shadeNs{0};
    void split(double wallMs, FrameStats& stats) const {
        const double busy = double(rasterNs.load() + shadeNs.load());
        stats.rasterMs = busy > 0 ? wallMs * double(rasterNs.load()) / busy : 0;
        stats.shadeMs = wallMs - stats.rasterMs;
    }
};

std::int64_t nsBetween(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
}

}  // namespace

Image toImage(const Framebuffer& fb) {
    Image img(fb.width, fb.height);
    std::memcpy(img.rgba.data(), fb.color.data(), img.rgba.size());
    return img;
}

struct Renderer::Impl {
    TextureLibrary textures;
    ShadowCache shadowCache;    // light.shadows: the cube map, rendered again only when it changes
    ShadowLookup shadowLookup;
    DetailLibrary detailMaps;             // normal and height maps (SPEC §8)
    std::vector<DetailState> details;     // by draw with surface detail; reserved, so DrawStates may point in
    std::map<std::pair<int, Tessellation>, Mesh> meshes;
    WorkerPool pool;
    // The frame's draws: one an object, or one a material part of a mesh's level (a mesh object
    // with several MTL materials draws as that many objects). preps, drawObjects and drawOrigin
    // are by draw; a part's Object is the mesh object with its part's material and texture.
    std::vector<ObjectPrep> preps;
    std::vector<const Object*> drawObjects;
    std::vector<std::uint32_t> drawOrigin;   // the scene object each draw comes from
    std::vector<std::uint32_t> drawPart;     // and which of its model level's parts (0: a primitive)
    // Height maps under mode "displace" (displace.h): each object's cut, kept while the view asks
    // for the same; by scene object, nullptr where not displaced.
    DisplaceCache displace;
    std::vector<const DisplacedSurface*> displacedOf;
    std::vector<char> drawBack;              // a two-sided mesh part's second draw: its back faces
    std::vector<Object> partObjects;         // storage for the parts' Objects (sized before: stable)
    std::vector<std::uint32_t> stateDraw;    // the draw each DrawState belongs to
    std::vector<DrawState> states;
    std::vector<ShadeKernel> kernels;
    std::vector<Batch> batches;
    // The batches of the frame before (see render: alternate sets on frames of many triangles).
    std::vector<Batch> spare;
    std::size_t lastDrawn = 0;  // triangles set up in the frame before
    PixelVector<std::uint32_t> triangleId;
    // Per-frame lists, kept between frames so that a steady frame allocates nothing.
    FrameTessellation tessellation;
    // The frame's work of geometry: each visible draw, a draw of a mesh with many clusters cut
    // into pieces of kPieceTriangles, so that the threads share it.
    struct DrawPiece {
        std::uint32_t draw;
        std::uint32_t id;                         // in draw order: the rasterizer's merge key
        std::uint32_t clusterBegin, clusterEnd;   // 0, 0 for a draw without clusters
        friend bool operator<(const DrawPiece& a, const DrawPiece& b) { return a.id < b.id; }
    };
    static constexpr std::size_t kPieceTriangles = 32768;
    std::vector<DrawPiece> visible;
    std::vector<std::size_t> batchStart;
    std::vector<ShadeInputs> inputs;
    std::vector<std::size_t> shadedPerTile;
    // Batches by screen region (planRegions): each thread's band of tiles, and what the frame
    // before measured and counted, to balance the next one.
    std::vector<int> tileBounds;
    std::vector<std::int64_t> tileNs;        // by tile: its raster and shade time
    static constexpr std::uint32_t kNotDrawn = ~0u;
    std::vector<std::uint32_t> drawnLast;    // by piece: the triangles it set up, or kNotDrawn
    std::vector<std::size_t> anchor, anchorStart;  // scratch
    std::vector<DrawPiece> sorted;                  // scratch
    std::vector<double> tileCost;                          // scratch
    // Multisampling: one tile's sample buffers a thread (SampleTile), kept while the sample count
    // and thread count stay; a tile takes a free one for as long as it is drawn.
    struct SampleSlot {
        PixelVector<float> depth;
        PixelVector<std::uint32_t> triangleId;
        std::vector<std::uint16_t> edges;  // resolveTileSamples' list
        std::vector<std::uint64_t> jobs, grouped, slots, sums;  // shadeEdgePixels' EdgeScratch
        std::vector<std::uint32_t> group, starts;
    };
    std::vector<SampleSlot> sampleSlots;
    int slotSamples = 0;
    std::atomic<std::uint64_t> slotsBusy{0};
    void prepareSampleSlots(int samples, int threads);
    SampleSlot* takeSlot();
    void giveSlot(SampleSlot* slot);

    std::vector<std::string> messages;  // besides the texture library's own
    std::set<std::string> reported;      // each message once, not once per frame
    void report(std::string m) {
        if (reported.insert(m).second) messages.push_back(std::move(m));
    }

    // Meshes stay valid for the whole frame: the cache is trimmed only between frames.
    const Mesh& mesh(Shape shape, Tessellation t) {
        const auto key = std::make_pair(int(shape), t);
        auto it = meshes.find(key);
        if (it == meshes.end()) it = meshes.emplace(key, buildMesh(shape, t.segments, t.rows)).first;
        return it->second;
    }

    const Mesh emptyMesh{};  // a mesh object whose model is not loaded draws nothing
    void listDraws(const Scene& scene);
    void prepareObjects(const Scene& scene, const View& view, const FrameConstants& fc, FrameStats& stats);
    void planRegions(const FrameConstants& fc, int threads, int tileCount, int batchCount);
    void cutBatches(int batchCount);
    bool idsFit(int idShift) const {
        for (const Batch& b : batches)
            if (b.triangles.size() > idCapacity(idShift)) return false;
        return true;
    }
    double geometryCost(const DrawPiece& piece) const;
    glm::vec3 pieceCentre(const DrawPiece& piece) const;
    void countDrawn(std::size_t pieces);
    std::size_t pieceCount = 0;

    // The frame's stages, in the order render() calls them.
    FrameConstants beginFrame(const Scene& scene, const View& view, Framebuffer& fb);
    BatchPlan planBatches(const FrameConstants& fc, int threads, int tileCount);
    void drawGeometry(const FrameConstants& fc, int tileCount, BatchPlan& plan, FrameStats& stats);
    void drawBatches(const FrameConstants& fc, int threads, int tileCount, const BatchPlan& plan);
    void prepareShading(const FrameConstants& fc, int tileCount);
    void rasterAndShadeTiles(const FrameConstants& fc, Framebuffer& fb, int tileCount, const BatchPlan& plan,
                             FrameStats& stats);
    void renderDebugView(const View& view, const FrameConstants& fc, Framebuffer& fb, int tileCount,
                         const BatchPlan& plan, FrameStats& stats);
    // One tile's pieces of the tile stage.
    bool tileIsEmpty(int tile) const;
    // Returns the tile's edge pixels (multisampled; slot holds them while keepEdges), else 0.
    int rasterTile(const FrameConstants& fc, Framebuffer& fb, const BatchPlan& plan, int tile, SampleSlot* slot,
                   bool keepEdges);
    TileTarget tileTarget(const FrameConstants& fc, Framebuffer& fb, int tile, SampleSlot* slot);
    void shadeOneTile(const FrameConstants& fc, Framebuffer& fb, const BatchPlan& plan, int tile,
                      const DebugViewFrame* debugView);
    std::size_t shadeEdges(const FrameConstants& fc, Framebuffer& fb, const BatchPlan& plan, int tile,
                           SampleSlot& slot, int edges);
    void clearEmptyTileOnce(const FrameConstants& fc, Framebuffer& fb, int tile, std::uint32_t background);
};

// The frame's draws: each object, each mesh object as its level's parts.
void Renderer::Impl::listDraws(const Scene& scene) {
    std::size_t parts = 0, count = 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const std::size_t n = o.shape == Shape::Mesh && o.model
                                  ? o.model->levels[std::size_t(tessellation.objects[i].segments)].parts.size()
                                  : 0;
        parts += n;
        count += o.shape == Shape::Mesh && o.model ? n * (drawsTwoSided(o) ? 2 : 1) : 1;
    }
    drawObjects.clear();
    drawOrigin.clear();
    drawPart.clear();
    drawBack.clear();
    // Grown, never shrunk or cleared: assigning into kept Objects keeps their strings' storage.
    if (partObjects.size() < parts) partObjects.resize(parts);
    std::size_t nextPart = 0;
    preps.assign(count, ObjectPrep{});
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        if (o.shape != Shape::Mesh || !o.model) {
            drawObjects.push_back(&o);
            drawOrigin.push_back(std::uint32_t(i));
            drawPart.push_back(0);
            drawBack.push_back(0);
            preps[drawObjects.size() - 1].mesh = o.shape == Shape::Mesh ? &emptyMesh : nullptr;
            continue;
        }
        const bool twoSided = drawsTwoSided(o);
        const std::vector<ModelPart>& levelParts = o.model->levels[std::size_t(tessellation.objects[i].segments)].parts;
        for (const ModelPart& part : levelParts) {
            Object& p = partObjects[nextPart++];
            meshPartObject(o, *o.model, part, p);
            for (int back = 0; back <= int(twoSided); ++back) {
                drawObjects.push_back(&p);
                drawOrigin.push_back(std::uint32_t(i));
                drawPart.push_back(std::uint32_t(&part - levelParts.data()));
                drawBack.push_back(char(back));
                preps[drawObjects.size() - 1].mesh = &part.mesh;
            }
        }
    }
    // Slots this frame leaves unused let go of their models (the loader's cache holds them weakly).
    for (std::size_t k = nextPart; k < partObjects.size(); ++k) partObjects[k].model.reset();
}

namespace {

// Where a draw's normal map (or height map) resolves: the scene's folder, or none for a mesh
// part's map from its MTL file, found at load already.
const std::string& detailDir(const Scene& scene, std::size_t object, bool part, bool normal) {
    static const std::string none;
    const Object& o = scene.objects[object];
    const bool fromFile = part && (normal ? o.normalMap.image.empty() : o.heightMap.image.empty());
    return fromFile ? none : scene.sourceDir;
}

}  // namespace

// Serial part of the geometry stage: tessellation, object culling, textures, kernels.
void Renderer::Impl::prepareObjects(const Scene& scene, const View& view, const FrameConstants& fc, FrameStats& stats) {
    const RenderSettings& rs = scene.render;
    states.clear();
    kernels.clear();
    stateDraw.clear();
    details.clear();
    const Frustum frustum(fc.clipFromWorld);
    tessellateFrame(scene, view, tessellation);
    stats.lodTolerancePx = tessellation.tolerancePx;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        Tessellation& tess = tessellation.objects[i];
        if (o.shape == Shape::Mesh) {
            const std::size_t levels = o.model ? o.model->levels.size() : 1;
            // A displaced model is cut from its file's triangles (level 0), finer where the view asks.
            tess.segments = drawsDisplaced(o) ? 0 : std::clamp(tess.segments, 0, int(levels) - 1);
            continue;
        }
        const int cap = maxSegments(o.shape);
        if (tess.segments > cap) {
            report("objects[" + std::to_string(i) + "].segments: " + std::to_string(tess.segments) +
                   " would need more memory than a frame may use; drawing " + std::to_string(cap));
            tess.segments = cap;  // kept: tessellationUsed() says what was drawn
        }
    }
    displacedOf.assign(scene.objects.size(), nullptr);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        if (!drawsDisplaced(scene.objects[i])) continue;
        std::string m;
        displacedOf[i] = displace.update(scene, i, view, rs.lodTolerancePx, int(autoTriangleBudget(view)), &m);
        if (!m.empty()) report(m);
    }
    displace.trim(scene.objects.size());
    listDraws(scene);
    details.reserve(drawObjects.size());
    for (std::size_t d = 0; d < drawObjects.size(); ++d) {
        const Object& o = *drawObjects[d];
        const std::size_t i = drawOrigin[d];
        ObjectPrep& prep = preps[d];
        const Tessellation& tess = tessellation.objects[i];
        const bool part = o.shape == Shape::Mesh;
        // Loaded even when the object is off screen or degenerate: a missing file is bad input (exit 2).
        const Texture* image = nullptr;
        if (rs.textures && o.texture.type == TextureType::Image) {
            if (part && o.fileTexture) {
                // The model's map_Kd, resolved at load (a missing one was a warning then).
                image = o.texture.image.empty() ? &textures.placeholder() : &textures.get(o.texture.image, "");
            } else {
                image = &textures.get(o.texture.image, scene.sourceDir);
            }
            // A model's map_Kd is named by its OBJ, MTL file and line, not by a field the scene lacks.
            // (Built only when there is a message: a steady frame allocates nothing.)
            for (std::string& m : textures.takeMessages()) {
                const std::string field = part && o.fileTexture && o.model
                                              ? ".file: " + modelTextureSource(*o.model, o.texture.image)
                                              : std::string(".texture.image");
                report("objects[" + std::to_string(i) + "]" + field + ": " + m);
            }
        }
        if (!part) prep.mesh = &mesh(o.shape, tess);
        if (const DisplacedSurface* ds = displacedOf[i]) prep.mesh = &ds->meshes()[drawPart[d]];
        if (!drawBack[d]) stats.trianglesIn += prep.mesh->triangleCount();  // a two-sided part counts once
        const Placement place = placeObject(o, frustum, fc.light.eye);
        prep.worldFromObj = place.worldFromObject;
        prep.det = place.det;
        if (!place.visible) continue;  // degenerate or off screen: no work
        prep.visible = true;

        DrawState st;
        st.objectIndex = std::int32_t(i);
        stateDraw.push_back(std::uint32_t(d));
        st.material = o.material;
        st.projection = o.texture.projection;
        st.texScale = o.texture.scale;
        st.texOffset = o.texture.offset;
        st.procedural = o.texture.procedural;
        st.bumpAmplitude = o.bump.amplitude;
        st.bumpFrequency = o.bump.frequency;
        st.normalFromObject = place.normalFromObject;
        st.backSide = place.backSide;
        if (drawBack[d]) prep.backFaces = st.backSide = true;
        st.vertexColors = !prep.mesh->colors.empty();
        const TextureDesc& td = o.texture;
        if (rs.textures && td.type == TextureType::Procedural) prep.kind = TexKind::Procedural;
        if (rs.textures && td.type == TextureType::Image) {
            st.texture = image;
            // Box is affine per triangle (triangleTexcoords): its vertices' coordinates are exact.
            const bool perPixel = td.projection != Projection::Uv && td.projection != Projection::Box &&
                                  rs.texcoords == TexCoordMode::Perspective;
            prep.kind = perPixel ? TexKind::ProjectPerPixel : TexKind::TriangleUv;
        }
        st.bumpPerPixel = o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise && rs.shading == Shading::Phong;
        st.proceduralFilter = rs.proceduralFilter;
        // Surface detail: its own kernel, lit per pixel whatever the shading (SPEC §8).
        const bool detailed = (!o.normalMap.image.empty() || !o.heightMap.image.empty()) &&
                              prepareDetail(o, i, detailDir(scene, i, part, true), detailDir(scene, i, part, false),
                                            st.backSide, glm::mat3(place.worldFromObject), detailMaps,
                                            details.emplace_back()) &&
                              (rs.debug == DebugView::None || rs.debug == DebugView::Normals);
        for (std::string& m : detailMaps.takeMessages()) report(std::move(m));
        if (detailed) {
            st.detail = &details.back();
            st.bumpPerPixel = o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise;
        }
        st.shadowed = fc.shadow && rs.debug != DebugView::Normals && shadowCache.mayBeShadowed(i, fc.shadow->radius);
        prep.state = std::uint32_t(states.size());  // in object order: rasterizeInOrder relies on it
        states.push_back(st);
        // Shadows: every kernel, scalar and SIMD, applies vis where the state has a lookup (shade.cpp
        // applyShadow, shade_simd.cpp applyShadowLanes); the draws no shadow can reach are lit
        // whole (vis = 1) and carry none. The msaa edge kernel a triangle a lane (ShadeKernel::lanes)
        // carries no vis, so shadowed draws shade their edge jobs by the list kernels.
        ShadeKernel kernel = rs.debug == DebugView::Normals ? (detailed ? detailNormalsKernel() : ShadeKernel{normalsDebugKernel(), nullptr})
                             : detailed                     ? selectSimdDetailKernel(prep.kind)
                                                            : selectShadeKernels(rs.shading, prep.kind, rs.texcoords, st.bumpPerPixel);
        if (st.shadowed) kernel.lanes = nullptr;
        kernels.push_back(kernel);
    }
}

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

TextureLibrary& Renderer::textures() { return impl_->textures; }
Image Renderer::shadowMapImage(int maxSide) const { return shadowFacesImage(impl_->shadowCache.cube(), maxSide); }
int Renderer::shadowMapRenders() const { return impl_->shadowCache.renders(); }
int Renderer::shadowMapResolution() const { return impl_->shadowCache.cube().resolution; }
void Renderer::clearDetailMaps() { impl_->detailMaps.clear(); }

void Renderer::setDisplaceSwitches(bool weld, bool stitch) {
    impl_->displace.options.weld = weld;
    impl_->displace.options.stitch = stitch;
}
Tessellation Renderer::tessellationUsed(std::size_t object) const {
    const std::vector<Tessellation>& used = impl_->tessellation.objects;
    return object < used.size() ? used[object] : Tessellation{0, 0};
}
std::vector<std::string> Renderer::takeMessages() {
    std::vector<std::string> out = std::move(impl_->messages);
    impl_->messages.clear();
    for (std::string& m : impl_->textures.takeMessages()) out.push_back(std::move(m));
    return out;
}

FrameStats Renderer::render(const Scene& scene, Framebuffer& fb) { return render(scene, viewOf(scene), fb); }

namespace {

// The shade stage reads each covered triangle's record and its vertices' varyings right after
// the tile is rasterized, and on a scene of small triangles each of those is a cache miss: the
// records lie in submission order, a tile's triangles all over them (sphere500: the first read of
// a record was a third of shadeTile). So they are requested while the tile rasterizes: the
// records before, the varyings they name after (sphere500, one core: shade 14.2 -> 9.5 ms;
// requesting them a chunk of 32 triangles ahead instead was 1.5 % slower). Inlined: GCC deems a
// function that only prefetches free of effects and drops its calls.
[[gnu::always_inline]] inline void prefetchRange(const void* p, std::size_t bytes) {
    const char* at = static_cast<const char*>(p);
    __builtin_prefetch(at);
    __builtin_prefetch(at + bytes - 1);
}
[[gnu::always_inline]] inline void prefetchTriangles(const Batch& batch, BinView bin) {
    for (std::size_t k = 0; k < bin.size(); ++k) prefetchRange(&batch.triangles[bin.data()[k]], sizeof(Triangle));
}
[[gnu::always_inline]] inline void prefetchVaryings(const Batch& batch, BinView bin) {
    for (std::size_t k = 0; k < bin.size(); ++k) {
        const Triangle& t = batch.triangles[bin.data()[k]];
        for (int i = 0; i < 3; ++i) prefetchRange(&batch.varyings[t.v[i]], sizeof(Varyings));
    }
}

// Rasterizes one tile's triangles from every batch, in submission order: the depth test keeps
// the first of equally near triangles, so the order decides ties. Batches of consecutive objects
// are drawn one after the other. Batches by screen region (planRegions) hold objects that are not
// consecutive, so where a tile holds triangles from several, they are merged back by object:
// again and again, the batch whose next object comes first gives that object's triangles (draw
// states are made in object order). A tile that only one batch reaches, most of them, is one call.
void rasterizeInOrder(const TileTarget& target, const std::vector<Batch>& batches, std::size_t tile, bool merge,
                      int idShift) {
    struct Cursor {
        const std::uint32_t *at, *end;  // the bin's triangles not drawn yet
        std::size_t run;                // the object of *at
        std::uint32_t batch;
    };
    Cursor cursors[kMaxBatches];
    int n = 0;
    for (std::size_t b = 0; b < batches.size(); ++b) {
        const BinView bin = batches[b].bin(tile);
        if (bin.empty()) continue;
        prefetchTriangles(batches[b], bin);
        if (merge) {
            cursors[n++] = {bin.data(), bin.data() + bin.size(), 0, std::uint32_t(b)};
            continue;
        }
        rasterizeTile(target, batches[b].rasterTriangles.data(), bin.data(), bin.size(), triangleIdBase(b, idShift));
        prefetchVaryings(batches[b], bin);
    }
    // The object run, from `from` on, that holds triangle `id`.
    const auto runOf = [](const Batch& batch, std::uint32_t id, std::size_t from) {
        const auto after = std::upper_bound(batch.runs.begin() + std::ptrdiff_t(from), batch.runs.end(), id,
                                            [](std::uint32_t v, const Batch::ObjectRun& r) { return v < r.firstTriangle; });
        return std::size_t(after - batch.runs.begin()) - 1;
    };
    if (n > 1)
        for (int k = 0; k < n; ++k) cursors[k].run = runOf(batches[cursors[k].batch], *cursors[k].at, 0);
    // Pieces are numbered in draw order (and draw states are made in it): the merge key.
    const auto stateOf = [&](const Cursor& c) { return batches[c.batch].runs[c.run].piece; };
    while (n > 0) {
        int first = 0;
        for (int k = 1; k < n; ++k)
            if (stateOf(cursors[k]) < stateOf(cursors[first])) first = k;
        Cursor& c = cursors[first];
        const Batch& batch = batches[c.batch];
        const std::uint32_t limit = c.run + 1 < batch.runs.size() ? batch.runs[c.run + 1].firstTriangle : ~0u;
        const std::uint32_t* stop = n == 1 ? c.end : std::lower_bound(c.at, c.end, limit);
        rasterizeTile(target, batch.rasterTriangles.data(), c.at, std::size_t(stop - c.at), triangleIdBase(c.batch, idShift));
        c.at = stop;
        if (c.at != c.end) c.run = runOf(batch, *c.at, c.run + 1);  // n > 1 here
        else cursors[first] = cursors[--n];
    }
    if (merge)
        for (std::size_t b = 0; b < batches.size(); ++b) prefetchVaryings(batches[b], batches[b].bin(tile));
}

}  // namespace

// Batches by screen region. A tile reads the records of every triangle binned to it, and a
// record that one core wrote and the other read costs on both sides: the read crosses, and the
// writer's next store to that line waits for the reader's copy to be invalidated. With batches
// of consecutive objects a thread's objects lie anywhere on screen (cube100: 40 % of the records
// a tile read came from the other core; dealing tiles to the thread that wrote most of them left
// 15 %, and every crossing read is dear: a batch's geometry cost 1.6 times as much per object as
// on one thread). So the objects are taken in the order of the tiles their centres project into,
// and cut into batches of equal estimated geometry cost, and each thread's tiles are a band in
// tile order of equal cost last frame: a thread's records are read by its own tiles, but for
// objects that reach over a band's edge or lie between where the geometry and the tiles are cut.
// (The two stages end in barriers, so each is balanced on its own.) A tile whose triangles come
// from several batches puts them back in submission order (rasterizeInOrder): the same image.
void Renderer::Impl::planRegions(const FrameConstants& fc, int threads, int tileCount, int batchCount) {
    const int tilesY = tileCount / fc.tilesX;
    // The tile each visible object's centre projects into (clamped into the frame; a centre
    // behind the eye counts as the frame's centre), then the objects by that tile, in object
    // order within one (a counting sort).
    anchor.resize(visible.size());
    anchorStart.assign(std::size_t(tileCount) + 1, 0);
    for (std::size_t k = 0; k < visible.size(); ++k) {
        const glm::vec4 c = fc.clipFromWorld * (preps[visible[k].draw].worldFromObj * glm::vec4(pieceCentre(visible[k]), 1));
        int tx = fc.tilesX / 2, ty = tilesY / 2;
        if (c.w > 0) {
            const ScreenVertex p = toScreen(fc, c);
            tx = int(std::clamp(p.x / float(kTileSize), 0.0f, float(fc.tilesX - 1)));
            ty = int(std::clamp(p.y / float(kTileSize), 0.0f, float(tilesY - 1)));
        }
        anchor[k] = std::size_t(ty) * std::size_t(fc.tilesX) + std::size_t(tx);
        ++anchorStart[anchor[k] + 1];
    }
    for (int t = 0; t < tileCount; ++t) anchorStart[std::size_t(t) + 1] += anchorStart[std::size_t(t)];
    sorted.resize(visible.size());
    for (std::size_t k = 0; k < visible.size(); ++k) sorted[anchorStart[anchor[k]]++] = visible[k];
    visible.swap(sorted);
    cutBatches(batchCount);
    // Each batch draws its objects in object order: rasterizeInOrder merges batches as sorted runs.
    for (int b = 0; b < batchCount; ++b)
        std::sort(visible.begin() + std::ptrdiff_t(batchStart[std::size_t(b)]), visible.begin() + std::ptrdiff_t(batchStart[std::size_t(b) + 1]));

    // Each tile's cost: its time last frame, which also holds how fast the core that ran it is
    // (this VM's two can differ by 1.7 times). Without one, as in the first frame, equal costs.
    std::vector<double>& cost = tileCost;
    cost.assign(std::size_t(tileCount), 1.0);
    if (tileNs.size() == std::size_t(tileCount))
        for (int t = 0; t < tileCount; ++t) cost[std::size_t(t)] = double(std::max<std::int64_t>(tileNs[std::size_t(t)], 1));
    double total = 0;
    for (double c : cost) total += c;
    // Band k starts at the first tile past k/threads of the total.
    int bounds[kMaxThreads + 1];
    std::fill(bounds, bounds + threads + 1, tileCount);
    bounds[0] = 0;
    double acc = 0;
    for (int t = 0, band = 1; t < tileCount && band < threads; ++t) {
        while (band < threads && (acc + cost[std::size_t(t)] / 2) * threads >= total * band) bounds[band++] = t;
        acc += cost[std::size_t(t)];
    }
    // The last frame's bands stay unless the new ones are clearly better: a tile that changes
    // thread moves its pixels to the other core.
    const auto dearest = [&](const int* b) {
        double worst = 0;
        for (int band = 0; band < threads; ++band) {
            double c = 0;
            for (int t = b[band]; t < b[band + 1]; ++t) c += cost[std::size_t(t)];
            worst = std::max(worst, c);
        }
        return worst;
    };
    constexpr double kKeep = 1.04;
    const bool same = int(tileBounds.size()) == threads + 1 && tileBounds.back() == tileCount;
    if (!same || dearest(tileBounds.data()) > kKeep * dearest(bounds)) tileBounds.assign(bounds, bounds + threads + 1);
}

// An object's geometry cost, in ns on one core here: 1 us an object, 2 ns a submitted triangle
// and 48 a triangle set up (fitted to sphere200 and sphere500, within 10 % on cube500,
// cylinder500 and grid50). The triangles set up are the last frame's (an object not drawn then
// counts 40 % of its triangles): the same view gives the same batches. A piece of a draw counts
// its own clusters' triangles.
double Renderer::Impl::geometryCost(const DrawPiece& piece) const {
    const Mesh& m = *preps[piece.draw].mesh;
    double in = double(m.triangleCount());
    if (piece.clusterEnd > piece.clusterBegin) {
        const MeshCluster& last = m.clusters[piece.clusterEnd - 1];
        in = double(last.firstTriangle + last.triangleCount - m.clusters[piece.clusterBegin].firstTriangle);
    }
    const double drawn = piece.id < drawnLast.size() && drawnLast[piece.id] != kNotDrawn ? double(drawnLast[piece.id]) : 0.4 * in;
    return 1000 + 2 * in + 48 * drawn;
}

// Where a piece lies, object space: its clusters' mean centre (the object's origin for a whole draw).
glm::vec3 Renderer::Impl::pieceCentre(const DrawPiece& piece) const {
    if (piece.clusterEnd <= piece.clusterBegin) return glm::vec3(0);
    const Mesh& m = *preps[piece.draw].mesh;
    glm::vec3 sum(0);
    for (std::uint32_t c = piece.clusterBegin; c < piece.clusterEnd; ++c) sum += m.clusters[c].centre;
    return sum / float(piece.clusterEnd - piece.clusterBegin);
}

// batchStart: `visible` cut into batchCount ranges of about equal geometry cost.
void Renderer::Impl::cutBatches(int batchCount) {
    double work = 0;
    for (const DrawPiece& p : visible) work += geometryCost(p);
    batchStart.assign(std::size_t(batchCount) + 1, visible.size());
    batchStart[0] = 0;
    double acc = 0;
    int b = 1;
    for (std::size_t k = 0; k < visible.size() && b < batchCount; ++k) {
        acc += geometryCost(visible[k]);
        if (acc * batchCount >= work * b) batchStart[std::size_t(b++)] = k + 1;
    }
}

// drawnLast: the triangles each piece set up this frame, from the batches' object runs.
void Renderer::Impl::countDrawn(std::size_t pieces) {
    drawnLast.assign(pieces, kNotDrawn);
    for (const Batch& batch : batches)
        for (std::size_t r = 0; r < batch.runs.size(); ++r) {
            const std::uint32_t end = r + 1 < batch.runs.size() ? batch.runs[r + 1].firstTriangle : std::uint32_t(batch.triangles.size());
            drawnLast[batch.runs[r].piece] = end - batch.runs[r].firstTriangle;
        }
}

// The frame's constants at the view's size, and the framebuffer's buffers sized for it (the
// overdraw and uv views' own buffers only while one is shown).
FrameConstants Renderer::Impl::beginFrame(const Scene& scene, const View& view, Framebuffer& fb) {
    const RenderSettings& rs = scene.render;
    FrameConstants fc;
    fc.width = view.width;
    fc.height = view.height;
    if (fb.width != fc.width || fb.height != fc.height) fb.resize(fc.width, fc.height);
    const std::size_t pixels = std::size_t(fc.width) * fc.height;
    fc.samples = rs.msaa >= 8 ? 8 : rs.msaa >= 4 ? 4 : 1;
    fc.sampleMargin = samplePattern(fc.samples).margin;
    fb.samples = fc.samples;
    if (rs.debug == DebugView::Overdraw) fb.overdraw.assign(pixels * std::size_t(fc.samples), 0);
    else fb.overdraw.clear();
    if (rs.debug == DebugView::Uv) fb.uv.assign(pixels, glm::vec2(0));
    else fb.uv.clear();
    triangleId.resize(pixels);

    fc.tilesX = (fc.width + kTileSize - 1) / kTileSize;
    fc.clipFromWorld = clipFromWorld(view.camera, fc.width, fc.height);
    fc.light = {scene.light.position, scene.light.color * scene.light.intensity, scene.light.ambient,
                view.camera.position};
    fc.settings = &rs;
    return fc;
}

// The visible objects, cut into batches of about equal geometry cost. Batches by screen region
// (planRegions) for the frames whose tiles rasterize and shade in one pass, two a thread, or one
// where two would be too many ids (64 threads); otherwise batches of consecutive objects.
BatchPlan Renderer::Impl::planBatches(const FrameConstants& fc, int threads, int tileCount) {
    visible.clear();
    std::uint32_t id = 0;
    for (std::size_t i = 0; i < preps.size(); ++i) {
        if (!preps[i].visible) continue;
        const Mesh& m = *preps[i].mesh;
        const std::size_t clusters = m.clusters.size();
        if (clusters == 0) {
            visible.push_back({std::uint32_t(i), id++, 0, 0});
            continue;
        }
        const std::size_t pieces = std::clamp<std::size_t>((m.triangleCount() + kPieceTriangles - 1) / kPieceTriangles, 1, clusters);
        for (std::size_t p = 0; p < pieces; ++p)
            visible.push_back({std::uint32_t(i), id++, std::uint32_t(clusters * p / pieces), std::uint32_t(clusters * (p + 1) / pieces)});
    }
    pieceCount = id;
    const int perThread = 2 * threads <= kMaxBatches ? 2 : 1;
    BatchPlan plan;
    plan.byRegion = threads > 1 && tileCount >= threads && !visible.empty() && shadesPerTile(fc.settings->debug);
    plan.count = plan.byRegion ? threads * perThread
                               : std::clamp(std::min(int(visible.size()), 2 * threads), 1, kMaxBatches);
    if (plan.byRegion) planRegions(fc, threads, tileCount, plan.count);
    else cutBatches(plan.count);  // consecutive objects
    return plan;
}

// One job a batch: its objects' vertices, culling, clipping, setup and binning.
void Renderer::Impl::drawBatches(const FrameConstants& fc, int threads, int tileCount,
                                 const BatchPlan& plan) {
    batches.resize(std::size_t(plan.count));
    pool.parallelFor(threads, plan.count, [&](int b) {
        Batch& batch = batches[std::size_t(b)];
        batch.reset(std::size_t(tileCount));
        for (std::size_t k = batchStart[std::size_t(b)]; k < batchStart[std::size_t(b) + 1]; ++k) {
            const DrawPiece& p = visible[k];
            const std::size_t i = p.draw;
            batch.drawObject(fc, *drawObjects[i], preps[i], states[preps[i].state], p.clusterBegin, p.clusterEnd, p.id);
        }
        batch.finishBins();
    });
}

// The geometry stage: the batches drawn, drawn again in fewer where their ids would not fit,
// and the triangles each object set up counted for the next frame's batches.
void Renderer::Impl::drawGeometry(const FrameConstants& fc, int tileCount, BatchPlan& plan,
                                  FrameStats& stats) {
    // On two or more threads a frame of many triangles writes its records into the other of two
    // sets of batches, not over the ones the frame before wrote: those were read by every core,
    // and a store to a line another core still holds waits for its copy to be invalidated. Two
    // frames back, the other core's cache has mostly let them go. Interleaved on two threads:
    // sphere200 0.92x, sphere500-textured 0.95x, cube500 0.975x; cube100 and grid50 (9 400 and
    // 22 000 triangles, their records within a core's 1 MB L2) 1.01-1.02x, so only from
    // kTwoSets triangles on. It costs a second set's memory: sphere500-textured (166 509
    // triangles set up) peaks at 128 MB instead of 76. Past kOneSetFrom triangles the records
    // are tens of megabytes a set, 30 or more times a core's L2, so the other core holds little
    // of the last frame's, and the second set was what took the 1 M-triangle mesh (256 891 set
    // up, 60 MB of records and vertices a set) past 300 MB: those frames keep one set, and the
    // spare one is let go.
    constexpr std::size_t kTwoSets = 30000, kOneSetFrom = 200000;
    if (lastDrawn >= kOneSetFrom) {
        if (!spare.empty()) std::vector<Batch>().swap(spare);
    } else if (plan.byRegion && lastDrawn >= kTwoSets) {
        std::swap(batches, spare);
    }
    drawBatches(fc, stats.threads, tileCount, plan);
    // From 32 batches the index has 26 bits or fewer. A batch whose clipping made more triangles
    // than that (millions of triangles crossing the frame's edges) draws again in fewer batches.
    plan.idShift = idShiftFor(std::size_t(plan.count));
    if (!idsFit(plan.idShift)) {
        plan.byRegion = false;
        plan.count = std::min(plan.count, kBatchesForAnyFrame);
        std::sort(visible.begin(), visible.end());
        cutBatches(plan.count);
        drawBatches(fc, stats.threads, tileCount, plan);
        plan.idShift = idShiftFor(std::size_t(plan.count));
    }
    stats.batches = plan.count;
    stats.batchesByRegion = plan.byRegion;
    for (const Batch& b : batches) stats.trianglesDrawn += b.triangles.size();
    lastDrawn = stats.trianglesDrawn;
    countDrawn(pieceCount);
}

// What the shade stage reads of each batch; the pixels each tile shades are counted afresh.
void Renderer::Impl::prepareShading(const FrameConstants& fc, int tileCount) {
    const RenderSettings& rs = *fc.settings;
    inputs.clear();
    for (const Batch& b : batches)
        inputs.push_back({b.screen.data(), b.varyings.data(), b.triangles.data(), b.texcoords.data(), b.flats.data(),
                          states.data(), fc.light, shadingFilter(rs), rs.maxAnisotropy, std::max(1, rs.span), fc.shadow});
    shadedPerTile.assign(std::size_t(tileCount), 0);
}

bool Renderer::Impl::tileIsEmpty(int tile) const {
    bool empty = true;
    for (const Batch& batch : batches) empty = empty && batch.bin(std::size_t(tile)).empty();
    return empty;
}

// Each thread's tile of sample buffers, cleared (between tiles they stay clear: SampleTile).
void Renderer::Impl::prepareSampleSlots(int samples, int threads) {
    if (samples == 1 || (slotSamples == samples && int(sampleSlots.size()) >= threads)) return;
    const std::size_t n = std::size_t(kTileSize) * kTileSize * std::size_t(samples);
    sampleSlots.resize(std::size_t(threads));
    for (SampleSlot& slot : sampleSlots) {
        slot.depth.assign(n, std::numeric_limits<float>::infinity());
        slot.triangleId.assign(n, kNoTriangle);
        slot.edges.resize(std::size_t(kTileSize) * kTileSize);
        const std::size_t jobs = std::size_t(kTileSize) * kTileSize * std::size_t(samples - 1);
        slot.jobs.resize(jobs);
        slot.grouped.resize(jobs);
        slot.group.resize(jobs);
        slot.starts.resize(jobs + 1);
        slot.slots.assign(edgeSlotCount(samples), 0);  // zero between tiles too
        slot.sums.resize(std::size_t(kTileSize) * kTileSize);
    }
    slotSamples = samples;
}

// At most one tile a thread is drawn at a time, and there are as many slots as threads.
Renderer::Impl::SampleSlot* Renderer::Impl::takeSlot() {
    std::uint64_t busy = slotsBusy.load(std::memory_order_relaxed);
    for (;;) {
        const int k = __builtin_ctzll(~busy);
        if (slotsBusy.compare_exchange_weak(busy, busy | (std::uint64_t(1) << k), std::memory_order_acquire))
            return &sampleSlots[std::size_t(k)];
    }
}
void Renderer::Impl::giveSlot(SampleSlot* slot) {
    if (!slot) return;
    const auto k = std::size_t(slot - sampleSlots.data());
    slotsBusy.fetch_and(~(std::uint64_t(1) << k), std::memory_order_release);
}

TileTarget Renderer::Impl::tileTarget(const FrameConstants& fc, Framebuffer& fb, int tile, SampleSlot* slot) {
    const TileRect r = tileRect(fc, tile);
    TileTarget target{r.x0, r.y0, r.x1, r.y1, fc.width, fb.depth.data(), triangleId.data(),
                      fb.overdraw.empty() ? nullptr : fb.overdraw.data()};
    if (slot) {
        target.samples = fc.samples;
        target.tile = {slot->depth.data(), slot->triangleId.data()};
    }
    return target;
}

// Far depth and no triangle over the tile (through the cache: the rasterizer reads them next),
// then the tile's triangles from every batch, in submission order. Multisampled, they go to the
// slot's samples, and each pixel's sample 0 to the frame's depth and ids after.
int Renderer::Impl::rasterTile(const FrameConstants& fc, Framebuffer& fb, const BatchPlan& plan, int tile,
                               SampleSlot* slot, bool keepEdges) {
    const TileTarget target = tileTarget(fc, fb, tile, slot);
    if (slot) {
        rasterizeInOrder(target, batches, std::size_t(tile), plan.byRegion, plan.idShift);
        const int edges = resolveTileSamples(target, slot->edges.data(), keepEdges);
        return keepEdges ? edges : 0;
    }
    for (int y = target.y0; y < target.y1; ++y) {
        const std::size_t row = std::size_t(y) * fc.width;
        std::fill(fb.depth.begin() + row + target.x0, fb.depth.begin() + row + target.x1, std::numeric_limits<float>::infinity());
        std::fill(triangleId.begin() + row + target.x0, triangleId.begin() + row + target.x1, kNoTriangle);
    }
    rasterizeInOrder(target, batches, std::size_t(tile), plan.byRegion, plan.idShift);
    return 0;
}

// A multisampled tile's edge pixels: resolved from their samples (shadeEdgePixels), which are
// then cleared for the slot's next tile.
std::size_t Renderer::Impl::shadeEdges(const FrameConstants& fc, Framebuffer& fb, const BatchPlan& plan, int tile,
                                       SampleSlot& slot, int edges) {
    const TileTarget raster = tileTarget(fc, fb, tile, &slot);
    const ShadeTarget target{raster.x0, raster.y0, raster.x1, raster.y1, fc.width, triangleId.data(), fb.color.data(),
                             fb.objectId.data(), nullptr, packColor(backgroundOf(*fc.settings))};
    const std::size_t shaded = shadeEdgePixels(inputs.data(), plan.idShift, kernels.data(), target, raster.tile,
                                               fc.samples, slot.edges.data(), edges,
                                               {slot.jobs.data(), slot.grouped.data(), slot.group.data(), slot.starts.data(),
                                                slot.slots.data(), slot.sums.data()});
    clearEdgeSamples(raster, slot.edges.data(), edges);
    return shaded;
}

// The tile's visible pixels shaded (or, for a debug view, recoloured).
void Renderer::Impl::shadeOneTile(const FrameConstants& fc, Framebuffer& fb, const BatchPlan& plan, int tile,
                                  const DebugViewFrame* debugView) {
    const TileRect r = tileRect(fc, tile);
    const ShadeTarget target{r.x0, r.y0, r.x1, r.y1, fc.width, triangleId.data(), fb.color.data(),
                             fb.objectId.data(), fb.uv.empty() ? nullptr : fb.uv.data(),
                             packColor(backgroundOf(*fc.settings))};
    shadedPerTile[std::size_t(tile)] = shadeTile(inputs.data(), plan.idShift, kernels.data(), target);
    if (debugView) applyDebugView(*debugView, r.x0, r.y0, r.x1, r.y1, triangleId.data(), fb);
}

// A tile no bin reaches needs only its depth cleared and the background: no ids written or
// scanned (most of a sparse frame's tiles); nothing at all while it still holds them.
void Renderer::Impl::clearEmptyTileOnce(const FrameConstants& fc, Framebuffer& fb, int tile,
                                        std::uint32_t background) {
    std::uint32_t& held = fb.clearTiles[std::size_t(tile)];
    if (held == background) return;
    const TileRect r = tileRect(fc, tile);
    clearEmptyTile({r.x0, r.y0, r.x1, r.y1, fc.width, triangleId.data(), fb.color.data(), fb.objectId.data(), nullptr,
                    background},
                   fb.depth.data());
    held = background;
}

// A tile's shading reads only that tile's depth and ids: rasterize and shade it in one go, while
// they are in this core's cache, with one barrier for both stages. With batches by screen region
// each thread takes its band of tiles first. Each tile's time is kept to balance the next bands.
void Renderer::Impl::rasterAndShadeTiles(const FrameConstants& fc, Framebuffer& fb, int tileCount,
                                         const BatchPlan& plan, FrameStats& stats) {
    const auto t1 = Clock::now();
    TileStageTimes times;
    const std::uint32_t background = packColor(backgroundOf(*fc.settings));  // never 0: its alpha is 255
    if (fb.clearTiles.size() != std::size_t(tileCount)) fb.clearTiles.assign(std::size_t(tileCount), 0);
    if (tileNs.size() != std::size_t(tileCount)) tileNs.assign(std::size_t(tileCount), 0);
    // The normals view reads each pixel's sample 0, as the other debug views do: no edges resolved.
    const bool resolve = fc.settings->debug == DebugView::None;
    pool.parallelFor(stats.threads, tileCount, [&](int tile) {
        const auto a = Clock::now();
        const bool empty = tileIsEmpty(tile);
        SampleSlot* slot = !empty && fc.samples > 1 ? takeSlot() : nullptr;
        const int edges = empty ? 0 : rasterTile(fc, fb, plan, tile, slot, resolve);
        const auto b = Clock::now();
        if (empty) {
            clearEmptyTileOnce(fc, fb, tile, background);
        } else {
            shadeOneTile(fc, fb, plan, tile, nullptr);
            if (edges > 0) shadedPerTile[std::size_t(tile)] += shadeEdges(fc, fb, plan, tile, *slot, edges);
            fb.clearTiles[std::size_t(tile)] = 0;
        }
        giveSlot(slot);
        const auto c = Clock::now();
        tileNs[std::size_t(tile)] = nsBetween(a, c);
        times.rasterNs += nsBetween(a, b);
        times.shadeNs += nsBetween(b, c);
    }, plan.byRegion ? tileBounds.data() : nullptr);
    times.split(msSince(t1), stats);
}

// The depth, overdraw and uv views colour by frame-wide ranges: the whole frame's depth first,
// then every tile shaded and recoloured.
void Renderer::Impl::renderDebugView(const View& view, const FrameConstants& fc, Framebuffer& fb, int tileCount,
                                     const BatchPlan& plan, FrameStats& stats) {
    const auto t1 = Clock::now();
    pool.parallelFor(stats.threads, tileCount, [&](int tile) {
        SampleSlot* slot = fc.samples > 1 ? takeSlot() : nullptr;
        rasterTile(fc, fb, plan, tile, slot, false);
        giveSlot(slot);
    });
    stats.rasterMs = msSince(t1);
    const auto t2 = Clock::now();
    const DebugViewFrame debugView = prepareDebugView(fc.settings->debug, view.camera, fb);
    pool.parallelFor(stats.threads, tileCount, [&](int tile) { shadeOneTile(fc, fb, plan, tile, &debugView); });
    stats.shadeMs = msSince(t2);
    fb.invalidateTiles();  // every tile recoloured
}

FrameStats Renderer::render(const Scene& scene, const View& view, Framebuffer& fb) {
    const auto t0 = Clock::now();
    Impl& s = *impl_;
    FrameStats stats;
    // More threads than tiles or cores only adds switching; kMaxThreads bounds a runaway setting.
    const int hardware = std::max(1, int(std::thread::hardware_concurrency()));
    stats.threads = std::min(scene.render.threads > 0 ? scene.render.threads : hardware, kMaxThreads);
    if (s.meshes.size() > 64) s.meshes.clear();  // "auto" tessellation changes with the view

    // 1. The frame's constants and buffers.
    FrameConstants fc = s.beginFrame(scene, view, fb);
    s.prepareSampleSlots(fc.samples, stats.threads);
    // SPEC §9: the cube shadow map, drawn again only when the light or a caster changed.
    if (scene.light.shadows && scene.render.debug == DebugView::None) {
        const auto ts = Clock::now();
        stats.shadowMapRendered = s.shadowCache.update(scene, view, s.pool, stats.threads);
        stats.shadowMs = msSince(ts);
        s.shadowLookup = {&s.shadowCache.cube(), scene.render.shadow, scene.light.radius};
        fc.shadow = &s.shadowLookup;
    } else if (!scene.light.shadows) {
        s.shadowCache.clear();  // its memory (24 MiB at the default resolution) goes with the shadows
    }
    const int tileCount = fc.tilesX * ((fc.height + kTileSize - 1) / kTileSize);

    // 2. Geometry: the objects prepared (serial), cut into batches and drawn into them (parallel).
    s.prepareObjects(scene, view, fc, stats);
    BatchPlan plan = s.planBatches(fc, stats.threads, tileCount);
    s.drawGeometry(fc, tileCount, plan, stats);
    stats.geometryMs = msSince(t0);

    // 3. Raster and shade: each tile in one pass, or for a frame-wide debug view all of the
    // frame's depth first.
    s.prepareShading(fc, tileCount);
    if (shadesPerTile(scene.render.debug)) s.rasterAndShadeTiles(fc, fb, tileCount, plan, stats);
    else s.renderDebugView(view, fc, fb, tileCount, plan, stats);

    for (std::size_t n : s.shadedPerTile) stats.pixelsShaded += n;
    stats.totalMs = msSince(t0);
    return stats;
}

}  // namespace texview
