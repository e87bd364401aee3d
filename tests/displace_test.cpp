// True displacement (engine/src/displace.h, docs/displacement.md): the cut surface is closed
// where its base is (every edge, welded by position, has exactly two triangles, across UV seams,
// poles and the cube's hard edges), its error projected on screen stays under the tolerance
// (against the exact surface, the limit of ever finer cuts), a still view costs nothing, and
// patches the view cannot see are not cut.
#include <texview/camera.h>
#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/reference.h>
#include <texview/renderer.h>

#include "displace.h"
#include "support.h"

#include <catch2/catch.hpp>

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <tuple>

using namespace texview;

namespace {

// Bumps that tile (seamless across u = 0/1) and flatten towards v = 0 and 1, so that a sphere's
// exact surface has no tear at its poles: g in [0, 1].
std::shared_ptr<HeightField> bumps(int w = 64, int h = 32) {
    std::vector<float> g(std::size_t(w) * std::size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float band = std::sin(glm::pi<float>() * (float(y) + 0.5f) / float(h));
            g[std::size_t(y * w + x)] = 0.5f + 0.5f * std::sin(glm::two_pi<float>() * 3 * float(x) / float(w)) *
                                                   std::sin(glm::two_pi<float>() * 2 * float(y) / float(h)) * band * band;
        }
    return std::make_shared<HeightField>(w, h, std::move(g));
}

// A ramp in u: its two ends differ by almost 1 across the seam, so only the weld keeps it shut.
std::shared_ptr<HeightField> ramp(int w = 32, int h = 8) {
    std::vector<float> g(std::size_t(w) * std::size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) g[std::size_t(y * w + x)] = float(x) / float(w - 1);
    return std::make_shared<HeightField>(w, h, std::move(g));
}

DisplaceSource sphereOf(const Mesh& base, std::shared_ptr<HeightField> field, float scale) {
    DisplaceSource src;
    src.shape = Shape::Sphere;
    src.parts = {&base};
    src.field = std::move(field);
    src.scale = scale;
    return src;
}

DisplaceView viewAt(glm::vec3 eye, float tolerance = 0.5f, int w = 320, int h = 240) {
    DisplaceView v;
    v.camera.position = eye;
    v.camera.target = {0, 0, 0};
    v.camera.up = {0, 0, 1};
    v.camera.near = 0.05f;
    v.width = w, v.height = h;
    v.tolerancePx = tolerance;
    return v;
}

struct Key3 {
    float v[3];
    bool operator<(const Key3& o) const { return std::memcmp(v, o.v, sizeof(v)) < 0; }
};
Key3 key(glm::vec3 p) { return {{p.x, p.y, p.z}}; }

// Edges (between positions equal in value) that do not have exactly one triangle on each side
// running the other way: 0 for a closed, crack-free surface.
std::size_t openEdges(const std::vector<Mesh>& meshes) {
    std::map<std::pair<Key3, Key3>, int> count;  // +1 for a -> b, -1 for b -> a
    for (const Mesh& m : meshes)
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3)
            for (int k = 0; k < 3; ++k) {
                const Key3 a = key(m.positions[m.indices[t + std::size_t(k)]]);
                const Key3 b = key(m.positions[m.indices[t + std::size_t((k + 1) % 3)]]);
                if (!(a < b) && !(b < a)) continue;  // degenerate: no edge
                if (a < b) ++count[{a, b}];
                else --count[{b, a}];
            }
    std::size_t open = 0;
    for (const auto& [e, c] : count) open += c != 0;
    return open;
}

