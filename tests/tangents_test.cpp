// Tangent frames (SPEC §8): the primitives' analytic dP/du and the MikkTSpace tangents of meshes,
// checked for what makes a baked map line up: the frame follows dP/du and dP/dv, and the mesh
// tangents do not depend on how the mesh happens to be ordered, indexed or split.
#include <texview/mesh.h>
#include <texview/tangents.h>

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

using namespace texview;

namespace {

// The triangle's dP/du and dP/dv from its positions and texture coordinates (0 if degenerate).
void faceDerivatives(const Mesh& m, std::size_t f, glm::vec3& dpdu, glm::vec3& dpdv) {
    const std::uint32_t a = m.indices[3 * f], b = m.indices[3 * f + 1], c = m.indices[3 * f + 2];
    const glm::vec3 e1 = m.positions[b] - m.positions[a], e2 = m.positions[c] - m.positions[a];
    const glm::vec2 t1 = m.uvs[b] - m.uvs[a], t2 = m.uvs[c] - m.uvs[a];
    const float area = t1.x * t2.y - t2.x * t1.y;
    dpdu = dpdv = glm::vec3(0);
    if (std::fabs(area) < 1e-12f) return;
    dpdu = (e1 * t2.y - e2 * t1.y) / area;
    dpdv = (e2 * t1.x - e1 * t2.x) / area;
}

float angleDeg(glm::vec3 a, glm::vec3 b) {
    return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)));
}

// Per corner: the tangent (xyz, w = sign) the corner's vertex has.
std::vector<glm::vec4> cornerTangents(const Mesh& m) {
    std::vector<glm::vec4> out;
    for (std::uint32_t i : m.indices) out.push_back(m.tangents[i]);
    return out;
}

bool close(const glm::vec4& a, const glm::vec4& b, float eps = 1e-5f) {
    return glm::length(glm::vec3(a) - glm::vec3(b)) <= eps && a.w == b.w;
}

// A wavy, non-uniformly parametrised sheet: every vertex's faces have different dP/du, so the
// tangents are real averages (a flat regular grid would hide ordering effects).
Mesh wavySheet(int n) {
    Mesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const float x = float(i) / float(n) * 2 - 1, y = float(j) / float(n) * 2 - 1;
            const float z = 0.2f * std::sin(3 * x) * std::cos(2 * y);
            m.positions.push_back({x + 0.1f * y * y, y, z});
            m.normals.push_back(glm::normalize(glm::vec3(-0.6f * std::cos(3 * x) * std::cos(2 * y),
                                                         0.4f * std::sin(3 * x) * std::sin(2 * y), 1)));
            m.uvs.push_back({0.5f * (x + 1) + 0.05f * y, 0.5f * (y + 1) * (1 + 0.2f * x)});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + std::uint32_t(n + 1), d = c + 1;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
    return m;
}

}  // namespace

TEST_CASE("the primitives' tangents follow dP/du, and B = sign * cross(N, T) follows dP/dv", "[tangents]") {
    for (Shape shape : {Shape::Sphere, Shape::Cylinder, Shape::Cube, Shape::Plane}) {
        const Mesh m = buildMesh(shape, 16);
        REQUIRE(m.tangents.size() == m.positions.size());
        int checked = 0;
        for (std::size_t f = 0; f < m.triangleCount(); ++f) {
            glm::vec3 dpdu, dpdv;
            faceDerivatives(m, f, dpdu, dpdv);
            if (glm::length(dpdu) < 1e-6f || glm::length(dpdv) < 1e-6f) continue;  // a pole's sliver
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = m.indices[3 * f + std::size_t(k)];
                const glm::vec3 t(m.tangents[v]), n = m.normals[v];
                INFO(toString(shape) << " face " << f << " vertex " << v);
                CHECK(std::fabs(glm::length(t) - 1) < 1e-5f);
                CHECK(std::fabs(glm::dot(t, n)) < 1e-5f);
                // Along the face's own derivatives within the facet's angle (16 segments: 22.5 degrees).
                CHECK(angleDeg(t, dpdu) < 25);
                CHECK(angleDeg(m.tangents[v].w * glm::cross(n, t), dpdv) < 25);
                ++checked;
            }
        }
        CHECK(checked > 100);
    }
}

