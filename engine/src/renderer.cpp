#include <texview/renderer.h>

#include <texview/camera.h>
#include <texview/image.h>
#include <texview/mesh.h>

#include "clip.h"
#include "parallel.h"
#include "pipeline.h"
#include "raster.h"
#include "shade.h"

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>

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

// The coursework's §2.8 rough surface: a fixed random vector per vertex position (not per vertex
// index, so split seam vertices agree), reproducible from the seed.
glm::vec3 vertexRandom(glm::vec3 p, std::uint32_t seed) {
    std::uint32_t bits[3];
    const glm::vec3 q = glm::round(p * 4096.0f) / 4096.0f + 0.0f;
    std::memcpy(bits, &q, sizeof bits);
    glm::vec3 r;
    std::uint32_t h = seed * 0x9E3779B9u + 0x632BE5ABu;
    for (int c = 0; c < 3; ++c) {
        for (std::uint32_t b : bits) {
            h ^= b + 0x9E3779B9u + (h << 6) + (h >> 2);
            h *= 0x85EBCA6Bu;
            h ^= h >> 13;
        }
        r[c] = float(h & 0xffffff) / float(0xffffff) * 2.0f - 1.0f;
        h += std::uint32_t(c + 1) * 0xC2B2AE35u;
    }
    return r;
}

// Per-vertex projected coordinates: keep u continuous across the u = 0/1 seam, and give a pole
// vertex (where the angle is undefined) the mean u of the other two.
void unwrapAngular(glm::vec2 uv[3], const glm::vec3 p[3]) {
    bool pole[3];
    for (int i = 0; i < 3; ++i) pole[i] = p[i].x * p[i].x + p[i].y * p[i].y <= 1e-12f * glm::dot(p[i], p[i]);
    float lo = 2, hi = -1;
    for (int i = 0; i < 3; ++i)
        if (!pole[i]) lo = std::min(lo, uv[i].x), hi = std::max(hi, uv[i].x);
    if (hi - lo > 0.5f)
        for (int i = 0; i < 3; ++i)
            if (!pole[i] && uv[i].x < 0.5f) uv[i].x += 1.0f;
    for (int i = 0; i < 3; ++i) {
        if (!pole[i]) continue;
        float sum = 0;
        int n = 0;
        for (int j = 0; j < 3; ++j)
            if (!pole[j]) sum += uv[j].x, ++n;
        uv[i].x = n ? sum / float(n) : 0.5f;
    }
}


}  // namespace

Image toImage(const Framebuffer& fb) {
    Image img(fb.width, fb.height);
    std::memcpy(img.rgba.data(), fb.color.data(), img.rgba.size());
    return img;
}

// Per-object state fixed before the parallel geometry stage (texture lookups and the mesh cache
// are not thread-safe; everything after this is).
struct ObjectPrep {
    const Mesh* mesh = nullptr;
    glm::mat4 worldFromObj{1.0f};
    float det = 1;
    TexKind kind = TexKind::None;
    std::uint32_t state = 0;
    bool visible = false;
};

struct FrameConstants {
    int width = 0, height = 0, tilesX = 0;
    glm::mat4 clipFromWorld{1.0f};
    LightingContext light{};
    const RenderSettings* settings = nullptr;
};

// The geometry of a contiguous range of objects: its own vertices, triangles and tile bins, so
// ranges run in parallel while the rasterizer still visits triangles in object order.
// A pixel's triangle id packs the batch into its top bits.
constexpr int kBatchShift = 28;
constexpr std::uint32_t kLocalMask = (1u << kBatchShift) - 1;
constexpr int kMaxBatches = 15;  // batch 15 with local id 0x0fffffff is kNoTriangle

