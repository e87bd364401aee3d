#pragma once
// Everything the viewer holds between frames: the document (scene, file, unsaved flag), the
// engine's output, the view camera, the camera path, messages and the UI's own state.
// viewer.cpp owns start-up, the loop and shut-down; viewer_input.cpp the input; viewer_edits.cpp
// the edits and their check; viewer_files.cpp what is read and written; viewer_panels.cpp the
// ImGui panels.
#include "document.h"
#include "export.h"
#include "motion_quality.h"
#include "viewer.h"
#include "viewer_camera.h"
#include "viewer_gl.h"
#include "viewer_reference.h"

#include <texview/camera_path.h>
#include <texview/framebuffer.h>
#include <texview/mesh.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <atomic>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

struct GLFWwindow;
struct ImVec4;

namespace texview::app {

constexpr float kSidePanelWidth = 310;  // the editor's and the view panel's width at UI scale 1

struct LogLine {
    std::string text;
    bool error = false;
    double timeS = 0;  // glfwGetTime() when logged
};

// One frame's timings, milliseconds.
struct FrameTimes {
    double timeS = 0;
    double engineMs = 0;   // Renderer::render, wall clock
    double uploadMs = 0;   // glTexSubImage2D
    double uiMs = 0;       // building the ImGui panels
    double presentMs = 0;  // drawing the frame and the UI, swap
    double frameMs = 0;    // whole loop iteration
};

// The camera path's export (viewer_export.cpp): the Export dialog's settings, and the export
// running on a thread of its own while the viewer goes on.
struct ExportRun {
    std::thread thread;            // joinable while an export runs or waits to be joined
    std::atomic<bool> cancel{false};
    std::atomic<bool> finished{false};
    std::mutex m;                  // guards progress and result
    ExportProgress progress;
    ExportResult result;
    std::string out;               // what it writes
};

struct ExportSettings {
    std::string out = "camera_path.mp4";
    float fps = 30;
    int width = 0, height = 0;     // 0: the scene's render size, filled when the dialog opens
    int quality = 0;               // VideoQuality
    bool resume = false;           // image sequences: keep the frames whose files are complete
};

// Where an object added in the viewer went (world-space box), so the next one lands beside it.
struct AddedBox {
    glm::vec3 lo, hi;
};

// What to do once the unsaved-changes question is answered.
enum class Pending { None, Quit, Open };

struct Thumbnail {
    std::string name;  // file name inside the library (what the scene stores)
    unsigned texture = 0;
    int width = 0, height = 0;
};

struct Viewer {
    ViewerOptions options;
    GLFWwindow* window = nullptr;

    // The document.
    Scene scene;
    std::string scenePath;  // "" = untitled (the built-in scene)
    bool dirty = false;
    bool inputErrorSeen = false;  // the renderer reported bad input (a texture that did not load)
    int selected = -1;      // index into scene.objects, -1 = none
    std::vector<AddedBox> placed;  // boxes of the objects added since the scene was opened (placeAdded)

    // The engine's output.
    Renderer renderer;
    Framebuffer fb;
    FrameStats stats;
    FrameView frameView;
    Tessellation selectedSegmentsUsed;  // tessellation the engine used for the selection
    std::string titleShown;
    ReferenceView compare;         // reference view (F5) and split view (F6)

    // The view.
    CameraController camera;
    CameraMode cameraMode = CameraMode::Fly;
    float renderScale = 1;
    // Dynamic resolution: while the camera moves, lower the scale and, where the frame is bound
    // by geometry, coarsen the "auto" levels to hold targetFps; the frame after it stops renders
    // at renderScale and the scene's tolerance again.
    bool dynamicResolution = true;
    float targetFps = 60;
    MotionQuality motion;
    float scaleUsed = 1;          // the scale of the last frame (shown in the status bar)
    float lodFactorUsed = 1;      // the factor on render.lod_tolerance_px of the last frame
    Camera lastCamera;            // the camera of the last frame, to tell whether it moves
    bool vsync = true;
    bool vsyncApplied = true;
    float uiScale = 1;
    float uiScaleApplied = 0;
    float uiScaleEdit = 1;             // the slider's value until it is let go
    bool uiScaleEditing = false;
    bool showUi = true;
    bool showHelp = false;
    bool showEditor = true;
    bool showViewPanel = true;
    bool showLightGizmo = true;
    bool showShadowFaces = false;         // the shadow map's faces window (viewer_shadows.cpp)
    unsigned shadowFacesTexture = 0;      // GL texture of those faces, and the map it shows
    int shadowFacesRenders = -1;
    bool editorFolded = false;         // folded to a tab at the window's edge (N, or its button)
    bool viewFolded = false;
    float messagesHeight = 130;        // the Messages log at the view panel's foot, pixels (drag its bar)

