#pragma once
// Triangle setup (Batch::emitTriangle) for many triangles at once: 2, 4 or 8 triangles a vector
// (SSE4, AVX2, AVX-512; the depth plane and the barycentric gradients are computed in double, as
// the scalar setup does), compiled once per target by Highway and chosen at run time. Every lane
// performs the scalar setup's operations in its order, and the edge functions' integer products
// are exact in double (at most 49 bits at the largest viewport), so the records are the same bits;
// simd_test.cpp checks it on every target. The records themselves are written by Batch
// (setup.cpp), in submission order.
#include "pipeline.h"

#include <cstdint>

namespace texview {

constexpr int kSetupQueue = 64;

// Triangles waiting for setup: their screen-vertex indices and texture coordinates.
struct SetupQueue {
    std::uint32_t g[3][kSetupQueue];
    float u[3][kSetupQueue], v[3][kSetupQueue];
    int count = 0;
};

// What setup computed for each queued triangle, structure of arrays. A triangle with `valid` 0
// covers no pixel centre or has no area; `swapped` says its vertices 1 and 2 were exchanged to
// make it clockwise (every other field is for the reordered triangle).
struct SetupResults {
    std::int32_t valid[kSetupQueue], swapped[kSetupQueue];
    std::int32_t minX[kSetupQueue], minY[kSetupQueue], maxX[kSetupQueue], maxY[kSetupQueue];
    std::int32_t a[3][kSetupQueue], b[3][kSetupQueue];
    double c[3][kSetupQueue];  // integers, exact
    float zx[kSetupQueue], zy[kSetupQueue], zc[kSetupQueue];
    float x0[kSetupQueue], y0[kSetupQueue], l1x[kSetupQueue], l1y[kSetupQueue], l2x[kSetupQueue], l2y[kSetupQueue];
    float invW[3][kSetupQueue], qx[kSetupQueue], qy[kSetupQueue];
    float uvdx[2][kSetupQueue], uvdy[2][kSetupQueue];
};

// Sets up q.count queued triangles against the viewport width x height.
void setupTrianglesSimd(const ScreenVertex* screen, const SetupQueue& q, int width, int height, SetupResults& out);

}  // namespace texview
