// The SIMD shading kernels: the pixels of a run in vectors of 4 (SSE4), 8 (AVX2) or 16 (AVX-512)
// lanes, structure of arrays, compiled once per target by Highway and picked at run time
// (HWY_DYNAMIC_DISPATCH), so one binary uses the widest unit the CPU has.
//
// What chooses a texel or a noise cell (the barycentrics, the texture coordinates and their
// derivatives, the object-space point, the mip level) is computed with the scalar kernel's
// floating-point operations in its order, so every lane reads the texels and cells the scalar
// kernel reads. What only blends and lights (the normal, Blinn-Phong, the texel blends, the
// noise's interpolation, the colour) uses fused multiply-adds and refined reciprocal estimates
// (Arith::Fused, lighting_simd-inl.h): a colour differs from the scalar kernel's by at most one
// step of 1/255 (a rounding that falls the other way), which simd_test.cpp checks on every
// target; of default.json's 921 600 pixels 19 differ, none by more. Texels
// are read per lane from the flat mip chain (sample_simd-inl.h); a texture with a level that
// is not a power of two is sampled lane by lane with the scalar sampler. A per-pixel projection
// (planar, cylindrical, spherical) computes its coordinates in vectors too (projectLanes), but
// for nearest filtering of the angular ones, which keeps libm lane by lane. The per-pixel noise bump
// and the procedural textures' lattice noise run in vectors too, one pixel per lane
// (bump_field.h, procedural_noise.h), and so do the patterns built on them (finishProceduralLanes).
// Filtered over the pixel's footprint (render.procedural_filter), the noise's octaves are
// weighted in vectors too, and so are the checker's, the stripes' and the dots' box filters (bit
// for bit, double where the scalar code is); marble's veins and wood's rings filter lane by lane
// with the scalar code. The vector kernel of surface detail (detailT) is shade_detail_simd.cpp's;
// the blends and the colour packing both use are in shade_simd-inl.h.
// with the scalar code. Shadowed draws (light.shadows, DrawState::shadowed) look the cube map up
// per lane (visibilityOf): hard, PCF and PCSS lookups inside one face in vectors, bit for bit the scalar
// lookup's vis, the rest lane by lane with the scalar code.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "shade_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "bump_field.h"
#include "lighting_simd-inl.h"
#include "lookup_simd-inl.h"
#include "procedural_noise.h"
#include "sample_simd-inl.h"
#include "shade_simd-inl.h"
#include "shade_simd.h"
#include "surface_detail.h"
#include "shadow.h"
#include "texcoord.h"

#include <texview/texture.h>

#include <cstring>
#include <limits>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ---------------------------------------------------------------------------------------------
// The noise bump (bumpGradient and perturbNormal, procedural.cpp) with one pixel per lane: every
// lane performs the scalar functions' operations in their order, so the normals are the same bits.
// The noise functions here and below are out of line (HWY_NOINLINE), called once a vector:
// inlined into each of the 32 kernel instantiations they made this file take 4 min 40 s to
// compile under ASan, for no measurable speed.

// Gradient component `axis` of the lattice gradients with indices idx (0-15), from two 16-bit
// masks per axis: bit i set where gradient i's component is non-zero, and where it is -1.
constexpr std::int32_t gradientMask(int axis, float value) {
    std::int32_t m = 0;
    for (int i = 0; i < 16; ++i)
        if (value == 0 ? bump::kGradients[i][axis] != 0 : bump::kGradients[i][axis] == value) m |= 1 << i;
    return m;
}
HWY_INLINE V latticeGradient(D d, VI idx, int axis) {
    const DI di;
    constexpr std::int32_t nonZero[3] = {gradientMask(0, 0), gradientMask(1, 0), gradientMask(2, 0)};
    constexpr std::int32_t negative[3] = {gradientMask(0, -1), gradientMask(1, -1), gradientMask(2, -1)};
    const VI bit = hn::Set(di, 1);
    const VI isSet = hn::And(hn::Set(di, nonZero[axis]) >> idx, bit);
    const VI isNegative = hn::And(hn::Set(di, negative[axis]) >> idx, bit);
    return hn::ConvertTo(d, hn::Sub(isSet, hn::Add(isNegative, isNegative)));
}

HWY_INLINE VI finalizeHash(VI h) {
    const DI di;
    h = hn::Xor(h, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(hn::RebindToUnsigned<DI>(), h))));
    h = hn::Mul(h, hn::Set(di, std::int32_t(bump::kFinalMul1)));
    h = hn::Xor(h, hn::BitCast(di, hn::ShiftRight<15>(hn::BitCast(hn::RebindToUnsigned<DI>(), h))));
    h = hn::Mul(h, hn::Set(di, std::int32_t(bump::kFinalMul2)));
    return hn::Xor(h, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(hn::RebindToUnsigned<DI>(), h))));
}

// gradientNoise(q).gradient (procedural.cpp).
HWY_NOINLINE V3 noiseGradient(D d, V3 q) {
    const DI di;
    const V one = hn::Set(d, 1.0f);
    const V fx = hn::Floor(q.x), fy = hn::Floor(q.y), fz = hn::Floor(q.z);
    const VI ix = hn::ConvertTo(di, fx), iy = hn::ConvertTo(di, fy), iz = hn::ConvertTo(di, fz);
    const V3 f = {hn::Sub(q.x, fx), hn::Sub(q.y, fy), hn::Sub(q.z, fz)};
    // u = f * f * f * (f * (f * 6 - 15) + 10), du = 30 * f * f * (f * (f - 2) + 1), per component.
    const auto fade = [&](V t) {
        return hn::Mul(hn::Mul(hn::Mul(t, t), t),
                       hn::Add(hn::Mul(t, hn::Sub(hn::Mul(t, hn::Set(d, 6.0f)), hn::Set(d, 15.0f))), hn::Set(d, 10.0f)));
    };
    const auto fadeSlope = [&](V t) {
        return hn::Mul(hn::Mul(hn::Mul(hn::Set(d, 30.0f), t), t), hn::Add(hn::Mul(t, hn::Sub(t, hn::Set(d, 2.0f))), one));
    };
    const V ux = fade(f.x), uy = fade(f.y), uz = fade(f.z);
    const V dux = fadeSlope(f.x), duy = fadeSlope(f.y), duz = fadeSlope(f.z);

    const VI hx = hn::Mul(ix, hn::Set(di, std::int32_t(bump::kHashX)));
    const VI hy = hn::Mul(iy, hn::Set(di, std::int32_t(bump::kHashY)));
    const VI hz = hn::Mul(iz, hn::Set(di, std::int32_t(bump::kHashZ)));
    // Corner c = x + 2y + 4z: its value n and gradient g.
    V n[8], gx[8], gy[8], gz[8];
    for (int c = 0; c < 8; ++c) {
        const int cx = c & 1, cy = (c >> 1) & 1, cz = c >> 2;
        const VI h = hn::Xor(hn::Xor(cx ? hn::Add(hx, hn::Set(di, std::int32_t(bump::kHashX))) : hx,
                                     cy ? hn::Add(hy, hn::Set(di, std::int32_t(bump::kHashY))) : hy),
                             cz ? hn::Add(hz, hn::Set(di, std::int32_t(bump::kHashZ))) : hz);
        const VI idx = hn::And(finalizeHash(h), hn::Set(di, 15));
        gx[c] = latticeGradient(d, idx, 0);
        gy[c] = latticeGradient(d, idx, 1);
        gz[c] = latticeGradient(d, idx, 2);
        const V dx = cx ? hn::Sub(f.x, one) : f.x, dy = cy ? hn::Sub(f.y, one) : f.y, dz = cz ? hn::Sub(f.z, one) : f.z;
        n[c] = hn::Add(hn::Add(hn::Mul(gx[c], dx), hn::Mul(gy[c], dy)), hn::Mul(gz[c], dz));
    }
    // The coefficients k0..k7 of value = k0 + k1 u + k2 v + k3 w + k4 uv + k5 vw + k6 wu + k7 uvw,
    // for n and for each component of g.
    struct K {
        V k[8];
    };
    const auto coefficients = [&](const V* v) {
        K r;
        r.k[0] = v[0];
        r.k[1] = hn::Sub(v[1], v[0]);
        r.k[2] = hn::Sub(v[2], v[0]);
        r.k[3] = hn::Sub(v[4], v[0]);
        r.k[4] = hn::Add(hn::Sub(hn::Sub(v[0], v[1]), v[2]), v[3]);
        r.k[5] = hn::Add(hn::Sub(hn::Sub(v[0], v[2]), v[4]), v[6]);
        r.k[6] = hn::Add(hn::Sub(hn::Sub(v[0], v[1]), v[4]), v[5]);
        V k7 = hn::Add(hn::Neg(v[0]), v[1]);
        k7 = hn::Sub(hn::Add(k7, v[2]), v[3]);
        k7 = hn::Sub(hn::Add(k7, v[4]), v[5]);
        r.k[7] = hn::Add(hn::Sub(k7, v[6]), v[7]);
        return r;
    };
    const V uxy = hn::Mul(ux, uy), uyz = hn::Mul(uy, uz), uzx = hn::Mul(uz, ux), uxyz = hn::Mul(uxy, uz);
    const auto sum = [&](const K& c) {
        V r = hn::Add(c.k[0], hn::Mul(c.k[1], ux));
        r = hn::Add(r, hn::Mul(c.k[2], uy));
        r = hn::Add(r, hn::Mul(c.k[3], uz));
        r = hn::Add(r, hn::Mul(c.k[4], uxy));
        r = hn::Add(r, hn::Mul(c.k[5], uyz));
        r = hn::Add(r, hn::Mul(c.k[6], uzx));
        return hn::Add(r, hn::Mul(c.k[7], uxyz));
    };
    const K kn = coefficients(n);
    const V* k = kn.k;
    const V sx = sum(coefficients(gx)), sy = sum(coefficients(gy)), sz = sum(coefficients(gz));
    // + du * (k1 + k4 v + k6 w + k7 v w, k2 + k5 w + k4 u + k7 w u, k3 + k6 u + k5 v + k7 u v)
    const V ex = hn::Add(hn::Add(hn::Add(k[1], hn::Mul(k[4], uy)), hn::Mul(k[6], uz)), hn::Mul(hn::Mul(k[7], uy), uz));
    const V ey = hn::Add(hn::Add(hn::Add(k[2], hn::Mul(k[5], uz)), hn::Mul(k[4], ux)), hn::Mul(hn::Mul(k[7], uz), ux));
    const V ez = hn::Add(hn::Add(hn::Add(k[3], hn::Mul(k[6], ux)), hn::Mul(k[5], uy)), hn::Mul(hn::Mul(k[7], ux), uy));
    return {hn::Add(sx, hn::Mul(dux, ex)), hn::Add(sy, hn::Mul(duy, ey)), hn::Add(sz, hn::Mul(duz, ez))};
}

// boundLattice(p * frequency) (procedural.cpp), for finite p.
HWY_INLINE V3 latticePoint(D d, V3 p, float frequency) {
    const V lim = hn::Set(d, bump::kMaxLattice), negLim = hn::Set(d, -bump::kMaxLattice), fr = hn::Set(d, frequency);
    const auto bound = [&](V v) { return hn::Min(hn::Max(hn::Mul(v, fr), negLim), lim); };
    return {bound(p.x), bound(p.y), bound(p.z)};
}

// octaveWeight (procedural.cpp), 1 - smoothstep(kOctaveFadeStart, kOctaveFadeEnd, cells), with its operations.
HWY_INLINE V octaveWeightLanes(D d, V cells) {
    const V one = hn::Set(d, 1.0f);
    const V t = hn::Min(hn::Max(hn::Div(hn::Sub(cells, hn::Set(d, kOctaveFadeStart)),
                                        hn::Set(d, kOctaveFadeEnd - kOctaveFadeStart)),
                                hn::Zero(d)),
                        one);
    return hn::Sub(one, hn::Mul(hn::Mul(t, t), hn::Sub(hn::Set(d, 3.0f), hn::Mul(hn::Set(d, 2.0f), t))));
}

// perturbNormal(n, normalFromObject * bumpGradient(p, frequency), amplitude), amplitude > 0;
// Filtered: bumpGradient(p, frequency, footprint), `cells` its footprintCells. From the
// gradient on, Fused (the shade kernels), or Exact: perturbNormal's operations in order, the
// normal bit for bit (the detail kernel, where it steers the parallax march).
template <bool Filtered, Arith A = Arith::Fused>
HWY_NOINLINE V3 bumpNormal(D d, V3 p, V3 n, const glm::mat3& normalFromObject, float frequency, float amplitude,
                           V cells) {
    const V3 q = latticePoint(d, p, frequency);
    const V two = hn::Set(d, 2.0f);
    const V3 q2 = {hn::Add(hn::Mul(q.x, two), hn::Set(d, bump::kOctaveShift.x)),
                   hn::Add(hn::Mul(q.y, two), hn::Set(d, bump::kOctaveShift.y)),
                   hn::Add(hn::Mul(q.z, two), hn::Set(d, bump::kOctaveShift.z))};
    V3 g1, g2;
    if constexpr (Filtered) {  // each octave weighted; one that every lane fades out is not computed
        const V zero = hn::Zero(d);
        const V w0 = octaveWeightLanes(d, cells), w1 = octaveWeightLanes(d, hn::Mul(cells, two));
        g1 = g2 = {zero, zero, zero};
        if (!hn::AllFalse(d, hn::Gt(w0, zero))) {
            const V3 g = noiseGradient(d, q);
            g1 = {hn::Mul(g.x, w0), hn::Mul(g.y, w0), hn::Mul(g.z, w0)};
        }
        if (!hn::AllFalse(d, hn::Gt(w1, zero))) {
            const V3 g = noiseGradient(d, q2);
            g2 = {hn::Mul(g.x, w1), hn::Mul(g.y, w1), hn::Mul(g.z, w1)};
        }
    } else {
        (void)cells;
        g1 = noiseGradient(d, q), g2 = noiseGradient(d, q2);
    }
    const V scale = hn::Set(d, frequency * bump::kNorm);
    const V3 g0 = {hn::Mul(hn::Add(g1.x, g2.x), scale), hn::Mul(hn::Add(g1.y, g2.y), scale),
                   hn::Mul(hn::Add(g1.z, g2.z), scale)};
    // glm's mat3 * vec3: row r is m[0][r] x + m[1][r] y + m[2][r] z.
    const glm::mat3& m = normalFromObject;
    if constexpr (A == Arith::Exact) {
        const auto row = [&](int r) {
            return hn::Add(hn::Add(hn::Mul(hn::Set(d, m[0][r]), g0.x), hn::Mul(hn::Set(d, m[1][r]), g0.y)),
                           hn::Mul(hn::Set(d, m[2][r]), g0.z));
        };
        const V3 g = {row(0), row(1), row(2)};
        const V gn = dot3<Arith::Exact>(g, n);
        const V amp = hn::Set(d, amplitude);
        const V3 bent = {hn::Sub(n.x, hn::Mul(amp, hn::Sub(g.x, hn::Mul(gn, n.x)))),
                         hn::Sub(n.y, hn::Mul(amp, hn::Sub(g.y, hn::Mul(gn, n.y)))),
                         hn::Sub(n.z, hn::Mul(amp, hn::Sub(g.z, hn::Mul(gn, n.z))))};
        const V len2 = dot3<Arith::Exact>(bent, bent);
        const auto keep = hn::Not(hn::Gt(len2, hn::Set(d, 1.0e-20f)));
        const V len = hn::Sqrt(len2);
        return {hn::IfThenElse(keep, n.x, hn::Div(bent.x, len)), hn::IfThenElse(keep, n.y, hn::Div(bent.y, len)),
                hn::IfThenElse(keep, n.z, hn::Div(bent.z, len))};
    }
    // From the gradient on the normal is only shaded: fused arithmetic (lighting_simd-inl.h).
    const auto row = [&](int r) {
        return hn::MulAdd(hn::Set(d, m[2][r]), g0.z, hn::MulAdd(hn::Set(d, m[1][r]), g0.y, hn::Mul(hn::Set(d, m[0][r]), g0.x)));
    };
    const V3 g = {row(0), row(1), row(2)};
    const V gn = dot3<Arith::Fused>(g, n);
    const V3 tangential = {hn::NegMulAdd(gn, n.x, g.x), hn::NegMulAdd(gn, n.y, g.y), hn::NegMulAdd(gn, n.z, g.z)};
    const V amp = hn::Set(d, amplitude);
    const V3 bent = {hn::NegMulAdd(amp, tangential.x, n.x), hn::NegMulAdd(amp, tangential.y, n.y),
                     hn::NegMulAdd(amp, tangential.z, n.z)};
    const V len2 = dot3<Arith::Fused>(bent, bent);
    const auto keep = hn::Not(hn::Gt(len2, hn::Set(d, 1.0e-20f)));
    const V inv = reciprocalSqrt<Arith::Fused>(d, len2);
    return {hn::IfThenElse(keep, n.x, hn::Mul(bent.x, inv)), hn::IfThenElse(keep, n.y, hn::Mul(bent.y, inv)),
            hn::IfThenElse(keep, n.z, hn::Mul(bent.z, inv))};
}

