// The vector detail kernel (surface_detail.cpp's detailRun in vectors): a normal map without a
// height map (surface_detail.h), the map through the same image sampler as the colour texture
// (sample_simd-inl.h), the tangent frame and the lighting in lanes, within 1/255 of its scalar
// kernel (simd_test.cpp, every target). Compiled once per Highway target and picked at run time
// (HWY_DYNAMIC_DISPATCH), as shade_simd.cpp, whose blends and colour packing it shares
// (shade_simd-inl.h); a file of its own, so it builds beside shade_simd.cpp.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "shade_detail_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "lighting_simd-inl.h"
#include "sample_simd-inl.h"
#include "shade_simd-inl.h"
#include "shade_simd.h"
#include "surface_detail.h"

#include <texview/texture.h>

#include <algorithm>
#include <cmath>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ---------------------------------------------------------------------------------------------
// Surface detail (surface_detail.cpp's detailRun) in vectors, for a draw untextured or with
// per-vertex texture coordinates: a normal map, a height map in `bump` or `parallax` mode, or
// both, over the per-pixel noise bump where the object has one, and the shadow lookup
// (light.shadows). Everything else (a projection or a solid texture, maps whose levels are not powers of two, a
// triangle with no uv area) goes to the scalar kernel, pixel for pixel the same.
//
// Arithmetic. Without a height map the maps' coordinates and their footprint are the scalar
// kernel's operations (Exact), the frame, the decode and Blinn-Phong Fused, as the other kernels.
// With one, everything up to the coordinates the parallax ray stops at and the height field's
// normal is Exact too (the frame, the view vector, the level, each step's g, the refinement, the
// gradient): the march takes the scalar kernel's steps and stops at its uv bit for bit, so a lane
// never lands a step away from the scalar pixel; only the lighting after it is Fused. A height
// map in `bump` mode steers no march: its level (the vector log2) and its gradient (the four
// samples from one cell) are within the kernel's tolerance, not bit for bit.
HWY_INLINE V3 cross3(V3 a, V3 b) {
    return {hn::Sub(hn::Mul(a.y, b.z), hn::Mul(a.z, b.y)), hn::Sub(hn::Mul(a.z, b.x), hn::Mul(a.x, b.z)),
            hn::Sub(hn::Mul(a.x, b.y), hn::Mul(a.y, b.x))};
}
template <Arith A>
HWY_INLINE V3 sub3(V3 a, V3 b) {
    return {hn::Sub(a.x, b.x), hn::Sub(a.y, b.y), hn::Sub(a.z, b.z)};
}
// a - b * k per component (glm's a - b * k).
template <Arith A>
HWY_INLINE V3 subScaled3(V3 a, V3 b, V k) {
    if constexpr (A == Arith::Exact) return {hn::Sub(a.x, hn::Mul(b.x, k)), hn::Sub(a.y, hn::Mul(b.y, k)), hn::Sub(a.z, hn::Mul(b.z, k))};
    else return {hn::NegMulAdd(b.x, k, a.x), hn::NegMulAdd(b.y, k, a.y), hn::NegMulAdd(b.z, k, a.z)};
}
HWY_INLINE V3 scale3(V3 a, V k) { return {hn::Mul(a.x, k), hn::Mul(a.y, k), hn::Mul(a.z, k)}; }
HWY_INLINE V3 select3(hn::Mask<D> m, V3 a, V3 b) {
    return {hn::IfThenElse(m, a.x, b.x), hn::IfThenElse(m, a.y, b.y), hn::IfThenElse(m, a.z, b.z)};
}

// The tangent frame (frameAt): N, T re-orthogonalised against it (or any unit vector across N
// where they are parallel), B = sigma N x T.
struct FrameLanes {
    V3 t, b, n;
    V sigma;
};
template <Arith A>
HWY_INLINE FrameLanes frameLanes(D d, V3 nv, V3 e) {
    const V one = hn::Set(d, 1.0f), zero = hn::Zero(d);
    const V sigma = hn::IfThenElse(hn::Gt(dot3<A>(e, e), hn::Set(d, 2.25f)), hn::Set(d, -1.0f), one);
    V3 tv = subScaled3<A>(e, nv, dot3<A>(nv, e));
    const auto useX = hn::Lt(hn::Abs(nv.x), hn::Set(d, 0.9f));
    const V3 across = {hn::IfThenElse(useX, zero, hn::Neg(nv.z)), hn::IfThenElse(useX, nv.z, zero),
                       hn::IfThenElse(useX, hn::Neg(nv.y), nv.x)};  // N x (1,0,0) or N x (0,1,0)
    tv = unitOr3<A>(d, tv, normalize3<A>(d, across));
    return {tv, scale3(cross3(nv, tv), sigma), nv, sigma};
}

