// Texture side of SPEC §4: mip chain, filters, projections, image loading and the library,
// procedural solid textures, the bump field and the generated texture library.
#include "support.h"

#include <texview/image.h>
#include <texview/texgen.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>
#include <stb_image_write.h>
#include <stb_perlin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

using namespace texview;
using texview::test::outPath;
using texview::test::sourcePath;

namespace {

Image randomImage(int w, int h, unsigned seed) {
    Image image(w, h);
    std::mt19937 rng(seed);
    for (auto& b : image.rgba) b = std::uint8_t(rng() & 255);
    return image;
}

// An image whose texel (x, y) has red = x, green = y, blue = 7 (bytes), so a sample says which texel it took.
Image coordinateImage(int w, int h) {
    Image image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            std::uint8_t* t = image.texel(x, y);
            t[0] = std::uint8_t(x);
            t[1] = std::uint8_t(y);
            t[2] = 7;
            t[3] = 255;
        }
    return image;
}

glm::vec3 bytesOf(glm::vec3 c) { return c * 255.0f; }

float maxDiff(glm::vec3 a, glm::vec3 b) {
    glm::vec3 d = glm::abs(a - b);
    return std::max(d.x, std::max(d.y, d.z));
}

std::vector<char> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const void* data, std::size_t size) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), std::streamsize(size));
}

