#include <texview/camera_path.h>
#include <texview/renderer.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace texview;

namespace {

const char* kTwoKeys = R"({"keyframes": [
  {"time": 0, "position": [0,-10,0], "target": [0,0,0]},
  {"time": 2, "position": [4,-10,2], "target": [2,0,0], "up": [0,0,2], "fov_y_deg": 40}
]})";

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void spit(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

std::string parseError(const std::string& text) {
    Result<CameraPath> r = parseCameraPath(text, "p.json");
    REQUIRE_FALSE(r.ok());
    return r.error();
}

}  // namespace

TEST_CASE("camera path parses keyframes and their defaults", "[camera_path]") {
    Result<CameraPath> r = parseCameraPath(kTwoKeys, "p.json");
    REQUIRE(r.ok());
    REQUIRE(r->keyframes.size() == 2);
    const CameraKeyframe& a = r->keyframes[0];
    CHECK(a.timeS == 0);
    CHECK(a.position == glm::vec3(0, -10, 0));
    CHECK(a.up == glm::vec3(0, 0, 1));
    CHECK(a.fovYDeg == 60);
    const CameraKeyframe& b = r->keyframes[1];
    CHECK(b.up == glm::vec3(0, 0, 2));
    CHECK(b.fovYDeg == 40);
    CHECK(pathDuration(*r) == 2.0);
}

TEST_CASE("camera path samples linearly and clamps at the ends", "[camera_path]") {
    Result<CameraPath> r = parseCameraPath(kTwoKeys, "p.json");
    REQUIRE(r.ok());
    Camera base;
    base.near = 0.5f;
    base.far = 77;

    Camera mid = cameraAt(*r, 0.5, base);
    CHECK(mid.position.x == Approx(1.0));
    CHECK(mid.position.y == Approx(-10.0));
    CHECK(mid.position.z == Approx(0.5));
    CHECK(mid.target.x == Approx(0.5));
    CHECK(mid.fovYDeg == Approx(55.0));
    CHECK(glm::length(mid.up) == Approx(1.0));
    CHECK(mid.near == 0.5f);
    CHECK(mid.far == 77);

    Camera before = cameraAt(*r, -3, base);
    CHECK(before.position == glm::vec3(0, -10, 0));
    Camera after = cameraAt(*r, 99, base);
    CHECK(after.position == glm::vec3(4, -10, 2));
    CHECK(after.fovYDeg == 40);
    Camera atEnd = cameraAt(*r, 2.0, base);
    CHECK(atEnd.target == glm::vec3(2, 0, 0));

    CameraPath empty;
    Camera same = cameraAt(empty, 1, base);
    CHECK(same.position == base.position);
    CHECK(pathDuration(empty) == 0);
}

TEST_CASE("camera path keyframes with equal times jump without dividing by zero", "[camera_path]") {
    Result<CameraPath> r = parseCameraPath(R"({"keyframes": [
      {"time": 0, "position": [0,-1,0], "target": [0,0,0]},
      {"time": 1, "position": [0,-2,0], "target": [0,0,0]},
      {"time": 1, "position": [0,-8,0], "target": [0,0,0]},
      {"time": 3, "position": [0,-10,0], "target": [0,0,0]}]})",
                                           "p.json");
    REQUIRE(r.ok());
    Camera base;
    CHECK(cameraAt(*r, 0.999, base).position.y == Approx(-1.999));
    CHECK(cameraAt(*r, 1.0, base).position.y == Approx(-8.0));
    CHECK(cameraAt(*r, 2.0, base).position.y == Approx(-9.0));
}

TEST_CASE("camera path saves atomically and reloads to the same keyframes", "[camera_path]") {
    Result<CameraPath> r = parseCameraPath(kTwoKeys, "p.json");
    REQUIRE(r.ok());
    CameraPath path = *r;
    path.keyframes[1].timeS = 2.125;
    path.keyframes[1].position = {1.5f, -2.25f, 3.0f};

    std::string file = test::outPath("camera_path_roundtrip.json");
    std::filesystem::remove(file);
    REQUIRE(saveCameraPath(file, path) == "");
    Result<CameraPath> back = loadCameraPath(file);
    REQUIRE(back.ok());
    REQUIRE(back->keyframes.size() == 2);
    for (std::size_t i = 0; i < 2; ++i) {
        CHECK(back->keyframes[i].timeS == path.keyframes[i].timeS);
        CHECK(back->keyframes[i].position == path.keyframes[i].position);
        CHECK(back->keyframes[i].target == path.keyframes[i].target);
        CHECK(back->keyframes[i].up == path.keyframes[i].up);
        CHECK(back->keyframes[i].fovYDeg == path.keyframes[i].fovYDeg);
    }
    CHECK_FALSE(std::filesystem::exists(file + ".tmp"));

    // Refusing to save an empty path leaves the previous file as it was.
    std::string before = slurp(file);
    std::string err = saveCameraPath(file, CameraPath{});
    CHECK(err.find("no keyframes") != std::string::npos);
    CHECK(slurp(file) == before);
}

