// The one-sample rasterizer in vectors (raster_simd.h). For each triangle of the tile's list, the
// box of pixels it may cover, clipped to the tile and widened to whole vectors from the tile's
// left edge, is walked a row at a time: E_i = E_i(row start) + a_i * 256 * lane in 32 bits, a
// pixel covered where (E0 | E1 | E2) >= 0, the depth z = zx * (x + 0.5) + zRow (a product, then
// a sum: this file is built without FMA contraction), kept where z < depth. Edge values are
// linear, so they reach their extremes at the box's corners; where those fit in 32 bits every
// value in the box does, and the test is the scalar one's exactly.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "raster.h"
#include "raster_simd.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DI = hn::ScalableTag<std::int32_t>;
using DF = hn::Rebind<float, DI>;
using DU = hn::Rebind<std::uint32_t, DI>;

// The edge functions over a triangle's box widened to whole vectors, [xa, xb) x [ys, ye): their
// values at (xa, ys) and their steps a pixel. `fits` where every value in the box, each widened
// by [dMin, dMax] (the sample offsets), lies in 32 bits; `empty` where one edge has the whole box
// outside.
struct EdgeBox {
    std::int64_t row[3], sx[3], sy[3];
    bool fits = true, empty = false;
};
HWY_INLINE EdgeBox edgeBox(const RasterTriangle& t, int xa, int xb, int ys, int ye, const std::int64_t dMin[3],
                           const std::int64_t dMax[3]) {
    constexpr std::int64_t one = kSubpixelOne, half = kSubpixelOne / 2;
    constexpr std::int64_t lo32 = std::numeric_limits<std::int32_t>::min(), hi32 = std::numeric_limits<std::int32_t>::max();
    const std::int64_t px = std::int64_t(xa) * one + half, py = std::int64_t(ys) * one + half;
    EdgeBox e;
    for (int i = 0; i < 3; ++i) {
        e.row[i] = std::int64_t(t.a[i]) * px + std::int64_t(t.b[i]) * py + t.c[i];
        e.sx[i] = std::int64_t(t.a[i]) * one;
        e.sy[i] = std::int64_t(t.b[i]) * one;
        const std::int64_t ex = e.sx[i] * (xb - 1 - xa), ey = e.sy[i] * (ye - 1 - ys);
        const std::int64_t lo = e.row[i] + std::min<std::int64_t>(0, ex) + std::min<std::int64_t>(0, ey) + dMin[i];
        const std::int64_t hi = e.row[i] + std::max<std::int64_t>(0, ex) + std::max<std::int64_t>(0, ey) + dMax[i];
        e.fits = e.fits && lo >= lo32 && hi <= hi32;
        e.empty = e.empty || hi < 0;
    }
    return e;
}

// Multisampled boxes of at most this many pixels go to the scalar kernel, whose set-up is
// shorter: the small-triangle path (sphere500's triangles cover 3 pixels on average).
#ifndef TEXVIEW_SCALAR_AREA_SAMPLES
#define TEXVIEW_SCALAR_AREA_SAMPLES 12
#endif
constexpr int kScalarAreaSamples = TEXVIEW_SCALAR_AREA_SAMPLES;

// 64-bit to 32 by wrapping (the value is known to fit, or is one of the wrapped lane offsets).
HWY_INLINE std::int32_t wrap32(std::int64_t v) { return std::int32_t(std::uint32_t(std::uint64_t(v))); }

// One vector of pixels (or samples) of a row: lane edge values E_i = E_i(row, dx) + off_i, covered
// where all three are >= 0 and the lane's pixel xi lies in [xs1 + 1, xe); z = zx * (xi + xOffset)
// + zRow, a product then a sum, written with the id where it is nearer than what is there.
template <class VI, class VF, class VU>
HWY_INLINE void depthTestVector(const EdgeBox& e, std::int64_t dx, const VI (&off)[3], VI xi, VI xs1, VI xe, VF xOffset,
                                VF zRow, VF zx, VU id, float* depth, std::uint32_t* ids) {
    const hn::DFromV<VI> di;
    const hn::DFromV<VF> df;
    const hn::DFromV<VU> du;
    const VI e0 = hn::Add(hn::Set(di, wrap32(e.row[0] + e.sx[0] * dx)), off[0]);
    const VI e1 = hn::Add(hn::Set(di, wrap32(e.row[1] + e.sx[1] * dx)), off[1]);
    const VI e2 = hn::Add(hn::Set(di, wrap32(e.row[2] + e.sx[2] * dx)), off[2]);
    const auto inside = hn::And(hn::Gt(hn::Or(hn::Or(e0, e1), e2), hn::Set(di, -1)), hn::And(hn::Gt(xi, xs1), hn::Lt(xi, xe)));
    if (hn::AllFalse(di, inside)) return;
    const VF z = hn::Add(hn::Mul(zx, hn::Add(hn::ConvertTo(df, xi), xOffset)), zRow);
    const VF old = hn::LoadU(df, depth);
    const auto nearer = hn::And(hn::RebindMask(df, inside), hn::Lt(z, old));
    hn::StoreU(hn::IfThenElse(nearer, z, old), df, depth);
    const VU oldId = hn::LoadU(du, ids);
    hn::StoreU(hn::IfThenElse(hn::RebindMask(du, nearer), id, oldId), du, ids);
}

