#pragma once
// A CPU image in memory (raylib's Image): RGBA8, row 0 is the first row of the file.
#include <texview/result.h>

#include <cstdint>
#include <string>
#include <vector>

namespace texview {

struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba;  // width * height * 4 bytes
    int channels = 4;                // the file's own: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA

    Image() = default;
    Image(int w, int h) : width(w), height(h), rgba(std::size_t(w) * h * 4, 0) {}
    std::uint8_t* texel(int x, int y) { return &rgba[(std::size_t(y) * width + x) * 4]; }
    const std::uint8_t* texel(int x, int y) const { return &rgba[(std::size_t(y) * width + x) * 4]; }
};

constexpr int kMaxImageSide = 16384;
constexpr std::size_t kMaxImageBytes = std::size_t(256) << 20;

// PNG, JPEG, BMP, TGA through stb_image. The header is checked (stbi_info) before decoding;
// errors name the file and the reason ("bricks.png: truncated or corrupt PNG data").
Result<Image> loadImage(const std::string& path);
// The same checks and decoding for a file already in memory (a model's embedded texture);
// `label` names it in messages.
Result<Image> decodeImage(const std::string& bytes, const std::string& label);
// A height field (SPEC §8): the first channel of an image as g in [0,1], row 0 first. A 16-bit PNG
// is read at full precision (g = value / 65535), anything else at 8 bits (value / 255).
struct HeightImage {
    int width = 0;
    int height = 0;
    int bits = 8;                    // 8 or 16: the precision the file held
    std::vector<float> g;            // width * height values
    float at(int x, int y) const { return g[std::size_t(y) * std::size_t(width) + std::size_t(x)]; }
};
// The same checks as loadImage (format, size, truncation), then the first channel only.
Result<HeightImage> loadHeightImage(const std::string& path);
Result<HeightImage> decodeHeightImage(const std::string& bytes, const std::string& label);
// A 16-bit grey PNG of g (clamped to [0,1], rounded to value / 65535), written atomically.
std::string writeHeightPng16(const std::string& path, const HeightImage& image);

// The clearly marked stand-in for an image that failed to load: magenta and black checks.
Image placeholderImage(int size = 64, int cell = 8);
// PNG through stb_image_write, written atomically. Returns "" or the reason.
std::string writePng(const std::string& path, const Image& image);
std::string writePng(const std::string& path, int width, int height, const std::uint8_t* rgba);

}  // namespace texview
