#pragma once
// The generator of the texture library in assets/textures (raylib's GenImage* style: plain
// functions that return images). Deterministic: the same images, byte for byte, every run.
#include <texview/image.h>

#include <string>
#include <vector>

namespace texview {

struct NamedImage {
    std::string name;  // file name inside assets/textures, e.g. "checker.png"
    Image image;
};

// uvgrid, checker, bricks, wood, marble, world, tiles, fabric (docs/textures.md describes each).
std::vector<NamedImage> generateTextureLibrary();

}  // namespace texview
