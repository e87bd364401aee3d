#include <texview/texture.h>

#include "bump_field.h"
#include "procedural_noise.h"

// stb_perlin's implementation compiled into this file, under our own names so it cannot clash
// with libstb's: the SSE noise below reads its permutation and gradient tables.
#define stb_perlin_noise3 texview_stb_perlin_noise3
#define stb_perlin_noise3_seed texview_stb_perlin_noise3_seed
#define stb_perlin_ridge_noise3 texview_stb_perlin_ridge_noise3
#define stb_perlin_fbm_noise3 texview_stb_perlin_fbm_noise3
#define stb_perlin_turbulence_noise3 texview_stb_perlin_turbulence_noise3
#define stb_perlin_noise3_wrap_nonpow2 texview_stb_perlin_noise3_wrap_nonpow2
#define stb_perlin_noise3_internal texview_stb_perlin_noise3_internal
#define STB_PERLIN_IMPLEMENTATION
#include <stb_perlin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace texview {

namespace {

inline int clampOctaves(int octaves) { return std::clamp(octaves, 1, 12); }

inline glm::vec3 mixColor(const ProceduralParams& params, float s) {
    s = std::clamp(s, 0.0f, 1.0f);
    return params.color0 + (params.color1 - params.color0) * s;
}

inline float smoothstep(float e0, float e1, float x) {
    float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
    return t * t * (3.0f - 2.0f * t);
}

// ---------------------------------------------------------------------------------------------
// Lattice noise

using bump::kGradients;

#if defined(__SSE4_1__)
// One 16-byte table per gradient component, for pshufb: -1 is 0xff.
struct alignas(16) GradientBytes {
    std::int8_t b[16];
};
constexpr GradientBytes gradientBytes(int axis) {
    GradientBytes t{};
    for (int i = 0; i < 16; ++i) t.b[i] = std::int8_t(kGradients[i][axis]);
    return t;
}
constexpr GradientBytes kGradientBytes[3] = {gradientBytes(0), gradientBytes(1), gradientBytes(2)};

inline __m128i gradientTable(int axis) {
    return _mm_load_si128(reinterpret_cast<const __m128i*>(kGradientBytes[axis].b));
}

// Components of the gradients with indices idx (bytes 0, 4, 8, 12; the other bytes 0x80).
inline __m128 gradientComponent(__m128i table, __m128i idx) {
    const __m128i b = _mm_shuffle_epi8(table, idx);
    return _mm_cvtepi32_ps(_mm_srai_epi32(_mm_slli_epi32(b, 24), 24));
}

// stb_perlin_noise3_internal(x, y, z, 0, 0, 0, seed) with the eight corners in SSE lanes. Each
// lane runs stb's operations in stb's order on stb's tables, so the values are identical to
// libstb's (the tests compare); the lattice lookups stay scalar, the arithmetic is 4-wide.
inline float perlinNoise(float x, float y, float z, unsigned char seed) {
    const int px = stb__perlin_fastfloor(x), py = stb__perlin_fastfloor(y), pz = stb__perlin_fastfloor(z);
    const int x0 = px & 255, x1 = (px + 1) & 255;
    const int y0 = py & 255, y1 = (py + 1) & 255;
    const int z0 = pz & 255, z1 = (pz + 1) & 255;
    x -= float(px);
    y -= float(py);
    z -= float(pz);
    const float u = stb__perlin_ease(x), v = stb__perlin_ease(y), w = stb__perlin_ease(z);

    const unsigned char* perm = stb__perlin_randtab;
    const unsigned char* gradIdx = stb__perlin_randtab_grad_idx;
    const int r0 = perm[x0 + seed], r1 = perm[x1 + seed];
    const int r00 = perm[r0 + y0], r01 = perm[r0 + y1], r10 = perm[r1 + y0], r11 = perm[r1 + y1];
    // Gradient indices of the corners n000 n001 n010 n011 n100 n101 n110 n111 (bytes 0-7).
    const std::uint64_t idx8 =
        std::uint64_t(gradIdx[r00 + z0]) | std::uint64_t(gradIdx[r00 + z1]) << 8 |
        std::uint64_t(gradIdx[r01 + z0]) << 16 | std::uint64_t(gradIdx[r01 + z1]) << 24 |
        std::uint64_t(gradIdx[r10 + z0]) << 32 | std::uint64_t(gradIdx[r10 + z1]) << 40 |
        std::uint64_t(gradIdx[r11 + z0]) << 48 | std::uint64_t(gradIdx[r11 + z1]) << 56;
    const __m128i idx = _mm_cvtsi64_si128(std::int64_t(idx8));
    const __m128i idxHi = _mm_srli_si128(idx, 4);
    auto component = [&](int axis, __m128i i) {
        return _mm_cvtepi32_ps(_mm_cvtepi8_epi32(_mm_shuffle_epi8(gradientTable(axis), i)));
    };
    // stb__perlin_grad: g.x * x + g.y * y + g.z * z at each corner's offsets.
    const __m128 dy = _mm_setr_ps(y, y, y - 1, y - 1), dz = _mm_setr_ps(z, z - 1, z, z - 1);
    auto dots = [&](__m128i i, __m128 dx) {
        return _mm_add_ps(_mm_add_ps(_mm_mul_ps(component(0, i), dx), _mm_mul_ps(component(1, i), dy)),
                          _mm_mul_ps(component(2, i), dz));
    };
    const __m128 nLo = dots(idx, _mm_set1_ps(x)), nHi = dots(idxHi, _mm_set1_ps(x - 1));
    // The lerps along z, then y, then x, pairwise in lanes.
    auto lerp = [](__m128 a, __m128 b, float t) {
        return _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), _mm_set1_ps(t)));
    };
    auto evens = [](__m128 a, __m128 b) { return _mm_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)); };
    auto odds = [](__m128 a, __m128 b) { return _mm_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)); };
    const __m128 nz = lerp(evens(nLo, nHi), odds(nLo, nHi), w);  // n00 n01 n10 n11
    const __m128 ny = lerp(evens(nz, nz), odds(nz, nz), v);      // n0 n1
    const float n0 = _mm_cvtss_f32(ny), n1 = _mm_cvtss_f32(_mm_shuffle_ps(ny, ny, 1));
    return n0 + (n1 - n0) * u;
}
#else
inline float perlinNoise(float x, float y, float z, unsigned char seed) {
    return stb_perlin_noise3_internal(x, y, z, 0, 0, 0, seed);
}
#endif

