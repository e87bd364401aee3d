#pragma once
// `texview study --out DIR`: the coursework's §4 experiment as the coursework ran it. N = 50..500
// in steps of 50 for cube, cylinder and sphere, untextured and textured (SPEC §7 scenes made in
// process), the engine and OpenGL (llvmpipe) interleaved at every point, the median and quartiles
// of the measured frames after warm-up; coursework.csv and gnuplot charts (ms against N per shape
// as the coursework's fig. 15, textured against untextured spheres as its fig. 16, the
// engine/GL ratio), progress and an estimate of the time left on stderr.
#include <string>
#include <vector>

namespace texview::app {

struct CourseworkOptions {
    std::string outDir;
    std::vector<int> counts{50, 100, 150, 200, 250, 300, 350, 400, 450, 500};
    int frames = 10;
    int threads = 2;
    int width = 1280, height = 720;
    bool gl = true;
    bool charts = true;
};

// Returns the exit status (2: bad input, 1: GL or a file failed).
int runCoursework(const CourseworkOptions& options);

}  // namespace texview::app
