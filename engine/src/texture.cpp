#include <texview/texture.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#if defined(__SSE4_1__)
#include <smmintrin.h>
#endif

namespace texview {

namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvTwoPi = 1.0f / (2.0f * kPi);
constexpr float kInvPi = 1.0f / kPi;

// floor for |f| < 2^31 without a libm call.
inline int floorToInt(float f) {
    int i = int(f);
    return i - (f < float(i));
}

// Texel coordinates beyond this (or NaN) carry no position information left; they map to 0.
inline float sanitize(float x) { return std::fabs(x) < 1.0e9f ? x : 0.0f; }

// Repeat addressing; power-of-two sizes (the common case) avoid the division.
inline int wrapIndex(int i, int n) {
    if ((n & (n - 1)) == 0) return i & (n - 1);
    int r = i % n;
    return r < 0 ? r + n : r;
}

// Weights of a box filter that shrinks n source texels to m (m = max(1, n/2)): output texel i
// covers the source interval [i*n/m, (i+1)*n/m), each source texel weighted by its overlap.
struct BoxTaps {
    int first = 0;
    int count = 0;
    float weight[4] = {0, 0, 0, 0};
};

std::vector<BoxTaps> boxTaps(int n, int m) {
    std::vector<BoxTaps> taps(static_cast<std::size_t>(m));
    const double scale = double(n) / double(m);
    for (int i = 0; i < m; ++i) {
        double lo = i * scale, hi = (i + 1) * scale;
        BoxTaps& t = taps[std::size_t(i)];
        t.first = int(std::floor(lo));
        int last = std::min(n - 1, int(std::ceil(hi)) - 1);
        for (int j = t.first; j <= last && t.count < 4; ++j) {
            double overlap = std::min(hi, double(j + 1)) - std::max(lo, double(j));
            t.weight[t.count++] = float(overlap / scale);
        }
    }
    return taps;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Texture coordinates (SPEC §4)

glm::vec2 projectTexcoord(Projection projection, glm::vec3 p, glm::vec2 meshUv) {
    switch (projection) {
    case Projection::Uv:
        return meshUv;
    case Projection::Planar:
        return {(p.x + 1.0f) * 0.5f, (p.y + 1.0f) * 0.5f};
    case Projection::Cylindrical:
        return {std::atan2(p.y, p.x) * kInvTwoPi + 0.5f, (p.z + 1.0f) * 0.5f};
    case Projection::Spherical: {
        float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        // The centre has no direction; give it the equator rather than NaN.
        float cosA = r > 0.0f ? std::clamp(p.z / r, -1.0f, 1.0f) : 0.0f;
        return {std::atan2(p.y, p.x) * kInvTwoPi + 0.5f, std::acos(cosA) * kInvPi};
    }
    }
    return meshUv;
}

// ---------------------------------------------------------------------------------------------
// Texture: RGBA8 texels and the box-filtered mip chain

namespace {

inline std::uint32_t packTexel(const std::uint8_t* t) {
    return std::uint32_t(t[0]) | std::uint32_t(t[1]) << 8 | std::uint32_t(t[2]) << 16 | std::uint32_t(t[3]) << 24;
}

// A level filtered in float, in byte units [0,255], kept exact until it is stored.
struct FloatLevel {
    int width = 0, height = 0;
    std::vector<glm::vec4> texels;
};

inline std::uint8_t roundToByte(float v) { return std::uint8_t(std::clamp(v + 0.5f, 0.0f, 255.0f)); }

inline std::uint32_t packRounded(glm::vec4 v) {
    return std::uint32_t(roundToByte(v.r)) | std::uint32_t(roundToByte(v.g)) << 8 |
           std::uint32_t(roundToByte(v.b)) << 16 | std::uint32_t(roundToByte(v.a)) << 24;
}

#if defined(__SSE4_1__)
// Four bytes to four floats in [0,255].
inline __m128 unpackTexel(std::uint32_t t) {
    return _mm_cvtepi32_ps(_mm_cvtepu8_epi32(_mm_cvtsi32_si128(int(t))));
}
#endif

inline glm::vec3 rgbOf(std::uint32_t t) {
    return glm::vec3(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u)) / 255.0f;
}

}  // namespace

Texture::Texture(const Image& base) {
    FloatLevel src;
    Level level0;
    const bool valid = base.width > 0 && base.height > 0 &&
                       base.rgba.size() == std::size_t(base.width) * std::size_t(base.height) * 4;
    if (!valid) {
        // Internal misuse; stay safe with one magenta texel rather than reading out of bounds.
        level0.width = level0.height = 1;
        level0.texels.assign(1, 0xffff00ffu);
    } else {
        level0.width = base.width;
        level0.height = base.height;
        level0.texels.resize(std::size_t(base.width) * std::size_t(base.height));
        for (std::size_t i = 0; i < level0.texels.size(); ++i) level0.texels[i] = packTexel(&base.rgba[i * 4]);
    }
    src.width = level0.width;
    src.height = level0.height;
    src.texels.resize(level0.texels.size());
    for (std::size_t i = 0; i < src.texels.size(); ++i) {
        const std::uint32_t t = level0.texels[i];
        src.texels[i] = glm::vec4(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u), float(t >> 24));
    }
    levels_.push_back(std::move(level0));