TEST_CASE("camera path errors name the file and the field", "[camera_path]") {
    CHECK(parseError("{\"keyframes\": [").rfind("p.json: line 1, column ", 0) == 0);
    CHECK(parseError("[]") == "p.json: must be an object, got array");
    CHECK(parseError("{}") == "p.json: keyframes: required");
    CHECK(parseError(R"({"keyframes": []})") == "p.json: keyframes: must hold at least one keyframe");
    CHECK(parseError(R"({"keyframes": [], "speed": 2})") == "p.json: speed: unknown key");
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [0,-1,0], "target": [0,0,0], "zoom": 1}]})") ==
          "p.json: keyframes[0].zoom: unknown key");
    CHECK(parseError(R"({"keyframes": [{"position": [0,-1,0], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].time: required");
    CHECK(parseError(R"({"keyframes": [{"time": "0", "position": [0,-1,0], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].time: must be a number, got string");
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [0,-1], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].position: must be an array of 3 numbers, got 2 elements");
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [0,-1,0], "target": [0,0,0], "fov_y_deg": 180}]})") ==
          "p.json: keyframes[0].fov_y_deg: must be in (0,180), got 180");
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [0,0,0], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].target: must differ from keyframes[0].position");
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [0,0,-1], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].up: must not be zero or parallel to the view direction (target - position)");
    CHECK(parseError(R"({"keyframes": [
        {"time": 1.5, "position": [0,-1,0], "target": [0,0,0]},
        {"time": 1.2, "position": [0,-1,0], "target": [0,0,0]}]})") ==
          "p.json: keyframes[1].time: must be >= 1.5 (the previous time), got 1.2");

    Result<CameraPath> missing = loadCameraPath(test::outPath("no_such_path.json"));
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.error().find("no_such_path.json: cannot open") != std::string::npos);

    std::string truncated = test::outPath("camera_path_truncated.json");
    spit(truncated, std::string(kTwoKeys).substr(0, 40));
    Result<CameraPath> bad = loadCameraPath(truncated);
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.error().find("camera_path_truncated.json: line ") != std::string::npos);
}

TEST_CASE("camera paths take the scene's camera rules, with the same tolerance", "[camera_path][hostile]") {
    // A camera at 3e38 made an infinite view vector; 1e30 away was reported as "up parallel".
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [3e38,0,0], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].position[0]: must be in [-1e+09,1e+09], got 3e+38");
    // The scene loader's tolerance (1e-6 on the sine of the angle): the old path loader refused
    // at 1e-4, so an up 0.001 off the view direction passed one and failed the other.
    const std::string nearlyParallel = R"({"keyframes": [{"time": 0, "position": [0,0,10], "target": [0,0,0], "up": [0.001,0,1]}]})";
    CHECK(parseCameraPath(nearlyParallel, "p.json").ok());
    CHECK(parseScene(R"({"camera": {"position": [0,0,10], "target": [0,0,0], "up": [0.001,0,1]}})", "s.json", "").ok());
    CHECK(parseError(R"({"keyframes": [{"time": 0, "position": [0,-1,0], "target": [0,0,0], "fov_y_deg": 0}]})") ==
          "p.json: keyframes[0].fov_y_deg: must be in (0,180), got 0");
    // Duplicate keys are refused, as in scene files.
    CHECK(parseError(R"({"keyframes": [{"time": 0, "time": 1, "position": [0,-1,0], "target": [0,0,0]}]})") ==
          "p.json: keyframes[0].time: duplicate key (line 1, column 28)");
}

TEST_CASE("hostile camera paths: deep nesting and huge numbers get one line naming the file", "[camera_path][hostile]") {
    // 100 000 nested arrays crashed the error path; the depth is refused before parsing.
    const std::string deep = "{\"keyframes\": " + std::string(100000, '[') + std::string(100000, ']') + "}";
    const std::string e = parseError(deep);
    CHECK(e == "p.json: line 1, column 46: nested deeper than 32 levels");
    // A number beyond a double is the parser's range error, with the file named and no exception text.
    const std::string big = parseError(R"({"keyframes": [{"time": 1e400, "position": [0,-1,0], "target": [0,0,0]}]})");
    CHECK(big.rfind("p.json: ", 0) == 0);
    CHECK(big.find("1e400") != std::string::npos);
    CHECK(big.find("json.exception") == std::string::npos);
}

