// The viewer's ImGui panels: menu bar, the editor (scene, object, material, texture, bump), the
// view panel (camera, light, render, stats, messages), dialogs, the help overlay and the gizmos.
// Every widget edits the scene in place; the engine shows the change in the next frame.
#include "viewer_state.h"

#include <texview/camera.h>
#include <texview/model.h>
#include <texview/model_import.h>
#include <texview/texture.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <filesystem>
#include <thread>

namespace texview::app {

namespace {

namespace fs = std::filesystem;

constexpr const char* kOpenDialogTitle = "Open a scene or add a model";
constexpr double kStatusShowS = 10.0;  // how long the last message stays in the status bar
constexpr float kDialogTextWidthEm = 34;  // dialogs wrap their messages at this many font sizes

template <class E, std::size_t N>
bool comboEnum(const char* label, E& value, const std::array<E, N>& values) {
    bool changed = false;
    if (ImGui::BeginCombo(label, toString(value))) {
        for (E e : values) {
            bool isSelected = e == value;
            if (ImGui::Selectable(toString(e), isSelected)) {
                changed = e != value;
                value = e;
            }
            if (isSelected) ImGui::SetItemDefaultFocus();
        }
        ImGui::EndCombo();
    }
    return changed;
}

constexpr std::array kShapes{Shape::Cube, Shape::Sphere, Shape::Cylinder, Shape::Plane};
constexpr std::array kShadings{Shading::Flat, Shading::Gouraud, Shading::Phong};
constexpr std::array kTexCoords{TexCoordMode::Affine, TexCoordMode::Subdivided, TexCoordMode::Perspective};
constexpr std::array kFilters{Filter::Nearest, Filter::Bilinear, Filter::Trilinear, Filter::Anisotropic};
constexpr std::array kDebugViews{DebugView::None, DebugView::Depth, DebugView::Normals, DebugView::Uv,
                                 DebugView::Overdraw};
constexpr std::array kProjections{Projection::Uv, Projection::Planar, Projection::Cylindrical, Projection::Spherical,
                                   Projection::Box};
constexpr std::array kTextureTypes{TextureType::None, TextureType::Procedural, TextureType::Image};
constexpr std::array kFunctions{ProceduralFunction::Checker, ProceduralFunction::Stripes, ProceduralFunction::Marble,
                                ProceduralFunction::Wood,    ProceduralFunction::Noise,   ProceduralFunction::Dots};
constexpr std::array kBumpModes{BumpMode::Noise, BumpMode::VertexRandom};
constexpr std::array kHeightModes{HeightMode::Bump, HeightMode::Parallax, HeightMode::Displace};

// The library's surface-detail maps (SPEC §8) are named *_normal.png and *_height.png.
bool endsWith(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}
bool isDetailMap(const std::string& name) { return endsWith(name, "_normal.png") || endsWith(name, "_height.png"); }

// Scale components must stay non-zero (SPEC §5): a drag through 0 stops at +-0.001.
void keepNonZero(glm::vec3& s) {
    for (int i = 0; i < 3; ++i)
        if (std::abs(s[i]) < 1e-3f) s[i] = s[i] < 0 ? -1e-3f : 1e-3f;
}
void keepNonZero(glm::vec2& s) {
    for (int i = 0; i < 2; ++i)
        if (std::abs(s[i]) < 1e-3f) s[i] = s[i] < 0 ? -1e-3f : 1e-3f;
}

std::string objectLabel(const Object& o, int index) {
    std::string label = std::to_string(index) + ": ";
    label += o.name.empty() ? std::string(toString(o.shape)) : o.name;
    if (o.texture.type == TextureType::Image) label += "  [" + fs::path(o.texture.image).filename().string() + "]";
    if (o.texture.type == TextureType::Procedural) label += std::string("  [") + toString(o.texture.procedural.function) + "]";
    return label + "##obj" + std::to_string(index);
}

struct KeyHelp {
    const char* keys;
    const char* action;
};

const KeyHelp kHelp[] = {
    {"Right mouse (hold)", "look around (fly camera, cursor captured)"},
    {"W / S", "fly forward / back"},
    {"A / D", "fly left / right"},
    {"Q / E", "fly down / up"},
    {"Shift / Alt (held)", "fly 4x faster / 4x slower"},
    {"Mouse wheel", "fly speed (shown in the status bar); zoom in orbit mode"},
    {"H / K (held)", "turn left / right (coursework keys; a short tap on H shows this help)"},
    {"U / J (held)", "look up / down (coursework keys)"},
    {"Arrow keys", "turn and look, like H K U J"},
    {"O", "switch fly / orbit camera"},
    {"Left drag", "orbit mode: orbit around the selected object"},
    {"Left click", "select the object under the cursor (background: none)"},
    {"Left drag on light dot", "move the light in the view plane"},
    {"F", "frame the selected object (or the whole scene)"},
    {"Home", "reset the camera to the scene's camera"},
    {"T", "textures on / off"},
    {"R", "start / stop recording a camera path"},
    {"P", "play / stop the camera path"},
    {"F12", "screenshot of the frame without UI (timestamped PNG in the current folder)"},
    {"F5", "reference view: the exact ray-cast image in the background, then the difference as a heat map"},
    {"F6", "split view: the scene's settings left of the wiper, a second set right (Compare panel)"},
    {"F7 / [ ]", "heat map or reference image / move the wiper"},
    {"Tab", "hide / show the UI"},
    {"N", "fold / unfold both panels (or their fold buttons), so the view is free"},
    {"Delete / Ctrl+D", "delete / duplicate the selected object"},
    {"Ctrl+O", "open a scene by path (or drop a .json on the window); an .obj is added as a mesh"},
    {"Drop a model file", "add it (.obj, .glb, .stl, ...) as a mesh in front of the camera, with its MTL materials"},
    {"Ctrl+E", "export the camera path to a video or image sequence"},
    {"Ctrl+S / Ctrl+Shift+S", "save / save as (atomic; previous file kept as .bak)"},
    {"Ctrl+Q", "quit (asks first if there are unsaved changes)"},
    {"Drop an image file", "use it as the selected object's texture"},
    {"H (tap) / F1", "this help"},
    {"Esc", "close help / stop playback / clear the selection"},
};

// The editor and the view panel fill the height between the menu bar and the status bar, one on
// each side. False when the panel is collapsed (it is ended then). A button at its top folds it
// to a tab at the window's edge (N folds and unfolds both).
bool beginSidePanel(const char* name, bool right, float uiScale, bool& folded) {
    ImGuiIO& io = ImGui::GetIO();
    float top = ImGui::GetFrameHeight();
    float width = kSidePanelWidth * uiScale;
    float bottom = ImGui::GetFrameHeightWithSpacing() + 4 * uiScale;
    ImGui::SetNextWindowPos(ImVec2(right ? io.DisplaySize.x - width : 0, top), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(width, io.DisplaySize.y - top - bottom), ImGuiCond_Always);
    if (!ImGui::Begin(name, nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse)) {
        ImGui::End();
        return false;
    }
    if (ImGui::SmallButton(right ? ">> fold (N)" : "<< fold (N)")) folded = true;
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("fold the panel to a tab at the window's edge, so the view is free");
    return true;
}

// A folded panel: a small tab at its edge, under the menu bar, that unfolds it.
void foldedTab(const char* name, bool right, float uiScale, bool& folded) {
    ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(right ? io.DisplaySize.x : 0, ImGui::GetFrameHeight() + 4 * uiScale),
                            ImGuiCond_Always, ImVec2(right ? 1.0f : 0.0f, 0));
    const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                                   ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings;
    const std::string id = std::string("##folded ") + name;
    if (ImGui::Begin(id.c_str(), nullptr, flags)) {
        const std::string label = right ? std::string("<< ") + name : std::string(name) + " >>";
        if (ImGui::SmallButton(label.c_str())) folded = false;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("unfold the %s panel (N: both)", name);
    }
    ImGui::End();
}

// Disabled (grey) text that wraps at the panel's edge instead of running past it.
void textDisabledWrapped(const char* fmt, ...) IM_FMTARGS(1);
void textDisabledWrapped(const char* fmt, ...) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyle().Colors[ImGuiCol_TextDisabled]);
    va_list args;
    va_start(args, fmt);
    ImGui::TextWrappedV(fmt, args);
    va_end(args);
    ImGui::PopStyleColor();
}

}  // namespace

