#include "raster.h"

#include <algorithm>
#include <cmath>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace texview {

bool setupRasterTriangle(const glm::i64vec2 p[3], const float z[3], int width, int height, RasterTriangle& t) {
    const std::int64_t area = orientation(p[0], p[1], p[2]);
    if (area <= 0) return false;

    // Pixel centres (x + 0.5) inside the fixed-point bounding box.
    const std::int64_t half = kSubpixelOne / 2;
    const auto lo = [&](std::int64_t v) { return std::int32_t((v - half + kSubpixelOne - 1) >> kSubpixelBits); };
    const auto hi = [&](std::int64_t v) { return std::int32_t((v - half) >> kSubpixelBits); };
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

// Bounding boxes at most this wide test each pixel's edges; wider ones find each row's covered
// span first, so that the pixels outside a long thin triangle cost nothing.
constexpr int kSpanWidth = 8;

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

}  // namespace

void rasterizeTile(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                   std::size_t count, std::uint32_t idBase) {
    constexpr std::int64_t one = kSubpixelOne, half = kSubpixelOne / 2;
    // A tile's triangles lie all over the record array: each record is requested this many
    // triangles before it is read.
    constexpr std::size_t kAhead = 8;
    for (std::size_t k = 0; k < count; ++k) {
        if (k + kAhead < count) {
            const char* next = reinterpret_cast<const char*>(triangles + list[k + kAhead]);
            __builtin_prefetch(next);
            __builtin_prefetch(next + sizeof(RasterTriangle) - 1);
        }
        const std::uint32_t id = list[k];
        const RasterTriangle& t = triangles[id];
        const int xs = std::max(t.minX, target.x0), xe = std::min(t.maxX + 1, target.x1);
        const int ys = std::max(t.minY, target.y0), ye = std::min(t.maxY + 1, target.y1);
        if (xs >= xe || ys >= ye) continue;

        const std::int64_t px = std::int64_t(xs) * one + half, py = std::int64_t(ys) * one + half;
        std::int64_t row0 = std::int64_t(t.a[0]) * px + std::int64_t(t.b[0]) * py + t.c[0];
        std::int64_t row1 = std::int64_t(t.a[1]) * px + std::int64_t(t.b[1]) * py + t.c[1];
        std::int64_t row2 = std::int64_t(t.a[2]) * px + std::int64_t(t.b[2]) * py + t.c[2];
        const std::int64_t sx0 = t.a[0] * one, sx1 = t.a[1] * one, sx2 = t.a[2] * one;
        const std::int64_t sy0 = t.b[0] * one, sy1 = t.b[1] * one, sy2 = t.b[2] * one;
        const bool spans = xe - xs > kSpanWidth;

        for (int y = ys; y < ye; ++y) {
            // Depth straight from the plane at each pixel centre (no running sum), so a pixel's
            // depth does not depend on where its tile or run starts.
            const float zRow = t.zy * (float(y) + 0.5f) + t.zc;
            const std::size_t rowBase = std::size_t(y) * target.stride;
            const auto cover = [&](int x) {
                const std::size_t i = rowBase + std::size_t(x);
                if (target.overdraw) ++target.overdraw[i];
                const float z = t.zx * (float(x) + 0.5f) + zRow;
                if (z < target.depth[i]) {
                    target.depth[i] = z;
                    target.triangleId[i] = idBase | id;
                }
            };
            if (spans) {
                int lo = 0, hi = xe - xs - 1;
                clipSpan(row0, sx0, lo, hi);
                clipSpan(row1, sx1, lo, hi);
                clipSpan(row2, sx2, lo, hi);
                if (target.overdraw)
                    for (int x = xs + lo; x <= xs + hi; ++x) cover(x);
                else if (lo <= hi)
                    coverSpan(target.depth + rowBase, target.triangleId + rowBase, xs + lo, xs + hi, t.zx, zRow, idBase | id);
            } else {
                std::int64_t e0 = row0, e1 = row1, e2 = row2;
                for (int x = xs; x < xe; ++x) {
                    if ((e0 | e1 | e2) >= 0) cover(x);
                    e0 += sx0;
                    e1 += sx1;
                    e2 += sx2;
                }
            }
            row0 += sy0;
            row1 += sy1;
            row2 += sy2;
        }
    }
}

}  // namespace texview
