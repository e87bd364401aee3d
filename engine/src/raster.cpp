#include "raster.h"
#include "raster_simd.h"

#include <algorithm>
#include <cmath>
#include <limits>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#elif defined(__SSE2__)
#include <emmintrin.h>  // allSame and clearSamples need only SSE2 (every x86-64 build type)
#endif

namespace texview {

const SamplePattern& samplePattern(int samples) {
    // D3D11 / Vulkan standard sample positions (D3D11_STANDARD_MULTISAMPLE_PATTERN), in 1/16 pixel
    // from the centre.
    static const SamplePattern one{1, {0}, {0}, 0};
    static const SamplePattern four{4, {-2, 6, -6, 2}, {-6, -2, 2, 6}, 6 * kSampleUnit};
    static const SamplePattern eight{8, {1, -1, 5, -3, -5, -7, 3, 7}, {-3, 3, 1, -5, 5, -1, 7, -7}, 7 * kSampleUnit};
    return samples >= 8 ? eight : samples >= 4 ? four : one;
}

bool setupRasterTriangle(const glm::i64vec2 p[3], const float z[3], int width, int height, RasterTriangle& t,
                         std::int32_t margin) {
    const std::int64_t area = orientation(p[0], p[1], p[2]);
    if (area <= 0) return false;

    // Pixels whose centre (x + 0.5), or a sample within `margin` of it, lies inside the fixed-point
    // bounding box.
    const std::int64_t half = kSubpixelOne / 2;
    const auto lo = [&](std::int64_t v) { return std::int32_t((v - half - margin + kSubpixelOne - 1) >> kSubpixelBits); };
    const auto hi = [&](std::int64_t v) { return std::int32_t((v - half + margin) >> kSubpixelBits); };
    t.minX = std::max(0, lo(std::min({p[0].x, p[1].x, p[2].x})));
    t.minY = std::max(0, lo(std::min({p[0].y, p[1].y, p[2].y})));
    t.maxX = std::min(width - 1, hi(std::max({p[0].x, p[1].x, p[2].x})));
    t.maxY = std::min(height - 1, hi(std::max({p[0].y, p[1].y, p[2].y})));
    if (t.minX > t.maxX || t.minY > t.maxY) return false;

    for (int i = 0; i < 3; ++i) {
        const glm::i64vec2 a = p[(i + 1) % 3], b = p[(i + 2) % 3];
        const std::int64_t dx = b.x - a.x, dy = b.y - a.y;
        // E(P) = dx * (P.y - a.y) - dy * (P.x - a.x)
        t.a[i] = std::int32_t(-dy);
        t.b[i] = std::int32_t(dx);
        t.c[i] = dy * a.x - dx * a.y;
        // Top-left rule (y down, clockwise): a top edge is horizontal going +x, a left edge goes up.
        const bool topLeft = (dy == 0 && dx > 0) || dy < 0;
        if (!topLeft) t.c[i] -= 1;
    }

    // Depth plane through the three vertices, in pixel units.
    const double x0 = double(p[0].x) / kSubpixelOne, y0 = double(p[0].y) / kSubpixelOne;
    const double x1 = double(p[1].x) / kSubpixelOne - x0, y1 = double(p[1].y) / kSubpixelOne - y0;
    const double x2 = double(p[2].x) / kSubpixelOne - x0, y2 = double(p[2].y) / kSubpixelOne - y0;
    const double det = x1 * y2 - x2 * y1;
    const double dz1 = double(z[1]) - z[0], dz2 = double(z[2]) - z[0];
    const double zx = (dz1 * y2 - dz2 * y1) / det, zy = (dz2 * x1 - dz1 * x2) / det;
    t.zx = float(zx);
    t.zy = float(zy);
    t.zc = float(double(z[0]) - zx * x0 - zy * y0);
    return true;
}

namespace {

// The pixels k = 0, 1, ... of a row where E(k) = e + s*k >= 0, intersected with [lo, hi]
// (both inclusive); lo > hi when none. Exact: the quotient comes from a double division and is
// then corrected by evaluating E in integers, so rounding can never move a pixel in or out.
inline void clipSpan(std::int64_t e, std::int64_t s, int& lo, int& hi) {
    if (s == 0) {
        if (e < 0) hi = lo - 1;
        return;
    }
    if (s > 0) {
        if (e >= 0) return;  // inside from k = 0 on
        std::int64_t k = std::int64_t(std::ceil(double(-e) / double(s)));
        while (k > 0 && e + s * (k - 1) >= 0) --k;
        while (e + s * k < 0) ++k;
        if (k > hi) hi = lo - 1; else lo = std::max(lo, int(k));
    } else {
        if (e < 0) {  // outside from k = 0 on
            hi = lo - 1;
            return;
        }
        std::int64_t k = std::int64_t(std::floor(double(e) / double(-s)));
        while (e + s * (k + 1) >= 0) ++k;
        while (k >= 0 && e + s * k < 0) --k;
        if (k < lo) hi = lo - 1; else hi = int(std::min<std::int64_t>(hi, k));  // k may exceed an int
    }
}

// Calls f(t, id, xs, xe, ys, ye) for each listed triangle that reaches the tile, with its pixel
// bounds clipped to the tile ([xs, xe) x [ys, ye)).
template <class F>
[[gnu::always_inline]] inline void forEachTriangle(const TileTarget& target, const RasterTriangle* triangles,
                                                   const std::uint32_t* list, std::size_t count, F&& f) {
    for (TileBoxes b{target, triangles, list, count}; b.next();) f(*b.t, b.id, b.xs, b.xe, b.ys, b.ye);
}


// Depth test and write of the covered pixels [x0, x1] of one row: z from the plane at each pixel
// centre, z = zx * (x + 0.5) + zRow, kept where it is nearer. Four pixels at a time where SSE4.1
// is there (the same operations, so the same depths).
inline void coverSpan(float* depth, std::uint32_t* ids, int x0, int x1, float zx, float zRow, std::uint32_t id) {
    int x = x0;
#if defined(__SSE4_1__)
    const __m128 vzx = _mm_set1_ps(zx), vzRow = _mm_set1_ps(zRow), half = _mm_set1_ps(0.5f);
    const __m128i vid = _mm_set1_epi32(int(id));
    for (; x + 3 <= x1; x += 4) {
        const __m128 xf = _mm_cvtepi32_ps(_mm_add_epi32(_mm_set1_epi32(x), _mm_setr_epi32(0, 1, 2, 3)));
        const __m128 z = _mm_add_ps(_mm_mul_ps(vzx, _mm_add_ps(xf, half)), vzRow);
        const __m128 old = _mm_loadu_ps(depth + x);
        const __m128 nearer = _mm_cmplt_ps(z, old);
        _mm_storeu_ps(depth + x, _mm_blendv_ps(old, z, nearer));
        const __m128i oldId = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids + x));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(ids + x),
                         _mm_castps_si128(_mm_blendv_ps(_mm_castsi128_ps(oldId), _mm_castsi128_ps(vid), nearer)));
    }