// Wrapped at the dialog's width (a long path in an error would otherwise widen an auto-sized
// dialog past the window).
void showRecentError(const std::vector<LogLine>& log) {
    if (log.empty() || !log.back().error || glfwGetTime() - log.back().timeS >= kStatusShowS) return;
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.4f, 1));
    ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + kDialogTextWidthEm * ImGui::GetFontSize());
    ImGui::TextUnformatted(log.back().text.c_str());
    ImGui::PopTextWrapPos();
    ImGui::PopStyleColor();
}

// Dialogs size to their content, but never past the window.
void limitDialogWidth() {
    const ImVec2 d = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowSizeConstraints(ImVec2(0, 0), ImVec2(std::max(100.0f, d.x * 0.95f), std::max(100.0f, d.y * 0.95f)));
}

void Viewer::drawUi() {
    if (showUi) {
        drawMenuBar();
        drawGizmos();
        if (showEditor) editorFolded ? foldedTab("Editor", false, uiScale, editorFolded) : drawEditor();
        if (showViewPanel) viewFolded ? foldedTab("View", true, uiScale, viewFolded) : drawViewPanel();
        drawStatusBar();
    }
    if (showHelp) drawHelp();
    if (showShadowFaces) drawShadowFaces();
    drawDialogs();
    modalOpen = ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId | ImGuiPopupFlags_AnyPopupLevel);
}

void Viewer::drawMenuBar() {
    if (!ImGui::BeginMainMenuBar()) return;
    if (ImGui::BeginMenu("File")) {
        if (ImGui::MenuItem("Open...", "Ctrl+O")) openDialogRequested = true;
        if (ImGui::MenuItem("Save", "Ctrl+S")) save();
        if (ImGui::MenuItem("Save as...", "Ctrl+Shift+S")) saveAsDialogRequested = true;
        ImGui::Separator();
        if (ImGui::MenuItem("Screenshot", "F12")) takeScreenshot();
        ImGui::Separator();
        if (ImGui::MenuItem("Quit", "Ctrl+Q")) requestQuit();
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("View")) {
        ImGui::MenuItem("Editor panel", nullptr, &showEditor);
        ImGui::MenuItem("View panel", nullptr, &showViewPanel);
        if (ImGui::MenuItem(editorFolded && viewFolded ? "Unfold the panels" : "Fold the panels", "N")) togglePanelFold();
        ImGui::MenuItem("Light gizmo", nullptr, &showLightGizmo);
        if (ImGui::MenuItem("Hide UI", "Tab")) showUi = false;
        ImGui::MenuItem("Help", "H", &showHelp);
        ImGui::EndMenu();
    }
    if (ImGui::BeginMenu("Camera")) {
        if (ImGui::MenuItem("Fly", "O", cameraMode == CameraMode::Fly)) cameraMode = CameraMode::Fly;
        if (ImGui::MenuItem("Orbit selection", "O", cameraMode == CameraMode::Orbit)) cameraMode = CameraMode::Orbit;
        if (ImGui::MenuItem("Frame selection", "F")) frameSelection();
        if (ImGui::MenuItem("Reset to scene camera", "Home")) resetCamera();
        ImGui::Separator();
        if (ImGui::MenuItem(recording ? "Stop recording" : "Record path", "R")) toggleRecording();
        if (ImGui::MenuItem(playing ? "Stop playback" : "Play path", "P")) togglePlayback();
        if (ImGui::MenuItem("Export path...", "Ctrl+E", false, !path.keyframes.empty() || exportRun))
            exportDialogRequested = true;
        ImGui::EndMenu();
    }
    ImGui::EndMainMenuBar();
}

// --- the editor (left): the scene's objects, then the selected object's sections ---

void Viewer::drawEditor() {
    if (!beginSidePanel("Editor", false, uiScale, editorFolded)) return;
    ImGui::PushItemWidth(-90 * uiScale);
    editorSceneList();
    if (selected >= 0 && selected < int(scene.objects.size())) {
        Object& o = scene.objects[selected];
        editorObject(o);
        if (o.shape == Shape::Mesh && o.model && !o.model->levels[0].parts.empty()) {
            editorMesh(o);
            // Shown as the first part draws them; an edit makes the material or texture the
            // scene's own, for every part (the MTL's no longer apply). The model is not read again.
            const Object drawn = meshPartObject(o, *o.model, o.model->levels[0].parts[0]);
            Material material = drawn.material;
            TextureDesc texture = drawn.texture;
            if (texture.type == TextureType::Image && texture.image.empty()) texture.type = TextureType::None;
            const long before = edits;
            editorMaterial(material);
            if (edits != before) o.material = material, o.fileMaterial = false;
            const long between = edits;
            const std::string imageBefore = o.texture.image;
            editorTexture(texture);
            // An image picked by path or thumbnail is written straight to the object (applyImageTexture).
            if (edits != between && o.texture.image == imageBefore) o.texture = texture, o.fileTexture = false;
        } else {
            editorMaterial(o.material);
            editorTexture(o.texture);
        }
        editorBump(o.bump);
        editorSurfaceDetail(o);
    } else {
        ImGui::Separator();
        ImGui::TextWrapped("Select an object to edit its transform, material, texture and bump.");
    }
    ImGui::PopItemWidth();
    ImGui::End();
}

void Viewer::editorSceneList() {
    if (!ImGui::CollapsingHeader("Scene", ImGuiTreeNodeFlags_DefaultOpen)) return;
    ImGui::BeginChild("objects", ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * 7), true);
    for (int i = 0; i < int(scene.objects.size()); ++i)
        if (ImGui::Selectable(objectLabel(scene.objects[i], i).c_str(), selected == i)) selected = i;
    if (scene.objects.empty()) ImGui::TextDisabled("no objects: add one below");
    ImGui::EndChild();
    ImGui::TextUnformatted("Add in front of the camera:");
    for (Shape s : kShapes) {
        if (s != Shape::Cube) ImGui::SameLine();
        if (ImGui::Button(toString(s))) addObject(s);
    }
    ImGui::SameLine();
    if (ImGui::Button("mesh...")) openDialogRequested = true;  // an .obj by path, or drop one
    bool haveSelection = selected >= 0 && selected < int(scene.objects.size());
    if (!haveSelection) ImGui::BeginDisabled();
    if (ImGui::Button("Duplicate (Ctrl+D)")) duplicateSelected();
    ImGui::SameLine();
    if (ImGui::Button("Delete (Del)")) deleteSelected();
    if (!haveSelection) ImGui::EndDisabled();
    ImGui::TextDisabled("Click an object in the view to select it.");
}

