#include "vertex.h"

#include "lighting.h"
#include "surface_detail.h"
#include "vertex_simd.h"

#include <cstring>

namespace texview {

glm::vec3 vertexRandom(glm::vec3 p, std::uint32_t seed) {
    std::uint32_t bits[3];
    const glm::vec3 q = glm::round(p * 4096.0f) / 4096.0f + 0.0f;
    std::memcpy(bits, &q, sizeof bits);
    glm::vec3 r;
    std::uint32_t h = seed * 0x9E3779B9u + 0x632BE5ABu;
    for (int c = 0; c < 3; ++c) {
        for (std::uint32_t b : bits) {
            h ^= b + 0x9E3779B9u + (h << 6) + (h >> 2);
            h *= 0x85EBCA6Bu;
            h ^= h >> 13;
        }
        r[c] = float(h & 0xffffff) / float(0xffffff) * 2.0f - 1.0f;
        h += std::uint32_t(c + 1) * 0xC2B2AE35u;
    }
    return r;
}

void transformPositions(const FrameConstants& fc, const Mesh& m, const glm::mat4& worldFromObj,
                        std::vector<TransformedVertex>& out, std::vector<unsigned>& outcodes) {
    const std::size_t nv = m.positions.size();
    out.resize(nv);
    outcodes.resize(nv);
    transformPositionsSimd(fc.clipFromWorld * worldFromObj, worldFromObj, m.positions.data(), nv, out.data(),
                           outcodes.data());
}

bool triangleSurvives(const std::uint32_t idx[3], const TransformedVertex* tv, const unsigned* outcodes,
                      glm::vec3 eye, float outward, bool closed) {
    if (outcodes[idx[0]] & outcodes[idx[1]] & outcodes[idx[2]]) return false;
    if (!closed) return true;
    const glm::vec3 w0 = tv[idx[0]].world;
    const glm::vec3 face = glm::cross(tv[idx[1]].world - w0, tv[idx[2]].world - w0) * outward;
    return !(glm::dot(face, eye - w0) <= 0);
}

void cullTriangles(const Mesh& m, const TransformedVertex* tv, const unsigned* outcodes, glm::vec3 eye, float outward,
                   std::vector<std::uint32_t>& survivors) {
    const std::size_t nt = m.triangleCount();
    survivors.resize(nt + kCullSlack);
    survivors.resize(cullTrianglesSimd(m.indices.data(), nt, tv, outcodes, eye, outward, m.closed, survivors.data()));
}

VertexShading::VertexShading(const FrameConstants& fc, const Object& o, const Mesh& m, const DrawState& st)
    : fc_(fc), o_(o), m_(m), st_(st),
      bumpNoise_(o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise && !st.bumpPerPixel),
      bumpRandom_(o.bump.amplitude > 0 && o.bump.mode == BumpMode::VertexRandom),
      gouraud_(fc.settings->shading == Shading::Gouraud) {}

void VertexShading::operator()(std::size_t i, const TransformedVertex& tv, Varyings& var, ScreenVertex& screen) const {
    const glm::vec3 p = m_.positions[i];
    glm::vec3 n = m_.normals[i];
    if (bumpRandom_) n = glm::normalize(n + o_.bump.amplitude * vertexRandom(p, o_.bump.seed));
    var.world = tv.world;
    var.normal = glm::normalize(st_.normalFromObject * n) * (st_.backSide ? -1.0f : 1.0f);
    if (bumpNoise_)
        var.normal = perturbNormal(var.normal, st_.normalFromObject * bumpGradient(p, o_.bump.frequency),
                                   o_.bump.amplitude);
    var.object = p;
    var.uv = m_.uvs[i];
    if (st_.detail) {
        // Lit per pixel: the vertex carries its tangent where Gouraud's S would be.
        const DetailState& d = *st_.detail;
        const glm::vec4 t = m_.tangents.empty() ? glm::vec4(1, 0, 0, 1) : m_.tangents[i];
        const glm::vec3 tw = d.worldFromObject * glm::vec3(t) * d.tangentSign;
        const float len = glm::length(tw);
        var.diffuse = glm::vec3(0);
        var.specular = encodeTangent(len > 0 ? tw / len : glm::vec3(1, 0, 0), t.w * d.sigmaSign);
    } else if (gouraud_) {
        const LightTerms lt = blinnPhong(fc_.light, o_.material, var.world, var.normal);
        var.diffuse = lt.diffuse;
        var.specular = lt.specular;
    } else {
        var.diffuse = var.specular = glm::vec3(0);
    }
    // Vertex colours multiply D: here under Gouraud; under Phong `diffuse` carries the colour to
    // the pixel (DrawState::vertexColors).
    if (!m_.colors.empty()) var.diffuse = gouraud_ && !st_.detail ? var.diffuse * m_.colors[i] : m_.colors[i];
    screen = toScreen(fc_, tv.clip);
}

void VertexShading::shadeList(const std::uint32_t* list, std::size_t n, const TransformedVertex* tv, Varyings* var,
                              ScreenVertex* screen) const {
    if (bumpNoise_ || bumpRandom_ || !m_.colors.empty() || st_.detail) {  // the vector path has no bump, colours or tangents
        for (std::size_t k = 0; k < n; ++k) (*this)(list[k], tv[list[k]], var[k], screen[k]);
        return;
    }
    const VertexShadeInputs in{m_.positions.data(), m_.normals.data(), m_.uvs.data(), st_.normalFromObject,
                               st_.backSide ? -1.0f : 1.0f, gouraud_, fc_.light, o_.material,
                               float(fc_.width), float(fc_.height)};
    shadeVerticesSimd(in, list, n, tv, var, screen);
}

}  // namespace texview
