// The reference ray caster (issue 8): pixels computed here by hand from SPEC §1-§4 (hit points,
// exact normals, texture coordinates, the near/far cut, culling, the two-sided plane), its tile
// culling against an exhaustive cast, its agreement with a finely tessellated Phong raster, and
// the error measures the study reports.
#include "support.h"

#include <texview/image.h>
#include <texview/model.h>
#include <texview/reference.h>
#include <texview/renderer.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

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
    // Without the scene's shadows: this measures the tessellation and Phong against the exact
    // surfaces; the shadow map's own error is shadow_test.cpp's.
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/shapes.json"), {"render.width=320", "render.height=180",
                                    "render.shading=phong", "render.msaa=1", "light.shadows=false"});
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

// ---------------------------------------------------------------------------------------------
// The ground truth (issue 17): N x N rays a pixel over its area.

namespace {

// A plane facing a camera on the z axis, lit by the ambient term alone (ka 1, kd 0, ks 0, white
// ambient): every point of it is exactly its colour, so a pixel's truth is that colour times the
// fraction of the pixel it covers, plus the background times the rest.
Scene flatPlaneScene(glm::vec3 color, glm::vec3 background) {
    Scene s = test::tinyScene(64, 48);
    s.camera.position = {0, 0, 5};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 1, 0};
    s.light.ambient = glm::vec3(1);
    s.render.background = background;
    Object o = plain(Shape::Plane, color);
    o.material.kd = 0, o.material.ks = 0;
    o.scale = {3, 3, 1};
    s.objects.push_back(o);
    return s;
}

// The world x on the plane z = 0 that screen column px (pixels, continuous) sees.
double worldXAt(const Scene& s, double px) {
    const double tanHalf = std::tan(glm::radians(double(s.camera.fovYDeg)) / 2);
    const double aspect = double(s.render.width) / double(s.render.height);
    return (px / s.render.width * 2 - 1) * tanHalf * aspect * double(s.camera.position.z);
}

}  // namespace

TEST_CASE("ground truth: a flat-coloured plane gives exactly its colour", "[reference][truth]") {
    const glm::vec3 c{0.3f, 0.55f, 0.8f};
    Scene s = flatPlaneScene(c, {0, 0, 0});
    s.objects[0].scale = {20, 20, 1};  // fills the frame
    GroundTruth t;
    renderGroundTruth(s, 8, t);
    REQUIRE(t.samplesPerAxis == 8);
    int wrong = 0, mixed = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            wrong += bytesAt(t.frame, x, y) != expectedBytes(c) || t.frame.objectId[t.frame.index(x, y)] != 0;
            mixed += t.mixed[t.frame.index(x, y)];
        }
    REQUIRE(wrong == 0);
    REQUIRE(mixed == 0);
}

TEST_CASE("ground truth: a pixel half covered by an edge shows half of each colour", "[reference][truth]") {
    const glm::vec3 c{1, 1, 1}, bg{0, 0, 0};
    Scene s = flatPlaneScene(c, bg);
    const int k = 40;  // the plane's right edge runs down the middle of column 40
    s.objects[0].position.x = float(worldXAt(s, k + 0.5) - 3);
    for (int n : {4, 16}) {
        GroundTruth t;
        renderGroundTruth(s, n, t);
        const int y = 24;
        INFO("n " << n);
        REQUIRE(bytesAt(t.frame, k - 2, y) == glm::ivec3(255));
        REQUIRE(bytesAt(t.frame, k + 2, y) == glm::ivec3(0));
        REQUIRE(std::abs(bytesAt(t.frame, k, y).r - 128) <= 1);  // half the strata either side of the edge
        REQUIRE(t.mixed[t.frame.index(k, y)] == 1);
        REQUIRE(t.mixed[t.frame.index(k - 1, y)] == 0);
        REQUIRE(t.mixed[t.frame.index(k + 1, y)] == 0);
        // The one-ray reference sees the plane or the background there, never a blend.
        Framebuffer one;
        renderReference(s, one);
        const int r = bytesAt(one, k, y).r;
        REQUIRE((r == 0 || r == 255));
    }
    // A quarter of the pixel: the edge at a quarter of column 40.
    s.objects[0].position.x = float(worldXAt(s, k + 0.25) - 3);
    GroundTruth t;
    renderGroundTruth(s, 16, t);
    REQUIRE(std::abs(bytesAt(t.frame, k, 24).r - 64) <= 1);
    REQUIRE(t.frame.objectId[t.frame.index(k, 24)] == -1);  // most of its samples see the background
}

