#pragma once
// The OpenGL side of the viewer: the engine's frame as one texture drawn across the window,
// small textures for the library thumbnails, and a read-back of the window for screenshots.
#include <texview/framebuffer.h>
#include <texview/image.h>

#include <cstdint>

namespace texview::app {

// One RGBA8 texture, allocated once and re-allocated only when the render size changes, drawn as
// a full-window triangle. The engine's row 0 is the top row and GL's is the bottom one, so the
// triangle's texture coordinates flip v once; the bytes go up as they are (GL_RGBA, UNSIGNED_BYTE).
class FrameView {
public:
    bool init();  // false: shader compile/link failed (printed to stderr)
    void shutdown();
    void upload(const Framebuffer& fb);
    void draw(int viewportWidth, int viewportHeight) const;
    int width() const { return width_; }
    int height() const { return height_; }

private:
    unsigned texture_ = 0, program_ = 0, vao_ = 0;
    int width_ = 0, height_ = 0;
};

// A texture for ImGui::Image (thumbnails); 0 on failure.
unsigned createTexture(const Image& image);
void destroyTexture(unsigned texture);

// The current back buffer (window pixels, UI included) as an image with row 0 on top.
Image readBackWindow(int width, int height);

}  // namespace texview::app
