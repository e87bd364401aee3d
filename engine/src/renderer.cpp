#include <texview/renderer.h>

#include <texview/camera.h>
#include <texview/image.h>
#include <texview/mesh.h>

#include "debug_views.h"
#include "parallel.h"
#include "pipeline.h"
#include "raster.h"
#include "setup.h"
#include "shade.h"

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

constexpr int kMaxThreads = 64;
}  // namespace

Image toImage(const Framebuffer& fb) {
    Image img(fb.width, fb.height);
    std::memcpy(img.rgba.data(), fb.color.data(), img.rgba.size());
    return img;
}

struct Renderer::Impl {
    TextureLibrary textures;
    std::map<std::pair<int, Tessellation>, Mesh> meshes;
    WorkerPool pool;
    std::vector<ObjectPrep> preps;
    std::vector<DrawState> states;
    std::vector<ShadeKernel> kernels;
    std::vector<Batch> batches;
    PixelVector<std::uint32_t> triangleId;
    // Per-frame lists, kept between frames so that a steady frame allocates nothing.
    FrameTessellation tessellation;
    std::vector<std::size_t> visible;
    std::vector<std::size_t> batchStart;
    std::vector<ShadeInputs> inputs;
    std::vector<std::size_t> shadedPerTile;
    std::vector<int> tileOrder, tileOwner, ownerStart;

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

    void prepareObjects(const Scene& scene, const View& view, const FrameConstants& fc, FrameStats& stats);
    void orderTiles(int threads, int tileCount, std::size_t visibleObjects);
};

// Serial part of the geometry stage: tessellation, object culling, textures, kernels.
void Renderer::Impl::prepareObjects(const Scene& scene, const View& view, const FrameConstants& fc, FrameStats& stats) {
    const RenderSettings& rs = scene.render;
    preps.assign(scene.objects.size(), ObjectPrep{});
    states.clear();
    kernels.clear();
    const Frustum frustum(fc.clipFromWorld);
    tessellateFrame(scene, view, tessellation);
    stats.lodTolerancePx = tessellation.tolerancePx;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        ObjectPrep& prep = preps[i];
        Tessellation& tess = tessellation.objects[i];
        const int cap = maxSegments(o.shape);
        if (tess.segments > cap) {
            report("objects[" + std::to_string(i) + "].segments: " + std::to_string(tess.segments) +
                   " would need more memory than a frame may use; drawing " + std::to_string(cap));
            tess.segments = cap;  // kept: tessellationUsed() says what was drawn
        }
        // Loaded even when the object is off screen or degenerate: a missing file is bad input (exit 2).
        const Texture* image = nullptr;
        if (rs.textures && o.texture.type == TextureType::Image) {
            image = &textures.get(o.texture.image, scene.sourceDir);
            for (std::string& m : textures.takeMessages()) report("objects[" + std::to_string(i) + "].texture.image: " + m);
        }
        prep.mesh = &mesh(o.shape, tess);
        stats.trianglesIn += prep.mesh->triangleCount();
        const Placement place = placeObject(o, frustum, fc.light.eye);
        prep.worldFromObj = place.worldFromObject;
        prep.det = place.det;
        if (!place.visible) continue;  // degenerate or off screen: no work
        prep.visible = true;

        DrawState st;
        st.objectIndex = std::int32_t(i);
        st.material = o.material;
        st.projection = o.texture.projection;
        st.texScale = o.texture.scale;
        st.texOffset = o.texture.offset;
        st.procedural = o.texture.procedural;
        st.bumpAmplitude = o.bump.amplitude;
        st.bumpFrequency = o.bump.frequency;
        st.normalFromObject = place.normalFromObject;
        st.backSide = place.backSide;
        const TextureDesc& td = o.texture;
        if (rs.textures && td.type == TextureType::Procedural) prep.kind = TexKind::Procedural;
        if (rs.textures && td.type == TextureType::Image) {
            st.texture = image;
            const bool perPixel = td.projection != Projection::Uv && rs.texcoords == TexCoordMode::Perspective;
            prep.kind = perPixel ? TexKind::ProjectPerPixel : TexKind::TriangleUv;
        }
        st.bumpPerPixel = o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise && rs.shading == Shading::Phong;
        prep.state = std::uint32_t(states.size());
        states.push_back(st);
        kernels.push_back(rs.debug == DebugView::Normals
                              ? ShadeKernel{normalsDebugKernel(), nullptr}
                              : selectShadeKernels(rs.shading, prep.kind, rs.texcoords, st.bumpPerPixel));
    }
}

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

