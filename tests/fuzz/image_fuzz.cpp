// libFuzzer target: image loading (engine/src/image.cpp), i.e. the file checks, the header and
// size checks and then stb_image itself, which this target compiles with the sanitizers and
// coverage (stb_image_instrumented.cpp) instead of using the uninstrumented libstb.so.
// The bytes go through a memfd, so loadImage reads a real file descriptor and nothing touches
// the disk. Properties: a failure is one line naming the file; an accepted image is within the
// documented limits and holds exactly width*height*4 bytes; its mip chain builds and samples.
#include "fuzz_support.h"

#include <texview/image.h>
#include <texview/texture.h>

#include <sys/mman.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const int fd = memfd_create("texview_fuzz_image", 0);
    static const std::string path = "/proc/self/fd/" + std::to_string(fd);
    if (fd < 0 || ftruncate(fd, 0) != 0 || (size && pwrite(fd, data, size, 0) != ssize_t(size))) {
        std::perror("texview image fuzz: memfd");
        std::abort();
    }
    const texview::Result<texview::Image> image = texview::loadImage(path);
    if (!image) {
        texview::fuzz::checkMessage(image.error(), path + ": ");
        return 0;
    }
    const texview::Image& im = *image;
    if (im.width < 1 || im.height < 1 || im.width > texview::kMaxImageSide || im.height > texview::kMaxImageSide ||
        im.rgba.size() != std::size_t(im.width) * std::size_t(im.height) * 4 || im.rgba.size() > texview::kMaxImageBytes)
        texview::fuzz::fail("an accepted image breaks the limits",
                            std::to_string(im.width) + "x" + std::to_string(im.height) + ", " +
                                std::to_string(im.rgba.size()) + " bytes");
    // Mip chains of odd, thin and large images are built here too; keep that to sane sizes so the
    // fuzzer spends its time in the decoder.
    if (im.rgba.size() <= (std::size_t(4) << 20)) {
        const texview::Texture texture(im);
        for (texview::Filter f : {texview::Filter::Nearest, texview::Filter::Bilinear, texview::Filter::Trilinear,
                                  texview::Filter::Anisotropic})
            (void)texture.sample(f, {0.3f, 0.7f}, {0.01f, 0}, {0, 0.5f}, 16);
    }
    return 0;
}
