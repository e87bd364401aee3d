#include "accuracy.h"
#include "charts.h"
#include "cpu_bench.h"
#include "stats.h"
#include "study_scene.h"

#include <texview/fileio.h>
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/texture.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>

namespace texview::app {
namespace {

namespace fs = std::filesystem;

// A mesh has two tessellations: its file ("full") and its simplified levels ("auto").
constexpr int kFullMesh = -1;

struct Method {
    Shading shading = Shading::Gouraud;
    TexCoordMode texcoords = TexCoordMode::Perspective;
    int span = 16;
    Filter filter = Filter::Bilinear;
    int segments = 0;  // 0: "auto"; kFullMesh: a mesh's file as it is ("full")
    int msaa = 1;      // render.msaa
    int maxAnisotropy = RenderSettings().maxAnisotropy;  // read only by Filter::Anisotropic

    std::string texcoordName() const {
        return texcoords == TexCoordMode::Subdivided ? "subdivided" + std::to_string(span) : toString(texcoords);
    }
    std::string segmentName() const {
        return segments == kFullMesh ? "full" : segments ? std::to_string(segments) : "auto";
    }
    std::string filterName() const {
        return filter == Filter::Anisotropic ? "anisotropic" + std::to_string(maxAnisotropy) : toString(filter);
    }
    std::string label() const {
        return std::string(toString(shading)) + "/" + texcoordName() + "/" + filterName() + "/" + segmentName() +
               "/msaa" + std::to_string(msaa);
    }
    // SPEC §5's render defaults with every object on "auto": what a scene gets out of the box.
    bool isDefault() const {
        const RenderSettings d;
        return shading == d.shading && texcoords == d.texcoords && filter == d.filter && segments == 0 &&
               msaa == d.msaa && (filter != Filter::Anisotropic || maxAnisotropy == d.maxAnisotropy);
    }
};

struct Row {
    std::string scene;
    Method method;
    double ms = 0;
    ImageError error;  // the geometry error: against the one-ray reference with the method's filter
    ImageError seen;   // against the ground truth: what the user sees
    std::size_t trianglesIn = 0;
    bool pareto = false;
};

struct NamedScene {
    std::string name;
    Scene scene;
    bool reducedGrid = false;  // the 500 spheres: one texcoord mode and filter (its cost is the tessellation)
};

bool textured(const Scene& s) {
    return std::any_of(s.objects.begin(), s.objects.end(),
                       [](const Object& o) { return o.texture.type != TextureType::None; });
}

// The grid of methods a scene is swept with. Every axis is named here, whatever the defaults
// are, so that the front can move the defaults: shading x texture coordinates x {nearest,
// bilinear, trilinear} x segments at one sample a pixel; the anisotropic filter; its
// max_anisotropy; and 4 and 8 samples a pixel.
std::vector<Method> methodsFor(const NamedScene& ns, bool quick) {
    const RenderSettings d;
    std::vector<Shading> shadings{Shading::Flat, Shading::Gouraud, Shading::Phong};
    std::vector<std::pair<TexCoordMode, int>> coords{{TexCoordMode::Affine, 16},     {TexCoordMode::Subdivided, 4},
                                                     {TexCoordMode::Subdivided, 8},  {TexCoordMode::Subdivided, 16},
                                                     {TexCoordMode::Subdivided, 32}, {TexCoordMode::Perspective, 16}};
    std::vector<Filter> filters{Filter::Nearest, Filter::Bilinear, Filter::Trilinear};
    std::vector<int> segments{8, 16, 32, 64, 128, 0};
    if (quick) {
        shadings = {Shading::Gouraud, Shading::Phong};
        coords = {{TexCoordMode::Affine, 16}, {TexCoordMode::Perspective, 16}};
        filters = {Filter::Trilinear};
        segments = {8, 0};
    }
    const bool images = std::any_of(ns.scene.objects.begin(), ns.scene.objects.end(),
                                    [](const Object& o) { return o.texture.type == TextureType::Image; });
    if (!textured(ns.scene)) coords = {{TexCoordMode::Perspective, 16}};  // coordinates change nothing here
    if (!images) filters = {d.filter};  // nor filters, where no image is read
    if (ns.reducedGrid) {  // many objects: what matters is the tessellation and the shading
        coords = {{TexCoordMode::Perspective, 16}};
        filters = {Filter::Bilinear, Filter::Trilinear};
        shadings = {Shading::Gouraud, Shading::Phong};
    }
    // A mesh scene's fixed tessellations are all the file itself: "full" once, against "auto".
    const bool meshes = std::any_of(ns.scene.objects.begin(), ns.scene.objects.end(),
                                    [](const Object& o) { return o.shape == Shape::Mesh; });
    if (meshes) segments = {kFullMesh, 0};
    const auto fixed = [&](int n) { return meshes && n != 0 ? kFullMesh : n; };
    std::vector<Method> out;
    for (Shading s : shadings)
        for (auto [c, span] : coords)
            for (Filter f : filters)
                for (int n : segments) out.push_back({s, c, span, f, n});
    // Anisotropic (max_anisotropy 16) at two tessellations only, 32 segments and auto (quick:
    // auto): its probes cost in the pixels, not the triangles, and at every tessellation it
    // would add a third to the study's run time. Only image textures are filtered.
    if (images)
        for (Shading s : shadings)
            for (auto [c, span] : coords)
                for (int n : quick ? std::vector<int>{0} : std::vector<int>{32, 0})
                    out.push_back({s, c, span, Filter::Anisotropic, fixed(n), 1, 16});
    // The anisotropy axis: fewer probes a pixel, on the default shading and coordinates.
    if (images && !quick)
        for (int a : {2, 4, 8})
            for (int samples : {1, 4}) out.push_back({d.shading, d.texcoords, d.span, Filter::Anisotropic, 0, samples, a});
    // Multisampling changes the edges, which the tessellation also moves: 4 and 8 samples on the
    // default shading and texture coordinates, with trilinear and anisotropic filtering (one
    // filter where no image is read), at "auto" and 64 segments.
    std::vector<Filter> msaaFilters{Filter::Trilinear};
    if (images) msaaFilters.push_back(Filter::Anisotropic);
    if (!images) msaaFilters = {d.filter};
    for (Filter f : msaaFilters)
        for (int samples : quick ? std::vector<int>{4} : std::vector<int>{4, 8})
            for (int n : quick ? std::vector<int>{0} : std::vector<int>{0, 64})
                out.push_back({d.shading, d.texcoords, d.span, f, fixed(n), samples, 16});
    return out;
}

Scene withMethod(Scene scene, const Method& m) {
    scene.render.shading = m.shading;
    scene.render.texcoords = m.texcoords;
    scene.render.span = m.span;
    scene.render.filter = m.filter;
    scene.render.msaa = m.msaa;
    scene.render.maxAnisotropy = m.maxAnisotropy;
    for (Object& o : scene.objects) {
        o.autoSegments = m.segments == 0;
        if (m.segments > 0) o.segments = m.segments;
    }
    return scene;
}

// Median ms of `a` and of `b` timed in alternation, A B A B ..., `rounds` times `frames` frames
// each: a drift of the machine's speed (10-30 % between runs of the study minutes apart on the
// 2-core VM of docs/study.md) then falls on both alike.
std::pair<double, double> interleavedMs(Scene a, Scene b, int frames, int rounds, Renderer& renderer, Framebuffer& fb) {
    std::vector<double> ta, tb;
    for (int k = 0; k < rounds; ++k) {
        for (double ms : benchScene(a, frames, nullptr, renderer, fb, 1).total) ta.push_back(ms);
        for (double ms : benchScene(b, frames, nullptr, renderer, fb, 1).total) tb.push_back(ms);
    }
    return {median(ta), median(tb)};
}

// Points no other point beats on both time and accuracy as seen: PSNR over all pixels against
// the ground truth (against the one-ray reference a method's own filter costs it nothing, so
// nearest would lead every front; the interior leaves out the edges multisampling improves).
void markPareto(std::vector<Row>& rows) {
    std::vector<Row*> order;
    for (Row& r : rows) order.push_back(&r);
    std::sort(order.begin(), order.end(), [](const Row* a, const Row* b) {
        return a->ms != b->ms ? a->ms < b->ms : a->seen.psnrAll > b->seen.psnrAll;
    });
    double best = -1;
    for (Row* r : order)
        if (r->seen.psnrAll > best) r->pareto = true, best = r->seen.psnrAll;
}

std::string chartScript(const std::string& dir, const std::string& name, const Scene& scene, int threads) {
    const auto data = [&](const char* part) { return gnuplotQuoted((fs::path(dir) / ("accuracy_" + name + "_" + part + ".dat")).string()); };
    char title[256];
    std::snprintf(title, sizeof title, "%s: error against time (%dx%d, %d threads)", name.c_str(), scene.render.width,
                  scene.render.height, threads);
    return "set terminal pngcairo size 1000,640 font ',10'\n"
           "set output " + gnuplotQuoted((fs::path(dir) / ("accuracy_" + name + ".png")).string()) + "\n"
           "set title " + gnuplotQuoted(title) + "\n"
           "set xlabel 'median ms per frame (log)'\nset ylabel 'PSNR against the ground truth, all pixels (dB)'\n"
           "set logscale x\nset grid\nset key bottom right\n"
           "plot " + data("all") + " using 1:2 with points pt 7 ps 0.5 lc rgb '#b0b0b0' title 'every combination', \\\n"
           "     " + data("auto") + " using 1:2 with points pt 6 ps 1.2 lc rgb '#1f5fbf' title 'segments auto', \\\n"
           "     " + data("front") + " using 1:2 with linespoints pt 7 ps 0.8 lw 2 lc rgb '#d62728' title 'Pareto front', \\\n"
           "     " + data("front") + " using 1:2:3 with labels left offset 0.6,0.3 font ',7' tc rgb '#802020' notitle, \\\n"
           "     " + data("default") + " using 1:2 with points pt 3 ps 2.5 lw 2 lc rgb '#2ca02c' title 'defaults (SPEC 5, auto)'\n";
}

std::string writeText(const fs::path& path, const std::string& text) {
    return writeFileAtomic(path.string(), text.data(), text.size());
}

std::string datLine(const Row& r) {
    char line[256];
    std::snprintf(line, sizeof line, "%.4f %.3f %s\n", r.ms, r.seen.psnrAll, r.method.label().c_str());
    return line;
}

// The scenes named, or every accuracy scene and the coursework's 500 textured spheres, at the
// --width and --height asked for. Returns 0, or the exit status for a scene that cannot be used.
int loadAccuracyScenes(const AccuracyOptions& opt, std::vector<NamedScene>& scenes) {
    std::vector<std::string> paths = opt.scenes;
    const bool everything = paths.empty();
    if (everything) {
        const fs::path dir = fs::path(TextureLibrary::libraryDir()).parent_path() / "scenes/study/accuracy";
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(dir, ec))
            if (e.path().extension() == ".json") paths.push_back(e.path().string());
        if (ec || paths.empty()) return benchFail(dir.string() + ": no accuracy scenes there");
        std::sort(paths.begin(), paths.end());
    }
    for (const std::string& p : paths) {
        std::vector<std::string> sets;
        if (opt.width > 0) sets.push_back("render.width=" + std::to_string(opt.width));
        if (opt.height > 0) sets.push_back("render.height=" + std::to_string(opt.height));
        Result<Scene> s = loadScene(p, sets);
        if (!s) return benchFail(s.error());
        scenes.push_back({fs::path(p).stem().string(), *s, false});
    }
    if (everything) {  // the coursework's 500 textured spheres (SPEC §7), the issue's own example
        NamedScene ns{"spheres500-textured", makeStudyScene(Shape::Sphere, opt.quick ? 20 : 500, true), true};
        if (opt.width > 0) ns.scene.render.width = opt.width;
        if (opt.height > 0) ns.scene.render.height = opt.height;
        scenes.push_back(std::move(ns));
    }
    return 0;
}

// Progress on stderr: the methods measured, those left and about how long they will take.
struct Progress {
    std::size_t total = 0, done = 0;
    std::chrono::steady_clock::time_point start;
    void step() {
        ++done;
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr, "\rtexview: study accuracy: %zu of %zu done, %zu left, about %.0f s to go   ", done, total,
                     total - done, elapsed / double(done) * double(total - done));
    }
};

