#pragma once
// Clipping in homogeneous clip space, before the divide: the near and far planes exactly, and x/y
// against a guard band kGuardBand times the viewport, so the rasterizer never sees w <= 0 or
// coordinates that overflow its fixed point.
#include "pipeline.h"

namespace texview {

constexpr float kGuardBand = 4.0f;
constexpr int kMaxClipVertices = 9;  // a triangle cut by six planes

enum ClipPlane : unsigned {
    kClipNear = 1u << 0, kClipFar = 1u << 1, kClipLeft = 1u << 2,
    kClipRight = 1u << 3, kClipBottom = 1u << 4, kClipTop = 1u << 5,
};

// Bit set = outside that plane.
unsigned outcode(const glm::vec4& clip);

// Clips a triangle against the planes in `planes`. Writes the convex polygon (0 or 3..9
// vertices, same winding) to out and returns its vertex count.
int clipTriangle(const ClipVertex* const in[3], unsigned planes, ClipVertex out[kMaxClipVertices]);

}  // namespace texview
