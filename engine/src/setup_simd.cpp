// Triangle setup in vectors (setup_simd.h): one triangle per lane, the steps of
// Batch::emitTriangle and setupRasterTriangle (setup.cpp, raster.cpp) in their order.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "setup_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "raster.h"
#include "setup_simd.h"

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;         // as many floats as doubles
using DI = hn::Rebind<std::int32_t, DD>;
using VD = hn::Vec<DD>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;

constexpr int kMaxLanes = 8;  // AVX-512 doubles

void setupTrianglesT(const ScreenVertex* screen, const SetupQueue& q, int width, int height, SetupResults& r) {
    const DD dd;
    const DF df;
    const DI di;
    const int lanes = int(hn::Lanes(dd));
    const VF sub = hn::Set(df, float(kSubpixelOne));
    const VD subD = hn::Set(dd, double(kSubpixelOne));
    const VI zeroI = hn::Zero(di);
    const VD zeroD = hn::Zero(dd);
    for (int k = 0; k < q.count; k += lanes) {
        // Spare lanes repeat the last triangle; their results are never read.
        HWY_ALIGN float sx[3][kMaxLanes], sy[3][kMaxLanes], sz[3][kMaxLanes], sw[3][kMaxLanes];
        HWY_ALIGN float su[3][kMaxLanes], sv[3][kMaxLanes];
        for (int j = 0; j < lanes; ++j) {
            const int t = std::min(k + j, q.count - 1);
            for (int i = 0; i < 3; ++i) {
                const ScreenVertex& s = screen[q.g[i][t]];
                sx[i][j] = s.x, sy[i][j] = s.y, sz[i][j] = s.z, sw[i][j] = s.invW;
                su[i][j] = q.u[i][t], sv[i][j] = q.v[i][t];
            }
        }
        VF x[3], y[3], z[3], w[3], u[3], v[3];
        VI px[3], py[3];
        for (int i = 0; i < 3; ++i) {
            x[i] = hn::Load(df, sx[i]), y[i] = hn::Load(df, sy[i]), z[i] = hn::Load(df, sz[i]);
            w[i] = hn::Load(df, sw[i]), u[i] = hn::Load(df, su[i]), v[i] = hn::Load(df, sv[i]);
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
        swap(swapI, px[1], px[2]), swap(swapI, py[1], py[2]);
        swap(swapD, fx[1], fx[2]), swap(swapD, fy[1], fy[2]);
        auto valid = maskI(hn::Ne(area, zeroD));

        // setupRasterTriangle: the pixel centres inside the bounding box, clamped to the viewport.
        const VI half = hn::Set(di, kSubpixelOne / 2), roundUp = hn::Set(di, kSubpixelOne - 1);
        const auto lo = [&](VI a) HWY_ATTR { return hn::ShiftRight<kSubpixelBits>(hn::Add(hn::Sub(a, half), roundUp)); };
        const auto hi = [&](VI a) HWY_ATTR { return hn::ShiftRight<kSubpixelBits>(hn::Sub(a, half)); };
        const VI minX = hn::Max(zeroI, lo(hn::Min(hn::Min(px[0], px[1]), px[2])));
        const VI minY = hn::Max(zeroI, lo(hn::Min(hn::Min(py[0], py[1]), py[2])));
        const VI maxX = hn::Min(hn::Set(di, width - 1), hi(hn::Max(hn::Max(px[0], px[1]), px[2])));
        const VI maxY = hn::Min(hn::Set(di, height - 1), hi(hn::Max(hn::Max(py[0], py[1]), py[2])));
        valid = hn::And(valid, hn::And(hn::Not(hn::Gt(minX, maxX)), hn::Not(hn::Gt(minY, maxY))));
        hn::StoreU(minX, di, r.minX + k), hn::StoreU(minY, di, r.minY + k);
        hn::StoreU(maxX, di, r.maxX + k), hn::StoreU(maxY, di, r.maxY + k);

        // Edge i, opposite vertex i: a = -dy, b = dx, c = dy * a.x - dx * a.y, less 1 unless the
        // edge is top or left.
        for (int i = 0; i < 3; ++i) {
            const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
            const VI dx = hn::Sub(px[i2], px[i1]), dy = hn::Sub(py[i2], py[i1]);
            hn::StoreU(hn::Neg(dy), di, r.a[i] + k);
            hn::StoreU(dx, di, r.b[i] + k);
            const VD c = hn::Sub(hn::Mul(toD(dy), fx[i1]), hn::Mul(toD(dx), fy[i1]));
            const auto topLeft = hn::Or(hn::And(hn::Eq(dy, zeroI), hn::Gt(dx, zeroI)), hn::Lt(dy, zeroI));
            const VD bias = hn::PromoteTo(dd, hn::IfThenZeroElse(topLeft, hn::Set(di, 1)));
            hn::StoreU(hn::Sub(c, bias), dd, r.c[i] + k);
        }

        // The depth plane through the snapped vertices, in pixel units, in double.
        const VD x0 = hn::Div(fx[0], subD), y0 = hn::Div(fy[0], subD);
        const VD x1 = hn::Sub(hn::Div(fx[1], subD), x0), y1 = hn::Sub(hn::Div(fy[1], subD), y0);
        const VD x2 = hn::Sub(hn::Div(fx[2], subD), x0), y2 = hn::Sub(hn::Div(fy[2], subD), y0);
        const VD det = hn::Sub(hn::Mul(x1, y2), hn::Mul(x2, y1));
        const VD z0 = hn::PromoteTo(dd, z[0]);
        const VD dz1 = hn::Sub(hn::PromoteTo(dd, z[1]), z0), dz2 = hn::Sub(hn::PromoteTo(dd, z[2]), z0);
        const VD zx = hn::Div(hn::Sub(hn::Mul(dz1, y2), hn::Mul(dz2, y1)), det);
        const VD zy = hn::Div(hn::Sub(hn::Mul(dz2, x1), hn::Mul(dz1, x2)), det);
        hn::StoreU(hn::DemoteTo(df, zx), df, r.zx + k);
        hn::StoreU(hn::DemoteTo(df, zy), df, r.zy + k);
        hn::StoreU(hn::DemoteTo(df, hn::Sub(hn::Sub(z0, hn::Mul(zx, x0)), hn::Mul(zy, y0))), df, r.zc + k);

        // Barycentric gradients from the unsnapped positions, in double.
        const VD sx0 = hn::PromoteTo(dd, x[0]), sy0 = hn::PromoteTo(dd, y[0]);
        const VD d1x = hn::Sub(hn::PromoteTo(dd, x[1]), sx0), d1y = hn::Sub(hn::PromoteTo(dd, y[1]), sy0);
        const VD d2x = hn::Sub(hn::PromoteTo(dd, x[2]), sx0), d2y = hn::Sub(hn::PromoteTo(dd, y[2]), sy0);
        const VD det2 = hn::Sub(hn::Mul(d1x, d2y), hn::Mul(d2x, d1y));
        valid = hn::And(valid, maskI(hn::Ne(det2, zeroD)));
        const VD invDet = hn::Div(hn::Set(dd, 1.0), det2);
        const VF l1x = hn::DemoteTo(df, hn::Mul(d2y, invDet)), l1y = hn::DemoteTo(df, hn::Mul(hn::Neg(d2x), invDet));
        const VF l2x = hn::DemoteTo(df, hn::Mul(hn::Neg(d1y), invDet)), l2y = hn::DemoteTo(df, hn::Mul(d1x, invDet));
        hn::StoreU(x[0], df, r.x0 + k), hn::StoreU(y[0], df, r.y0 + k);
        hn::StoreU(l1x, df, r.l1x + k), hn::StoreU(l1y, df, r.l1y + k);
        hn::StoreU(l2x, df, r.l2x + k), hn::StoreU(l2y, df, r.l2y + k);
        for (int i = 0; i < 3; ++i) hn::StoreU(w[i], df, r.invW[i] + k);
        const VF iw0 = w[0], diw1 = hn::Sub(w[1], iw0), diw2 = hn::Sub(w[2], iw0);
        hn::StoreU(hn::Add(hn::Mul(l1x, diw1), hn::Mul(l2x, diw2)), df, r.qx + k);
        hn::StoreU(hn::Add(hn::Mul(l1y, diw1), hn::Mul(l2y, diw2)), df, r.qy + k);
        const VF iw1 = hn::Add(iw0, diw1), iw2 = hn::Add(iw0, diw2);
        const VF tc[2][3] = {{u[0], u[1], u[2]}, {v[0], v[1], v[2]}};
        for (int c = 0; c < 2; ++c) {
            const VF e1 = hn::Sub(hn::Mul(tc[c][1], iw1), hn::Mul(tc[c][0], iw0));
            const VF e2 = hn::Sub(hn::Mul(tc[c][2], iw2), hn::Mul(tc[c][0], iw0));
            hn::StoreU(hn::Add(hn::Mul(e1, l1x), hn::Mul(e2, l2x)), df, r.uvdx[c] + k);
            hn::StoreU(hn::Add(hn::Mul(e1, l1y), hn::Mul(e2, l2y)), df, r.uvdy[c] + k);
        }
        hn::StoreU(hn::IfThenElseZero(valid, hn::Set(di, 1)), di, r.valid + k);
        hn::StoreU(hn::IfThenElseZero(swapI, hn::Set(di, 1)), di, r.swapped + k);
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texview {

HWY_EXPORT(setupTrianglesT);

void setupTrianglesSimd(const ScreenVertex* screen, const SetupQueue& q, int width, int height, SetupResults& out) {
    HWY_DYNAMIC_DISPATCH(setupTrianglesT)(screen, q, width, height, out);
}

}  // namespace texview
#endif  // HWY_ONCE