// The height field's levels as a vector of lanes reads them (HeightTexture::Tables): each lane's
// level, broadcast where all lanes share it.
struct HeightLevel {
    VI w, h, offset, pairOffset;
    V wF, hF;
};
HWY_INLINE HeightLevel heightLevel(D d, const HeightTexture::Tables& ht, VI level) {
    const DI di;
    const std::int32_t first = hn::GetLane(level);
    if (hn::AllTrue(di, hn::Eq(level, hn::Set(di, first)))) {
        const std::size_t l = std::size_t(first);
        return {hn::Set(di, ht.width[l]), hn::Set(di, ht.height[l]), hn::Set(di, ht.offset[l]), hn::Set(di, ht.pairOffset[l]),
                hn::Set(d, ht.widthF[l]), hn::Set(d, ht.heightF[l])};
    }
    return {hn::GatherIndex(di, ht.width.data(), level), hn::GatherIndex(di, ht.height.data(), level),
            hn::GatherIndex(di, ht.offset.data(), level), hn::GatherIndex(di, ht.pairOffset.data(), level),
            hn::GatherIndex(d, ht.widthF.data(), level), hn::GatherIndex(d, ht.heightF.data(), level)};
}
#if HWY_TARGET <= HWY_AVX2
// Two adjacent floats a lane, base[index] and base[index + 1], as one 64-bit gather a half
// vector: half the gathered elements of two 32-bit gathers.
HWY_INLINE void pairAt(D d, const float* base, VI index, V& first, V& second) {
    const hn::Half<DI> dh;
    const hn::Repartition<std::int64_t, D> d64;
    const VI bytes = hn::ShiftLeft<2>(index);
    const auto* p = reinterpret_cast<const std::int64_t*>(base);
    const V lo = hn::BitCast(d, hn::GatherOffset(d64, p, hn::PromoteTo(d64, hn::LowerHalf(dh, bytes))));
    const V hi = hn::BitCast(d, hn::GatherOffset(d64, p, hn::PromoteTo(d64, hn::UpperHalf(dh, bytes))));
    first = hn::ConcatEven(d, hi, lo);
    second = hn::ConcatOdd(d, hi, lo);
}
#endif
// HeightTexture::sampleLevel: bilinear, texel centres at (i + 0.5) / W, repeat addressing (powers
// of two), the scalar operations in their order. Where 64-bit gathers exist, a row's two texels
// come from the padded rows (Tables::pairs) in one: the same values, so the same bits.
HWY_INLINE V heightAt(D d, const HeightTexture::Tables& ht, const HeightLevel& l, V u, V v) {
    const DI di;
    const V limit = hn::Set(d, 1.0e9f), half = hn::Set(d, 0.5f);
    const auto cellOf = [&](V c, V size, VI& i, V& t) HWY_ATTR {
        const V f0 = hn::Sub(hn::Mul(c, size), half);
        const V f = hn::IfThenElseZero(hn::Lt(hn::Abs(f0), limit), f0);
        const V fl = hn::Floor(f);
        t = hn::Sub(f, fl);
        i = hn::ConvertTo(di, fl);
    };
    VI ix, iy;
    V tx, ty;
    cellOf(u, l.wF, ix, tx);
    cellOf(v, l.hF, iy, ty);
    const VI one = hn::Set(di, 1), mx = hn::Sub(l.w, one), my = hn::Sub(l.h, one);
    const VI x0 = hn::And(ix, mx);
#if HWY_TARGET <= HWY_AVX2
    const VI stride = hn::Add(l.w, one);
    const VI r0 = hn::Add(l.pairOffset, hn::Mul(hn::And(iy, my), stride));
    const VI r1 = hn::Add(l.pairOffset, hn::Mul(hn::And(hn::Add(iy, one), my), stride));
    V a, b, c, e;
    pairAt(d, ht.pairs.data(), hn::Add(r0, x0), a, b);
    pairAt(d, ht.pairs.data(), hn::Add(r1, x0), c, e);
#else
    const float* g = ht.g.data();
    const VI x1 = hn::And(hn::Add(ix, one), mx);
    const VI r0 = hn::Add(l.offset, hn::Mul(hn::And(iy, my), l.w));
    const VI r1 = hn::Add(l.offset, hn::Mul(hn::And(hn::Add(iy, one), my), l.w));
    const V a = hn::GatherIndex(d, g, hn::Add(r0, x0)), b = hn::GatherIndex(d, g, hn::Add(r0, x1));
    const V c = hn::GatherIndex(d, g, hn::Add(r1, x0)), e = hn::GatherIndex(d, g, hn::Add(r1, x1));
#endif
    const V top = hn::Add(a, hn::Mul(hn::Sub(b, a), tx));
    const V bottom = hn::Add(c, hn::Mul(hn::Sub(e, c), tx));
    return hn::Add(top, hn::Mul(hn::Sub(bottom, top), ty));
}
// A vector's footprint level (HeightTexture::lod) and the two levels it blends.
struct HeightLod {
    HeightLevel lo, hi;
    V t;           // fract(lod): the blend of hi into lo
    bool single;   // every lane has t = 0: lo alone
    V stepsW, stepsH;  // level floor(lod)'s size, for parallax's step count
};
// exact: the level with the same libm log2 as the scalar kernel, lane by lane (what steers the
// parallax march); else (bump, where the level only weighs the gradient's two levels, a
// continuous blend) sample_simd-inl.h's vector log2, within 1e-7 of it: the libm call a lane
// had been a fifth of the bump kernel's instructions (callgrind, default.json's six bump maps).
HWY_INLINE HeightLod heightLod(D d, const HeightTexture::Tables& ht, V dux, V dvx, V duy, V dvy, bool exact = true) {
    const DI di;
    const int lanes = int(hn::Lanes(d));
    const V w0 = hn::Set(d, ht.widthF[0]), h0 = hn::Set(d, ht.heightF[0]);
    const V ax = hn::Mul(dux, w0), ay = hn::Mul(dvx, h0), bx = hn::Mul(duy, w0), by = hn::Mul(dvy, h0);
    const V fa = hn::Add(hn::Mul(ax, ax), hn::Mul(ay, ay)), fb = hn::Add(hn::Mul(bx, bx), hn::Mul(by, by));
    const V f2 = hn::IfThenElse(hn::Lt(fa, fb), fb, fa);  // std::max
    const int last = int(ht.width.size()) - 1;
    HeightLod l;
    VI lo, hi;
    V t;
    bool single = true;
    if (!exact) {
        // HeightTexture::lod: f2 > 1 ? min(0.5 log2 f2, last) : 0 (NaN takes 0), then the split.
        const V zero = hn::Zero(d);
        const V lod = hn::IfThenElse(hn::Gt(f2, hn::Set(d, 1.0f)),
                                     hn::Min(hn::Mul(hn::Set(d, 0.5f), sample::log2Positive<Arith::Fused>(d, f2)), hn::Set(d, float(last))),
                                     zero);
        lo = hn::ConvertTo(di, lod);  // lod >= 0: truncation is int()
        t = hn::Sub(lod, hn::ConvertTo(d, lo));
        hi = hn::Min(hn::Add(lo, hn::Set(di, 1)), hn::Set(di, last));
        single = hn::AllFalse(d, hn::Gt(t, zero));
    } else {
        HWY_ALIGN float f[kMaxLanes], ta[kMaxLanes];
        HWY_ALIGN std::int32_t loA[kMaxLanes], hiA[kMaxLanes];
        hn::Store(f2, d, f);
        for (int i = 0; i < lanes; ++i) {
            // HeightTexture::lod and sample's split, with the same libm log2.
            const float lod = f[i] > 1.0f ? std::min(0.5f * std::log2(f[i]), float(last)) : 0.0f;
            loA[i] = int(lod);
            ta[i] = lod - float(loA[i]);
            hiA[i] = std::min(loA[i] + 1, last);
            single = single && !(ta[i] > 0);
        }
        lo = hn::Load(di, loA), hi = hn::Load(di, hiA), t = hn::Load(d, ta);
    }
    l.lo = heightLevel(d, ht, lo);
    l.hi = single ? l.lo : heightLevel(d, ht, hi);
    l.t = t;
    l.single = single;
    l.stepsW = l.lo.wF, l.stepsH = l.lo.hF;
    return l;
}
// HeightTexture::gradientLevel: central differences one texel of the level apart.
HWY_INLINE void heightGradientAt(D d, const HeightTexture::Tables& g, const HeightLevel& l, V u, V v, V& gu, V& gv) {
    const V one = hn::Set(d, 1.0f), two = hn::Set(d, 2.0f);
    const V du = hn::Div(one, l.wF), dv = hn::Div(one, l.hF);
    gu = hn::Div(hn::Sub(heightAt(d, g, l, hn::Add(u, du), v), heightAt(d, g, l, hn::Sub(u, du), v)), hn::Mul(two, du));
    gv = hn::Div(hn::Sub(heightAt(d, g, l, u, hn::Add(v, dv)), heightAt(d, g, l, u, hn::Sub(v, dv))), hn::Mul(two, dv));
}

