// Models in the other formats (engine/src/model_assimp.cpp, issue 28 §2) and the scene made around
// a model opened directly (engine/src/model_scene.cpp, §1). The small models of tests/models/ are
// written by tests/models/make_models.py from known values, which are read back here.
#include "support.h"

#include <texview/model_import.h>
#include <texview/renderer.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace texview;

namespace {

std::string model(const std::string& name) { return test::sourcePath("tests/models/" + name); }

std::shared_ptr<const Model> load(const std::string& name) {
    Result<Model> m = loadModel(model(name));
    INFO(name << ": " << (m ? std::string("loaded") : m.error()));
    REQUIRE(m);
    return std::make_shared<const Model>(std::move(*m));
}

// A vertex of the model in file units (after the turn into z-up): object space undone.
glm::vec3 fileSpace(const Model& m, glm::vec3 p) { return m.centre + m.halfExtent * p; }

struct Bounds {
    glm::vec3 lo{1e30f}, hi{-1e30f};
};
Bounds boundsOf(const Model& m) {
    Bounds b;
    const Mesh full = m.fullMesh();
    for (const glm::vec3& p : full.positions) {
        b.lo = glm::min(b.lo, fileSpace(m, p));
        b.hi = glm::max(b.hi, fileSpace(m, p));
    }
    return b;
}

bool near(glm::vec3 a, glm::vec3 b, float eps = 1e-5f) { return glm::length(a - b) <= eps; }

// The index of the vertex of fullMesh() at file position p (there may be several: the first).
std::size_t vertexAt(const Model& m, glm::vec3 p) {
    const Mesh full = m.fullMesh();
    for (std::size_t i = 0; i < full.positions.size(); ++i)
        if (near(fileSpace(m, full.positions[i]), p)) return i;
    FAIL("no vertex at (" << p.x << ", " << p.y << ", " << p.z << ")");
    return 0;
}

std::string bytesOf(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string writeBytes(const std::string& name, const std::string& bytes) {
    const std::string path = test::outPath("models/" + name);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
}

std::string loadError(const std::string& name, const std::string& bytes) {
    Result<Model> m = loadModel(writeBytes(name, bytes));
    REQUIRE_FALSE(m);
    CHECK(m.error().find(name) != std::string::npos);   // names the file
    CHECK(m.error().find('\n') == std::string::npos);   // one line
    return m.error();
}

// A binary STL of a UV sphere of radius 1 with n steps around: 2 n (n/2 - 1) facets. insideOut:
// every facet's corners run clockwise seen from outside, against its stored (outward) normal.
std::string sphereStl(int n, bool insideOut = false) {
    std::vector<glm::vec3> tris;
    const int rows = n / 2;
    auto at = [&](int i, int j) {
        const float a = float(M_PI) * float(j) / float(rows), b = 2 * float(M_PI) * float(i) / float(n);
        return glm::vec3(std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a));
    };
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < n; ++i) {
            const glm::vec3 p00 = at(i, j), p10 = at(i + 1, j), p01 = at(i, j + 1), p11 = at(i + 1, j + 1);
            if (j != 0) tris.insert(tris.end(), {p00, p01, p10});
            if (j != rows - 1) tris.insert(tris.end(), {p10, p01, p11});
        }
    std::string out(80, ' ');
    const std::uint32_t count = std::uint32_t(tris.size() / 3);
    out.append(reinterpret_cast<const char*>(&count), 4);
    for (std::size_t t = 0; t < tris.size(); t += 3) {
        const glm::vec3 n3 = glm::normalize(glm::cross(tris[t + 1] - tris[t], tris[t + 2] - tris[t]));
        out.append(reinterpret_cast<const char*>(&n3), 12);
        if (insideOut) std::swap(tris[t + 1], tris[t + 2]);
        for (int k = 0; k < 3; ++k) out.append(reinterpret_cast<const char*>(&tris[t + std::size_t(k)]), 12);
        out.append(2, '\0');
    }
    return out;
}

}  // namespace

TEST_CASE("model import: the extensions the loaders take are models", "[model_import]") {
    for (const char* p : {"a.obj", "a.ply", "A.STL", "a.off", "a.gltf", "a.glb", "a.dae", "a.3ds", "a.FBX"}) CHECK(isModelPath(p));
    for (const char* p : {"a.json", "a.png", "a", "a.blend", "a.md5mesh"}) CHECK_FALSE(isModelPath(p));
}