TextureLibrary& Renderer::textures() { return impl_->textures; }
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

}  // namespace

// The order the tile stage deals its tiles in. The worker pool gives each thread a contiguous
// share of the items first, so a tile goes to the thread whose share holds its slot. A tile reads
// the records of every batch binned to it, and a record read on the other core costs twice: the
// read crosses, and the next frame's first store to that line waits for the other core's copy to
// be invalidated (on cube50-textured, with the VM's cores 500 ns apart, a batch's geometry cost
// twice as much per object on two threads as on one). So each tile is dealt to the thread that
// wrote most of its triangles: tiles grouped by that owner, in tile order within a group, and a
// tile with no triangles kept with the owner of its place in the frame.
void Renderer::Impl::orderTiles(int threads, int tileCount, std::size_t visibleObjects) {
    std::vector<int>& order = tileOrder;
    order.resize(std::size_t(tileCount));
    const int shares = std::min(threads, tileCount), batchCount = int(batches.size());
    // Only for frames of few objects, where the geometry stage's per-object cost is what the
    // crossing records inflate. Measured interleaved on 2 threads with the cores 500 ns apart:
    // the 50- and 100-object study scenes and grid50 4-15 % faster, the 200-object ones 2-4 %
    // and the 500-object ones 1-5 % slower (there the tile stage, not the geometry, sets the
    // frame, and dealing by writer makes its shares less even; not established further).
    constexpr std::size_t kFewObjects = 100;
    if (shares <= 1 || std::min(threads, batchCount) <= 1 || visibleObjects > kFewObjects) {
        for (int t = 0; t < tileCount; ++t) order[std::size_t(t)] = t;
        return;
    }
    std::vector<int>& owner = tileOwner;
    std::vector<int>& start = ownerStart;
    owner.resize(std::size_t(tileCount));
    start.assign(std::size_t(shares) + 1, 0);
    int batchOwner[kMaxBatches];  // the thread that set each batch up
    for (int b = 0; b < batchCount; ++b) batchOwner[b] = std::min(WorkerPool::shareOf(b, threads, batchCount), shares - 1);
    std::size_t weight[kMaxThreads];
    for (int t = 0; t < tileCount; ++t) {
        std::fill(weight, weight + shares, std::size_t(0));
        for (int b = 0; b < batchCount; ++b) weight[batchOwner[b]] += batches[std::size_t(b)].bin(std::size_t(t)).size();
        int best = WorkerPool::shareOf(t, threads, tileCount);
        for (int k = 0; k < shares; ++k)
            if (weight[k] > weight[best]) best = k;
        owner[std::size_t(t)] = best;
        ++start[std::size_t(best) + 1];
    }
    for (int k = 0; k < shares; ++k) start[std::size_t(k) + 1] += start[std::size_t(k)];
    for (int t = 0; t < tileCount; ++t) order[std::size_t(start[std::size_t(owner[std::size_t(t)])]++)] = t;
}

