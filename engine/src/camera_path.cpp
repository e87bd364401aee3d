#include <texview/camera_path.h>

#include "json_node.h"
#include "json_read.h"
#include "scene_tables.h"

#include <texview/camera.h>
#include <texview/fileio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace texview {

namespace {

using Json = json::Json;
using detail::floatText;

// A keyframe is the scene file's camera without near and far: the same reader (Node) and the
// same rules (checkCamera), so a path and a scene accept the same cameras with the same words.
CameraKeyframe readKeyframe(const json::Node& n) {
    n.requireObject();
    n.checkKeys({"time", "position", "target", "up", "fov_y_deg"});
    for (const char* required : {"time", "position", "target"})
        if (!n.has(required)) json::fail(json::join(n.path(), required), "required");
    CameraKeyframe k;
    const json::Node time = n.child("time");
    k.timeS = time.number();
    if (k.timeS < 0) json::fail(time.path(), "must be >= 0, got " + json::shown(time.json()));
    k.position = n.child("position").vec<3>();
    k.target = n.child("target").vec<3>();
    if (n.has("up")) k.up = n.child("up").vec<3>();
    if (n.has("fov_y_deg")) k.fovYDeg = float(n.child("fov_y_deg").number());
    Camera camera;
    camera.position = k.position;
    camera.target = k.target;
    camera.up = k.up;
    camera.fovYDeg = k.fovYDeg;
    if (std::string invalid = checkCamera(camera, n.path()); !invalid.empty()) {
        const std::size_t colon = invalid.find(": ");
        json::fail(invalid.substr(0, colon), invalid.substr(colon + 2));
    }
    return k;
}

glm::vec3 lerp(glm::vec3 a, glm::vec3 b, float s) { return a + (b - a) * s; }

// The shortest decimal that reads back to the same float, so 0.1f is written as 0.1.
double shortest(float f) {
    char buf[32];
    auto end = std::to_chars(buf, buf + sizeof buf, f).ptr;
    return std::strtod(std::string(buf, end).c_str(), nullptr);
}

Json toJson(glm::vec3 v) { return Json::array({shortest(v.x), shortest(v.y), shortest(v.z)}); }

}  // namespace

Result<CameraPath> parseCameraPath(const std::string& jsonText, const std::string& label) {
    Json root;
    std::string parseError;
    if (!json::parse(jsonText, root, parseError)) return Result<CameraPath>::failure(label + ": " + oneLine(parseError));
    try {
        const json::Node n(root, "");
        if (!root.is_object()) json::failType("", "an object", root);
        n.checkKeys({"keyframes"});
        if (!n.has("keyframes")) json::fail("keyframes", "required");
        const json::Node frames = n.child("keyframes");
        if (!frames.json().is_array()) json::failType("keyframes", "an array", frames.json());
        if (frames.json().empty()) json::fail("keyframes", "must hold at least one keyframe");
        CameraPath path;
        for (std::size_t i = 0; i < frames.json().size(); ++i) {
            const json::Node frame(frames.json()[i], json::index("keyframes", i));
            CameraKeyframe k = readKeyframe(frame);
            if (!path.keyframes.empty() && k.timeS < path.keyframes.back().timeS)
                json::fail(json::join(frame.path(), "time"), "must be >= " + floatText(float(path.keyframes.back().timeS)) +
                                                                 " (the previous time), got " +
                                                                 json::shown(frame.json()["time"]));
            path.keyframes.push_back(k);
        }
        return path;
    } catch (const json::ReadError& e) {
        return Result<CameraPath>::failure(label + ": " + oneLine((e.path.empty() ? "" : e.path + ": ") + e.what));
    }
}

Result<CameraPath> loadCameraPath(const std::string& path) {
    std::string text;  // refuses a FIFO or a device before opening it, so loading never hangs
    if (std::string err = readFileBytes(path, text, std::size_t(64) << 20); !err.empty())
        return Result<CameraPath>::failure(err);
    return parseCameraPath(text, oneLine(path));
}