namespace {

// The share of pixel (x, y)'s square on the side n.(p - p0) < 0 of a line, in pixels: the square
// clipped by the half-plane (Sutherland-Hodgman on its four corners) and its area by the
// shoelace formula. Exact, and nothing like the truth's rays, which is the point.
double coveredShare(int x, int y, glm::dvec2 p0, glm::dvec2 n) {
    const glm::dvec2 square[4] = {{x, y}, {x + 1, y}, {x + 1, y + 1}, {x, y + 1}};
    std::vector<glm::dvec2> poly;
    for (int i = 0; i < 4; ++i) {
        const glm::dvec2 a = square[i], b = square[(i + 1) % 4];
        const double da = glm::dot(n, a - p0), db = glm::dot(n, b - p0);
        if (da < 0) poly.push_back(a);
        if ((da < 0) != (db < 0)) poly.push_back(a + (b - a) * (da / (da - db)));
    }
    double area = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const glm::dvec2 a = poly[i], b = poly[(i + 1) % poly.size()];
        area += a.x * b.y - b.x * a.y;
    }
    return std::abs(area) / 2;
}

}  // namespace

TEST_CASE("ground truth: each pixel's share of a straight edge matches the exact area, at any angle",
          "[reference][truth]") {
    // A white plane over black whose one edge crosses the frame at an angle; its truth pixel is
    // the share of the pixel's square the plane covers. The 16 x 16 stratified rays must agree
    // with the exact share: within 0.05 in every pixel (4 standard deviations of the strata's
    // jitter) and within 0.012 on average. Rays on a diagonal (one index for both axes) are far
    // off at 45 degrees; at 0 degrees, an edge 3.25 sixteenths into its column shows rays left
    // on the strata's centres (1/64 too little, in every pixel of the column).
    const Scene base = flatPlaneScene({1, 1, 1}, {0, 0, 0});
    const double tanHalf = std::tan(glm::radians(double(base.camera.fovYDeg)) / 2);
    const double k = base.render.height / (2 * tanHalf * double(base.camera.position.z));  // pixels a world unit
    for (double angle : {0.0, 45.0, -45.0, 30.0, 100.0}) {
        // The edge through the screen point p0, the plane on the side its normal points away from.
        const glm::dvec2 p0{40 + 3.25 / 16, 24.5};
        const double a = glm::radians(angle);
        const glm::dvec2 u{std::cos(a), std::sin(a)};  // the plane's outward normal at the edge, in the world (y up)
        Scene s = base;
        Object& o = s.objects[0];
        o.scale = {20, 20, 1};
        o.rotationDeg = {0, 0, float(angle)};
        const glm::dvec2 edgeWorld{(p0.x - base.render.width / 2.0) / k, (base.render.height / 2.0 - p0.y) / k};
        const glm::dvec2 centre = edgeWorld - 20.0 * u;
        o.position = {float(centre.x), float(centre.y), 0};
        const glm::dvec2 n{u.x, -u.y};  // the same normal on the screen (y down)
        ReferenceCaster caster(s, viewOf(s));
        double sumAbs = 0, sumSigned = 0, worst = 0;
        int edgePixels = 0, checked = 0;
        for (int y = 2; y < base.render.height - 2; ++y)
            for (int x = 2; x < base.render.width - 2; ++x) {
                const double share = coveredShare(x, y, p0, n);
                const bool edgePixel = share > 0 && share < 1;
                if (!edgePixel && checked % 7 != 0) {  // a sample of the whole pixels, for speed
                    ++checked;
                    continue;
                }
                ++checked;
                const double truth = caster.castTruthPixel(x, y, 16).r;
                const double err = truth - share;
                INFO("angle " << angle << ", pixel (" << x << ", " << y << "): truth " << truth << ", exact share " << share);
                CHECK(std::abs(err) <= 0.05);
                if (!edgePixel) continue;
                ++edgePixels;
                sumAbs += std::abs(err);
                sumSigned += err;
                worst = std::max(worst, std::abs(err));
            }
        INFO("angle " << angle << ": " << edgePixels << " edge pixels, mean |error| " << sumAbs / edgePixels
                      << ", mean error " << sumSigned / edgePixels << ", worst " << worst);
        CHECK(edgePixels >= 40);
        CHECK(sumAbs / edgePixels <= 0.012);
        CHECK(std::abs(sumSigned / edgePixels) <= 0.005);
    }
}

