#pragma once
// A recorded camera flight: keyframes in time, sampled by linear interpolation and clamped at the
// ends. The viewer records and replays it; `texview bench --path` times a flythrough along it.
//
// File format (JSON), every keyframe field required except `up` ([0,0,1]) and `fov_y_deg` (60):
//   {"keyframes": [{"time": 0.0, "position": [0,-30,12], "target": [0,0,0],
//                   "up": [0,0,1], "fov_y_deg": 60}, ...]}
// Times are seconds on the path's own clock, >= 0 and non-decreasing; at least one keyframe.
#include <texview/result.h>
#include <texview/scene.h>

#include <glm/glm.hpp>

#include <string>
#include <vector>

namespace texview {

struct CameraKeyframe {
    double timeS = 0;
    glm::vec3 position{0, -30, 12};
    glm::vec3 target{0, 0, 0};
    glm::vec3 up{0, 0, 1};
    float fovYDeg = 60;
};

struct CameraPath {
    std::vector<CameraKeyframe> keyframes;  // sorted by timeS
};

// Errors read "FILE: keyframes[2].time: must be >= 1.5 (the previous time), got 1.2".
Result<CameraPath> loadCameraPath(const std::string& path);
Result<CameraPath> parseCameraPath(const std::string& jsonText, const std::string& label);

std::string cameraPathToJson(const CameraPath& path);
// Atomic (writeFileAtomic). Returns "" or the reason; an empty path is refused.
std::string saveCameraPath(const std::string& filePath, const CameraPath& path);

// Time of the last keyframe: playback from t = 0 ends here. 0 for an empty path.
double pathDuration(const CameraPath& path);

// A path rendered as frames at `fps` frames a second (an export): frame k shows the camera at
// t = k / fps, and the frames are those with t < the duration, so there are ceil(duration x fps)
// of them (a 2 s path at 30 fps: 60 frames, t = 0 to 59/30) and the video lasts the path's
// duration; the last keyframe's own instant falls after the last frame unless duration x fps is
// not whole. A path of duration 0 (one keyframe) gives one frame. fps must be > 0.
// (duration x fps within 1e-9 of a whole number counts as that number, so 0.1 s at 30 fps is 3.)
int pathFrameCount(const CameraPath& path, double fps);
inline double pathFrameTime(int frame, double fps) { return double(frame) / fps; }

// The camera at time t: position, target, up and fov interpolated linearly between the two
// keyframes around t (up renormalised), clamped to the first/last keyframe outside the path.
// near and far come from `base`; an empty path returns `base`.
Camera cameraAt(const CameraPath& path, double timeS, const Camera& base);

}  // namespace texview
