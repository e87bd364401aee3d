// Reading OBJ + MTL files (engine/src/model.cpp): what a file carries, what a bad one is told.
#include "support.h"

#include <texview/model.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace texview;

namespace {

std::string writeText(const std::string& name, const std::string& text) {
    const std::string path = test::outPath("models/" + name);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

// A cube of side 4 with corners at 0 and 4, six quads, no normals or texture coordinates.
const char* kCube =
    "# cube\n"
    "v 0 0 0\nv 4 0 0\nv 4 4 0\nv 0 4 0\nv 0 0 4\nv 4 0 4\nv 4 4 4\nv 0 4 4\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

std::string loadError(const std::string& name, const std::string& text) {
    Result<Model> m = loadModel(writeText(name, text));
    REQUIRE_FALSE(m);
    return m.error();
}

// A UV sphere as an OBJ, `n` steps around and n/2 from pole to pole, with texture coordinates.
std::string sphereObj(int n) {
    std::ostringstream s;
    const int rows = n / 2;
    for (int j = 0; j <= rows; ++j)
        for (int i = 0; i <= n; ++i) {
            // The seam's column and the poles are written as the same numbers as their twins.
            const double a = M_PI * j / rows, b = 2 * M_PI * (i % n) / n;
            const double r = j == 0 || j == rows ? 0.0 : std::sin(a);
            s << "v " << r * std::cos(b) << ' ' << r * std::sin(b) << ' ' << (j == 0 ? 1.0 : j == rows ? -1.0 : std::cos(a)) << '\n';
            s << "vt " << double(i) / n << ' ' << 1.0 - double(j) / rows << '\n';
        }
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
            s << "f " << a << '/' << a << ' ' << d << '/' << d << ' ' << c << '/' << c << ' ' << b << '/' << b << '\n';
        }
    return s.str();
}

}  // namespace

TEST_CASE("model: a cube of quads is triangulated, fitted into [-1,1]^3 and split at its creases", "[model]") {
    Result<Model> m = loadModel(writeText("cube.obj", kCube));
    REQUIRE(m);
    CHECK(m->triangleCount() == 12);
    CHECK(m->centre == glm::vec3(2, 2, 2));
    CHECK(m->halfExtent == 2);
    CHECK_FALSE(m->hasUvs);
    CHECK_FALSE(m->hasNormals);
    REQUIRE(m->materials.size() == 1);
    CHECK(m->warnings.empty());
    // 90 degree edges are past the 60 degree crease: each face has its own four corners.
    CHECK(m->full.positions.size() == 24);
    for (std::size_t i = 0; i < m->full.positions.size(); ++i) {
        const glm::vec3 p = m->full.positions[i], n = m->full.normals[i];
        CHECK(glm::all(glm::lessThanEqual(glm::abs(p), glm::vec3(1))));
        CHECK(std::fabs(std::fabs(p.x) + std::fabs(p.y) + std::fabs(p.z) - 3) < 1e-6f);
        // The normal is the face's axis: one component is +-1, on the side the point lies.
        CHECK(glm::dot(n, p) == Approx(1));
        CHECK(std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z) == Approx(1));
    }
    // Counter-clockwise from outside: the face normal points away from the centre.
    for (std::size_t t = 0; t < m->triangleCount(); ++t) {
        const std::uint32_t* i = &m->full.indices[3 * t];
        const glm::vec3 a = m->full.positions[i[0]], b = m->full.positions[i[1]], c = m->full.positions[i[2]];
        CHECK(glm::dot(glm::cross(b - a, c - a), a + b + c) > 0);
    }
    // Past 90 degrees the corners are shared and the normals point out along the diagonals.
    Result<Model> smooth = loadModel(writeText("cube.obj", kCube), 100);
    REQUIRE(smooth);
    CHECK(smooth->full.positions.size() == 8);
    for (std::size_t i = 0; i < 8; ++i)
        CHECK(glm::dot(smooth->full.normals[i], glm::normalize(smooth->full.positions[i])) == Approx(1));
    // The fit is what worldFromObject multiplies in: object space back to the file's.
    const glm::vec4 corner = m->fileFromObject() * glm::vec4(1, 1, 1, 1);
    CHECK(glm::vec3(corner) == glm::vec3(4, 4, 4));
}

TEST_CASE("model: the file's normals and texture coordinates, V flipped to the image's rows", "[model]") {
    Result<Model> m = loadModel(writeText("quad.obj",
                                          "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
                                          "vt 0 0\nvt 1 0\nvt 1 1\nvt 0.25 0.75\n"
                                          "vn 0 0 2\n"
                                          "f 1/1/1 2/2/1 3/3/1 4/4/1\n"));
    REQUIRE(m);
    CHECK(m->hasUvs);
    CHECK(m->hasNormals);
    CHECK(m->triangleCount() == 2);
    std::set<std::pair<float, float>> uvs;
    for (std::size_t i = 0; i < m->full.uvs.size(); ++i) {
        uvs.insert({m->full.uvs[i].x, m->full.uvs[i].y});
        CHECK(m->full.normals[i] == glm::vec3(0, 0, 1));  // renormalised
    }
    CHECK(uvs == std::set<std::pair<float, float>>{{0, 1}, {1, 1}, {1, 0}, {0.25f, 0.25f}});
}