TEST_CASE("ground truth: a pixel whose samples split evenly between two objects goes to the lower index",
          "[reference][truth]") {
    // Two planes meet down the middle of column 40: each holds 8 of the 16 strata columns, 128
    // rays each. The pixel's object is the majority's, and a tie goes to the lower object index
    // whichever side that object is on.
    const int k = 40, y = 24;
    for (const bool lowerOnTheLeft : {true, false}) {
        Scene s = flatPlaneScene({1, 1, 1}, {0, 0, 0});
        Object left = s.objects[0], right = s.objects[0];
        left.position.x = float(worldXAt(s, k + 0.5) - 3);
        right.position.x = float(worldXAt(s, k + 0.5) + 3);
        right.material.color = {0, 0, 1};
        s.objects = lowerOnTheLeft ? std::vector<Object>{left, right} : std::vector<Object>{right, left};
        GroundTruth t;
        renderGroundTruth(s, 16, t);
        INFO((lowerOnTheLeft ? "object 0 on the left" : "object 0 on the right"));
        REQUIRE(bytesAt(t.frame, k, y) == glm::ivec3(128, 128, 255));  // half white, half blue: a true tie
        CHECK(t.frame.objectId[t.frame.index(k, y)] == 0);
        CHECK(t.frame.objectId[t.frame.index(k - 1, y)] == (lowerOnTheLeft ? 0 : 1));
        CHECK(t.frame.objectId[t.frame.index(k + 1, y)] == (lowerOnTheLeft ? 1 : 0));
    }
}

TEST_CASE("ground truth: image textures at the finest level, bilinear, whatever the scene's filter", "[reference][truth]") {
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/study/accuracy/grazing-plane.json"),
                                    {"render.width=64", "render.height=36"});
    REQUIRE(scene.ok());
    GroundTruth a, b;
    scene->render.filter = Filter::Nearest;
    renderGroundTruth(*scene, 4, a);
    scene->render.filter = Filter::Trilinear;
    scene->render.threads = 1;  // and the same on any number of threads
    renderGroundTruth(*scene, 4, b);
    REQUIRE(a.frame.color == b.frame.color);
    // ... while the one-ray reference changes with the filter: the truth ignores what it obeys.
    Framebuffer near, tri;
    scene->render.filter = Filter::Nearest;
    renderReference(*scene, near);
    scene->render.filter = Filter::Trilinear;
    renderReference(*scene, tri);
    REQUIRE(near.color != tri.color);
}

