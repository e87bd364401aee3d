// Scene files (SPEC §5): defaults, errors with their paths, --set overrides, saving, and the
// study layout of SPEC §7.
#include <texview/mesh.h>
#include <texview/renderer.h>
#include <texview/scene.h>
#include <texview/texture.h>
#include "study_scene.h"

#include "support.h"

#include <catch2/catch.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>

using namespace texview;
namespace fs = std::filesystem;

namespace {

using test::errorOf;
using test::parse;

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
           a.bump.seed == b.bump.seed && a.normalMap.image == b.normalMap.image &&
           a.normalMap.strength == b.normalMap.strength && a.normalMap.yDown == b.normalMap.yDown &&
           a.heightMap.image == b.heightMap.image && a.heightMap.scale == b.heightMap.scale &&
           a.heightMap.mode == b.heightMap.mode;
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
          r.span == s.span && r.filter == s.filter && r.maxAnisotropy == s.maxAnisotropy && r.textures == s.textures &&
          r.background == s.background && r.threads == s.threads && r.debug == s.debug &&
          r.lodTolerancePx == s.lodTolerancePx && r.msaa == s.msaa && r.proceduralFilter == s.proceduralFilter))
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
    REQUIRE(s.render.shading == Shading::Phong);
    REQUIRE(s.render.texcoords == TexCoordMode::Perspective);
    REQUIRE(s.render.span == 16);
    REQUIRE(s.render.filter == Filter::Anisotropic);
    REQUIRE(s.render.maxAnisotropy == 16);
    REQUIRE(s.render.lodTolerancePx == 0.5f);
    REQUIRE(s.render.textures);
    requireVec(s.render.background, 0, 0, 0);
    REQUIRE(s.render.threads == 0);
    REQUIRE(s.render.debug == DebugView::None);
    REQUIRE(s.render.msaa == 1);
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

TEST_CASE("render.procedural_filter is read, defaults to on, is type-checked and saved", "[scene][filter]") {
    REQUIRE(parse("{}")->render.proceduralFilter);
    const Result<Scene> off = parse(R"({"render": {"procedural_filter": false}})");
    REQUIRE(off.ok());
    REQUIRE_FALSE(off->render.proceduralFilter);
    REQUIRE_FALSE(parseScene(sceneToJson(*off), "t.json", "")->render.proceduralFilter);
    REQUIRE_FALSE(parse("{}", {"render.procedural_filter=false"})->render.proceduralFilter);
    REQUIRE(errorOf(R"({"render": {"procedural_filter": "yes"}})") ==
            "scene.json: render.procedural_filter: must be a boolean, got string");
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
            "scene.json: objects[0].shape: must be one of cube, sphere, cylinder, plane, mesh, got \"cone\"");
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
            "scene.json: objects[0].segments: must be in [1,1024] for a cube, got 0");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cylinder", "segments": 4097}]})") ==
            "scene.json: objects[0].segments: must be in [3,4096] for a cylinder, got 4097");
    REQUIRE(parse(R"({"objects": [{"shape": "cube", "segments": 1}]})").ok());
    REQUIRE(errorOf(R"({"render": {"width": 0}})") == "scene.json: render.width: must be an integer in [1,16384], got 0");
    REQUIRE(errorOf(R"({"render": {"height": 16385}})") ==
            "scene.json: render.height: must be an integer in [1,16384], got 16385");
    REQUIRE(errorOf(R"({"render": {"span": 0}})") == "scene.json: render.span: must be an integer >= 1, got 0");
    REQUIRE(errorOf(R"({"render": {"threads": -1}})") == "scene.json: render.threads: must be an integer in [0,64], got -1");
    REQUIRE(errorOf(R"({"render": {"threads": 65}})") == "scene.json: render.threads: must be an integer in [0,64], got 65");
    REQUIRE(errorOf(R"({"render": {"msaa": 2}})") == "scene.json: render.msaa: must be 1, 4 or 8, got 2");
    REQUIRE(errorOf(R"({"render": {"msaa": 0}})") == "scene.json: render.msaa: must be 1, 4 or 8, got 0");
    REQUIRE(errorOf(R"({"render": {"msaa": 4.5}})") == "scene.json: render.msaa: must be an integer, got 4.5");
    REQUIRE(errorOf(R"({"render": {"msaa": 1e12}})") == "scene.json: render.msaa: must be 1, 4 or 8, got 1e+12");
    REQUIRE(parse(R"({"render": {"msaa": 8}})")->render.msaa == 8);
    REQUIRE(errorOf(R"({"render": {"max_anisotropy": 0}})") ==
            "scene.json: render.max_anisotropy: must be an integer in [1,64], got 0");
    REQUIRE(errorOf(R"({"render": {"max_anisotropy": 65}})") ==
            "scene.json: render.max_anisotropy: must be an integer in [1,64], got 65");
    REQUIRE(errorOf(R"({"render": {"max_anisotropy": 2.5}})") ==
            "scene.json: render.max_anisotropy: must be an integer, got 2.5");
    REQUIRE(errorOf(R"({"render": {"filter": "aniso"}})").rfind("scene.json: render.filter: ", 0) == 0);
    REQUIRE(parse(R"({"render": {"filter": "anisotropic", "max_anisotropy": 64}})")->render.maxAnisotropy == 64);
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

