#include <texview/framebuffer.h>

#include <limits>

namespace texview {

void Framebuffer::resize(int w, int h) {
    width = w;
    height = h;
    const std::size_t n = std::size_t(w) * std::size_t(h);
    color.assign(n, 0xff000000u);
    depth.assign(n, std::numeric_limits<float>::infinity());
    objectId.assign(n, -1);
    overdraw.clear();
    uv.clear();
    invalidateTiles();
}

}  // namespace texview