void rasterizeTileT(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                    std::size_t count, std::uint32_t idBase) {
    const DI di;
    const DF df;
    const DU du;
    const int lanes = int(hn::Lanes(di));
    const auto iota = hn::Iota(di, 0);
    const auto halfPixel = hn::Set(df, 0.5f);
    const std::int64_t zero[3] = {0, 0, 0};
    for (std::size_t k = 0; k < count; ++k) {
        prefetchAhead(triangles, list, k, count);
        const std::uint32_t id = list[k];
        const RasterTriangle& t = triangles[id];
        int xs, xe, ys, ye;
        if (!boxInTile(target, t, xs, xe, ys, ye)) continue;
        if (xe - xs <= kSpanWidth) {  // narrow: cheaper one by one than set up in vectors
            rasterizeSmall1(target, t, idBase | id, xs, xe, ys, ye);
            continue;
        }
        const int xa = target.x0 + (xs - target.x0) / lanes * lanes;
        const int xb = target.x0 + (xe - target.x0 + lanes - 1) / lanes * lanes;  // <= target.x1
        EdgeBox e = edgeBox(t, xa, xb, ys, ye, zero, zero);
        if (e.empty) continue;
        const std::uint32_t fullId = idBase | id;
        if (!e.fits) {
            rasterizeTriangle1(target, t, fullId, xs, xe, ys, ye);
            continue;
        }
        const decltype(iota) step[3] = {hn::Mul(iota, hn::Set(di, wrap32(e.sx[0]))), hn::Mul(iota, hn::Set(di, wrap32(e.sx[1]))),
                                        hn::Mul(iota, hn::Set(di, wrap32(e.sx[2])))};
        const auto vzx = hn::Set(df, t.zx);
        const auto vid = hn::Set(du, fullId);
        const auto vxs1 = hn::Set(di, xs - 1), vxe = hn::Set(di, xe);
        for (int y = ys; y < ye; ++y) {
            const float zRow = t.zy * (float(y) + 0.5f) + t.zc;
            const auto vzRow = hn::Set(df, zRow);
            const std::size_t rowBase = std::size_t(y) * std::size_t(target.stride);
            float* depth = target.depth + rowBase;
            std::uint32_t* ids = target.triangleId + rowBase;
            for (int x = xa; x < xb; x += lanes)
                depthTestVector(e, x - xa, step, hn::Add(hn::Set(di, x), iota), vxs1, vxe, halfPixel, vzRow, vzx, vid,
                                depth + x, ids + x);
            for (int i = 0; i < 3; ++i) e.row[i] += e.sy[i];
        }
    }
}