void Viewer::editorObject(Object& o) {
    if (!ImGui::CollapsingHeader("Object", ImGuiTreeNodeFlags_DefaultOpen)) return;
    float dragStep = std::max(0.001f, sceneBounds(scene).radius * 0.002f);
    if (ImGui::InputText("name", &o.name)) markDirty();
    if (o.shape == Shape::Mesh) ImGui::TextDisabled("shape: mesh (its file below)");
    else if (comboEnum("shape", o.shape, kShapes)) markDirty();
    if (ImGui::DragFloat3("position", &o.position.x, dragStep, 0, 0, "%.3f")) markDirty();
    if (ImGui::DragFloat3("rotation", &o.rotationDeg.x, 0.5f, -360, 360, "%.1f deg")) markDirty();
    if (ImGui::DragFloat3("scale", &o.scale.x, 0.01f, 0, 0, "%.3f")) {
        keepNonZero(o.scale);
        markDirty();
    }
    if (o.shape == Shape::Mesh) {
        if (ImGui::Checkbox("auto level (off: the file as it is)", &o.autoSegments)) markDirty();
        return;
    }
    if (ImGui::Checkbox("auto tessellation", &o.autoSegments)) markDirty();
    int minSegments = (o.shape == Shape::Sphere || o.shape == Shape::Cylinder) ? 3 : 1;
    if (!o.autoSegments) {
        if (ImGui::SliderInt("segments", &o.segments, minSegments, 256, "%d", ImGuiSliderFlags_Logarithmic)) {
            o.segments = std::clamp(o.segments, minSegments, 4096);
            markDirty();
        }
    }
    if (selectedSegmentsUsed.rows > 1)
        ImGui::TextDisabled("the engine uses %d segments x %d rows", selectedSegmentsUsed.segments,
                            selectedSegmentsUsed.rows);
    else
        ImGui::TextDisabled("the engine uses %d segments", selectedSegmentsUsed.segments);
}

// What a loaded mesh is and how it is drawn: the file, its triangles, the level this frame drew,
// and the MTL materials (which apply while the scene gives no material or texture of its own).
void Viewer::editorMesh(Object& o) {
    ImGui::TextWrapped("file: %s", o.file.c_str());
    if (!o.model) {
        ImGui::TextDisabled("not loaded");
        return;
    }
    const Model& m = *o.model;
    const std::size_t level = std::min(std::size_t(std::max(0, selectedSegmentsUsed.segments)), m.levels.size() - 1);
    textDisabledWrapped("%zu triangles in the file; drawn: level %zu of %zu, %zu triangles (error %.3g units)",
                        m.triangleCount(), level, m.levels.size() - 1, m.levels[level].triangles,
                        double(m.levels[level].errorObject * m.halfExtent));
    textDisabledWrapped("%s, %s", m.hasUvs ? "texture coordinates" : "no texture coordinates (uv draws as box)",
                        m.hasNormals ? "the file's normals" : "normals computed");
    // The file's up axis (OBJ declares none): y-up files, as Blender writes them, stand on the floor.
    // The model is read turned (texview/model.h), so a new axis reads it again.
    int up = o.up == 'y' ? 0 : 1;
    if (ImGui::Combo("up axis", &up, "y (Blender, Maya)\0z (as the scene)\0")) {
        const char axis = up == 0 ? 'y' : 'z';
        const std::string path = resolveModelPath(o.file, scene.sourceDir);
        Result<std::shared_ptr<const Model>> again = path.empty()
            ? Result<std::shared_ptr<const Model>>::failure(o.file + ": no longer found")
            : loadModelCached(path, o.creaseDeg, axis);
        if (again) {
            o.up = axis;
            o.model = *again;
            markDirty();
        } else {
            error(again.error() + " (the up axis is unchanged)");
        }
        return;  // `m` was the model read with the old axis
    }
    int sides = o.sides;
    if (ImGui::Combo("sides", &sides, "auto\0one (back faces culled)\0two\0")) {
        o.sides = sides;
        markDirty();
    }
    if (o.sides == 0) ImGui::TextDisabled("auto: %s", m.open ? "open, so both sides are drawn" : "closed, one side");
    for (const ModelMaterial& mm : m.materials) {
        if (mm.name.empty() && m.materials.size() == 1) break;
        textDisabledWrapped("MTL %s: Kd %.2f %.2f %.2f, Ns %.0f%s%s%s", mm.name.empty() ? "(none)" : mm.name.c_str(),
                            double(mm.kd.r), double(mm.kd.g), double(mm.kd.b), double(mm.ns),
                            mm.mapKd.empty() ? "" : ", map_Kd ", mm.mapKd.c_str(), mm.missing ? " (in no MTL file: light grey)" : "");
    }
    if (!o.fileMaterial || !o.fileTexture) {
        if (ImGui::Button("Use the MTL's material and texture")) {
            o.fileMaterial = o.fileTexture = true;
            o.material = Material{};
            o.texture = TextureDesc{};
            markDirty();
        }
    } else {
        textDisabledWrapped("material and texture: the MTL's (edit either to override it)");
    }
}

void Viewer::editorMaterial(Material& m) {
    if (!ImGui::CollapsingHeader("Material", ImGuiTreeNodeFlags_DefaultOpen)) return;
    if (ImGui::ColorEdit3("colour", &m.color.x)) markDirty();
    if (ImGui::SliderFloat("ka", &m.ka, 0, 1)) markDirty();
    if (ImGui::SliderFloat("kd", &m.kd, 0, 1)) markDirty();
    if (ImGui::SliderFloat("ks", &m.ks, 0, 1)) markDirty();
    if (ImGui::SliderFloat("shininess", &m.shininess, 0, 512, "%.1f", ImGuiSliderFlags_Logarithmic)) {
        m.shininess = std::max(0.0f, m.shininess);
        markDirty();
    }
}

void Viewer::editorTexture(TextureDesc& t) {
    if (!ImGui::CollapsingHeader("Texture", ImGuiTreeNodeFlags_DefaultOpen)) return;
    TextureType before = t.type;
    if (comboEnum("type", t.type, kTextureTypes)) {
        markDirty();
        if (t.type == TextureType::Image && t.image.empty()) {
            // Start from the checker of the library so the choice shows at once.
            t.image = TextureLibrary::resolve("checker.png", "").empty() ? "" : "checker.png";
            if (t.image.empty()) t.type = before;
        }
    }
    if (t.type == TextureType::Procedural) editorProcedural(t.procedural);
    if (t.type == TextureType::Image) editorImageTexture(t);
    if (t.type == TextureType::None) ImGui::TextDisabled("untextured: the material colour alone");
}

void Viewer::editorProcedural(ProceduralParams& p) {
    ProceduralFunction f = p.function;
    if (comboEnum("function", p.function, kFunctions)) markDirty();
    if (ImGui::ColorEdit3("colour 0", &p.color0.x)) markDirty();
    if (ImGui::ColorEdit3("colour 1", &p.color1.x)) markDirty();
    if (ImGui::SliderFloat("frequency", &p.frequency, 0.1f, 64, "%.2f", ImGuiSliderFlags_Logarithmic)) markDirty();
    if (f == ProceduralFunction::Marble || f == ProceduralFunction::Wood)
        if (ImGui::SliderFloat("turbulence", &p.turbulence, 0, 8)) markDirty();
    if (f == ProceduralFunction::Marble || f == ProceduralFunction::Wood || f == ProceduralFunction::Noise)
        if (ImGui::SliderInt("octaves", &p.octaves, 1, 8)) markDirty();
    if (f == ProceduralFunction::Wood)
        if (ImGui::SliderFloat("rings", &p.rings, 1, 32)) markDirty();
    if (f == ProceduralFunction::Dots)
        if (ImGui::SliderFloat("dot radius", &p.radius, 0.02f, 0.5f)) markDirty();
}

