// Coverage: watertightness with the top-left rule, depth order, and the near plane.
#include "support.h"

#include <texview/camera.h>
#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/renderer.h>
#include <texview/reference.h>

#include "raster.h"

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

using namespace texview;

namespace {

struct Projected {
    glm::dvec2 p[3];
};

// The mesh's front-facing triangles projected to pixels, in double precision, by the same SPEC
// matrices but none of the renderer's code.
std::vector<Projected> frontTriangles(const Scene& s, const Object& o) {
    const Mesh m = o.shape == Shape::Mesh ? o.model->fullMesh() : buildMesh(o.shape, o.segments);
    const glm::dmat4 clip = glm::dmat4(clipFromWorld(s.camera, s.render.width, s.render.height)) *
                            glm::dmat4(worldFromObject(o));
    std::vector<Projected> out;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        Projected pr;
        for (int i = 0; i < 3; ++i) {
            const glm::dvec4 c = clip * glm::dvec4(glm::dvec3(m.positions[m.indices[3 * t + i]]), 1.0);
            REQUIRE(c.w > 0);
            pr.p[i] = {(c.x / c.w * 0.5 + 0.5) * s.render.width, (0.5 - c.y / c.w * 0.5) * s.render.height};
        }
        const double area = (pr.p[1].x - pr.p[0].x) * (pr.p[2].y - pr.p[0].y) -
                            (pr.p[1].y - pr.p[0].y) * (pr.p[2].x - pr.p[0].x);
        if (m.closed ? area > 0 : area != 0) out.push_back(pr);  // clockwise on screen = front
    }
    return out;
}

// Signed distance (pixels) from q to the triangle's boundary; > 0 inside.
double insideDistance(const Projected& t, glm::dvec2 q) {
    double d = 1e30;
    double area = (t.p[1].x - t.p[0].x) * (t.p[2].y - t.p[0].y) - (t.p[1].y - t.p[0].y) * (t.p[2].x - t.p[0].x);
    const double sign = area > 0 ? 1 : -1;
    for (int i = 0; i < 3; ++i) {
        const glm::dvec2 a = t.p[i], b = t.p[(i + 1) % 3];
        const glm::dvec2 e = b - a;
        const double len = glm::length(e);
        if (len == 0) return -1;
        d = std::min(d, sign * (e.x * (q.y - a.y) - e.y * (q.x - a.x)) / len);
    }
    return d;
}

struct CoverageReport {
    std::size_t twice = 0, missed = 0, extra = 0, covered = 0, ambiguous = 0;
};

// Each sample of each pixel (the pixel centre at msaa 1) against the analytic triangles, through
// the overdraw view, which counts per sample. Triangles are listed in 8 x 8-pixel cells by their
// bounding box widened by 0.6 pixel: a sample outside every box of its pixel's cell is outside
// every triangle.
CoverageReport checkCoverage(Scene s, int samples = 1) {
    s.render.debug = DebugView::Overdraw;
    s.render.msaa = samples;
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    REQUIRE(fb.samples == samples);
    REQUIRE(fb.overdraw.size() == fb.color.size() * std::size_t(samples));
    const auto tris = frontTriangles(s, s.objects[0]);
    constexpr int kCell = 8;
    const int cellsX = (fb.width + kCell - 1) / kCell, cellsY = (fb.height + kCell - 1) / kCell;
    std::vector<std::vector<std::size_t>> cells(std::size_t(cellsX * cellsY));
    for (std::size_t k = 0; k < tris.size(); ++k) {
        const Projected& t = tris[k];
        const double x0 = std::min({t.p[0].x, t.p[1].x, t.p[2].x}) - 0.6, x1 = std::max({t.p[0].x, t.p[1].x, t.p[2].x}) + 0.6;
        const double y0 = std::min({t.p[0].y, t.p[1].y, t.p[2].y}) - 0.6, y1 = std::max({t.p[0].y, t.p[1].y, t.p[2].y}) + 0.6;
        for (int cy = std::max(0, int(y0) / kCell); cy <= std::min(cellsY - 1, int(std::max(0.0, y1)) / kCell); ++cy)
            for (int cx = std::max(0, int(x0) / kCell); cx <= std::min(cellsX - 1, int(std::max(0.0, x1)) / kCell); ++cx)
                if (x1 >= 0 && y1 >= 0) cells[std::size_t(cy * cellsX + cx)].push_back(k);
    }
    const SamplePattern& sp = samplePattern(samples);
    CoverageReport rep;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x)
            for (int k = 0; k < samples; ++k) {
                const glm::dvec2 q{x + 0.5 + sp.x[k] / 16.0, y + 0.5 + sp.y[k] / 16.0};
                double best = -1e30;
                for (std::size_t t : cells[std::size_t((y / kCell) * cellsX + x / kCell)])
                    best = std::max(best, insideDistance(tris[t], q));
                const int count = fb.overdraw[fb.index(x, y) * std::size_t(samples) + std::size_t(k)];
                rep.covered += count > 0;
                if (count > 1) ++rep.twice;
                if (std::abs(best) < 0.01) {  // within the 1/256-pixel vertex snap of a silhouette edge: either answer is right
                    ++rep.ambiguous;
                    continue;
                }
                if (best > 0 && count == 0) ++rep.missed;
                if (best < 0 && count > 0) ++rep.extra;
            }
    return rep;
}

