// libFuzzer target: the camera-path loader (engine/include/texview/camera_path.h).
// Properties beyond "no crash, no sanitizer report": a failure is one line naming the file; an
// accepted path saves and loads again to the same text; sampling it anywhere is defined behaviour.
#include "fuzz_support.h"

#include <texview/camera_path.h>

#include <limits>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    const texview::Result<texview::CameraPath> path = texview::parseCameraPath(text, "fuzz_path.json");
    if (!path) {
        texview::fuzz::checkMessage(path.error(), "fuzz_path.json: ");
        return 0;
    }
    if (path->keyframes.empty()) texview::fuzz::fail("an accepted path has no keyframes", text);
    const std::string saved = texview::cameraPathToJson(*path);
    const texview::Result<texview::CameraPath> again = texview::parseCameraPath(saved, "saved_path.json");
    if (!again) texview::fuzz::fail("a saved camera path does not load again", again.error() + "\n" + saved);
    if (texview::cameraPathToJson(*again) != saved) texview::fuzz::fail("saving a reloaded path changes it", saved);

    const double duration = texview::pathDuration(*path);
    const texview::Camera base;
    for (double t : {-1.0, 0.0, duration * 0.25, duration * 0.5, duration, duration + 1.0,
                     std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()})
        (void)texview::cameraAt(*path, t, base);
    for (const texview::CameraKeyframe& k : path->keyframes) (void)texview::cameraAt(*path, k.timeS, base);
    return 0;
}
