// The model library's generator (engine/modelgen): the shapes' counts, closure and orientation, the
// OBJ text, and the committed files in assets/models against a fresh generation.
#include "support.h"

#include <texview/fileio.h>
#include <texview/model.h>
#include <texview/modelgen.h>

#include <catch2/catch.hpp>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace texview;
using texview::test::sourcePath;

namespace {

// Directed edges of every face, positions welded by value (the knot's seam repeats positions).
struct EdgeCount {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    int repeated() const {
        return int(std::count_if(directed.begin(), directed.end(), [](const auto& e) { return e.second > 1; }));
    }
    int unmatched() const {  // edges whose reverse no face uses: the open rims
        return int(std::count_if(directed.begin(), directed.end(),
                                 [&](const auto& e) { return !directed.count({e.first.second, e.first.first}); }));
    }
};

EdgeCount countEdges(const GenMesh& m) {
    std::map<std::tuple<float, float, float>, std::uint32_t> weld;
    std::vector<std::uint32_t> id(m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        id[i] = weld.try_emplace({p.x, p.y, p.z}, std::uint32_t(weld.size())).first->second;
    }
    EdgeCount e;
    std::size_t c = 0;
    for (std::uint8_t size : m.faceSizes) {
        for (int k = 0; k < size; ++k) ++e.directed[{id[m.corners[c + k]], id[m.corners[c + (k + 1) % size]]}];
        c += size;
    }
    return e;
}

// Sum over the fan triangles of p0 · (p1 × p2) / 6: the enclosed volume for a closed mesh wound
// outward, negative when it is wound inward.
double signedVolume(const GenMesh& m) {
    double v = 0;
    std::size_t c = 0;
    for (std::uint8_t size : m.faceSizes) {
        const glm::dvec3 p0(m.positions[m.corners[c]]);
        for (int k = 1; k + 1 < size; ++k)
            v += glm::dot(p0, glm::cross(glm::dvec3(m.positions[m.corners[c + k]]), glm::dvec3(m.positions[m.corners[c + k + 1]]))) / 6;
        c += size;
    }
    return v;
}

// Each face's own normal (from its first three corners).
std::vector<glm::dvec3> faceNormals(const GenMesh& m) {
    std::vector<glm::dvec3> out;
    std::size_t c = 0;
    for (std::uint8_t size : m.faceSizes) {
        const glm::dvec3 a(m.positions[m.corners[c]]), b(m.positions[m.corners[c + 1]]), d(m.positions[m.corners[c + 2]]);
        out.push_back(glm::cross(b - a, d - a));
        c += size;
    }
    return out;
}

bool hasPosition(const GenMesh& m, glm::vec3 p) {
    return std::any_of(m.positions.begin(), m.positions.end(), [&](glm::vec3 q) { return glm::length(q - p) < 1e-5f; });
}

}  // namespace