TEST_CASE("MikkTSpace tangents of a uv sphere mesh agree with the analytic frame", "[tangents][mikktspace]") {
    Mesh analytic = buildMesh(Shape::Sphere, 64);
    Mesh mikk = analytic;
    computeMikkTangents(mikk);
    REQUIRE(mikk.positions.size() == analytic.positions.size());  // nothing to split on a sphere
    // Inside, the faces around a vertex average to the analytic dP/du. The seam's split vertices
    // see one side's faces only, whose chord leans half a segment (360/64/2 = 2.8 degrees); next
    // to the poles the fans' faces lean, and MikkTSpace's average with them.
    float inside = 0, seamOrPoles = 0;
    for (std::size_t i = 0; i < mikk.positions.size(); ++i) {
        const float z = std::fabs(mikk.positions[i].z);
        if (z > 0.999f) continue;  // the poles themselves: no dP/du to agree on
        CHECK(mikk.tangents[i].w == analytic.tangents[i].w);
        const float a = angleDeg(glm::vec3(mikk.tangents[i]), glm::vec3(analytic.tangents[i]));
        const bool edge = z >= 0.9f || mikk.uvs[i].x == 0 || mikk.uvs[i].x == 1;
        float& worst = edge ? seamOrPoles : inside;
        worst = std::max(worst, a);
    }
    CHECK(inside < 0.1f);
    CHECK(seamOrPoles < 5.0f);
    // The plane: exact.
    Mesh plane = buildMesh(Shape::Plane, 4), planeMikk = plane;
    computeMikkTangents(planeMikk);
    for (std::size_t i = 0; i < plane.positions.size(); ++i) CHECK(close(planeMikk.tangents[i], plane.tangents[i]));
}

TEST_CASE("MikkTSpace tangents do not depend on vertex order or face order", "[tangents][mikktspace]") {
    Mesh base = wavySheet(12);
    computeMikkTangents(base);
    const std::vector<glm::vec4> expected = cornerTangents(base);

    std::mt19937 rng(7);
    SECTION("vertices permuted") {
        Mesh m = wavySheet(12);
        std::vector<std::uint32_t> perm(m.positions.size());
        std::iota(perm.begin(), perm.end(), 0u);
        std::shuffle(perm.begin(), perm.end(), rng);
        Mesh p = m;
        for (std::size_t i = 0; i < perm.size(); ++i) {
            p.positions[perm[i]] = m.positions[i];
            p.normals[perm[i]] = m.normals[i];
            p.uvs[perm[i]] = m.uvs[i];
        }
        for (std::uint32_t& i : p.indices) i = perm[i];
        computeMikkTangents(p);
        const std::vector<glm::vec4> got = cornerTangents(p);
        for (std::size_t k = 0; k < got.size(); ++k) CHECK(close(got[k], expected[k]));
    }
    SECTION("faces shuffled, and each face's corners rotated") {
        Mesh m = wavySheet(12);
        const std::size_t nf = m.triangleCount();
        std::vector<std::size_t> order(nf);
        std::iota(order.begin(), order.end(), std::size_t(0));
        std::shuffle(order.begin(), order.end(), rng);
        Mesh p = m;
        std::vector<std::size_t> cornerOf(3 * nf);  // new corner -> old corner
        for (std::size_t f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k) {
                const std::size_t old = 3 * order[f] + std::size_t((k + int(f)) % 3);  // rotation keeps the winding
                p.indices[3 * f + std::size_t(k)] = m.indices[old];
                cornerOf[3 * f + std::size_t(k)] = old;
            }
        computeMikkTangents(p);
        const std::vector<glm::vec4> got = cornerTangents(p);
        for (std::size_t k = 0; k < got.size(); ++k) CHECK(close(got[k], expected[cornerOf[k]], 2e-5f));
    }
}

