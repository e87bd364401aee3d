// Scene files (SPEC §5): defaults, errors with their paths, --set overrides, saving, and the
// study layout of SPEC §7.
#include <texview/scene.h>
#include <texview/study.h>

#include "support.h"

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace texview;
namespace fs = std::filesystem;

namespace {

Result<Scene> parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
    return parseScene(text, "scene.json", "dir", overrides);
}

// The error of a text that must fail to load.
std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
    const Result<Scene> r = parse(text, overrides);
    REQUIRE_FALSE(r.ok());
    return r.error();
}

std::string readText(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void writeText(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

// A fresh empty folder under the test output folder.
std::string scratchDir(const std::string& name) {
    const std::string dir = test::outPath("scene_test_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

bool sameTexture(const TextureDesc& a, const TextureDesc& b) {
    const ProceduralParams &p = a.procedural, &q = b.procedural;
    return a.type == b.type && a.image == b.image && a.projection == b.projection && a.scale == b.scale &&
           a.offset == b.offset && p.function == q.function && p.color0 == q.color0 && p.color1 == q.color1 &&
           p.frequency == q.frequency && p.turbulence == q.turbulence && p.octaves == q.octaves &&
           p.rings == q.rings && p.radius == q.radius;
}

bool sameObject(const Object& a, const Object& b) {
    const Material &m = a.material, &n = b.material;
    return a.name == b.name && a.shape == b.shape && a.segments == b.segments &&
           a.autoSegments == b.autoSegments && a.position == b.position && a.rotationDeg == b.rotationDeg &&
           a.scale == b.scale && m.color == n.color && m.ka == n.ka && m.kd == n.kd && m.ks == n.ks &&
           m.shininess == n.shininess && sameTexture(a.texture, b.texture) && a.bump.mode == b.bump.mode &&
           a.bump.amplitude == b.bump.amplitude && a.bump.frequency == b.bump.frequency &&
           a.bump.seed == b.bump.seed;
}

bool sameScene(const Scene& a, const Scene& b) {
    const Camera &c = a.camera, &d = b.camera;
    const Light &l = a.light, &k = b.light;
    const RenderSettings &r = a.render, &s = b.render;
    if (!(c.position == d.position && c.target == d.target && c.up == d.up && c.fovYDeg == d.fovYDeg &&
          c.near == d.near && c.far == d.far))
        return false;
    if (!(l.position == k.position && l.color == k.color && l.intensity == k.intensity && l.ambient == k.ambient))
        return false;
    if (!(r.width == s.width && r.height == s.height && r.shading == s.shading && r.texcoords == s.texcoords &&
          r.span == s.span && r.filter == s.filter && r.textures == s.textures && r.background == s.background &&
          r.threads == s.threads && r.debug == s.debug))
        return false;
    if (a.objects.size() != b.objects.size()) return false;
    for (std::size_t i = 0; i < a.objects.size(); ++i)
        if (!sameObject(a.objects[i], b.objects[i])) return false;
    return true;
}

void requireVec(glm::vec3 v, float x, float y, float z) {
    REQUIRE(v.x == Approx(x));
    REQUIRE(v.y == Approx(y));
    REQUIRE(v.z == Approx(z));
}

}  // namespace

TEST_CASE("an empty document is a valid scene with every default", "[scene]") {
    const Result<Scene> r = parse("{}");
    REQUIRE(r.ok());
    const Scene& s = *r;
    requireVec(s.camera.position, 0, -30, 12);
    requireVec(s.camera.target, 0, 0, 0);
    requireVec(s.camera.up, 0, 0, 1);
    REQUIRE(s.camera.fovYDeg == 60);
    REQUIRE(s.camera.near == 0.1f);
    REQUIRE(s.camera.far == 200);
    requireVec(s.light.position, 10, -20, 30);
    requireVec(s.light.color, 1, 1, 1);
    REQUIRE(s.light.intensity == 1);
    requireVec(s.light.ambient, 0.1f, 0.1f, 0.1f);
    REQUIRE(s.render.width == 1280);
    REQUIRE(s.render.height == 720);
    REQUIRE(s.render.shading == Shading::Gouraud);
    REQUIRE(s.render.texcoords == TexCoordMode::Perspective);
    REQUIRE(s.render.span == 16);
    REQUIRE(s.render.filter == Filter::Bilinear);
    REQUIRE(s.render.textures);
    requireVec(s.render.background, 0, 0, 0);
    REQUIRE(s.render.threads == 0);
    REQUIRE(s.render.debug == DebugView::None);
    REQUIRE(s.objects.empty());
    REQUIRE(s.sourceDir == "dir");
}

TEST_CASE("a minimal object takes every default", "[scene]") {
    const Result<Scene> r = parse(R"({"objects": [{"shape": "sphere"}]})");
    REQUIRE(r.ok());
    REQUIRE(r->objects.size() == 1);
    const Object& o = r->objects[0];
    REQUIRE(o.name.empty());
    REQUIRE(o.shape == Shape::Sphere);
    REQUIRE(o.segments == 32);
    REQUIRE_FALSE(o.autoSegments);
    requireVec(o.position, 0, 0, 0);
    requireVec(o.rotationDeg, 0, 0, 0);
    requireVec(o.scale, 1, 1, 1);
    requireVec(o.material.color, 0.8f, 0.3f, 0.3f);
    REQUIRE(o.material.ka == 1);
    REQUIRE(o.material.kd == 0.8f);
    REQUIRE(o.material.ks == 0.5f);
    REQUIRE(o.material.shininess == 32);
    REQUIRE(o.texture.type == TextureType::None);
    REQUIRE(o.bump.amplitude == 0);
    REQUIRE(o.bump.frequency == 8);
    REQUIRE(o.bump.mode == BumpMode::Noise);
    REQUIRE(o.bump.seed == 1);
}

TEST_CASE("texture defaults and inferred type", "[scene]") {
    const Result<Scene> r = parse(R"({"objects": [
        {"shape": "cube", "texture": {"type": "image", "image": "bricks.png"}},
        {"shape": "cube", "texture": {"image": "wood.png", "projection": "planar"}},
        {"shape": "cube", "texture": {"function": "dots", "radius": 0.25}},
        {"shape": "cube", "texture": {"type": "procedural", "function": "marble"}},
        {"shape": "plane", "segments": "auto", "bump": {"amplitude": 0.2, "mode": "vertex-random", "seed": 7}}
    ]})");
    REQUIRE(r.ok());
    const TextureDesc& t0 = r->objects[0].texture;
    REQUIRE(t0.type == TextureType::Image);
    REQUIRE(t0.image == "bricks.png");
    REQUIRE(t0.projection == Projection::Uv);
    REQUIRE(t0.scale == glm::vec2(1, 1));
    REQUIRE(t0.offset == glm::vec2(0, 0));
    REQUIRE(r->objects[1].texture.type == TextureType::Image);
    REQUIRE(r->objects[1].texture.projection == Projection::Planar);
    const TextureDesc& t2 = r->objects[2].texture;
    REQUIRE(t2.type == TextureType::Procedural);
    REQUIRE(t2.procedural.function == ProceduralFunction::Dots);
    REQUIRE(t2.procedural.radius == 0.25f);
    REQUIRE(t2.procedural.octaves == 4);
    REQUIRE(t2.procedural.frequency == 4);
    const TextureDesc& t3 = r->objects[3].texture;
    REQUIRE(t3.procedural.function == ProceduralFunction::Marble);
    requireVec(t3.procedural.color0, 0.95f, 0.95f, 0.95f);
    requireVec(t3.procedural.color1, 0.15f, 0.15f, 0.15f);
    REQUIRE(t3.procedural.turbulence == 1);
    REQUIRE(t3.procedural.rings == 8);
    const Object& o4 = r->objects[4];
    REQUIRE(o4.autoSegments);
    REQUIRE(o4.bump.amplitude == 0.2f);
    REQUIRE(o4.bump.mode == BumpMode::VertexRandom);
    REQUIRE(o4.bump.seed == 7);
}

TEST_CASE("malformed JSON reports line and column", "[scene]") {
    const std::string e = errorOf("{\n  \"camera\": {\n    \"fov_y_deg\": 60,\n  }\n}");
    // The parser stops at the '}' after the trailing comma: line 4, column 3.
    REQUIRE(e.rfind("scene.json: line 4, column 3: ", 0) == 0);
    REQUIRE(e.find("expected string literal") != std::string::npos);
    REQUIRE(e.find('\n') == std::string::npos);
    REQUIRE(e.find("json.exception") == std::string::npos);

    REQUIRE(errorOf("").rfind("scene.json: line 1, column 1: ", 0) == 0);
    REQUIRE(errorOf("{\"a\": tru}").rfind("scene.json: line 1, column ", 0) == 0);
}

TEST_CASE("wrong types name the field and the type", "[scene]") {
    REQUIRE(errorOf(R"({"camera": {"fov_y_deg": "wide"}})") ==
            "scene.json: camera.fov_y_deg: must be a number, got string");
    REQUIRE(errorOf("[]") == "scene.json: must be an object, got array");
    REQUIRE(errorOf(R"({"render": 3})") == "scene.json: render: must be an object, got number");
    REQUIRE(errorOf(R"({"render": {"textures": 1}})") == "scene.json: render.textures: must be a boolean, got number");
    REQUIRE(errorOf(R"({"render": {"width": 640.5}})") == "scene.json: render.width: must be an integer, got 640.5");
    REQUIRE(errorOf(R"({"objects": {}})") == "scene.json: objects: must be an array, got object");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "position": [1, 2]}]})") ==
            "scene.json: objects[0].position: must be an array of 3 numbers, got 2 elements");
    REQUIRE(errorOf(R"({"camera": {"up": "z"}})") == "scene.json: camera.up: must be an array of 3 numbers, got string");
    REQUIRE(errorOf(R"({"light": {"position": [1, "2", 3]}})") ==
            "scene.json: light.position: must be an array of 3 numbers, element 1 is string");
    REQUIRE(errorOf(R"({"render": {"shading": "phong2"}})") ==
            "scene.json: render.shading: must be one of flat, gouraud, phong, got \"phong2\"");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cone"}]})") ==
            "scene.json: objects[0].shape: must be one of cube, sphere, cylinder, plane, got \"cone\"");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "segments": "many"}]})") ==
            "scene.json: objects[0].segments: must be an integer or \"auto\", got \"many\"");
}