TEST_CASE("ground truth: 16 x 16 rays agree with 32 x 32 to 45 dB on every accuracy scene", "[reference][truth]") {
    // At each scene's own size, on a grid of 16 x 9 pixels spread over the frame (cheap enough for
    // the sanitizer build: a second or so a scene there). TEXVIEW_FULL_SIZE=1 casts every pixel
    // and prints the figures of docs/study.md, "Ground truth" (minutes a scene).
    const bool full = std::getenv("TEXVIEW_FULL_SIZE") != nullptr;
    int scenes = 0;
    for (const auto& e : std::filesystem::directory_iterator(test::sourcePath("assets/scenes/study/accuracy"))) {
        if (e.path().extension() != ".json") continue;
        Result<Scene> scene = loadScene(e.path().string());
        REQUIRE(scene.ok());
        scene->render.threads = 0;
        double psnr = 0;
        if (full) {
            GroundTruth t16, t32;
            const ReferenceStats s16 = renderGroundTruth(*scene, 16, t16);
            const ReferenceStats s32 = renderGroundTruth(*scene, 32, t32);
            const ImageError e16 = measureError(t16.frame, t32);
            std::printf("%-24s %dx%d  16x16 against 32x32: %.2f dB all, %.2f dB interior, max %g/255 (%.1f s, %.1f s)\n",
                        e.path().stem().string().c_str(), scene->render.width, scene->render.height, e16.psnrAll,
                        e16.psnrInterior, e16.maxAll, s16.ms / 1000, s32.ms / 1000);
            psnr = e16.psnrAll;
        } else {
            const ReferenceCaster caster(*scene, viewOf(*scene));
            double sq = 0;
            int n = 0;
            for (int j = 0; j < 9; ++j)
                for (int i = 0; i < 16; ++i, ++n) {
                    const int x = (2 * i + 1) * caster.width() / 32, y = (2 * j + 1) * caster.height() / 18;
                    const glm::ivec3 a = expectedBytes(caster.castTruthPixel(x, y, 16));
                    const glm::ivec3 b = expectedBytes(caster.castTruthPixel(x, y, 32));
                    const glm::ivec3 d = a - b;
                    sq += double(d.x * d.x + d.y * d.y + d.z * d.z);
                }
            psnr = sq > 0 ? 10 * std::log10(255.0 * 255.0 * 3 * n / sq) : 99;
        }
        INFO(e.path().filename().string() << ": " << psnr << " dB");
        REQUIRE(psnr >= 45);
        ++scenes;
    }
    REQUIRE(scenes == 7);  // the six primitive scenes and mesh-teapots
}

TEST_CASE("ground truth: one pixel cast alone is the pixel of the cast frame", "[reference][truth]") {
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/default.json"), {"render.width=48", "render.height=27"});
    REQUIRE(scene.ok());
    GroundTruth t;
    renderGroundTruth(*scene, 3, t);
    const ReferenceCaster caster(*scene, viewOf(*scene));
    int mismatches = 0, mixed = 0;
    for (int y = 0; y < 27; y += 2)
        for (int x = 0; x < 48; x += 3) {
            int id = -2;
            bool m = false;
            const glm::vec3 c = caster.castTruthPixel(x, y, 3, &id, &m);
            const std::size_t k = t.frame.index(x, y);
            mismatches += expectedBytes(c) != bytesAt(t.frame, x, y) || id != t.frame.objectId[k] || m != bool(t.mixed[k]);
            mixed += m;
        }
    REQUIRE(mismatches == 0);
    REQUIRE(mixed > 0);  // some edges were among them
}

TEST_CASE("ground truth: the interior leaves out mixed pixels and those where the candidate shows another object",
          "[reference][truth]") {
    GroundTruth t;
    t.frame.resize(4, 1);
    std::fill(t.frame.color.begin(), t.frame.color.end(), 0xff000000u);
    std::fill(t.frame.objectId.begin(), t.frame.objectId.end(), 0);
    t.mixed = {0, 1, 0, 0};
    Framebuffer c = t.frame;
    c.objectId[3] = 5;
    for (std::uint32_t& p : c.color) p = 0xff000010u;  // 16 off in red everywhere
    const ImageError e = measureError(c, t);
    REQUIRE(e.interiorPixels == 2);  // pixels 0 and 2: not 1 (mixed), not 3 (another object)
    REQUIRE(silhouetteMask(c, t) == std::vector<std::uint8_t>{0, 1, 0, 1});
    REQUIRE(e.psnrAll == Approx(10 * std::log10(255.0 * 255.0 / (256.0 / 3))));
    REQUIRE(e.overInterior == 1);
}

