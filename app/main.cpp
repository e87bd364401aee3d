// texview: the viewer (default), `render` (one frame to PNG), `bench` (timed frames, one JSON line),
// `study` (the coursework's §4 experiment), `gen-textures` and `gen-models` (the texture and model
// library generators).
#include "bench/accuracy.h"
#include "bench/coursework.h"
#include "bench/gallery.h"
#include "bench/cpu_bench.h"
#include "bench/glbench.h"
#include "bench/machine.h"
#include "bench/study.h"
#include "export.h"
#include "outputs.h"
#include "viewer.h"

#include <texview/camera_path.h>
#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/model_import.h>
#include <texview/modelgen.h>
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/scene.h>
#include <texview/texgen.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

namespace {

using namespace texview;

constexpr int kBadInput = 2;

int fail(const std::string& message) {
    std::fprintf(stderr, "texview: %s\n", message.c_str());
    return kBadInput;
}

// A whole number in [lo,hi]: "must be an integer in [0,64], got -1", or "not a number: abc"
// (CLI11's Range said "not in range" for a word and printed DBL_MAX in full).
CLI::Validator intIn(long long lo, long long hi) {
    const std::string range = "[" + std::to_string(lo) + "," + std::to_string(hi) + "]";
    return CLI::Validator(
        [lo, hi, range](std::string& text) -> std::string {
            const std::string shown = oneLine(text.size() > 40 ? text.substr(0, 37) + "..." : text);
            char* end = nullptr;
            errno = 0;
            const double v = std::strtod(text.c_str(), &end);
            if (text.empty() || end != text.c_str() + text.size() || std::isnan(v)) return "not a number: " + shown;
            if (v != std::floor(v) || v < double(lo) || v > double(hi) || errno == ERANGE ||
                text.find_first_of(".eExXpP") != std::string::npos)
                return "must be an integer in " + range + ", got " + shown;
            return "";
        },
        "INT in " + range);
}

// Any number (its range is the command's to check): "not a number: abc", and for '' too, which
// CLI11 would take as the option left out.
CLI::Validator aNumber() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            char* end = nullptr;
            std::strtod(text.c_str(), &end);
            if (text.empty() || end != text.c_str() + text.size())
                return "not a number: " + (text.empty() ? std::string("''") : oneLine(text.substr(0, 40)));
            return "";
        },
        "NUMBER");
}

std::vector<std::string> sizeOverrides(std::vector<std::string> sets, int width, int height) {
    if (width > 0) sets.push_back("render.width=" + std::to_string(width));
    if (height > 0) sets.push_back("render.height=" + std::to_string(height));
    return sets;
}

// Each command keeps its options in one struct: `addX` declares them on the parser and `runX`
// does the work once they are parsed, so main() only registers and dispatches.

// ---- viewer (no subcommand) ----
struct ViewerArgs {
    app::ViewerOptions options;
    int width = 0, height = 0;
};

void addViewerOptions(CLI::App& app, ViewerArgs& a) {
    app.add_option("scene", a.options.scenePath, "Scene file or model (.obj, .ply, .stl, .off, .gltf, .glb, .dae, .3ds, .fbx) to open (default: the built-in default scene)");
    app.add_option("--width", a.width, "Window width")->check(intIn(1, kMaxFrameSide));
    app.add_option("--height", a.height, "Window height")->check(intIn(1, kMaxFrameSide));
    app.add_option("--frames", a.options.frames, "Exit after N frames (N >= 1)")->check(intIn(1, std::numeric_limits<int>::max()));
    app.add_option("--screenshot", a.options.screenshotPath, "Write the last frame to this PNG");
    app.add_flag("--hide-ui", a.options.hideUi, "Leave the UI out of the screenshot");
    app.add_option("--play", a.options.playPath, "Fly this recorded camera path");
    app.add_option("--stats", a.options.statsPath, "Write per-frame engine/present milliseconds as CSV");
}

// The viewer's outputs (--screenshot, --stats) against its inputs and each other, before any
// window opens. A scene that does not load is left for the viewer to report.
std::string viewerOutputProblem(const app::ViewerOptions& o) {
    std::vector<app::InputFile> inputs{{o.scenePath, "the scene file"}};
    if (!o.scenePath.empty())
        if (Result<Scene> scene = openSceneOrModel(o.scenePath)) inputs = app::sceneInputs(*scene, o.scenePath);
    inputs.push_back({o.playPath, "the --play camera path"});
    for (const std::string* out : {&o.screenshotPath, &o.statsPath})
        if (std::string err = app::outputIsInput(*out, inputs); !err.empty()) return err;
    if (!o.screenshotPath.empty() && !o.statsPath.empty() && app::sameFile(o.screenshotPath, o.statsPath))
        return "--stats and --screenshot name the same file (" + oneLine(o.statsPath) + ")";
    if (!o.screenshotPath.empty()) return app::pngOnly(o.screenshotPath, "the viewer");
    return "";
}

