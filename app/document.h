#pragma once
// The viewer's document, without GL or ImGui: the scene being edited, its file, the dirty flag,
// saving (with image paths rewritten for a new folder) and the crash-recovery file that autosave
// keeps (docs/reliability.md). Unit-tested in tests/document_test.cpp.
#include <texview/result.h>
#include <texview/scene.h>

#include <string>

namespace texview::app {

// The scene the viewer starts with where assets/scenes/default.json is missing (or unreadable):
// a floor, a ball and a box, casting shadows.
Scene builtinScene();

// Unsaved edits reach the recovery file at most this long after they are made.
constexpr double kAutosaveIntervalS = 30;

class Document {
public:
    Scene scene;
    std::string path;    // "" = untitled
    bool dirty = false;

    // Loads `file`; on failure the document is unchanged and the error is returned.
    std::string open(const std::string& file);
    // Adopts a scene that is not (yet) a file of its own, e.g. the built-in one.
    void reset(Scene s, const std::string& file);
    // An edit was made: validate() first (returns its message and leaves dirty as it was when the
    // scene breaks a rule, so the caller can restore the last valid scene), then mark it dirty.
    std::string edited();
    // To `path`; "" and an untitled document is an error. Removes the recovery file on success.
    std::string save();
    // To `file`: relative image paths are rewritten so they name the same files from the new
    // folder; the document takes the new path and folder. Removes the old recovery file.
    std::string saveAs(const std::string& file);

    // Where unsaved edits of this document are kept: ".NAME.recovery.json" beside the scene, or
    // $XDG_STATE_HOME/texview/untitled.recovery.json (~/.local/state/...) for an untitled one.
    std::string recoveryPath() const;
    static std::string recoveryPathFor(const std::string& scenePath);
    // Writes the recovery file when the document is dirty and `nowS` is kAutosaveIntervalS (or
    // `intervalS`) past the last autosave. Returns "" or the reason; `wrote` says whether it did.
    std::string autosave(double nowS, bool& wrote, double intervalS = kAutosaveIntervalS);
    // The recovery file for `scenePath`, if one is there and loads; its images resolve as the
    // scene's own do. The error says why not ("" when there simply is none).
    static Result<Scene> findRecovery(const std::string& scenePath);
    // Takes the recovered scene: same path, marked dirty so it must be saved to keep it.
    void restore(Scene recovered);
    // Deletes the recovery file (after a save, or when the user discards it).
    void discardRecovery() const;

private:
    double lastAutosaveS_ = -1e300;
};

// `scene` with relative image paths rewritten to name the same files from `newDir`.
Scene withImagePathsFor(const Scene& scene, const std::string& newDir);

}  // namespace texview::app
