// The reference ray caster (issue 8): pixels computed here by hand from SPEC §1-§4 (hit points,
// exact normals, texture coordinates, the near/far cut, culling, the two-sided plane), its tile
// culling against an exhaustive cast, its agreement with a finely tessellated Phong raster, and
// the error measures the study reports.
#include "support.h"

#include <texview/image.h>
#include <texview/reference.h>
#include <texview/renderer.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <string>

using namespace texview;

namespace {

// A light on the view axis behind the camera: L = V = H = -view direction at the centre hit, so
// SPEC §3 there is albedo * (ka ambient + kd) + ks.
Scene axisScene(glm::vec3 eye, glm::vec3 up = {0, 0, 1}) {
    Scene s = test::tinyScene(65, 49);  // odd sizes: the centre pixel's ray is the view axis
    s.camera.position = eye;
    s.camera.up = up;
    s.camera.near = 0.1f;
    s.camera.far = 100;
    s.light.position = eye * 3.0f;
    s.light.ambient = glm::vec3(0.1f);
    s.render.background = {0, 0, 1};
    return s;
}

Object plain(Shape shape, glm::vec3 color) {
    Object o;
    o.shape = shape;
    o.material.color = color;
    o.material.ka = 1;
    o.material.kd = 0.8f;
    o.material.ks = 0.5f;
    return o;
}

glm::ivec3 bytesAt(const Framebuffer& fb, int x, int y) {
    const glm::u8vec4 p = fb.pixel(x, y);
    return {p.r, p.g, p.b};
}

glm::ivec3 expectedBytes(glm::vec3 c) {
    c = glm::clamp(c, 0.0f, 1.0f);
    return {int(c.r * 255 + 0.5f), int(c.g * 255 + 0.5f), int(c.b * 255 + 0.5f)};
}

}  // namespace

TEST_CASE("reference: the view axis meets each shape's near side, lit by SPEC 3 with the exact normal", "[reference]") {
    const glm::vec3 c{0.5f, 0.4f, 0.3f};
    const glm::ivec3 lit = expectedBytes(c * (0.1f + 0.8f) + glm::vec3(0.5f));  // (242, 219, 196)
    REQUIRE(lit == glm::ivec3(242, 219, 196));
    struct Case {
        Shape shape;
        glm::vec3 eye, up;
    };
    // Sphere from -y, cube from +x, cylinder from above (its cap) and from the side.
    for (const Case& k : {Case{Shape::Sphere, {0, -5, 0}, {0, 0, 1}}, Case{Shape::Cube, {5, 0, 0}, {0, 0, 1}},
                          Case{Shape::Cylinder, {0, 0, 5}, {0, 1, 0}}, Case{Shape::Cylinder, {0, -5, 0}, {0, 0, 1}},
                          Case{Shape::Plane, {0, 0, 5}, {0, 1, 0}}}) {
        Scene s = axisScene(k.eye, k.up);
        s.objects.push_back(plain(k.shape, c));
        Framebuffer fb;
        renderReference(s, fb);
        INFO(toString(k.shape) << " seen from " << k.eye.x << "," << k.eye.y << "," << k.eye.z);
        REQUIRE(bytesAt(fb, 32, 24) == lit);
        REQUIRE(fb.objectId[fb.index(32, 24)] == 0);
        REQUIRE(bytesAt(fb, 0, 0) == glm::ivec3(0, 0, 255));  // background in the corner
        REQUIRE(fb.objectId[fb.index(0, 0)] == -1);
        // Window depth of view depth 4 (the surface one unit in front of the origin; the plane lies at it).
        const float n = s.camera.near, f = s.camera.far, depth = k.shape == Shape::Plane ? 5.0f : 4.0f;
        const float expected = ((f + n) / (f - n) - 2 * f * n / ((f - n) * depth)) * 0.5f + 0.5f;
        REQUIRE(fb.depth[fb.index(32, 24)] == Approx(expected).epsilon(1e-5));
    }
}

TEST_CASE("reference: a sphere's silhouette sits where the tangent rays run", "[reference]") {
    // Camera at distance 5 from a unit sphere: tangent rays make asin(1/5) with the axis. Along the
    // centre row, pixel x's ray makes atan(|ndc x| tan(fov/2) aspect) with it.
    Scene s = axisScene({0, -5, 0});
    s.objects.push_back(plain(Shape::Sphere, {1, 1, 1}));
    Framebuffer fb;
    renderReference(s, fb);
    const double limit = std::tan(std::asin(1.0 / 5.0)) / std::tan(glm::radians(30.0)) / (65.0 / 49.0);
    for (int x = 0; x < 65; ++x) {
        const double ndc = (x + 0.5) / 65 * 2 - 1;
        if (std::fabs(std::fabs(ndc) - limit) < 1e-4) continue;  // too close to call
        INFO("x = " << x);
        REQUIRE((fb.objectId[fb.index(x, 24)] == 0) == (std::fabs(ndc) < limit));
    }
}