// Largest distance on screen, pixels, between the cut surface and the exact one at the
// centroid and edge midpoints of every cut triangle (the exact point at the same uv).
// perPatch, where given: the largest error of each patch's triangles.
float screenError(const DisplacedSurface& s, const DisplaceView& v, std::string* where = nullptr,
                  std::map<std::uint32_t, float>* perPatch = nullptr) {
    float worst = 0;
    const auto px = [&](glm::vec3 p) {
        const glm::vec4 q = projectToScreen(v.camera, v.width, v.height, glm::vec3(v.worldFromObject * glm::vec4(p, 1)));
        return glm::vec2(q) ;
    };
    for (std::size_t part = 0; part < s.meshes().size(); ++part) {
        const Mesh& m = s.meshes()[part];
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            const std::uint32_t* i = &m.indices[t];
            const glm::vec3 bs[4] = {{1 / 3.0f, 1 / 3.0f, 1 / 3.0f}, {0.5f, 0.5f, 0}, {0, 0.5f, 0.5f}, {0.5f, 0, 0.5f}};
            for (glm::vec3 b : bs) {
                const glm::vec3 p = b.x * m.positions[i[0]] + b.y * m.positions[i[1]] + b.z * m.positions[i[2]];
                const glm::vec2 uv = b.x * m.uvs[i[0]] + b.y * m.uvs[i[1]] + b.z * m.uvs[i[2]];
                // At a pole the sphere's uv is singular (the pole vertex's u is any): across a
                // triangle that touches one the same uv is no longer the same point.
                const auto pole = [&](int k) { return std::fabs(m.uvs[i[k]].y - 0.5f) > 0.4999f; };
                if (pole(0) || pole(1) || pole(2)) continue;
                const DisplacedPoint exact = s.evaluate(s.patchOf(part)[t / 3], uv);
                const glm::vec4 c = projectToScreen(v.camera, v.width, v.height, exact.position);
                if (c.w <= 0) continue;
                const float e = glm::length(px(p) - px(exact.position));
                if (e > worst && where) {
                    char buf[200];
                    const auto& po = s.patchOf(part);
                    std::size_t first = t / 3, count = 0;
                    while (first > 0 && po[first - 1] == po[t / 3]) --first;
                    for (std::size_t j = first; j < po.size() && po[j] == po[t / 3]; ++j) ++count;
                    std::snprintf(buf, sizeof buf, "patch %u tri %zu of %zu uv %.4f %.4f b %.2f %.2f %.2f", s.patchOf(part)[t / 3], t / 3 - first, count, uv.x, uv.y, b.x, b.y, b.z);
                    *where = buf;
                }
                worst = std::max(worst, e);
                if (perPatch) {
                    float& pe = (*perPatch)[s.patchOf(part)[t / 3]];
                    pe = std::max(pe, e);
                }
            }
        }
    }
    return worst;
}

}  // namespace

TEST_CASE("a displaced sphere, cube and cylinder are cut closed: every welded edge has two sides", "[displace]") {
    for (Shape shape : {Shape::Sphere, Shape::Cube, Shape::Cylinder}) {
        const Mesh base = buildMesh(shape, 16);
        for (auto field : {bumps(), ramp()}) {
            DisplaceSource src;
            src.shape = shape;
            src.parts = {&base};
            src.field = field;
            src.scale = 0.2f;
            DisplaceOptions opt;
            opt.cull = false;  // the whole surface: closed only if every patch is cut
            DisplacedSurface s(src, opt);
            s.update(viewAt({0, -4, 1.5f}, 2.0f));
            INFO(toString(shape));
            REQUIRE(s.stats().triangles > base.triangleCount());  // it was cut, finer where nearer
            CHECK(openEdges(s.meshes()) == 0);
        }
    }
}

TEST_CASE("without the weld the sphere's seam and poles crack, and without stitching its patches do", "[displace]") {
    const Mesh base = buildMesh(Shape::Sphere, 16);
    DisplaceSource src = sphereOf(base, ramp(), 0.2f);
    DisplaceOptions noWeld;
    noWeld.cull = false;
    noWeld.weld = false;
    DisplacedSurface a(src, noWeld);
    a.update(viewAt({0, -4, 1.5f}));
    CHECK(openEdges(a.meshes()) > 0);
    DisplaceOptions noStitch;
    noStitch.cull = false;
    noStitch.stitch = false;
    src.field = bumps();
    DisplacedSurface b(src, noStitch);
    b.update(viewAt({0, -2.5f, 0.5f}));
    CHECK(openEdges(b.meshes()) > 0);
}