std::uint32_t crc32(const unsigned char* data, std::size_t size) {
    std::uint32_t crc = 0xffffffffu;
    for (std::size_t i = 0; i < size; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

// A PNG signature and an IHDR chunk claiming w x h RGBA, then IEND: no pixel data at all.
std::vector<unsigned char> pngHeaderOnly(std::uint32_t w, std::uint32_t h) {
    std::vector<unsigned char> png = {137, 80, 78, 71, 13, 10, 26, 10};
    auto be32 = [&](std::uint32_t v) {
        for (int s = 24; s >= 0; s -= 8) png.push_back((unsigned char)(v >> s));
    };
    auto chunk = [&](const char* type, const std::vector<unsigned char>& data) {
        be32(std::uint32_t(data.size()));
        std::size_t start = png.size();
        png.insert(png.end(), type, type + 4);
        png.insert(png.end(), data.begin(), data.end());
        be32(crc32(&png[start], png.size() - start));
    };
    std::vector<unsigned char> ihdr;
    for (std::uint32_t v : {w, h})
        for (int s = 24; s >= 0; s -= 8) ihdr.push_back((unsigned char)(v >> s));
    ihdr.insert(ihdr.end(), {8, 6, 0, 0, 0});  // 8 bits, RGBA, deflate, no filter, no interlace
    chunk("IHDR", ihdr);
    chunk("IEND", {});
    return png;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string outDir() { return std::filesystem::path(outPath("texture_probe")).parent_path().string(); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Mip chain

// Levels are stored as bytes: a texel is right when it is within half a byte of the exact mean.
constexpr double kHalfByte = 0.5 / 255.0;

TEST_CASE("mip levels halve down to 1x1 and each texel is the rounded mean of the base texels it covers", "[texture][mip]") {
    const Image image = randomImage(64, 16, 1);
    const Texture tex(image);
    REQUIRE(tex.levels() == 7);  // 64x16, 32x8, 16x4, 8x2, 4x1, 2x1, 1x1
    const int expected[7][2] = {{64, 16}, {32, 8}, {16, 4}, {8, 2}, {4, 1}, {2, 1}, {1, 1}};
    for (int l = 0; l < tex.levels(); ++l) {
        CHECK(tex.width(l) == expected[l][0]);
        CHECK(tex.height(l) == expected[l][1]);
    }
    for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 64; ++x) {
            const std::uint8_t* t = image.texel(x, y);
            REQUIRE(tex.texel(0, x, y) == glm::vec4(t[0], t[1], t[2], t[3]) / 255.0f);
        }
    // Level l texel (x, y) covers a whole block of base texels. Rounding each level from the
    // previous rounded one would drift by more than half a byte; the chain must not.
    double worst = 0;
    int rounded = 0;
    for (int l = 1; l < tex.levels(); ++l) {
        const int bw = 64 / tex.width(l), bh = 16 / tex.height(l);
        for (int y = 0; y < tex.height(l); ++y)
            for (int x = 0; x < tex.width(l); ++x) {
                glm::dvec4 mean(0);
                for (int j = 0; j < bh; ++j)
                    for (int i = 0; i < bw; ++i) {
                        const std::uint8_t* t = image.texel(x * bw + i, y * bh + j);
                        mean += glm::dvec4(t[0], t[1], t[2], t[3]);
                    }
                mean /= 255.0 * bw * bh;
                const glm::dvec4 d = glm::abs(glm::dvec4(tex.texel(l, x, y)) - mean);
                worst = std::max({worst, d.x, d.y, d.z, d.w});
                rounded += std::max({d.x, d.y, d.z, d.w}) > 1e-6;
            }
    }
    CHECK(worst <= kHalfByte + 1e-6);
    CHECK(rounded > 100);  // random means are rarely whole bytes, so the bound above is the one that bites
}

TEST_CASE("odd-sized mip levels are area-weighted averages that keep the mean", "[texture][mip]") {
    const Image image = randomImage(37, 5, 2);
    const Texture tex(image);
    REQUIRE(tex.levels() == 6);  // 37x5, 18x2, 9x1, 4x1, 2x1, 1x1
    CHECK(tex.width(1) == 18);
    CHECK(tex.height(1) == 2);
    CHECK(tex.width(2) == 9);
    CHECK(tex.height(2) == 1);
    CHECK(tex.width(5) == 1);

    // Level 1 texel (i, j) covers source columns [i*37/18, (i+1)*37/18) and rows [j*2.5, (j+1)*2.5).
    const double sx = 37.0 / 18.0, sy = 2.5;
    double worst = 0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 18; ++i) {
            glm::dvec4 expect(0);
            for (int y = 0; y < 5; ++y)
                for (int x = 0; x < 37; ++x) {
                    const double wx = std::max(0.0, std::min((i + 1) * sx, x + 1.0) - std::max(i * sx, double(x)));
                    const double wy = std::max(0.0, std::min((j + 1) * sy, y + 1.0) - std::max(j * sy, double(y)));
                    expect += glm::dvec4(tex.texel(0, x, y)) * (wx * wy / (sx * sy));
                }
            const glm::dvec4 d = glm::abs(glm::dvec4(tex.texel(1, i, j)) - expect);
            worst = std::max({worst, d.x, d.y, d.z, d.w});
        }
    CHECK(worst <= kHalfByte + 1e-6);

    auto mean = [&](int l) {
        glm::dvec4 sum(0);
        for (int y = 0; y < tex.height(l); ++y)
            for (int x = 0; x < tex.width(l); ++x) sum += glm::dvec4(tex.texel(l, x, y));
        return sum / double(tex.width(l) * tex.height(l));
    };
    const glm::dvec4 m0 = mean(0);
    for (int l = 1; l < tex.levels(); ++l) {
        glm::dvec4 d = glm::abs(mean(l) - m0);
        CHECK(std::max({d.x, d.y, d.z, d.w}) <= kHalfByte + 1e-6);
    }
}

// ---------------------------------------------------------------------------------------------
// Filters (SPEC §4: texel (u,v) at column u*W, row v*H; repeat addressing)

TEST_CASE("nearest takes the texel containing the sample point and repeats outside the unit square", "[texture][filter]") {
    const Texture tex(coordinateImage(8, 4));
    auto at = [&](float u, float v) { return glm::ivec3(glm::round(bytesOf(tex.sampleNearest({u, v})))); };
    CHECK(at(0.01f, 0.01f) == glm::ivec3(0, 0, 7));
    CHECK(at(0.3f, 0.6f) == glm::ivec3(2, 2, 7));     // 2.4, 2.4
    CHECK(at(0.999f, 0.999f) == glm::ivec3(7, 3, 7));
    CHECK(at(0.125f, 0.25f) == glm::ivec3(1, 1, 7));  // exactly on a texel's left/top edge
    CHECK(at(-0.05f, 0.1f) == glm::ivec3(7, 0, 7));   // u*W = -0.4 -> column -1 -> 7
    CHECK(at(-1.3f, -0.1f) == glm::ivec3(5, 3, 7));   // -10.4 -> -11 -> 5; -0.4 -> -1 -> 3
    CHECK(at(1.3f, 2.6f) == glm::ivec3(2, 2, 7));     // 10.4 -> 2; 10.4 -> 2
    CHECK(at(-3.0f, 5.0f) == glm::ivec3(0, 0, 7));
}

TEST_CASE("bilinear blends the four nearest texel centres", "[texture][filter]") {
    const Texture tex(coordinateImage(8, 4));
    auto at = [&](float u, float v) { return bytesOf(tex.sampleBilinear({u, v})); };
    // At a texel centre: that texel exactly.
    CHECK(maxDiff(at(2.5f / 8, 1.5f / 4), {2, 1, 7}) < 1e-4f);
    // A quarter of the way from centre (2,1) to (3,2).
    CHECK(maxDiff(at(2.75f / 8, 1.75f / 4), {2.25f, 1.25f, 7}) < 1e-4f);
    // Between the last and first columns: u = 0 lies halfway between centres 7 and 0.
    CHECK(maxDiff(at(0.0f, 0.5f / 4), {3.5f, 0, 7}) < 1e-4f);
    // Same point one period away, and negative.
    CHECK(maxDiff(at(-2.0f + 2.75f / 8, 3.0f + 1.75f / 4), {2.25f, 1.25f, 7}) < 1e-4f);
    CHECK(maxDiff(at(-0.25f / 8, 0.5f / 4), {7.0f * 0.75f, 0, 7}) < 1e-4f);  // 0.25 past centre 7 toward 0
    // Rows wrap too: v = 0 blends rows 3 and 0.
    CHECK(maxDiff(at(0.5f / 8, 0.0f), {0, 1.5f, 7}) < 1e-4f);
    // A coarser level uses its own texel centres: level 1 is 4x2.
    const glm::vec3 level1 = tex.sampleBilinear({0.5f / 4, 0.5f / 2}, 1);
    CHECK(maxDiff(level1, glm::vec3(tex.texel(1, 0, 0))) < 1e-6f);
}

TEST_CASE("lod is log2 of the longer footprint in texels", "[texture][filter]") {
    const Texture tex(randomImage(256, 128, 3));
    CHECK(tex.lod({1.0f / 256, 0}, {0, 1.0f / 128}) == Approx(0.0f).margin(1e-5));
    CHECK(tex.lod({4.0f / 256, 0}, {0, 1.0f / 128}) == Approx(2.0f).margin(1e-5));
    CHECK(tex.lod({0, 0}, {0, 8.0f / 128}) == Approx(3.0f).margin(1e-5));
    CHECK(tex.lod({3.0f / 256, 4.0f / 128}, {0, 0}) == Approx(std::log2(5.0f)).margin(1e-5));
    CHECK(tex.lod({0.25f / 256, 0}, {0, 0.25f / 128}) == Approx(-2.0f).margin(1e-5));
    CHECK(std::isfinite(tex.lod({0, 0}, {0, 0})));
    // Exact at powers of two and within 2e-6 of log2 over the whole minified range.
    for (int k = -8; k <= 14; ++k) CHECK(tex.lod({std::ldexp(1.0f, k) / 256, 0}, {0, 0}) == float(k));
    std::mt19937 rng(31);
    std::uniform_real_distribution<float> exponent(-10.0f, 20.0f);
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
        const float f = std::exp2(exponent(rng));
        worst = std::max(worst, std::abs(double(tex.lod({f / 256, 0}, {0, 0})) - std::log2(double(f))));
    }
    CHECK(worst < 2e-6);
    CHECK(std::isinf(tex.lod({INFINITY, 0}, {0, 0})));
    CHECK(std::isnan(tex.lod({NAN, 0}, {0, 0})));
}

TEST_CASE("trilinear equals bilinear when magnified and blends levels when minified", "[texture][filter]") {
    const Texture tex(randomImage(64, 64, 4));
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> uv(-2.0f, 3.0f);
    for (int i = 0; i < 200; ++i) {
        const glm::vec2 p(uv(rng), uv(rng));
        REQUIRE(tex.sampleTrilinear(p, {0.3f / 64, 0}, {0, 0.5f / 64}) == tex.sampleBilinear(p, 0));
        REQUIRE(tex.sampleTrilinear(p, {1.0f / 64, 0}, {0, 1.0f / 64}) == tex.sampleBilinear(p, 0));
        REQUIRE(tex.sample(Filter::Bilinear, p, {9, 9}, {9, 9}, 16) == tex.sampleBilinear(p, 0));
        REQUIRE(tex.sample(Filter::Nearest, p, {9, 9}, {9, 9}, 16) == tex.sampleNearest(p));
    }
    // lod 2.25: a quarter of the way from level 2 to level 3.
    const glm::vec2 p(0.37f, 0.61f);
    const glm::vec3 expect = glm::mix(tex.sampleBilinear(p, 2), tex.sampleBilinear(p, 3), 0.25f);
    const float footprint = std::exp2(2.25f) / 64;
    CHECK(maxDiff(tex.sampleTrilinear(p, {footprint, 0}, {0, footprint}), expect) < 1e-5f);
    // Beyond the last level: the 1x1 level, the image mean.
    CHECK(maxDiff(tex.sampleTrilinear(p, {100, 0}, {0, 0}), glm::vec3(tex.texel(tex.levels() - 1, 0, 0))) < 1e-6f);
    CHECK(tex.sampleTrilinear(p, {INFINITY, 0}, {0, 0}) == tex.sampleBilinear(p, tex.levels() - 1));
    CHECK(tex.sampleTrilinear(p, {NAN, 0}, {0, 0}) == tex.sampleBilinear(p, 0));
    // Every lod in between, including whole levels and the ends of the chain: the two levels
    // floor(lod) and floor(lod) + 1 of lod(), blended by its fraction.
    double worst = 0;
    for (int i = 0; i < 4000; ++i) {
        const glm::vec2 q(uv(rng), uv(rng));
        const float lod = i < 7 ? float(i) : std::uniform_real_distribution<float>(0.0f, 6.0f)(rng);
        const glm::vec2 dx = glm::vec2(std::exp2(lod) / 64, 0), dy(0, 0.5f / 64);
        const float l = tex.lod(dx, dy);
        const int l0 = std::min(int(l), tex.levels() - 1);
        const glm::vec3 want = l0 == tex.levels() - 1
                                   ? tex.sampleBilinear(q, l0)
                                   : glm::mix(tex.sampleBilinear(q, l0), tex.sampleBilinear(q, l0 + 1), l - float(l0));
        worst = std::max(worst, double(maxDiff(tex.sampleTrilinear(q, dx, dy), want)));
    }
    CHECK(worst < 1e-5);
}

TEST_CASE("a minified checker converges to its mean under trilinear and aliases under nearest", "[texture][filter]") {
    // The SPEC §7 checker: 512x512, 32-pixel cells, white and (64,128,192).
    Image image(512, 512);
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x) {
            const bool white = ((x / 32) + (y / 32)) % 2 == 0;
            std::uint8_t* t = image.texel(x, y);
            t[0] = white ? 255 : 64, t[1] = white ? 255 : 128, t[2] = white ? 255 : 192, t[3] = 255;
        }
    const Texture tex(image);
    const glm::vec3 mean = (glm::vec3(255, 255, 255) + glm::vec3(64, 128, 192)) / (2.0f * 255.0f);
    std::mt19937 rng(6);
    std::uniform_real_distribution<float> uv(0.0f, 1.0f);
    // A footprint of 80 texels (lod 6.3): wider than two cells.
    const glm::vec2 dx(80.0f / 512, 0), dy(0, 80.0f / 512);
    const int n = 2000;
    std::vector<glm::vec3> tri(n), nearest(n);
    for (int i = 0; i < n; ++i) {
        const glm::vec2 p(uv(rng), uv(rng));
        tri[std::size_t(i)] = tex.sampleTrilinear(p, dx, dy);
        nearest[std::size_t(i)] = tex.sampleNearest(p);
    }
    auto variance = [&](const std::vector<glm::vec3>& samples) {
        glm::dvec3 m(0);
        for (glm::vec3 s : samples) m += glm::dvec3(s);
        m /= double(n);
        double v = 0;
        for (glm::vec3 s : samples) v += glm::dot(glm::dvec3(s) - m, glm::dvec3(s) - m) / 3.0;
        return v / n;
    };
    double worstTri = 0;
    for (glm::vec3 t : tri) worstTri = std::max(worstTri, double(maxDiff(t, mean)));
    // Levels 6 and up average whole pairs of cells: the mean, rounded to bytes (159.5 -> 160).
    CHECK(worstTri <= kHalfByte + 1e-6);
    CHECK(variance(tri) < 1e-9);
    CHECK(variance(nearest) > 0.05);  // half the samples white, half blue: variance ~0.072
}