// HeightTexture::gradientLevel for `bump` (no march to steer: within a few ulps of it, not bit
// for bit): its four bilinear samples one texel either side of uv share one cell, so the cell
// is found once and the 12 texels around it read once (the four samples' 16 had taken four
// cells' floor, wrap and address work), in the scalar sampler's blend order. Where the scalar
// cell's 1e9 guard maps uv to texel 0, the four samples agree and the gradient is 0.
HWY_INLINE void heightGradientShared(D d, const float* g, const HeightLevel& l, V u, V v, V& gu, V& gv) {
    const DI di;
    const V limit = hn::Set(d, 1.0e9f), half = hn::Set(d, 0.5f);
    const V fx0 = hn::Sub(hn::Mul(u, l.wF), half), fy0 = hn::Sub(hn::Mul(v, l.hF), half);
    const auto inRange = hn::And(hn::Lt(hn::Abs(fx0), limit), hn::Lt(hn::Abs(fy0), limit));
    const V fx = hn::IfThenElseZero(inRange, fx0), fy = hn::IfThenElseZero(inRange, fy0);
    const V flx = hn::Floor(fx), fly = hn::Floor(fy);
    const V tx = hn::Sub(fx, flx), ty = hn::Sub(fy, fly);
    const VI ix = hn::ConvertTo(di, flx), iy = hn::ConvertTo(di, fly);
    const VI one = hn::Set(di, 1), two = hn::Set(di, 2), mx = hn::Sub(l.w, one), my = hn::Sub(l.h, one);
    const VI cm = hn::And(hn::Sub(ix, one), mx), c0 = hn::And(ix, mx), c1 = hn::And(hn::Add(ix, one), mx),
             c2 = hn::And(hn::Add(ix, two), mx);
    const auto row = [&](VI y) HWY_ATTR { return hn::Add(l.offset, hn::Mul(hn::And(y, my), l.w)); };
    const VI rm = row(hn::Sub(iy, one)), r0 = row(iy), r1 = row(hn::Add(iy, one)), r2 = row(hn::Add(iy, two));
    const auto at = [&](VI r, VI c) HWY_ATTR { return hn::GatherIndex(d, g, hn::Add(r, c)); };
    const auto lerp = [&](V a, V b, V w) HWY_ATTR { return hn::Add(a, hn::Mul(hn::Sub(b, a), w)); };
    // Rows iy and iy + 1 at columns ix - 1 .. ix + 2: the samples at u -+ du.
    const V a0 = at(r0, cm), a1 = at(r0, c0), a2 = at(r0, c1), a3 = at(r0, c2);
    const V b0 = at(r1, cm), b1 = at(r1, c0), b2 = at(r1, c1), b3 = at(r1, c2);
    const V gMinusU = lerp(lerp(a0, a1, tx), lerp(b0, b1, tx), ty), gPlusU = lerp(lerp(a2, a3, tx), lerp(b2, b3, tx), ty);
    // Columns ix and ix + 1 at rows iy - 1 .. iy + 2: the samples at v -+ dv.
    const V top = lerp(a1, a2, tx), bottom = lerp(b1, b2, tx);
    const V gMinusV = lerp(lerp(at(rm, c0), at(rm, c1), tx), top, ty), gPlusV = lerp(bottom, lerp(at(r2, c0), at(r2, c1), tx), ty);
    // / (2 du) with du = 1 / W: * W / 2.
    gu = hn::IfThenElseZero(inRange, hn::Mul(hn::Sub(gPlusU, gMinusU), hn::Mul(half, l.wF)));
    gv = hn::IfThenElseZero(inRange, hn::Mul(hn::Sub(gPlusV, gMinusV), hn::Mul(half, l.hF)));
}
// HeightTexture::gradient: blended like heightSample; shared (bump): each level's through
// heightGradientShared.
HWY_NOINLINE void heightGradient(D d, const HeightTexture::Tables& g, const HeightLod& l, V u, V v, V& gu, V& gv, bool shared = false) {
    const auto level = [&](const HeightLevel& lv, V& a, V& b) HWY_ATTR {
        if (shared) heightGradientShared(d, g.g.data(), lv, u, v, a, b);
        else heightGradientAt(d, g, lv, u, v, a, b);
    };
    level(l.lo, gu, gv);
    if (l.single) return;
    V hu, hv;
    level(l.hi, hu, hv);
    const auto blend = hn::Gt(l.t, hn::Zero(d));
    gu = hn::IfThenElse(blend, hn::Add(gu, hn::Mul(hn::Sub(hu, gu), l.t)), gu);
    gv = hn::IfThenElse(blend, hn::Add(gv, hn::Mul(hn::Sub(hv, gv), l.t)), gv);
}