TEST_CASE("reference: the near and far planes cut, and a cut closed shape shows no inside", "[reference]") {
    Scene s = axisScene({0, -5, 0});
    s.objects.push_back(plain(Shape::Sphere, {1, 1, 1}));
    Framebuffer fb;
    // The near side (depth 4 on the axis, rising to 4.8 at the silhouette) is cut; the far side (6)
    // faces away. Where the entry depth exceeds 4.2 (sin of the angle off axis above about 0.15), a ring stays.
    s.camera.near = 4.2f;
    renderReference(s, fb);
    REQUIRE(fb.objectId[fb.index(32, 24)] == -1);
    // Off axis the sphere's entry lies beyond the near plane again: the ring survives.
    bool ring = false;
    for (int x = 0; x < 65; ++x) ring |= fb.objectId[fb.index(x, 24)] == 0;
    REQUIRE(ring);
    s.camera.near = 3.9f;
    renderReference(s, fb);
    REQUIRE(fb.objectId[fb.index(32, 24)] == 0);
    s.camera.far = 3.95f;  // now the whole sphere lies beyond far
    renderReference(s, fb);
    REQUIRE(fb.objectId[fb.index(32, 24)] == -1);
}

TEST_CASE("reference: the plane is two-sided and lit with -N from behind", "[reference]") {
    const glm::vec3 c{0.5f, 0.4f, 0.3f};
    Scene s = axisScene({0, 0, -5}, {0, 1, 0});
    s.objects.push_back(plain(Shape::Plane, c));
    Framebuffer fb;
    renderReference(s, fb);  // light below too: the back side faces it
    REQUIRE(bytesAt(fb, 32, 24) == expectedBytes(c * 0.9f + glm::vec3(0.5f)));
    s.light.position = {0, 0, 10};  // light above: the side we see is dark, ambient only
    renderReference(s, fb);
    REQUIRE(bytesAt(fb, 32, 24) == expectedBytes(c * 0.1f));
}

TEST_CASE("reference: texture coordinates are the exact SPEC 4 ones of the hit point", "[reference]") {
    // An 8 x 3 image with a distinct colour per texel, sampled nearest.
    Image img(8, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 8; ++x) {
            std::uint8_t* t = img.texel(x, y);
            t[0] = std::uint8_t(30 * x), t[1] = std::uint8_t(100 * y), t[2] = 7, t[3] = 255;
        }
    const std::string dir = test::outPath("reference_tex");
    std::filesystem::create_directories(dir);
    REQUIRE(writePng(dir + "/ids.png", img).empty());
    const auto texelColor = [&](int x, int y) {
        const std::uint8_t* t = img.texel(x, y);
        return glm::vec3(t[0], t[1], t[2]) / 255.0f;
    };

    Scene s = axisScene({0, -5, 0});
    s.sourceDir = dir;
    s.render.filter = Filter::Nearest;
    Object o = plain(Shape::Sphere, {1, 1, 1});
    o.material.ks = 0;
    o.rotationDeg = {0, 0, 10};  // the hit (0,-1,0) is at b = 260 degrees in object space
    o.texture.type = TextureType::Image;
    o.texture.image = "ids.png";
    s.objects.push_back(o);
    Framebuffer fb;
    std::vector<std::string> messages;
    renderReference(s, fb, &messages);
    REQUIRE(messages.empty());
    // u = 260/360 = 0.722 -> column 5; v = a/pi = 0.5 -> row 1.5 -> row 1.
    REQUIRE(bytesAt(fb, 32, 24) == expectedBytes(texelColor(5, 1) * 0.9f));

    // The spherical projection of the same point: u = atan2(y,x)/2pi + 0.5 = (-100)/360 + 0.5 = 0.222 -> column 1.
    s.objects[0].texture.projection = Projection::Spherical;
    renderReference(s, fb);
    REQUIRE(bytesAt(fb, 32, 24) == expectedBytes(texelColor(1, 1) * 0.9f));

    // The cube face +x: x' = y, y' = z; scale 2 and offset 0.1 make u = 0.5*2+0.1 = 1.1 -> 0.1 -> column 0,
    // v = 0.5*2+0.1 -> 0.1 -> row 0.
    s.camera.position = {5, 0, 0};
    s.light.position = {15, 0, 0};
    s.objects[0].shape = Shape::Cube;
    s.objects[0].rotationDeg = {0, 0, 0};
    s.objects[0].texture.projection = Projection::Uv;
    s.objects[0].texture.scale = {2, 2};
    s.objects[0].texture.offset = {0.1f, 0.1f};
    renderReference(s, fb);
    REQUIRE(bytesAt(fb, 32, 24) == expectedBytes(texelColor(0, 0) * 0.9f));

    // A missing image: the placeholder, and a message naming the field.
    s.objects[0].texture.image = "missing.png";
    messages.clear();
    renderReference(s, fb, &messages);
    REQUIRE(messages.size() == 1);
    REQUIRE(messages[0].rfind("objects[0].texture.image: ", 0) == 0);
}

