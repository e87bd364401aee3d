#pragma once
// The interactive viewer: GLFW window, the engine's frame as one texture, ImGui editor panels.
#include <optional>
#include <string>

namespace texview::app {

struct ViewerOptions {
    std::string scenePath;            // "" = built-in default scene
    std::optional<int> width, height; // window size; default: the scene's render size
    int frames = 0;                   // > 0: exit after this many frames
    std::string screenshotPath;       // write the last frame here on exit
    bool hideUi = false;              // leave the UI out of the screenshot
    std::string playPath;             // fly this recorded camera path
    std::string statsPath;            // per-frame engine/present milliseconds as CSV
};

// Returns the process exit status (2 for a scene that cannot be opened from the command line).
int runViewer(const ViewerOptions& options);

}  // namespace texview::app