// Every pixel of the silhouette covered once: none twice, none missed, none outside.
void checkWatertight(const CoverageReport& rep, std::size_t minCovered) {
    CHECK(rep.covered > minCovered);
    CHECK(rep.twice == 0);
    CHECK(rep.missed == 0);
    CHECK(rep.extra == 0);
}

Scene facingPlaneScene(glm::vec3 camPos, glm::vec3 rot, float segments) {
    Scene s = test::tinyScene(97, 61);
    s.camera.position = camPos;
    s.camera.target = {0.013f, 0.021f, 0};
    s.camera.up = {0, 1, 0};
    Object o;
    o.shape = Shape::Plane;
    o.segments = int(segments);
    o.rotationDeg = rot;
    o.scale = {1.3f, 0.9f, 1};
    s.objects.push_back(o);
    return s;
}

}  // namespace

TEST_CASE("a subdivided plane facing the camera covers each pixel of its silhouette exactly once", "[raster]") {
    const glm::vec3 poses[] = {{0, 0, 3}, {0.37f, -0.21f, 2.71f}, {-0.5f, 0.25f, 1.93f}};
    const glm::vec3 rotations[] = {{0, 0, 0}, {3.7f, -11.3f, 17.9f}, {0, 0, 45}};
    for (int samples : {1, 4, 8})
    for (const auto& pos : poses)
        for (const auto& rot : rotations) {
            const CoverageReport rep = checkCoverage(facingPlaneScene(pos, rot, 7), samples);
            INFO("camera " << pos.x << "," << pos.y << "," << pos.z << " rotation " << rot.x << "," << rot.y << "," << rot.z
                           << ", " << samples << " samples a pixel");
            checkWatertight(rep, std::size_t(500 * samples));
        }
}

TEST_CASE("a 64-segment sphere covers its silhouette exactly once from several poses", "[raster]") {
    const glm::vec3 poses[] = {{0, -4, 0}, {1.37f, -3.11f, 0.73f}, {-2.5f, 1.25f, 2.05f}};
    const glm::vec3 rotations[] = {{0, 0, 0}, {13.1f, 27.7f, 5.3f}};
    for (int samples : {1, 4, 8})
    for (const auto& pos : poses)
        for (const auto& rot : rotations) {
            // Multisampled, one pose each (13 s of the ASan pass at every pose, 3 s so): 4 samples
            // the second pose, 8 the third, both rotated.
            if (samples > 1 && (&pos - poses != (samples == 4 ? 1 : 2) || &rot != &rotations[1])) continue;
            Scene s = test::tinyScene(128, 96);
            s.camera.position = pos;
            s.camera.target = {0.031f, -0.017f, 0.009f};
            Object o;
            o.shape = Shape::Sphere;
            o.segments = 64;
            o.position = {0.05f, 0.02f, -0.03f};
            o.rotationDeg = rot;
            s.objects.push_back(o);
            const CoverageReport rep = checkCoverage(s, samples);
            INFO("camera " << pos.x << "," << pos.y << "," << pos.z << ", " << samples << " samples a pixel");
            checkWatertight(rep, std::size_t(1000 * samples));
        }
}

