#pragma once
// Coverage and depth: half-space edge functions in fixed point (kSubpixelBits), top-left fill
// rule, one screen tile at a time. Writes depth and the id of the nearest triangle per pixel;
// shading happens afterwards, once per visible pixel.
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace texview {

constexpr int kSubpixelBits = 8;
constexpr std::int32_t kSubpixelOne = 1 << kSubpixelBits;
constexpr int kTileSize = 64;
constexpr std::uint32_t kNoTriangle = 0xffffffffu;

// Screen position in fixed point (pixels * kSubpixelOne), y down.
// Scaling by a power of two is exact in float, so rounding the product is exact too.
inline glm::i64vec2 toFixed(float x, float y) {
    return {std::int64_t(std::lrintf(x * float(kSubpixelOne))), std::int64_t(std::lrintf(y * float(kSubpixelOne)))};
}

// Twice the signed area in fixed point; > 0 means clockwise on screen (y down), our raster order.
inline std::int64_t orientation(glm::i64vec2 a, glm::i64vec2 b, glm::i64vec2 c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

struct RasterTriangle {
    RasterTriangle() {}  // made without zeroing: setupRasterTriangle writes every field it keeps
    // Edge i, opposite vertex i: E = a*X + b*Y + c at fixed-point pixel centres, >= 0 inside,
    // already biased by -1 on edges that are not top or left. a and b are vertex differences
    // (at most 25 bits inside the clip guard band at the largest viewport) and are evaluated in
    // 64 bits; stored in 32, the record is 80 bytes instead of 104 (setup writes one for every
    // triangle, the rasterizer reads it back from memory). The 64-bit c come first, and the
    // 32-bit fields after them in one run, so that setup_simd.cpp writes the record in chunks.
    std::int64_t c[3];
    std::int32_t minX, minY, maxX, maxY;  // pixel bounding box, inclusive, inside the viewport
    std::int32_t a[3], b[3];
    float zx, zy, zc;                      // window depth z = zx*(x+0.5) + (zy*(y+0.5) + zc), in that order
};
static_assert(sizeof(RasterTriangle) == 80, "the raster record is written and read once per triangle: keep it small");

// p[] in fixed point with orientation(p0,p1,p2) > 0. Returns false when no pixel can be covered.
bool setupRasterTriangle(const glm::i64vec2 p[3], const float z[3], int width, int height, RasterTriangle& out);

struct TileTarget {
    int x0, y0, x1, y1;                    // pixel rectangle [x0,x1) x [y0,y1)
    int stride;                            // framebuffer width
    float* depth;
    std::uint32_t* triangleId;
    std::uint16_t* overdraw;               // nullptr unless counting fragments
};

// Rasterizes the listed triangles, in order, into one tile; a covered pixel records
// idBase | index. Ties in depth keep the earlier triangle.
void rasterizeTile(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                   std::size_t count, std::uint32_t idBase);

}  // namespace texview
