#pragma once
// Texturing: coordinates (SPEC §4), sampled images with mip chains, the texture library on disk,
// solid procedural textures C(p) and the bump noise field. Pure functions where possible.
#include <texview/image.h>
#include <texview/scene.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace texview {

// Texture coordinates before scale/offset. `meshUv` is the shape's own parametrisation, used by
// Projection::Uv; the projections use the object-space point p.
// Box takes the dominant axis of p itself there (a cube's face); boxTexcoord takes a normal's.
glm::vec2 projectTexcoord(Projection projection, glm::vec3 p, glm::vec2 meshUv);
// The box projection (Blender's Box): the plane across the dominant axis k of the object-space
// normal n (ties to the lower axis), with the cube's own coordinates of SPEC §4 on it:
// x' = axis (k+1) mod 3, y' = axis (k+2) mod 3, u = (x'+1)/2, v = (y'+1)/2.
glm::vec2 boxTexcoord(glm::vec3 p, glm::vec3 n);
// Projections whose u is an angle, with a seam at u = 0/1.
inline bool isAngular(Projection p) { return p == Projection::Cylindrical || p == Projection::Spherical; }
// Filters that read the pixel's footprint (the screen derivatives of u and v).
inline bool readsFootprint(Filter f) { return f == Filter::Trilinear || f == Filter::Anisotropic; }
// u' = u * scale + offset
inline glm::vec2 applyScaleOffset(const TextureDesc& t, glm::vec2 uv) { return uv * t.scale + t.offset; }

#if defined(__GNUC__)
#define TEXVIEW_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define TEXVIEW_ALWAYS_INLINE inline
#endif

namespace detail {
// A colour in byte units [0,255] while a sample is being blended (SSE: r, g, b, a lanes).
#if defined(__SSE4_1__)
using ByteRgb = __m128;
#else
using ByteRgb = glm::vec3;
#endif
}  // namespace detail

// An image prepared for sampling: RGBA8 texels and a box-filtered mip chain built at load time
// (filtered in float, each level rounded to 8 bits). Addressing repeats. Colours are in [0,1], no gamma.
// The samplers are inline (below): the shading kernels call them per pixel.
class Texture {
public:
    explicit Texture(const Image& base);

    int levels() const { return int(levels_.size()); }
    int width(int level = 0) const { return levels_[level].width; }
    int height(int level = 0) const { return levels_[level].height; }
    // Texel (x, y) of a level, coordinates wrapped.
    glm::vec4 texel(int level, int x, int y) const;

    // The texel containing (u*W, v*H).
    glm::vec3 sampleNearest(glm::vec2 uv) const;
    // Blend of the four nearest texel centres ((i+0.5)/W) of one level.
    glm::vec3 sampleBilinear(glm::vec2 uv, int level = 0) const;
    // Two bilinear levels blended by the footprint: duvdx/duvdy are the screen-space derivatives
    // of (u, v) in texture-coordinate units per pixel.
    glm::vec3 sampleTrilinear(glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy) const;
    // Level of detail (0 = base) the footprint asks for, unclamped.
    float lod(glm::vec2 duvdx, glm::vec2 duvdy) const;

    // Anisotropic filtering: trilinear probes spaced along the footprint's major axis, at most
    // maxAnisotropy of them, averaged (docs/texture-mapping.md). One probe is sampleTrilinear.
    struct AnisotropicProbes {
        int count = 1;         // 1: the trilinear lookup with the footprint as it is
        glm::vec2 step{0};     // (u, v) from one probe to the next, along the major axis
        float footprint2 = 0;  // squared width, level-0 texels, that picks each probe's level
    };
    AnisotropicProbes anisotropicProbes(glm::vec2 duvdx, glm::vec2 duvdy, int maxAnisotropy) const;
    glm::vec3 sampleAnisotropic(glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy, int maxAnisotropy) const;

    // maxAnisotropy is read by Filter::Anisotropic only.
    glm::vec3 sample(Filter filter, glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy, int maxAnisotropy) const;