void Viewer::editorImageTexture(TextureDesc& t) {
    ImGui::TextWrapped("image: %s", t.image.c_str());
    if (texturePathFor != selected) {
        texturePathInput = t.image;
        texturePathFor = selected;
    }
    ImGui::InputTextWithHint("##texpath", "any image file (PNG, JPEG, BMP, TGA)", &texturePathInput);
    ImGui::SameLine();
    if (ImGui::Button("Open")) applyImageTexture(texturePathInput);
    ImGui::TextDisabled("or drop an image file on the window");
    editorTextureLibrary(t);
    if (comboEnum("projection", t.projection, kProjections)) markDirty();
    if (ImGui::DragFloat2("scale##tex", &t.scale.x, 0.01f, 0, 0, "%.2f")) {
        keepNonZero(t.scale);
        markDirty();
    }
    if (ImGui::DragFloat2("offset", &t.offset.x, 0.005f, 0, 0, "%.3f")) markDirty();
}

// The library's thumbnails: a click makes one the selected object's texture.
void Viewer::editorTextureLibrary(const TextureDesc& t) {
    if (!ImGui::TreeNodeEx("Library", ImGuiTreeNodeFlags_DefaultOpen)) return;
    if (!thumbnailsLoaded) loadThumbnails();
    float side = 48 * uiScale;
    float avail = ImGui::GetContentRegionAvail().x;
    int perRow = std::max(1, int(avail / (side + ImGui::GetStyle().ItemSpacing.x + 8 * uiScale)));
    int placed = 0;
    for (int i = 0; i < int(thumbnails.size()); ++i) {
        const Thumbnail& th = thumbnails[i];
        if (isDetailMap(th.name)) continue;  // the surface-detail panel lists those
        if (placed++ % perRow) ImGui::SameLine();
        bool current = fs::path(t.image).filename() == th.name;
        ImGui::PushID(i);
        ImVec4 bg = current ? ImVec4(0.9f, 0.7f, 0.1f, 1) : ImVec4(0, 0, 0, 0);
        if (ImGui::ImageButton(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(th.texture)),
                               ImVec2(side, side), ImVec2(0, 0), ImVec2(1, 1), int(3 * uiScale), bg))
            if (applyImageTexture(th.name)) texturePathInput = th.name;
        if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s (%dx%d)", th.name.c_str(), th.width, th.height);
        ImGui::PopID();
    }
    if (thumbnails.empty()) textDisabledWrapped("no PNG files in %s", TextureLibrary::libraryDir().c_str());
    ImGui::TreePop();
}

void Viewer::editorBump(Bump& b) {
    if (!ImGui::CollapsingHeader("Bump", ImGuiTreeNodeFlags_DefaultOpen)) return;
    if (comboEnum("mode", b.mode, kBumpModes)) markDirty();
    if (ImGui::SliderFloat("amplitude", &b.amplitude, 0, 1, b.amplitude == 0 ? "off" : "%.3f")) markDirty();
    if (ImGui::SliderFloat("frequency##bump", &b.frequency, 0.25f, 64, "%.2f", ImGuiSliderFlags_Logarithmic))
        markDirty();
    if (b.mode == BumpMode::VertexRandom) {
        int seed = int(b.seed);
        if (ImGui::InputInt("seed", &seed)) {
            b.seed = std::uint32_t(std::max(0, seed));
            markDirty();
        }
    }
}

// SPEC §8: the object's normal map and height map. A mesh shows its MTL file's maps while the
// scene gives none; choosing one here makes it the scene's.
void Viewer::editorSurfaceDetail(Object& o) {
    if (!ImGui::CollapsingHeader("Surface detail", ImGuiTreeNodeFlags_DefaultOpen)) return;
    Object drawn = o;
    if (o.shape == Shape::Mesh && o.model && !o.model->levels[0].parts.empty())
        drawn = meshPartObject(o, *o.model, o.model->levels[0].parts[0]);
    if (detailPathFor != selected) {
        normalPathInput = o.normalMap.image;
        heightPathInput = o.heightMap.image;
        detailPathFor = selected;
    }
    ImGui::PushID("normal_map");
    if (editorDetailImage("normal map", o.normalMap.image, drawn.normalMap.image, "_normal.png", normalPathInput)) {
        if (o.normalMap.image.empty()) o.normalMap = NormalMapDesc{};
        markDirty();
    }
    if (!o.normalMap.image.empty()) {
        if (ImGui::SliderFloat("strength", &o.normalMap.strength, 0, 4, o.normalMap.strength == 0 ? "off" : "%.2f"))
            markDirty();
        int y = o.normalMap.yDown ? 1 : 0;
        if (ImGui::Combo("y", &y, "up (OpenGL, Blender, glTF)\0down (Direct3D)\0")) {
            o.normalMap.yDown = y == 1;
            markDirty();
        }
    }
    ImGui::PopID();
    ImGui::PushID("height_map");
    if (editorDetailImage("height map", o.heightMap.image, drawn.heightMap.image, "_height.png", heightPathInput)) {
        if (o.heightMap.image.empty()) o.heightMap = HeightMapDesc{};
        markDirty();
    }
    if (!o.heightMap.image.empty()) {
        if (comboEnum("mode", o.heightMap.mode, kHeightModes)) markDirty();
        if (ImGui::SliderFloat("scale", &o.heightMap.scale, 0, 0.5f, o.heightMap.scale == 0 ? "off" : "%.4f",
                               ImGuiSliderFlags_Logarithmic))
            markDirty();
    }
    ImGui::PopID();
    if ((!o.normalMap.image.empty() || !o.heightMap.image.empty()) && o.shape == Shape::Mesh && o.model && !o.model->hasUvs)
        ImGui::TextColored(ImVec4(1, 0.5f, 0.3f, 1), "%s has no texture coordinates: the maps cannot be read",
                           fs::path(o.file).filename().string().c_str());
}

bool Viewer::editorDetailImage(const char* label, std::string& image, const std::string& drawnImage, const char* suffix,
                               std::string& pathInput) {
    bool changed = false;
    const std::string shown = !image.empty() ? fs::path(image).filename().string()
                              : !drawnImage.empty() ? fs::path(drawnImage).filename().string() + " (MTL file)"
                                                     : std::string("none");
    // The map itself, where the library has it.
    if (!thumbnailsLoaded) loadThumbnails();
    const std::string name = fs::path(image.empty() ? drawnImage : image).filename().string();
    for (const Thumbnail& th : thumbnails)
        if (!name.empty() && th.name == name) {
            const float side = 40 * uiScale;
            ImGui::Image(reinterpret_cast<ImTextureID>(static_cast<intptr_t>(th.texture)), ImVec2(side, side));
            ImGui::SameLine();
        }
    if (ImGui::BeginCombo(label, shown.c_str())) {
        if (ImGui::Selectable("none", image.empty())) changed = !image.empty(), image.clear(), pathInput.clear();
        for (const Thumbnail& th : thumbnails)
            if (endsWith(th.name, suffix) && ImGui::Selectable(th.name.c_str(), image == th.name)) {
                changed = image != th.name;
                image = pathInput = th.name;
            }
        ImGui::EndCombo();
    }
    ImGui::InputTextWithHint("##path", "a file (PNG, JPEG, BMP, TGA)", &pathInput);
    ImGui::SameLine();
    if (ImGui::Button("Open")) {
        std::error_code ec;
        if (pathInput.empty()) {
            changed = !image.empty();
            image.clear();
        } else if (fs::is_regular_file(pathInput, ec) || !TextureLibrary::resolve(pathInput, scene.sourceDir).empty()) {
            changed = image != pathInput;
            image = fs::is_regular_file(pathInput, ec) ? fs::absolute(pathInput).string() : pathInput;
        } else {
            error(std::string(label) + " " + pathInput + ": no such file (looked in " +
                  (scene.sourceDir.empty() ? std::string("the current folder") : scene.sourceDir) + " and " +
                  TextureLibrary::libraryDir() + ")");
        }
    }
    return changed;
}