TEST_CASE("unknown keys are errors at top level and nested", "[scene]") {
    REQUIRE(errorOf(R"({"camra": {}})") == "scene.json: camra: unknown key");
    REQUIRE(errorOf(R"({"render": {"shadows": true}})") == "scene.json: render.shadows: unknown key");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube"}, {"shape": "cube", "material": {"kdd": 0.5}}]})") ==
            "scene.json: objects[1].material.kdd: unknown key");
    // Procedural parameters belong to procedural textures only.
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"image": "a.png", "octaves": 3}}]})") ==
            "scene.json: objects[0].texture.octaves: unknown key");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "bump": {"amplitude": 1, "scale": 2}}]})") ==
            "scene.json: objects[0].bump.scale: unknown key");
}

TEST_CASE("values out of range are errors with the value", "[scene]") {
    const std::string cubes = R"({"objects": [{"shape": "cube"}, {"shape": "cube"}, {"shape": "cube"}, )";
    REQUIRE(errorOf(cubes + R"({"shape": "cube", "material": {"kd": 1.7}}]})") ==
            "scene.json: objects[3].material.kd: must be in [0,1], got 1.7");
    REQUIRE(errorOf(R"({"camera": {"near": 10, "far": 5}})") ==
            "scene.json: camera.near: must be less than far (5), got 10");
    REQUIRE(errorOf(R"({"camera": {"near": 5, "far": 5}})") ==
            "scene.json: camera.near: must be less than far (5), got 5");
    REQUIRE(errorOf(R"({"camera": {"near": 0}})") == "scene.json: camera.near: must be > 0, got 0");
    REQUIRE(errorOf(R"({"camera": {"fov_y_deg": 180}})") == "scene.json: camera.fov_y_deg: must be in (0,180), got 180");
    REQUIRE(errorOf(R"({"objects": [{"shape": "sphere", "segments": 2}]})") ==
            "scene.json: objects[0].segments: must be in [3,4096] for a sphere, got 2");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "segments": 0}]})") ==
            "scene.json: objects[0].segments: must be in [1,4096] for a cube, got 0");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cylinder", "segments": 4097}]})") ==
            "scene.json: objects[0].segments: must be in [3,4096] for a cylinder, got 4097");
    REQUIRE(parse(R"({"objects": [{"shape": "cube", "segments": 1}]})").ok());
    REQUIRE(errorOf(R"({"render": {"width": 0}})") == "scene.json: render.width: must be an integer in [1,16384], got 0");
    REQUIRE(errorOf(R"({"render": {"height": 16385}})") ==
            "scene.json: render.height: must be an integer in [1,16384], got 16385");
    REQUIRE(errorOf(R"({"render": {"span": 0}})") == "scene.json: render.span: must be an integer >= 1, got 0");
    REQUIRE(errorOf(R"({"render": {"threads": -1}})") == "scene.json: render.threads: must be an integer >= 0, got -1");
    REQUIRE(errorOf(R"({"render": {"background": [0, 1.5, 0]}})") ==
            "scene.json: render.background[1]: must be in [0,1], got 1.5");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "scale": [1, 0, 1]}]})") ==
            "scene.json: objects[0].scale[1]: must be non-zero, got 0");
    REQUIRE(errorOf(R"({"light": {"intensity": -0.5}})") == "scene.json: light.intensity: must be >= 0, got -0.5");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "material": {"shininess": -1}}]})") ==
            "scene.json: objects[0].material.shininess: must be >= 0, got -1");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"function": "dots", "radius": 1}}]})") ==
            "scene.json: objects[0].texture.radius: must be in (0,1), got 1");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"function": "noise", "octaves": 13}}]})") ==
            "scene.json: objects[0].texture.octaves: must be an integer in [1,12], got 13");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "bump": {"frequency": 0}}]})") ==
            "scene.json: objects[0].bump.frequency: must be > 0, got 0");
    REQUIRE(errorOf(R"({"camera": {"position": [0, 0, 10], "target": [0, 0, 0]}})").rfind(
                "scene.json: camera.up: must not be zero or parallel", 0) == 0);
    REQUIRE(errorOf(R"({"camera": {"position": [1, 2, 3], "target": [1, 2, 3]}})") ==
            "scene.json: camera.target: must differ from camera.position");
}