TEST_CASE("model import: PLY brings positions, normals, uv and colours", "[model_import]") {
    const auto m = load("tetra_ascii.ply");
    CHECK(m->triangleCount() == 4);
    const Bounds b = boundsOf(*m);
    CHECK(near(b.lo, {0, 0, 0}));
    CHECK(near(b.hi, {2, 2, 2}));
    CHECK(m->hasUvs);
    CHECK(m->hasNormals);
    const std::size_t v = vertexAt(*m, {2, 0, 0});
    const Mesh full = m->fullMesh();
    CHECK(near(full.normals[v], {1, 0, 0}));
    // PLY's t runs up the image, like OBJ's v: texview's row-0-first v is 1 - t.
    CHECK(full.uvs[v].x == Approx(0.25f));
    CHECK(full.uvs[v].y == Approx(0.25f));
    REQUIRE(full.colors.size() == full.positions.size());
    CHECK(near(full.colors[v], {1, 0, 0}));
    CHECK(near(full.colors[vertexAt(*m, {0, 0, 2})], {0, 0, 1}));
    // Every level carries them: the simplified ones reuse the file's vertices.
    for (const ModelLevel& level : m->levels)
        for (const ModelPart& part : level.parts) CHECK(part.mesh.colors.size() == part.mesh.positions.size());
    // Vertex colours are the colour as authored: the material under them is white.
    REQUIRE(m->materials.size() == 1);
    CHECK(m->materials[0].defined);
    CHECK(near(m->materials[0].kd, {1, 1, 1}));
}

TEST_CASE("model import: STL binary and ASCII, OFF", "[model_import]") {
    const auto box = load("box_binary.stl");
    CHECK(box->triangleCount() == 12);
    CHECK(near(boundsOf(*box).lo, {0, 0, 0}));
    CHECK(near(boundsOf(*box).hi, {2, 4, 6}));
    const Mesh boxFull = box->fullMesh();
    CHECK(boxFull.colors.empty());  // none in the file
    CHECK(near(box->materials[0].kd, {0.8f, 0.8f, 0.8f}));  // no colour given: a neutral light grey
    // STL repeats each corner per facet; shared corners are joined, so the flat faces keep
    // their facet normals: a corner at (2,4,6) has one vertex per face, each of unit +x, +y, +z.
    int axes = 0;
    for (std::size_t i = 0; i < boxFull.positions.size(); ++i)
        if (near(fileSpace(*box, boxFull.positions[i]), {2, 4, 6})) {
            const glm::vec3 n = boxFull.normals[i];
            axes += near(n, {1, 0, 0}) + near(n, {0, 1, 0}) + near(n, {0, 0, 1});
        }
    CHECK(axes == 3);

    const auto square = load("square_ascii.stl");
    CHECK(square->triangleCount() == 2);
    CHECK(near(boundsOf(*square).hi, {1, 1, 0}));

    const auto off = load("quad_tri.off");
    CHECK(off->triangleCount() == 3);  // the quad is two
    CHECK(near(boundsOf(*off).lo, {0, 0, 0}));
    CHECK(near(boundsOf(*off).hi, {3, 1, 0}));
}

