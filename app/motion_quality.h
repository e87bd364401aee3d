#pragma once
// What the viewer gives up while the camera moves, to hold its target frame rate (docs/viewer.md):
// pixels (the render scale) and, where fewer pixels cannot help, triangles (the "auto" levels'
// tolerance). The frame after the camera stops is drawn at full quality again. Without GL or
// ImGui, so tests/motion_quality_test.cpp drives it with made-up frame times.
namespace texview::app {

// Lowest render scale, and the largest factor on render.lod_tolerance_px, while moving. Half the
// resolution (a quarter of the pixels) at worst: 0.25 was visibly blocky, and a frame still over
// budget there is bound by geometry, which the coarser levels help instead.
constexpr float kMinMotionScale = 0.5f;
// Each frame under budget may raise the scale by this much, so a move that gets lighter (the
// camera turns away from the heavy part) is sharp again within two frames.
constexpr float kMotionScaleStepUp = 0.25f;
constexpr float kMaxMotionLodFactor = 4;

// What the last frame measured.
struct MotionFrame {
    double engineMs = 0;    // 0: no frame yet
    double geometryMs = 0;  // of engineMs: vertex stage, clipping, setup, binning
    float scale = 1;        // the render scale it was drawn at
};

// The next frame's quality.
struct MotionChoice {
    float scale = 1;
    float lodFactor = 1;  // render.lod_tolerance_px is multiplied by this
};

class MotionQuality {
public:
    // `enabled`: the viewer's dynamic resolution; `moving`: the camera differs from the last
    // frame's. Three quarters of a frame at targetFps are the engine's budget.
    MotionChoice next(bool enabled, bool moving, float renderScale, float targetFps, const MotionFrame& last);

private:
    float dynamicScale_ = 1;  // the scale a moving camera would use, kept between moves
    float lodFactor_ = 1;
};

}  // namespace texview::app
