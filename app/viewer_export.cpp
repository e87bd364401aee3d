// The camera path's export from the viewer: the Export dialog (Ctrl+E, or Export... in the camera
// path's section), the export on a thread of its own (runExport, export.h, as `texview render
// --path` runs it) with a progress bar and a Cancel button, while the viewer goes on drawing.
#include "viewer_state.h"

#include <texview/fileio.h>

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace texview::app {
namespace {

std::string clockText(double s) {
    const long t = long(std::max(0.0, s) + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    return buf;
}

// What the finished export left, for the log.
void reportEnd(Viewer& v, const ExportRun& run) {
    const ExportResult& r = run.result;
    const bool video = exportKindOf(run.out).ok() && *exportKindOf(run.out) == ExportKind::Video;
    if (!r.error.empty()) {
        v.error("export failed: " + r.error);
    } else if (r.stopped) {
        if (video)
            v.info("export stopped: " + oneLine(run.out) + " holds the first " + std::to_string(r.frames) + " of " +
                   std::to_string(r.total) + " frames");
        else
            v.info("export stopped after " + std::to_string(r.frames) + " of " + std::to_string(r.total) +
                   " frames; export again with \"keep complete frames\" to finish " + oneLine(run.out));
    } else {
        char line[160];
        std::snprintf(line, sizeof line, " (%d frames in %.1f s)", r.frames, r.seconds);
        v.info("exported " + oneLine(run.out) + line);
    }
}

}  // namespace

bool startExport(Viewer& v) {
    if (v.exportRun) {
        v.error("an export is running: cancel it first");
        return false;
    }
    if (v.path.keyframes.empty()) {
        v.error("export: the camera path is empty (record one with R, or load one)");
        return false;
    }
    const ExportSettings& s = v.exportSettings;
    // A video's name that is a folder would render every frame and then fail to rename into it
    // (issue 29 W3): refused before anything is rendered or written.
    if (std::error_code ec; exportKindOf(s.out).ok() && *exportKindOf(s.out) == ExportKind::Video &&
                            std::filesystem::is_directory(s.out, ec)) {
        v.error("export: " + oneLine(s.out) + " is a folder; name the video file (such as " +
                oneLine((std::filesystem::path(s.out) / "camera_path.mp4").string()) + ")");
        return false;
    }
    ExportJob job;
    job.scene = v.scene;
    if (s.width < 1 || s.width > kMaxFrameSide || s.height < 1 || s.height > kMaxFrameSide) {
        v.error("export: the size must be in [1," + std::to_string(kMaxFrameSide) + "] each way, got " +
                std::to_string(s.width) + "x" + std::to_string(s.height));
        return false;
    }
    job.scene.render.width = s.width;
    job.scene.render.height = s.height;
    job.scenePath = v.scenePath.empty() ? "the scene" : v.scenePath;
    job.path = v.path;
    job.fps = s.fps;
    job.out = s.out;
    job.quality = s.quality == 1 ? VideoQuality::High : VideoQuality::Standard;
    job.resume = s.resume && exportKindOf(s.out).ok() && *exportKindOf(s.out) == ExportKind::Sequence;
    if (std::string err = checkExport(job); !err.empty()) {
        v.error("export: " + err);
        return false;
    }
    auto run = std::make_unique<ExportRun>();
    run->out = job.out;
    ExportRun* r = run.get();
    try {
        r->thread = std::thread([r, job = std::move(job)] {
            ExportResult result;
            try {
                result = runExport(job, r->cancel, [r](const ExportProgress& p) {
                    std::lock_guard<std::mutex> lock(r->m);
                    r->progress = p;
                });
            } catch (const std::exception& e) {
                result.error = std::string("cannot finish the export: ") + e.what();
            }
            {
                std::lock_guard<std::mutex> lock(r->m);
                r->result = result;
            }
            r->finished = true;
        });
    } catch (const std::exception& e) {
        v.error(std::string("export: cannot start its thread: ") + e.what());
        return false;
    }
    v.info("exporting " + oneLine(r->out) + ": " + std::to_string(pathFrameCount(v.path, s.fps)) + " frames");
    v.exportRun = std::move(run);
    return true;
}

void pollExport(Viewer& v) {
    if (!v.exportRun || !v.exportRun->finished) return;
    if (v.exportRun->thread.joinable()) v.exportRun->thread.join();
    reportEnd(v, *v.exportRun);
    v.exportRun.reset();
}

void stopExport(Viewer& v) {
    if (!v.exportRun) return;
    v.exportRun->cancel = true;
    if (v.exportRun->thread.joinable()) v.exportRun->thread.join();
    pollExport(v);
}

// The dialog: where, how fast, how big, how good. It closes when the export starts; the export's
// progress is in the camera path's section and the status bar, and in this dialog when it is
// opened again while the export runs (C cancels it there).
void Viewer::dialogExport() {
    ExportSettings& s = exportSettings;
    if (exportDialogRequested) {
        exportDialogRequested = false;
        if (s.width <= 0 || s.height <= 0) {
            s.width = scene.render.width;
            s.height = scene.render.height;
        }
        ImGui::OpenPopup("Export camera path");
        if (path.keyframes.empty() && !exportRun)
            info("export: there is no camera path to export yet: press R to record one (R again stops), or load one "
                 "(View panel, Camera, Load path)");
    }
    limitDialogWidth();
    if (!ImGui::BeginPopupModal("Export camera path", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
    // While one runs, the dialog shows it: the same bar and Cancel as the camera path's section.
    if (exportRun) {
        viewExportProgress();
        ImGui::TextDisabled("C cancels the export; it goes on while this dialog is closed");
        if (exportRun && !exportRun->cancel && pressedThisFrame(GLFW_KEY_C)) exportRun->cancel = true;
        if (ImGui::Button("Close (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
        return;
    }
    // Nothing to export yet: say how to get a path rather than offer a one-frame export.
    if (path.keyframes.empty()) {
        ImGui::TextUnformatted("There is no camera path to export.");
        ImGui::TextUnformatted("Press R to start recording, fly the camera, and R again to stop;");
        ImGui::TextUnformatted("or load one in the View panel's Camera section (Load path).");
        ImGui::TextUnformatted("Then Ctrl+E exports it.");
        if (ImGui::Button("Close (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) ImGui::CloseCurrentPopup();
        ImGui::EndPopup();
        return;
    }
    if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
    bool go = ImGui::InputText("file", &s.out, ImGuiInputTextFlags_EnterReturnsTrue);
    ImGui::TextDisabled("NAME.mp4 or NAME.mkv: H.264 video; frames/%%05d.png: a PNG a frame");
    ImGui::InputFloat("frames a second", &s.fps, 1, 10, "%.3g");
    ImGui::InputInt("width", &s.width);
    ImGui::InputInt("height", &s.height);
    ImGui::Combo("quality", &s.quality, "standard (4:2:0, crf 18: plays everywhere)\0high (4:4:4, crf 6: VLC, mpv)\0");
    ImGui::Checkbox("keep complete frames (image sequence)", &s.resume);
    if (s.fps > 0)
        ImGui::Text("%d frames: t = k / %.3g s up to the path's %.2f s", pathFrameCount(path, s.fps), s.fps,
                    pathDuration(path));
    if (ImGui::Button("Export") || go)
        if (startExport(*this)) ImGui::CloseCurrentPopup();
    ImGui::SameLine();
    if (ImGui::Button("Cancel (Esc)") || pressedThisFrame(GLFW_KEY_ESCAPE)) ImGui::CloseCurrentPopup();
    showRecentError(log);
    ImGui::EndPopup();
}

void Viewer::viewExportProgress() {
    if (!exportRun) {
        ImGui::BeginDisabled(path.keyframes.empty());
        if (ImGui::Button("Export... (Ctrl+E)")) exportDialogRequested = true;
        ImGui::EndDisabled();
        return;
    }
    ExportProgress p;
    {
        std::lock_guard<std::mutex> lock(exportRun->m);
        p = exportRun->progress;
    }
    char overlay[128];
    std::snprintf(overlay, sizeof overlay, "%d / %d frames, %.1f fps, %s left", p.done, p.total, p.framesPerS,
                  clockText(p.secondsLeft).c_str());
    ImGui::TextUnformatted(("exporting " + oneLine(exportRun->out)).c_str());
    ImGui::ProgressBar(p.total > 0 ? float(p.done) / float(p.total) : 0.0f, ImVec2(-1, 0), overlay);
    if (exportRun->cancel) {
        ImGui::TextDisabled("stopping after the frames in flight...");
    } else if (ImGui::Button("Cancel export")) {
        exportRun->cancel = true;
    }
}

}  // namespace texview::app
