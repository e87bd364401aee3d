// Reading OBJ + MTL files (engine/src/model.cpp): what a file carries, what a bad one is told.
#include "support.h"

#include <texview/model.h>
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

using namespace texview;

namespace {

std::string writeText(const std::string& name, const std::string& text) {
    return test::writeTextFile("models/" + name, text);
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
    const Mesh full = m->fullMesh();
    CHECK(full.positions.size() == 24);
    for (std::size_t i = 0; i < full.positions.size(); ++i) {
        const glm::vec3 p = full.positions[i], n = full.normals[i];
        CHECK(glm::all(glm::lessThanEqual(glm::abs(p), glm::vec3(1))));
        CHECK(std::fabs(std::fabs(p.x) + std::fabs(p.y) + std::fabs(p.z) - 3) < 1e-6f);
        // The normal is the face's axis: one component is +-1, on the side the point lies.
        CHECK(glm::dot(n, p) == Approx(1));
        CHECK(std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z) == Approx(1));
    }
    // Counter-clockwise from outside: the face normal points away from the centre.
    for (std::size_t t = 0; t < m->triangleCount(); ++t) {
        const std::uint32_t* i = &full.indices[3 * t];
        const glm::vec3 a = full.positions[i[0]], b = full.positions[i[1]], c = full.positions[i[2]];
        CHECK(glm::dot(glm::cross(b - a, c - a), a + b + c) > 0);
    }
    // Past 90 degrees the corners are shared and the normals point out along the diagonals.
    Result<Model> smooth = loadModel(writeText("cube.obj", kCube), 100);
    REQUIRE(smooth);
    const Mesh smoothFull = smooth->fullMesh();
    CHECK(smoothFull.positions.size() == 8);
    for (std::size_t i = 0; i < 8; ++i)
        CHECK(glm::dot(smoothFull.normals[i], glm::normalize(smoothFull.positions[i])) == Approx(1));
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
    const Mesh full = m->fullMesh();
    for (std::size_t i = 0; i < full.uvs.size(); ++i) {
        uvs.insert({full.uvs[i].x, full.uvs[i].y});
        CHECK(full.normals[i] == glm::vec3(0, 0, 1));  // renormalised
    }
    CHECK(uvs == std::set<std::pair<float, float>>{{0, 1}, {1, 1}, {1, 0}, {0.25f, 0.25f}});
}