// Sum of the octave weights 1 + 1/2 + ... doubled: 2 (1 - 2^-octaves), octaves in [1, 12] (exact).
inline float octaveNorm(int octaves) { return 2.0f * (1.0f - 1.0f / float(1 << octaves)); }

// How much of a noise octave is kept where one pixel spans `cells` of its lattice (frequency
// clamping, issue 17 §4): all of it below kOctaveFadeStart cells a pixel, none from
// kOctaveFadeEnd on, a smoothstep between. `cells` is the footprint's longer side, and a pixel's
// box keeps some of an octave's energy past a cell (sinc(pi f w) at the noise's peak frequency),
// most of all across a grazing footprint's short side: against the ground truth the fade over
// [0.75, 2] cells scored best of those tried (docs/textures.md; [0.5, 1]: noise 35.0 dB,
// marble 31.6, wood 38.8; [0.75, 2]: 37.8, 31.7, 39.6). 1 exactly at 0 cells, so that a zero
// footprint is the unfiltered sum, bit for bit.
inline float octaveWeight(float cells) { return 1.0f - smoothstep(kOctaveFadeStart, kOctaveFadeEnd, cells); }

// Sum of |noise| over octaves (Perlin's turbulence), normalised to about [0,1]. `width`: the
// pixel's footprint in cells of the first octave; a faded octave gives way to its mean,
// E|noise| = kMeanAbsNoise.
float turbulence(glm::vec3 q, int octaves, float width) {
    const float norm = octaveNorm(octaves);
    // stb_perlin_turbulence_noise3(q, 2, 0.5, octaves), step for step.
    float frequency = 1.0f, amplitude = 1.0f, sum = 0.0f;
    for (int i = 0; i < octaves; ++i) {
        const float w = octaveWeight(width * frequency);
        if (w > 0.0f) {
            const float r = perlinNoise(q.x * frequency, q.y * frequency, q.z * frequency, (unsigned char)i) * amplitude;
            sum += std::fabs(r) * w;
        }
        if (w < 1.0f) sum += kMeanAbsNoise * (amplitude * (1.0f - w));
        frequency *= 2.0f;
        amplitude *= 0.5f;
    }
    return sum / norm;
}

// Fractal sum of noise over octaves, normalised to about [-1,1] (typically within +-0.6); faded
// octaves give way to their mean, 0.
float fbm(glm::vec3 q, int octaves, float width) {
    const float norm = octaveNorm(octaves);
    // stb_perlin_fbm_noise3(q, 2, 0.5, octaves), step for step.
    float frequency = 1.0f, amplitude = 1.0f, sum = 0.0f;
    for (int i = 0; i < octaves; ++i) {
        const float w = octaveWeight(width * frequency);
        if (w > 0.0f)
            sum += perlinNoise(q.x * frequency, q.y * frequency, q.z * frequency, (unsigned char)i) * (amplitude * w);
        frequency *= 2.0f;
        amplitude *= 0.5f;
    }
    return sum / norm;
}

// ---------------------------------------------------------------------------------------------
// Patterns

glm::vec3 checker(const ProceduralParams& params, glm::vec3 q) {
    int parity = int(std::floor(q.x + kCellBias)) + int(std::floor(q.y + kCellBias)) +
                 int(std::floor(q.z + kCellBias));
    return (parity & 1) ? params.color1 : params.color0;
}

glm::vec3 stripes(const ProceduralParams& params, glm::vec3 q) {
    float t = q.x + kCellBias;
    return (t - std::floor(t)) < 0.5f ? params.color0 : params.color1;
}

// Marble's veins and halo as a function of the phase, period 1: (1 - |sin|)^5 and ^1.5.
inline float veinProfile(float phase) {
    const float trough = 1.0f - std::fabs(std::sin(kPi * phase));
    const float trough2 = trough * trough;
    const float vein = trough2 * trough2 * trough;      // (1 - |sin|)^5
    const float halo = trough * std::sqrt(trough);     // (1 - |sin|)^1.5
    return 0.85f * vein + 0.2f * halo;
}