    // Camera path: recording, playback, file.
    CameraPath path;
    bool recording = false;
    double recordStartS = 0;
    double lastKeyS = -1;
    bool playing = false;
    double playStartS = 0;
    bool playLoop = false;
    bool fixedPlayClock = false;  // --play with --frames: 1/30 s per frame, reproducible
    std::string pathFile = "camera_path.json";
    bool pathUnsaved = false;          // recorded in this session and not saved since
    bool replacePathAsked = false;     // Load path was pressed over an unsaved recording: ask first
    bool exportDialogRequested = false;
    ExportSettings exportSettings;
    std::unique_ptr<ExportRun> exportRun;  // null when no export has run since the last one ended

    // Messages: everything logged, and the last line shown in the status bar for a while.
    std::vector<LogLine> log;

    // Stats: the last few seconds, for the graphs.
    std::deque<FrameTimes> history;
    FrameTimes last;
    std::FILE* statsFile = nullptr;
    long frameIndex = 0;

    // Dialogs.
    bool openDialogRequested = false;
    bool saveAsDialogRequested = false;
    bool continueAfterSaveAs = false;  // the unsaved-changes "Save" of an untitled scene
    bool modalOpen = false;            // any popup modal was open last frame
    std::string openPathInput;
    std::vector<std::string> sceneFiles;  // assets/scenes/*.json, listed when Open is asked for
    std::string saveAsPathInput;
    std::string texturePathInput;
    int texturePathFor = -2;           // the object texturePathInput was filled from
    std::string normalPathInput, heightPathInput;  // the surface-detail panel's file fields
    int detailPathFor = -2;            // the object they were filled from
    Pending pending = Pending::None;
    Scene pendingScene;                // loaded, waiting for the unsaved-changes answer
    std::string pendingScenePath;
    bool quitNow = false;

    // Edits are validated before the engine sees them (guardEdits); the last valid scene comes
    // back when one breaks a rule. Unsaved edits are autosaved to the recovery file.
    long edits = 1, editsChecked = 0;
    Scene lastValidScene;
    double autosaveIntervalS = kAutosaveIntervalS;  // TEXVIEW_AUTOSAVE_S overrides it (tests)
    double lastAutosaveS = 0;
    bool recoveryOffered = false;      // a recovery file was found at start: ask once
    Scene recoveredScene;

    // Library thumbnails, loaded when the texture panel first needs them.
    std::vector<Thumbnail> thumbnails;
    bool thumbnailsLoaded = false;

    // Input: events queued by the GLFW callbacks, consumed once per frame.
    struct KeyEvent {
        int key = 0;
        int mods = 0;
        bool press = true;  // false: release
    };
    std::vector<KeyEvent> keyEvents;
    std::vector<KeyEvent> framePresses;  // this frame's presses, for dialogs that answer to keys
    // Keys pressed while a prompt or a text field had the keyboard: the prompt consumed them, so
    // the camera ignores them until they are released (D answers "Discard" and does not strafe).
    std::vector<int> keysTakenByUi;
    struct ButtonEvent {
        int button = 0;
        bool press = true;
        double x = 0, y = 0;  // cursor, window coordinates
    };
    std::vector<ButtonEvent> buttonEvents;
    std::vector<std::string> droppedPaths;
    bool looking = false;          // right button held: cursor captured
    bool leftHeld = false;
    bool leftDragging = false;
    bool draggingLight = false;
    double leftPressX = 0, leftPressY = 0;
    double cursorX = 0, cursorY = 0;
    double hPressS = -1;           // H held since; a short tap toggles help, holding turns

    // --- messages (viewer.cpp) ---
    void info(const std::string& text);
    void error(const std::string& text);
    void markDirty() {
        dirty = true;
        ++edits;
    }

    // --- files (viewer_files.cpp) ---
    bool requestOpen(const std::string& path);  // loads; asks first when there are unsaved changes
    void adoptScene(Scene scene, const std::string& path);
    bool save();                                // to scenePath, or asks for a path
    bool saveAs(const std::string& path);
    void restoreRecovered();                    // the recovery prompt's "Restore"
    void discardRecovery();                     // its "Discard", and discarding unsaved changes
    void requestQuit();
    void continuePending();

