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

Framebuffer renderWith(const std::string& scenePath, int threads, const std::vector<std::string>& sets) {
    std::vector<std::string> all = sets;
    all.push_back("render.threads=" + std::to_string(threads));
    Result<Scene> scene = loadScene(test::sourcePath(scenePath), all);
    REQUIRE(scene.ok());
    Renderer renderer;
    Framebuffer fb;
    renderer.render(*scene, fb);
    // A second frame on the same renderer reuses its worker pool, meshes and textures.
    renderer.render(*scene, fb);
    return fb;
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

}  // namespace

TEST_CASE("every example scene renders the same pixels, ids and depth with 1, 2, 3 and 8 threads", "[threads]") {
    const std::vector<std::string> small = {"render.width=160", "render.height=90"};
    for (const char* scene : {"assets/scenes/default.json", "assets/scenes/shapes.json", "assets/scenes/procedural.json",
                              "assets/scenes/bump.json", "assets/scenes/grid50.json"}) {
        INFO(scene);
        const Framebuffer one = renderWith(scene, 1, small);
        for (int threads : {2, 3, 8}) {
            INFO(threads << " threads");
            requireSameFrame(one, renderWith(scene, threads, small));
        }
    }
}

TEST_CASE("frames with more tiles than threads and Phong, trilinear and debug views agree across thread counts",
          "[threads]") {
    for (const std::vector<std::string>& sets :
         {std::vector<std::string>{"render.width=333", "render.height=201", "render.shading=phong", "render.filter=trilinear"},
          std::vector<std::string>{"render.width=200", "render.height=120", "render.debug=overdraw"},
          std::vector<std::string>{"render.width=200", "render.height=120", "render.texcoords=subdivided"}}) {
        INFO(sets[2]);
        requireSameFrame(renderWith("assets/scenes/default.json", 1, sets),
                         renderWith("assets/scenes/default.json", 4, sets));
    }
}
