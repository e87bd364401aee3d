// Texture mapping in the rendered frame (issue 3), measured against references computed here in
// double precision from SPEC §1 and §4 by ray casting, independently of the engine's pipeline:
// perspective correctness and subdivision error in texels, mipmapping, seams, solid-texture
// continuity, bump stability and the placeholder for bad image files.
//
// Set TEXVIEW_PRINT_MEASUREMENTS=1 to print the measured numbers (docs/texture-mapping.md).
#include "support.h"

#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/renderer.h>
#include <texview/texture.h>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

using namespace texview;
using texview::test::outPath;
using texview::test::sourcePath;
using texview::test::tinyScene;

namespace {

bool printMeasurements() { return std::getenv("TEXVIEW_PRINT_MEASUREMENTS") != nullptr; }

// ---------------------------------------------------------------------------------------------
// Reference geometry in double, written out from SPEC §1 rather than taken from the engine.

glm::dmat4 specWorldFromObject(const Object& o) {
    glm::dmat4 m = glm::translate(glm::dmat4(1.0), glm::dvec3(o.position));
    m = glm::rotate(m, glm::radians(double(o.rotationDeg.z)), glm::dvec3(0, 0, 1));
    m = glm::rotate(m, glm::radians(double(o.rotationDeg.y)), glm::dvec3(0, 1, 0));
    m = glm::rotate(m, glm::radians(double(o.rotationDeg.x)), glm::dvec3(1, 0, 0));
    return glm::scale(m, glm::dvec3(o.scale));
}

struct Ray {
    glm::dvec3 origin, dir;
};

// The ray through the centre of pixel (x, y), in world space.
Ray pixelRay(const Scene& s, double x, double y) {
    const Camera& c = s.camera;
    const glm::dmat4 view = glm::lookAt(glm::dvec3(c.position), glm::dvec3(c.target), glm::dvec3(c.up));
    const glm::dmat4 proj = glm::perspective(glm::radians(double(c.fovYDeg)),
                                             double(s.render.width) / double(s.render.height), double(c.near),
                                             double(c.far));
    const glm::dvec4 ndc((x + 0.5) / s.render.width * 2 - 1, 1 - (y + 0.5) / s.render.height * 2, 1, 1);
    const glm::dvec4 f = glm::inverse(proj * view) * ndc;
    return {glm::dvec3(c.position), glm::dvec3(f) / f.w - glm::dvec3(c.position)};
}

Ray toObject(const Ray& r, const Object& o) {
    const glm::dmat4 inv = glm::inverse(specWorldFromObject(o));
    return {glm::dvec3(inv * glm::dvec4(r.origin, 1)), glm::dvec3(inv * glm::dvec4(r.dir, 0))};
}

// Object-space point where pixel (x, y)'s ray meets the plane z = 0 of a plane object.
std::optional<glm::dvec3> planeHit(const Scene& s, const Object& o, double x, double y) {
    const Ray r = toObject(pixelRay(s, x, y), o);
    if (r.dir.z == 0) return std::nullopt;
    const double t = -r.origin.z / r.dir.z;
    if (t <= 0) return std::nullopt;
    return r.origin + t * r.dir;
}

// SPEC §4 plane uv, then scale and offset.
std::optional<glm::dvec2> exactPlaneUv(const Scene& s, const Object& o, double x, double y) {
    const std::optional<glm::dvec3> p = planeHit(s, o, x, y);
    if (!p) return std::nullopt;
    const glm::dvec2 uv((p->x + 1) / 2, (p->y + 1) / 2);
    return uv * glm::dvec2(o.texture.scale) + glm::dvec2(o.texture.offset);
}

// SPEC §4 spherical and cylindrical projections of an object-space point, in double.
glm::dvec2 specProject(Projection projection, glm::dvec3 p) {
    const double u = std::atan2(p.y, p.x) / (2 * glm::pi<double>()) + 0.5;
    if (projection == Projection::Cylindrical) return {u, (p.z + 1) / 2};
    return {u, std::acos(p.z / glm::length(p)) / glm::pi<double>()};
}

// Nearest front-facing hit of an object-space ray with the shape's mesh (the facets the engine
// draws, so the reference is exact for the tessellated surface).
std::optional<glm::dvec3> meshHit(const Mesh& m, const Ray& r) {
    std::optional<glm::dvec3> best;
    double bestT = 1e300;
    for (std::size_t k = 0; k < m.triangleCount(); ++k) {
        const glm::dvec3 a(m.positions[m.indices[3 * k]]), b(m.positions[m.indices[3 * k + 1]]),
            c(m.positions[m.indices[3 * k + 2]]);
        const glm::dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(r.dir, e2);
        const double det = glm::dot(e1, pv);
        if (det < 1e-15) continue;  // back-facing or edge-on
        const glm::dvec3 tv = r.origin - a;
        const double u = glm::dot(tv, pv) / det;
        const glm::dvec3 qv = glm::cross(tv, e1);
        const double v = glm::dot(r.dir, qv) / det, t = glm::dot(e2, qv) / det;
        if (u < 0 || v < 0 || u + v > 1 || t <= 0 || t >= bestT) continue;
        bestT = t;
        best = r.origin + t * r.dir;
    }
    return best;
}

// ---------------------------------------------------------------------------------------------
// Scenes

Framebuffer renderFrame(const Scene& scene, Renderer& renderer) {
    Framebuffer fb;
    renderer.render(scene, fb);
    return fb;
}

Framebuffer renderFrame(const Scene& scene) {
    Renderer renderer;
    return renderFrame(scene, renderer);
}

// Colour == albedo: only ambient light, at full strength.
void makeUnlit(Scene& s) {
    s.light.ambient = glm::vec3(1);
    for (Object& o : s.objects) {
        o.material.color = glm::vec3(1);
        o.material.ka = 1;
        o.material.kd = 0;
        o.material.ks = 0;
    }
}

// A floor 8 x 40 units under a camera 1 unit up, just behind its near end, so the view grazes it
// (about 1.4 degrees at the far end). The camera rolls 20 degrees: with a level camera every row
// of a floor has a single depth, and subdivision along rows would be exact there.
// The 512^2 checker repeats every 32 units: magnified near the camera, minified ~160x at the far end.
Scene grazingPlane(TexCoordMode mode, int span = 16) {
    Scene s = tinyScene(160, 120);
    s.camera.position = {0, -21, 1};
    s.camera.target = {0, 0, 0};
    const float roll = glm::radians(20.0f);
    s.camera.up = {std::sin(roll), 0, std::cos(roll)};
    s.render.texcoords = mode;
    s.render.span = span;
    s.render.filter = Filter::Bilinear;
    Object o;
    o.shape = Shape::Plane;
    o.segments = 1;
    o.scale = {4, 20, 1};
    o.texture.type = TextureType::Image;
    o.texture.image = "checker.png";
    o.texture.scale = {0.25f, 1.25f};
    s.objects.push_back(o);
    return s;
}

// Error of the rendered uv (debug view) against the ray-plane reference, in texels of the texture
// (the larger of the u and v errors), over every pixel the plane covers.
struct UvError {
    double maxTexels = 0, meanTexels = 0;
    double maxResolvedTexels = 0;  // over pixels whose footprint is at most 2 texels
    double maxPixels = 0;          // error divided by the pixel's footprint: a position error in pixels
    std::size_t pixels = 0, resolvedPixels = 0;
};

UvError measureUv(const Scene& scene, const Framebuffer& fb, glm::dvec2 texSize) {
    UvError e;
    const Object& o = scene.objects[0];
    double sum = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const std::size_t i = fb.index(x, y);
            if (fb.objectId[i] != 0) continue;
            const std::optional<glm::dvec2> exact = exactPlaneUv(scene, o, x, y);
            const std::optional<glm::dvec2> right = exactPlaneUv(scene, o, x + 1, y);
            const std::optional<glm::dvec2> down = exactPlaneUv(scene, o, x, y + 1);
            if (!exact) FAIL("pixel (" << x << ", " << y << ") is covered but its ray misses the plane");
            const glm::dvec2 d = glm::abs(glm::dvec2(fb.uv[i]) - *exact) * texSize;
            const double err = std::max(d.x, d.y);
            double footprint = 1e300;  // texels per pixel along the longer axis
            if (right && down)
                footprint = std::max(glm::length((*right - *exact) * texSize), glm::length((*down - *exact) * texSize));
            e.maxTexels = std::max(e.maxTexels, err);
            e.maxPixels = std::max(e.maxPixels, err / footprint);
            if (footprint <= 2) {
                e.maxResolvedTexels = std::max(e.maxResolvedTexels, err);
                ++e.resolvedPixels;
            }
            sum += err;
            ++e.pixels;
        }
    e.meanTexels = e.pixels ? sum / double(e.pixels) : 0;
    return e;
}