// --- the view panel (right): camera, light, render settings, comparison, stats, messages ---

// The sections scroll above the messages, which keep a height of their own at the panel's foot
// (drag the bar between them), so a warning such as "texture not found" is seen where it is logged.
void Viewer::drawViewPanel() {
    if (!beginSidePanel("View", true, uiScale, viewFolded)) return;
    const float avail = ImGui::GetContentRegionAvail().y;
    const float line = ImGui::GetTextLineHeightWithSpacing();
    messagesHeight = std::clamp(messagesHeight, 3 * line, std::max(3 * line, avail - 6 * line));
    ImGui::BeginChild("sections", ImVec2(0, std::max(line, avail - messagesHeight)));
    ImGui::PushItemWidth(-90 * uiScale);
    const float radius = sceneBounds(scene).radius;
    viewCamera(radius);
    viewLight(radius);
    viewRender();
    compare.drawControls();
    viewStats();
    ImGui::PopItemWidth();
    ImGui::EndChild();
    viewMessages();
    ImGui::End();
}

void Viewer::viewCamera(float radius) {
    if (!ImGui::CollapsingHeader("Camera", ImGuiTreeNodeFlags_DefaultOpen)) return;
    int mode = int(cameraMode);
    ImGui::RadioButton("fly", &mode, int(CameraMode::Fly));
    ImGui::SameLine();
    ImGui::RadioButton("orbit selection (O)", &mode, int(CameraMode::Orbit));
    cameraMode = CameraMode(mode);
    ImGui::Text("speed %.2f units/s (wheel)", camera.speed());
    ImGui::TextDisabled("Shift x4, Alt x0.25 while held");
    ImGui::SliderFloat("speed x", &camera.speedScale(), 1.0f / 256, 256, "%.3f", ImGuiSliderFlags_Logarithmic);
    Camera c = camera.camera();
    bool changed = ImGui::DragFloat3("position##cam", &c.position.x, radius * 0.002f, 0, 0, "%.2f");
    changed |= ImGui::DragFloat3("target", &c.target.x, radius * 0.002f, 0, 0, "%.2f");
    changed |= ImGui::SliderFloat("fov y", &c.fovYDeg, 5, 150, "%.1f deg");
    if (changed && glm::length(c.target - c.position) > 1e-4f &&
        glm::length(glm::cross(glm::normalize(c.target - c.position), glm::normalize(scaledUp(c.up)))) > 1e-3f)
        camera.setCamera(c);
    if (ImGui::Button("Frame (F)")) frameSelection();
    ImGui::SameLine();
    if (ImGui::Button("Reset (Home)")) resetCamera();
    if (ImGui::Button("Use the view as the scene's camera")) {
        scene.camera = camera.camera();
        markDirty();
    }

    viewCameraPath();
}

// Recording, playback and the path's file, inside the camera section.
void Viewer::viewCameraPath() {
    ImGui::Separator();
    ImGui::TextDisabled("camera path");
    if (ImGui::Button(recording ? "Stop recording (R)" : "Record (R)")) toggleRecording();
    ImGui::SameLine();
    if (ImGui::Button(playing ? "Stop (P)" : "Play (P)")) togglePlayback();
    ImGui::SameLine();
    ImGui::Checkbox("loop", &playLoop);
    ImGui::Text("%zu keyframes, %.1f s%s", path.keyframes.size(), pathDuration(path),
                recording ? "  (recording)" : "");
    ImGui::InputText("path file", &pathFile);
    if (ImGui::Button("Save path")) savePath(pathFile);
    ImGui::SameLine();
    if (ImGui::Button("Load path")) {
        if (pathUnsaved) replacePathAsked = true;  // asked first (dialogReplacePath)
        else loadPath(pathFile);
    }
    viewExportProgress();
}

void Viewer::viewLight(float radius) {
    if (!ImGui::CollapsingHeader("Light", ImGuiTreeNodeFlags_DefaultOpen)) return;
    Light& l = scene.light;
    if (ImGui::DragFloat3("position##light", &l.position.x, radius * 0.005f, 0, 0, "%.2f")) markDirty();
    ImGui::Checkbox("show the light's dot (drag it)", &showLightGizmo);
    ImGuiColorEditFlags hdr = ImGuiColorEditFlags_Float | ImGuiColorEditFlags_HDR;
    if (ImGui::ColorEdit3("colour##light", &l.color.x, hdr)) {
        l.color = glm::max(l.color, glm::vec3(0));
        markDirty();
    }
    if (ImGui::SliderFloat("intensity", &l.intensity, 0, 4)) {
        l.intensity = std::max(0.0f, l.intensity);
        markDirty();
    }
    if (ImGui::ColorEdit3("ambient", &l.ambient.x, hdr)) {
        l.ambient = glm::max(l.ambient, glm::vec3(0));
        markDirty();
    }
    viewShadows(radius);
}

void Viewer::viewRender() {
    if (!ImGui::CollapsingHeader("Render", ImGuiTreeNodeFlags_DefaultOpen)) return;
    RenderSettings& r = scene.render;
    if (comboEnum("shading", r.shading, kShadings)) markDirty();
    if (comboEnum("texcoords", r.texcoords, kTexCoords)) markDirty();
    if (r.texcoords == TexCoordMode::Subdivided)
        if (ImGui::SliderInt("span", &r.span, 1, 64, "%d px")) {
            r.span = std::max(1, r.span);
            markDirty();
        }
    if (comboEnum("filter", r.filter, kFilters)) markDirty();
    if (r.filter == Filter::Anisotropic)
        if (ImGui::SliderInt("max anisotropy", &r.maxAnisotropy, 1, kMaxAnisotropy, "%d probes", ImGuiSliderFlags_Logarithmic)) {
            r.maxAnisotropy = std::clamp(r.maxAnisotropy, 1, kMaxAnisotropy);  // typed values are not clamped
            markDirty();
        }
    // Multisampled edges: 1, 4 or 8 samples a pixel (docs/scene-format.md#multisampling).
    {
        const int counts[] = {1, 4, 8};
        int choice = r.msaa >= 8 ? 2 : r.msaa >= 4 ? 1 : 0;
        if (ImGui::Combo("MSAA", &choice, "1 sample\0" "4 samples\0" "8 samples\0")) {
            r.msaa = counts[std::clamp(choice, 0, 2)];
            markDirty();
        }
        if (ImGui::IsItemHovered())
            ImGui::SetTooltip("samples a pixel for coverage and depth; the debug views and picking read sample 0");
    }
    if (ImGui::Checkbox("textures (T)", &r.textures)) markDirty();
    if (ImGui::Checkbox("filter solid textures", &r.proceduralFilter)) markDirty();
    if (comboEnum("debug view", r.debug, kDebugViews)) markDirty();
    int hw = int(std::max(1u, std::thread::hardware_concurrency()));
    if (ImGui::SliderInt("threads", &r.threads, 0, std::max(hw, 16), r.threads == 0 ? "all" : "%d")) {
        r.threads = std::max(0, r.threads);
        markDirty();
    }
    if (ImGui::ColorEdit3("background", &r.background.x)) markDirty();
    viewViewerSettings();
}

