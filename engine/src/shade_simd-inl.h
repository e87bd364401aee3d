// What the SIMD shade kernels of shade_simd.cpp and the vector detail kernel of
// shade_detail_simd.cpp share: the per-triangle blends (Lerp, at), the colour packing and the
// entries of the shadow lookup and the noise bump for the detail kernel. Included
// once per Highway target from inside each file's foreach_target pass (Highway's -inl.h
// convention), after lighting_simd-inl.h.
#if defined(TEXVIEW_SHADE_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TEXVIEW_SHADE_SIMD_INL_H_
#undef TEXVIEW_SHADE_SIMD_INL_H_
#else
#define TEXVIEW_SHADE_SIMD_INL_H_
#endif

#include <hwy/highway.h>

#include "lighting_simd-inl.h"
#include "pipeline.h"

#include <cstdint>
#include <cstring>

namespace texview {
struct DrawState;
struct ShadowLookup;
}

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;


// a + (b - a) * w1 + (c - a) * w2, per component, as blend3 in shade.cpp. What picks a texel or
// a lattice cell (texture coordinates, the object-space point) is blended Exact, so that the
// same texels and cells are read as by the scalar kernels; what is only coloured (normals,
// positions, the Gouraud terms) Fused.
//
// A kernel sets a blend's operands up once per triangle (Lerp: a, b - a and c - a as vectors) and
// applies it per vector (at): the same operations as blend, none of them per vector. Set up in
// the vector loop, they had been recomputed and broadcast again for every vector, since the
// sampler's call between them clobbers every vector register (a fifth of the Gouraud + image
// kernel's instructions).
struct Lerp {
    V a, ab, ac;
};
HWY_INLINE Lerp lerpOf(D d, float a, float b, float c) { return {hn::Set(d, a), hn::Set(d, b - a), hn::Set(d, c - a)}; }
template <Arith A = Arith::Exact>
HWY_INLINE V at(const Lerp& l, V w1, V w2) {
    return madd<A>(l.ac, w2, madd<A>(l.ab, w1, l.a));
}
struct Lerp3 {
    Lerp x, y, z;
};
HWY_INLINE Lerp3 lerpOf3(D d, glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    return {lerpOf(d, a.x, b.x, c.x), lerpOf(d, a.y, b.y, c.y), lerpOf(d, a.z, b.z, c.z)};
}
template <Arith A = Arith::Exact>
HWY_INLINE V3 at3(const Lerp3& l, V w1, V w2) {
    return {at<A>(l.x, w1, w2), at<A>(l.y, w1, w2), at<A>(l.z, w1, w2)};
}

// A triangle's perspective-correct barycentrics in vectors (TriangleFrame in shade.cpp), as the
// SIMD kernels (shadeT) and the vector detail kernel (detailT) take them: the operands broadcast
// once per triangle (baryLanes), a run's row once per run (baryRow), then per vector the scalar
// kernel's operations: px = float(x) + 0.5 - x0, py likewise, l = lx * px + ly * py,
// invQ = 1 / (iw0 + l1 diw1 + l2 diw2), b1 = l1 iw1 invQ, b2 = l2 iw2 invQ.
struct BaryLanes {
    V l1x, l2x, l1y, l2y, y0, iw0, diw1, diw2, iw1, iw2, half, x0, one;
};
HWY_INLINE BaryLanes baryLanes(D d, const Triangle& t) {
    const float iw0 = t.invW[0], diw1 = t.invW[1] - iw0, diw2 = t.invW[2] - iw0;
    return {hn::Set(d, t.l1x), hn::Set(d, t.l2x), hn::Set(d, t.l1y), hn::Set(d, t.l2y), hn::Set(d, t.y0),
            hn::Set(d, iw0),   hn::Set(d, diw1),  hn::Set(d, diw2),  hn::Set(d, iw0 + diw1), hn::Set(d, iw0 + diw2),
            hn::Set(d, 0.5f),  hn::Set(d, t.x0),  hn::Set(d, 1.0f)};
}
// A run's row y: ly * py for both barycentrics.
struct BaryRow {
    V l1, l2;
};
HWY_INLINE BaryRow baryRow(D d, const Triangle& t, int y) {
    const float py = float(y) + 0.5f - t.y0;
    return {hn::Set(d, t.l1y * py), hn::Set(d, t.l2y * py)};
}
struct Bary {
    V invQ, b1, b2;
};
// The barycentrics of a vector of pixels: List, the pixels (xs[at + i], ys[at + i]) of a list;
// else columns at, at + 1, ... of the run whose row is `row`.
template <bool List>
HWY_INLINE Bary baryAt(D d, const BaryLanes& b, const BaryRow& row, const std::int32_t* xs, const std::int32_t* ys, int at) {
    const DI di;
    V l1, l2;
    if constexpr (List) {
        const V px = hn::Sub(hn::Add(hn::ConvertTo(d, hn::LoadU(di, xs + at)), b.half), b.x0);
        const V pyv = hn::Sub(hn::Add(hn::ConvertTo(d, hn::LoadU(di, ys + at)), b.half), b.y0);
        l1 = hn::Add(hn::Mul(b.l1x, px), hn::Mul(b.l1y, pyv));
        l2 = hn::Add(hn::Mul(b.l2x, px), hn::Mul(b.l2y, pyv));
    } else {
        const V px = hn::Sub(hn::Add(hn::ConvertTo(d, hn::Iota(di, at)), b.half), b.x0);
        l1 = hn::Add(hn::Mul(b.l1x, px), row.l1);
        l2 = hn::Add(hn::Mul(b.l2x, px), row.l2);
    }
    const V invQ = hn::Div(b.one, hn::Add(hn::Add(b.iw0, hn::Mul(l1, b.diw1)), hn::Mul(l2, b.diw2)));
    return {invQ, hn::Mul(hn::Mul(l1, b.iw1), invQ), hn::Mul(hn::Mul(l2, b.iw2), invQ)};
}

