#include <texview/texture.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>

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
// Texture: float texels and the box-filtered mip chain

Texture::Texture(const Image& base) {
    Level level0;
    const bool valid = base.width > 0 && base.height > 0 &&
                       base.rgba.size() == std::size_t(base.width) * std::size_t(base.height) * 4;
    if (!valid) {
        // Internal misuse; stay safe with one magenta texel rather than reading out of bounds.
        level0.width = level0.height = 1;
        level0.texels.assign(1, glm::vec4(1, 0, 1, 1));
    } else {
        level0.width = base.width;
        level0.height = base.height;
        level0.texels.resize(std::size_t(base.width) * std::size_t(base.height));
        for (std::size_t i = 0; i < level0.texels.size(); ++i) {
            const std::uint8_t* t = &base.rgba[i * 4];
            level0.texels[i] = glm::vec4(t[0], t[1], t[2], t[3]) / 255.0f;
        }
    }
    levels_.push_back(std::move(level0));

    // Each level halves (rounding down, at least 1) and averages its parent with a box filter,
    // separably: rows first into `rows`, then columns.
    std::vector<glm::vec4> rows;
    while (levels_.back().width > 1 || levels_.back().height > 1) {
        const Level& src = levels_.back();
        Level dst;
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
        levels_.push_back(std::move(dst));
    }
}

glm::vec4 Texture::texel(int level, int x, int y) const {
    const Level& l = levels_[std::size_t(std::clamp(level, 0, levels() - 1))];
    return l.texels[std::size_t(wrapIndex(y, l.height)) * l.width + wrapIndex(x, l.width)];
}

glm::vec3 Texture::sampleNearest(glm::vec2 uv) const {
    const Level& l = levels_[0];
    int x = wrapIndex(floorToInt(sanitize(uv.x * float(l.width))), l.width);
    int y = wrapIndex(floorToInt(sanitize(uv.y * float(l.height))), l.height);
    return glm::vec3(l.texels[std::size_t(y) * l.width + x]);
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
    const glm::vec4* row0 = &l.texels[std::size_t(y0) * l.width];
    const glm::vec4* row1 = &l.texels[std::size_t(y1) * l.width];
    const glm::vec3 a = glm::vec3(row0[x0]), b = glm::vec3(row0[x1]);
    const glm::vec3 c = glm::vec3(row1[x0]), d = glm::vec3(row1[x1]);
    const glm::vec3 top = a + (b - a) * tx;
    const glm::vec3 bottom = c + (d - c) * tx;
    return top + (bottom - top) * ty;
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
