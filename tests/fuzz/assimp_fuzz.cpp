// libFuzzer target: the models read through assimp (engine/src/model_assimp.cpp, issue 28 §2),
// in memory, as parseModelBytes reads them. The format is told from the input's first bytes as a
// user's file would be by its extension, so the seeds are plain model files. Properties beyond
// "no crash, no sanitizer report, no abort": a refusal is one line naming the file; an accepted
// model is well formed (indices in range, positions inside the [-1,1]^3 fit, unit normals, one
// colour a vertex where there are colours, a material for every triangle).
// Bounds: tests/fuzz/run.sh gives this target -rss_limit_mb and -timeout of its own.
#include "fuzz_support.h"

#include <texview/model_import.h>

#include <cmath>
#include <cstring>
#include <string>

namespace {

std::string extensionFor(const std::string& b) {
    auto starts = [&](const char* m) { return b.compare(0, std::strlen(m), m) == 0; };
    if (starts("ply")) return ".ply";
    if (starts("glTF")) return ".glb";
    if (starts("{")) return ".gltf";
    if (starts("<")) return ".dae";
    if (starts("OFF") || starts("NOFF")) return ".off";
    if (b.size() >= 2 && static_cast<unsigned char>(b[0]) == 0x4d && static_cast<unsigned char>(b[1]) == 0x4d) return ".3ds";
    if (starts("Kaydara") || starts(";")) return ".fbx";
    return ".stl";
}

void checkMesh(const texview::Mesh& m, const std::string& text) {
    using texview::fuzz::fail;
    if (m.indices.size() % 3 != 0) fail("an index count that is not three a triangle", text);
    if (m.normals.size() != m.positions.size() || m.uvs.size() != m.positions.size())
        fail("vertex attributes of different lengths", text);
    if (!m.colors.empty() && m.colors.size() != m.positions.size()) fail("colours not one a vertex", text);
    for (const std::uint32_t i : m.indices)
        if (i >= m.positions.size()) fail("an index past the vertices", text);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(m.positions[v][k]) || std::fabs(m.positions[v][k]) > 1.0001f) fail("a position outside the fit", text);
        if (!(std::fabs(glm::length(m.normals[v]) - 1) < 1e-3f)) fail("a normal that is not unit length", text);
        if (!std::isfinite(m.uvs[v].x) || !std::isfinite(m.uvs[v].y)) fail("a texture coordinate not finite", text);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using texview::fuzz::fail;
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    const std::string ext = extensionFor(bytes), label = "fuzz" + ext;
    const texview::Result<texview::Model> model = texview::parseModelBytes(bytes, ext, label);
    if (!model) {
        texview::fuzz::checkMessage(model.error(), label);
        return 0;
    }
    const texview::Model& m = *model;
    if (m.triangleCount() == 0 || m.triangleCount() > texview::kMaxSceneTriangles) fail("an accepted model of no or too many triangles", ext);
    const std::vector<std::uint32_t> materialOf = m.triangleMaterials();
    if (materialOf.size() != m.triangleCount()) fail("not one material a triangle", ext);
    for (const std::uint32_t k : materialOf)
        if (k >= m.materials.size()) fail("a triangle's material past the list", ext);
    checkMesh(m.fullMesh(), ext);
    for (const texview::ModelLevel& level : m.levels)
        for (const texview::ModelPart& part : level.parts) checkMesh(part.mesh, ext);
    for (const std::string& w : m.warnings) texview::fuzz::checkMessage(w, label);
    return 0;
}