    // The mip chain as flat per-level tables, for the engine's vector samplers
    // (engine/src/sample_simd-inl.h), which gather texels of different levels in one vector.
    struct MipTables {
        std::vector<std::int32_t> width, height, offset;  // offset: first texel in texelData()
        std::vector<float> widthF, heightF;
        bool pow2 = true;                                 // every level's sides are powers of two
    };
    const MipTables& mipTables() const { return tables_; }
    const std::uint32_t* texelData() const { return texels_.data(); }
    float lastLevelFootprint2() const { return lastLevelFootprint2_; }

private:
    struct Level {
        int width = 0, height = 0;
        float widthF = 0, heightF = 0;       // the same sizes, to scale sample points
        bool pow2 = false;                   // both sides powers of two: wrap with a mask
        std::size_t offset = 0;              // first texel in texels_
    };
    const Level& level(int l) const { return levels_[std::size_t(std::clamp(l, 0, levels() - 1))]; }
    detail::ByteRgb bilinearBytes(const Level& l, glm::vec2 uv) const;
    // The two levels a trilinear lookup blends for a squared footprint f2 (level-0 texels), and
    // the weight of the second (0: the first alone).
    struct MipBlend {
        int lo, hi;
        float t;
    };
    MipBlend mipBlend(float f2) const;
    detail::ByteRgb blendBytes(const MipBlend& m, glm::vec2 uv) const;
    // The trilinear blend for a squared footprint f2, in byte units.
    detail::ByteRgb trilinearBytes(glm::vec2 uv, float f2) const { return blendBytes(mipBlend(f2), uv); }
    // Squared length of the longer footprint axis in level-0 texels.
    float footprint2(glm::vec2 duvdx, glm::vec2 duvdy) const;

    std::vector<Level> levels_;
    std::vector<std::uint32_t> texels_;  // RGBA8, red in the low byte; level after level
    MipTables tables_;
    float lastLevelFootprint2_ = 1;  // 4^(levels - 1): from this footprint on, the last level alone
};

// ---------------------------------------------------------------------------------------------
// Sampling, inline: the shading kernels call these per pixel from another translation unit.

