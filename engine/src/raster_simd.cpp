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
#include <cstring>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DI = hn::ScalableTag<std::int32_t>;
using DF = hn::Rebind<float, DI>;
using DU = hn::Rebind<std::uint32_t, DI>;
using VI = hn::Vec<DI>;

// The edge functions over a triangle's box widened to whole vectors, [xa, xb) x [ys, ye): their
// values at (xa, ys) and their steps a pixel (EdgeSteps). `fits` where every value in the box,
// each widened by [dMin, dMax] (the sample offsets), lies in 32 bits; `empty` where one edge has
// the whole box outside.
struct EdgeBox : EdgeSteps {
    bool fits = true, empty = false;
};
HWY_INLINE EdgeBox edgeBox(const RasterTriangle& t, int xa, int xb, int ys, int ye, const std::int64_t dMin[3],
                           const std::int64_t dMax[3]) {
    constexpr std::int64_t lo32 = std::numeric_limits<std::int32_t>::min(), hi32 = std::numeric_limits<std::int32_t>::max();
    EdgeBox e;
    static_cast<EdgeSteps&>(e) = edgeSteps(t, xa, ys);
    for (int i = 0; i < 3; ++i) {
        const std::int64_t ex = e.sx[i] * (xb - 1 - xa), ey = e.sy[i] * (ye - 1 - ys);
        const std::int64_t lo = e.row[i] + std::min<std::int64_t>(0, ex) + std::min<std::int64_t>(0, ey) + dMin[i];
        const std::int64_t hi = e.row[i] + std::max<std::int64_t>(0, ex) + std::max<std::int64_t>(0, ey) + dMax[i];
        e.fits = e.fits && lo >= lo32 && hi <= hi32;
        e.empty = e.empty || hi < 0;
    }
    return e;
}

// Multisampled boxes of at most this many pixels take one pixel a vector (rasterizeSmallSamples),
// whose set-up is the shortest: the small-triangle path (sphere500's triangles cover 3 pixels on
// average).
#ifndef TEXVIEW_SMALL_AREA_SAMPLES
#define TEXVIEW_SMALL_AREA_SAMPLES 12
#endif
constexpr int kSmallAreaSamples = TEXVIEW_SMALL_AREA_SAMPLES;

// 64-bit to 32 by wrapping (the value is known to fit, or is one of the wrapped lane offsets).
HWY_INLINE std::int32_t wrap32(std::int64_t v) { return std::int32_t(std::uint32_t(std::uint64_t(v))); }

// A box's three edge functions as 32-bit vectors at a row's first vector, E_i(row start) + off_i,
// and their steps a vector to the right (`across`) and a row down. Wrapping sums: exact wherever
// the true value fits, which the box's corner check (EdgeBox::fits) makes sure of.
template <class V>
struct EdgeLanes {
    V row[3], across[3], down[3];
};
template <class DI_, class V>
HWY_INLINE EdgeLanes<V> edgeLanes(DI_ di, const EdgeSteps& e, const V (&off)[3], int pixelsAcross) {
    EdgeLanes<V> l;
    for (int i = 0; i < 3; ++i) {
        l.row[i] = hn::Add(hn::Set(di, wrap32(e.row[i])), off[i]);
        l.across[i] = hn::Set(di, wrap32(e.sx[i] * pixelsAcross));
        l.down[i] = hn::Set(di, wrap32(e.sy[i]));
    }
    return l;
}

// The lanes where all three edge values are >= 0.
template <class V>
HWY_INLINE auto edgesInside(const V (&e)[3]) {
    return hn::Gt(hn::Or(hn::Or(e[0], e[1]), e[2]), hn::Set(hn::DFromV<V>(), -1));
}