// Random footprints: lengths from a tenth of a texel to the whole image, any direction, any
// skew (a grazing plane's derivatives are far from perpendicular off the image's centre).
struct Footprint {
    glm::vec2 dx, dy;
};
Footprint randomFootprint(std::mt19937& rng, float texels) {
    std::uniform_real_distribution<float> angle(0.0f, 6.2831853f), scale(-3.3f, 9.0f);
    const float a = angle(rng), skew = angle(rng);
    const float la = std::exp2(scale(rng)), lb = std::exp2(scale(rng));
    return {glm::vec2(std::cos(a), std::sin(a)) * la / texels, glm::vec2(std::cos(a + skew), std::sin(a + skew)) * lb / texels};
}

TEST_CASE("anisotropic with one probe, or a round footprint, is trilinear bit for bit", "[texture][filter][anisotropic]") {
    const Texture tex(randomImage(64, 64, 8));
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> uv(-2.0f, 3.0f);
    int probed = 0;
    for (int i = 0; i < 4000; ++i) {
        const glm::vec2 p(uv(rng), uv(rng));
        const Footprint f = randomFootprint(rng, 64);
        REQUIRE(tex.anisotropicProbes(f.dx, f.dy, 1).count == 1);
        REQUIRE(tex.sampleAnisotropic(p, f.dx, f.dy, 1) == tex.sampleTrilinear(p, f.dx, f.dy));
        REQUIRE(tex.sample(Filter::Anisotropic, p, f.dx, f.dy, 1) == tex.sampleTrilinear(p, f.dx, f.dy));
        probed += tex.anisotropicProbes(f.dx, f.dy, 16).count > 1;
        // A round footprint: perpendicular derivatives of one length, axis-aligned.
        const float len = glm::length(f.dx);
        for (const Footprint& round : {Footprint{{len, 0}, {0, len}}, Footprint{{0, -len}, {len, 0}}}) {
            REQUIRE(tex.anisotropicProbes(round.dx, round.dy, 16).count == 1);
            REQUIRE(tex.sampleAnisotropic(p, round.dx, round.dy, 16) == tex.sampleTrilinear(p, round.dx, round.dy));
        }
        // Rotated, the float rounding of a round footprint stays within 1/1024 of round: trilinear.
        const glm::vec2 e = f.dx / len;
        const glm::vec2 rx = e * len, ry = glm::vec2(-e.y, e.x) * len;
        REQUIRE(tex.anisotropicProbes(rx, ry, 16).count == 1);
        REQUIRE(tex.sampleAnisotropic(p, rx, ry, 16) == tex.sampleTrilinear(p, rx, ry));
    }
    REQUIRE(probed > 1000);  // the footprints above did ask for probes
}

TEST_CASE("anisotropic probes: ceil(major/minor), clamped at max_anisotropy, spanning the major axis",
          "[texture][filter][anisotropic]") {
    const Texture tex(randomImage(256, 256, 10));
    const float t = 1.0f / 256;
    // 24 x 4 texels, along u: 6 probes of 4 texels, centres 4 texels apart, tiling the 24.
    Texture::AnisotropicProbes pr = tex.anisotropicProbes({24 * t, 0}, {0, 4 * t}, 16);
    REQUIRE(pr.count == 6);
    CHECK(pr.footprint2 == Approx(16));
    CHECK(pr.step.x / t == Approx(4));
    CHECK(std::fabs(pr.step.y) < 1e-6f);
    // 25 x 4 rounds up to 7 probes, each 25/7 texels wide and apart.
    pr = tex.anisotropicProbes({0, 4 * t}, {25 * t, 0}, 16);
    REQUIRE(pr.count == 7);
    CHECK(pr.footprint2 == Approx((25.0f / 7) * (25.0f / 7)));
    CHECK(std::fabs(pr.step.x) / t == Approx(25.0f / 7));
    // Just past round: two probes of half the length (GL's rule); within 1/1024 of round: one.
    REQUIRE(tex.anisotropicProbes({10.1f * t, 0}, {0, 10 * t}, 16).count == 2);
    REQUIRE(tex.anisotropicProbes({10.001f * t, 0}, {0, 10 * t}, 16).count == 1);
    // 100 x 1 along the diagonal: 100 probes asked for, max_anisotropy taken, each wider.
    const glm::vec2 diag = glm::vec2(1, 1) / std::sqrt(2.0f);
    for (int most : {2, 4, 16, 64}) {
        pr = tex.anisotropicProbes(diag * 100.0f * t, glm::vec2(-diag.y, diag.x) * t, most);
        INFO("max_anisotropy " << most);
        REQUIRE(pr.count == most);
        CHECK(pr.footprint2 == Approx((100.0f / most) * (100.0f / most)));
        CHECK(glm::length(pr.step) / t == Approx(100.0f / most));
        CHECK(std::fabs(glm::dot(glm::normalize(pr.step), diag)) == Approx(1));
    }
    // Skewed: derivatives (10, 0) and (10, 1) span a sliver along (20, 1), singular values 14.2 and 0.70.
    pr = tex.anisotropicProbes({10 * t, 0}, {10 * t, 1 * t}, 64);
    REQUIRE(pr.count == 15);  // the minor axis counts as a texel: ceil(14.15 / 1)
    // Along the direction e that maximises |a.e|^2 + |b.e|^2, which is major^2 = 100.5 + sqrt(10000.25).
    const glm::vec2 e = glm::normalize(pr.step);
    CHECK(std::pow(10 * e.x, 2) + std::pow(10 * e.x + e.y, 2) == Approx(100.5 + std::sqrt(10000.25)).epsilon(1e-5));
    // Magnified (the whole footprint within a texel), degenerate and non-finite: one lookup.
    REQUIRE(tex.anisotropicProbes({0.9f * t, 0}, {0, 0.1f * t}, 16).count == 1);
    REQUIRE(tex.anisotropicProbes({0, 0}, {0, 0}, 16).count == 1);
    REQUIRE(tex.anisotropicProbes({NAN, 0}, {0, 1}, 16).count == 1);
    REQUIRE(tex.anisotropicProbes({INFINITY, 0}, {0, 1}, 16).count == 1);
    REQUIRE(tex.anisotropicProbes({30 * t, 0}, {30 * t, 0}, 16).count == 16);  // a line: minor 0, counted as 1 texel
}

TEST_CASE("anisotropic keeps the detail across a long footprint that trilinear blurs away", "[texture][filter][anisotropic]") {
    // Rows alternate in bands of 8 texels; the footprint runs 32 texels along them and 1 across.
    // Its box average is the band's colour: trilinear at level 5 gives the mean, the probes
    // (16 of 2 texels, at level 1) keep the bands.
    Image image(256, 256);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x) {
            std::uint8_t* t = image.texel(x, y);
            t[0] = t[1] = t[2] = (y / 8) % 2 ? 255 : 0, t[3] = 255;
        }
    const Texture tex(image);
    const glm::vec2 dx(32.0f / 256, 0), dy(0, 1.0f / 256);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> uv(0.0f, 1.0f);
    double errAniso = 0, errTri = 0;
    for (int i = 0; i < 500; ++i) {
        const float u = uv(rng), band = float(int(uv(rng) * 32));
        const float v = (band * 8 + 4) / 256;  // the middle of a band
        const float want = int(band) % 2 ? 1.0f : 0.0f;
        errAniso = std::max(errAniso, double(std::fabs(tex.sampleAnisotropic({u, v}, dx, dy, 16).r - want)));
        errTri = std::max(errTri, double(std::fabs(tex.sampleTrilinear({u, v}, dx, dy).r - want)));
    }
    CHECK(errAniso < 0.05);  // level 1 of 8-texel bands: exact in the middle of a band
    CHECK(errTri > 0.4);     // level 5 blends 32 rows: the mean
}