// parallaxUv (surface_detail.cpp) in lanes: the step count n from |delta| in texels of level
// floor(lod), clamped to [2, 64] (lanes at or past `count` take 2), then the march from the
// volume's top through that level alone, each lane until its first step at or under the field,
// refined between its last two steps. The loop runs to the most steps a live lane takes; a lane that has stopped, or has
// no more steps, keeps its result.
HWY_NOINLINE void parallaxLanes(D d, const HeightTexture::Tables& g, const HeightLod& hl, V du, V dv, int count, V& u, V& v) {
    const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), sixtyFour = hn::Set(d, 64.0f);
    const V tx = hn::Mul(du, hl.stepsW), ty = hn::Mul(dv, hl.stepsH);
    const V span = hn::Sqrt(hn::Add(hn::Mul(tx, tx), hn::Mul(ty, ty)));
    V nF = hn::IfThenElse(hn::Lt(span, sixtyFour), hn::Ceil(span), sixtyFour);  // NaN takes 64
    nF = hn::Min(hn::Max(nF, hn::Set(d, 2.0f)), sixtyFour);
    nF = hn::IfThenElse(hn::FirstN(d, std::size_t(count)), nF, hn::Set(d, 2.0f));
    const int most = int(hn::GetLane(hn::MaxOfLanes(d, nF)));

    V prevU = hn::Add(u, du), prevV = hn::Add(v, dv);  // i = 0: the volume's top
    V prevD = hn::Sub(one, heightAt(d, g, hl.lo, prevU, prevV));  // level floor(lod) alone, as parallaxUv
    auto done = hn::Le(prevD, zero);
    V resU = hn::IfThenElse(done, prevU, u), resV = hn::IfThenElse(done, prevV, v);
    for (int i = 1; i <= most && !hn::AllTrue(d, done); ++i) {
        const V fi = hn::Set(d, float(i));
        const auto live = hn::AndNot(done, hn::Le(fi, nF));
        if (hn::AllFalse(d, live)) break;
        const V s = hn::Sub(one, hn::Div(fi, nF));
        const V atU = hn::Add(u, hn::Mul(du, s)), atV = hn::Add(v, hn::Mul(dv, s));
        const V dd = hn::Sub(s, heightAt(d, g, hl.lo, atU, atV));
        const auto hit = hn::And(live, hn::Le(dd, zero));
        const V w = hn::Div(prevD, hn::Sub(prevD, dd));
        resU = hn::IfThenElse(hit, hn::Add(prevU, hn::Mul(hn::Sub(atU, prevU), w)), resU);
        resV = hn::IfThenElse(hit, hn::Add(prevV, hn::Mul(hn::Sub(atV, prevV), w)), resV);
        done = hn::Or(done, hit);
        prevD = hn::IfThenElse(live, dd, prevD);
        prevU = hn::IfThenElse(live, atU, prevU);
        prevV = hn::IfThenElse(live, atV, prevV);
    }
    u = resU;
    v = resV;
}

