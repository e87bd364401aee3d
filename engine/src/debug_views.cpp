#include "debug_views.h"

#include "raster.h"
#include "shade.h"

#include <algorithm>
#include <cmath>

namespace texview {
namespace {

float viewDepth(const DebugViewFrame& dv, float window) {
    const float zn = window * 2 - 1;
    return 2 * dv.far * dv.near / ((dv.far + dv.near) - zn * (dv.far - dv.near));
}

}  // namespace

DebugViewFrame prepareDebugView(DebugView view, const Camera& camera, const Framebuffer& fb) {
    DebugViewFrame dv;
    dv.view = view;
    dv.near = camera.near;
    dv.far = camera.far;
    float depthMin = 1, depthMax = 0;
    if (view == DebugView::Depth)
        for (float z : fb.depth)
            if (z <= 1) depthMin = std::min(depthMin, z), depthMax = std::max(depthMax, z);
    dv.nearView = viewDepth(dv, depthMin);
    dv.viewRange = std::max(1e-6f, viewDepth(dv, depthMax) - dv.nearView);
    return dv;
}

void applyDebugView(const DebugViewFrame& dv, int x0, int y0, int x1, int y1, const std::uint32_t* triangleId,
                    Framebuffer& fb) {
    if (dv.view == DebugView::None || dv.view == DebugView::Normals) return;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            const std::size_t i = std::size_t(y) * fb.width + x;
            const bool covered = triangleId[i] != kNoTriangle;
            switch (dv.view) {
            case DebugView::Depth:
                // Linear view depth: white at the nearest visible point, dark grey at the farthest.
                if (covered) fb.color[i] = packColor(glm::vec3(1 - 0.8f * (viewDepth(dv, fb.depth[i]) - dv.nearView) / dv.viewRange));
                break;
            case DebugView::Overdraw: fb.color[i] = packColor(glm::vec3(std::min(1.0f, fb.overdraw[i * std::size_t(fb.samples)] * 32 / 255.0f))); break;
            case DebugView::Uv:
                if (covered) {
                    const glm::vec2 f = fb.uv[i] - glm::floor(fb.uv[i]);
                    fb.color[i] = packColor(glm::vec3(f.x, f.y, 0));
                }
                break;
            default: break;
            }
        }
}

}  // namespace texview
