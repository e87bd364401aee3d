#pragma once
// The peer benchmark: the engine's scenes drawn by OpenGL 3.3 core (Mesa llvmpipe on a machine
// without a GPU), with the engine's meshes, matrices, culling and SPEC §3 lighting, timed like
// `texview bench`. Image textures with every projection and filter, SPEC §8's normal maps, bump and
// parallax height maps, displacement (the engine's own cut for the view, texview/displaced.h), and
// SPEC §9's shadows (a cube map GL renders itself, with the engine's bias and filters) are drawn;
// procedural textures, the seed's bump, debug views and non-perspective texcoords are not (a
// warning says so). docs/llvmpipe.md has the details.
#include <texview/camera_path.h>
#include <texview/image.h>
#include <texview/result.h>
#include <texview/scene.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace texview::app {

struct GlFrameTimes {
    std::vector<double> frameMs;     // measured frames: clear, draw every object, read the pixels back
    std::size_t trianglesIn = 0;     // triangles of every object's mesh (last frame)
    // Bad input met on the way (an image that did not load and was drawn as the placeholder):
    // the timings are of a different frame than the scene asks for.
    std::vector<std::string> inputErrors;
    int shadowResolution = 0;        // light.shadows: the texels a side of the cube map GL drew (0: none)
};

// A hidden GLFW window with a 3.3 core context and an offscreen framebuffer. Meshes, textures and
// programs are kept across scenes, so one instance can run a whole study.
class GlBench {
public:
    // nullptr and `error` set when no 3.3 core context can be made (no display, old driver).
    static std::unique_ptr<GlBench> create(std::string& error);
    ~GlBench();
    GlBench(const GlBench&) = delete;
    GlBench& operator=(const GlBench&) = delete;

    std::string renderer() const;  // glGetString(GL_RENDERER)
    // Three unmeasured frames, then `frames` timed ones. Along a camera path frame i sits at
    // t = i / (frames - 1) of its duration (warm-up frames at t = 0), as in the CPU bench.
    // `lastFrame`, if given, receives the last frame with row 0 on top. Fails on GL errors.
    Result<GlFrameTimes> bench(const Scene& scene, int frames, const CameraPath* path, Image* lastFrame);
    // Warnings about what GL does not draw (procedural, bump, ...), each once since the last call.
    std::vector<std::string> takeMessages();

private:
    struct Impl;
    explicit GlBench(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// LP_NUM_THREADS for llvmpipe: set from `threads` when > 0 (before the context exists). The value
// in effect: the variable's number (0: llvmpipe rasterizes on the calling thread), -1 when unset
// (llvmpipe then starts one rasterizer thread per CPU); as JSON, the number or "default".
void setLlvmpipeThreads(int threads);
int llvmpipeThreads();
std::string llvmpipeThreadsJson();

// `texview bench SCENE --gl`: one JSON line shaped like the CPU bench's, plus "renderer";
// `outPng` (optional) receives the last frame. Returns the exit status: 2 for bad input
// (including an image texture that does not load), 1 when GL fails.
int runGlBench(const std::string& scenePath, int frames, int threads, const std::string& pathFile,
               const std::vector<std::string>& sets, const std::string& outPng);

}  // namespace texview::app