// mappedNormal: the normal map's texel decoded, on the frame f.
HWY_INLINE V3 mappedNormalLanes(D d, const DetailState& ds, const sample::Rgb<D>& texel, const FrameLanes& f) {
    const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), two = hn::Set(d, 2.0f);
    const V strength = hn::Set(d, ds.strength), yScale = hn::Set(d, ds.yDown ? -ds.strength : ds.strength);
    const V3 tn = unitOr3<Arith::Fused>(
        d, {hn::Mul(hn::MulSub(texel.r, two, one), strength), hn::Mul(hn::MulSub(texel.g, two, one), yScale),
            hn::MulSub(texel.b, two, one)},
        {zero, zero, one});
    const V3 m = {madd<Arith::Fused>(tn.z, f.n.x, madd<Arith::Fused>(tn.y, f.b.x, hn::Mul(tn.x, f.t.x))),
                  madd<Arith::Fused>(tn.z, f.n.y, madd<Arith::Fused>(tn.y, f.b.y, hn::Mul(tn.x, f.t.y))),
                  madd<Arith::Fused>(tn.z, f.n.z, madd<Arith::Fused>(tn.y, f.b.z, hn::Mul(tn.x, f.t.z)))};
    return unitOr3<Arith::Fused>(d, m, f.n);
}