// The viewer's own settings, inside the render section: not saved in the scene.
void Viewer::viewViewerSettings() {
    ImGui::Separator();
    ImGui::TextDisabled("viewer settings (not saved in the scene)");
    char scaleText[64];
    std::snprintf(scaleText, sizeof scaleText, "%%.2f (%dx%d)", fb.width, fb.height);
    ImGui::SliderFloat("render scale", &renderScale, 0.25f, 1.0f, scaleText);
    renderScale = std::clamp(renderScale, 0.25f, 1.0f);
    ImGui::Checkbox("dynamic resolution", &dynamicResolution);
    if (ImGui::IsItemHovered())
        ImGui::SetTooltip("while the camera moves, lower the scale (and, for a frame bound by geometry, coarsen the\n"
                          "\"auto\" levels up to 4x the LOD tolerance) to hold the target fps");
    if (dynamicResolution) {
        ImGui::SliderFloat("target fps", &targetFps, 15.0f, 144.0f, "%.0f");
        targetFps = std::clamp(targetFps, 15.0f, 144.0f);
    }
    ImGui::Checkbox("vsync", &vsync);
    // Applied when the slider is let go: rebuilding the font while dragging would move it.
    if (!uiScaleEditing) uiScaleEdit = uiScale;
    ImGui::SliderFloat("UI scale", &uiScaleEdit, 0.5f, 3.0f, "%.2f");
    uiScaleEditing = ImGui::IsItemActive();
    if (ImGui::IsItemDeactivatedAfterEdit()) uiScale = std::clamp(uiScaleEdit, 0.5f, 3.0f);
    if (ImGui::Button("Reload textures")) {
        renderer.textures().clear();
        renderer.clearDetailMaps();
        freeThumbnails();
        thumbnailsLoaded = false;
    }
}

void Viewer::viewStats() {
    if (!ImGui::CollapsingHeader("Stats", ImGuiTreeNodeFlags_DefaultOpen)) return;
    double engine = 0, upload = 0, present = 0, frame = 0;
    for (const FrameTimes& t : history) {
        engine += t.engineMs;
        upload += t.uploadMs;
        present += t.presentMs + t.uiMs;
        frame += t.frameMs;
    }
    double n = std::max<std::size_t>(1, history.size());
    ImGui::Text("%.1f fps   frame %.2f ms (mean of %.0f s)", frame > 0 ? 1000.0 * n / frame : 0.0, frame / n,
                history.empty() ? 0.0 : history.back().timeS - history.front().timeS);
    ImGui::Text("engine          %7.2f ms", engine / n);
    ImGui::Text("  geometry %.1f  raster %.1f  shade %.1f", stats.geometryMs, stats.rasterMs, stats.shadeMs);
    compare.drawStats(engine / n);
    ImGui::Text("upload          %7.2f ms", upload / n);
    ImGui::Text("UI + present    %7.2f ms", present / n);
    std::vector<float> engineMs, presentMs;
    for (const FrameTimes& t : history) {
        engineMs.push_back(float(t.engineMs));
        presentMs.push_back(float(t.uploadMs + t.uiMs + t.presentMs));
    }
    ImVec2 graph(ImGui::GetContentRegionAvail().x, 48 * uiScale);  // 1.86's PlotLines takes no -1 width
    char overlay[64];
    std::snprintf(overlay, sizeof overlay, "engine ms, last %.0f s", 5.0);
    ImGui::PlotLines("##engine", engineMs.data(), int(engineMs.size()), 0, overlay, 0, FLT_MAX, graph);
    std::snprintf(overlay, sizeof overlay, "upload + UI + present ms");
    ImGui::PlotLines("##present", presentMs.data(), int(presentMs.size()), 0, overlay, 0, FLT_MAX, graph);
    ImGui::TextWrapped("triangles in %zu, drawn %zu", stats.trianglesIn, stats.trianglesDrawn);
    if (stats.lodTolerancePx > scene.render.lodTolerancePx) {
        ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.8f, 0.3f, 1));
        ImGui::TextWrapped("auto tessellation coarsened to %.1f px: over %.0f triangles a pixel",
                           double(stats.lodTolerancePx), double(kAutoTrianglesPerPixel));
        ImGui::PopStyleColor();
    }
    ImGui::Text("pixels shaded %zu", stats.pixelsShaded);
    ImGui::Text("render %dx%d, %d threads", fb.width, fb.height, stats.threads);
}

void Viewer::viewMessages() {
    // The bar between the sections and the messages: drag it to give the log more or less room.
    ImGui::InvisibleButton("##messages bar", ImVec2(-1, 6 * uiScale));
    if (ImGui::IsItemHovered() || ImGui::IsItemActive()) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeNS);
    if (ImGui::IsItemActive()) messagesHeight -= ImGui::GetIO().MouseDelta.y;
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    ImGui::GetWindowDrawList()->AddLine(ImVec2(a.x, (a.y + b.y) / 2), ImVec2(b.x, (a.y + b.y) / 2),
                                        ImGui::GetColorU32(ImGuiCol_Separator), 2 * uiScale);
    int errors = 0;
    for (const LogLine& l : log) errors += l.error;
    ImGui::AlignTextToFramePadding();
    if (errors)
        ImGui::TextColored(ImVec4(1, 0.45f, 0.4f, 1), "Messages (%zu, %d errors or warnings)", log.size(), errors);
    else
        ImGui::Text("Messages (%zu)", log.size());
    ImGui::SameLine();
    if (ImGui::SmallButton("Clear")) log.clear();
    ImGui::BeginChild("log", ImVec2(0, 0), true);
    for (const LogLine& line : log) {
        if (line.error) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.4f, 1));
        ImGui::TextWrapped("%s", line.text.c_str());
        if (line.error) ImGui::PopStyleColor();
    }
    if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY()) ImGui::SetScrollHereY(1.0f);
    ImGui::EndChild();
}

void Viewer::drawStatusBar() {
    ImGuiIO& io = ImGui::GetIO();
    float h = ImGui::GetFrameHeightWithSpacing() + 4 * uiScale;
    ImGui::SetNextWindowPos(ImVec2(0, io.DisplaySize.y - h), ImGuiCond_Always);
    ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, h), ImGuiCond_Always);
    ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                             ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoBringToFrontOnFocus;
    if (ImGui::Begin("##status", nullptr, flags)) {
        double frame = history.empty() ? 0 : history.back().frameMs;
        std::string exporting;
        if (exportRun) {
            std::lock_guard<std::mutex> lock(exportRun->m);
            const ExportProgress& p = exportRun->progress;
            exporting = "EXPORT " + std::to_string(p.total > 0 ? 100 * p.done / p.total : 0) + "% | ";
        }
        char lod[32] = "";
        if (lodFactorUsed > 1) std::snprintf(lod, sizeof lod, " | lod x%.0f (moving)", lodFactorUsed);
        ImGui::Text("%s%s | %s %.2f u/s | %s%s%s%.0f fps | scale %.2f%s%s | H: help",
                    scenePath.empty() ? "untitled" : scenePath.c_str(), dirty ? " *" : "",
                    cameraMode == CameraMode::Fly ? "fly" : "orbit", camera.speed(), recording ? "REC | " : "",
                    playing ? "PLAY | " : "", exporting.c_str(), frame > 0 ? 1000 / frame : 0.0, scaleUsed,
                    scaleUsed < renderScale ? " (moving)" : "", lod);
        if (!log.empty() && glfwGetTime() - log.back().timeS < kStatusShowS) {
            ImGui::SameLine();
            ImGui::TextColored(log.back().error ? ImVec4(1, 0.45f, 0.4f, 1) : ImVec4(0.6f, 0.9f, 0.6f, 1), "| %s",
                               log.back().text.c_str());
        }
    }
    ImGui::End();
}

