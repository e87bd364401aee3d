// Shadows (SPEC §9): the cube map against the traced truth, its bias failure modes, PCSS, the
// cache, the ambient term kept, and the lookup's geometry (engine/src/shadow.cpp).
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include "shadow.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace texview;

namespace {

// A floor, a ball over it and a light above: the ball's shadow falls around the floor's centre.
Scene ballScene(int width = 96, int height = 72) {
    Scene s;
    s.camera.position = {0, -9, 7};
    s.camera.target = {0, 0, 0};
    s.camera.near = 0.5f;
    s.camera.far = 50;
    s.light.position = {0.5f, -0.5f, 9};
    s.light.shadows = true;
    s.render.width = width;
    s.render.height = height;
    s.render.shading = Shading::Phong;
    s.render.threads = 2;
    Object floor;
    floor.shape = Shape::Plane;
    floor.scale = {5, 5, 1};
    floor.segments = 4;
    floor.material.color = {0.8f, 0.8f, 0.8f};
    floor.material.ks = 0;
    Object ball;
    ball.shape = Shape::Sphere;
    ball.position = {0, 0, 2};
    ball.material.ks = 0;
    s.objects = {floor, ball};
    return s;
}

Framebuffer renderOf(const Scene& s) {
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    return fb;
}

int channel(const Framebuffer& fb, int x, int y, int c) { return int((fb.color[fb.index(x, y)] >> (8 * c)) & 0xff); }

// The floor pixel that shows world point p (projected), for probing.
glm::ivec2 pixelOf(const Scene& s, glm::vec3 p) {
    const glm::vec4 c = clipFromWorld(s.camera, s.render.width, s.render.height) * glm::vec4(p, 1);
    return {int((c.x / c.w * 0.5f + 0.5f) * float(s.render.width)), int((0.5f - c.y / c.w * 0.5f) * float(s.render.height))};
}

}  // namespace

TEST_CASE("the cube map's faces follow GL's table and taps cross face edges", "[shadow]") {
    // Each axis direction picks its own face with (sc, tc) = 0.
    for (int f = 0; f < 6; ++f) {
        const CubeCoord c = cubeCoord(kCubeAxis[f] * 3.0f);
        REQUIRE(c.face == f);
        REQUIRE(c.ma == 3);
        REQUIRE(c.sc == 0);
        REQUIRE(c.tc == 0);
    }
    // GL's table: +X has sc = -z, tc = -y; +Y has tc = +z; -Z has sc = -x.
    REQUIRE(cubeCoord({2, 0.5f, 0.25f}).sc == -0.25f);
    REQUIRE(cubeCoord({2, 0.5f, 0.25f}).tc == -0.5f);
    REQUIRE(cubeCoord({0.1f, 2, 0.3f}).tc == 0.3f);
    REQUIRE(cubeCoord({0.1f, 0.2f, -2}).sc == -0.1f);
    // Ties go to the lower axis.
    REQUIRE(cubeCoord({1, 1, 1}).face == 0);
    REQUIRE(cubeCoord({0, -1, 1}).face == 3);
}

TEST_CASE("shadowed and lit pixels agree with the traced shadow rays", "[shadow][reference]") {
    Scene s = ballScene();
    const Framebuffer mapped = renderOf(s);
    Framebuffer truth;
    renderReference(s, truth);
    // Under the ball, the floor shows the ambient term only; far from it, the full light.
    const glm::ivec2 under = pixelOf(s, {0.05f, -0.05f, 0}), away = pixelOf(s, {-3.5f, -3.5f, 0});
    REQUIRE(mapped.objectId[mapped.index(under.x, under.y)] == 0);
    REQUIRE(channel(mapped, under.x, under.y, 0) == int(std::lround(0.8 * 0.1 * 255)));  // albedo * ka * ambient
    REQUIRE(channel(truth, under.x, under.y, 0) == channel(mapped, under.x, under.y, 0));
    REQUIRE(channel(mapped, away.x, away.y, 0) > 100);
    REQUIRE(std::abs(channel(mapped, away.x, away.y, 0) - channel(truth, away.x, away.y, 0)) <= 1);

    // Over the whole frame the map's shadow matches the truth's but for its edge: far closer than
    // the frame without shadows is.
    const ImageError withShadows = measureError(mapped, truth);
    s.light.shadows = false;
    const ImageError without = measureError(renderOf(s), truth);
    INFO("PSNR with shadows " << withShadows.psnrInterior << " dB, without " << without.psnrInterior);
    REQUIRE(withShadows.psnrInterior > 35);
    REQUIRE(without.psnrInterior < 25);
    REQUIRE(withShadows.overInterior < 0.02);
}