int runViewerCommand(ViewerArgs a) {
    if (std::string err = viewerOutputProblem(a.options); !err.empty()) return fail(err);
    if (a.width > 0) a.options.width = a.width;
    if (a.height > 0) a.options.height = a.height;
    return app::runViewer(a.options);
}

// ---- render ----
struct RenderArgs {
    std::string scene, out;
    int width = 0, height = 0, threads = -1;
    std::vector<std::string> sets;
    bool reference = false;
    // A camera path: with --fps the whole path to a video or frame sequence (export.h), with
    // --time the one frame at that time.
    std::string pathFile;
    std::optional<double> fps, timeS;
    std::optional<int> crf;
    std::optional<std::string> split, quality;
    bool resume = false;
    int samples = 0;  // --samples N: the ground truth, N x N rays a pixel (0: one ray)
};

CLI::App* addRenderCommand(CLI::App& app, RenderArgs& a) {
    CLI::App* render = app.add_subcommand("render", "Render one frame to a PNG, or a camera path to a video or frames");
    render->add_option("scene", a.scene, "Scene file, or a model to frame (.obj, .ply, .stl, .gltf, ...)")->required();
    render->add_option("-o,--output", a.out,
                       "Output PNG; with --path --fps a video (.mp4, .mkv: H.264) or frames (a pattern such as frames/%05d.png)")
        ->required();
    render->add_option("--width", a.width, "Override render.width")->check(intIn(1, kMaxFrameSide));
    render->add_option("--height", a.height, "Override render.height")->check(intIn(1, kMaxFrameSide));
    render->add_option("--set", a.sets, "Override a scene field: PATH=VALUE (e.g. render.shading=phong)");
    render->add_option("--threads", a.threads, "Render threads (0 = all; as --set render.threads)")->check(intIn(0, kMaxThreads));
    CLI::Option* referenceFlag = render->add_flag("--reference", a.reference,
                     "Cast rays against the exact shapes instead (ground truth: exact normals and texcoords, per-pixel SPEC 3)");
    render->add_option("--path", a.pathFile, "Camera path (the viewer's path file): with --fps the whole path, with --time one frame");
    render->add_option("--fps", a.fps, "With --path: frames a second; frame k shows the camera at t = k / fps")
        ->check(aNumber());
    render->add_option("--time", a.timeS, "With --path: the one frame at this time in seconds (frame k of an export: k / fps)");
    render->add_option("--quality", a.quality,
                       "Video: standard (4:2:0, crf 18, plays everywhere) or high (4:4:4, crf 6; not in browsers)")
        ->check(CLI::IsMember({"standard", "high"}));
    render->add_option("--crf", a.crf, "Video: x264's constant rate factor instead of the quality's, 0 (best) to 51")
        ->check(intIn(0, 51));
    render->add_flag("--resume", a.resume, "Frame sequence: keep the frames whose files are complete, render the rest");
    render->add_option("--split", a.split, "Threads over each frame's tiles (tiles, the default) or over whole frames (frames)")
        ->check(CLI::IsMember({"tiles", "frames"}));
    render->add_option("--samples", a.samples,
                       "With --reference: N x N rays a pixel over its area, finest texture level, bilinear (the ground truth)")
        ->check(intIn(1, kMaxTruthSamples))
        ->needs(referenceFlag);
    return render;
}

// Problems the renderer worked around (a placeholder for a missing texture, a capped
// tessellation): the input was bad, so the frame is not written (SPEC 5) and the status is 2.
bool printMessages(Renderer& renderer, const std::string& scenePath) {
    const std::vector<std::string> messages = renderer.takeMessages();
    for (const std::string& m : messages) std::fprintf(stderr, "texview: %s: %s\n", scenePath.c_str(), m.c_str());
    return messages.empty();
}