TEST_CASE("ground truth: a cancelled tile stops between rows and writes nothing after", "[reference][truth]") {
    Scene s = flatPlaneScene({1, 1, 1}, {0, 0, 0});
    s.objects[0].scale = {20, 20, 1};
    const ReferenceCaster caster(s, viewOf(s));
    Framebuffer fb;
    fb.resize(64, 48);
    std::fill(fb.color.begin(), fb.color.end(), 0xff123456u);
    const std::atomic<bool> cancel{true};
    REQUIRE(caster.castTile(0, fb, 4, nullptr, &cancel) == 0);
    REQUIRE(fb.color[fb.index(0, 0)] == 0xff123456u);
    const std::atomic<bool> go{false};
    REQUIRE(caster.castTile(0, fb, 4, nullptr, &go) == 32 * 32);
    REQUIRE(fb.color[fb.index(0, 0)] == 0xffffffffu);
}

TEST_CASE("anisotropic: on a grazing plane it comes closer to the ground truth than trilinear", "[reference][truth][anisotropic]") {
    // The study's grazing plane at 320 x 180: trilinear sizes its one lookup by the footprint's
    // long axis and blurs the checker from the middle distance on; the probes keep it. Both the
    // raster and the one-ray reference (the same filter with the exact footprint) gain.
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/study/accuracy/grazing-plane.json"),
                                    {"render.width=320", "render.height=180"});
    REQUIRE(scene.ok());
    GroundTruth truth;
    renderGroundTruth(*scene, 8, truth);
    Renderer renderer;
    Framebuffer tri, aniso, one, refTri, refAniso;
    scene->render.filter = Filter::Trilinear;
    renderer.render(*scene, tri);
    renderReference(*scene, refTri);
    scene->render.filter = Filter::Anisotropic;
    scene->render.maxAnisotropy = 16;
    renderer.render(*scene, aniso);
    renderReference(*scene, refAniso);
    const ImageError eTri = measureError(tri, truth), eAniso = measureError(aniso, truth);
    const ImageError rTri = measureError(refTri, truth), rAniso = measureError(refAniso, truth);
    INFO("against the truth, all pixels: raster trilinear " << eTri.psnrAll << " dB, anisotropic " << eAniso.psnrAll
                                                             << "; one-ray trilinear " << rTri.psnrAll << ", anisotropic "
                                                             << rAniso.psnrAll);
    CHECK(eAniso.psnrAll > eTri.psnrAll + 4);
    CHECK(rAniso.psnrAll > rTri.psnrAll + 4);
    // The geometry error stays what it was: the raster against the one-ray reference of its filter.
    const double gTri = measureError(tri, refTri).psnrInterior, gAniso = measureError(aniso, refAniso).psnrInterior;
    INFO("geometry error, interior: trilinear " << gTri << " dB, anisotropic " << gAniso);
    CHECK(gAniso > 40);
    CHECK(gAniso > gTri - 3);
    // One probe is trilinear, pixel for pixel, in the raster and in the reference.
    scene->render.maxAnisotropy = 1;
    renderer.render(*scene, one);
    CHECK(one.color == tri.color);
    renderReference(*scene, one);
    CHECK(one.color == refTri.color);
    CHECK(aniso.color != tri.color);
}

// ---------------------------------------------------------------------------------------------
// Solid textures and the bump filtered over the pixel's footprint (issue 17 §4)

namespace {

// A plane receding to the horizon, 40 cells of the solid texture to each 30 world units, or the
// noise bump at frequency 400: from the middle distance on a pixel spans more than a cell.
Scene recedingPlane(ProceduralFunction function, bool bump) {
    Scene s = test::tinyScene(160, 90);
    s.camera.position = {0, -12, 2.2f};
    s.camera.target = {0, 10, 0};
    s.camera.fovYDeg = 50;
    s.light.position = {5, -10, 20};
    s.light.ambient = glm::vec3(0.2f);
    s.render.shading = Shading::Phong;
    s.render.msaa = 1;  // against the one-ray reference, whose horizon is one ray a pixel
    s.render.background = {0.4f, 0.5f, 0.6f};
    Object o = plain(Shape::Plane, glm::vec3(1));
    o.segments = 8;
    o.scale = {30, 30, 1};
    o.material.ks = bump ? 0.5f : 0.0f;
    if (bump) {
        o.bump.mode = BumpMode::Noise;
        o.bump.amplitude = 0.002f;
        o.bump.frequency = 400;
    } else {
        o.texture.type = TextureType::Procedural;
        o.texture.procedural.function = function;
        o.texture.procedural.frequency = 40;
    }
    s.objects.push_back(o);
    return s;
}

}  // namespace

