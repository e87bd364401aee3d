// render.shadow.resolution "auto" (texview/shadow_fit.h, docs/scene-format.md "Shadows"): the
// fit of the map's resolution to the receivers' footprint on screen, its powers of two and
// hysteresis, the cache drawing the map once in a fly-through, and the scene file's field.
#include <texview/renderer.h>
#include <texview/scene.h>
#include <texview/shadow_fit.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace texview;

namespace {

// A floor seen straight from above, a ball on it under the light: at 320 x 180 and fov 60 every
// point of the floor in view is 10 from the camera and 20 from the light along z.
Scene topView() {
    Scene s;
    s.camera.position = {0, 0, 10};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 1, 0};
    s.camera.fovYDeg = 60;
    s.camera.near = 0.5f;
    s.camera.far = 100;
    s.light.position = {0, 0, 20};
    s.light.shadows = true;
    s.render.width = 320;
    s.render.height = 180;
    s.render.threads = 2;
    s.render.shadow.autoResolution = true;
    Object floor;
    floor.shape = Shape::Plane;
    floor.scale = {100, 100, 1};
    floor.segments = 2;
    Object ball;
    ball.shape = Shape::Sphere;
    ball.position = {0, 0, 1};
    ball.scale = {0.5f, 0.5f, 0.5f};
    s.objects = {floor, ball};
    return s;
}

std::vector<ShadowBound> boundsOf(const Scene& s) {
    std::vector<ShadowBound> b;
    for (const Object& o : s.objects) b.push_back(shadowBoundOf(o));
    return b;
}

}  // namespace

TEST_CASE("shadowTexelFit: one texel a pixel at the nearest receiver, z H / (d tan(fovY/2))", "[shadow][fit]") {
    Scene s = topView();
    s.objects.resize(1);  // the floor alone: every point in view at d = 10, z = 20
    const float want = 20.0f * 180.0f / (10.0f * std::tan(glm::radians(30.0f)));
    REQUIRE(shadowTexelFit(s, viewOf(s), boundsOf(s), nullptr) == Approx(want).epsilon(1e-4));
    // "auto" aims at the fit times the filter's width, so that the kernel spans about a pixel.
    REQUIRE(autoShadowTarget(s, viewOf(s), boundsOf(s), nullptr) == Approx(3 * want).epsilon(1e-4));  // PCF 3
    s.render.shadow.kernel = 5;
    REQUIRE(autoShadowTarget(s, viewOf(s), boundsOf(s), nullptr) == Approx(5 * want).epsilon(1e-4));
    s.render.shadow.kernel = 3;
    // Twice the frame's height, twice the texels; the camera twice as far, half of them.
    View tall = viewOf(s);
    tall.width = 640, tall.height = 360;
    REQUIRE(shadowTexelFit(s, tall, boundsOf(s), nullptr) == Approx(2 * want).epsilon(1e-4));
    View far = viewOf(s);
    far.camera.position.z = 20;
    far.camera.far = 200;
    s.light.position.z = 30;  // z = 30 at the floor, d = 20
    REQUIRE(shadowTexelFit(s, far, boundsOf(s), nullptr) == Approx(30.0f * 180.0f / (20.0f * std::tan(glm::radians(30.0f)))).epsilon(1e-4));
    // Nothing in view (the camera looks up, away from the floor): no fit.
    View up = viewOf(s);
    up.camera.target = {0, 0, 20};
    REQUIRE(shadowTexelFit(s, up, boundsOf(s), nullptr) == 0);
    // Objects that are not receivers do not count.
    const std::vector<char> none(1, 0);
    REQUIRE(shadowTexelFit(s, viewOf(s), boundsOf(s), &none) == 0);
}

TEST_CASE("shadowTexelFit: a ball nearer the camera than the floor asks for more texels", "[shadow][fit]") {
    Scene s = topView();
    Scene floor = s;
    floor.objects.resize(1);
    const float floorOnly = shadowTexelFit(floor, viewOf(floor), boundsOf(floor), nullptr);
    REQUIRE(shadowTexelFit(s, viewOf(s), boundsOf(s), nullptr) > floorOnly);  // the floor and the ball
    // The ball's top is 8.5 from the camera, 18.5 from the light: more than the floor's 20 / 10.
    s.objects[0].scale = {0, 0, 0};  // the floor draws nothing (a degenerate transform)
    const float ball = shadowTexelFit(s, viewOf(s), boundsOf(s), nullptr);
    const float top = 18.5f * 180.0f / (8.5f * std::tan(glm::radians(30.0f)));
    REQUIRE(ball > floorOnly);
    REQUIRE(ball == Approx(top).epsilon(0.02));  // its bounding sphere is 1 % larger than the ball
}

