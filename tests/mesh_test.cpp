// Shapes of SPEC §2: counts, winding, normals, texture coordinates and closedness.
#include <texview/mesh.h>

#include <catch2/catch.hpp>
#include <glm/gtc/constants.hpp>

#include <cmath>
#include <map>
#include <tuple>

using namespace texview;

namespace {

using Key = std::tuple<long, long, long>;
Key quantise(glm::vec3 p) { return {std::lround(p.x * 1e5f), std::lround(p.y * 1e5f), std::lround(p.z * 1e5f)}; }

// Every edge, with split vertices merged by position, is used once in each direction.
bool watertight(const Mesh& m) {
    std::map<std::pair<Key, Key>, int> edges;
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        for (int i = 0; i < 3; ++i) {
            const Key a = quantise(m.positions[m.indices[3 * t + i]]);
            const Key b = quantise(m.positions[m.indices[3 * t + (i + 1) % 3]]);
            if (a == b) return false;  // degenerate triangle
            ++edges[{a, b}];
        }
    for (const auto& [e, n] : edges) {
        const auto back = edges.find({e.second, e.first});
        if (n != 1 || back == edges.end() || back->second != 1) return false;
    }
    return true;
}

// Counter-clockwise seen from outside: the face normal agrees with the vertex normals.
std::size_t inwardFaces(const Mesh& m) {
    std::size_t bad = 0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const std::uint32_t* i = &m.indices[3 * t];
        const glm::vec3 n = glm::cross(m.positions[i[1]] - m.positions[i[0]], m.positions[i[2]] - m.positions[i[0]]);
        const glm::vec3 vn = m.normals[i[0]] + m.normals[i[1]] + m.normals[i[2]];
        bad += glm::dot(n, vn) <= 0;
    }
    return bad;
}

}  // namespace

TEST_CASE("sphere: SPEC parametrisation, outward normals, closed", "[mesh]") {
    const Mesh m = buildMesh(Shape::Sphere, 32);
    CHECK(m.closed);
    CHECK(m.triangleCount() == 32u * 16u * 2u - 2u * 32u);  // pole rows are fans
    CHECK(watertight(m));
    CHECK(inwardFaces(m) == 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        REQUIRE(glm::length(p) == Approx(1).margin(1e-5));
        REQUIRE(glm::length(m.normals[i] - p) < 1e-5f);
        // v = a / pi with z = cos a; u = b / 2pi with (x, y) = sin a (cos b, sin b)
        const float a = glm::pi<float>() * m.uvs[i].y, b = glm::two_pi<float>() * m.uvs[i].x;
        if (m.uvs[i].y > 0 && m.uvs[i].y < 1) {
            REQUIRE(p.x == Approx(std::sin(a) * std::cos(b)).margin(1e-5));
            REQUIRE(p.y == Approx(std::sin(a) * std::sin(b)).margin(1e-5));
        }
        REQUIRE(p.z == Approx(std::cos(a)).margin(1e-5));
    }
}

TEST_CASE("cylinder: radius 1, z in [-1,1], capped, hard rims", "[mesh]") {
    const Mesh m = buildMesh(Shape::Cylinder, 24);
    CHECK(m.triangleCount() == 24u * 2u + 2u * 24u);
    CHECK(watertight(m));
    CHECK(inwardFaces(m) == 0);
    std::size_t capVertices = 0, sideVertices = 0;
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i], n = m.normals[i];
        if (std::abs(n.z) == 1) {
            ++capVertices;
            REQUIRE(p.z == n.z);
            REQUIRE(m.uvs[i].x == Approx((p.x + 1) / 2));
            REQUIRE(m.uvs[i].y == Approx((p.y + 1) / 2));
        } else {
            ++sideVertices;
            REQUIRE(n.z == 0);
            REQUIRE(std::hypot(p.x, p.y) == Approx(1));
            REQUIRE(m.uvs[i].y == Approx((p.z + 1) / 2));
        }
    }
    CHECK(capVertices == 2u * 25u);   // each cap: centre + ring, apart from the side's rim vertices
    CHECK(sideVertices == 2u * 25u);
}

TEST_CASE("cube: [-1,1]^3, segments x segments quads per face, SPEC face uv axes", "[mesh]") {
    const Mesh m = buildMesh(Shape::Cube, 3);
    CHECK(m.triangleCount() == 6u * 3u * 3u * 2u);
    CHECK(watertight(m));
    CHECK(inwardFaces(m) == 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i], n = m.normals[i];
        int k = 0;
        while (std::abs(n[k]) != 1) ++k;
        REQUIRE(p[k] == n[k]);
        REQUIRE(m.uvs[i].x == Approx((p[(k + 1) % 3] + 1) / 2));
        REQUIRE(m.uvs[i].y == Approx((p[(k + 2) % 3] + 1) / 2));
    }
}

TEST_CASE("plane: [-1,1]^2 at z = 0, normal +z, open", "[mesh]") {
    const Mesh m = buildMesh(Shape::Plane, 4);
    CHECK_FALSE(m.closed);
    CHECK(m.triangleCount() == 4u * 4u * 2u);
    CHECK(inwardFaces(m) == 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        REQUIRE(m.positions[i].z == 0);
        REQUIRE(m.normals[i] == glm::vec3(0, 0, 1));
        REQUIRE(m.uvs[i].x == Approx((m.positions[i].x + 1) / 2));
        REQUIRE(m.uvs[i].y == Approx((m.positions[i].y + 1) / 2));
    }
}

#include <texview/renderer.h>

TEST_CASE("segments auto: the smallest even tessellation whose silhouette error is under half a pixel", "[mesh]") {
    Scene s;
    s.render.width = 1280;
    s.render.height = 720;
    Object o;
    o.shape = Shape::Sphere;
    o.autoSegments = true;
    const float focal = 360.0f / std::tan(glm::radians(30.0f));
    int previous = 1 << 20;
    for (float dist : {3.0f, 6.0f, 12.0f, 24.0f, 48.0f}) {
        o.position = s.camera.position + glm::vec3(0, dist, 0);
        const int n = segmentsFor(o, viewOf(s), s.render);
        const float rPx = focal / std::sqrt(dist * dist - 1);
        INFO("distance " << dist << " radius " << rPx << " px, segments " << n);
        CHECK(n % 2 == 0);
        CHECK(n <= previous);  // farther never needs more
        if (n > 8 && n < 512) {
            CHECK(rPx * (1 - std::cos(glm::pi<float>() / float(n))) <= 0.5f);
            CHECK(rPx * (1 - std::cos(glm::pi<float>() / float(n - 2))) > 0.5f);
        }
        previous = n;
    }
    o.shape = Shape::Cube;
    CHECK(segmentsFor(o, viewOf(s), s.render) == 1);
    o.autoSegments = false;
    o.segments = 7;
    CHECK(segmentsFor(o, viewOf(s), s.render) == 7);
}