struct UvRun {
    Framebuffer fb;
    UvError error;
};

UvRun renderUv(Scene s) {
    s.render.debug = DebugView::Uv;
    Renderer renderer;
    UvRun run{renderFrame(s, renderer), {}};
    const Texture& t = renderer.textures().get(s.objects[0].texture.image, s.sourceDir);
    REQUIRE(renderer.takeMessages().empty());
    run.error = measureUv(s, run.fb, glm::dvec2(t.width(), t.height()));
    return run;
}

// ---------------------------------------------------------------------------------------------
// Image statistics

glm::dvec3 rgb(const Framebuffer& fb, int x, int y) {
    const glm::u8vec4 p = fb.pixel(x, y);
    return {double(p.r), double(p.g), double(p.b)};
}

int maxChannelDiff(glm::u8vec4 a, glm::u8vec4 b) {
    return std::max({std::abs(int(a.r) - int(b.r)), std::abs(int(a.g) - int(b.g)), std::abs(int(a.b) - int(b.b))});
}

std::size_t pixelsDiffering(const Framebuffer& a, const Framebuffer& b, int tolerance) {
    std::size_t n = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) n += maxChannelDiff(a.pixel(x, y), b.pixel(x, y)) > tolerance;
    return n;
}

std::size_t coveredPixels(const Framebuffer& fb, int object = 0) {
    return std::size_t(std::count(fb.objectId.begin(), fb.objectId.end(), object));
}

// Mean and variance (per channel, averaged over r, g, b) of the pixels of `object` whose whole
// 3x3 neighbourhood belongs to it, so silhouette pixels don't count.
struct Stats {
    glm::dvec3 mean{0};
    double variance = 0;
    std::size_t n = 0;
};

bool interior(const Framebuffer& fb, int x, int y, int object, int radius = 1) {
    if (x < radius || y < radius || x + radius >= fb.width || y + radius >= fb.height) return false;
    for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx)
            if (fb.objectId[fb.index(x + dx, y + dy)] != object) return false;
    return true;
}

Stats interiorStats(const Framebuffer& fb, int object = 0) {
    Stats s;
    glm::dvec3 sum(0), sum2(0);
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (!interior(fb, x, y, object)) continue;
            const glm::dvec3 c = rgb(fb, x, y);
            sum += c;
            sum2 += c * c;
            ++s.n;
        }
    if (s.n == 0) return s;
    s.mean = sum / double(s.n);
    const glm::dvec3 var = sum2 / double(s.n) - s.mean * s.mean;
    s.variance = (var.x + var.y + var.z) / 3;
    return s;
}