TEST_CASE("required fields", "[scene]") {
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube"}, {"position": [0, 0, 1]}]})").rfind(
                "scene.json: objects[1].shape: required", 0) == 0);
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"type": "image"}}]})") ==
            "scene.json: objects[0].texture.image: required for \"type\": \"image\"");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"type": "procedural"}}]})") ==
            "scene.json: objects[0].texture.function: required for \"type\": \"procedural\"");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"projection": "planar"}}]})").rfind(
                "scene.json: objects[0].texture.type: required", 0) == 0);
}

TEST_CASE("overrides (the --set of SPEC 6) apply before validation", "[scene]") {
    const std::string base = R"({"objects": [{"shape": "cube"}, {"shape": "sphere"}]})";

    SECTION("a bare word is a string") {
        const Result<Scene> r = parse(base, {"render.shading=phong"});
        REQUIRE(r.ok());
        REQUIRE(r->render.shading == Shading::Phong);
    }
    SECTION("numbers, arrays and object paths") {
        const Result<Scene> r = parse(base, {"camera.fov_y_deg=45", "camera.position=[1,-20,5]",
                                             "objects[1].material.kd=0.25", "objects[0].segments=auto",
                                             "render.textures=false"});
        REQUIRE(r.ok());
        REQUIRE(r->camera.fovYDeg == 45);
        requireVec(r->camera.position, 1, -20, 5);
        REQUIRE(r->objects[1].material.kd == 0.25f);
        REQUIRE(r->objects[0].material.kd == 0.8f);
        REQUIRE(r->objects[0].autoSegments);
        REQUIRE_FALSE(r->render.textures);
    }
    SECTION("later overrides win and whole objects can be replaced") {
        const Result<Scene> r =
            parse("{}", {"render.width=100", "render.width=200", R"(objects=[{"shape":"plane"}])"});
        REQUIRE(r.ok());
        REQUIRE(r->render.width == 200);
        REQUIRE(r->objects.size() == 1);
        REQUIRE(r->objects[0].shape == Shape::Plane);
    }
    SECTION("overridden values are validated with their path") {
        REQUIRE(errorOf(base, {"objects[1].material.kd=1.7"}) ==
                "scene.json: objects[1].material.kd: must be in [0,1], got 1.7");
        REQUIRE(errorOf(base, {"render.shading=phong2"}) ==
                "scene.json: render.shading: must be one of flat, gouraud, phong, got \"phong2\"");
        REQUIRE(errorOf(base, {"render.shadingg=phong"}) == "scene.json: render.shadingg: unknown key");
    }
    SECTION("an index past the end is an error") {
        REQUIRE(errorOf(base, {"objects[2].shape=cube"}) ==
                "--set objects[2].shape=cube: objects[2]: index past the end (objects has 2)");
        REQUIRE(errorOf("{}", {"objects[0].shape=cube"}).rfind("--set objects[0].shape=cube: ", 0) == 0);
    }
    SECTION("malformed overrides") {
        REQUIRE(errorOf(base, {"render.shading"}) == "--set render.shading: expected PATH=VALUE");
        REQUIRE(errorOf(base, {"=phong"}) == "--set =phong: expected PATH=VALUE");
        REQUIRE(errorOf(base, {"objects[x].kd=1"}) == "--set objects[x].kd=1: expected PATH=VALUE");
        REQUIRE(errorOf(base, {"render..width=1"}) == "--set render..width=1: expected PATH=VALUE");
        REQUIRE(errorOf(base, {"objects[0].shape.x=1"}) ==
                "--set objects[0].shape.x=1: objects[0].shape is not an object");
        REQUIRE(errorOf(base, {"objects.x=1"}) == "--set objects.x=1: objects is not an object");
        REQUIRE(errorOf(base, {"camera[0]=1"}) == "--set camera[0]=1: camera is not an array");
    }
}