TEST_CASE("open range ends are refused and closed ones accepted", "[scene][validate]") {
    // The ends of a range are where an off-by-one in a comparison hides: fov_y_deg is (0,180),
    // the material factors [0,1], the dots' radius (0,1).
    REQUIRE(errorOf(R"({"camera": {"fov_y_deg": 0}})") == "scene.json: camera.fov_y_deg: must be in (0,180), got 0");
    REQUIRE(parse(R"({"camera": {"fov_y_deg": 0.5}})").ok());
    REQUIRE(parse(R"({"camera": {"fov_y_deg": 179.5}})").ok());
    REQUIRE(parse(R"({"objects": [{"shape": "cube", "material": {"ka": 0, "kd": 1, "ks": 1}}]})").ok());
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "material": {"ks": 1.0001}}]})") ==
            "scene.json: objects[0].material.ks: must be in [0,1], got 1.0001");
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
    SECTION("the anisotropic filter and its probe count") {
        const Result<Scene> r = parse(base, {"render.filter=anisotropic", "render.max_anisotropy=4"});
        REQUIRE(r.ok());
        REQUIRE(r->render.filter == Filter::Anisotropic);
        REQUIRE(r->render.maxAnisotropy == 4);
        REQUIRE(errorOf(base, {"render.max_anisotropy=0"}) ==
                "scene.json: render.max_anisotropy: must be an integer in [1,64], got 0");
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
    s.render.filter = Filter::Anisotropic;
    s.render.maxAnisotropy = 7;
    s.render.textures = false;
    s.render.background = {0.1f, 0.2f, 0.3f};
    s.render.threads = 3;
    s.render.debug = DebugView::Overdraw;
    s.render.msaa = 4;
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

    SECTION("the target is a folder") {
        const std::string folder = dir + "/folder.json";
        fs::create_directory(folder);
        REQUIRE(saveScene(folder, second) == "cannot write " + folder + ": is a folder");
        REQUIRE(fs::is_directory(folder));
    }
    SECTION("the folder does not exist") {
        const std::string missing = dir + "/no/such/scene.json";
        REQUIRE(saveScene(missing, second) == "cannot write " + missing + ": No such file or directory");
        REQUIRE_FALSE(fs::exists(missing));
        REQUIRE(loadScene(path)->render.width == 222);
    }
    SECTION("no temporary file is left beside the scene") {
        std::size_t entries = 0;
        for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
        REQUIRE(entries == 2);  // scene.json and scene.json.bak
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
    REQUIRE(std::string(toString(Filter::Anisotropic)) == "anisotropic");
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
    REQUIRE(a == "scene.json: objects[0].shape: must be one of cube, sphere, cylinder, plane, mesh, got [1,1,1,1,1,1,"
                 "1,1,1,1,1,1,1,1,1,1,1,1,...");
    const std::string b = errorOf(R"({"render": {"filter": ")" + std::string(1 << 20, 'x') + "\"}}");
    REQUIRE(b.size() < 140);
    REQUIRE(b.find("...") != std::string::npos);
}