// Largest colour step between horizontally or vertically neighbouring pixels at least `margin`
// pixels inside the object's silhouette.
int maxNeighbourStep(const Framebuffer& fb, int margin, int object = 0) {
    int worst = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            if (!interior(fb, x, y, object, margin)) continue;
            worst = std::max(worst, maxChannelDiff(fb.pixel(x, y), fb.pixel(x + 1, y)));
            worst = std::max(worst, maxChannelDiff(fb.pixel(x, y), fb.pixel(x, y + 1)));
        }
    return worst;
}

// An image texture whose colour is a smooth, periodic function of u alone:
// (0.5 + 0.4 cos 2pi u, 0.5 + 0.4 sin 2pi u, 0.5). Any stray jump in u shows as a colour jump.
std::string smoothUTexture() {
    const std::string path = outPath("texcoord_smooth_u.png");
    Image img(256, 4);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double a = 2 * glm::pi<double>() * (x + 0.5) / img.width;
            std::uint8_t* t = img.texel(x, y);
            t[0] = std::uint8_t(std::lround(255 * (0.5 + 0.4 * std::cos(a))));
            t[1] = std::uint8_t(std::lround(255 * (0.5 + 0.4 * std::sin(a))));
            t[2] = 128;
            t[3] = 255;
        }
    REQUIRE(writePng(path, img).empty());
    return path;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Perspective correctness and the three texcoord modes

TEST_CASE("perspective texcoords match ray-plane intersection on a grazing plane, and affine is far off",
          "[texcoord][perspective]") {
    const UvRun persp = renderUv(grazingPlane(TexCoordMode::Perspective));
    const UvRun affine = renderUv(grazingPlane(TexCoordMode::Affine));
    const UvError& p = persp.error;
    const UvError& a = affine.error;
    if (printMeasurements())
        std::printf("grazing plane, %zu px (%zu with footprint <= 2 texels): perspective max %.5f mean %.5f texels, "
                    "max %.5f where resolved, max %.5f px; affine max %.1f mean %.1f texels\n",
                    p.pixels, p.resolvedPixels, p.maxTexels, p.meanTexels, p.maxResolvedTexels, p.maxPixels,
                    a.maxTexels, a.meanTexels);
    REQUIRE(p.pixels > 5000);          // the plane fills most of the 160x120 frame
    REQUIRE(p.resolvedPixels > 3000);  // and most of it is not minified by more than 2x
    CAPTURE(p.maxTexels, p.meanTexels, p.maxResolvedTexels, p.maxPixels);
    // Where a texel spans at least half a pixel, the coordinate is right to 1/100 of a texel.
    CHECK(p.maxResolvedTexels <= 0.01);
    // Everywhere, including ~160x minified pixels at the far end, it is the coordinate of a point
    // within 1/250 pixel of the pixel centre (the precision test below asks for 1/1000).
    CHECK(p.maxPixels <= 0.004);
    CHECK(p.meanTexels <= 0.01);
    // Affine interpolation across the two large triangles is hundreds of texels off.
    CAPTURE(a.maxTexels, a.meanTexels);
    CHECK(a.maxTexels > 100);
    CHECK(a.meanTexels > 50);
}

TEST_CASE("subdivided texcoords get better as the span shrinks and equal perspective at span 1",
          "[texcoord][subdivided]") {
    const UvRun persp = renderUv(grazingPlane(TexCoordMode::Perspective));
    double lastMax = 1e300, lastMean = 1e300;
    for (int span : {32, 16, 8, 4, 2}) {
        const UvError e = renderUv(grazingPlane(TexCoordMode::Subdivided, span)).error;
        if (printMeasurements())
            std::printf("subdivided span %2d: max %.4f mean %.5f texels, max %.4f where resolved\n", span, e.maxTexels,
                        e.meanTexels, e.maxResolvedTexels);
        INFO("span " << span << ": max " << e.maxTexels << " mean " << e.meanTexels);
        CHECK(e.pixels == persp.error.pixels);
        // The worst pixel can sit in a run's last segment, which ends at the run's end for every
        // span that divides the run start, so the maximum may hold while the mean falls.
        CHECK(e.maxTexels <= lastMax);
        CHECK(e.meanTexels < lastMean);
        CHECK(e.meanTexels > persp.error.meanTexels);
        lastMax = e.maxTexels;
        lastMean = e.meanTexels;
    }
    const UvRun one = renderUv(grazingPlane(TexCoordMode::Subdivided, 1));
    float worst = 0;
    for (std::size_t i = 0; i < one.fb.uv.size(); ++i)
        worst = std::max(worst, glm::length(one.fb.uv[i] - persp.fb.uv[i]));
    CHECK(worst <= 1e-6f);
    CHECK(one.error.maxTexels == Approx(persp.error.maxTexels).margin(1e-4));
}

TEST_CASE("subdivided texcoords are exact at every multiple of span and at each run's ends, as SPEC 4 says",
          "[texcoord][subdivided]") {
    // SPEC 4: exact at the ends of every `span` pixels of a row, linear inside. The ends are the
    // screen columns that are multiples of span, and a run's first and last pixels (a row's
    // leftmost and rightmost covered pixels are such ends). The rolled camera starts each row's
    // run at a different column, so exact points counted from the run's start would miss them.
    const UvRun persp = renderUv(grazingPlane(TexCoordMode::Perspective));
    for (int span : {8, 5}) {
        const UvRun sub = renderUv(grazingPlane(TexCoordMode::Subdivided, span));
        const Framebuffer& fb = sub.fb;
        std::size_t named = 0, between = 0, betweenOff = 0, rowEnds = 0;
        float worstNamed = 0;
        for (int y = 0; y < fb.height; ++y) {
            int first = -1, last = -1;
            for (int x = 0; x < fb.width; ++x)
                if (fb.objectId[fb.index(x, y)] == 0) {
                    if (first < 0) first = x;
                    last = x;
                }
            if (first < 0) continue;
            rowEnds += last > first;
            for (int x = first; x <= last; ++x) {
                const std::size_t i = fb.index(x, y);
                REQUIRE(fb.objectId[i] == 0);  // one run of the plane a row: it is convex
                // Relative to the coordinate's size: the run's end is reached by steps from its
                // segment's start, so it carries the rounding of those steps.
                const float d = glm::length(fb.uv[i] - persp.fb.uv[i]) / std::max(1.0f, glm::length(persp.fb.uv[i]));
                if (x % span == 0 || x == first || x == last) {
                    worstNamed = std::max(worstNamed, d);
                    ++named;
                } else {
                    ++between;
                    betweenOff += d > 1e-5f;
                }
            }
        }
        INFO("span " << span << ": " << named << " exact pixels (worst " << worstNamed << "), " << betweenOff << " of "
                     << between << " others off");
        CHECK(rowEnds > 50);
        CHECK(named > 1000);
        CHECK(worstNamed <= 2e-6f);
        // Inside a span the coordinate is interpolated, so most of those pixels differ: the
        // check above is not passed by a mode that is exact everywhere.
        CHECK(betweenOff > between / 2);
    }
}