TEST_CASE("model import: glTF and GLB, y-up turned z-up, with their embedded texture", "[model_import]") {
    for (const char* name : {"triangle.gltf", "triangle.glb"}) {
        INFO(name);
        const auto m = load(name);
        CHECK(m->triangleCount() == 1);
        // The file's (0,1,0), its top, is the scene's (0,0,1); its +z normal faces -y.
        const std::size_t top = vertexAt(*m, {0, 0, 1});
        const Mesh full = m->fullMesh();
        CHECK(near(boundsOf(*m).lo, {0, 0, 0}));
        CHECK(near(boundsOf(*m).hi, {1, 0, 1}));
        CHECK(near(full.normals[top], {0, -1, 0}));
        // glTF's uv is texview's: v = 0 is the image's first row in both.
        CHECK(near(glm::vec3(full.uvs[top], 0), {0, 1, 0}));
        CHECK(near(glm::vec3(full.uvs[vertexAt(*m, {1, 0, 0})], 0), {1, 0, 0}));
        REQUIRE(full.colors.size() == full.positions.size());
        CHECK(near(full.colors[top], {0, 0, 1}));
        CHECK(near(full.colors[vertexAt(*m, {0, 0, 0})], {1, 0, 0}));
        REQUIRE(m->materials.size() == 1);
        const ModelMaterial& mat = m->materials[0];
        CHECK(near(mat.kd, {1, 0.5f, 0.25f}));
        CHECK(mat.ks.x > 0);  // roughness 0.5: a highlight
        // The embedded PNG: decoded from memory and found by the texture library under its name.
        REQUIRE_FALSE(mat.mapKdPath.empty());
        CHECK(mat.mapKdPath.find("[embedded texture 0]") != std::string::npos);
        const std::shared_ptr<const Image> image = TextureLibrary::embedded(mat.mapKdPath);
        REQUIRE(image);
        CHECK(image->width == 2);
        CHECK(image->texel(0, 0)[0] == 255);  // red, row 0 first
        CHECK(image->texel(0, 1)[2] == 255);  // blue below it
        CHECK(TextureLibrary::resolve(mat.mapKdPath, "") == mat.mapKdPath);
        TextureLibrary library;
        const Texture& t = library.get(mat.mapKdPath, "");
        CHECK(library.takeMessages().empty());
        CHECK(t.width() == 2);
        CHECK(t.texel(0, 1, 1).b == Approx(1.0f));
    }
}

TEST_CASE("model import: Collada's and FBX's up axis, 3DS's z-up", "[model_import]") {
    // triangle_zup.dae says Z_UP: its (0,0,1) stays the top.
    const auto dae = load("triangle_zup.dae");
    CHECK(dae->triangleCount() == 1);
    vertexAt(*dae, {0, 0, 1});
    CHECK(near(boundsOf(*dae).hi, {1, 0, 1}));
    CHECK(near(dae->materials[0].kd, {0.2f, 0.4f, 0.6f}));
    // triangle_yup.fbx says UpAxis 1: its (0,1,0) is turned to the top.
    const auto fbx = load("triangle_yup.fbx");
    CHECK(fbx->triangleCount() == 1);
    vertexAt(*fbx, {0, 0, 1});
    CHECK(near(boundsOf(*fbx).hi, {1, 0, 1}));
    CHECK(near(fbx->materials[0].kd, {1, 0, 0}));
    // 3DS is z-up as 3ds Max writes it.
    const auto tds = load("triangle.3ds");
    CHECK(tds->triangleCount() == 1);
    vertexAt(*tds, {0, 0, 1});
    CHECK(near(boundsOf(*tds).hi, {1, 0, 1}));
}

TEST_CASE("model import: a larger model gets the OBJ path's levels", "[model_import]") {
    const std::string path = writeBytes("sphere.stl", sphereStl(128));
    Result<Model> m = loadModel(path);
    REQUIRE(m);
    CHECK(m->triangleCount() == std::size_t(2 * 128 * 63));
    CHECK(m->levels.size() > 3);
    CHECK(m->levels[1].triangles < m->levels[0].triangles);
    CHECK(m->halfExtent == Approx(1.0f).epsilon(1e-3));
}

