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
        // Pixels: the engine's time is a part that does not shrink with the scale (geometry) and
        // one that goes with the pixel count, scale². The scale that fits the budget is where the
        // second part fills what the first leaves (none left: the floor, and the levels below).
        const double fixedMs = std::min(last.geometryMs, 0.9 * last.engineMs);
        const double pixelMs = last.engineMs - fixedMs;
        const double room = budgetMs - fixedMs;
        const float fits = room > 0 ? last.scale * float(std::sqrt(room / pixelMs)) : 0.0f;
        const bool scaleSpent = dynamicScale_ <= kMinMotionScale;
        // Down only as far as the budget needs, in one step (no crawl through blocky frames); up
        // quickly, at most a step a frame; within 10 % of the budget the scale stays.
        if (last.engineMs > 1.1 * budgetMs)
            dynamicScale_ = std::min(dynamicScale_, fits);
        else if (last.engineMs < 0.9 * budgetMs)
            dynamicScale_ = std::min(fits, dynamicScale_ + kMotionScaleStepUp);
        dynamicScale_ = std::clamp(dynamicScale_, kMinMotionScale, 1.0f);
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
    const float stepped = std::max(kMinMotionScale, std::floor(dynamicScale_ * 20 + 1e-4f) / 20);
    return {std::min(renderScale, stepped), lodFactor_};
}

}  // namespace texview::app