#endif
    for (; x <= x1; ++x) {
        const float z = zx * (float(x) + 0.5f) + zRow;
        if (z < depth[x]) {
            depth[x] = z;
            ids[x] = id;
        }
    }
}


// ---- Multisampling ------------------------------------------------------------------------------
//
// Edge i at sample s of a pixel is E_i(centre) + d_i[s], with d_i[s] = a_i * ox_s + b_i * oy_s in
// the same fixed point and the same top-left bias: the samples are tested by the rule the pixel
// centres are, so an edge shared by two triangles gives each sample to exactly one of them. A
// pixel is wholly inside where E_i + min_s d_i[s] >= 0 for every edge, and may hold a sample
// where E_i + max_s d_i[s] >= 0 for every edge; on a row each is a span (clipSpan on the shifted
// edge function), so only the pixels between the two spans test their samples one by one.

// Sample mask of a pixel from its three edge values at the centre.
template <int S>
inline unsigned sampleMask(std::int64_t e0, std::int64_t e1, std::int64_t e2, const std::int64_t (&d)[3][kMaxSamples]) {
    unsigned mask = 0;
    for (int s = 0; s < S; ++s)
        mask |= unsigned(((e0 + d[0][s]) | (e1 + d[1][s]) | (e2 + d[2][s])) >= 0) << s;
    return mask;
}

