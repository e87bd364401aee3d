#pragma once
// The one-sample rasterizer in vectors (raster_simd.cpp): 4, 8 or 16 pixels of a row a step
// (SSE4, AVX2, AVX-512, chosen at run time), the edge functions in 32-bit integers where a
// triangle's values over its box in the tile fit them (they are exact there, so coverage is the
// scalar rasterizer's), and the depth from the plane by the scalar operations (so the same bits).
// A triangle whose values do not fit goes to the scalar path, rasterizeTriangle1.
#include "raster.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace texview {

// The pixel box of t inside the tile, [xs, xe) x [ys, ye); false where they do not meet.
inline bool boxInTile(const TileTarget& target, const RasterTriangle& t, int& xs, int& xe, int& ys, int& ye) {
    xs = std::max(t.minX, target.x0), xe = std::min(t.maxX + 1, target.x1);
    ys = std::max(t.minY, target.y0), ye = std::min(t.maxY + 1, target.y1);
    return xs < xe && ys < ye;
}

// A tile's triangles lie all over the record array: each record is requested this many
// triangles before it is read.
inline void prefetchAhead(const RasterTriangle* triangles, const std::uint32_t* list, std::size_t k, std::size_t count) {
    constexpr std::size_t kAhead = 8;
    if (k + kAhead < count) {
        const char* next = reinterpret_cast<const char*>(triangles + list[k + kAhead]);
        __builtin_prefetch(next);
        __builtin_prefetch(next + sizeof(RasterTriangle) - 1);
    }
}

// Whether rasterizeTileSimd can draw this target: one sample, no overdraw count, and a tile
// whose width is a multiple of every target's lanes (the vectors stay inside the tile's columns,
// which only this thread writes).
inline bool rasterSimdFits(const TileTarget& target) {
    return target.samples == 1 && !target.overdraw && (target.x1 - target.x0) % 16 == 0;
}

void rasterizeTileSimd(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                       std::size_t count, std::uint32_t idBase);

// Multisampled (4 or 8): the same in the tile's sample buffers, L / S pixels of S samples a
// vector. Returns false, drawing nothing, where the target's vectors hold fewer lanes than
// samples (SSE4 at 8) or overdraw is counted: rasterizeTile then runs the scalar path.
bool rasterizeTileSamplesSimd(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                              std::size_t count, std::uint32_t idBase);
// The scalar multisampled path for one triangle, box clipped to the tile.
void rasterizeTriangleSamples(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                              int ys, int ye);

// Bounding boxes at most this wide test each pixel's edges one by one (rasterizeSmall1, in both
// kernels: their set-up is the shortest); wider ones find each row's covered span (the scalar
// kernel) or test a vector of pixels at a time.
constexpr int kSpanWidth = 8;

// One triangle's box [xs, xe) x [ys, ye), pixel by pixel in 64-bit edge functions. Depth straight
// from the plane at each pixel centre (no running sum), so a pixel's depth does not depend on
// where its tile or run starts.
inline void rasterizeSmall1(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                            int ys, int ye) {
    constexpr std::int64_t one = kSubpixelOne, half = kSubpixelOne / 2;
    const std::int64_t px = std::int64_t(xs) * one + half, py = std::int64_t(ys) * one + half;
    std::int64_t row0 = std::int64_t(t.a[0]) * px + std::int64_t(t.b[0]) * py + t.c[0];
    std::int64_t row1 = std::int64_t(t.a[1]) * px + std::int64_t(t.b[1]) * py + t.c[1];
    std::int64_t row2 = std::int64_t(t.a[2]) * px + std::int64_t(t.b[2]) * py + t.c[2];
    const std::int64_t sx0 = t.a[0] * one, sx1 = t.a[1] * one, sx2 = t.a[2] * one;
    const std::int64_t sy0 = t.b[0] * one, sy1 = t.b[1] * one, sy2 = t.b[2] * one;
    for (int y = ys; y < ye; ++y) {
        const float zRow = t.zy * (float(y) + 0.5f) + t.zc;
        const std::size_t rowBase = std::size_t(y) * std::size_t(target.stride);
        std::int64_t e0 = row0, e1 = row1, e2 = row2;
        for (int x = xs; x < xe; ++x) {
            if ((e0 | e1 | e2) >= 0) {
                const std::size_t i = rowBase + std::size_t(x);
                if (target.overdraw) ++target.overdraw[i];
                const float z = t.zx * (float(x) + 0.5f) + zRow;
                if (z < target.depth[i]) {
                    target.depth[i] = z;
                    target.triangleId[i] = fullId;
                }
            }
            e0 += sx0;
            e1 += sx1;
            e2 += sx2;
        }
        row0 += sy0;
        row1 += sy1;
        row2 += sy2;
    }
}

// The scalar one-sample path for one triangle, its pixel box already clipped to the tile
// ([xs, xe) x [ys, ye)): what rasterizeTile runs without the vector kernel.
void rasterizeTriangle1(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                        int ys, int ye);

}  // namespace texview
