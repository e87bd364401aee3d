#include "document.h"

#include <texview/fileio.h>
#include <texview/texture.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace texview::app {

namespace fs = std::filesystem;

namespace {

bool sameFile(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    return fs::equivalent(a, b, ec);
}

std::string stateDir() {
    const char* xdg = std::getenv("XDG_STATE_HOME");
    if (xdg && *xdg == '/') return std::string(xdg) + "/texview";
    const char* home = std::getenv("HOME");
    return std::string(home && *home ? home : "/tmp") + "/.local/state/texview";
}

}  // namespace

Scene withImagePathsFor(const Scene& scene, const std::string& newDir) {
    Scene out = scene;
    const fs::path dir = fs::absolute(fs::path(newDir));
    for (Object& o : out.objects) {
        if (o.texture.type != TextureType::Image || fs::path(o.texture.image).is_absolute()) continue;
        const std::string resolved = TextureLibrary::resolve(o.texture.image, scene.sourceDir);
        if (resolved.empty() || sameFile(TextureLibrary::resolve(o.texture.image, dir.string()), resolved)) continue;
        o.texture.image = fs::relative(fs::absolute(resolved), dir).string();
    }
    return out;
}

std::string Document::open(const std::string& file) {
    Result<Scene> loaded = loadScene(file);
    if (!loaded) return loaded.error();
    reset(std::move(*loaded), file);
    return "";
}

void Document::reset(Scene s, const std::string& file) {
    scene = std::move(s);
    path = file;
    dirty = false;
    lastAutosaveS_ = -1e300;
}

std::string Document::edited() {
    if (std::string invalid = validate(scene); !invalid.empty()) return invalid;
    dirty = true;
    return "";
}

std::string Document::save() {
    if (path.empty()) return "save: the scene has no file yet (use Save as)";
    return saveAs(path);
}

std::string Document::saveAs(const std::string& file) {
    if (file.empty()) return "save: no file name given";
    if (std::string invalid = validate(scene); !invalid.empty()) return "save: " + invalid;
    const std::string newDir = fs::absolute(fs::path(file)).parent_path().string();
    Scene toSave = withModelsRelativeTo(withImagePathsFor(scene, newDir), newDir);
    if (std::string err = saveScene(file, toSave); !err.empty()) return err;
    discardRecovery();  // the old name's (or the untitled) recovery file is now stale
    toSave.sourceDir = newDir;
    scene = std::move(toSave);
    path = file;
    dirty = false;
    discardRecovery();
    return "";
}

std::string Document::recoveryPathFor(const std::string& scenePath) {
    if (scenePath.empty()) return stateDir() + "/untitled.recovery.json";
    const fs::path p(scenePath);
    return (p.parent_path() / ("." + p.filename().string() + ".recovery.json")).string();
}

std::string Document::recoveryPath() const { return recoveryPathFor(path); }

std::string Document::autosave(double nowS, bool& wrote, double intervalS) {
    wrote = false;
    if (!dirty || nowS - lastAutosaveS_ < intervalS) return "";
    lastAutosaveS_ = nowS;
    const std::string file = recoveryPath();
    const fs::path dir = fs::path(file).parent_path();
    std::error_code ec;
    if (path.empty()) fs::create_directories(dir, ec);
    // Image paths relative to where the recovery file lies, so they resolve when it is read.
    const std::string at = dir.empty() ? "." : dir.string();
    const std::string text = sceneToJson(withModelsRelativeTo(withImagePathsFor(scene, at), at));
    if (std::string err = writeFileAtomic(file, text.data(), text.size()); !err.empty()) return "autosave: " + err;
    wrote = true;
    return "";
}

Result<Scene> Document::findRecovery(const std::string& scenePath) {
    const std::string file = recoveryPathFor(scenePath);
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(file, ec))) return Result<Scene>::failure("");
    return loadScene(file);  // sourceDir: the recovery file's folder, which its paths are written for
}

void Document::restore(Scene recovered) {
    scene = std::move(recovered);
    dirty = true;
}

void Document::discardRecovery() const {
    std::error_code ec;
    fs::remove(recoveryPath(), ec);
}

// The viewer's start scene where assets/scenes/default.json is missing: a floor, a ball and a box,
// under a light that casts shadows (SPEC §9: the viewer's new scenes cast shadows).
Scene builtinScene() {
    Scene s;
    s.camera.position = {0, -5.5f, 2.6f};
    s.camera.target = {0, 0, -0.2f};
    s.camera.fovYDeg = 50;
    s.light.position = {4, -6, 8};
    s.light.shadows = true;  // SPEC §9: the viewer's new scenes cast shadows
    s.render.shading = Shading::Phong;
    s.render.background = {0.55f, 0.62f, 0.72f};
    Object floor;
    floor.name = "floor";
    floor.shape = Shape::Plane;
    floor.segments = 8;
    floor.position = {0, 0, -1};
    floor.scale = {6, 6, 1};
    floor.material.color = {0.9f, 0.9f, 0.9f};
    floor.texture.type = TextureType::Procedural;
    floor.texture.procedural.function = ProceduralFunction::Checker;
    floor.texture.procedural.frequency = 3;
    floor.texture.procedural.color0 = {0.9f, 0.9f, 0.88f};
    floor.texture.procedural.color1 = {0.35f, 0.4f, 0.5f};
    s.objects.push_back(floor);
    Object ball;
    ball.name = "marble ball";
    ball.shape = Shape::Sphere;
    ball.position = {-1.6f, 0, 0};
    ball.material.color = {1, 1, 1};
    ball.texture.type = TextureType::Procedural;
    ball.texture.procedural.function = ProceduralFunction::Marble;
    s.objects.push_back(ball);
    Object box;
    box.name = "wood box";
    box.shape = Shape::Cube;
    box.segments = 4;
    box.position = {1.6f, 0, -0.2f};
    box.rotationDeg = {0, 0, 30};
    box.scale = {0.8f, 0.8f, 0.8f};
    box.material.color = {1, 1, 1};
    box.texture.type = TextureType::Procedural;
    box.texture.procedural.function = ProceduralFunction::Wood;
    box.texture.procedural.color0 = {0.75f, 0.5f, 0.25f};
    box.texture.procedural.color1 = {0.45f, 0.25f, 0.1f};
    s.objects.push_back(box);
    return s;
}

}  // namespace texview::app