TEST_CASE("bad input that used to pass silently is refused with the field named", "[scene][hostile]") {
    // near of 1e-7 made every object vanish and 1e-6 broke them up: float depth cannot resolve it.
    REQUIRE(errorOf(R"({"camera": {"near": 1e-7, "far": 200}})") ==
            "scene.json: camera.near: must be at least far / 100000 (0.002) for depth to resolve, got 1e-07");
    REQUIRE(errorOf(R"({"camera": {"near": 1e-6}})").find("camera.near: must be at least far / 100000") !=
            std::string::npos);
    REQUIRE(parse(R"({"camera": {"near": 0.002, "far": 200}})").ok());
    // A camera at +-3e38 gave an infinite view vector; 1e30 away got "up parallel".
    REQUIRE(errorOf(R"({"camera": {"position": [3e38, 0, 0]}})") ==
            "scene.json: camera.position[0]: must be in [-1e+09,1e+09], got 3e+38");
    REQUIRE(errorOf(R"({"camera": {"position": [0, -1e30, 0]}})") ==
            "scene.json: camera.position[1]: must be in [-1e+09,1e+09], got -1e+30");
    // At the bound the view is still well defined (the check runs in double).
    REQUIRE(parse(R"({"camera": {"position": [0, -1e9, 0], "target": [0, 1e9, 0]}})").ok());
    REQUIRE(errorOf(R"({"light": {"position": [0, 0, -3e38]}})") ==
            "scene.json: light.position[2]: must be in [-1e+09,1e+09], got -3e+38");
    // A procedural frequency of 1e9 overflowed the noise lattice (undefined behaviour).
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"function": "marble", "frequency": 1e9}}]})") ==
            "scene.json: objects[0].texture.frequency: must be at most 10000, got 1e+09");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "bump": {"amplitude": 0.1, "frequency": 1e9}}]})") ==
            "scene.json: objects[0].bump.frequency: must be at most 10000, got 1e+09");
    // A scale of 1e-30 is not zero but makes the normal matrix overflow.
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "scale": [1, 1e-30, 1]}]})") ==
            "scene.json: objects[0].scale[1]: must have a magnitude in [1e-06,1e+06], got 1e-30");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"function": "checker", "scale": [1e30, 1]}}]})") ==
            "scene.json: objects[0].texture.scale[0]: must have a magnitude in [1e-06,1e+06], got 1e+30");
}

TEST_CASE("duplicate keys are refused like unknown ones, with their path", "[scene][hostile]") {
    REQUIRE(errorOf(R"({"render": {"width": 64, "width": 128}})") ==
            "scene.json: render.width: duplicate key (line 1, column 26)");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube"}, {"shape": "cube", "shape": "sphere"}]})") ==
            "scene.json: objects[1].shape: duplicate key (line 1, column 51)");
    REQUIRE(errorOf("{\"camera\": {},\n \"camera\": {}}") == "scene.json: camera: duplicate key (line 2, column 2)");
    // The same key in two different objects is fine, and so is a key that merely appears in a string.
    REQUIRE(parse(R"({"objects": [{"shape": "cube", "name": "shape"}, {"shape": "cube"}]})").ok());
}

TEST_CASE("messages stay one line whatever the key, file or value holds", "[scene][hostile]") {
    const std::string key = errorOf("{\"cam\\nera\": {}}");
    REQUIRE(key == "scene.json: cam\\nera: unknown key");
    const Result<Scene> r = parseScene("{\"camra\": 1}", "evil\nname.json", "");
    REQUIRE(r.error() == "evil\\nname.json: camra: unknown key");
    // --set with bytes that are not UTF-8: one line, no parser exception text.
    const std::string utf8 = errorOf("{}", {"objects=\xff\xfe"});
    REQUIRE(utf8 == "--set argument is not valid UTF-8 (byte 9)");
    REQUIRE(errorOf("{}", {"render.shading=\xc3\x28"}) == "--set argument is not valid UTF-8 (byte 16)");
    REQUIRE(parse("{}", {"objects=[{\"shape\": \"cube\", \"name\": \"caf\xc3\xa9\"}]"}).ok());
}

