// Golden images: small renders of the example scenes against committed references.
// Tolerance: 2/255 per channel, and at most 0.2% of pixels beyond it (float summation order may
// differ between compilers). On failure the actual image and a diff land in the test output folder.
// TEXVIEW_UPDATE_GOLDEN=1 rewrites the references (look at them before committing).
#include "support.h"

#include <texview/renderer.h>

#include <catch2/catch.hpp>

#include <cstdlib>

using namespace texview;

namespace {

void checkGolden(const std::string& scenePath, const std::vector<std::string>& sets, const std::string& name) {
    Result<Scene> scene = loadScene(test::sourcePath(scenePath), sets);
    REQUIRE(scene.ok());
    Renderer r;
    Framebuffer fb;
    r.render(*scene, fb);
    const Image actual = toImage(fb);
    const std::string refPath = test::sourcePath("tests/golden/" + name + ".png");
    if (std::getenv("TEXVIEW_UPDATE_GOLDEN")) REQUIRE(writePng(refPath, actual).empty());
    Result<Image> expected = loadImage(refPath);
    if (!expected) writePng(test::outPath(name + ".actual.png"), actual);
    REQUIRE(expected.ok());
    const test::ImageDiff d = test::compareImages(actual, *expected, 2, name);
    INFO("diff image: " << d.diffPath << ", max channel difference " << d.maxChannelDiff);
    CHECK(d.pixelsOver <= std::size_t(actual.width * actual.height) / 500);
}

}  // namespace

// These three pin the raster and shading pipeline, so they draw shapes.json without the shadows
// it casts since issue 27 (the shadows are measured against the traced truth in shadow_test.cpp;
// the fourth golden below has them): their images are the ones from before.
TEST_CASE("shapes.json matches its golden image", "[golden]") {
    checkGolden("assets/scenes/shapes.json", {"render.width=192", "render.height=108", "render.threads=1", "light.shadows=false"},
                "shapes_192x108");
}

TEST_CASE("shapes.json with flat and Gouraud shading matches its golden images", "[golden]") {
    checkGolden("assets/scenes/shapes.json",
                {"render.width=192", "render.height=108", "render.shading=flat", "light.shadows=false"}, "shapes_flat_192x108");
    checkGolden("assets/scenes/shapes.json",
                {"render.width=192", "render.height=108", "render.shading=gouraud", "light.shadows=false"},
                "shapes_gouraud_192x108");
}

// The scene as it is, with its shadows (the cube map at the scene's settings).
TEST_CASE("shapes.json with its shadows matches its golden image", "[golden][shadow]") {
    checkGolden("assets/scenes/shapes.json", {"render.width=192", "render.height=108", "render.threads=1"},
                "shapes_shadows_192x108");
}

// render() leaves an empty tile alone when it already holds the background (Framebuffer::
// clearTiles): a frame drawn into a framebuffer that held other frames must equal a fresh one,
// whatever the earlier frames covered or cleared, and whatever was written outside render()
// once invalidateTiles() is called.
TEST_CASE("a framebuffer reused across changing frames ends as a fresh one", "[golden]") {
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/study/cube50.json"), {"render.width=640", "render.height=360"});
    REQUIRE(scene.ok());
    Scene moved = *scene;
    for (Object& o : moved.objects) o.position += glm::vec3(2.5f, 0.5f, 0);  // uncovers and covers tiles
    Scene redder = moved;
    redder.render.background = {0.6f, 0.1f, 0.1f};
    Scene debug = moved;
    debug.render.debug = DebugView::Depth;

    Renderer r;
    const auto fresh = [&](const Scene& s) {
        Framebuffer fb;
        r.render(s, fb);
        return fb;
    };
    const auto same = [](const Framebuffer& a, const Framebuffer& b) {
        return a.color == b.color && a.objectId == b.objectId &&
               std::equal(a.depth.begin(), a.depth.end(), b.depth.begin(), b.depth.end());
    };
    Framebuffer reused;
    std::size_t skipped = 0;
    for (const Scene* s : {&*scene, &moved, &*scene, &redder, &moved, &debug, &*scene, &*scene}) {
        r.render(*s, reused);
        const Framebuffer expected = fresh(*s);
        CHECK(same(reused, expected));
        for (std::uint32_t held : reused.clearTiles) skipped += held != 0;
    }
    CHECK(skipped > 0);  // the reuse did skip tiles, so the check above tests something

    // Pixels written outside render(): invalidateTiles() makes the next frame rewrite them.
    std::fill(reused.color.begin(), reused.color.end(), 0x12345678u);
    reused.invalidateTiles();
    r.render(*scene, reused);
    CHECK(same(reused, fresh(*scene)));
}
