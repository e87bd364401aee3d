// Rays against meshes through Embree (engine/src/mesh_intersect.h): hits worked out by hand on a
// two-triangle quad and a tetrahedron: which triangle, the distance, the barycentrics and what the
// surface interpolates there; back faces refused; shared edges and vertices watertight.
#include <texview/mesh.h>

#include "mesh_intersect.h"

#include <catch2/catch.hpp>

#include <glm/glm.hpp>

#include <cmath>
#include <random>

using namespace texview;
using glm::dvec3;

namespace {

// The square [-1,1]² at z = 0 facing +z: triangles (0,1,2) below the diagonal y = x, (0,2,3) above.
Mesh quad() {
    Mesh m;
    m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

// The corner tetrahedron A = 0, B = x, C = y, D = z, wound outward: bottom (A,C,B) facing -z,
// (A,D,C) facing -x, (A,B,D) facing -y, the slanted face (B,C,D) facing (1,1,1). Vertex normals
// point away from the centroid, so an interpolated normal differs from the face's.
Mesh tetrahedron() {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    const glm::vec3 c(0.25f);
    for (glm::vec3 p : m.positions) m.normals.push_back(glm::normalize(p - c));
    m.indices = {0, 2, 1, 0, 3, 2, 0, 1, 3, 1, 2, 3};
    return m;
}

}  // namespace

TEST_CASE("a ray meets the quad's triangle at the distance and barycentrics worked out by hand", "[mesh_intersect]") {
    const Mesh m = quad();
    const MeshBvh bvh(m);
    MeshHit h;
    // (0.5, -0.25) lies below the diagonal: triangle 0, p = v0 + b1 (2,0) + b2 (2,2) gives
    // b2 = 0.375, b1 = 0.375; a direction of length 2 halves t.
    REQUIRE(intersectMesh(bvh, {0.5, -0.25, 2}, {0, 0, -2}, h));
    CHECK(h.triangle == 0);
    CHECK(h.t == Approx(1.0).margin(1e-12));
    CHECK(h.b1 == Approx(0.375).margin(1e-6));
    CHECK(h.b2 == Approx(0.375).margin(1e-6));
    MeshPoint s = meshPointAt(m, h.triangle, h.b1, h.b2);
    CHECK(s.position.x == Approx(0.5).margin(1e-6));
    CHECK(s.position.y == Approx(-0.25).margin(1e-6));
    CHECK(s.uv.x == Approx(0.75).margin(1e-6));  // ((x+1)/2, (y+1)/2)
    CHECK(s.uv.y == Approx(0.375).margin(1e-6));
    CHECK(s.normal == glm::vec3(0, 0, 1));
    CHECK(s.faceNormal == glm::vec3(0, 0, 1));

    // (-0.5, 0.25) above it: triangle 1 = (0,2,3), p = v0 + b1 (2,2) + b2 (0,2): b1 = 0.25, b2 = 0.375.
    REQUIRE(intersectMesh(bvh, {-0.5, 0.25, 3}, {0, 0, -1}, h));
    CHECK(h.triangle == 1);
    CHECK(h.t == Approx(3.0).margin(1e-12));
    CHECK(h.b1 == Approx(0.25).margin(1e-6));
    CHECK(h.b2 == Approx(0.375).margin(1e-6));
    s = meshPointAt(m, h.triangle, h.b1, h.b2);
    CHECK(s.uv.x == Approx(0.25).margin(1e-6));
    CHECK(s.uv.y == Approx(0.625).margin(1e-6));

    // An oblique ray: o + t d reaches z = 0 at t = 2, at (0.5, 0.3).
    REQUIRE(intersectMesh(bvh, {0, 0.1, 1}, {0.25, 0.1, -0.5}, h));
    CHECK(h.triangle == 0);
    CHECK(h.t == Approx(2.0).margin(1e-12));

    // Outside the square, behind the origin, and from below (the back face): nothing.
    CHECK_FALSE(intersectMesh(bvh, {1.5, 0, 1}, {0, 0, -1}, h));
    CHECK_FALSE(intersectMesh(bvh, {0, 0, 1}, {0, 0, 1}, h));
    CHECK_FALSE(intersectMesh(bvh, {0.5, -0.25, -2}, {0, 0, 1}, h));
}

TEST_CASE("rays through shared edges and a shared vertex never slip through", "[mesh_intersect]") {
    const Mesh m = quad();
    const MeshBvh bvh(m);
    MeshHit h;
    int hits = 0;
    for (int i = 0; i <= 100; ++i) {
        const double s = -0.99 + 1.98 * i / 100;  // along the diagonal y = x
        hits += intersectMesh(bvh, {s, s, 1}, {0, 0, -1}, h) && std::fabs(h.t - 1) < 1e-9;
    }
    CHECK(hits == 101);
    // A fan of four triangles around a centre vertex: a ray straight at it, and one slanted.
    Mesh fan;
    fan.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
    fan.indices = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};
    const MeshBvh fanBvh(fan);
    REQUIRE(intersectMesh(fanBvh, {0, 0, 1}, {0, 0, -1}, h));
    CHECK(h.t == Approx(1.0).margin(1e-9));
    CHECK(h.b1 + h.b2 == Approx(0.0).margin(1e-6));  // at the centre, the triangles' first vertex
    REQUIRE(intersectMesh(fanBvh, {-0.5, 0.25, 2}, {0.25, -0.125, -1}, h));
    CHECK(h.t == Approx(2.0).margin(1e-9));
}