TEST_CASE("affine, subdivided and perspective texcoords are three different code paths", "[texcoord]") {
    Scene s = grazingPlane(TexCoordMode::Affine);
    makeUnlit(s);
    const Framebuffer affine = renderFrame(s);
    s.render.texcoords = TexCoordMode::Subdivided;
    s.render.span = 8;
    const Framebuffer subdivided = renderFrame(s);
    s.render.texcoords = TexCoordMode::Perspective;
    const Framebuffer perspective = renderFrame(s);
    const std::size_t ap = pixelsDiffering(affine, perspective, 8);
    const std::size_t as = pixelsDiffering(affine, subdivided, 8);
    const std::size_t sp = pixelsDiffering(subdivided, perspective, 8);
    if (printMeasurements())
        std::printf("pixels differing by > 8: affine/perspective %zu, affine/subdivided %zu, "
                    "subdivided/perspective %zu of %zu\n",
                    ap, as, sp, coveredPixels(perspective));
    CHECK(ap > 2000);
    CHECK(as > 2000);
    CHECK(sp > 50);
    CHECK(sp < ap / 4);  // span 8 is much closer to exact than affine
}

// ---------------------------------------------------------------------------------------------
// Mipmaps in the frame

TEST_CASE("a minified checker plane renders as its mean colour under trilinear and aliases under nearest",
          "[texcoord][mip]") {
    // A plane facing the camera, about 66 pixels across, with the 512^2 checker (32-texel cells,
    // white and (64,128,192)) repeated 24 times: ~190 texels, six cells, per pixel.
    Scene s = tinyScene(96, 96);
    Object o;
    o.shape = Shape::Plane;
    o.segments = 2;
    o.rotationDeg = {90, 0, 0};  // normal -y, towards the camera at (0,-5,0)
    o.scale = {2, 2, 1};
    o.texture.type = TextureType::Image;
    o.texture.image = "checker.png";
    o.texture.scale = {24, 24};
    s.objects.push_back(o);
    makeUnlit(s);

    s.render.filter = Filter::Trilinear;
    const Stats tri = interiorStats(renderFrame(s));
    s.render.filter = Filter::Bilinear;
    const Stats bil = interiorStats(renderFrame(s));
    s.render.filter = Filter::Nearest;
    const Stats nea = interiorStats(renderFrame(s));
    const glm::dvec3 mean = (glm::dvec3(255) + glm::dvec3(64, 128, 192)) / 2.0;
    if (printMeasurements())
        std::printf("minified checker, %zu px: variance trilinear %.3f, bilinear %.1f, nearest %.1f (grey levels^2); "
                    "trilinear mean (%.2f, %.2f, %.2f), exact (%.1f, %.1f, %.1f)\n",
                    tri.n, tri.variance, bil.variance, nea.variance, tri.mean.r, tri.mean.g, tri.mean.b, mean.r,
                    mean.g, mean.b);
    REQUIRE(tri.n > 3000);
    CAPTURE(tri.variance, bil.variance, nea.variance);
    CHECK(tri.variance < 1.0);       // within a grey level of uniform
    CHECK(nea.variance > 2000);      // ~half white, half blue: ~4700 for a fair coin
    CHECK(bil.variance > 500);       // bilinear alone does not help at 100x
    for (int c = 0; c < 3; ++c) CHECK(std::abs(tri.mean[c] - mean[c]) < 1.0);
}

// ---------------------------------------------------------------------------------------------
// Seams and poles of the angular projections

