#pragma once
// What a frame produces: colour (RGBA8), depth, object ids for picking, and debug buffers.
#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

namespace texview {

// Storage aligned to a cache line. The frame is drawn in 64x64-pixel tiles by several threads at
// once; with malloc's 16-byte alignment the first and last cache line of every tile row also
// belonged to the neighbouring tile, and two threads on adjacent tiles fought over them.
template <class T>
struct CacheAligned {
    using value_type = T;
    static constexpr std::align_val_t kAlign{64};
    CacheAligned() = default;
    template <class U>
    CacheAligned(const CacheAligned<U>&) {}
    T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
    // The unsized form: clang 14 (the fuzz build) has no sized deallocation by default.
    void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
    template <class U>
    bool operator==(const CacheAligned<U>&) const { return true; }
    template <class U>
    bool operator!=(const CacheAligned<U>&) const { return false; }
};
template <class T>
using PixelVector = std::vector<T, CacheAligned<T>>;

struct Framebuffer {
    int width = 0;
    int height = 0;
    PixelVector<std::uint32_t> color;   // RGBA8: bytes R,G,B,A in memory; row 0 is the top row
    PixelVector<float> depth;           // window depth in [0,1] (NDC z mapped); +inf = nothing drawn
    PixelVector<std::int32_t> objectId; // index into Scene::objects; -1 = background
    PixelVector<std::uint16_t> overdraw;// fragments rasterised per pixel (filled for debug=overdraw);
                                        // multisampled, per sample: sample s of pixel i at i * samples + s
    int samples = 1;                    // render.msaa of the last frame drawn into it
    PixelVector<glm::vec2> uv;          // texture coordinate after scale/offset (filled for debug=uv)

    // Per 64x64 tile (row-major), the packed background colour the tile holds entirely, with far
    // depth and no object, or 0 when it may hold anything else. Renderer::render skips clearing
    // an empty tile that already holds its background (a still view's empty tiles, most of a
    // flythrough's). Code that writes pixels outside render() calls invalidateTiles().
    std::vector<std::uint32_t> clearTiles;

    void resize(int w, int h);
    void invalidateTiles() { clearTiles.clear(); }
    std::size_t index(int x, int y) const { return std::size_t(y) * width + x; }
    const std::uint8_t* bytes() const { return reinterpret_cast<const std::uint8_t*>(color.data()); }
    glm::u8vec4 pixel(int x, int y) const {
        std::uint32_t c = color[index(x, y)];
        return {c & 0xff, (c >> 8) & 0xff, (c >> 16) & 0xff, c >> 24};
    }
};

}  // namespace texview
