#include "cpu_bench.h"
#include "stats.h"

#include <texview/model_import.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <optional>

namespace texview::app {

int benchFail(const std::string& message, int status) {
    std::fprintf(stderr, "texview: %s\n", message.c_str());
    return status;
}

BenchResult benchScene(Scene& scene, int frames, const CameraPath* path) {
    Renderer renderer;
    Framebuffer fb;
    return benchScene(scene, frames, path, renderer, fb, 3);
}

BenchResult benchScene(Scene& scene, int frames, const CameraPath* path, Renderer& renderer, Framebuffer& fb,
                       int warmup) {
    const Camera base = scene.camera;
    BenchResult r;
    for (int i = -warmup; i < frames; ++i) {
        if (path) {
            const double t = frames > 1 ? std::max(0, i) * pathDuration(*path) / (frames - 1) : 0.0;
            scene.camera = cameraAt(*path, t, base);
        }
        const FrameStats st = renderer.render(scene, fb);
        if (st.shadowMapRendered) r.shadowMapMs = st.shadowMs;
        if (i < 0) continue;
        r.total.push_back(st.totalMs);
        r.geometry.push_back(st.geometryMs);
        r.raster.push_back(st.rasterMs);
        r.shade.push_back(st.shadeMs);
        r.last = st;
    }
    r.messages = renderer.takeMessages();
    r.shadowResolution = renderer.shadowMapResolution();
    return r;
}

int runBench(const std::string& scenePath, int frames, int threads, const std::string& pathFile,
             const std::vector<std::string>& sets) {
    std::vector<std::string> all = sets;
    if (threads >= 0) all.push_back("render.threads=" + std::to_string(threads));
    // The scene's loading is timed too: a mesh's file is read and its levels made here.
    const auto loadStart = std::chrono::steady_clock::now();
    Result<Scene> scene = openSceneOrModel(scenePath, all);
    const double loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - loadStart).count();
    if (!scene) return benchFail(scene.error());
    std::optional<CameraPath> path;
    if (!pathFile.empty()) {
        Result<CameraPath> p = loadCameraPath(pathFile);
        if (!p) return benchFail(p.error());
        path = *p;
    }
    const BenchResult r = benchScene(*scene, frames, path ? &*path : nullptr);
    if (!r.messages.empty()) {  // timings of a placeholder frame would mislead
        for (const std::string& m : r.messages) std::fprintf(stderr, "texview: %s: %s\n", scenePath.c_str(), m.c_str());
        return 2;
    }
    const auto [mn, mx] = std::minmax_element(r.total.begin(), r.total.end());
    const double mean = std::accumulate(r.total.begin(), r.total.end(), 0.0) / double(r.total.size());
    std::printf("{\"scene\": \"%s\", \"frames\": %d, \"median_ms\": %.3f, \"min_ms\": %.3f, \"max_ms\": %.3f, "
                "\"mean_ms\": %.3f, \"geometry_ms\": %.3f, \"raster_ms\": %.3f, \"shade_ms\": %.3f, "
                "\"triangles_in\": %zu, \"triangles_drawn\": %zu, \"pixels_shaded\": %zu, \"threads\": %d, "
                "\"width\": %d, \"height\": %d, \"msaa\": %d, \"load_ms\": %.1f",
                scenePath.c_str(), frames, median(r.total), *mn, *mx, mean, median(r.geometry), median(r.raster),
                median(r.shade), r.last.trianglesIn, r.last.trianglesDrawn, r.last.pixelsShaded, r.last.threads,
                scene->render.width, scene->render.height, scene->render.msaa, loadMs);
    // SPEC §9: the cube map's draw, once (the timed frames reuse it while nothing moves).
    if (scene->light.shadows)
        std::printf(", \"shadow_map_ms\": %.3f, \"shadow_resolution\": %d", r.shadowMapMs, r.shadowResolution);
    std::printf("}\n");
    return 0;
}

}  // namespace texview::app