TEST_CASE("filtered solid textures: a receding plane is much nearer the ground truth, and the one-ray reference "
          "filters the same way",
          "[reference][truth][filter]") {
    struct Case {
        ProceduralFunction function;
        bool bump;
        double gainDb;  // at least, filtered over unfiltered, against the truth (measured: 19.2, 7.1, 4.4, 4.2)
    };
    for (const Case& c : {Case{ProceduralFunction::Checker, false, 12}, Case{ProceduralFunction::Wood, false, 4},
                          Case{ProceduralFunction::Marble, false, 2}, Case{ProceduralFunction::Noise, true, 2}}) {
        Scene s = recedingPlane(c.function, c.bump);
        INFO((c.bump ? std::string("bump") : toString(c.function)));
        GroundTruth truth;
        renderGroundTruth(s, 8, truth);
        Renderer renderer;
        Framebuffer filtered, unfiltered, reference;
        renderer.render(s, filtered);
        renderReference(s, reference);
        s.render.proceduralFilter = false;
        renderer.render(s, unfiltered);
        const double on = measureError(filtered, truth).psnrAll, off = measureError(unfiltered, truth).psnrAll;
        const double agree = measureError(filtered, reference).psnrAll;
        INFO("against the truth: filtered " << on << " dB, unfiltered " << off << " dB; raster against the filtered "
                                            "one-ray reference " << agree << " dB");
        CHECK(on > off + c.gainDb);
        CHECK(agree > 50);
    }
}

// ---------------------------------------------------------------------------------------------
// Surface detail in the truth (issue 26 item 3; docs/displacement.md, "The truth")

namespace {

Scene tiledPlane() {
    Scene s = test::tinyScene(48, 27);
    s.camera.position = {0.3f, -2.4f, 1.6f};
    s.camera.near = 0.1f;
    s.camera.far = 50;
    s.light.position = {2, -3, 4};
    Object o = plain(Shape::Plane, {1, 1, 1});
    o.texture.type = TextureType::Image;
    o.texture.image = "tiles.png";
    s.objects.push_back(o);
    return s;
}

std::size_t differing(const Framebuffer& a, const Framebuffer& b) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) n += a.color[i] != b.color[i];
    return n;
}

}  // namespace

TEST_CASE("ground truth: a library normal map stands for its height field's displaced surface, in every mode",
          "[reference][truth][detail]") {
    // tiles_normal.png is baked from tiles_height.png at kDetailBakeScale over the 2-unit plane:
    // on the plane at texture scale 1 its truth is that field displaced by 0.05.
    Scene mapped = tiledPlane();
    mapped.objects[0].normalMap.image = "tiles_normal.png";
    GroundTruth fromMap, flat;
    renderGroundTruth(mapped, 2, fromMap);
    Scene bare = tiledPlane();
    renderGroundTruth(bare, 2, flat);
    CHECK(differing(fromMap.frame, flat.frame) > 100);  // the relief shows
    for (HeightMode mode : {HeightMode::Displace, HeightMode::Bump, HeightMode::Parallax}) {
        Scene s = tiledPlane();
        s.objects[0].heightMap = {"tiles_height.png", 0.05f, mode};
        GroundTruth t;
        renderGroundTruth(s, 2, t);
        INFO(toString(mode));
        CHECK(differing(t.frame, fromMap.frame) == 0);
        CHECK(t.frame.objectId == fromMap.frame.objectId);
        // With its own height map, the paired normal map is the same relief: applied once.
        s.objects[0].normalMap.image = "tiles_normal.png";
        GroundTruth both;
        renderGroundTruth(s, 2, both);
        CHECK(differing(both.frame, fromMap.frame) == 0);
    }
    // Strength 2 is the relief twice as high: another surface.
    mapped.objects[0].normalMap.strength = 2;
    GroundTruth doubled;
    renderGroundTruth(mapped, 2, doubled);
    Scene twice = tiledPlane();
    twice.objects[0].heightMap = {"tiles_height.png", 0.1f, HeightMode::Displace};
    GroundTruth t2;
    renderGroundTruth(twice, 2, t2);
    CHECK(differing(doubled.frame, fromMap.frame) > 100);
    CHECK(differing(doubled.frame, t2.frame) == 0);
}