TEST_CASE("the cut's error on screen stays under the tolerance, and a finer tolerance cuts finer", "[displace]") {
    const Mesh base = buildMesh(Shape::Sphere, 16);
    const DisplaceSource src = sphereOf(base, bumps(), 0.15f);
    std::size_t last = 0;
    for (float tol : {2.0f, 0.5f, 0.25f}) {
        DisplacedSurface s(src);
        const DisplaceView v = viewAt({0, -3.5f, 1}, tol);
        s.update(v);
        INFO("tolerance " << tol << ", " << s.stats().triangles << " triangles");
        CHECK(s.stats().tolerancePx == tol);
        CHECK(screenError(s, v) <= tol);
        CHECK(s.stats().triangles > last);
        last = s.stats().triangles;
    }
}

TEST_CASE("the cut is no finer than the tolerance asks: its patches' errors come near it", "[displace]") {
    // Each patch takes the coarsest count whose error bound is under the tolerance, on a ladder
    // of counts about 1.19x apart: measured on screen, half the patches reach at least 0.39 of
    // the tolerance (7 568 triangles, median 0.45; the old ladder 1.4x apart cut 10 726, median
    // 0.34; the edge factor 2.5 at every count, 8 025, median 0.43).
    const Mesh base = buildMesh(Shape::Sphere, 16);
    const DisplaceSource src = sphereOf(base, bumps(), 0.15f);
    DisplacedSurface s(src);
    const DisplaceView v = viewAt({0, -3.5f, 1}, 0.5f);
    s.update(v);
    std::string where;
    std::map<std::uint32_t, float> perPatch;
    const float worst = screenError(s, v, &where, &perPatch);
    std::vector<float> errors;
    for (const auto& [p, e] : perPatch) errors.push_back(e / v.tolerancePx);
    std::sort(errors.begin(), errors.end());
    const float median = errors[errors.size() / 2];
    INFO(s.stats().triangles << " triangles, " << errors.size() << " patches, median error " << median
                             << " of the tolerance, largest " << worst << " px at " << where);
    CHECK(worst <= v.tolerancePx);
    CHECK(median >= 0.39f);
    CHECK(s.stats().triangles <= 7800);
}

TEST_CASE("a still view costs nothing, a small move keeps the cut, patches off screen or facing away are not cut", "[displace]") {
    const Mesh base = buildMesh(Shape::Sphere, 16);
    const DisplaceSource src = sphereOf(base, bumps(), 0.1f);
    DisplacedSurface s(src);
    DisplaceView v = viewAt({0, -4, 0});
    CHECK(s.update(v).rebuilt);
    const std::size_t visible = s.stats().patchesVisible;
    INFO(visible << " of " << base.triangleCount() << " patches cut");
    CHECK(visible <= base.triangleCount() * 8 / 10);  // the far side is skipped
    CHECK(visible > base.triangleCount() / 3);
    CHECK_FALSE(s.update(v).rebuilt);
    v.camera.position.y -= 1e-4f;
    CHECK_FALSE(s.update(v).rebuilt);  // the same counts
    // Close and looking past the sphere's edge: most of it is off screen.
    DisplacedSurface near(src);
    DisplaceView side = viewAt({0, -1.5f, 0});
    side.camera.target = {2, -1.5f, 0};
    near.update(side);
    INFO(near.stats().patchesVisible << " cut looking past it");
    CHECK(near.stats().patchesVisible < visible / 2);
    CHECK(near.stats().patchesVisible > 0);
}

// ---- Through the renderer and the reference ------------------------------------------------

namespace {

// A height map written as a 16-bit PNG under the test outputs: g(x, y) = f(x / (w - 1)).
std::string heightPng(const std::string& name, int w, int h, float (*f)(float)) {
    HeightImage img;
    img.width = w, img.height = h, img.bits = 16;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) img.g.push_back(f(float(x) / float(w - 1)));
    const std::string path = test::outPath("displace/" + name + ".png");
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    REQUIRE(writeHeightPng16(path, img).empty());
    return path;
}