TEST_CASE("a loaded mesh covers its silhouette exactly once across UV seams and material boundaries", "[raster][model]") {
    // The OBJ sphere's u = 0/1 seam and its two materials' boundary are vertex splits: each part
    // draws with its own vertices, which must meet the other's exactly.
    Result<Model> loaded = loadModel(test::writeTextFile("raster/seams.obj", test::sphereObj(40, true)));
    REQUIRE(loaded);
    REQUIRE(loaded->levels[0].parts.size() == 2);
    const auto model = std::make_shared<const Model>(std::move(*loaded));
    const glm::vec3 poses[] = {{0, -4, 0}, {-3.1f, 0.4f, 0.9f}, {1.7f, 2.9f, -1.3f}};
    for (const auto& pos : poses) {
        Scene s = test::tinyScene(128, 96);
        s.camera.position = pos;
        s.camera.target = {0.021f, -0.013f, 0.007f};
        Object o;
        o.shape = Shape::Mesh;
        o.model = model;
        o.autoSegments = false;  // "full": the file's triangles, which frontTriangles projects
        o.rotationDeg = {7.3f, 11.9f, 23.1f};
        s.objects.push_back(o);
        const CoverageReport rep = checkCoverage(s);
        INFO("camera " << pos.x << "," << pos.y << "," << pos.z);
        checkWatertight(rep, 1000);
    }
}

namespace {

// 64 x 64 pixels over [-1,1]^2 at z = 0: one pixel is 1/32 of a unit (the camera's fov makes the
// visible half-height 1 at distance 2).
Scene pixelGridScene() {
    Scene s = test::tinyScene(64, 64);
    s.camera.position = {0, 0, 2};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 1, 0};
    s.camera.fovYDeg = float(2 * glm::degrees(std::atan(0.5)));
    return s;
}

}  // namespace

TEST_CASE("edges through exact pixel centres and samples go to exactly one triangle (top-left rule)", "[raster][msaa]") {
    // The screen spans [-1,1] in 64 pixels (1/32 each); a 9x9 plane of half-size 31.5/32 puts every
    // grid vertex and grid line on pixel centres 0, 7, ..., 63. Left/top edges own their centres,
    // right/bottom ones do not: exactly 63 x 63 pixels, none twice. Multisampled, the plane moves by
    // sample 0's offset, so its grid lines run through sample 0 of those pixels: 63 x 63 of each
    // sample, none twice.
    for (int samples : {1, 4, 8}) {
        Scene s = pixelGridScene();
        const SamplePattern& sp = samplePattern(samples);
        Object o;
        o.shape = Shape::Plane;
        o.segments = 9;
        o.scale = {31.5f / 32, 31.5f / 32, 1};
        o.position = {float(sp.x[0]) / (16 * 32), -float(sp.y[0]) / (16 * 32), 0};  // y up in the world
        s.objects.push_back(o);
        s.render.debug = DebugView::Overdraw;
        s.render.msaa = samples;
        Renderer r;
        Framebuffer fb;
        r.render(s, fb);
        INFO(samples << " samples a pixel");
        for (int k = 0; k < samples; ++k) {
            std::size_t twice = 0, once = 0;
            for (std::size_t i = 0; i < fb.color.size(); ++i) {
                const std::uint16_t c = fb.overdraw[i * std::size_t(samples) + std::size_t(k)];
                twice += c > 1;
                once += c == 1;
            }
            INFO("sample " << k);
            CHECK(twice == 0);
            CHECK(once == 63u * 63u);
        }
        const auto at = [&](int x, int y) { return fb.overdraw[fb.index(x, y) * std::size_t(samples)]; };
        CHECK(at(0, 0) == 1);
        CHECK(at(63, 10) == 0);
        CHECK(at(10, 63) == 0);
    }
}

namespace {

// A plane of the colour 1 (ambient only, no texture) over pixel columns x < edgeX, every row.
Scene halfPlaneScene(double edgeX, int samples) {
    Scene s = pixelGridScene();
    s.light.ambient = {1, 1, 1};
    Object o;
    o.shape = Shape::Plane;
    o.segments = 1;
    o.material = {glm::vec3(1), 1, 0, 0, 1};
    const double right = edgeX / 32 - 1, left = -2;
    o.position = {float((left + right) / 2), 0, 0};
    o.scale = {float((right - left) / 2), 2, 1};
    s.objects.push_back(o);
    s.render.msaa = samples;
    return s;
}

}  // namespace

