// The viewer's files: what it reads at start (the scene, the camera path to play, the stats file,
// a recovery file), opening and saving scenes through the document unit, the unsaved-changes
// question's answers, autosave, image textures, screenshots, camera-path files, the texture
// library's thumbnails and the per-frame stats rows.
#include "viewer_state.h"

#include <texview/image.h>
#include <texview/model_import.h>
#include <texview/mesh.h>
#include <texview/texture.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>

namespace texview::app {

namespace {

namespace fs = std::filesystem;

std::string assetsDir() { return fs::path(TextureLibrary::libraryDir()).parent_path().string(); }

std::string timestampedName() {
    using namespace std::chrono;
    auto now = system_clock::now();
    std::time_t t = system_clock::to_time_t(now);
    std::tm local{};
    localtime_r(&t, &local);
    char stamp[64];
    std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
    int ms = int(duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000);
    char name[96];
    std::snprintf(name, sizeof name, "texview-%s-%03d.png", stamp, ms);
    return name;
}

bool sameFile(const fs::path& a, const fs::path& b) {
    std::error_code ec;
    return fs::equivalent(a, b, ec);
}

// A box-filtered copy no larger than `side` on either axis, for thumbnails.
Image shrink(const Image& src, int side) {
    int scale = std::max(1, (std::max(src.width, src.height) + side - 1) / side);
    Image out(std::max(1, src.width / scale), std::max(1, src.height / scale));
    for (int y = 0; y < out.height; ++y)
        for (int x = 0; x < out.width; ++x) {
            int sum[4] = {};
            for (int dy = 0; dy < scale; ++dy)
                for (int dx = 0; dx < scale; ++dx) {
                    const std::uint8_t* t = src.texel(x * scale + dx, y * scale + dy);
                    for (int c = 0; c < 4; ++c) sum[c] += t[c];
                }
            for (int c = 0; c < 4; ++c) out.texel(x, y)[c] = std::uint8_t(sum[c] / (scale * scale));
        }
    return out;
}

// A file named on the command line: the reason a bad one cannot be used is one line on stderr.
template <class T>
bool usable(const Result<T>& loaded) {
    if (!loaded) std::fprintf(stderr, "texview: %s\n", loaded.error().c_str());
    return bool(loaded);
}

// The scene named on the command line (a bad one is exit status 2), else assets/scenes/default.json,
// else the built-in scene.
bool openStartScene(Viewer& v) {
    if (!v.options.scenePath.empty()) {
        // A model opens in a scene made around it (issue 28), unsaved: saving asks for a name
        // rather than writing JSON over the model.
        const bool model = isModelPath(v.options.scenePath);
        Result<Scene> loaded = openSceneOrModel(v.options.scenePath);
        if (!usable(loaded)) return false;
        v.scene = std::move(*loaded);
        v.scenePath = model ? std::string() : v.options.scenePath;
        return true;
    }
    std::string defaultScene = (fs::path(assetsDir()) / "scenes" / "default.json").string();
    Result<Scene> loaded = loadScene(defaultScene);
    if (loaded) {
        v.scene = std::move(*loaded);
    } else {
        v.scene = builtinScene();
        v.error(loaded.error() + "; using the built-in scene");
    }
    return true;
}

// --play: the path starts playing with the first frame; with --frames, on a fixed clock.
bool openPlayPath(Viewer& v) {
    Result<CameraPath> loaded = loadCameraPath(v.options.playPath);
    if (!usable(loaded)) return false;
    v.path = std::move(*loaded);
    v.pathFile = v.options.playPath;
    v.playing = true;
    v.fixedPlayClock = v.options.frames > 0;
    return true;
}

void writeStatsHeader(std::FILE* f) {
    std::fprintf(f,
                 "frame,time_s,frame_ms,engine_ms,geometry_ms,raster_ms,shade_ms,upload_ms,ui_ms,present_ms,"
                 "render_width,render_height,triangles_in,triangles_drawn,pixels_shaded,threads,textures,"
                 "cam_x,cam_y,cam_z,target_x,target_y,target_z,lod_tolerance_px\n");
}

bool openStatsFile(Viewer& v) {
    v.statsFile = std::fopen(v.options.statsPath.c_str(), "w");
    if (!v.statsFile) {
        std::fprintf(stderr, "texview: %s: cannot write the stats file: %s\n", v.options.statsPath.c_str(),
                     std::strerror(errno));
        return false;
    }
    writeStatsHeader(v.statsFile);
    return true;
}

// Unsaved edits of this scene that a crash or a kill left behind: offered once the window is up.
void findRecovery(Viewer& v) {
    if (Result<Scene> recovered = Document::findRecovery(v.scenePath); recovered) {
        v.recoveredScene = std::move(*recovered);
        v.recoveryOffered = true;
    } else if (!recovered.error().empty()) {
        v.error("the recovery file cannot be used: " + recovered.error());
    }
}

}  // namespace

int openStartupFiles(Viewer& v) {
    if (!openStartScene(v)) return 2;
    if (!v.options.playPath.empty() && !openPlayPath(v)) return 2;
    if (!v.options.statsPath.empty() && !openStatsFile(v)) return 2;
    findRecovery(v);
    return 0;
}


// Step 3c: unsaved edits go to the recovery file every autosaveIntervalS.
void autosaveIfDue(Viewer& v) {
    if (!v.dirty || nowS() - v.lastAutosaveS < v.autosaveIntervalS) return;
    v.lastAutosaveS = nowS();
    Document doc;
    doc.reset(v.scene, v.scenePath);
    doc.dirty = true;
    bool wrote = false;
    if (std::string err = doc.autosave(v.lastAutosaveS, wrote, 0); !err.empty()) v.error(err);
}

void writeStatsRow(Viewer& v) {
    const FrameTimes& t = v.last;
    const FrameStats& s = v.stats;
    const Camera& c = v.camera.camera();
    std::fprintf(v.statsFile,
                 "%ld,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%d,%zu,%zu,%zu,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                 v.frameIndex, t.timeS, t.frameMs, t.engineMs, s.geometryMs, s.rasterMs, s.shadeMs, t.uploadMs,
                 t.uiMs, t.presentMs, v.fb.width, v.fb.height, s.trianglesIn, s.trianglesDrawn, s.pixelsShaded,
                 s.threads, v.scene.render.textures ? 1 : 0, c.position.x, c.position.y, c.position.z, c.target.x,
                 c.target.y, c.target.z, s.lodTolerancePx);
    std::fflush(v.statsFile);
}

int writeExitScreenshot(const Viewer& v, const Image& windowShot) {
    const std::string& file = v.options.screenshotPath;
    if (file.empty()) return 0;
    std::string err = windowShot.width > 0 ? writePng(file, windowShot)
                      : v.fb.width > 0     ? writePng(file, v.fb.width, v.fb.height, v.fb.bytes())
                                           : file + ": no frame was rendered";
    if (err.empty()) return 0;
    std::fprintf(stderr, "texview: screenshot not written: %s\n", err.c_str());
    return 2;  // bad input (a folder that does not exist), as everywhere else
}

// --- actions ---

bool Viewer::requestOpen(const std::string& file) {
    Result<Scene> loaded = loadScene(file);
    if (!loaded) {
        error(loaded.error() + " (the current scene is unchanged)");
        return false;
    }
    if (dirty) {
        pendingScene = std::move(*loaded);
        pendingScenePath = file;
        pending = Pending::Open;
        return true;
    }
    adoptScene(std::move(*loaded), file);
    return true;
}

void Viewer::adoptScene(Scene loaded, const std::string& file) {
    scene = std::move(loaded);
    scenePath = file;
    dirty = false;
    ++edits;  // validated again, and becomes the last valid scene
    selected = -1;
    placed.clear();
    texturePathFor = -2;
    recording = playing = false;
    camera.reset(scene.camera, sceneBounds(scene).radius);
    renderer.textures().clear();
    renderer.clearDetailMaps();
    if (!file.empty()) info("opened " + file);
}

bool Viewer::save() {
    if (scenePath.empty()) {
        saveAsDialogRequested = true;
        return false;
    }
    return saveAs(scenePath);
}

bool Viewer::saveAs(const std::string& file) {
    // The document unit saves: image paths rewritten for the new folder, the recovery file removed.
    Document doc;
    doc.reset(scene, scenePath);
    const bool hadOld = !file.empty() && fs::exists(file);
    if (std::string err = doc.saveAs(file); !err.empty()) {
        error("save failed: " + err + (hadOld ? " (the previous file is unchanged)" : ""));
        return false;
    }
    scene = std::move(doc.scene);
    scenePath = file;
    dirty = false;
    ++edits;  // the paths may have been rewritten: this is the last valid scene now
    info("saved " + file + (hadOld ? " (previous version kept as " + file + ".bak)" : ""));
    return true;
}

void Viewer::restoreRecovered() {
    Document doc;
    doc.reset(scene, scenePath);
    doc.restore(std::move(recoveredScene));
    scene = std::move(doc.scene);
    markDirty();
    recoveryOffered = false;
    camera.reset(scene.camera, sceneBounds(scene).radius);
    renderer.textures().clear();
    renderer.clearDetailMaps();
    info("restored the unsaved changes from " + Document::recoveryPathFor(scenePath));
}

void Viewer::discardRecovery() {
    Document doc;
    doc.reset(Scene{}, scenePath);
    doc.discardRecovery();
    recoveryOffered = false;
}

void Viewer::requestQuit() {
    if (dirty)
        pending = Pending::Quit;
    else
        quitNow = true;
}

void Viewer::continuePending() {
    if (dirty) discardRecovery();  // the unsaved changes were discarded (or saved: then it is gone already)
    if (pending == Pending::Quit) quitNow = true;
    if (pending == Pending::Open) adoptScene(std::move(pendingScene), pendingScenePath);
    pending = Pending::None;
}

bool Viewer::applyImageTexture(const std::string& given) {
    if (selected < 0 || selected >= int(scene.objects.size())) {
        error("texture " + given + ": select an object first");
        return false;
    }
    // A path that exists as typed (or dropped) is stored as the library name or relative to the
    // scene's folder when that finds the same file; anything else goes through the scene's rules.
    std::string stored = given;
    std::string resolved;
    std::error_code ec;
    if (fs::is_regular_file(given, ec)) {
        fs::path abs = fs::absolute(given);
        resolved = abs.string();
        stored = abs.string();
        fs::path inLibrary = fs::path(TextureLibrary::libraryDir()) / abs.filename();
        std::string viaScene = TextureLibrary::resolve(abs.filename().string(), scene.sourceDir);
        // An empty sourceDir means paths resolve against the current folder.
        fs::path base = scene.sourceDir.empty() ? fs::current_path() : fs::path(scene.sourceDir);
        std::string rel = fs::relative(abs, base, ec).string();
        if (!rel.empty() && sameFile(TextureLibrary::resolve(rel, scene.sourceDir), abs)) stored = rel;
        if (sameFile(inLibrary, abs) && sameFile(viaScene, abs)) stored = abs.filename().string();
    } else {
        resolved = TextureLibrary::resolve(given, scene.sourceDir);
        if (resolved.empty()) {
            error("texture " + given + ": no such file (looked in " +
                  (scene.sourceDir.empty() ? std::string("the current folder") : scene.sourceDir) + " and " +
                  TextureLibrary::libraryDir() + "); the scene is unchanged");
            return false;
        }
    }
    Result<Image> image = loadImage(resolved);
    if (!image) {
        error(image.error() + " (the scene is unchanged)");
        return false;
    }
    TextureDesc& t = scene.objects[selected].texture;
    if (scene.objects[selected].fileTexture) t = TextureDesc{};  // a mesh's: now the scene's own
    scene.objects[selected].fileTexture = false;
    t.type = TextureType::Image;
    t.image = stored;
    markDirty();
    info("texture " + stored + " (" + std::to_string(image->width) + "x" + std::to_string(image->height) + ")");
    return true;
}

void Viewer::takeScreenshot() {
    if (fb.width <= 0) return;
    std::string file = (fs::current_path() / timestampedName()).string();
    std::string err = writePng(file, fb.width, fb.height, fb.bytes());
    if (err.empty())
        info("screenshot saved to " + file);
    else
        error("screenshot failed: " + err);
}

bool Viewer::savePath(const std::string& file) {
    std::string err = saveCameraPath(file, path);
    if (!err.empty()) {
        error("camera path not saved: " + err);
        return false;
    }
    info("camera path saved to " + file);
    pathUnsaved = false;
    return true;
}

bool Viewer::loadPath(const std::string& file) {
    Result<CameraPath> loaded = loadCameraPath(file);
    if (!loaded) {
        error(loaded.error());
        return false;
    }
    path = std::move(*loaded);
    recording = false;
    pathUnsaved = false;
    char text[160];
    std::snprintf(text, sizeof text, "camera path %s: %zu keyframes, %.1f s", file.c_str(), path.keyframes.size(),
                  pathDuration(path));
    info(text);
    return true;
}

void Viewer::loadThumbnails() {
    thumbnailsLoaded = true;
    std::error_code ec;
    std::vector<fs::path> files;
    for (const fs::directory_entry& e : fs::directory_iterator(TextureLibrary::libraryDir(), ec))
        if (e.path().extension() == ".png") files.push_back(e.path());
    if (ec) error("texture library " + TextureLibrary::libraryDir() + ": " + ec.message());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
        Result<Image> image = loadImage(f.string());
        if (!image) {
            error(image.error());
            continue;
        }
        Image small = shrink(*image, 64);
        thumbnails.push_back({f.filename().string(), createTexture(small), image->width, image->height});
    }
}

void Viewer::freeThumbnails() {
    for (Thumbnail& t : thumbnails) destroyTexture(t.texture);
    thumbnails.clear();
}
}  // namespace texview::app