FrameStats Renderer::render(const Scene& scene, const View& view, Framebuffer& fb) {
    const auto t0 = Clock::now();
    Impl& s = *impl_;
    const RenderSettings& rs = scene.render;
    FrameStats stats;
    // More threads than tiles or cores only adds switching; kMaxThreads bounds a runaway setting.
    const int hardware = std::max(1, int(std::thread::hardware_concurrency()));
    stats.threads = std::min(rs.threads > 0 ? rs.threads : hardware, kMaxThreads);
    if (s.meshes.size() > 64) s.meshes.clear();  // "auto" tessellation changes with the view

    FrameConstants fc;
    fc.width = view.width;
    fc.height = view.height;
    if (fb.width != fc.width || fb.height != fc.height) fb.resize(fc.width, fc.height);
    const std::size_t pixels = std::size_t(fc.width) * fc.height;
    if (rs.debug == DebugView::Overdraw) fb.overdraw.assign(pixels, 0);
    else fb.overdraw.clear();
    if (rs.debug == DebugView::Uv) fb.uv.assign(pixels, glm::vec2(0));
    else fb.uv.clear();
    s.triangleId.resize(pixels);

    fc.tilesX = (fc.width + kTileSize - 1) / kTileSize;
    const int tilesY = (fc.height + kTileSize - 1) / kTileSize;
    const int tileCount = fc.tilesX * tilesY;
    fc.clipFromWorld = clipFromWorld(view.camera, fc.width, fc.height);
    fc.light = {scene.light.position, scene.light.color * scene.light.intensity, scene.light.ambient,
                view.camera.position};
    fc.settings = &rs;

    s.prepareObjects(scene, view, fc, stats);

    // Contiguous object ranges of roughly equal triangle counts, one batch each.
    std::vector<std::size_t>& visible = s.visible;
    visible.clear();
    std::size_t work = 0;
    for (std::size_t i = 0; i < s.preps.size(); ++i)
        if (s.preps[i].visible) visible.push_back(i), work += s.preps[i].mesh->triangleCount();
    const int batchCount = std::clamp(std::min(int(visible.size()), 2 * stats.threads), 1, kMaxBatches);
    std::vector<std::size_t>& batchStart = s.batchStart;
    batchStart.assign(std::size_t(batchCount) + 1, visible.size());
    batchStart[0] = 0;
    {
        std::size_t acc = 0;
        int b = 1;
        for (std::size_t k = 0; k < visible.size() && b < batchCount; ++k) {
            acc += s.preps[visible[k]].mesh->triangleCount();
            if (acc * std::size_t(batchCount) >= work * std::size_t(b)) batchStart[std::size_t(b++)] = k + 1;
        }
        for (; b < batchCount; ++b) batchStart[std::size_t(b)] = visible.size();
    }
    s.batches.resize(std::size_t(batchCount));
    s.pool.parallelFor(stats.threads, batchCount, [&](int b) {
        Batch& batch = s.batches[std::size_t(b)];
        batch.reset(std::size_t(tileCount));
        for (std::size_t k = batchStart[std::size_t(b)]; k < batchStart[std::size_t(b) + 1]; ++k) {
            const std::size_t i = visible[k];
            batch.drawObject(fc, scene.objects[i], s.preps[i], s.states[s.preps[i].state]);
        }
        batch.finishBins();
    });
    for (const Batch& b : s.batches) stats.trianglesDrawn += b.triangles.size();
    s.orderTiles(stats.threads, tileCount, visible.size());
    stats.geometryMs = msSince(t0);

    const auto tileRect = [&](int tile, int r[4]) {
        r[0] = (tile % fc.tilesX) * kTileSize;
        r[1] = (tile / fc.tilesX) * kTileSize;
        r[2] = std::min(r[0] + kTileSize, fc.width);
        r[3] = std::min(r[1] + kTileSize, fc.height);
    };

    // Far depth and no triangle over a tile about to be rasterized (through the cache: the
    // rasterizer reads them next).
    const auto clearTile = [&](const int r[4]) {
        for (int y = r[1]; y < r[3]; ++y) {
            const std::size_t row = std::size_t(y) * fc.width;
            std::fill(fb.depth.begin() + row + r[0], fb.depth.begin() + row + r[2], std::numeric_limits<float>::infinity());
            std::fill(s.triangleId.begin() + row + r[0], s.triangleId.begin() + row + r[2], kNoTriangle);
        }
    };
    const auto rasterTile = [&](int tile) {
        int r[4];
        tileRect(tile, r);
        clearTile(r);
        const TileTarget target{r[0], r[1], r[2], r[3], fc.width, fb.depth.data(), s.triangleId.data(),
                                fb.overdraw.empty() ? nullptr : fb.overdraw.data()};
        for (std::size_t b = 0; b < s.batches.size(); ++b) {
            const Batch& batch = s.batches[b];
            const BinView bin = batch.bin(std::size_t(tile));
            prefetchTriangles(batch, bin);
            rasterizeTile(target, batch.rasterTriangles.data(), bin.data(), bin.size(), triangleIdBase(b));
            prefetchVaryings(batch, bin);
        }
    };

    std::vector<ShadeInputs>& inputs = s.inputs;
    inputs.clear();
    for (const Batch& b : s.batches)
        inputs.push_back({b.screen.data(), b.varyings.data(), b.triangles.data(), b.texcoords.data(), b.flats.data(),
                          s.states.data(), fc.light, rs.filter, std::max(1, rs.span)});
    // Debug views draw on black; the depth view stretches the frame's own depth range.
    const glm::vec3 bg = rs.debug == DebugView::None ? rs.background : glm::vec3(0);
    std::vector<std::size_t>& shadedPerTile = s.shadedPerTile;
    shadedPerTile.assign(std::size_t(tileCount), 0);
    const auto shadeOneTile = [&](int tile, const DebugViewFrame* debugView) {
        int r[4];
        tileRect(tile, r);
        const ShadeTarget target{r[0], r[1], r[2], r[3], fc.width, s.triangleId.data(), fb.color.data(),
                                 fb.objectId.data(), fb.uv.empty() ? nullptr : fb.uv.data(), packColor(bg)};
        shadedPerTile[std::size_t(tile)] = shadeTile(inputs.data(), kBatchShift, s.kernels.data(), target);
        if (debugView) applyDebugView(*debugView, r[0], r[1], r[2], r[3], s.triangleId.data(), fb);
    };

    const auto t1 = Clock::now();
    if (rs.debug == DebugView::None || rs.debug == DebugView::Normals) {
        // A tile's shading reads only that tile's depth and ids: rasterize and shade it in one go,
        // while they are in this core's cache, with one barrier for both stages. The stage times
        // split the wall time in proportion to the time the workers spent in each.
        std::atomic<std::int64_t> rasterNs{0}, shadeNs{0};
        const std::uint32_t background = packColor(bg);  // never 0: its alpha is 255
        if (fb.clearTiles.size() != std::size_t(tileCount)) fb.clearTiles.assign(std::size_t(tileCount), 0);
        // A tile no bin reaches needs only its depth cleared and the background: no ids written
        // or scanned (most of a sparse frame's tiles).
        const auto emptyTile = [&](int tile) {
            for (const Batch& b : s.batches)
                if (!b.bin(std::size_t(tile)).empty()) return false;
            return true;
        };
        s.pool.parallelFor(stats.threads, tileCount, [&](int slot) {
            const int tile = s.tileOrder[std::size_t(slot)];
            const auto a = Clock::now();
            const bool empty = emptyTile(tile);
            if (!empty) rasterTile(tile);
            const auto b = Clock::now();
            std::uint32_t& held = fb.clearTiles[std::size_t(tile)];
            if (empty) {
                if (held != background) {
                    int r[4];
                    tileRect(tile, r);
                    clearEmptyTile({r[0], r[1], r[2], r[3], fc.width, s.triangleId.data(), fb.color.data(),
                                    fb.objectId.data(), nullptr, background},
                                   fb.depth.data());
                    held = background;
                }
            } else {
                shadeOneTile(tile, nullptr);
                held = 0;
            }
            const auto c = Clock::now();
            rasterNs += std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
            shadeNs += std::chrono::duration_cast<std::chrono::nanoseconds>(c - b).count();
        });
        const double both = msSince(t1), busy = double(rasterNs.load() + shadeNs.load());
        stats.rasterMs = busy > 0 ? both * double(rasterNs.load()) / busy : 0;
        stats.shadeMs = both - stats.rasterMs;
    } else {
        // The depth and overdraw views colour by frame-wide ranges: the whole frame's depth first.
        s.pool.parallelFor(stats.threads, tileCount, rasterTile);
        stats.rasterMs = msSince(t1);
        const auto t2 = Clock::now();
        const DebugViewFrame debugView = prepareDebugView(rs.debug, view.camera, fb);
        s.pool.parallelFor(stats.threads, tileCount, [&](int tile) { shadeOneTile(tile, &debugView); });
        stats.shadeMs = msSince(t2);
        fb.invalidateTiles();  // every tile recoloured
    }
    for (std::size_t n : shadedPerTile) stats.pixelsShaded += n;
    stats.totalMs = msSince(t0);
    return stats;
}

}  // namespace texview
