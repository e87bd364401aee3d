#include "support.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace texview::test {

std::string sourcePath(const std::string& relative) { return std::string(TEXVIEW_SOURCE_DIR) + "/" + relative; }

std::string outPath(const std::string& name) {
    std::filesystem::create_directories(TEXVIEW_TEST_OUT);
    return std::string(TEXVIEW_TEST_OUT) + "/" + name;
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