namespace detail {

// floor for |f| < 2^31 without a libm call.
inline int floorToInt(float f) {
    const int i = int(f);
    return i - (f < float(i));
}

// Texel coordinates beyond this (or NaN) carry no position information left; they map to 0.
inline float sanitizeTexelCoord(float x) { return std::fabs(x) < 1.0e9f ? x : 0.0f; }

// Repeat addressing for any size.
inline int wrapIndex(int i, int n) {
    if ((n & (n - 1)) == 0) return i & (n - 1);
    const int r = i % n;
    return r < 0 ? r + n : r;
}

// log2 of a positive, finite, normal x without a libm call: x = 2^e m with m in [sqrt(1/2), sqrt(2)),
// and log2 m = 2 atanh(s) / ln 2 with s = (m - 1) / (m + 1), |s| < 0.172; the series to s^7 is
// within 1e-7 of log2 m, and exact (0) at powers of two.
inline float log2Positive(float x) {
    std::uint32_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    const std::int32_t e = (std::int32_t(bits) - 0x3f3504f3) >> 23;  // 0x3f3504f3: sqrt(1/2)
    bits -= std::uint32_t(e) << 23;
    float m;
    std::memcpy(&m, &bits, sizeof m);
    const float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    const float lnM = s * (2.0f + s2 * (2.0f / 3.0f + s2 * (2.0f / 5.0f + s2 * (2.0f / 7.0f))));
    return float(e) + lnM * 1.44269504088896341f;
}

// Where a sample point falls among the texels of a level: the cell's corner (ix, iy) and the
// fractions (tx, ty) past it. `shift` is 0.5 for bilinear (texel centres) and 0 for nearest.
struct TexelCell {
    int ix, iy;
    float tx, ty;
};

TEXVIEW_ALWAYS_INLINE TexelCell texelCell(glm::vec2 uv, float width, float height, float shift) {
#if defined(__SSE4_1__)
    // Both axes at once; floor is one instruction here.
    const __m128 p = _mm_setr_ps(uv.x, uv.y, 0.0f, 0.0f);
    const __m128 f0 = _mm_sub_ps(_mm_mul_ps(p, _mm_setr_ps(width, height, 0.0f, 0.0f)), _mm_set1_ps(shift));
    const __m128 finite = _mm_cmplt_ps(_mm_andnot_ps(_mm_set1_ps(-0.0f), f0), _mm_set1_ps(1.0e9f));
    const __m128 f = _mm_and_ps(f0, finite);
    const __m128 fl = _mm_floor_ps(f);
    const __m128 t = _mm_sub_ps(f, fl);
    const __m128i i = _mm_cvttps_epi32(fl);
    return {_mm_cvtsi128_si32(i), _mm_extract_epi32(i, 1), _mm_cvtss_f32(t), _mm_cvtss_f32(_mm_shuffle_ps(t, t, 1))};
#else
    const float fx = sanitizeTexelCoord(uv.x * width - shift), fy = sanitizeTexelCoord(uv.y * height - shift);
    const int ix = floorToInt(fx), iy = floorToInt(fy);
    return {ix, iy, fx - float(ix), fy - float(iy)};
#endif
}

#if defined(__SSE4_1__)
TEXVIEW_ALWAYS_INLINE ByteRgb unpackBytes(std::uint32_t t) {
    return _mm_cvtepi32_ps(_mm_cvtepu8_epi32(_mm_cvtsi32_si128(int(t))));
}
TEXVIEW_ALWAYS_INLINE ByteRgb lerpBytes(ByteRgb a, ByteRgb b, float t) {
    return _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), _mm_set1_ps(t)));
}
TEXVIEW_ALWAYS_INLINE ByteRgb zeroBytes() { return _mm_setzero_ps(); }
TEXVIEW_ALWAYS_INLINE ByteRgb addBytes(ByteRgb a, ByteRgb b) { return _mm_add_ps(a, b); }
TEXVIEW_ALWAYS_INLINE ByteRgb divideBytes(ByteRgb a, float n) { return _mm_div_ps(a, _mm_set1_ps(n)); }
TEXVIEW_ALWAYS_INLINE glm::vec3 unitFromBytes(ByteRgb v) {
    alignas(16) float out[4];
    _mm_store_ps(out, _mm_div_ps(v, _mm_set1_ps(255.0f)));
    return {out[0], out[1], out[2]};
}
#else
inline ByteRgb unpackBytes(std::uint32_t t) {
    return glm::vec3(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u));
}
inline ByteRgb lerpBytes(ByteRgb a, ByteRgb b, float t) { return a + (b - a) * t; }
inline ByteRgb zeroBytes() { return ByteRgb(0.0f); }
inline ByteRgb addBytes(ByteRgb a, ByteRgb b) { return a + b; }
inline ByteRgb divideBytes(ByteRgb a, float n) { return a / n; }
inline glm::vec3 unitFromBytes(ByteRgb v) { return v / 255.0f; }
#endif

}  // namespace detail

// Colours blend in byte units and are divided by 255 once, so a sample at a texel centre is
// exactly byte/255.
TEXVIEW_ALWAYS_INLINE detail::ByteRgb Texture::bilinearBytes(const Level& l, glm::vec2 uv) const {
    // Texel centres sit at (i + 0.5) / W, so the blend is between floor(u*W - 0.5) and the next.
    const detail::TexelCell c = detail::texelCell(uv, l.widthF, l.heightF, 0.5f);
    int x0, x1, y0, y1;
    if (l.pow2) {
        const int mx = l.width - 1, my = l.height - 1;
        x0 = c.ix & mx, x1 = (c.ix + 1) & mx;
        y0 = c.iy & my, y1 = (c.iy + 1) & my;
    } else {
        x0 = detail::wrapIndex(c.ix, l.width), y0 = detail::wrapIndex(c.iy, l.height);
        x1 = x0 + 1 == l.width ? 0 : x0 + 1;
        y1 = y0 + 1 == l.height ? 0 : y0 + 1;
    }
    const std::uint32_t* row0 = texels_.data() + l.offset + std::size_t(y0) * std::size_t(l.width);
    const std::uint32_t* row1 = texels_.data() + l.offset + std::size_t(y1) * std::size_t(l.width);
    const detail::ByteRgb top = detail::lerpBytes(detail::unpackBytes(row0[x0]), detail::unpackBytes(row0[x1]), c.tx);
    const detail::ByteRgb bottom =
        detail::lerpBytes(detail::unpackBytes(row1[x0]), detail::unpackBytes(row1[x1]), c.tx);
    return detail::lerpBytes(top, bottom, c.ty);
}

