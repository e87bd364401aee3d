// Surface detail (SPEC §8, issue 26): the scene fields, the height-map loader, tangent frames,
// normal maps, bump and parallax occlusion mapping.
#include <texview/image.h>
#include <texview/model.h>
#include <texview/texture.h>
#include <texview/renderer.h>
#include <texview/scene.h>
#include <texview/texgen.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

using namespace texview;
namespace fs = std::filesystem;

namespace {

using test::errorOf;
using test::parse;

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

TEST_CASE("overrides (--set) reach the surface-detail fields", "[detail][scene]") {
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

// ---------------------------------------------------------------------------------------------
// Pixels

namespace {

// A folder with images for the pixel tests.
std::string detailDir() {
    const std::string dir = test::outPath("surface_detail");
    fs::create_directories(dir);
    return dir;
}

void writeSolid(const std::string& name, int r, int g, int b, int size = 4) {
    Image im(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            std::uint8_t* t = im.texel(x, y);
            t[0] = std::uint8_t(r), t[1] = std::uint8_t(g), t[2] = std::uint8_t(b), t[3] = 255;
        }
    REQUIRE(writePng(detailDir() + "/" + name, im).empty());
}

// A plane facing the camera (tinyScene looks along +y): +u is world +x, +v world +z.
Scene facingPlane(glm::vec3 light) {
    Scene s = test::tinyScene(64, 48);
    s.sourceDir = detailDir();
    s.light.position = light;
    s.light.ambient = glm::vec3(0.1f);
    s.render.shading = Shading::Gouraud;
    s.render.filter = Filter::Bilinear;
    Object o;
    o.shape = Shape::Plane;
    o.segments = 1;
    o.rotationDeg = {90, 0, 0};
    o.material.color = glm::vec3(1);
    o.material.ks = 0;
    o.material.kd = 0.8f;
    s.objects.push_back(o);
    return s;
}

Image renderScene(const Scene& s, std::vector<std::string>* messages = nullptr) {
    REQUIRE(validate(s).empty());
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    std::vector<std::string> m = r.takeMessages();
    if (messages) *messages = m;
    else CHECK(m.empty());
    return toImage(fb);
}

// Mean red of the frame's centre 8x8.
double centre(const Image& im) {
    double sum = 0;
    for (int y = im.height / 2 - 4; y < im.height / 2 + 4; ++y)
        for (int x = im.width / 2 - 4; x < im.width / 2 + 4; ++x) sum += im.texel(x, y)[0];
    return sum / 64.0;
}

// SPEC §3's diffuse at the centre pixel for normal n (ks 0, white albedo).
double expectedCentre(const Scene& s, glm::vec3 n) {
    const glm::vec3 l = glm::normalize(s.light.position - glm::vec3(0, 0, 0));
    const double d = 0.1 + 0.8 * std::max(0.0f, glm::dot(glm::normalize(n), l));
    return std::round(255 * std::min(1.0, d));
}

}  // namespace

TEST_CASE("a normal map tilts the lit side, and its strength 0 is no map byte for byte", "[detail][pixels]") {
    writeSolid("flat_normal.png", 128, 128, 255);
    writeSolid("tilt_x_normal.png", 191, 128, 238);  // n = (0.5, 0, 0.866): toward +u
    for (float side : {1.0f, -1.0f}) {
        const Scene plain = facingPlane({6 * side, -4, 0});
        Scene tilted = plain;
        tilted.objects[0].normalMap.image = "tilt_x_normal.png";
        const double p = centre(renderScene(plain)), t = centre(renderScene(tilted));
        INFO("light on the " << (side > 0 ? "+x" : "-x") << " side: plain " << p << ", tilted " << t);
        CHECK((side > 0 ? t > p + 20 : t < p - 20));
        // SPEC §8's decode, in world space: T = +x, B = +z (v up the plane), N = -y (toward the camera).
        const glm::vec3 n = glm::vec3(191, 128, 238) / 255.0f * 2.0f - 1.0f;
        const glm::vec3 nWorld = n.x * glm::vec3(1, 0, 0) + n.y * glm::vec3(0, 0, 1) + n.z * glm::vec3(0, -1, 0);
        CHECK(std::fabs(t - expectedCentre(plain, nWorld)) <= 1.5);
    }
    const Scene plain = facingPlane({6, -4, 0});
    Scene zero = plain;
    zero.objects[0].normalMap.image = "tilt_x_normal.png";
    zero.objects[0].normalMap.strength = 0;
    const Image a = renderScene(plain), b = renderScene(zero);
    CHECK(a.rgba == b.rgba);
    // A flat map lights as the plain plane does (per pixel, to the rounding of 128/255).
    Scene flat = plain;
    flat.objects[0].normalMap.image = "flat_normal.png";
    CHECK(std::fabs(centre(renderScene(flat)) - centre(a)) <= 1.5);
}

// SPEC §9 holds for mapped draws too: a ball between the light and a normal-mapped plane shadows
// it as it shadows the plain plane (the detail kernel applies vis at the interpolated normal).
TEST_CASE("a normal-mapped surface takes shadows as the plain one does", "[detail][shadow][pixels]") {
    writeSolid("flat_normal.png", 128, 128, 255);
    Scene plain = facingPlane({3, -6, 0});
    plain.light.shadows = true;
    Object ball;
    ball.shape = Shape::Sphere;
    ball.position = {1.5f, -3, 0};  // on the segment from the light to the plane's centre
    ball.scale = glm::vec3(0.4f);
    plain.objects.push_back(ball);
    Scene mapped = plain;
    mapped.objects[0].normalMap.image = "flat_normal.png";
    Scene unshadowed = plain;
    unshadowed.light.shadows = false;
    const double p = centre(renderScene(plain)), m = centre(renderScene(mapped)), lit = centre(renderScene(unshadowed));
    INFO("centre: plain " << p << ", mapped " << m << ", without shadows " << lit);
    CHECK(p < lit - 20);                // the ball's shadow is there
    CHECK(std::fabs(m - p) <= 1.5);     // and on the mapped plane too
}

TEST_CASE("the normals debug view shows the mapped normal", "[detail][pixels]") {
    writeSolid("tilt_x_normal.png", 191, 128, 238);
    Scene s = facingPlane({6, -4, 0});
    s.render.debug = DebugView::Normals;
    const Image plain = renderScene(s);
    s.objects[0].normalMap.image = "tilt_x_normal.png";
    const Image mapped = renderScene(s);
    const glm::vec3 n = glm::vec3(191, 128, 238) / 255.0f * 2.0f - 1.0f;
    const glm::vec3 world = glm::normalize(n.x * glm::vec3(1, 0, 0) + n.y * glm::vec3(0, 0, 1) + n.z * glm::vec3(0, -1, 0));
    const std::uint8_t* c = mapped.texel(32, 24);
    for (int k = 0; k < 3; ++k) CHECK(std::abs(int(c[k]) - int(std::lround(255 * (world[k] * 0.5f + 0.5f)))) <= 1);
    CHECK(int(plain.texel(32, 24)[0]) == 128);  // unmapped: N = -y, red 0.5
}

TEST_CASE("a normal map's y: up is +v, down flips it", "[detail][pixels]") {
    writeSolid("tilt_y_normal.png", 128, 191, 238);  // toward +Y
    const Scene lightAbove = facingPlane({0, -4, 6});
    Scene up = lightAbove, down = lightAbove;
    up.objects[0].normalMap.image = down.objects[0].normalMap.image = "tilt_y_normal.png";
    down.objects[0].normalMap.yDown = true;
    const double p = centre(renderScene(lightAbove)), u = centre(renderScene(up)), d = centre(renderScene(down));
    INFO("plain " << p << ", y up " << u << ", y down " << d);
    CHECK(u > p + 20);  // +v is world +z on this plane: toward the light
    CHECK(d < p - 20);
}

TEST_CASE("bump mode tilts the normal by the height field's slope", "[detail][pixels]") {
    // g rises along u: g = x / 63 over 64 texels, so dg/du = 64/63 away from the wrap.
    HeightImage ramp;
    ramp.width = 64, ramp.height = 4;
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 64; ++x) ramp.g.push_back(float(x) / 63.0f);
    REQUIRE(writeHeightPng16(detailDir() + "/ramp_height.png", ramp).empty());
    const Scene plain = facingPlane({-6, -4, 0});
    Scene bump = plain;
    bump.objects[0].heightMap = {"ramp_height.png", 0.4f, HeightMode::Bump};
    const double p = centre(renderScene(plain)), b = centre(renderScene(bump));
    INFO("plain " << p << ", bumped " << b);
    CHECK(b > p + 10);  // the surface rises toward +x, so it faces -x, toward the light
    // N' = normalize(N - h g_u / a T): h = 0.4, a = |dP/du| = 2, g_u = 64/63.
    const float tilt = 0.4f * (64.0f / 63.0f) / 2.0f;
    CHECK(std::fabs(b - expectedCentre(plain, glm::vec3(-tilt, -1, 0))) <= 1.5);
    // Scale 0 is no map, byte for byte.
    Scene none = bump;
    none.objects[0].heightMap.scale = 0;
    CHECK(renderScene(none).rgba == renderScene(plain).rgba);
}

TEST_CASE("parallax occlusion mapping of a constant field shows the texture where the raised surface is", "[detail][pixels]") {
    // g = 1 everywhere: the true surface is the plane moved h toward the camera, so POM must draw
    // the checker where a plane drawn at that height draws it (inside the drawn outline).
    HeightImage top;
    top.width = top.height = 4;
    top.g.assign(16, 1.0f);
    REQUIRE(writeHeightPng16(detailDir() + "/top_height.png", top).empty());
    Scene s = facingPlane({0, -10, 0});
    s.render.width = 96, s.render.height = 96;
    s.camera.position = {1.2f, -3, 0.9f};  // off axis: the shift is visible
    s.light.ambient = glm::vec3(1);
    s.objects[0].material.kd = 0;
    s.objects[0].texture.type = TextureType::Image;
    s.objects[0].texture.image = "checker.png";
    s.objects[0].texture.scale = {2, 2};
    Scene pom = s;
    pom.objects[0].heightMap = {"top_height.png", 0.25f, HeightMode::Parallax};
    Scene raised = s;
    raised.objects[0].position = {0, -0.25f, 0};  // the plane's normal is -y after its rotation
    const Image a = renderScene(pom), b = renderScene(raised), c = renderScene(s);
    // Compare where both draw the plane, away from the outline.
    int same = 0, differs = 0, movedFromFlat = 0;
    for (int y = 30; y < 66; ++y)
        for (int x = 30; x < 66; ++x) {
            const int d = std::abs(int(a.texel(x, y)[1]) - int(b.texel(x, y)[1]));
            (d <= 8 ? same : differs)++;
            movedFromFlat += std::abs(int(a.texel(x, y)[1]) - int(c.texel(x, y)[1])) > 8;
        }
    INFO("same " << same << ", differs " << differs << ", differs from the unmapped plane " << movedFromFlat);
    CHECK(differs <= same / 50);     // POM matches the raised plane but at the checker's edges
    CHECK(movedFromFlat > 100);      // and the shift is real
}

// ---------------------------------------------------------------------------------------------
// MTL files

TEST_CASE("MTL norm, map_Bump/bump with -bm and disp become the mesh's maps", "[detail][mtl]") {
    // The library's images stand in for the maps: only their names matter here.
    test::writeTextFile("detail_models/maps.mtl",
                        "newmtl a\nKd 1 1 1\nnorm -bm 0.5 uvgrid.png\nmap_Bump -bm 2 checker.png\n"
                        "newmtl b\nKd 1 1 1\nbump -bm 0.7 -s 2 2 wall_normal.png\n"
                        "newmtl c\nKd 1 1 1\ndisp checker.png\n"
                        "newmtl d\nKd 1 1 1\nmap_Bump missing_height.png\n");
    test::writeTextFile("detail_models/wall_normal.png", "");  // found by name; never decoded here
    const std::string obj = test::writeTextFile(
        "detail_models/maps.obj", "mtllib maps.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                  "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 3/3 2/2 1/1\nusemtl c\nf 1/1 3/3 2/2\n"
                                  "usemtl d\nf 2/2 1/1 3/3\n");
    Result<Model> m = loadModel(obj);
    REQUIRE(m);
    REQUIRE(m->materials.size() == 4);
    const ModelMaterial &a = m->materials[0], &b = m->materials[1], &c = m->materials[2], &d = m->materials[3];
    CHECK(a.normalMapPath == TextureLibrary::libraryDir() + "/uvgrid.png");
    CHECK(a.normalStrength == 0.5f);
    CHECK(a.heightMapPath == TextureLibrary::libraryDir() + "/checker.png");  // a height: its name says nothing else
    CHECK(a.heightScale == 0.1f);                                            // 0.05 * -bm
    CHECK(a.heightMode == HeightMode::Bump);
    // Blender writes normal maps as map_Bump (or bump): the name decides.
    CHECK(fs::path(b.normalMapPath).filename() == "wall_normal.png");
    CHECK(b.normalStrength == 0.7f);
    CHECK(b.heightMapPath.empty());
    CHECK(c.heightMode == HeightMode::Displace);
    CHECK(c.heightMapPath == TextureLibrary::libraryDir() + "/checker.png");
    CHECK(d.heightMapPath.empty());
    bool warnedMissing = false, warnedScale = false;
    for (const std::string& w : m->warnings) {
        warnedMissing = warnedMissing || (w.find("missing_height.png not found") != std::string::npos &&
                                          w.find(":13: material d: bump map") != std::string::npos);
        warnedScale = warnedScale || w.find(":7: bump options not applied: -s/-o") != std::string::npos;
    }
    CHECK(warnedMissing);
    CHECK(warnedScale);

    // Read with texture coordinates: every part has its MikkTSpace tangents.
    for (const ModelPart& p : m->levels[0].parts) CHECK(p.mesh.tangents.size() == p.mesh.positions.size());
    Result<Model> bare = loadModel(test::writeTextFile("detail_models/bare.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    REQUIRE(bare);
    CHECK(bare->levels[0].parts[0].mesh.tangents.empty());  // none to read maps through: none computed

    // The part draws with them; a scene's own normal_map replaces the MTL's.
    Object o;
    o.shape = Shape::Mesh;
    o.fileMaterial = o.fileTexture = true;
    const Object part = meshPartObject(o, *m, ModelPart{Mesh{}, 0});
    CHECK(part.normalMap.image == a.normalMapPath);
    CHECK(part.normalMap.strength == 0.5f);
    CHECK(part.heightMap.image == a.heightMapPath);
    CHECK(part.heightMap.scale == 0.1f);
    o.normalMap.image = "bricks_normal.png";
    CHECK(meshPartObject(o, *m, ModelPart{Mesh{}, 0}).normalMap.image == "bricks_normal.png");
}

// ---------------------------------------------------------------------------------------------
// The library's maps

TEST_CASE("gen-textures' normal maps are their height fields' exact normals, and assets/textures holds them", "[detail][texgen]") {
    const DetailMaps maps = generateDetailMaps();
    REQUIRE(maps.normals.size() == 2);
    REQUIRE(maps.heights.size() == 2);
    for (std::size_t m = 0; m < 2; ++m) {
        const Image& n = maps.normals[m].image;
        const HeightImage& h = maps.heights[m].height;
        INFO(maps.normals[m].name);
        REQUIRE(n.width == h.width);
        // The baked slopes integrate to the height field: along every row, the trapezoid sum of
        // dg/dx read back from the normals (n = normalize(-k dg/du, -k dg/dv, 1)) follows g itself
        // to within the normals' 8-bit rounding. Differences of g would not do: the bevels are a
        // few texels wide, where differences are not the gradient.
        const float k = kDetailBakeScale / kDetailBakeSize * float(h.width);  // per texel
        auto slopeX = [&](int x, int y) {
            const std::uint8_t* t = n.texel(x, y);
            const glm::vec3 v = glm::vec3(t[0], t[1], t[2]) / 255.0f * 2.0f - 1.0f;
            return -v.x / (k * v.z);
        };
        double worst = 0, highest = 0;
        for (int y = 0; y < h.height; y += 3) {
            // (rows through a joint along x are flat or one long bevel: both integrate)
            double sum = 0;
            for (int x = 1; x < h.width; ++x) {
                const double a = slopeX(x - 1, y), b = slopeX(x, y);
                sum += 0.5 * (a + b);
                // Each bevel on its own: where the map is flat the sum restarts from g itself.
                if (std::fabs(a) < 0.01 && std::fabs(b) < 0.01) sum = h.at(x, y) - h.at(0, y);
                worst = std::max(worst, std::fabs(sum - (h.at(x, y) - h.at(0, y))));
                highest = std::max(highest, double(h.at(x, y)));
            }
        }
        // The bevels' corners (where the nearest joint turns from x to y) put a kink within a
        // texel, which the trapezoid misses by up to half a texel's slope (0.1); a wrong factor
        // or sign would miss by the relief's whole height (0.8).
        CHECK(worst < 0.2);
        CHECK(highest > 0.7);  // the relief is there
        CHECK(h.bits == 16);
        // The committed files are this output (16 bits for the height).
        const Result<HeightImage> committed = loadHeightImage(test::sourcePath("assets/textures/" + maps.heights[m].name));
        REQUIRE(committed.ok());
        CHECK(committed->bits == 16);
        CHECK(committed->g.size() == h.g.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < h.g.size(); ++i) differ += std::fabs(committed->g[i] - h.g[i]) > 0.6f / 65535.0f;
        CHECK(differ == 0);
        const Result<Image> normal = loadImage(test::sourcePath("assets/textures/" + maps.normals[m].name));
        REQUIRE(normal.ok());
        CHECK(normal->rgba == n.rgba);
    }
}
