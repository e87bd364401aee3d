#pragma once
// `texview study accuracy`: speed against accuracy. Every accuracy scene (assets/scenes/study/
// accuracy/, plus the 500 textured spheres of SPEC §7) is drawn with every method combination
// (shading x texture coordinates x filter x tessellation, "auto" included), timed (median ms)
// and measured twice (PSNR and the fraction of pixels off by more than 8/255, over all pixels
// and with silhouettes excluded): against the one-ray reference with the method's own filter
// (the geometry error: coverage, cuts, interpolation) and against the ground truth of N x N rays
// a pixel (what the user sees: filtering and stair-stepped edges too), the truth cast once per
// scene. Writes accuracy.csv, one chart per scene of the seen error against ms with its Pareto
// front (gnuplot), and prints a summary.
#include <string>
#include <vector>

namespace texview::app {

struct AccuracyOptions {
    std::string outDir = "docs/study";
    std::vector<std::string> scenes;  // empty: every scene of the accuracy folder and the 500 spheres
    int frames = 5;                   // measured frames per combination, after one unmeasured
    int threads = 2;
    int width = 0, height = 0;        // 0: the scene's own size
    bool quick = false;               // a reduced grid (CI: checks the pipeline and files, not timings)
    int truthSamples = 16;            // the ground truth's rays a pixel, per axis (16 x 16 agrees with 32 x 32 to 45 dB)
    bool charts = true;
};

// Returns the exit status (2: bad input, 1: a chart or file could not be written).
int runAccuracy(const AccuracyOptions& options);

}  // namespace texview::app
