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

TEST_CASE("shapes.json matches its golden image", "[golden]") {
    checkGolden("assets/scenes/shapes.json", {"render.width=192", "render.height=108", "render.threads=1"}, "shapes_192x108");
}

TEST_CASE("shapes.json with flat and Gouraud shading matches its golden images", "[golden]") {
    checkGolden("assets/scenes/shapes.json",
                {"render.width=192", "render.height=108", "render.shading=flat"}, "shapes_flat_192x108");
    checkGolden("assets/scenes/shapes.json",
                {"render.width=192", "render.height=108", "render.shading=gouraud"}, "shapes_gouraud_192x108");
}