// What a scene's methods are measured against: the one-ray reference of each filter (the
// geometry error leaves the filter's own error out; cast when a method first asks for it) and
// the ground truth, cast once for every method. The truth's time goes to stderr and into
// truthSeconds.
struct References {
    std::map<std::pair<Filter, int>, Framebuffer> oneRay;  // by filter and, if anisotropic, its max
    GroundTruth truth;

    const Framebuffer& oneRayFor(const Scene& scene, const Method& m, std::vector<std::string>& messages) {
        const std::pair<Filter, int> key{m.filter, m.filter == Filter::Anisotropic ? m.maxAnisotropy : 0};
        auto [it, inserted] = oneRay.try_emplace(key);
        if (inserted) {
            Scene refScene = scene;
            refScene.render.filter = m.filter;
            refScene.render.maxAnisotropy = m.maxAnisotropy;
            renderReference(refScene, it->second, &messages);
        }
        return it->second;
    }
};

bool renderReferences(const NamedScene& ns, int truthSamples, References& refs, double& truthSeconds) {
    std::vector<std::string> messages;
    const ReferenceStats truthStats = renderGroundTruth(ns.scene, truthSamples, refs.truth, &messages);
    truthSeconds += truthStats.ms / 1000;
    std::fprintf(stderr, "texview: study accuracy: %s: ground truth (%dx%d rays a pixel) in %.1f s\n", ns.name.c_str(),
                 truthSamples, truthSamples, truthStats.ms / 1000);
    for (const std::string& m : messages) benchFail(ns.name + ": " + m);
    return messages.empty();
}