namespace {

// Camera looking at the u = 0/1 seam of the angular projections (the -x meridian), a little from above.
Scene seamScene(Shape shape, Projection projection, const std::string& texture) {
    Scene s = tinyScene(128, 128);
    s.camera.position = {-3.0f, 0.3f, 1.0f};
    s.camera.target = {0, 0, 0};
    Object o;
    o.shape = shape;
    o.segments = 32;
    o.texture.type = TextureType::Image;
    o.texture.image = texture;
    o.texture.projection = projection;
    s.objects.push_back(o);
    makeUnlit(s);
    return s;
}

// Pixels whose per-pixel u lies within `du` of the seam u = 0/1.
std::size_t seamPixels(Scene s, double du) {
    s.render.texcoords = TexCoordMode::Perspective;
    s.render.debug = DebugView::Uv;
    const Framebuffer fb = renderFrame(s);
    std::size_t n = 0;
    for (std::size_t i = 0; i < fb.uv.size(); ++i) {
        if (fb.objectId[i] != 0) continue;
        const double u = fb.uv[i].x - std::floor(fb.uv[i].x);
        n += u < du || u > 1 - du;
    }
    return n;
}

// Ray against the smooth shape (unit sphere, or the side of the unit cylinder), object space.
std::optional<glm::dvec3> smoothHit(Shape shape, const Ray& r) {
    const bool sphere = shape == Shape::Sphere;
    const glm::dvec3 o = sphere ? r.origin : glm::dvec3(r.origin.x, r.origin.y, 0);
    const glm::dvec3 d = sphere ? r.dir : glm::dvec3(r.dir.x, r.dir.y, 0);
    const double a = glm::dot(d, d), b = glm::dot(o, d), c = glm::dot(o, o) - 1;
    const double disc = b * b - a * c;
    if (a == 0 || disc < 0) return std::nullopt;
    const double t = (-b - std::sqrt(disc)) / a;
    if (t <= 0) return std::nullopt;
    const glm::dvec3 p = r.origin + t * r.dir;
    if (!sphere && std::abs(p.z) > 1) return std::nullopt;
    return p;
}

struct SeamDiff {
    int maxDiff = 0;
    std::size_t over = 0;  // pixels differing by more than the tolerance
    int worstColumn = 0;   // most such pixels in one column
};

// Compares the pixels where `mask` is set.
SeamDiff seamDiff(const Framebuffer& a, const Framebuffer& b, int tolerance, const std::vector<bool>& mask) {
    SeamDiff d;
    for (int x = 0; x < a.width; ++x) {
        int inColumn = 0;
        for (int y = 0; y < a.height; ++y) {
            if (!mask[a.index(x, y)]) continue;
            const int m = maxChannelDiff(a.pixel(x, y), b.pixel(x, y));
            d.maxDiff = std::max(d.maxDiff, m);
            inColumn += m > tolerance;
        }
        d.over += std::size_t(inColumn);
        d.worstColumn = std::max(d.worstColumn, inColumn);
    }
    return d;
}

// Pixels of the object away from its silhouette and from the poles (v within 0.08 of 0 or 1),
// where the per-triangle and per-pixel footprints legitimately pick different mip levels.
std::vector<bool> seamMask(Scene s) {
    s.render.texcoords = TexCoordMode::Perspective;
    s.render.debug = DebugView::Uv;
    const Framebuffer fb = renderFrame(s);
    std::vector<bool> mask(fb.uv.size(), false);
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const float v = fb.uv[fb.index(x, y)].y;
            mask[fb.index(x, y)] = interior(fb, x, y, 0, 2) && v > 0.08f && v < 0.92f;
        }
    return mask;
}

}  // namespace

TEST_CASE("per-vertex spherical and cylindrical coordinates leave no band along the u = 0/1 seam",
          "[texcoord][seam]") {
    const std::string tex = smoothUTexture();
    for (auto [shape, projection] : {std::pair{Shape::Sphere, Projection::Spherical},
                                     std::pair{Shape::Cylinder, Projection::Cylindrical}}) {
        Scene base = seamScene(shape, projection, tex);
        REQUIRE(seamPixels(base, 0.02) > 100);  // the seam runs through the view
        const std::vector<bool> mask = seamMask(base);
        REQUIRE(std::size_t(std::count(mask.begin(), mask.end(), true)) > 2500);
        // Trilinear too: a derivative that jumped by a whole turn at the seam would pick the
        // 1x1 level there and draw a grey line.
        for (Filter filter : {Filter::Bilinear, Filter::Trilinear}) {
            Scene s = base;
            s.render.filter = filter;
            const Framebuffer exact = renderFrame(s);  // perspective: projected per pixel
            REQUIRE(coveredPixels(exact) > 3000);
            for (TexCoordMode mode : {TexCoordMode::Affine, TexCoordMode::Subdivided}) {
                s.render.texcoords = mode;
                s.render.span = 8;
                const Framebuffer fb = renderFrame(s);
                const SeamDiff d = seamDiff(fb, exact, 6, mask);
                if (printMeasurements())
                    std::printf("seam, %s %s %s vs per-pixel: max diff %d, %zu px over 6, worst column %d\n",
                                toString(shape), toString(mode), toString(filter), d.maxDiff, d.over, d.worstColumn);
                INFO(toString(shape) << " " << toString(mode) << " " << toString(filter) << ": max diff " << d.maxDiff
                                     << ", " << d.over << " pixels over 6, worst column " << d.worstColumn);
                // A triangle interpolating across the whole texture would differ by up to 200
                // levels in a band one triangle (~7 pixels) wide and the height of the object.
                CHECK(d.maxDiff <= 12);
                CHECK(d.worstColumn <= 4);
                CHECK(coveredPixels(fb) == coveredPixels(exact));
            }
            // The comparison can see a band: the same texture turned by 1/8 of a turn differs widely.
            s.render.texcoords = TexCoordMode::Affine;
            s.objects[0].texture.offset = {0.125f, 0};
            CHECK(seamDiff(renderFrame(s), exact, 6, mask).worstColumn > 20);
        }
    }
}

