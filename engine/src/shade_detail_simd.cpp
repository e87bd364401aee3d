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

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// ---------------------------------------------------------------------------------------------
// Surface detail (surface_detail.cpp's detailRun) in vectors, for a draw with a normal map and
// no height map or noise bump, untextured or with per-vertex texture coordinates: the maps'
// coordinates and their footprint with the scalar kernel's operations (Exact), the normal map
// through the image sampler (sample_simd-inl.h, render.filter), the tangent frame, the decode
// and Blinn-Phong Fused, as the other kernels. Everything else (bump, parallax, a projection or
// a solid texture, a texture whose levels are not powers of two, a triangle with no uv area)
// goes to the scalar kernel, pixel for pixel the same.
HWY_INLINE V3 cross3(V3 a, V3 b) {
    return {hn::Sub(hn::Mul(a.y, b.z), hn::Mul(a.z, b.y)), hn::Sub(hn::Mul(a.z, b.x), hn::Mul(a.x, b.z)),
            hn::Sub(hn::Mul(a.x, b.y), hn::Mul(a.y, b.x))};
}

template <bool Textured, bool List>
void detailT(const ShadeInputs& in, const Triangle& t, const PixelRun* runs, int runCount, const std::int32_t* xs,
             const std::int32_t* ys, int listCount, const RunTarget& target, ShadeRunFn scalar) {
    const D d;
    const DI di;
    const int lanes = int(hn::Lanes(d));
    const DrawState& st = in.states[t.state];
    const DetailState& ds = *st.detail;
    const Material& mat = st.material;
    if (!detailVectorDraw(st, Textured) || !detailTriangleMapped(in, t, st)) {
        if constexpr (List) {
            for (int k = 0; k < listCount; ++k)
                scalar(in, t, ys[k], xs[k], xs[k] + 1, target.color + k, target.uv ? target.uv + k : nullptr);
        } else {
            for (int r = 0; r < runCount; ++r) {
                const PixelRun& run = runs[r];
                const std::size_t at = std::size_t(run.y) * std::size_t(target.stride) + std::size_t(run.x - target.x0);
                scalar(in, t, run.y, run.x, run.x + run.length, target.color + at, target.uv ? target.uv + at : nullptr);
            }
        }
        return;
    }
    const Varyings* v[3] = {&in.varyings[t.v[0]], &in.varyings[t.v[1]], &in.varyings[t.v[2]]};
    const float iw0 = t.invW[0], diw1 = t.invW[1] - iw0, diw2 = t.invW[2] - iw0;
    const bool footprint = readsFootprint(in.filter);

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
    const Lerp3 colorLerp = st.vertexColors ? lerpOf3(d, v[0]->diffuse, v[1]->diffuse, v[2]->diffuse) : Lerp3{};

    const V vl1x = hn::Set(d, t.l1x), vl2x = hn::Set(d, t.l2x);
    const V l1yc = hn::Set(d, t.l1y), l2yc = hn::Set(d, t.l2y), y0 = hn::Set(d, t.y0);
    const V viw0 = hn::Set(d, iw0), vdiw1 = hn::Set(d, diw1), vdiw2 = hn::Set(d, diw2);
    const V viw1 = hn::Set(d, iw0 + diw1), viw2 = hn::Set(d, iw0 + diw2);
    const V half = hn::Set(d, 0.5f), x0 = hn::Set(d, t.x0), one = hn::Set(d, 1.0f), zero = hn::Zero(d);
    const V two = hn::Set(d, 2.0f), strength = hn::Set(d, ds.strength), yScale = hn::Set(d, ds.yDown ? -ds.strength : ds.strength);
    HWY_ALIGN float ua[kMaxLanes], va[kMaxLanes];

    for (int r = 0; r < (List ? 1 : runCount); ++r) {
        int xBegin = 0, n = listCount;
        std::uint32_t* out = target.color;
        glm::vec2* uvOut = target.uv;
        V vl1y = zero, vl2y = zero;
        if constexpr (!List) {
            const PixelRun& run = runs[r];
            xBegin = run.x, n = run.length;
            const std::size_t at = std::size_t(run.y) * std::size_t(target.stride) + std::size_t(run.x - target.x0);
            out = target.color + at;
            uvOut = target.uv ? target.uv + at : nullptr;
            // A run shorter than half a vector goes to the scalar kernel, as in shadeT: in vectors,
            // with the one-run entry too, default.json's six normal maps took 126.5 M Ir a frame
            // against 123.1 M so.
            if (n < lanes / 2) {
                scalar(in, t, run.y, run.x, run.x + run.length, out, uvOut);
                continue;
            }
            const float py = float(run.y) + 0.5f - t.y0;
            vl1y = hn::Set(d, t.l1y * py), vl2y = hn::Set(d, t.l2y * py);
        }
        for (int k = 0; k < n; k += lanes) {
            const int count = std::min(lanes, n - k);
            V px, l1, l2;
            if constexpr (List) {
                px = hn::Sub(hn::Add(hn::ConvertTo(d, hn::LoadU(di, xs + k)), half), x0);
                const V pyv = hn::Sub(hn::Add(hn::ConvertTo(d, hn::LoadU(di, ys + k)), half), y0);
                l1 = hn::Add(hn::Mul(vl1x, px), hn::Mul(l1yc, pyv));
                l2 = hn::Add(hn::Mul(vl2x, px), hn::Mul(l2yc, pyv));
            } else {
                px = hn::Sub(hn::Add(hn::ConvertTo(d, hn::Iota(di, xBegin + k)), half), x0);
                l1 = hn::Add(hn::Mul(vl1x, px), vl1y);
                l2 = hn::Add(hn::Mul(vl2x, px), vl2y);
            }
            const V invQ = hn::Div(one, hn::Add(hn::Add(viw0, hn::Mul(l1, vdiw1)), hn::Mul(l2, vdiw2)));
            const V b1 = hn::Mul(hn::Mul(l1, viw1), invQ);
            const V b2 = hn::Mul(hn::Mul(l2, viw2), invQ);
            const V vqx = hn::Set(d, t.qx), vqy = hn::Set(d, t.qy);

            // The frame (frameAt): N, T re-orthogonalised against it (or any unit vector across N
            // where they are parallel), B = sigma N x T.
            const V3 world = at3<Arith::Fused>(worldLerp, b1, b2);
            const V3 nv = normalize3<Arith::Fused>(d, at3<Arith::Fused>(normalLerp, b1, b2));
            const V3 e = at3<Arith::Fused>(tangentLerp, b1, b2);
            const V sigma = hn::IfThenElse(hn::Gt(dot3<Arith::Fused>(e, e), hn::Set(d, 2.25f)), hn::Set(d, -1.0f), one);
            const V ne = dot3<Arith::Fused>(nv, e);
            V3 tv = {hn::NegMulAdd(nv.x, ne, e.x), hn::NegMulAdd(nv.y, ne, e.y), hn::NegMulAdd(nv.z, ne, e.z)};
            const auto useX = hn::Lt(hn::Abs(nv.x), hn::Set(d, 0.9f));
            const V3 across = {hn::IfThenElse(useX, zero, hn::Neg(nv.z)), hn::IfThenElse(useX, nv.z, zero),
                               hn::IfThenElse(useX, hn::Neg(nv.y), nv.x)};  // N x (1,0,0) or N x (0,1,0)
            tv = unitOr3<Arith::Fused>(d, tv, normalize3<Arith::Fused>(d, across));
            const V3 c = cross3(nv, tv);
            const V3 bv = {hn::Mul(sigma, c.x), hn::Mul(sigma, c.y), hn::Mul(sigma, c.z)};

            // The normal map at the maps' coordinates over their footprint (mappedNormal).
            const V mu = at(muLerp, b1, b2), mv = at(mvLerp, b1, b2);
            V mdux = zero, mdvx = zero, mduy = zero, mdvy = zero;
            if (footprint) {
                mdux = hn::Mul(hn::Sub(hn::Set(d, max_.x), hn::Mul(mu, vqx)), invQ);
                mdvx = hn::Mul(hn::Sub(hn::Set(d, max_.y), hn::Mul(mv, vqx)), invQ);
                mduy = hn::Mul(hn::Sub(hn::Set(d, may.x), hn::Mul(mu, vqy)), invQ);
                mdvy = hn::Mul(hn::Sub(hn::Set(d, may.y), hn::Mul(mv, vqy)), invQ);
            }
            const sample::Rgb<D> texel = sample::sample(d, *ds.normalMap, in.filter, in.maxAnisotropy, mu, mv, mdux, mdvx, mduy, mdvy);
            const V3 tn = unitOr3<Arith::Fused>(
                d, {hn::Mul(hn::MulSub(texel.r, two, one), strength), hn::Mul(hn::MulSub(texel.g, two, one), yScale),
                    hn::MulSub(texel.b, two, one)},
                {zero, zero, one});
            const V3 m = {madd<Arith::Fused>(tn.z, nv.x, madd<Arith::Fused>(tn.y, bv.x, hn::Mul(tn.x, tv.x))),
                          madd<Arith::Fused>(tn.z, nv.y, madd<Arith::Fused>(tn.y, bv.y, hn::Mul(tn.x, tv.y))),
                          madd<Arith::Fused>(tn.z, nv.z, madd<Arith::Fused>(tn.y, bv.z, hn::Mul(tn.x, tv.z)))};
            const V3 nm = unitOr3<Arith::Fused>(d, m, nv);

            V3 albedo = set3(d, mat.color);
            if constexpr (Textured) {
                const V u = at(uLerp, b1, b2), w = at(vLerp, b1, b2);
                V dux = zero, dvx = zero, duy = zero, dvy = zero;
                if (footprint) {
                    dux = hn::Mul(hn::Sub(hn::Set(d, ax.x), hn::Mul(u, vqx)), invQ);
                    dvx = hn::Mul(hn::Sub(hn::Set(d, ax.y), hn::Mul(w, vqx)), invQ);
                    duy = hn::Mul(hn::Sub(hn::Set(d, ay.x), hn::Mul(u, vqy)), invQ);
                    dvy = hn::Mul(hn::Sub(hn::Set(d, ay.y), hn::Mul(w, vqy)), invQ);
                }
                if (uvOut) {
                    hn::Store(u, d, ua);
                    hn::Store(w, d, va);
                    for (int i = 0; i < count; ++i) uvOut[k + i] = glm::vec2(ua[i], va[i]);
                }
                const sample::Rgb<D> col = sample::sample(d, *st.texture, in.filter, in.maxAnisotropy, u, w, dux, dvx, duy, dvy);
                albedo = {hn::Mul(albedo.x, col.r), hn::Mul(albedo.y, col.g), hn::Mul(albedo.z, col.b)};
            }

            V3 diffuse, specular;
            blinnPhong<Arith::Fused>(d, in.light, mat, world, nm, diffuse, specular);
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

void detailRunsSimd(int textured, ShadeRunFn scalar, const ShadeInputs& in, const Triangle& t, const PixelRun* runs,
                    int count, const RunTarget& target) {
    if (textured) detailT<true, false>(in, t, runs, count, nullptr, nullptr, 0, target, scalar);
    else detailT<false, false>(in, t, runs, count, nullptr, nullptr, 0, target, scalar);
}

void detailPixelsSimd(int textured, ShadeRunFn scalar, const ShadeInputs& in, const Triangle& t, const std::int32_t* xs,
                      const std::int32_t* ys, int n, std::uint32_t* out, glm::vec2* uvOut) {
    if (textured) detailT<true, true>(in, t, nullptr, 0, xs, ys, n, {out, uvOut, 0, 0}, scalar);
    else detailT<false, true>(in, t, nullptr, 0, xs, ys, n, {out, uvOut, 0, 0}, scalar);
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