// Two scenes through one renderer; the first must draw without a message.
std::pair<Framebuffer, Framebuffer> renderBoth(const Scene& first, const Scene& second) {
    Renderer r;
    std::pair<Framebuffer, Framebuffer> out;
    r.render(first, out.first);
    CHECK(r.takeMessages().empty());
    r.render(second, out.second);
    return out;
}

Scene displacedSphere(const std::string& image, float scale, HeightMode mode = HeightMode::Displace) {
    Scene s = test::tinyScene(64, 48);
    s.render.background = {1, 0, 0};
    Object o;
    o.shape = Shape::Sphere;
    o.heightMap = {image, scale, mode};
    s.objects.push_back(o);
    return s;
}

}  // namespace

TEST_CASE("a displaced cube shows no background through its hard edges: it covers what the grown cube covers", "[displace]") {
    // g = 1 everywhere: mitred at its edges, the displaced cube is the cube grown by the scale.
    // Unwelded, each face would move out alone and the edges open by 0.25.
    Scene s = displacedSphere(heightPng("one", 8, 8, [](float) { return 1.0f; }), 0.25f);
    s.objects[0].shape = Shape::Cube;
    s.objects[0].rotationDeg = {30, 20, 40};  // three faces and their edges in view
    s.camera.position = {0, -6, 0};
    Scene grown = s;
    grown.objects[0].heightMap = {};
    grown.objects[0].scale = glm::vec3(1.25f);
    const auto [fb, ref] = renderBoth(s, grown);
    std::size_t inside = 0, background = 0;
    for (std::size_t i = 0; i < ref.objectId.size(); ++i) {
        if (ref.objectId[i] != 0) continue;
        ++inside;
        background += fb.objectId[i] != 0;
    }
    CHECK(inside > 400);
    CHECK(background == 0);
}

TEST_CASE("the reference meets a displaced sphere at the height the map gives", "[displace]") {
    // 65 x 49: the middle pixel's ray runs along the view axis and meets the sphere at u = 0.75,
    // v = 0.5, where the bilinear ramp gives g = (0.75 W - 0.5) / (W - 1).
    const int w = 32;
    for (HeightMode mode : {HeightMode::Displace, HeightMode::Bump, HeightMode::Parallax}) {
        Scene s = displacedSphere(heightPng("ramp-ref", w, 8, [](float x) { return x; }), 0.3f, mode);
        s.render.width = 65, s.render.height = 49;
        const ReferenceCaster caster(s, viewOf(s));
        int object = -1;
        float depth = 0;
        caster.castPixel(32, 24, &object, &depth);
        const float g = (0.75f * float(w) - 0.5f) / float(w - 1);
        INFO(toString(mode));
        CHECK(object == 0);
        CHECK(depth == Approx(5.0f - (1.0f + 0.3f * g)).margin(2e-3));
    }
}

TEST_CASE("a height map not in mode displace leaves the rasterizer's geometry as it was", "[displace]") {
    const std::string image = heightPng("ramp-geometry", 32, 8, [](float x) { return x; });
    Scene plain = displacedSphere("", 0.3f);
    plain.objects[0].segments = 24;
    Renderer r;
    Framebuffer a, b;
    const FrameStats without = r.render(plain, a);
    for (HeightMode mode : {HeightMode::Bump, HeightMode::Parallax}) {
        Scene s = plain;
        s.objects[0].heightMap = {image, 0.3f, mode};
        const FrameStats with = r.render(s, b);
        INFO(toString(mode));
        CHECK(with.trianglesIn == without.trianglesIn);
        CHECK(b.depth == a.depth);
    }
    Scene s = plain;
    s.objects[0].heightMap = {image, 0.3f, HeightMode::Displace};
    r.render(s, b);
    CHECK(b.depth != a.depth);  // displaced, the surface moved
}