    // Each level halves (rounding down, at least 1) and averages its parent with a box filter,
    // separably: rows first into `rows`, then columns. The chain runs in float so rounding to
    // bytes happens once per level, never compounded.
    std::vector<glm::vec4> rows;
    FloatLevel dst;
    while (src.width > 1 || src.height > 1) {
        dst.width = std::max(1, src.width / 2);
        dst.height = std::max(1, src.height / 2);
        std::vector<BoxTaps> tx = boxTaps(src.width, dst.width);
        std::vector<BoxTaps> ty = boxTaps(src.height, dst.height);

        rows.assign(std::size_t(dst.width) * std::size_t(src.height), glm::vec4(0));
        for (int y = 0; y < src.height; ++y) {
            const glm::vec4* in = &src.texels[std::size_t(y) * src.width];
            glm::vec4* out = &rows[std::size_t(y) * dst.width];
            for (int x = 0; x < dst.width; ++x) {
                const BoxTaps& t = tx[std::size_t(x)];
                glm::vec4 sum(0);
                for (int k = 0; k < t.count; ++k) sum += in[t.first + k] * t.weight[k];
                out[x] = sum;
            }
        }
        dst.texels.assign(std::size_t(dst.width) * std::size_t(dst.height), glm::vec4(0));
        for (int y = 0; y < dst.height; ++y) {
            const BoxTaps& t = ty[std::size_t(y)];
            glm::vec4* out = &dst.texels[std::size_t(y) * dst.width];
            for (int k = 0; k < t.count; ++k) {
                const glm::vec4* in = &rows[std::size_t(t.first + k) * dst.width];
                const float w = t.weight[k];
                for (int x = 0; x < dst.width; ++x) out[x] += in[x] * w;
            }
        }
        Level level;
        level.width = dst.width;
        level.height = dst.height;
        level.texels.resize(dst.texels.size());
        for (std::size_t i = 0; i < dst.texels.size(); ++i) level.texels[i] = packRounded(dst.texels[i]);
        levels_.push_back(std::move(level));
        std::swap(src, dst);
    }
}

glm::vec4 Texture::texel(int level, int x, int y) const {
    const Level& l = levels_[std::size_t(std::clamp(level, 0, levels() - 1))];
    const std::uint32_t t = l.texels[std::size_t(wrapIndex(y, l.height)) * l.width + wrapIndex(x, l.width)];
    return glm::vec4(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u), float(t >> 24)) / 255.0f;
}

glm::vec3 Texture::sampleNearest(glm::vec2 uv) const {
    const Level& l = levels_[0];
    int x = wrapIndex(floorToInt(sanitize(uv.x * float(l.width))), l.width);
    int y = wrapIndex(floorToInt(sanitize(uv.y * float(l.height))), l.height);
    return rgbOf(l.texels[std::size_t(y) * l.width + x]);
}

glm::vec3 Texture::sampleBilinear(glm::vec2 uv, int level) const {
    const Level& l = levels_[std::size_t(std::clamp(level, 0, levels() - 1))];
    // Texel centres sit at (i + 0.5) / W, so the blend is between floor(u*W - 0.5) and the next.
    const float fx = sanitize(uv.x * float(l.width) - 0.5f);
    const float fy = sanitize(uv.y * float(l.height) - 0.5f);
    const int ix = floorToInt(fx), iy = floorToInt(fy);
    const float tx = fx - float(ix), ty = fy - float(iy);
    const int x0 = wrapIndex(ix, l.width), y0 = wrapIndex(iy, l.height);
    const int x1 = x0 + 1 == l.width ? 0 : x0 + 1;
    const int y1 = y0 + 1 == l.height ? 0 : y0 + 1;
    const std::uint32_t* row0 = &l.texels[std::size_t(y0) * l.width];
    const std::uint32_t* row1 = &l.texels[std::size_t(y1) * l.width];
    // Blend in byte units, then one division: at a texel centre the result is exactly byte/255.
#if defined(__SSE4_1__)
    const __m128 a = unpackTexel(row0[x0]), b = unpackTexel(row0[x1]);
    const __m128 c = unpackTexel(row1[x0]), d = unpackTexel(row1[x1]);
    const __m128 vx = _mm_set1_ps(tx), vy = _mm_set1_ps(ty);
    const __m128 top = _mm_add_ps(a, _mm_mul_ps(_mm_sub_ps(b, a), vx));
    const __m128 bottom = _mm_add_ps(c, _mm_mul_ps(_mm_sub_ps(d, c), vx));
    const __m128 v = _mm_div_ps(_mm_add_ps(top, _mm_mul_ps(_mm_sub_ps(bottom, top), vy)), _mm_set1_ps(255.0f));
    alignas(16) float out[4];
    _mm_store_ps(out, v);
    return {out[0], out[1], out[2]};
#else
    auto bytes = [](std::uint32_t t) {
        return glm::vec3(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u));
    };
    const glm::vec3 a = bytes(row0[x0]), b = bytes(row0[x1]);
    const glm::vec3 c = bytes(row1[x0]), d = bytes(row1[x1]);
    const glm::vec3 top = a + (b - a) * tx;
    const glm::vec3 bottom = c + (d - c) * tx;
    return (top + (bottom - top) * ty) / 255.0f;