std::string cameraPathToJson(const CameraPath& path) {
    // One keyframe per line, so recorded paths diff and read well.
    std::string out = "{\"keyframes\": [\n";
    for (std::size_t i = 0; i < path.keyframes.size(); ++i) {
        const CameraKeyframe& k = path.keyframes[i];
        nlohmann::ordered_json j = {{"time", k.timeS},
                                    {"position", toJson(k.position)},
                                    {"target", toJson(k.target)},
                                    {"up", toJson(k.up)},
                                    {"fov_y_deg", shortest(k.fovYDeg)}};
        out += "  " + j.dump() + (i + 1 < path.keyframes.size() ? ",\n" : "\n");
    }
    return out + "]}\n";
}

std::string saveCameraPath(const std::string& filePath, const CameraPath& path) {
    if (path.keyframes.empty()) return filePath + ": camera path has no keyframes to save";
    std::string text = cameraPathToJson(path);
    return writeFileAtomic(filePath, text.data(), text.size());
}

double pathDuration(const CameraPath& path) { return path.keyframes.empty() ? 0.0 : path.keyframes.back().timeS; }

int pathFrameCount(const CameraPath& path, double fps) {
    const double frames = pathDuration(path) * fps;
    const double whole = std::round(frames);
    const double count = std::abs(frames - whole) <= 1e-9 * std::max(1.0, whole) ? whole : std::ceil(frames);
    return int(std::clamp(count, 1.0, double(std::numeric_limits<int>::max())));
}

Camera cameraAt(const CameraPath& path, double timeS, const Camera& base) {
    Camera cam = base;
    const std::vector<CameraKeyframe>& ks = path.keyframes;
    if (ks.empty()) return cam;

    // First keyframe strictly after t; t sits between its predecessor and it.
    auto next = std::upper_bound(ks.begin(), ks.end(), timeS,
                                 [](double t, const CameraKeyframe& k) { return t < k.timeS; });
    const CameraKeyframe* a;
    const CameraKeyframe* b;
    float s = 0;
    if (next == ks.begin()) {
        a = b = &ks.front();
    } else if (next == ks.end()) {
        a = b = &ks.back();
    } else {
        a = &*(next - 1);
        b = &*next;
        double span = b->timeS - a->timeS;
        s = span > 0 ? float((timeS - a->timeS) / span) : 1.0f;
    }

    cam.position = lerp(a->position, b->position, s);
    cam.target = lerp(a->target, b->target, s);
    cam.fovYDeg = a->fovYDeg + (b->fovYDeg - a->fovYDeg) * s;
    glm::vec3 up = lerp(glm::normalize(scaledUp(a->up)), glm::normalize(scaledUp(b->up)), s);
    cam.up = glm::length(up) > 1e-4f ? glm::normalize(up) : a->up;
    // Interpolated position and target can meet when the keyframes swap them; keep a valid view.
    if (glm::length(cam.target - cam.position) <= 1e-6f) cam.target = cam.position + (a->target - a->position);
    // An up that turns through the view direction (from [0,0,1] to [0,1,0] seen along [0,1,1])
    // is parallel to it halfway; no up is continuous there, so carry a keyframe's own (the nearer
    // first), or else the world axis furthest from the view, and the frame stays defined.
    if (!upFitsView(cam)) {
        const glm::vec3 view = glm::abs(cam.target - cam.position);
        const glm::vec3 axis = view.x <= view.y && view.x <= view.z ? glm::vec3(1, 0, 0)
                               : view.y <= view.z                    ? glm::vec3(0, 1, 0)
                                                                     : glm::vec3(0, 0, 1);
        for (glm::vec3 candidate : {s < 0.5f ? a->up : b->up, s < 0.5f ? b->up : a->up, axis}) {
            cam.up = glm::normalize(scaledUp(candidate));
            if (upFitsView(cam)) break;
        }
    }
    return cam;
}

}  // namespace texview
