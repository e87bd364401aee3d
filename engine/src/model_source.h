#pragma once
// What a model reader hands the building step of model.cpp (normals, vertex splits, parts,
// levels): the OBJ reader there and the assimp reader (model_assimp.cpp) both end in it, so every
// format gets the same fit, crease normals, parts and simplified levels.
#include <texview/model.h>
#include <texview/result.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace texview::detail {

constexpr std::uint32_t kSourceNone = ~0u;

// One triangle corner: indices into ModelSource's positions, texcoords and normals (kSourceNone
// when the corner has no texture coordinate or no normal).
struct SourceCorner {
    std::uint32_t v, t, n;
};

struct ModelSource {
    std::string label, dir;                  // `label` names the file in messages; textures resolve against `dir`
    std::vector<glm::vec3> positions, normals;  // file units, already turned into the scene's z-up
    std::vector<glm::vec2> texcoords;        // v up the image, as OBJ and assimp store it
    std::vector<SourceCorner> corners;       // 3 per triangle
    std::vector<std::uint32_t> triMaterial;  // per triangle, into `materials`
    std::vector<ModelMaterial> materials;
    std::vector<std::string> warnings;
};

// A y-up file's positions or normals into the scene's z-up: (x, y, z) -> (x, -z, y), exactly
// (+90 degrees about x, as Blender imports them; texview/model.h).
void turnIntoZUp(std::vector<glm::vec3>& v);

// model.cpp's building step on a source that another reader filled (checked: finite, in range).
Result<Model> buildModelFromSource(ModelSource&& source, float creaseDeg);

// model_assimp.cpp: the formats read through assimp (texview/model_import.h lists them).
bool isAssimpPath(const std::string& path);
Result<Model> loadModelAssimp(const std::string& path, float creaseDeg, char up = 'z');

}  // namespace texview::detail