// Veins where sin(pi (x + turbulence T(q))) crosses zero: dark lines with a soft halo on a
// cloudy base. The noise runs at half the vein rate so veins wander rather than scribble.
inline float marblePhase(const ProceduralParams& params, glm::vec3 q, ProceduralNoise n) {
    return 0.5f * q.x + params.turbulence * 1.5f * n.a;  // n.a: turbulence(q * 0.5, octaves)
}
glm::vec3 marble(const ProceduralParams& params, glm::vec3 q, ProceduralNoise n) {
    const float cloud = 0.5f + 0.5f * n.b;  // n.b: fbm(q * 0.75 + kMarbleCloudShift, min(octaves, 3))
    return mixColor(params, veinProfile(marblePhase(params, q, n)) + 0.15f * cloud);
}

// Wood's ring as a function of the phase's fraction t: darkens slowly, then a steep but
// continuous fall back to early wood.
inline float ringProfile(float t) {
    const float rise = t / kWoodFall;
    return t < kWoodFall ? 0.75f * rise * rise * rise * rise + 0.25f * smoothstep(0.8f, 1.0f, rise)
                         : (1.0f - t) / (1.0f - kWoodFall);
}

// Rings around the object's z axis, `rings` per unit radius, wobbled by noise that varies
// slowly along z (long straight grain).
inline float woodPhase(const ProceduralParams& params, glm::vec3 p, ProceduralNoise n) {
    const float r = std::sqrt(p.x * p.x + p.y * p.y);
    return params.rings * r + params.turbulence * 0.4f * n.a;  // n.a: fbm((q.x, q.y, q.z / 4), octaves)
}
glm::vec3 wood(const ProceduralParams& params, glm::vec3 p, ProceduralNoise n) {
    const float phase = woodPhase(params, p, n);
    const float ring = ringProfile(phase - std::floor(phase));
    const float grain = 0.06f * n.b;  // n.b: perlinNoise(q.x * 8, q.y * 8, q.z * 0.5, 0)
    return mixColor(params, 0.1f + 0.8f * ring + grain);
}

glm::vec3 noise(const ProceduralParams& params, ProceduralNoise n) {
    return mixColor(params, 0.5f + 0.9f * n.a);  // n.a: fbm(q, octaves)
}

// A sphere of `radius` (in cells) centred on every lattice point of q. Centres on the lattice,
// not in the cells, so faces on cell planes (cube faces) cut the dots through their middles.
// `edge`: half the width of the dot's soft edge, in cells.
inline float dotCoverage(const ProceduralParams& params, glm::vec3 q, float edge) {
    const glm::vec3 d = q - glm::floor(q + 0.5f);
    const float dist = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    return 1.0f - smoothstep(params.radius - edge, params.radius + edge, dist);
}
glm::vec3 dots(const ProceduralParams& params, glm::vec3 q) { return mixColor(params, dotCoverage(params, q, kDotEdge)); }

// Gradient noise with its analytic derivative (the bump field). Our own lattice hash rather
// than stb_perlin, because the shading normal needs the exact gradient, cheaply, per pixel.
[[maybe_unused]] inline std::uint32_t hashLattice(int x, int y, int z) {
    std::uint32_t h = std::uint32_t(x) * bump::kHashX ^ std::uint32_t(y) * bump::kHashY ^
                      std::uint32_t(z) * bump::kHashZ;
    h ^= h >> 16;
    h *= bump::kFinalMul1;
    h ^= h >> 15;
    h *= bump::kFinalMul2;
    h ^= h >> 16;
    return h;
}

struct NoiseSample {
    float value;
    glm::vec3 gradient;
};

#if defined(__SSE4_1__)
// The same noise with the eight corners in SSE lanes (corners 0-3 and 4-7, indexed x + 2y + 4z),
// bit-identical to the scalar version below: every lane runs the scalar operations in the
// scalar order.

inline __m128i finalizeHash(__m128i h) {
    h = _mm_xor_si128(h, _mm_srli_epi32(h, 16));
    h = _mm_mullo_epi32(h, _mm_set1_epi32(int(bump::kFinalMul1)));
    h = _mm_xor_si128(h, _mm_srli_epi32(h, 15));
    h = _mm_mullo_epi32(h, _mm_set1_epi32(int(bump::kFinalMul2)));
    return _mm_xor_si128(h, _mm_srli_epi32(h, 16));
}

inline void transpose(__m128& a, __m128& b, __m128& c, __m128& d) { _MM_TRANSPOSE4_PS(a, b, c, d); }