// Multisampled: lane j holds sample j % S of pixel j / S, so a vector is L / S consecutive pixels
// of the tile's sample buffers (which are kTileSize pixels wide whatever the tile, so the vectors,
// aligned from the tile's left edge, stay in this thread's buffers). Edge i at a lane is
// E_i(first pixel's centre) + a_i * X_j + b_i * Y_j, (X_j, Y_j) the lane's sample from that
// centre; the offsets are 32-bit wrapping products and sums, which are exact wherever the true
// value fits, and the box's corner check, widened by (|a_i| + |b_i|) * margin (no sample lies
// farther), makes sure of that.
template <int S>
bool rasterizeTileSamplesT(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                           std::size_t count, std::uint32_t idBase) {
    const DI di;
    const DF df;
    const DU du;
    const int lanes = int(hn::Lanes(di));
    if (lanes < S || target.overdraw) return false;
    constexpr int kMaxLanes = HWY_MAX_BYTES / 4;
    const int P = lanes / S;  // pixels a vector
    const SamplePattern& sp = samplePattern(S);
    HWY_ALIGN float laneSampleX[kMaxLanes], laneSampleY[kMaxLanes];
    HWY_ALIGN std::int32_t lanePixel[kMaxLanes], laneX[kMaxLanes], laneY[kMaxLanes];
    for (int j = 0; j < lanes; ++j) {
        // The lane's sample from the first pixel's centre, in fixed point.
        laneX[j] = (j / S) * kSubpixelOne + sp.x[j % S] * kSampleUnit;
        laneY[j] = sp.y[j % S] * kSampleUnit;
        laneSampleX[j] = 0.5f + float(sp.x[j % S]) / 16.0f;
        laneSampleY[j] = 0.5f + float(sp.y[j % S]) / 16.0f;
        lanePixel[j] = j / S;
    }
    const auto vSampleX = hn::Load(df, laneSampleX), vSampleY = hn::Load(df, laneSampleY);
    const auto vPixel = hn::Load(di, lanePixel);
    const auto vLaneX = hn::Load(di, laneX), vLaneY = hn::Load(di, laneY);
    for (std::size_t k = 0; k < count; ++k) {
        prefetchAhead(triangles, list, k, count);
        const std::uint32_t id = list[k];
        const RasterTriangle& t = triangles[id];
        int xs, xe, ys, ye;
        if (!boxInTile(target, t, xs, xe, ys, ye)) continue;
        if ((xe - xs) * (ye - ys) <= kScalarAreaSamples) {
            rasterizeTriangleSamples(target, t, idBase | id, xs, xe, ys, ye);
            continue;
        }
        const int xa = target.x0 + (xs - target.x0) / P * P;
        const int xb = target.x0 + (xe - target.x0 + P - 1) / P * P;
        // The samples reach at most sp.margin from the centre on either axis.
        std::int64_t dMin[3], dMax[3];
        for (int i = 0; i < 3; ++i) {
            dMax[i] = (std::abs(std::int64_t(t.a[i])) + std::abs(std::int64_t(t.b[i]))) * sp.margin;
            dMin[i] = -dMax[i];
        }
        EdgeBox e = edgeBox(t, xa, xb, ys, ye, dMin, dMax);
        if (e.empty) continue;
        if (!e.fits) {
            rasterizeTriangleSamples(target, t, idBase | id, xs, xe, ys, ye);
            continue;
        }
        // Lane offsets a_i * X + b_i * Y from the first pixel's centre, wrapped to 32 bits.
        const decltype(vPixel) off[3] = {
            hn::Add(hn::Mul(hn::Set(di, t.a[0]), vLaneX), hn::Mul(hn::Set(di, t.b[0]), vLaneY)),
            hn::Add(hn::Mul(hn::Set(di, t.a[1]), vLaneX), hn::Mul(hn::Set(di, t.b[1]), vLaneY)),
            hn::Add(hn::Mul(hn::Set(di, t.a[2]), vLaneX), hn::Mul(hn::Set(di, t.b[2]), vLaneY))};
        const auto vzx = hn::Set(df, t.zx), vzy = hn::Set(df, t.zy), vzc = hn::Set(df, t.zc);
        const auto vid = hn::Set(du, idBase | id);
        const auto vxs1 = hn::Set(di, xs - 1), vxe = hn::Set(di, xe);
        for (int y = ys; y < ye; ++y) {
            const auto zRow = hn::Add(hn::Mul(vzy, hn::Add(hn::Set(df, float(y)), vSampleY)), vzc);
            const std::size_t local = std::size_t(y - target.y0) * kTileSize;
            for (int x = xa; x < xb; x += P) {
                const std::size_t at = (local + std::size_t(x - target.x0)) * S;
                depthTestVector(e, x - xa, off, hn::Add(hn::Set(di, x), vPixel), vxs1, vxe, vSampleX, zRow, vzx, vid,
                                target.tile.depth + at, target.tile.triangleId + at);
            }
            for (int i = 0; i < 3; ++i) e.row[i] += e.sy[i];
        }
    }
    return true;
}

bool rasterizeTileSamplesT4(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                            std::size_t count, std::uint32_t idBase) {
    return rasterizeTileSamplesT<4>(target, triangles, list, count, idBase);
}
bool rasterizeTileSamplesT8(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                            std::size_t count, std::uint32_t idBase) {
    return rasterizeTileSamplesT<8>(target, triangles, list, count, idBase);
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texview {

HWY_EXPORT(rasterizeTileT);
HWY_EXPORT(rasterizeTileSamplesT4);
HWY_EXPORT(rasterizeTileSamplesT8);

bool rasterizeTileSamplesSimd(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                              std::size_t count, std::uint32_t idBase) {
    if (target.samples == 4) return HWY_DYNAMIC_DISPATCH(rasterizeTileSamplesT4)(target, triangles, list, count, idBase);
    if (target.samples == 8) return HWY_DYNAMIC_DISPATCH(rasterizeTileSamplesT8)(target, triangles, list, count, idBase);
    return false;
}

void rasterizeTileSimd(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                       std::size_t count, std::uint32_t idBase) {
    HWY_DYNAMIC_DISPATCH(rasterizeTileT)(target, triangles, list, count, idBase);
}

}  // namespace texview
#endif  // HWY_ONCE
