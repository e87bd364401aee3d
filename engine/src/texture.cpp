#include <texview/texture.h>

#include <texview/fileio.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>

namespace texview {

namespace {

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
// Texture: RGBA8 texels and the box-filtered mip chain

namespace {

inline std::uint32_t packTexel(const std::uint8_t* t) {
    return std::uint32_t(t[0]) | std::uint32_t(t[1]) << 8 | std::uint32_t(t[2]) << 16 | std::uint32_t(t[3]) << 24;
}

inline std::uint8_t roundToByte(float v) { return std::uint8_t(std::clamp(v + 0.5f, 0.0f, 255.0f)); }

inline std::uint32_t packRounded(glm::vec4 v) {
    return std::uint32_t(roundToByte(v.r)) | std::uint32_t(roundToByte(v.g)) << 8 |
           std::uint32_t(roundToByte(v.b)) << 16 | std::uint32_t(roundToByte(v.a)) << 24;
}

inline bool isPow2(int n) { return (n & (n - 1)) == 0; }

// Source texels for the box filter, in byte units: the RGBA8 base level or a float level.
inline glm::vec4 byteUnits(std::uint32_t t) {
    return glm::vec4(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u), float(t >> 24));
}
inline glm::vec4 byteUnits(const glm::vec4& t) { return t; }

// Shrinks a w x h level to the next one, separably: rows first into `rows`, then columns into `out`.
template <class Texel>
void boxFilter(const Texel* src, int w, int h, int dstW, int dstH, std::vector<glm::vec4>& rows,
               std::vector<glm::vec4>& out) {
    const std::vector<BoxTaps> tx = boxTaps(w, dstW), ty = boxTaps(h, dstH);
    rows.assign(std::size_t(dstW) * std::size_t(h), glm::vec4(0));
    for (int y = 0; y < h; ++y) {
        const Texel* in = src + std::size_t(y) * std::size_t(w);
        glm::vec4* row = &rows[std::size_t(y) * std::size_t(dstW)];
        for (int x = 0; x < dstW; ++x) {
            const BoxTaps& t = tx[std::size_t(x)];
            glm::vec4 sum(0);
            for (int k = 0; k < t.count; ++k) sum += byteUnits(in[t.first + k]) * t.weight[k];
            row[x] = sum;
        }
    }
    out.assign(std::size_t(dstW) * std::size_t(dstH), glm::vec4(0));
    for (int y = 0; y < dstH; ++y) {
        const BoxTaps& t = ty[std::size_t(y)];
        glm::vec4* o = &out[std::size_t(y) * std::size_t(dstW)];
        for (int k = 0; k < t.count; ++k) {
            const glm::vec4* in = &rows[std::size_t(t.first + k) * std::size_t(dstW)];
            const float wk = t.weight[k];
            for (int x = 0; x < dstW; ++x) o[x] += in[x] * wk;
        }
    }
}

}  // namespace

Texture::Texture(const Image& base) {
    Level level0;
    const bool valid = base.width > 0 && base.height > 0 &&
                       base.rgba.size() == std::size_t(base.width) * std::size_t(base.height) * 4;
    // The whole chain is at most 4/3 of the base level (+1 texel per level for odd sides).
    const std::size_t baseTexels = valid ? std::size_t(base.width) * std::size_t(base.height) : 1;
    texels_.reserve(baseTexels + baseTexels / 3 + 64);
    if (!valid) {
        // Internal misuse; stay safe with one magenta texel rather than reading out of bounds.
        level0.width = level0.height = 1;
        texels_.assign(1, 0xffff00ffu);
    } else {
        level0.width = base.width;
        level0.height = base.height;
        texels_.resize(baseTexels);
        for (std::size_t i = 0; i < baseTexels; ++i) texels_[i] = packTexel(&base.rgba[i * 4]);
    }
    levels_.push_back(std::move(level0));

    // Each level halves (rounding down, at least 1) and box-filters its parent. The chain runs
    // in float (byte units) so rounding to bytes happens once per level, never compounded.
    std::vector<glm::vec4> rows, parent, child;
    int w = levels_[0].width, h = levels_[0].height;
    while (w > 1 || h > 1) {
        const int dstW = std::max(1, w / 2), dstH = std::max(1, h / 2);
        if (levels() == 1) boxFilter(texels_.data(), w, h, dstW, dstH, rows, child);
        else boxFilter(parent.data(), w, h, dstW, dstH, rows, child);
        Level level;
        level.width = dstW;
        level.height = dstH;
        level.offset = texels_.size();
        for (const glm::vec4& c : child) texels_.push_back(packRounded(c));
        levels_.push_back(std::move(level));
        std::swap(parent, child);
        w = dstW, h = dstH;
    }
    // One texel past the chain: the SIMD sampler reads each texel together with its right-hand
    // neighbour in one 64-bit load, and the chain's last texel has none.
    texels_.push_back(0);
    for (Level& l : levels_) {
        l.widthF = float(l.width);
        l.heightF = float(l.height);
        l.pow2 = isPow2(l.width) && isPow2(l.height);
        tables_.width.push_back(l.width);
        tables_.height.push_back(l.height);
        tables_.offset.push_back(std::int32_t(l.offset));
        tables_.widthF.push_back(l.widthF);
        tables_.heightF.push_back(l.heightF);
        tables_.pow2 = tables_.pow2 && l.pow2;
    }
    lastLevelFootprint2_ = std::ldexp(1.0f, 2 * (levels() - 1));
}

glm::vec4 Texture::texel(int level, int x, int y) const {
    const Level& l = this->level(level);
    const int wx = detail::wrapIndex(x, l.width), wy = detail::wrapIndex(y, l.height);
    const std::uint32_t t = texels_[l.offset + std::size_t(wy) * std::size_t(l.width) + std::size_t(wx)];
    return glm::vec4(float(t & 255u), float((t >> 8) & 255u), float((t >> 16) & 255u), float(t >> 24)) / 255.0f;
}

// ---------------------------------------------------------------------------------------------
// TextureLibrary

std::string TextureLibrary::libraryDir() {
    const char* assets = std::getenv("TEXVIEW_ASSETS");
    if (assets && *assets) return std::string(assets) + "/textures";
    return std::string(TEXVIEW_ASSET_DIR) + "/textures";
}

namespace {
std::mutex embeddedMutex;
std::map<std::string, std::shared_ptr<const Image>>& embeddedImages() {
    static std::map<std::string, std::shared_ptr<const Image>> images;
    return images;
}
}  // namespace

void TextureLibrary::registerEmbedded(const std::string& name, std::shared_ptr<const Image> image) {
    std::lock_guard<std::mutex> lock(embeddedMutex);
    embeddedImages()[name] = std::move(image);
}

std::shared_ptr<const Image> TextureLibrary::embedded(const std::string& name) {
    std::lock_guard<std::mutex> lock(embeddedMutex);
    const auto it = embeddedImages().find(name);
    return it == embeddedImages().end() ? nullptr : it->second;
}

std::string TextureLibrary::resolve(const std::string& name, const std::string& sceneDir) {
    namespace fs = std::filesystem;
    if (name.empty()) return "";
    if (embedded(name)) return name;
    // Anything that is there (a folder, a link loop, a FIFO too) resolves, so that loadImage says
    // what it is instead of "not found"; only a name with nothing behind it falls through.
    auto isFile = [](const fs::path& p) {
        std::error_code ec;
        return fs::exists(fs::symlink_status(p, ec));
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
    // Resolving touches the file system; do it once per (folder, name) until clear().
    lookup_.assign(sceneDir).append(1, '\0').append(name);
    auto named = resolved_.find(lookup_);
    if (named == resolved_.end()) named = resolved_.emplace(lookup_, resolve(name, sceneDir)).first;
    const std::string& resolved = named->second;
    // Unresolved names get a key no real path can have, so they are reported once as well.
    if (resolved.empty()) key_.assign(1, '\0').append(lookup_);
    const std::string& key = resolved.empty() ? key_ : resolved;
    if (auto it = cache_.find(key); it != cache_.end()) return it->second ? *it->second : *placeholder_;

    std::unique_ptr<Texture> texture;
    if (resolved.empty()) {
        std::string where = std::filesystem::path(name).is_absolute()
                                ? std::string("no such file")
                                : "not found in " + (sceneDir.empty() ? std::string(".") : sceneDir) + "/ or " +
                                      libraryDir();
        messages_.push_back("texture " + oneLine(name) + ": " + oneLine(where));
    } else if (std::shared_ptr<const Image> inModel = embedded(resolved)) {
        texture = std::make_unique<Texture>(*inModel);
    } else if (Result<Image> image = loadImage(resolved); image) {
        texture = std::make_unique<Texture>(*image);
    } else {
        messages_.push_back("texture " + oneLine(name) + ": " + image.error());
    }
    const Texture* result = texture ? texture.get() : placeholder_.get();
    cache_.emplace(key, std::move(texture));
    return *result;
}

const Texture& TextureLibrary::placeholder() {
    if (!placeholder_) placeholder_ = std::make_unique<Texture>(placeholderImage());
    return *placeholder_;
}

std::vector<std::string> TextureLibrary::takeMessages() {
    std::vector<std::string> out;
    out.swap(messages_);
    return out;
}

void TextureLibrary::clear() {
    cache_.clear();
    resolved_.clear();
    messages_.clear();
}

}  // namespace texview
