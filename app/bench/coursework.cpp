#include "coursework.h"
#include "charts.h"
#include "cpu_bench.h"
#include "glbench.h"
#include "stats.h"
#include "study_scene.h"

#include <texview/fileio.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

namespace texview::app {
namespace {

namespace fs = std::filesystem;

struct Point {
    Shape shape;
    bool textured;
    int count;
    Spread engine, gl;
    bool hasGl = false;
    std::size_t trianglesIn = 0;
};

std::string seriesName(Shape shape, bool textured, const char* renderer) {
    return std::string(toString(shape)) + (textured ? "_textured_" : "_untextured_") + renderer;
}

std::string chartScripts(const fs::path& dir, const CourseworkOptions& o, const std::string& glName, bool gl) {
    const auto dat = [&](const std::string& name) { return gnuplotQuoted((dir / ("coursework_" + name + ".dat")).string()); };
    const auto png = [&](const char* name) { return gnuplotQuoted((dir / name).string()); };
    char size[128];
    std::snprintf(size, sizeof size, "%dx%d, %d threads, median of %d frames, bars: quartiles", o.width, o.height, o.threads,
                  o.frames);
    std::string s = "set terminal pngcairo size 1500,520 font ',10'\nset grid\nset key top left\n"
                    "set xlabel 'objects N'\nset ylabel 'ms per frame'\n";
    // Figure 15: ms against N per shape.
    s += "set output " + png("coursework_ms_vs_n.png") + "\nset multiplot layout 1,3 title " +
         gnuplotQuoted(std::string("Frame time against object count (coursework fig. 15): ") + size) + "\n";
    for (Shape shape : {Shape::Cube, Shape::Cylinder, Shape::Sphere}) {
        s += "set title '" + std::string(toString(shape)) + "'\nplot ";
        bool first = true;
        for (bool tex : {false, true})
            for (const char* r : {"engine", "gl"}) {
                if (std::string(r) == "gl" && !gl) continue;
                const std::string who = std::string(r) == "gl" ? glName : "engine";
                s += std::string(first ? "" : ", \\\n     ") + dat(seriesName(shape, tex, r)) +
                     " using 1:2:3:4 with yerrorlines lw 2 title " + gnuplotQuoted(who + (tex ? ", textured" : ", untextured"));
                first = false;
            }
        s += "\n";
    }
    s += "unset multiplot\n";
    // Figure 16: textured against untextured spheres.
    s += "set terminal pngcairo size 900,600 font ',10'\nset output " + png("coursework_spheres_textured.png") +
         "\nset title " + gnuplotQuoted(std::string("Spheres, textured against untextured (coursework fig. 16): ") + size) + "\nplot ";
    bool first = true;
    for (const char* r : {"engine", "gl"}) {
        if (std::string(r) == "gl" && !gl) continue;
        const std::string who = std::string(r) == "gl" ? glName : "engine";
        for (bool tex : {false, true}) {
            s += std::string(first ? "" : ", \\\n     ") + dat(seriesName(Shape::Sphere, tex, r)) +
                 " using 1:2:3:4 with yerrorlines lw 2 title " + gnuplotQuoted(who + (tex ? ", textured" : ", untextured"));
            first = false;
        }
    }
    s += "\n";
    if (gl) {
        s += "set output " + png("coursework_ratio.png") + "\nset title " +
             gnuplotQuoted("Engine ms / " + glName + " ms at every point (below 1: the engine is faster)") +
             "\nset ylabel 'engine / GL'\nplot ";
        first = true;
        for (Shape shape : {Shape::Cube, Shape::Cylinder, Shape::Sphere})
            for (bool tex : {false, true}) {
                s += std::string(first ? "" : ", \\\n     ") + dat(seriesName(shape, tex, "ratio")) +
                     " using 1:2 with linespoints lw 2 title " +
                     gnuplotQuoted(std::string(toString(shape)) + (tex ? ", textured" : ", untextured"));
                first = false;
            }
        s += "\n";
    }
    return s;
}

}  // namespace

int runCoursework(const CourseworkOptions& o) {
    std::unique_ptr<GlBench> glBench;
    std::string glName = "GL";
    if (o.gl) {
        setLlvmpipeThreads(o.threads);
        std::string error;
        if (!(glBench = GlBench::create(error))) return benchFail(error + " (use --no-gl for the engine alone)", 1);
        glName = glBench->renderer();
        if (glName.find("llvmpipe") != std::string::npos) glName = "llvmpipe";
    }
    std::error_code ec;
    fs::create_directories(o.outDir, ec);
    const fs::path dir(o.outDir);
    std::FILE* csv = std::fopen((dir / "coursework.csv").string().c_str(), "w");
    if (!csv) return benchFail((dir / "coursework.csv").string() + ": cannot write", 1);
    std::fprintf(csv, "shape,count,textured,renderer,median_ms,q1_ms,q3_ms,min_ms,max_ms,frames,triangles_in,threads,width,height\n");

    std::vector<Point> points;
    for (Shape shape : {Shape::Cube, Shape::Cylinder, Shape::Sphere})
        for (bool textured : {false, true})
            for (int count : o.counts) points.push_back({shape, textured, count, {}, {}, false, 0});

    const auto start = std::chrono::steady_clock::now();
    Renderer renderer;
    Framebuffer fb;
    for (std::size_t i = 0; i < points.size(); ++i) {
        Point& p = points[i];
        Scene scene = makeStudyScene(p.shape, p.count, p.textured);
        scene.render.threads = o.threads;
        scene.render.width = o.width;
        scene.render.height = o.height;
        // Interleaved: engine then GL at even points, GL then engine at odd ones, so a drift in
        // the machine's load falls on both alike.
        for (int pass = 0; pass < 2; ++pass) {
            const bool glTurn = (pass == 0) == (i % 2 == 1);
            if (glTurn && glBench) {
                Result<GlFrameTimes> g = glBench->bench(scene, o.frames, nullptr, nullptr);
                for (const std::string& m : glBench->takeMessages()) std::fprintf(stderr, "texview: warning: %s\n", m.c_str());
                if (!g) return benchFail(g.error(), 1);
                if (!g->inputErrors.empty()) return benchFail("study: " + g->inputErrors.front());
                p.gl = spreadOf(g->frameMs);
                p.hasGl = true;
            } else if (!glTurn) {
                BenchResult r = benchScene(scene, o.frames, nullptr, renderer, fb, 3);
                if (!r.messages.empty()) return benchFail("study: " + r.messages.front());
                p.engine = spreadOf(r.total);
                p.trianglesIn = r.last.trianglesIn;
            }
        }
        for (const char* who : {"engine", "gl"}) {
            const bool isGl = std::string(who) == "gl";
            if (isGl && !p.hasGl) continue;
            const Spread& sp = isGl ? p.gl : p.engine;
            std::fprintf(csv, "%s,%d,%d,%s,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%zu,%d,%d,%d\n", toString(p.shape), p.count, int(p.textured),
                         isGl ? glName.c_str() : "engine", sp.median, sp.q1, sp.q3, sp.min, sp.max, o.frames, p.trianglesIn,
                         o.threads, o.width, o.height);
        }
        std::fflush(csv);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const std::size_t done = i + 1, left = points.size() - done;
        std::fprintf(stderr, "texview: study: %s N=%d %s: engine %.2f ms%s; %zu of %zu points done, %zu left, about %.0f s to go\n",
                     toString(p.shape), p.count, p.textured ? "textured" : "untextured", p.engine.median,
                     p.hasGl ? (", " + glName + " " + std::to_string(p.gl.median).substr(0, 6) + " ms").c_str() : "", done,
                     points.size(), left, elapsed / double(done) * double(left));
    }
    std::fclose(csv);

    // One data file per series (N, median, q1, q3), then the charts; the fits go to stdout.
    std::map<std::string, std::string> series;
    std::map<std::string, std::pair<std::vector<double>, std::vector<double>>> fits;
    for (const Point& p : points) {
        char line[160];
        std::snprintf(line, sizeof line, "%d %.4f %.4f %.4f\n", p.count, p.engine.median, p.engine.q1, p.engine.q3);
        series[seriesName(p.shape, p.textured, "engine")] += line;
        fits[seriesName(p.shape, p.textured, "engine")].first.push_back(p.count);
        fits[seriesName(p.shape, p.textured, "engine")].second.push_back(p.engine.median);
        if (!p.hasGl) continue;
        std::snprintf(line, sizeof line, "%d %.4f %.4f %.4f\n", p.count, p.gl.median, p.gl.q1, p.gl.q3);
        series[seriesName(p.shape, p.textured, "gl")] += line;
        fits[seriesName(p.shape, p.textured, "gl")].first.push_back(p.count);
        fits[seriesName(p.shape, p.textured, "gl")].second.push_back(p.gl.median);
        std::snprintf(line, sizeof line, "%d %.4f\n", p.count, p.gl.median > 0 ? p.engine.median / p.gl.median : 0.0);
        series[seriesName(p.shape, p.textured, "ratio")] += line;
    }
    for (const auto& [name, text] : series)
        if (std::string err = writeFileAtomic((dir / ("coursework_" + name + ".dat")).string(), text.data(), text.size());
            !err.empty())
            return benchFail(err, 1);
    for (const auto& [name, xy] : fits) {
        const LinearFit f = fitLine(xy.first, xy.second);
        std::printf("%-28s fit: %.3f ms + %.4f ms/object, R^2 = %.4f\n", name.c_str(), f.intercept, f.slope, f.r2);
    }
    if (o.charts)
        if (std::string err = runGnuplot((dir / "coursework.gp").string(), chartScripts(dir, o, glName, bool(glBench)));
            !err.empty())
            return benchFail(err, 1);
    std::printf("wrote %s\n", (dir / "coursework.csv").string().c_str());
    return 0;
}

}  // namespace texview::app