TEST_CASE("saving writes every field and reloads to an equal scene", "[scene]") {
    Scene s;
    s.camera.position = {1.5f, -12.25f, 4};
    s.camera.fovYDeg = 47.3f;
    s.camera.near = 0.05f;
    s.camera.far = 123.4f;
    s.light.color = {1, 0.9f, 0.8f};
    s.light.intensity = 1.3f;
    s.light.ambient = {0.2f, 0.2f, 0.25f};
    s.render.width = 320;
    s.render.height = 200;
    s.render.shading = Shading::Phong;
    s.render.texcoords = TexCoordMode::Subdivided;
    s.render.span = 8;
    s.render.filter = Filter::Trilinear;
    s.render.textures = false;
    s.render.background = {0.1f, 0.2f, 0.3f};
    s.render.threads = 3;
    s.render.debug = DebugView::Overdraw;
    Object a;
    a.name = "ball";
    a.shape = Shape::Sphere;
    a.segments = 48;
    a.position = {1, 2, 3};
    a.rotationDeg = {10, 20, 30};
    a.scale = {1, -2, 0.5f};
    a.material = {{0.1f, 0.7f, 0.33f}, 0.9f, 0.6f, 0.25f, 12.5f};
    a.texture.type = TextureType::Image;
    a.texture.image = "textures/bricks.png";
    a.texture.projection = Projection::Spherical;
    a.texture.scale = {2, 3};
    a.texture.offset = {0.1f, -0.5f};
    a.bump = {BumpMode::VertexRandom, 0.05f, 12, 42};
    Object b;
    b.shape = Shape::Cube;
    b.autoSegments = true;
    b.texture.type = TextureType::Procedural;
    b.texture.procedural = {ProceduralFunction::Wood, {0.6f, 0.4f, 0.2f}, {0.3f, 0.2f, 0.1f}, 2.5f, 0.7f, 6, 11, 0.4f};
    Object c;
    c.shape = Shape::Plane;
    c.segments = 1;
    s.objects = {a, b, c};

    const std::string text = sceneToJson(s);
    REQUIRE(text.find("0.1,") != std::string::npos);  // floats print as written, not 0.100000001
    REQUIRE(text.find("00000") == std::string::npos);
    REQUIRE(text.find("\"segments\": \"auto\"") != std::string::npos);
    REQUIRE(text.find("\"position\": [1.5, -12.25, 4]") != std::string::npos);

    const Result<Scene> back = parseScene(text, "saved.json", "");
    REQUIRE(back.ok());
    REQUIRE(sameScene(*back, s));
    // Writing the reloaded scene gives the same bytes.
    REQUIRE(sceneToJson(*back) == text);

    SECTION("through a file") {
        const std::string dir = scratchDir("roundtrip");
        const std::string path = dir + "/scene.json";
        REQUIRE(saveScene(path, s) == "");
        const Result<Scene> loaded = loadScene(path);
        REQUIRE(loaded.ok());
        REQUIRE(sameScene(*loaded, s));
        REQUIRE(loaded->sourceDir == dir);
        REQUIRE_FALSE(fs::exists(path + ".tmp"));
    }
}