// ---------------------------------------------------------------------------------------------
// Projections (SPEC §4 table)

TEST_CASE("projections map object-space points to the SPEC uv", "[texture][projection]") {
    auto near = [](glm::vec2 a, glm::vec2 b) { return std::abs(a.x - b.x) < 1e-6f && std::abs(a.y - b.y) < 1e-6f; };
    const glm::vec2 meshUv(0.3f, 0.7f);
    CHECK(projectTexcoord(Projection::Uv, {5, 6, 7}, meshUv) == meshUv);

    CHECK(near(projectTexcoord(Projection::Planar, {1, -1, 0.3f}, {}), {1.0f, 0.0f}));
    CHECK(near(projectTexcoord(Projection::Planar, {0, 0.5f, -9}, {}), {0.5f, 0.75f}));
    CHECK(near(projectTexcoord(Projection::Planar, {-3, 2, 0}, {}), {-1.0f, 1.5f}));  // repeat happens later

    CHECK(near(projectTexcoord(Projection::Cylindrical, {1, 0, 0.5f}, {}), {0.5f, 0.75f}));
    CHECK(near(projectTexcoord(Projection::Cylindrical, {0, 2, -1}, {}), {0.75f, 0.0f}));
    CHECK(near(projectTexcoord(Projection::Cylindrical, {0, -1, 1}, {}), {0.25f, 1.0f}));
    const glm::vec2 back = projectTexcoord(Projection::Cylindrical, {-1, 0, 0}, {});
    CHECK((std::abs(back.x) < 1e-6f || std::abs(back.x - 1) < 1e-6f));

    CHECK(near(projectTexcoord(Projection::Spherical, {1, 0, 0}, {}), {0.5f, 0.5f}));
    CHECK(projectTexcoord(Projection::Spherical, {0, 0, 1}, {}).y == Approx(0.0f).margin(1e-6));
    CHECK(projectTexcoord(Projection::Spherical, {0, 0, -3}, {}).y == Approx(1.0f).margin(1e-6));
    CHECK(near(projectTexcoord(Projection::Spherical, {0, 2, 0}, {}), {0.75f, 0.5f}));
    const float s = std::sqrt(0.5f);
    CHECK(near(projectTexcoord(Projection::Spherical, {0, -s, s}, {}), {0.25f, 0.25f}));
    const glm::vec2 sb = projectTexcoord(Projection::Spherical, {-1, 0, 0}, {});
    CHECK((std::abs(sb.x) < 1e-6f || std::abs(sb.x - 1) < 1e-6f));
    CHECK(sb.y == Approx(0.5f).margin(1e-6));
    // The centre and the axis have no longitude; the result is still a number.
    for (glm::vec3 p : {glm::vec3(0), glm::vec3(0, 0, 2), glm::vec3(0, 0, -1e-30f)}) {
        const glm::vec2 c = projectTexcoord(Projection::Spherical, p, {});
        CHECK(std::isfinite(c.x));
        CHECK(std::isfinite(c.y));
        const glm::vec2 cy = projectTexcoord(Projection::Cylindrical, p, {});
        CHECK(std::isfinite(cy.x));
    }

    TextureDesc desc;
    desc.scale = {2, 3};
    desc.offset = {0.25f, -0.5f};
    CHECK(near(applyScaleOffset(desc, {0.5f, 0.5f}), {1.25f, 1.0f}));
}

TEST_CASE("projected points land on the texels SPEC names", "[texture][projection]") {
    const Texture tex(coordinateImage(16, 8));
    auto texelAt = [&](Projection proj, glm::vec3 p) {
        return glm::ivec2(glm::round(glm::vec2(bytesOf(tex.sampleNearest(projectTexcoord(proj, p, {}))))));
    };
    // Spherical: just past (0,1,0), u 0.75 and v 0.5 -> column 12, row 4.
    CHECK(texelAt(Projection::Spherical, {-0.01f, 1, -0.05f}) == glm::ivec2(12, 4));
    // Slightly below the equator, facing +x: column 8, row 4.
    CHECK(texelAt(Projection::Spherical, {1, 0, -0.05f}) == glm::ivec2(8, 4));
    // Near the north pole: row 0.
    CHECK(texelAt(Projection::Spherical, {0.01f, 0.01f, 1}).y == 0);
    // Cylindrical: (0,-1,z) is u 0.25 -> column 4 just after; z = 0.6 -> v 0.8 -> row 6.
    CHECK(texelAt(Projection::Cylindrical, {0.01f, -1, 0.6f}) == glm::ivec2(4, 6));
    // Planar: (-0.9, 0.9) -> u 0.05 (column 0), v 0.95 (row 7).
    CHECK(texelAt(Projection::Planar, {-0.9f, 0.9f, 0}) == glm::ivec2(0, 7));
}

// ---------------------------------------------------------------------------------------------
// Image loading and the library

TEST_CASE("images round-trip through writePng and loadImage", "[texture][image]") {
    const Image image = randomImage(13, 7, 7);
    const std::string path = outPath("texture_roundtrip.png");
    REQUIRE(writePng(path, image) == "");
    Result<Image> back = loadImage(path);
    REQUIRE(back.ok());
    CHECK(back->width == 13);
    CHECK(back->height == 7);
    CHECK(back->rgba == image.rgba);
    CHECK(writePng(outPath("texture_bad.png"), Image()) != "");
}

TEST_CASE("placeholder is magenta and black checks", "[texture][image]") {
    const Image p = placeholderImage(64, 8);
    REQUIRE(p.width == 64);
    const std::uint8_t* a = p.texel(0, 0);
    const std::uint8_t* b = p.texel(8, 0);
    const std::uint8_t* c = p.texel(8, 8);
    CHECK((a[0] == 255 && a[1] == 0 && a[2] == 255 && a[3] == 255));
    CHECK((b[0] == 0 && b[1] == 0 && b[2] == 0 && b[3] == 255));
    CHECK((c[0] == 255 && c[2] == 255));
}

TEST_CASE("bad image files give an error naming the file and the reason", "[texture][image]") {
    const std::string missing = outPath("texture_missing.png");
    std::filesystem::remove(missing);
    Result<Image> r = loadImage(missing);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == missing + ": no such file");

    const std::string empty = outPath("texture_empty.png");
    writeBytes(empty, "", 0);
    r = loadImage(empty);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == empty + ": empty file");

    const std::vector<char> png = readBytes(sourcePath("assets/textures/checker.png"));
    REQUIRE(png.size() > 1000);
    const std::string truncated = outPath("texture_truncated.png");
    writeBytes(truncated, png.data(), png.size() / 2);
    r = loadImage(truncated);
    REQUIRE_FALSE(r.ok());
    CHECK(contains(r.error(), truncated + ": corrupt or truncated image ("));

    const std::string garbage = outPath("texture_garbage.png");
    writeBytes(garbage, "this is not an image at all", 27);
    r = loadImage(garbage);
    REQUIRE_FALSE(r.ok());
    CHECK(contains(r.error(), garbage + ": corrupt or truncated image ("));

    const std::vector<unsigned char> huge = pngHeaderOnly(100000, 100000);
    const std::string hugePath = outPath("texture_huge.png");
    writeBytes(hugePath, huge.data(), huge.size());
    r = loadImage(hugePath);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == hugePath + ": 100000x100000 is over the 16384-pixel limit");

    // Within the side limit but 1 GiB decoded.
    const std::vector<unsigned char> big = pngHeaderOnly(16384, 16384);
    const std::string bigPath = outPath("texture_big.png");
    writeBytes(bigPath, big.data(), big.size());
    r = loadImage(bigPath);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == bigPath + ": 16384x16384 decodes to 1024 MiB, over the 256 MiB limit");

    r = loadImage(outDir());
    REQUIRE_FALSE(r.ok());
    CHECK(contains(r.error(), outDir()));

    // Formats stb_image reads but a scene may not use are named and refused before decoding:
    // a valid GIF, and a 22-byte one whose header claims an 8448x1028 canvas.
    const std::string gif = sourcePath("tests/fuzz/corpus/image/small.gif");
    r = loadImage(gif);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == gif + ": GIF images are not supported (use PNG, JPEG, BMP or TGA)");
    const unsigned char claims[22] = {'G', 'I', 'F', '8', '9', 'a', 0x00, 0x21, 0x04, 0x04, 0x80};
    const std::string bigGif = outPath("texture_claims_8448x1028.gif");
    writeBytes(bigGif, claims, sizeof claims);
    r = loadImage(bigGif);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == bigGif + ": GIF images are not supported (use PNG, JPEG, BMP or TGA)");
    const std::string ppm = outPath("texture.ppm");
    writeBytes(ppm, "P6\n1 1\n255\n\xff\x00\x00", 14);
    r = loadImage(ppm);
    REQUIRE_FALSE(r.ok());
    CHECK(r.error() == ppm + ": PPM images are not supported (use PNG, JPEG, BMP or TGA)");
}