inline __attribute__((always_inline)) NoiseSample gradientNoise(glm::vec3 q) {
    const float fx = std::floor(q.x), fy = std::floor(q.y), fz = std::floor(q.z);
    const int ix = int(fx), iy = int(fy), iz = int(fz);
    const glm::vec3 f(q.x - fx, q.y - fy, q.z - fz);
    const glm::vec3 u = f * f * f * (f * (f * 6.0f - 15.0f) + 10.0f);
    const glm::vec3 du = 30.0f * f * f * (f * (f - 2.0f) + 1.0f);

    // hashLattice for the corners: (i + 1) * m = i * m + m, so three products serve all eight.
    const std::uint32_t hx = std::uint32_t(ix) * bump::kHashX, hy = std::uint32_t(iy) * bump::kHashY;
    const std::uint32_t hz = std::uint32_t(iz) * bump::kHashZ;
    const __m128i xy = _mm_xor_si128(_mm_setr_epi32(int(hx), int(hx + bump::kHashX), int(hx), int(hx + bump::kHashX)),
                                     _mm_setr_epi32(int(hy), int(hy), int(hy + bump::kHashY), int(hy + bump::kHashY)));
    const __m128i low4 = _mm_set1_epi32(15), noBytes = _mm_set1_epi32(int(0x80808000u));
    auto gradientIndices = [&](std::uint32_t z) {
        return _mm_or_si128(_mm_and_si128(finalizeHash(_mm_xor_si128(xy, _mm_set1_epi32(int(z)))), low4), noBytes);
    };
    const __m128i idxLo = gradientIndices(hz), idxHi = gradientIndices(hz + bump::kHashZ);

    // Corner vectors V_c = (n_c, g_c) with n_c = dot(g_c, f - c).
    const __m128 dx = _mm_setr_ps(f.x, f.x - 1.0f, f.x, f.x - 1.0f);
    const __m128 dy = _mm_setr_ps(f.y, f.y, f.y - 1.0f, f.y - 1.0f);
    __m128 v[8];
    for (int half = 0; half < 2; ++half) {
        const __m128i idx = half ? idxHi : idxLo;
        const __m128 dz = _mm_set1_ps(half ? f.z - 1.0f : f.z);
        __m128 gx = gradientComponent(gradientTable(0), idx), gy = gradientComponent(gradientTable(1), idx);
        __m128 gz = gradientComponent(gradientTable(2), idx);
        __m128 n = _mm_add_ps(_mm_add_ps(_mm_mul_ps(gx, dx), _mm_mul_ps(gy, dy)), _mm_mul_ps(gz, dz));
        transpose(n, gx, gy, gz);
        v[4 * half + 0] = n, v[4 * half + 1] = gx, v[4 * half + 2] = gy, v[4 * half + 3] = gz;
    }
    // value = k0 + k1 u + k2 v + k3 w + k4 uv + k5 vw + k6 wu + k7 uvw: the coefficients of n and
    // of g at once (lanes n, gx, gy, gz); the sum is taken for g, the value keeps its scalar form.
    const __m128 c0 = v[0];
    const __m128 c1 = _mm_sub_ps(v[1], v[0]), c2 = _mm_sub_ps(v[2], v[0]), c3 = _mm_sub_ps(v[4], v[0]);
    const __m128 c4 = _mm_add_ps(_mm_sub_ps(_mm_sub_ps(v[0], v[1]), v[2]), v[3]);
    const __m128 c5 = _mm_add_ps(_mm_sub_ps(_mm_sub_ps(v[0], v[2]), v[4]), v[6]);
    const __m128 c6 = _mm_add_ps(_mm_sub_ps(_mm_sub_ps(v[0], v[1]), v[4]), v[5]);
    __m128 c7 = _mm_add_ps(_mm_xor_ps(v[0], _mm_set1_ps(-0.0f)), v[1]);
    c7 = _mm_sub_ps(_mm_add_ps(c7, v[2]), v[3]);
    c7 = _mm_sub_ps(_mm_add_ps(c7, v[4]), v[5]);
    c7 = _mm_add_ps(_mm_sub_ps(c7, v[6]), v[7]);
    __m128 r = _mm_add_ps(c0, _mm_mul_ps(c1, _mm_set1_ps(u.x)));
    r = _mm_add_ps(r, _mm_mul_ps(c2, _mm_set1_ps(u.y)));
    r = _mm_add_ps(r, _mm_mul_ps(c3, _mm_set1_ps(u.z)));
    r = _mm_add_ps(r, _mm_mul_ps(c4, _mm_set1_ps(u.x * u.y)));
    r = _mm_add_ps(r, _mm_mul_ps(c5, _mm_set1_ps(u.y * u.z)));
    r = _mm_add_ps(r, _mm_mul_ps(c6, _mm_set1_ps(u.z * u.x)));
    r = _mm_add_ps(r, _mm_mul_ps(c7, _mm_set1_ps(u.x * u.y * u.z)));
    alignas(16) float out[4];
    _mm_store_ps(out, r);
    const float k0 = _mm_cvtss_f32(c0), k1 = _mm_cvtss_f32(c1), k2 = _mm_cvtss_f32(c2), k3 = _mm_cvtss_f32(c3);
    const float k4 = _mm_cvtss_f32(c4), k5 = _mm_cvtss_f32(c5), k6 = _mm_cvtss_f32(c6), k7 = _mm_cvtss_f32(c7);
    NoiseSample s;
    s.value = k0 + k1 * u.x + k2 * u.y + k3 * u.z + k4 * u.x * u.y + k5 * u.y * u.z + k6 * u.z * u.x +
              k7 * u.x * u.y * u.z;
    s.gradient = glm::vec3(out[1], out[2], out[3]) +
                 du * glm::vec3(k1 + k4 * u.y + k6 * u.z + k7 * u.y * u.z, k2 + k5 * u.z + k4 * u.x + k7 * u.z * u.x,
                                k3 + k6 * u.x + k5 * u.y + k7 * u.x * u.y);
    return s;
}
#else
NoiseSample gradientNoise(glm::vec3 q) {
    const float fx = std::floor(q.x), fy = std::floor(q.y), fz = std::floor(q.z);
    const int ix = int(fx), iy = int(fy), iz = int(fz);
    const glm::vec3 f(q.x - fx, q.y - fy, q.z - fz);
    // Quintic fade and its derivative.
    const glm::vec3 u = f * f * f * (f * (f * 6.0f - 15.0f) + 10.0f);
    const glm::vec3 du = 30.0f * f * f * (f * (f - 2.0f) + 1.0f);

    glm::vec3 g[8];
    float n[8];
    for (int c = 0; c < 8; ++c) {
        const int cx = c & 1, cy = (c >> 1) & 1, cz = c >> 2;
        const float* gr = kGradients[hashLattice(ix + cx, iy + cy, iz + cz) & 15];
        g[c] = glm::vec3(gr[0], gr[1], gr[2]);
        n[c] = glm::dot(g[c], f - glm::vec3(cx, cy, cz));
    }
    // value = k0 + k1 u + k2 v + k3 w + k4 uv + k5 vw + k6 wu + k7 uvw (corners indexed x + 2y + 4z)
    const float k0 = n[0], k1 = n[1] - n[0], k2 = n[2] - n[0], k3 = n[4] - n[0];
    const float k4 = n[0] - n[1] - n[2] + n[3];
    const float k5 = n[0] - n[2] - n[4] + n[6];
    const float k6 = n[0] - n[1] - n[4] + n[5];
    const float k7 = -n[0] + n[1] + n[2] - n[3] + n[4] - n[5] - n[6] + n[7];
    const glm::vec3 g0 = g[0], g1 = g[1] - g[0], g2 = g[2] - g[0], g3 = g[4] - g[0];
    const glm::vec3 g4 = g[0] - g[1] - g[2] + g[3];
    const glm::vec3 g5 = g[0] - g[2] - g[4] + g[6];
    const glm::vec3 g6 = g[0] - g[1] - g[4] + g[5];
    const glm::vec3 g7 = -g[0] + g[1] + g[2] - g[3] + g[4] - g[5] - g[6] + g[7];

    NoiseSample s;
    s.value = k0 + k1 * u.x + k2 * u.y + k3 * u.z + k4 * u.x * u.y + k5 * u.y * u.z + k6 * u.z * u.x +
              k7 * u.x * u.y * u.z;
    s.gradient = g0 + g1 * u.x + g2 * u.y + g3 * u.z + g4 * (u.x * u.y) + g5 * (u.y * u.z) + g6 * (u.z * u.x) +
                 g7 * (u.x * u.y * u.z) +
                 du * glm::vec3(k1 + k4 * u.y + k6 * u.z + k7 * u.y * u.z, k2 + k5 * u.z + k4 * u.x + k7 * u.z * u.x,
                                k3 + k6 * u.x + k5 * u.y + k7 * u.x * u.y);
    return s;
}