// packColor: clamp to [0,1], * 255 + 0.5, truncate; RGBA8 with alpha 255.
template <Arith A = Arith::Fused>
HWY_INLINE VI packColor(D d, V3 c) {
    const DI di;
    const V zero = hn::Zero(d), one = hn::Set(d, 1.0f), k = hn::Set(d, 255.0f), half = hn::Set(d, 0.5f);
    const auto byte = [&](V v) { return hn::ConvertTo(di, madd<A>(glmMin(glmMax(v, zero), one), k, half)); };
    return hn::Or(hn::Or(byte(c.x), hn::ShiftLeft<8>(byte(c.y))),
                  hn::Or(hn::ShiftLeft<16>(byte(c.z)), hn::Set(di, std::int32_t(0xff000000u))));
}

// A vector of colours, packed, into out[0..count).
template <Arith A = Arith::Fused>
HWY_INLINE void storeColors(D d, V3 c, int count, std::uint32_t* out) {
    const DI di;
    const VI rgba = packColor<A>(d, c);
    if (count == int(hn::Lanes(d))) {
        hn::StoreU(rgba, di, reinterpret_cast<std::int32_t*>(out));
        return;
    }
    HWY_ALIGN std::int32_t packed[kMaxLanes];
    hn::Store(rgba, di, packed);
    std::memcpy(out, packed, std::size_t(count) * sizeof(std::uint32_t));
}

// SPEC §9 for a vector of pixels that blend their own point and normal (the vector detail kernel):
// vis at world points p with interpolated normals nb (visibilityOf, shade_simd.cpp), applied to
// the terms as applyShadowLanes does (ambient = ka * ambient, which vis never scales). Defined in
// shade_simd.cpp, out of line, once a vector of a shadowed draw.
void shadowTermsLanes(D d, const ShadowLookup& lookup, const glm::vec3& ambient, V3 p, V3 nb, int count, V3& diffuse,
                      V3& specular);

// The per-pixel noise bump (SPEC §2.8; shadingNormal in shade.cpp) at object points po of a
// draw with st.bumpAmplitude > 0, on the unit normals n: bumpGradient and perturbNormal's
// operations in order (bumpNormal, shade_simd.cpp), filtered over the point's screen derivatives
// pdx, pdy where st.proceduralFilter; exact: the normal bit for bit (bumpNormal's Arith::Exact),
// else fused. Out of line, for the vector detail kernel.
V3 noiseBumpLanes(D d, const DrawState& st, V3 po, V3 n, V3 pdx, V3 pdy, bool exact);

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#endif  // TEXVIEW_SHADE_SIMD_INL_H_