template <bool Textured, bool List, bool Height>
void detailT(const ShadeInputs& in, const Triangle& t, const PixelRun* runs, int runCount, const std::int32_t* xs,
             const std::int32_t* ys, int listCount, const RunTarget& target, ShadeRunFn scalar) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    const DrawState& st = in.states[t.state];
    const DetailState& ds = *st.detail;
    const Material& mat = st.material;
    const DetailScales scales = detailScales(in, t, st);
    if (!detailVectorDraw(st, Textured) || !scales.mapped) {
        if constexpr (List) {
            for (int k = 0; k < listCount; ++k)
                scalar(in, t, ys[k], xs[k], xs[k] + 1, target.color + k, target.uv ? target.uv + k : nullptr);
        } else {
            for (int r = 0; r < runCount; ++r) {
                const PixelRun& run = runs[r];
                scalar(in, t, run.y, run.x, run.x + run.length, target.colorAt(run), target.uvAt(run));
            }
        }
        return;
    }
    const Varyings* v[3] = {&in.varyings[t.v[0]], &in.varyings[t.v[1]], &in.varyings[t.v[2]]};
    const bool footprint = Height || readsFootprint(in.filter);  // the height field's level reads it always
    const bool shadowed = in.shadow && st.shadowed;
    const glm::vec3 ambient = mat.ka * in.light.ambient;
    const bool uvShift = Textured && Height && ds.parallax && st.projection == Projection::Uv;
    const bool shareable = Textured && ds.normalMap && sample::sameLevels(*st.texture, *ds.normalMap);

    // The maps' coordinates and the numerators of their screen derivatives (Gradient in
    // surface_detail.cpp), once per triangle.
    glm::vec2 muv[3];
    for (int i = 0; i < 3; ++i) muv[i] = v[i]->uv * st.texScale + st.texOffset;
    const glm::vec2 m1 = muv[1] * t.invW[1] - muv[0] * t.invW[0], m2 = muv[2] * t.invW[2] - muv[0] * t.invW[0];
    const glm::vec2 max_ = m1 * t.l1x + m2 * t.l2x, may = m1 * t.l1y + m2 * t.l2y;
    const Lerp muLerp = lerpOf(d, muv[0].x, muv[1].x, muv[2].x), mvLerp = lerpOf(d, muv[0].y, muv[1].y, muv[2].y);
    const TriangleTexcoords* tc = Textured ? &in.texcoords[&t - in.triangles] : nullptr;
    const Lerp uLerp = Textured ? lerpOf(d, tc->uv[0].x, tc->uv[1].x, tc->uv[2].x) : Lerp{};
    const Lerp vLerp = Textured ? lerpOf(d, tc->uv[0].y, tc->uv[1].y, tc->uv[2].y) : Lerp{};
    const glm::vec2 ax = Textured ? tc->uvOverWdx : glm::vec2(0), ay = Textured ? tc->uvOverWdy : glm::vec2(0);
    const Lerp3 worldLerp = lerpOf3(d, v[0]->world, v[1]->world, v[2]->world);
    const Lerp3 normalLerp = lerpOf3(d, v[0]->normal, v[1]->normal, v[2]->normal);
    const Lerp3 tangentLerp = lerpOf3(d, v[0]->specular, v[1]->specular, v[2]->specular);  // encodeTangent
    // The noise bump (shadingNormal): the object-space point and, filtered, its footprint's numerators.
    const bool noiseBump = st.bumpAmplitude > 0 && st.bumpPerPixel;
    const Lerp3 objectLerp = noiseBump ? lerpOf3(d, v[0]->object, v[1]->object, v[2]->object) : Lerp3{};
    glm::vec3 pax{0}, pay{0};
    if (noiseBump && st.proceduralFilter) {
        const glm::vec3 d1 = v[1]->object * t.invW[1] - v[0]->object * t.invW[0], d2 = v[2]->object * t.invW[2] - v[0]->object * t.invW[0];
        pax = d1 * t.l1x + d2 * t.l2x;
        pay = d1 * t.l1y + d2 * t.l2y;
    }
    // A triangle whose three vertices carry one normal and one tangent (a plane, a cube's face, a
    // cap) and no noise bump has one frame: found once, with the per-pixel operations at b = 0,
    // which give each pixel's bits (a + 0 w1 + 0 w2 is a, but for a -0 component: those
    // triangles take the per-pixel frame).
    const auto same3 = [](const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
        for (int i = 0; i < 3; ++i)
            if (!(a[i] == b[i] && a[i] == c[i]) || (a[i] == 0 && std::signbit(a[i]))) return false;
        return true;
    };
    const bool flat = !Height && !noiseBump && same3(v[0]->normal, v[1]->normal, v[2]->normal) &&
                      same3(v[0]->specular, v[1]->specular, v[2]->specular);
    FrameLanes flatFrame{};
    if (flat) {
        const V z = hn::Zero(d);
        flatFrame = frameLanes<Arith::Fused>(d, normalize3<Arith::Fused>(d, at3<Arith::Fused>(normalLerp, z, z)),
                                             at3<Arith::Fused>(tangentLerp, z, z));
    }
    const Lerp3 colorLerp = st.vertexColors ? lerpOf3(d, v[0]->diffuse, v[1]->diffuse, v[2]->diffuse) : Lerp3{};
    const HeightTexture::Tables* ht = Height ? &ds.height->tables() : nullptr;
    const V vh = hn::Set(d, scales.h), va_ = hn::Set(d, scales.a), vb_ = hn::Set(d, scales.b);

    const BaryLanes bl = baryLanes(d, t);
    const V one = hn::Set(d, 1.0f), zero = hn::Zero(d);
    HWY_ALIGN float ua[kMaxLanes], va[kMaxLanes];

    for (int r = 0; r < (List ? 1 : runCount); ++r) {
        int xBegin = 0, n = listCount;
        std::uint32_t* out = target.color;
        glm::vec2* uvOut = target.uv;
        BaryRow row = {zero, zero};
        if constexpr (!List) {
            const PixelRun& run = runs[r];
            xBegin = run.x, n = run.length;
            out = target.colorAt(run);
            uvOut = target.uvAt(run);
            // A run shorter than half a vector goes to the scalar kernel, as in shadeT: in vectors,
            // with the one-run entry too, default.json's six normal maps took 126.5 M Ir a frame
            // against 123.1 M so.
            if (n < lanes / 2) {
                scalar(in, t, run.y, run.x, run.x + run.length, out, uvOut);
                continue;
            }
            row = baryRow(d, t, run.y);
        }
        for (int k = 0; k < n; k += lanes) {
            const int count = std::min(lanes, n - k);
            const Bary bc = baryAt<List>(d, bl, row, xs, ys, List ? k : xBegin + k);
            const V invQ = bc.invQ, b1 = bc.b1, b2 = bc.b2;
            const V vqx = hn::Set(d, t.qx), vqy = hn::Set(d, t.qy);

            // With a height map the frame is the scalar one bit for bit (it steers the march).
            constexpr Arith FA = Height ? Arith::Exact : Arith::Fused;
            const V3 world = at3<FA>(worldLerp, b1, b2);
            FrameLanes f = flatFrame;
            if (!flat) {
                V3 ng = normalize3<FA>(d, at3<FA>(normalLerp, b1, b2));
                if (noiseBump) {
                    const V3 po = at3(objectLerp, b1, b2);
                    V3 pdx = {zero, zero, zero}, pdy = pdx;
                    if (st.proceduralFilter) {
                        const V3 vax = set3(d, pax), vay = set3(d, pay);
                        pdx = {hn::Mul(hn::Sub(vax.x, hn::Mul(po.x, vqx)), invQ), hn::Mul(hn::Sub(vax.y, hn::Mul(po.y, vqx)), invQ),
                               hn::Mul(hn::Sub(vax.z, hn::Mul(po.z, vqx)), invQ)};
                        pdy = {hn::Mul(hn::Sub(vay.x, hn::Mul(po.x, vqy)), invQ), hn::Mul(hn::Sub(vay.y, hn::Mul(po.y, vqy)), invQ),
                               hn::Mul(hn::Sub(vay.z, hn::Mul(po.z, vqy)), invQ)};
                    }
                    ng = noiseBumpLanes(d, st, po, ng, pdx, pdy, Height);  // Exact where it steers the march
                }
                f = frameLanes<FA>(d, ng, at3<FA>(tangentLerp, b1, b2));
            }

            // The maps' coordinates and their footprint.
            V mu = at(muLerp, b1, b2), mv = at(mvLerp, b1, b2);
            V mdux = zero, mdvx = zero, mduy = zero, mdvy = zero;
            if (footprint) {
                mdux = hn::Mul(hn::Sub(hn::Set(d, max_.x), hn::Mul(mu, vqx)), invQ);
                mdvx = hn::Mul(hn::Sub(hn::Set(d, max_.y), hn::Mul(mv, vqx)), invQ);
                mduy = hn::Mul(hn::Sub(hn::Set(d, may.x), hn::Mul(mu, vqy)), invQ);
                mdvy = hn::Mul(hn::Sub(hn::Set(d, may.y), hn::Mul(mv, vqy)), invQ);
            }
            V shiftU = zero, shiftV = zero;
            if constexpr (Height) {
                const HeightLod hl = heightLod(d, *ht, mdux, mdvx, mduy, mdvy, ds.parallax);
                if (ds.parallax) {
                    const V3 eye = set3(d, in.light.eye);
                    const V3 toEye = unitOr3<Arith::Exact>(d, sub3<Arith::Exact>(eye, world), f.n);
                    const V vx = dot3<Arith::Exact>(toEye, f.t), vy = dot3<Arith::Exact>(toEye, f.b);
                    const V vz0 = dot3<Arith::Exact>(toEye, f.n), floorZ = hn::Set(d, 0.05f);
                    const V vz = hn::IfThenElse(hn::Lt(vz0, floorZ), floorZ, vz0);  // std::max(vz0, 0.05)
                    const V du = hn::Div(hn::Mul(hn::Div(vx, vz), vh), va_), dv = hn::Div(hn::Mul(hn::Div(vy, vz), vh), vb_);
                    const V u0 = mu, v0 = mv;
                    parallaxLanes(d, *ht, hl, du, dv, count, mu, mv);
                    shiftU = hn::Sub(mu, u0), shiftV = hn::Sub(mv, v0);
                }
                // heightNormal at the march's uv, then the frame about it (reframe).
                V gu, gv;
                heightGradient(d, *ht, hl, mu, mv, gu, gv, !ds.parallax);
                const V ku = hn::Div(hn::Mul(vh, gu), va_), kv = hn::Div(hn::Mul(vh, gv), vb_);
                const V3 hnb = subScaled3<Arith::Exact>(subScaled3<Arith::Exact>(f.n, f.t, ku), f.b, kv);
                const V nn = dot3<Arith::Exact>(hnb, hnb);
                const auto good = hn::And(hn::Gt(nn, zero), hn::Lt(nn, hn::Set(d, std::numeric_limits<float>::infinity())));
                const V3 hnv = select3(good, scale3(hnb, hn::Div(one, hn::Sqrt(nn))), f.n);
                V3 tv = subScaled3<Arith::Exact>(f.t, hnv, dot3<Arith::Exact>(hnv, f.t));
                tv = unitOr3<Arith::Exact>(d, tv, f.t);
                f = {tv, scale3(cross3(hnv, tv), f.sigma), hnv, f.sigma};
            }
            V3 nm = f.n;
            V3 albedo = set3(d, mat.color);
            bool shared = false;  // both textures read through one set of probes and addresses
            if constexpr (Textured) {
                const V u = at(uLerp, b1, b2), w = at(vLerp, b1, b2);
                V dux = zero, dvx = zero, duy = zero, dvy = zero;
                if (readsFootprint(in.filter)) {
                    dux = hn::Mul(hn::Sub(hn::Set(d, ax.x), hn::Mul(u, vqx)), invQ);
                    dvx = hn::Mul(hn::Sub(hn::Set(d, ax.y), hn::Mul(w, vqx)), invQ);
                    duy = hn::Mul(hn::Sub(hn::Set(d, ay.x), hn::Mul(u, vqy)), invQ);
                    dvy = hn::Mul(hn::Sub(hn::Set(d, ay.y), hn::Mul(w, vqy)), invQ);
                }
                const V su = uvShift ? hn::Add(u, shiftU) : u, sw = uvShift ? hn::Add(w, shiftV) : w;
                if (uvOut) {
                    hn::Store(su, d, ua);
                    hn::Store(sw, d, va);
                    for (int i = 0; i < count; ++i) uvOut[k + i] = glm::vec2(ua[i], va[i]);
                }
                // The colour texture at the maps' own coordinates and footprint (texture.projection
                // uv, the same scale and offset: the floor, the cube, the drum) and of the normal
                // map's sizes: its lookup is the normal map's but for the texels.
                const auto same = [&](V a, V b) HWY_ATTR { return hn::AllTrue(d, hn::Eq(a, b)); };
                shared = shareable && same(su, mu) && same(sw, mv) &&
                         (!readsFootprint(in.filter) || (same(dux, mdux) && same(dvx, mdvx) && same(duy, mduy) && same(dvy, mdvy)));
                sample::Rgb<D> col;
                if (shared) {
                    sample::Rgb<D> texel;
                    sample::sample2(d, *st.texture, *ds.normalMap, in.filter, in.maxAnisotropy, su, sw, dux, dvx, duy, dvy, col, texel);
                    nm = mappedNormalLanes(d, ds, texel, f);
                } else {
                    col = sample::sample(d, *st.texture, in.filter, in.maxAnisotropy, su, sw, dux, dvx, duy, dvy);
                }
                albedo = {hn::Mul(albedo.x, col.r), hn::Mul(albedo.y, col.g), hn::Mul(albedo.z, col.b)};
            }
            if (ds.normalMap && !shared) {
                const sample::Rgb<D> texel = sample::sample(d, *ds.normalMap, in.filter, in.maxAnisotropy, mu, mv, mdux, mdvx, mduy, mdvy);
                nm = mappedNormalLanes(d, ds, texel, f);
            }

            V3 diffuse, specular;
            blinnPhong<Arith::Fused>(d, in.light, mat, world, nm, diffuse, specular);
            if (shadowed) {  // SPEC §9 at the interpolated normal, before the maps, as the scalar kernel
                const V3 pe = Height ? world : at3<Arith::Exact>(worldLerp, b1, b2);
                shadowTermsLanes(d, *in.shadow, ambient, pe, at3<Arith::Exact>(normalLerp, b1, b2), count, diffuse, specular);
            }
            if (st.vertexColors) {
                const V3 vc = at3<Arith::Fused>(colorLerp, b1, b2);
                diffuse = {hn::Mul(diffuse.x, vc.x), hn::Mul(diffuse.y, vc.y), hn::Mul(diffuse.z, vc.z)};
            }
            const V3 rgb = {madd<Arith::Fused>(albedo.x, diffuse.x, specular.x), madd<Arith::Fused>(albedo.y, diffuse.y, specular.y),
                            madd<Arith::Fused>(albedo.z, diffuse.z, specular.z)};
            storeColors(d, rgb, count, out + k);
        }
    }
}