struct Batch {
    std::vector<ScreenVertex> screen;
    std::vector<Varyings> varyings;
    std::vector<Triangle> triangles;
    std::vector<RasterTriangle> rasterTriangles;
    std::vector<std::vector<std::uint32_t>> bins;
    // Scratch for one object at a time.
    std::vector<ClipVertex> objectVertices;
    std::vector<unsigned> outcodes;
    std::vector<std::uint32_t> remap;

    void reset(std::size_t tiles) {
        screen.clear();
        varyings.clear();
        triangles.clear();
        rasterTriangles.clear();
        bins.resize(tiles);
        for (auto& b : bins) b.clear();
    }

    std::uint32_t addVertex(const FrameConstants& fc, const ClipVertex& v) {
        const float invW = 1.0f / v.clip.w;
        const glm::vec3 ndc = glm::vec3(v.clip) * invW;
        screen.push_back({(ndc.x * 0.5f + 0.5f) * float(fc.width), (0.5f - ndc.y * 0.5f) * float(fc.height),
                          ndc.z * 0.5f + 0.5f, invW});
        varyings.push_back(v.var);
        return std::uint32_t(screen.size() - 1);
    }

    void emitTriangle(const FrameConstants& fc, std::uint32_t g[3], glm::vec2 uv[3], const LightTerms& flat,
                      std::uint32_t state);
    void drawObject(const FrameConstants& fc, const Object& o, const ObjectPrep& prep, const DrawState& st);
};

void Batch::emitTriangle(const FrameConstants& fc, std::uint32_t g[3], glm::vec2 uv[3], const LightTerms& flat,
                         std::uint32_t state) {
    glm::i64vec2 p[3];
    for (int i = 0; i < 3; ++i) p[i] = toFixed(screen[g[i]].x, screen[g[i]].y);
    const std::int64_t area = orientation(p[0], p[1], p[2]);
    if (area == 0) return;
    if (area < 0) {
        std::swap(g[1], g[2]);
        std::swap(uv[1], uv[2]);
        std::swap(p[1], p[2]);
    }
    RasterTriangle rt;
    const float z[3] = {screen[g[0]].z, screen[g[1]].z, screen[g[2]].z};
    if (!setupRasterTriangle(p, z, fc.width, fc.height, rt)) return;

    // Barycentric gradients from the unsnapped positions that 1/w and the attributes belong to:
    // snapping moves a vertex by up to 1/512 pixel, which a minified texture turns into texels.
    Triangle t;
    const ScreenVertex &s0 = screen[g[0]], &s1 = screen[g[1]], &s2 = screen[g[2]];
    const double x0 = s0.x, y0 = s0.y;
    const double d1x = double(s1.x) - x0, d1y = double(s1.y) - y0;
    const double d2x = double(s2.x) - x0, d2y = double(s2.y) - y0;
    const double det = d1x * d2y - d2x * d1y;
    if (det == 0) return;
    const double invDet = 1.0 / det;
    t.x0 = float(x0);
    t.y0 = float(y0);
    t.l1x = float(d2y * invDet);
    t.l1y = float(-d2x * invDet);
    t.l2x = float(-d1y * invDet);
    t.l2y = float(d1x * invDet);
    for (int i = 0; i < 3; ++i) {
        t.v[i] = g[i];
        t.invW[i] = screen[g[i]].invW;
        t.uv[i] = uv[i];
    }
    t.state = state;
    t.flatDiffuse = flat.diffuse;
    t.flatSpecular = flat.specular;

    const std::uint32_t id = std::uint32_t(triangles.size());
    triangles.push_back(t);
    rasterTriangles.push_back(rt);
    for (int ty = rt.minY / kTileSize; ty <= rt.maxY / kTileSize; ++ty)
        for (int tx = rt.minX / kTileSize; tx <= rt.maxX / kTileSize; ++tx)
            bins[std::size_t(ty) * fc.tilesX + tx].push_back(id);
}

