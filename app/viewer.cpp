// The viewer's program: start-up, the main loop and shut-down. The loop runs in the block order
// of Dear ImGui's own example: poll -> new frame -> input -> engine -> upload -> UI -> swap.
// The other jobs have their own files: viewer_input.cpp (events, camera input), viewer_edits.cpp
// (edits and their check), viewer_files.cpp (everything read or written), viewer_panels.cpp (the
// ImGui panels), viewer_gl.cpp (the frame's texture), viewer_camera.cpp and viewer_reference.cpp.
#include "viewer.h"

#include "viewer_state.h"

#include <texview/camera.h>
#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/mesh.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

namespace texview::app {

namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t gStopSignal = 0;
void onStopSignal(int) { gStopSignal = 1; }

constexpr double kHistoryS = 5.0;          // the stats graphs show this many seconds

ImGuiStyle gBaseStyle;

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

void onGlfwError(int code, const char* text) { std::fprintf(stderr, "texview: GLFW error %d: %s\n", code, text); }

// --- start-up ---

// The view, the autosave clock and the UI's first state, from the options and the loaded scene.
void startSession(Viewer& v) {
    // A run of a fixed number of frames is a script (screenshots, timings): every frame at the set scale.
    if (v.options.frames > 0) v.dynamicResolution = false;
    if (const char* interval = std::getenv("TEXVIEW_AUTOSAVE_S"); interval && std::atof(interval) > 0)
        v.autosaveIntervalS = std::atof(interval);
    v.lastAutosaveS = 0;
    v.camera.reset(v.scene.camera, sceneBounds(v.scene).radius);
    v.showUi = !v.options.hideUi;
    v.openPathInput = v.scenePath;
}

// Window and GL 3.3 core context, at the asked size or the scene's render size.
bool openWindow(Viewer& v) {
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) {
        std::fprintf(stderr, "texview: cannot open a window (GLFW failed to start; is DISPLAY set?)\n");
        return false;
    }
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    int windowWidth = std::clamp(v.options.width.value_or(v.scene.render.width), 1, 16384);
    int windowHeight = std::clamp(v.options.height.value_or(v.scene.render.height), 1, 16384);
    v.window = glfwCreateWindow(windowWidth, windowHeight, "texview", nullptr, nullptr);
    if (!v.window) {
        std::fprintf(stderr, "texview: cannot create an OpenGL 3.3 core window\n");
        glfwTerminate();
        return false;
    }
    glfwMakeContextCurrent(v.window);
    glfwSwapInterval(1);
    installInputCallbacks(v);
    float contentScaleX = 1, contentScaleY = 1;
    glfwGetWindowContentScale(v.window, &contentScaleX, &contentScaleY);
    v.uiScale = std::clamp(contentScaleX, 0.5f, 4.0f);
    glfwGetCursorPos(v.window, &v.cursorX, &v.cursorY);
    return true;
}

// Dear ImGui (its GLFW callbacks chain to the viewer's), then the frame's texture.
bool startImGui(Viewer& v) {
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
    if (v.frameView.init()) return true;
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(v.window);
    glfwTerminate();
    return false;
}

// --- the loop's steps ---

// Panels that would leave less than this part of the window's width free fold to their tabs when
// the window opens or the UI scale changes (1280 px at UI scale 1.5: 27 % free).
constexpr float kMinFreeWidth = 0.3f;

void foldPanelsIfCrowded(Viewer& v) {
    int w = 0, h = 0;
    glfwGetWindowSize(v.window, &w, &h);
    if (w <= 0 || v.editorFolded || v.viewFolded || !v.showUi) return;
    const float covered = std::min(1.0f, 2 * kSidePanelWidth * v.uiScale / float(w));
    if (1 - covered >= kMinFreeWidth) return;
    v.editorFolded = v.viewFolded = true;
    char text[160];
    std::snprintf(text, sizeof text, "the panels would cover %.0f %% of the window: folded (N, or their tabs, unfolds them)",
                  100 * covered);
    v.info(text);
}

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
        foldPanelsIfCrowded(v);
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

// Step 2: new frame.
void beginFrame(Viewer& v) {
    applyDisplaySettings(v);
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
}

// Step 4: the engine renders the view camera at the framebuffer size times the render scale.
// The scene's own camera and size stay as loaded: they are what Save writes.
bool sameCamera(const Camera& a, const Camera& b) {
    return a.position == b.position && a.target == b.target && a.up == b.up && a.fovYDeg == b.fovYDeg &&
           a.near == b.near && a.far == b.far;
}

// While the camera moves, fewer pixels and coarser "auto" levels hold the target frame rate
// (app/motion_quality.h); the frame after it stops is drawn as the scene says.
MotionChoice frameQuality(Viewer& v) {
    const bool moving = !sameCamera(v.camera.camera(), v.lastCamera);
    v.lastCamera = v.camera.camera();
    return v.motion.next(v.dynamicResolution, moving, v.renderScale, v.targetFps,
                         {v.last.engineMs, v.stats.geometryMs, v.scaleUsed});
}

