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

// The listed triangles that reach the tile, in list order, each with its pixel box clipped to the
// tile: for (TileBoxes b{target, triangles, list, count}; b.next();) draws *b.t, b.id, in
// [b.xs, b.xe) x [b.ys, b.ye). The loop head of every kernel.
struct TileBoxes {
    const TileTarget& target;
    const RasterTriangle* triangles;
    const std::uint32_t* list;
    std::size_t count;
    std::size_t k = 0;
    const RasterTriangle* t = nullptr;
    std::uint32_t id = 0;
    int xs = 0, xe = 0, ys = 0, ye = 0;
    bool next() {
        while (k < count) {
            prefetchAhead(triangles, list, k, count);
            id = list[k++];
            t = triangles + id;
            if (boxInTile(target, *t, xs, xe, ys, ye)) return true;
        }
        return false;
    }
};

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
// resolveTileSamples in vectors, the same edges in the same order; -1, doing nothing, where the
// target's vectors hold fewer lanes than samples.
int resolveTileSamplesSimd(const TileTarget& target, std::uint16_t* edges, bool keepEdges);
// The scalar multisampled path for one triangle, box clipped to the tile.
void rasterizeTriangleSamples(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                              int ys, int ye);

// Bounding boxes at most this wide test each pixel's edges one by one (rasterizeSmall1, in both
// kernels: their set-up is the shortest); wider ones find each row's covered span (the scalar
// kernel) or test a vector of pixels at a time.
constexpr int kSpanWidth = 8;

// Edge i's value at the centre of pixel (xs, ys) and its steps a pixel right (sx) and a row down
// (sy), in 64 bits: where every kernel's walk over a box starts.
struct EdgeSteps {
    std::int64_t row[3], sx[3], sy[3];
};
inline EdgeSteps edgeSteps(const RasterTriangle& t, int xs, int ys) {
    constexpr std::int64_t one = kSubpixelOne, half = kSubpixelOne / 2;
    const std::int64_t px = std::int64_t(xs) * one + half, py = std::int64_t(ys) * one + half;
    EdgeSteps e;
    for (int i = 0; i < 3; ++i) {
        e.row[i] = std::int64_t(t.a[i]) * px + std::int64_t(t.b[i]) * py + t.c[i];
        e.sx[i] = std::int64_t(t.a[i]) * one;
        e.sy[i] = std::int64_t(t.b[i]) * one;
    }
    return e;
}

// One triangle's box [xs, xe) x [ys, ye), pixel by pixel in 64-bit edge functions. Depth straight
// from the plane at each pixel centre (no running sum), so a pixel's depth does not depend on
// where its tile or run starts.
inline void rasterizeSmall1(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                            int ys, int ye) {
    const EdgeSteps e = edgeSteps(t, xs, ys);
    std::int64_t row0 = e.row[0], row1 = e.row[1], row2 = e.row[2];  // scalars: the hot loop of tiny triangles
    const std::int64_t sx0 = e.sx[0], sx1 = e.sx[1], sx2 = e.sx[2], sy0 = e.sy[0], sy1 = e.sy[1], sy2 = e.sy[2];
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