void Batch::drawObject(const FrameConstants& fc, const Object& o, const ObjectPrep& prep, const DrawState& st) {
    const RenderSettings& rs = *fc.settings;
    const Mesh& m = *prep.mesh;
    const glm::mat4& worldFromObj = prep.worldFromObj;
    const glm::vec3 eye = fc.light.eye;
    const TexKind kind = prep.kind;
    const TextureDesc& td = o.texture;
    const bool angular = isAngular(td.projection);
    const bool bumpNoise = o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise;
    const bool bumpRandom = o.bump.amplitude > 0 && o.bump.mode == BumpMode::VertexRandom;

    // Vertex stage: object -> world -> clip, normals through the inverse transpose.
    const glm::mat4 clipFromObject = fc.clipFromWorld * worldFromObj;
    const std::size_t nv = m.positions.size();
    objectVertices.resize(nv);
    outcodes.resize(nv);
    remap.assign(nv, kNoTriangle);
    for (std::size_t i = 0; i < nv; ++i) {
        const glm::vec3 p = m.positions[i];
        glm::vec3 n = m.normals[i];
        if (bumpRandom) n = glm::normalize(n + o.bump.amplitude * vertexRandom(p, o.bump.seed));
        ClipVertex& v = objectVertices[i];
        v.clip = clipFromObject * glm::vec4(p, 1);
        v.var.world = glm::vec3(worldFromObj * glm::vec4(p, 1));
        v.var.normal = glm::normalize(st.normalFromObject * n) * (st.backSide ? -1.0f : 1.0f);
        if (bumpNoise && !st.bumpPerPixel)
            v.var.normal = perturbNormal(v.var.normal, st.normalFromObject * bumpGradient(p, o.bump.frequency),
                                         o.bump.amplitude);
        v.var.object = p;
        v.var.uv = m.uvs[i];
        if (rs.shading == Shading::Gouraud) {
            const LightTerms lt = blinnPhong(fc.light, o.material, v.var.world, v.var.normal);
            v.var.diffuse = lt.diffuse;
            v.var.specular = lt.specular;
        } else {
            v.var.diffuse = v.var.specular = glm::vec3(0);
        }
        outcodes[i] = outcode(v.clip);
    }

    // Primitive stage: cull, per-triangle terms, clip, emit.
    const float outward = prep.det < 0 ? -1.0f : 1.0f;  // a mirroring transform flips the winding
    const std::size_t nt = m.triangleCount();
    for (std::size_t k = 0; k < nt; ++k) {
        const std::uint32_t idx[3] = {m.indices[3 * k], m.indices[3 * k + 1], m.indices[3 * k + 2]};
        const unsigned c0 = outcodes[idx[0]], c1 = outcodes[idx[1]], c2 = outcodes[idx[2]];
        if (c0 & c1 & c2) continue;
        const ClipVertex* cv[3] = {&objectVertices[idx[0]], &objectVertices[idx[1]], &objectVertices[idx[2]]};
        const glm::vec3 w0 = cv[0]->var.world;
        const glm::vec3 face = glm::cross(cv[1]->var.world - w0, cv[2]->var.world - w0) * outward;
        if (m.closed && glm::dot(face, eye - w0) <= 0) continue;

        LightTerms flat{glm::vec3(0), glm::vec3(0)};
        if (rs.shading == Shading::Flat) {
            const glm::vec3 centroid = (w0 + cv[1]->var.world + cv[2]->var.world) / 3.0f;
            glm::vec3 n = glm::normalize(face) * (st.backSide ? -1.0f : 1.0f);
            if (bumpNoise) {
                const glm::vec3 po = (cv[0]->var.object + cv[1]->var.object + cv[2]->var.object) / 3.0f;
                n = perturbNormal(n, st.normalFromObject * bumpGradient(po, o.bump.frequency), o.bump.amplitude);
            }
            flat = blinnPhong(fc.light, o.material, centroid, n);
        }

        glm::vec2 uv[3] = {cv[0]->var.uv, cv[1]->var.uv, cv[2]->var.uv};
        if (kind == TexKind::TriangleUv) {
            if (td.projection != Projection::Uv) {
                const glm::vec3 p[3] = {cv[0]->var.object, cv[1]->var.object, cv[2]->var.object};
                for (int i = 0; i < 3; ++i) uv[i] = projectTexcoord(td.projection, p[i], uv[i]);
                if (angular) unwrapAngular(uv, p);
            }
            for (glm::vec2& c : uv) c = applyScaleOffset(td, c);
        }

        if ((c0 | c1 | c2) == 0) {
            std::uint32_t g[3];
            for (int i = 0; i < 3; ++i) {
                if (remap[idx[i]] == kNoTriangle) remap[idx[i]] = addVertex(fc, *cv[i]);
                g[i] = remap[idx[i]];
            }
            emitTriangle(fc, g, uv, flat, prep.state);
            continue;
        }
        // Crosses a clip plane: clip a copy that carries this triangle's texture coordinates.
        ClipVertex local[3] = {*cv[0], *cv[1], *cv[2]};
        for (int i = 0; i < 3; ++i) local[i].var.uv = uv[i];
        const ClipVertex* in[3] = {&local[0], &local[1], &local[2]};
        ClipVertex poly[kMaxClipVertices];
        const int n = clipTriangle(in, c0 | c1 | c2, poly);
        if (n < 3) continue;
        const std::uint32_t first = std::uint32_t(screen.size());
        for (int i = 0; i < n; ++i) addVertex(fc, poly[i]);
        for (int i = 1; i + 1 < n; ++i) {
            std::uint32_t g[3] = {first, first + std::uint32_t(i), first + std::uint32_t(i + 1)};
            glm::vec2 puv[3] = {poly[0].var.uv, poly[i].var.uv, poly[i + 1].var.uv};
            emitTriangle(fc, g, puv, flat, prep.state);
        }
    }
}

