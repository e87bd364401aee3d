// Surface detail (SPEC §8, issue 26): the scene fields, the height-map loader, tangent frames,
// normal maps, bump and parallax occlusion mapping.
#include <texview/image.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace texview;
namespace fs = std::filesystem;

namespace {

Result<Scene> parse(const std::string& text, const std::vector<std::string>& overrides = {}) {
    return parseScene(text, "scene.json", "dir", overrides);
}

std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
    const Result<Scene> r = parse(text, overrides);
    REQUIRE_FALSE(r.ok());
    return r.error();
}

std::string withObject(const std::string& fields) {
    return R"({"objects": [{"shape": "plane")" + (fields.empty() ? std::string() : ", " + fields) + "}]}";
}

}  // namespace

TEST_CASE("normal_map and height_map are read with their defaults", "[detail][scene]") {
    const Result<Scene> r = parse(withObject(R"("normal_map": {"image": "n.png"}, "height_map": {"image": "h.png"})"));
    REQUIRE(r.ok());
    const Object& o = r->objects[0];
    CHECK(o.normalMap.image == "n.png");
    CHECK(o.normalMap.strength == 1.0f);
    CHECK_FALSE(o.normalMap.yDown);
    CHECK(o.heightMap.image == "h.png");
    CHECK(o.heightMap.scale == 0.05f);
    CHECK(o.heightMap.mode == HeightMode::Parallax);

    const Result<Scene> full = parse(withObject(R"("normal_map": {"image": "n.png", "strength": 0.5, "y": "down"},
                                                   "height_map": {"image": "h.png", "scale": 0.1, "mode": "bump"})"));
    REQUIRE(full.ok());
    CHECK(full->objects[0].normalMap.strength == 0.5f);
    CHECK(full->objects[0].normalMap.yDown);
    CHECK(full->objects[0].heightMap.scale == 0.1f);
    CHECK(full->objects[0].heightMap.mode == HeightMode::Bump);
    CHECK(std::string(toString(HeightMode::Displace)) == "displace");
}

TEST_CASE("bad surface-detail fields are refused with their path", "[detail][scene]") {
    CHECK(errorOf(withObject(R"("normal_map": {"image": "n.png", "strength": -1})")) ==
          "scene.json: objects[0].normal_map.strength: must be >= 0, got -1");
    CHECK(errorOf(withObject(R"("height_map": {"image": "h.png", "scale": -0.5})")) ==
          "scene.json: objects[0].height_map.scale: must be >= 0, got -0.5");
    CHECK(errorOf(withObject(R"("normal_map": {"image": "n.png", "y": "sideways"})")) ==
          "scene.json: objects[0].normal_map.y: must be \"up\" or \"down\", got \"sideways\"");
    CHECK(errorOf(withObject(R"("height_map": {"image": "h.png", "mode": "emboss"})")) ==
          "scene.json: objects[0].height_map.mode: must be one of bump, parallax, displace, got \"emboss\"");
    CHECK(errorOf(withObject(R"("normal_map": {"strength": 1})")) ==
          "scene.json: objects[0].normal_map.image: required (a normal map image)");
    CHECK(errorOf(withObject(R"("height_map": {"image": ""})")) ==
          "scene.json: objects[0].height_map.image: must not be empty (leave out \"height_map\" for none)");
    CHECK(errorOf(withObject(R"("normal_map": {"image": "n.png", "tint": 1})")) ==
          "scene.json: objects[0].normal_map.tint: unknown key");
    CHECK(errorOf(withObject(R"("height_map": "h.png")")) ==
          "scene.json: objects[0].height_map: must be an object, got string");
    CHECK(errorOf(withObject(R"("normal_map": {"image": "n.png", "y": true})")) ==
          "scene.json: objects[0].normal_map.y: must be a string, got boolean");
}

TEST_CASE("validate() refuses NaN and negative scale and strength of a scene built in code", "[detail][validate]") {
    Scene s = test::tinyScene();
    Object o;
    o.shape = Shape::Plane;
    o.heightMap.image = "h.png";
    o.heightMap.scale = std::numeric_limits<float>::quiet_NaN();
    s.objects.push_back(o);
    CHECK(validate(s) == "objects[0].height_map.scale: must be a finite number, got nan");
    s.objects[0].heightMap.scale = -1;
    CHECK(validate(s) == "objects[0].height_map.scale: must be >= 0, got -1");
    s.objects[0].heightMap.scale = 0.05f;
    s.objects[0].normalMap.image = "n.png";
    s.objects[0].normalMap.strength = std::numeric_limits<float>::quiet_NaN();
    CHECK(validate(s) == "objects[0].normal_map.strength: must be a finite number, got nan");
    s.objects[0].normalMap.strength = 2;
    CHECK(validate(s).empty());
    // Without an image the fields are not in use, as in a file without the block.
    s.objects[0].normalMap = {};
    s.objects[0].normalMap.strength = -3;
    CHECK(validate(s).empty());
}

TEST_CASE("the blocks are saved only when an image is set, and round-trip", "[detail][scene]") {
    const Result<Scene> plain = parse(withObject(""));
    REQUIRE(plain.ok());
    const std::string text = sceneToJson(*plain);
    CHECK(text.find("normal_map") == std::string::npos);
    CHECK(text.find("height_map") == std::string::npos);

    const Result<Scene> mapped = parse(withObject(R"("normal_map": {"image": "n.png", "strength": 0.25, "y": "down"},
                                                     "height_map": {"image": "h.png", "scale": 0.125, "mode": "bump"})"));
    REQUIRE(mapped.ok());
    const std::string saved = sceneToJson(*mapped);
    CHECK(saved.find(R"("normal_map": {"image": "n.png", "strength": 0.25, "y": "down"})") != std::string::npos);
    CHECK(saved.find(R"("height_map": {"image": "h.png", "scale": 0.125, "mode": "bump"})") != std::string::npos);
    const Result<Scene> again = parseScene(saved, "saved.json", "dir");
    REQUIRE(again.ok());
    CHECK(sceneToJson(*again) == saved);
}

TEST_CASE("--set reaches the surface-detail fields", "[detail][scene]") {
    const Result<Scene> r = parse(withObject(R"("normal_map": {"image": "n.png"})"),
                                  {"objects[0].normal_map.strength=0.5", "objects[0].normal_map.y=down",
                                   R"(objects[0].height_map={"image": "h.png", "mode": "bump"})"});
    REQUIRE(r.ok());
    CHECK(r->objects[0].normalMap.strength == 0.5f);
    CHECK(r->objects[0].normalMap.yDown);
    CHECK(r->objects[0].heightMap.mode == HeightMode::Bump);
    CHECK(errorOf(withObject(""), {"objects[0].height_map.scale=-1"}).find("objects[0].height_map") != std::string::npos);
}

TEST_CASE("height images: the first channel as float, 16-bit PNGs at full precision", "[detail][image]") {
    HeightImage h;
    h.width = 5, h.height = 3;
    for (int i = 0; i < 15; ++i) h.g.push_back(float(i * 4369 + 1) / 65535.0f);  // values no 8-bit file holds
    const std::string path = test::outPath("height16.png");
    fs::create_directories(fs::path(path).parent_path());
    REQUIRE(writeHeightPng16(path, h).empty());
    const Result<HeightImage> back = loadHeightImage(path);
    REQUIRE(back.ok());
    CHECK(back->bits == 16);
    REQUIRE(back->width == 5);
    REQUIRE(back->height == 3);
    for (int i = 0; i < 15; ++i) CHECK(back->g[std::size_t(i)] == h.g[std::size_t(i)]);  // exact: value / 65535

    // 8-bit colour: the red channel alone, not a luminance.
    Image rgb(2, 1);
    rgb.texel(0, 0)[0] = 200, rgb.texel(0, 0)[1] = 10, rgb.texel(0, 0)[2] = 90, rgb.texel(0, 0)[3] = 255;
    rgb.texel(1, 0)[0] = 7, rgb.texel(1, 0)[3] = 255;
    const std::string path8 = test::outPath("height8.png");
    REQUIRE(writePng(path8, rgb).empty());
    const Result<HeightImage> eight = loadHeightImage(path8);
    REQUIRE(eight.ok());
    CHECK(eight->bits == 8);
    CHECK(eight->g[0] == 200.0f / 255.0f);
    CHECK(eight->g[1] == 7.0f / 255.0f);

    const Result<HeightImage> missing = loadHeightImage(test::outPath("no_such_height.png"));
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().find("no such file") != std::string::npos);
    const std::string junk = test::writeTextFile("junk_height.png", "not an image at all");
    const Result<HeightImage> bad = loadHeightImage(junk);
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().find("junk_height.png: corrupt or truncated image") != std::string::npos);
}

TEST_CASE("an image remembers its file's channel count", "[detail][image]") {
    HeightImage h;
    h.width = h.height = 2;
    h.g = {0, 0.5f, 1, 0.25f};
    const std::string path = test::outPath("grey16.png");
    REQUIRE(writeHeightPng16(path, h).empty());
    const Result<Image> grey = loadImage(path);
    REQUIRE(grey.ok());
    CHECK(grey->channels == 1);
    Image rgba(2, 2);
    const std::string p4 = test::outPath("rgba4.png");
    REQUIRE(writePng(p4, rgba).empty());
    CHECK(loadImage(p4)->channels == 4);
}