// ---------------------------------------------------------------------------------------------
// The procedural textures' lattice noise (procedural_noise.h) with one pixel per lane: stb_perlin's
// noise, turbulence and fbm, every lane performing their operations in their order.

// stb_perlin_noise3_internal(x, y, z, 0, 0, 0, seed) (perlinNoise in procedural.cpp).
HWY_NOINLINE V perlinLanes(D d, V x, V y, V z, int seed) {
    const DI di;
    const std::int32_t* perm = perlinPermutation();
    const std::int32_t* gradIdx = perlinGradientIndex();
    const VI oneI = hn::Set(di, 1), mask = hn::Set(di, 255);
    // stb__perlin_fastfloor: truncate, one less where that rounded up.
    const auto fastFloor = [&](V a) {
        const VI ai = hn::ConvertTo(di, a);
        return hn::IfThenElse(hn::RebindMask(di, hn::Lt(a, hn::ConvertTo(d, ai))), hn::Sub(ai, oneI), ai);
    };
    const VI px = fastFloor(x), py = fastFloor(y), pz = fastFloor(z);
    const VI x0 = hn::And(px, mask), x1 = hn::And(hn::Add(px, oneI), mask);
    const VI y0 = hn::And(py, mask), y1 = hn::And(hn::Add(py, oneI), mask);
    const VI z0 = hn::And(pz, mask), z1 = hn::And(hn::Add(pz, oneI), mask);
    x = hn::Sub(x, hn::ConvertTo(d, px));
    y = hn::Sub(y, hn::ConvertTo(d, py));
    z = hn::Sub(z, hn::ConvertTo(d, pz));
    // stb__perlin_ease(a): ((a * 6 - 15) * a + 10) * a * a * a. From here on the noise is only
    // blended (every cell is chosen), so the arithmetic is fused.
    const auto ease = [&](V a) {
        const V e = hn::MulAdd(hn::MulSub(a, hn::Set(d, 6.0f), hn::Set(d, 15.0f)), a, hn::Set(d, 10.0f));
        return hn::Mul(hn::Mul(hn::Mul(e, a), a), a);
    };
    const V u = ease(x), v = ease(y), w = ease(z);
    // table[i0] and table[i1], where i1 is i0 + 1 or wrapped to i0 - 255: both tables repeat
    // with period 256 over their 512 entries, so table[i1] is table[i0 + 1], and the two are
    // one 64-bit load (lookup_simd-inl.h; i0 + 1 is at most 511).
    const auto neighbours = [&](const std::int32_t* table, VI i0, VI i1, VI& a, VI& b) HWY_ATTR {
#if HWY_TARGET == HWY_SCALAR
        a = hn::GatherIndex(di, table, i0), b = hn::GatherIndex(di, table, i1);
#else
        (void)i1;
        lookup::pairs(di, table, i0, a, b);
#endif
    };
    const VI vseed = hn::Set(di, seed);
    VI r0, r1, r00, r01, r10, r11;
    neighbours(perm, hn::Add(x0, vseed), hn::Add(x1, vseed), r0, r1);
    neighbours(perm, hn::Add(r0, y0), hn::Add(r0, y1), r00, r01);
    neighbours(perm, hn::Add(r1, y0), hn::Add(r1, y1), r10, r11);
    const V one = hn::Set(d, 1.0f);
    const V xm = hn::Sub(x, one), ym = hn::Sub(y, one), zm = hn::Sub(z, one);
    // stb__perlin_grad: g.x * x + g.y * y + g.z * z for the corner's gradient.
    const auto grad = [&](VI idx, V gxOff, V gyOff, V gzOff) {
        return hn::MulAdd(latticeGradient(d, idx, 2), gzOff,
                          hn::MulAdd(latticeGradient(d, idx, 1), gyOff, hn::Mul(latticeGradient(d, idx, 0), gxOff)));
    };
    // The corners' gradient indices, z0 and z1 of each (x, y) corner as neighbours.
    VI g[8];
    neighbours(gradIdx, hn::Add(r00, z0), hn::Add(r00, z1), g[0], g[1]);
    neighbours(gradIdx, hn::Add(r01, z0), hn::Add(r01, z1), g[2], g[3]);
    neighbours(gradIdx, hn::Add(r10, z0), hn::Add(r10, z1), g[4], g[5]);
    neighbours(gradIdx, hn::Add(r11, z0), hn::Add(r11, z1), g[6], g[7]);
    const V n000 = grad(g[0], x, y, z), n001 = grad(g[1], x, y, zm);
    const V n010 = grad(g[2], x, ym, z), n011 = grad(g[3], x, ym, zm);
    const V n100 = grad(g[4], xm, y, z), n101 = grad(g[5], xm, y, zm);
    const V n110 = grad(g[6], xm, ym, z), n111 = grad(g[7], xm, ym, zm);
    const auto lerp = [](V a, V b, V t) { return hn::MulAdd(hn::Sub(b, a), t, a); };
    const V n00 = lerp(n000, n001, w), n01 = lerp(n010, n011, w), n10 = lerp(n100, n101, w), n11 = lerp(n110, n111, w);
    const V n0 = lerp(n00, n01, v), n1 = lerp(n10, n11, v);
    return lerp(n0, n1, u);
}

// fbm (Turbulence false) or turbulence (true) of procedural.cpp, normalised as there. Filtered:
// the octaves weighted by the footprint of `cells` (octaveWeight), a faded one giving way to its
// mean; an octave every lane fades out is not computed.
template <bool Turbulence, bool Filtered>
HWY_INLINE V octaveSum(D d, V3 q, int octaves, V cells) {
    float frequency = 1.0f, amplitude = 1.0f;
    V sum = hn::Zero(d);
    for (int i = 0; i < octaves; ++i) {
        const V f = hn::Set(d, frequency);
        if constexpr (Filtered) {
            const V w = octaveWeightLanes(d, hn::Mul(cells, f));
            const bool live = !hn::AllFalse(d, hn::Gt(w, hn::Zero(d)));
            if (!live && !Turbulence) break;  // the later octaves are finer still
            if (live) {
                const V r = perlinLanes(d, hn::Mul(q.x, f), hn::Mul(q.y, f), hn::Mul(q.z, f), i);
                sum = hn::MulAdd(Turbulence ? hn::Abs(r) : r, hn::Mul(hn::Set(d, amplitude), w), sum);
            }
            if (Turbulence)
                sum = hn::MulAdd(hn::Set(d, kMeanAbsNoise), hn::Mul(hn::Set(d, amplitude), hn::Sub(hn::Set(d, 1.0f), w)), sum);
        } else {
            (void)cells;
            const V r = perlinLanes(d, hn::Mul(q.x, f), hn::Mul(q.y, f), hn::Mul(q.z, f), i);
            sum = hn::MulAdd(Turbulence ? hn::Abs(r) : r, hn::Set(d, amplitude), sum);  // |r a| = |r| a
        }
        frequency *= 2.0f;
        amplitude *= 0.5f;
    }
    return hn::Mul(sum, hn::Set(d, 1.0f / (2.0f * (1.0f - 1.0f / float(1 << octaves)))));
}

// proceduralNoise(params, p) for the lanes' points p: into a[] and b[]; Filtered:
// proceduralNoise(params, p, cells).
template <bool Filtered>
HWY_NOINLINE void proceduralNoiseLanes(D d, const ProceduralParams& params, V3 p, V cells, float* a, float* b) {
    const V3 q = latticePoint(d, p, params.frequency);
    const int octaves = std::clamp(params.octaves, 1, 12);
    const auto scaled = [&](float k) { return V3{hn::Mul(q.x, hn::Set(d, k)), hn::Mul(q.y, hn::Set(d, k)), hn::Mul(q.z, hn::Set(d, k))}; };
    const auto times = [&](float k) HWY_ATTR { return hn::Mul(cells, hn::Set(d, k)); };
    switch (params.function) {
    case ProceduralFunction::Marble: {
        hn::Store(octaveSum<true, Filtered>(d, scaled(0.5f), octaves, times(0.5f)), d, a);
        const V3 c = scaled(0.75f);
        const V3 shifted = {hn::Add(c.x, hn::Set(d, kMarbleCloudShift.x)), hn::Add(c.y, hn::Set(d, kMarbleCloudShift.y)),
                            hn::Add(c.z, hn::Set(d, kMarbleCloudShift.z))};
        hn::Store(octaveSum<false, Filtered>(d, shifted, std::min(octaves, 3), times(0.75f)), d, b);
        break;
    }
    case ProceduralFunction::Wood: {
        hn::Store(octaveSum<false, Filtered>(d, {q.x, q.y, hn::Mul(q.z, hn::Set(d, 0.25f))}, octaves, cells), d, a);
        const V grain = Filtered ? octaveWeightLanes(d, times(8.0f)) : hn::Set(d, 1.0f);
        if (Filtered && hn::AllFalse(d, hn::Gt(grain, hn::Zero(d)))) {
            hn::Store(hn::Zero(d), d, b);
            break;
        }
        const V n = perlinLanes(d, hn::Mul(q.x, hn::Set(d, 8.0f)), hn::Mul(q.y, hn::Set(d, 8.0f)),
                                hn::Mul(q.z, hn::Set(d, 0.5f)), 0);
        hn::Store(Filtered ? hn::Mul(n, grain) : n, d, b);
        break;
    }
    case ProceduralFunction::Noise:
        hn::Store(octaveSum<false, Filtered>(d, q, octaves, cells), d, a);
        hn::Store(hn::Zero(d), d, b);
        break;
    default: break;
    }
}

// finishProcedural (procedural.cpp) for the lanes' points p and noise (na, nb). Checker, stripes
// and dots choose their cells with the scalar functions' operations; marble, wood and noise only
// blend, fused, with Highway's sine (a few units in the last place from libm's sinf).
HWY_NOINLINE V3 finishProceduralLanes(D d, const ProceduralParams& params, V3 p, V na, V nb) {
    const DI di;
    const V3 q = latticePoint(d, p, params.frequency);
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0f), half = hn::Set(d, 0.5f), bias = hn::Set(d, kCellBias);
    const auto clamp01 = [&](V x) HWY_ATTR { return glmMin(glmMax(x, zero), one); };
    const auto smoothstep = [&](float e0, float e1, V x) HWY_ATTR {  // procedural.cpp's
        const V t = clamp01(hn::Mul(hn::Sub(x, hn::Set(d, e0)), hn::Set(d, 1.0f / (e1 - e0))));
        return hn::Mul(hn::Mul(t, t), hn::NegMulAdd(hn::Set(d, 2.0f), t, hn::Set(d, 3.0f)));
    };
    const auto choose = [&](auto first) HWY_ATTR {  // color0 where `first`, else color1
        return V3{hn::IfThenElse(first, hn::Set(d, params.color0.x), hn::Set(d, params.color1.x)),
                  hn::IfThenElse(first, hn::Set(d, params.color0.y), hn::Set(d, params.color1.y)),
                  hn::IfThenElse(first, hn::Set(d, params.color0.z), hn::Set(d, params.color1.z))};
    };
    V s = zero;  // the ramp position (mixColor)
    switch (params.function) {
    case ProceduralFunction::Checker: {
        const auto cell = [&](V x) HWY_ATTR { return hn::ConvertTo(di, hn::Floor(hn::Add(x, bias))); };
        const VI parity = hn::Add(hn::Add(cell(q.x), cell(q.y)), cell(q.z));
        return choose(hn::RebindMask(d, hn::Eq(hn::And(parity, hn::Set(di, 1)), hn::Zero(di))));
    }
    case ProceduralFunction::Stripes: {
        const V t = hn::Add(q.x, bias);
        return choose(hn::Lt(hn::Sub(t, hn::Floor(t)), half));
    }
    case ProceduralFunction::Marble: {
        const V phase = hn::MulAdd(hn::Set(d, params.turbulence * 1.5f), na, hn::Mul(half, q.x));
        // Highway's sine can come out a unit in the last place above 1, which would make the
        // halo's square root NaN: the trough stops at 0, where libm's sine puts it.
        const V trough = hn::Max(hn::Sub(one, hn::Abs(hn::Sin(d, hn::Mul(hn::Set(d, kPi), phase)))), zero);
        const V trough2 = hn::Mul(trough, trough);
        const V vein = hn::Mul(hn::Mul(trough2, trough2), trough);  // (1 - |sin|)^5
        const V halo = hn::Mul(trough, hn::Sqrt(trough));           // (1 - |sin|)^1.5
        const V cloud = hn::MulAdd(half, nb, half);
        s = hn::MulAdd(hn::Set(d, 0.85f), vein, hn::MulAdd(hn::Set(d, 0.2f), halo, hn::Mul(hn::Set(d, 0.15f), cloud)));
        break;
    }
    case ProceduralFunction::Wood: {
        const V3 pb = latticePoint(d, p, 1.0f);
        const V r = hn::Sqrt(hn::MulAdd(pb.y, pb.y, hn::Mul(pb.x, pb.x)));
        const V phase = hn::MulAdd(hn::Set(d, params.turbulence * 0.4f), na, hn::Mul(hn::Set(d, params.rings), r));
        const V t = hn::Sub(phase, hn::Floor(phase));
        const V rise = hn::Mul(t, hn::Set(d, 1.0f / kWoodFall));
        const V rise2 = hn::Mul(rise, rise);
        const V early = hn::MulAdd(hn::Set(d, 0.75f), hn::Mul(rise2, rise2), hn::Mul(hn::Set(d, 0.25f), smoothstep(0.8f, 1.0f, rise)));
        const V fall = hn::Mul(hn::Sub(one, t), hn::Set(d, 1.0f / (1.0f - kWoodFall)));
        const V ring = hn::IfThenElse(hn::Lt(t, hn::Set(d, kWoodFall)), early, fall);
        s = hn::MulAdd(hn::Set(d, 0.06f), nb, hn::MulAdd(hn::Set(d, 0.8f), ring, hn::Set(d, 0.1f)));
        break;
    }
    case ProceduralFunction::Noise: s = hn::MulAdd(hn::Set(d, 0.9f), na, half); break;
    case ProceduralFunction::Dots: {
        const V3 c = {hn::Sub(q.x, hn::Floor(hn::Add(q.x, half))), hn::Sub(q.y, hn::Floor(hn::Add(q.y, half))),
                      hn::Sub(q.z, hn::Floor(hn::Add(q.z, half)))};
        const V dist = hn::Sqrt(dot3<Arith::Fused>(c, c));
        s = hn::Sub(one, smoothstep(params.radius - kDotEdge, params.radius + kDotEdge, dist));
        break;
    }
    }
    s = clamp01(s);
    return {hn::MulAdd(hn::Set(d, params.color1.x - params.color0.x), s, hn::Set(d, params.color0.x)),
            hn::MulAdd(hn::Set(d, params.color1.y - params.color0.y), s, hn::Set(d, params.color0.y)),
            hn::MulAdd(hn::Set(d, params.color1.z - params.color0.z), s, hn::Set(d, params.color0.z))};
}

// atan2(y, x) from Highway's Atan on min/max of |x| and |y| (within a few units in the last place
// of libm's), with atan2's signs and quadrants: (0, 0) gives 0 or pi.
HWY_INLINE V atan2Lanes(D d, V y, V x) {
    const V ax = hn::Abs(x), ay = hn::Abs(y);
    const V big = hn::Max(ax, ay), small = hn::Min(ax, ay);
    const auto none = hn::Eq(big, hn::Zero(d));
    V r = hn::Atan(d, hn::Div(small, hn::IfThenElse(none, hn::Set(d, 1.0f), big)));
    r = hn::IfThenElse(hn::Gt(ay, ax), hn::Sub(hn::Set(d, 1.57079632679489662f), r), r);
    const auto negativeX = hn::RebindMask(d, hn::Lt(hn::BitCast(DI(), x), hn::Zero(DI())));  // the sign bit: -0 too
    r = hn::IfThenElse(negativeX, hn::Sub(hn::Set(d, 3.14159265358979324f), r), r);
    return hn::CopySign(r, y);
}

// projectTexcoord (texcoord.cpp) for the planar, cylindrical and spherical projections. Planar
// performs the scalar operations; the angular ones use atan2Lanes and Highway's Acos, a few
// units in the last place from libm's, so they are used only where the sampler filters.
HWY_INLINE void projectLanes(D d, Projection projection, V3 p, V& u, V& v) {
    const V one = hn::Set(d, 1.0f), half = hn::Set(d, 0.5f);
    if (projection == Projection::Planar) {
        u = hn::Mul(hn::Add(p.x, one), half);
        v = hn::Mul(hn::Add(p.y, one), half);
        return;
    }
    u = hn::MulAdd(atan2Lanes(d, p.y, p.x), hn::Set(d, kInvTwoPi), half);
    if (projection == Projection::Cylindrical) {
        v = hn::Mul(hn::Add(p.z, one), half);
        return;
    }
    const V r = hn::Sqrt(dot3<Arith::Fused>(p, p));
    const auto centre = hn::Not(hn::Gt(r, hn::Zero(d)));  // no direction: the equator
    const V cosA = hn::IfThenZeroElse(centre, glmMin(glmMax(hn::Div(p.z, r), hn::Set(d, -1.0f)), one));
    v = hn::Mul(hn::Acos(d, cosA), hn::Set(d, kInvPi));
}

