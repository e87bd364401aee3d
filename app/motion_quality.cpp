#include "motion_quality.h"

#include <algorithm>
#include <cmath>

namespace texview::app {

MotionChoice MotionQuality::next(bool enabled, bool moving, float renderScale, float targetFps, const MotionFrame& last) {
    if (!enabled || !moving) {
        lodFactor_ = 1;
        return {renderScale, 1};
    }
    const double budgetMs = 750.0 / std::max(1.0f, targetFps);
    if (last.engineMs > 0) {
        // Pixels: the engine's time goes with the pixel count, scale², so the scale that fits the
        // budget is the last one times sqrt(budget / time), approached halfway each frame.
        const float ideal = last.scale * float(std::sqrt(budgetMs / last.engineMs));
        const bool scaleSpent = dynamicScale_ <= kMinMotionScale;
        dynamicScale_ = std::clamp(dynamicScale_ + 0.5f * (ideal - dynamicScale_), kMinMotionScale, 1.0f);
        // Triangles: a frame that is mostly geometry (2 000 objects, a million-triangle mesh), or
        // one still over budget at the lowest scale, gets no faster with fewer pixels. Doubling
        // the tolerance about halves an "auto" object's triangles (its segments go with
        // 1/sqrt(tolerance) on both axes); well under budget it comes back a step at a time.
        const bool geometryBound = last.geometryMs >= 0.5 * last.engineMs;
        if (last.engineMs > budgetMs && (geometryBound || scaleSpent))
            lodFactor_ = std::min(kMaxMotionLodFactor, lodFactor_ * 2);
        else if (last.engineMs < 0.5 * budgetMs)
            lodFactor_ = std::max(1.0f, lodFactor_ / 2);
    }
    // Steps of 1/20 keep the buffers from resizing every frame.
    const float stepped = std::max(kMinMotionScale, std::floor(dynamicScale_ * 20) / 20);
    return {std::min(renderScale, stepped), lodFactor_};
}

}  // namespace texview::app