TEST_CASE("model: a UV seam is a vertex split of equal positions, and the mesh stays closed across it", "[model]") {
    Result<Model> m = loadModel(writeText("sphere.obj", sphereObj(16)));
    REQUIRE(m);
    // Every edge, by position, is used by exactly two triangles (poles' degenerate faces aside):
    // the seam at u = 0/1 has split vertices but no crack.
    std::map<std::pair<std::tuple<float, float, float>, std::tuple<float, float, float>>, int> edges;
    const auto key = [](glm::vec3 p) { return std::make_tuple(p.x, p.y, p.z); };
    const Mesh& f = m->full;
    for (std::size_t t = 0; t < f.triangleCount(); ++t) {
        const glm::vec3 p0 = f.positions[f.indices[3 * t]], p1 = f.positions[f.indices[3 * t + 1]],
                        p2 = f.positions[f.indices[3 * t + 2]];
        if (p0 == p1 || p1 == p2 || p2 == p0) continue;  // the poles' halves of quads
        for (int k = 0; k < 3; ++k) {
            auto a = key(f.positions[f.indices[3 * t + k]]), b = key(f.positions[f.indices[3 * t + (k + 1) % 3]]);
            if (b < a) std::swap(a, b);
            ++edges[{a, b}];
        }
    }
    for (const auto& [edge, count] : edges) CHECK(count == 2);
    std::set<std::tuple<float, float, float>> distinct;
    for (const glm::vec3& p : f.positions) distinct.insert(key(p));
    CHECK(f.positions.size() > distinct.size());  // the seam's split
}

TEST_CASE("model: groups keep their MTL materials, missing ones warn and draw the placeholder", "[model]") {
    writeText("two.mtl",
              "newmtl red\nKd 1 0 0\nKs 0.25 0.5 0.125\nNs 64\n"
              "newmtl tex\nKd 0 1 0\nmap_Kd checker.png\n"
              "newmtl lost\nKd 0 0 1\nmap_Kd no-such-image.png\n");
    const std::string obj = writeText("two.obj",
                                      "mtllib two.mtl\nmtllib gone.mtl\n"
                                      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                      "g a\nusemtl red\nf 1 2 3\n"
                                      "g b\nusemtl tex\nf 1 3 4\n"
                                      "g c\nusemtl lost\nf 1 2 4\n"
                                      "usemtl undefined\nf 2 3 4\n"
                                      "usemtl red\nf 4 3 2\n");
    Result<Model> m = loadModel(obj);
    REQUIRE(m);
    REQUIRE(m->materials.size() == 4);
    CHECK(m->materials[0].name == "red");
    CHECK(m->materials[0].kd == glm::vec3(1, 0, 0));
    CHECK(m->materials[0].ks == glm::vec3(0.25f, 0.5f, 0.125f));
    CHECK(m->materials[0].ns == 64);
    CHECK(m->materials[1].mapKd == "checker.png");
    CHECK(m->materials[1].mapKdPath == TextureLibrary::libraryDir() + "/checker.png");  // not beside the OBJ: the library's
    CHECK(m->materials[2].mapKdPath.empty());
    CHECK(m->materials[3].missing);
    // Per triangle: red, tex, lost, undefined, red again (parts in material order).
    std::multiset<std::uint32_t> perTriangle(m->triangleMaterial.begin(), m->triangleMaterial.end());
    CHECK(perTriangle == std::multiset<std::uint32_t>{0, 0, 1, 2, 3});
    REQUIRE(m->levels[0].parts.size() == 4);
    REQUIRE(m->warnings.size() == 3);
    CHECK(m->warnings[0] == obj + ":2: material library gone.mtl not found in " +
                                std::filesystem::path(obj).parent_path().string() + "/");
    CHECK(m->warnings[1].find("material lost: texture no-such-image.png not found in ") != std::string::npos);
    CHECK(m->warnings[2] == obj + ":16: material undefined is defined in no MTL file read; drawing the placeholder");
}

