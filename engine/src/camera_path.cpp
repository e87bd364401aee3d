#include <texview/camera_path.h>

#include "json_read.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace texview {

namespace {

using Json = texview::json::Json;

std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

// Collects the first error as "LABEL: json.path: message".
struct Checker {
    std::string label;
    std::string error;
    bool fail(const std::string& where, const std::string& what) {
        if (error.empty()) error = label + ": " + where + ": " + what;
        return false;
    }
};

bool readNumber(Checker& c, const Json& j, const std::string& where, double& out) {
    if (!j.is_number()) return c.fail(where, std::string("must be a number, got ") + j.type_name());
    out = j.get<double>();
    if (!std::isfinite(out)) return c.fail(where, "must be finite");
    return true;
}

bool readVec3(Checker& c, const Json& j, const std::string& where, glm::vec3& out) {
    if (!j.is_array() || j.size() != 3) return c.fail(where, "must be an array of 3 numbers");
    for (int i = 0; i < 3; ++i) {
        double v = 0;
        if (!readNumber(c, j[i], where + "[" + std::to_string(i) + "]", v)) return false;
        out[i] = float(v);
    }
    return true;
}

bool readKeyframe(Checker& c, const Json& j, const std::string& where, CameraKeyframe& k) {
    if (!j.is_object()) return c.fail(where, std::string("must be an object, got ") + j.type_name());
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string& key = it.key();
        if (key != "time" && key != "position" && key != "target" && key != "up" && key != "fov_y_deg")
            return c.fail(where + "." + key, "unknown key");
    }
    for (const char* required : {"time", "position", "target"})
        if (!j.contains(required)) return c.fail(where + "." + required, "is required");

    if (!readNumber(c, j["time"], where + ".time", k.timeS)) return false;
    if (k.timeS < 0) return c.fail(where + ".time", "must be >= 0, got " + fmt(k.timeS));
    if (!readVec3(c, j["position"], where + ".position", k.position)) return false;
    if (!readVec3(c, j["target"], where + ".target", k.target)) return false;
    if (j.contains("up") && !readVec3(c, j["up"], where + ".up", k.up)) return false;
    if (j.contains("fov_y_deg")) {
        double fov = 0;
        if (!readNumber(c, j["fov_y_deg"], where + ".fov_y_deg", fov)) return false;
        if (!(fov > 0 && fov < 180)) return c.fail(where + ".fov_y_deg", "must be in (0,180), got " + fmt(fov));
        k.fovYDeg = float(fov);
    }

    glm::vec3 view = k.target - k.position;
    if (glm::length(view) <= 1e-6f) return c.fail(where + ".target", "must differ from position");
    if (glm::length(k.up) <= 1e-6f) return c.fail(where + ".up", "must not be zero");
    if (glm::length(glm::cross(glm::normalize(view), glm::normalize(k.up))) < 1e-4f)
        return c.fail(where + ".up", "must not be parallel to the view direction");
    return true;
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
    if (!texview::json::parse(jsonText, root, parseError)) return Result<CameraPath>::failure(label + ": " + parseError);
    Checker c{label, {}};
    if (!root.is_object()) {
        c.fail("(root)", std::string("must be an object, got ") + root.type_name());
        return Result<CameraPath>::failure(c.error);
    }
    for (auto it = root.begin(); it != root.end(); ++it)
        if (it.key() != "keyframes") {
            c.fail(it.key(), "unknown key");
            return Result<CameraPath>::failure(c.error);
        }
    if (!root.contains("keyframes")) {
        c.fail("keyframes", "is required");
        return Result<CameraPath>::failure(c.error);
    }
    const Json& frames = root["keyframes"];
    if (!frames.is_array()) {
        c.fail("keyframes", std::string("must be an array, got ") + frames.type_name());
        return Result<CameraPath>::failure(c.error);
    }
    if (frames.empty()) {
        c.fail("keyframes", "must hold at least one keyframe");
        return Result<CameraPath>::failure(c.error);
    }

    CameraPath path;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        std::string where = "keyframes[" + std::to_string(i) + "]";
        CameraKeyframe k;
        if (!readKeyframe(c, frames[i], where, k)) return Result<CameraPath>::failure(c.error);
        if (!path.keyframes.empty() && k.timeS < path.keyframes.back().timeS) {
            c.fail(where + ".time", "must be >= " + fmt(path.keyframes.back().timeS) + " (the previous time), got " +
                                        fmt(k.timeS));
            return Result<CameraPath>::failure(c.error);
        }
        path.keyframes.push_back(k);
    }
    return path;
}

Result<CameraPath> loadCameraPath(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return Result<CameraPath>::failure(path + ": cannot open camera path file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) return Result<CameraPath>::failure(path + ": read error");
    return parseCameraPath(text.str(), path);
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
    glm::vec3 up = lerp(glm::normalize(a->up), glm::normalize(b->up), s);
    cam.up = glm::length(up) > 1e-4f ? glm::normalize(up) : a->up;
    // Interpolated position and target can meet when the keyframes swap them; keep a valid view.
    if (glm::length(cam.target - cam.position) <= 1e-6f) cam.target = cam.position + (a->target - a->position);
    return cam;
}

}  // namespace texview