// Depth test and write of the samples in `mask` of one pixel: z from the plane at each sample,
// z = zx * (x + 0.5 + ox) + (zy * (y + 0.5 + oy) + zc), kept where nearer (four samples a vector
// where SSE4.1 is there: the same operations, so the same depths).
template <int S>
inline void coverSamples(float* depth, std::uint32_t* ids, float xf, const float* sampleX, const float* zRow, float zx,
                         unsigned mask, std::uint32_t id) {
#if defined(__SSE4_1__)
    const __m128 vx = _mm_set1_ps(xf), vzx = _mm_set1_ps(zx);
    const __m128i vid = _mm_set1_epi32(int(id));
    const __m128i bits = _mm_setr_epi32(1, 2, 4, 8);
    for (int g = 0; g < S; g += 4) {
        const __m128i m = _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(int(mask >> g)), bits), bits);
        const __m128 z = _mm_add_ps(_mm_mul_ps(vzx, _mm_add_ps(vx, _mm_loadu_ps(sampleX + g))), _mm_loadu_ps(zRow + g));
        const __m128 old = _mm_loadu_ps(depth + g);
        const __m128 nearer = _mm_and_ps(_mm_cmplt_ps(z, old), _mm_castsi128_ps(m));
        _mm_storeu_ps(depth + g, _mm_blendv_ps(old, z, nearer));
        const __m128i oldId = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids + g));
        _mm_storeu_si128(reinterpret_cast<__m128i*>(ids + g),
                         _mm_castps_si128(_mm_blendv_ps(_mm_castsi128_ps(oldId), _mm_castsi128_ps(vid), nearer)));
    }
#else
    for (int s = 0; s < S; ++s) {
        if (!((mask >> s) & 1)) continue;
        const float z = zx * (xf + sampleX[s]) + zRow[s];
        if (z < depth[s]) {
            depth[s] = z;
            ids[s] = id;
        }
    }
#endif
}