// A vector triple computed lane by lane with scalar code: f(i) for the lanes i < count, zero in
// the lanes past the end of the pixels.
template <class F>
HWY_INLINE V3 fromLanes(D d, int count, F&& f) {
    HWY_ALIGN float x[kMaxLanes], y[kMaxLanes], z[kMaxLanes];
    for (int i = 0; i < int(hn::Lanes(d)); ++i) {
        const glm::vec3 c = i < count ? f(i) : glm::vec3(0);
        x[i] = c.x, y[i] = c.y, z[i] = c.z;
    }
    return {hn::Load(d, x), hn::Load(d, y), hn::Load(d, z)};
}

// What a kernel's albedo comes from: a colour, an image at per-vertex coordinates, a solid
// texture, or an image at coordinates projected per pixel.
enum class Albedo { Plain, Image, Procedural, Projected };

// A solid texture's colour at the object-space point, times `albedo`.
HWY_INLINE V3 proceduralAlbedo(D d, const ProceduralParams& params, V3 po, V3 albedo) {
    HWY_ALIGN float na[kMaxLanes] = {}, nb[kMaxLanes] = {};
    if (proceduralReadsNoise(params.function)) proceduralNoiseLanes<false>(d, params, po, hn::Zero(d), na, nb);
    const V3 c = finishProceduralLanes(d, params, po, hn::Load(d, na), hn::Load(d, nb));
    return {hn::Mul(albedo.x, c.x), hn::Mul(albedo.y, c.y), hn::Mul(albedo.z, c.z)};
}

// The object-space point and its footprint lane by lane, for the scalar code that filters.
struct FootprintLanes {
    HWY_ALIGN float p[3][kMaxLanes], dx[3][kMaxLanes], dy[3][kMaxLanes];
    glm::vec3 point(int i) const { return {p[0][i], p[1][i], p[2][i]}; }
    ObjectFootprint footprint(int i) const { return {{dx[0][i], dx[1][i], dx[2][i]}, {dy[0][i], dy[1][i], dy[2][i]}}; }
};

// footprintCells(params, footprint) of each lane (procedural.cpp's operations, lane by lane).
HWY_INLINE V footprintCellsLanes(D d, const FootprintLanes& fl, float frequency) {
    ProceduralParams lattice;
    lattice.frequency = frequency;
    HWY_ALIGN float cells[kMaxLanes];
    for (int i = 0; i < int(hn::Lanes(d)); ++i) cells[i] = footprintCells(lattice, fl.footprint(i));
    return hn::Load(d, cells);
}

// ---------------------------------------------------------------------------------------------
// The checker's, the stripes' and the dots' box filters (finishProcedural with a footprint, procedural.cpp)
// with one pixel per lane: every lane performs the scalar functions' operations in their order,
// single precision where they are single and double where they are double (the running integrals),
// so the colours are the scalar ones bit for bit (simd_test.cpp). Out of line: called once a
// vector, from every procedural kernel.
#if HWY_TARGET == HWY_SCALAR
using DD = hn::Rebind<double, D>;
using VD = hn::Vec<DD>;
template <class F>
HWY_INLINE V inDouble(D d, V x, V h, F&& f) {
    const DD dd;
    return hn::DemoteTo(d, f(hn::PromoteTo(dd, x), hn::PromoteTo(dd, h)));
}
#else
using DH = hn::Half<D>;
using DD = hn::Rebind<double, DH>;
using VD = hn::Vec<DD>;

// f(x, h) in double on the low and the high half of the lanes, back to single.
template <class F>
HWY_INLINE V inDouble(D d, V x, V h, F&& f) {
    const DH dh;
    const DD dd;
    const VD lo = f(hn::PromoteTo(dd, hn::LowerHalf(dh, x)), hn::PromoteTo(dd, hn::LowerHalf(dh, h)));
    const VD hi = f(hn::PromoteTo(dd, hn::UpperHalf(dh, x)), hn::PromoteTo(dd, hn::UpperHalf(dh, h)));
    return hn::Combine(d, hn::DemoteTo(dh, hi), hn::DemoteTo(dh, lo));
}
#endif
// std::max(a, 0) and std::clamp(s, 0, 1), with their comparisons.
HWY_INLINE VD maxZero(VD a) { return hn::IfThenElse(hn::Lt(a, hn::Zero(DD())), hn::Zero(DD()), a); }
HWY_INLINE V clamp01Std(D d, V s) {
    const V one = hn::Set(d, 1.0f);
    return hn::IfThenElse(hn::Lt(s, hn::Zero(d)), hn::Zero(d), hn::IfThenElse(hn::Lt(one, s), one, s));
}
// mixColor(params, s) (procedural.cpp).
HWY_INLINE V3 mixColorLanes(D d, const ProceduralParams& params, V s) {
    s = clamp01Std(d, s);
    const glm::vec3 c0 = params.color0, delta = params.color1 - params.color0;
    return {hn::Add(hn::Set(d, c0.x), hn::Mul(hn::Set(d, delta.x), s)),
            hn::Add(hn::Set(d, c0.y), hn::Mul(hn::Set(d, delta.y), s)),
            hn::Add(hn::Set(d, c0.z), hn::Mul(hn::Set(d, delta.z), s))};
}
HWY_INLINE V3 select3(D /*d*/, hn::Mask<D> m, V3 a, V3 b) {
    return {hn::IfThenElse(m, a.x, b.x), hn::IfThenElse(m, a.y, b.y), hn::IfThenElse(m, a.z, b.z)};
}
// checker(params, q): color0 where the cells' parity is even.
HWY_INLINE V3 checkerPoint(D d, const ProceduralParams& params, V3 q) {
    const DI di;
    const V bias = hn::Set(d, kCellBias);
    const auto cell = [&](V x) HWY_ATTR { return hn::ConvertTo(di, hn::Floor(hn::Add(x, bias))); };
    const VI parity = hn::Add(hn::Add(cell(q.x), cell(q.y)), cell(q.z));
    return select3(d, hn::RebindMask(d, hn::Eq(hn::And(parity, hn::Set(di, 1)), hn::Zero(di))), set3(d, params.color0),
                   set3(d, params.color1));
}
// boxOdd(x, h): the mean of [floor(t) is odd] over [x - h, x + h]; the cell's parity where the box
// lies in one cell (exact in single precision: |x| < 2^21 here), else the running integral's
// difference in double.
HWY_INLINE V boxOddLanes(D d, V x, V h) {
    const V cell = hn::Floor(x);
    const V parity = hn::Sub(cell, hn::Mul(hn::Set(d, 2.0f), hn::Floor(hn::Mul(cell, hn::Set(d, 0.5f)))));
    const auto inCell = hn::Or(hn::Not(hn::Gt(h, hn::Set(d, 1.0e-4f))),  // kPointBox
                               hn::And(hn::Eq(hn::Floor(hn::Sub(x, h)), cell), hn::Eq(hn::Floor(hn::Add(x, h)), cell)));
    if (hn::AllTrue(d, inCell)) return parity;
    const V mean = inDouble(d, x, h, [](VD xd, VD hd) HWY_ATTR {
        const DD dd;
        const auto odd = [&](VD t) HWY_ATTR {  // oddIntegral
            const VD pairs = hn::Floor(hn::Mul(t, hn::Set(dd, 0.5)));
            return hn::Add(pairs, maxZero(hn::Sub(hn::Sub(t, hn::Mul(hn::Set(dd, 2.0), pairs)), hn::Set(dd, 1.0))));
        };
        return hn::Div(hn::Sub(odd(hn::Add(xd, hd)), odd(hn::Sub(xd, hd))), hn::Mul(hn::Set(dd, 2.0), hd));
    });
    return hn::IfThenElse(inCell, parity, mean);
}
// checkerBox(params, c, boxHalfWidths(a, b)).
HWY_INLINE V3 checkerBoxLanes(D d, const ProceduralParams& params, V3 c, V3 a, V3 b) {
    const V halfF = hn::Set(d, 0.5f), pointBox = hn::Set(d, 1.0e-4f), bias = hn::Set(d, kCellBias);
    const auto halfWidth = [&](V x, V y) HWY_ATTR { return hn::Mul(halfF, hn::Sqrt(hn::Add(hn::Mul(x, x), hn::Mul(y, y)))); };
    const V hx = halfWidth(a.x, b.x), hy = halfWidth(a.y, b.y), hz = halfWidth(a.z, b.z);
    const auto point = hn::Not(hn::Or(hn::Or(hn::Gt(hx, pointBox), hn::Gt(hy, pointBox)), hn::Gt(hz, pointBox)));
    const V3 pointColor = checkerPoint(d, params, c);
    if (hn::AllTrue(d, point)) return pointColor;
    const V one = hn::Set(d, 1.0f), two = hn::Set(d, 2.0f);
    V product = hn::Sub(one, hn::Mul(two, boxOddLanes(d, hn::Add(c.x, bias), hx)));
    product = hn::Mul(product, hn::Sub(one, hn::Mul(two, boxOddLanes(d, hn::Add(c.y, bias), hy))));
    product = hn::Mul(product, hn::Sub(one, hn::Mul(two, boxOddLanes(d, hn::Add(c.z, bias), hz))));
    return select3(d, point, pointColor, mixColorLanes(d, params, hn::Sub(halfF, hn::Mul(halfF, product))));
}

// alongLongSide (procedural.cpp): up to kMaxTaps boxes along the footprint's long side, f(centre,
// side, other side) each; one tap is the whole footprint (the same operations: an offset of 0, a
// sum of one, a division by 1). Lanes in `skip` take no tap (their result is not used).
template <class F>
HWY_INLINE V3 alongLongSideLanes(D d, V3 q, V3 dqx, V3 dqy, hn::Mask<D> skip, F&& f) {
    const V half = hn::Set(d, 0.5f);
    const auto dot = [&](V3 a) HWY_ATTR { return hn::Add(hn::Add(hn::Mul(a.x, a.x), hn::Mul(a.y, a.y)), hn::Mul(a.z, a.z)); };
    const V lx = dot(dqx), ly = dot(dqy);
    const auto xLonger = hn::Ge(lx, ly);
    const V3 major = select3(d, xLonger, dqx, dqy), minor = select3(d, xLonger, dqy, dqx);
    const V ratio = hn::Sqrt(hn::Div(hn::Max(lx, ly), hn::Max(hn::Min(lx, ly), hn::Set(d, 1e-30f))));
    const V taps = hn::IfThenZeroElse(skip, hn::Max(hn::Ceil(hn::Sub(hn::Min(ratio, hn::Set(d, 8.0f)), hn::Set(d, 0.01f))),
                                                    hn::Set(d, 1.0f)));
    const V3 step = {hn::Div(major.x, taps), hn::Div(major.y, taps), hn::Div(major.z, taps)};
    const int most = int(hn::GetLane(hn::MaxOfLanes(d, taps)));
    V3 sum = {hn::Zero(d), hn::Zero(d), hn::Zero(d)};
    for (int k = 0; k < most; ++k) {
        const V kf = hn::Set(d, float(k));
        const V offset = hn::Sub(hn::Add(kf, half), hn::Mul(half, taps));
        const V3 c = {hn::Add(q.x, hn::Mul(step.x, offset)), hn::Add(q.y, hn::Mul(step.y, offset)),
                      hn::Add(q.z, hn::Mul(step.z, offset))};
        const V3 t = f(c, step, minor);
        const auto on = hn::Lt(kf, taps);
        sum = {hn::IfThenElse(on, hn::Add(sum.x, t.x), sum.x), hn::IfThenElse(on, hn::Add(sum.y, t.y), sum.y),
               hn::IfThenElse(on, hn::Add(sum.z, t.z), sum.z)};
    }
    return {hn::Div(sum.x, taps), hn::Div(sum.y, taps), hn::Div(sum.z, taps)};
}

// smoothstep (procedural.cpp): clamp((x - e0) / (e1 - e0), 0, 1), then t t (3 - 2 t).
HWY_INLINE V smoothstepExact(D d, V e0, V e1, V x) {
    const V t = clamp01Std(d, hn::Div(hn::Sub(x, e0), hn::Sub(e1, e0)));
    return hn::Mul(hn::Mul(t, t), hn::Sub(hn::Set(d, 3.0f), hn::Mul(hn::Set(d, 2.0f), t)));
}
// dotCoverage(params, c, edge): 1 - smoothstep(r - edge, r + edge, distance to the nearest lattice point).
HWY_INLINE V dotCoverageLanes(D d, const ProceduralParams& params, V3 c, V edge) {
    const V half = hn::Set(d, 0.5f), r = hn::Set(d, params.radius);
    const V3 e = {hn::Sub(c.x, hn::Floor(hn::Add(c.x, half))), hn::Sub(c.y, hn::Floor(hn::Add(c.y, half))),
                  hn::Sub(c.z, hn::Floor(hn::Add(c.z, half)))};
    const V dist = hn::Sqrt(hn::Add(hn::Add(hn::Mul(e.x, e.x), hn::Mul(e.y, e.y)), hn::Mul(e.z, e.z)));
    return hn::Sub(hn::Set(d, 1.0f), smoothstepExact(d, hn::Sub(r, edge), hn::Add(r, edge), dist));
}
// dotsBox(params, c, a, b): the soft edge widened to the footprint, faded to the mean coverage.
HWY_INLINE V3 dotsBoxLanes(D d, const ProceduralParams& params, V3 c, V3 a, V3 b) {
    const V half = hn::Set(d, 0.5f), zero = hn::Zero(d), one = hn::Set(d, 1.0f);
    const auto dot = [&](V3 x) HWY_ATTR { return hn::Add(hn::Add(hn::Mul(x.x, x.x), hn::Mul(x.y, x.y)), hn::Mul(x.z, x.z)); };
    const V aa = dot(a), bb = dot(b);
    const V edgeWidth = hn::Sqrt(hn::Mul(half, hn::Add(aa, bb)));
    const V cells = hn::Sqrt(glmMax(aa, bb));  // std::max(aa, bb)
    const V s = dotCoverageLanes(d, params, c, glmMax(hn::Set(d, kDotEdge), hn::Mul(half, edgeWidth)));
    const V fade = smoothstepExact(d, half, one, cells);
    const auto faded = hn::Gt(fade, zero);
    if (hn::AllFalse(d, faded)) return mixColorLanes(d, params, s);
    const float r = params.radius;
    // On a face at a constant lattice coordinate (the footprint's normal within 0.8 degrees of an
    // axis), the disc its sphere cuts; elsewhere the spheres' share of space.
    const V3 n = {hn::Sub(hn::Mul(a.y, b.z), hn::Mul(b.y, a.z)), hn::Sub(hn::Mul(a.z, b.x), hn::Mul(b.z, a.x)),
                  hn::Sub(hn::Mul(a.x, b.y), hn::Mul(b.x, a.y))};  // glm::cross(a, b)
    const V3 an = {hn::Abs(n.x), hn::Abs(n.y), hn::Abs(n.z)};
    const auto kx = hn::And(hn::Ge(an.x, an.y), hn::Ge(an.x, an.z)), ky = hn::Ge(an.y, an.z);
    const V ak = hn::IfThenElse(kx, an.x, hn::IfThenElse(ky, an.y, an.z));
    const V qk = hn::IfThenElse(kx, c.x, hn::IfThenElse(ky, c.y, c.z));
    const auto onAxis = hn::Gt(ak, hn::Mul(hn::Set(d, 0.9999f), hn::Sqrt(dot(n))));
    const V dk = hn::Sub(qk, hn::Floor(hn::Add(qk, half)));
    const V disc = hn::Mul(hn::Set(d, kPi), glmMax(hn::Sub(hn::Set(d, r * r), hn::Mul(dk, dk)), zero));
    const V mean = hn::IfThenElse(onAxis, disc, hn::Set(d, 4.0f / 3.0f * kPi * r * r * r));
    const V blended = hn::Add(s, hn::Mul(hn::Sub(glmMin(mean, one), s), fade));
    return mixColorLanes(d, params, hn::IfThenElse(faded, blended, s));
}