TEST_CASE("an up that turns through the view direction keeps every frame valid", "[camera_path][hostile]") {
    // Issue 21, F4: from [0,-10,-10] the view is [0,1,1]; halfway from up [0,0,1] to [0,1,0] the
    // interpolated up is [0,0.5,0.5], parallel to it, and lookAt has no frame to give.
    Result<CameraPath> r = parseCameraPath(R"({"keyframes": [
      {"time": 0, "position": [0,-10,-10], "target": [0,0,0], "up": [0,0,1]},
      {"time": 1, "position": [0,-10,-10], "target": [0,0,0], "up": [0,1,0]}]})",
                                           "p.json");
    REQUIRE(r.ok());
    Scene s = test::tinyScene(64, 48);
    Object cube;
    cube.shape = Shape::Cube;
    s.objects.push_back(cube);
    Renderer renderer;
    Framebuffer fb;
    for (int i = 0; i <= 100; ++i) {
        const double t = i / 100.0;
        INFO("t = " << t);
        s.camera = cameraAt(*r, t, s.camera);
        REQUIRE(checkCamera(s.camera, "camera").empty());
        renderer.render(s, fb);
        std::size_t drawn = 0;
        for (int y = 0; y < fb.height; ++y)
            for (int x = 0; x < fb.width; ++x) drawn += fb.pixel(x, y) != glm::u8vec4(0, 0, 0, 255);
        CHECK(drawn > 20);
    }
    // Away from the turn the path is what it was: the keyframes' own up at the ends.
    CHECK(cameraAt(*r, 0, s.camera).up == glm::vec3(0, 0, 1));
    CHECK(cameraAt(*r, 1, s.camera).up == glm::vec3(0, 1, 0));
}

TEST_CASE("keyframes with a tiny or huge up interpolate to a finite up", "[camera_path][hostile]") {
    // normalize() of [1e-30,0,1e-30] underflows to NaN in float (issue 21, F3 along a path).
    Result<CameraPath> r = parseCameraPath(R"({"keyframes": [
      {"time": 0, "position": [0,-10,2], "target": [0,0,0], "up": [1e-30,0,1e-30]},
      {"time": 1, "position": [0,-10,2], "target": [0,0,0], "up": [0,1e20,1e20]}]})",
                                           "p.json");
    REQUIRE(r.ok());
    for (double t : {0.0, 0.25, 0.5, 1.0}) {
        INFO("t = " << t);
        const Camera c = cameraAt(*r, t, Camera{});
        CHECK(std::isfinite(c.up.x));
        CHECK(std::isfinite(c.up.y));
        CHECK(std::isfinite(c.up.z));
        CHECK(checkCamera(c, "camera").empty());
    }
}

TEST_CASE("an export's frames: k / fps for every time before the path's end", "[camera_path]") {
    const auto pathOf = [](double duration) {
        CameraPath p;
        p.keyframes.resize(duration > 0 ? 2 : 1);
        p.keyframes.back().timeS = duration;
        return p;
    };
    CHECK(pathFrameCount(pathOf(2), 30) == 60);       // t = 0 .. 59/30
    CHECK(pathFrameCount(pathOf(1.05), 10) == 11);    // 10.5 frames round up: t = 0 .. 1.0
    CHECK(pathFrameCount(pathOf(0.1), 30) == 3);      // 0.1 x 30 = 3.0000000000000004, counted as 3
    CHECK(pathFrameCount(pathOf(24), 29.97) == 720);  // 719.28
    CHECK(pathFrameCount(pathOf(0), 30) == 1);        // one keyframe: one frame
    CHECK(pathFrameCount(pathOf(1), 0.5) == 1);
    CHECK(pathFrameTime(0, 30) == 0);
    CHECK(pathFrameTime(59, 30) == 59.0 / 30);
    // The last frame's time is before the end, the next one's is not.
    for (double fps : {1.0, 10.0, 24.0, 29.97, 30.0, 60.0})
        for (double d : {0.1, 0.5, 1.0, 1.05, 2.0, 7.3}) {
            INFO(d << " s at " << fps << " fps");
            const int n = pathFrameCount(pathOf(d), fps);
            CHECK(pathFrameTime(n - 1, fps) < d + 1e-9);
            CHECK(pathFrameTime(n, fps) >= d - 1e-9);
        }
}