TEST_CASE("reference: trilinear takes the pixel's exact footprint from the ray differentials", "[reference]") {
    // A plane facing the camera at distance D with fov 60 on H rows: one pixel spans
    // 2 D tan 30 / H world units, half that in uv. A 64 x 64 one-texel checker seen at 4 texels
    // per pixel must come from mip level 2 (mid grey); bilinear keeps black or white.
    Image img(64, 64);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x) {
            std::uint8_t* t = img.texel(x, y);
            t[0] = t[1] = t[2] = (x + y) % 2 ? 255 : 0, t[3] = 255;
        }
    const std::string dir = test::outPath("reference_tex");
    std::filesystem::create_directories(dir);
    REQUIRE(writePng(dir + "/fine.png", img).empty());
    const double distance = 4.0 / 64.0 * 2.0 * 49.0 / (2.0 * std::tan(glm::radians(30.0)));  // 4 texels per pixel
    Scene s = axisScene({0, 0, float(distance)}, {0, 1, 0});
    s.sourceDir = dir;
    Object o = plain(Shape::Plane, {1, 1, 1});
    o.material.ks = 0;
    o.material.ka = 1;
    o.material.kd = 0;
    s.light.ambient = glm::vec3(1);
    o.texture.type = TextureType::Image;
    o.texture.image = "fine.png";
    o.texture.offset = {0.5f / 64, 0.5f / 64};  // pixel centres on texel centres: bilinear gives pure black or white
    s.objects.push_back(o);
    Framebuffer fb;
    s.render.filter = Filter::Trilinear;
    renderReference(s, fb);
    for (int x = 28; x < 37; ++x) REQUIRE(std::abs(bytesAt(fb, x, 24).r - 128) <= 2);
    s.render.filter = Filter::Bilinear;
    renderReference(s, fb);
    int far = 0;
    for (int x = 28; x < 37; ++x) far += std::abs(bytesAt(fb, x, 24).r - 128) > 40;
    REQUIRE(far >= 5);
}

TEST_CASE("reference: tile culling changes no pixel of an exhaustive cast", "[reference]") {
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/default.json"), {"render.width=96", "render.height=54"});
    REQUIRE(scene.ok());
    Framebuffer fb;
    renderReference(*scene, fb);
    const ReferenceCaster caster(*scene, viewOf(*scene));
    int mismatches = 0;
    for (int y = 0; y < 54; ++y)
        for (int x = 0; x < 96; ++x) {
            int id = -2;
            const glm::vec3 c = caster.castPixel(x, y, &id);
            mismatches += id != fb.objectId[fb.index(x, y)] || expectedBytes(c) != bytesAt(fb, x, y);
        }
    REQUIRE(mismatches == 0);
}

TEST_CASE("reference: a finely tessellated Phong raster agrees with it away from silhouettes", "[reference]") {
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/shapes.json"),
                                    {"render.width=320", "render.height=180", "render.shading=phong"});
    REQUIRE(scene.ok());
    for (Object& o : scene->objects) o.segments = o.shape == Shape::Cube || o.shape == Shape::Plane ? 4 : 256, o.autoSegments = false;
    Framebuffer ref, ras;
    renderReference(*scene, ref);
    Renderer renderer;
    renderer.render(*scene, ras);
    const ImageError e = measureError(ras, ref);
    INFO("psnr interior " << e.psnrInterior << " all " << e.psnrAll);
    REQUIRE(e.psnrInterior > 45);
    REQUIRE(e.overInterior < 0.001);
    // and a coarse flat frame is far off: the measure can fail
    scene->render.shading = Shading::Flat;
    for (Object& o : scene->objects) o.segments = o.shape == Shape::Cube || o.shape == Shape::Plane ? 1 : 6;
    renderer.render(*scene, ras);
    REQUIRE(measureError(ras, ref).psnrInterior < 30);
}

TEST_CASE("reference: PSNR and the over-8 fraction count what they say", "[reference]") {
    Framebuffer a, b;
    a.resize(10, 10);
    b.resize(10, 10);
    std::fill(a.color.begin(), a.color.end(), 0xff000000u);
    std::fill(b.color.begin(), b.color.end(), 0xff000000u);
    std::fill(a.objectId.begin(), a.objectId.end(), 0);
    std::fill(b.objectId.begin(), b.objectId.end(), 0);
    REQUIRE(measureError(a, b).psnrAll == 99);
    // One pixel off by 10 in red: MSE = 100 / 300 per channel sample.
    a.color[a.index(5, 5)] = 0xff00000au;
    ImageError e = measureError(a, b);
    REQUIRE(e.psnrAll == Approx(10 * std::log10(255.0 * 255.0 / (100.0 / 300.0))));
    REQUIRE(e.overAll == Approx(0.01));
    REQUIRE(e.maxAll == 10);
    // Make it a silhouette pixel (another object in the reference): excluded from the interior.
    b.objectId[b.index(5, 5)] = 1;
    e = measureError(a, b);
    REQUIRE(e.psnrInterior == 99);
    REQUIRE(e.interiorPixels == 100 - 9);
    REQUIRE(e.overInterior == 0);
}
