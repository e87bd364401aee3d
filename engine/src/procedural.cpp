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

// Sum of |noise| over octaves (Perlin's turbulence), normalised to about [0,1].
float turbulence(glm::vec3 q, int octaves) {
    const float norm = octaveNorm(octaves);
    // stb_perlin_turbulence_noise3(q, 2, 0.5, octaves), step for step.
    float frequency = 1.0f, amplitude = 1.0f, sum = 0.0f;
    for (int i = 0; i < octaves; ++i) {
        const float r = perlinNoise(q.x * frequency, q.y * frequency, q.z * frequency, (unsigned char)i) * amplitude;
        sum += std::fabs(r);
        frequency *= 2.0f;
        amplitude *= 0.5f;
    }
    return sum / norm;
}

// Fractal sum of noise over octaves, normalised to about [-1,1] (typically within +-0.6).
float fbm(glm::vec3 q, int octaves) {
    const float norm = octaveNorm(octaves);
    // stb_perlin_fbm_noise3(q, 2, 0.5, octaves), step for step.
    float frequency = 1.0f, amplitude = 1.0f, sum = 0.0f;
    for (int i = 0; i < octaves; ++i) {
        sum += perlinNoise(q.x * frequency, q.y * frequency, q.z * frequency, (unsigned char)i) * amplitude;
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

// Veins where sin(pi (x + turbulence T(q))) crosses zero: dark lines with a soft halo on a
// cloudy base. The noise runs at half the vein rate so veins wander rather than scribble.
glm::vec3 marble(const ProceduralParams& params, glm::vec3 q, ProceduralNoise n) {
    const float phase = 0.5f * q.x + params.turbulence * 1.5f * n.a;  // n.a: turbulence(q * 0.5, octaves)
    const float trough = 1.0f - std::fabs(std::sin(kPi * phase));
    const float trough2 = trough * trough;
    const float vein = trough2 * trough2 * trough;      // (1 - |sin|)^5
    const float halo = trough * std::sqrt(trough);     // (1 - |sin|)^1.5
    const float cloud = 0.5f + 0.5f * n.b;  // n.b: fbm(q * 0.75 + kMarbleCloudShift, min(octaves, 3))
    return mixColor(params, 0.85f * vein + 0.2f * halo + 0.15f * cloud);
}

// Rings around the object's z axis, `rings` per unit radius, wobbled by noise that varies
// slowly along z (long straight grain); each ring darkens slowly and ends in a steep but
// continuous fall back to early wood.
glm::vec3 wood(const ProceduralParams& params, glm::vec3 p, ProceduralNoise n) {
    const float r = std::sqrt(p.x * p.x + p.y * p.y);
    const float phase = params.rings * r + params.turbulence * 0.4f * n.a;  // n.a: fbm((q.x, q.y, q.z / 4), octaves)
    const float t = phase - std::floor(phase);
    const float rise = t / kWoodFall;
    const float ring = t < kWoodFall ? 0.75f * rise * rise * rise * rise + 0.25f * smoothstep(0.8f, 1.0f, rise)
                                     : (1.0f - t) / (1.0f - kWoodFall);
    const float grain = 0.06f * n.b;  // n.b: perlinNoise(q.x * 8, q.y * 8, q.z * 0.5, 0)
    return mixColor(params, 0.1f + 0.8f * ring + grain);
}

glm::vec3 noise(const ProceduralParams& params, ProceduralNoise n) {
    return mixColor(params, 0.5f + 0.9f * n.a);  // n.a: fbm(q, octaves)
}

// A sphere of `radius` (in cells) centred on every lattice point of q. Centres on the lattice,
// not in the cells, so faces on cell planes (cube faces) cut the dots through their middles.
glm::vec3 dots(const ProceduralParams& params, glm::vec3 q) {
    const glm::vec3 d = q - glm::floor(q + 0.5f);
    const float dist = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    return mixColor(params, 1.0f - smoothstep(params.radius - kDotEdge, params.radius + kDotEdge, dist));
}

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

ProceduralNoise proceduralNoise(const ProceduralParams& params, glm::vec3 p) {
    const glm::vec3 q = boundLattice(p * params.frequency);
    const int octaves = clampOctaves(params.octaves);
    switch (params.function) {
    case ProceduralFunction::Marble:
        return {turbulence(q * 0.5f, octaves), fbm(q * 0.75f + kMarbleCloudShift, std::min(octaves, 3))};
    case ProceduralFunction::Wood:
        return {fbm(glm::vec3(q.x, q.y, q.z * 0.25f), octaves), perlinNoise(q.x * 8.0f, q.y * 8.0f, q.z * 0.5f, 0)};
    case ProceduralFunction::Noise: return {fbm(q, octaves), 0};
    default: return {};
    }
}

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

glm::vec3 evalProcedural(const ProceduralParams& params, glm::vec3 p) {
    return finishProcedural(params, p, proceduralNoise(params, p));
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
