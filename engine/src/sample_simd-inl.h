// Texture sampling for a vector of pixels: nearest, bilinear and trilinear with the texels
// read from the flat mip chain (Texture::mipTables), each lane on its own level. Included once
// per Highway target from inside a HWY_NAMESPACE (Highway's -inl.h convention).
//
// What picks the texels is the scalar sampler's (texture.h) step for step: the texel cell with
// floor and the 1e9 guard, power-of-two wrapping, the footprint and the level from its exponent,
// so each lane reads the texels Texture::sample reads. The blends are fused multiply-adds, the
// trilinear weight's logarithm uses a refined reciprocal estimate and the result is scaled by
// 1/255 instead of divided (lighting_simd-inl.h, Arith::Fused): the colour is within a few units
// in the last place of the scalar one. Textures whose levels are not all powers of two wrap with
// a modulo; callers keep the scalar sampler for those (mipTables().pow2 is false).
#if defined(TEXVIEW_SAMPLE_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TEXVIEW_SAMPLE_SIMD_INL_H_
#undef TEXVIEW_SAMPLE_SIMD_INL_H_
#else
#define TEXVIEW_SAMPLE_SIMD_INL_H_
#endif

#include <hwy/highway.h>

#include <texview/texture.h>

#include "lighting_simd-inl.h"
#include "lookup_simd-inl.h"

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace sample {
namespace hn = hwy::HWY_NAMESPACE;

template <class D>
struct Rgb {
    hn::Vec<D> r, g, b;
};

// Bytes r, g, b of RGBA8 texels (red in the low byte) as floats.
template <class D, class VI>
HWY_INLINE Rgb<D> unpack(D d, VI t) {
    const hn::RebindToSigned<D> di;
    const VI byte = hn::Set(di, 255);
    return {hn::ConvertTo(d, hn::And(t, byte)), hn::ConvertTo(d, hn::And(hn::ShiftRight<8>(t), byte)),
            hn::ConvertTo(d, hn::And(hn::ShiftRight<16>(t), byte))};
}

// a + (b - a) * t per channel (lerpBytes), fused or as the scalar sampler rounds it.
template <Arith A = Arith::Fused, class D, class V>
HWY_INLINE Rgb<D> lerp(Rgb<D> a, Rgb<D> b, V t) {
    return {madd<A>(hn::Sub(b.r, a.r), t, a.r), madd<A>(hn::Sub(b.g, a.g), t, a.g), madd<A>(hn::Sub(b.b, a.b), t, a.b)};
}

// texelCell: floor(u * size - shift), with coordinates beyond 1e9 (or NaN) mapped to 0.
template <class D, class V>
HWY_INLINE void cell(D d, V u, V size, float shift, hn::Vec<hn::RebindToSigned<D>>& i, V& t) {
    const hn::RebindToSigned<D> di;
    const V f0 = hn::Sub(hn::Mul(u, size), hn::Set(d, shift));
    const V f = hn::IfThenElseZero(hn::Lt(hn::Abs(f0), hn::Set(d, 1.0e9f)), f0);
    const V fl = hn::Floor(f);
    t = hn::Sub(f, fl);
    i = hn::ConvertTo(di, fl);
}

// Each lane's level size and offset: broadcast where every lane is on one level (most
// vectors), gathered per lane otherwise. The anisotropic probes of a lane share their levels, so
// they look these up once.
template <class D>
struct LevelSize {
    hn::Vec<hn::RebindToSigned<D>> w, h, offset;
    hn::Vec<D> wF, hF;
};
template <class D, class VI>
HWY_INLINE LevelSize<D> levelSize(D d, const Texture& tex, VI level) {
    const hn::RebindToSigned<D> di;
    const Texture::MipTables& mt = tex.mipTables();
    const std::int32_t first = hn::GetLane(level);
    if (hn::AllTrue(di, hn::Eq(level, hn::Set(di, first)))) {
        const std::size_t l = std::size_t(first);
        return {hn::Set(di, mt.width[l]), hn::Set(di, mt.height[l]), hn::Set(di, mt.offset[l]), hn::Set(d, mt.widthF[l]),
                hn::Set(d, mt.heightF[l])};
    }
    return {hn::GatherIndex(di, mt.width.data(), level), hn::GatherIndex(di, mt.height.data(), level),
            hn::GatherIndex(di, mt.offset.data(), level), hn::GatherIndex(d, mt.widthF.data(), level),
            hn::GatherIndex(d, mt.heightF.data(), level)};
}

// The bilinear blend, in byte units, on each lane's level (power-of-two levels), of N textures
// of the same level sizes at once (texels[k]: each one's texelData): the addresses once, the
// texels and blends per texture.
template <int N, Arith A = Arith::Fused, class D, class V>
HWY_INLINE void bilinearBytesN(D d, const std::int32_t* const* texels, const LevelSize<D>& ls, V u, V v, Rgb<D>* out) {
    using VI = hn::Vec<hn::RebindToSigned<D>>;
    const hn::RebindToSigned<D> di;
    const VI w = ls.w, h = ls.h, offset = ls.offset;
    const V wF = ls.wF, hF = ls.hF;
    VI ix, iy;
    V tx, ty;
    cell(d, u, wF, 0.5f, ix, tx);
    cell(d, v, hF, 0.5f, iy, ty);
    const VI one = hn::Set(di, 1);
    const VI mx = hn::Sub(w, one), my = hn::Sub(h, one);
    const VI x0 = hn::And(ix, mx), x1 = hn::And(hn::Add(ix, one), mx);
    const VI row0 = hn::Add(offset, hn::Mul(hn::And(iy, my), w));
    const VI row1 = hn::Add(offset, hn::Mul(hn::And(hn::Add(iy, one), my), w));
#if HWY_TARGET != HWY_SCALAR
    const auto wraps = hn::Eq(x0, mx);
    const bool anyWraps = !hn::AllFalse(di, wraps);
#endif
    for (int k = 0; k < N; ++k) {
        // Texels x0 and x0 + 1 of a row in one 64-bit load (half the loads); where x0 is the level's
        // last column, x1 wraps to 0 and is gathered on its own. The pairs are scalar loads, not
        // gathers (lookup_simd-inl.h).
        VI t00, t01, t10, t11;
#if HWY_TARGET == HWY_SCALAR  // one lane: no halves to pair
        t00 = hn::GatherIndex(di, texels[k], hn::Add(row0, x0)), t01 = hn::GatherIndex(di, texels[k], hn::Add(row0, x1));
        t10 = hn::GatherIndex(di, texels[k], hn::Add(row1, x0)), t11 = hn::GatherIndex(di, texels[k], hn::Add(row1, x1));
#else
        lookup::pairs(di, texels[k], hn::Add(row0, x0), t00, t01);
        lookup::pairs(di, texels[k], hn::Add(row1, x0), t10, t11);
        if (anyWraps) {
            t01 = hn::IfThenElse(wraps, hn::GatherIndex(di, texels[k], hn::Add(row0, x1)), t01);
            t11 = hn::IfThenElse(wraps, hn::GatherIndex(di, texels[k], hn::Add(row1, x1)), t11);
        }
#endif
        const Rgb<D> c00 = unpack(d, t00), c01 = unpack(d, t01), c10 = unpack(d, t10), c11 = unpack(d, t11);
        out[k] = lerp<A>(lerp<A>(c00, c01, tx), lerp<A>(c10, c11, tx), ty);
    }
}
template <Arith A = Arith::Fused, class D, class V>
HWY_INLINE Rgb<D> bilinearBytes(D d, const Texture& tex, const LevelSize<D>& ls, V u, V v) {
    const std::int32_t* texels = reinterpret_cast<const std::int32_t*>(tex.texelData());
    Rgb<D> c;
    bilinearBytesN<1, A>(d, &texels, ls, u, v, &c);
    return c;
}
template <Arith A = Arith::Fused, class D, class V, class VI>
HWY_INLINE Rgb<D> bilinearBytes(D d, const Texture& tex, VI level, V u, V v) {
    return bilinearBytes<A>(d, tex, levelSize(d, tex, level), u, v);
}

// detail::log2Positive, lane by lane.
template <Arith A = Arith::Fused, class D, class V>
HWY_INLINE V log2Positive(D d, V x) {
    const hn::RebindToSigned<D> di;
    auto bits = hn::BitCast(di, x);
    const auto e = hn::ShiftRight<23>(hn::Sub(bits, hn::Set(di, 0x3f3504f3)));
    bits = hn::Sub(bits, hn::ShiftLeft<23>(e));
    const V m = hn::BitCast(d, bits), one = hn::Set(d, 1.0f);
    const V s = A == Arith::Exact ? hn::Div(hn::Sub(m, one), hn::Add(m, one))
                                  : hn::Mul(hn::Sub(m, one), reciprocal<A>(d, hn::Add(m, one)));
    const V s2 = hn::Mul(s, s);
    V poly = madd<A>(s2, hn::Set(d, 2.0f / 7.0f), hn::Set(d, 2.0f / 5.0f));
    poly = madd<A>(s2, poly, hn::Set(d, 2.0f / 3.0f));
    poly = madd<A>(s2, poly, hn::Set(d, 2.0f));
    const V lnM = hn::Mul(s, poly);
    return madd<A>(lnM, hn::Set(d, 1.44269504088896341f), hn::ConvertTo(d, e));
}

// Texture::mipBlend for a vector of squared footprints f2: magnified (or NaN) -> level 0,
// beyond the chain -> the last, otherwise floor(lod) from the exponent and the blend weight from
// the logarithm (0 outside the band).
template <class D>
struct MipBlend {
    hn::Vec<hn::RebindToSigned<D>> lo, hi;
    hn::Vec<D> t;
};
template <Arith A, class D, class V>
HWY_INLINE MipBlend<D> mipBlend(D d, const Texture& tex, V f2) {
    const hn::RebindToSigned<D> di;
    const auto magnified = hn::Not(hn::Gt(f2, hn::Set(d, 1.0f)));
    const auto beyond = hn::AndNot(magnified, hn::Not(hn::Lt(f2, hn::Set(d, tex.lastLevelFootprint2()))));
    const auto band = hn::Not(hn::Or(magnified, beyond));
    const auto l0 = hn::ShiftRight<1>(hn::Sub(hn::ShiftRight<23>(hn::BitCast(di, f2)), hn::Set(di, 127)));
    const V t = hn::Sub(hn::Mul(hn::Set(d, 0.5f), log2Positive<A>(d, f2)), hn::ConvertTo(d, l0));
    const auto last = hn::Set(di, tex.levels() - 1);
    const auto bandI = hn::RebindMask(di, band);
    const auto lo = hn::IfThenElse(bandI, l0, hn::IfThenElseZero(hn::RebindMask(di, beyond), last));
    const auto hi = hn::IfThenElse(bandI, hn::Add(l0, hn::Set(di, 1)), lo);
    return {lo, hi, hn::IfThenElseZero(band, t)};
}

// Texture::blendBytes: t = 0 gives the first level exactly (b - a is finite), as the scalar
// path's early return does; where every lane has t = 0 (magnified, beyond the chain, or on a
// level exactly) the second level is not read at all, the same bytes for half the lookups.
template <Arith A, class D, class V>
HWY_INLINE Rgb<D> blendBytes(D d, const Texture& tex, const MipBlend<D>& m, V u, V v) {
    const Rgb<D> a = bilinearBytes<A>(d, tex, m.lo, u, v);
    if (hn::AllTrue(d, hn::Eq(m.t, hn::Zero(d)))) return a;
    const Rgb<D> b = bilinearBytes<A>(d, tex, m.hi, u, v);
    return lerp<A>(a, b, m.t);
}
// The same with both levels' sizes looked up already; single: every lane has t = 0. N textures
// of the same level sizes (bilinearBytesN).
template <int N, Arith A, class D, class V>
HWY_INLINE void blendBytesN(D d, const std::int32_t* const* texels, const LevelSize<D>& lo, const LevelSize<D>& hi,
                            bool single, V t, V u, V v, Rgb<D>* out) {
    bilinearBytesN<N, A>(d, texels, lo, u, v, out);
    if (single) return;
    Rgb<D> b[N];
    bilinearBytesN<N, A>(d, texels, hi, u, v, b);
    for (int k = 0; k < N; ++k) out[k] = lerp<A>(out[k], b[k], t);
}

// Texture::footprint2: the squared length of the longer derivative, level-0 texels.
template <class D, class V>
HWY_INLINE V footprint2(D d, const Texture& tex, V dux, V dvx, V duy, V dvy) {
    const V w0 = hn::Set(d, tex.mipTables().widthF[0]), h0 = hn::Set(d, tex.mipTables().heightF[0]);
    const V ax = hn::Mul(dux, w0), ay = hn::Mul(dvx, h0), bx = hn::Mul(duy, w0), by = hn::Mul(dvy, h0);
    const V fa = hn::Add(hn::Mul(ax, ax), hn::Mul(ay, ay)), fb = hn::Add(hn::Mul(bx, bx), hn::Mul(by, by));
    return hn::IfThenElse(hn::Lt(fa, fb), fb, fa);  // std::max
}

// Texture::sampleAnisotropic, lane by lane, with the scalar sampler's operations in its order
// (Arith::Exact): the colours are the scalar ones bit for bit (simd_test.cpp). Each lane takes
// its own number of probes; the loop runs to the most any lane takes, the others adding nothing.
// A lane of one probe is sampleTrilinear: its own footprint, no step.
// N textures of tex's level sizes at once (texels[k]: each one's texelData): the probes, their
// levels and weights once, the texels and blends per texture.
template <int N, class D, class V>
HWY_INLINE void anisotropicBytesN(D d, const Texture& tex, const std::int32_t* const* texels, int maxAnisotropy, V u, V v,
                                  V dux, V dvx, V duy, V dvy, Rgb<D>* out) {
    const hn::RebindToSigned<D> di;
    const V w = hn::Set(d, tex.mipTables().widthF[0]), h = hn::Set(d, tex.mipTables().heightF[0]);
    const V ax = hn::Mul(dux, w), ay = hn::Mul(dvx, h), bx = hn::Mul(duy, w), by = hn::Mul(dvy, h);
    const V p = hn::Add(hn::Mul(ax, ax), hn::Mul(bx, bx)), q = hn::Add(hn::Mul(ax, ay), hn::Mul(bx, by));
    const V r = hn::Add(hn::Mul(ay, ay), hn::Mul(by, by));
    const V halfC = hn::Set(d, 0.5f), one = hn::Set(d, 1.0f), zero = hn::Zero(d);
    const V half = hn::Mul(halfC, hn::Sub(p, r));
    const V root = hn::Sqrt(hn::Add(hn::Mul(half, half), hn::Mul(q, q)));
    const V major2 = hn::Add(hn::Mul(halfC, hn::Add(p, r)), root);
    const auto finite = hn::And(hn::Gt(major2, one), hn::Lt(major2, hn::Set(d, 1.0e30f)));
    const V major = hn::Sqrt(major2);
    const V area = hn::Abs(hn::Sub(hn::Mul(ax, by), hn::Mul(ay, bx)));
    const auto thin = hn::Lt(area, major);
    const V ratio = hn::IfThenElse(thin, major, hn::Div(major2, area));
    const V maxF = hn::Set(d, float(maxAnisotropy));
    // n: ceil(ratio) below maxAnisotropy, else maxAnisotropy; 1 where the scalar sampler returns early.
    const V ratioC = hn::IfThenElse(hn::Lt(ratio, maxF), ratio, maxF);
    const auto probes = hn::And(finite, hn::Gt(ratio, hn::Set(d, 1.0f + 1.0f / 1024.0f)));
    const V nF0 = hn::IfThenElse(probes, ratioC, one);
    auto n = hn::ConvertTo(di, nF0);
    n = hn::IfThenElse(hn::RebindMask(di, hn::Lt(hn::ConvertTo(d, n), nF0)), hn::Add(n, hn::Set(di, 1)), n);
    const auto many = hn::RebindMask(d, hn::Gt(n, hn::Set(di, 1)));
    const V nF = hn::ConvertTo(d, n);
    const V width = hn::Div(major, nF);  // also the spacing
    const auto upper = hn::Ge(half, zero);
    const V ex = hn::IfThenElse(upper, hn::Add(half, root), q), ey = hn::IfThenElse(upper, q, hn::Sub(root, half));
    const V len2 = hn::Add(hn::Mul(ex, ex), hn::Mul(ey, ey));
    const auto axis = hn::Gt(len2, zero);
    const V k = hn::Div(width, hn::Sqrt(len2));
    const V sx = hn::IfThenElse(axis, hn::Mul(ex, k), width), sy = hn::IfThenElseZero(axis, hn::Mul(ey, k));
    const V stepU = hn::IfThenElseZero(many, hn::Div(sx, w)), stepV = hn::IfThenElseZero(many, hn::Div(sy, h));
    const V f2 = hn::IfThenElse(many, hn::Mul(width, width), footprint2(d, tex, dux, dvx, duy, dvy));

    const int most = int(hn::GetLane(hn::MaxOfLanes(di, n)));
    const auto nMinus1 = hn::Sub(n, hn::Set(di, 1));
    // One width a lane: its probes share their levels, their sizes and the blend weight.
    const MipBlend<D> m = mipBlend<Arith::Exact>(d, tex, f2);
    const bool single = hn::AllTrue(d, hn::Eq(m.t, zero));
    const LevelSize<D> lo = levelSize(d, tex, m.lo), hi = single ? lo : levelSize(d, tex, m.hi);
    Rgb<D> sum[N];
    for (int k = 0; k < N; ++k) sum[k] = {zero, zero, zero};
    for (int i = 0; i < most; ++i) {
        const V s = hn::Mul(halfC, hn::ConvertTo(d, hn::Sub(hn::Set(di, 2 * i), nMinus1)));
        Rgb<D> c[N];
        blendBytesN<N, Arith::Exact>(d, texels, lo, hi, single, m.t, hn::Add(u, hn::Mul(stepU, s)), hn::Add(v, hn::Mul(stepV, s)),
                                     c);
        const auto active = hn::RebindMask(d, hn::Lt(hn::Set(di, i), n));
        for (int k = 0; k < N; ++k)
            sum[k] = {hn::Add(sum[k].r, hn::IfThenElseZero(active, c[k].r)), hn::Add(sum[k].g, hn::IfThenElseZero(active, c[k].g)),
                      hn::Add(sum[k].b, hn::IfThenElseZero(active, c[k].b))};
    }
    for (int k = 0; k < N; ++k) out[k] = {hn::Div(sum[k].r, nF), hn::Div(sum[k].g, nF), hn::Div(sum[k].b, nF)};
}
template <class D, class V>
HWY_INLINE Rgb<D> anisotropicBytes(D d, const Texture& tex, int maxAnisotropy, V u, V v, V dux, V dvx, V duy, V dvy) {
    const std::int32_t* texels = reinterpret_cast<const std::int32_t*>(tex.texelData());
    Rgb<D> c;
    anisotropicBytesN<1>(d, tex, &texels, maxAnisotropy, u, v, dux, dvx, duy, dvy, &c);
    return c;
}

// Bilinear filtering on the base level, colours in [0,1]: sample's bilinear case, inlined into
// the kernels that sample (the study's scenes filter bilinearly, SPEC §7), where the call had
// cost the kernel a spill and reload of its live vectors around every vector of pixels.
template <class D, class V>
HWY_INLINE Rgb<D> bilinear(D d, const Texture& tex, V u, V v) {
    const hn::RebindToSigned<D> di;
    const V k = hn::Set(d, 1.0f / 255.0f);
    const Rgb<D> c = bilinearBytes(d, tex, hn::Zero(di), u, v);
    return {hn::Mul(c.r, k), hn::Mul(c.g, k), hn::Mul(c.b, k)};
}

// Nearest filtering's texel on the base level (power-of-two sides).
template <class D, class V>
HWY_INLINE hn::Vec<hn::RebindToSigned<D>> nearestIndex(D d, const Texture& tex, V u, V v) {
    const hn::RebindToSigned<D> di;
    const Texture::MipTables& mt = tex.mipTables();
    hn::Vec<decltype(di)> ix, iy;
    V tx, ty;
    cell(d, u, hn::Set(d, mt.widthF[0]), 0.0f, ix, tx);
    cell(d, v, hn::Set(d, mt.heightF[0]), 0.0f, iy, ty);
    const auto x = hn::And(ix, hn::Set(di, mt.width[0] - 1)), y = hn::And(iy, hn::Set(di, mt.height[0] - 1));
    return hn::Add(hn::Mul(y, hn::Set(di, mt.width[0])), x);
}

// The nearest texel of the base level, in byte units (Texture::sampleNearest's).
template <class D, class V>
HWY_INLINE Rgb<D> nearestBytes(D d, const Texture& tex, V u, V v) {
    const hn::RebindToSigned<D> di;
    const std::int32_t* texels = reinterpret_cast<const std::int32_t*>(tex.texelData());
    return unpack(d, hn::GatherIndex(di, texels, nearestIndex(d, tex, u, v)));
}

// Texture::sample for a vector of lanes, colours in [0,1]; requires mipTables().pow2. Out of
// line: one call a vector costs nothing measurable, and each kernel that samples no longer
// carries its own copy (compile time, shade_simd.cpp).
template <class D, class V>
HWY_NOINLINE Rgb<D> sample(D d, const Texture& tex, Filter filter, int maxAnisotropy, V u, V v, V dux, V dvx, V duy,
                           V dvy) {
    const hn::RebindToSigned<D> di;
    const V k = hn::Set(d, 1.0f / 255.0f);
    Rgb<D> c;
    if (filter == Filter::Nearest) {
        c = nearestBytes(d, tex, u, v);
    } else if (filter == Filter::Bilinear) {
        return bilinear(d, tex, u, v);
    } else if (filter == Filter::Anisotropic) {
        // Divided by 255 as the scalar sampler's unitFromBytes does.
        c = anisotropicBytes(d, tex, maxAnisotropy, u, v, dux, dvx, duy, dvy);
        const V k255 = hn::Set(d, 255.0f);
        return {hn::Div(c.r, k255), hn::Div(c.g, k255), hn::Div(c.b, k255)};
    } else {
        c = blendBytes<Arith::Fused>(d, tex, mipBlend<Arith::Fused>(d, tex, footprint2(d, tex, dux, dvx, duy, dvy)), u, v);
    }
    return {hn::Mul(c.r, k), hn::Mul(c.g, k), hn::Mul(c.b, k)};
}

// Whether two textures have the same levels (sizes and layout), so that sample2 reads both.
inline bool sameLevels(const Texture& a, const Texture& b) {
    return a.mipTables().width == b.mipTables().width && a.mipTables().height == b.mipTables().height;
}

// sample() of two textures with the same levels (sameLevels) at the same points: the footprint,
// the levels, the probes and the texel addresses once, the texels and blends twice; each colour
// is the one sample() gives bit for bit.
template <class D, class V>
HWY_NOINLINE void sample2(D d, const Texture& a, const Texture& b, Filter filter, int maxAnisotropy, V u, V v, V dux, V dvx,
                          V duy, V dvy, Rgb<D>& outA, Rgb<D>& outB) {
    const hn::RebindToSigned<D> di;
    const std::int32_t* texels[2] = {reinterpret_cast<const std::int32_t*>(a.texelData()),
                                     reinterpret_cast<const std::int32_t*>(b.texelData())};
    Rgb<D> c[2];
    if (filter == Filter::Nearest) {
        const auto at = nearestIndex(d, a, u, v);
        for (int k = 0; k < 2; ++k) c[k] = unpack(d, hn::GatherIndex(di, texels[k], at));
    } else if (filter == Filter::Bilinear) {
        bilinearBytesN<2>(d, texels, levelSize(d, a, hn::Zero(di)), u, v, c);
    } else if (filter == Filter::Anisotropic) {
        anisotropicBytesN<2>(d, a, texels, maxAnisotropy, u, v, dux, dvx, duy, dvy, c);
        const V k255 = hn::Set(d, 255.0f);
        outA = {hn::Div(c[0].r, k255), hn::Div(c[0].g, k255), hn::Div(c[0].b, k255)};
        outB = {hn::Div(c[1].r, k255), hn::Div(c[1].g, k255), hn::Div(c[1].b, k255)};
        return;
    } else {
        const MipBlend<D> m = mipBlend<Arith::Fused>(d, a, footprint2(d, a, dux, dvx, duy, dvy));
        const bool single = hn::AllTrue(d, hn::Eq(m.t, hn::Zero(d)));
        const LevelSize<D> lo = levelSize(d, a, m.lo), hi = single ? lo : levelSize(d, a, m.hi);
        blendBytesN<2, Arith::Fused>(d, texels, lo, hi, single, m.t, u, v, c);
    }
    const V k = hn::Set(d, 1.0f / 255.0f);
    outA = {hn::Mul(c[0].r, k), hn::Mul(c[0].g, k), hn::Mul(c[0].b, k)};
    outB = {hn::Mul(c[1].r, k), hn::Mul(c[1].g, k), hn::Mul(c[1].b, k)};
}

}  // namespace sample
}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#endif  // TEXVIEW_SAMPLE_SIMD_INL_H_