TEST_CASE("a shadow keeps the ambient term under every shading model", "[shadow]") {
    for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong}) {
        Scene s = ballScene();
        s.render.shading = shading;
        s.objects[0].segments = 16;
        const Framebuffer fb = renderOf(s);
        const glm::ivec2 under = pixelOf(s, {0.05f, -0.05f, 0});
        INFO(toString(shading));
        REQUIRE(channel(fb, under.x, under.y, 0) == int(std::lround(0.8 * 0.1 * 255)));
    }
}

TEST_CASE("with no bias the floor shadows itself (acne), the default bias does not", "[shadow][bias]") {
    // A grazing light over a floor: nothing casts on it but the floor itself and a pebble whose
    // shadow falls past the floor's edge (a floor alone could take no shadow, and is lit whole).
    Scene s = ballScene();
    s.objects[1].position = {-5.5f, 4.5f, 0.3f};
    s.objects[1].scale = glm::vec3(0.2f);
    s.light.position = {-6, 0, 2.5f};
    s.render.shadow.kernel = 1;
    s.render.shadow.resolution = 256;
    s.light.shadows = false;
    const Framebuffer plain = renderOf(s);
    s.light.shadows = true;
    const Framebuffer biased = renderOf(s);
    s.render.shadow.normalOffset = 0;  // the depth bias alone holds too
    const Framebuffer depthBiased = renderOf(s);
    s.render.shadow.bias = 0;
    s.render.shadow.slopeBias = 0;
    s.render.shadow.normalOffset = 0;
    const Framebuffer acne = renderOf(s);
    std::size_t floorPixels = 0, acnePixels = 0, biasedPixels = 0, depthBiasedPixels = 0;
    for (std::size_t i = 0; i < plain.color.size(); ++i) {
        if (plain.objectId[i] != 0) continue;
        ++floorPixels;
        acnePixels += acne.color[i] != plain.color[i];
        biasedPixels += biased.color[i] != plain.color[i];
        depthBiasedPixels += depthBiased.color[i] != plain.color[i];
    }
    INFO(acnePixels << " of " << floorPixels << " floor pixels with acne; " << biasedPixels << " with the default bias");
    REQUIRE(floorPixels > 2000);
    REQUIRE(acnePixels > floorPixels / 10);
    REQUIRE(biasedPixels == 0);
    REQUIRE(depthBiasedPixels == 0);
}

TEST_CASE("a larger light widens the penumbra (PCSS), as it does in the truth", "[shadow][pcss]") {
    // The floor's pixels between shadow and light: neither the ambient floor nor fully lit.
    const auto penumbra = [](const Framebuffer& fb) {
        std::size_t n = 0;
        for (std::size_t i = 0; i < fb.color.size(); ++i) {
            if (fb.objectId[i] != 0) continue;
            const int red = int(fb.color[i] & 0xff);
            n += red > 30 && red < 130;
        }
        return n;
    };
    std::size_t last = 0, lastTruth = 0;
    for (float radius : {0.0f, 0.5f, 1.5f}) {
        Scene s = ballScene();
        s.light.radius = radius;
        const Framebuffer mapped = renderOf(s);
        const std::size_t width = penumbra(mapped);
        Framebuffer truth;
        renderReference(s, truth);
        const std::size_t truthWidth = penumbra(truth);
        const double psnr = measureError(mapped, truth).psnrInterior;
        INFO("radius " << radius << ": " << width << " penumbra pixels, the truth " << truthWidth << "; PSNR " << psnr << " dB");
        // Wider with each larger light, and within a factor of 1.6 of the truth's penumbra (26
        // against 17 at radius 0.5, 79 against 58 at 1.5: the blockers' mean depth still mixes
        // the rim with the ball's nearer parts within their reach; before the search counted only
        // blockers that can reach the pixel, 36 and 97).
        if (radius > 0) {
            REQUIRE(width > last);
            REQUIRE(truthWidth > lastTruth);
            REQUIRE(double(width) > 0.75 * double(truthWidth));
            REQUIRE(double(width) < 1.6 * double(truthWidth));
            REQUIRE(psnr > 35);
        }
        last = width;
        lastTruth = truthWidth;
    }
}

