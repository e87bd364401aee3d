#include "vertex.h"

#include "lighting.h"
#include "surface_detail.h"
#include "vertex_simd.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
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
    survivors.resize(cullTrianglesSimd(m.indices.data(), nt, tv, outcodes, 0, eye, outward, m.closed, 0, survivors.data()));
}

void transformPositions(const glm::mat4& clipFromObject, const glm::mat4& worldFromObj, const Mesh& m,
                        std::uint32_t begin, std::uint32_t end, TransformedVertex* out, unsigned* outcodes,
                        const SnapTarget& snap) {
    transformPositionsSimd(clipFromObject, worldFromObj, m.positions.data() + begin, end - begin, out, outcodes, snap);
}

ClusterCuller::ClusterCuller(const glm::mat4& clipFromWorld, const glm::mat4& worldFromObject, glm::vec3 eyeWorld,
                             float outward, bool cullBackFaces, int width, int height) {
    const glm::dmat4 world(worldFromObject);
    const glm::dmat4 m = glm::dmat4(clipFromWorld) * world;
    const auto row = [&](int r) { return glm::dvec4(m[0][r], m[1][r], m[2][r], m[3][r]); };
    const double wx = 1 + 2 * kClusterMarginPx / std::max(1, width), wy = 1 + 2 * kClusterMarginPx / std::max(1, height);
    const glm::dvec4 planes[6] = {row(3) * wx + row(0), row(3) * wx - row(0), row(3) * wy + row(1),
                                  row(3) * wy - row(1), row(3) + row(2),      row(3) - row(2)};
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 4; ++k) plane_[i][k] = planes[i][k];
    eye_ = glm::dvec3(glm::inverse(world) * glm::dvec4(glm::dvec3(eyeWorld), 1.0));
    const glm::dmat3 lin(world);
    const double det = glm::determinant(lin);
    // Faces are culled where outward * det * dot(n, eye - p) <= 0 in object space (the plane's
    // side is kept by the affine map; a mirror turns the normal with det's sign).
    side_ = (outward < 0) != (det < 0) ? -1.0 : 1.0;
    backFaces_ = cullBackFaces && det != 0 && std::isfinite(det);
    // Bounds of how far the map stretches: the largest singular value is at most the Frobenius
    // norm F, and the smallest at least |det| / F^2.
    double f2 = 0;
    for (int c = 0; c < 3; ++c) f2 += glm::dot(lin[c], lin[c]);
    scaleMax_ = std::sqrt(f2);
    scaleMin_ = f2 > 0 ? std::abs(det) / f2 : 0;
    worldOffset_ = glm::length(glm::dvec3(world[3]));
    eyeWorld_ = glm::length(glm::dvec3(eyeWorld));
}

bool ClusterCuller::visible(const MeshCluster& c) const {
    const glm::dvec3 centre(c.centre);
    const double r = c.radius;
    for (const auto& p : plane_) {
        const double g = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        const double at = p[0] * centre.x + p[1] * centre.y + p[2] * centre.z + p[3];
        // The vertices' clip coordinates are floats: a margin of 1e-5 of their size.
        const double margin = 1e-5 * (g * (glm::length(centre) + r) + std::abs(p[3]));
        if (at < -r * g - margin) return false;
    }
    if (!backFaces_ || !(c.coneCos > 0) || !(scaleMin_ > 0)) return true;
    // Every vertex p within r of the centre, every normal n within the cone of the axis a (turned
    // by side_): with w = centre - eye, dot(n, p - eye) >= cos * (a.w) - sin * |w across a| - r.
    const glm::dvec3 w = centre - eye_;
    const glm::dvec3 a = glm::dvec3(c.axis) * side_;
    const double wa = glm::dot(a, w), len = glm::length(w);
    if (!(wa > 0) || !(len > r)) return true;
    const double wp = std::sqrt(std::max(0.0, len * len - wa * wa));
    const double lower = double(c.coneCos) * wa - double(c.coneSin) * wp - r;
    // The world-space test rounds its positions to floats: edges and the eye vector are off by
    // about eps = 2^-23 of the largest coordinate, which turns the computed face normal by up to
    // 2 eps / h (h the triangle's smallest altitude in world units, at least scaleMin times the
    // object's) and the eye vector by eps / distance. Through the map to object space that angle
    // grows by at most scaleMax / scaleMin. A cluster is culled only when its every face is turned
    // away by 8 times that.
    const double coords = std::max(worldOffset_ + scaleMax_ * (glm::length(centre) + r), eyeWorld_);
    const double eps = 4 * std::ldexp(1.0, -23) * coords;
    const double h = scaleMin_ * double(c.minHeight), d = scaleMin_ * (len - r);
    if (!(h > 0) || !(d > 0)) return true;
    const double turn = (2 * eps / h + eps / d) * (scaleMax_ / scaleMin_);
    const double margin = 8 * turn + 1e-6;
    return !(lower > margin * (len + r));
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
                              ScreenVertex* screen, std::uint32_t vertexBase) const {
    if (bumpNoise_ || bumpRandom_ || !m_.colors.empty() || st_.detail) {  // the vector path has no bump, colours or tangents
        for (std::size_t k = 0; k < n; ++k) (*this)(list[k], tv[list[k] - vertexBase], var[k], screen[k]);
        return;
    }
    const VertexShadeInputs in{m_.positions.data(), m_.normals.data(), m_.uvs.data(), st_.normalFromObject,
                               st_.backSide ? -1.0f : 1.0f, gouraud_, fc_.light, o_.material,
                               float(fc_.width), float(fc_.height)};
    shadeVerticesSimd(in, list, n, tv, vertexBase, var, screen);
}

}  // namespace texview