TEST_CASE("segments: the documented range is the real one, per shape", "[scene][hostile]") {
    // A cube of 4096 used to pass the loader, then be capped at 1024 with a PNG still written.
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "segments": 1025}]})") ==
            "scene.json: objects[0].segments: must be in [1,1024] for a cube, got 1025");
    REQUIRE(errorOf(R"({"objects": [{"shape": "plane", "segments": 2049}]})") ==
            "scene.json: objects[0].segments: must be in [1,2048] for a plane, got 2049");
    REQUIRE(parse(R"({"objects": [{"shape": "cube", "segments": 1024}]})").ok());
    REQUIRE(parse(R"({"objects": [{"shape": "sphere", "segments": 4096}]})").ok());
    REQUIRE(parse(R"({"objects": [{"shape": "plane", "segments": 2048}]})").ok());
    // The estimate the budget uses is the mesh's real size.
    for (Shape shape : {Shape::Cube, Shape::Sphere, Shape::Cylinder, Shape::Plane})
        for (int n : {3, 8, 33}) {
            Object o;
            o.shape = shape;
            o.segments = n;
            REQUIRE(triangleCount(o) >= buildMesh(shape, n).triangleCount());
            REQUIRE(triangleCount(o) <= buildMesh(shape, n).triangleCount() + 2 * std::size_t(n));
        }
}

TEST_CASE("a scene-wide triangle budget refuses what would exhaust memory", "[scene][hostile]") {
    // 100 000 default spheres took 6.9 GB and with more segments ended in std::bad_alloc.
    std::string many = R"({"objects": [)";
    for (int i = 0; i < 100000; ++i) many += i ? R"(,{"shape":"sphere"})" : R"({"shape":"sphere"})";
    many += "]}";
    REQUIRE(errorOf(many) == "scene.json: objects: the scene holds 102400000 triangles, over the 16777216 a frame "
                             "can hold (fewer objects or segments)");
    REQUIRE(parse(R"({"objects": [{"shape": "cube", "segments": 1024}]})").ok());  // 12.6M: within
}

TEST_CASE("validate() checks a scene built in code with the reader's messages", "[scene][validate]") {
    Scene s;
    REQUIRE(validate(s) == "");
    Object o;
    o.shape = Shape::Sphere;
    s.objects = {o, o};
    REQUIRE(validate(s) == "");
    s.objects[1].material.kd = 1.7f;
    REQUIRE(validate(s) == "objects[1].material.kd: must be in [0,1], got 1.7");
    s.objects[1].material.kd = 0.5f;
    s.objects[1].position.x = std::nanf("");
    REQUIRE(validate(s) == "objects[1].position[0]: must be a finite number, got nan");
    s.objects[1].position.x = 0;
    s.objects[0].scale.z = 0;
    REQUIRE(validate(s) == "objects[0].scale[2]: must be non-zero, got 0");
    s.objects[0].scale.z = 1;
    s.camera.target = s.camera.position;
    REQUIRE(validate(s) == "camera.target: must differ from camera.position");
    s.camera = Camera{};
    s.render.width = 0;
    REQUIRE(validate(s) == "render.width: must be an integer in [1,16384], got 0");
    s.render.width = 64;
    s.objects[0].texture.type = TextureType::Image;
    REQUIRE(validate(s) == "objects[0].texture.image: must not be empty");
}

TEST_CASE("a light exactly on a vertex lights it instead of making NaN", "[scene][hostile]") {
    // normalize(light - P) at P == light was NaN: a black spot around the vertex under Gouraud.
    for (Shading shading : {Shading::Gouraud, Shading::Phong, Shading::Flat}) {
        Scene s = test::tinyScene(64, 64);
        s.camera.position = {4, 3, 5};
        s.camera.target = {0, 0, 0};
        s.render.shading = shading;
        s.render.background = {0, 0, 1};
        Object cube;
        cube.shape = Shape::Cube;
        cube.segments = 1;
        s.objects.push_back(cube);
        s.light.position = {1, 1, 1};  // a corner of the cube
        s.light.ambient = {0.2f, 0.2f, 0.2f};
        Renderer renderer;
        Framebuffer fb;
        renderer.render(s, fb);
        std::size_t covered = 0, black = 0;
        for (int y = 0; y < fb.height; ++y)
            for (int x = 0; x < fb.width; ++x) {
                if (fb.objectId[fb.index(x, y)] < 0) continue;
                ++covered;
                const glm::u8vec4 p = fb.pixel(x, y);
                black += p.r == 0 && p.g == 0 && p.b == 0;  // ambient alone is never black
            }
        INFO("shading " << toString(shading));
        REQUIRE(covered > 300);
        REQUIRE(black == 0);
    }
}