#endif

using bump::kOctaveShift;
constexpr float kBumpNorm = bump::kNorm;

}  // namespace

// Lattice coordinates stay where float-to-int is defined even after 12 octaves double them (and
// NaN becomes a bound): validate() bounds the parameters, this bounds whatever reaches the lattice.
namespace {
constexpr float kMaxLattice = bump::kMaxLattice;
glm::vec3 boundLattice(glm::vec3 q) {
    // fmin(fmax(x, -L), L), NaN to -L, without the libm calls GCC makes for fmin and fmax.
    for (int i = 0; i < 3; ++i) {
        const float x = q[i] > -kMaxLattice ? q[i] : -kMaxLattice;
        q[i] = x < kMaxLattice ? x : kMaxLattice;
    }
    return q;
}
}  // namespace

float footprintCells(const ProceduralParams& params, const ObjectFootprint& footprint) {
    const glm::vec3 a = footprint.dx, b = footprint.dy;
    const float la = std::sqrt(a.x * a.x + a.y * a.y + a.z * a.z), lb = std::sqrt(b.x * b.x + b.y * b.y + b.z * b.z);
    return params.frequency * (la > lb ? la : lb);
}

ProceduralNoise proceduralNoise(const ProceduralParams& params, glm::vec3 p, float cells) {
    const glm::vec3 q = boundLattice(p * params.frequency);
    const int octaves = clampOctaves(params.octaves);
    switch (params.function) {
    case ProceduralFunction::Marble:
        return {turbulence(q * 0.5f, octaves, cells * 0.5f),
                fbm(q * 0.75f + kMarbleCloudShift, std::min(octaves, 3), cells * 0.75f)};
    case ProceduralFunction::Wood: {
        // The grain's lattice is 8 times finer across the rings (one octave, mean 0).
        const float grain = octaveWeight(cells * 8.0f);
        return {fbm(glm::vec3(q.x, q.y, q.z * 0.25f), octaves, cells),
                grain > 0.0f ? perlinNoise(q.x * 8.0f, q.y * 8.0f, q.z * 0.5f, 0) * grain : 0.0f};
    }
    case ProceduralFunction::Noise: return {fbm(q, octaves, cells), 0};
    default: return {};
    }
}

ProceduralNoise proceduralNoise(const ProceduralParams& params, glm::vec3 p) { return proceduralNoise(params, p, 0.0f); }

glm::vec3 finishProcedural(const ProceduralParams& params, glm::vec3 p, ProceduralNoise n) {
    const glm::vec3 q = boundLattice(p * params.frequency);
    p = boundLattice(p);
    switch (params.function) {
    case ProceduralFunction::Checker: return checker(params, q);
    case ProceduralFunction::Stripes: return stripes(params, q);
    case ProceduralFunction::Marble: return marble(params, q, n);
    case ProceduralFunction::Wood: return wood(params, p, n);
    case ProceduralFunction::Noise: return noise(params, n);
    case ProceduralFunction::Dots: return dots(params, q);
    }
    return params.color0;
}