TEXVIEW_ALWAYS_INLINE glm::vec3 Texture::sampleNearest(glm::vec2 uv) const {
    const Level& l = levels_[0];
    const detail::TexelCell c = detail::texelCell(uv, l.widthF, l.heightF, 0.0f);
    const int x = l.pow2 ? c.ix & (l.width - 1) : detail::wrapIndex(c.ix, l.width);
    const int y = l.pow2 ? c.iy & (l.height - 1) : detail::wrapIndex(c.iy, l.height);
    return detail::unitFromBytes(detail::unpackBytes(texels_[l.offset + std::size_t(y) * std::size_t(l.width) + std::size_t(x)]));
}

TEXVIEW_ALWAYS_INLINE glm::vec3 Texture::sampleBilinear(glm::vec2 uv, int lvl) const {
    return detail::unitFromBytes(bilinearBytes(level(lvl), uv));
}

inline float Texture::footprint2(glm::vec2 duvdx, glm::vec2 duvdy) const {
    const float w = levels_[0].widthF, h = levels_[0].heightF;
    const float ax = duvdx.x * w, ay = duvdx.y * h;
    const float bx = duvdy.x * w, by = duvdy.y * h;
    return std::max(ax * ax + ay * ay, bx * bx + by * by);
}

inline float Texture::lod(glm::vec2 duvdx, glm::vec2 duvdy) const {
    // lod = log2 of the longer footprint axis = 0.5 log2(footprint^2); a zero footprint gives a
    // large negative, finite lod; infinite and NaN footprints stay infinite and NaN.
    const float f2 = footprint2(duvdx, duvdy);
    if (!(f2 <= 3.0e38f)) return 0.5f * std::log2(f2);
    return 0.5f * detail::log2Positive(std::max(f2, 1.0e-30f));
}

TEXVIEW_ALWAYS_INLINE Texture::MipBlend Texture::mipBlend(float f2) const {
    // Decided on the squared footprint, so only the blended band pays for the logarithm.
    if (!(f2 > 1.0f)) return {0, 0, 0.0f};  // magnified (also NaN)
    if (!(f2 < lastLevelFootprint2_)) return {levels() - 1, levels() - 1, 0.0f};
    // floor(lod) is half the exponent of f2 (1 < f2 < 4^(levels-1), so l0 <= levels-2): the texel
    // addresses don't wait for the logarithm, which only the blend weight needs.
    std::uint32_t bits;
    std::memcpy(&bits, &f2, sizeof bits);
    const int l0 = (int(bits >> 23) - 127) >> 1;
    return {l0, l0 + 1, 0.5f * detail::log2Positive(f2) - float(l0)};  // t in [0, 1]
}

TEXVIEW_ALWAYS_INLINE detail::ByteRgb Texture::blendBytes(const MipBlend& m, glm::vec2 uv) const {
    const detail::ByteRgb a = bilinearBytes(levels_[std::size_t(m.lo)], uv);
    if (m.t == 0.0f) return a;
    return detail::lerpBytes(a, bilinearBytes(levels_[std::size_t(m.hi)], uv), m.t);
}

TEXVIEW_ALWAYS_INLINE glm::vec3 Texture::sampleTrilinear(glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy) const {
    return detail::unitFromBytes(trilinearBytes(uv, footprint2(duvdx, duvdy)));
}