// --reference: the frame by the analytic ray caster (ground truth), not the rasterizer; with
// --samples N, N x N rays a pixel.
int runReference(const Scene& scene, const std::string& scenePath, const std::string& out, int samples) {
    if (scene.render.debug != DebugView::None)
        return fail(scenePath + ": render.debug: the reference draws shaded frames only, got " + toString(scene.render.debug));
    GroundTruth truth;
    std::vector<std::string> messages;
    const ReferenceStats st =
        samples > 0 ? renderGroundTruth(scene, samples, truth, &messages) : renderReference(scene, truth.frame, &messages);
    const Framebuffer& fb = truth.frame;
    for (const std::string& m : messages) std::fprintf(stderr, "texview: %s: %s\n", scenePath.c_str(), m.c_str());
    if (!messages.empty()) return kBadInput;  // SPEC 5: a render that fails writes nothing
    const std::string err = writePng(out, toImage(fb));
    if (!err.empty()) return fail(err);
    const std::string rays = samples > 0 ? ", " + std::to_string(samples * samples) + " rays a pixel" : "";
    std::printf("wrote %s (%dx%d, %.1f ms, reference ray caster%s, %d threads)\n", out.c_str(), fb.width, fb.height, st.ms,
                rays.c_str(), st.threads);
    return 0;
}

// One frame of the scene to a PNG.
int runFrame(const Scene& scene, const std::string& scenePath, const std::string& out) {
    Renderer renderer;
    Framebuffer fb;
    const FrameStats st = renderer.render(scene, fb);
    if (!printMessages(renderer, scenePath)) return kBadInput;  // the old file at -o stays as it was
    const std::string err = writePng(out, toImage(fb));
    if (!err.empty()) return fail(err);
    // With -o - the PNG is the standard output, so the report goes to stderr.
    std::fprintf(out == "-" ? stderr : stdout, "wrote %s (%dx%d, %.1f ms, %zu triangles drawn)\n",
                 out == "-" ? "standard output" : out.c_str(), fb.width, fb.height, st.totalMs, st.trianglesDrawn);
    return 0;
}

// The options that belong to a camera path, and which of its two uses was asked for.
std::string pathOptionProblem(const RenderArgs& a) {
    const bool exportOnly = a.fps || a.crf || a.quality || a.resume || a.split;
    if (a.pathFile.empty()) {
        if (exportOnly || a.timeS) return "--fps, --time, --quality, --crf, --resume and --split need --path";
        return "";
    }
    if (a.reference) return "--reference renders the scene's own camera, not a --path";
    if (a.timeS && exportOnly) return "--time renders one frame of the path; --fps and the other export options render all of it";
    if (!a.timeS && !a.fps) return "--path needs --fps F (the whole path to a video or frames) or --time T (one frame)";
    if (a.timeS && !(*a.timeS >= 0)) return "--time: must be >= 0 seconds";
    return "";
}

// The whole path to a video or a frame sequence (export.h).
int runPathExport(Scene scene, const RenderArgs& a, CameraPath path) {
    app::ExportJob job;
    job.scene = std::move(scene);
    job.scenePath = a.scene;
    job.path = std::move(path);
    job.fps = *a.fps;
    job.out = a.out;
    job.crf = a.crf;
    job.quality = a.quality.value_or("standard") == "high" ? app::VideoQuality::High : app::VideoQuality::Standard;
    job.qualityGiven = a.quality.has_value();
    job.resume = a.resume;
    if (!a.pathFile.empty()) job.inputs.push_back({a.pathFile, "the --path camera path"});
    job.split = a.split.value_or("tiles") == "frames" ? app::ExportSplit::Frames : app::ExportSplit::Tiles;
    return app::runExportCommand(job);
}

int runRender(const RenderArgs& a) {
    const std::string problem = pathOptionProblem(a);
    if (!problem.empty()) return fail(problem);
    std::vector<std::string> sets = sizeOverrides(a.sets, a.width, a.height);
    if (a.threads >= 0) sets.push_back("render.threads=" + std::to_string(a.threads));
    Result<Scene> scene = openSceneOrModel(a.scene, sets);  // a scene file, or a model framed (issue 28)
    if (!scene) return fail(scene.error());
    // A mesh's missing MTL file or texture: said, and drawn light grey or with the placeholder (issue 18, 28).
    for (const std::string& w : scene->warnings) std::fprintf(stderr, "texview: warning: %s: %s\n", a.scene.c_str(), w.c_str());
    std::vector<app::InputFile> inputs = app::sceneInputs(*scene, a.scene);
    if (!a.pathFile.empty()) inputs.push_back({a.pathFile, "the --path camera path"});
    if (std::string err = app::outputIsInput(a.out, inputs); !err.empty()) return fail(err);
    Result<CameraPath> path = a.pathFile.empty() ? Result<CameraPath>(CameraPath{}) : loadCameraPath(a.pathFile);
    if (!path) return fail(path.error());
    if (a.fps) return runPathExport(std::move(*scene), a, std::move(*path));
    // From here on one frame, so a PNG (another output kind branches off above this line).
    if (std::string err = app::pngOnly(a.out, "render"); !err.empty()) return fail(err);
    if (a.reference) return runReference(*scene, a.scene, a.out, a.samples);
    if (a.timeS) scene->camera = cameraAt(*path, *a.timeS, scene->camera);
    return runFrame(*scene, a.scene, a.out);
}