// finishProcedural(params, p, footprint, n) for checker, stripes and dots.
HWY_NOINLINE V3 filteredPatternLanes(D d, const ProceduralParams& params, V3 p, V3 fdx, V3 fdy) {
    const V3 q = latticePoint(d, p, params.frequency);
    const V inf = hn::Set(d, std::numeric_limits<float>::infinity());
    const auto finite = hn::And(hn::And(hn::Lt(hn::Add(hn::Abs(fdx.x), hn::Abs(fdy.x)), inf),
                                        hn::Lt(hn::Add(hn::Abs(fdx.y), hn::Abs(fdy.y)), inf)),
                                hn::Lt(hn::Add(hn::Abs(fdx.z), hn::Abs(fdy.z)), inf));
    const V fr = hn::Set(d, params.frequency), lim = hn::Set(d, 1.0e6f), negLim = hn::Set(d, -1.0e6f);  // kMaxCells
    // A footprint that is not finite has no box (the point value): zero here, its lanes chosen below.
    const auto cells = [&](V x) HWY_ATTR { return hn::IfThenElseZero(finite, hn::Min(hn::Max(hn::Mul(x, fr), negLim), lim)); };
    const V3 dqx = {cells(fdx.x), cells(fdx.y), cells(fdx.z)}, dqy = {cells(fdy.x), cells(fdy.y), cells(fdy.z)};
    const V half = hn::Set(d, 0.5f), bias = hn::Set(d, kCellBias), pointBox = hn::Set(d, 1.0e-4f);
    if (params.function == ProceduralFunction::Dots) {  // no shortcut: taps wherever the footprint is finite
        const V3 pointColor = mixColorLanes(d, params, dotCoverageLanes(d, params, q, hn::Set(d, kDotEdge)));
        const auto point = hn::Not(finite);
        if (hn::AllTrue(d, point)) return pointColor;
        return select3(d, point, pointColor,
                       alongLongSideLanes(d, q, dqx, dqy, point, [&](V3 c, V3 a, V3 b) HWY_ATTR { return dotsBoxLanes(d, params, c, a, b); }));
    }
    if (params.function == ProceduralFunction::Stripes) {
        const V h = hn::Mul(half, hn::Sqrt(hn::Add(hn::Mul(dqx.x, dqx.x), hn::Mul(dqy.x, dqy.x))));
        const V t = hn::Add(q.x, bias);
        const V3 pointColor = select3(d, hn::Lt(hn::Sub(t, hn::Floor(t)), half), set3(d, params.color0), set3(d, params.color1));
        const auto point = hn::Not(hn::Gt(h, pointBox));  // a non-finite footprint's h is 0 here
        if (hn::AllTrue(d, point)) return pointColor;
        const V mean = inDouble(d, q.x, h, [](VD xd, VD hd) HWY_ATTR {
            const DD dd;
            const auto integral = [&](VD x) HWY_ATTR {  // stripeIntegral
                const VD whole = hn::Floor(x);
                return hn::Add(hn::Mul(hn::Set(dd, 0.5), whole), maxZero(hn::Sub(hn::Sub(x, whole), hn::Set(dd, 0.5))));
            };
            const VD td = hn::Add(xd, hn::Set(dd, double(kCellBias)));
            return hn::Div(hn::Sub(integral(hn::Add(td, hd)), integral(hn::Sub(td, hd))), hn::Mul(hn::Set(dd, 2.0), hd));
        });
        return select3(d, point, pointColor, mixColorLanes(d, params, mean));
    }
    // Checker: a footprint whose bounding box lies in one cell is that cell's colour.
    const V3 pointColor = checkerPoint(d, params, q);
    const auto oneCell = [&](V qc, V ax, V bx) HWY_ATTR {
        const V extent = hn::Mul(half, hn::Add(hn::Abs(ax), hn::Abs(bx))), biased = hn::Add(qc, bias);
        return hn::Eq(hn::Floor(hn::Sub(biased, extent)), hn::Floor(hn::Add(biased, extent)));
    };
    const auto point = hn::Or(hn::Not(finite), hn::And(hn::And(oneCell(q.x, dqx.x, dqy.x), oneCell(q.y, dqx.y, dqy.y)),
                                                      oneCell(q.z, dqx.z, dqy.z)));
    if (hn::AllTrue(d, point)) return pointColor;
    return select3(d, point, pointColor,
                   alongLongSideLanes(d, q, dqx, dqy, point, [&](V3 c, V3 a, V3 b) HWY_ATTR { return checkerBoxLanes(d, params, c, a, b); }));
}

// The solid texture filtered over the footprint (evalProcedural(params, p, footprint)), times
// `albedo`: the lattice noise in vectors, the patterns' box filters lane by lane with the scalar code.
HWY_INLINE V3 proceduralAlbedoFiltered(D d, const ProceduralParams& params, const FootprintLanes& fl, V3 po, int count,
                                       V3 albedo) {
    HWY_ALIGN float na[kMaxLanes] = {}, nb[kMaxLanes] = {};
    if (proceduralReadsNoise(params.function))
        proceduralNoiseLanes<true>(d, params, po, footprintCellsLanes(d, fl, params.frequency), na, nb);
    if (params.function == ProceduralFunction::Checker || params.function == ProceduralFunction::Stripes ||
        params.function == ProceduralFunction::Dots) {
        const auto load3 = [&](const float (*a)[kMaxLanes]) HWY_ATTR { return V3{hn::Load(d, a[0]), hn::Load(d, a[1]), hn::Load(d, a[2])}; };
        const V3 c = filteredPatternLanes(d, params, load3(fl.p), load3(fl.dx), load3(fl.dy));
        return {hn::Mul(albedo.x, c.x), hn::Mul(albedo.y, c.y), hn::Mul(albedo.z, c.z)};
    }
    const V3 c = fromLanes(d, count, [&](int i) HWY_ATTR {
        return finishProcedural(params, fl.point(i), fl.footprint(i), ProceduralNoise{na[i], nb[i]});
    });
    return {hn::Mul(albedo.x, c.x), hn::Mul(albedo.y, c.y), hn::Mul(albedo.z, c.z)};
}

// What a triangle's lighting blends from its vertices, set up once per triangle: Gouraud's
// diffuse and specular terms; Phong's position and normal (and the vertex colours, in diffuse).
template <Shading S>
struct VertexLerps {
    Lerp3 diffuse, specular, world, normal;
};
template <Shading S>
HWY_INLINE VertexLerps<S> vertexLerps(D d, const DrawState& st, const Varyings* const v[3]) {
    VertexLerps<S> l;
    if constexpr (S == Shading::Gouraud) {
        l.diffuse = lerpOf3(d, v[0]->diffuse, v[1]->diffuse, v[2]->diffuse);
        l.specular = lerpOf3(d, v[0]->specular, v[1]->specular, v[2]->specular);
    } else if constexpr (S == Shading::Phong) {
        l.world = lerpOf3(d, v[0]->world, v[1]->world, v[2]->world);
        l.normal = lerpOf3(d, v[0]->normal, v[1]->normal, v[2]->normal);
        if (st.vertexColors) l.diffuse = lerpOf3(d, v[0]->diffuse, v[1]->diffuse, v[2]->diffuse);
    }
    return l;
}

// What the shadow lookup reads of a triangle (light.shadows): the world point and the
// interpolated normal, blended Exact as shade.cpp's applyShadow blends them, so that the lookup
// sees the scalar kernel's point and normal and reads its texels.
struct ShadowLerps {
    const ShadowLookup* lookup = nullptr;  // none: vis = 1, nothing looked up
    Lerp3 world, normal;
    glm::vec3 ambient{0};  // ka * ambient, which vis never scales
};
HWY_INLINE ShadowLerps shadowLerps(D d, const ShadeInputs& in, const DrawState& st, const Varyings* const v[3]) {
    ShadowLerps s;
    if (!in.shadow || !st.shadowed) return s;
    s.lookup = in.shadow;
    s.world = lerpOf3(d, v[0]->world, v[1]->world, v[2]->world);
    s.normal = lerpOf3(d, v[0]->normal, v[1]->normal, v[2]->normal);
    s.ambient = st.material.ka * in.light.ambient;
    return s;
}

// kCubeAxis, kCubeS and kCubeT (x, y, z rows each) by face, padded to a vector for
// TableLookupLanes.
struct CubeTables {
    HWY_ALIGN float v[9][kMaxLanes];
};
inline CubeTables makeCubeTables() {
    CubeTables t{};
    const glm::vec3* tables[3] = {kCubeAxis, kCubeS, kCubeT};
    for (int which = 0; which < 3; ++which)
        for (int f = 0; f < 6; ++f)
            for (int c = 0; c < 3; ++c) t.v[3 * which + c][f] = tables[which][f][c];
    return t;
}

// The pyramid's least and greatest depth of cells `at` (minMax[2 at] and minMax[2 at + 1]). On
// AVX2 and up, each cell's pair is one 64-bit gather element: half the gathered elements of two
// float gathers (the soft-shadow passes are bound by gathers), the same floats.
HWY_INLINE void pyramidMinMax(D d, const float* minMax, VI at, V& least, V& greatest) {
#if HWY_TARGET <= HWY_AVX2
    const hn::Half<DI> dih;
    const hn::Rebind<int64_t, decltype(dih)> di64;
    const hn::Rebind<double, decltype(dih)> dd;
    const double* pairs = reinterpret_cast<const double*>(minMax);  // minMax is 8-byte aligned, pairs at even indices
    const V a = hn::BitCast(d, hn::GatherIndex(dd, pairs, hn::PromoteTo(di64, hn::LowerHalf(dih, at))));
    const V b = hn::BitCast(d, hn::GatherIndex(dd, pairs, hn::PromoteTo(di64, hn::UpperHalf(dih, at))));
    least = hn::ConcatEven(d, b, a);
    greatest = hn::ConcatOdd(d, b, a);
#else
    const VI at2 = hn::Add(at, at);
    least = hn::GatherIndex(d, minMax, at2);
    greatest = hn::GatherIndex(d, minMax + 1, at2);
#endif
}