inline Texture::AnisotropicProbes Texture::anisotropicProbes(glm::vec2 duvdx, glm::vec2 duvdy, int maxAnisotropy) const {
    // The pixel's footprint is the parallelogram J [-1/2,1/2]^2 with J = [a b], a and b the
    // derivatives in level-0 texels. Its axes are J's singular values, the square roots of the
    // eigenvalues of J J^T = [p q; q r]: major^2 = (p+r)/2 + sqrt(((p-r)/2)^2 + q^2), and
    // minor = |det J| / major (no cancellation). A uniform line of length major has the
    // parallelogram's spread along that axis, so N = ceil(major/minor) probes (at most
    // maxAnisotropy), each major/N wide and centred major/N apart, tile it end to end, each at
    // the level major/N picks, as GPUs do (EXT_texture_filter_anisotropic). Measured against the
    // 16 x 16 truth, that beat probes of width max(minor, major/N) spread over the same length
    // (grazing plane 50.2 against 48.7 dB, close sphere 45.8 both: docs/texture-mapping.md): a
    // mip level's box and bilinear tent blur more than the pixel's box, and the narrower probes
    // make up some of it. A probe is at least a texel wide (minor >= 1): the bilinear
    // reconstruction is smooth below that, and a magnified footprint (major <= 1) is one
    // trilinear (that is, bilinear) lookup. A footprint within 1/1024 of round (a round one
    // after float rounding) is trilinear too. The SIMD sampler (sample_simd-inl.h) repeats these
    // operations in this order.
    const float w = levels_[0].widthF, h = levels_[0].heightF;
    const float ax = duvdx.x * w, ay = duvdx.y * h, bx = duvdy.x * w, by = duvdy.y * h;
    const float p = ax * ax + bx * bx, q = ax * ay + bx * by, r = ay * ay + by * by;
    const float half = 0.5f * (p - r);
    const float root = std::sqrt(half * half + q * q);
    const float major2 = 0.5f * (p + r) + root;
    AnisotropicProbes out;
    if (!(major2 > 1.0f && major2 < 1.0e30f)) return out;  // magnified, not finite or NaN
    const float major = std::sqrt(major2), area = std::fabs(ax * by - ay * bx);
    // major / minor as major^2 / |det J|: exactly 1 for a round footprint.
    const bool thin = area < major;  // minor < 1 texel, counted as 1
    const float ratio = thin ? major : major2 / area;
    if (!(ratio > 1.0f + 1.0f / 1024.0f)) return out;
    int n = maxAnisotropy;
    if (ratio < float(maxAnisotropy)) {
        n = int(ratio);
        n += float(n) < ratio;  // ceil
    }
    if (n <= 1) return out;
    const float width = major / float(n);  // also the spacing
    // The major axis: the eigenvector of [p q; q r] for major^2, in its better-conditioned form.
    const float ex = half >= 0.0f ? half + root : q, ey = half >= 0.0f ? q : root - half;
    const float len2 = ex * ex + ey * ey;
    float sx = width, sy = 0.0f;  // len2 = 0: only for a footprint round up to rounding
    if (len2 > 0.0f) {
        const float k = width / std::sqrt(len2);
        sx = ex * k, sy = ey * k;
    }
    out.count = n;
    out.step = {sx / w, sy / h};
    out.footprint2 = width * width;
    return out;
}

TEXVIEW_ALWAYS_INLINE glm::vec3 Texture::sampleAnisotropic(glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy,
                                                           int maxAnisotropy) const {
    const AnisotropicProbes pr = anisotropicProbes(duvdx, duvdy, maxAnisotropy);
    if (pr.count == 1) return sampleTrilinear(uv, duvdx, duvdy);
    const MipBlend m = mipBlend(pr.footprint2);  // one width: the probes share their levels
    detail::ByteRgb sum = detail::zeroBytes();
    for (int i = 0; i < pr.count; ++i) {
        const float s = 0.5f * float(2 * i - (pr.count - 1));  // probe i's offset in steps from the centre
        sum = detail::addBytes(sum, blendBytes(m, {uv.x + pr.step.x * s, uv.y + pr.step.y * s}));
    }
    return detail::unitFromBytes(detail::divideBytes(sum, float(pr.count)));
}