// ---- bench ----
struct BenchArgs {
    std::string scene, out, pathFile;
    int width = 0, height = 0, frames = 30, threads = -1;
    std::vector<std::string> sets;
    bool gl = false;
};

CLI::App* addBenchCommand(CLI::App& app, BenchArgs& a) {
    CLI::App* bench = app.add_subcommand("bench", "Time N frames and print one JSON line");
    bench->add_option("scene", a.scene, "Scene file, or a model to frame (.obj, .ply, .stl, .gltf, ...)")->required();
    bench->add_option("--frames", a.frames, "Measured frames (after 3 unmeasured)")->check(intIn(1, 100000));
    bench->add_option("--threads", a.threads, "Render threads (0 = all)")->check(intIn(0, kMaxThreads));
    bench->add_option("--path", a.pathFile, "Fly this camera path during the timed frames");
    bench->add_option("--width", a.width, "Override render.width")->check(intIn(1, kMaxFrameSide));
    bench->add_option("--height", a.height, "Override render.height")->check(intIn(1, kMaxFrameSide));
    bench->add_option("--set", a.sets, "Override a scene field: PATH=VALUE");
    CLI::Option* glFlag = bench->add_flag("--gl", a.gl, "Draw with OpenGL 3.3 core (llvmpipe; --threads sets LP_NUM_THREADS)");
    bench->add_option("-o,--output", a.out, "With --gl: write the last frame to this PNG")->needs(glFlag);
    return bench;
}

int runBenchCommand(const BenchArgs& a) {
    const std::vector<std::string> sets = sizeOverrides(a.sets, a.width, a.height);
    if (!a.out.empty()) {  // bench --gl -o: the last frame, never over an input
        std::vector<app::InputFile> inputs{{a.scene, "the scene file"}};
        if (Result<Scene> scene = openSceneOrModel(a.scene, sets)) inputs = app::sceneInputs(*scene, a.scene);
        inputs.push_back({a.pathFile, "the --path camera path"});
        if (std::string err = app::outputIsInput(a.out, inputs); !err.empty()) return fail(err);
        if (std::string err = app::pngOnly(a.out, "bench"); !err.empty()) return fail(err);
    }
    if (a.gl) return app::runGlBench(a.scene, a.frames, a.threads, a.pathFile, sets, a.out);
    return app::runBench(a.scene, a.frames, a.threads, a.pathFile, sets);
}

// ---- probe ----
CLI::App* addProbeCommand(CLI::App& app) {
    return app.add_subcommand(
        "probe", "Measure this machine's cores (speed of each, best thread speed-up, round trip between them) as one JSON line");
}

// ---- gen-textures ----
CLI::App* addGenTexturesCommand(CLI::App& app, std::string& dir) {
    CLI::App* gen = app.add_subcommand("gen-textures", "Write the generated texture library");
    gen->add_option("dir", dir, "Output folder (default assets/textures)");
    return gen;
}

int runGenTextures(const std::string& dir) {
    if (dir.empty()) return fail("gen-textures: the folder name is empty (give a folder, or none for assets/textures)");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return fail("cannot create folder " + oneLine(dir) + ": " + ec.message());
    for (const NamedImage& ni : generateTextureLibrary()) {
        const std::string path = (std::filesystem::path(dir) / ni.name).string();
        const std::string err = writePng(path, ni.image);
        if (!err.empty()) return fail(err);
        std::printf("wrote %s (%dx%d)\n", path.c_str(), ni.image.width, ni.image.height);
    }
    // The bricks' and tiles' normal and 16-bit height maps (SPEC §8), from their exact gradients.
    const DetailMaps maps = generateDetailMaps();
    for (const NamedImage& ni : maps.normals) {
        const std::string path = (std::filesystem::path(dir) / ni.name).string();
        if (const std::string err = writePng(path, ni.image); !err.empty()) return fail(err);
        std::printf("wrote %s (%dx%d)\n", path.c_str(), ni.image.width, ni.image.height);
    }
    for (const NamedHeight& nh : maps.heights) {
        const std::string path = (std::filesystem::path(dir) / nh.name).string();
        if (const std::string err = writeHeightPng16(path, nh.height); !err.empty()) return fail(err);
        std::printf("wrote %s (%dx%d, 16-bit)\n", path.c_str(), nh.height.width, nh.height.height);
    }
    return 0;
}