// The light's visible share at world points p with interpolated normals nb (ShadowLookup::
// visibility at p and glm::normalize(nb), shadow.h), lanes past `count` 1. Bit for bit the
// scalar lookup's: a hard or PCF lookup whose taps all fall inside the lookup point's face (most
// pixels: a 3-texel kernel crosses an edge within a texel of it), and a PCSS one whose blocker
// search stays inside it, runs in vectors with the scalar
// code's operations in its order (the normal, the bias, the normal offset, the face, each tap's
// texel, gathered, and its compare); the other lanes (taps across a face edge, a point at the
// light) and every Poisson lookup run lane by lane with the scalar code.
HWY_INLINE V visibilityOf(D d, const ShadowLookup& s, V3 p, V3 nb, int count) {
    constexpr float kInfinity = std::numeric_limits<float>::infinity();
    const DI di;
    const int lanes = int(hn::Lanes(d));
    HWY_ALIGN float vis[kMaxLanes], vector[kMaxLanes];
    for (int i = 0; i < lanes; ++i) vector[i] = 0, vis[i] = 1;
    const ShadowCube* cube = s.cube;
    if (cube && cube->resolution > 0 && s.settings.filter == ShadowFilter::Pcf) {
        const V one = hn::Set(d, 1.0f), zero = hn::Zero(d), half = hn::Set(d, 0.5f);
        const int res = cube->resolution;
        const V r = hn::Set(d, float(res));
        const auto dot = [](V3 a, V3 b) HWY_ATTR { return hn::Add(hn::Add(hn::Mul(a.x, b.x), hn::Mul(a.y, b.y)), hn::Mul(a.z, b.z)); };
        const V inv = hn::Div(one, hn::Sqrt(dot(nb, nb)));  // glm::normalize
        const V3 n = {hn::Mul(nb.x, inv), hn::Mul(nb.y, inv), hn::Mul(nb.z, inv)};
        const V3 dl = {hn::Sub(p.x, hn::Set(d, cube->light.x)), hn::Sub(p.y, hn::Set(d, cube->light.y)),
                       hn::Sub(p.z, hn::Set(d, cube->light.z))};
        const V zp = hn::Max(hn::Max(hn::Abs(dl.x), hn::Abs(dl.y)), hn::Abs(dl.z));
        const V len = hn::Sqrt(dot(dl, dl));
        const V3 l = {hn::Div(hn::Neg(dl.x), len), hn::Div(hn::Neg(dl.y), len), hn::Div(hn::Neg(dl.z), len)};
        const V cosT = hn::Max(dot(n, l), hn::Set(d, 1e-4f));
        const V tanT = hn::Min(hn::Div(hn::Sqrt(hn::Max(zero, hn::Sub(one, hn::Mul(cosT, cosT)))), cosT), hn::Set(d, 10.0f));
        const V offset = hn::Div(hn::Mul(hn::Set(d, s.settings.normalOffset * 2), zp), r);
        const V3 ps = {hn::Add(dl.x, hn::Mul(n.x, offset)), hn::Add(dl.y, hn::Mul(n.y, offset)), hn::Add(dl.z, hn::Mul(n.z, offset))};
        // cubeCoord: the largest |component|, ties to the lower axis; sc, tc and ma as kCubeS,
        // kCubeT and kCubeAxis pick them (a component, or its negation).
        const V ax = hn::Abs(ps.x), ay = hn::Abs(ps.y), az = hn::Abs(ps.z);
        const auto isX = hn::And(hn::Ge(ax, ay), hn::Ge(ax, az));
        const auto isY = hn::AndNot(isX, hn::Ge(ay, az));
        const auto posX = hn::Ge(ps.x, zero), posY = hn::Ge(ps.y, zero), posZ = hn::Ge(ps.z, zero);
        const V nx = hn::Neg(ps.x), ny = hn::Neg(ps.y), nz = hn::Neg(ps.z);
        const V ma = hn::IfThenElse(isX, hn::IfThenElse(posX, ps.x, nx),
                                    hn::IfThenElse(isY, hn::IfThenElse(posY, ps.y, ny), hn::IfThenElse(posZ, ps.z, nz)));
        const V sc = hn::IfThenElse(isX, hn::IfThenElse(posX, nz, ps.z),
                                    hn::IfThenElse(isY, ps.x, hn::IfThenElse(posZ, ps.x, nx)));
        const V tc = hn::IfThenElse(isY, hn::IfThenElse(posY, ps.z, nz), ny);
        const VI face = hn::IfThenElse(hn::RebindMask(di, isX), hn::IfThenElse(hn::RebindMask(di, posX), hn::Zero(di), hn::Set(di, 1)),
                                       hn::IfThenElse(hn::RebindMask(di, isY),
                                                      hn::IfThenElse(hn::RebindMask(di, posY), hn::Set(di, 2), hn::Set(di, 3)),
                                                      hn::IfThenElse(hn::RebindMask(di, posZ), hn::Set(di, 4), hn::Set(di, 5))));
        const V step = hn::Div(hn::Mul(hn::Set(d, 2.0f), ma), r);
        const V biasTexels = hn::Add(hn::Set(d, s.settings.bias), hn::Mul(hn::Set(d, s.settings.slopeBias), tanT));
        const V reference = hn::Sub(ma, hn::Mul(step, biasTexels));
        // The taps' largest offset, in texels: the kernel's half-width, or PCSS's search radius hs
        // (its filter's hp is at most hs), as the scalar code computes them.
        const int h = (s.settings.kernel - 1) / 2;
        const bool pcss = s.radius > 0;
        const V three = hn::Set(d, 3.0f);
        const auto clampV = [](V v, V lo, V hi) HWY_ATTR { return hn::IfThenElse(hn::Lt(v, lo), lo, hn::IfThenElse(hn::Lt(hi, v), hi, v)); };
        const float zn = cube->pyramid.levels > 0 && std::isfinite(cube->pyramid.least) ? cube->pyramid.least : 0.0f;
        const V hs0 = hn::Div(hn::Set(d, 1.5f * float(res) * s.radius), ma);
        const V k = hn::Div(hn::Set(d, 0.5f * float(res) * s.radius), ma);
        const V hs = !pcss ? zero
                     : zn > 0 ? clampV(hn::Min(hs0, hn::Div(hn::Mul(k, hn::Sub(ma, hn::Set(d, zn))), hn::Set(d, zn))), one,
                                       hn::Set(d, float(res) / 8))
                              : clampV(hs0, one, hn::Set(d, float(res) / 8));
        const V reach = pcss ? hn::Div(hn::Mul(three, hs), three) : hn::Set(d, float(h));
        // Inside the face at the taps' two ends (a tap's coordinate grows with its offset, as
        // rounding is monotonic), so at every tap; and a lookup the scalar code makes at all.
        const auto inside = [&](V c) HWY_ATTR {
            return hn::And(hn::Lt(hn::Abs(hn::Add(c, hn::Mul(hn::Neg(reach), step))), ma),
                           hn::Lt(hn::Abs(hn::Add(c, hn::Mul(reach, step))), ma));
        };
        // PCSS reads the map's pyramid; without one (none built) its lookups run lane by lane.
        const ShadowPyramid& pyr = cube->pyramid;
        const bool pyramid = !pcss || pyr.levels > 0;
        const auto ok = hn::And(hn::And(hn::Gt(zp, zero), hn::Gt(ma, pyramid ? zero : hn::Set(d, kInfinity))),
                                hn::And(inside(sc), inside(tc)));
        // PCSS lookups the pyramid cannot serve (the search crosses the face edge, or no pyramid):
        // the search and filter at hs, their taps across the edge as TapContext::tap takes them.
#if HWY_TARGET <= HWY_AVX2
        const auto edge = pcss ? hn::AndNot(ok, hn::And(hn::Gt(zp, zero), hn::Gt(ma, zero))) : hn::Lt(one, zero);
#else
        const auto edge = hn::Lt(one, zero);
#endif
        if (!hn::AllFalse(d, hn::Or(ok, edge))) {
            const VI last = hn::Set(di, res - 1), resI = hn::Set(di, res);
            const auto texel = [&](V c) HWY_ATTR {  // texelIndex
                const V st = hn::Mul(hn::Add(hn::Div(c, ma), one), half);
                return hn::Min(hn::Max(hn::ConvertTo(di, hn::Floor(hn::Mul(st, r))), hn::Zero(di)), last);
            };
            const VI faceRow = hn::Mul(face, resI);
            // The stored depth of the tap (du, dv) texels from the lookup point.
            const auto stored = [&](V du, V dv) HWY_ATTR {
                const VI j = texel(hn::Add(tc, hn::Mul(dv, step)));
                const VI i = texel(hn::Add(sc, hn::Mul(du, step)));
                return hn::GatherIndex(d, cube->depth.data(), hn::Add(hn::Mul(hn::Add(faceRow, j), resI), i));
            };
            V result;
            if (!pcss) {
                V lit = zero;
                for (int dv = -h; dv <= h; ++dv)
                    for (int du = -h; du <= h; ++du)
                        lit = hn::Add(lit, hn::IfThenZeroElse(hn::Lt(stored(hn::Set(d, float(du)), hn::Set(d, float(dv))), reference), one));
                result = hn::Div(lit, hn::Set(d, float(s.settings.kernel * s.settings.kernel)));
            } else {
                // PCSS (ShadowLookup::visibility's steps and operations): reach(z) = k (zr - z) / z.
                // 1. The pyramid's passes: per lane the level at which the texels the search can
                // reach fall in 2 x 2 of its texels, their least and greatest depth; lanes with no
                // blocker there are lit, with nothing else umbra; the others' search shrinks.
                const VI levels = hn::Set(di, pyr.levels), oneI = hn::Set(di, 1);
                V hsv = hs;
                auto litExit = hn::Not(ok), umbraExit = hn::Lt(one, zero);  // lanes not ok: settled here
                for (int pass = 0; pass < kPcssPasses; ++pass) {
                    const V e = hn::Div(hn::Mul(three, hsv), three);
                    const VI i0 = texel(hn::Add(sc, hn::Mul(hn::Neg(e), step))), i1 = texel(hn::Add(sc, hn::Mul(e, step)));
                    const VI j0 = texel(hn::Add(tc, hn::Mul(hn::Neg(e), step))), j1 = texel(hn::Add(tc, hn::Mul(e, step)));
                    // The least l >= 1 with span < 2^l: span's bit length, from its float's exponent.
                    const VI span = hn::Max(hn::Sub(i1, i0), hn::Sub(j1, j0));
                    const VI bits = hn::Sub(hn::ShiftRight<23>(hn::BitCast(di, hn::ConvertTo(d, span))), hn::Set(di, 126));
                    const VI l = hn::Min(hn::Max(bits, oneI), levels);
                    const VI offsetL = hn::GatherIndex(di, pyr.offset, l), sideL = hn::GatherIndex(di, pyr.side, l);
                    const VI faceBase = hn::Mul(face, sideL);
                    V lo = hn::Set(d, kInfinity), hi = hn::Set(d, -kInfinity);
                    const VI js[2] = {hn::Shr(j0, l), hn::Shr(j1, l)}, is[2] = {hn::Shr(i0, l), hn::Shr(i1, l)};
                    for (const VI& jj : js)
                        for (const VI& ii : is) {
                            const VI at = hn::Add(hn::Add(offsetL, hn::Mul(hn::Add(faceBase, jj), sideL)), ii);
                            V least, greatest;
                            pyramidMinMax(d, pyr.minMax.data(), at, least, greatest);
                            lo = hn::Min(lo, least);
                            hi = hn::Max(hi, greatest);
                        }
                    const auto open = hn::Not(hn::Or(litExit, umbraExit));
                    const auto noBlocker = hn::And(open, hn::Not(hn::Lt(lo, reference)));
                    litExit = hn::Or(litExit, noBlocker);
                    umbraExit = hn::Or(umbraExit, hn::AndNot(noBlocker, hn::And(open, hn::Lt(hi, reference))));
                    const V shrunk = hn::Min(hsv, hn::Max(one, hn::Div(hn::Mul(k, hn::Sub(ma, lo)), lo)));
                    hsv = hn::IfThenElse(hn::Not(hn::Or(litExit, umbraExit)), shrunk, hsv);
                    if (hn::AllTrue(d, hn::Or(litExit, umbraExit))) break;
                }
                if (!hn::AllTrue(d, hn::Or(litExit, umbraExit))) {
                    // The cells one level finer, at most 3 x 3: lit where none can hold a blocker
                    // within its reach.
                    const V e = hn::Div(hn::Mul(three, hsv), three);
                    const VI i0 = texel(hn::Add(sc, hn::Mul(hn::Neg(e), step))), i1 = texel(hn::Add(sc, hn::Mul(e, step)));
                    const VI j0 = texel(hn::Add(tc, hn::Mul(hn::Neg(e), step))), j1 = texel(hn::Add(tc, hn::Mul(e, step)));
                    const VI span = hn::Max(hn::Sub(i1, i0), hn::Sub(j1, j0));
                    const VI bits = hn::Sub(hn::ShiftRight<23>(hn::BitCast(di, hn::ConvertTo(d, span))), hn::Set(di, 126));
                    const VI l = hn::Max(hn::Sub(hn::Min(hn::Max(bits, oneI), levels), oneI), oneI);
                    const VI offsetL = hn::GatherIndex(di, pyr.offset, l), sideL = hn::GatherIndex(di, pyr.side, l);
                    const VI faceBase = hn::Mul(face, sideL);
                    const V u = hn::Mul(hn::Mul(hn::Add(hn::Div(sc, ma), one), half), r);
                    const V v = hn::Mul(hn::Mul(hn::Add(hn::Div(tc, ma), one), half), r);
                    const V size = hn::ConvertTo(d, hn::Shl(oneI, l));
                    const V kzr = hn::Mul(k, ma);
                    const VI ci0 = hn::Shr(i0, l), ci1 = hn::Shr(i1, l), cj0 = hn::Shr(j0, l), cj1 = hn::Shr(j1, l);
                    auto reaches = hn::Lt(one, zero);
                    for (int cj = 0; cj < 3; ++cj) {
                        const VI y = hn::Add(cj0, hn::Set(di, cj));
                        const auto rowIn = hn::RebindMask(d, hn::Not(hn::Lt(cj1, y)));
                        const VI yc = hn::Min(y, cj1);
                        const V fy = hn::ConvertTo(d, yc);
                        const V dy = hn::Max(hn::Max(zero, hn::Sub(hn::Mul(fy, size), v)),
                                             hn::Sub(v, hn::Mul(hn::ConvertTo(d, hn::Add(yc, oneI)), size)));
                        for (int ci = 0; ci < 3; ++ci) {
                            const VI x = hn::Add(ci0, hn::Set(di, ci));
                            const auto in = hn::And(rowIn, hn::RebindMask(d, hn::Not(hn::Lt(ci1, x))));
                            const VI xc = hn::Min(x, ci1);
                            const VI at = hn::Add(hn::Add(offsetL, hn::Mul(hn::Add(faceBase, yc), sideL)), xc);
                            const V zc = hn::GatherIndex(d, pyr.minMax.data(), hn::Add(at, at));
                            const V fx = hn::ConvertTo(d, xc);
                            const V dx = hn::Max(hn::Max(zero, hn::Sub(hn::Mul(fx, size), u)),
                                                 hn::Sub(u, hn::Mul(hn::ConvertTo(d, hn::Add(xc, oneI)), size)));
                            const V dc = hn::Max(zero, hn::Sub(hn::Sqrt(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy))), half));
                            reaches = hn::Or(reaches, hn::And(in, hn::And(hn::Lt(zc, reference), hn::Le(hn::Mul(zc, hn::Add(dc, k)), kzr))));
                        }
                    }
                    litExit = hn::Or(litExit, hn::AndNot(hn::Or(litExit, umbraExit), hn::Not(reaches)));
                }
                // The edge taps' cube maths: cubeCoord's face and coordinates (as the lookup
                // point's above), kCubeAxis, kCubeS and kCubeT per lane's face.
                struct Coord {
                    VI face;
                    V sc, tc, ma;
                };
                const auto coordOf = [&](V3 q) HWY_ATTR {
                    const V qx = hn::Abs(q.x), qy = hn::Abs(q.y), qz = hn::Abs(q.z);
                    const auto inX = hn::And(hn::Ge(qx, qy), hn::Ge(qx, qz));
                    const auto inY = hn::AndNot(inX, hn::Ge(qy, qz));
                    const auto pX = hn::Ge(q.x, zero), pY = hn::Ge(q.y, zero), pZ = hn::Ge(q.z, zero);
                    const V mx = hn::Neg(q.x), my = hn::Neg(q.y), mz = hn::Neg(q.z);
                    Coord c;
                    c.ma = hn::IfThenElse(inX, hn::IfThenElse(pX, q.x, mx), hn::IfThenElse(inY, hn::IfThenElse(pY, q.y, my), hn::IfThenElse(pZ, q.z, mz)));
                    c.sc = hn::IfThenElse(inX, hn::IfThenElse(pX, mz, q.z), hn::IfThenElse(inY, q.x, hn::IfThenElse(pZ, q.x, mx)));
                    c.tc = hn::IfThenElse(inY, hn::IfThenElse(pY, q.z, mz), my);
                    c.face = hn::IfThenElse(hn::RebindMask(di, inX), hn::IfThenElse(hn::RebindMask(di, pX), hn::Zero(di), hn::Set(di, 1)),
                                            hn::IfThenElse(hn::RebindMask(di, inY),
                                                           hn::IfThenElse(hn::RebindMask(di, pY), hn::Set(di, 2), hn::Set(di, 3)),
                                                           hn::IfThenElse(hn::RebindMask(di, pZ), hn::Set(di, 4), hn::Set(di, 5))));
                    return c;
                };
                [[maybe_unused]] constexpr int kAxisTable = 0, kSTable = 1, kTTable = 2;
                static const CubeTables cubeTables = makeCubeTables();
                const auto tableOf = [&](int which, VI f) HWY_ATTR {
                    const auto at = hn::IndicesFromVec(d, f);
                    return V3{hn::TableLookupLanes(hn::Load(d, cubeTables.v[3 * which]), at),
                              hn::TableLookupLanes(hn::Load(d, cubeTables.v[3 * which + 1]), at),
                              hn::TableLookupLanes(hn::Load(d, cubeTables.v[3 * which + 2]), at)};
                };
                V3 faceA, faceS, faceT;  // the lookup face's, set where edge lanes search
                const auto searchFilter = [&](auto dx, auto scx, auto tcx, auto stepx, auto max, auto facex, auto refx,
                                                  auto hsvx, auto kx, auto edgeTaps) HWY_ATTR {
                        using VX = decltype(scx);
                        const hn::RebindToSigned<decltype(dx)> dix;
                        const VX onex = hn::Set(dx, 1.0f), zerox = hn::Zero(dx), halfx = hn::Set(dx, 0.5f),
                                 threex = hn::Set(dx, 3.0f), rx = hn::Set(dx, float(res));
                        const auto lastx = hn::Set(dix, res - 1), resIx = hn::Set(dix, res);
                        const auto faceRowx = hn::Mul(facex, resIx);
                        const auto texelx = [&](VX c) HWY_ATTR {  // texelIndex
                            const VX st = hn::Mul(hn::Add(hn::Div(c, max), onex), halfx);
                            return hn::Min(hn::Max(hn::ConvertTo(dix, hn::Floor(hn::Mul(st, rx))), hn::Zero(dix)), lastx);
                        };
                        // The tap's stored depth and the reference it is compared with.
                        const auto tapx = [&](VX du, VX dv, VX& z, VX& ref) HWY_ATTR {
                            const VX sct = hn::Add(scx, hn::Mul(du, stepx)), tct = hn::Add(tcx, hn::Mul(dv, stepx));
                            z = hn::GatherIndex(dx, cube->depth.data(), hn::Add(hn::Mul(hn::Add(faceRowx, texelx(tct)), resIx), texelx(sct)));
                            ref = refx;
                            if constexpr (decltype(edgeTaps)::value) {
                                const auto inFace = hn::And(hn::Lt(hn::Abs(sct), max), hn::Lt(hn::Abs(tct), max));
                                if (hn::AllTrue(dx, inFace)) return;
                                // The direction ma A + sc S + tc T of the lookup face, its cubeCoord.
                                const V3 q = {hn::Add(hn::Add(hn::Mul(max, faceA.x), hn::Mul(sct, faceS.x)), hn::Mul(tct, faceT.x)),
                                              hn::Add(hn::Add(hn::Mul(max, faceA.y), hn::Mul(sct, faceS.y)), hn::Mul(tct, faceT.y)),
                                              hn::Add(hn::Add(hn::Mul(max, faceA.z), hn::Mul(sct, faceS.z)), hn::Mul(tct, faceT.z))};
                                const Coord c = coordOf(q);
                                const auto texel2 = [&](VX v) HWY_ATTR {
                                    const VX st = hn::Mul(hn::Add(hn::Div(v, c.ma), onex), halfx);
                                    return hn::Min(hn::Max(hn::ConvertTo(dix, hn::Floor(hn::Mul(st, rx))), hn::Zero(dix)), lastx);
                                };
                                const VX z2 = hn::GatherIndex(dx, cube->depth.data(),
                                                              hn::Add(hn::Mul(hn::Add(hn::Mul(c.face, resIx), texel2(c.tc)), resIx), texel2(c.sc)));
                                const V3 a2 = tableOf(kAxisTable, c.face);
                                const VX zf = hn::IfThenElse(hn::RebindMask(dx, hn::Eq(c.face, facex)), max, dot(ps, a2));
                                const VX ref2 = hn::Sub(zf, hn::Mul(hn::Div(hn::Mul(hn::Set(dx, 2.0f), zf), rx), biasTexels));
                                z = hn::IfThenElse(inFace, z, z2);
                                ref = hn::IfThenElse(inFace, ref, ref2);
                            }
                        };
                        const VX kzr = hn::Mul(kx, max);
                        VX sum = zerox, blockers = zerox;
                        for (const PcssTap& t : kPcssTaps) {
                            VX z, ref;
                            tapx(hn::Div(hn::Mul(hn::Set(dx, t.i), hsvx), threex), hn::Div(hn::Mul(hn::Set(dx, t.j), hsvx), threex), z, ref);
                            const VX distance = hn::Div(hn::Mul(hn::Set(dx, t.length), hsvx), threex);
                            const auto blocker = hn::And(hn::Lt(z, ref), hn::Le(hn::Mul(z, hn::Add(distance, kx)), kzr));
                            sum = hn::Add(sum, hn::IfThenElseZero(blocker, z));
                            blockers = hn::Add(blockers, hn::IfThenElseZero(blocker, onex));
                        }
                        const VX zb = hn::Div(sum, blockers);
                        const VX hp0 = hn::Div(hn::Mul(kx, hn::Sub(max, zb)), zb);  // clamped to [1/2, hsv]
                        const VX hp = hn::IfThenElse(hn::Lt(hp0, halfx), halfx, hn::IfThenElse(hn::Lt(hsvx, hp0), hsvx, hp0));
                        const VX spacing = hn::Mul(hp, hn::Set(dx, kPcssSpacing));
                        VX lit = zerox;
                        for (const PcssTap& t : kPcssTaps) {
                            VX z, ref;
                            tapx(hn::Mul(hn::Set(dx, t.i), spacing), hn::Mul(hn::Set(dx, t.j), spacing), z, ref);
                            lit = hn::Add(lit, hn::IfThenZeroElse(hn::Lt(z, ref), onex));
                        }
                        return hn::IfThenElse(hn::Eq(blockers, zerox), onex, hn::Div(lit, hn::Set(dx, float(kPcssTapCount))));
                    };
                result = hn::IfThenElse(umbraExit, zero, one);
                const auto search = hn::Not(hn::Or(litExit, umbraExit));
                if (!hn::AllFalse(d, search)) {
                    // 2. The search: blockers within their own reach; their mean depth. 3. The
                    // penumbra hp; 4. the filter over the disc of radius hp. Generic in the vector
                    // width: dx's lanes are the lookups' (the same operations at any width).
#if HWY_TARGET <= HWY_AVX2
                    // Few lanes searching (a penumbra's edge crossing the vector): those lanes
                    // compressed into half a vector, so the other lanes' 74 gathered taps are not paid.
                    const size_t searching = hn::CountTrue(d, search);
                    const auto compressed = [&](auto dx, auto narrow) HWY_ATTR {
                        const auto searchI = hn::RebindMask(di, search);
                        const auto filtered = searchFilter(dx, narrow(hn::Compress(sc, search)), narrow(hn::Compress(tc, search)),
                                                           narrow(hn::Compress(step, search)), narrow(hn::Compress(ma, search)),
                                                           narrow(hn::Compress(face, searchI)), narrow(hn::Compress(reference, search)),
                                                           narrow(hn::Compress(hsv, search)), narrow(hn::Compress(k, search)), std::false_type());
                        HWY_ALIGN float lanesOut[kMaxLanes];
                        HWY_ALIGN int32_t which[kMaxLanes];
                        hn::Store(filtered, dx, lanesOut);
                        hn::Store(hn::Compress(hn::Iota(di, 0), searchI), di, which);
                        hn::Store(result, d, vis);
                        for (size_t i = 0; i < searching; ++i) vis[which[i]] = lanesOut[i];
                        return hn::Load(d, vis);
                    };
                    const hn::Half<D> dh;
                    const hn::Half<DI> dih;
                    const auto toHalf = [&](auto v) HWY_ATTR {
                        if constexpr (hwy::IsFloat<hn::TFromV<decltype(v)>>()) return hn::LowerHalf(dh, v);
                        else return hn::LowerHalf(dih, v);
                    };
                    bool done = false;
                    if constexpr (hn::MaxLanes(D()) >= 16)
                        if (searching <= size_t(lanes) / 4) {
                        done = true;
                        const hn::Half<decltype(dh)> dq;
                        const hn::Half<decltype(dih)> diq;
                        result = compressed(dq, [&](auto v) HWY_ATTR {
                            if constexpr (hwy::IsFloat<hn::TFromV<decltype(v)>>()) return hn::LowerHalf(dq, toHalf(v));
                            else return hn::LowerHalf(diq, toHalf(v));
                        });
                    }
                    if (!done && searching <= size_t(lanes) / 2) {
                        done = true;
                        result = compressed(dh, toHalf);
                    }
                    if (!done)
#endif
                    {
                        const V filtered = searchFilter(d, sc, tc, step, ma, face, reference, hsv, k, std::false_type());
                        result = hn::IfThenElse(search, filtered, result);
                    }
                }
#if HWY_TARGET <= HWY_AVX2
                if (!hn::AllFalse(d, edge)) {
                    faceA = tableOf(kAxisTable, face), faceS = tableOf(kSTable, face), faceT = tableOf(kTTable, face);
                    result = hn::IfThenElse(edge, searchFilter(d, sc, tc, step, ma, face, reference, hs, k, std::true_type()), result);
                }
#endif
            }
            hn::Store(result, d, vis);
            hn::Store(hn::IfThenElseZero(hn::Or(ok, edge), one), d, vector);
        }
    }
    bool scalar = false;
    for (int i = 0; i < count; ++i) scalar = scalar || vector[i] == 0;
    if (scalar) {
        HWY_ALIGN float a[6][kMaxLanes];
        hn::Store(p.x, d, a[0]), hn::Store(p.y, d, a[1]), hn::Store(p.z, d, a[2]);
        hn::Store(nb.x, d, a[3]), hn::Store(nb.y, d, a[4]), hn::Store(nb.z, d, a[5]);
        for (int i = 0; i < count; ++i)
            if (vector[i] == 0)
                vis[i] = s.visibility({a[0][i], a[1][i], a[2][i]}, glm::normalize(glm::vec3(a[3][i], a[4][i], a[5][i])));
    }
    for (int i = count; i < lanes; ++i) vis[i] = 1;
    return hn::Load(d, vis);
}