TEST_CASE("a multisampled edge pixel resolves to the share of its samples the surface covers", "[raster][msaa]") {
    // The edge at x = 10.5 splits pixel 10 through its centre: half of the 4 and of the 8 samples lie
    // left of it (x offsets -2, -6 of 4 and -1, -3, -5, -7 of 8 sixteenths), so white over black
    // resolves to 128. At 10.75, 3 of 4 and 6 of 8: 191. One sample a pixel leaves 0 or 255.
    for (const auto& [edge, expected] : {std::pair<double, int>{10.5, 128}, {10.75, 191}})
        for (int samples : {1, 4, 8}) {
            Renderer r;
            Framebuffer fb;
            r.render(halfPlaneScene(edge, samples), fb);
            INFO("edge at " << edge << ", " << samples << " samples a pixel");
            for (int y : {0, 17, 63}) {
                CHECK(int(fb.pixel(9, y).r) == 255);
                CHECK(int(fb.pixel(11, y).r) == 0);
                const glm::u8vec4 p = fb.pixel(10, y);
                if (samples == 1) {
                    CHECK((p.r == 0 || p.r == 255));
                } else {
                    CHECK(int(p.r) == expected);
                    CHECK(int(p.g) == expected);
                    CHECK(int(p.b) == expected);
                }
                CHECK(int(p.a) == 255);
            }
        }
}

TEST_CASE("multisampled debug views and picking read each pixel's sample 0", "[raster][msaa]") {
    // The edge at 10.5 leaves sample 0 of pixel 10 inside at 4 samples (offset -2/16) and outside at
    // 8 (+1/16): the views show that sample whole, never a blend.
    for (int samples : {4, 8}) {
        const bool inside = samples == 4;
        for (DebugView view : {DebugView::None, DebugView::Depth, DebugView::Overdraw, DebugView::Normals}) {
            Scene s = halfPlaneScene(10.5, samples);
            s.render.debug = view;
            Renderer r;
            Framebuffer fb;
            r.render(s, fb);
            INFO(samples << " samples, view " << toString(view));
            CHECK(fb.objectId[fb.index(10, 20)] == (inside ? 0 : -1));
            CHECK(fb.objectId[fb.index(9, 20)] == 0);
            if (view == DebugView::None) continue;
            CHECK(fb.pixel(10, 20) == fb.pixel(inside ? 9 : 11, 20));
        }
    }
}

TEST_CASE("multisampling brings a silhouette closer to the area-sampled ground truth", "[raster][msaa]") {
    Scene s = test::tinyScene(96, 72);
    s.camera.position = {0.4f, -4, 0.9f};
    Object o;
    o.shape = Shape::Sphere;
    o.segments = 48;
    o.material.color = {0.9f, 0.8f, 0.3f};
    s.objects.push_back(o);
    s.render.background = {0.1f, 0.2f, 0.6f};
    GroundTruth truth;
    renderGroundTruth(s, 8, truth);
    double psnr[9] = {};
    for (int samples : {1, 4, 8}) {
        s.render.msaa = samples;
        Renderer r;
        Framebuffer fb;
        r.render(s, fb);
        psnr[samples] = measureError(fb, truth).psnrAll;
    }
    INFO("PSNR all pixels: 1 sample " << psnr[1] << " dB, 4 samples " << psnr[4] << ", 8 samples " << psnr[8]);
    CHECK(psnr[4] > psnr[1] + 5);
    CHECK(psnr[8] > psnr[4]);
}