// Every method of the scene timed (the median of opt.frames) and measured against both references.
bool measureMethods(const NamedScene& ns, const AccuracyOptions& opt, References& refs, Renderer& renderer,
                    Framebuffer& fb, Progress& progress, std::vector<Row>& rows) {
    for (const Method& m : methodsFor(ns, opt.quick)) {
        Scene s = withMethod(ns.scene, m);
        BenchResult r = benchScene(s, opt.frames, nullptr, renderer, fb, 1);
        if (!r.messages.empty()) {
            for (const std::string& msg : r.messages) benchFail(ns.name + ": " + msg);
            return false;
        }
        std::vector<std::string> messages;
        const Framebuffer& oneRay = refs.oneRayFor(ns.scene, m, messages);
        for (const std::string& msg : messages) benchFail(ns.name + ": " + msg);
        if (!messages.empty()) return false;
        rows.push_back({ns.name, m, median(r.total), measureError(fb, oneRay), measureError(fb, refs.truth),
                        r.last.trianglesIn});
        progress.step();
    }
    std::fprintf(stderr, "\n");
    return true;
}

// The scene's rows into the CSV, and the chart's data: every point, the Pareto front (by time),
// the "auto" points and the defaults' point, which `def` is set to (null when the grid has none).
std::string writeSceneResults(std::FILE* csv, const fs::path& out, const std::string& name, const std::vector<Row>& rows,
                              const Row*& def) {
    std::string all, front, autos, defaults;
    std::vector<const Row*> frontRows;
    def = nullptr;
    for (const Row& r : rows) {
        const Method& m = r.method;
        std::fprintf(csv, "%s,%s,%s,%d,%s,%s,%.4f,%.3f,%.3f,%.6f,%.6f,%zu,%d,%d,%.3f,%.3f,%.6f,%.6f,%d,%d\n", r.scene.c_str(),
                     toString(m.shading), toString(m.texcoords), m.span, toString(m.filter), m.segmentName().c_str(), r.ms,
                     r.error.psnrAll, r.error.psnrInterior, r.error.overAll, r.error.overInterior, r.trianglesIn,
                     int(r.pareto), int(m.isDefault()), r.seen.psnrAll, r.seen.psnrInterior, r.seen.overAll,
                     r.seen.overInterior, m.msaa, m.maxAnisotropy);
        all += datLine(r);
        if (m.segments == 0) autos += datLine(r);
        if (m.isDefault()) defaults += datLine(r), def = &r;
        if (r.pareto) frontRows.push_back(&r);
    }
    std::sort(frontRows.begin(), frontRows.end(), [](const Row* a, const Row* b) { return a->ms < b->ms; });
    for (const Row* r : frontRows) front += datLine(*r);
    for (auto [part, text] : {std::pair<const char*, std::string*>{"all", &all}, {"front", &front}, {"auto", &autos},
                              {"default", &defaults}})
        if (std::string err = writeText(out / ("accuracy_" + name + "_" + part + ".dat"), *text); !err.empty()) return err;
    return "";
}

