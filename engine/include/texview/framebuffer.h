#pragma once
// What a frame produces: colour (RGBA8), depth, object ids for picking, and debug buffers.
#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace texview {

struct Framebuffer {
    int width = 0;
    int height = 0;
    std::vector<std::uint32_t> color;   // RGBA8: bytes R,G,B,A in memory; row 0 is the top row
    std::vector<float> depth;           // window depth in [0,1] (NDC z mapped); +inf = nothing drawn
    std::vector<std::int32_t> objectId; // index into Scene::objects; -1 = background
    std::vector<std::uint16_t> overdraw;// fragments rasterised per pixel (filled for debug=overdraw)
    std::vector<glm::vec2> uv;          // texture coordinate after scale/offset (filled for debug=uv)

    void resize(int w, int h);
    std::size_t index(int x, int y) const { return std::size_t(y) * width + x; }
    const std::uint8_t* bytes() const { return reinterpret_cast<const std::uint8_t*>(color.data()); }
    glm::u8vec4 pixel(int x, int y) const {
        std::uint32_t c = color[index(x, y)];
        return {c & 0xff, (c >> 8) & 0xff, (c >> 16) & 0xff, c >> 24};
    }
};

}  // namespace texview
