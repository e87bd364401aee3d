// Lighting: rendered pixels equal SPEC §3 evaluated independently, in double precision, on the
// triangle under each pixel centre (found by ray casting the mesh).
#include "support.h"

#include <texview/camera.h>
#include <texview/mesh.h>
#include <texview/renderer.h>

#include <catch2/catch.hpp>

#include <cmath>
#include <optional>

using namespace texview;

namespace {

struct Hit {
    glm::dvec3 p;        // world point
    glm::dvec3 b;        // barycentrics
    std::size_t tri;
};

struct WorldMesh {
    Mesh m;
    std::vector<glm::dvec3> pos, nrm;
};

WorldMesh toWorld(const Object& o) {
    WorldMesh w{buildMesh(o.shape, o.segments), {}, {}};
    const glm::dmat4 M(worldFromObject(o));
    const glm::dmat3 N = glm::transpose(glm::inverse(glm::dmat3(M)));
    for (std::size_t i = 0; i < w.m.positions.size(); ++i) {
        w.pos.push_back(glm::dvec3(M * glm::dvec4(glm::dvec3(w.m.positions[i]), 1)));
        w.nrm.push_back(glm::normalize(N * glm::dvec3(w.m.normals[i])));
    }
    return w;
}

std::optional<Hit> castRay(const WorldMesh& w, glm::dvec3 o, glm::dvec3 d) {
    std::optional<Hit> best;
    double bestT = 1e30;
    for (std::size_t t = 0; t < w.m.triangleCount(); ++t) {
        const glm::dvec3 a = w.pos[w.m.indices[3 * t]], b = w.pos[w.m.indices[3 * t + 1]], c = w.pos[w.m.indices[3 * t + 2]];
        const glm::dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
        const double det = glm::dot(e1, pv);
        if (det < 1e-14) continue;  // back-facing or parallel: front faces have det = -d.(e1 x e2) > 0
        const glm::dvec3 tv = o - a;
        const double u = glm::dot(tv, pv) / det;
        const glm::dvec3 qv = glm::cross(tv, e1);
        const double v = glm::dot(d, qv) / det, tt = glm::dot(e2, qv) / det;
        if (u < 0 || v < 0 || u + v > 1 || tt <= 0 || tt >= bestT) continue;
        bestT = tt;
        best = Hit{o + tt * d, {1 - u - v, u, v}, t};
    }
    return best;
}

glm::dvec3 rayDir(const Scene& s, double x, double y) {
    const glm::dmat4 inv = glm::inverse(glm::dmat4(clipFromWorld(s.camera, s.render.width, s.render.height)));
    const glm::dvec4 f = inv * glm::dvec4(x / s.render.width * 2 - 1, 1 - y / s.render.height * 2, 1, 1);
    return glm::normalize(glm::dvec3(f) / f.w - glm::dvec3(s.camera.position));
}

// SPEC §3, written out again independently of the engine.
struct Terms {
    glm::dvec3 d, s;
};
Terms specLight(const Scene& sc, const Material& m, glm::dvec3 p, glm::dvec3 n) {
    const glm::dvec3 L = glm::normalize(glm::dvec3(sc.light.position) - p);
    const glm::dvec3 V = glm::normalize(glm::dvec3(sc.camera.position) - p);
    const glm::dvec3 H = glm::normalize(L + V);
    const glm::dvec3 Li = glm::dvec3(sc.light.color) * double(sc.light.intensity);
    const double nl = glm::dot(n, L);
    Terms t;
    t.d = double(m.ka) * glm::dvec3(sc.light.ambient) + double(m.kd) * std::max(nl, 0.0) * Li;
    t.s = nl > 0 ? double(m.ks) * std::pow(std::max(glm::dot(n, H), 0.0), double(m.shininess)) * Li : glm::dvec3(0);
    return t;
}

glm::ivec3 toBytes(glm::dvec3 c) {
    c = glm::clamp(c, 0.0, 1.0);
    return glm::ivec3(glm::round(c * 255.0));
}

Scene litSphereScene(Shading shading) {
    Scene s = test::tinyScene(96, 96);
    s.camera.position = {0.4f, -3.2f, 0.9f};
    s.light.position = {2, -3, 3};
    s.light.color = {1.0f, 0.9f, 0.8f};
    s.light.ambient = {0.1f, 0.12f, 0.15f};
    s.render.shading = shading;
    s.render.msaa = 1;  // each pixel against the formula at its centre: an edge pixel's resolve is a blend
    Object o;
    o.shape = Shape::Sphere;
    o.segments = 32;
    o.rotationDeg = {10, 20, 30};
    o.scale = {1.1f, 1.0f, 0.9f};
    o.material = {{0.7f, 0.5f, 0.3f}, 1.0f, 0.8f, 0.6f, 24};
    s.objects.push_back(o);
    return s;
}

// Largest byte difference between the render and the hand computation over a grid of pixels
// well inside the silhouette.
int maxError(Shading shading, std::size_t& samples) {
    const Scene s = litSphereScene(shading);
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    const Object& o = s.objects[0];
    const WorldMesh w = toWorld(o);
    int worst = 0;
    samples = 0;
    for (int y = 2; y < fb.height; y += 3)
        for (int x = 2; x < fb.width; x += 3) {
            const auto hit = castRay(w, glm::dvec3(s.camera.position), rayDir(s, x + 0.5, y + 0.5));
            if (!hit) continue;
            // Skip pixels whose neighbourhood reaches the silhouette.
            bool inner = true;
            for (int d = -2; d <= 2; d += 4)
                inner = inner && fb.objectId[fb.index(std::clamp(x + d, 0, fb.width - 1), y)] == 0 &&
                        fb.objectId[fb.index(x, std::clamp(y + d, 0, fb.height - 1))] == 0;
            if (!inner) continue;
            const std::uint32_t* idx = &w.m.indices[3 * hit->tri];
            Terms t;
            if (shading == Shading::Phong) {
                const glm::dvec3 n = glm::normalize(hit->b.x * w.nrm[idx[0]] + hit->b.y * w.nrm[idx[1]] + hit->b.z * w.nrm[idx[2]]);
                t = specLight(s, o.material, hit->p, n);
            } else if (shading == Shading::Gouraud) {
                const Terms a = specLight(s, o.material, w.pos[idx[0]], w.nrm[idx[0]]);
                const Terms b = specLight(s, o.material, w.pos[idx[1]], w.nrm[idx[1]]);
                const Terms c = specLight(s, o.material, w.pos[idx[2]], w.nrm[idx[2]]);
                t.d = hit->b.x * a.d + hit->b.y * b.d + hit->b.z * c.d;
                t.s = hit->b.x * a.s + hit->b.y * b.s + hit->b.z * c.s;
            } else {
                const glm::dvec3 centroid = (w.pos[idx[0]] + w.pos[idx[1]] + w.pos[idx[2]]) / 3.0;
                const glm::dvec3 n = glm::normalize(glm::cross(w.pos[idx[1]] - w.pos[idx[0]], w.pos[idx[2]] - w.pos[idx[0]]));
                t = specLight(s, o.material, centroid, n);
            }
            const glm::ivec3 want = toBytes(glm::dvec3(o.material.color) * t.d + t.s);
            const auto got = fb.pixel(x, y);
            worst = std::max({worst, std::abs(want.r - got.r), std::abs(want.g - got.g), std::abs(want.b - got.b)});
            ++samples;
        }
    return worst;
}

}  // namespace