    // --- edits (viewer_edits.cpp) ---
    void addObject(Shape shape);
    void duplicateSelected();
    void deleteSelected();
    void frameSelection();
    void togglePanelFold();            // N: fold both panels, or unfold them when both are folded
    float freeWidthFraction() const;   // of the window's width, the part about its centre no panel covers
    glm::vec3 placeAdded(const Object& o, glm::vec3 wanted);  // where an added o meets no other added one
    void resetCamera();
    glm::vec3 pivot() const;
    void toggleRecording();
    void togglePlayback();

    // --- files (viewer_files.cpp) ---
    // Validates the image before it replaces the selected object's texture.
    bool applyImageTexture(const std::string& pathOrName);
    // An OBJ file (as typed or dropped, or a name in the model library) added as a mesh object in
    // front of the camera, its MTL materials and textures applying; false (and said) if it does not load.
    bool addMesh(const std::string& pathOrName);
    void takeScreenshot();
    bool savePath(const std::string& file);
    bool loadPath(const std::string& file);

    void loadThumbnails();
    void freeThumbnails();

    // --- panels (viewer_panels.cpp) ---
    void drawUi();
    void drawMenuBar();
    void drawEditor();
    void drawViewPanel();
    void drawHelp();
    void drawStatusBar();
    void drawDialogs();
    void drawGizmos();
    // The panels' sections, one a header, in the order drawn.
    void editorSceneList();
    void editorObject(Object& o);
    void editorMesh(Object& o);
    void editorMaterial(Material& m);
    void editorTexture(TextureDesc& t);
    void editorProcedural(ProceduralParams& p);
    void editorImageTexture(TextureDesc& t);
    void editorTextureLibrary(const TextureDesc& t);
    void editorBump(Bump& b);
    void editorSurfaceDetail(Object& o);
    // One map's file: the library's maps by name (those ending in `suffix`), a path, or none.
    // Returns whether `image` changed.
    bool editorDetailImage(const char* label, std::string& image, const std::string& drawnImage, const char* suffix,
                           std::string& pathInput);
    void viewCamera(float sceneRadius);
    void viewCameraPath();
    void viewLight(float sceneRadius);
    void viewShadows(float sceneRadius);  // viewer_shadows.cpp: inside the light's section
    void drawShadowFaces();               // the shadow map's six faces, a window of their own
    void viewRender();
    void viewViewerSettings();
    void viewStats();
    void viewMessages();
    void dialogOpenScene();
    void dialogSaveAs();
    void dialogRecovery();
    void dialogUnsavedChanges();
    void dialogExport();
    void dialogReplacePath();
    void viewExportProgress();  // inside the camera path's section while an export runs
    bool lightGizmoHit(double x, double y) const;  // window coordinates near the light dot
    ImVec4 freeRect() const;                       // the window's part no panel or bar covers (x0, y0, x1, y1)
    void lightEdgeMarker(const ImVec4& free) const;  // the light is off that part: a marker at its edge
    bool pressedThisFrame(int key) const;  // a key without modifiers, from this frame's events
};

// Inside a dialog: the last error while it is fresh, why its Open or Save did not close it.
void showRecentError(const std::vector<LogLine>& log);
// Before BeginPopupModal: an auto-sized dialog never grows past the window.
void limitDialogWidth();

// The light's dot and the selection box are projected with the view camera at the window size.
glm::vec4 projectToWindow(const Camera& camera, float windowWidth, float windowHeight, glm::vec3 world);

// --- the loop's steps that live beside their job (runViewer in viewer.cpp calls them) ---
double nowS();  // seconds since GLFW started (viewer.cpp)

// viewer_input.cpp: the GLFW callbacks queue events; handleInput (step 3) consumes them.
void installInputCallbacks(Viewer& v);
void handleInput(Viewer& v, double dtS);

// viewer_edits.cpp: an edit that breaks a rule is refused and the last valid scene comes back.
void guardEdits(Viewer& v);

// viewer_export.cpp: the export started from the dialog; pollExport joins it once it ends and
// says how it went, stopExport (at shut-down) stops it and waits, so a video is left playable.
bool startExport(Viewer& v);
void pollExport(Viewer& v);
void stopExport(Viewer& v);

// viewer_files.cpp.
int openStartupFiles(Viewer& v);  // 0, or the exit status (2) for a bad file named on the command line
void autosaveIfDue(Viewer& v);
void writeStatsRow(Viewer& v);
int writeExitScreenshot(const Viewer& v, const Image& windowShot);  // 0, or 2 when it cannot be written

}  // namespace texview::app