TEST_CASE("a missing texture is reported even when its object is off screen", "[scene][hostile]") {
    // render exited 0 when the object with the missing image happened to be culled.
    Scene s = test::tinyScene(32, 32);
    Object behind;
    behind.shape = Shape::Cube;
    behind.position = {0, -60, 0};  // the camera at (0,-5,0) looks along +y: this is behind it
    behind.texture.type = TextureType::Image;
    behind.texture.image = "no_such_texture_anywhere.png";
    s.objects.push_back(behind);
    Renderer renderer;
    Framebuffer fb;
    const FrameStats st = renderer.render(s, fb);
    REQUIRE(st.trianglesDrawn == 0);
    const std::vector<std::string> messages = renderer.takeMessages();
    REQUIRE(messages.size() == 1);
    REQUIRE(messages[0].rfind("objects[0].texture.image: texture no_such_texture_anywhere.png: not found in ", 0) == 0);
}

TEST_CASE("procedural lattices stay bounded whatever the parameters", "[scene][hostile]") {
    // frequency 1e9 was signed overflow in procedural.cpp and in stb_perlin's lattice (UBSan
    // reports it in the sanitizer pass); validate() refuses it, and the lattice is bounded too
    // for callers that bypass validation.
    for (ProceduralFunction f : {ProceduralFunction::Checker, ProceduralFunction::Stripes, ProceduralFunction::Marble,
                                 ProceduralFunction::Wood, ProceduralFunction::Noise, ProceduralFunction::Dots}) {
        ProceduralParams p;
        p.function = f;
        p.frequency = 1e9f;
        p.octaves = 12;
        for (glm::vec3 at : {glm::vec3(0.3f, -0.7f, 0.9f), glm::vec3(1e30f, -1e30f, 0), glm::vec3(std::nanf(""))}) {
            const glm::vec3 c = evalProcedural(p, at);
            INFO(toString(f));
            for (int i = 0; i < 3; ++i) REQUIRE((c[i] >= 0 && c[i] <= 1));
        }
    }
    const glm::vec3 g = bumpGradient({0.5f, 0.5f, 0.5f}, 1e9f);
    for (int i = 0; i < 3; ++i) REQUIRE(std::isfinite(g[i]));
    REQUIRE(std::isfinite(bumpNoise({1e30f, 1e30f, -1e30f})));
}