TEXVIEW_ALWAYS_INLINE glm::vec3 Texture::sample(Filter filter, glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy,
                                                int maxAnisotropy) const {
    switch (filter) {
    case Filter::Nearest: return sampleNearest(uv);
    case Filter::Bilinear: return detail::unitFromBytes(bilinearBytes(levels_[0], uv));
    case Filter::Trilinear: return sampleTrilinear(uv, duvdx, duvdy);
    case Filter::Anisotropic: return sampleAnisotropic(uv, duvdx, duvdy, maxAnisotropy);
    }
    return detail::unitFromBytes(bilinearBytes(levels_[0], uv));
}

// Resolves and caches image textures. An image that fails to load is replaced by the
// placeholder and its error is reported once through takeMessages().
class TextureLibrary {
public:
    // The project's texture folder: $TEXVIEW_ASSETS/textures if set, else the source tree's.
    static std::string libraryDir();
    // `name` resolved against sceneDir, then libraryDir(); "" if neither exists.
    static std::string resolve(const std::string& name, const std::string& sceneDir);
    // Images that live inside a model file (a glTF's, FBX's or 3DS's embedded textures), held
    // process-wide under names of the form "MODEL [embedded texture N]": resolve() and get() find
    // them before any file. Registering a name again replaces its image. Thread-safe.
    static void registerEmbedded(const std::string& name, std::shared_ptr<const Image> image);
    static std::shared_ptr<const Image> embedded(const std::string& name);

    // Never fails: a texture or the placeholder.
    const Texture& get(const std::string& name, const std::string& sceneDir);
    // The magenta placeholder itself, with no message (a mesh's missing map_Kd, warned at load).
    const Texture& placeholder();
    // Errors since the last call, each once ("texture bricks.png: no such file in ... or ...").
    std::vector<std::string> takeMessages();
    void clear();

private:
    std::map<std::string, std::unique_ptr<Texture>> cache_;  // key: resolved path or name
    std::map<std::string, std::string> resolved_;            // sceneDir '\0' name -> resolved path
    std::vector<std::string> messages_;
    std::unique_ptr<Texture> placeholder_;
    std::string lookup_, key_;  // reused key buffers: a frame that finds every texture allocates nothing
};

// Solid texture colour at object-space point p (the seed's §2.6).
glm::vec3 evalProcedural(const ProceduralParams& params, glm::vec3 p);

// A pixel's footprint on a surface in object space: the screen-space derivatives of the
// object-space point, dp/dx and dp/dy (a step of one pixel right and one down).
struct ObjectFootprint {
    glm::vec3 dx{0}, dy{0};
};
// The solid texture filtered over the footprint (issue 17 §4, docs/textures.md): the noise
// octaves above the footprint's frequency fade to their mean, checker and stripes are
// box-filtered in closed form, marble's veins and wood's rings are box-filtered along their
// phase, dots widen their edge and fade to their mean coverage. A zero footprint gives
// evalProcedural(params, p), bit for bit.
glm::vec3 evalProcedural(const ProceduralParams& params, glm::vec3 p, const ObjectFootprint& footprint);

// The bump field: smooth 3-D noise in object space, value roughly in [-1,1].
float bumpNoise(glm::vec3 p);
// Gradient of bumpNoise(p * frequency) with respect to p.
glm::vec3 bumpGradient(glm::vec3 p, float frequency);
// The same with the octaves above the footprint's frequency faded out (to a slope of 0); a zero
// footprint gives bumpGradient(p, frequency), bit for bit.
glm::vec3 bumpGradient(glm::vec3 p, float frequency, const ObjectFootprint& footprint);
// The shading normal perturbed by the bump field (N unit, result unit).
glm::vec3 perturbNormal(glm::vec3 n, glm::vec3 gradient, float amplitude);

}  // namespace texview