TEST_CASE("the side limit holds for each side on its own", "[texture][image]") {
    // A tall or a wide claim decodes to few bytes, so only the side check can refuse it.
    for (const auto& [w, h] : {std::pair<int, int>{10, 100000}, {100000, 10}, {16385, 1}, {1, 16385}}) {
        const std::vector<unsigned char> header = pngHeaderOnly(w, h);
        const std::string path = outPath("texture_side_" + std::to_string(w) + "x" + std::to_string(h) + ".png");
        writeBytes(path, header.data(), header.size());
        const Result<Image> r = loadImage(path);
        REQUIRE_FALSE(r.ok());
        CHECK(r.error() == path + ": " + std::to_string(w) + "x" + std::to_string(h) + " is over the 16384-pixel limit");
    }
}

TEST_CASE("JPEG BMP and TGA load and their truncated files are errors", "[texture][image]") {
    const Image image = randomImage(61, 43, 13);
    struct Format {
        const char* name;
        int (*write)(const char*, int, int, int, const void*);
    } formats[] = {
        {"bmp", [](const char* f, int w, int h, int c, const void* d) { return stbi_write_bmp(f, w, h, c, d); }},
        {"tga", [](const char* f, int w, int h, int c, const void* d) { return stbi_write_tga(f, w, h, c, d); }},
        {"jpg", [](const char* f, int w, int h, int c, const void* d) { return stbi_write_jpg(f, w, h, c, d, 95); }},
    };
    for (const Format& f : formats) {
        INFO(f.name);
        const std::string whole = outPath(std::string("texture_whole.") + f.name);
        REQUIRE(f.write(whole.c_str(), image.width, image.height, 4, image.rgba.data()) != 0);
        Result<Image> r = loadImage(whole);
        REQUIRE(r.ok());
        CHECK(r->width == 61);
        CHECK(r->height == 43);
        if (std::string(f.name) != "jpg") CHECK(r->rgba == image.rgba);  // lossless formats

        const std::vector<char> bytes = readBytes(whole);
        for (std::size_t keep : {bytes.size() / 2, bytes.size() - 1}) {
            if (std::string(f.name) == "jpg" && keep == bytes.size() - 1) continue;  // only the end marker lost
            const std::string cut = outPath(std::string("texture_cut.") + f.name);
            writeBytes(cut, bytes.data(), keep);
            r = loadImage(cut);
            REQUIRE_FALSE(r.ok());
            CHECK(contains(r.error(), cut + ": corrupt or truncated image ("));
        }
    }
}

TEST_CASE("the library resolves the scene folder first and then assets/textures", "[texture][library]") {
    CHECK(TextureLibrary::libraryDir().size() > 9);
    CHECK(TextureLibrary::libraryDir().substr(TextureLibrary::libraryDir().size() - 9) == "/textures");
    CHECK(TextureLibrary::resolve("checker.png", "/nonexistent-folder") ==
          TextureLibrary::libraryDir() + "/checker.png");
    CHECK(TextureLibrary::resolve("no-such-texture.png", outDir()) == "");
    CHECK(TextureLibrary::resolve("", outDir()) == "");

    // A file in the scene folder wins over the library's file of the same name.
    const std::string local = outPath("checker.png");
    REQUIRE(writePng(local, coordinateImage(4, 4)) == "");
    CHECK(TextureLibrary::resolve("checker.png", outDir()) == outDir() + "/checker.png");
    CHECK(TextureLibrary::resolve(local, "/elsewhere") == local);  // absolute paths as they are

    TextureLibrary lib;
    const Texture& fromLibrary = lib.get("checker.png", "/nonexistent-folder");
    REQUIRE(fromLibrary.width() == 512);
    CHECK(maxDiff(glm::vec3(fromLibrary.texel(0, 0, 0)), glm::vec3(1)) == 0.0f);
    CHECK(maxDiff(bytesOf(glm::vec3(fromLibrary.texel(0, 32, 0))), {64, 128, 192}) < 1e-3f);
    CHECK(&lib.get("checker.png", "/nonexistent-folder") == &fromLibrary);  // cached
    const Texture& fromScene = lib.get("checker.png", outDir());
    CHECK(fromScene.width() == 4);
    CHECK(lib.takeMessages().empty());

    const char* saved = std::getenv("TEXVIEW_ASSETS");
    const std::string savedValue = saved ? saved : "";
    setenv("TEXVIEW_ASSETS", "/some/where", 1);
    CHECK(TextureLibrary::libraryDir() == "/some/where/textures");
    if (saved) setenv("TEXVIEW_ASSETS", savedValue.c_str(), 1);
    else unsetenv("TEXVIEW_ASSETS");
}

TEST_CASE("a texture that fails to load is the placeholder and is reported once", "[texture][library]") {
    const std::string dir = outDir();
    writeBytes(outPath("texture_lib_empty.png"), "", 0);
    const std::vector<char> png = readBytes(sourcePath("assets/textures/checker.png"));
    writeBytes(outPath("texture_lib_cut.png"), png.data(), png.size() / 2);
    const std::vector<unsigned char> huge = pngHeaderOnly(100000, 100000);
    writeBytes(outPath("texture_lib_huge.png"), huge.data(), huge.size());

    TextureLibrary lib;
    struct Case {
        const char* name;
        std::string reason;
    } cases[] = {
        {"bricks2.png", "texture bricks2.png: not found in " + dir + "/ or " + TextureLibrary::libraryDir()},
        {"texture_lib_empty.png", "texture texture_lib_empty.png: " + dir + "/texture_lib_empty.png: empty file"},
        {"texture_lib_cut.png", "texture texture_lib_cut.png: " + dir + "/texture_lib_cut.png: corrupt or truncated"},
        {"texture_lib_huge.png",
         "texture texture_lib_huge.png: " + dir + "/texture_lib_huge.png: 100000x100000 is over the 16384-pixel limit"},
    };
    for (const Case& c : cases) {
        INFO(c.name);
        const Texture& t = lib.get(c.name, dir);
        CHECK(t.texel(0, 0, 0) == glm::vec4(1, 0, 1, 1));  // magenta
        CHECK(t.texel(0, 8, 0) == glm::vec4(0, 0, 0, 1));  // black
        CHECK(&lib.get(c.name, dir) == &t);
        std::vector<std::string> messages = lib.takeMessages();
        REQUIRE(messages.size() == 1);
        CHECK(contains(messages[0], c.reason));
        lib.get(c.name, dir);
        CHECK(lib.takeMessages().empty());
    }
    lib.clear();
    lib.get("bricks2.png", dir);
    CHECK(lib.takeMessages().size() == 1);  // clear() forgets, so a reload reports again
}

// ---------------------------------------------------------------------------------------------
// Procedural solid textures

namespace {

const ProceduralFunction kFunctions[] = {ProceduralFunction::Checker, ProceduralFunction::Stripes,
                                         ProceduralFunction::Marble,  ProceduralFunction::Wood,
                                         ProceduralFunction::Noise,   ProceduralFunction::Dots};

ProceduralParams paramsFor(ProceduralFunction f) {
    ProceduralParams p;
    p.function = f;
    p.color0 = {0.9f, 0.8f, 0.1f};
    p.color1 = {0.1f, 0.3f, 0.7f};
    return p;
}

}  // namespace