template <bool Textured, bool List>
HWY_INLINE void detailByHeight(const ShadeInputs& in, const Triangle& t, const PixelRun* runs, int runCount,
                               const std::int32_t* xs, const std::int32_t* ys, int listCount, const RunTarget& target,
                               ShadeRunFn scalar) {
    if (in.states[t.state].detail->height) detailT<Textured, List, true>(in, t, runs, runCount, xs, ys, listCount, target, scalar);
    else detailT<Textured, List, false>(in, t, runs, runCount, xs, ys, listCount, target, scalar);
}

void detailRunsSimd(int textured, ShadeRunFn scalar, const ShadeInputs& in, const Triangle& t, const PixelRun* runs,
                    int count, const RunTarget& target) {
    if (textured) detailByHeight<true, false>(in, t, runs, count, nullptr, nullptr, 0, target, scalar);
    else detailByHeight<false, false>(in, t, runs, count, nullptr, nullptr, 0, target, scalar);
}

void detailPixelsSimd(int textured, ShadeRunFn scalar, const ShadeInputs& in, const Triangle& t, const std::int32_t* xs,
                      const std::int32_t* ys, int n, std::uint32_t* out, glm::vec2* uvOut) {
    if (textured) detailByHeight<true, true>(in, t, nullptr, 0, xs, ys, n, {out, uvOut, 0, 0}, scalar);
    else detailByHeight<false, true>(in, t, nullptr, 0, xs, ys, n, {out, uvOut, 0, 0}, scalar);
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texview {

HWY_EXPORT(detailRunsSimd);
HWY_EXPORT(detailPixelsSimd);

namespace {
template <bool Textured>
void detailRunsDispatched(const ShadeInputs& in, const Triangle& t, const PixelRun* runs, int count, const RunTarget& target) {
    static const ShadeRunFn scalar = detailShadeKernel(Textured ? TexKind::TriangleUv : TexKind::None).run;
    HWY_DYNAMIC_DISPATCH(detailRunsSimd)(Textured, scalar, in, t, runs, count, target);
}
template <bool Textured>
void detailPixelsDispatched(const ShadeInputs& in, const Triangle& t, const std::int32_t* xs, const std::int32_t* ys, int n,
                            std::uint32_t* out, glm::vec2* uvOut) {
    static const ShadeRunFn scalar = detailShadeKernel(Textured ? TexKind::TriangleUv : TexKind::None).run;
    HWY_DYNAMIC_DISPATCH(detailPixelsSimd)(Textured, scalar, in, t, xs, ys, n, out, uvOut);
}
}  // namespace

ShadeKernel selectSimdDetailKernel(TexKind kind) {
    ShadeKernel k = detailShadeKernel(kind);
    if (kind == TexKind::None) k.pixels = &detailPixelsDispatched<false>, k.runs = &detailRunsDispatched<false>;
    else if (kind == TexKind::TriangleUv) k.pixels = &detailPixelsDispatched<true>, k.runs = &detailRunsDispatched<true>;
    return k;
}

}  // namespace texview
#endif  // HWY_ONCE