TEST_CASE("model: bad files are refused with the file, the line and what is wrong", "[model]") {
    const std::string dir = test::outPath("models/");
    CHECK(loadError("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n") ==
          dir + "range.obj:5: vertex index 9 out of range (the file has 3)");
    CHECK(loadError("negative.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n") ==
          dir + "negative.obj:3: vertex index -3 out of range (2 before this line)");
    CHECK(loadError("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/2 3/1\n") ==
          dir + "vt.obj:5: texture coordinate index 2 out of range (the file has 1)");
    CHECK(loadError("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n") ==
          dir + "zero.obj:4: face corner '0' is not a valid index");
    CHECK(loadError("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n") ==
          dir + "nan.obj:2: vertex coordinate 'nan' is not a number");
    CHECK(loadError("inf.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n") ==
          dir + "inf.obj:2: vertex coordinate 1e39 is not finite");
    CHECK(loadError("short.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2\n") ==
          dir + "short.obj:5: face has 2 vertices, needs at least 3");
    CHECK(loadError("twod.obj", "v 0 0\n") == dir + "twod.obj:1: vertex has 2 coordinates, needs 3");
    CHECK(loadError("mixed.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2 3\n") ==
          dir + "mixed.obj:5: face corners mix index forms ('2')");
    CHECK(loadError("binary.obj", std::string("v 0 0 0\n\x7f" "ELF\x02\x01\x01\0\0", 17)) ==
          dir + "binary.obj:2: binary data (byte 2), not an OBJ text file");
    CHECK(loadError("empty.obj", "") == dir + "empty.obj: empty file");
    CHECK(loadError("points.obj", "v 0 0 0\np 1\n") == dir + "points.obj: no faces (a mesh needs at least one triangle)");
    // More triangles than a frame holds: refused while counting, before anything is allocated.
    {
        std::string many = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3";
        for (int i = 0; i < 8; ++i) many += " 3";  // 9 triangles a face
        many += '\n';
        std::string text;
        const std::size_t faces = kMaxSceneTriangles / 9 + 1;
        text.reserve(faces * many.size());
        text = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
        const std::string face = many.substr(many.find('f'));
        for (std::size_t i = 0; i < faces; ++i) text += face;
        Result<Model> r = parseModel(text, "huge.obj", "");
        REQUIRE_FALSE(r);
        CHECK(r.error() == "huge.obj:" + std::to_string(3 + faces) + ": more than 16777216 triangles, the most a frame may hold");
    }
    // Not a regular file: a FIFO is refused without being opened (it would block), a folder too.
    const std::string fifo = dir + "fifo.obj";
    ::unlink(fifo.c_str());
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    Result<Model> f = loadModel(fifo);
    REQUIRE_FALSE(f);
    CHECK(f.error().find(fifo) == 0);
    CHECK(f.error().find("FIFO") != std::string::npos);
    CHECK_FALSE(loadModel(dir));
    CHECK(loadModel(dir + "nothing-here.obj").error() == dir + "nothing-here.obj: cannot open: No such file or directory");
}

TEST_CASE("model: levels halve the triangles with a growing error, and the view picks by its pixels", "[model]") {
    Result<Model> m = loadModel(writeText("sphere64.obj", sphereObj(64)));
    REQUIRE(m);
    REQUIRE(m->levels.size() >= 3);
    CHECK(m->levels[0].errorObject == 0);
    CHECK(m->levels[0].triangles == m->triangleCount());
    for (std::size_t l = 1; l < m->levels.size(); ++l) {
        CHECK(m->levels[l].triangles <= m->levels[l - 1].triangles * 8 / 10);
        CHECK(m->levels[l].errorObject > m->levels[l - 1].errorObject);
    }
    // The error projected: error * scale * focal / distance <= tolerance.
    const float focal = 600, tol = 0.5f;
    CHECK(modelLevelFor(*m, 1, 1, focal, tol) == 0);
    std::size_t prev = 0;
    for (float d : {2.0f, 8.0f, 32.0f, 128.0f, 512.0f, 4096.0f}) {
        const std::size_t l = modelLevelFor(*m, 1, d, focal, tol);
        CHECK(l >= prev);
        CHECK(m->levels[l].errorObject * focal / d <= tol);
        if (l + 1 < m->levels.size()) CHECK(m->levels[l + 1].errorObject * focal / d > tol);
        prev = l;
    }
    CHECK(modelLevelFor(*m, 1, 1e7f, focal, tol) == m->levels.size() - 1);
}

TEST_CASE("model: the cache returns the model it holds until the file changes", "[model]") {
    const std::string path = writeText("cached.obj", kCube);
    Result<std::shared_ptr<const Model>> a = loadModelCached(path);
    Result<std::shared_ptr<const Model>> b = loadModelCached(path);
    REQUIRE(a);
    REQUIRE(b);
    CHECK(a->get() == b->get());
    Result<std::shared_ptr<const Model>> other = loadModelCached(path, 100);  // another crease: another model
    REQUIRE(other);
    CHECK(other->get() != a->get());
    // Rewritten with one more face: a new modification time and size, a new model.
    writeText("cached.obj", std::string(kCube) + "f 1 2 3\n");
    struct timespec times[2] = {{0, UTIME_NOW}, {0, UTIME_NOW}};
    times[1].tv_sec = ::time(nullptr) + 5, times[1].tv_nsec = 0;
    ::utimensat(AT_FDCWD, path.c_str(), times, 0);
    Result<std::shared_ptr<const Model>> c = loadModelCached(path);
    REQUIRE(c);
    CHECK(c->get() != a->get());
    CHECK((*c)->triangleCount() == 13);
}