TEST_CASE("procedural textures are deterministic and stay between their two colours", "[texture][procedural]") {
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> coord(-3.0f, 3.0f);
    for (ProceduralFunction f : kFunctions) {
        INFO(toString(f));
        const ProceduralParams params = paramsFor(f);
        const glm::vec3 lo = glm::min(params.color0, params.color1), hi = glm::max(params.color0, params.color1);
        int distinct = 0;
        glm::vec3 first{};
        for (int i = 0; i < 2000; ++i) {
            const glm::vec3 p(coord(rng), coord(rng), coord(rng));
            const glm::vec3 c = evalProcedural(params, p), again = evalProcedural(params, p);
            REQUIRE(std::memcmp(&c, &again, sizeof c) == 0);
            REQUIRE(glm::all(glm::greaterThanEqual(c, lo - 1e-6f)));
            REQUIRE(glm::all(glm::lessThanEqual(c, hi + 1e-6f)));
            if (i == 0) first = c;
            else if (maxDiff(c, first) > 0.05f) ++distinct;
        }
        CHECK(distinct > 200);  // a pattern, not a constant
    }
}

TEST_CASE("procedural noise is libstb's fBm bit for bit at every octave count", "[texture][procedural]") {
    // docs/textures.md: noise = 0.5 + 0.9 fbm, fbm = stb_perlin_fbm_noise3 (lacunarity 2, gain 0.5)
    // over the sum of the octave weights. With colours 0 and 1 the texel is that number itself.
    ProceduralParams params = paramsFor(ProceduralFunction::Noise);
    params.color0 = glm::vec3(0);
    params.color1 = glm::vec3(1);
    params.frequency = 3;
    std::mt19937 rng(14);
    std::uniform_real_distribution<float> coord(-40.0f, 40.0f);
    int mismatches = 0, clamped = 0;
    for (int octaves = 1; octaves <= 12; ++octaves) {
        params.octaves = octaves;
        const float norm = 2.0f * (1.0f - std::ldexp(1.0f, -octaves));
        for (int i = 0; i < 500; ++i) {
            const glm::vec3 p(coord(rng), coord(rng), coord(rng));
            const glm::vec3 q = p * params.frequency;
            const float s = 0.5f + 0.9f * (stb_perlin_fbm_noise3(q.x, q.y, q.z, 2.0f, 0.5f, octaves) / norm);
            const glm::vec3 c = evalProcedural(params, p);
            mismatches += !(c == glm::vec3(std::clamp(s, 0.0f, 1.0f)));
            clamped += s < 0.0f || s > 1.0f;
        }
    }
    CHECK(mismatches == 0);
    CHECK(clamped < 300);  // most samples are inside (0,1), so the comparison is of noise, not of clamps
}

TEST_CASE("procedural checker stripes and dots give the documented colours", "[texture][procedural]") {
    ProceduralParams p = paramsFor(ProceduralFunction::Checker);  // frequency 4: cells 0.25 wide
    CHECK(evalProcedural(p, {0.1f, 0.1f, 0.1f}) == p.color0);
    CHECK(evalProcedural(p, {0.3f, 0.1f, 0.1f}) == p.color1);
    CHECK(evalProcedural(p, {-0.1f, 0.1f, 0.1f}) == p.color1);
    CHECK(evalProcedural(p, {0.3f, 0.3f, 0.1f}) == p.color0);
    CHECK(evalProcedural(p, {-0.1f, -0.1f, -0.1f}) == p.color1);
    // A cube face on a cell boundary (x = 1, q.x = 4) keeps one colour across tiny position errors.
    const glm::vec3 onFace = evalProcedural(p, {1.0f, 0.1f, 0.1f});
    CHECK(evalProcedural(p, {1.0f - 2e-7f, 0.1f, 0.1f}) == onFace);
    CHECK(evalProcedural(p, {1.0f + 2e-7f, 0.1f, 0.1f}) == onFace);
    p.frequency = 1;
    CHECK(evalProcedural(p, {0.5f, 1.5f, 0.5f}) == p.color1);

    ProceduralParams s = paramsFor(ProceduralFunction::Stripes);
    CHECK(evalProcedural(s, {0.05f, 7, -3}) == s.color0);  // q.x 0.2
    CHECK(evalProcedural(s, {0.175f, 7, -3}) == s.color1);  // q.x 0.7
    CHECK(evalProcedural(s, {-0.05f, 0, 0}) == s.color1);  // q.x -0.2 -> 0.8

    ProceduralParams d = paramsFor(ProceduralFunction::Dots);  // centres on the lattice of q
    CHECK(maxDiff(evalProcedural(d, {0.25f, 0.5f, -0.75f}), d.color1) < 1e-6f);
    CHECK(maxDiff(evalProcedural(d, {0.125f, 0.125f, 0.125f}), d.color0) < 1e-6f);
    CHECK(maxDiff(evalProcedural(d, {0.05f, 0, 0}), d.color1) < 1e-6f);   // 0.2 of a cell from the centre
    CHECK(maxDiff(evalProcedural(d, {0.1f, 0, 0}), d.color0) < 1e-6f);    // 0.4 of a cell
}

TEST_CASE("smooth procedural textures are continuous and so is the cube edge", "[texture][procedural]") {
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
    std::uniform_real_distribution<float> dir(-1.0f, 1.0f);
    for (ProceduralFunction f : {ProceduralFunction::Marble, ProceduralFunction::Wood, ProceduralFunction::Noise}) {
        INFO(toString(f));
        const ProceduralParams params = paramsFor(f);
        float worst = 0;
        for (int i = 0; i < 3000; ++i) {
            const glm::vec3 p(coord(rng), coord(rng), coord(rng));
            const glm::vec3 step = glm::normalize(glm::vec3(dir(rng), dir(rng), dir(rng)) + 1e-3f) * 1e-4f;
            worst = std::max(worst, maxDiff(evalProcedural(params, p), evalProcedural(params, p + step)));
        }
        CHECK(worst < 0.02f);  // measured: wood 0.010, marble 0.006, noise 0.001
        // The cube edge x = 1, z = 1: a point on face +x and one on face +z, 1.4e-4 apart.
        float worstEdge = 0;
        for (int i = 0; i < 500; ++i) {
            const float y = coord(rng);
            const glm::vec3 onX(1.0f, y, 1.0f - 1e-4f), onZ(1.0f - 1e-4f, y, 1.0f);
            worstEdge = std::max(worstEdge, maxDiff(evalProcedural(params, onX), evalProcedural(params, onZ)));
        }
        CHECK(worstEdge < 0.02f);
    }
    // Checker across the edge x = 1, z = 1 away from cell boundaries: the same cell, the same colour.
    const ProceduralParams checker = paramsFor(ProceduralFunction::Checker);
    for (float y : {-0.9f, -0.4f, 0.1f, 0.6f})
        CHECK(evalProcedural(checker, {1.0f, y, 1.0f - 1e-4f}) == evalProcedural(checker, {1.0f - 1e-4f, y, 1.0f}));
}

// ---------------------------------------------------------------------------------------------
// Bump field

TEST_CASE("bumpGradient is the gradient of bumpNoise at p times frequency", "[texture][bump]") {
    std::mt19937 rng(10);
    std::uniform_real_distribution<float> coord(-2.0f, 2.0f);
    const float frequency = 8, h = 1e-3f;
    float worst = 0, largest = 0;
    for (int i = 0; i < 500; ++i) {
        const glm::vec3 p(coord(rng), coord(rng), coord(rng));
        const glm::vec3 g = bumpGradient(p, frequency);
        glm::vec3 fd;
        for (int k = 0; k < 3; ++k) {
            glm::vec3 e(0);
            e[k] = h;
            fd[k] = (bumpNoise((p + e) * frequency) - bumpNoise((p - e) * frequency)) / (2 * h);
        }
        worst = std::max(worst, glm::length(g - fd) / std::max(1.0f, glm::length(g)));
        largest = std::max(largest, glm::length(g));
    }
    CHECK(worst < 0.01f);
    CHECK(largest > frequency);  // a real slope, not zero
}

