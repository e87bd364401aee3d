// libFuzzer target: the OBJ reader (engine/include/texview/model.h, issue 18 §1).
// Properties beyond "no crash, no sanitizer report": a refusal is one line naming the file; an
// accepted model is well formed at every level (indices in range, finite positions inside the
// [-1,1]^3 fit, unit normals, a material for every triangle, levels coarser and errors larger
// one after another).
#include "fuzz_support.h"

#include <texview/model.h>

#include <cmath>
#include <string>

namespace {

void checkMesh(const texview::Mesh& m, const std::string& text) {
    using texview::fuzz::fail;
    if (m.indices.size() % 3 != 0) fail("an index count that is not three a triangle", text);
    if (m.normals.size() != m.positions.size() || m.uvs.size() != m.positions.size())
        fail("vertex attributes of different lengths", text);
    for (const std::uint32_t i : m.indices)
        if (i >= m.positions.size()) fail("an index past the vertices", text);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        const glm::vec3 p = m.positions[v], n = m.normals[v];
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(p[k]) || std::fabs(p[k]) > 1.0001f) fail("a position outside the [-1,1]^3 fit", text);
        if (!(std::fabs(glm::length(n) - 1) < 1e-3f)) fail("a normal that is not unit length", text);
        if (!std::isfinite(m.uvs[v].x) || !std::isfinite(m.uvs[v].y)) fail("a texture coordinate not finite", text);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using texview::fuzz::fail;
    const std::string text(reinterpret_cast<const char*>(data), size);
    // No MTL file or texture is found in a folder that does not exist: the reader alone is tested.
    const texview::Result<texview::Model> model = texview::parseModel(text, "fuzz.obj", "/nonexistent-texview-fuzz");
    if (!model) {
        texview::fuzz::checkMessage(model.error(), "fuzz.obj");
        return 0;
    }
    const texview::Model& m = *model;
    if (m.triangleCount() == 0 || m.triangleCount() > texview::kMaxSceneTriangles) fail("an accepted model of no or too many triangles", text);
    if (m.materials.empty()) fail("a model without a material", text);
    const std::vector<std::uint32_t> materialOf = m.triangleMaterials();
    if (materialOf.size() != m.triangleCount()) fail("not one material a triangle", text);
    for (const std::uint32_t k : materialOf)
        if (k >= m.materials.size()) fail("a triangle's material past the list", text);
    if (!(m.halfExtent > 0) || !std::isfinite(m.halfExtent)) fail("a fit of no size", text);
    checkMesh(m.fullMesh(), text);
    if (m.levels.empty() || m.levels[0].triangles != m.triangleCount()) fail("level 0 is not the file", text);
    for (std::size_t l = 0; l < m.levels.size(); ++l) {
        const texview::ModelLevel& level = m.levels[l];
        std::size_t triangles = 0;
        for (const texview::ModelPart& part : level.parts) {
            if (part.material >= m.materials.size()) fail("a part's material past the list", text);
            checkMesh(part.mesh, text);
            triangles += part.mesh.triangleCount();
        }
        if (triangles != level.triangles) fail("a level's count is not its parts'", text);
        if (!std::isfinite(level.errorObject)) fail("a level's error not finite", text);
        if (l > 0 && (level.triangles >= m.levels[l - 1].triangles || level.errorObject < m.levels[l - 1].errorObject))
            fail("a level not coarser than the one before", text);
    }
    for (const std::string& w : m.warnings) texview::fuzz::checkMessage(w, "fuzz.obj");
    return 0;
}