// ---- gen-models ----
struct GenModelsArgs {
    std::string dir = "assets/models";
    double displacedTriangles = 0;
};

CLI::App* addGenModelsCommand(CLI::App& app, GenModelsArgs& a) {
    CLI::App* gen = app.add_subcommand("gen-models", "Write the generated model library (OBJ + MTL)");
    gen->add_option("dir", a.dir, "Output folder (default assets/models)");
    gen->add_option("--displaced-sphere", a.displacedTriangles,
                    "Also write displaced_sphere.obj of about this many triangles (1000000: ~70 MB, not committed)")
        ->check(intIn(12, 20000000));
    return gen;
}

int runGenModels(const GenModelsArgs& a) {
    if (a.dir.empty()) return fail("gen-models: the folder name is empty (give a folder, or none for assets/models)");
    std::error_code ec;
    std::filesystem::create_directories(a.dir, ec);
    if (ec) return fail("cannot create folder " + oneLine(a.dir) + ": " + ec.message());
    std::vector<NamedFile> files = generateModelLibrary();
    if (a.displacedTriangles > 0) files.push_back(generateDisplacedSphere(a.displacedTriangles));
    for (const NamedFile& f : files) {
        const std::string path = (std::filesystem::path(a.dir) / f.name).string();
        const std::string err = writeFileAtomic(path, f.text.data(), f.text.size());
        if (!err.empty()) return fail(err);
        std::printf("wrote %s (%zu bytes)\n", path.c_str(), f.text.size());
    }
    return 0;
}

// ---- study (the table, the full experiment with --out, and its accuracy and gallery parts) ----
struct StudyArgs {
    std::string csvPath;
    std::vector<int> counts{50, 100, 200, 500};
    int frames = 10, threads = -1, width = 1280, height = 720;
    bool gl = false, noGl = false, noCharts = false;
    app::CourseworkOptions coursework;
    app::AccuracyOptions accuracy;
    bool accuracyNoCharts = false;
    std::string galleryOut = "docs/study/gallery";
    int galleryWidth = 640, galleryHeight = 360, galleryTruthSamples = 16;
    std::vector<std::string> galleryCases;
    CLI::App* study = nullptr;
    CLI::App* accuracyCmd = nullptr;
    CLI::App* galleryCmd = nullptr;
};