TEST_CASE("the map is drawn again only when the light or a caster changes", "[shadow][cache]") {
    Scene s = ballScene(48, 36);
    Renderer r;
    Framebuffer fb;
    REQUIRE(r.render(s, fb).shadowMapRendered);
    REQUIRE(r.shadowMapRenders() == 1);
    // The camera flies: nothing drawn again, the same shadow.
    View view = viewOf(s);
    view.camera.position = {3, -8, 6};
    REQUIRE_FALSE(r.render(s, view, fb).shadowMapRendered);
    s.render.shadow.bias = 2;          // read at lookup: no new map
    s.render.shadow.kernel = 5;
    s.light.radius = 0.5f;
    s.objects[1].material.color = {0, 1, 0};
    REQUIRE_FALSE(r.render(s, fb).shadowMapRendered);
    REQUIRE(r.shadowMapRenders() == 1);
    s.objects[1].position.x += 0.5f;   // a caster moves
    REQUIRE(r.render(s, fb).shadowMapRendered);
    s.light.position.y += 1;           // the light moves
    REQUIRE(r.render(s, fb).shadowMapRendered);
    s.render.shadow.resolution = 256;  // another map
    REQUIRE(r.render(s, fb).shadowMapRendered);
    s.objects[1].segments = 12;        // another tessellation
    REQUIRE(r.render(s, fb).shadowMapRendered);
    REQUIRE(r.shadowMapRenders() == 5);
    REQUIRE_FALSE(r.render(s, fb).shadowMapRendered);
    // The faces' debug image: 4R x 3R, the ball dark-to-white on -Z (below the light).
    const Image faces = r.shadowMapImage(1024);
    REQUIRE(faces.width == 4 * 256);
    REQUIRE(faces.height == 3 * 256);
}

TEST_CASE("objects no shadow can reach are lit whole, through the same kernels as without shadows", "[shadow]") {
    // The ball over the floor: the floor may take its shadow, the ball (convex, nothing between it
    // and the light) cannot, and draws exactly as without shadows.
    Scene s = ballScene(64, 48);
    Scene plain = s;
    plain.light.shadows = false;
    const Framebuffer a = renderOf(s), b = renderOf(plain);
    std::size_t ball = 0, floorChanged = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        if (a.objectId[i] == 1) {
            REQUIRE(a.color[i] == b.color[i]);
            ++ball;
        }
        floorChanged += a.objectId[i] == 0 && a.color[i] != b.color[i];
    }
    REQUIRE(ball > 40);
    REQUIRE(floorChanged > 20);  // its shadow
    // A box put between the light and the ball shadows the ball: it is shaded with vis again.
    Object box;
    box.shape = Shape::Cube;
    box.position = {0.3f, -0.3f, 5};
    box.scale = {0.6f, 0.6f, 0.1f};
    s.objects.push_back(box);
    plain.objects.push_back(box);
    const Framebuffer c = renderOf(s), d = renderOf(plain);
    std::size_t ballChanged = 0;
    for (std::size_t i = 0; i < c.color.size(); ++i) ballChanged += c.objectId[i] == 1 && c.color[i] != d.color[i];
    REQUIRE(ballChanged > 10);
}

TEST_CASE("without light.shadows the frame is the same whatever the shadow settings", "[shadow]") {
    Scene s = ballScene(48, 36);
    s.light.shadows = false;
    const Framebuffer a = renderOf(s);
    s.render.shadow.resolution = 16;
    s.render.shadow.kernel = 15;
    s.light.radius = 3;
    const Framebuffer b = renderOf(s);
    REQUIRE(a.color == b.color);
    // And with shadows but nothing to cast one (the light beside a lone ball), lit as before
    // within rounding.
    s.light.shadows = true;
    s.objects.erase(s.objects.begin());
    s.light.radius = 0;
    s.render.shadow = ShadowSettings{};
    Scene plain = s;
    plain.light.shadows = false;
    const Framebuffer lit = renderOf(s), unlit = renderOf(plain);
    int worst = 0;
    for (std::size_t i = 0; i < lit.color.size(); ++i)
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, std::abs(int((lit.color[i] >> (8 * c)) & 0xff) - int((unlit.color[i] >> (8 * c)) & 0xff)));
    REQUIRE(worst <= 1);
}
