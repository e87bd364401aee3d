// Micro-benchmark kernels of the roofline (roofline_kernels.h).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "roofline_kernels.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/targets.h>

#include "roofline_kernels.h"

HWY_BEFORE_NAMESPACE();
namespace roofline {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;
using DF = hn::ScalableTag<float>;
using DU = hn::RebindToUnsigned<DF>;
using DI = hn::RebindToSigned<DF>;

void storeLoopT(float* depth, std::uint32_t* ids, std::uint32_t* color, std::size_t n) {
    const DF df;
    const DU du;
    const std::size_t N = hn::Lanes(df);
    const auto far = hn::Set(df, 1e30f);
    const auto none = hn::Set(du, 0xffffffffu), bg = hn::Set(du, 0xff202020u);
    for (std::size_t i = 0; i + N <= n; i += N) {
        hn::StoreU(far, df, depth + i);
        hn::StoreU(none, du, ids + i);
        hn::StoreU(bg, du, color + i);
    }
}

std::size_t resolveLoopT(const float* sdepth, const std::uint32_t* sids, float* depth, std::uint32_t* ids,
                         std::size_t n, int samples) {
    std::size_t edges = 0;
    const DU du;
    const hn::CappedTag<std::uint32_t, 8> d8;
    const hn::CappedTag<std::uint32_t, 4> d4;
    (void)du;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t* p = sids + i * std::size_t(samples);
        bool same;
        if (samples == 8 && hn::Lanes(d8) == 8) {
            same = hn::AllTrue(d8, hn::Eq(hn::LoadU(d8, p), hn::Set(d8, p[0])));
        } else {
            same = true;
            for (int s = 0; s < samples; s += int(hn::Lanes(d4)))
                same = same && hn::AllTrue(d4, hn::Eq(hn::LoadU(d4, p + s), hn::Set(d4, p[0])));
        }
        depth[i] = sdepth[i * std::size_t(samples)];
        ids[i] = p[0];
        edges += !same;
    }
    return edges;
}

float gatherLoopT(const std::uint32_t* texels, int size, const float* u, const float* v, std::size_t n) {
    const DF df;
    const DI di;
    const std::size_t N = hn::Lanes(df);
    const auto mask = hn::Set(di, size - 1);
    const auto inv = hn::Set(df, 1.0f / 255.0f);
    const auto byte = hn::Set(di, 0xff);
    auto acc = hn::Zero(df);
    for (std::size_t i = 0; i + N <= n; i += N) {
        const auto fu = hn::LoadU(df, u + i), fv = hn::LoadU(df, v + i);
        const auto x0f = hn::Floor(fu), y0f = hn::Floor(fv);
        const auto wx = hn::Sub(fu, x0f), wy = hn::Sub(fv, y0f);
        const auto x0 = hn::And(hn::ConvertTo(di, x0f), mask), y0 = hn::And(hn::ConvertTo(di, y0f), mask);
        const auto x1 = hn::And(hn::Add(x0, hn::Set(di, 1)), mask), y1 = hn::And(hn::Add(y0, hn::Set(di, 1)), mask);
        const auto r0 = hn::Mul(y0, hn::Set(di, size)), r1 = hn::Mul(y1, hn::Set(di, size));
        const std::int32_t* base = reinterpret_cast<const std::int32_t*>(texels);
        const auto t00 = hn::GatherIndex(di, base, hn::Add(r0, x0)), t01 = hn::GatherIndex(di, base, hn::Add(r0, x1));
        const auto t10 = hn::GatherIndex(di, base, hn::Add(r1, x0)), t11 = hn::GatherIndex(di, base, hn::Add(r1, x1));
        // Four channels of each texel, weighted as the engine's bilinear filter does.
        for (int c = 0; c < 32; c += 8) {
            const auto ch = [&](decltype(t00) t) {
                return hn::Mul(hn::ConvertTo(df, hn::And(hn::ShiftRightSame(t, c), byte)), inv);
            };
            const auto top = hn::MulAdd(wx, hn::Sub(ch(t01), ch(t00)), ch(t00));
            const auto bottom = hn::MulAdd(wx, hn::Sub(ch(t11), ch(t10)), ch(t10));
            acc = hn::Add(acc, hn::MulAdd(wy, hn::Sub(bottom, top), top));
        }
    }
    return hn::GetLane(hn::SumOfLanes(df, acc));
}

