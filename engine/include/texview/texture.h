#pragma once
// Texturing: coordinates (SPEC §4), sampled images with mip chains, the texture library on disk,
// solid procedural textures C(p) and the bump noise field. Pure functions where possible.
#include <texview/image.h>
#include <texview/scene.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace texview {

// Texture coordinates before scale/offset. `meshUv` is the shape's own parametrisation, used by
// Projection::Uv; the projections use the object-space point p.
glm::vec2 projectTexcoord(Projection projection, glm::vec3 p, glm::vec2 meshUv);
// u' = u * scale + offset
inline glm::vec2 applyScaleOffset(const TextureDesc& t, glm::vec2 uv) { return uv * t.scale + t.offset; }

// An image prepared for sampling: RGBA8 texels and a box-filtered mip chain built at load time
// (filtered in float, each level rounded to 8 bits). Addressing repeats. Colours are in [0,1], no gamma.
class Texture {
public:
    explicit Texture(const Image& base);

    int levels() const { return int(levels_.size()); }
    int width(int level = 0) const { return levels_[level].width; }
    int height(int level = 0) const { return levels_[level].height; }
    // Texel (x, y) of a level, coordinates wrapped.
    glm::vec4 texel(int level, int x, int y) const;

    // The texel containing (u*W, v*H).
    glm::vec3 sampleNearest(glm::vec2 uv) const;
    // Blend of the four nearest texel centres ((i+0.5)/W) of one level.
    glm::vec3 sampleBilinear(glm::vec2 uv, int level = 0) const;
    // Two bilinear levels blended by the footprint: duvdx/duvdy are the screen-space derivatives
    // of (u, v) in texture-coordinate units per pixel.
    glm::vec3 sampleTrilinear(glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy) const;
    // Level of detail (0 = base) the footprint asks for, unclamped.
    float lod(glm::vec2 duvdx, glm::vec2 duvdy) const;

    glm::vec3 sample(Filter filter, glm::vec2 uv, glm::vec2 duvdx, glm::vec2 duvdy) const;

private:
    struct Level {
        int width = 0, height = 0;
        std::vector<std::uint32_t> texels;  // RGBA8, red in the low byte
    };
    std::vector<Level> levels_;
};

// Resolves and caches image textures. An image that fails to load is replaced by the
// placeholder and its error is reported once through takeMessages().
class TextureLibrary {
public:
    // The project's texture folder: $TEXVIEW_ASSETS/textures if set, else the source tree's.
    static std::string libraryDir();
    // `name` resolved against sceneDir, then libraryDir(); "" if neither exists.
    static std::string resolve(const std::string& name, const std::string& sceneDir);

    // Never fails: a texture or the placeholder.
    const Texture& get(const std::string& name, const std::string& sceneDir);
    // Errors since the last call, each once ("texture bricks.png: no such file in ... or ...").
    std::vector<std::string> takeMessages();
    void clear();

private:
    std::map<std::string, std::unique_ptr<Texture>> cache_;  // key: resolved path or name
    std::vector<std::string> messages_;
    std::unique_ptr<Texture> placeholder_;
};

// Solid texture colour at object-space point p (the seed's §2.6).
glm::vec3 evalProcedural(const ProceduralParams& params, glm::vec3 p);

// The bump field: smooth 3-D noise in object space, value roughly in [-1,1].
float bumpNoise(glm::vec3 p);
// Gradient of bumpNoise(p * frequency) with respect to p.
glm::vec3 bumpGradient(glm::vec3 p, float frequency);
// The shading normal perturbed by the bump field (N unit, result unit).
glm::vec3 perturbNormal(glm::vec3 n, glm::vec3 gradient, float amplitude);

}  // namespace texview
