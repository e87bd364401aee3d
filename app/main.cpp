// texview: the viewer (default), `render` (one frame to PNG), `bench` (timed frames, one JSON line),
// `study` (the coursework's §4 experiment) and `gen-textures` (the texture library generator).
#include "glbench.h"
#include "viewer.h"

#include <texview/camera_path.h>
#include <texview/image.h>
#include <texview/renderer.h>
#include <texview/scene.h>
#include <texview/study.h>
#include <texview/texgen.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <string>
#include <vector>

namespace {

using namespace texview;

constexpr int kBadInput = 2;

int fail(const std::string& message) {
    std::fprintf(stderr, "texview: %s\n", message.c_str());
    return kBadInput;
}

std::vector<std::string> sizeOverrides(std::vector<std::string> sets, int width, int height) {
    if (width > 0) sets.push_back("render.width=" + std::to_string(width));
    if (height > 0) sets.push_back("render.height=" + std::to_string(height));
    return sets;
}

// Problems the renderer worked around (a placeholder for a missing texture, a capped
// tessellation): the frame is still produced, but the input was bad, so the exit status is 2.
bool printMessages(Renderer& renderer, const std::string& scenePath) {
    const std::vector<std::string> messages = renderer.takeMessages();
    for (const std::string& m : messages) std::fprintf(stderr, "texview: %s: %s\n", scenePath.c_str(), m.c_str());
    return messages.empty();
}

int runRender(const std::string& scenePath, const std::string& out, int width, int height,
              const std::vector<std::string>& sets) {
    Result<Scene> scene = loadScene(scenePath, sizeOverrides(sets, width, height));
    if (!scene) return fail(scene.error());
    Renderer renderer;
    Framebuffer fb;
    const FrameStats st = renderer.render(*scene, fb);
    const bool clean = printMessages(renderer, scenePath);
    const std::string err = writePng(out, toImage(fb));
    if (!err.empty()) return fail(err);
    // With -o - the PNG is the standard output, so the report goes to stderr.
    std::fprintf(out == "-" ? stderr : stdout, "wrote %s (%dx%d, %.1f ms, %zu triangles drawn)\n",
                 out == "-" ? "standard output" : out.c_str(), fb.width, fb.height, st.totalMs, st.trianglesDrawn);
    return clean ? 0 : kBadInput;
}

using app::median;

struct BenchResult {
    std::vector<double> total, geometry, raster, shade;
    FrameStats last;
    std::vector<std::string> messages;
};

// Three unmeasured frames, then `frames` timed ones. Along a camera path, frame i sits at
// t = i / (frames - 1) of its duration (warm-up frames at t = 0).
BenchResult benchScene(Scene& scene, int frames, const CameraPath* path) {
    Renderer renderer;
    Framebuffer fb;
    const Camera base = scene.camera;
    BenchResult r;
    for (int i = -3; i < frames; ++i) {
        if (path) {
            const double t = frames > 1 ? std::max(0, i) * pathDuration(*path) / (frames - 1) : 0.0;
            scene.camera = cameraAt(*path, t, base);
        }
        const FrameStats st = renderer.render(scene, fb);
        if (i < 0) continue;
        r.total.push_back(st.totalMs);
        r.geometry.push_back(st.geometryMs);
        r.raster.push_back(st.rasterMs);
        r.shade.push_back(st.shadeMs);
        r.last = st;
    }
    r.messages = renderer.takeMessages();
    return r;
}

int runBench(const std::string& scenePath, int frames, int threads, const std::string& pathFile,
             const std::vector<std::string>& sets) {
    std::vector<std::string> all = sets;
    if (threads >= 0) all.push_back("render.threads=" + std::to_string(threads));
    Result<Scene> scene = loadScene(scenePath, all);
    if (!scene) return fail(scene.error());
    std::optional<CameraPath> path;
    if (!pathFile.empty()) {
        Result<CameraPath> p = loadCameraPath(pathFile);
        if (!p) return fail(p.error());
        path = *p;
    }
    const BenchResult r = benchScene(*scene, frames, path ? &*path : nullptr);
    if (!r.messages.empty()) {  // timings of a placeholder frame would mislead
        for (const std::string& m : r.messages) std::fprintf(stderr, "texview: %s: %s\n", scenePath.c_str(), m.c_str());
        return kBadInput;
    }
    const auto [mn, mx] = std::minmax_element(r.total.begin(), r.total.end());
    const double mean = std::accumulate(r.total.begin(), r.total.end(), 0.0) / double(r.total.size());
    std::printf("{\"scene\": \"%s\", \"frames\": %d, \"median_ms\": %.3f, \"min_ms\": %.3f, \"max_ms\": %.3f, "
                "\"mean_ms\": %.3f, \"geometry_ms\": %.3f, \"raster_ms\": %.3f, \"shade_ms\": %.3f, "
                "\"triangles_in\": %zu, \"triangles_drawn\": %zu, \"pixels_shaded\": %zu, \"threads\": %d, "
                "\"width\": %d, \"height\": %d}\n",
                scenePath.c_str(), frames, median(r.total), *mn, *mx, mean, median(r.geometry), median(r.raster),
                median(r.shade), r.last.trianglesIn, r.last.trianglesDrawn, r.last.pixelsShaded, r.last.threads,
                scene->render.width, scene->render.height);
    return 0;
}

// The coursework's §4 experiment: every shape at 50..500 objects, with and without texture.
// Prints a table (and CSV to `csvPath`), plus a least-squares line per series and its R^2, the
// test of the coursework's finding that time grows linearly with object count.
// With `gl`, every scene is drawn by OpenGL instead (one context for the whole study); the stage
// columns are then 0, as GL does not report them.
int runStudy(int frames, int threads, const std::string& csvPath, const std::vector<int>& counts, bool gl) {
    std::unique_ptr<app::GlBench> glBench;
    if (gl) {
        app::setLlvmpipeThreads(threads);
        std::string error;
        if (!(glBench = app::GlBench::create(error))) return fail(error);
        std::printf("renderer: %s, LP_NUM_THREADS %s\n", glBench->renderer().c_str(), app::llvmpipeThreadsJson().c_str());
    }
    std::FILE* csv = nullptr;
    if (!csvPath.empty() && !(csv = std::fopen(csvPath.c_str(), "w"))) return fail(csvPath + ": cannot write");
    if (csv) std::fprintf(csv, "shape,count,textured,median_ms,geometry_ms,raster_ms,shade_ms,triangles_in,triangles_drawn,pixels_shaded,threads\n");
    std::printf("%-9s %6s %9s %10s %9s %9s %9s %12s %10s\n", "shape", "count", "textured", "median_ms", "geom_ms",
                "raster_ms", "shade_ms", "tris_drawn", "pixels");
    for (Shape shape : {Shape::Cube, Shape::Cylinder, Shape::Sphere})
        for (bool textured : {false, true}) {
            std::vector<double> xs, ys;
            for (int count : counts) {
                Scene scene = makeStudyScene(shape, count, textured);
                scene.render.threads = threads;
                scene.sourceDir = "";
                BenchResult r;
                if (glBench) {
                    Result<app::GlFrameTimes> g = glBench->bench(scene, frames, nullptr, nullptr);
                    for (const std::string& m : glBench->takeMessages()) std::fprintf(stderr, "texview: warning: %s\n", m.c_str());
                    if (!g) return fail(g.error());
                    r.messages = g->inputErrors;
                    r.total = g->frameMs;
                    r.geometry = r.raster = r.shade = std::vector<double>(r.total.size(), 0.0);
                    r.last.trianglesIn = g->trianglesIn;
                    r.last.threads = app::llvmpipeThreads();
                } else {
                    r = benchScene(scene, frames, nullptr);
                }
                if (!r.messages.empty()) {  // a placeholder frame's timings would mislead
                    for (const std::string& m : r.messages) std::fprintf(stderr, "texview: study: %s\n", m.c_str());
                    return kBadInput;
                }
                const double ms = median(r.total);
                xs.push_back(count);
                ys.push_back(ms);
                std::printf("%-9s %6d %9s %10.2f %9.2f %9.2f %9.2f %12zu %10zu\n", toString(shape), count,
                            textured ? "yes" : "no", ms, median(r.geometry), median(r.raster), median(r.shade),
                            r.last.trianglesDrawn, r.last.pixelsShaded);
                if (csv)
                    std::fprintf(csv, "%s,%d,%d,%.3f,%.3f,%.3f,%.3f,%zu,%zu,%zu,%d\n", toString(shape), count, int(textured),
                                 ms, median(r.geometry), median(r.raster), median(r.shade), r.last.trianglesIn,
                                 r.last.trianglesDrawn, r.last.pixelsShaded, r.last.threads);
            }
            // Least squares y = a + b x.
            const double n = double(xs.size());
            const double mx = std::accumulate(xs.begin(), xs.end(), 0.0) / n, my = std::accumulate(ys.begin(), ys.end(), 0.0) / n;
            double sxy = 0, sxx = 0, syy = 0;
            for (std::size_t i = 0; i < xs.size(); ++i) {
                sxy += (xs[i] - mx) * (ys[i] - my);
                sxx += (xs[i] - mx) * (xs[i] - mx);
                syy += (ys[i] - my) * (ys[i] - my);
            }
            const double b = sxx > 0 ? sxy / sxx : 0, r2 = sxx > 0 && syy > 0 ? sxy * sxy / (sxx * syy) : 1;
            std::printf("%-9s %6s %9s  fit: %.3f ms + %.4f ms/object, R^2 = %.4f\n", toString(shape), "", textured ? "yes" : "no",
                        my - b * mx, b, r2);
        }
    if (csv) std::fclose(csv);
    return 0;
}

int runGenTextures(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    for (const NamedImage& ni : generateTextureLibrary()) {
        const std::string path = (std::filesystem::path(dir) / ni.name).string();
        const std::string err = writePng(path, ni.image);
        if (!err.empty()) return fail(err);
        std::printf("wrote %s (%dx%d)\n", path.c_str(), ni.image.width, ni.image.height);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"texview: a real-time CPU renderer for texture mapping"};
    app.require_subcommand(0, 1);

    app::ViewerOptions viewer;
    int viewerWidth = 0, viewerHeight = 0;
    app.add_option("scene", viewer.scenePath, "Scene file to open (default: the built-in default scene)");
    app.add_option("--width", viewerWidth, "Window width")->check(CLI::Range(1, 16384));
    app.add_option("--height", viewerHeight, "Window height")->check(CLI::Range(1, 16384));
    app.add_option("--frames", viewer.frames, "Exit after N frames")->check(CLI::NonNegativeNumber);
    app.add_option("--screenshot", viewer.screenshotPath, "Write the last frame to this PNG");
    app.add_flag("--hide-ui", viewer.hideUi, "Leave the UI out of the screenshot");
    app.add_option("--play", viewer.playPath, "Fly this recorded camera path");
    app.add_option("--stats", viewer.statsPath, "Write per-frame engine/present milliseconds as CSV");

    std::string scene, out, pathFile, dir = "assets/textures";
    int width = 0, height = 0, frames = 30, threads = -1;
    std::vector<std::string> sets;

    CLI::App* render = app.add_subcommand("render", "Render one frame to a PNG");
    render->add_option("scene", scene, "Scene file")->required();
    render->add_option("-o,--output", out, "Output PNG")->required();
    render->add_option("--width", width, "Override render.width")->check(CLI::Range(1, 16384));
    render->add_option("--height", height, "Override render.height")->check(CLI::Range(1, 16384));
    render->add_option("--set", sets, "Override a scene field: PATH=VALUE (e.g. render.shading=phong)");

    CLI::App* bench = app.add_subcommand("bench", "Time N frames and print one JSON line");
    bench->add_option("scene", scene, "Scene file")->required();
    bench->add_option("--frames", frames, "Measured frames (after 3 unmeasured)")->check(CLI::Range(1, 100000));
    bench->add_option("--threads", threads, "Render threads (0 = all)")->check(CLI::NonNegativeNumber);
    bench->add_option("--path", pathFile, "Fly this camera path during the timed frames");
    bench->add_option("--width", width, "Override render.width")->check(CLI::Range(1, 16384));
    bench->add_option("--height", height, "Override render.height")->check(CLI::Range(1, 16384));
    bench->add_option("--set", sets, "Override a scene field: PATH=VALUE");
    bool gl = false;
    CLI::Option* glFlag = bench->add_flag("--gl", gl, "Draw with OpenGL 3.3 core (llvmpipe; --threads sets LP_NUM_THREADS)");
    bench->add_option("-o,--output", out, "With --gl: write the last frame to this PNG")->needs(glFlag);

    CLI::App* gen = app.add_subcommand("gen-textures", "Write the generated texture library");
    gen->add_option("dir", dir, "Output folder (default assets/textures)");

    std::string csvPath;
    std::vector<int> counts{50, 100, 200, 500};
    int studyFrames = 10;
    CLI::App* study = app.add_subcommand("study", "Run the coursework's object-count study (SPEC §7)");
    study->add_option("--frames", studyFrames, "Measured frames per scene")->check(CLI::Range(1, 1000));
    study->add_option("--threads", threads, "Render threads (0 = all)")->check(CLI::NonNegativeNumber);
    study->add_option("--counts", counts, "Object counts (default 50 100 200 500)")->check(CLI::Range(1, 100000));
    study->add_option("--csv", csvPath, "Also write the table as CSV");
    study->add_flag("--gl", gl, "Draw with OpenGL 3.3 core (llvmpipe; --threads sets LP_NUM_THREADS)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::string what = e.what();
        return fail(what + " (run texview --help)");
    }

    // Out of memory, or a thread that cannot start: one line and status 2, never an abort.
    try {
        if (*render) return runRender(scene, out, width, height, sets);
        if (*bench && gl) return app::runGlBench(scene, frames, threads, pathFile, sizeOverrides(sets, width, height), out);
        if (*bench) return runBench(scene, frames, threads, pathFile, sizeOverrides(sets, width, height));
        if (*gen) return runGenTextures(dir);
        if (*study) return runStudy(studyFrames, std::max(0, threads), csvPath, counts, gl);
        if (viewerWidth > 0) viewer.width = viewerWidth;
        if (viewerHeight > 0) viewer.height = viewerHeight;
        return app::runViewer(viewer);
    } catch (const std::exception& e) {
        return fail(std::string("cannot finish: ") + e.what());
    }
}