TEST_CASE("bump noise is bounded and deterministic and continuous", "[texture][bump]") {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> coord(-50.0f, 50.0f);
    float lo = 1, hi = -1;
    for (int i = 0; i < 20000; ++i) {
        const glm::vec3 p(coord(rng), coord(rng), coord(rng));
        const float n = bumpNoise(p);
        REQUIRE(n == bumpNoise(p));
        REQUIRE(std::abs(n - bumpNoise(p + glm::vec3(1e-4f, 0, 0))) < 1e-3f);
        lo = std::min(lo, n);
        hi = std::max(hi, n);
    }
    CHECK(lo >= -1.0f);
    CHECK(hi <= 1.0f);
    CHECK(hi - lo > 0.8f);
}

TEST_CASE("perturbNormal tilts by the tangential gradient and stays unit length", "[texture][bump]") {
    const glm::vec3 n(0, 0, 1);
    CHECK(perturbNormal(n, {3, 4, 5}, 0.0f) == n);
    CHECK(glm::length(perturbNormal(n, {0, 0, 7}, 0.5f) - n) < 1e-6f);  // gradient along n: no tilt
    const glm::vec3 t = perturbNormal(n, {1, 0, 9}, 0.5f);                 // n - 0.5 (1,0,0)
    CHECK(glm::length(t - glm::normalize(glm::vec3(-0.5f, 0, 1))) < 1e-6f);
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> coord(-1.0f, 1.0f);
    for (int i = 0; i < 200; ++i) {
        const glm::vec3 m = glm::normalize(glm::vec3(coord(rng), coord(rng), coord(rng)) + 1e-3f);
        const glm::vec3 r = perturbNormal(m, bumpGradient(m * 3.0f, 8.0f), 0.05f);
        REQUIRE(std::abs(glm::length(r) - 1.0f) < 1e-5f);
        REQUIRE(glm::dot(r, m) > 0.0f);
    }
}

// ---------------------------------------------------------------------------------------------
// Solid textures and the bump filtered over the pixel's footprint (issue 17 §4)

namespace {

// The mean of the unfiltered texture over the footprint's parallelogram p + s dx + t dy,
// s and t in [-1/2, 1/2], on an n x n grid of cell centres.
glm::vec3 bruteBox(const ProceduralParams& params, glm::vec3 p, const ObjectFootprint& fp, int n) {
    glm::dvec3 sum(0);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const float s = (float(i) + 0.5f) / float(n) - 0.5f, t = (float(j) + 0.5f) / float(n) - 0.5f;
            sum += glm::dvec3(evalProcedural(params, p + s * fp.dx + t * fp.dy));
        }
    return glm::vec3(sum / double(n * n));
}

}  // namespace

TEST_CASE("a zero footprint gives the unfiltered solid textures and bump, bit for bit", "[texture][procedural][filter]") {
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> coord(-3.0f, 3.0f);
    for (ProceduralFunction f : kFunctions) {
        INFO(toString(f));
        ProceduralParams params = paramsFor(f);
        int differ = 0;
        for (int i = 0; i < 2000; ++i) {
            params.octaves = 1 + i % 12;
            const glm::vec3 p(coord(rng), coord(rng), coord(rng));
            differ += evalProcedural(params, p, ObjectFootprint{}) != evalProcedural(params, p);
        }
        CHECK(differ == 0);
    }
    int differ = 0;
    for (int i = 0; i < 2000; ++i) {
        const glm::vec3 p(coord(rng), coord(rng), coord(rng));
        differ += bumpGradient(p, 8.0f, ObjectFootprint{}) != bumpGradient(p, 8.0f);
    }
    CHECK(differ == 0);
}

TEST_CASE("a footprint that overflowed or is huge gives a colour between the two, never NaN", "[texture][procedural][filter]") {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    for (ProceduralFunction f : kFunctions) {
        INFO(toString(f));
        const ProceduralParams params = paramsFor(f);
        const glm::vec3 lo = glm::min(params.color0, params.color1) - 1e-5f, hi = glm::max(params.color0, params.color1) + 1e-5f;
        for (const ObjectFootprint& fp : {ObjectFootprint{{inf, 0, 0}, {0, 1, 0}}, ObjectFootprint{{nan, 0, 0}, {0, 0, nan}},
                                          ObjectFootprint{{3e9f, 1e9f, 0}, {0, 1e-3f, 0}}, ObjectFootprint{{1e30f, 0, 0}, {0, 1e30f, 0}}}) {
            const glm::vec3 c = evalProcedural(params, {0.3f, -0.7f, 0.1f}, fp);
            CHECK(glm::all(glm::greaterThanEqual(c, lo)));
            CHECK(glm::all(glm::lessThanEqual(c, hi)));
        }
        CHECK(std::isfinite(glm::length(bumpGradient({0.3f, -0.7f, 0.1f}, 8.0f, {{inf, 0, 0}, {0, nan, 0}}))));
    }
}

TEST_CASE("checker, stripes and dots over a footprint are the mean of the pattern over it", "[texture][procedural][filter]") {
    std::mt19937 rng(22);
    std::uniform_real_distribution<float> coord(-2.0f, 2.0f), cells(0.05f, 3.0f), angle(0.0f, 6.2831853f);
    for (ProceduralFunction f : {ProceduralFunction::Checker, ProceduralFunction::Stripes, ProceduralFunction::Dots}) {
        INFO(toString(f));
        const ProceduralParams params = paramsFor(f);  // frequency 4
        const float range = glm::length(params.color1 - params.color0);
        float worstAligned = 0, worstTurned = 0, worstUnfiltered = 0;
        for (int i = 0; i < 150; ++i) {
            const glm::vec3 p(coord(rng), coord(rng), coord(rng));
            // Aligned with the lattice (a plane z = const seen head on or receding straight away):
            // the box filters are exact for checker and stripes.
            const ObjectFootprint aligned{{cells(rng) / 4, 0, 0}, {0, cells(rng) / 4, 0}};
            const glm::vec3 truth = bruteBox(params, p, aligned, 96);
            worstAligned = std::max(worstAligned, glm::length(evalProcedural(params, p, aligned) - truth) / range);
            worstUnfiltered = std::max(worstUnfiltered, glm::length(evalProcedural(params, p) - truth) / range);
            // Turned in the plane and sheared (a receding plane seen off to the side).
            const float a = angle(rng), w = cells(rng) / 4, l = w * (1 + 6 * float(i % 2));
            const ObjectFootprint turned{{w * std::cos(a), w * std::sin(a), 0},
                                   {-l * std::sin(a + 0.3f), l * std::cos(a + 0.3f), 0}};
            const glm::vec3 turnedTruth = bruteBox(params, p, turned, 96);
            worstTurned = std::max(worstTurned, glm::length(evalProcedural(params, p, turned) - turnedTruth) / range);
        }
        INFO("worst aligned " << worstAligned << ", turned " << worstTurned << ", unfiltered " << worstUnfiltered);
        // Checker and stripes: exact but for the 96 x 96 grid's own error. Dots: a widened edge
        // and a fade to the mean, no closed form. A sheared footprint: the taps and the box of
        // the same variance, close but not exact (measured 0.11-0.13 at worst, 0.18 for dots).
        CHECK(worstAligned < (f == ProceduralFunction::Dots ? 0.25f : 0.03f));
        CHECK(worstTurned < 0.2f);
        CHECK(worstUnfiltered > 0.45f);  // the measure can fail: a point sample is far off
    }
}

