// texview: the viewer (default), `render` (one frame to PNG), `bench` (timed frames, one JSON line),
// `study` (the coursework's §4 experiment) and `gen-textures` (the texture library generator).
#include "bench/accuracy.h"
#include "bench/coursework.h"
#include "bench/gallery.h"
#include "bench/cpu_bench.h"
#include "bench/glbench.h"
#include "bench/machine.h"
#include "bench/study.h"
#include "viewer.h"

#include <texview/camera_path.h>
#include <texview/image.h>
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/scene.h>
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

// --reference: the frame by the analytic ray caster (ground truth), not the rasterizer.
int runReference(const Scene& scene, const std::string& scenePath, const std::string& out) {
    if (scene.render.debug != DebugView::None)
        return fail(scenePath + ": render.debug: the reference draws shaded frames only, got " + toString(scene.render.debug));
    Framebuffer fb;
    std::vector<std::string> messages;
    const ReferenceStats st = renderReference(scene, fb, &messages);
    for (const std::string& m : messages) std::fprintf(stderr, "texview: %s: %s\n", scenePath.c_str(), m.c_str());
    const std::string err = writePng(out, toImage(fb));
    if (!err.empty()) return fail(err);
    std::printf("wrote %s (%dx%d, %.1f ms, reference ray caster, %d threads)\n", out.c_str(), fb.width, fb.height, st.ms,
                st.threads);
    return messages.empty() ? 0 : kBadInput;
}

int runRender(const std::string& scenePath, const std::string& out, int width, int height,
              const std::vector<std::string>& sets, bool reference) {
    Result<Scene> scene = loadScene(scenePath, sizeOverrides(sets, width, height));
    if (!scene) return fail(scene.error());
    if (reference) return runReference(*scene, scenePath, out);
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
    bool reference = false;
    render->add_flag("--reference", reference,
                     "Cast rays against the exact shapes instead (ground truth: exact normals and texcoords, per-pixel SPEC 3)");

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

    CLI::App* probe = app.add_subcommand(
        "probe", "Measure this machine's cores (speed of each, best thread speed-up, round trip between them) as one JSON line");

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
    app::CourseworkOptions coursework;
    study->add_option("--out", coursework.outDir,
                      "Run the full experiment (N = 50..500 step 50, engine and GL interleaved) and write CSV and charts here");
    bool noGl = false, studyNoCharts = false;
    study->add_flag("--no-gl", noGl, "With --out: the engine alone (no display needed)");
    study->add_flag("--no-charts", studyNoCharts, "With --out: CSV and data only (no gnuplot)");
    int studyWidth = 1280, studyHeight = 720;
    study->add_option("--width", studyWidth, "With --out: frame width (default 1280)")->check(CLI::Range(1, 16384));
    study->add_option("--height", studyHeight, "With --out: frame height (default 720)")->check(CLI::Range(1, 16384));

    app::AccuracyOptions accuracy;
    CLI::App* acc = study->add_subcommand("accuracy", "Speed against accuracy: every method on the accuracy scenes, "
                                                      "against the reference ray caster; CSV and Pareto charts");
    acc->add_option("--out", accuracy.outDir, "Folder for accuracy.csv and the charts (default docs/study)");
    acc->add_option("--scene", accuracy.scenes, "Only these scene files (default: assets/scenes/study/accuracy/ and the 500 spheres)");
    acc->add_option("--frames", accuracy.frames, "Measured frames per combination")->check(CLI::Range(1, 1000));
    acc->add_option("--threads", accuracy.threads, "Render threads (default 2; 0 = all)")->check(CLI::NonNegativeNumber);
    acc->add_option("--width", accuracy.width, "Override render.width")->check(CLI::Range(1, 16384));
    acc->add_option("--height", accuracy.height, "Override render.height")->check(CLI::Range(1, 16384));
    acc->add_flag("--quick", accuracy.quick, "A reduced grid (checks the pipeline; its timings mean nothing)");
    std::string galleryOut = "docs/study/gallery";
    int galleryWidth = 640, galleryHeight = 360;
    std::vector<std::string> galleryCases;
    CLI::App* gal = study->add_subcommand("gallery", "Where methods fail: each case's image, difference against the "
                                                     "reference and number (docs/study.md)");
    gal->add_option("--out", galleryOut, "Folder for the images and gallery.csv (default docs/study/gallery)");
    gal->add_option("--case", galleryCases, "Only these cases");
    gal->add_option("--width", galleryWidth, "Frame width (default 640)")->check(CLI::Range(1, 16384));
    gal->add_option("--height", galleryHeight, "Frame height (default 360)")->check(CLI::Range(1, 16384));
    bool noCharts = false;
    acc->add_flag("--no-charts", noCharts, "Write the CSV and data only (no gnuplot)");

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
        if (*render) return runRender(scene, out, width, height, sets, reference);
        if (*bench && gl) return app::runGlBench(scene, frames, threads, pathFile, sizeOverrides(sets, width, height), out);
        if (*bench) return app::runBench(scene, frames, threads, pathFile, sizeOverrides(sets, width, height));
        if (*probe) return app::runProbe();
        if (*gen) return runGenTextures(dir);
        if (*gal) return app::runGallery(galleryOut, galleryCases, galleryWidth, galleryHeight, threads >= 0 ? threads : 2);
        if (*acc) {
            accuracy.charts = !noCharts;
            return app::runAccuracy(accuracy);
        }
        if (*study && !coursework.outDir.empty()) {
            if (study->count("--counts")) coursework.counts = counts;
            coursework.frames = studyFrames;
            coursework.threads = threads >= 0 ? threads : 2;
            coursework.gl = !noGl;
            coursework.charts = !studyNoCharts;
            coursework.width = studyWidth;
            coursework.height = studyHeight;
            return app::runCoursework(coursework);
        }
        if (*study) return app::runStudy(studyFrames, std::max(0, threads), csvPath, counts, gl);
        if (viewerWidth > 0) viewer.width = viewerWidth;
        if (viewerHeight > 0) viewer.height = viewerHeight;
        return app::runViewer(viewer);
    } catch (const std::exception& e) {
        return fail(std::string("cannot finish: ") + e.what());
    }
}
