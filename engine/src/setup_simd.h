#pragma once
// Triangle setup (Batch::emitTriangle) for many triangles at once: 2, 4 or 8 triangles a vector
// (SSE4, AVX2, AVX-512; the depth plane and the barycentric gradients are computed in double, as
// the scalar setup does), compiled once per target by Highway and chosen at run time. Every lane
// performs the scalar setup's operations in its order, and the edge functions' integer products
// are exact in double (at most 49 bits at the largest viewport), so the records are the same bits;
// simd_test.cpp checks it on every target. The records are written from the vectors: each group of
// fields is interleaved into lane-major chunks (StoreInterleaved), and a kept lane's record is a
// few 16-byte copies of its chunks (the scalar copy of every field of every record had been a
// quarter of the geometry stage on sphere500).
#include "pipeline.h"
#include "raster.h"

#include <cstdint>

namespace texview {

constexpr int kSetupQueue = 64;
constexpr int kSetupPad = 8;  // the widest target's lanes: the queue is padded to a multiple

// Triangles waiting for setup: their screen-vertex indices, texture coordinates and draw state.
// Entries from count up to the next multiple of kSetupPad repeat the last triangle (padTail), so
// that every lane reads a real triangle; their results are never kept.
// The texture coordinates are queued only for a draw whose records take them (SetupOutput).
struct SetupQueue {
    std::uint32_t g[3][kSetupQueue] = {};
    float u[3][kSetupQueue] = {}, v[3][kSetupQueue] = {};
    std::uint32_t state[kSetupQueue] = {};
    int count = 0;
    void padTail();
};

// Where setup writes the records of the triangles it keeps, from index 0 in queue order, with
// room for the queue's count of each.
struct SetupOutput {
    RasterTriangle* raster;
    Triangle* triangles;
    TriangleTexcoords* texcoords;  // nullptr: not written (the draw does not read them)
    std::uint8_t* queued;          // the queue index of each kept triangle
};

// Sets up q.count queued triangles (padded) against the viewport width x height and writes the
// records of those that may cover a pixel centre, or a sample within `margin` of one
// (SamplePattern::margin); returns how many.
int setupTrianglesSimd(const ScreenVertex* screen, const SetupQueue& q, int width, int height, std::int32_t margin,
                       const SetupOutput& out);

}  // namespace texview
