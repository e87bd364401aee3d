#pragma once
// The fragment stage: texturing and lighting for each visible pixel, once, after the depth test.
// Kernels are specialised per shading model, texture kind and texcoord mode (a table of template
// instances), so the pixel loop carries no per-pixel state branches.
#include "pipeline.h"
#include "raster.h"

#include <cstdint>

namespace texview {

struct ShadeInputs {
    const ScreenVertex* screen;
    const Varyings* varyings;
    const Triangle* triangles;
    const TriangleTexcoords* texcoords;  // by triangle index, for TexKind::TriangleUv draws
    const TriangleFlat* flats;           // by triangle index, when the frame is shaded flat
    const DrawState* states;
    LightingContext light;
    Filter filter;
    int maxAnisotropy;               // Filter::Anisotropic: most probes a pixel
    int span;                        // Subdivided texcoords: exact every `span` pixels
    const ShadowLookup* shadow = nullptr;  // light.shadows: vis per pixel (shadow.h), for draws whose state is shadowed
};

struct ShadeTarget {
    int x0, y0, x1, y1;              // pixel rectangle [x0,x1) x [y0,y1)
    int stride;
    const std::uint32_t* triangleId;
    std::uint32_t* color;
    std::int32_t* objectId;
    glm::vec2* uv;                   // nullptr unless the uv debug view asks for coordinates
    std::uint32_t background;
};

using ShadeRunFn = void (*)(const ShadeInputs&, const Triangle&, int y, int xBegin, int xEnd, std::uint32_t* out,
                            glm::vec2* uvOut);

// Shades the n pixels (xs[k], ys[k]) of one triangle into out[0..n) (and uvOut when not null).
// xs and ys must be readable up to n rounded up to a multiple of 16, padded with pixels of the
// same triangle.
using ShadePixelsFn = void (*)(const ShadeInputs&, const Triangle&, const std::int32_t* xs, const std::int32_t* ys,
                               int n, std::uint32_t* out, glm::vec2* uvOut);

// A run of pixels on one row: y, first x and length.
struct PixelRun {
    std::uint16_t y, x, length;
};

// Where runs are shaded to: pixel (x, y) at color[y * stride + x - x0] (and uv likewise when not null).
struct RunTarget {
    std::uint32_t* color;
    glm::vec2* uv;
    int stride, x0;
    // Where run's first pixel lies.
    std::size_t at(const PixelRun& run) const {
        return std::size_t(run.y) * std::size_t(stride) + std::size_t(run.x - x0);
    }
    std::uint32_t* colorAt(const PixelRun& run) const { return color + at(run); }
    glm::vec2* uvAt(const PixelRun& run) const { return uv ? uv + at(run) : nullptr; }
};

// Shades the runs[0..count) of one triangle into target, with the triangle's constants set up
// once (a call per run had cost default.json a tenth of its shading).
using ShadeRunsFn = void (*)(const ShadeInputs&, const Triangle&, const PixelRun* runs, int count,
                             const RunTarget& target);

// Shades n pixels of one draw state, each its own triangle: (xs[k], ys[k]) of *tris[k], of the
// batch *ins[k], into out[k]; with the colour `pixels` gives that triangle's pixel. xs and ys
// readable up to n rounded up to a multiple of 16 (padded as for ShadePixelsFn).
using ShadeLanesFn = void (*)(const ShadeInputs* const* ins, const Triangle* const* tris, const std::int32_t* xs,
                              const std::int32_t* ys, int n, std::uint32_t* out);

// The kernels a draw uses: `run` for a run of pixels on one row; where they exist (both or
// neither), `runs` for the runs of one triangle in a tile, and `pixels` for short runs of one
// triangle gathered from several rows so that they fill whole vectors.
struct ShadeKernel {
    ShadeRunFn run = nullptr;
    ShadePixelsFn pixels = nullptr;
    ShadeRunsFn runs = nullptr;
    ShadeLanesFn lanes = nullptr;  // msaa edge jobs a triangle a lane, where it exists
    // Small triangles' pixels a triangle a lane with the scalar `run`'s bits, where it exists and
    // exactLanesApply says so (shadeTile).
    ShadeLanesFn exact = nullptr;
};

// Whether a draw's `exact` kernel gives the scalar kernel's bits in this frame: filters that read
// no footprint (nearest, bilinear), no shadow lookup, and no texture coordinates asked for.
inline bool exactLanesApply(const ShadeInputs& in, const DrawState& st, bool uvOut) {
    return (in.filter == Filter::Nearest || in.filter == Filter::Bilinear) && !(in.shadow && st.shadowed) && !uvOut;
}

// d(a)/dx and d(a)/dy of a perspective-correct attribute a = A / q at a pixel (A and q linear in
// screen space): the triangle's constants from its vertices' values a0..a2 and 1/w (iw0..iw2, as
// the caller's kernel computes them), then (A_x - a q_x) / q per pixel, f being anything with the
// triangle's qx and qy (Triangle, or shade.cpp's TriangleFrame). The scalar kernels and the
// detail kernel share it.
template <class T>
struct PerspectiveGradient {
    T ax{0}, ay{0};
    PerspectiveGradient() = default;
    PerspectiveGradient(const T& x, const T& y) : ax(x), ay(y) {}
    PerspectiveGradient(const Triangle& t, float iw0, float iw1, float iw2, const T& a0, const T& a1, const T& a2) {
        const T d1 = a1 * iw1 - a0 * iw0, d2 = a2 * iw2 - a0 * iw0;
        ax = d1 * t.l1x + d2 * t.l2x;
        ay = d1 * t.l1y + d2 * t.l2y;
    }
    template <class F>
    T dx(const F& f, const T& a, float invQ) const { return (ax - a * f.qx) * invQ; }
    template <class F>
    T dy(const F& f, const T& a, float invQ) const { return (ay - a * f.qy) * invQ; }
};

// The kernel a draw uses: the SIMD one where it exists (shade_simd.h), else the scalar one.
ShadeRunFn selectShadeKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
ShadeKernel selectShadeKernels(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
// The scalar reference kernel, one pixel at a time.
ShadeRunFn selectScalarShadeKernel(Shading shading, TexKind kind, TexCoordMode mode);
ShadeRunFn normalsDebugKernel();

// Shades one tile. A pixel's triangle id is (batch << batchShift) | index, `inputs` holds one
// entry per batch and `kernels` one kernel per DrawState. Runs shorter than a vector are set
// aside and shaded per triangle at the end of the tile, through `pixels`, where the kernel has it.
// Returns the number of pixels shaded.
std::size_t shadeTile(const ShadeInputs* inputs, int batchShift, const ShadeKernel* kernels, const ShadeTarget& target);
// Room for shadeEdgePixels' work, for J = kTileSize^2 * (samples - 1) jobs: jobs, grouped and
// group each J entries, starts J + 1, slots edgeSlotCount(samples), sums kTileSize^2.
struct EdgeScratch {
    std::uint64_t* jobs;
    std::uint64_t* grouped;
    std::uint32_t* group;
    std::uint32_t* starts;
    std::uint64_t* slots;
    std::uint64_t* sums;
};
// The hash table's size: a power of two of at least 2 J; its slots zero (as they are left).
inline std::size_t edgeSlotCount(int samples) {
    std::size_t n = 1;
    while (n < 2 * std::size_t(kTileSize) * kTileSize * std::size_t(samples - 1)) n *= 2;
    return n;
}
// The edge pixels of a multisampled tile (resolveTileSamples lists them), after shadeTile shaded
// each pixel's sample-0 triangle (or background) at its centre: every other triangle among a
// pixel's samples shaded once, at the pixel centre too, and the pixel the average of its samples,
// an uncovered sample counting the background. At the centre, as GL shades without `centroid`:
// the sample-0 colour is the one shadeTile left, a triangle's pixels go through the vector
// kernel (a draw state's together, a triangle a lane, where its kernel has `lanes`), and a mesh's inner edges (most pixels of a dense mesh are on one) blend two
// shadings of one point, not of two (minified textures alias, and llvmpipe blends like this). The
// cost: a triangle that misses the centre is extrapolated there, by under a pixel. Returns the
// shadings done.
std::size_t shadeEdgePixels(const ShadeInputs* inputs, int batchShift, const ShadeKernel* kernels,
                            const ShadeTarget& target, const SampleTile& tile, int samples, const std::uint16_t* edges,
                            int count, const EdgeScratch& scratch);
// A tile no triangle touches: far depth, background colour and no object, without reading ids.
// Written with streaming stores, which skip the cache: nothing reads these pixels again this
// frame, and a store through the cache first reads the line it writes (an empty 720p frame took
// 0.67 ms on two threads through the cache, 0.38 ms streamed).
void clearEmptyTile(const ShadeTarget& target, float* depth);

inline std::uint32_t packColor(glm::vec3 c) {
    c = glm::clamp(c, 0.0f, 1.0f);
    return std::uint32_t(c.r * 255.0f + 0.5f) | (std::uint32_t(c.g * 255.0f + 0.5f) << 8) |
           (std::uint32_t(c.b * 255.0f + 0.5f) << 16) | 0xff000000u;
}

}  // namespace texview