namespace {

// Per-pixel (perspective mode) angular coordinates of a shape against the exact projection of
// the facet under each pixel centre, and of the smooth surface.
struct AngularError {
    double worstPixels = 0;  // error over footprint: a position error in pixels
    double worstSmooth = 0;  // uv units, away from the axis and the silhouette
    std::size_t pixels = 0, nearSeam = 0, smoothPixels = 0;
};

AngularError measureAngular(Shape shape, Projection projection) {
    Scene s = seamScene(shape, projection, "world.png");
    s.render.debug = DebugView::Uv;
    s.render.msaa = 1;  // the uv view's pixel against its centre's projection (msaa reads sample 0's triangle)
    Renderer renderer;
    const Framebuffer fb = renderFrame(s, renderer);
    const Texture& t = renderer.textures().get("world.png", "");
    REQUIRE(renderer.takeMessages().empty());
    const glm::dvec2 texSize(t.width(), t.height());
    const Object& o = s.objects[0];
    const Mesh mesh = buildMesh(o.shape, o.segments);
    const auto wrapped = [](glm::dvec2 d) {
        d.x -= std::round(d.x);  // u = 0 and u = 1 are the same texel column
        return glm::abs(d);
    };
    // The exact coordinate of the facet under each pixel centre (one more row and column for the
    // footprint), cast once per pixel.
    const int gw = fb.width + 1, gh = fb.height + 1;
    std::vector<std::optional<glm::dvec2>> grid(std::size_t(gw) * gh);
    for (int y = 0; y < gh; ++y)
        for (int x = 0; x < gw; ++x) {
            const Ray r = toObject(pixelRay(s, x, y), o);
            if (!smoothHit(Shape::Sphere, {r.origin / std::sqrt(2.0), r.dir})) continue;  // misses the bound
            const std::optional<glm::dvec3> p = meshHit(mesh, r);
            if (!p || std::abs(p->z) > 0.999) continue;  // missed, or on a cylinder cap
            grid[std::size_t(y) * gw + x] = specProject(projection, *p);
        }
    const auto reference = [&](int x, int y) { return grid[std::size_t(y) * gw + x]; };
    AngularError e;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const std::size_t i = fb.index(x, y);
            if (fb.objectId[i] != 0) continue;
            const std::optional<glm::dvec2> ref = reference(x, y), right = reference(x + 1, y),
                                            down = reference(x, y + 1);
            if (!ref || !right || !down) continue;
            const glm::dvec2 uv(fb.uv[i]);
            const glm::dvec2 d = wrapped(uv - *ref) * texSize;
            const double footprint = std::max(glm::length(wrapped(*right - *ref) * texSize),
                                              glm::length(wrapped(*down - *ref) * texSize));
            e.worstPixels = std::max(e.worstPixels, std::max(d.x, d.y) / footprint);
            e.nearSeam += wrapped(*ref).x < 0.02;
            ++e.pixels;

            const Ray r = toObject(pixelRay(s, x, y), o);
            const std::optional<glm::dvec3> q = smoothHit(shape, r);
            if (!q || std::hypot(q->x, q->y) < 0.5) continue;
            const glm::dvec3 normal = glm::normalize(shape == Shape::Sphere ? *q : glm::dvec3(q->x, q->y, 0));
            if (-glm::dot(normal, glm::normalize(r.dir)) < 0.3) continue;
            const glm::dvec2 err = wrapped(uv - specProject(projection, *q));
            e.worstSmooth = std::max({e.worstSmooth, err.x, err.y});
            ++e.smoothPixels;
        }
    if (printMeasurements())
        std::printf("%s per-pixel %s: %zu px (%zu at the seam): max error %.5f px vs the facets, %.5f uv vs the "
                    "smooth surface (%zu px)\n",
                    toString(shape), toString(projection), e.pixels, e.nearSeam, e.worstPixels, e.worstSmooth,
                    e.smoothPixels);
    return e;
}

}  // namespace

TEST_CASE("per-pixel spherical and cylindrical coordinates equal the projection of the surface point",
          "[texcoord][seam][perspective]") {
    for (auto [shape, projection] : {std::pair{Shape::Sphere, Projection::Spherical},
                                     std::pair{Shape::Cylinder, Projection::Cylindrical}}) {
        const AngularError e = measureAngular(shape, projection);
        INFO(toString(shape) << ": " << e.pixels << " pixels, " << e.worstSmooth << " vs the smooth surface");
        REQUIRE(e.pixels > 3000);
        REQUIRE(e.nearSeam > 100);  // the seam runs through the view
        REQUIRE(e.smoothPixels > 1500);
        // Against the ray-sphere (ray-cylinder) hit: only the 32-segment tessellation separates them.
        CHECK(e.worstSmooth <= 0.01);
        // Against the facets themselves: exact, up to float rounding (the next test asks 1/1000 px).
        CHECK(e.worstPixels <= 0.004);
    }
}

// Coverage snaps vertices to 1/256 pixel; the interpolation of texture coordinates should use the
// unsnapped positions, which the 1/w and attributes belong to. Interpolating from the snapped
// positions moves every coordinate by up to ~1/500 pixel (more on grazing facets), which at 160x
// minification is 0.46 texel. With unsnapped positions the same float pipeline reaches 0.0008 px
// on the grazing plane and 0.0001 px on the sphere.
TEST_CASE("perspective texcoords are exact to 1/1000 pixel on a grazing plane and on a sphere",
          "[texcoord][perspective][precision]") {
    const UvError plane = renderUv(grazingPlane(TexCoordMode::Perspective)).error;
    const AngularError sphere = measureAngular(Shape::Sphere, Projection::Spherical);
    const AngularError cylinder = measureAngular(Shape::Cylinder, Projection::Cylindrical);
    CAPTURE(plane.maxPixels, plane.maxTexels, sphere.worstPixels, cylinder.worstPixels);
    CHECK(plane.maxPixels <= 0.001);
    CHECK(sphere.worstPixels <= 0.001);
    CHECK(cylinder.worstPixels <= 0.001);
}

// ---------------------------------------------------------------------------------------------
// Solid textures across a cube edge