TEST_CASE("model import: broken and hostile files get one line naming the file", "[model_import]") {
    CHECK(loadError("empty.ply", "").find("empty file") != std::string::npos);
    // An OBJ renamed .ply is refused by the PLY signature, before assimp.
    CHECK(loadError("obj_text.ply", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").find("not a PLY file") != std::string::npos);
    // Counts the file cannot hold.
    CHECK(loadError("huge_count.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000\nproperty float x\n"
                                      "property float y\nproperty float z\nend_header\n")
              .find("more than the file's") != std::string::npos);
    CHECK(loadError("huge_count.off", "OFF\n3 99999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n").find("more than") != std::string::npos);
    // Faces without their count: assimp 5.2's own internal check fails, which is an error here, not an abort.
    CHECK(loadError("no_counts.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                                     "0 0 0\n1 0 0\n0 1 0\n0 1 2\n")
              .find("no_counts.ply") != std::string::npos);
    std::string stl = bytesOf(model("box_binary.stl"));
    CHECK(loadError("truncated.stl", stl.substr(0, stl.size() - 10)).find("should be 684 bytes") != std::string::npos);
    CHECK(loadError("nan.stl", [&] {
              std::string s = stl;
              const float nan = std::nanf("");
              std::memcpy(&s[84 + 12], &nan, 4);
              return s;
          }()).find("not finite") != std::string::npos);
    // glTF: an accessor past its buffer view, an index past its array, a cycle, glTF 1.
    const std::string gltf = bytesOf(model("triangle.gltf"));
    auto edited = [&](const std::string& from, const std::string& to) {
        std::string s = gltf;
        const std::size_t at = s.find(from);
        REQUIRE(at != std::string::npos);
        return s.replace(at, from.size(), to);
    };
    CHECK(loadError("past_view.gltf", edited("\"count\": 3,\n   \"type\": \"VEC3\",\n   \"min\"", "\"count\": 300,\n   \"type\": \"VEC3\",\n   \"min\""))
              .find("accessors[0]: 300 elements from byte 0 run past the end of its 36-byte buffer view") != std::string::npos);
    CHECK(loadError("bad_index.gltf", edited("\"POSITION\": 0", "\"POSITION\": 9")).find("POSITION") != std::string::npos);
    CHECK(loadError("cycle.gltf", edited("\"nodes\": [\n  {\n   \"mesh\": 0\n  }", "\"nodes\": [\n  {\n   \"mesh\": 0, \"children\": [0]\n  }"))
              .find("nodes[0].children") != std::string::npos);
    CHECK(loadError("v1.gltf", edited("\"version\": \"2.0\"", "\"version\": \"1.0\"")).find("glTF 2.0 only") != std::string::npos);
    CHECK(loadError("offset_wrap.gltf", edited("\"byteOffset\": 36", "\"byteOffset\": 18446744073709551600")).find("bufferViews[1].byteOffset") != std::string::npos);
    // Collada: a data array without its count (assimp 5.2 dereferenced null; found by fuzz_assimp).
    std::string dae = bytesOf(model("triangle_zup.dae"));
    dae.replace(dae.find(" count=\"9\""), 10, " compocount=\"9\"");
    CHECK(loadError("nocount.dae", dae).find("Collada float_array without a count") != std::string::npos);
    std::string glb = bytesOf(model("triangle.glb"));
    CHECK(loadError("short.glb", glb.substr(0, glb.size() - 4)).find("GLB header says") != std::string::npos);
    // A FIFO is refused before anything opens it (opening would block).
    const std::string fifo = test::outPath("models/pipe.glb");
    std::filesystem::create_directories(std::filesystem::path(fifo).parent_path());
    ::unlink(fifo.c_str());
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    Result<Model> piped = loadModel(fifo);
    REQUIRE_FALSE(piped);
    CHECK(piped.error().find("pipe.glb") != std::string::npos);
    ::unlink(fifo.c_str());
    // In memory (the fuzz target's way) a .gltf's external buffer is not read.
    Result<Model> external = parseModelBytes(edited("\"uri\": \"data:application/octet-stream;base64,", "\"uri\": \"/etc/passwd#"), ".gltf", "mem.gltf");
    CHECK_FALSE(external);
}

TEST_CASE("model import: a model opened directly is framed, centred and lit", "[model_import][render]") {
    // The ground made blue, so that the model's own grey pixels are told apart from it.
    Result<Scene> s = sceneAroundModel(model("box_binary.stl"),
                                       {"render.width=160", "render.height=90", "objects[0].material.color=[0,0,1]"});
    REQUIRE(s);
    REQUIRE(s->objects.size() == 2);
    CHECK(s->objects[1].shape == Shape::Mesh);
    CHECK(s->camera.target == glm::vec3(1, 2, 3));  // the box's centre
    Renderer r;
    Framebuffer fb;
    r.render(*s, fb);
    CHECK(r.takeMessages().empty());
    double sx = 0, sy = 0, n = 0;
    int lo = 255, hi = 0, ground = 0;
    int minX = fb.width, maxX = -1, minY = fb.height, maxY = -1;
    for (int y = 0; y < fb.height; ++y)
        for (int x = 0; x < fb.width; ++x) {
            const std::int32_t id = fb.objectId[fb.index(x, y)];
            ground += id == 0;
            if (id != 1) continue;
            sx += x + 0.5, sy += y + 0.5, n += 1;
            minX = std::min(minX, x), maxX = std::max(maxX, x), minY = std::min(minY, y), maxY = std::max(maxY, y);
            lo = std::min(lo, int(fb.pixel(x, y).r)), hi = std::max(hi, int(fb.pixel(x, y).r));
        }
    REQUIRE(n > 0);
    // In frame: not cut by any edge; centred within a tenth of the frame; a good share of it.
    CHECK(minX > 0);
    CHECK(minY > 0);
    CHECK(maxX < fb.width - 1);
    CHECK(maxY < fb.height - 1);
    CHECK(std::fabs(sx / n - fb.width / 2.0) < fb.width * 0.1);
    CHECK(std::fabs(sy / n - fb.height / 2.0) < fb.height * 0.1);
    CHECK(n > 0.08 * fb.width * fb.height);
    CHECK(ground > 0);
    // Lit: the faces it shows differ in brightness, and the brightest is well above ambient
    // alone (0.2 of the 0.8 grey: 41).
    CHECK(hi > 120);
    CHECK(hi - lo > 30);
    // The corner is background.
    CHECK(fb.objectId[fb.index(0, 0)] == -1);
}

TEST_CASE("model import: neither a scene nor a model says so", "[model_import]") {
    const std::string path = writeBytes("mystery.bin", "\x7f" "ELF binary bytes");
    Result<Scene> s = openSceneOrModel(path);
    REQUIRE_FALSE(s);
    CHECK(s.error().find("mystery.bin: neither a scene file") != std::string::npos);
    CHECK(s.error().find(".ply") != std::string::npos);
    // A JSON file keeps the scene reader's own message.
    const std::string json = writeBytes("bad.json", "{\"camera\": 3}");
    Result<Scene> j = openSceneOrModel(json);
    REQUIRE_FALSE(j);
    CHECK(j.error().find("neither") == std::string::npos);
    CHECK(j.error().find("camera") != std::string::npos);
}

TEST_CASE("model import: an STL whose facets run against their stored normals is turned around", "[model_import]") {
    // Each facet of the file's sphere faces outward, wound as written; `turned` counts the facets
    // of the loaded model that face inward (their corners against the outward direction).
    const auto inward = [](const Model& m) {
        std::size_t n = 0;
        const Mesh f = m.fullMesh();
        for (std::size_t t = 0; t < f.indices.size(); t += 3) {
            const glm::vec3 a = f.positions[f.indices[t]], b = f.positions[f.indices[t + 1]], c = f.positions[f.indices[t + 2]];
            n += glm::dot(glm::cross(b - a, c - a), a + b + c) < 0;
        }
        return n;
    };
    const auto warned = [](const Model& m) {
        for (const std::string& w : m.warnings)
            if (w.find("run against their stored normals") != std::string::npos) return true;
        return false;
    };
    Result<Model> right = loadModel(writeBytes("sphere_out.stl", sphereStl(16)));
    REQUIRE(right);
    CHECK(inward(*right) == 0);
    CHECK_FALSE(warned(*right));
    Result<Model> wrong = loadModel(writeBytes("sphere_in.stl", sphereStl(16, true)));
    REQUIRE(wrong);
    CHECK(wrong->triangleCount() == right->triangleCount());
    CHECK(inward(*wrong) == 0);  // drawn outward, lit, not a black silhouette
    CHECK(warned(*wrong));
}

TEST_CASE("model import: a model opened directly stands on its ground with the up axis --set gives it", "[model_import]") {
    // File y in [0, 1], z in [5, 9]: read y-up (an OBJ's default) its lowest scene z is 0; read
    // z-up through --set, 5. The ground sits a hair under the model's lowest point either way.
    const std::string path = writeBytes("zup.obj", "v 0 0 5\nv 1 0 5\nv 0 1 5\nv 0 0 9\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
    Result<Scene> asY = sceneAroundModel(path);
    REQUIRE(asY);
    REQUIRE(asY->objects.size() == 2);
    CHECK(asY->objects[1].up == 'y');
    CHECK(asY->objects[0].position.z == Approx(0).margin(0.05));
    Result<Scene> asZ = sceneAroundModel(path, {"objects[1].up=\"z\""});
    REQUIRE(asZ);
    CHECK(asZ->objects[1].up == 'z');
    CHECK(asZ->objects[0].position.z == Approx(5).margin(0.05));
    CHECK(asZ->camera.target.z == Approx(7).margin(0.05));  // framed on the bounds' centre
}