TEST_CASE("the teapot: 32 patches welded, wound outward, open only at its five rims", "[modelgen]") {
    const GenMesh m = utahTeapot(8);
    CHECK(m.uvs.empty());
    CHECK(m.normals.empty());
    CHECK(m.faceCount() == 32 * 64);
    // The lid's knob and the bottom collapse their first row to a point: 8 patches x 8 triangles.
    CHECK(std::count(m.faceSizes.begin(), m.faceSizes.end(), 3) == 64);
    CHECK(m.triangleCount() == 32 * 128 - 64);
    // Welded: a shared patch edge has one vertex per point, so no directed edge repeats (the
    // winding agrees across every patch edge) and only the open rims are unmatched: the pot's
    // inner rim and the lid's edge (32 edges each), the handle's and the spout's two ends (16 each).
    const EdgeCount e = countEdges(m);
    CHECK(e.repeated() == 0);
    CHECK(e.unmatched() == 128);
    CHECK(m.positions.size() == 2081);
    CHECK(signedVolume(m) > 20);
    // Bézier patches pass through their corner control points.
    for (glm::vec3 p : {glm::vec3(0, 0, 3.15f), glm::vec3(0, 0, 0), glm::vec3(3.3f, 0, 2.4f), glm::vec3(-3, 0, 1.8f),
                        glm::vec3(0, -2, 0.9f), glm::vec3(1.4f, 0, 2.4f)})
        CHECK(hasPosition(m, p));
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (glm::vec3 p : m.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    CHECK(lo.x == Approx(-3.0f));
    CHECK(hi.x == Approx(3.4332f).margin(1e-3));
    CHECK(lo.y == Approx(-2.0f));
    CHECK(hi.y == Approx(2.0f));
    CHECK(lo.z == Approx(0.0f).margin(1e-6));
    CHECK(hi.z == Approx(3.15f));
}

TEST_CASE("the torus knot: a closed tube with seams split, normals outward, texels about square", "[modelgen]") {
    const GenMesh m = torusKnot(2, 3, 64, 8);
    REQUIRE(m.positions.size() == 65 * 9);
    REQUIRE(m.uvs.size() == m.positions.size());
    REQUIRE(m.normals.size() == m.positions.size());
    CHECK(m.faceCount() == 64 * 8);
    const EdgeCount e = countEdges(m);
    CHECK(e.repeated() == 0);
    CHECK(e.unmatched() == 0);
    CHECK(signedVolume(m) > 0);
    // The seams: the last ring and column repeat the first ones' positions with u or v at the end.
    for (int j = 0; j <= 8; ++j) {
        CHECK(m.positions[64 * 9 + j] == m.positions[j]);
        CHECK(m.uvs[j].x == 0);
        CHECK(m.uvs[64 * 9 + j].x > 1);
    }
    for (int i = 0; i <= 64; ++i) {
        CHECK(m.positions[i * 9 + 8] == m.positions[i * 9]);
        CHECK(m.uvs[i * 9].y == 0);
        CHECK(m.uvs[i * 9 + 8].y == 1);
    }
    const std::vector<glm::dvec3> fn = faceNormals(m);
    int agree = 0;
    for (std::size_t f = 0; f < fn.size(); ++f)
        agree += glm::dot(fn[f], glm::dvec3(m.normals[m.corners[4 * f]])) > 0;
    CHECK(agree == int(fn.size()));
    for (glm::vec3 n : m.normals) CHECK(glm::length(n) == Approx(1).margin(1e-5));
    // u repeats so that a texel is about as long as it is wide: tube length / circumference.
    double length = 0;
    for (int i = 0; i < 64; ++i) length += glm::length(glm::dvec3(m.positions[(i + 1) * 9] - m.positions[i * 9]));
    const double circumference = 8 * glm::length(glm::dvec3(m.positions[1] - m.positions[0]));
    CHECK(m.uvs[64 * 9].x == Approx(length / circumference).epsilon(0.25));
}

TEST_CASE("the displaced sphere: a closed welded cube sphere, radius within 8 percent", "[modelgen]") {
    const GenMesh m = displacedSphere(4);
    CHECK(m.triangleCount() == 12 * 16);
    CHECK(m.positions.size() == 6 * 16 + 2);  // Euler: V = F/2 + 2
    REQUIRE(m.normals.size() == m.positions.size());
    const EdgeCount e = countEdges(m);
    CHECK(e.repeated() == 0);
    CHECK(e.unmatched() == 0);
    float rMin = 9, rMax = 0;
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const float r = glm::length(m.positions[i]);
        rMin = std::min(rMin, r);
        rMax = std::max(rMax, r);
        CHECK(glm::dot(m.normals[i], m.positions[i]) > 0);
        CHECK(glm::length(m.normals[i]) == Approx(1).margin(1e-5));
    }
    CHECK(rMin >= 0.92f);
    CHECK(rMax <= 1.08f);
    CHECK(rMax - rMin > 0.01f);  // displaced, not a plain sphere
    CHECK(displacedSphereCells(1e6) == 289);
    CHECK(12 * 289 * 289 == 1002252);
    CHECK(displacedSphereCells(0) == 1);
}

TEST_CASE("the house: five groups of two materials, closed boxes and a prism with pentagons", "[modelgen]") {
    const GenMesh m = twoMaterialHouse();
    REQUIRE(m.groups.size() == 5);
    const std::vector<std::string> names{"walls", "roof", "chimney", "door", "windows"};
    const std::vector<std::string> materials{"walls", "roof", "walls", "roof", "roof"};
    const std::vector<std::size_t> faces{7, 12, 6, 6, 12};
    std::size_t first = 0;
    for (std::size_t g = 0; g < 5; ++g) {
        INFO(names[g]);
        CHECK(m.groups[g].name == names[g]);
        CHECK(m.groups[g].material == materials[g]);
        CHECK(m.groups[g].firstFace == first);
        CHECK(m.groups[g].faceCount == faces[g]);
        first += faces[g];
    }
    CHECK(first == m.faceCount());
    CHECK(std::count(m.faceSizes.begin(), m.faceSizes.end(), 5) == 2);
    const EdgeCount e = countEdges(m);
    CHECK(e.repeated() == 0);
    CHECK(e.unmatched() == 0);
    // The prism's volume (2 x 1.4 x 1 and the gable's triangle) plus the boxes'.
    const double boxes = 2 * 2.24 * (0.922 + 0.18) * 0.06 + 0.25 * 0.25 * 0.95 + 0.4 * 0.03 * 0.62 + 2 * 0.35 * 0.02 * 0.35;
    CHECK(signedVolume(m) == Approx(3.64 + boxes).epsilon(0.01));
    CHECK(m.uvs.empty());
    CHECK(m.normals.empty());
}