TEST_CASE("MikkTSpace welds by value: an unindexed copy gets the indexed mesh's tangents", "[tangents][mikktspace]") {
    Mesh indexed = wavySheet(10);
    Mesh split = indexed;
    // Every corner its own vertex, as an exporter that writes no shared indices.
    split.positions.clear(), split.normals.clear(), split.uvs.clear();
    for (std::size_t k = 0; k < indexed.indices.size(); ++k) {
        const std::uint32_t i = indexed.indices[k];
        split.positions.push_back(indexed.positions[i]);
        split.normals.push_back(indexed.normals[i]);
        split.uvs.push_back(indexed.uvs[i]);
        split.indices[k] = std::uint32_t(k);
    }
    computeMikkTangents(indexed);
    computeMikkTangents(split);
    const std::vector<glm::vec4> a = cornerTangents(indexed), b = cornerTangents(split);
    for (std::size_t k = 0; k < a.size(); ++k) CHECK(close(a[k], b[k]));
    // A shared vertex has one tangent for all its faces, theirs averaged: interior vertices
    // differ from every one of their faces' own dP/du (the sheet is wavy), yet agree across corners.
    std::size_t differsFromFace = 0;
    for (std::size_t f = 0; f < indexed.triangleCount(); ++f) {
        glm::vec3 dpdu, dpdv;
        faceDerivatives(indexed, f, dpdu, dpdv);
        const glm::vec3 t(indexed.tangents[indexed.indices[3 * f]]);
        if (angleDeg(t, dpdu) > 0.5f) ++differsFromFace;
        CHECK(angleDeg(t, dpdu) < 30);
    }
    CHECK(differsFromFace > indexed.triangleCount() / 2);
}

TEST_CASE("MikkTSpace: a mirrored uv half flips the sign and splits the shared seam vertices", "[tangents][mikktspace]") {
    // A 4x2 grid over x in [-1,1]; the right half's u mirrored (u = 1 - |x| ... as a symmetric
    // model's shared texture), so the column at x = 0 has one uv for faces of both orientations.
    Mesh m;
    const int nx = 4, ny = 2;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
            const float x = float(i) / nx * 2 - 1, y = float(j) / ny * 2 - 1;
            m.positions.push_back({x, y, 0});
            m.normals.push_back({0, 0, 1});
            m.uvs.push_back({1 - std::fabs(x), 0.5f * (y + 1)});
        }
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const std::uint32_t a = std::uint32_t(j * (nx + 1) + i), b = a + 1, c = a + nx + 1, d = c + 1;
            m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
        }
    const std::size_t before = m.positions.size();
    computeMikkTangents(m);
    CHECK(m.positions.size() == before + (ny + 1));  // the seam column, once more
    for (std::size_t f = 0; f < m.triangleCount(); ++f) {
        float cx = 0;
        for (int k = 0; k < 3; ++k) cx += m.positions[m.indices[3 * f + std::size_t(k)]].x / 3;
        for (int k = 0; k < 3; ++k) {
            const glm::vec4 t = m.tangents[m.indices[3 * f + std::size_t(k)]];
            INFO("face " << f << " centre x " << cx);
            // Left: u grows with x, preserving; right: u falls with x, mirrored.
            CHECK(t.w == (cx < 0 ? 1.0f : -1.0f));
            CHECK(glm::length(glm::vec3(t) - glm::vec3(cx < 0 ? 1 : -1, 0, 0)) < 1e-5f);
            // Either way B = sign * cross(N, T) points along +v (+y).
            CHECK(glm::length(t.w * glm::cross(glm::vec3(0, 0, 1), glm::vec3(t)) - glm::vec3(0, 1, 0)) < 1e-5f);
        }
    }
}

TEST_CASE("MikkTSpace tangents turn with the mesh", "[tangents][mikktspace]") {
    Mesh m = wavySheet(8);
    Mesh r = m;
    const glm::mat3 rot(glm::rotate(glm::mat4(1), 0.7f, glm::normalize(glm::vec3(1, 2, 3))));
    for (glm::vec3& p : r.positions) p = rot * p;
    for (glm::vec3& n : r.normals) n = rot * n;
    computeMikkTangents(m);
    computeMikkTangents(r);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        CHECK(glm::length(rot * glm::vec3(m.tangents[i]) - glm::vec3(r.tangents[i])) < 1e-4f);
        CHECK(m.tangents[i].w == r.tangents[i].w);
    }
}

TEST_CASE("degenerate faces and a mesh without uvs leave usable frames", "[tangents][mikktspace]") {
    Mesh m = buildMesh(Shape::Plane, 2);
    m.tangents.clear();
    for (glm::vec2& uv : m.uvs) uv = glm::vec2(0.5f);  // every face zero uv area
    computeMikkTangents(m);
    REQUIRE(m.tangents.size() == m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        CHECK(std::fabs(glm::length(glm::vec3(m.tangents[i])) - 1) < 1e-5f);
        CHECK(std::fabs(glm::dot(glm::vec3(m.tangents[i]), m.normals[i])) < 1e-5f);
    }
    Mesh none = buildMesh(Shape::Plane, 1);
    none.uvs.clear();
    computeMikkTangents(none);
    CHECK(none.tangents.empty());
}