struct Renderer::Impl {
    TextureLibrary textures;
    std::map<std::pair<int, int>, Mesh> meshes;
    WorkerPool pool;
    std::vector<ObjectPrep> preps;
    std::vector<DrawState> states;
    std::vector<ShadeRunFn> kernels;
    std::vector<Batch> batches;
    std::vector<std::uint32_t> triangleId;

    std::vector<std::string> messages;  // besides the texture library's own
    std::set<std::string> reported;      // each message once, not once per frame
    void report(std::string m) {
        if (reported.insert(m).second) messages.push_back(std::move(m));
    }

    // Meshes stay valid for the whole frame: the cache is trimmed only between frames.
    const Mesh& mesh(Shape shape, int segments) {
        const auto key = std::make_pair(int(shape), segments);
        auto it = meshes.find(key);
        if (it == meshes.end()) it = meshes.emplace(key, buildMesh(shape, segments)).first;
        return it->second;
    }

    void prepareObjects(const Scene& scene, const FrameConstants& fc, FrameStats& stats);
};

// Serial part of the geometry stage: tessellation, object culling, textures, kernels.
void Renderer::Impl::prepareObjects(const Scene& scene, const FrameConstants& fc, FrameStats& stats) {
    const RenderSettings& rs = scene.render;
    preps.assign(scene.objects.size(), ObjectPrep{});
    states.clear();
    kernels.clear();
    const Frustum frustum(fc.clipFromWorld);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        ObjectPrep& prep = preps[i];
        int segments = segmentsFor(o, viewOf(scene), scene.render);
        const int cap = maxSegments(o.shape);
        if (segments > cap) {
            report("objects[" + std::to_string(i) + "].segments: " + std::to_string(segments) +
                   " would need more memory than a frame may use; drawing " + std::to_string(cap));
            segments = cap;
        }
        // Loaded even when the object is off screen or degenerate: a missing file is bad input (exit 2).
        const Texture* image = nullptr;
        if (rs.textures && o.texture.type == TextureType::Image) {
            image = &textures.get(o.texture.image, scene.sourceDir);
            for (std::string& m : textures.takeMessages()) report("objects[" + std::to_string(i) + "].texture.image: " + m);
        }
        prep.mesh = &mesh(o.shape, segments);
        stats.trianglesIn += prep.mesh->triangleCount();
        prep.worldFromObj = worldFromObject(o);
        const glm::mat3 linear(prep.worldFromObj);
        prep.det = glm::determinant(linear);
        if (prep.det == 0) continue;
        const glm::vec3 centre(prep.worldFromObj[3]);
        const float scaleBound = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
        if (frustum.outside(centre, boundingRadius(o.shape) * scaleBound)) continue;  // off screen: no work
        prep.visible = true;

        DrawState st;
        st.object = &o;
        st.objectIndex = std::int32_t(i);
        st.normalFromObject = glm::inverseTranspose(linear);
        if (!prep.mesh->closed) st.backSide = glm::dot(st.normalFromObject * glm::vec3(0, 0, 1), fc.light.eye - centre) < 0;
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
        kernels.push_back(rs.debug == DebugView::Normals ? normalsDebugKernel()
                                                         : selectShadeKernel(rs.shading, prep.kind, rs.texcoords));
    }
}

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

