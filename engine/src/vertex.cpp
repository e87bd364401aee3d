#include "vertex.h"

#include "clip.h"
#include "lighting.h"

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

void transformVertices(const FrameConstants& fc, const Object& o, const Mesh& m, const glm::mat4& worldFromObj,
                       const DrawState& st, std::vector<ClipVertex>& out, std::vector<unsigned>& outcodes) {
    const RenderSettings& rs = *fc.settings;
    const bool bumpNoise = o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise;
    const bool bumpRandom = o.bump.amplitude > 0 && o.bump.mode == BumpMode::VertexRandom;
    const glm::mat4 clipFromObject = fc.clipFromWorld * worldFromObj;
    const std::size_t nv = m.positions.size();
    out.resize(nv);
    outcodes.resize(nv);
    for (std::size_t i = 0; i < nv; ++i) {
        const glm::vec3 p = m.positions[i];
        glm::vec3 n = m.normals[i];
        if (bumpRandom) n = glm::normalize(n + o.bump.amplitude * vertexRandom(p, o.bump.seed));
        ClipVertex& v = out[i];
        v.clip = clipFromObject * glm::vec4(p, 1);
        v.var.world = glm::vec3(worldFromObj * glm::vec4(p, 1));
        v.var.normal = glm::normalize(st.normalFromObject * n) * (st.backSide ? -1.0f : 1.0f);
        if (bumpNoise && !st.bumpPerPixel)
            v.var.normal = perturbNormal(v.var.normal, st.normalFromObject * bumpGradient(p, o.bump.frequency),
                                         o.bump.amplitude);
        v.var.object = p;
        v.var.uv = m.uvs[i];
        if (rs.shading == Shading::Gouraud) {
            const LightTerms lt = blinnPhong(fc.light, o.material, v.var.world, v.var.normal);
            v.var.diffuse = lt.diffuse;
            v.var.specular = lt.specular;
        } else {
            v.var.diffuse = v.var.specular = glm::vec3(0);
        }
        outcodes[i] = outcode(v.clip);
    }
}

}  // namespace texview