template <int S>
void rasterizeTriangleSamplesT(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                               int ys, int ye) {
    constexpr unsigned kAll = (1u << S) - 1;
    const SamplePattern& sp = samplePattern(S);
    // Sample positions relative to the pixel's corner, x + 0.5 + ox: exact in float.
    float sampleX[S], sampleY[S];
    for (int s = 0; s < S; ++s) {
        sampleX[s] = 0.5f + float(sp.x[s]) / 16.0f;
        sampleY[s] = 0.5f + float(sp.y[s]) / 16.0f;
    }
    std::int64_t d[3][kMaxSamples], dMin[3], dMax[3];
    for (int i = 0; i < 3; ++i) {
        dMin[i] = dMax[i] = d[i][0] = std::int64_t(t.a[i]) * (sp.x[0] * kSampleUnit) + std::int64_t(t.b[i]) * (sp.y[0] * kSampleUnit);
        for (int s = 1; s < S; ++s) {
            d[i][s] = std::int64_t(t.a[i]) * (sp.x[s] * kSampleUnit) + std::int64_t(t.b[i]) * (sp.y[s] * kSampleUnit);
            dMin[i] = std::min(dMin[i], d[i][s]);
            dMax[i] = std::max(dMax[i], d[i][s]);
        }
    }
    EdgeSteps e = edgeSteps(t, xs, ys);
    std::int64_t* row = e.row;
    const std::int64_t* sx = e.sx;
    const std::int64_t* sy = e.sy;
    const bool spans = xe - xs > kSpanWidth;

    for (int y = ys; y < ye; ++y) {
        float zRow[S];
        for (int s = 0; s < S; ++s) zRow[s] = t.zy * (float(y) + sampleY[s]) + t.zc;
        const std::size_t local = std::size_t(y - target.y0) * kTileSize;
        const std::size_t rowBase = std::size_t(y) * target.stride;
        const auto cover = [&](int x, unsigned mask) {
            const std::size_t at = (local + std::size_t(x - target.x0)) * S;
            coverSamples<S>(target.tile.depth + at, target.tile.triangleId + at, float(x), sampleX, zRow, t.zx, mask, fullId);
            if (target.overdraw)
                for (int s = 0; s < S; ++s) target.overdraw[(rowBase + std::size_t(x)) * S + s] += (mask >> s) & 1;
        };
        const auto partial = [&](int x) {
            const std::int64_t k = x - xs;
            const unsigned mask = sampleMask<S>(row[0] + sx[0] * k, row[1] + sx[1] * k, row[2] + sx[2] * k, d);
            if (mask) cover(x, mask);
        };
        if (spans) {
            int lo = 0, hi = xe - xs - 1;
            for (int i = 0; i < 3; ++i) clipSpan(row[i] + dMax[i], sx[i], lo, hi);
            int inLo = lo, inHi = hi;
            for (int i = 0; i < 3 && inLo <= inHi; ++i) clipSpan(row[i] + dMin[i], sx[i], inLo, inHi);
            if (inLo > inHi) inLo = hi + 1, inHi = hi;  // no pixel wholly inside
            for (int x = xs + lo; x < xs + inLo; ++x) partial(x);
            for (int x = xs + inLo; x <= xs + inHi; ++x) cover(x, kAll);
            for (int x = xs + inHi + 1; x <= xs + hi; ++x) partial(x);
        } else {
            std::int64_t e0 = row[0], e1 = row[1], e2 = row[2];
            for (int x = xs; x < xe; ++x) {
                if (((e0 + dMin[0]) | (e1 + dMin[1]) | (e2 + dMin[2])) >= 0) {
                    cover(x, kAll);
                } else if (((e0 + dMax[0]) | (e1 + dMax[1]) | (e2 + dMax[2])) >= 0) {
                    const unsigned mask = sampleMask<S>(e0, e1, e2, d);
                    if (mask) cover(x, mask);
                }
                e0 += sx[0];
                e1 += sx[1];
                e2 += sx[2];
            }
        }
        for (int i = 0; i < 3; ++i) row[i] += sy[i];
    }
}

// Whether the S ids from p are all equal.
template <int S>
inline bool allSame(const std::uint32_t* p) {
#if defined(__SSE2__)
    const __m128i first = _mm_set1_epi32(int(p[0]));
    __m128i eq = _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), first);
    if (S == 8) eq = _mm_and_si128(eq, _mm_cmpeq_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 4)), first));
    return _mm_movemask_epi8(eq) == 0xffff;
#else
    for (int s = 1; s < S; ++s)
        if (p[s] != p[0]) return false;
    return true;
#endif
}

inline void clearSamples(const SampleTile& tile, std::size_t at, int samples) {
#if defined(__SSE2__)
    const __m128 far = _mm_set1_ps(std::numeric_limits<float>::infinity());
    const __m128i none = _mm_set1_epi32(-1);  // kNoTriangle
    for (int s = 0; s < samples; s += 4) {
        _mm_storeu_ps(tile.depth + at + s, far);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(tile.triangleId + at + s), none);
    }
#else
    std::fill(tile.depth + at, tile.depth + at + samples, std::numeric_limits<float>::infinity());
    std::fill(tile.triangleId + at, tile.triangleId + at + samples, kNoTriangle);
#endif
}