TEST_CASE("autoShadowResolution: the nearest power of two in [256, 2048], kept within 2x of the last", "[shadow][fit]") {
    REQUIRE(autoShadowResolution(1000, 0) == 1024);
    REQUIRE(autoShadowResolution(1500, 0) == 2048);  // log2 1500 = 10.55
    REQUIRE(autoShadowResolution(1400, 0) == 1024);
    REQUIRE(autoShadowResolution(10, 0) == 256);
    REQUIRE(autoShadowResolution(1e9f, 0) == 2048);
    REQUIRE(autoShadowResolution(0, 0) == 1024);     // no receiver in view: the fixed default
    REQUIRE(autoShadowResolution(0, 512) == 512);    // or what was drawn
    // Hysteresis: 1024 holds from just over 512 to just under 2048.
    REQUIRE(autoShadowResolution(1900, 1024) == 1024);
    REQUIRE(autoShadowResolution(530, 1024) == 1024);
    REQUIRE(autoShadowResolution(2100, 1024) == 2048);
    REQUIRE(autoShadowResolution(500, 1024) == 512);
    REQUIRE(autoShadowResolution(5000, 2048) == 2048);
    REQUIRE(autoShadowResolution(1100, 2048) == 2048);
    REQUIRE(autoShadowResolution(1000, 2048) == 1024);
    REQUIRE(autoShadowResolution(100, 256) == 256);
}

TEST_CASE("auto: a fly-through draws the map once unless the footprint changes 2x", "[shadow][fit][cache]") {
    Scene s = topView();
    s.render.width = 96, s.render.height = 54;  // fit 187: 256
    s.render.shadow.kernel = 1;                  // "auto" aims at the fit times the kernel
    Renderer r;
    Framebuffer fb;
    View view = viewOf(s);
    REQUIRE(r.render(s, view, fb).shadowMapRendered);
    REQUIRE(r.shadowMapResolution() == 256);
    REQUIRE(shadowResolutionFor(s, view) == 256);
    // The camera comes down from 10 to 6 (the fit 187 -> 347, under 2 x 256) and sideways: no new map.
    for (int k = 1; k <= 8; ++k) {
        view.camera.position = {0.1f * float(k), 0, 10 - 0.5f * float(k)};
        view.camera.target = {0.1f * float(k), 0, 0};
        REQUIRE_FALSE(r.render(s, view, fb).shadowMapRendered);
    }
    REQUIRE(r.shadowMapRenders() == 1);
    REQUIRE(r.shadowMapResolution() == 256);
    // Down to 2 (fit 1310 for the floor, more for the ball): a finer map, drawn once ...
    view.camera.position.z = 2;
    REQUIRE(r.render(s, view, fb).shadowMapRendered);
    const int close = r.shadowMapResolution();
    REQUIRE(close >= 1024);
    REQUIRE(r.shadowMapRenders() == 2);
    // ... and kept while the camera hovers there.
    for (float z : {2.2f, 1.9f, 2.4f, 2.0f}) {
        view.camera.position.z = z;
        REQUIRE_FALSE(r.render(s, view, fb).shadowMapRendered);
    }
    REQUIRE(r.shadowMapResolution() == close);
    // Back up at 10: the coarse map again.
    view.camera.position = {0, 0, 10};
    view.camera.target = {0, 0, 0};
    REQUIRE(r.render(s, view, fb).shadowMapRendered);
    REQUIRE(r.shadowMapResolution() == 256);
    REQUIRE(r.shadowMapRenders() == 3);
}

TEST_CASE("auto draws the pixels of the fixed resolution it chose", "[shadow][fit][pixels]") {
    Scene s = topView();
    s.render.width = 96, s.render.height = 54;
    s.camera.position = {1, -3, 4};
    Renderer a;
    Framebuffer autoFb;
    a.render(s, autoFb);
    const int chosen = a.shadowMapResolution();
    REQUIRE(chosen == shadowResolutionFor(s, viewOf(s)));
    REQUIRE(chosen > 256);
    Scene fixed = s;
    fixed.render.shadow.autoResolution = false;
    fixed.render.shadow.resolution = chosen;
    Renderer b;
    Framebuffer fixedFb;
    b.render(fixed, fixedFb);
    REQUIRE(autoFb.color == fixedFb.color);
    // and another resolution differs (the shadow's edge moves): the comparison can fail
    fixed.render.shadow.resolution = chosen / 4;
    Renderer c;
    c.render(fixed, fixedFb);
    REQUIRE(autoFb.color != fixedFb.color);
}

TEST_CASE("render.shadow.resolution \"auto\" is read, checked and saved", "[shadow][fit][scene]") {
    const Result<Scene> s = test::parse(R"({"light": {"shadows": true}, "render": {"shadow": {"resolution": "auto"}}})");
    REQUIRE(s.ok());
    REQUIRE(s->render.shadow.autoResolution);
    REQUIRE(s->render.shadow.resolution == 1024);  // kept for when "auto" is turned off
    const std::string saved = sceneToJson(*s);
    REQUIRE(saved.find(R"("resolution": "auto")") != std::string::npos);
    const Result<Scene> back = test::parse(saved);
    REQUIRE(back.ok());
    REQUIRE(back->render.shadow.autoResolution);
    REQUIRE_FALSE(test::parse(R"({"render": {"shadow": {"resolution": 512}}})")->render.shadow.autoResolution);
    REQUIRE(test::errorOf(R"({"render": {"shadow": {"resolution": "fine"}}})") ==
            "scene.json: render.shadow.resolution: must be \"auto\" or an integer in [16,4096], got \"fine\"");
    REQUIRE(sceneToJson(Scene{}).find("shadow") == std::string::npos);  // old scenes save as before
}
