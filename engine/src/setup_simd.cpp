// Triangle setup in vectors (setup_simd.h): one triangle per lane, the steps of
// Batch::emitTriangle and setupRasterTriangle (setup.cpp, raster.cpp) in their order.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "setup_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "raster.h"
#include "setup_simd.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;         // as many floats as doubles
using DI = hn::Rebind<std::int32_t, DD>;
using DU = hn::Rebind<std::uint32_t, DD>;
using DL = hn::Rebind<std::int64_t, DD>;
using VD = hn::Vec<DD>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using VL = hn::Vec<DL>;

constexpr int kMaxLanes = 8;  // AVX-512 doubles
static_assert(kMaxLanes == kSetupPad, "the queue is padded for the widest target");

// The chunks the records are written in, each a run of fields without gaps.
static_assert(offsetof(RasterTriangle, minX) == 24 && offsetof(RasterTriangle, a) == 40 &&
              offsetof(RasterTriangle, b) == 52 && offsetof(RasterTriangle, zx) == 64 &&
              offsetof(RasterTriangle, zc) == 72, "RasterTriangle: c, then the 32-bit fields in one run");
static_assert(offsetof(Triangle, invW) == 16 && offsetof(Triangle, y0) == 32 && offsetof(Triangle, l2y) == 48 &&
              offsetof(Triangle, qy) == 56, "Triangle: 15 fields in one run");
static_assert(sizeof(TriangleTexcoords) == 40, "TriangleTexcoords: 10 floats");

// Barycentric gradients from the unsnapped positions, in double, and d(1/w)/dx and /dy; det is
// twice the signed area (0: a degenerate triangle, not drawn).
struct BarycentricGradients {
    VF l1x, l1y, l2x, l2y, qx, qy;
    VD det;
};
HWY_INLINE BarycentricGradients barycentricGradients(const VF x[3], const VF y[3], const VF w[3]) {
    const DD dd;
    const DF df;
    const VD sx0 = hn::PromoteTo(dd, x[0]), sy0 = hn::PromoteTo(dd, y[0]);
    const VD d1x = hn::Sub(hn::PromoteTo(dd, x[1]), sx0), d1y = hn::Sub(hn::PromoteTo(dd, y[1]), sy0);
    const VD d2x = hn::Sub(hn::PromoteTo(dd, x[2]), sx0), d2y = hn::Sub(hn::PromoteTo(dd, y[2]), sy0);
    BarycentricGradients g;
    g.det = hn::Sub(hn::Mul(d1x, d2y), hn::Mul(d2x, d1y));
    const VD invDet = hn::Div(hn::Set(dd, 1.0), g.det);
    g.l1x = hn::DemoteTo(df, hn::Mul(d2y, invDet)), g.l1y = hn::DemoteTo(df, hn::Mul(hn::Neg(d2x), invDet));
    g.l2x = hn::DemoteTo(df, hn::Mul(hn::Neg(d1y), invDet)), g.l2y = hn::DemoteTo(df, hn::Mul(d1x, invDet));
    const VF iw0 = w[0], diw1 = hn::Sub(w[1], iw0), diw2 = hn::Sub(w[2], iw0);
    g.qx = hn::Add(hn::Mul(g.l1x, diw1), hn::Mul(g.l2x, diw2));
    g.qy = hn::Add(hn::Mul(g.l1y, diw1), hn::Mul(g.l2y, diw2));
    return g;
}

// The depth plane through the snapped vertices (fixed point, in fx and fy), in pixel units, in
// double: z = zx * x + zy * y + zc.
struct DepthPlane {
    VF zx, zy, zc;
};
HWY_INLINE DepthPlane depthPlane(const VD fx[3], const VD fy[3], const VF z[3]) {
    const DD dd;
    const DF df;
    // Dividing by a power of two is exact, so multiplying by its reciprocal gives the same bits
    // as the scalar setup's division (and costs a multiply, not a division, per coordinate).
    const VD invSub = hn::Set(dd, 1.0 / double(kSubpixelOne));
    const VD x0 = hn::Mul(fx[0], invSub), y0 = hn::Mul(fy[0], invSub);
    const VD x1 = hn::Sub(hn::Mul(fx[1], invSub), x0), y1 = hn::Sub(hn::Mul(fy[1], invSub), y0);
    const VD x2 = hn::Sub(hn::Mul(fx[2], invSub), x0), y2 = hn::Sub(hn::Mul(fy[2], invSub), y0);
    const VD det = hn::Sub(hn::Mul(x1, y2), hn::Mul(x2, y1));
    const VD z0 = hn::PromoteTo(dd, z[0]);
    const VD dz1 = hn::Sub(hn::PromoteTo(dd, z[1]), z0), dz2 = hn::Sub(hn::PromoteTo(dd, z[2]), z0);
    const VD zx = hn::Div(hn::Sub(hn::Mul(dz1, y2), hn::Mul(dz2, y1)), det);
    const VD zy = hn::Div(hn::Sub(hn::Mul(dz2, x1), hn::Mul(dz1, x2)), det);
    return {hn::DemoteTo(df, zx), hn::DemoteTo(df, zy), hn::DemoteTo(df, hn::Sub(hn::Sub(z0, hn::Mul(zx, x0)), hn::Mul(zy, y0)))};
}

