// The viewer's window, main loop, input and file actions. The loop runs in the block order of
// Dear ImGui's own example: poll -> new frame -> camera from input -> engine -> upload -> UI -> swap.
#include "viewer.h"

#include "viewer_state.h"

#include <texview/camera.h>
#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/texture.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <thread>

namespace texview::app {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t gStopSignal = 0;
void onStopSignal(int) { gStopSignal = 1; }

constexpr double kTapS = 0.25;            // H shorter than this toggles help; longer turns left
constexpr double kKeyframeStepS = 1.0 / 30;
constexpr double kFixedPlayStepS = 1.0 / 30;
constexpr double kHistoryS = 5.0;          // the stats graphs show this many seconds
constexpr double kDragThresholdPx = 4.0;

ImGuiStyle gBaseStyle;

double nowS() { return glfwGetTime(); }

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

Viewer* viewerOf(GLFWwindow* w) { return static_cast<Viewer*>(glfwGetWindowUserPointer(w)); }

// --- GLFW callbacks: queue events; installed before ImGui's, which chain to them ---

void onKey(GLFWwindow* w, int key, int, int action, int mods) {
    if (action == GLFW_REPEAT) return;
    viewerOf(w)->keyEvents.push_back({key, mods, action == GLFW_PRESS});
}

void onMouseButton(GLFWwindow* w, int button, int action, int) {
    Viewer* v = viewerOf(w);
    double x = 0, y = 0;
    glfwGetCursorPos(w, &x, &y);
    v->buttonEvents.push_back({button, action == GLFW_PRESS, x, y});
}

void onDrop(GLFWwindow* w, int count, const char** paths) {
    for (int i = 0; i < count; ++i) viewerOf(w)->droppedPaths.emplace_back(paths[i]);
}

void onClose(GLFWwindow* w) {
    Viewer* v = viewerOf(w);
    if (v->dirty) {
        glfwSetWindowShouldClose(w, GLFW_FALSE);
        v->pending = Pending::Quit;
    }
}

void onContentScale(GLFWwindow* w, float xscale, float) { viewerOf(w)->uiScale = std::clamp(xscale, 0.5f, 4.0f); }

void onGlfwError(int code, const char* text) { std::fprintf(stderr, "texview: GLFW error %d: %s\n", code, text); }

// --- the built-in scene, used when assets/scenes/default.json is missing ---

Scene builtinScene() {
    Scene s;
    s.camera.position = {0, -5.5f, 2.6f};
    s.camera.target = {0, 0, -0.2f};
    s.camera.fovYDeg = 50;
    s.light.position = {4, -6, 8};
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

// --- per-frame pieces of the loop ---

void applyDisplaySettings(Viewer& v) {
    if (v.vsync != v.vsyncApplied) {
        glfwSwapInterval(v.vsync ? 1 : 0);
        v.vsyncApplied = v.vsync;
    }
    if (v.uiScale != v.uiScaleApplied) {
        // Rebuild the font at the new size rather than stretching it, and scale paddings from
        // the unscaled style so repeated changes do not compound.
        ImGuiIO& io = ImGui::GetIO();
        io.Fonts->Clear();
        ImFontConfig config;
        config.SizePixels = std::round(13.0f * v.uiScale);
        io.Fonts->AddFontDefault(&config);
        if (v.uiScaleApplied != 0) {
            ImGui_ImplOpenGL3_DestroyFontsTexture();
            ImGui_ImplOpenGL3_CreateFontsTexture();
        }
        ImGui::GetStyle() = gBaseStyle;
        ImGui::GetStyle().ScaleAllSizes(v.uiScale);
        v.uiScaleApplied = v.uiScale;
    }
}

void updateTitle(Viewer& v) {
    std::string name = v.scenePath.empty() ? std::string("untitled") : fs::path(v.scenePath).filename().string();
    std::string title = "texview - " + name + (v.dirty ? " *" : "");
    if (title != v.titleShown) {
        glfwSetWindowTitle(v.window, title.c_str());
        v.titleShown = title;
    }
}

void handleDrops(Viewer& v) {
    std::vector<std::string> paths;
    paths.swap(v.droppedPaths);
    for (const std::string& p : paths) {
        std::string ext = fs::path(p).extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (ext == ".json")
            v.requestOpen(p);
        else
            v.applyImageTexture(p);
    }
}

void pick(Viewer& v, double x, double y) {
    int winW = 0, winH = 0;
    glfwGetWindowSize(v.window, &winW, &winH);
    if (winW <= 0 || winH <= 0 || v.fb.width <= 0 || v.fb.objectId.empty()) return;
    int px = int(x / winW * v.fb.width), py = int(y / winH * v.fb.height);
    if (px < 0 || py < 0 || px >= v.fb.width || py >= v.fb.height) return;
    int id = v.fb.objectId[v.fb.index(px, py)];
    v.selected = (id >= 0 && id < int(v.scene.objects.size())) ? id : -1;
    if (v.selected >= 0) {
        const Object& o = v.scene.objects[v.selected];
        v.info("selected " + std::to_string(v.selected) + ": " + (o.name.empty() ? toString(o.shape) : o.name));
    }
}

// Moves the light in the view plane through its current depth, under the cursor.
void dragLight(Viewer& v, double x, double y) {
    int winW = 0, winH = 0;
    glfwGetWindowSize(v.window, &winW, &winH);
    if (winW <= 0 || winH <= 0) return;
    const Camera& cam = v.camera.camera();
    glm::mat4 view = viewFromWorld(cam);
    glm::vec3 inView = glm::vec3(view * glm::vec4(v.scene.light.position, 1));
    float depth = -inView.z;
    if (depth <= cam.near) return;
    float tanHalf = std::tan(glm::radians(cam.fovYDeg) * 0.5f);
    float aspect = float(winW) / float(winH);
    glm::vec2 ndc(float(2 * x / winW - 1), float(1 - 2 * y / winH));
    glm::vec3 p(ndc.x * depth * tanHalf * aspect, ndc.y * depth * tanHalf, -depth);
    v.scene.light.position = glm::vec3(glm::inverse(view) * glm::vec4(p, 1));
    v.markDirty();
}

void handleKeys(Viewer& v, bool keyboardFree) {
    std::vector<Viewer::KeyEvent> events;
    events.swap(v.keyEvents);
    v.framePresses.clear();
    for (const Viewer::KeyEvent& e : events)
        if (e.press) v.framePresses.push_back(e);
    for (const Viewer::KeyEvent& e : events) {
        if (e.key == GLFW_KEY_H && !e.press) {
            if (v.hPressS >= 0 && nowS() - v.hPressS < kTapS) v.showHelp = !v.showHelp;
            v.hPressS = -1;
            continue;
        }
        if (!e.press || !keyboardFree) continue;
        bool ctrl = e.mods & GLFW_MOD_CONTROL, shift = e.mods & GLFW_MOD_SHIFT;
        if (ctrl) {
            switch (e.key) {
            case GLFW_KEY_O: v.openDialogRequested = true; break;
            case GLFW_KEY_S:
                if (shift)
                    v.saveAsDialogRequested = true;
                else
                    v.save();
                break;
            case GLFW_KEY_Q: v.requestQuit(); break;
            case GLFW_KEY_D: v.duplicateSelected(); break;
            default: break;
            }
            continue;
        }
        switch (e.key) {
        case GLFW_KEY_H: v.hPressS = nowS(); break;
        case GLFW_KEY_F1: v.showHelp = !v.showHelp; break;
        case GLFW_KEY_T:
            v.scene.render.textures = !v.scene.render.textures;
            v.markDirty();
            v.info(v.scene.render.textures ? "textures on" : "textures off");
            break;
        case GLFW_KEY_F: v.frameSelection(); break;
        case GLFW_KEY_HOME: v.resetCamera(); break;
        case GLFW_KEY_O:
            v.cameraMode = v.cameraMode == CameraMode::Fly ? CameraMode::Orbit : CameraMode::Fly;
            v.info(v.cameraMode == CameraMode::Fly ? "fly camera" : "orbit camera");
            break;
        case GLFW_KEY_R: v.toggleRecording(); break;
        case GLFW_KEY_P: v.togglePlayback(); break;
        case GLFW_KEY_F12: v.takeScreenshot(); break;
        case GLFW_KEY_F5:
            v.compare.setReference(!v.compare.referenceOn());
            v.info(std::string("reference view ") + (v.compare.referenceOn() ? "on" : "off"));
            break;
        case GLFW_KEY_F6:
            v.compare.setSplit(!v.compare.splitOn());
            v.info(std::string("split view ") + (v.compare.splitOn() ? "on" : "off"));
            break;
        case GLFW_KEY_F7: v.compare.toggleHeatMap(); break;
        case GLFW_KEY_LEFT_BRACKET: v.compare.moveWiper(-0.05f); break;
        case GLFW_KEY_RIGHT_BRACKET: v.compare.moveWiper(0.05f); break;
        case GLFW_KEY_TAB: v.showUi = !v.showUi; break;
        case GLFW_KEY_DELETE: v.deleteSelected(); break;
        case GLFW_KEY_ESCAPE:
            if (v.showHelp)
                v.showHelp = false;
            else if (v.playing)
                v.togglePlayback();
            else
                v.selected = -1;
            break;
        default: break;
        }
    }
}

void beginLook(Viewer& v) {
    v.looking = true;
    glfwSetInputMode(v.window, GLFW_CURSOR, GLFW_CURSOR_DISABLED);
    if (glfwRawMouseMotionSupported()) glfwSetInputMode(v.window, GLFW_RAW_MOUSE_MOTION, GLFW_TRUE);
    ImGui::GetIO().ConfigFlags |= ImGuiConfigFlags_NoMouse;
}

void endLook(Viewer& v) {
    v.looking = false;
    glfwSetInputMode(v.window, GLFW_CURSOR, GLFW_CURSOR_NORMAL);
    ImGui::GetIO().ConfigFlags &= ~ImGuiConfigFlags_NoMouse;
}

// Step 3 of the loop: shortcuts, picking, and the camera, unless ImGui wants the input.
void handleInput(Viewer& v, double dtS) {
    ImGuiIO& io = ImGui::GetIO();
    bool keyboardFree = !io.WantCaptureKeyboard && !v.modalOpen;
    bool mouseFree = (v.looking || !io.WantCaptureMouse) && !v.modalOpen;

    handleDrops(v);
    handleKeys(v, keyboardFree);

    std::vector<Viewer::ButtonEvent> buttons;
    buttons.swap(v.buttonEvents);
    for (const Viewer::ButtonEvent& b : buttons) {
        if (b.button == GLFW_MOUSE_BUTTON_RIGHT) {
            if (b.press && mouseFree && !v.looking) beginLook(v);
            if (!b.press && v.looking) endLook(v);
        } else if (b.button == GLFW_MOUSE_BUTTON_LEFT) {
            if (b.press) {
                if (!mouseFree || v.looking) continue;
                v.leftHeld = true;
                v.leftDragging = false;
                v.leftPressX = b.x;
                v.leftPressY = b.y;
                v.draggingLight = v.showUi && v.showLightGizmo && v.lightGizmoHit(b.x, b.y);
            } else if (v.leftHeld) {
                if (!v.leftDragging && !v.draggingLight) pick(v, b.x, b.y);
                v.leftHeld = v.leftDragging = v.draggingLight = false;
            }
        }
    }
    if (v.modalOpen && v.looking) endLook(v);

    double x = 0, y = 0;
    glfwGetCursorPos(v.window, &x, &y);
    glm::vec2 deltaPx(float(x - v.cursorX), float(y - v.cursorY));
    v.cursorX = x;
    v.cursorY = y;
    if (v.leftHeld && std::hypot(x - v.leftPressX, y - v.leftPressY) > kDragThresholdPx) v.leftDragging = true;

    CameraInput in;
    in.dtS = float(dtS);
    if (v.looking) in.lookPx = deltaPx;
    if (v.draggingLight && v.leftDragging) dragLight(v, x, y);
    else if (v.leftDragging && v.cameraMode == CameraMode::Orbit) in.orbitPx = deltaPx;
    if (mouseFree) in.wheel = io.MouseWheel;

    bool ctrl = glfwGetKey(v.window, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
                glfwGetKey(v.window, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
    if (keyboardFree && !ctrl) {
        auto down = [&](int key) { return glfwGetKey(v.window, key) == GLFW_PRESS ? 1.0f : 0.0f; };
        in.move.x = down(GLFW_KEY_D) - down(GLFW_KEY_A);
        in.move.y = down(GLFW_KEY_W) - down(GLFW_KEY_S);
        in.move.z = down(GLFW_KEY_E) - down(GLFW_KEY_Q);
        bool hTurning = v.hPressS >= 0 && nowS() - v.hPressS >= kTapS && down(GLFW_KEY_H) > 0;
        in.turn.x = (hTurning ? 1.0f : 0.0f) + down(GLFW_KEY_LEFT) - down(GLFW_KEY_K) - down(GLFW_KEY_RIGHT);
        in.turn.y = down(GLFW_KEY_U) + down(GLFW_KEY_UP) - down(GLFW_KEY_J) - down(GLFW_KEY_DOWN);
        in.faster = down(GLFW_KEY_LEFT_SHIFT) + down(GLFW_KEY_RIGHT_SHIFT) > 0;
        in.slower = down(GLFW_KEY_LEFT_ALT) + down(GLFW_KEY_RIGHT_ALT) > 0;
    }

    // Flying by hand takes over from a playing path.
    bool steering = in.move != glm::vec3(0) || in.turn != glm::vec2(0) || in.lookPx != glm::vec2(0) ||
                    in.orbitPx != glm::vec2(0);
    if (v.playing && steering) {
        v.playing = false;
        v.info("path playback stopped: camera taken over");
    }

    if (v.playing) {
        double t = v.fixedPlayClock ? double(v.frameIndex) * kFixedPlayStepS : nowS() - v.playStartS;
        double duration = pathDuration(v.path);
        if (t > duration && v.playLoop && duration > 0) {
            v.playStartS = nowS();
            t = 0;
        }
        v.camera.setCamera(cameraAt(v.path, t, v.camera.camera()));
        if (t > duration && !v.playLoop) {
            v.playing = false;
            v.info("path playback finished");
        }
        in.wheel = 0;
    } else {
        v.camera.update(in, v.cameraMode, v.pivot());
    }

    if (v.recording) {
        // Whole milliseconds, starting at 0, keep the saved file readable.
        double t = v.lastKeyS < 0 ? 0.0 : std::round((nowS() - v.recordStartS) * 1000) / 1000;
        if (v.lastKeyS < 0 || t - v.lastKeyS >= kKeyframeStepS) {
            const Camera& c = v.camera.camera();
            v.path.keyframes.push_back({t, c.position, c.target, c.up, c.fovYDeg});
            v.lastKeyS = t;
        }
    }
}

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

// Step 4: the engine renders the view camera at the framebuffer size times the render scale.
// The scene's own camera and size stay as loaded: they are what Save writes.
bool sameCamera(const Camera& a, const Camera& b) {
    return a.position == b.position && a.target == b.target && a.up == b.up && a.fovYDeg == b.fovYDeg &&
           a.near == b.near && a.far == b.far;
}

// Dynamic resolution: the engine's time goes with the pixel count, scale^2, so the scale that
// fits the budget is the last one times sqrt(budget / time). Three quarters of the frame go to the
// engine, the rest to upload, UI and swap. Steps of 1/20 keep the buffers from resizing every frame.
float frameScale(Viewer& v) {
    const bool moving = !sameCamera(v.camera.camera(), v.lastCamera);
    v.lastCamera = v.camera.camera();
    if (!v.dynamicResolution || !moving) return v.renderScale;
    const double budgetMs = 750.0 / std::max(1.0f, v.targetFps);
    if (v.last.engineMs > 0) {
        const float ideal = v.scaleUsed * float(std::sqrt(budgetMs / v.last.engineMs));
        v.dynamicScale = std::clamp(v.dynamicScale + 0.5f * (ideal - v.dynamicScale), 0.25f, 1.0f);
    }
    const float stepped = std::max(0.25f, std::floor(v.dynamicScale * 20) / 20);
    return std::min(v.renderScale, stepped);
}

double renderFrame(Viewer& v, int fbWidth, int fbHeight) {
    v.scaleUsed = frameScale(v);
    const View view{v.camera.camera(), std::max(1, int(std::lround(fbWidth * v.scaleUsed))),
                    std::max(1, int(std::lround(fbHeight * v.scaleUsed)))};
    auto t0 = std::chrono::steady_clock::now();
    v.stats = v.renderer.render(v.scene, view, v.fb);
    double ms = msSince(t0);
    if (v.selected >= 0 && v.selected < int(v.scene.objects.size()))
        v.selectedSegmentsUsed = v.renderer.tessellationUsed(std::size_t(v.selected));
    if (const std::string line = v.compare.compose(v.scene, view, v.fb); !line.empty()) v.info(line);
    for (const std::string& m : v.renderer.takeMessages()) v.error(m);
    return ms;
}

void writeStatsHeader(std::FILE* f) {
    std::fprintf(f,
                 "frame,time_s,frame_ms,engine_ms,geometry_ms,raster_ms,shade_ms,upload_ms,ui_ms,present_ms,"
                 "render_width,render_height,triangles_in,triangles_drawn,pixels_shaded,threads,textures,"
                 "cam_x,cam_y,cam_z,target_x,target_y,target_z\n");
}

void writeStatsRow(Viewer& v) {
    const FrameTimes& t = v.last;
    const FrameStats& s = v.stats;
    const Camera& c = v.camera.camera();
    std::fprintf(v.statsFile,
                 "%ld,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%d,%d,%zu,%zu,%zu,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n",
                 v.frameIndex, t.timeS, t.frameMs, t.engineMs, s.geometryMs, s.rasterMs, s.shadeMs, t.uploadMs,
                 t.uiMs, t.presentMs, v.fb.width, v.fb.height, s.trianglesIn, s.trianglesDrawn, s.pixelsShaded,
                 s.threads, v.scene.render.textures ? 1 : 0, c.position.x, c.position.y, c.position.z, c.target.x,
                 c.target.y, c.target.z);
    std::fflush(v.statsFile);
}

}  // namespace

glm::vec4 projectToWindow(const Camera& camera, float windowWidth, float windowHeight, glm::vec3 world) {
    glm::vec4 clip = clipFromWorld(camera, int(windowWidth), int(windowHeight)) * glm::vec4(world, 1);
    if (clip.w <= 1e-6f) return {0, 0, 0, clip.w};
    glm::vec3 ndc = glm::vec3(clip) / clip.w;
    return {(ndc.x + 1) * 0.5f * windowWidth, (1 - ndc.y) * 0.5f * windowHeight, ndc.z, clip.w};
}

// --- actions ---

void Viewer::info(const std::string& text) {
    log.push_back({text, false, nowS()});
    std::printf("texview: %s\n", text.c_str());
    std::fflush(stdout);
}

void Viewer::error(const std::string& text) {
    log.push_back({text, true, nowS()});
    std::fprintf(stderr, "texview: %s\n", text.c_str());
}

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
    texturePathFor = -2;
    recording = playing = false;
    camera.reset(scene.camera, sceneBounds(scene).radius);
    renderer.textures().clear();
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

void Viewer::addObject(Shape shape) {
    Object o;
    o.shape = shape;
    o.name = std::string(toString(shape)) + " " + std::to_string(scene.objects.size());
    o.autoSegments = shape == Shape::Sphere || shape == Shape::Cylinder;
    o.segments = shape == Shape::Cube ? 4 : shape == Shape::Plane ? 8 : 32;
    // Far enough that the unit-sized shape fills about a third of the view's height.
    const Camera& c = camera.camera();
    float dist = std::max(1.0f / (std::tan(glm::radians(c.fovYDeg) * 0.5f) * 0.35f), 2 * c.near);
    o.position = c.position + camera.forward() * dist;
    scene.objects.push_back(o);
    selected = int(scene.objects.size()) - 1;
    markDirty();
}

void Viewer::duplicateSelected() {
    if (selected < 0 || selected >= int(scene.objects.size())) return;
    Object copy = scene.objects[selected];
    copy.position += camera.right() * (objectBounds(copy).radius * 2.2f);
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

void Viewer::frameSelection() {
    float aspect = fb.height > 0 ? float(fb.width) / float(fb.height) : 16.0f / 9;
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

bool Viewer::savePath(const std::string& file) {
    std::string err = saveCameraPath(file, path);
    if (!err.empty()) {
        error("camera path not saved: " + err);
        return false;
    }
    info("camera path saved to " + file);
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

// --- the program ---

int runViewer(const ViewerOptions& options) {
    auto owned = std::make_unique<Viewer>();
    Viewer& v = *owned;
    v.options = options;

    // The scene, the camera path and the stats file first: a bad one is an error before any window.
    if (!options.scenePath.empty()) {
        Result<Scene> loaded = loadScene(options.scenePath);
        if (!loaded) {
            std::fprintf(stderr, "texview: %s\n", loaded.error().c_str());
            return 2;
        }
        v.scene = std::move(*loaded);
        v.scenePath = options.scenePath;
    } else {
        std::string defaultScene = (fs::path(assetsDir()) / "scenes" / "default.json").string();
        Result<Scene> loaded = loadScene(defaultScene);
        if (loaded) {
            v.scene = std::move(*loaded);
        } else {
            v.scene = builtinScene();
            v.error(loaded.error() + "; using the built-in scene");
        }
    }
    if (!options.playPath.empty()) {
        Result<CameraPath> loaded = loadCameraPath(options.playPath);
        if (!loaded) {
            std::fprintf(stderr, "texview: %s\n", loaded.error().c_str());
            return 2;
        }
        v.path = std::move(*loaded);
        v.pathFile = options.playPath;
        v.playing = true;
        v.fixedPlayClock = options.frames > 0;
    }
    // A run of a fixed number of frames is a script (screenshots, timings): every frame at the set scale.
    if (options.frames > 0) v.dynamicResolution = false;
    if (!options.statsPath.empty()) {
        v.statsFile = std::fopen(options.statsPath.c_str(), "w");
        if (!v.statsFile) {
            std::fprintf(stderr, "texview: %s: cannot write the stats file: %s\n", options.statsPath.c_str(),
                         std::strerror(errno));
            return 2;
        }
        writeStatsHeader(v.statsFile);
    }
    // Unsaved edits of this scene that a crash or a kill left behind: offered once the window is up.
    if (Result<Scene> recovered = Document::findRecovery(v.scenePath); recovered) {
        v.recoveredScene = std::move(*recovered);
        v.recoveryOffered = true;
    } else if (!recovered.error().empty()) {
        v.error("the recovery file cannot be used: " + recovered.error());
    }
    if (const char* interval = std::getenv("TEXVIEW_AUTOSAVE_S"); interval && std::atof(interval) > 0)
        v.autosaveIntervalS = std::atof(interval);
    v.lastAutosaveS = 0;
    v.camera.reset(v.scene.camera, sceneBounds(v.scene).radius);
    v.showUi = !options.hideUi;
    v.openPathInput = v.scenePath;

    // Window and GL 3.3 core context.
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) {
        std::fprintf(stderr, "texview: cannot open a window (GLFW failed to start; is DISPLAY set?)\n");
        if (v.statsFile) std::fclose(v.statsFile);
        return 1;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    int windowWidth = std::clamp(options.width.value_or(v.scene.render.width), 1, 16384);
    int windowHeight = std::clamp(options.height.value_or(v.scene.render.height), 1, 16384);
    v.window = glfwCreateWindow(windowWidth, windowHeight, "texview", nullptr, nullptr);
    if (!v.window) {
        std::fprintf(stderr, "texview: cannot create an OpenGL 3.3 core window\n");
        glfwTerminate();
        if (v.statsFile) std::fclose(v.statsFile);
        return 1;
    }
    glfwMakeContextCurrent(v.window);
    glfwSwapInterval(1);
    glfwSetWindowUserPointer(v.window, &v);
    glfwSetKeyCallback(v.window, onKey);
    glfwSetMouseButtonCallback(v.window, onMouseButton);
    glfwSetDropCallback(v.window, onDrop);
    glfwSetWindowCloseCallback(v.window, onClose);
    glfwSetWindowContentScaleCallback(v.window, onContentScale);
    float contentScaleX = 1, contentScaleY = 1;
    glfwGetWindowContentScale(v.window, &contentScaleX, &contentScaleY);
    v.uiScale = std::clamp(contentScaleX, 0.5f, 4.0f);
    glfwGetCursorPos(v.window, &v.cursorX, &v.cursorY);

    // Dear ImGui: its GLFW callbacks chain to the ones above.
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;  // the layout is fixed; nothing is written beside the user's files
    ImGui::StyleColorsDark();
    ImGui::GetStyle().WindowRounding = 4;
    ImGui::GetStyle().Colors[ImGuiCol_WindowBg].w = 0.88f;
    gBaseStyle = ImGui::GetStyle();
    ImGui_ImplGlfw_InitForOpenGL(v.window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    if (!v.frameView.init()) {
        ImGui_ImplOpenGL3_Shutdown();
        ImGui_ImplGlfw_Shutdown();
        ImGui::DestroyContext();
        glfwDestroyWindow(v.window);
        glfwTerminate();
        return 1;
    }

    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);

    Image windowShot;
    double prevS = nowS();
    v.playStartS = prevS;
    while (!v.quitNow) {
        auto frameStart = std::chrono::steady_clock::now();

        // 1. Poll events; while minimised, sleep and skip the frame.
        glfwPollEvents();
        if (gStopSignal || glfwWindowShouldClose(v.window)) break;
        int fbWidth = 0, fbHeight = 0;
        glfwGetFramebufferSize(v.window, &fbWidth, &fbHeight);
        if (fbWidth <= 0 || fbHeight <= 0 || glfwGetWindowAttrib(v.window, GLFW_ICONIFIED)) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            prevS = nowS();
            continue;
        }
        double dtS = std::clamp(nowS() - prevS, 0.0, 0.25);
        prevS = nowS();

        // 2. New frame.
        applyDisplaySettings(v);
        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        ImGui::NewFrame();

        // 3. Camera and shortcuts from input, unless ImGui wants the mouse or keyboard.
        handleInput(v, dtS);

        guardEdits(v);
        autosaveIfDue(v);

        // 4. Render with the engine.
        v.last.timeS = nowS();
        v.last.engineMs = renderFrame(v, fbWidth, fbHeight);

        // 5. Upload.
        auto t0 = std::chrono::steady_clock::now();
        v.frameView.upload(v.fb);
        v.last.uploadMs = msSince(t0);

        // 6. UI.
        t0 = std::chrono::steady_clock::now();
        v.drawUi();
        ImGui::Render();
        v.last.uiMs = msSince(t0);

        // 7. Draw the frame and the UI, swap.
        t0 = std::chrono::steady_clock::now();
        v.frameView.draw(fbWidth, fbHeight);
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        bool lastFrame = (options.frames > 0 && v.frameIndex + 1 >= options.frames) || v.quitNow || gStopSignal ||
                         glfwWindowShouldClose(v.window);
        // The screenshot is what the window shows (--hide-ui hides the UI), so it covers the
        // upload and the presentation as well as the engine.
        if (lastFrame && !options.screenshotPath.empty()) windowShot = readBackWindow(fbWidth, fbHeight);
        glfwSwapBuffers(v.window);
        v.last.presentMs = msSince(t0);
        v.last.frameMs = msSince(frameStart);

        updateTitle(v);
        v.history.push_back(v.last);
        while (!v.history.empty() && v.history.front().timeS < v.last.timeS - kHistoryS) v.history.pop_front();
        if (v.statsFile) writeStatsRow(v);
        ++v.frameIndex;
        if (options.frames > 0 && v.frameIndex >= options.frames) break;
    }

    // Shut down in reverse order.
    int status = 0;
    if (!options.screenshotPath.empty()) {
        std::string err = windowShot.width > 0 ? writePng(options.screenshotPath, windowShot)
                          : v.fb.width > 0     ? writePng(options.screenshotPath, v.fb.width, v.fb.height, v.fb.bytes())
                                               : options.screenshotPath + ": no frame was rendered";
        if (!err.empty()) {
            std::fprintf(stderr, "texview: screenshot not written: %s\n", err.c_str());
            status = 2;  // bad input (a folder that does not exist), as everywhere else
        }
    }
    if (v.statsFile) std::fclose(v.statsFile);
    v.freeThumbnails();
    v.frameView.shutdown();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(v.window);
    glfwTerminate();
    return status;
}

}  // namespace texview::app