double renderFrame(Viewer& v, int fbWidth, int fbHeight) {
    const MotionChoice quality = frameQuality(v);
    v.scaleUsed = quality.scale;
    v.lodFactorUsed = quality.lodFactor;
    const View view{v.camera.camera(), std::max(1, int(std::lround(fbWidth * v.scaleUsed))),
                    std::max(1, int(std::lround(fbHeight * v.scaleUsed)))};
    // The coarser levels for this frame only: the scene (what Save writes) keeps its tolerance.
    const float tolerance = v.scene.render.lodTolerancePx;
    v.scene.render.lodTolerancePx = tolerance * quality.lodFactor;
    auto t0 = std::chrono::steady_clock::now();
    v.stats = v.renderer.render(v.scene, view, v.fb);
    double ms = msSince(t0);
    v.scene.render.lodTolerancePx = tolerance;
    if (v.selected >= 0 && v.selected < int(v.scene.objects.size()))
        v.selectedSegmentsUsed = v.renderer.tessellationUsed(std::size_t(v.selected));
    if (const std::string line = v.compare.compose(v.scene, view, v.fb); !line.empty()) v.info(line);
    // Named with the scene file, as `render` names it (issue 21, F7).
    for (const std::string& m : v.renderer.takeMessages()) {
        v.error((v.scenePath.empty() ? std::string("the built-in scene") : oneLine(v.scenePath)) + ": " + m);
        v.inputErrorSeen = true;
    }
    return ms;
}

// Step 5: the frame to its texture.
void uploadFrame(Viewer& v) {
    auto t0 = std::chrono::steady_clock::now();
    v.frameView.upload(v.fb);
    v.last.uploadMs = msSince(t0);
}

// Step 6: the panels.
void buildUi(Viewer& v) {
    auto t0 = std::chrono::steady_clock::now();
    v.drawUi();
    ImGui::Render();
    v.last.uiMs = msSince(t0);
}

// Step 7: draw the frame and the UI, swap. The screenshot is what the window shows (--hide-ui
// hides the UI), so it covers the upload and the presentation as well as the engine.
void present(Viewer& v, int fbWidth, int fbHeight, Image& windowShot) {
    auto t0 = std::chrono::steady_clock::now();
    v.frameView.draw(fbWidth, fbHeight);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    const int frames = v.options.frames;
    bool lastFrame = (frames > 0 && v.frameIndex + 1 >= frames) || v.quitNow || gStopSignal ||
                     glfwWindowShouldClose(v.window);
    if (lastFrame && !v.options.screenshotPath.empty()) windowShot = readBackWindow(fbWidth, fbHeight);
    glfwSwapBuffers(v.window);
    v.last.presentMs = msSince(t0);
}

// Step 8: the title, the graphs' history, the stats row and an export that has ended.
void endFrame(Viewer& v, std::chrono::steady_clock::time_point frameStart) {
    v.last.frameMs = msSince(frameStart);
    pollExport(v);
    updateTitle(v);
    v.history.push_back(v.last);
    while (!v.history.empty() && v.history.front().timeS < v.last.timeS - kHistoryS) v.history.pop_front();
    if (v.statsFile) writeStatsRow(v);
    ++v.frameIndex;
}

// The main loop. Returns the last frame as the window showed it, when a screenshot is asked for.
Image runLoop(Viewer& v) {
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
        const double dtS = std::clamp(nowS() - prevS, 0.0, 0.25);
        prevS = nowS();

        // 2. New frame.
        beginFrame(v);

        // 3. Camera and shortcuts from input, unless ImGui wants the mouse or keyboard; then the
        // edits' check and the autosave.
        handleInput(v, dtS);
        guardEdits(v);
        autosaveIfDue(v);

        // 4. Render with the engine.
        v.last.timeS = nowS();
        v.last.engineMs = renderFrame(v, fbWidth, fbHeight);

        // 5.-7. Upload, UI, draw and swap.
        uploadFrame(v);
        buildUi(v);
        present(v, fbWidth, fbHeight, windowShot);

        // 8. End the frame.
        endFrame(v, frameStart);
        if (v.options.frames > 0 && v.frameIndex >= v.options.frames) break;
    }
    return windowShot;
}

// Shut down in reverse order.
void shutDown(Viewer& v) {
    stopExport(v);
    if (v.statsFile) std::fclose(v.statsFile);
    v.freeThumbnails();
    v.frameView.shutdown();
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwDestroyWindow(v.window);
    glfwTerminate();
}

}  // namespace

double nowS() { return glfwGetTime(); }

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

// --- the program ---

int runViewer(const ViewerOptions& options) {
    auto owned = std::make_unique<Viewer>();
    Viewer& v = *owned;
    v.options = options;

    // The scene, the camera path and the stats file first: a bad one is an error before any window.
    if (int status = openStartupFiles(v); status != 0) return status;
    startSession(v);

    // The window, Dear ImGui and the frame's texture.
    if (!openWindow(v) || !startImGui(v)) {
        if (v.statsFile) std::fclose(v.statsFile);
        return 1;
    }
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);

    const Image windowShot = runLoop(v);

    // A run of --frames is a script, so bad input fails it as it fails `render`: exit 2 and no
    // screenshot (an old file there stays). A person at the window saw the message instead.
    const bool failed = v.options.frames > 0 && v.inputErrorSeen;
    const int status = failed ? 2 : writeExitScreenshot(v, windowShot);
    shutDown(v);
    return status;
}

}  // namespace texview::app
