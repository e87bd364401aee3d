#pragma once
// Surface detail from images (SPEC §8, issue 26): normal maps, and height maps in `bump` and
// `parallax` mode, shaded per pixel by a kernel of their own (in vectors too: shade_detail_simd.cpp,
// selectSimdDetailKernel in shade_simd.h). The maths is written out in
// docs/scene-format.md ("normal_map and height_map"), which the GL peer follows too.
#include <texview/image.h>
#include <texview/scene.h>
#include <texview/texture.h>

#include "shade.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <map>
#include <set>
#include <memory>
#include <string>
#include <vector>

namespace texview {

// A height field prepared for sampling: g as float with a box-filtered mip chain (level l is
// max(1, W >> l) by max(1, H >> l), each texel the mean of the 2x2 below it), bilinear within a
// level, addressing repeats.
class HeightTexture {
public:
    explicit HeightTexture(const HeightImage& image);
    HeightTexture(const HeightTexture&) = delete;  // its levels point into tables_
    HeightTexture& operator=(const HeightTexture&) = delete;
    int levels() const { return int(levels_.size()); }
    int width(int level = 0) const { return levels_[std::size_t(level)].width; }
    int height(int level = 0) const { return levels_[std::size_t(level)].height; }
    // The footprint's level, as Texture::lod, clamped to [0, levels - 1].
    float lod(glm::vec2 duvdx, glm::vec2 duvdy) const;
    float sampleLevel(int level, glm::vec2 uv) const;
    // g at a fractional level: levels floor(lod) and the next blended by fract(lod).
    float sample(float lod, glm::vec2 uv) const;
    // (dg/du, dg/dv) by central differences one texel of the level apart, blended like sample().
    glm::vec2 gradient(float lod, glm::vec2 uv) const;

    // The chain as the vector kernel (shade_detail_simd.cpp) reads it: every level's texels in
    // one array, row by row, level l from offset[l]; pow2 when every level's sides are powers of
    // two (the vector kernel wraps with a mask, so it takes only those).
    struct Tables {
        std::vector<float> g;
        std::vector<std::int32_t> width, height, offset;
        std::vector<float> widthF, heightF;
        bool pow2 = true;
        // The same levels with each row one texel longer, its last a copy of its first, level l
        // from pairOffset[l] with rows width + 1 apart: a bilinear sample's two texels of a row
        // (x and x + 1, wrapped) are then adjacent, one 64-bit load (parallax's march).
        std::vector<float> pairs;
        std::vector<std::int32_t> pairOffset;
    };
    const Tables& tables() const { return tables_; }

private:
    struct Level {
        int width = 0, height = 0;
        const float* g = nullptr;  // into tables_.g
    };
    glm::vec2 gradientLevel(int level, glm::vec2 uv) const;
    std::vector<Level> levels_;
    Tables tables_;
};

// Normal maps and height fields by resolved path, loaded once. A failure is reported once
// through takeMessages() and the map is left out (nullptr).
class DetailLibrary {
public:
    // Messages name the field "objects[OBJECT].normal_map.image" (or height_map).
    const Texture* normalMap(const std::string& name, const std::string& sceneDir, std::size_t object);
    const HeightTexture* heightMap(const std::string& name, const std::string& sceneDir, std::size_t object);
    std::vector<std::string> takeMessages();
    // Forget every map and every failure (the viewer's reload).
    void clear();

private:
    const std::string& resolveOrReport(const std::string& name, const std::string& sceneDir, std::size_t object,
                                       const char* field);
    std::map<std::string, std::unique_ptr<Texture>> normals_;        // by resolved path
    std::map<std::string, std::unique_ptr<HeightTexture>> heights_;  // by resolved path
    std::map<std::string, std::string> resolved_;                     // sceneDir '\0' name -> path, or "" (reported)
    std::set<std::string> failed_;                                     // resolved paths that failed (reported)
    std::vector<std::string> messages_;
    std::string key_;
};

// One draw's surface detail, which DrawState::detail points to. At least one of the maps is set.
struct DetailState {
    const Texture* normalMap = nullptr;   // nullptr: none (or strength 0)
    float strength = 1;
    bool yDown = false;
    const HeightTexture* height = nullptr;  // nullptr: none (or scale 0, or mode displace)
    float heightScale = 0;
    bool parallax = false;                // HeightMode::Parallax, else Bump
    glm::mat3 worldFromObject{1.0f};      // the object's linear part, for tangents and heights
    float tangentSign = 1;                // -1 where texture.scale mirrors u
    float sigmaSign = 1;                  // -1 where the scale mirrors one axis, times -1 seen from behind
};

// The object's surface detail as a draw reads it, or false when it has none to draw (no map,
// strength 0 and scale 0, a displace-mode height map alone, or a map that failed to load).
// The maps resolve against normalDir and heightDir (the scene's folder, or "" for a mesh's MTL maps).
bool prepareDetail(const Object& object, std::size_t objectIndex, const std::string& normalDir,
                   const std::string& heightDir, bool backSide, const glm::mat3& worldFromObject,
                   DetailLibrary& library, DetailState& out);

// The per-pixel kernel of a draw with surface detail, for its colour texture's kind. Texture
// coordinates are perspective-correct whatever render.texcoords.
ShadeKernel detailShadeKernel(TexKind kind);
// Whether the vector detail kernel (shade_detail_simd.cpp, selectSimdDetailKernel) shades the
// draw: the maps' (and, textured, the colour texture's) levels powers of two, as the vector
// samplers read them.
bool detailVectorDraw(const DrawState& st, bool textured);
// A triangle's world scales (docs/scene-format.md, "World scales"): |dP/du|, |dP/dv| and the
// world height of g = 1; mapped false where it has no uv area to read the maps through (its
// normal is then the interpolated one, which the scalar kernel draws).
struct DetailScales {
    float a = 1, b = 1, h = 0;
    bool mapped = false;
};
DetailScales detailScales(const ShadeInputs& in, const Triangle& t, const DrawState& st);
// render.debug "normals" for such a draw: the mapped normal, as the normals view shows N.
ShadeKernel detailNormalsKernel();

// The tangent a detail draw's vertex carries in Varyings::specular (which it does not use for
// Gouraud's S: the draw is lit per pixel): the world tangent, unit, times 1 for sigma = +1 and 3
// for sigma = -1. Interpolated across a triangle (whose vertices share sigma, MikkTSpace and the
// analytic frames alike) it stays under 1 or over 1.5 while the vertices' tangents differ by
// under 120 degrees.
inline glm::vec3 encodeTangent(glm::vec3 worldTangent, float sigma) { return worldTangent * (sigma < 0 ? 3.0f : 1.0f); }
inline float tangentSigma(glm::vec3 encoded) { return glm::dot(encoded, encoded) > 2.25f ? -1.0f : 1.0f; }

}  // namespace texview
