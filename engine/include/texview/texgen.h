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

// Surface detail for the library's bricks and tiles (SPEC §8): each a height field with its
// gradient in closed form, baked to a 16-bit height PNG and a tangent-space normal map (y up)
// from that exact gradient, never from differences of a quantised image. The normal map is the
// height field's normal at kDetailBakeScale over a surface kDetailBakeSize units across (a plane
// of SPEC §2 with texture.scale 1), so it matches `height_map` "bump" at that scale.
struct NamedHeight {
    std::string name;  // e.g. "bricks_height.png"
    HeightImage height;
};
struct DetailMaps {
    std::vector<NamedImage> normals;   // bricks_normal.png, tiles_normal.png
    std::vector<NamedHeight> heights;  // bricks_height.png, tiles_height.png
};
constexpr float kDetailBakeScale = 0.05f, kDetailBakeSize = 2.0f;
DetailMaps generateDetailMaps();

}  // namespace texview