TEST_CASE("overlapping objects give the same image in either draw order", "[raster]") {
    Scene s = test::tinyScene(96, 72);
    s.camera.position = {1, -5, 2};
    Object a;
    a.shape = Shape::Sphere;
    a.segments = 24;
    a.material.color = {0.9f, 0.2f, 0.2f};
    Object b;
    b.shape = Shape::Cube;
    b.segments = 2;
    b.position = {0.6f, -0.3f, 0.2f};
    b.rotationDeg = {10, 20, 30};
    b.scale = {0.7f, 0.7f, 0.7f};
    b.material.color = {0.2f, 0.3f, 0.9f};
    s.objects = {a, b};
    Renderer r;
    Framebuffer f1, f2;
    r.render(s, f1);
    s.objects = {b, a};
    r.render(s, f2);
    std::size_t differ = 0, redPixels = 0, bluePixels = 0;
    for (int y = 0; y < f1.height; ++y)
        for (int x = 0; x < f1.width; ++x) {
            differ += f1.pixel(x, y) != f2.pixel(x, y);
            const auto p = f1.pixel(x, y);
            redPixels += p.r > p.b + 20;
            bluePixels += p.b > p.r + 20;
        }
    CHECK(differ == 0);
    CHECK(redPixels > 100);
    CHECK(bluePixels > 100);
}

namespace {

// Ray from the eye through pixel centre (x, y), in world space.
glm::dvec3 rayDirection(const Scene& s, double x, double y) {
    const glm::dmat4 inv = glm::inverse(glm::dmat4(clipFromWorld(s.camera, s.render.width, s.render.height)));
    const double nx = x / s.render.width * 2 - 1, ny = 1 - y / s.render.height * 2;
    const glm::dvec4 far = inv * glm::dvec4(nx, ny, 1, 1);
    return glm::normalize(glm::dvec3(far) / far.w - glm::dvec3(s.camera.position));
}

double viewDepth(const Scene& s, glm::dvec3 p) {
    const glm::dvec3 fwd = glm::normalize(glm::dvec3(s.camera.target - s.camera.position));
    return glm::dot(p - glm::dvec3(s.camera.position), fwd);
}

// Allows a mismatch only where the analytic answer itself changes within one pixel.
std::size_t mismatchesAwayFromEdges(const std::vector<int>& expected, const Framebuffer& fb) {
    std::size_t bad = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const int e = expected[fb.index(x, y)];
            if (fb.objectId[fb.index(x, y)] == e) continue;
            bool edge = false;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = x + dx, yy = y + dy;
                    if (xx >= 0 && yy >= 0 && xx < fb.width && yy < fb.height && expected[fb.index(xx, yy)] != e)
                        edge = true;
                }
            bad += !edge;
        }
    return bad;
}

bool finiteFrame(const Framebuffer& fb) {
    for (std::size_t i = 0; i < fb.depth.size(); ++i)
        if (fb.objectId[i] >= 0 && !(fb.depth[i] >= 0 && fb.depth[i] <= 1)) return false;
    return true;
}

}  // namespace

TEST_CASE("a near plane cutting through a sphere leaves the true coverage, no NaN, no streaks", "[raster][clip]") {
    Scene s = test::tinyScene(160, 120);
    s.camera.near = 0.7f;
    s.camera.position = {0.1f, -1.6f, 0.05f};  // 0.6 outside the surface, so the near plane cuts it
    s.camera.target = {0, 0, 0};
    Object o;
    o.shape = Shape::Sphere;
    o.segments = 256;
    s.objects.push_back(o);
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    REQUIRE(finiteFrame(fb));

    // Closed and back-face culled: a pixel shows the sphere iff the ray's entry point lies in [near, far].
    std::vector<int> expected(fb.color.size(), -1);
    std::size_t hole = 0, covered = 0;
    const glm::dvec3 eye(s.camera.position);
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const glm::dvec3 d = rayDirection(s, x + 0.5, y + 0.5);
            const double b = glm::dot(eye, d), c = glm::dot(eye, eye) - 1, disc = b * b - c;
            if (disc < 0) continue;
            const double t = -b - std::sqrt(disc);
            const double depth = viewDepth(s, eye + t * d);
            if (depth >= s.camera.near && depth <= s.camera.far) {
                expected[fb.index(x, y)] = 0;
                ++covered;
            } else if (t > 0) {
                ++hole;
            }
        }
    REQUIRE(hole > 500);     // the cut is really in view
    REQUIRE(covered > 500);
    CHECK(mismatchesAwayFromEdges(expected, fb) == 0);
}