// ---------------------------------------------------------------------------------------------
// The patterns box-filtered over the pixel's footprint (issue 17 §4)
//
// The footprint is the parallelogram with sides dq/dx and dq/dy (q = frequency p). Along one
// axis (or one phase) its points spread like the sum of two uniform variables of widths a and b;
// the box of the same variance is sqrt(a^2 + b^2) wide, and that is the box used: exact for a
// footprint aligned with the axes, and it neither over- nor under-blurs a rotated one on average.
namespace {

// Half the width of the box along each axis of q.
glm::vec3 boxHalfWidths(glm::vec3 dqx, glm::vec3 dqy) {
    return 0.5f * glm::sqrt(dqx * dqx + dqy * dqy);
}

// Below this half-width (cells) a box is a point: the unfiltered pattern, exactly.
constexpr float kPointBox = 1.0e-4f;
constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr float kMaxCells = 1.0e6f;

// The running integral of the square wave [floor(t) is odd] from 0 to x, and its mean over
// [x - h, x + h]; in double, so that a narrow box far from the origin keeps its digits.
inline double oddIntegral(double x) {
    const double pairs = std::floor(x * 0.5);
    return pairs + std::max(x - 2.0 * pairs - 1.0, 0.0);
}
inline float boxOdd(float x, float h) {
    const float cell = std::floor(x);
    // A box inside one cell (most pixels near the camera) is that cell's value: its parity, in
    // double (a tap far along a long footprint may lie past int's range).
    if (!(h > kPointBox) || (std::floor(x - h) == cell && std::floor(x + h) == cell))
        return float(double(cell) - 2.0 * std::floor(double(cell) * 0.5));
    return float((oddIntegral(double(x) + h) - oddIntegral(double(x) - h)) / (2.0 * double(h)));
}

// The 3-D checker is the XOR of three square waves; over a box that is a product of intervals the
// axes are independent, and the chance that an odd number of them is odd is
// (1 - prod(1 - 2 s_i)) / 2, s_i each axis's mean.
glm::vec3 checkerBox(const ProceduralParams& params, glm::vec3 q, glm::vec3 h) {
    if (!(h.x > kPointBox || h.y > kPointBox || h.z > kPointBox)) return checker(params, q);
    float product = 1.0f;
    for (int i = 0; i < 3; ++i) product *= 1.0f - 2.0f * boxOdd(q[i] + kCellBias, h[i]);
    return mixColor(params, 0.5f - 0.5f * product);
}

// Stripes: the mean of [fract(t) >= 1/2] over the box along x, from its running integral
// floor(t) / 2 + max(fract(t) - 1/2, 0).
inline double stripeIntegral(double x) {
    const double whole = std::floor(x);
    return 0.5 * whole + std::max(x - whole - 0.5, 0.0);
}
glm::vec3 stripesBox(const ProceduralParams& params, glm::vec3 q, float h) {
    if (!(h > kPointBox)) return stripes(params, q);
    const double t = double(q.x) + kCellBias;
    return mixColor(params, float((stripeIntegral(t + h) - stripeIntegral(t - h)) / (2.0 * double(h))));
}

// Dots: no closed form for a disc's share of a parallelogram, so two steps. The soft edge widens
// to the footprint (a box over a step is a ramp as wide as the box; the smoothstep stands in for
// it), and from half a cell to a cell a pixel the colour fades to the dots' mean coverage: on a
// face at constant q_k (a cube face, a plane) the disc its sphere cuts, pi (r^2 - d^2) a cell with
// d the distance to the nearest lattice plane; on any other surface, which crosses the lattice at
// every offset, the spheres' share of space, 4/3 pi r^3. Capped at 1 (radius above 1/2 overlaps).
glm::vec3 dotsBox(const ProceduralParams& params, glm::vec3 q, glm::vec3 dqx, glm::vec3 dqy) {
    const float edgeWidth = std::sqrt(0.5f * (glm::dot(dqx, dqx) + glm::dot(dqy, dqy)));
    const float cells = std::sqrt(std::max(glm::dot(dqx, dqx), glm::dot(dqy, dqy)));
    const float s = dotCoverage(params, q, std::max(kDotEdge, 0.5f * edgeWidth));
    const float fade = smoothstep(0.5f, 1.0f, cells);
    if (!(fade > 0.0f)) return mixColor(params, s);
    const float r = params.radius;
    float mean = 4.0f / 3.0f * kPi * r * r * r;
    const glm::vec3 n = glm::cross(dqx, dqy), a = glm::abs(n);
    const int k = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    if (a[k] > 0.9999f * glm::length(n)) {  // within 0.8 degrees of an axis
        const float d = q[k] - std::floor(q[k] + 0.5f);
        mean = kPi * std::max(r * r - d * d, 0.0f);
    }
    return mixColor(params, s + (std::min(mean, 1.0f) - s) * fade);
}

// A footprint much longer than wide (a surface seen at a grazing angle) is sheared against the
// lattice: along each axis its points spread wide, but they are not independent, and the product
// of the axes' boxes blurs a checker (or dots) that the pixel still shows. So it is cut along its
// long side into up to kMaxTaps pieces about as long as it is wide, each filtered on its own
// (GPUs' anisotropic probes): a grazing checker plane (docs/textures.md) scored 30.2 dB against
// the ground truth as one box, 46.3 with the taps; dots 27.3 and 43.2.
constexpr int kMaxTaps = 8;
template <class F>
glm::vec3 alongLongSide(glm::vec3 q, glm::vec3 dqx, glm::vec3 dqy, F filtered) {
    const float lx = glm::dot(dqx, dqx), ly = glm::dot(dqy, dqy);
    const glm::vec3 major = lx >= ly ? dqx : dqy, minor = lx >= ly ? dqy : dqx;
    const float ratio = std::sqrt(std::max(lx, ly) / std::max(std::min(lx, ly), 1e-30f));
    const int taps = int(std::ceil(std::min(ratio, float(kMaxTaps)) - 0.01f));
    if (taps <= 1) return filtered(q, dqx, dqy);
    const glm::vec3 step = major / float(taps);
    glm::vec3 sum(0.0f);
    for (int k = 0; k < taps; ++k) sum += filtered(q + step * (float(k) + 0.5f - 0.5f * float(taps)), step, minor);
    return sum / float(taps);
}

// A periodic profile g (period 1) box-filtered over [x - h, x + h] through its running integral,
// tabulated at kSteps points a period (Simpson's rule within each step) and read linearly.
class ProfileIntegral {
public:
    static constexpr int kSteps = 4096;
    template <class G>
    explicit ProfileIntegral(G g) {
        table_[0] = 0;
        constexpr int kSub = 8;  // Simpson intervals per step
        for (int k = 0; k < kSteps; ++k) {
            const double a = double(k) / kSteps, step = 1.0 / (double(kSteps) * kSub);
            double sum = 0;
            for (int j = 0; j < kSub; ++j) {
                const double x0 = a + j * step;
                sum += (g(float(x0)) + 4.0 * g(float(x0 + 0.5 * step)) + g(float(x0 + step))) * step / 6.0;
            }
            table_[k + 1] = table_[k] + sum;
        }
    }
    double at(double x) const {
        const double whole = std::floor(x), t = (x - whole) * kSteps;
        const int i = std::min(int(t), kSteps - 1);
        return whole * table_[kSteps] + table_[i] + (table_[i + 1] - table_[i]) * (t - i);
    }
    // Below half a table step the box is the profile's own value.
    template <class G>
    float box(G g, float x, float h) const {
        if (!(h > 0.5f / kSteps)) return g(x);
        return float((at(double(x) + h) - at(double(x) - h)) / (2.0 * double(h)));
    }
    double mean() const { return table_[kSteps]; }

private:
    double table_[kSteps + 1];
};

float woodRingOfPhase(float phase) { return ringProfile(phase - std::floor(phase)); }

const ProfileIntegral& veinIntegral() {
    static const ProfileIntegral t(veinProfile);
    return t;
}
const ProfileIntegral& ringIntegral() {
    static const ProfileIntegral t(woodRingOfPhase);
    return t;
}

// The RMS slope of a noise sum in one direction, per cell of its first octave, where `cells` a
// pixel fade its octaves: each octave's slope is kNoiseSlope (amplitude 2^-i times frequency 2^i),
// the octaves are independent, and a direction takes a third of the gradient's square.
float noiseSlope(int octaves, float cells) {
    float frequency = 1.0f, sum2 = 0.0f;
    for (int i = 0; i < octaves; ++i) {
        const float w = octaveWeight(cells * frequency);
        sum2 += w * w;
        frequency *= 2.0f;
    }
    return kNoiseSlope * std::sqrt(sum2 / 3.0f) / octaveNorm(octaves);
}

// Half the width of the phase's box: the phase moves by `linX` and `linY` a pixel step from
// its linear part, and by about `noise` times the step's length in q from the noise.
float phaseHalfWidth(float linX, float linY, float noise, glm::vec3 dqx, glm::vec3 dqy) {
    const float n2 = noise * noise;
    return 0.5f * std::sqrt(linX * linX + linY * linY + n2 * (glm::dot(dqx, dqx) + glm::dot(dqy, dqy)));
}

}  // namespace