TEST_CASE("the default scene and the study scenes round-trip", "[scene]") {
    const Scene empty;
    const Result<Scene> e = parseScene(sceneToJson(empty), "x", "");
    REQUIRE(e.ok());
    REQUIRE(sameScene(*e, empty));
    for (bool textured : {false, true}) {
        const Scene s = makeStudyScene(Shape::Cylinder, 10, textured);
        const Result<Scene> r = parseScene(sceneToJson(s), "x", "");
        REQUIRE(r.ok());
        REQUIRE(sameScene(*r, s));
    }
}

TEST_CASE("saving keeps a backup and a failed save leaves the file alone", "[scene]") {
    const std::string dir = scratchDir("atomic");
    const std::string path = dir + "/scene.json";
    Scene first;
    first.render.width = 111;
    Scene second;
    second.render.width = 222;

    REQUIRE(saveScene(path, first) == "");
    REQUIRE_FALSE(fs::exists(path + ".bak"));  // nothing to keep yet
    REQUIRE(saveScene(path, second) == "");
    REQUIRE(loadScene(path)->render.width == 222);
    REQUIRE(loadScene(path + ".bak")->render.width == 111);

    SECTION("the temporary file cannot be created") {
        fs::create_directory(path + ".tmp");  // a folder where the temporary file would go
        const std::string before = readText(path);
        Scene third;
        third.render.width = 333;
        const std::string error = saveScene(path, third);
        REQUIRE(error == "cannot write " + path + ".tmp: Is a directory");
        REQUIRE(readText(path) == before);
        REQUIRE(loadScene(path)->render.width == 222);
    }
    SECTION("the folder does not exist") {
        const std::string missing = dir + "/no/such/scene.json";
        REQUIRE(saveScene(missing, second) == "cannot write " + missing + ".tmp: No such file or directory");
        REQUIRE_FALSE(fs::exists(missing));
        REQUIRE(loadScene(path)->render.width == 222);
    }
    SECTION("writeFileAtomic replaces the bytes") {
        const std::string bytes = "hello";
        REQUIRE(writeFileAtomic(dir + "/raw.bin", bytes.data(), bytes.size()) == "");
        REQUIRE(readText(dir + "/raw.bin") == "hello");
    }
}