#endif
}

float Texture::lod(glm::vec2 duvdx, glm::vec2 duvdy) const {
    // lod = log2 of the longer screen-pixel footprint axis, measured in level-0 texels.
    const float w = float(levels_[0].width), h = float(levels_[0].height);
    const float ax = duvdx.x * w, ay = duvdx.y * h;
    const float bx = duvdy.x * w, by = duvdy.y * h;
    const float longest2 = std::max(ax * ax + ay * ay, bx * bx + by * by);
    // log2(sqrt(x)) = 0.5 log2(x); a zero footprint gives a large negative, finite lod.
    return 0.5f * std::log2(std::max(longest2, 1.0e-30f));
}

glm::vec3 Texture::sampleTrilinear(glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy) const {
    const float maxLevel = float(levels() - 1);
    float l = lod(duvdx, duvdy);
    if (!(l > 0.0f)) return sampleBilinear(uv, 0);  // magnified (also NaN footprints)
    if (l >= maxLevel) return sampleBilinear(uv, levels() - 1);
    const int l0 = int(l);
    const float t = l - float(l0);
    const glm::vec3 a = sampleBilinear(uv, l0);
    if (t == 0.0f) return a;
    const glm::vec3 b = sampleBilinear(uv, l0 + 1);
    return a + (b - a) * t;
}

glm::vec3 Texture::sample(Filter filter, glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy) const {
    switch (filter) {
    case Filter::Nearest: return sampleNearest(uv);
    case Filter::Bilinear: return sampleBilinear(uv, 0);
    case Filter::Trilinear: return sampleTrilinear(uv, duvdx, duvdy);
    }
    return sampleBilinear(uv, 0);
}

// ---------------------------------------------------------------------------------------------
// TextureLibrary

std::string TextureLibrary::libraryDir() {
    const char* assets = std::getenv("TEXVIEW_ASSETS");
    if (assets && *assets) return std::string(assets) + "/textures";
    return std::string(TEXVIEW_ASSET_DIR) + "/textures";
}

std::string TextureLibrary::resolve(const std::string& name, const std::string& sceneDir) {
    namespace fs = std::filesystem;
    if (name.empty()) return "";
    auto isFile = [](const fs::path& p) {
        std::error_code ec;
        return fs::exists(p, ec) && !fs::is_directory(p, ec);
    };
    fs::path given(name);
    if (given.is_absolute()) return isFile(given) ? name : "";
    fs::path inScene = sceneDir.empty() ? given : fs::path(sceneDir) / given;
    if (isFile(inScene)) return inScene.string();
    fs::path inLibrary = fs::path(libraryDir()) / given;
    if (isFile(inLibrary)) return inLibrary.string();
    return "";
}

const Texture& TextureLibrary::get(const std::string& name, const std::string& sceneDir) {
    if (!placeholder_) placeholder_ = std::make_unique<Texture>(placeholderImage());
    const std::string resolved = resolve(name, sceneDir);
    // Unresolved names get a key no real path can have, so they are reported once as well.
    const std::string key = resolved.empty() ? std::string(1, '\0') + sceneDir + '\0' + name : resolved;
    if (auto it = cache_.find(key); it != cache_.end()) return it->second ? *it->second : *placeholder_;

    std::unique_ptr<Texture> texture;
    if (resolved.empty()) {
        std::string where = std::filesystem::path(name).is_absolute()
                                ? std::string("no such file")
                                : "not found in " + (sceneDir.empty() ? std::string(".") : sceneDir) + "/ or " +
                                      libraryDir();
        messages_.push_back("texture " + name + ": " + where);
    } else if (Result<Image> image = loadImage(resolved); image) {
        texture = std::make_unique<Texture>(*image);
    } else {
        messages_.push_back("texture " + name + ": " + image.error());
    }
    const Texture* result = texture ? texture.get() : placeholder_.get();
    cache_.emplace(key, std::move(texture));
    return *result;
}

std::vector<std::string> TextureLibrary::takeMessages() {
    std::vector<std::string> out;
    out.swap(messages_);
    return out;
}

void TextureLibrary::clear() {
    cache_.clear();
    messages_.clear();
}

}  // namespace texview