// Does a fixed tessellation beat "auto" on both counts, with the other methods equal? More
// accurate by over kMoreAccurateBy dB (2 % of the squared error; less is the same image to the
// eye and to the fronts), and faster by over kFasterBy when the two are timed again interleaved
// (the sequential medians drift with the machine). One line for each candidate.
void checkFixedAgainstAuto(const NamedScene& ns, const std::vector<Row>& rows, int frames, Renderer& renderer,
                           Framebuffer& fb) {
    constexpr double kMoreAccurateBy = 0.1, kFasterBy = 0.03;
    for (const Row& a : rows) {
        if (a.method.segments != 0) continue;
        for (const Row& f : rows) {
            const Method &x = a.method, &y = f.method;
            if (y.segments == 0 || x.shading != y.shading || x.texcoords != y.texcoords || x.span != y.span ||
                x.filter != y.filter || x.msaa != y.msaa || !(f.error.psnrInterior > a.error.psnrInterior + kMoreAccurateBy) || !(f.ms < a.ms))
                continue;
            const auto [autoMs, fixedMs] =
                interleavedMs(withMethod(ns.scene, x), withMethod(ns.scene, y), frames, 4, renderer, fb);
            if (fixedMs < autoMs * (1 - kFasterBy))
                std::printf("%-24s   note: %s beats auto (timed again interleaved: %.2f ms, %.2f dB against %.2f ms, "
                            "%.2f dB)\n",
                            ns.name.c_str(), y.label().c_str(), fixedMs, f.error.psnrInterior, autoMs, a.error.psnrInterior);
            else
                std::printf("%-24s   checked: %s is %.2f dB more accurate but not faster than auto timed again "
                            "interleaved (%.2f against %.2f ms)\n",
                            ns.name.c_str(), y.label().c_str(), f.error.psnrInterior - a.error.psnrInterior, fixedMs,
                            autoMs);
        }
    }
}

}  // namespace

