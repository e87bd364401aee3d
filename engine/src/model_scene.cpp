// The scene made around a model opened directly (issue 28 §1): `texview MODEL`, `texview render
// MODEL -o OUT.png`, `texview bench MODEL`. Written as a scene document and read through
// parseScene, so --set, validation and the mesh's loading are the scene file's own.
#include <texview/model_import.h>

#include "json_read.h"

#include <texview/fileio.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

namespace texview {

namespace {

json::Json vec3(glm::vec3 v) { return json::Json::array({v.x, v.y, v.z}); }

// The camera direction of Blender's default scene (its camera at (7.36, -6.93, 4.96) looking at
// the origin): front right, 28 degrees above the ground.
const glm::vec3 kViewDirection = glm::normalize(glm::vec3(7.36f, -6.93f, 4.96f));
constexpr float kFovYDeg = 40;

// The light to the camera's upper left: 35 degrees further round to its left, 50 above the ground.
glm::vec3 lightDirection() {
    const float azimuth = std::atan2(kViewDirection.y, kViewDirection.x) - glm::radians(35.0f);
    const float elevation = glm::radians(50.0f);
    return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

}  // namespace

Result<Scene> sceneAroundModel(const std::string& path, const std::vector<std::string>& overrides) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path absolute = fs::absolute(path, ec);
    const std::string file = ec ? path : absolute.string();
    // The up axis the model is drawn with: its format's default, or what --set gives objects[1]
    // ("up": "z" for a z-up OBJ), learnt from the same overrides on a bare scene of the two objects.
    char up = defaultUpAxis(path);
    Result<Scene> probe = Result<Scene>::failure("");
    if (!overrides.empty()) {
        json::Json bare;
        bare["objects"] = json::Json::array({json::Json{{"shape", "plane"}}, json::Json{{"shape", "mesh"}, {"file", file}}});
        probe = parseScene(bare.dump(), path, fs::path(path).parent_path().string(), overrides);
        if (probe && probe->objects.size() > 1) up = probe->objects[1].up;
    }
    // Read here, so a broken model's message is its own ("m.ply: ..."), and held while the scene
    // reads it again (the cache returns this one), read with that axis: its positions are the
    // scene's frame already (texview/model.h).
    Result<std::shared_ptr<const Model>> model = loadModelCached(path, Object().creaseDeg, up);
    if (!model) return Result<Scene>::failure(model.error());
    const Model& m = **model;

    // Bounds in the scene's frame, file units.
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const ModelPart& part : m.levels[0].parts)
        for (const glm::vec3& p : part.mesh.positions) {
            const glm::vec3 f = m.centre + m.halfExtent * p;
            lo = glm::min(lo, f);
            hi = glm::max(hi, f);
        }
    const glm::vec3 centre = (lo + hi) * 0.5f;
    float radius = 0.5f * glm::length(hi - lo);
    if (!(radius > 0) || !std::isfinite(radius)) radius = 1;

    // The bounding sphere fits the vertical field of view (the narrower one of a landscape frame)
    // with a tenth to spare.
    const float distance = 1.1f * radius / std::sin(glm::radians(0.5f * kFovYDeg));
    const glm::vec3 eye = centre + kViewDirection * distance;
    const float groundHalf = 4 * radius;

    json::Json doc;
    doc["camera"] = {{"position", vec3(eye)}, {"target", vec3(centre)}, {"up", vec3({0, 0, 1})},
                     {"fov_y_deg", kFovYDeg}, {"near", 0.02f * distance}, {"far", distance + 8 * radius}};
    doc["light"] = {{"position", vec3(centre + lightDirection() * (1.5f * distance))},
                    {"color", vec3({1, 1, 1})},
                    {"intensity", 1},
                    {"ambient", vec3({0.2f, 0.2f, 0.2f})},
                    {"shadows", true}};  // SPEC §9: a new scene casts shadows
    doc["render"] = {{"background", vec3({0.32f, 0.34f, 0.37f})}};
    json::Json ground = {{"name", "ground"},
                         {"shape", "plane"},
                         {"segments", 1},
                         // A hair under the model's lowest point, so a flat bottom does not z-fight.
                         {"position", vec3({centre.x, centre.y, lo.z - 0.002f * radius})},
                         {"scale", vec3({groundHalf, groundHalf, 1})},
                         {"material", {{"color", vec3({0.6f, 0.6f, 0.6f})}, {"ka", 1}, {"kd", 0.8f}, {"ks", 0}, {"shininess", 8}}}};
    json::Json object = {{"name", fs::path(path).filename().string()},
                         {"shape", "mesh"},
                         {"file", file}};
    doc["objects"] = json::Json::array({ground, object});
    return parseScene(doc.dump(), path, fs::path(path).parent_path().string(), overrides);
}

Result<Scene> openSceneOrModel(const std::string& path, const std::vector<std::string>& overrides) {
    if (isModelPath(path)) return sceneAroundModel(path, overrides);
    Result<Scene> scene = loadScene(path, overrides);
    if (scene || !regularFileProblem(path).empty()) return scene;
    // A file that is JSON, or starts as a JSON document would, is a scene file with a fault: the
    // scene reader's message stands. Anything else is most likely neither: say what it could be.
    std::string text;
    if (!readFileBytes(path, text, std::size_t(1) << 30).empty()) return scene;
    const std::size_t first = text.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && (text[first] == '{' || text[first] == '[')) return scene;
    json::Json any;
    std::string syntax;
    if (json::parse(text, any, syntax)) return scene;
    std::string exts;
    for (const std::string& e : modelExtensions()) exts += (exts.empty() ? "" : " ") + e;
    return Result<Scene>::failure(oneLine(path) + ": neither a scene file (not JSON: " +
                                  scene.error().substr(std::min(scene.error().size(), oneLine(path).size() + 2)) +
                                  ") nor a model (" + exts + ")");
}

}  // namespace texview
