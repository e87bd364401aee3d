// Pairs of neighbouring table entries for a vector of indices, as scalar loads. On the AMD Zen 5
// this was measured on, a hardware gather of eight 64-bit elements (vpgatherqq) costs about 30
// cycles however local the addresses; storing the indices, loading each pair on its own and
// loading the vector back costs about a third of that: default.json's shading took 10 % less when
// the sampler's texel gathers became these loads. Sixteen 32-bit elements (vpgatherdd: the mip
// tables, the noise's permutation) stay hardware gathers, which were as fast or faster there
// (interleaved runs, docs/performance.md). Intel's gathers are reported to be slow too since the
// 2023 microcode against Gather Data Sampling; not measured here.
// Included once per Highway target from inside a HWY_NAMESPACE (Highway's -inl.h convention).
#if defined(TEXVIEW_LOOKUP_SIMD_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef TEXVIEW_LOOKUP_SIMD_INL_H_
#undef TEXVIEW_LOOKUP_SIMD_INL_H_
#else
#define TEXVIEW_LOOKUP_SIMD_INL_H_
#endif

#include <hwy/highway.h>

#include <cstdint>
#include <cstring>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {
namespace lookup {
namespace hn = hwy::HWY_NAMESPACE;

constexpr int kMaxLanes = 16;  // AVX-512, 32-bit lanes

#if HWY_TARGET != HWY_SCALAR  // one lane: no halves to concatenate
// table[index[j]] and table[index[j] + 1] in lane j of `first` and `second`, each pair read as
// one 64-bit load (the index + 1 must be readable).
template <class DI>
HWY_INLINE void pairs(DI di, const std::int32_t* table, hn::Vec<DI> index, hn::Vec<DI>& first, hn::Vec<DI>& second) {
    HWY_ALIGN std::int32_t at[kMaxLanes];
    HWY_ALIGN std::int32_t out[2 * kMaxLanes];
    hn::Store(index, di, at);
    const int n = int(hn::Lanes(di));
    for (int j = 0; j < n; ++j) std::memcpy(out + 2 * j, table + at[j], 8);
    const hn::Vec<DI> lo = hn::Load(di, out), hi = hn::Load(di, out + n);
    first = hn::ConcatEven(di, hi, lo);
    second = hn::ConcatOdd(di, hi, lo);
}
#endif

}  // namespace lookup
}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#endif  // TEXVIEW_LOOKUP_SIMD_INL_H_