// A vector of triangles' records, lane-major: chunk n of lane j at chunkN + j * (the chunk's
// lanes), as StoreInterleaved writes them; keep[j] is 1 for a lane that is drawn.
struct LaneRecords {
    HWY_ALIGN std::int64_t rc[3 * kMaxLanes];
    HWY_ALIGN std::int32_t r0[4 * kMaxLanes], r1[4 * kMaxLanes], r2[4 * kMaxLanes], rz[kMaxLanes];
    HWY_ALIGN std::int32_t t0[4 * kMaxLanes], t1[4 * kMaxLanes], t2[4 * kMaxLanes], t3[3 * kMaxLanes];
    HWY_ALIGN std::int32_t c0[4 * kMaxLanes], c1[4 * kMaxLanes], c2[2 * kMaxLanes];
    HWY_ALIGN std::int32_t keep[kMaxLanes];
};

// The kept lanes among queue entries k..k+last-1: their records copied into out at `kept` on, a
// few 16-byte copies each, and their queue index. Returns the new count of kept triangles.
HWY_INLINE int copyKeptLanes(const LaneRecords& rec, int k, int last, const SetupOutput& out, int kept) {
    for (int j = 0; j < last; ++j) {
        if (!rec.keep[j]) continue;
        char* rt = reinterpret_cast<char*>(out.raster + kept);
        std::memcpy(rt + offsetof(RasterTriangle, c), rec.rc + 3 * j, 24);
        std::memcpy(rt + offsetof(RasterTriangle, minX), rec.r0 + 4 * j, 16);
        std::memcpy(rt + offsetof(RasterTriangle, a), rec.r1 + 4 * j, 16);
        std::memcpy(rt + offsetof(RasterTriangle, b) + 4, rec.r2 + 4 * j, 16);
        std::memcpy(rt + offsetof(RasterTriangle, zc), rec.rz + j, 4);
        char* t = reinterpret_cast<char*>(out.triangles + kept);
        std::memcpy(t + offsetof(Triangle, v), rec.t0 + 4 * j, 16);
        std::memcpy(t + offsetof(Triangle, invW), rec.t1 + 4 * j, 16);
        std::memcpy(t + offsetof(Triangle, y0), rec.t2 + 4 * j, 16);
        std::memcpy(t + offsetof(Triangle, l2y), rec.t3 + 3 * j, 12);
        if (out.texcoords) {
            char* c = reinterpret_cast<char*>(out.texcoords + kept);
            std::memcpy(c, rec.c0 + 4 * j, 16);
            std::memcpy(c + 16, rec.c1 + 4 * j, 16);
            std::memcpy(c + 32, rec.c2 + 2 * j, 8);
        }
        out.queued[kept++] = std::uint8_t(k + j);
    }
    return kept;
}