int runAccuracy(const AccuracyOptions& opt) {
    std::vector<NamedScene> scenes;
    if (int status = loadAccuracyScenes(opt, scenes); status != 0) return status;

    std::error_code ec;
    fs::create_directories(opt.outDir, ec);
    const fs::path out(opt.outDir);
    std::FILE* csv = std::fopen((out / "accuracy.csv").string().c_str(), "w");
    if (!csv) return benchFail((out / "accuracy.csv").string() + ": cannot write", 1);
    // geometry_*: against the method's own one-ray reference; seen_*: against the ground truth.
    std::fprintf(csv, "scene,shading,texcoords,span,filter,segments,median_ms,geometry_psnr_all,geometry_psnr_interior,"
                      "geometry_over8_all,geometry_over8_interior,triangles_in,pareto,default,seen_psnr_all,"
                      "seen_psnr_interior,seen_over8_all,seen_over8_interior,msaa,max_anisotropy\n");

    Progress progress;
    for (const NamedScene& ns : scenes) progress.total += methodsFor(ns, opt.quick).size();
    progress.start = std::chrono::steady_clock::now();
    int status = 0;
    std::printf("%-24s %8s %9s %9s %9s %9s   %s\n", "scene", "ms", "geom int", "geom all", "seen int", "seen all",
                "defaults: ");
    double truthSeconds = 0;
    for (NamedScene& ns : scenes) {
        ns.scene.render.threads = opt.threads;
        References refs;
        Renderer renderer;
        Framebuffer fb;
        std::vector<Row> rows;
        if (!renderReferences(ns, opt.truthSamples, refs, truthSeconds) ||
            !measureMethods(ns, opt, refs, renderer, fb, progress, rows)) {
            std::fclose(csv);
            return 2;
        }
        markPareto(rows);
        const Row* def = nullptr;
        if (std::string err = writeSceneResults(csv, out, ns.name, rows, def); !err.empty()) return benchFail(err, 1);
        if (def)
            std::printf("%-24s %8.2f %9.2f %9.2f %9.2f %9.2f   %s\n", ns.name.c_str(), def->ms, def->error.psnrInterior,
                        def->error.psnrAll, def->seen.psnrInterior, def->seen.psnrAll, def->method.label().c_str());
        checkFixedAgainstAuto(ns, rows, opt.frames, renderer, fb);
        if (opt.charts)
            if (std::string err = runGnuplot((out / ("accuracy_" + ns.name + ".gp")).string(),
                                             chartScript(opt.outDir, ns.name, ns.scene, opt.threads));
                !err.empty())
                status = benchFail(err, 1);
    }
    std::fclose(csv);
    std::printf("ground truth: %.1f s in all (%dx%d rays a pixel, once a scene)\n", truthSeconds, opt.truthSamples,
                opt.truthSamples);
    std::printf("wrote %s\n", (out / "accuracy.csv").string().c_str());
    return status;
}

}  // namespace texview::app
