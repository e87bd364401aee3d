#include <texview/camera.h>
#include <texview/reference.h>
#include <texview/renderer.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace texview;

namespace {

// Pixels that differ from the background: 0 means an empty frame.
std::size_t drawnPixels(const Framebuffer& fb) {
    std::size_t n = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) n += fb.pixel(x, y) != glm::u8vec4(0, 0, 0, 255);
    return n;
}

Scene cubeSeenWith(glm::vec3 up) {
    Scene s = test::tinyScene(32, 24);
    s.camera.position = {0, -5, 2};
    s.camera.up = up;
    Object cube;
    cube.shape = Shape::Cube;
    s.objects.push_back(cube);
    return s;
}

}  // namespace

TEST_CASE("an up vector whose float length under- or overflows gives the view of its direction", "[camera][hostile]") {
    // The validator checks up in double; lookAt squares it in float, where 1e-30 underflows and
    // 1e20 overflows (issue 21, F3).
    Camera unit;
    unit.position = {0, -10, 4};
    unit.up = {1, 0, 1};
    Camera same = unit;
    same.up = {1, 1, 1};
    const struct {
        glm::vec3 up;
        const Camera& direction;
    } cases[] = {{{1e-30f, 0, 1e-30f}, unit}, {{1e20f, 0, 1e20f}, unit}, {{3e38f, 3e38f, 3e38f}, same},
                 {{1e-40f, 0, 1e-40f}, unit}};
    for (const auto& c : cases) {
        Camera cam = unit;
        cam.up = c.up;
        INFO("up " << c.up.x << " " << c.up.y << " " << c.up.z);
        REQUIRE(checkCamera(cam, "camera").empty());
        const glm::mat4 m = viewFromWorld(cam), expected = viewFromWorld(c.direction);
        for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j) {
                REQUIRE(std::isfinite(m[i][j]));
                CHECK(m[i][j] == Approx(expected[i][j]).margin(1e-6));
            }
    }
}

TEST_CASE("scaling up by a power of two leaves the view bit for bit", "[camera]") {
    // So the rescaling that saves 1e-30 cannot move a pixel of an ordinary scene.
    Camera a;
    a.position = {3, -7, 5};
    a.target = {0.5f, 0.25f, -1};
    a.up = {0.3f, -0.1f, 0.9f};
    for (float k : {0x1p-100f, 0x1p-3f, 2.0f, 0x1p90f}) {
        Camera b = a;
        b.up = a.up * k;
        CHECK(viewFromWorld(b) == viewFromWorld(a));
    }
}

TEST_CASE("a tiny or huge up still draws the frame, rasterised and ray cast", "[camera][hostile]") {
    for (glm::vec3 up : {glm::vec3(1e-30f, 0, 1e-30f), glm::vec3(1e20f, 0, 1e20f), glm::vec3(3e38f, 3e38f, 3e38f)}) {
        INFO("up " << up.x << " " << up.y << " " << up.z);
        const Scene s = cubeSeenWith(up);
        REQUIRE(validate(s).empty());
        Renderer renderer;
        Framebuffer fb;
        renderer.render(s, fb);
        CHECK(drawnPixels(fb) > 20);
        Framebuffer ref;
        renderReference(s, ref);
        CHECK(drawnPixels(ref) > 20);
    }
}
