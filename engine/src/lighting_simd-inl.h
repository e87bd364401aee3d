// Lane forms of lighting.h (SPEC §3) shared by the SIMD shade kernels (shade_simd.cpp) and the
// SIMD vertex stage (vertex_simd.cpp), one point per lane, in two kinds of arithmetic:
// - Arith::Exact performs the scalar functions' floating-point operations in their order (no
//   fused multiply-add, exact division and square root), so the results equal the scalar ones bit
//   for bit. The vertex stage uses it (simd_test.cpp checks its varyings bit for bit).
// - Arith::Fused contracts products and sums into fused multiply-adds (where the target has FMA)
//   and replaces the divisions and square roots by the hardware's reciprocal estimates refined
//   by one Newton step: a relative error of a few units in the last place (2^-22 at most) instead
//   of half of one, and about a quarter of the cost (the divider runs a 16-lane division in
//   10 cycles on Zen 4/5, the estimate in 2). The pixel stage uses it: a colour moves by far less
//   than the 1/255 step that simd_test.cpp allows against the scalar kernels.
// Included once per Highway target from inside a HWY_NAMESPACE (Highway's -inl.h convention).
#if defined(TEXVIEW_LIGHTING_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TEXVIEW_LIGHTING_SIMD_INL_H_
#undef TEXVIEW_LIGHTING_SIMD_INL_H_
#else
#define TEXVIEW_LIGHTING_SIMD_INL_H_
#endif

#include <hwy/highway.h>

#include "lighting.h"

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<D>;
using V = hn::Vec<D>;
using VI = hn::Vec<DI>;

constexpr int kMaxLanes = 16;  // AVX-512 floats

struct V3 {
    V x, y, z;
};

HWY_INLINE V3 set3(D d, glm::vec3 a) { return {hn::Set(d, a.x), hn::Set(d, a.y), hn::Set(d, a.z)}; }

enum class Arith { Exact, Fused };

// a * b + c: rounded twice (Exact) or once.
template <Arith A>
HWY_INLINE V madd(V a, V b, V c) {
    if constexpr (A == Arith::Exact) return hn::Add(hn::Mul(a, b), c);
    else return hn::MulAdd(a, b, c);
}
// 1 / x: exact, or the estimate refined once (y (2 - x y)).
template <Arith A>
HWY_INLINE V reciprocal(D d, V x) {
    if constexpr (A == Arith::Exact) {
        return hn::Div(hn::Set(d, 1.0f), x);
    } else {
        const V y = hn::ApproximateReciprocal(x);
        return hn::Mul(y, hn::NegMulAdd(x, y, hn::Set(d, 2.0f)));
    }
}
// 1 / sqrt(x) for x > 0: exact, or the estimate refined once (y (3 - x y y) / 2).
template <Arith A>
HWY_INLINE V reciprocalSqrt(D d, V x) {
    if constexpr (A == Arith::Exact) {
        return hn::Div(hn::Set(d, 1.0f), hn::Sqrt(x));
    } else {
        const V y = hn::ApproximateReciprocalSqrt(x);
        const V hy = hn::Mul(hn::Set(d, 0.5f), y);
        return hn::Mul(hy, hn::NegMulAdd(hn::Mul(x, y), y, hn::Set(d, 3.0f)));
    }
}

// glm::dot: (x + y) + z of the products.
template <Arith A = Arith::Exact>
HWY_INLINE V dot3(V3 a, V3 b) {
    return madd<A>(a.z, b.z, madd<A>(a.y, b.y, hn::Mul(a.x, b.x)));
}
// glm::normalize: v * (1 / sqrt(dot(v, v))).
template <Arith A = Arith::Exact>
HWY_INLINE V3 normalize3(D d, V3 v) {
    const V inv = reciprocalSqrt<A>(d, dot3<A>(v, v));
    return {hn::Mul(v.x, inv), hn::Mul(v.y, inv), hn::Mul(v.z, inv)};
}
// unitOr (lighting.h): normalize3, or the fallback in lanes where v is zero.
template <Arith A>
HWY_INLINE V3 unitOr3(D d, V3 v, V3 fallback) {
    const V dd = dot3<A>(v, v);
    const auto zero = hn::Not(hn::Gt(dd, hn::Zero(d)));
    const V inv = reciprocalSqrt<A>(d, dd);
    return {hn::IfThenElse(zero, fallback.x, hn::Mul(v.x, inv)), hn::IfThenElse(zero, fallback.y, hn::Mul(v.y, inv)),
            hn::IfThenElse(zero, fallback.z, hn::Mul(v.z, inv))};
}
// glm::max(x, y) = x < y ? y : x, and glm::min(x, y) = y < x ? y : x (NaN behaves as there).
// x86's maxps(a, b) is a > b ? a : b and minps(a, b) a < b ? a : b, NaN and signed zeros
// included: with the operands swapped, the same function in one instruction, not a compare and
// a blend (packColor's clamp alone was five instructions a channel).
#if HWY_ARCH_X86 && HWY_TARGET != HWY_SCALAR
HWY_INLINE V glmMax(V x, V y) { return hn::Max(y, x); }
HWY_INLINE V glmMin(V x, V y) { return hn::Min(y, x); }
#else
HWY_INLINE V glmMax(V x, V y) { return hn::IfThenElse(hn::Lt(x, y), y, x); }
HWY_INLINE V glmMin(V x, V y) { return hn::IfThenElse(hn::Lt(y, x), y, x); }
#endif