// The tile's pixels from their samples: a row at a time, each pixel's ids compared and its
// samples cleared with a few vector stores (what this stage costs a pixel one triangle covers).
template <int S>
int resolveTileSamplesT(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
    int n = 0;
    for (int y = target.y0; y < target.y1; ++y) {
        const std::size_t rowBase = std::size_t(y) * target.stride;
        const std::size_t localRow = std::size_t(y - target.y0) * kTileSize;
        std::uint32_t* ids = target.tile.triangleId + localRow * S;
        float* depth = target.tile.depth + localRow * S;
        std::uint32_t* pixelIds = target.triangleId + rowBase;
        float* pixelDepth = target.depth + rowBase;
        for (int x = target.x0, k = 0; x < target.x1; ++x, ++k) {
            std::uint32_t* p = ids + std::size_t(k) * S;
            float* d = depth + std::size_t(k) * S;
            pixelIds[x] = p[0];
            pixelDepth[x] = d[0];
            const bool edge = !allSame<S>(p);
            if (edge) edges[n++] = std::uint16_t(localRow + std::size_t(k));
            if (!edge || !keepEdges) clearSamples(target.tile, std::size_t(p - target.tile.triangleId), S);
        }
    }
    return n;
}

}  // namespace

int resolveTileSamples(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
    const int n = resolveTileSamplesSimd(target, edges, keepEdges);
    if (n >= 0) return n;
    return target.samples == 8 ? resolveTileSamplesT<8>(target, edges, keepEdges)
                               : resolveTileSamplesT<4>(target, edges, keepEdges);
}

void clearEdgeSamples(const TileTarget& target, const std::uint16_t* edges, int count) {
    for (int k = 0; k < count; ++k) clearSamples(target.tile, std::size_t(edges[k]) * target.samples, target.samples);
}

void rasterizeTriangle1(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                        int ys, int ye) {
    if (xe - xs <= kSpanWidth) return rasterizeSmall1(target, t, fullId, xs, xe, ys, ye);
    EdgeSteps e = edgeSteps(t, xs, ys);
    for (int y = ys; y < ye; ++y) {
        const float zRow = t.zy * (float(y) + 0.5f) + t.zc;
        const std::size_t rowBase = std::size_t(y) * target.stride;
        int lo = 0, hi = xe - xs - 1;
        for (int i = 0; i < 3; ++i) clipSpan(e.row[i], e.sx[i], lo, hi);
        if (target.overdraw) {
            for (int x = xs + lo; x <= xs + hi; ++x) {
                const std::size_t i = rowBase + std::size_t(x);
                ++target.overdraw[i];
                const float z = t.zx * (float(x) + 0.5f) + zRow;
                if (z < target.depth[i]) {
                    target.depth[i] = z;
                    target.triangleId[i] = fullId;
                }
            }
        } else if (lo <= hi) {
            coverSpan(target.depth + rowBase, target.triangleId + rowBase, xs + lo, xs + hi, t.zx, zRow, fullId);
        }
        for (int i = 0; i < 3; ++i) e.row[i] += e.sy[i];
    }
}

void rasterizeTriangleSamples(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId, int xs, int xe,
                              int ys, int ye) {
    if (target.samples == 8) rasterizeTriangleSamplesT<8>(target, t, fullId, xs, xe, ys, ye);
    else rasterizeTriangleSamplesT<4>(target, t, fullId, xs, xe, ys, ye);
}

void rasterizeTile(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                   std::size_t count, std::uint32_t idBase) {
    if (target.samples > 1) {
        if (rasterizeTileSamplesSimd(target, triangles, list, count, idBase)) return;
        forEachTriangle(target, triangles, list, count, [&](const RasterTriangle& t, std::uint32_t id, int xs, int xe, int ys, int ye) {
            rasterizeTriangleSamples(target, t, idBase | id, xs, xe, ys, ye);
        });
        return;
    }
    if (rasterSimdFits(target)) return rasterizeTileSimd(target, triangles, list, count, idBase);
    forEachTriangle(target, triangles, list, count, [&](const RasterTriangle& t, std::uint32_t id, int xs, int xe, int ys, int ye) {
        rasterizeTriangle1(target, t, idBase | id, xs, xe, ys, ye);
    });
}

}  // namespace texview