TEST_CASE("a camera inside a room of planes sees every wall it should, with no gaps", "[raster][clip]") {
    Scene s = test::tinyScene(160, 120);
    s.camera.position = {0.3f, -0.7f, 0.2f};
    s.camera.target = {2.0f, 1.0f, 0.4f};
    s.camera.near = 0.05f;
    s.camera.fovYDeg = 100;
    // Walls of the box [-1,1]^3, two-sided planes, each with its own id.
    const glm::vec3 positions[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::vec3 rotations[6] = {{0, 90, 0}, {0, 90, 0}, {90, 0, 0}, {90, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    for (int i = 0; i < 6; ++i) {
        Object w;
        w.shape = Shape::Plane;
        w.segments = 3;
        w.position = positions[i];
        w.rotationDeg = rotations[i];
        s.objects.push_back(w);
    }
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    REQUIRE(finiteFrame(fb));
    std::vector<int> expected(fb.color.size(), -1);
    const glm::dvec3 eye(s.camera.position);
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const glm::dvec3 d = rayDirection(s, x + 0.5, y + 0.5);
            double best = 1e30;
            int id = -1;
            for (int i = 0; i < 6; ++i) {
                const int axis = i / 2;
                const double wall = i % 2 ? -1 : 1;
                if (d[axis] == 0) continue;
                const double t = (wall - eye[axis]) / d[axis];
                if (t > 0 && t < best) best = t, id = i;
            }
            expected[fb.index(x, y)] = id;
        }
    std::size_t background = 0;
    for (std::int32_t id : fb.objectId) background += id < 0;
    CHECK(background == 0);
    CHECK(mismatchesAwayFromEdges(expected, fb) == 0);
}

TEST_CASE("triangles behind the camera or crossing w = 0 never reach the rasterizer unclipped", "[raster][clip]") {
    // A huge floor under a level camera extends far behind it; without clipping it would wrap.
    Scene s = test::tinyScene(120, 80);
    s.camera.position = {0.2f, 0.1f, 1};
    s.camera.target = {0, 10, 0.5f};
    s.camera.far = 5000;
    Object floor;
    floor.shape = Shape::Plane;
    floor.segments = 1;
    floor.scale = {1000, 1000, 1};
    s.objects.push_back(floor);
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    REQUIRE(finiteFrame(fb));
    std::vector<int> expected(fb.color.size(), -1);
    const glm::dvec3 eye(s.camera.position);
    std::size_t floorPixels = 0;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const glm::dvec3 d = rayDirection(s, x + 0.5, y + 0.5);
            if (d.z >= 0) continue;
            const glm::dvec3 hit = eye + (-eye.z / d.z) * d;
            if (std::abs(hit.x) <= 1000 && std::abs(hit.y) <= 1000) expected[fb.index(x, y)] = 0, ++floorPixels;
        }
    REQUIRE(floorPixels > 2000);
    CHECK(mismatchesAwayFromEdges(expected, fb) == 0);
}

namespace {

// Two parallel planes facing the camera, `gap` apart at view depth `dist`; the far one drawn
// first. Returns the fraction of overlap pixels where the far plane wrongly shows through.
double zFightFraction(float dist, float gap, float nearPlane) {
    Scene s = test::tinyScene(64, 64);
    s.camera.position = {0, 0, dist};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 1, 0};
    s.camera.near = nearPlane;
    s.camera.far = 2 * dist;
    s.camera.fovYDeg = 10;
    Object back, front;
    back.shape = front.shape = Shape::Plane;
    back.segments = front.segments = 4;
    back.scale = front.scale = {dist, dist, 1};
    front.position = {0, 0, gap};
    s.objects = {back, front};
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    std::size_t wrong = 0;
    for (std::int32_t id : fb.objectId) wrong += id == 0;
    return double(wrong) / double(fb.objectId.size());
}

}  // namespace

TEST_CASE("depth precision: 32-bit window z resolves near/d^2-sized gaps and fights below them", "[raster][depth]") {
    // Resolution of window z at view depth d is about 6e-8 * d^2 / near (docs/architecture.md).
    CHECK(zFightFraction(10, 0.001f, 0.1f) == 0);    // 1 mm at 10 units: 16x the bound
    CHECK(zFightFraction(100, 0.05f, 0.1f) == 0);    // 5 cm at 100 units: 8x the bound
    CHECK(zFightFraction(100, 0.0005f, 0.1f) > 0.2); // 0.5 mm at 100 units: z-fighting
    CHECK(zFightFraction(100, 0.0005f, 10.0f) == 0); // the same gap with near = 10 resolves
}