// visibilityOf a vector of the triangle's pixels. Out of line: called once a vector, only by
// shadowed draws.
HWY_NOINLINE V visibilityLanes(D d, const ShadowLerps& sl, V b1, V b2, int count) {
    return visibilityOf(d, *sl.lookup, at3(sl.world, b1, b2), at3(sl.normal, b1, b2), count);
}

// SPEC §9 (applyShadow in shade.cpp): vis scales D's light term and S, never ka * ambient.
HWY_INLINE void applyShadowLanes(D d, const ShadowLerps& sl, V vis, V3& diffuse, V3& specular) {
    const V3 a = set3(d, sl.ambient);
    diffuse = {hn::Add(a.x, hn::Mul(vis, hn::Sub(diffuse.x, a.x))), hn::Add(a.y, hn::Mul(vis, hn::Sub(diffuse.y, a.y))),
               hn::Add(a.z, hn::Mul(vis, hn::Sub(diffuse.z, a.z)))};
    specular = {hn::Mul(specular.x, vis), hn::Mul(specular.y, vis), hn::Mul(specular.z, vis)};
}

HWY_NOINLINE void shadowTermsLanes(D d, const ShadowLookup& lookup, const glm::vec3& ambient, V3 p, V3 nb, int count,
                                   V3& diffuse, V3& specular) {
    ShadowLerps sl;
    sl.lookup = &lookup;
    sl.ambient = ambient;
    applyShadowLanes(d, sl, visibilityOf(d, lookup, p, nb, count), diffuse, specular);
}

template <Arith A>
HWY_INLINE V3 noiseBumpOf(D d, const DrawState& st, V3 po, V3 n, V3 pdx, V3 pdy) {
    if (!st.proceduralFilter)
        return bumpNormal<false, A>(d, po, n, st.normalFromObject, st.bumpFrequency, st.bumpAmplitude, hn::Zero(d));
    FootprintLanes fl;
    const V3* from[3] = {&po, &pdx, &pdy};
    float (*to[3])[kMaxLanes] = {fl.p, fl.dx, fl.dy};
    for (int k = 0; k < 3; ++k) hn::Store(from[k]->x, d, to[k][0]), hn::Store(from[k]->y, d, to[k][1]), hn::Store(from[k]->z, d, to[k][2]);
    return bumpNormal<true, A>(d, po, n, st.normalFromObject, st.bumpFrequency, st.bumpAmplitude,
                               footprintCellsLanes(d, fl, st.bumpFrequency));
}
HWY_NOINLINE V3 noiseBumpLanes(D d, const DrawState& st, V3 po, V3 n, V3 pdx, V3 pdy, bool exact) {
    return exact ? noiseBumpOf<Arith::Exact>(d, st, po, n, pdx, pdy) : noiseBumpOf<Arith::Fused>(d, st, po, n, pdx, pdy);
}

// The diffuse and specular terms: the triangle's (flat), blended from its vertices' (Gouraud), or
// blinnPhong (lighting.h) with P and N interpolated and, with Bump, the noise bump (Phong); with
// a shadow lookup, scaled by vis (before the vertex colours, as the scalar kernel does).
template <Shading S, bool Bump>
HWY_INLINE void lightLanes(D d, const ShadeInputs& in, const Triangle& t, const DrawState& st, const VertexLerps<S>& vl,
                           const ShadowLerps& sl, V3 po, const FootprintLanes* fl, V b1, V b2, int count, V3& diffuse,
                           V3& specular) {
    if constexpr (S == Shading::Flat) {
        const TriangleFlat& flat = in.flats[&t - in.triangles];
        diffuse = set3(d, flat.diffuse);
        specular = set3(d, flat.specular);
        if (sl.lookup) applyShadowLanes(d, sl, visibilityLanes(d, sl, b1, b2, count), diffuse, specular);
    } else if constexpr (S == Shading::Gouraud) {
        diffuse = at3<Arith::Fused>(vl.diffuse, b1, b2);
        specular = at3<Arith::Fused>(vl.specular, b1, b2);
        if (sl.lookup) applyShadowLanes(d, sl, visibilityLanes(d, sl, b1, b2, count), diffuse, specular);
    } else {
        const V3 p = at3<Arith::Fused>(vl.world, b1, b2);
        V3 n = normalize3<Arith::Fused>(d, at3<Arith::Fused>(vl.normal, b1, b2));
        if constexpr (Bump) {  // shadingNormal (shade.cpp): the noise bump
            if (st.bumpAmplitude != 0.0f) {
                if (fl)
                    n = bumpNormal<true>(d, po, n, st.normalFromObject, st.bumpFrequency, st.bumpAmplitude,
                                         footprintCellsLanes(d, *fl, st.bumpFrequency));
                else
                    n = bumpNormal<false>(d, po, n, st.normalFromObject, st.bumpFrequency, st.bumpAmplitude, hn::Zero(d));
            }
        }
        blinnPhong<Arith::Fused>(d, in.light, st.material, p, n, diffuse, specular);
        if (sl.lookup) applyShadowLanes(d, sl, visibilityLanes(d, sl, b1, b2, count), diffuse, specular);
        if (st.vertexColors) {
            const V3 c = at3<Arith::Fused>(vl.diffuse, b1, b2);
            diffuse = {hn::Mul(diffuse.x, c.x), hn::Mul(diffuse.y, c.y), hn::Mul(diffuse.z, c.z)};
        }
    }
}

// The image's colour at (u, w), with the derivatives, times albedo: the gathering sampler where
// the chain is all powers of two, else the scalar sampler lane by lane (then times the material
// colour, as the scalar kernel multiplies).
HWY_INLINE V3 sampleAlbedo(D d, const ShadeInputs& in, const DrawState& st, bool gather, int count, V u, V w, V dux,
                           V dvx, V duy, V dvy, V3 albedo) {
    if (gather) {
        const sample::Rgb<D> c = in.filter == Filter::Bilinear  // the study's filter, inlined (no spill around a call)
                                     ? sample::bilinear(d, *st.texture, u, w)
                                     : sample::sample(d, *st.texture, in.filter, in.maxAnisotropy, u, w, dux, dvx, duy, dvy);
        return {hn::Mul(albedo.x, c.r), hn::Mul(albedo.y, c.g), hn::Mul(albedo.z, c.b)};
    }
    HWY_ALIGN float ua[kMaxLanes], va[kMaxLanes], dx0[kMaxLanes], dx1[kMaxLanes], dy0[kMaxLanes], dy1[kMaxLanes];
    hn::Store(u, d, ua);
    hn::Store(w, d, va);
    hn::Store(dux, d, dx0);
    hn::Store(dvx, d, dx1);
    hn::Store(duy, d, dy0);
    hn::Store(dvy, d, dy1);
    return fromLanes(d, count, [&](int i) HWY_ATTR {
        return st.material.color *
               st.texture->sample(in.filter, {ua[i], va[i]}, {dx0[i], dx1[i]}, {dy0[i], dy1[i]}, in.maxAnisotropy);
    });
}

// sampleAlbedo as the scalar kernel computes it (Texture::sample, nearest or bilinear, no
// footprint), bit for bit: the texels it reads, blended Exact and divided by 255, times albedo.
HWY_INLINE V3 sampleAlbedoExact(D d, const ShadeInputs& in, const DrawState& st, bool gather, int count, V u, V w, V3 albedo) {
    if (gather) {
        const hn::RebindToSigned<D> di;
        const sample::Rgb<D> c = in.filter == Filter::Nearest ? sample::nearestBytes(d, *st.texture, u, w)
                                                              : sample::bilinearBytes<Arith::Exact>(d, *st.texture, hn::Zero(di), u, w);
        const V k255 = hn::Set(d, 255.0f);
        return {hn::Mul(albedo.x, hn::Div(c.r, k255)), hn::Mul(albedo.y, hn::Div(c.g, k255)), hn::Mul(albedo.z, hn::Div(c.b, k255))};
    }
    return sampleAlbedo(d, in, st, false, count, u, w, hn::Zero(d), hn::Zero(d), hn::Zero(d), hn::Zero(d), albedo);
}

