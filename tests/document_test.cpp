// The viewer's document (app/document.h): open, save, save as with path rewriting, the dirty
// flag, validation of edits, autosave and recovery.
#include "document.h"

#include "support.h"

#include <catch2/catch.hpp>

#include <texview/image.h>
#include <texview/texture.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace texview;
using texview::app::Document;
namespace fs = std::filesystem;

namespace {

std::string docDir(const std::string& name) {
    const std::string dir = fs::absolute(test::outPath("document_" + name)).string();
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void spit(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

// A scene file in `dir` with one cube textured by tex/checker.png, which exists.
std::string texturedScene(const std::string& dir) {
    fs::create_directories(dir + "/tex");
    Image img(4, 4);
    REQUIRE(writePng(dir + "/tex/checker.png", img) == "");
    const std::string file = dir + "/scene.json";
    spit(file, R"({"objects": [{"shape": "cube", "texture": {"image": "tex/checker.png"}}]})");
    return file;
}

}  // namespace

TEST_CASE("document: open, edit, save and the dirty flag", "[document]") {
    const std::string dir = docDir("basic");
    const std::string file = texturedScene(dir);
    Document d;
    REQUIRE(d.open(file) == "");
    REQUIRE(d.path == file);
    REQUIRE_FALSE(d.dirty);
    d.scene.render.textures = false;
    REQUIRE(d.edited() == "");
    REQUIRE(d.dirty);
    REQUIRE(d.save() == "");
    REQUIRE_FALSE(d.dirty);
    REQUIRE_FALSE(loadScene(file)->render.textures);

    // A failed open leaves the document as it was.
    spit(dir + "/bad.json", R"({"render": {"width": 0}})");
    REQUIRE(d.open(dir + "/bad.json") == dir + "/bad.json: render.width: must be an integer in [1,16384], got 0");
    REQUIRE(d.path == file);

    // Untitled documents need Save as.
    Document untitled;
    untitled.reset(Scene{}, "");
    REQUIRE(untitled.save() == "save: the scene has no file yet (use Save as)");
}

TEST_CASE("document: an edit that breaks a rule is refused with the field named", "[document][validate]") {
    Document d;
    Object o;
    o.shape = Shape::Cube;
    d.reset(Scene{}, "");
    d.scene.objects.push_back(o);
    d.scene.objects[0].scale.x = 0;  // a slider dragged to zero: a singular transform
    REQUIRE(d.edited() == "objects[0].scale[0]: must be non-zero, got 0");
    REQUIRE_FALSE(d.dirty);
    d.scene.objects[0].scale.x = 1;
    d.scene.camera.fovYDeg = 180;
    REQUIRE(d.edited() == "camera.fov_y_deg: must be in (0,180), got 180");
    d.scene.camera.fovYDeg = 60;
    REQUIRE(d.edited() == "");
    REQUIRE(d.dirty);
}

TEST_CASE("document: save as rewrites relative image paths for the new folder", "[document]") {
    const std::string dir = docDir("saveas");
    const std::string file = texturedScene(dir + "/a");
    Document d;
    REQUIRE(d.open(file) == "");
    fs::create_directories(dir + "/b/deeper");
    const std::string moved = dir + "/b/deeper/copy.json";
    REQUIRE(d.saveAs(moved) == "");
    REQUIRE(d.path == moved);
    REQUIRE(d.scene.objects[0].texture.image == "../../a/tex/checker.png");
    REQUIRE(d.scene.sourceDir == dir + "/b/deeper");
    // The saved file loads and its texture resolves to the same file.
    Result<Scene> back = loadScene(moved);
    REQUIRE(back.ok());
    REQUIRE(fs::equivalent(TextureLibrary::resolve(back->objects[0].texture.image, back->sourceDir),
                           dir + "/a/tex/checker.png"));
}

TEST_CASE("document: autosave every interval while dirty, recovery, discard", "[document][recovery]") {
    const std::string dir = docDir("recovery");
    const std::string file = texturedScene(dir);
    Document d;
    REQUIRE(d.open(file) == "");
    bool wrote = true;
    REQUIRE(d.autosave(100, wrote) == "");
    REQUIRE_FALSE(wrote);  // nothing unsaved
    d.scene.render.shading = Shading::Gouraud;
    REQUIRE(d.edited() == "");
    REQUIRE(d.autosave(100, wrote) == "");
    REQUIRE(wrote);
    REQUIRE(d.recoveryPath() == dir + "/.scene.json.recovery.json");
    d.scene.render.shading = Shading::Flat;
    REQUIRE(d.autosave(100 + app::kAutosaveIntervalS - 1, wrote) == "");
    REQUIRE_FALSE(wrote);  // too soon
    REQUIRE(d.autosave(100 + app::kAutosaveIntervalS, wrote) == "");
    REQUIRE(wrote);

    // The next start finds it, with images resolving as the scene's do; the file itself is untouched.
    Result<Scene> found = Document::findRecovery(file);
    REQUIRE(found.ok());
    REQUIRE(found->render.shading == Shading::Flat);
    REQUIRE_FALSE(TextureLibrary::resolve(found->objects[0].texture.image, found->sourceDir).empty());
    REQUIRE(loadScene(file)->render.shading == RenderSettings{}.shading);
    Document next;
    REQUIRE(next.open(file) == "");
    next.restore(*found);
    REQUIRE(next.dirty);
    REQUIRE(next.scene.render.shading == Shading::Flat);
    // Saving makes the recovery file stale: it is removed.
    REQUIRE(next.save() == "");
    REQUIRE_FALSE(fs::exists(d.recoveryPath()));
    Result<Scene> none = Document::findRecovery(file);
    REQUIRE_FALSE(none.ok());
    REQUIRE(none.error().empty());

    // A recovery file that no longer loads is reported, not silently used.
    spit(d.recoveryPath(), "{\"render\": ");
    Result<Scene> broken = Document::findRecovery(file);
    REQUIRE_FALSE(broken.ok());
    REQUIRE(broken.error().find(".scene.json.recovery.json: line 1") != std::string::npos);
    d.discardRecovery();
    REQUIRE_FALSE(fs::exists(d.recoveryPath()));
}

TEST_CASE("document: an untitled scene recovers from the XDG state folder", "[document][recovery]") {
    const std::string dir = docDir("xdg");
    const std::string scenes = dir + "/scenes";
    const std::string file = texturedScene(scenes);
    Result<Scene> loaded = loadScene(file);
    REQUIRE(loaded.ok());
    ::setenv("XDG_STATE_HOME", (dir + "/state").c_str(), 1);
    Document d;
    d.reset(*loaded, "");  // the built-in scene: untitled, images relative to its folder
    REQUIRE(d.recoveryPath() == dir + "/state/texview/untitled.recovery.json");
    d.scene.render.width = 321;
    REQUIRE(d.edited() == "");
    bool wrote = false;
    REQUIRE(d.autosave(0, wrote) == "");
    REQUIRE(wrote);
    Result<Scene> found = Document::findRecovery("");
    REQUIRE(found.ok());
    REQUIRE(found->render.width == 321);
    // The image path was rewritten for the state folder, so it still names the same file.
    REQUIRE(fs::equivalent(TextureLibrary::resolve(found->objects[0].texture.image, found->sourceDir),
                           scenes + "/tex/checker.png"));
    ::unsetenv("XDG_STATE_HOME");
}