// A vector of triangles at a time: the lanes' vertices loaded, wound counter-clockwise, the pixel
// bounds, the edge functions, the depth plane (depthPlane), the barycentric gradients
// (barycentricGradients), the records stored lane-major and the kept lanes copied out
// (copyKeptLanes). The first four steps stay written out here: they rewrite a dozen arrays of
// vectors in place (the swap) or read most of them, and the edge functions moved into an
// HWY_INLINE step cost 0.3 % more instructions (setupTrianglesT on sphere500, 640x360, one
// thread, AVX2 under callgrind: 290.65 M -> 291.52 M), where the three steps that are out
// cost nothing (292.55 M before them, 290.65 M after; 2026-12-19).
int setupTrianglesT(const ScreenVertex* screen, const SetupQueue& q, int width, int height, std::int32_t margin,
                    const SetupOutput& out) {
    const DD dd;
    const DF df;
    const DI di;
    const DU du;
    const DL dl;
    const int lanes = int(hn::Lanes(dd));
    const VF sub = hn::Set(df, float(kSubpixelOne));
    const VI zeroI = hn::Zero(di);
    const VD zeroD = hn::Zero(dd);
    int kept = 0;
    for (int k = 0; k < q.count; k += lanes) {
        // The lanes' vertices: each 16-byte screen vertex copied whole, then deinterleaved.
        HWY_ALIGN float sv4[3][4 * kMaxLanes];
        VI g[3];
        VF x[3], y[3], z[3], w[3], u[3], v[3];
        VI px[3], py[3];
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < lanes; ++j) std::memcpy(sv4[i] + 4 * j, &screen[q.g[i][k + j]], sizeof(ScreenVertex));
            hn::LoadInterleaved4(df, sv4[i], x[i], y[i], z[i], w[i]);
            g[i] = hn::BitCast(di, hn::LoadU(du, q.g[i] + k));
            // Texture coordinates only for a draw that reads them (the queue holds none otherwise).
            u[i] = out.texcoords ? hn::LoadU(df, q.u[i] + k) : hn::Zero(df);
            v[i] = out.texcoords ? hn::LoadU(df, q.v[i] + k) : hn::Zero(df);
            // toFixed: lrintf(x * 256), round to nearest even.
            px[i] = hn::NearestInt(hn::Mul(x[i], sub));
            py[i] = hn::NearestInt(hn::Mul(y[i], sub));
        }
        // orientation(p0, p1, p2) in double: the products of 25-bit differences are exact.
        const auto toD = [&](VI a) HWY_ATTR { return hn::PromoteTo(dd, a); };
        VD fx[3], fy[3];
        for (int i = 0; i < 3; ++i) fx[i] = toD(px[i]), fy[i] = toD(py[i]);
        const VD area = hn::Sub(hn::Mul(hn::Sub(fx[1], fx[0]), hn::Sub(fy[2], fy[0])),
                                hn::Mul(hn::Sub(fy[1], fy[0]), hn::Sub(fx[2], fx[0])));
        // A mask of double lanes as a mask of int32 / float lanes (Highway rebinds masks only
        // between lanes of one size).
        const auto maskI = [&](auto m) HWY_ATTR { return hn::Ne(hn::DemoteTo(di, hn::IfThenElseZero(m, hn::Set(dd, 1.0))), zeroI); };
        const auto swapD = hn::Lt(area, zeroD);
        const auto swapI = maskI(swapD);
        const auto swapF = hn::RebindMask(df, swapI);
        const auto swap = [](auto m, auto& a, auto& b) HWY_ATTR {
            const auto t = hn::IfThenElse(m, b, a);
            b = hn::IfThenElse(m, a, b);
            a = t;
        };
        swap(swapF, x[1], x[2]), swap(swapF, y[1], y[2]), swap(swapF, z[1], z[2]), swap(swapF, w[1], w[2]);
        swap(swapF, u[1], u[2]), swap(swapF, v[1], v[2]);
        swap(swapI, px[1], px[2]), swap(swapI, py[1], py[2]), swap(swapI, g[1], g[2]);
        swap(swapD, fx[1], fx[2]), swap(swapD, fy[1], fy[2]);
        auto valid = maskI(hn::Ne(area, zeroD));

        // setupRasterTriangle: the pixel centres (or samples within `margin` of them) inside the
        // bounding box, clamped to the viewport.
        const VI loHalf = hn::Set(di, kSubpixelOne / 2 + margin), hiHalf = hn::Set(di, kSubpixelOne / 2 - margin);
        const VI roundUp = hn::Set(di, kSubpixelOne - 1);
        const auto lo = [&](VI a) HWY_ATTR { return hn::ShiftRight<kSubpixelBits>(hn::Add(hn::Sub(a, loHalf), roundUp)); };
        const auto hi = [&](VI a) HWY_ATTR { return hn::ShiftRight<kSubpixelBits>(hn::Sub(a, hiHalf)); };
        const VI minX = hn::Max(zeroI, lo(hn::Min(hn::Min(px[0], px[1]), px[2])));
        const VI minY = hn::Max(zeroI, lo(hn::Min(hn::Min(py[0], py[1]), py[2])));
        const VI maxX = hn::Min(hn::Set(di, width - 1), hi(hn::Max(hn::Max(px[0], px[1]), px[2])));
        const VI maxY = hn::Min(hn::Set(di, height - 1), hi(hn::Max(hn::Max(py[0], py[1]), py[2])));
        valid = hn::And(valid, hn::And(hn::Not(hn::Gt(minX, maxX)), hn::Not(hn::Gt(minY, maxY))));

        // Edge i, opposite vertex i: a = -dy, b = dx, c = dy * a.x - dx * a.y, less 1 unless the
        // edge is top or left.
        VI ea[3], eb[3];
        VL ec[3];
        for (int i = 0; i < 3; ++i) {
            const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
            const VI dx = hn::Sub(px[i2], px[i1]), dy = hn::Sub(py[i2], py[i1]);
            ea[i] = hn::Neg(dy);
            eb[i] = dx;
            const VD c = hn::Sub(hn::Mul(toD(dy), fx[i1]), hn::Mul(toD(dx), fy[i1]));
            const auto topLeft = hn::Or(hn::And(hn::Eq(dy, zeroI), hn::Gt(dx, zeroI)), hn::Lt(dy, zeroI));
            const VD bias = hn::PromoteTo(dd, hn::IfThenZeroElse(topLeft, hn::Set(di, 1)));
            ec[i] = hn::ConvertTo(dl, hn::Sub(c, bias));  // an integer, exact
        }

        const DepthPlane depth = depthPlane(fx, fy, z);
        const VF zxF = depth.zx, zyF = depth.zy, zcF = depth.zc;

        const BarycentricGradients grad = barycentricGradients(x, y, w);
        valid = hn::And(valid, maskI(hn::Ne(grad.det, zeroD)));
        const VF l1x = grad.l1x, l1y = grad.l1y, l2x = grad.l2x, l2y = grad.l2y, qx = grad.qx, qy = grad.qy;
        const VF iw0 = w[0], diw1 = hn::Sub(w[1], iw0), diw2 = hn::Sub(w[2], iw0);
        // The records (LaneRecords).
        const auto bits = [&](VF a) HWY_ATTR { return hn::BitCast(di, a); };
        LaneRecords rec;
        hn::StoreInterleaved3(ec[0], ec[1], ec[2], dl, rec.rc);
        hn::StoreInterleaved4(minX, minY, maxX, maxY, di, rec.r0);
        hn::StoreInterleaved4(ea[0], ea[1], ea[2], eb[0], di, rec.r1);
        hn::StoreInterleaved4(eb[1], eb[2], bits(zxF), bits(zyF), di, rec.r2);
        hn::StoreU(bits(zcF), di, rec.rz);
        hn::StoreInterleaved4(g[0], g[1], g[2], hn::BitCast(di, hn::LoadU(du, q.state + k)), di, rec.t0);
        hn::StoreInterleaved4(bits(w[0]), bits(w[1]), bits(w[2]), bits(x[0]), di, rec.t1);
        hn::StoreInterleaved4(bits(y[0]), bits(l1x), bits(l1y), bits(l2x), di, rec.t2);
        hn::StoreInterleaved3(bits(l2y), bits(qx), bits(qy), di, rec.t3);
        if (out.texcoords) {
            const VF iw1 = hn::Add(iw0, diw1), iw2 = hn::Add(iw0, diw2);
            const VF tc[2][3] = {{u[0], u[1], u[2]}, {v[0], v[1], v[2]}};
            VF uvdx[2], uvdy[2];
            for (int c = 0; c < 2; ++c) {
                const VF e1 = hn::Sub(hn::Mul(tc[c][1], iw1), hn::Mul(tc[c][0], iw0));
                const VF e2 = hn::Sub(hn::Mul(tc[c][2], iw2), hn::Mul(tc[c][0], iw0));
                uvdx[c] = hn::Add(hn::Mul(e1, l1x), hn::Mul(e2, l2x));
                uvdy[c] = hn::Add(hn::Mul(e1, l1y), hn::Mul(e2, l2y));
            }
            hn::StoreInterleaved4(bits(u[0]), bits(v[0]), bits(u[1]), bits(v[1]), di, rec.c0);
            hn::StoreInterleaved4(bits(u[2]), bits(v[2]), bits(uvdx[0]), bits(uvdx[1]), di, rec.c1);
            hn::StoreInterleaved2(bits(uvdy[0]), bits(uvdy[1]), di, rec.c2);
        }
        hn::StoreU(hn::IfThenElseZero(valid, hn::Set(di, 1)), di, rec.keep);
        kept = copyKeptLanes(rec, k, std::min(lanes, q.count - k), out, kept);
    }
    return kept;
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texview {

HWY_EXPORT(setupTrianglesT);

int setupTrianglesSimd(const ScreenVertex* screen, const SetupQueue& q, int width, int height, std::int32_t margin,
                       const SetupOutput& out) {
    return HWY_DYNAMIC_DISPATCH(setupTrianglesT)(screen, q, width, height, margin, out);
}

}  // namespace texview
#endif  // HWY_ONCE