// Shades pixels of one triangle: runs[0..runCount) into target (List false; a run shorter than
// half a vector goes to `scalar`), or the listCount pixels (xs[k], ys[k]) gathered from several
// rows into target.color[0..listCount) (List true; xs and ys are readable up to the next multiple
// of the vector length). Each vector of pixels: barycentrics, the object-space point, albedo,
// light (lightLanes), colour (storeColors).
//
// Why the texture coordinates stay written out here (the kernel's longest part): the same code
// moved into HWY_INLINE steps (a per-triangle TextureFrame, then image, projected and lane-by-lane
// coordinates and the sampling, as functions) gave the same pixels but 5.0 % more instructions in
// the Phong + image kernel, from register allocation (46.06 M -> 48.39 M; the shade stage +1.2 %
// on default.json: callgrind, 640x360, one thread, AVX2, 2026-12-19). Moving the lighting, the
// solid texture and the store out, as they are now, cost nothing (shadeTile 209.59 -> 209.70 M
// on default.json, 198.93 -> 198.64 M on projections.json, the same on procedural and bump).
template <Shading S, Albedo A, bool Bump, bool List>
void shadeT(const ShadeInputs& in, const Triangle& t, const PixelRun* runs, int runCount, const std::int32_t* xs,
            const std::int32_t* ys, int listCount, const RunTarget& target, ShadeRunFn scalar) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    const DrawState& st = in.states[t.state];
    const Material& mat = st.material;
    const Varyings* v[3] = {&in.varyings[t.v[0]], &in.varyings[t.v[1]], &in.varyings[t.v[2]]};

    // The triangle's frame (TriangleFrame in shade.cpp); its gradients come from setup.
    const float iw0 = t.invW[0], diw1 = t.invW[1] - iw0, diw2 = t.invW[2] - iw0;
    const float qx = t.qx, qy = t.qy;
    const bool footprint = readsFootprint(in.filter);
    constexpr bool Uv = A == Albedo::Image;  // the per-triangle texture coordinates
    const TriangleTexcoords* tc = Uv ? &in.texcoords[&t - in.triangles] : nullptr;
    const glm::vec2 ax = Uv ? tc->uvOverWdx : glm::vec2(0), ay = Uv ? tc->uvOverWdy : glm::vec2(0);

    const BaryLanes bl = baryLanes(d, t);
    constexpr bool Textured = A == Albedo::Image || A == Albedo::Projected;
    const bool gather = Textured && st.texture->mipTables().pow2;
    // A projection's d(p)/dx and d(p)/dy numerators (PerspectiveGradient in shade.cpp), per triangle.
    const bool angular = isAngular(st.projection);
    float pax[3] = {0, 0, 0}, pay[3] = {0, 0, 0};
    // The solid texture and the bump filtered over the footprint read the same derivatives.
    const bool solidFootprint = st.proceduralFilter && (A == Albedo::Procedural || Bump);
    FootprintLanes fl;
    if ((A == Albedo::Projected && footprint) || solidFootprint) {
        const float iw1 = iw0 + diw1, iw2 = iw0 + diw2;
        const glm::vec3 d1 = v[1]->object * iw1 - v[0]->object * iw0, d2 = v[2]->object * iw2 - v[0]->object * iw0;
        const glm::vec3 gax = d1 * t.l1x + d2 * t.l2x, gay = d1 * t.l1y + d2 * t.l2y;
        for (int c = 0; c < 3; ++c) pax[c] = gax[c], pay[c] = gay[c];
    }

    // The blends' operands, once per triangle.
    constexpr bool ReadsObject = A == Albedo::Projected || A == Albedo::Procedural || Bump;
    const Lerp3 objectLerp = ReadsObject ? lerpOf3(d, v[0]->object, v[1]->object, v[2]->object) : Lerp3{};
    const Lerp uLerp = Uv ? lerpOf(d, tc->uv[0].x, tc->uv[1].x, tc->uv[2].x) : Lerp{};
    const Lerp vLerp = Uv ? lerpOf(d, tc->uv[0].y, tc->uv[1].y, tc->uv[2].y) : Lerp{};
    const VertexLerps<S> vertex = vertexLerps<S>(d, st, v);
    const ShadowLerps shadow = shadowLerps(d, in, st, v);

    HWY_ALIGN float pox[kMaxLanes], poy[kMaxLanes], poz[kMaxLanes];  // object-space point, lane by lane
    HWY_ALIGN float ua[kMaxLanes], va[kMaxLanes], dx0[kMaxLanes], dx1[kMaxLanes], dy0[kMaxLanes], dy1[kMaxLanes];

    for (int r = 0; r < (List ? 1 : runCount); ++r) {
        int xBegin = 0, n = listCount;
        std::uint32_t* out = target.color;
        glm::vec2* uvOut = target.uv;
        BaryRow row = {hn::Zero(d), hn::Zero(d)};  // a run's row
        if constexpr (!List) {
            const PixelRun& run = runs[r];
            xBegin = run.x, n = run.length;
            out = target.colorAt(run);
            uvOut = target.uvAt(run);
            if (n < lanes / 2) {  // see shadeRunsSimd
                scalar(in, t, run.y, run.x, run.x + run.length, out, uvOut);
                continue;
            }
            row = baryRow(d, t, run.y);
        }
        for (int k = 0; k < n; k += lanes) {
            const int count = std::min(lanes, n - k);
            const Bary bc = baryAt<List>(d, bl, row, xs, ys, List ? k : xBegin + k);  // as the scalar kernel
            const V invQ = bc.invQ, b1 = bc.b1, b2 = bc.b2;

            // The object-space point, blended once for what reads it: a projection, a solid texture
            // and the bump.
            V3 po = {hn::Zero(d), hn::Zero(d), hn::Zero(d)};
            if constexpr (ReadsObject) po = at3(objectLerp, b1, b2);

            V3 albedo = set3(d, mat.color);
            if constexpr (Textured) {
                V u, w, dux = hn::Zero(d), dvx = dux, duy = dux, dvy = dux;
                if constexpr (A == Albedo::Image) {
                    u = at(uLerp, b1, b2);
                    w = at(vLerp, b1, b2);
                    if (footprint) {
                        const V vqx = hn::Set(d, qx), vqy = hn::Set(d, qy);
                        dux = hn::Mul(hn::Sub(hn::Set(d, ax.x), hn::Mul(u, vqx)), invQ);
                        dvx = hn::Mul(hn::Sub(hn::Set(d, ax.y), hn::Mul(w, vqx)), invQ);
                        duy = hn::Mul(hn::Sub(hn::Set(d, ay.x), hn::Mul(u, vqy)), invQ);
                        dvy = hn::Mul(hn::Sub(hn::Set(d, ay.y), hn::Mul(w, vqy)), invQ);
                    }
                } else if (st.projection == Projection::Planar || in.filter != Filter::Nearest) {
                    // A per-pixel projection (shadeRun in shade.cpp) in vectors: the point, its screen
                    // derivatives, the projection, the seam's wrap. Scale and offset as the scalar code.
                    V ru, rv;
                    projectLanes(d, st.projection, po, ru, rv);
                    const V sx = hn::Set(d, st.texScale.x), sy = hn::Set(d, st.texScale.y);
                    u = hn::Add(hn::Mul(ru, sx), hn::Set(d, st.texOffset.x));
                    w = hn::Add(hn::Mul(rv, sy), hn::Set(d, st.texOffset.y));
                    if (footprint) {
                        const V vqx = hn::Set(d, qx), vqy = hn::Set(d, qy);
                        const auto delta = [&](const float* numerator, V vq, V& du, V& dv) HWY_ATTR {
                            const auto step = [&](int c, V pc) HWY_ATTR {
                                return hn::Add(pc, hn::Mul(hn::Sub(hn::Set(d, numerator[c]), hn::Mul(pc, vq)), invQ));
                            };
                            V nu, nv;
                            projectLanes(d, st.projection, {step(0, po.x), step(1, po.y), step(2, po.z)}, nu, nv);
                            du = hn::Sub(nu, ru);
                            if (angular) du = hn::Sub(du, hn::Round(du));  // wrapDelta
                            du = hn::Mul(du, sx);
                            dv = hn::Mul(hn::Sub(nv, rv), sy);
                        };
                        delta(pax, vqx, dux, dvx);
                        delta(pay, vqy, duy, dvy);
                    }
                } else {
                    // Nearest filtering with an angular projection: atan2 and acos lane by lane with
                    // libm's, so that every lane picks the scalar kernel's texel.
                    hn::Store(po.x, d, pox);
                    hn::Store(po.y, d, poy);
                    hn::Store(po.z, d, poz);
                    HWY_ALIGN float gx[3][kMaxLanes], gy[3][kMaxLanes];
                    if (footprint) {
                        const V vqx = hn::Set(d, qx), vqy = hn::Set(d, qy);
                        const V pc[3] = {po.x, po.y, po.z};
                        for (int c = 0; c < 3; ++c) {
                            hn::Store(hn::Mul(hn::Sub(hn::Set(d, pax[c]), hn::Mul(pc[c], vqx)), invQ), d, gx[c]);
                            hn::Store(hn::Mul(hn::Sub(hn::Set(d, pay[c]), hn::Mul(pc[c], vqy)), invQ), d, gy[c]);
                        }
                    }
                    for (int i = 0; i < lanes; ++i) {
                        if (i >= count) {  // past the pixels: any texel will do
                            ua[i] = va[i] = dx0[i] = dx1[i] = dy0[i] = dy1[i] = 0;
                            continue;
                        }
                        const glm::vec3 p(pox[i], poy[i], poz[i]);
                        const glm::vec2 raw = projectTexcoord(st.projection, p, glm::vec2(0));  // never Uv here
                        const glm::vec2 uv = raw * st.texScale + st.texOffset;                // applyScaleOffset
                        glm::vec2 ddx{0}, ddy{0};
                        if (footprint) {
                            auto delta = [&](glm::vec3 dp) {
                                glm::vec2 dd = projectTexcoord(st.projection, p + dp, glm::vec2(0)) - raw;
                                if (angular) dd.x = wrapDelta(dd.x);
                                return dd * st.texScale;
                            };
                            ddx = delta({gx[0][i], gx[1][i], gx[2][i]});
                            ddy = delta({gy[0][i], gy[1][i], gy[2][i]});
                        }
                        ua[i] = uv.x, va[i] = uv.y, dx0[i] = ddx.x, dx1[i] = ddx.y, dy0[i] = ddy.x, dy1[i] = ddy.y;
                    }
                    u = hn::Load(d, ua), w = hn::Load(d, va);
                    dux = hn::Load(d, dx0), dvx = hn::Load(d, dx1), duy = hn::Load(d, dy0), dvy = hn::Load(d, dy1);
                }
                if (uvOut) {
                    hn::Store(u, d, ua);
                    hn::Store(w, d, va);
                    for (int i = 0; i < count; ++i) uvOut[k + i] = glm::vec2(ua[i], va[i]);
                }
                albedo = sampleAlbedo(d, in, st, gather, count, u, w, dux, dvx, duy, dvy, albedo);
            }

            if (solidFootprint) {  // the object point's screen derivatives (PerspectiveGradient in shade.cpp)
                const V vqx = hn::Set(d, qx), vqy = hn::Set(d, qy);
                const V pc[3] = {po.x, po.y, po.z};
                for (int c = 0; c < 3; ++c) {
                    hn::Store(pc[c], d, fl.p[c]);
                    hn::Store(hn::Mul(hn::Sub(hn::Set(d, pax[c]), hn::Mul(pc[c], vqx)), invQ), d, fl.dx[c]);
                    hn::Store(hn::Mul(hn::Sub(hn::Set(d, pay[c]), hn::Mul(pc[c], vqy)), invQ), d, fl.dy[c]);
                }
            }
            if constexpr (A == Albedo::Procedural)
                albedo = solidFootprint ? proceduralAlbedoFiltered(d, st.procedural, fl, po, count, albedo)
                                   : proceduralAlbedo(d, st.procedural, po, albedo);

            V3 diffuse, specular;
            lightLanes<S, Bump>(d, in, t, st, vertex, shadow, po, solidFootprint ? &fl : nullptr, b1, b2, count, diffuse, specular);
            const V3 c = {madd<Arith::Fused>(albedo.x, diffuse.x, specular.x), madd<Arith::Fused>(albedo.y, diffuse.y, specular.y),
                          madd<Arith::Fused>(albedo.z, diffuse.z, specular.z)};
            storeColors(d, c, count, out + k);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The msaa edge jobs of one draw state with a triangle a lane (shadeEdgePixels in shade.cpp):
// lane i shades triangle *tris[i] of batch *ins[i] at the centre of pixel (xs[i], ys[i]). Each
// lane's constants are gathered from its own triangle, as shadeT forms them (a blend's a, b - a
// and c - a; iw0 + (iw1 - iw0)), and then every lane performs shadeT's List operations in their
// order, so each colour is the bits shadeT gives it: a tile's few states fill whole vectors where
// its triangles' lists of three pixels did not.
namespace edge {
enum Field {
    L1x, L1y, L2x, L2y, X0, Y0, Iw0, Diw1, Diw2, Iw1, Iw2, Qx, Qy,
    U, Vv = U + 3, Ax = Vv + 3, Ay = Ax + 2,  // Image: the blends of u and v; uv/w's gradients
    Light = Ay + 2,                           // Gouraud: diffuse, specular; Phong: world, normal, diffuse; Flat: the two terms
    kFields = Light + 27
};
using Lanes = float[kFields][kMaxLanes];
inline void putBlend(Lanes& f, int field, int i, float a, float b, float c) {
    f[field][i] = a, f[field + 1][i] = b - a, f[field + 2][i] = c - a;
}
inline void putBlend3(Lanes& f, int field, int i, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    for (int k = 0; k < 3; ++k) putBlend(f, field + 3 * k, i, a[k], b[k], c[k]);
}
}  // namespace edge

template <Arith A = Arith::Exact>
HWY_INLINE V blendLanes(D d, const edge::Lanes& f, int field, V w1, V w2) {
    return madd<A>(hn::Load(d, f[field + 2]), w2, madd<A>(hn::Load(d, f[field + 1]), w1, hn::Load(d, f[field])));
}
template <Arith A = Arith::Exact>
HWY_INLINE V3 blend3Lanes(D d, const edge::Lanes& f, int field, V w1, V w2) {
    return {blendLanes<A>(d, f, field, w1, w2), blendLanes<A>(d, f, field + 3, w1, w2), blendLanes<A>(d, f, field + 6, w1, w2)};
}

//
// Exact: the scalar kernel's bits instead (shadeRun in shade.cpp, which shades a small triangle's
// runs of under half a vector): every operation Exact, the sampler's too (nearest or bilinear),
// for flat and Gouraud draws without shadows; shadeTile pools those pixels by draw state, as
// shadeEdgePixels pools the edge jobs, where one pixel at a time had been the largest cost of
// sphere500-textured's shading.
template <Shading S, Albedo A, bool Exact = false>
void shadeLanesT(const ShadeInputs* const* ins, const Triangle* const* tris, const std::int32_t* xs,
                 const std::int32_t* ys, int n, std::uint32_t* out) {
    static_assert(!Exact || S != Shading::Phong, "the exact form is for flat and Gouraud draws");
    constexpr Arith LA = Exact ? Arith::Exact : Arith::Fused;  // the lighting's and the colour's
    using namespace edge;
    const D d;
    const DI di;
    const int lanes = int(hn::Lanes(d));
    const ShadeInputs& in = *ins[0];  // what lanes share: the state, the light, the filter
    const DrawState& st = in.states[tris[0]->state];
    const Material& mat = st.material;
    const bool footprint = readsFootprint(in.filter);
    constexpr bool Uv = A == Albedo::Image;
    const bool gather = Uv && st.texture->mipTables().pow2;
    const V half = hn::Set(d, 0.5f), one = hn::Set(d, 1.0f);
    // The footprint's fields (Qx, Qy, Ax, Ay) only where the sampler reads them.
    const bool gradients = Uv && !Exact && footprint;
    // The fields a lane's triangle fills: the edge and depth terms, then the texture's, then the
    // lighting's (flat: two terms; Gouraud: two blends; Phong: two or three blends).
    const int lightFields = S == Shading::Flat ? 6 : S == Shading::Gouraud ? 18 : st.vertexColors ? 27 : 18;
    HWY_ALIGN Lanes f;
    HWY_ALIGN std::int32_t slotOf[kMaxLanes];
    for (int k = 0; k < n; k += lanes) {
        const int count = std::min(lanes, n - k);
        // A triangle's constants once per vector, not once per lane: consecutive jobs of one
        // triangle (a run's pixels, an edge's samples) share a slot of f, and after the fill
        // every field's slots are spread to the lanes with one table lookup. The values are the
        // same floats, so the colours are the same bits.
        int slot = -1;
        const Triangle* lastT = nullptr;
        const ShadeInputs* lastIn = nullptr;
        for (int i = 0; i < lanes; ++i) {
            const int j = k + std::min(i, count - 1);  // past the end: the last job again
            if (tris[j] == lastT && ins[j] == lastIn) {
                slotOf[i] = slot;
                continue;
            }
            lastT = tris[j], lastIn = ins[j];
            const int s = ++slot;
            slotOf[i] = s;
            const Triangle& t = *tris[j];
            const ShadeInputs& tin = *ins[j];
            const Varyings* v[3] = {&tin.varyings[t.v[0]], &tin.varyings[t.v[1]], &tin.varyings[t.v[2]]};
            const float iw0 = t.invW[0], diw1 = t.invW[1] - iw0, diw2 = t.invW[2] - iw0;
            f[L1x][s] = t.l1x, f[L1y][s] = t.l1y, f[L2x][s] = t.l2x, f[L2y][s] = t.l2y, f[X0][s] = t.x0, f[Y0][s] = t.y0;
            f[Iw0][s] = iw0, f[Diw1][s] = diw1, f[Diw2][s] = diw2, f[Iw1][s] = iw0 + diw1, f[Iw2][s] = iw0 + diw2;
            if constexpr (Uv) {
                const TriangleTexcoords& tc = tin.texcoords[&t - tin.triangles];
                putBlend(f, U, s, tc.uv[0].x, tc.uv[1].x, tc.uv[2].x);
                putBlend(f, Vv, s, tc.uv[0].y, tc.uv[1].y, tc.uv[2].y);
                if (gradients) {
                    f[Qx][s] = t.qx, f[Qy][s] = t.qy;
                    f[Ax][s] = tc.uvOverWdx.x, f[Ax + 1][s] = tc.uvOverWdx.y, f[Ay][s] = tc.uvOverWdy.x, f[Ay + 1][s] = tc.uvOverWdy.y;
                }
            }
            if constexpr (S == Shading::Flat) {
                const TriangleFlat& flat = tin.flats[&t - tin.triangles];
                for (int c = 0; c < 3; ++c) f[Light + c][s] = flat.diffuse[c], f[Light + 3 + c][s] = flat.specular[c];
            } else if constexpr (S == Shading::Gouraud) {
                putBlend3(f, Light, s, v[0]->diffuse, v[1]->diffuse, v[2]->diffuse);
                putBlend3(f, Light + 9, s, v[0]->specular, v[1]->specular, v[2]->specular);
            } else {
                putBlend3(f, Light, s, v[0]->world, v[1]->world, v[2]->world);
                putBlend3(f, Light + 9, s, v[0]->normal, v[1]->normal, v[2]->normal);
                if (st.vertexColors) putBlend3(f, Light + 18, s, v[0]->diffuse, v[1]->diffuse, v[2]->diffuse);
            }
        }
        if (slot + 1 < lanes) {
            const auto at = hn::IndicesFromVec(d, hn::Load(di, slotOf));
            const auto spread = [&](int from, int to) HWY_ATTR {
                for (int field = from; field < to; ++field) hn::Store(hn::TableLookupLanes(hn::Load(d, f[field]), at), d, f[field]);
            };
            spread(L1x, Qx);
            if constexpr (Uv) {
                spread(U, Ax);
                if (gradients) spread(Qx, Qy + 1), spread(Ax, Ay + 2);
            }
            spread(Light, Light + lightFields);
        }
        const auto get = [&](int field) HWY_ATTR { return hn::Load(d, f[field]); };
        // Barycentrics as shadeT's List form.
        const V px = hn::Sub(hn::Add(hn::ConvertTo(d, hn::LoadU(di, xs + k)), half), get(X0));
        const V pyv = hn::Sub(hn::Add(hn::ConvertTo(d, hn::LoadU(di, ys + k)), half), get(Y0));
        const V l1 = hn::Add(hn::Mul(get(L1x), px), hn::Mul(get(L1y), pyv));
        const V l2 = hn::Add(hn::Mul(get(L2x), px), hn::Mul(get(L2y), pyv));
        const V invQ = hn::Div(one, hn::Add(hn::Add(get(Iw0), hn::Mul(l1, get(Diw1))), hn::Mul(l2, get(Diw2))));
        const V b1 = hn::Mul(hn::Mul(l1, get(Iw1)), invQ);
        const V b2 = hn::Mul(hn::Mul(l2, get(Iw2)), invQ);

        V3 albedo = set3(d, mat.color);
        if constexpr (Uv) {
            const V u = blendLanes(d, f, U, b1, b2), w = blendLanes(d, f, Vv, b1, b2);
            if constexpr (Exact) {
                albedo = sampleAlbedoExact(d, in, st, gather, count, u, w, albedo);
            } else {
                V dux = hn::Zero(d), dvx = dux, duy = dux, dvy = dux;
                if (footprint) {
                    const V vqx = get(Qx), vqy = get(Qy);
                    dux = hn::Mul(hn::Sub(get(Ax), hn::Mul(u, vqx)), invQ);
                    dvx = hn::Mul(hn::Sub(get(Ax + 1), hn::Mul(w, vqx)), invQ);
                    duy = hn::Mul(hn::Sub(get(Ay), hn::Mul(u, vqy)), invQ);
                    dvy = hn::Mul(hn::Sub(get(Ay + 1), hn::Mul(w, vqy)), invQ);
                }
                albedo = sampleAlbedo(d, in, st, gather, count, u, w, dux, dvx, duy, dvy, albedo);
            }
        }

        // lightLanes, the terms from the lanes.
        V3 diffuse, specular;
        if constexpr (S == Shading::Flat) {
            diffuse = {get(Light), get(Light + 1), get(Light + 2)};
            specular = {get(Light + 3), get(Light + 4), get(Light + 5)};
        } else if constexpr (S == Shading::Gouraud) {
            diffuse = blend3Lanes<LA>(d, f, Light, b1, b2);
            specular = blend3Lanes<LA>(d, f, Light + 9, b1, b2);
        } else {
            const V3 p = blend3Lanes<Arith::Fused>(d, f, Light, b1, b2);
            const V3 nrm = normalize3<Arith::Fused>(d, blend3Lanes<Arith::Fused>(d, f, Light + 9, b1, b2));
            blinnPhong<Arith::Fused>(d, in.light, mat, p, nrm, diffuse, specular);
            if (st.vertexColors) {
                const V3 c = blend3Lanes<Arith::Fused>(d, f, Light + 18, b1, b2);
                diffuse = {hn::Mul(diffuse.x, c.x), hn::Mul(diffuse.y, c.y), hn::Mul(diffuse.z, c.z)};
            }
        }
        const V3 c = {madd<LA>(albedo.x, diffuse.x, specular.x), madd<LA>(albedo.y, diffuse.y, specular.y),
                      madd<LA>(albedo.z, diffuse.z, specular.z)};
        storeColors<LA>(d, c, count, out + k);
    }
}

// Calls body.template operator()<S, A, Bump>() for the kernel `which` names.
template <class Body>
HWY_INLINE void withKernel(int which, Body&& body) {
    switch (SimdKernel(which)) {
    case SimdKernel::FlatPlain: return body.template operator()<Shading::Flat, Albedo::Plain, false>();
    case SimdKernel::FlatTextured: return body.template operator()<Shading::Flat, Albedo::Image, false>();
    case SimdKernel::FlatProcedural: return body.template operator()<Shading::Flat, Albedo::Procedural, false>();
    case SimdKernel::GouraudPlain: return body.template operator()<Shading::Gouraud, Albedo::Plain, false>();
    case SimdKernel::GouraudTextured: return body.template operator()<Shading::Gouraud, Albedo::Image, false>();
    case SimdKernel::GouraudProcedural: return body.template operator()<Shading::Gouraud, Albedo::Procedural, false>();
    case SimdKernel::PhongPlain: return body.template operator()<Shading::Phong, Albedo::Plain, false>();
    case SimdKernel::PhongTextured: return body.template operator()<Shading::Phong, Albedo::Image, false>();
    case SimdKernel::PhongProcedural: return body.template operator()<Shading::Phong, Albedo::Procedural, false>();
    case SimdKernel::PhongPlainBump: return body.template operator()<Shading::Phong, Albedo::Plain, true>();
    case SimdKernel::PhongTexturedBump: return body.template operator()<Shading::Phong, Albedo::Image, true>();
    case SimdKernel::PhongProceduralBump: return body.template operator()<Shading::Phong, Albedo::Procedural, true>();
    case SimdKernel::FlatProjected: return body.template operator()<Shading::Flat, Albedo::Projected, false>();
    case SimdKernel::GouraudProjected: return body.template operator()<Shading::Gouraud, Albedo::Projected, false>();
    case SimdKernel::PhongProjected: return body.template operator()<Shading::Phong, Albedo::Projected, false>();
    case SimdKernel::PhongProjectedBump: return body.template operator()<Shading::Phong, Albedo::Projected, true>();
    }
}

// One entry point per target and form; `which` is a SimdKernel and `scalar` the same kernel in
// scalar form. A run of fewer pixels than half a vector goes to the scalar kernel: the vector's fixed cost
// (the divisions, square roots and gathers of every lane) is more than their scalar cost
// (sphere500-textured, whose triangles are a few pixels wide, shaded 2x slower without this on
// AVX-512; interleaved bench runs with thresholds 0, 4, 8, 12, 16). shadeTile gathers a
// triangle's short runs from several rows into one list first (shadePixelsSimd).
void shadeRunsSimd(int which, ShadeRunFn scalar, const ShadeInputs& in, const Triangle& t, const PixelRun* runs,
                   int count, const RunTarget& target) {
    withKernel(which, [&]<Shading S, Albedo A, bool Bump>() HWY_ATTR {
        shadeT<S, A, Bump, false>(in, t, runs, count, nullptr, nullptr, 0, target, scalar);
    });
}

void shadeRunSimd(int which, ShadeRunFn scalar, const ShadeInputs& in, const Triangle& t, int y, int xBegin, int xEnd,
                  std::uint32_t* out, glm::vec2* uvOut) {
    // Checked before the kernel sets the triangle up: most runs of a scene of tiny triangles.
    if (xEnd - xBegin < int(hn::Lanes(D())) / 2) return scalar(in, t, y, xBegin, xEnd, out, uvOut);
    const PixelRun run{std::uint16_t(y), std::uint16_t(xBegin), std::uint16_t(xEnd - xBegin)};
    shadeRunsSimd(which, scalar, in, t, &run, 1, {out, uvOut, 0, xBegin});
}

// Every list in vectors: shadeTile shades a triangle's short runs one by one instead when, all
// together, they would not fill half a vector.
void shadePixelsSimd(int which, const ShadeInputs& in, const Triangle& t, const std::int32_t* xs, const std::int32_t* ys,
                     int n, std::uint32_t* out, glm::vec2* uvOut) {
    withKernel(which, [&]<Shading S, Albedo A, bool Bump>() HWY_ATTR {
        shadeT<S, A, Bump, true>(in, t, nullptr, 0, xs, ys, n, {out, uvOut, 0, 0}, nullptr);
    });
}

// The edge jobs a triangle a lane: the kernels without a bump, of plain colour or an image at
// per-vertex coordinates (hasLanesKernel).
void shadeLanesSimd(int which, const ShadeInputs* const* ins, const Triangle* const* tris, const std::int32_t* xs,
                    const std::int32_t* ys, int n, std::uint32_t* out) {
    withKernel(which, [&]<Shading S, Albedo A, bool Bump>() HWY_ATTR {
        if constexpr (!Bump && (A == Albedo::Plain || A == Albedo::Image)) shadeLanesT<S, A>(ins, tris, xs, ys, n, out);
    });
}

// shadeTile's small triangles a triangle a lane, to the scalar kernel's bits: the flat and Gouraud
// kernels of plain colour or an image at per-vertex coordinates (hasExactLanesKernel).
void shadeExactLanesSimd(int which, const ShadeInputs* const* ins, const Triangle* const* tris, const std::int32_t* xs,
                         const std::int32_t* ys, int n, std::uint32_t* out) {
    withKernel(which, [&]<Shading S, Albedo A, bool Bump>() HWY_ATTR {
        if constexpr (!Bump && S != Shading::Phong && (A == Albedo::Plain || A == Albedo::Image))
            shadeLanesT<S, A, true>(ins, tris, xs, ys, n, out);
    });
}

int shortRunSimd() { return int(hn::Lanes(D())); }

void shadowVisibilityLanesSimd(const ShadowLookup& lookup, const glm::vec3* p, const glm::vec3* n, int count, float* out) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    HWY_ALIGN float a[6][kMaxLanes], vis[kMaxLanes];
    for (int k = 0; k < count; k += lanes) {
        const int m = std::min(lanes, count - k);
        for (int i = 0; i < lanes; ++i)
            for (int c = 0; c < 3; ++c) {
                a[c][i] = p[k + std::min(i, m - 1)][c];
                a[3 + c][i] = n[k + std::min(i, m - 1)][c];
            }
        const V3 vp = {hn::Load(d, a[0]), hn::Load(d, a[1]), hn::Load(d, a[2])};
        const V3 vn = {hn::Load(d, a[3]), hn::Load(d, a[4]), hn::Load(d, a[5])};
        hn::Store(visibilityOf(d, lookup, vp, vn, m), d, vis);
        for (int i = 0; i < m; ++i) out[k + i] = vis[i];
    }
}

void sampleLanesSimd(const Texture& tex, Filter filter, int maxAnisotropy, const SampleLanes& in, glm::vec3* out) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    HWY_ALIGN float r[kMaxLanes], g[kMaxLanes], b[kMaxLanes];
    for (int k = 0; k + lanes <= in.count; k += lanes) {
        const sample::Rgb<D> c = sample::sample(d, tex, filter, maxAnisotropy, hn::LoadU(d, in.u + k), hn::LoadU(d, in.v + k),
                                                hn::LoadU(d, in.dux + k), hn::LoadU(d, in.dvx + k),
                                                hn::LoadU(d, in.duy + k), hn::LoadU(d, in.dvy + k));
        hn::Store(c.r, d, r);
        hn::Store(c.g, d, g);
        hn::Store(c.b, d, b);
        for (int i = 0; i < lanes; ++i) out[k + i] = {r[i], g[i], b[i]};
    }
}