// Not run by the suite ("[.]"): how much a moving camera's re-cut pops (docs/displacement.md).
// The camera dollies in by 0.2 % of its distance a frame. Each frame's change from the one
// before is counted (pixels whose largest channel moved by more than 8) at the default tolerance
// and with a cut 10 times finer, whose changes are nearly all the motion's own: the excess is
// the popping.
TEST_CASE("measure: popping while the camera dollies in", "[.][displace-measure]") {
    HeightImage img;
    img.width = 256, img.height = 128, img.bits = 16;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const float band = std::sin(glm::pi<float>() * (float(y) + 0.5f) / float(img.height));
            img.g.push_back(0.5f + 0.5f * std::sin(glm::two_pi<float>() * 8 * float(x) / 256.0f) *
                                       std::sin(glm::two_pi<float>() * 4 * float(y) / 128.0f) * band * band);
        }
    const std::string path = test::outPath("displace/bumps16.png");
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    REQUIRE(writeHeightPng16(path, img).empty());
    for (float tol : {0.5f, 0.05f}) {
        Scene s = displacedSphere(path, 0.12f);
        s.render.width = 320, s.render.height = 240;
        s.render.background = {0.2f, 0.25f, 0.3f};
        s.render.lodTolerancePx = tol;
        Renderer r;
        Framebuffer prev, fb;
        double over = 0, sumMax = 0;
        int worst = 0;
        const int frames = 60;
        for (int k = 0; k < frames; ++k) {
            s.camera.position = glm::vec3(0, -3.0f, 0.8f) * std::pow(0.998f, float(k));
            r.render(s, fb);
            if (k > 0) {
                int maxd = 0;
                for (std::size_t i = 0; i < fb.color.size(); ++i) {
                    int m = 0;
                    for (int c = 0; c < 3; ++c)
                        m = std::max(m, std::abs(int((fb.color[i] >> (8 * c)) & 255u) - int((prev.color[i] >> (8 * c)) & 255u)));
                    over += m > 8;
                    maxd = std::max(maxd, m);
                }
                sumMax += maxd, worst = std::max(worst, maxd);
            }
            std::swap(prev, fb);
        }
        std::printf("tolerance %.2f: pixels changed by more than 8 a frame %.1f, largest change mean %.1f worst %d\n", tol,
                    over / (frames - 1), sumMax / (frames - 1), worst);
    }
}

// Not run by the suite ("[.]"): the bench scene of docs/displacement.md (a sphere filling a third
// of 1280 x 720, 8-bit 8 x 4 bumps, scale 0.12): triangles cut and the largest error on screen
// they make, at a range of tolerances, so that the bound's excess over what the surface needs shows.
TEST_CASE("measure: triangles against the error they make, the bench sphere", "[.][displace-measure]") {
    const int w = 256, h = 128;
    std::vector<float> g;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float band = std::sin(glm::pi<float>() * (float(y) + 0.5f) / float(h));
            const float v = 0.5f + 0.5f * std::sin(glm::two_pi<float>() * 8 * float(x) / float(w)) *
                                       std::sin(glm::two_pi<float>() * 4 * float(y) / float(h)) * band * band;
            g.push_back(std::round(255 * std::clamp(v, 0.0f, 1.0f)) / 255);
        }
    const Mesh base = displacementBase(Shape::Sphere);
    const DisplaceSource src = sphereOf(base, std::make_shared<HeightField>(w, h, g), 0.12f);
    for (float tol : {0.5f, 1.0f, 2.0f, 4.0f, 8.0f}) {
        const auto t0 = std::chrono::steady_clock::now();
        DisplacedSurface s(src);
        DisplaceView v = viewAt({0, -2.25f, 0.3f}, tol, 1280, 720);
        v.camera.near = 0.1f;
        s.update(v);
        const auto t1 = std::chrono::steady_clock::now();
        std::string where;
        std::map<std::uint32_t, float> pe;
        const float e = screenError(s, v, &where, &pe);
        // How near each patch's error comes to the tolerance: a patch well under it is cut finer
        // than the pixel error asks for.
        int hb[10] = {};
        for (const auto& [p, x] : pe) ++hb[std::min(9, int(10 * x / tol))];
        for (int i = 0; i < 10; ++i) std::printf("  patches whose error is %.1f-%.1f of it: %d\n", i / 10.0, (i + 1) / 10.0, hb[i]);
        std::printf("tolerance %.2f: %zu triangles, %zu patches, error on screen %.3f px at %s\n", tol, s.stats().triangles,
                    s.stats().patchesVisible, e, where.c_str());
        DisplaceView moved = v;
        moved.camera.position *= 0.9f;  // counts change: cut again, the errors memoised
        s.update(moved);
        s.update(v);
        const auto t2 = std::chrono::steady_clock::now();
        std::printf("  first cut %.1f ms (busy), two cuts again %.1f ms\n", std::chrono::duration<double, std::milli>(t1 - t0).count(),
                    std::chrono::duration<double, std::milli>(t2 - t1).count());
        std::printf("  back at the first view: %zu triangles (hysteresis keeps the finer counts)\n", s.stats().triangles);
    }
}