CLI::App* addStudyCommand(CLI::App& app, StudyArgs& a) {
    CLI::App* study = app.add_subcommand("study", "Run the coursework's object-count study (SPEC §7)");
    study->add_option("--frames", a.frames, "Measured frames per scene")->check(intIn(1, 1000));
    study->add_option("--threads", a.threads, "Render threads (0 = all)")->check(intIn(0, kMaxThreads));
    study->add_option("--counts", a.counts, "Object counts (default 50 100 200 500)")->check(intIn(1, 100000));
    study->add_option("--csv", a.csvPath, "Also write the table as CSV");
    study->add_flag("--gl", a.gl, "Draw with OpenGL 3.3 core (llvmpipe; --threads sets LP_NUM_THREADS)");
    study->add_option("--out", a.coursework.outDir,
                      "Run the full experiment (N = 50..500 step 50, engine and GL interleaved) and write CSV and charts here");
    study->add_flag("--no-gl", a.noGl, "With --out: the engine alone (no display needed)");
    study->add_flag("--no-charts", a.noCharts, "With --out: CSV and data only (no gnuplot)");
    study->add_option("--width", a.width, "With --out: frame width (default 1280)")->check(intIn(1, kMaxFrameSide));
    study->add_option("--height", a.height, "With --out: frame height (default 720)")->check(intIn(1, kMaxFrameSide));

    CLI::App* acc = study->add_subcommand("accuracy", "Speed against accuracy: every method on the accuracy scenes, "
                                                      "against the reference ray caster; CSV and Pareto charts");
    acc->add_option("--out", a.accuracy.outDir, "Folder for accuracy.csv and the charts (default docs/study)");
    acc->add_option("--scene", a.accuracy.scenes, "Only these scene files (default: assets/scenes/study/accuracy/ and the 500 spheres)");
    acc->add_option("--frames", a.accuracy.frames, "Measured frames per combination")->check(intIn(1, 1000));
    acc->add_option("--threads", a.accuracy.threads, "Render threads (default 2; 0 = all)")->check(intIn(0, kMaxThreads));
    acc->add_option("--width", a.accuracy.width, "Override render.width")->check(intIn(1, kMaxFrameSide));
    acc->add_option("--height", a.accuracy.height, "Override render.height")->check(intIn(1, kMaxFrameSide));
    acc->add_flag("--quick", a.accuracy.quick, "A reduced grid (checks the pipeline; its timings mean nothing)");
    acc->add_option("--truth-samples", a.accuracy.truthSamples, "The ground truth's N x N rays a pixel (default 16)")
        ->check(intIn(1, kMaxTruthSamples));
    CLI::App* gal = study->add_subcommand("gallery", "Where methods fail: each case's image, difference against the "
                                                     "reference and number (docs/study.md)");
    gal->add_option("--out", a.galleryOut, "Folder for the images and gallery.csv (default docs/study/gallery)");
    gal->add_option("--case", a.galleryCases, "Only these cases");
    gal->add_option("--truth-samples", a.galleryTruthSamples, "The ground truth's N x N rays a pixel (default 16)")
        ->check(intIn(1, kMaxTruthSamples));
    gal->add_option("--width", a.galleryWidth, "Frame width (default 640)")->check(intIn(1, kMaxFrameSide));
    gal->add_option("--height", a.galleryHeight, "Frame height (default 360)")->check(intIn(1, kMaxFrameSide));
    acc->add_flag("--no-charts", a.accuracyNoCharts, "Write the CSV and data only (no gnuplot)");
    a.study = study;
    a.accuracyCmd = acc;
    a.galleryCmd = gal;
    return study;
}

int runStudyCommand(StudyArgs a) {
    const int threadsOr2 = a.threads >= 0 ? a.threads : 2;
    if (*a.galleryCmd) return app::runGallery(a.galleryOut, a.galleryCases, a.galleryWidth, a.galleryHeight, threadsOr2,
                                                 a.galleryTruthSamples);
    if (*a.accuracyCmd) {
        a.accuracy.charts = !a.accuracyNoCharts;
        return app::runAccuracy(a.accuracy);
    }
    if (!a.coursework.outDir.empty()) {
        if (a.study->count("--counts")) a.coursework.counts = a.counts;
        a.coursework.frames = a.frames;
        a.coursework.threads = threadsOr2;
        a.coursework.gl = !a.noGl;
        a.coursework.charts = !a.noCharts;
        a.coursework.width = a.width;
        a.coursework.height = a.height;
        return app::runCoursework(a.coursework);
    }
    return app::runStudy(a.frames, std::max(0, a.threads), a.csvPath, a.counts, a.gl);
}

// Returns an exit status when parsing ends the run (help, or a bad argument).
std::optional<int> parseArguments(CLI::App& app, int argc, char** argv) {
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
    return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"texview: a real-time CPU renderer for texture mapping"};
    app.require_subcommand(0, 1);
    ViewerArgs viewer;
    addViewerOptions(app, viewer);
    RenderArgs render;
    CLI::App* renderCmd = addRenderCommand(app, render);
    BenchArgs bench;
    CLI::App* benchCmd = addBenchCommand(app, bench);
    CLI::App* probeCmd = addProbeCommand(app);
    std::string textureDir = "assets/textures";
    CLI::App* genCmd = addGenTexturesCommand(app, textureDir);
    GenModelsArgs models;
    CLI::App* genModelsCmd = addGenModelsCommand(app, models);
    StudyArgs study;
    CLI::App* studyCmd = addStudyCommand(app, study);

    if (const std::optional<int> status = parseArguments(app, argc, argv)) return *status;

    // Out of memory, or a thread that cannot start: one line and status 2, never an abort.
    try {
        if (*renderCmd) return runRender(render);
        if (*benchCmd) return runBenchCommand(bench);
        if (*probeCmd) return app::runProbe();
        if (*genCmd) return runGenTextures(textureDir);
        if (*genModelsCmd) return runGenModels(models);
        if (*studyCmd) return runStudyCommand(study);
        return runViewerCommand(viewer);
    } catch (const std::exception& e) {
        return fail(std::string("cannot finish: ") + e.what());
    }
}