TEST_CASE("objText writes v, vt, vn y-up, groups and 1-based faces with short numbers", "[modelgen]") {
    GenMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5f, -0.0000001f, 2.25f}};
    m.uvs = {{0, 0}, {1, 0}, {0.5f, 1}};
    m.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    m.corners = {0, 1, 2};
    m.faceSizes = {3};
    m.groups = {{"tri", "red", 0, 1}};
    CHECK(objText(m, "one\ntwo", "x.mtl") ==
          "# one\n# two\nmtllib x.mtl\n"
          "v 0 0 0\nv 1 0 0\nv 0.5 2.25 0\n"
          "vt 0 0\nvt 1 0\nvt 0.5 1\n"
          "vn 0 1 0\nvn 0 1 0\nvn 0 1 0\n"
          "g tri\nusemtl red\nf 1/1/1 2/2/2 3/3/3\n");
    m.uvs.clear();
    m.groups.clear();
    CHECK(objText(m, "", "") == "v 0 0 0\nv 1 0 0\nv 0.5 2.25 0\nvn 0 1 0\nvn 0 1 0\nvn 0 1 0\nf 1//1 2//2 3//3\n");
    m.normals.clear();
    CHECK(objText(m, "", "") == "v 0 0 0\nv 1 0 0\nv 0.5 2.25 0\nf 1 2 3\n");
    // y = 3 is z = -3: the file's depth runs against the scene's y, as in Blender's export.
    m.positions = {{0, 3, 0}, {1, 0, 0}, {0, 0, 1}};
    CHECK(objText(m, "", "") == "v 0 0 -3\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
}

TEST_CASE("the model generator is deterministic and assets/models holds its output", "[modelgen]") {
    const std::vector<NamedFile> a = generateModelLibrary(), b = generateModelLibrary();
    REQUIRE(a.size() == 5);
    REQUIRE(b.size() == a.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        INFO(a[i].name);
        CHECK(a[i].text == b[i].text);
        std::string committed;
        CHECK(readFileBytes(sourcePath("assets/models/" + a[i].name), committed) == "");
        CHECK(committed == a[i].text);  // regenerate with `texview gen-models` if the generator changed
    }
    CHECK(generateDisplacedSphere(192).text == generateDisplacedSphere(192).text);
    CHECK(generateDisplacedSphere(192).name == "displaced_sphere.obj");
}

TEST_CASE("the committed models load as they are meant to: no UVs, UVs and map_Kd, two materials", "[modelgen]") {
    Result<Model> teapot = loadModel(sourcePath("assets/models/teapot.obj"));
    REQUIRE(teapot.ok());
    CHECK(teapot->triangleCount() == 9120);
    CHECK_FALSE(teapot->hasUvs);
    CHECK_FALSE(teapot->hasNormals);
    CHECK(teapot->warnings.empty());

    Result<Model> knot = loadModel(sourcePath("assets/models/knot.obj"));
    REQUIRE(knot.ok());
    CHECK(knot->triangleCount() == 2 * 192 * 16);
    CHECK(knot->hasUvs);
    CHECK(knot->hasNormals);
    CHECK(knot->warnings.empty());
    REQUIRE(knot->materials.size() == 1);
    CHECK(knot->materials[0].name == "knot");
    CHECK(knot->materials[0].mapKd == "bricks.png");
    CHECK(knot->materials[0].mapKdPath != "");  // found in the texture library

    Result<Model> house = loadModel(sourcePath("assets/models/house.obj"));
    REQUIRE(house.ok());
    CHECK(house->warnings.empty());
    REQUIRE(house->materials.size() == 2);
    CHECK(house->materials[0].name == "walls");
    CHECK(house->materials[1].name == "roof");
    CHECK(house->materials[1].kd.x == Approx(0.62f));
    CHECK(house->levels[0].parts.size() == 2);
    CHECK(house->triangleCount() == twoMaterialHouse().triangleCount());
}

