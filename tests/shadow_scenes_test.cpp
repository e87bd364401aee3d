// Which scenes cast shadows (issue 27, docs/shadows.md "Which scenes cast shadows"): the example
// scenes a user would expect them in, the viewer's built-in scene and the scene made around a
// model opened on its own, each checked by its pixels: with its shadows it has floor pixels that
// are clearly darker than the same frame without them.
#include <texview/model_import.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include "document.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <filesystem>

using namespace texview;

namespace {

// Pixels of object `receiver` at least 25 % darker (in the sum of their channels) with the
// scene's shadows than without them, at a small size.
int shadowedPixels(Scene s, int receiver) {
    s.render.width = 96, s.render.height = 54, s.render.threads = 2;
    REQUIRE(s.light.shadows);
    Renderer a, b;
    Framebuffer with, without;
    a.render(s, with);
    s.light.shadows = false;
    b.render(s, without);
    int n = 0;
    for (int y = 0; y < with.height; ++y)
        for (int x = 0; x < with.width; ++x) {
            if (with.objectId[with.index(x, y)] != receiver) continue;
            const auto sum = [&](const Framebuffer& f) {
                const std::uint32_t c = f.color[f.index(x, y)];
                return int(c & 0xff) + int((c >> 8) & 0xff) + int((c >> 16) & 0xff);
            };
            n += 4 * sum(with) < 3 * sum(without);
        }
    return n;
}

}  // namespace

TEST_CASE("the example scenes with objects on a floor cast shadows, and show them", "[shadow][scenes]") {
    for (const char* name : {"default", "shapes", "bump", "detail", "procedural", "projections", "materials", "knot", "teapot"}) {
        INFO(name);
        Result<Scene> s = loadScene(test::sourcePath(std::string("assets/scenes/") + name + ".json"));
        REQUIRE(s.ok());
        CHECK(s->light.shadows);
    }
    // The viewer's start scene: the globe and the others' shadows on the tiled floor (object 0).
    Result<Scene> d = loadScene(test::sourcePath("assets/scenes/default.json"));
    REQUIRE(d.ok());
    CHECK(shadowedPixels(*d, 0) > 40);
    // Those left without, each for a reason docs/shadows.md gives: one plane and nothing to cast
    // (checker-plane, grazing), the SPEC §7 study layout (grid50), the soak's stress scene.
    for (const char* name : {"checker-plane", "grazing", "grid50", "stress2000"}) {
        INFO(name);
        Result<Scene> s = loadScene(test::sourcePath(std::string("assets/scenes/") + name + ".json"));
        REQUIRE(s.ok());
        CHECK_FALSE(s->light.shadows);
    }
}

TEST_CASE("the viewer's built-in scene casts shadows on its floor", "[shadow][scenes][viewer]") {
    const Scene s = app::builtinScene();
    REQUIRE(s.objects.size() == 3);
    CHECK(shadowedPixels(s, 0) > 20);
}

TEST_CASE("the scene made around a model opened on its own casts the model's shadow on the ground", "[shadow][scenes][model_import]") {
    Result<Scene> s = sceneAroundModel(test::sourcePath("tests/models/box_binary.stl"));
    REQUIRE(s);
    REQUIRE(s->objects.size() == 2);
    CHECK(shadowedPixels(*s, 0) > 20);  // object 0: the ground
}