void filteredProceduralLanesSimd(const ProceduralParams& params, const glm::vec3* p, const ObjectFootprint* footprint,
                                 int count, glm::vec3* out) {
    const D d;
    const int lanes = int(hn::Lanes(d));
    FootprintLanes fl;
    HWY_ALIGN float r[kMaxLanes], g[kMaxLanes], b[kMaxLanes];
    for (int k = 0; k + lanes <= count; k += lanes) {
        for (int i = 0; i < lanes; ++i)
            for (int c = 0; c < 3; ++c) {
                fl.p[c][i] = p[k + i][c];
                fl.dx[c][i] = footprint[k + i].dx[c];
                fl.dy[c][i] = footprint[k + i].dy[c];
            }
        const V3 po = {hn::Load(d, fl.p[0]), hn::Load(d, fl.p[1]), hn::Load(d, fl.p[2])};
        const V3 c = proceduralAlbedoFiltered(d, params, fl, po, lanes, set3(d, glm::vec3(1)));
        hn::Store(c.x, d, r);
        hn::Store(c.y, d, g);
        hn::Store(c.z, d, b);
        for (int i = 0; i < lanes; ++i) out[k + i] = {r[i], g[i], b[i]};
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texview {

HWY_EXPORT(shadeRunSimd);
HWY_EXPORT(shadePixelsSimd);
HWY_EXPORT(shadeRunsSimd);
HWY_EXPORT(shadeLanesSimd);
HWY_EXPORT(shadeExactLanesSimd);
HWY_EXPORT(shortRunSimd);
HWY_EXPORT(shadowVisibilityLanesSimd);
HWY_EXPORT(sampleLanesSimd);
HWY_EXPORT(filteredProceduralLanesSimd);

namespace {
constexpr Shading shadingOf(SimdKernel k) {
    switch (k) {
    case SimdKernel::FlatPlain:
    case SimdKernel::FlatTextured:
    case SimdKernel::FlatProcedural:
    case SimdKernel::FlatProjected: return Shading::Flat;
    case SimdKernel::GouraudPlain:
    case SimdKernel::GouraudTextured:
    case SimdKernel::GouraudProcedural:
    case SimdKernel::GouraudProjected: return Shading::Gouraud;
    default: return Shading::Phong;
    }
}
constexpr TexKind kindOf(SimdKernel k) {
    switch (k) {
    case SimdKernel::FlatTextured:
    case SimdKernel::GouraudTextured:
    case SimdKernel::PhongTextured:
    case SimdKernel::PhongTexturedBump: return TexKind::TriangleUv;
    case SimdKernel::FlatProcedural:
    case SimdKernel::GouraudProcedural:
    case SimdKernel::PhongProcedural:
    case SimdKernel::PhongProceduralBump: return TexKind::Procedural;
    case SimdKernel::FlatProjected:
    case SimdKernel::GouraudProjected:
    case SimdKernel::PhongProjected:
    case SimdKernel::PhongProjectedBump: return TexKind::ProjectPerPixel;
    default: return TexKind::None;
    }
}

// The scalar kernel stands in for runs shorter than half a vector; it reads the bump from the
// draw state, so the bump kernels share it.
template <SimdKernel K>
void dispatched(const ShadeInputs& in, const Triangle& t, int y, int xBegin, int xEnd, std::uint32_t* out,
                glm::vec2* uvOut) {
    static const ShadeRunFn scalar = selectScalarShadeKernel(shadingOf(K), kindOf(K), TexCoordMode::Perspective);
    HWY_DYNAMIC_DISPATCH(shadeRunSimd)(int(K), scalar, in, t, y, xBegin, xEnd, out, uvOut);
}

template <SimdKernel K>
void dispatchedPixels(const ShadeInputs& in, const Triangle& t, const std::int32_t* xs, const std::int32_t* ys, int n,
                      std::uint32_t* out, glm::vec2* uvOut) {
    HWY_DYNAMIC_DISPATCH(shadePixelsSimd)(int(K), in, t, xs, ys, n, out, uvOut);
}

template <SimdKernel K>
void dispatchedRuns(const ShadeInputs& in, const Triangle& t, const PixelRun* runs, int count, const RunTarget& target) {
    static const ShadeRunFn scalar = selectScalarShadeKernel(shadingOf(K), kindOf(K), TexCoordMode::Perspective);
    HWY_DYNAMIC_DISPATCH(shadeRunsSimd)(int(K), scalar, in, t, runs, count, target);
}
template <SimdKernel K>
void dispatchedLanes(const ShadeInputs* const* ins, const Triangle* const* tris, const std::int32_t* xs,
                     const std::int32_t* ys, int n, std::uint32_t* out) {
    HWY_DYNAMIC_DISPATCH(shadeLanesSimd)(int(K), ins, tris, xs, ys, n, out);
}
template <SimdKernel K>
void dispatchedExactLanes(const ShadeInputs* const* ins, const Triangle* const* tris, const std::int32_t* xs,
                          const std::int32_t* ys, int n, std::uint32_t* out) {
    HWY_DYNAMIC_DISPATCH(shadeExactLanesSimd)(int(K), ins, tris, xs, ys, n, out);
}
constexpr bool hasExactLanesKernel(SimdKernel k) {
    return k == SimdKernel::FlatPlain || k == SimdKernel::FlatTextured || k == SimdKernel::GouraudPlain ||
           k == SimdKernel::GouraudTextured;
}
constexpr bool hasLanesKernel(SimdKernel k) {
    return k == SimdKernel::FlatPlain || k == SimdKernel::FlatTextured || k == SimdKernel::GouraudPlain ||
           k == SimdKernel::GouraudTextured || k == SimdKernel::PhongPlain || k == SimdKernel::PhongTextured;
}
struct Entry {
    ShadeRunFn run;
    ShadePixelsFn pixels;
    ShadeRunsFn runs;
    ShadeLanesFn lanes;
    ShadeLanesFn exact;
};
template <SimdKernel K>
constexpr Entry entry() {
    return {&dispatched<K>, &dispatchedPixels<K>, &dispatchedRuns<K>, hasLanesKernel(K) ? &dispatchedLanes<K> : nullptr,
            hasExactLanesKernel(K) ? &dispatchedExactLanes<K> : nullptr};
}

template <SimdKernel Plain, SimdKernel Image, SimdKernel Procedural, SimdKernel Projected>
Entry byAlbedo(TexKind kind) {
    switch (kind) {
    case TexKind::TriangleUv: return entry<Image>();
    case TexKind::Procedural: return entry<Procedural>();
    case TexKind::ProjectPerPixel: return entry<Projected>();
    default: return entry<Plain>();
    }
}

Entry select(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    // Per-vertex texture coordinates only in perspective mode (affine and subdivided stay scalar);
    // per-pixel projections, procedural textures and plain colours have no per-vertex coordinates.
    if (kind == TexKind::TriangleUv && mode != TexCoordMode::Perspective) return {nullptr, nullptr, nullptr, nullptr, nullptr};
    using K = SimdKernel;
    switch (shading) {
    case Shading::Flat: return byAlbedo<K::FlatPlain, K::FlatTextured, K::FlatProcedural, K::FlatProjected>(kind);
    case Shading::Gouraud:
        return byAlbedo<K::GouraudPlain, K::GouraudTextured, K::GouraudProcedural, K::GouraudProjected>(kind);
    case Shading::Phong:
        if (bumpPerPixel)
            return byAlbedo<K::PhongPlainBump, K::PhongTexturedBump, K::PhongProceduralBump, K::PhongProjectedBump>(kind);
        return byAlbedo<K::PhongPlain, K::PhongTextured, K::PhongProcedural, K::PhongProjected>(kind);
    }
    return {nullptr, nullptr, nullptr, nullptr, nullptr};
}
}  // namespace

ShadeRunFn selectSimdShadeKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    return select(shading, kind, mode, bumpPerPixel).run;
}

ShadePixelsFn selectSimdPixelsKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    return select(shading, kind, mode, bumpPerPixel).pixels;
}
ShadeRunsFn selectSimdRunsKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    return select(shading, kind, mode, bumpPerPixel).runs;
}
ShadeLanesFn selectSimdLanesKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    return select(shading, kind, mode, bumpPerPixel).lanes;
}
ShadeLanesFn selectSimdExactLanesKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    return select(shading, kind, mode, bumpPerPixel).exact;
}

int simdShortRun() { return HWY_DYNAMIC_DISPATCH(shortRunSimd)(); }

void shadowVisibilityLanes(const ShadowLookup& lookup, const glm::vec3* p, const glm::vec3* n, int count, float* out) {
    HWY_DYNAMIC_DISPATCH(shadowVisibilityLanesSimd)(lookup, p, n, count, out);
}

void sampleLanes(const Texture& tex, Filter filter, int maxAnisotropy, const SampleLanes& in, glm::vec3* out) {
    HWY_DYNAMIC_DISPATCH(sampleLanesSimd)(tex, filter, maxAnisotropy, in, out);
}

void filteredProceduralLanes(const ProceduralParams& params, const glm::vec3* p, const ObjectFootprint* footprint,
                             int count, glm::vec3* out) {
    HWY_DYNAMIC_DISPATCH(filteredProceduralLanesSimd)(params, p, footprint, count, out);
}

}  // namespace texview
#endif  // HWY_ONCE