// One vector of pixels (or samples) of a row, the lanes `inside` covered: z = zx * (x + xOffset)
// + zRow, a product then a sum, written with the id where it is nearer than what is there.
template <class M, class VF, class VU>
HWY_INLINE void depthTestVector(M inside, VF x, VF xOffset, VF zRow, VF zx, VU id, float* depth, std::uint32_t* ids) {
    const hn::DFromV<VF> df;
    const hn::DFromV<VU> du;
    if (hn::AllFalse(df, hn::RebindMask(df, inside))) return;
    const VF z = hn::Add(hn::Mul(zx, hn::Add(x, xOffset)), zRow);
    const VF old = hn::LoadU(df, depth);
    const auto nearer = hn::And(hn::RebindMask(df, inside), hn::Lt(z, old));
    hn::StoreU(hn::IfThenElse(nearer, z, old), df, depth);
    const VU oldId = hn::LoadU(du, ids);
    hn::StoreU(hn::IfThenElse(hn::RebindMask(du, nearer), id, oldId), du, ids);
}

template <class V>
HWY_INLINE void stepEdges(V (&e)[3], const V (&by)[3]) {
    for (int i = 0; i < 3; ++i) e[i] = hn::Add(e[i], by[i]);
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
    for (TileBoxes b{target, triangles, list, count}; b.next();) {
        const RasterTriangle& t = *b.t;
        const std::uint32_t fullId = idBase | b.id;
        if (b.xe - b.xs <= kSpanWidth) {  // narrow: cheaper one by one than set up in vectors
            rasterizeSmall1(target, t, fullId, b.xs, b.xe, b.ys, b.ye);
            continue;
        }
        const int xa = target.x0 + (b.xs - target.x0) / lanes * lanes;
        const int xb = target.x0 + (b.xe - target.x0 + lanes - 1) / lanes * lanes;  // <= target.x1
        const EdgeBox e = edgeBox(t, xa, xb, b.ys, b.ye, zero, zero);
        if (e.empty) continue;
        if (!e.fits) {
            rasterizeTriangle1(target, t, fullId, b.xs, b.xe, b.ys, b.ye);
            continue;
        }
        const VI step[3] = {hn::Mul(iota, hn::Set(di, wrap32(e.sx[0]))), hn::Mul(iota, hn::Set(di, wrap32(e.sx[1]))),
                                        hn::Mul(iota, hn::Set(di, wrap32(e.sx[2])))};
        EdgeLanes<VI> l = edgeLanes(di, e, step, lanes);
        const auto vzx = hn::Set(df, t.zx);
        const auto vid = hn::Set(du, fullId);
        const auto vxs1 = hn::Set(di, b.xs - 1), vxe = hn::Set(di, b.xe);
        for (int y = b.ys; y < b.ye; ++y) {
            const float zRow = t.zy * (float(y) + 0.5f) + t.zc;
            const auto vzRow = hn::Set(df, zRow);
            const std::size_t rowBase = std::size_t(y) * std::size_t(target.stride);
            float* depth = target.depth + rowBase;
            std::uint32_t* ids = target.triangleId + rowBase;
            VI edge[3] = {l.row[0], l.row[1], l.row[2]};
            for (int x = xa; x < xb; x += lanes) {
                const auto xi = hn::Add(hn::Set(di, x), iota);
                const auto inside = hn::And(edgesInside(edge), hn::And(hn::Gt(xi, vxs1), hn::Lt(xi, vxe)));
                depthTestVector(inside, hn::ConvertTo(df, xi), halfPixel, vzRow, vzx, vid, depth + x, ids + x);
                stepEdges(edge, l.across);
            }
            stepEdges(l.row, l.down);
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
struct SampleLanes {
    static constexpr int kMaxLanes = HWY_MAX_BYTES / 4;
    HWY_ALIGN float sampleX[kMaxLanes], sampleY[kMaxLanes];  // the lane's sample from the pixel's corner
    HWY_ALIGN std::int32_t pixel[kMaxLanes], x[kMaxLanes], y[kMaxLanes];  // its pixel; its offset, fixed point
};

// The lane offsets a_i * X + b_i * Y of edge i from the first pixel's centre, wrapped to 32 bits.
template <class DI_, class V>
HWY_INLINE void laneOffsets(DI_ di, const RasterTriangle& t, V laneX, V laneY, V (&off)[3]) {
    for (int i = 0; i < 3; ++i) off[i] = hn::Add(hn::Mul(hn::Set(di, t.a[i]), laneX), hn::Mul(hn::Set(di, t.b[i]), laneY));
}

// A small multisampled box, a pixel a vector: its S samples in S lanes (128 bits at 4 samples,
// 256 at 8), so the set-up is a few broadcasts and the walk three vector adds a pixel. The same
// tests and depths as the wide kernel below.
template <int S>
HWY_INLINE void rasterizeSmallSamples(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId,
                                      const EdgeSteps& e, const SampleLanes& c, int xs, int xe, int ys, int ye) {
    const hn::FixedTag<std::int32_t, S> di;
    const hn::Rebind<float, decltype(di)> df;
    const hn::Rebind<std::uint32_t, decltype(di)> du;
    hn::Vec<decltype(di)> off[3];
    laneOffsets(di, t, hn::Load(di, c.x), hn::Load(di, c.y), off);
    EdgeLanes<hn::Vec<decltype(di)>> l = edgeLanes(di, e, off, 1);
    const auto sampleX = hn::Load(df, c.sampleX), sampleY = hn::Load(df, c.sampleY);
    const auto vzx = hn::Set(df, t.zx), vzy = hn::Set(df, t.zy), vzc = hn::Set(df, t.zc);
    const auto vid = hn::Set(du, fullId);
    for (int y = ys; y < ye; ++y) {
        const auto zRow = hn::Add(hn::Mul(vzy, hn::Add(hn::Set(df, float(y)), sampleY)), vzc);
        std::size_t at = (std::size_t(y - target.y0) * kTileSize + std::size_t(xs - target.x0)) * S;
        hn::Vec<decltype(di)> edge[3] = {l.row[0], l.row[1], l.row[2]};
        for (int x = xs; x < xe; ++x, at += S) {
            depthTestVector(edgesInside(edge), hn::Set(df, float(x)), sampleX, zRow, vzx, vid, target.tile.depth + at,
                            target.tile.triangleId + at);
            stepEdges(edge, l.across);
        }
        stepEdges(l.row, l.down);
    }
}

// A small multisampled box in whole vectors of P = L / S pixels, each row's first vector starting
// at the box's left pixel (not at the tile's vector grid, which had split a 3-pixel row over two
// vectors as often as not): a row of a box at most P wide is one vector. Lanes past the box's
// right edge are masked, and the depths and ids are read and written through the covered lanes'
// mask only (so a vector may reach past the tile's row, or its buffer's end, untouched). The same
// tests and depths as the wide kernel: a lane's value does not depend on where its vector starts.
template <class VI_, class VF_>
HWY_INLINE void rasterizeSmallRows(const TileTarget& target, const RasterTriangle& t, std::uint32_t fullId,
                                   const EdgeSteps& e, int S, int P, VI_ vLaneX, VI_ vLaneY, VF_ vSampleX,
                                   VF_ vSampleY, VI_ vPixel, int xs, int xe, int ys, int ye) {
    const DI di;
    const DF df;
    const DU du;
    const int lanes = int(hn::Lanes(di));
    VI off[3];
    laneOffsets(di, t, vLaneX, vLaneY, off);
    EdgeLanes<VI> l = edgeLanes(di, e, off, P);
    const auto vzx = hn::Set(df, t.zx), vzy = hn::Set(df, t.zy), vzc = hn::Set(df, t.zc);
    const auto vid = hn::Set(du, fullId);
    const int w = xe - xs;
    for (int y = ys; y < ye; ++y) {
        const auto zRow = hn::Add(hn::Mul(vzy, hn::Add(hn::Set(df, float(y)), vSampleY)), vzc);
        std::size_t at = (std::size_t(y - target.y0) * kTileSize + std::size_t(xs - target.x0)) * std::size_t(S);
        VI edge[3] = {l.row[0], l.row[1], l.row[2]};
        for (int k = 0; k < w; k += P, at += std::size_t(lanes)) {
            const auto inside = hn::And(edgesInside(edge), hn::Lt(vPixel, hn::Set(di, w - k)));
            stepEdges(edge, l.across);
            if (hn::AllFalse(di, inside)) continue;
            const auto x = hn::ConvertTo(df, hn::Add(hn::Set(di, xs + k), vPixel));
            const auto z = hn::Add(hn::Mul(vzx, hn::Add(x, vSampleX)), zRow);
            const auto in = hn::RebindMask(df, inside);
            const auto nearer = hn::And(in, hn::Lt(z, hn::MaskedLoad(in, df, target.tile.depth + at)));
            hn::BlendedStore(z, nearer, df, target.tile.depth + at);
            hn::BlendedStore(vid, hn::RebindMask(du, nearer), du, target.tile.triangleId + at);
        }
        stepEdges(l.row, l.down);
    }
}

template <int S>
bool rasterizeTileSamplesT(const TileTarget& target, const RasterTriangle* triangles, const std::uint32_t* list,
                           std::size_t count, std::uint32_t idBase) {
    const DI di;
    const DF df;
    const DU du;
    const int lanes = int(hn::Lanes(di));
    if (lanes < S || target.overdraw) return false;
    const int P = lanes / S;  // pixels a vector
    const SamplePattern& sp = samplePattern(S);
    SampleLanes c;
    for (int j = 0; j < lanes; ++j) {
        // The lane's sample from the first pixel's centre, in fixed point.
        c.x[j] = (j / S) * kSubpixelOne + sp.x[j % S] * kSampleUnit;
        c.y[j] = sp.y[j % S] * kSampleUnit;
        c.sampleX[j] = 0.5f + float(sp.x[j % S]) / 16.0f;
        c.sampleY[j] = 0.5f + float(sp.y[j % S]) / 16.0f;
        c.pixel[j] = j / S;
    }
    const auto vSampleX = hn::Load(df, c.sampleX), vSampleY = hn::Load(df, c.sampleY);
    const auto vPixel = hn::Load(di, c.pixel);
    const auto vLaneX = hn::Load(di, c.x), vLaneY = hn::Load(di, c.y);
    for (TileBoxes b{target, triangles, list, count}; b.next();) {
        const RasterTriangle& t = *b.t;
        const std::uint32_t fullId = idBase | b.id;
        const bool small = (b.xe - b.xs) * (b.ye - b.ys) <= kSmallAreaSamples;
        const int xa = small ? b.xs : target.x0 + (b.xs - target.x0) / P * P;
        const int xb = small ? b.xe : target.x0 + (b.xe - target.x0 + P - 1) / P * P;
        // The samples reach at most sp.margin from the centre on either axis.
        std::int64_t dMin[3], dMax[3];
        for (int i = 0; i < 3; ++i) {
            dMax[i] = (std::abs(std::int64_t(t.a[i])) + std::abs(std::int64_t(t.b[i]))) * sp.margin;
            dMin[i] = -dMax[i];
        }
        const EdgeBox e = edgeBox(t, xa, xb, b.ys, b.ye, dMin, dMax);
        if (e.empty) continue;
        if (!e.fits) {
            rasterizeTriangleSamples(target, t, fullId, b.xs, b.xe, b.ys, b.ye);
            continue;
        }
        if (small) {
            // Two pixels a vector or more (AVX2 at 4 samples, AVX-512 at 4 and 8), where masked loads
            // and stores leave the masked lanes' memory alone (SSE4's MaskedLoad reads them all).
            if (HWY_TARGET <= HWY_AVX2 && P >= 2)
                rasterizeSmallRows(target, t, fullId, e, S, P, vLaneX, vLaneY, vSampleX, vSampleY, vPixel, b.xs, b.xe,
                                   b.ys, b.ye);
            else if constexpr (S * 4 <= HWY_MAX_BYTES)
                rasterizeSmallSamples<S>(target, t, fullId, e, c, b.xs, b.xe, b.ys, b.ye);
            continue;
        }
        VI off[3];
        laneOffsets(di, t, vLaneX, vLaneY, off);
        EdgeLanes<VI> l = edgeLanes(di, e, off, P);
        const auto vzx = hn::Set(df, t.zx), vzy = hn::Set(df, t.zy), vzc = hn::Set(df, t.zc);
        const auto vid = hn::Set(du, fullId);
        const auto vxs1 = hn::Set(di, b.xs - 1), vxe = hn::Set(di, b.xe);
        for (int y = b.ys; y < b.ye; ++y) {
            const auto zRow = hn::Add(hn::Mul(vzy, hn::Add(hn::Set(df, float(y)), vSampleY)), vzc);
            const std::size_t local = std::size_t(y - target.y0) * kTileSize;
            VI edge[3] = {l.row[0], l.row[1], l.row[2]};
            for (int x = xa; x < xb; x += P) {
                const std::size_t at = (local + std::size_t(x - target.x0)) * S;
                const auto xi = hn::Add(hn::Set(di, x), vPixel);
                const auto inside = hn::And(edgesInside(edge), hn::And(hn::Gt(xi, vxs1), hn::Lt(xi, vxe)));
                depthTestVector(inside, hn::ConvertTo(df, xi), vSampleX, zRow, vzx, vid, target.tile.depth + at,
                                target.tile.triangleId + at);
                stepEdges(edge, l.across);
            }
            stepEdges(l.row, l.down);
        }
    }
    return true;
}

#if HWY_TARGET != HWY_SCALAR  // one lane: the scalar loop
// Sample 0 of L pixels and whether each pixel's S samples hold one id (all lanes set), from the
// tile's S * L values at ids / depth. At 4 samples LoadInterleaved4 puts sample q of every pixel
// in vector q; at 8, lane m of vector q is sample (m % 2) * 4 + q of pixel m / 2, of two loads of
// L / 2 pixels, whose even lanes ConcatEven joins.
template <int S, class VU_, class VF_>
HWY_INLINE void firstSamples(const std::uint32_t* ids, const float* depth, VU_& id0, VF_& z0, VU_& whole) {
    const DU du;
    const DF df;
    const auto quartet = [&](VU_ v0, VU_ v1, VU_ v2, VU_ v3) {
        return hn::VecFromMask(du, hn::And(hn::And(hn::Eq(v0, v1), hn::Eq(v0, v2)), hn::Eq(v0, v3)));
    };
    VU_ a0, a1, a2, a3;
    VF_ d0, d1, d2, d3;
    hn::LoadInterleaved4(du, ids, a0, a1, a2, a3);
    hn::LoadInterleaved4(df, depth, d0, d1, d2, d3);
    if constexpr (S == 4) {
        id0 = a0, z0 = d0, whole = quartet(a0, a1, a2, a3);
    } else {
        const int lanes = int(hn::Lanes(du));
        VU_ b0, b1, b2, b3;
        VF_ e0, e1, e2, e3;
        hn::LoadInterleaved4(du, ids + 4 * lanes, b0, b1, b2, b3);
        hn::LoadInterleaved4(df, depth + 4 * lanes, e0, e1, e2, e3);
        // A pixel's two lanes: each quartet one id, and sample 4's the same as sample 0's.
        const auto pixel = [&](VU_ v0, VU_ v1, VU_ v2, VU_ v3) {
            const VU_ m = hn::And(quartet(v0, v1, v2, v3), hn::VecFromMask(du, hn::Eq(v0, hn::DupEven(v0))));
            return hn::And(m, hn::Shuffle2301(m));
        };
        id0 = hn::ConcatEven(du, b0, a0);
        z0 = hn::ConcatEven(df, e0, d0);
        whole = hn::ConcatEven(du, pixel(b0, b1, b2, b3), pixel(a0, a1, a2, a3));
    }
}

// L pixels a step: sample 0's ids and depths to the frame with one store each, a pixel an edge
// where its samples' ids differ (firstSamples). The samples cleared with plain stores where every
// pixel is whole (or nothing is kept), else through each pixel's mask spread over its S lanes (a
// table lookup a vector). The frame, the edges in their order and the cleared samples of the
// scalar loop (raster.cpp).
template <int S>
HWY_INLINE int resolveInterleavedT(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
    const DU du;
    const DF df;
    const int lanes = int(hn::Lanes(du));
    constexpr int kMaxLanes = HWY_MAX_BYTES / 4;
    HWY_ALIGN std::int32_t spread[S][kMaxLanes];
    for (int q = 0; q < S; ++q)
        for (int m = 0; m < lanes; ++m) spread[q][m] = (q * lanes + m) / S;
    decltype(hn::SetTableIndices(du, spread[0])) pixelOf[S];
    for (int q = 0; q < S; ++q) pixelOf[q] = hn::SetTableIndices(du, spread[q]);
    const auto far = hn::Set(df, std::numeric_limits<float>::infinity());
    const auto none = hn::Set(du, kNoTriangle);
    const int width = target.x1 - target.x0;
    int n = 0;
    for (int y = target.y0; y < target.y1; ++y) {
        const std::size_t localRow = std::size_t(y - target.y0) * kTileSize;
        std::uint32_t* ids = target.tile.triangleId + localRow * S;
        float* depth = target.tile.depth + localRow * S;
        std::uint32_t* pixelIds = target.triangleId + std::size_t(y) * target.stride + target.x0;
        float* pixelDepth = target.depth + std::size_t(y) * target.stride + target.x0;
        // Vectors past the tile's width (a partial tile) read and clear pixels no triangle reached.
        for (int k = 0; k < width; k += lanes, ids += S * lanes, depth += S * lanes) {
            hn::Vec<DU> i0, sameVec;
            hn::Vec<DF> z0;
            firstSamples<S>(ids, depth, i0, z0, sameVec);
            const int m = std::min(lanes, width - k);
            if (m == lanes) {
                hn::StoreU(i0, du, pixelIds + k);
                hn::StoreU(z0, df, pixelDepth + k);
            } else {
                hn::BlendedStore(i0, hn::FirstN(du, std::size_t(m)), du, pixelIds + k);
                hn::BlendedStore(z0, hn::FirstN(df, std::size_t(m)), df, pixelDepth + k);
            }
            const auto same = hn::MaskFromVec(sameVec);
            const bool whole = hn::AllTrue(du, same);
            if (whole || !keepEdges) {
                for (int q = 0; q < S; ++q) {
                    hn::StoreU(none, du, ids + q * lanes);
                    hn::StoreU(far, df, depth + q * lanes);
                }
            } else {
                for (int q = 0; q < S; ++q) {
                    const auto clear = hn::MaskFromVec(hn::TableLookupLanes(sameVec, pixelOf[q]));
                    hn::BlendedStore(none, clear, du, ids + q * lanes);
                    hn::BlendedStore(far, hn::RebindMask(df, clear), df, depth + q * lanes);
                }
            }
            if (whole) continue;
            std::uint8_t bytes[8] = {};
            hn::StoreMaskBits(du, hn::Not(same), bytes);
            std::uint64_t bits;
            std::memcpy(&bits, bytes, sizeof bits);
            bits &= m == 64 ? ~0ull : (1ull << m) - 1;
            for (; bits != 0; bits &= bits - 1)
                edges[n++] = std::uint16_t(localRow + std::size_t(k + __builtin_ctzll(bits)));
        }
    }
    return n;
}

#endif  // HWY_TARGET != HWY_SCALAR

// The resolve (resolveTileSamples in raster.cpp) in vectors: -1 where a vector holds fewer lanes
// than samples (SSE4 at 8), for the scalar loop. Returns the edge count.
template <int S>
int resolveTileSamplesT(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
#if HWY_TARGET == HWY_SCALAR
    (void)target, (void)edges, (void)keepEdges;
    return -1;
#else
    if (int(hn::Lanes(DU())) < S) return -1;
    return resolveInterleavedT<S>(target, edges, keepEdges);
#endif
}

int resolveTileSamplesT4(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
    return resolveTileSamplesT<4>(target, edges, keepEdges);
}
int resolveTileSamplesT8(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
    return resolveTileSamplesT<8>(target, edges, keepEdges);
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
HWY_EXPORT(resolveTileSamplesT4);
HWY_EXPORT(resolveTileSamplesT8);

int resolveTileSamplesSimd(const TileTarget& target, std::uint16_t* edges, bool keepEdges) {
    if (target.samples == 4) return HWY_DYNAMIC_DISPATCH(resolveTileSamplesT4)(target, edges, keepEdges);
    if (target.samples == 8) return HWY_DYNAMIC_DISPATCH(resolveTileSamplesT8)(target, edges, keepEdges);
    return -1;
}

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