namespace {

// A cube turned 40 degrees about z: its -x and -y faces both face the camera, and the vertical
// edge between them runs down the middle of the frame with no silhouette next to it.
Scene cubeEdgeScene() {
    Scene s = tinyScene(160, 120);
    s.camera.position = {0, -4, 0.6f};
    Object o;
    o.shape = Shape::Cube;
    o.segments = 2;
    o.rotationDeg = {0, 0, 40};
    s.objects.push_back(o);
    return s;
}

// Mean colour step across the edge between the two faces (pixels one either side of it, found
// from the normals view), and the mean of the larger step at the same spacing just beside it on
// either face. A continuous texture changes across the edge no faster than beside it.
struct EdgeSteps {
    double across = 0, beside = 0;
    std::size_t rows = 0;
};

EdgeSteps edgeSteps(const Scene& scene) {
    Scene normals = scene;
    normals.render.debug = DebugView::Normals;
    const Framebuffer nfb = renderFrame(normals);
    const Framebuffer fb = renderFrame(scene);
    EdgeSteps e;
    for (int y = 0; y < fb.height; ++y) {
        int edge = -1;  // last pixel of the left face
        for (int x = 4; x + 4 < fb.width; ++x) {
            bool inside = true;
            for (int k = -4; k <= 4; ++k) inside = inside && fb.objectId[fb.index(x + k, y)] == 0;
            // The two faces' normals differ by ~40 levels in red and green.
            if (inside && maxChannelDiff(nfb.pixel(x, y), nfb.pixel(x + 1, y)) > 20) {
                edge = x;
                break;
            }
        }
        if (edge < 0) continue;
        const auto step = [&](int x0) {
            const glm::dvec3 d = glm::abs(rgb(fb, x0, y) - rgb(fb, x0 + 2, y));
            return std::max({d.x, d.y, d.z});
        };
        e.across += step(edge - 1);
        e.beside += std::max(step(edge - 3), step(edge + 1 + 1));
        ++e.rows;
    }
    if (e.rows) {
        e.across /= double(e.rows);
        e.beside /= double(e.rows);
    }
    return e;
}

}  // namespace

TEST_CASE("solid textures are continuous across a cube edge, unlike a uv image texture", "[texcoord][procedural]") {
    Scene s = cubeEdgeScene();
    Object& o = s.objects[0];
    for (ProceduralFunction f : {ProceduralFunction::Marble, ProceduralFunction::Noise, ProceduralFunction::Wood}) {
        o.texture = TextureDesc{};
        o.texture.type = TextureType::Procedural;
        o.texture.procedural.function = f;
        o.texture.procedural.frequency = 1.5f;
        o.texture.procedural.rings = 2;
        o.texture.procedural.color0 = {0.95f, 0.9f, 0.8f};
        o.texture.procedural.color1 = {0.2f, 0.3f, 0.5f};
        makeUnlit(s);
        const EdgeSteps e = edgeSteps(s);
        if (printMeasurements())
            std::printf("cube edge, %s: mean step across %.2f, beside %.2f grey levels (%zu rows)\n", toString(f),
                        e.across, e.beside, e.rows);
        INFO(toString(f) << ": across " << e.across << ", beside " << e.beside);
        REQUIRE(e.rows > 40);
        CHECK(e.beside > 1);  // the texture does vary there
        CHECK(e.across <= 1.5 * e.beside + 2);
    }
    // Control: an image texture in each face's own uv. The smooth-in-u image is continuous inside
    // a face, but u is (z+1)/2 on one side of this edge and 0 on the other.
    o.texture = TextureDesc{};
    o.texture.type = TextureType::Image;
    o.texture.image = smoothUTexture();
    const EdgeSteps e = edgeSteps(s);
    if (printMeasurements())
        std::printf("cube edge, smooth-u image in face uv: mean step across %.2f, beside %.2f\n", e.across, e.beside);
    INFO("image: across " << e.across << ", beside " << e.beside);
    CHECK(e.across > 3 * e.beside + 20);
}

// ---------------------------------------------------------------------------------------------
// Bump mapping

namespace {

Scene bumpScene(Shading shading, float amplitude, BumpMode mode = BumpMode::Noise) {
    Scene s = tinyScene(160, 120);
    s.camera.position = {0, -3, 0};
    s.render.shading = shading;
    s.light.position = {-3, -6, 4};
    Object o;
    o.shape = Shape::Sphere;
    o.segments = 48;
    o.rotationDeg = {10, 20, 30};
    o.material.color = {0.8f, 0.8f, 0.8f};
    o.bump.amplitude = amplitude;
    o.bump.frequency = 4;
    o.bump.mode = mode;
    s.objects.push_back(o);
    return s;
}

void translateAll(Scene& s, glm::vec3 by) {
    s.camera.position += by;
    s.camera.target += by;
    s.light.position += by;
    for (Object& o : s.objects) o.position += by;
}

bool identical(const Framebuffer& a, const Framebuffer& b) { return a.color == b.color; }

}  // namespace

TEST_CASE("noise bump is stable, moves with the object and is continuous, in Gouraud and Phong", "[texcoord][bump]") {
    for (Shading shading : {Shading::Gouraud, Shading::Phong}) {
        INFO(toString(shading));
        const Scene plain = bumpScene(shading, 0);
        const Scene bumped = bumpScene(shading, 0.1f);
        Renderer renderer;
        const Framebuffer a = renderFrame(bumped, renderer);
        const Framebuffer b = renderFrame(bumped, renderer);
        CHECK(identical(a, b));                    // same view, same pixels
        CHECK(identical(a, renderFrame(bumped)));  // in a fresh renderer too

        const Framebuffer flat = renderFrame(plain);
        const std::size_t covered = coveredPixels(a);
        REQUIRE(covered > 3000);
        const std::size_t changed = pixelsDiffering(a, flat, 4);
        CHECK(changed > covered / 3);  // the bump shows

        // Object, camera and light moved together: the same picture, up to float rounding.
        Scene moved = bumped;
        translateAll(moved, {3.25f, -1.5f, 2.0f});
        const std::size_t movedDiff = pixelsDiffering(a, renderFrame(moved), 2);
        CHECK(movedDiff <= covered / 200);
        // Control: the object turned a little under a still camera moves the bumps over its surface.
        Scene turned = bumped;
        turned.objects[0].rotationDeg.z += 8;
        CHECK(pixelsDiffering(a, renderFrame(turned), 4) > covered / 10);

        // Continuous: away from the silhouette, the largest step between neighbouring pixels
        // shrinks when the frame is rendered 4x finer. A jump at triangle edges would not shrink.
        Scene fine = bumped;
        fine.render.width *= 4;
        fine.render.height *= 4;
        const int step1 = maxNeighbourStep(a, 3), step4 = maxNeighbourStep(renderFrame(fine), 12);
        const int stepPlain = maxNeighbourStep(flat, 3);
        if (printMeasurements())
            std::printf("bump %s: %zu of %zu px changed, %zu differ after moving everything; largest neighbour "
                        "step %d, %d at 4x resolution (unbumped %d)\n",
                        toString(shading), changed, covered, movedDiff, step1, step4, stepPlain);
        CAPTURE(stepPlain, step1, step4);
        CHECK(step1 > stepPlain);
        CHECK(step4 <= 0.6 * step1);
    }
}