TEST_CASE("loading names the file", "[scene]") {
    const std::string dir = scratchDir("load");
    const Result<Scene> missing = loadScene(dir + "/absent.json");
    REQUIRE_FALSE(missing.ok());
    REQUIRE(missing.error() == dir + "/absent.json: cannot open: No such file or directory");

    writeText(dir + "/bad.json", "{\n  \"render\": {\"width\": 0}\n}\n");
    const Result<Scene> bad = loadScene(dir + "/bad.json");
    REQUIRE_FALSE(bad.ok());
    REQUIRE(bad.error() == dir + "/bad.json: render.width: must be an integer in [1,16384], got 0");

    writeText(dir + "/ok.json", R"({"objects": [{"shape": "cube"}]})");
    const Result<Scene> ok = loadScene(dir + "/ok.json", {"objects[0].shape=plane"});
    REQUIRE(ok.ok());
    REQUIRE(ok->objects[0].shape == Shape::Plane);
    REQUIRE(ok->sourceDir == dir);
}

TEST_CASE("worldFromObject is T * Rz * Ry * Rx * S", "[scene]") {
    Object o;
    o.position = {10, 20, 30};
    o.rotationDeg = {0, 0, 90};
    o.scale = {2, 3, 4};
    // (1,0,0) scaled to (2,0,0), turned 90 degrees about z to (0,2,0), moved.
    glm::vec4 p = worldFromObject(o) * glm::vec4(1, 0, 0, 1);
    requireVec(glm::vec3(p), 10, 22, 30);

    // Rx first, then Ry: x = 90 takes +y to +z, then y = 90 takes +z to +x.
    o.position = {0, 0, 0};
    o.rotationDeg = {90, 90, 0};
    o.scale = {1, 1, 1};
    p = worldFromObject(o) * glm::vec4(0, 1, 0, 1);
    REQUIRE(p.x == Approx(1).margin(1e-6));
    REQUIRE(p.y == Approx(0).margin(1e-6));
    REQUIRE(p.z == Approx(0).margin(1e-6));
}

