// The viewer's input: the GLFW callbacks queue events, and once a frame handleInput turns them
// into shortcuts, picks, light drags and camera motion (step 3 of the loop in viewer.cpp).
// Camera input is ignored while ImGui wants the mouse or the keyboard, or a dialog is open.
#include "viewer_state.h"

#include <texview/camera.h>
#include <texview/model_import.h>

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>

namespace texview::app {

namespace {

namespace fs = std::filesystem;

constexpr double kTapS = 0.25;            // H shorter than this toggles help; longer turns left
constexpr double kKeyframeStepS = 1.0 / 30;
constexpr double kFixedPlayStepS = 1.0 / 30;
constexpr double kDragThresholdPx = 4.0;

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

void handleDrops(Viewer& v) {
    std::vector<std::string> paths;
    paths.swap(v.droppedPaths);
    for (const std::string& p : paths) {
        std::string ext = fs::path(p).extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
        if (ext == ".json")
            v.requestOpen(p);
        else if (isModelPath(p))
            v.addMesh(p);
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
    for (const Viewer::KeyEvent& e : events) {
        if (e.press) v.framePresses.push_back(e);
        // A key that a prompt or a text field took is not the camera's until it is let go.
        std::vector<int>& taken = v.keysTakenByUi;
        taken.erase(std::remove(taken.begin(), taken.end(), e.key), taken.end());
        if (e.press && !keyboardFree) taken.push_back(e.key);
    }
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
            case GLFW_KEY_E: v.exportDialogRequested = true; break;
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
        case GLFW_KEY_N: v.togglePanelFold(); break;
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

// Presses and releases of the mouse buttons: the right one looks around, the left one picks,
// orbits (when dragged) or drags the light's dot.
void handleButtons(Viewer& v, bool mouseFree) {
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
}

// The cursor's motion since the last frame: a look, an orbit or a light drag; and the wheel.
void pointerMotion(Viewer& v, bool mouseFree, CameraInput& in) {
    double x = 0, y = 0;
    glfwGetCursorPos(v.window, &x, &y);
    glm::vec2 deltaPx(float(x - v.cursorX), float(y - v.cursorY));
    v.cursorX = x;
    v.cursorY = y;
    if (v.leftHeld && std::hypot(x - v.leftPressX, y - v.leftPressY) > kDragThresholdPx) v.leftDragging = true;

    if (v.looking) in.lookPx = deltaPx;
    if (v.draggingLight && v.leftDragging) dragLight(v, x, y);
    else if (v.leftDragging && v.cameraMode == CameraMode::Orbit) in.orbitPx = deltaPx;
    if (mouseFree) in.wheel = ImGui::GetIO().MouseWheel;
}

// The keys held down: fly, turn and look (the coursework's H K U J and the arrows).
void heldKeys(Viewer& v, bool keyboardFree, CameraInput& in) {
    bool ctrl = glfwGetKey(v.window, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
                glfwGetKey(v.window, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
    if (!keyboardFree || ctrl) return;
    const std::vector<int>& taken = v.keysTakenByUi;
    auto down = [&](int key) {
        if (std::find(taken.begin(), taken.end(), key) != taken.end()) return 0.0f;  // a prompt's answer
        return glfwGetKey(v.window, key) == GLFW_PRESS ? 1.0f : 0.0f;
    };
    in.move.x = down(GLFW_KEY_D) - down(GLFW_KEY_A);
    in.move.y = down(GLFW_KEY_W) - down(GLFW_KEY_S);
    in.move.z = down(GLFW_KEY_E) - down(GLFW_KEY_Q);
    bool hTurning = v.hPressS >= 0 && nowS() - v.hPressS >= kTapS && down(GLFW_KEY_H) > 0;
    in.turn.x = (hTurning ? 1.0f : 0.0f) + down(GLFW_KEY_LEFT) - down(GLFW_KEY_K) - down(GLFW_KEY_RIGHT);
    in.turn.y = down(GLFW_KEY_U) + down(GLFW_KEY_UP) - down(GLFW_KEY_J) - down(GLFW_KEY_DOWN);
    in.faster = down(GLFW_KEY_LEFT_SHIFT) + down(GLFW_KEY_RIGHT_SHIFT) > 0;
    in.slower = down(GLFW_KEY_LEFT_ALT) + down(GLFW_KEY_RIGHT_ALT) > 0;
}

// A playing path sets the camera: by the wall clock, or 1/30 s a frame with --play and --frames.
void advancePlayback(Viewer& v) {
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
}

// While recording, a keyframe every kKeyframeStepS.
void recordKeyframe(Viewer& v) {
    // Whole milliseconds, starting at 0, keep the saved file readable.
    double t = v.lastKeyS < 0 ? 0.0 : std::round((nowS() - v.recordStartS) * 1000) / 1000;
    if (v.lastKeyS < 0 || t - v.lastKeyS >= kKeyframeStepS) {
        const Camera& c = v.camera.camera();
        v.path.keyframes.push_back({t, c.position, c.target, c.up, c.fovYDeg});
        v.lastKeyS = t;
    }
}

}  // namespace

void installInputCallbacks(Viewer& v) {
    glfwSetWindowUserPointer(v.window, &v);
    glfwSetKeyCallback(v.window, onKey);
    glfwSetMouseButtonCallback(v.window, onMouseButton);
    glfwSetDropCallback(v.window, onDrop);
    glfwSetWindowCloseCallback(v.window, onClose);
    glfwSetWindowContentScaleCallback(v.window, onContentScale);
}

// Step 3 of the loop: shortcuts, picking, and the camera, unless ImGui wants the input.
void handleInput(Viewer& v, double dtS) {
    ImGuiIO& io = ImGui::GetIO();
    const bool keyboardFree = !io.WantCaptureKeyboard && !v.modalOpen;
    const bool mouseFree = (v.looking || !io.WantCaptureMouse) && !v.modalOpen;

    handleDrops(v);
    handleKeys(v, keyboardFree);
    handleButtons(v, mouseFree);
    if (v.modalOpen && v.looking) endLook(v);

    CameraInput in;
    in.dtS = float(dtS);
    pointerMotion(v, mouseFree, in);
    heldKeys(v, keyboardFree, in);

    // Flying by hand takes over from a playing path.
    bool steering = in.move != glm::vec3(0) || in.turn != glm::vec2(0) || in.lookPx != glm::vec2(0) ||
                    in.orbitPx != glm::vec2(0);
    if (v.playing && steering) {
        v.playing = false;
        v.info("path playback stopped: camera taken over");
    }
    if (v.playing)
        advancePlayback(v);
    else
        v.camera.update(in, v.cameraMode, v.pivot());

    if (v.recording) recordKeyframe(v);
}

}  // namespace texview::app