TEST_CASE("reference: a normal map of unknown height field is shaded on SPEC 8's frame, as the rasterizer does",
          "[reference][detail]") {
    // A constant map tilting the normal along +T and -B (n = (0.6, -0.4, 0.69)): outside the library, so
    // no height field is known, and the one-ray reference shades with the map through the scene's filter.
    Image map(8, 8);
    for (int i = 0; i < 64; ++i) {
        map.rgba[4 * std::size_t(i)] = 204, map.rgba[4 * std::size_t(i) + 1] = 76;
        map.rgba[4 * std::size_t(i) + 2] = 216, map.rgba[4 * std::size_t(i) + 3] = 255;
    }
    const std::string path = test::outPath("reference-detail/tilt_normal.png");
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    REQUIRE(writePng(path, map) == "");
    struct Case {
        const char* name;
        Shape shape;
        glm::vec3 eye;
        glm::vec2 texScale;
    };
    for (const Case& c : {Case{"plane", Shape::Plane, {0.4f, -2.2f, 2.0f}, {1, 1}},
                          Case{"plane, u mirrored", Shape::Plane, {0.4f, -2.2f, 2.0f}, {-1, 1}},
                          Case{"plane from behind", Shape::Plane, {0.4f, -2.2f, -2.0f}, {1, 1}},
                          Case{"sphere", Shape::Sphere, {1.5f, -3.2f, 1.2f}, {1, 1}},
                          Case{"cube", Shape::Cube, {2.1f, -3.0f, 1.7f}, {1, 1}},
                          Case{"cylinder", Shape::Cylinder, {2.0f, -3.2f, 2.2f}, {1, 1}}}) {
        Scene s = test::tinyScene(64, 48);
        s.camera.position = c.eye;
        s.camera.near = 0.1f;
        s.camera.far = 50;
        s.light.position = c.eye * 1.5f + glm::vec3(-2, -1, 0);  // on the side seen
        Object o = plain(c.shape, {0.9f, 0.8f, 0.7f});
        o.segments = 256;
        o.texture.scale = c.texScale;
        s.objects.push_back(o);
        Framebuffer without;
        renderReference(s, without);
        s.objects[0].normalMap.image = path;
        Framebuffer ref, raster;
        renderReference(s, ref);
        Renderer r;
        r.render(s, raster);
        INFO(c.name);
        const ImageError e = measureError(raster, ref);
        CHECK(e.psnrInterior > 45);                        // the same frame, the same map
        CHECK(measureError(without, ref).psnrInterior < 35);  // and the map does show
    }
    // A model: its MikkTSpace tangents, interpolated at the hit as the rasterizer interpolates them.
    const std::string obj = test::writeTextFile("reference-detail/sphere.obj", test::sphereObj(96));
    Result<std::shared_ptr<const Model>> model = loadModelCached(obj);
    REQUIRE(model);
    Scene s = test::tinyScene(64, 48);
    s.camera.position = {1.5f, -3.2f, 1.2f};
    s.light.position = s.camera.position * 1.5f + glm::vec3(-2, -1, 0);
    Object o = plain(Shape::Mesh, {0.9f, 0.8f, 0.7f});
    o.file = obj;
    o.model = *model;
    o.fileMaterial = false;
    s.objects.push_back(o);
    Framebuffer without, ref, raster;
    renderReference(s, without);
    s.objects[0].normalMap.image = path;
    renderReference(s, ref);
    Renderer r;
    r.render(s, raster);
    CHECK(measureError(raster, ref).psnrInterior > 45);
    CHECK(measureError(without, ref).psnrInterior < 35);
}