TEST_CASE("enum spellings", "[scene]") {
    REQUIRE(std::string(toString(Shape::Cylinder)) == "cylinder");
    REQUIRE(std::string(toString(Shading::Flat)) == "flat");
    REQUIRE(std::string(toString(TexCoordMode::Subdivided)) == "subdivided");
    REQUIRE(std::string(toString(Filter::Trilinear)) == "trilinear");
    REQUIRE(std::string(toString(DebugView::Overdraw)) == "overdraw");
    REQUIRE(std::string(toString(Projection::Cylindrical)) == "cylindrical");
    REQUIRE(std::string(toString(TextureType::Procedural)) == "procedural");
    REQUIRE(std::string(toString(ProceduralFunction::Wood)) == "wood");
    REQUIRE(std::string(toString(BumpMode::VertexRandom)) == "vertex-random");
}

TEST_CASE("the study layout follows SPEC 7", "[scene][study]") {
    const Scene s = makeStudyScene(Shape::Sphere, 50, false);
    REQUIRE(s.objects.size() == 50);
    // s = ceil(sqrt 50) = 8, s/2 = 4.
    const Object& o0 = s.objects[0];
    REQUIRE(o0.shape == Shape::Sphere);
    REQUIRE(o0.segments == 32);
    requireVec(o0.position, -10, -10, 0);
    requireVec(o0.rotationDeg, 0, 0, 0);
    requireVec(o0.material.color, 0.5f, 1.0f, 0.7f);
    REQUIRE(o0.texture.type == TextureType::None);

    // i = 13: column 5, row 1; rotation 481 mod 360 = 121.
    const Object& o13 = s.objects[13];
    requireVec(o13.position, 2.5f, -7.5f, 0);
    requireVec(o13.rotationDeg, 0, 0, 121);
    requireVec(o13.material.color, 0.5f + 0.5f * std::sin(13.0f), 0.5f + 0.5f * std::cos(13.0f), 0.7f);
    REQUIRE(o13.material.ka == 1);
    REQUIRE(o13.material.kd == 0.8f);
    REQUIRE(o13.material.ks == 0.5f);
    REQUIRE(o13.material.shininess == 32);

    // i = 49: column 1, row 6.
    requireVec(s.objects[49].position, -7.5f, 5, 0);
    requireVec(s.objects[49].rotationDeg, 0, 0, (37 * 49) % 360);

    requireVec(s.camera.position, 0, -30, 12);
    requireVec(s.camera.target, 0, 0, 0);
    REQUIRE(s.camera.fovYDeg == 60);
    REQUIRE(s.camera.near == 0.1f);
    REQUIRE(s.camera.far == 200);
    requireVec(s.light.position, 10, -20, 30);
    requireVec(s.light.ambient, 0.1f, 0.1f, 0.1f);
    REQUIRE(s.light.intensity == 1);
    REQUIRE(s.render.width == 1280);
    REQUIRE(s.render.height == 720);

    // An odd side: N = 10 gives s = 4, s/2 = 2, so object 0 sits at (-5,-5).
    requireVec(makeStudyScene(Shape::Cube, 10, false).objects[0].position, -5, -5, 0);
    REQUIRE(makeStudyScene(Shape::Cube, 10, false).objects[0].segments == 4);
    REQUIRE(makeStudyScene(Shape::Cylinder, 1, false).objects[0].segments == 32);
    requireVec(makeStudyScene(Shape::Cube, 1, false).objects[0].position, 0, 0, 0);
    REQUIRE(makeStudyScene(Shape::Cube, 0, false).objects.empty());

    const Scene t = makeStudyScene(Shape::Cube, 50, true);
    REQUIRE(t.objects[7].texture.type == TextureType::Image);
    REQUIRE(t.objects[7].texture.image == "checker.png");
    REQUIRE(t.objects[7].texture.projection == Projection::Uv);
    REQUIRE(t.render.filter == Filter::Bilinear);
    REQUIRE(t.render.shading == Shading::Gouraud);
}