TEST_CASE("vertex-random bump is the same every frame and in every renderer, and follows its seed",
          "[texcoord][bump]") {
    Scene s = bumpScene(Shading::Gouraud, 0.3f, BumpMode::VertexRandom);
    Renderer r1;
    const Framebuffer a = renderFrame(s, r1);
    const Framebuffer b = renderFrame(s, r1);
    Renderer r2;
    const Framebuffer c = renderFrame(s, r2);
    CHECK(identical(a, b));
    CHECK(identical(a, c));
    const std::size_t covered = coveredPixels(a);
    const Framebuffer plain = renderFrame(bumpScene(Shading::Gouraud, 0));
    CHECK(pixelsDiffering(a, plain, 4) > covered / 3);
    s.objects[0].bump.seed = 2;
    const Framebuffer other = renderFrame(s, r1);
    CHECK(pixelsDiffering(a, other, 4) > covered / 3);
    s.objects[0].bump.seed = 1;
    CHECK(identical(a, renderFrame(s, r1)));
    // Phong reads the same perturbed vertex normals.
    s.render.shading = Shading::Phong;
    CHECK(identical(renderFrame(s, r1), renderFrame(s, r2)));
}

TEST_CASE("vertex-random bump tilts the normals by its amplitude", "[texcoord][bump]") {
    // The mean colour change against the unbumped sphere grows with the amplitude: a weaker bump
    // changes the shading less (nothing checked that the amplitude reaches the normals).
    const Framebuffer plain = renderFrame(bumpScene(Shading::Gouraud, 0));
    const auto meanChange = [&](float amplitude) {
        const Framebuffer f = renderFrame(bumpScene(Shading::Gouraud, amplitude, BumpMode::VertexRandom));
        double sum = 0;
        std::size_t n = 0;
        for (int y = 0; y < f.height; ++y)
            for (int x = 0; x < f.width; ++x) {
                if (!interior(f, x, y, 0)) continue;
                sum += glm::length(rgb(f, x, y) - rgb(plain, x, y));
                ++n;
            }
        return n ? sum / double(n) : 0.0;
    };
    const double weak = meanChange(0.05f), strong = meanChange(0.4f);
    CAPTURE(weak, strong);
    CHECK(weak > 0.2);
    CHECK(strong > 3 * weak);
}

// ---------------------------------------------------------------------------------------------
// Bad image files in a scene

namespace {

void writeBytes(const std::string& path, const void* data, std::size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), std::streamsize(size));
}

std::vector<char> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("a scene with missing, empty and truncated images renders placeholders and reports each once",
          "[texcoord][image]") {
    const std::string dir = std::filesystem::path(outPath("texcoord_probe")).parent_path().string();
    std::filesystem::remove(dir + "/texcoord_missing.png");
    writeBytes(dir + "/texcoord_empty.png", "", 0);
    const std::vector<char> png = readBytes(sourcePath("assets/textures/checker.png"));
    REQUIRE(png.size() > 1000);
    writeBytes(dir + "/texcoord_cut.png", png.data(), png.size() / 3);

    Scene s = tinyScene(320, 96);
    s.sourceDir = dir;
    s.render.filter = Filter::Nearest;  // the checks stay pure magenta and black
    const char* names[] = {"texcoord_missing.png", "texcoord_empty.png", "texcoord_cut.png", "texcoord_missing.png"};
    for (int i = 0; i < 4; ++i) {
        Object o;
        o.shape = Shape::Cube;
        o.segments = 1;
        o.position = {-3.3f + 2.2f * float(i), 0, 0};
        o.scale = glm::vec3(0.9f);
        o.texture.type = TextureType::Image;
        o.texture.image = names[i];
        s.objects.push_back(o);
    }
    makeUnlit(s);

    Renderer renderer;
    Framebuffer fb;
    renderer.render(s, fb);
    std::vector<std::string> messages = renderer.takeMessages();
    renderer.render(s, fb);
    const std::vector<std::string> second = renderer.takeMessages();
    messages.insert(messages.end(), second.begin(), second.end());

    CHECK(second.empty());
    CHECK(messages.size() == 3);
    for (const char* name : {"texcoord_missing.png", "texcoord_empty.png", "texcoord_cut.png"}) {
        INFO(name);
        const auto n = std::count_if(messages.begin(), messages.end(),
                                     [&](const std::string& m) { return m.find(name) != std::string::npos; });
        CHECK(n == 1);
    }
    // Each object shows the placeholder's magenta and black checks.
    for (int i = 0; i < 4; ++i) {
        std::size_t magenta = 0, black = 0, covered = 0;
        for (int y = 0; y < fb.height; ++y)
            for (int x = 0; x < fb.width; ++x) {
                if (fb.objectId[fb.index(x, y)] != i) continue;
                const glm::u8vec4 p = fb.pixel(x, y);
                magenta += p.r > 200 && p.g < 40 && p.b > 200;
                black += p.r < 40 && p.g < 40 && p.b < 40;
                ++covered;
            }
        INFO("object " << i << ": " << magenta << " magenta, " << black << " black of " << covered);
        CHECK(covered > 200);
        CHECK(magenta > covered / 5);
        CHECK(black > covered / 5);
        CHECK(magenta + black > covered * 8 / 10);
    }
}