void vertexLoopT(const float* m, const float* px, const float* py, const float* pz, float* out, std::size_t n) {
    const DF df;
    const std::size_t N = hn::Lanes(df);
    decltype(hn::Zero(df)) M[16];
    for (int k = 0; k < 16; ++k) M[k] = hn::Set(df, m[k]);
    for (std::size_t i = 0; i + N <= n; i += N) {
        const auto x = hn::LoadU(df, px + i), y = hn::LoadU(df, py + i), z = hn::LoadU(df, pz + i);
        for (int r = 0; r < 4; ++r) {
            const auto c = hn::MulAdd(M[r * 4 + 2], z, hn::MulAdd(M[r * 4 + 1], y, hn::MulAdd(M[r * 4], x, M[r * 4 + 3])));
            hn::StoreU(c, df, out + std::size_t(r) * n + i);
        }
        // The normal: the same positions as stand-ins, through the upper 3x3.
        for (int r = 0; r < 3; ++r) {
            const auto c = hn::MulAdd(M[r * 4 + 2], z, hn::MulAdd(M[r * 4 + 1], y, hn::Mul(M[r * 4], x)));
            hn::StoreU(c, df, out + std::size_t(4 + r) * n + i);
        }
    }
}

int fmaPeakT(std::size_t iterations, float* sink) {
    const DF df;
    auto a0 = hn::Set(df, 1.0f), a1 = hn::Set(df, 1.1f), a2 = hn::Set(df, 1.2f), a3 = hn::Set(df, 1.3f);
    auto a4 = hn::Set(df, 1.4f), a5 = hn::Set(df, 1.5f), a6 = hn::Set(df, 1.6f), a7 = hn::Set(df, 1.7f);
    const auto mul = hn::Set(df, 0.999999f), add = hn::Set(df, 1e-7f);
    for (std::size_t i = 0; i < iterations; ++i) {
        a0 = hn::MulAdd(a0, mul, add); a1 = hn::MulAdd(a1, mul, add);
        a2 = hn::MulAdd(a2, mul, add); a3 = hn::MulAdd(a3, mul, add);
        a4 = hn::MulAdd(a4, mul, add); a5 = hn::MulAdd(a5, mul, add);
        a6 = hn::MulAdd(a6, mul, add); a7 = hn::MulAdd(a7, mul, add);
    }
    const auto s = hn::Add(hn::Add(hn::Add(a0, a1), hn::Add(a2, a3)), hn::Add(hn::Add(a4, a5), hn::Add(a6, a7)));
    *sink = hn::GetLane(hn::SumOfLanes(df, s));
    return int(hn::Lanes(df));
}

const char* targetNameT() { return hwy::TargetName(HWY_TARGET); }

}  // namespace HWY_NAMESPACE
}  // namespace roofline
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace roofline {
HWY_EXPORT(storeLoopT);
HWY_EXPORT(resolveLoopT);
HWY_EXPORT(gatherLoopT);
HWY_EXPORT(vertexLoopT);
HWY_EXPORT(fmaPeakT);
HWY_EXPORT(targetNameT);
void storeLoop(float* d, std::uint32_t* i, std::uint32_t* c, std::size_t n) { HWY_DYNAMIC_DISPATCH(storeLoopT)(d, i, c, n); }
std::size_t resolveLoop(const float* sd, const std::uint32_t* si, float* d, std::uint32_t* i, std::size_t n, int s) {
    return HWY_DYNAMIC_DISPATCH(resolveLoopT)(sd, si, d, i, n, s);
}
float gatherLoop(const std::uint32_t* t, int size, const float* u, const float* v, std::size_t n) {
    return HWY_DYNAMIC_DISPATCH(gatherLoopT)(t, size, u, v, n);
}
void vertexLoop(const float* m, const float* x, const float* y, const float* z, float* out, std::size_t n) {
    HWY_DYNAMIC_DISPATCH(vertexLoopT)(m, x, y, z, out, n);
}
int fmaPeak(std::size_t iterations, float* sink) { return HWY_DYNAMIC_DISPATCH(fmaPeakT)(iterations, sink); }
const char* targetName() { return HWY_DYNAMIC_DISPATCH(targetNameT)(); }
}  // namespace roofline
#endif