void Viewer::drawHelp() {
    ImGuiIO& io = ImGui::GetIO();
    ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x * 0.5f, io.DisplaySize.y * 0.5f), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowBgAlpha(0.94f);
    if (ImGui::Begin("Keys and mouse (H or Esc closes)", &showHelp,
                     ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoMove)) {
        if (ImGui::BeginTable("keys", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerV)) {
            for (const KeyHelp& k : kHelp) {
                ImGui::TableNextRow();
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(k.keys);
                ImGui::TableNextColumn();
                ImGui::TextUnformatted(k.action);
            }
            ImGui::EndTable();
        }
    }
    ImGui::End();
}

bool Viewer::pressedThisFrame(int key) const {
    for (const KeyEvent& e : framePresses)
        if (e.key == key && !e.mods) return true;
    return false;
}

// --- dialogs: each opens on request and answers to its keys while it is open ---

void Viewer::drawDialogs() {
    dialogOpenScene();
    dialogSaveAs();
    dialogRecovery();
    dialogUnsavedChanges();
    dialogExport();
    dialogReplacePath();
}

// Load path over a recording that was never saved: ask before it is lost.
void Viewer::dialogReplacePath() {
    if (replacePathAsked) {
        replacePathAsked = false;
        ImGui::OpenPopup("Replace the recorded path?");
    }
    limitDialogWidth();
    if (!ImGui::BeginPopupModal("Replace the recorded path?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
    ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + kDialogTextWidthEm * ImGui::GetFontSize());
    ImGui::TextWrapped("The camera path recorded in this session (%zu keyframes, %.1f s) is not saved. Loading %s "
                       "replaces it.", path.keyframes.size(), pathDuration(path), pathFile.c_str());
    textDisabledWrapped("To keep it, cancel, type a new name in \"path file\" and press Save path.");
    ImGui::PopTextWrapPos();
    if (ImGui::Button("Replace it (D)") || pressedThisFrame(GLFW_KEY_D)) {
        ImGui::CloseCurrentPopup();
        loadPath(pathFile);
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) ImGui::CloseCurrentPopup();
    showRecentError(log);
    ImGui::EndPopup();
}

// Open a scene by path, or pick one of assets/scenes; or add a model (an .obj) to the scene.
void Viewer::dialogOpenScene() {
    fs::path scenesDir = fs::path(TextureLibrary::libraryDir()).parent_path() / "scenes";
    if (openDialogRequested) {
        openDialogRequested = false;
        if (openPathInput.empty()) openPathInput = scenePath;
        sceneFiles.clear();
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(scenesDir, ec))
            if (e.path().extension() == ".json") sceneFiles.push_back(e.path().string());
        for (const auto& e : fs::directory_iterator(modelLibraryDir(), ec))  // meshes to add
            if (isModelPath(e.path().string())) sceneFiles.push_back(e.path().string());
        std::sort(sceneFiles.begin(), sceneFiles.end());
        ImGui::OpenPopup(kOpenDialogTitle);
    }
    limitDialogWidth();
    if (ImGui::BeginPopupModal(kOpenDialogTitle, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
        bool go = ImGui::InputText("path", &openPathInput, ImGuiInputTextFlags_EnterReturnsTrue);
        ImGui::PushTextWrapPos(ImGui::GetCursorPosX() + kDialogTextWidthEm * ImGui::GetFontSize());
        textDisabledWrapped("A scene (.json) opens in place of this one; a model (.obj, .ply, .stl, .off, .gltf, .glb, .dae, .3ds, .fbx) is added to it. "
                            "Scenes from %s, models from %s:", scenesDir.c_str(), modelLibraryDir().c_str());
        ImGui::PopTextWrapPos();
        ImGui::BeginChild("scenes", ImVec2(420 * uiScale, 140 * uiScale), true);
        for (const std::string& f : sceneFiles) {
            std::string name = fs::path(f).filename().string();
            if (ImGui::Selectable(name.c_str(), openPathInput == f, ImGuiSelectableFlags_AllowDoubleClick)) {
                openPathInput = f;
                if (ImGui::IsMouseDoubleClicked(0)) go = true;
            }
        }
        ImGui::EndChild();
        if (ImGui::Button("Open") || go) {
            std::string ext = fs::path(openPathInput).extension().string();
            std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
            if (isModelPath(openPathInput) ? addMesh(openPathInput) : requestOpen(openPathInput)) ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) ImGui::CloseCurrentPopup();
        showRecentError(log);
        ImGui::EndPopup();
    }
}

// Save as: also the unsaved-changes "Save" of an untitled scene.
void Viewer::dialogSaveAs() {
    if (saveAsDialogRequested) {
        saveAsDialogRequested = false;
        if (saveAsPathInput.empty()) saveAsPathInput = scenePath.empty() ? "scene.json" : scenePath;
        ImGui::OpenPopup("Save scene as");
    }
    limitDialogWidth();
    if (ImGui::BeginPopupModal("Save scene as", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
        bool go = ImGui::InputText("path", &saveAsPathInput, ImGuiInputTextFlags_EnterReturnsTrue);
        ImGui::TextDisabled("Written atomically; an existing file is kept as NAME.bak.");
        if (ImGui::Button("Save") || go) {
            if (saveAs(saveAsPathInput)) {
                ImGui::CloseCurrentPopup();
                if (continueAfterSaveAs) continuePending();
                continueAfterSaveAs = false;
            }
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) {
            ImGui::CloseCurrentPopup();
            if (continueAfterSaveAs) pending = Pending::None;
            continueAfterSaveAs = false;
        }
        showRecentError(log);
        ImGui::EndPopup();
    }
}

// Unsaved changes a crash or a kill left in the recovery file, offered once at start.
void Viewer::dialogRecovery() {
    if (recoveryOffered && !ImGui::IsPopupOpen("Recover unsaved changes")) ImGui::OpenPopup("Recover unsaved changes");
    if (ImGui::BeginPopupModal("Recover unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::Text("%s has unsaved changes from a session that did not end normally.",
                    scenePath.empty() ? "The untitled scene" : scenePath.c_str());
        ImGui::Text("Restore them? (Discard deletes them.)");
        if (ImGui::Button("Restore (R)") || pressedThisFrame(GLFW_KEY_R)) {
            restoreRecovered();
            ImGui::CloseCurrentPopup();
        }
        ImGui::SameLine();
        if (ImGui::Button("Discard (D)") || pressedThisFrame(GLFW_KEY_D)) {
            discardRecovery();
            ImGui::CloseCurrentPopup();
        }
        ImGui::EndPopup();
    }
}

// Unsaved changes before quitting or opening another scene.
void Viewer::dialogUnsavedChanges() {
    if (pending != Pending::None && !continueAfterSaveAs && !ImGui::IsPopupOpen("Unsaved changes"))
        ImGui::OpenPopup("Unsaved changes");
    limitDialogWidth();
    if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
        ImGui::Text("%s has unsaved changes.", scenePath.empty() ? "The scene" : scenePath.c_str());
        ImGui::Text(pending == Pending::Quit ? "Save them before quitting?" : "Save them before opening %s?",
                    pendingScenePath.c_str());
        if (ImGui::Button("Save (S)") || pressedThisFrame(GLFW_KEY_S)) {
            if (scenePath.empty()) {
                continueAfterSaveAs = true;
                saveAsDialogRequested = true;
                ImGui::CloseCurrentPopup();
            } else if (save()) {
                ImGui::CloseCurrentPopup();
                continuePending();
            }
        }
        ImGui::SameLine();
        if (ImGui::Button("Discard (D)") || pressedThisFrame(GLFW_KEY_D)) {
            ImGui::CloseCurrentPopup();
            continuePending();
        }
        ImGui::SameLine();
        if (ImGui::Button("Cancel (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) {
            ImGui::CloseCurrentPopup();
            pending = Pending::None;
        }
        if (pending == Pending::None) ImGui::CloseCurrentPopup();
        showRecentError(log);
        ImGui::EndPopup();
    }
}

ImVec4 Viewer::freeRect() const {
    ImGuiIO& io = ImGui::GetIO();
    const float panel = kSidePanelWidth * uiScale;
    const float left = showUi && showEditor && !editorFolded ? panel : 0;
    const float right = showUi && showViewPanel && !viewFolded ? panel : 0;
    const float top = showUi ? ImGui::GetFrameHeight() : 0;
    const float bottom = showUi ? ImGui::GetFrameHeightWithSpacing() + 4 * uiScale : 0;
    return {left, top, std::max(left + 1, io.DisplaySize.x - right), std::max(top + 1, io.DisplaySize.y - bottom)};
}

// The light is off the free part of the window: a dot at its edge, where the line from that
// part's centre towards the light leaves it, and an arrow pointing on.
void Viewer::lightEdgeMarker(const ImVec4& free) const {
    const Camera& cam = camera.camera();
    const glm::vec3 inView = glm::vec3(viewFromWorld(cam) * glm::vec4(scene.light.position, 1));
    const ImVec2 centre((free.x + free.z) / 2, (free.y + free.w) / 2);
    glm::vec2 dir;
    if (inView.z < -cam.near) {  // in front: towards its projection
        const glm::vec4 p = projectToWindow(cam, ImGui::GetIO().DisplaySize.x, ImGui::GetIO().DisplaySize.y,
                                            scene.light.position);
        dir = glm::vec2(p.x - centre.x, p.y - centre.y);
    } else {  // beside or behind: the side it is on
        dir = glm::vec2(inView.x, -inView.y);
    }
    if (glm::length(dir) < 1e-6f) dir = glm::vec2(0, 1);
    dir = glm::normalize(dir);
    const float margin = 22 * uiScale;
    const float hx = std::max(1.0f, (free.z - free.x) / 2 - margin), hy = std::max(1.0f, (free.w - free.y) / 2 - margin);
    const float t = std::min(std::abs(dir.x) > 1e-6f ? hx / std::abs(dir.x) : FLT_MAX,
                             std::abs(dir.y) > 1e-6f ? hy / std::abs(dir.y) : FLT_MAX);
    const ImVec2 at(centre.x + dir.x * t, centre.y + dir.y * t);
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    const glm::vec3 c = glm::clamp(scene.light.color, glm::vec3(0), glm::vec3(1));
    const float r = 7 * uiScale;
    const ImVec2 tip(at.x + dir.x * (r + 12 * uiScale), at.y + dir.y * (r + 12 * uiScale));
    const ImVec2 side(-dir.y * r, dir.x * r);
    const ImVec2 base(at.x + dir.x * (r + 2 * uiScale), at.y + dir.y * (r + 2 * uiScale));
    draw->AddTriangleFilled(tip, ImVec2(base.x + side.x, base.y + side.y), ImVec2(base.x - side.x, base.y - side.y),
                            IM_COL32(255, 230, 120, 255));
    draw->AddCircleFilled(at, r + 2 * uiScale, IM_COL32(0, 0, 0, 200));
    draw->AddCircleFilled(at, r, IM_COL32(int(c.r * 255), int(c.g * 255), int(c.b * 255), 255));
    const char* label = "light (off view)";
    const ImVec2 size = ImGui::CalcTextSize(label);
    const float lx = std::clamp(at.x - size.x / 2, free.x + 2, std::max(free.x + 2, free.z - size.x - 2));
    const float ly = dir.y > 0.5f ? at.y - r - size.y - 4 * uiScale : at.y + r + 4 * uiScale;
    draw->AddText(ImVec2(lx, ly), IM_COL32(255, 230, 120, 255), label);
}

bool Viewer::lightGizmoHit(double x, double y) const {
    ImGuiIO& io = ImGui::GetIO();
    glm::vec4 p = projectToWindow(camera.camera(), io.DisplaySize.x, io.DisplaySize.y, scene.light.position);
    if (p.w <= 0) return false;
    return std::hypot(x - p.x, y - p.y) <= 10.0 * uiScale;
}

void Viewer::drawGizmos() {
    ImGuiIO& io = ImGui::GetIO();
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    const Camera& cam = camera.camera();
    float w = io.DisplaySize.x, h = io.DisplaySize.y;

    // The selected object's box, drawn as a wire frame.
    if (selected >= 0 && selected < int(scene.objects.size())) {
        const Object& o = scene.objects[selected];
        glm::mat4 world = worldFromObject(o);
        float zExtent = o.shape == Shape::Plane ? 0.0f : 1.0f;
        glm::vec4 corners[8];
        bool visible = true;
        for (int i = 0; i < 8; ++i) {
            glm::vec3 p((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? zExtent : -zExtent);
            corners[i] = projectToWindow(cam, w, h, glm::vec3(world * glm::vec4(p, 1)));
            visible &= corners[i].w > cam.near;
        }
        if (visible) {
            ImU32 colour = IM_COL32(255, 200, 40, 200);
            for (int i = 0; i < 8; ++i)
                for (int bit : {1, 2, 4})
                    if (!(i & bit)) {
                        int j = i | bit;
                        draw->AddLine(ImVec2(corners[i].x, corners[i].y), ImVec2(corners[j].x, corners[j].y), colour,
                                      1.5f * uiScale);
                    }
        }
    }

    // The light: a dot in its own colour at its projected position; when that is off the free part
    // of the window (outside it, under a panel or behind the camera), a marker at that part's edge
    // points at it.
    if (showLightGizmo) {
        glm::vec4 p = projectToWindow(cam, w, h, scene.light.position);
        const ImVec4 free = freeRect();
        if (!(p.w > 0 && p.x >= free.x && p.x <= free.z && p.y >= free.y && p.y <= free.w)) {
            lightEdgeMarker(free);
        } else {
            glm::vec3 c = glm::clamp(scene.light.color, glm::vec3(0), glm::vec3(1));
            float r = 7 * uiScale;
            ImVec2 at(p.x, p.y);
            draw->AddCircleFilled(at, r + 2 * uiScale, IM_COL32(0, 0, 0, 200));
            draw->AddCircleFilled(at, r, IM_COL32(int(c.r * 255), int(c.g * 255), int(c.b * 255), 255));
            draw->AddCircle(at, r + 5 * uiScale, IM_COL32(255, 230, 120, draggingLight ? 255 : 140), 0, 1.5f * uiScale);
            draw->AddText(ImVec2(at.x + r + 6 * uiScale, at.y - r), IM_COL32(255, 230, 120, 255), "light");
        }
    }
}

}  // namespace texview::app
