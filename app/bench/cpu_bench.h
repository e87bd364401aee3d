#pragma once
// `texview bench`: timed engine frames of one scene, printed as one JSON line (SPEC §6).
#include <texview/camera_path.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <string>
#include <vector>

namespace texview::app {

struct BenchResult {
    std::vector<double> total, geometry, raster, shade;
    FrameStats last;
    std::vector<std::string> messages;
    double shadowMapMs = 0;  // light.shadows: the last time the cube map was drawn (the first frame)
    int shadowResolution = 0;  // and its resolution at the end (render.shadow.resolution or what "auto" chose)
};

// Three unmeasured frames, then `frames` timed ones. Along a camera path, frame i sits at
// t = i / (frames - 1) of its duration (warm-up frames at t = 0).
BenchResult benchScene(Scene& scene, int frames, const CameraPath* path);
// The same with the caller's renderer (its caches kept across scenes) and `warmup` unmeasured
// frames; `fb` holds the last frame.
BenchResult benchScene(Scene& scene, int frames, const CameraPath* path, Renderer& renderer, Framebuffer& fb,
                       int warmup);

// One line "texview: MESSAGE" on stderr; returns `status` (2: bad input).
int benchFail(const std::string& message, int status = 2);

// The bench subcommand; returns the exit status.
int runBench(const std::string& scenePath, int frames, int threads, const std::string& pathFile,
             const std::vector<std::string>& sets);

}  // namespace texview::app
