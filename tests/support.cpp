#include "support.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace texview::test {

std::string sourcePath(const std::string& relative) { return std::string(TEXVIEW_SOURCE_DIR) + "/" + relative; }

std::string outPath(const std::string& name) {
    std::filesystem::create_directories(TEXVIEW_TEST_OUT);
    return std::string(TEXVIEW_TEST_OUT) + "/" + name;
}

std::string writeTextFile(const std::string& name, const std::string& text) {
    const std::string path = outPath(name);
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream(path, std::ios::binary) << text;
    return path;
}

std::string sphereObj(int n, bool twoMaterials) {
    std::ostringstream s;
    s.precision(9);
    const int rows = n / 2;
    if (twoMaterials) s << "mtllib two.mtl\n";
    for (int j = 0; j <= rows; ++j)
        for (int i = 0; i <= n; ++i) {
            // The seam's column and the poles are written as the same numbers as their twins.
            const double a = M_PI * j / rows, b = 2 * M_PI * (i % n) / n;
            const double r = j == 0 || j == rows ? 0.0 : std::sin(a);
            s << "v " << r * std::cos(b) << ' ' << r * std::sin(b) << ' ' << (j == 0 ? 1.0 : j == rows ? -1.0 : std::cos(a))
              << '\n';
            s << "vt " << double(i) / n << ' ' << 1.0 - double(j) / rows << '\n';
        }
    for (int half = 0; half < (twoMaterials ? 2 : 1); ++half) {
        if (twoMaterials) s << "g half" << half << "\nusemtl " << (half ? "blue" : "red") << '\n';
        for (int j = 0; j < rows; ++j)
            for (int i = 0; i < n; ++i) {
                // Quarter turns 1 and 2 (of 4) hold x < 0.
                if (twoMaterials && (i >= n / 4 && i < 3 * n / 4) != (half == 1)) continue;
                const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 2, d = a + n + 1;
                s << "f " << a << '/' << a << ' ' << d << '/' << d << ' ' << c << '/' << c << ' ' << b << '/' << b << '\n';
            }
    }
    return s.str();
}

Result<Scene> parse(const std::string& text, const std::vector<std::string>& overrides) {
    return parseScene(text, "scene.json", "dir", overrides);
}

std::string errorOf(const std::string& text, const std::vector<std::string>& overrides) {
    const Result<Scene> r = parse(text, overrides);
    REQUIRE_FALSE(r.ok());
    return r.error();
}

Scene tinyScene(int width, int height) {
    Scene s;
    s.camera.position = {0, -5, 0};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 0, 1};
    s.camera.fovYDeg = 60;
    s.render.width = width;
    s.render.height = height;
    s.render.threads = 1;
    return s;
}

ImageDiff compareImages(const Image& actual, const Image& expected, int tolerance, const std::string& name) {
    ImageDiff d;
    if (actual.width != expected.width || actual.height != expected.height) {
        d.maxChannelDiff = 255;
        d.pixelsOver = std::size_t(std::max(actual.width * actual.height, expected.width * expected.height));
        return d;
    }
    Image diff(actual.width, actual.height);
    for (int y = 0; y < actual.height; ++y)
        for (int x = 0; x < actual.width; ++x) {
            const std::uint8_t* a = actual.texel(x, y);
            const std::uint8_t* e = expected.texel(x, y);
            int m = 0;
            for (int c = 0; c < 4; ++c) m = std::max(m, std::abs(int(a[c]) - int(e[c])));
            d.maxChannelDiff = std::max(d.maxChannelDiff, m);
            std::uint8_t* o = diff.texel(x, y);
            o[0] = std::uint8_t(std::min(255, m * 8));
            o[1] = o[2] = std::uint8_t(a[1] / 4);
            o[3] = 255;
            if (m > tolerance) ++d.pixelsOver;
        }
    if (d.pixelsOver > 0) {
        d.diffPath = outPath(name + ".diff.png");
        writePng(d.diffPath, diff);
        writePng(outPath(name + ".actual.png"), actual);
    }
    return d;
}

}  // namespace texview::test