TEST_CASE("a ray meets the tetrahedron's nearest front face, with the normal interpolated there", "[mesh_intersect]") {
    const Mesh m = tetrahedron();
    const MeshBvh bvh(m);
    MeshHit h;
    // From (1,1,1) toward the origin: the slanted face (B,C,D) at its centroid (1/3,1/3,1/3), t = 2/3.
    REQUIRE(intersectMesh(bvh, {1, 1, 1}, {-1, -1, -1}, h));
    CHECK(h.triangle == 3);
    CHECK(h.t == Approx(2.0 / 3.0).margin(1e-12));
    CHECK(h.b1 == Approx(1.0 / 3).margin(1e-6));
    CHECK(h.b2 == Approx(1.0 / 3).margin(1e-6));
    MeshPoint s = meshPointAt(m, h.triangle, h.b1, h.b2);
    const float k = 1 / std::sqrt(3.0f);
    CHECK(s.faceNormal.x == Approx(k).margin(1e-6));
    CHECK(s.faceNormal.z == Approx(k).margin(1e-6));
    // The mean of B's, C's and D's normals (from the centroid 0.25) is along (1,1,1) too.
    CHECK(s.normal.x == Approx(k).margin(1e-6));
    CHECK(s.normal.y == Approx(k).margin(1e-6));

    // From below: the bottom face (A,C,B) at t = 1, p = A + b1 (C-A) + b2 (B-A): b1 = y, b2 = x.
    REQUIRE(intersectMesh(bvh, {0.2, 0.3, -1}, {0, 0, 1}, h));
    CHECK(h.triangle == 0);
    CHECK(h.t == Approx(1.0).margin(1e-12));
    CHECK(h.b1 == Approx(0.3).margin(1e-6));
    CHECK(h.b2 == Approx(0.2).margin(1e-6));
    s = meshPointAt(m, h.triangle, h.b1, h.b2);
    CHECK(s.faceNormal == glm::vec3(0, 0, -1));
    // Interpolated: 0.5 A's + 0.3 C's + 0.2 B's normal, normalised; it leans off -z.
    const glm::vec3 expect = glm::normalize(0.5f * m.normals[0] + 0.3f * m.normals[2] + 0.2f * m.normals[1]);
    CHECK(glm::length(s.normal - expect) < 1e-6f);
    CHECK(s.normal.z < -0.5f);

    // From -x: the face (A,D,C) at t = 2, b1 = z, b2 = y (a direction of length 0.5).
    REQUIRE(intersectMesh(bvh, {-1, 0.25, 0.125}, {0.5, 0, 0}, h));
    CHECK(h.triangle == 1);
    CHECK(h.t == Approx(2.0).margin(1e-12));
    CHECK(h.b1 == Approx(0.125).margin(1e-6));
    CHECK(h.b2 == Approx(0.25).margin(1e-6));

    // From inside every face is seen from behind: culled, so nothing.
    CHECK_FALSE(intersectMesh(bvh, {0.1, 0.1, 0.1}, {1, 1, 1}, h));
    CHECK_FALSE(intersectMesh(bvh, {0.1, 0.1, 0.1}, {-1, 0.2, 0.1}, h));
}

TEST_CASE("random rays at the tetrahedron agree with a plain loop over its faces", "[mesh_intersect]") {
    const Mesh m = tetrahedron();
    const MeshBvh bvh(m);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1, 1);
    int compared = 0, hits = 0;
    for (int i = 0; i < 2000; ++i) {
        const dvec3 o = dvec3(u(rng), u(rng), u(rng)) * 3.0;
        const dvec3 d = dvec3(0.3, 0.3, 0.3) + dvec3(u(rng), u(rng), u(rng)) * 0.4 - o;
        // The nearest front face by Möller-Trumbore, in double.
        double bestT = 1e300;
        int best = -1;
        for (int f = 0; f < 4; ++f) {
            const dvec3 a(m.positions[m.indices[3 * f]]), b(m.positions[m.indices[3 * f + 1]]), c(m.positions[m.indices[3 * f + 2]]);
            const dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(d, e2);
            const double det = glm::dot(e1, pv);
            if (det <= 0) continue;  // back face or edge-on
            const dvec3 tv = o - a;
            const double b1 = glm::dot(tv, pv) / det;
            const dvec3 qv = glm::cross(tv, e1);
            const double b2 = glm::dot(d, qv) / det, t = glm::dot(e2, qv) / det;
            if (b1 < 1e-4 || b2 < 1e-4 || b1 + b2 > 1 - 1e-4 || t <= 0) continue;  // off edges: no ties
            if (t < bestT) bestT = t, best = f;
        }
        if (best < 0) continue;
        ++compared;
        MeshHit h;
        if (intersectMesh(bvh, o, d, h) && int(h.triangle) == best && std::fabs(h.t - bestT) < 1e-9 * (1 + bestT)) ++hits;
    }
    CHECK(compared > 500);
    CHECK(hits == compared);
}

TEST_CASE("a mesh of no triangles is hit by nothing", "[mesh_intersect]") {
    const Mesh m;
    const MeshBvh bvh(m);
    MeshHit h;
    CHECK_FALSE(intersectMesh(bvh, {0, 0, 1}, {0, 0, -1}, h));
    CHECK(barycentricAt(quad(), 0, {0.5, -0.25, 0.7}).x == Approx(0.375));
}
