// The parallel frame gives the same pixels at any thread count (architecture.md: batches keep
// object order, every pixel is shaded once). test.sh also runs these under ThreadSanitizer
// (build-tsan, TEXVIEW_TSAN=ON), which is where a data race between the stages would show.
#include "support.h"

#include <texview/renderer.h>

#include <catch2/catch.hpp>

#include <string>
#include <vector>

using namespace texview;

namespace {

// Renders `scenePath` on one renderer at each thread count in turn (so the worker pool grows and
// shrinks, and meshes and textures are built once) and returns the frames.
std::vector<Framebuffer> renderAt(const std::string& scenePath, const std::vector<int>& threads,
                                  const std::vector<std::string>& sets) {
    Result<Scene> scene = loadScene(test::sourcePath(scenePath), sets);
    REQUIRE(scene.ok());
    Renderer renderer;
    std::vector<Framebuffer> frames;
    for (int n : threads) {
        scene->render.threads = n;
        frames.emplace_back();
        renderer.render(*scene, frames.back());
    }
    return frames;
}

void requireSameFrame(const Framebuffer& a, const Framebuffer& b) {
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    std::size_t colour = 0, ids = 0, depth = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        colour += a.color[i] != b.color[i];
        ids += a.objectId[i] != b.objectId[i];
        depth += !(a.depth[i] == b.depth[i]);
    }
    CHECK(colour == 0);
    CHECK(ids == 0);
    CHECK(depth == 0);
}

void requireAllSame(const std::vector<Framebuffer>& frames, const std::vector<int>& threads) {
    for (std::size_t k = 1; k < frames.size(); ++k) {
        INFO(threads[k] << " threads against " << threads[0]);
        requireSameFrame(frames[0], frames[k]);
    }
}

}  // namespace

TEST_CASE("every example scene renders the same pixels, ids and depth with 1, 2, 3 and 8 threads", "[threads]") {
    const std::vector<int> threads = {1, 2, 3, 8, 1};
    for (const char* scene : {"assets/scenes/default.json", "assets/scenes/shapes.json", "assets/scenes/procedural.json",
                              "assets/scenes/bump.json", "assets/scenes/grid50.json"}) {
        INFO(scene);
        requireAllSame(renderAt(scene, threads, {"render.width=160", "render.height=90"}), threads);
    }
}

TEST_CASE("frames with more tiles than threads and Phong, trilinear and debug views agree across thread counts",
          "[threads]") {
    const std::vector<int> threads = {1, 4};
    for (const std::vector<std::string>& sets :
         {std::vector<std::string>{"render.width=333", "render.height=201", "render.shading=phong", "render.filter=trilinear"},
          std::vector<std::string>{"render.width=200", "render.height=120", "render.debug=overdraw"},
          std::vector<std::string>{"render.width=200", "render.height=120", "render.texcoords=subdivided"}}) {
        INFO(sets[2]);
        requireAllSame(renderAt("assets/scenes/default.json", threads, sets), threads);
    }
}