TEST_CASE("every scene under assets/scenes loads", "[scene][assets]") {
    const fs::path root = test::sourcePath("assets/scenes");
    int count = 0;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (entry.path().extension() != ".json") continue;
        ++count;
        const Result<Scene> r = loadScene(entry.path().string());
        INFO(entry.path().string() << ": " << r.error());
        REQUIRE(r.ok());
        REQUIRE_FALSE(r->objects.empty());
        // Image textures are found beside the scene or in the texture library.
        for (const Object& o : r->objects)
            if (o.texture.type == TextureType::Image) {
                INFO(o.texture.image);
                REQUIRE((fs::exists(fs::path(r->sourceDir) / o.texture.image) ||
                         fs::exists(test::sourcePath("assets/textures/" + o.texture.image))));
            }
    }
    REQUIRE(count >= 3);
    const Result<Scene> grid = loadScene(test::sourcePath("assets/scenes/grid50.json"));
    REQUIRE(grid.ok());
    REQUIRE(sameScene(*grid, makeStudyScene(Shape::Sphere, 50, false)));
}

// ---- hostile input (docs/reliability.md lists every case) --------------------------------------

TEST_CASE("deep nesting is refused before parsing, in files and in --set", "[scene][hostile]") {
    // Any enum given as an array nested 100 000 deep crashed the error message, which dumped it.
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    for (const char* field : {R"({"objects": [{"shape": )", R"({"render": {"shading": )"}) {
        const std::string e = errorOf(std::string(field) + deep + "}]}");
        REQUIRE(e.rfind("scene.json: line 1, column ", 0) == 0);
        REQUIRE(e.find("nested deeper than 32 levels") != std::string::npos);
        REQUIRE(e.size() < 120);
    }
    // Depth 32 is still read (and then refused by the schema with a short message).
    const std::string at = errorOf(R"({"render": {"shading": )" + std::string(30, '[') + std::string(30, ']') + "}}");
    REQUIRE(at.rfind("scene.json: render.shading: must be one of flat, gouraud, phong, got [[[[", 0) == 0);
    REQUIRE(at.size() < 120);

    // Through one --set argument: the value sits under its path, and the echo is cut.
    const std::string e = errorOf("{}", {"render.shading=" + deep});
    REQUIRE(e.find("nested deeper than 32 levels") != std::string::npos);
    REQUIRE(e.size() < 200);
    std::string longPath = "a";
    for (int i = 0; i < 40; ++i) longPath += ".a";
    REQUIRE(errorOf("{}", {longPath + "=1"}).find("the path is deeper than 32 levels") != std::string::npos);
}

TEST_CASE("no message serialises an unbounded value", "[scene][hostile]") {
    // A wide value (a million elements, a megabyte string) is shown cut to about 40 characters.
    std::string wide = "[";
    for (int i = 0; i < 1000000; ++i) wide += i ? ",1" : "1";
    wide += "]";
    const std::string a = errorOf(R"({"objects": [{"shape": )" + wide + "}]}");
    REQUIRE(a == "scene.json: objects[0].shape: must be one of cube, sphere, cylinder, plane, got [1,1,1,1,1,1,"
                 "1,1,1,1,1,1,1,1,1,1,1,1,...");
    const std::string b = errorOf(R"({"render": {"filter": ")" + std::string(1 << 20, 'x') + "\"}}");
    REQUIRE(b.size() < 140);
    REQUIRE(b.find("...") != std::string::npos);
}