namespace {

// The y-up library file written back z-up by hand, line by line: `v x y z` (y-up) is `v x -z y`.
std::string zUpText(const std::string& yUp) {
    const auto negated = [](const std::string& t) { return t == "0" ? t : t[0] == '-' ? t.substr(1) : "-" + t; };
    std::string out, line;
    std::size_t start = 0, lines = 0;
    while (start < yUp.size()) {
        std::size_t end = yUp.find('\n', start);
        if (end == std::string::npos) end = yUp.size();
        line = yUp.substr(start, end - start);
        start = end + 1;
        if (line.rfind("v ", 0) == 0 || line.rfind("vn ", 0) == 0) {
            const std::size_t a = line.find(' '), b = line.find(' ', a + 1), c = line.find(' ', b + 1);
            line = line.substr(0, b) + " " + negated(line.substr(c + 1)) + " " + line.substr(b + 1, c - b - 1);
            ++lines;
        }
        out += line + "\n";
    }
    CHECK(lines > 0);
    return out;
}

bool sameBits(const Mesh& a, const Mesh& b) {
    const auto same = [](const auto& x, const auto& y) {
        return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(x[0])) == 0);
    };
    return same(a.positions, b.positions) && same(a.normals, b.normals) && same(a.uvs, b.uvs) &&
           same(a.colors, b.colors) && same(a.indices, b.indices) && a.closed == b.closed;
}

}  // namespace

// The library is written y-up as Blender exports it, and the scenes read it with the OBJ default
// "up": "y". Read so, each model must be bit for bit the model its z-up twin gives read as "z"
// (the scenes said "up": "z" before): the same object space, so every picture stays the same.
TEST_CASE("the y-up library files read as \"y\" are their z-up twins read as \"z\", bit for bit", "[modelgen]") {
    for (const char* name : {"teapot.obj", "knot.obj", "house.obj"}) {
        INFO(name);
        const std::string dir = sourcePath("assets/models");
        std::string text;
        REQUIRE(readFileBytes(dir + "/" + name, text) == "");
        Result<Model> asY = parseModel(text, name, dir, 60, 'y');
        Result<Model> asZ = parseModel(zUpText(text), name, dir, 60, 'z');
        REQUIRE(asY.ok());
        REQUIRE(asZ.ok());
        CHECK(asY->up == 'y');
        CHECK(asZ->up == 'z');
        CHECK(std::memcmp(&asY->centre, &asZ->centre, sizeof asY->centre) == 0);
        CHECK(asY->halfExtent == asZ->halfExtent);
        CHECK(asY->open == asZ->open);
        CHECK(sameBits(asY->fullMesh(), asZ->fullMesh()));
        REQUIRE(asY->levels.size() == asZ->levels.size());
        for (std::size_t l = 0; l < asY->levels.size(); ++l) {
            REQUIRE(asY->levels[l].parts.size() == asZ->levels[l].parts.size());
            CHECK(asY->levels[l].errorObject == asZ->levels[l].errorObject);
            for (std::size_t p = 0; p < asY->levels[l].parts.size(); ++p)
                CHECK(sameBits(asY->levels[l].parts[p].mesh, asZ->levels[l].parts[p].mesh));
        }
        // Upright read as "y": the bottom on z = lowest, the scene's up the file's +y.
        const Result<Model> raw = parseModel(text, name, dir, 60, 'z');
        REQUIRE(raw.ok());
        CHECK(asY->centre == glm::vec3(raw->centre.x, 0.0f - raw->centre.z, raw->centre.y));
    }
    // The teapot stands on z = 0 with its lid at z = 3.15 (Newell's data), read the default way.
    Result<Model> teapot = loadModel(sourcePath("assets/models/teapot.obj"), 60, 'y');
    REQUIRE(teapot.ok());
    float lo = 1e9f, hi = -1e9f;
    const Mesh teapotFull = teapot->fullMesh();
    for (const glm::vec3& q : teapotFull.positions) {
        lo = std::min(lo, teapot->centre.z + teapot->halfExtent * q.z);
        hi = std::max(hi, teapot->centre.z + teapot->halfExtent * q.z);
    }
    CHECK(lo == Approx(0).margin(1e-5));
    CHECK(hi == Approx(3.15f));
}