TEST_CASE("round trips: every asset scene, and a scene after each kind of viewer edit", "[scene][roundtrip]") {
    auto roundTrip = [](const Scene& s) {
        const std::string text = sceneToJson(s);
        const Result<Scene> back = parseScene(text, "rt.json", s.sourceDir);
        INFO(back.error());
        REQUIRE(back.ok());
        REQUIRE(sameScene(*back, s));
        REQUIRE(sceneToJson(*back) == text);  // every field, written the same way again
    };
    int scenes = 0;
    for (const auto& entry : fs::recursive_directory_iterator(test::sourcePath("assets/scenes"))) {
        if (entry.path().extension() != ".json") continue;
        const Result<Scene> r = loadScene(entry.path().string());
        INFO(entry.path().string());
        REQUIRE(r.ok());
        roundTrip(*r);
        ++scenes;
    }
    REQUIRE(scenes >= 3);

    // The edits the viewer's panels and keys make (app/viewer_panels.cpp, app/viewer_input.cpp, app/viewer_edits.cpp).
    const Result<Scene> base = loadScene(test::sourcePath("assets/scenes/shapes.json"));
    REQUIRE(base.ok());
    using Edit = std::function<void(Scene&)>;
    const std::vector<std::pair<const char*, Edit>> edits = {
        {"textures off (T)", [](Scene& s) { s.render.textures = false; }},
        {"shading", [](Scene& s) { s.render.shading = Shading::Phong; }},
        {"texcoords and span", [](Scene& s) { s.render.texcoords = TexCoordMode::Subdivided; s.render.span = 7; }},
        {"filter", [](Scene& s) { s.render.filter = Filter::Trilinear; }},
        {"anisotropic filter", [](Scene& s) { s.render.filter = Filter::Anisotropic; s.render.maxAnisotropy = 5; }},
        {"debug view", [](Scene& s) { s.render.debug = DebugView::Overdraw; }},
        {"background", [](Scene& s) { s.render.background = {0.1f, 0.2f, 0.3f}; }},
        {"light", [](Scene& s) { s.light.position = {1.25f, -3, 7.5f}; s.light.color = {1, 0.9f, 0.8f}; s.light.intensity = 1.7f; s.light.ambient = {0.05f, 0.05f, 0.1f}; }},
        {"camera", [](Scene& s) { s.camera.position = {3, -7, 2}; s.camera.fovYDeg = 45.5f; s.camera.near = 0.05f; s.camera.far = 500; }},
        {"shadows panel (auto resolution, radius, kernel)", [](Scene& s) {
             s.light.shadows = true; s.light.radius = 0.25f; s.render.shadow.autoResolution = true; s.render.shadow.kernel = 5; }},
        {"shadows panel (a fixed resolution again)", [](Scene& s) {
             s.render.shadow.autoResolution = false; s.render.shadow.resolution = 2048; }},
        {"add each shape", [](Scene& s) {
             for (Shape shape : {Shape::Cube, Shape::Sphere, Shape::Cylinder, Shape::Plane}) {
                 Object o;
                 o.shape = shape;
                 o.name = std::string(toString(shape)) + " new";
                 o.autoSegments = shape == Shape::Sphere;
                 s.objects.push_back(o);
             } }},
        {"duplicate", [](Scene& s) { s.objects.push_back(s.objects[0]); }},
        {"delete", [](Scene& s) { s.objects.erase(s.objects.begin()); }},
        {"move, rotate, scale", [](Scene& s) { s.objects[0].position = {0.3f, -1.1f, 2}; s.objects[0].rotationDeg = {10, 20.5f, -30}; s.objects[0].scale = {1, -2, 0.5f}; }},
        {"material", [](Scene& s) { s.objects[0].material = {{0.1f, 0.7f, 0.2f}, 0.9f, 0.3f, 0.65f, 12.5f}; }},
        {"segments", [](Scene& s) { s.objects[0].segments = 17; s.objects[0].autoSegments = false; }},
        {"image texture", [](Scene& s) { auto& t = s.objects[0].texture; t.type = TextureType::Image; t.image = "checker.png"; t.projection = Projection::Spherical; t.scale = {2, 3}; t.offset = {0.25f, -0.5f}; }},
        {"procedural texture", [](Scene& s) {
             auto& t = s.objects[0].texture;
             t.type = TextureType::Procedural;
             t.procedural = {ProceduralFunction::Wood, {1, 0.5f, 0}, {0.2f, 0.1f, 0}, 3.5f, 0.7f, 6, 11, 0.4f};
         }},
        {"texture removed", [](Scene& s) { s.objects[0].texture = TextureDesc{}; }},
        {"bump", [](Scene& s) { s.objects[0].bump = {BumpMode::VertexRandom, 0.15f, 5.5f, 99}; }},
        {"rename", [](Scene& s) { s.objects[0].name = "renamed \"one\" \xc3\xa9"; }},
    };
    for (const auto& [name, edit] : edits) {
        Scene s = *base;
        edit(s);
        INFO(name);
        REQUIRE(validate(s) == "");
        roundTrip(s);
    }
}