TEST_CASE("Phong pixels equal SPEC §3 computed by hand within 1/255", "[shade]") {
    std::size_t samples = 0;
    CHECK(maxError(Shading::Phong, samples) <= 1);
    CHECK(samples > 100);
}

TEST_CASE("Gouraud pixels equal vertex lighting interpolated perspective-correctly", "[shade]") {
    std::size_t samples = 0;
    CHECK(maxError(Shading::Gouraud, samples) <= 1);
    CHECK(samples > 100);
}

TEST_CASE("flat pixels equal lighting at the centroid with the face normal", "[shade]") {
    std::size_t samples = 0;
    CHECK(maxError(Shading::Flat, samples) <= 1);
    CHECK(samples > 100);
}

TEST_CASE("a plane seen from behind is lit with -N", "[shade]") {
    Scene s = test::tinyScene(32, 32);
    s.camera.position = {0, 0, -3};
    s.camera.up = {0, 1, 0};
    s.light.position = {0, 0, -5};
    s.light.ambient = {0, 0, 0};
    Object o;
    o.shape = Shape::Plane;
    o.material = {{1, 1, 1}, 0, 1, 0, 1};
    s.objects.push_back(o);
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    // Light straight behind the viewer: N.L = 1 at the centre for the back face's normal -z.
    CHECK(int(fb.pixel(16, 16).r) >= 250);
    s.light.position = {0, 0, 5};  // now the light is on the other side: dark
    r.render(s, fb);
    CHECK(int(fb.pixel(16, 16).r) == 0);
}