TEST_CASE("at a large footprint each solid texture tends to one colour and the bump to none", "[texture][procedural][filter]") {
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> coord(-3.0f, 3.0f);
    const ObjectFootprint wide{{40.0f / 4, 0, 0}, {0, 25.0f / 4, 0}};  // 40 x 25 cells at frequency 4
    for (ProceduralFunction f : kFunctions) {
        INFO(toString(f));
        const ProceduralParams params = paramsFor(f);
        const float range = glm::length(params.color1 - params.color0);
        glm::vec3 lo(1e9f), hi(-1e9f), loPoint(1e9f), hiPoint(-1e9f);
        for (int i = 0; i < 400; ++i) {
            const glm::vec3 p(coord(rng), coord(rng), 0.53f);  // on a plane z = const, as the footprint
            const glm::vec3 c = evalProcedural(params, p, wide), point = evalProcedural(params, p);
            lo = glm::min(lo, c), hi = glm::max(hi, c);
            loPoint = glm::min(loPoint, point), hiPoint = glm::max(hiPoint, point);
        }
        INFO("filtered spread " << glm::length(hi - lo) / range << ", unfiltered " << glm::length(hiPoint - loPoint) / range);
        CHECK(glm::length(hi - lo) < 0.06f * range);
        CHECK(glm::length(hiPoint - loPoint) > 0.3f * range);
    }
    // The means: checker and stripes half of each colour, noise the middle of its ramp, dots on
    // a face at a lattice plane pi r^2 of the dot colour.
    for (ProceduralFunction f : {ProceduralFunction::Checker, ProceduralFunction::Stripes, ProceduralFunction::Noise}) {
        const ProceduralParams params = paramsFor(f);
        CHECK(glm::length(evalProcedural(params, {0.37f, -1.2f, 0.61f}, wide) - 0.5f * (params.color0 + params.color1)) < 0.02f);
    }
    const ProceduralParams dots = paramsFor(ProceduralFunction::Dots);
    const float cover = 3.14159265f * dots.radius * dots.radius;
    CHECK(glm::length(evalProcedural(dots, {0.37f, -1.2f, 0.5f}, wide) - glm::mix(dots.color0, dots.color1, cover)) < 0.01f);
    int flat = 0;
    for (int i = 0; i < 400; ++i) {
        const glm::vec3 p(coord(rng), coord(rng), coord(rng));
        flat += bumpGradient(p, 8.0f, {{1.0f, 0, 0}, {0, 0.5f, 0}}) == glm::vec3(0);  // 8 cells a pixel
    }
    CHECK(flat == 400);
}

TEST_CASE("noise octaves fade as the footprint grows: the filtered noise varies less, never more", "[texture][procedural][filter]") {
    std::mt19937 rng(24);
    std::uniform_real_distribution<float> coord(-3.0f, 3.0f);
    ProceduralParams params = paramsFor(ProceduralFunction::Noise);
    params.octaves = 8;
    double previous = 1e9;
    for (float cells : {0.0f, 0.05f, 0.2f, 0.5f, 1.0f, 2.0f}) {
        double sum = 0, sum2 = 0;
        const int n = 3000;
        rng.seed(24);  // the same points at every footprint
        for (int i = 0; i < n; ++i) {
            const glm::vec3 p(coord(rng), coord(rng), coord(rng));
            const float v = evalProcedural(params, p, {{cells / 4, 0, 0}, {0, cells / 4, 0}}).x;
            sum += v, sum2 += double(v) * v;
        }
        const double variance = sum2 / n - (sum / n) * (sum / n);
        INFO("cells " << cells << ": variance " << variance);
        CHECK(variance <= previous);
        previous = variance;
    }
    CHECK(previous < 0.01);  // at 2 cells a pixel even the first octave is gone but for a trace
}

// ---------------------------------------------------------------------------------------------
// Generated texture library

namespace {

const std::vector<NamedImage>& generated() {
    static const std::vector<NamedImage> library = generateTextureLibrary();
    return library;
}

}  // namespace

TEST_CASE("the generator makes the eight documented images", "[texture][texgen]") {
    const std::vector<NamedImage>& lib = generated();
    const struct {
        const char* name;
        int w, h;
    } expected[] = {{"uvgrid.png", 1024, 1024}, {"checker.png", 512, 512}, {"bricks.png", 512, 512},
                    {"wood.png", 512, 512},     {"marble.png", 512, 512},  {"world.png", 1024, 512},
                    {"tiles.png", 512, 512},    {"fabric.png", 512, 512}};
    REQUIRE(lib.size() == 8);
    for (std::size_t i = 0; i < 8; ++i) {
        INFO(expected[i].name);
        CHECK(lib[i].name == expected[i].name);
        CHECK(lib[i].image.width == expected[i].w);
        CHECK(lib[i].image.height == expected[i].h);
        CHECK(lib[i].image.rgba.size() == std::size_t(expected[i].w) * expected[i].h * 4);
        // Opaque, and not a flat colour.
        std::size_t opaque = 0;
        int lo = 255, hi = 0;
        for (std::size_t k = 0; k < lib[i].image.rgba.size(); k += 4) {
            opaque += lib[i].image.rgba[k + 3] == 255;
            lo = std::min<int>(lo, lib[i].image.rgba[k + 1]);
            hi = std::max<int>(hi, lib[i].image.rgba[k + 1]);
        }
        CHECK(opaque == lib[i].image.rgba.size() / 4);
        CHECK(hi - lo > 60);
    }
}

TEST_CASE("checker.png is exactly the SPEC 7 study checker", "[texture][texgen]") {
    const Image& c = generated()[1].image;
    REQUIRE(generated()[1].name == "checker.png");
    REQUIRE((c.width == 512 && c.height == 512));
    std::size_t wrong = 0;
    for (int y = 0; y < 512; ++y)
        for (int x = 0; x < 512; ++x) {
            const bool white = ((x / 32) + (y / 32)) % 2 == 0;
            const std::uint8_t* t = c.texel(x, y);
            const std::uint8_t e[4] = {std::uint8_t(white ? 255 : 64), std::uint8_t(white ? 255 : 128),
                                       std::uint8_t(white ? 255 : 192), 255};
            wrong += std::memcmp(t, e, 4) != 0;
        }
    CHECK(wrong == 0);
}

TEST_CASE("tiling library images wrap without a seam", "[texture][texgen]") {
    // The step across the wrap edge is no larger than the typical step between neighbours.
    for (const NamedImage& n : generated()) {
        if (n.name == "uvgrid.png" || n.name == "checker.png" || n.name == "fabric.png") continue;  // hard edges by design
        INFO(n.name);
        const Image& im = n.image;
        auto colStep = [&](int a, int b) {
            double s = 0;
            for (int y = 0; y < im.height; ++y)
                for (int c = 0; c < 3; ++c) s += std::abs(int(im.texel(a, y)[c]) - int(im.texel(b, y)[c]));
            return s / (3.0 * im.height);
        };
        auto rowStep = [&](int a, int b) {
            double s = 0;
            for (int x = 0; x < im.width; ++x)
                for (int c = 0; c < 3; ++c) s += std::abs(int(im.texel(x, a)[c]) - int(im.texel(x, b)[c]));
            return s / (3.0 * im.width);
        };
        double interiorU = 0, interiorV = 0;
        for (int x = 0; x + 1 < im.width; ++x) interiorU += colStep(x, x + 1);
        for (int y = 0; y + 1 < im.height; ++y) interiorV += rowStep(y, y + 1);
        interiorU /= im.width - 1;
        interiorV /= im.height - 1;
        CHECK(colStep(im.width - 1, 0) < 1.5 * interiorU + 0.5);
        if (n.name != "world.png") CHECK(rowStep(im.height - 1, 0) < 1.5 * interiorV + 0.5);  // poles don't wrap
    }
}

TEST_CASE("the generator is deterministic and assets/textures holds its output", "[texture][texgen]") {
    const std::vector<NamedImage> again = generateTextureLibrary();
    REQUIRE(again.size() == generated().size());
    for (std::size_t i = 0; i < again.size(); ++i) {
        INFO(again[i].name);
        CHECK(again[i].image.rgba == generated()[i].image.rgba);
        // Encoded bytes too: the committed PNGs are reproducible.
        const std::string a = outPath("texgen_a_" + again[i].name), b = outPath("texgen_b_" + again[i].name);
        REQUIRE(writePng(a, again[i].image) == "");
        REQUIRE(writePng(b, generated()[i].image) == "");
        CHECK(readBytes(a) == readBytes(b));

        Result<Image> committed = loadImage(sourcePath("assets/textures/" + again[i].name));
        REQUIRE(committed.ok());
        const test::ImageDiff d = test::compareImages(*committed, generated()[i].image, 0, "texgen_" + again[i].name);
        CHECK(d.pixelsOver == 0);
    }
}