TEST_CASE("integers past an int are refused, not cut, with the field's range", "[scene][hostile]") {
    // Issue 21, F11: the field's real range and the number in its shortest form.
    REQUIRE(errorOf(R"({"render": {"width": 4294967297}})") ==
            "scene.json: render.width: must be an integer in [1,16384], got 4294967297");
    REQUIRE(errorOf(R"({"render": {"height": 1e10}})") == "scene.json: render.height: must be an integer in [1,16384], got 1e+10");
    REQUIRE(errorOf(R"({"render": {"width": 99999999999999999999999}})") ==
            "scene.json: render.width: must be an integer in [1,16384], got 1e+23");
    REQUIRE(errorOf(R"({"render": {"span": -4294967297}})") ==
            "scene.json: render.span: must be an integer in [1,2147483647], got -4294967297");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "segments": 1e12}]})") ==
            "scene.json: objects[0].segments: must be in [1,1024] for a cube, got 1e+12");
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"function": "marble", "octaves": 18446744073709551615}}]})") ==
            "scene.json: objects[0].texture.octaves: must be an integer in [1,12], got 18446744073709551615");
    REQUIRE(errorOf(R"({"render": {"width": 1.5}})") == "scene.json: render.width: must be an integer, got 1.5");
}

TEST_CASE("a scene that is not an object is refused as such, with or without --set", "[scene][hostile]") {
    // Issue 21, F9 and F10: --set used to turn null into an object and blame an array on itself.
    for (const char* text : {"null", "[]", "42"}) {
        INFO(text);
        const std::string kind = std::string(text) == "null" ? "null" : std::string(text) == "[]" ? "array" : "number";
        REQUIRE(errorOf(text) == "scene.json: must be an object, got " + kind);
        REQUIRE(errorOf(text, {"render.width=64"}) == "scene.json: must be an object, got " + kind);
    }
}

TEST_CASE("overrides into the missing objects list, override values that are broken JSON, a NUL in an image name", "[scene][hostile]") {
    // Issue 21, F13, F14 and F16c.
    REQUIRE(errorOf("{}", {"objects[0].shape=cube"}) == "--set objects[0].shape=cube: objects[0]: index past the end (objects has 0)");
    REQUIRE(errorOf("{}", {"camera.fov_y_deg=1e400"}) == "--set camera.fov_y_deg=1e400: value: 1e400 overflows a double");
    REQUIRE(errorOf("{}", {"camera.fov_y_deg=NaN"}) ==
            "--set camera.fov_y_deg=NaN: value: NaN is not a JSON number (JSON has no NaN or infinity)");
    REQUIRE(errorOf("{}", {"camera.fov_y_deg=-inf"}) ==
            "--set camera.fov_y_deg=-inf: value: -inf is not a JSON number (JSON has no NaN or infinity)");
    REQUIRE(errorOf("{}", {"camera.fov_y_deg=+5"}) == "--set camera.fov_y_deg=+5: value: +5 is not a JSON number");
    REQUIRE(errorOf("{}", {"camera.position=[0,-20,"}).rfind("--set camera.position=[0,-20,: value: not valid JSON (line 1, column 8: ", 0) == 0);
    REQUIRE(errorOf(R"({"objects": [{"shape": "cube", "texture": {"image": "checker.png\u0000evil"}}]})") ==
            "scene.json: objects[0].texture.image: must not contain a NUL character, got \"checker.png\\x00evil\"");
    // Words are still strings.
    REQUIRE(errorOf("{}", {"render.shading=phang"}) == "scene.json: render.shading: must be one of flat, gouraud, phong, got \"phang\"");
}

