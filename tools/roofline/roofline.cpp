// texview's roofline (issue 25 §4, docs/performance.md "Roofline"): what this machine allows for
// each kind of work a frame does, measured by micro-benchmarks, beside what the engine's stages
// cost per unit of that work on the study scenes. One thread throughout (the bounds and the
// stages both scale with cores), medians of repeated runs.
//   build/tools/roofline/roofline [frames] [scene ...]
// With no scenes: default.json, the 500 textured cubes and spheres, the receding checker plane
// (checker-plane.json: the filtered solid texture), and default.json and the spheres at msaa 4 and 8.
#include "roofline_kernels.h"

#include <texview/framebuffer.h>
#include <texview/mesh.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

template <class F>
double medianNs(int reps, F&& f) {
    std::vector<double> t;
    for (int r = 0; r < reps; ++r) {
        const auto a = Clock::now();
        f();
        t.push_back(std::chrono::duration<double, std::nano>(Clock::now() - a).count());
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

struct Bounds {
    double clearNsPx, clearGBs, resolve4NsPx, resolve8NsPx, bilinearNs, bilinearL1Ns, vertexNs, peakGflops;
};

Bounds measureBounds() {
    Bounds b{};
    constexpr std::size_t kPixels = 1280 * 720;
    std::vector<float> depth(kPixels);
    std::vector<std::uint32_t> ids(kPixels), color(kPixels);
    b.clearNsPx = medianNs(31, [&] { roofline::storeLoop(depth.data(), ids.data(), color.data(), kPixels); }) / kPixels;
    b.clearGBs = 12.0 / b.clearNsPx;

    // A tile's samples (64 x 64 pixels) resolved again and again: the engine resolves one tile's
    // buffers, which stay in cache, into the frame.
    constexpr std::size_t kTile = 64 * 64;
    std::vector<float> sdepth(kTile * 8, 1.0f);
    std::vector<std::uint32_t> sids(kTile * 8, 7u);
    for (std::size_t i = 0; i < kTile * 8; i += 97) sids[i] = 9u;  // a few edge pixels
    std::size_t sink = 0;
    for (int s : {4, 8}) {
        const double ns = medianNs(31, [&] {
            for (std::size_t t = 0; t < kPixels / kTile; ++t)
                sink += roofline::resolveLoop(sdepth.data(), sids.data(), depth.data() + t * kTile, ids.data() + t * kTile, kTile, s);
        }) / kPixels;
        (s == 4 ? b.resolve4NsPx : b.resolve8NsPx) = ns;
    }

    // Bilinear lookups walking a 1024^2 RGBA8 texture (4 MiB, the size of a mip chain's top
    // levels) along rows at a texel a pixel, as a magnified-to-1:1 texture is read, and the same
    // count within one 32 x 32 corner (L1-resident).
    constexpr int kSize = 1024;
    std::vector<std::uint32_t> tex(std::size_t(kSize) * kSize);
    std::mt19937 rng(5);
    for (auto& t : tex) t = rng();
    constexpr std::size_t kLookups = 1 << 16;  // 64 rows: short runs, so that the median is an unpreempted one
    std::vector<float> u(kLookups), v(kLookups), ul(kLookups), vl(kLookups);
    for (std::size_t i = 0; i < kLookups; ++i) {
        u[i] = float(i % kSize) + 0.3f;
        v[i] = float(i / kSize) + 0.6f;
        ul[i] = float(i % 32) + 0.3f;
        vl[i] = float((i / 32) % 32) + 0.6f;
    }
    float fsink = 0;
    b.bilinearNs = medianNs(63, [&] { fsink += roofline::gatherLoop(tex.data(), kSize, u.data(), v.data(), kLookups); }) / kLookups;
    b.bilinearL1Ns = medianNs(63, [&] { fsink += roofline::gatherLoop(tex.data(), kSize, ul.data(), vl.data(), kLookups); }) / kLookups;

    // Vertex math: 256 k vertices (a sphere500 frame's 240 k) from three arrays to seven.
    constexpr std::size_t kVerts = 1 << 18;
    std::vector<float> px(kVerts, 0.5f), py(kVerts, 0.25f), pz(kVerts, -2.0f), out(kVerts * 7);
    const float m[16] = {1.2f, 0, 0, 0.1f, 0, 2.1f, 0, 0.2f, 0, 0, -1.0f, -0.2f, 0, 0, -1.0f, 0};
    b.vertexNs = medianNs(31, [&] { roofline::vertexLoop(m, px.data(), py.data(), pz.data(), out.data(), kVerts); }) / kVerts;

    constexpr std::size_t kIter = 200000;
    int lanes = 0;
    const double ns = medianNs(31, [&] { lanes = roofline::fmaPeak(kIter, &fsink); });
    b.peakGflops = 2.0 * 8 * lanes * double(kIter) / ns;
    if (sink == 1 && fsink == 1.0f) std::puts("");  // keep the results alive
    return b;
}

struct StageCost {
    std::string label;
    double totalMs, geometryMs, rasterMs, shadeMs;
    std::size_t trianglesIn, trianglesDrawn, pixels, vertices;
    int msaa;
};

// The vertices the frame transforms and lights: each primitive object's mesh at the tessellation
// the frame drew it with (models are left out: their vertex count is the file's, not a shape's).
std::size_t frameVertices(const texview::Scene& scene, const texview::Renderer& renderer) {
    std::map<std::pair<int, texview::Tessellation>, std::size_t> counts;
    std::size_t n = 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const texview::Object& o = scene.objects[i];
        if (o.shape == texview::Shape::Mesh) continue;
        const texview::Tessellation t = renderer.tessellationUsed(i);
        const auto key = std::make_pair(int(o.shape), t);
        auto it = counts.find(key);
        if (it == counts.end()) it = counts.emplace(key, texview::buildMesh(o.shape, t.segments, t.rows).positions.size()).first;
        n += it->second;
    }
    return n;
}

bool measureScene(const std::string& path, const std::vector<std::string>& overrides, int frames, StageCost& out) {
    std::vector<std::string> all = overrides;
    all.push_back("render.threads=1");
    auto scene = texview::loadScene(path, all);
    if (!scene) {
        std::fprintf(stderr, "roofline: %s\n", scene.error().c_str());
        return false;
    }
    texview::Renderer renderer;
    texview::Framebuffer fb;
    for (int i = 0; i < 3; ++i) renderer.render(*scene, fb);
    std::vector<texview::FrameStats> stats;
    for (int i = 0; i < frames; ++i) stats.push_back(renderer.render(*scene, fb));
    const auto median = [&](double texview::FrameStats::*field) {
        std::vector<double> v;
        for (const auto& s : stats) v.push_back(s.*field);
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    out.totalMs = median(&texview::FrameStats::totalMs);
    out.geometryMs = median(&texview::FrameStats::geometryMs);
    out.rasterMs = median(&texview::FrameStats::rasterMs);
    out.shadeMs = median(&texview::FrameStats::shadeMs);
    out.trianglesIn = stats.back().trianglesIn;
    out.trianglesDrawn = stats.back().trianglesDrawn;
    out.pixels = stats.back().pixelsShaded;
    out.vertices = frameVertices(*scene, renderer);
    out.msaa = scene->render.msaa;
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    int frames = 15;
    std::vector<std::pair<std::string, std::vector<std::string>>> scenes;
    for (int i = 1; i < argc; ++i) {
        if (i == 1 && std::atoi(argv[i]) > 0) frames = std::atoi(argv[i]);
        else scenes.push_back({argv[i], {}});
    }
    if (scenes.empty()) {
        const std::string d = "assets/scenes/default.json", c = "assets/scenes/study/cube500-textured.json",
                          s = "assets/scenes/study/sphere500-textured.json";
        const std::string g = "assets/scenes/checker-plane.json";
        scenes = {{d, {}}, {c, {}}, {s, {}}, {g, {}}, {d, {"render.msaa=4"}}, {d, {"render.msaa=8"}},
                  {s, {"render.msaa=4"}}, {s, {"render.msaa=8"}}};
    }

    const Bounds b = measureBounds();
    std::printf("Bounds (one thread, %s kernels):\n\n", roofline::targetName());
    std::printf("| work | micro-benchmark | bound |\n|---|---|--:|\n");
    std::printf("| clear (depth, id, colour: 12 B a pixel) | store loop over a 1280x720 frame | %.3f ns/pixel (%.1f GB/s) |\n", b.clearNsPx, b.clearGBs);
    std::printf("| msaa resolve, 4 samples | compare ids, copy sample 0, of a cache-resident tile | %.3f ns/pixel |\n", b.resolve4NsPx);
    std::printf("| msaa resolve, 8 samples | the same | %.3f ns/pixel |\n", b.resolve8NsPx);
    std::printf("| texel fetch | 4-texel gather + bilinear weights, RGBA8 1024^2, along rows | %.3f ns/lookup |\n", b.bilinearNs);
    std::printf("| texel fetch, L1 | the same within 32x32 texels | %.3f ns/lookup |\n", b.bilinearL1Ns);
    std::printf("| vertex math | 4x4 position + 3x3 normal, streamed (28 FMA/mul) | %.3f ns/vertex |\n", b.vertexNs);
    std::printf("| FMA peak | 8 independent vector FMA chains | %.1f GFLOP/s |\n\n", b.peakGflops);

    std::printf("Stages (one thread, median of %d frames after 3; a sample is a shaded pixel times msaa):\n\n", frames);
    std::printf("| scene | msaa | frame ms | geometry ns/vertex | geometry ns/triangle set up | raster ns/sample "
                "| shade ns/pixel | geometry / vertex bound | raster / clear bound | shade / bilinear bound "
                "|\n|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n");
    for (const auto& [path, overrides] : scenes) {
        StageCost c;
        if (!measureScene(path, overrides, frames, c)) return 2;
        const double px = double(std::max<std::size_t>(c.pixels, 1));
        const double samplesNs = c.rasterMs * 1e6 / (px * c.msaa), shadePx = c.shadeMs * 1e6 / px;
        const double perVertex = c.geometryMs * 1e6 / double(std::max<std::size_t>(c.vertices, 1));
        const double perTriangle = c.geometryMs * 1e6 / double(std::max<std::size_t>(c.trianglesDrawn, 1));
        std::string name = path.substr(path.find_last_of('/') + 1);
        std::printf("| %s | %d | %.2f | %.1f (%zu vertices) | %.1f (%zu in, %zu drawn) | %.2f (%zu pixels) | %.2f | %.0fx | %.0fx "
                    "| %.1fx |\n",
                    name.c_str(), c.msaa, c.totalMs, perVertex, c.vertices, perTriangle, c.trianglesIn, c.trianglesDrawn,
                    samplesNs, c.pixels, shadePx, perVertex / b.vertexNs, samplesNs / b.clearNsPx, shadePx / b.bilinearNs);
    }
    return 0;
}