glm::vec3 finishProcedural(const ProceduralParams& params, glm::vec3 p, const ObjectFootprint& footprint, ProceduralNoise n) {
    const glm::vec3 q = boundLattice(p * params.frequency);
    // A footprint that overflowed (a triangle seen exactly edge-on) has no box: the point value.
    // One of more than a million cells is every pattern's mean already; bounded there, its
    // squares stay finite.
    const glm::vec3 size = glm::abs(footprint.dx) + glm::abs(footprint.dy);
    if (!(size.x < kInfinity && size.y < kInfinity && size.z < kInfinity)) return finishProcedural(params, p, n);
    const glm::vec3 dqx = glm::clamp(footprint.dx * params.frequency, -kMaxCells, kMaxCells);
    const glm::vec3 dqy = glm::clamp(footprint.dy * params.frequency, -kMaxCells, kMaxCells);
    const int octaves = clampOctaves(params.octaves);
    switch (params.function) {
    case ProceduralFunction::Checker: {
        // A footprint whose bounding box lies in one cell (most pixels near the camera) is that
        // cell's colour: the taps only where it crosses an edge (the 1280 x 720 checker plane of
        // docs/textures.md: 211 ms a frame with taps everywhere).
        const glm::vec3 extent = 0.5f * (glm::abs(dqx) + glm::abs(dqy)), biased = q + kCellBias;
        if (glm::floor(biased - extent) == glm::floor(biased + extent)) return checker(params, q);
        return alongLongSide(q, dqx, dqy, [&](glm::vec3 c, glm::vec3 a, glm::vec3 b) {
            return checkerBox(params, c, boxHalfWidths(a, b));
        });
    }
    case ProceduralFunction::Stripes: return stripesBox(params, q, boxHalfWidths(dqx, dqy).x);
    case ProceduralFunction::Dots:
        return alongLongSide(q, dqx, dqy, [&](glm::vec3 c, glm::vec3 a, glm::vec3 b) { return dotsBox(params, c, a, b); });
    case ProceduralFunction::Noise: return noise(params, n);
    case ProceduralFunction::Marble: {
        // phase = q.x / 2 + 1.5 turbulence T(q / 2)
        const float cells = footprintCells(params, footprint);
        const float slope = 1.5f * params.turbulence * 0.5f * noiseSlope(octaves, cells * 0.5f);
        const float h = phaseHalfWidth(0.5f * dqx.x, 0.5f * dqy.x, slope, dqx, dqy);
        const float cloud = 0.5f + 0.5f * n.b;
        return mixColor(params, veinIntegral().box(veinProfile, marblePhase(params, q, n), h) + 0.15f * cloud);
    }
    case ProceduralFunction::Wood: {
        // phase = rings r + 0.4 turbulence F(q.x, q.y, q.z / 4), r in object units
        const glm::vec3 pb = boundLattice(p);
        const float r = std::sqrt(pb.x * pb.x + pb.y * pb.y);
        const auto radial = [&](glm::vec3 dp) {
            return r > 0.0f ? (pb.x * dp.x + pb.y * dp.y) / r : std::sqrt(dp.x * dp.x + dp.y * dp.y);
        };
        const float slope = 0.4f * params.turbulence * noiseSlope(octaves, footprintCells(params, footprint));
        const float h = phaseHalfWidth(params.rings * radial(dqx / params.frequency), params.rings * radial(dqy / params.frequency), slope,
                                       dqx, dqy);
        const float ring = ringIntegral().box(woodRingOfPhase, woodPhase(params, pb, n), h);
        return mixColor(params, 0.1f + 0.8f * ring + 0.06f * n.b);
    }
    }
    return params.color0;
}