TEST_CASE("a displaced sphere's clustered cut renders the same pixels and depth at 1, 2, 5 and 64 threads", "[displace][threads]") {
    Result<Scene> scene = loadScene(test::sourcePath("assets/scenes/bench/displaced-sphere.json"),
                                    {"render.width=320", "render.height=180"});
    REQUIRE(scene.ok());
    Renderer r;
    std::vector<Framebuffer> frames;
    for (int n : {1, 2, 5, 64}) {
        scene->render.threads = n;
        frames.emplace_back();
        const FrameStats st = r.render(*scene, frames.back());
        REQUIRE(st.trianglesIn >= kMinClusteredTriangles);  // cut into clusters, drawn in pieces
    }
    for (std::size_t k = 1; k < frames.size(); ++k) {
        INFO("frame " << k);
        CHECK(frames[k].color == frames[0].color);
        CHECK(frames[k].depth == frames[0].depth);
    }
}

TEST_CASE("a camera swaying back and forth does not cut again at every frame: the counts have hysteresis", "[displace]") {
    const Mesh base = buildMesh(Shape::Sphere, 16);
    const DisplaceSource src = sphereOf(base, bumps(), 0.1f);
    DisplacedSurface s(src);
    int cuts = 0;
    const int frames = 24;
    for (int k = 0; k < frames; ++k) {
        // Between two distances 3 % apart, so that some counts sit at a step between them.
        const DisplaceView v = viewAt(glm::vec3(0, -4, 0.5f) * (k % 2 ? 1.03f : 1.0f));
        cuts += s.update(v).rebuilt;
        CHECK(screenError(s, v) <= v.tolerancePx);  // kept counts still meet the tolerance
    }
    INFO(cuts << " cuts in " << frames << " frames");
    CHECK(cuts <= 2);
}

TEST_CASE("a normal map on a displaced surface is lit in the displaced surface's tangent frame", "[displace][detail]") {
    // Height 0 everywhere: the displaced sphere is the sphere, so with the library's tiles normal
    // map it must look as the plain normal-mapped sphere does (its analytic dP/du frame). Without
    // tangents on the cut, the kernel's fallback frame turns the map's detail.
    Scene s = displacedSphere(heightPng("zero", 8, 8, [](float) { return 0.0f; }), 0.3f);
    s.render.width = 160, s.render.height = 120;
    s.render.shading = Shading::Phong;
    s.camera.position = {1.2f, -2.6f, 1.4f};
    s.objects[0].normalMap = {"tiles_normal.png", 1.0f, false};
    s.objects[0].texture.scale = {2, 1};
    Scene plain = s;
    plain.objects[0].heightMap = {};
    plain.objects[0].segments = 96;
    const auto [a, b] = renderBoth(s, plain);
    std::size_t both = 0, differ = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        if (a.objectId[i] != 0 || b.objectId[i] != 0) continue;
        ++both;
        int m = 0;
        for (int c = 0; c < 3; ++c) m = std::max(m, std::abs(int((a.color[i] >> (8 * c)) & 255u) - int((b.color[i] >> (8 * c)) & 255u)));
        differ += m > 12;
    }
    INFO(differ << " of " << both << " pixels differ by more than 12");
    CHECK(both > 3000);
    CHECK(differ * 50 < both);  // under 2 %
}