TEST_CASE("more distinct tessellations in one frame than the mesh cache keeps", "[raster]") {
    // 70 spheres, each with its own segment count: the cache must not drop meshes mid-frame.
    Scene s = test::tinyScene(96, 64);
    s.camera.position = {0, -40, 10};
    for (int i = 0; i < 70; ++i) {
        Object o;
        o.shape = Shape::Sphere;
        o.segments = 3 + i;
        o.position = {float(i % 10) * 2.5f - 12, float(i / 10) * 2.5f - 8, 0};
        s.objects.push_back(o);
    }
    Renderer r;
    Framebuffer fb;
    const FrameStats first = r.render(s, fb);
    const FrameStats second = r.render(s, fb);
    CHECK(first.trianglesIn == second.trianglesIn);
    CHECK(first.pixelsShaded == second.pixelsShaded);
    CHECK(first.pixelsShaded > 150);
}

namespace {

// The sample offsets docs/scene-format.md lists for `samples` ("- 4: the rotated grid (-2,-6), ..."),
// in 1/16 pixel, y down: what a user reads, kept apart from the engine's table.
std::vector<glm::ivec2> documentedSamples(int samples) {
    std::ifstream in(test::sourcePath("docs/scene-format.md"));
    std::string line;
    const std::string head = "- " + std::to_string(samples) + ":";
    std::vector<glm::ivec2> out;
    while (std::getline(in, line)) {
        if (line.rfind(head, 0) != 0) continue;
        const std::regex pair(R"(\((-?\d+),\s*(-?\d+)\))");
        for (auto it = std::sregex_iterator(line.begin(), line.end(), pair); it != std::sregex_iterator(); ++it)
            out.push_back({std::stoi((*it)[1]), std::stoi((*it)[2])});
        break;
    }
    return out;
}

// A plane of the colour 1 (ambient only) over the pixels left of x = edge (vertical) or above
// y = edge (horizontal), in pixels, y down; the background is not black, so a sample the resolve
// leaves out changes the pixel whichever side it is on.
Scene edgeScene(bool vertical, double edge, int samples) {
    Scene s = pixelGridScene();
    s.light.ambient = {1, 1, 1};
    s.render.background = {0.2f, 0.4f, 0.6f};
    s.render.msaa = samples;
    Object o;
    o.shape = Shape::Plane;
    o.segments = 1;
    o.material = {glm::vec3(1), 1, 0, 0, 1};
    if (vertical) {
        const double right = edge / 32 - 1, left = -2;  // pixel x -> world x / 32 - 1
        o.position = {float((left + right) / 2), 0, 0};
        o.scale = {float((right - left) / 2), 2, 1};
    } else {
        const double bottom = 1 - edge / 32, top = 2;  // pixel y -> world 1 - y / 32
        o.position = {0, float((bottom + top) / 2), 0};
        o.scale = {2, float((top - bottom) / 2), 1};
    }
    s.objects.push_back(o);
    return s;
}

// Draws `a` alone and then with a blue copy of itself drawn after it: the copy's object index
// holds no pixel and changes no colour when equal depths keep the first surface.
struct TieResult {
    std::size_t first = 0, second = 0, differ = 0;
};
TieResult drawWithCopy(Scene s, const Object& a) {
    Object b = a;
    b.material.color = {0, 0, 1};
    s.objects = {a};
    Renderer r;
    Framebuffer alone, fb;
    r.render(s, alone);
    s.objects = {a, b};
    r.render(s, fb);
    TieResult t;
    for (std::int32_t id : fb.objectId) t.first += id == 0, t.second += id == 1;
    for (std::size_t i = 0; i < fb.color.size(); ++i) t.differ += fb.color[i] != alone.color[i];
    return t;
}

}  // namespace

