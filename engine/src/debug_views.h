#pragma once
// The debug views that recolour a shaded tile from the frame's buffers: linear view depth,
// overdraw and texture coordinates (the normals view is a shading kernel, in shade.cpp).
#include <texview/framebuffer.h>
#include <texview/scene.h>

#include <cstdint>

namespace texview {

// Per-frame constants of a debug view: the depth view stretches the frame's own depth range.
struct DebugViewFrame {
    DebugView view = DebugView::None;
    float near = 0.1f, far = 100.0f;   // the camera's planes
    float nearView = 0, viewRange = 1; // view depth of the nearest visible point, and the range
};

// Reads fb.depth for the depth view; call after the raster stage.
DebugViewFrame prepareDebugView(DebugView view, const Camera& camera, const Framebuffer& fb);

// Recolours the pixel rectangle [x0,x1) x [y0,y1) of fb after it was shaded. triangleId is the
// frame's per-pixel triangle id (kNoTriangle = uncovered). Does nothing for None and Normals.
void applyDebugView(const DebugViewFrame& dv, int x0, int y0, int x1, int y1, const std::uint32_t* triangleId,
                    Framebuffer& fb);

}  // namespace texview
