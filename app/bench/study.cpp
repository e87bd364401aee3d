#include "study.h"
#include "cpu_bench.h"
#include "glbench.h"
#include "stats.h"
#include "study_scene.h"

#include <texview/fileio.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

namespace texview::app {

// The coursework's §4 experiment: every shape at 50..500 objects, with and without texture.
// Prints a table (and CSV to `csvPath`), plus a least-squares line per series and its R^2, the
// test of the coursework's finding that time grows linearly with object count.
// With `gl`, every scene is drawn by OpenGL instead (one context for the whole study); the stage
// columns are then 0, as GL does not report them.
int runStudy(int frames, int threads, const std::string& csvPath, const std::vector<int>& counts, bool gl) {
    std::unique_ptr<GlBench> glBench;
    if (gl) {
        setLlvmpipeThreads(threads);
        std::string error;
        if (!(glBench = GlBench::create(error))) return benchFail(error);
        std::printf("renderer: %s, LP_NUM_THREADS %s\n", glBench->renderer().c_str(), llvmpipeThreadsJson().c_str());
    }
    std::FILE* csv = nullptr;
    if (!csvPath.empty() && !(csv = std::fopen(csvPath.c_str(), "w")))
        return benchFail("cannot write " + oneLine(csvPath) + ": " + std::strerror(errno));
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
                    Result<GlFrameTimes> g = glBench->bench(scene, frames, nullptr, nullptr);
                    for (const std::string& m : glBench->takeMessages()) std::fprintf(stderr, "texview: warning: %s\n", m.c_str());
                    if (!g) return benchFail(g.error());
                    r.messages = g->inputErrors;
                    r.total = g->frameMs;
                    r.geometry = r.raster = r.shade = std::vector<double>(r.total.size(), 0.0);
                    r.last.trianglesIn = g->trianglesIn;
                    r.last.threads = llvmpipeThreads();
                } else {
                    r = benchScene(scene, frames, nullptr);
                }
                if (!r.messages.empty()) {  // a placeholder frame's timings would mislead
                    for (const std::string& m : r.messages) std::fprintf(stderr, "texview: study: %s\n", m.c_str());
                    return 2;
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
            const LinearFit fit = fitLine(xs, ys);
            std::printf("%-9s %6s %9s  fit: %.3f ms + %.4f ms/object, R^2 = %.4f\n", toString(shape), "", textured ? "yes" : "no",
                        fit.intercept, fit.slope, fit.r2);
        }
    if (csv) std::fclose(csv);
    return 0;
}

}  // namespace texview::app