TextureLibrary& Renderer::textures() { return impl_->textures; }
std::vector<std::string> Renderer::takeMessages() {
    std::vector<std::string> out = std::move(impl_->messages);
    impl_->messages.clear();
    for (std::string& m : impl_->textures.takeMessages()) out.push_back(std::move(m));
    return out;
}

FrameStats Renderer::render(const Scene& scene, Framebuffer& fb) {
    const auto t0 = Clock::now();
    Impl& s = *impl_;
    const RenderSettings& rs = scene.render;
    FrameStats stats;
    // More threads than tiles or cores only adds switching; kMaxThreads bounds a runaway setting.
    const int hardware = std::max(1, int(std::thread::hardware_concurrency()));
    stats.threads = std::min(rs.threads > 0 ? rs.threads : hardware, kMaxThreads);
    if (s.meshes.size() > 64) s.meshes.clear();  // "auto" tessellation changes with the view

    FrameConstants fc;
    fc.width = rs.width;
    fc.height = rs.height;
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
    fc.clipFromWorld = clipFromWorld(scene.camera, fc.width, fc.height);
    fc.light = {scene.light.position, scene.light.color * scene.light.intensity, scene.light.ambient,
                scene.camera.position};
    fc.settings = &rs;

    s.prepareObjects(scene, fc, stats);

    // Contiguous object ranges of roughly equal triangle counts, one batch each.
    std::vector<std::size_t> visible;
    std::size_t work = 0;
    for (std::size_t i = 0; i < s.preps.size(); ++i)
        if (s.preps[i].visible) visible.push_back(i), work += s.preps[i].mesh->triangleCount();
    const int batchCount = std::clamp(std::min(int(visible.size()), 2 * stats.threads), 1, kMaxBatches);
    std::vector<std::size_t> batchStart(std::size_t(batchCount) + 1, visible.size());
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
    });
    for (const Batch& b : s.batches) stats.trianglesDrawn += b.triangles.size();
    stats.geometryMs = msSince(t0);

    const auto tileRect = [&](int tile, int r[4]) {
        r[0] = (tile % fc.tilesX) * kTileSize;
        r[1] = (tile / fc.tilesX) * kTileSize;
        r[2] = std::min(r[0] + kTileSize, fc.width);
        r[3] = std::min(r[1] + kTileSize, fc.height);
    };

    const auto t1 = Clock::now();
    s.pool.parallelFor(stats.threads, tileCount, [&](int tile) {
        int r[4];
        tileRect(tile, r);
        for (int y = r[1]; y < r[3]; ++y) {
            const std::size_t row = std::size_t(y) * fc.width;
            std::fill(fb.depth.begin() + row + r[0], fb.depth.begin() + row + r[2], std::numeric_limits<float>::infinity());
            std::fill(s.triangleId.begin() + row + r[0], s.triangleId.begin() + row + r[2], kNoTriangle);
        }
        const TileTarget target{r[0], r[1], r[2], r[3], fc.width, fb.depth.data(), s.triangleId.data(),
                                fb.overdraw.empty() ? nullptr : fb.overdraw.data()};
        for (std::size_t b = 0; b < s.batches.size(); ++b) {
            const auto& bin = s.batches[b].bins[std::size_t(tile)];
            rasterizeTile(target, s.batches[b].rasterTriangles.data(), bin.data(), bin.size(),
                          std::uint32_t(b) << kBatchShift);
        }
    });
    stats.rasterMs = msSince(t1);

    const auto t2 = Clock::now();
    std::vector<ShadeInputs> inputs;
    for (const Batch& b : s.batches)
        inputs.push_back({b.screen.data(), b.varyings.data(), b.triangles.data(), s.states.data(), fc.light, rs.filter,
                          std::max(1, rs.span)});
    // Debug views draw on black; the depth view stretches the frame's own depth range.
    const glm::vec3 bg = rs.debug == DebugView::None ? rs.background : glm::vec3(0);
    float depthMin = 1, depthMax = 0;
    if (rs.debug == DebugView::Depth)
        for (float z : fb.depth)
            if (z <= 1) depthMin = std::min(depthMin, z), depthMax = std::max(depthMax, z);
    const auto viewDepth = [&](float window) {
        const float zn = window * 2 - 1;
        return 2 * scene.camera.far * scene.camera.near /
               ((scene.camera.far + scene.camera.near) - zn * (scene.camera.far - scene.camera.near));
    };
    const float nearView = viewDepth(depthMin), viewRange = std::max(1e-6f, viewDepth(depthMax) - nearView);
    std::vector<std::size_t> shadedPerTile(std::size_t(tileCount), 0);
    s.pool.parallelFor(stats.threads, tileCount, [&](int tile) {
        int r[4];
        tileRect(tile, r);
        const ShadeTarget target{r[0], r[1], r[2], r[3], fc.width, s.triangleId.data(), fb.color.data(),
                                 fb.objectId.data(), fb.uv.empty() ? nullptr : fb.uv.data(), packColor(bg)};
        shadedPerTile[std::size_t(tile)] = shadeTile(inputs.data(), kBatchShift, s.kernels.data(), target);
        if (rs.debug == DebugView::None || rs.debug == DebugView::Normals) return;
        for (int y = r[1]; y < r[3]; ++y)
            for (int x = r[0]; x < r[2]; ++x) {
                const std::size_t i = std::size_t(y) * fc.width + x;
                const bool covered = s.triangleId[i] != kNoTriangle;
                switch (rs.debug) {
                case DebugView::Depth:
                    // Linear view depth: white at the nearest visible point, dark grey at the farthest.
                    if (covered) fb.color[i] = packColor(glm::vec3(1 - 0.8f * (viewDepth(fb.depth[i]) - nearView) / viewRange));
                    break;
                case DebugView::Overdraw: fb.color[i] = packColor(glm::vec3(std::min(1.0f, fb.overdraw[i] * 32 / 255.0f))); break;
                case DebugView::Uv:
                    if (covered) {
                        const glm::vec2 f = fb.uv[i] - glm::floor(fb.uv[i]);
                        fb.color[i] = packColor(glm::vec3(f.x, f.y, 0));
                    }
                    break;
                default: break;
                }
            }
    });
    for (std::size_t n : shadedPerTile) stats.pixelsShaded += n;
    stats.shadeMs = msSince(t2);
    stats.totalMs = msSince(t0);
    return stats;
}

}  // namespace texview