TEST_CASE("SPEC 9's shadow fields are read, checked by path, saved only when set, and --set reaches them",
          "[scene][shadow]") {
    const Scene plain = *parse("{}");
    REQUIRE_FALSE(plain.light.shadows);
    REQUIRE(plain.light.radius == 0);
    REQUIRE(plain.render.shadow.resolution == 1024);
    REQUIRE(plain.render.shadow.filter == ShadowFilter::Pcf);
    REQUIRE(plain.render.shadow.kernel == 3);
    // A scene without them saves as it did before they existed.
    const std::string text = sceneToJson(plain);
    REQUIRE(text.find("shadow") == std::string::npos);
    REQUIRE(text.find("radius") == std::string::npos);

    const Result<Scene> s = parse(R"({"light": {"shadows": true, "radius": 0.5},
        "render": {"shadow": {"resolution": 512, "bias": 2, "slope_bias": 0.5, "normal_offset": 1.5,
                              "filter": "poisson", "kernel": 5}}})");
    REQUIRE(s.ok());
    REQUIRE(s->light.shadows);
    REQUIRE(s->light.radius == 0.5f);
    const ShadowSettings& sh = s->render.shadow;
    REQUIRE(sh.resolution == 512);
    REQUIRE(sh.bias == 2);
    REQUIRE(sh.slopeBias == 0.5f);
    REQUIRE(sh.normalOffset == 1.5f);
    REQUIRE(sh.filter == ShadowFilter::Poisson);
    REQUIRE(sh.kernel == 5);
    const std::string saved = sceneToJson(*s);
    const Result<Scene> back = parseScene(saved, "saved.json", "");
    REQUIRE(back.ok());
    REQUIRE(back->light.shadows);
    REQUIRE(back->light.radius == 0.5f);
    REQUIRE(back->render.shadow.filter == ShadowFilter::Poisson);
    REQUIRE(back->render.shadow.kernel == 5);
    REQUIRE(back->render.shadow.normalOffset == 1.5f);
    REQUIRE(sceneToJson(*back) == saved);

    REQUIRE(errorOf(R"({"light": {"shadows": 1}})") == "scene.json: light.shadows: must be a boolean, got number");
    REQUIRE(errorOf(R"({"light": {"radius": -1}})") == "scene.json: light.radius: must be >= 0, got -1");
    REQUIRE(errorOf(R"({"render": {"shadow": {"resolution": 8192}}})") ==
            "scene.json: render.shadow.resolution: must be an integer in [16,4096] texels a cube face side (4096 "
            "already holds 384 MiB), got 8192");
    REQUIRE(errorOf(R"({"render": {"shadow": {"resolution": 8}}})").find("render.shadow.resolution: must be") !=
            std::string::npos);
    REQUIRE(parse(R"({"render": {"shadow": {"resolution": 4096, "kernel": 15}}})").ok());  // the ends are taken
    REQUIRE(parse(R"({"render": {"shadow": {"resolution": 16, "kernel": 1}}})").ok());
    REQUIRE(errorOf(R"({"render": {"shadow": {"kernel": 4}}})") ==
            "scene.json: render.shadow.kernel: must be an odd integer in [1,15], got 4");
    REQUIRE(errorOf(R"({"render": {"shadow": {"kernel": 17}}})") ==
            "scene.json: render.shadow.kernel: must be an odd integer in [1,15], got 17");
    REQUIRE(errorOf(R"({"render": {"shadow": {"bias": -0.5}}})") == "scene.json: render.shadow.bias: must be >= 0, got -0.5");
    REQUIRE(errorOf(R"({"render": {"shadow": {"slope_bias": 2000}}})") ==
            "scene.json: render.shadow.slope_bias: must be at most 1000 texels, got 2000");
    REQUIRE(errorOf(R"({"render": {"shadow": {"filter": "vsm"}}})") ==
            "scene.json: render.shadow.filter: must be one of pcf, poisson, got \"vsm\"");
    REQUIRE(errorOf(R"({"render": {"shadow": {"blur": 1}}})") == "scene.json: render.shadow.blur: unknown key");
    REQUIRE(errorOf(R"({"render": {"shadow": 3}})") == "scene.json: render.shadow: must be an object, got number");

    const Result<Scene> set = parseScene("{}", "scene.json", "",
                                         {"light.shadows=true", "light.radius=2", "render.shadow.kernel=7",
                                          "render.shadow.filter=poisson"});
    REQUIRE(set.ok());
    REQUIRE(set->light.shadows);
    REQUIRE(set->light.radius == 2);
    REQUIRE(set->render.shadow.kernel == 7);
    REQUIRE(set->render.shadow.filter == ShadowFilter::Poisson);
    const Result<Scene> bad = parseScene("{}", "scene.json", "", {"render.shadow.resolution=5000"});
    REQUIRE_FALSE(bad.ok());
    REQUIRE(bad.error().find("render.shadow.resolution") != std::string::npos);
}
