// The viewer's edits: objects added, duplicated and deleted, the camera framed or reset, the
// camera path recorded and played; and the check that every edit passes before the engine sees it.
#include "viewer_state.h"

#include <texview/mesh.h>
#include <texview/model.h>

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace texview::app {

namespace {

std::string positionText(glm::vec3 p) {
    char text[96];
    std::snprintf(text, sizeof text, "(%.3g, %.3g, %.3g)", double(p.x), double(p.y), double(p.z));
    return text;
}

// The world-space box around an object's [-1,1]^3 (a mesh's fitted box; a plane is flat).
AddedBox worldBox(const Object& o) {
    const glm::mat4 world = worldFromObject(o);
    const float z = o.shape == Shape::Plane ? 0.0f : 1.0f;
    AddedBox b{glm::vec3(1e30f), glm::vec3(-1e30f)};
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 p = glm::vec3(world * glm::vec4((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? z : -z, 1));
        b.lo = glm::min(b.lo, p);
        b.hi = glm::max(b.hi, p);
    }
    return b;
}

bool overlap(const AddedBox& a, const AddedBox& b) {
    return glm::all(glm::lessThan(a.lo, b.hi)) && glm::all(glm::lessThan(b.lo, a.hi));
}

}  // namespace

// Step 3b: every edit is checked before the engine sees it. A value that breaks a rule (a scale
// typed as 0, a fov of 180, more triangles than a frame holds) is refused with the field named,
// and the last valid scene comes back, so no singular or NaN transform reaches the renderer.
void guardEdits(Viewer& v) {
    if (v.edits == v.editsChecked) return;
    v.editsChecked = v.edits;
    if (std::string invalid = validate(v.scene); !invalid.empty()) {
        v.error("edit refused: " + invalid);
        v.scene = v.lastValidScene;
    } else {
        v.lastValidScene = v.scene;
    }
}

void Viewer::addObject(Shape shape) {
    Object o;
    o.shape = shape;
    o.name = std::string(toString(shape)) + " " + std::to_string(scene.objects.size());
    o.autoSegments = shape == Shape::Sphere || shape == Shape::Cylinder;
    o.segments = shape == Shape::Cube ? 4 : shape == Shape::Plane ? 8 : 32;
    // Far enough that the unit-sized shape fills about a third of the view's height.
    const Camera& c = camera.camera();
    float dist = std::max(1.0f / (std::tan(glm::radians(c.fovYDeg) * 0.5f) * 0.35f), 2 * c.near);
    o.position = placeAdded(o, c.position + camera.forward() * dist);
    scene.objects.push_back(o);
    selected = int(scene.objects.size()) - 1;
    markDirty();
    info("added " + o.name + " at " + positionText(o.position));
}

bool Viewer::addMesh(const std::string& given) {
    namespace fs = std::filesystem;
    // Stored relative to the scene's folder where that finds the file (Save rewrites it for the
    // folder it saves to), else as typed: a library name, or an absolute path.
    std::error_code ec;
    std::string stored = given;
    if (fs::is_regular_file(given, ec)) {
        const fs::path abs = fs::absolute(given).lexically_normal();
        const fs::path base = fs::absolute(scene.sourceDir.empty() ? fs::current_path() : fs::path(scene.sourceDir));
        const fs::path rel = abs.lexically_relative(base.lexically_normal());
        stored = rel.empty() ? abs.string() : rel.string();
    }
    const std::string path = resolveModelPath(stored, scene.sourceDir);
    if (path.empty()) {
        error("mesh " + given + ": no such file (looked in " +
              (scene.sourceDir.empty() ? std::string("the current folder") : scene.sourceDir) + " and " +
              modelLibraryDir() + "); the scene is unchanged");
        return false;
    }
    Object o;
    o.shape = Shape::Mesh;
    o.file = stored;
    o.autoSegments = true;
    o.up = defaultUpAxis(stored);  // as a scene file's mesh without "up" (docs/scene-format.md); the panel flips it
    o.fileMaterial = o.fileTexture = true;
    Result<std::shared_ptr<const Model>> model = loadModelCached(path, o.creaseDeg, o.up);
    if (!model) {
        error(model.error() + " (the scene is unchanged)");
        return false;
    }
    o.model = *model;
    for (const std::string& w : o.model->warnings) error("warning: " + w);
    o.name = fs::path(given).stem().string() + " " + std::to_string(scene.objects.size());
    // Sized as the primitives are added (the fitted [-1,1]^3 at unit scale), its box's centre
    // where they stand: world = position + (centre + halfExtent p) * scale.
    const float s = 1.0f / o.model->halfExtent;
    o.scale = glm::vec3(s);
    const Camera& c = camera.camera();
    const float dist = std::max(1.0f / (std::tan(glm::radians(c.fovYDeg) * 0.5f) * 0.35f), 2 * c.near);
    o.position = placeAdded(o, c.position + camera.forward() * dist - o.model->centre * s);
    scene.objects.push_back(o);
    selected = int(scene.objects.size()) - 1;
    markDirty();
    info("mesh " + stored + ": " + std::to_string(o.model->triangleCount()) + " triangles, " +
         std::to_string(o.model->materials.size()) + " material(s), " + std::to_string(o.model->levels.size()) +
         " levels, added at " + positionText(o.position));
    return true;
}

void Viewer::duplicateSelected() {
    if (selected < 0 || selected >= int(scene.objects.size())) return;
    Object copy = scene.objects[selected];
    copy.position = placeAdded(copy, copy.position + camera.right() * (objectBounds(copy).radius * 2.2f));
    copy.name = (copy.name.empty() ? std::string(toString(copy.shape)) : copy.name) + " copy";
    scene.objects.push_back(copy);
    selected = int(scene.objects.size()) - 1;
    markDirty();
}

void Viewer::deleteSelected() {
    if (selected < 0 || selected >= int(scene.objects.size())) return;
    scene.objects.erase(scene.objects.begin() + selected);
    selected = -1;
    texturePathFor = -2;
    markDirty();
}


// In front of the camera, or the nearest spot beside it in the view plane (right, left, above,
// below...) where o's box meets none of the objects added since the scene was opened, so each one
// added is seen apart from the last rather than inside it; spots whose centre stays in the part of
// the window the panels leave free come first. The scene's own objects may stand there: the spot
// is where the user looks. Records where it went.
glm::vec3 Viewer::placeAdded(const Object& o, glm::vec3 wanted) {
    Object probe = o;
    probe.position = wanted;
    const AddedBox box = worldBox(probe);
    const glm::vec3 half = (box.hi - box.lo) * 0.5f, centre = (box.lo + box.hi) * 0.5f;
    const glm::vec3 right = camera.right(), up = glm::cross(right, camera.forward());
    // The box's half width across the view and half height up it: one step apart, they touch.
    const float stepX = 2.1f * glm::dot(glm::abs(right), half), stepY = 2.1f * glm::dot(glm::abs(up), half);
    struct Spot {
        glm::vec3 shift;
        float distance;
        bool inView;
    };
    std::vector<Spot> spots;
    const ImGuiIO& io = ImGui::GetIO();
    const ImVec4 free = freeRect();
    for (int j = -3; j <= 3; ++j)
        for (int i = -5; i <= 5; ++i) {
            const glm::vec3 shift = right * (float(i) * stepX) + up * (float(j) * stepY);
            const glm::vec4 p = projectToWindow(camera.camera(), io.DisplaySize.x, io.DisplaySize.y, centre + shift);
            const bool inView = p.w > 0 && p.x >= free.x && p.x <= free.z && p.y >= free.y && p.y <= free.w;
            spots.push_back({shift, std::hypot(float(i), 1.5f * float(j)), inView});  // beside before above
        }
    std::stable_sort(spots.begin(), spots.end(), [](const Spot& a, const Spot& b) {
        return a.inView != b.inView ? a.inView : a.distance < b.distance;
    });
    glm::vec3 chosen(0);
    for (const Spot& s : spots) {
        const AddedBox moved{box.lo + s.shift, box.hi + s.shift};
        if (std::none_of(placed.begin(), placed.end(), [&](const AddedBox& b) { return overlap(b, moved); })) {
            chosen = s.shift;
            break;
        }
    }
    placed.push_back({box.lo + chosen, box.hi + chosen});
    return wanted + chosen;
}

void Viewer::togglePanelFold() {
    const bool fold = !(editorFolded && viewFolded);
    editorFolded = viewFolded = fold;
}

float Viewer::freeWidthFraction() const {
    const float w = ImGui::GetIO().DisplaySize.x;
    if (w <= 0) return 1;
    const ImVec4 free = freeRect();
    return std::clamp((w - 2 * std::max(free.x, w - free.z)) / w, 0.25f, 1.0f);
}

// F frames into the part of the window the panels leave free (they stand one on each side, so
// that part is about the centre): the bounding sphere fits its width as well as the height.
void Viewer::frameSelection() {
    float aspect = (fb.height > 0 ? float(fb.width) / float(fb.height) : 16.0f / 9) * freeWidthFraction();
    if (selected >= 0 && selected < int(scene.objects.size()))
        camera.frame(objectBounds(scene.objects[selected]), aspect);
    else
        camera.frame(sceneBounds(scene), aspect);
    playing = false;
}

void Viewer::resetCamera() {
    camera.setCamera(scene.camera);
    playing = false;
}

glm::vec3 Viewer::pivot() const {
    if (selected >= 0 && selected < int(scene.objects.size())) return scene.objects[selected].position;
    return camera.camera().target;
}

void Viewer::toggleRecording() {
    if (!recording) {
        path.keyframes.clear();
        recording = true;
        playing = false;
        recordStartS = nowS();
        lastKeyS = -1;
        info("recording the camera path (R stops)");
        return;
    }
    const Camera& c = camera.camera();
    double t = std::round((nowS() - recordStartS) * 1000) / 1000;
    if (path.keyframes.empty() || t > path.keyframes.back().timeS)
        path.keyframes.push_back({t, c.position, c.target, c.up, c.fovYDeg});
    recording = false;
    pathUnsaved = !path.keyframes.empty();
    char text[160];
    std::snprintf(text, sizeof text, "recorded %zu keyframes over %.1f s (save it in the Camera panel, P plays it)",
                  path.keyframes.size(), pathDuration(path));
    info(text);
}

void Viewer::togglePlayback() {
    if (playing) {
        playing = false;
        info("path playback stopped");
        return;
    }
    if (path.keyframes.empty()) {
        error("no camera path to play: record one with R or load one in the Camera panel");
        return;
    }
    if (recording) toggleRecording();
    playing = true;
    playStartS = nowS();
}

}  // namespace texview::app