TEST_CASE("the samples sit at the positions docs/scene-format.md lists, and the resolve weighs each of them",
          "[raster][msaa]") {
    // An edge through pixel 10 at 10.5 + (c + 0.5) / 16 covers exactly the samples whose offset
    // along the axis is <= c (never one on the edge: offsets are whole sixteenths). Sweeping c
    // over -8..7 reads each sample's offset off the overdraw counts, one axis at a time; the
    // colour of the same pixel must be the rounded mean of its samples, white and background.
    for (int samples : {4, 8}) {
        const std::vector<glm::ivec2> doc = documentedSamples(samples);
        REQUIRE(doc.size() == std::size_t(samples));
        for (bool vertical : {true, false}) {
            std::vector<int> found(std::size_t(samples), 99);
            int resolvesChecked = 0;
            for (int c = -8; c <= 7; ++c) {
                const double edge = 10.5 + (c + 0.5) / 16;
                Scene s = edgeScene(vertical, edge, samples);
                Renderer r;
                Framebuffer fb, counts;
                r.render(s, fb);
                s.render.debug = DebugView::Overdraw;
                r.render(s, counts);
                INFO(samples << " samples, " << (vertical ? "vertical" : "horizontal") << " edge at " << edge);
                for (int other : {17, 40}) {  // the pixel 10 of two rows (or columns)
                    const int x = vertical ? 10 : other, y = vertical ? other : 10;
                    int covered = 0;
                    for (int k = 0; k < samples; ++k) {
                        const bool in = counts.overdraw[counts.index(x, y) * std::size_t(samples) + std::size_t(k)] > 0;
                        const int offset = vertical ? doc[std::size_t(k)].x : doc[std::size_t(k)].y;
                        INFO("sample " << k << ", documented offset " << offset);
                        CHECK(in == (offset <= c));
                        if (in) found[std::size_t(k)] = std::min(found[std::size_t(k)], c);
                        covered += in;
                    }
                    const glm::u8vec4 white = fb.pixel(vertical ? 5 : x, vertical ? y : 5);
                    const glm::u8vec4 back = fb.pixel(vertical ? 40 : x, vertical ? y : 40);
                    const glm::u8vec4 p = fb.pixel(x, y);
                    for (int ch = 0; ch < 3; ++ch) {
                        const int expected = (covered * white[ch] + (samples - covered) * back[ch] + samples / 2) / samples;
                        CHECK(int(p[ch]) == expected);
                    }
                    resolvesChecked += covered > 0 && covered < samples;
                }
            }
            for (int k = 0; k < samples; ++k) {
                INFO(samples << " samples, sample " << k);
                CHECK(found[std::size_t(k)] == (vertical ? doc[std::size_t(k)].x : doc[std::size_t(k)].y));
            }
            CHECK(resolvesChecked >= 2 * (samples - 1));
        }
    }
}

TEST_CASE("identical wide surfaces at the same depth: the lower object index wins in the 4-wide paths",
          "[raster][depth][msaa]") {
    // Two copies of a tilted plane that fills the frame: its two triangles are far wider than
    // kSpanWidth, so the rows go through the 4-wide depth test of coverSpan at 1 sample and of
    // coverSamples at 4 and 8. Equal depths must keep the first object's samples everywhere.
    for (int samples : {1, 4, 8}) {
        Scene s = test::tinyScene(64, 48);
        s.render.msaa = samples;
        s.camera.position = {0, -3, 1.5f};
        s.camera.target = {0, 0, 0};
        Object a;
        a.shape = Shape::Plane;
        a.segments = 1;
        a.scale = {6, 6, 1};
        a.rotationDeg = {0, 0, 25};
        a.material.color = {1, 0, 0};
        const TieResult t = drawWithCopy(s, a);
        INFO(samples << " samples a pixel");
        CHECK(t.first > 64 * 48 / 2);
        CHECK(t.second == 0);
        CHECK(t.differ == 0);
    }
}

TEST_CASE("identical surfaces at the same depth: the lower object index wins", "[raster][depth][msaa]") {
    // At every sample count: the second copy changes no sample, so the frame is the first's alone.
    for (int samples : {1, 4, 8}) {
        Scene s = test::tinyScene(64, 48);
        s.render.msaa = samples;
        Object a;
        a.shape = Shape::Sphere;
        a.segments = 20;
        a.rotationDeg = {10, 20, 30};
        a.material.color = {1, 0, 0};
        const TieResult t = drawWithCopy(s, a);
        INFO(samples << " samples a pixel");
        CHECK(t.first > 150);
        CHECK(t.second == 0);
        CHECK(t.differ == 0);
    }
}