TEST_CASE("a mirroring scale keeps the outward faces (culling follows det < 0)", "[shade]") {
    Scene s = test::tinyScene(64, 64);
    Object o;
    o.shape = Shape::Sphere;
    o.segments = 24;
    o.scale = {-1, 1, 1};
    s.objects.push_back(o);
    Renderer r;
    Framebuffer fb;
    const FrameStats st = r.render(s, fb);
    std::size_t covered = 0;
    for (std::int32_t id : fb.objectId) covered += id == 0;
    // Same silhouette as the unmirrored sphere: a disc of the projected radius.
    s.objects[0].scale = {1, 1, 1};
    Framebuffer ref;
    r.render(s, ref);
    std::size_t refCovered = 0;
    for (std::int32_t id : ref.objectId) refCovered += id == 0;
    CHECK(covered == refCovered);
    CHECK(covered > 300);
    CHECK(st.trianglesDrawn < st.trianglesIn);  // half of them culled as back faces
}

TEST_CASE("debug views: normals encode the normal, depth is brighter nearer, overdraw counts", "[shade][debug]") {
    Scene s = test::tinyScene(64, 64);
    Object near, far;
    near.shape = far.shape = Shape::Sphere;
    near.segments = far.segments = 48;
    near.position = {-1.2f, -1, 0};
    far.position = {1.2f, 2, 0};
    s.objects = {near, far};
    s.camera.target = {0, 0, 0};
    Renderer r;
    Framebuffer fb;

    s.render.debug = DebugView::Normals;
    r.render(s, fb);
    // The sphere point nearest the camera faces it: N = -view direction.
    const glm::vec4 c = projectToScreen(s.camera, 64, 64, near.position + glm::normalize(s.camera.position - near.position));
    const glm::vec3 n = glm::normalize(s.camera.position - near.position);
    const auto px = fb.pixel(int(c.x), int(c.y));
    CHECK(std::abs(int(px.r) - int(std::lround((n.x * 0.5f + 0.5f) * 255))) <= 6);
    CHECK(std::abs(int(px.g) - int(std::lround((n.y * 0.5f + 0.5f) * 255))) <= 6);
    CHECK(std::abs(int(px.b) - int(std::lround((n.z * 0.5f + 0.5f) * 255))) <= 6);

    s.render.debug = DebugView::Depth;
    r.render(s, fb);
    const glm::vec4 cn = projectToScreen(s.camera, 64, 64, near.position);
    const glm::vec4 cf = projectToScreen(s.camera, 64, 64, far.position);
    CHECK(fb.pixel(int(cn.x), int(cn.y)).r > fb.pixel(int(cf.x), int(cf.y)).r);
    CHECK(fb.pixel(0, 0).r == 0);  // background

    s.render.debug = DebugView::Overdraw;
    s.objects[1].position = s.objects[0].position + glm::vec3(0, 2.5f, 0);  // behind the first, same line of sight
    r.render(s, fb);
    const glm::vec4 co = projectToScreen(s.camera, 64, 64, s.objects[0].position);
    CHECK(fb.overdraw[fb.index(int(co.x), int(co.y)) * std::size_t(fb.samples)] == 2);  // sample 0 of the pixel
    CHECK(int(fb.pixel(int(co.x), int(co.y)).r) == 64);
}