TEST_CASE("model: a UV seam is a vertex split of equal positions, and the mesh stays closed across it", "[model]") {
    Result<Model> m = loadModel(writeText("sphere.obj", test::sphereObj(16)));
    REQUIRE(m);
    // Every edge, by position, is used by exactly two triangles (poles' degenerate faces aside):
    // the seam at u = 0/1 has split vertices but no crack.
    std::map<std::pair<std::tuple<float, float, float>, std::tuple<float, float, float>>, int> edges;
    const auto key = [](glm::vec3 p) { return std::make_tuple(p.x, p.y, p.z); };
    const Mesh f = m->fullMesh();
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

TEST_CASE("model: groups keep their MTL materials, missing ones warn and draw light grey", "[model]") {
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
    const std::vector<std::uint32_t> materialOf = m->triangleMaterials();
    std::multiset<std::uint32_t> perTriangle(materialOf.begin(), materialOf.end());
    CHECK(perTriangle == std::multiset<std::uint32_t>{0, 0, 1, 2, 3});
    REQUIRE(m->levels[0].parts.size() == 4);
    REQUIRE(m->warnings.size() == 3);
    CHECK(m->warnings[0] == obj + ":2: material library gone.mtl not found in " +
                                std::filesystem::path(obj).parent_path().string() + "/");
    CHECK(m->warnings[1].find("material lost: texture no-such-image.png not found in ") != std::string::npos);
    // Issue 28 §4: light grey, not the placeholder (meshPartObject's test below draws it).
    CHECK(m->warnings[2] == obj + ":16: material undefined is defined in no MTL file read; drawing it light grey");
}

// ---- MTL files as other tools write them (issue 28 §3, §4; issue 29 H1, H2, W1, W2, W6, W7, U6) ----

namespace {

// A one-triangle OBJ with texture coordinates that names `mtllib` and uses `material`.
std::string triangleObj(const std::string& mtllib, const std::string& material) {
    return "mtllib " + mtllib + "\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl " + material +
           "\nf 1/1 2/2 3/3\n";
}

const ModelMaterial& onlyMaterial(const Model& m) {
    REQUIRE(m.materials.size() == 1);
    return m.materials[0];
}

bool hasWarning(const Model& m, const std::string& part) {
    for (const std::string& w : m.warnings)
        if (w.find(part) != std::string::npos) return true;
    return false;
}

}  // namespace

TEST_CASE("model: texture names as Windows tools write them are found, and the file used is named", "[model][mtl]") {
    namespace fs = std::filesystem;
    const std::string dir = test::outPath("models/win/");
    fs::remove_all(dir);
    fs::create_directories(dir + "sub");
    fs::create_directories(dir + "textures");
    writeText("win/sub/SpiderTex.jpg", "not decoded here");
    writeText("win/test.png", "x");
    writeText("win/wood.png", "x");
    writeText("win/textures/bark.png", "x");
    const auto load = [&](const std::string& name, const std::string& map) {
        writeText("win/" + name + ".mtl", "newmtl m\nKd 1 1 1\nmap_Kd " + map + "\n");
        Result<Model> m = loadModel(writeText("win/" + name + ".obj", triangleObj(name + ".mtl", "m")));
        REQUIRE(m);
        return *m;
    };
    // spider.obj's `.\SpiderTex.jpg`, here one folder down: backslashes are separators, no warning.
    Model spider = load("spider", ".\\sub\\SpiderTex.jpg");
    CHECK(onlyMaterial(spider).mapKdPath == dir + "./sub/SpiderTex.jpg");
    CHECK(spider.warnings.empty());
    // 3DS files' upper case for test.png: found ignoring letter case, and said.
    Model upper = load("upper", "TEST.PNG");
    CHECK(onlyMaterial(upper).mapKdPath == dir + "test.png");
    REQUIRE(upper.warnings.size() == 1);
    CHECK(upper.warnings[0] == dir + "upper.mtl:3: material m: texture TEST.PNG not found as written; using " + dir + "test.png");
    // An absolute path from another machine: its base name beside the model.
    Model drive = load("drive", "e:\\dev\\proj\\maps\\wood.png");
    CHECK(onlyMaterial(drive).mapKdPath == dir + "wood.png");
    CHECK(hasWarning(drive, "texture e:\\dev\\proj\\maps\\wood.png not found as written; using " + dir + "wood.png"));
    // In a textures folder beside the model, from a Unix path of another machine.
    Model bark = load("bark", "/home/artist/project/Bark.PNG");
    CHECK(onlyMaterial(bark).mapKdPath == dir + "textures/bark.png");
    // Nowhere: the placeholder, one warning naming the MTL file and its line.
    Model gone = load("gone", "C:\\Users\\x\\Missing.png");
    CHECK(onlyMaterial(gone).mapKdPath.empty());
    REQUIRE(gone.warnings.size() == 1);
    CHECK(gone.warnings[0].find(dir + "gone.mtl:3: material m: texture C:\\Users\\x\\Missing.png not found in ") == 0);
    CHECK(gone.warnings[0].find("drawing the placeholder") != std::string::npos);
}

TEST_CASE("model: MTL files by absolute or Windows paths, with byte-order marks and spaced names", "[model][mtl]") {
    namespace fs = std::filesystem;
    const std::string dir = test::outPath("models/names/");
    fs::remove_all(dir);
    fs::create_directories(dir + "mats");
    const std::string mtl = writeText("names/mats/q.mtl", "\xEF\xBB\xBFnewmtl mat  \nKd 0 1 0\n");
    // W1: an absolute mtllib; W2: a BOM before the OBJ's first line and the MTL's; W7: trailing spaces.
    Result<Model> abs = loadModel(writeText("names/abs.obj", "\xEF\xBB\xBF" + triangleObj(mtl, "mat  ")));
    REQUIRE(abs);
    CHECK(onlyMaterial(*abs).defined);
    CHECK(onlyMaterial(*abs).name == "mat");
    CHECK(onlyMaterial(*abs).kd == glm::vec3(0, 1, 0));
    CHECK(abs->warnings.empty());
    CHECK(abs->mtlFiles == std::vector<std::string>{mtl});
    // `mtllib mats\q.mtl`, and `usemtl  mat` with leading spaces too.
    Result<Model> win = loadModel(writeText("names/win.obj", triangleObj("mats\\q.mtl", " mat")));
    REQUIRE(win);
    CHECK(onlyMaterial(*win).defined);
    CHECK(win->warnings.empty());
    // A name with a space in it, written unescaped as Blender writes it.
    writeText("names/my mats.mtl", "newmtl blue\nKd 0 0 1\n");
    Result<Model> spaced = loadModel(writeText("names/spaced.obj", triangleObj("my mats.mtl", "blue")));
    REQUIRE(spaced);
    CHECK(onlyMaterial(*spaced).kd == glm::vec3(0, 0, 1));
    // A usemtl before its mtllib line still finds it: MTL files are read first.
    Result<Model> late = loadModel(writeText("names/late.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl mat\nf 1 2 3\nmtllib mats/q.mtl\n"));
    REQUIRE(late);
    CHECK(onlyMaterial(*late).defined);
}

TEST_CASE("model: illum and a highlight without Ns read as Blender's importer reads them", "[model][mtl]") {
    const auto material = [](const std::string& name, const std::string& body) {
        writeText(name + ".mtl", "newmtl m\n" + body);
        Result<Model> m = loadModel(writeText(name + ".obj", triangleObj(name + ".mtl", "m")));
        REQUIRE(m);
        return onlyMaterial(*m);
    };
    // A 3ds Max export: Ks 0.9 and Ns 0 is Blender's roughness 1, no highlight (was 89 % white).
    ModelMaterial max = material("max", "Ns 0\nKa 0 0 0\nKd 0.6 0.4 0.2\nKs 0.9 0.9 0.9\nillum 2\n");
    CHECK(max.ks == glm::vec3(0));
    CHECK(max.kd == glm::vec3(0.6f, 0.4f, 0.2f));
    // A PLY or STL converted to OBJ: Ks 1 1 1 and no Ns, no illum: roughness 1, no highlight.
    CHECK(material("ply", "Kd 0.8 0.8 0.8\nKs 1 1 1\n").ks == glm::vec3(0));
    // No Ns under illum 2: roughness 0, the sharpest highlight (Ns 1000).
    ModelMaterial sharp = material("sharp", "Kd 0.8 0.8 0.8\nKs 1 1 1\nillum 2\n");
    CHECK(sharp.ks == glm::vec3(1));
    CHECK(sharp.ns == 1000);
    // illum 0 and 1 have no highlight, whatever Ks and Ns say; illum 2 and none keep them.
    CHECK(material("illum0", "Kd 1 0 0\nKs 0.5 0.5 0.5\nNs 50\nillum 0\n").ks == glm::vec3(0));
    CHECK(material("illum1", "Kd 1 0 0\nKs 0.5 0.5 0.5\nNs 50\nillum 1\n").ks == glm::vec3(0));
    ModelMaterial two = material("illum2", "Kd 1 0 0\nKs 0.5 0.5 0.5\nNs 50\nillum 2\n");
    CHECK(two.ks == glm::vec3(0.5f));
    CHECK(two.ns == 50);
    CHECK(material("noillum", "Kd 1 0 0\nKs 0.5 0.5 0.5\nNs 50\n").ks == glm::vec3(0.5f));
}

TEST_CASE("model: map_Kd's -s and -o are the texture's scale and offset, other options a warning", "[model][mtl]") {
    writeText("opts.mtl", "newmtl m\nKd 1 1 1\nmap_Kd -s 2 2 1 -o 0.5 0 0 checker.png\n"
                          "newmtl c\nKd 1 1 1\nmap_Kd -clamp on -bm 0.5 checker.png\n");
    Result<Model> m = loadModel(writeText("opts.obj", "mtllib opts.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                                      "usemtl m\nf 1/1 2/2 3/3\nusemtl c\nf 3/3 2/2 1/1\n"));
    REQUIRE(m);
    REQUIRE(m->materials.size() == 2);
    const ModelMaterial& s = m->materials[0];
    CHECK(s.mapKd == "checker.png");
    CHECK(s.mapKdPath == TextureLibrary::libraryDir() + "/checker.png");
    CHECK(s.mapScale == glm::vec2(2, 2));
    // MTL's (u, v) -> (2u + 0.5, 2v) with v up the image is texview's (2u + 0.5, 2v' - 1), v' = 1 - v.
    CHECK(s.mapOffset == glm::vec2(0.5f, -1.0f));
    Object o;
    o.shape = Shape::Mesh;
    o.fileMaterial = o.fileTexture = true;
    const Object part = meshPartObject(o, *m, ModelPart{Mesh{}, 0});
    CHECK(part.texture.scale == glm::vec2(2, 2));
    CHECK(part.texture.offset == glm::vec2(0.5f, -1.0f));
    CHECK(m->materials[1].mapKd == "checker.png");
    REQUIRE(m->warnings.size() == 1);
    CHECK(m->warnings[0] == m->mtlFiles[0] + ":6: map_Kd options not applied: -clamp on, -bm 0.5");
}

TEST_CASE("model: undefined materials draw light grey with one warning, however many", "[model][mtl]") {
    // Issue 29 U6's 5 000. The load's time grows with the square of the count (each material's
    // part is gathered from all the faces): 0.3 CPU s in Release, 26 s under ASan + UBSan, so the
    // sanitizer build loads 500, still far more than the warnings' cap (kMaxModelWarnings) and
    // than the three names the warning lists: the one-warning assertion holds at either count.
#if defined(__SANITIZE_ADDRESS__)
    constexpr int kUndefined = 500;
#else
    constexpr int kUndefined = 5000;
#endif
    static_assert(std::size_t(kUndefined) > kMaxModelWarnings + 3);
    std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < kUndefined; ++i) obj += "usemtl m" + std::to_string(i) + "\nf 1 2 3\n";
    Result<Model> m = loadModel(writeText("undefined.obj", obj));
    REQUIRE(m);
    REQUIRE(m->warnings.size() == 1);
    CHECK(m->warnings[0] == m->path + ":4: " + std::to_string(kUndefined) +
                                " materials are defined in no MTL file read (m0, m1, m2 and " +
                                std::to_string(kUndefined - 3) + " more); drawing them light grey");
    // Drawn as the neutral grey where the scene gives no material, never the placeholder.
    Object o;
    o.shape = Shape::Mesh;
    o.fileMaterial = o.fileTexture = true;
    const Object part = meshPartObject(o, *m, m->levels[0].parts[0]);
    CHECK(part.material.color == glm::vec3(kModelDefaultGrey));
    CHECK(part.material.ks == kModelDefaultKs);
    CHECK(part.texture.type == TextureType::None);
    // A plain OBJ (no mtllib, no usemtl) draws the same grey, with nothing to warn about.
    Result<Model> plain = loadModel(writeText("plain.obj", kCube));
    REQUIRE(plain);
    CHECK(plain->warnings.empty());
    CHECK(meshPartObject(o, *plain, plain->levels[0].parts[0]).material.color == glm::vec3(kModelDefaultGrey));
    // 40 missing textures: 20 warnings, the last counting the rest.
    std::string mtl, many = "mtllib many.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (int i = 0; i < 40; ++i) {
        mtl += "newmtl t" + std::to_string(i) + "\nmap_Kd gone" + std::to_string(i) + ".png\n";
        many += "usemtl t" + std::to_string(i) + "\nf 1 2 3\n";
    }
    writeText("many.mtl", mtl);
    Result<Model> capped = loadModel(writeText("many.obj", many));
    REQUIRE(capped);
    REQUIRE(capped->warnings.size() == kMaxModelWarnings);
    CHECK(capped->warnings.back() == capped->path + ": 21 more warnings like these");
}

TEST_CASE("model: an MTL file that is a FIFO, a device or too large is refused, never read", "[model][mtl][hostile]") {
    namespace fs = std::filesystem;
    const std::string dir = test::outPath("models/hostile/");
    fs::remove_all(dir);
    fs::create_directories(dir);
    const auto error = [&](const std::string& mtl) {
        Result<Model> m = loadModel(writeText("hostile/" + mtl + ".obj", triangleObj(mtl, "m")));
        REQUIRE_FALSE(m);
        return m.error();
    };
    REQUIRE(::mkfifo((dir + "fifo.mtl").c_str(), 0600) == 0);  // before issue 29, open() blocked here forever
    CHECK(error("fifo.mtl") == dir + "fifo.mtl.obj:1: material library fifo.mtl: " + dir + "fifo.mtl: is a FIFO");
    fs::create_symlink("/dev/zero", dir + "zero.mtl");
    CHECK(error("zero.mtl").find("material library zero.mtl: " + dir + "zero.mtl: ") != std::string::npos);
    fs::create_symlink("/dev/urandom", dir + "random.mtl");
    CHECK(error("random.mtl").find(":1: material library random.mtl: ") != std::string::npos);
    {
        std::ofstream big(dir + "big.mtl");
    }
    fs::resize_file(dir + "big.mtl", kMaxMtlFileBytes + 1);  // sparse: nothing written
    CHECK(error("big.mtl").find("big.mtl: too large (") != std::string::npos);
    fs::remove(dir + "big.mtl");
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
        // One polygon of kMaxSceneTriangles + 3 corners (a triangle too many), made by doubling so
        // that the sanitizer build does not spend its time here.
        std::string corners = " 3";
        const std::size_t length = 2 * (kMaxSceneTriangles + 1);
        while (corners.size() < length) corners += corners;
        corners.resize(length);
        const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2" + corners + "\n";
        Result<Model> r = parseModel(text, "huge.obj", "");
        REQUIRE_FALSE(r);
        CHECK(r.error() == "huge.obj:4: more than 16777216 triangles, the most a frame may hold");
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
    Result<Model> m = loadModel(writeText("sphere64.obj", test::sphereObj(64)));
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

// ---- Meshes in scenes and frames ----------------------------------------------------------------

namespace {

// The two-material sphere of test::sphereObj with its MTL: red for x > 0, blue for x < 0.
std::string twoMaterialSphere() {
    writeText("two.mtl", "newmtl red\nKd 1 0 0\nKs 0 0 0\nnewmtl blue\nKd 0 0 1\nKs 0 0 0\n");
    return writeText("twosphere.obj", test::sphereObj(32, true));
}

Object meshObject(const std::string& path) {
    Result<std::shared_ptr<const Model>> m = loadModelCached(path);
    REQUIRE(m);
    Object o;
    o.shape = Shape::Mesh;
    o.file = path;
    o.model = *m;
    o.autoSegments = true;
    o.fileMaterial = o.fileTexture = true;
    return o;
}

std::array<int, 3> rgb(const Framebuffer& fb, int x, int y) {
    const std::uint32_t c = fb.color[fb.index(x, y)];
    return {int(c & 255), int(c >> 8 & 255), int(c >> 16 & 255)};
}

}  // namespace

TEST_CASE("mesh: each group draws with its own MTL material", "[model][render]") {
    Scene s = test::tinyScene(64, 48);
    s.light.intensity = 0;         // colour = Kd * ka * ambient: the material alone
    s.light.ambient = glm::vec3(1);
    s.objects.push_back(meshObject(twoMaterialSphere()));
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    CHECK(r.takeMessages().empty());
    // Seen from -y with z up, x < 0 is the left half of the frame.
    CHECK(rgb(fb, 28, 24) == std::array<int, 3>{0, 0, 255});
    CHECK(rgb(fb, 36, 24) == std::array<int, 3>{255, 0, 0});
    CHECK(rgb(fb, 2, 2) == std::array<int, 3>{0, 0, 0});  // background
    CHECK(fb.objectId[fb.index(28, 24)] == 0);
    CHECK(fb.objectId[fb.index(36, 24)] == 0);  // two parts, one object
    // The scene's own material overrides the MTL's, on every part.
    s.objects[0].fileMaterial = false;
    s.objects[0].material.color = {0, 1, 0};
    r.render(s, fb);
    CHECK(rgb(fb, 28, 24) == std::array<int, 3>{0, 255, 0});
    CHECK(rgb(fb, 36, 24) == std::array<int, 3>{0, 255, 0});
}

TEST_CASE("mesh: MTL defaults draw as written: no wash-out, grey for the undefined, named bad images", "[model][render][mtl]") {
    Scene s = test::tinyScene(64, 48);
    s.camera.position = {0, -3, 0};
    s.light.position = {0, -5, 0};  // behind the camera: the highlight at the centre
    const auto render = [&](const std::string& name, const std::string& mtl, Renderer& r) {
        writeText(name + ".mtl", mtl);
        std::string obj = test::sphereObj(32);
        obj = "mtllib " + name + ".mtl\nusemtl m\n" + obj;
        Scene one = s;
        one.objects.push_back(meshObject(writeText(name + ".obj", obj)));
        Framebuffer fb;
        r.render(one, fb);
        return fb;
    };
    Renderer r;
    // A 3ds Max export (Ks 0.9, Ns 0) draws as the same material without Ks: its centre was 89 % white.
    const Framebuffer matte = render("matte", "newmtl m\nKd 0.6 0.3 0.1\nKs 0 0 0\nNs 10\n", r);
    const Framebuffer max = render("max3ds", "newmtl m\nNs 0\nKd 0.6 0.3 0.1\nKs 0.9 0.9 0.9\nillum 2\n", r);
    CHECK(r.takeMessages().empty());
    CHECK(rgb(max, 32, 24) == rgb(matte, 32, 24));
    CHECK(rgb(max, 32, 24)[2] < 100);
    CHECK(max.color == matte.color);
    // An undefined material: light grey, not the magenta placeholder (no green) nor the scene's red.
    const Framebuffer grey = render("greydefault", "newmtl other\nKd 1 0 0\n", r);
    const std::array<int, 3> g = rgb(grey, 32, 24);
    CHECK(g[0] == g[1]);
    CHECK(g[1] == g[2]);
    CHECK(g[1] > 150);
    // A map_Kd that is not an image: the message names the OBJ, the MTL file and its line.
    writeText("bad.png", "not a png");
    render("badimage", "newmtl m\nKd 1 1 1\nmap_Kd bad.png\n", r);
    const std::vector<std::string> messages = r.takeMessages();
    REQUIRE(messages.size() == 1);
    INFO(messages[0]);
    const std::string dir = test::outPath("models/");
    CHECK(messages[0].find("objects[0].file: " + dir + "badimage.obj: " + dir + "badimage.mtl:3: map_Kd bad.png: texture " + dir + "bad.png: ") == 0);
    CHECK(messages[0].find("texture.image") == std::string::npos);
}

TEST_CASE("mesh: auto draws coarser levels as it goes away, full always the file", "[model][render]") {
    Scene s = test::tinyScene(160, 120);
    s.objects.push_back(meshObject(writeText("sphere96.obj", test::sphereObj(96))));
    const Model& model = *s.objects[0].model;
    REQUIRE(model.levels.size() >= 4);
    Renderer r;
    Framebuffer fb;
    std::size_t previous = 0, previousIn = model.triangleCount() + 1;
    for (float distance : {1.5f, 4.0f, 16.0f, 64.0f, 150.0f}) {
        s.camera.position = {0, -distance, 0};
        const FrameStats st = r.render(s, fb);
        const std::size_t level = std::size_t(r.tessellationUsed(0).segments);
        INFO("distance " << distance << " level " << level);
        CHECK(level >= previous);
        CHECK(st.trianglesIn == model.levels[level].triangles);
        CHECK(st.trianglesIn <= previousIn);
        CHECK(level == meshLevelFor(s.objects[0], viewOf(s), s.render.lodTolerancePx));
        previous = level, previousIn = st.trianglesIn;
    }
    CHECK(previous >= 2);  // far away: a coarse level
    s.objects[0].autoSegments = false;  // "full"
    const FrameStats full = r.render(s, fb);
    CHECK(r.tessellationUsed(0).segments == 0);
    CHECK(full.trianglesIn == model.triangleCount());
    // The frame's triangle budget coarsens meshes as it does primitives: a huge tolerance is the same
    // as a budget that forces doubling, both giving the coarsest level here.
    s.objects[0].autoSegments = true;
    s.camera.position = {0, -1.5f, 0};
    s.render.lodTolerancePx = 1e6f;
    r.render(s, fb);
    CHECK(std::size_t(r.tessellationUsed(0).segments) == model.levels.size() - 1);
}

TEST_CASE("mesh: scene files name the model, and its errors reach the scene's message", "[model][scene]") {
    const std::string dir = test::outPath("models");
    writeText("cube.obj", kCube);
    const auto parse = [&](const std::string& json) { return parseScene(json, "scene.json", dir); };
    Result<Scene> ok = parse(R"({"objects": [{"shape": "mesh", "file": "cube.obj", "crease_deg": 30, "up": "z"}]})");
    REQUIRE(ok);
    const Object& o = ok->objects[0];
    CHECK(o.shape == Shape::Mesh);
    CHECK(o.autoSegments);
    CHECK(o.fileMaterial);
    CHECK(o.fileTexture);
    CHECK(o.creaseDeg == 30);
    REQUIRE(o.model);
    CHECK(o.model->triangleCount() == 12);
    // The fit is part of the object's transform: the file's corner (4,4,4) lands at 4,4,4.
    CHECK(glm::vec3(worldFromObject(o) * glm::vec4(1, 1, 1, 1)) == glm::vec3(4, 4, 4));
    // Written back: the file and "auto", no material or texture (the MTL's still apply on reload).
    const std::string text = sceneToJson(*ok);
    CHECK(text.find(R"("file": "cube.obj")") != std::string::npos);
    CHECK(text.find(R"("segments": "auto")") != std::string::npos);
    CHECK(text.find(R"("material")") == std::string::npos);
    Result<Scene> again = parse(text);
    REQUIRE(again);
    CHECK(sceneToJson(*again) == text);
    CHECK(again->objects[0].model == o.model);  // the cache: the same model

    CHECK(parse(R"({"objects": [{"shape": "mesh"}]})").error() ==
          "scene.json: objects[0].file: required for a mesh (an .obj file)");
    CHECK(parse(R"({"objects": [{"shape": "mesh", "file": "cube.obj", "segments": 32}]})").error() ==
          "scene.json: objects[0].segments: must be \"auto\" or \"full\" for a mesh, got 32");
    CHECK(parse(R"({"objects": [{"shape": "cube", "file": "cube.obj"}]})").error() ==
          "scene.json: objects[0].file: only for a mesh, not a cube");
    CHECK(parse(R"({"objects": [{"shape": "mesh", "file": "cube.obj", "crease_deg": 200}]})").error() ==
          "scene.json: objects[0].crease_deg: must be in [0,180], got 200");
    CHECK(parse(R"({"objects": [{"shape": "mesh", "file": "gone.obj"}]})").error() ==
          "scene.json: objects[0].file: gone.obj not found in " + dir + "/ or " + modelLibraryDir());
    writeText("bad.obj", "v 0 0 0\nv 1 0 0\nf 1 2 3\n");
    CHECK(parse(R"({"objects": [{"shape": "cube"}, {"shape": "mesh", "file": "bad.obj"}]})").error() ==
          "scene.json: objects[1].file: " + dir + "/bad.obj:3: vertex index 3 out of range (the file has 2)");
    // --set reaches the new fields.
    Result<Scene> set = parseScene(R"({"objects": [{"shape": "mesh", "file": "cube.obj"}]})", "scene.json", dir,
                                   {"objects[0].segments=full"});
    REQUIRE(set);
    CHECK_FALSE(set->objects[0].autoSegments);
    // A missing MTL file is a warning, not an error.
    writeText("nomtl.obj", std::string("mtllib none.mtl\nusemtl x\n") + kCube);
    Result<Scene> warned = parse(R"({"objects": [{"shape": "mesh", "file": "nomtl.obj"}]})");
    REQUIRE(warned);
    REQUIRE(warned->warnings.size() == 2);
    CHECK(warned->warnings[0] == "objects[0].file: " + dir + "/nomtl.obj:1: material library none.mtl not found in " + dir + "/");
}

TEST_CASE("mesh: saving elsewhere keeps the model's path relative to the new scene file", "[model][scene]") {
    const std::string dir = test::outPath("models");
    writeText("cube.obj", kCube);
    Result<Scene> s = parseScene(R"({"objects": [{"shape": "mesh", "file": "cube.obj"}]})", "scene.json", dir);
    REQUIRE(s);
    const std::string sub = test::outPath("models/saved/deeper");
    std::filesystem::create_directories(sub);
    REQUIRE(saveScene(sub + "/scene.json", *s) == "");
    Result<Scene> reloaded = loadScene(sub + "/scene.json");
    REQUIRE(reloaded);
    CHECK(reloaded->objects[0].file == "../../cube.obj");
    CHECK(reloaded->objects[0].model == s->objects[0].model);
    CHECK(withModelsRelativeTo(*s, dir).objects[0].file == "cube.obj");
}

TEST_CASE("box projection: on a cube it is the cube's own coordinates", "[model][texcoord]") {
    // SPEC §4's cube faces: axis k, x' = (k+1) mod 3, y' = (k+2) mod 3.
    CHECK(boxTexcoord({1, 0.5f, -0.5f}, {1, 0, 0}) == glm::vec2(0.75f, 0.25f));
    CHECK(boxTexcoord({0.5f, -1, 0}, {0, -1, 0}) == glm::vec2(0.5f, 0.75f));
    CHECK(boxTexcoord({-0.5f, 0, 1}, {0.1f, 0.2f, 0.9f}) == glm::vec2(0.25f, 0.5f));
    Scene s = test::tinyScene(64, 48);
    s.camera.position = {2.5f, -3.5f, 2.8f};
    s.render.filter = Filter::Bilinear;
    Object cube;
    cube.shape = Shape::Cube;
    cube.segments = 2;
    cube.rotationDeg = {10, 20, 30};
    cube.texture.type = TextureType::Image;
    cube.texture.image = "checker.png";
    s.objects.push_back(cube);
    Renderer r;
    Framebuffer uvFrame, boxFrame;
    r.render(s, uvFrame);
    s.objects[0].texture.projection = Projection::Box;
    r.render(s, boxFrame);
    CHECK(r.takeMessages().empty());
    std::size_t differ = 0;
    for (std::size_t i = 0; i < uvFrame.color.size(); ++i) differ += uvFrame.color[i] != boxFrame.color[i];
    CHECK(differ == 0);
}

TEST_CASE("mesh: the reference caster hits the loaded triangles as the rasterizer covers them", "[model][reference]") {
    Scene s = test::tinyScene(48, 36);
    s.camera.position = {0.7f, -3.2f, 1.1f};
    s.render.msaa = 1;  // coverage of the pixel centre, as the caster's one ray
    s.objects.push_back(meshObject(twoMaterialSphere()));
    s.objects[0].autoSegments = false;
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    ReferenceCaster caster(s, viewOf(s));
    std::size_t hits = 0, disagree = 0, far = 0;
    for (int y = 0; y < 36; ++y)
        for (int x = 0; x < 48; ++x) {
            int object = -2;
            const glm::vec3 c = caster.castPixel(x, y, &object, nullptr);
            const bool raster = fb.objectId[fb.index(x, y)] >= 0;
            hits += object == 0;
            disagree += (object == 0) != raster;
            if (object == 0 && raster) {
                const std::array<int, 3> px = rgb(fb, x, y);
                for (int k = 0; k < 3; ++k) far += std::abs(px[std::size_t(k)] - int(std::lround(255 * glm::clamp(c[k], 0.0f, 1.0f)))) > 24;
            }
        }
    CHECK(hits > 200);
    CHECK(disagree <= 8);  // silhouette pixels whose centre lies within rounding of an edge
    CHECK(far <= hits / 20);
}