// powUnit (lighting.h) lane by lane: the same polynomials, the same steps.
template <Arith A>
HWY_INLINE V powUnit(D d, V x, float y) {
    const DI di;
    VI bits = hn::BitCast(di, x);
    VI e = hn::Sub(hn::And(hn::ShiftRight<23>(bits), hn::Set(di, 0xff)), hn::Set(di, 127));
    bits = hn::Or(hn::And(bits, hn::Set(di, 0x7fffff)), hn::Set(di, 0x3f800000));
    V m = hn::BitCast(d, bits);
    const auto big = hn::Gt(m, hn::Set(d, 1.41421356f));
    m = hn::IfThenElse(big, hn::Mul(m, hn::Set(d, 0.5f)), m);
    e = hn::IfThenElse(hn::RebindMask(di, big), hn::Add(e, hn::Set(di, 1)), e);
    const V one = hn::Set(d, 1.0f);
    const V t = A == Arith::Exact ? hn::Div(hn::Sub(m, one), hn::Add(m, one))
                                  : hn::Mul(hn::Sub(m, one), reciprocal<A>(d, hn::Add(m, one)));
    const V t2 = hn::Mul(t, t);
    V poly = madd<A>(t2, hn::Set(d, 0.412198585f), hn::Set(d, 0.577078016f));
    poly = madd<A>(t2, poly, hn::Set(d, 0.961796694f));
    poly = madd<A>(t2, poly, hn::Set(d, 2.88539008f));
    const V log2m = hn::Mul(t, poly);
    const V z = glmMin(hn::Mul(hn::Set(d, y), hn::Add(hn::ConvertTo(d, e), log2m)), hn::Set(d, 127.0f));
    const V fi = hn::Round(z);
    const V f = hn::Mul(hn::Sub(z, fi), hn::Set(d, 0.693147181f));
    V p = madd<A>(f, hn::Set(d, 0.00138888889f), hn::Set(d, 0.00833333333f));
    p = madd<A>(f, p, hn::Set(d, 0.0416666667f));
    p = madd<A>(f, p, hn::Set(d, 0.166666667f));
    p = madd<A>(f, p, hn::Set(d, 0.5f));
    p = madd<A>(f, p, one);
    p = madd<A>(f, p, one);
    const VI scaleBits = hn::ShiftLeft<23>(hn::Add(hn::ConvertTo(di, fi), hn::Set(di, 127)));
    V r = hn::Mul(p, hn::BitCast(d, scaleBits));
    r = hn::IfThenZeroElse(hn::Lt(z, hn::Set(d, -126.0f)), r);
    // !(x > 0): 1 for a zero exponent, else 0.
    return hn::IfThenElse(hn::Gt(x, hn::Zero(d)), r, hn::Set(d, y == 0 ? 1.0f : 0.0f));
}

// blinnPhong (lighting.h): the terms D and S at the points p with the unit normals n.
template <Arith A>
HWY_INLINE void blinnPhong(D d, const LightingContext& lc, const Material& mat, V3 p, V3 n, V3& diffuse, V3& specular) {
    const V3 diffuseBase = set3(d, mat.ka * lc.ambient);
    const V3 lp = set3(d, lc.lightPosition), eye = set3(d, lc.eye);
    const V3 l = unitOr3<A>(d, {hn::Sub(lp.x, p.x), hn::Sub(lp.y, p.y), hn::Sub(lp.z, p.z)}, n);
    const V3 e = unitOr3<A>(d, {hn::Sub(eye.x, p.x), hn::Sub(eye.y, p.y), hn::Sub(eye.z, p.z)}, n);
    const V nl = dot3<A>(n, l);
    const V kdNl = hn::Mul(hn::Set(d, mat.kd), glmMax(nl, hn::Zero(d)));
    diffuse = {madd<A>(kdNl, hn::Set(d, lc.lightRadiance.x), diffuseBase.x),
               madd<A>(kdNl, hn::Set(d, lc.lightRadiance.y), diffuseBase.y),
               madd<A>(kdNl, hn::Set(d, lc.lightRadiance.z), diffuseBase.z)};
    const V3 h = unitOr3<A>(d, {hn::Add(l.x, e.x), hn::Add(l.y, e.y), hn::Add(l.z, e.z)}, n);
    const V nh = glmMax(dot3<A>(n, h), hn::Zero(d));
    const V ksPow = hn::Mul(hn::Set(d, mat.ks), powUnit<A>(d, nh, mat.shininess));
    const auto lit = hn::Gt(nl, hn::Zero(d));
    specular = {hn::IfThenElseZero(lit, hn::Mul(ksPow, hn::Set(d, lc.lightRadiance.x))),
                hn::IfThenElseZero(lit, hn::Mul(ksPow, hn::Set(d, lc.lightRadiance.y))),
                hn::IfThenElseZero(lit, hn::Mul(ksPow, hn::Set(d, lc.lightRadiance.z)))};
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#endif  // TEXVIEW_LIGHTING_SIMD_INL_H_
