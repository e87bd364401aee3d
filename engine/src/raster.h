#pragma once
// Coverage and depth: half-space edge functions in fixed point (kSubpixelBits), top-left fill
// rule, one screen tile at a time. Writes depth and the id of the nearest triangle per pixel, or
// with multisampling per sample, into the tile's own sample buffers; shading happens afterwards,
// once per visible pixel and triangle.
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

// The sample positions of render.msaa, as offsets from the pixel centre in 1/16 pixel: 4 is the
// rotated grid and 8 the pattern that D3D and Vulkan specify for their standard sample counts.
// Sample 0 is the one the debug views and picking read. 1/16 pixel is kSubpixelOne / 16 fixed-point
// units, so every sample position is a fixed-point point and the edge functions stay exact there.
constexpr int kMaxSamples = 8;
struct SamplePattern {
    int count;
    std::int8_t x[kMaxSamples], y[kMaxSamples];  // 1/16 pixel, y down
    std::int32_t margin;  // the largest |offset| on either axis, in fixed point: how far past the
                          // pixel-centre bounding box a sample can reach
};
const SamplePattern& samplePattern(int samples);  // 1, 4 or 8
constexpr std::int32_t kSampleUnit = kSubpixelOne / 16;

// p[] in fixed point with orientation(p0,p1,p2) > 0. Returns false when no pixel can be covered.
// `margin` (SamplePattern::margin) widens the bounding box to the pixels whose samples it may hold.
bool setupRasterTriangle(const glm::i64vec2 p[3], const float z[3], int width, int height, RasterTriangle& out,
                         std::int32_t margin = 0);

// A tile's sample buffers (render.msaa > 1): depth and triangle id of sample s of the pixel
// (x, y) at ((y - y0) * kTileSize + x - x0) * samples + s. Only the tile being drawn needs them,
// so each thread holds one tile's worth (256 KB at 8 samples), not the frame's (59 MB at 720p).
// Between tiles they hold far depth and kNoTriangle: resolveTileSamples and
// clearEdgeSamples put them back.
struct SampleTile {
    float* depth;
    std::uint32_t* triangleId;
};

struct TileTarget {
    int x0, y0, x1, y1;                    // pixel rectangle [x0,x1) x [y0,y1)
    int stride;                            // framebuffer width
    float* depth;
    std::uint32_t* triangleId;
    std::uint16_t* overdraw;               // nullptr unless counting fragments (samples counts a pixel)
    int samples = 1;                       // render.msaa
    SampleTile tile{nullptr, nullptr};     // samples > 1: where coverage and depth go
};

// Rasterizes the listed triangles, in order, into one tile; a covered pixel (or sample) records
// idBase | index. Ties in depth keep the earlier triangle.
void rasterizeTile(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                   std::size_t count, std::uint32_t idBase);

// After a multisampled tile is rasterized: each pixel's triangle id and depth are its sample 0's
// (what shading of the whole pixel, the debug views and picking read), and the pixels whose
// samples hold more than one id (edges: partly covered, or two triangles meeting) are listed in
// edges (local index (y - y0) * kTileSize + x - x0; room for the tile's pixels). The samples of
// every other pixel are cleared again; with keepEdges the edge pixels' stay for the shade stage
// (clearEdgeSamples clears them after), without, they are cleared too. Returns the edge count.
int resolveTileSamples(const TileTarget& target, std::uint16_t* edges, bool keepEdges);
void clearEdgeSamples(const TileTarget& target, const std::uint16_t* edges, int count);

}  // namespace texview