glm::vec3 evalProcedural(const ProceduralParams& params, glm::vec3 p) {
    return finishProcedural(params, p, proceduralNoise(params, p));
}

glm::vec3 evalProcedural(const ProceduralParams& params, glm::vec3 p, const ObjectFootprint& footprint) {
    return finishProcedural(params, p, footprint, proceduralNoise(params, p, footprintCells(params, footprint)));
}

namespace {
struct WideTables {
    std::int32_t permutation[512], gradientIndex[512];
    WideTables() {
        for (int i = 0; i < 512; ++i) {
            permutation[i] = stb__perlin_randtab[i];
            gradientIndex[i] = stb__perlin_randtab_grad_idx[i];
        }
    }
};
const WideTables& wideTables() {
    static const WideTables t;
    return t;
}
}  // namespace

const std::int32_t* perlinPermutation() { return wideTables().permutation; }
const std::int32_t* perlinGradientIndex() { return wideTables().gradientIndex; }

float bumpNoise(glm::vec3 p) {
    p = boundLattice(p);
    return (gradientNoise(p).value + 0.5f * gradientNoise(p * 2.0f + kOctaveShift).value) * kBumpNorm;
}

glm::vec3 bumpGradient(glm::vec3 p, float frequency) {
    const glm::vec3 q = boundLattice(p * frequency);
    const glm::vec3 g = gradientNoise(q).gradient + gradientNoise(q * 2.0f + kOctaveShift).gradient;
    // d/dp of N(f p) = f N'(f p); the second octave's inner factor 2 cancels its weight 0.5.
    return g * (frequency * kBumpNorm);
}

glm::vec3 bumpGradient(glm::vec3 p, float frequency, const ObjectFootprint& footprint) {
    const glm::vec3 q = boundLattice(p * frequency);
    ProceduralParams lattice;
    lattice.frequency = frequency;
    const float cells = footprintCells(lattice, footprint);
    // Frequency clamping as the solid textures' octaves; a faded octave's mean slope is 0.
    const float w0 = octaveWeight(cells), w1 = octaveWeight(2.0f * cells);
    glm::vec3 g(0.0f);
    if (w0 > 0.0f) g = gradientNoise(q).gradient * w0;
    if (w1 > 0.0f) g = g + gradientNoise(q * 2.0f + kOctaveShift).gradient * w1;
    return g * (frequency * kBumpNorm);
}

glm::vec3 perturbNormal(glm::vec3 n, glm::vec3 gradient, float amplitude) {
    if (amplitude == 0.0f) return n;
    // Remove the gradient's normal component: only the tangential slope tilts the normal.
    const glm::vec3 tangential = gradient - glm::dot(gradient, n) * n;
    const glm::vec3 bent = n - amplitude * tangential;
    const float len2 = glm::dot(bent, bent);
    if (!(len2 > 1.0e-20f)) return n;
    return bent / std::sqrt(len2);
}

}  // namespace texview
