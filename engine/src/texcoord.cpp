#include "texcoord.h"

#include <algorithm>
#include <cmath>

namespace texview {

glm::vec2 boxTexcoord(glm::vec3 p, glm::vec3 n) {
    const glm::vec3 a = glm::abs(n);
    const int k = a.x >= a.y && a.x >= a.z ? 0 : a.y >= a.z ? 1 : 2;
    return {(p[(k + 1) % 3] + 1.0f) * 0.5f, (p[(k + 2) % 3] + 1.0f) * 0.5f};
}

glm::vec2 projectTexcoord(Projection projection, glm::vec3 p, glm::vec2 meshUv) {
    switch (projection) {
    case Projection::Box:
        return boxTexcoord(p, p);
    case Projection::Uv:
        return meshUv;
    case Projection::Planar:
        return {(p.x + 1.0f) * 0.5f, (p.y + 1.0f) * 0.5f};
    case Projection::Cylindrical:
        return {std::atan2(p.y, p.x) * kInvTwoPi + 0.5f, (p.z + 1.0f) * 0.5f};
    case Projection::Spherical: {
        float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
        // The centre has no direction; give it the equator rather than NaN.
        float cosA = r > 0.0f ? std::clamp(p.z / r, -1.0f, 1.0f) : 0.0f;
        return {std::atan2(p.y, p.x) * kInvTwoPi + 0.5f, std::acos(cosA) * kInvPi};
    }
    }
    return meshUv;
}

void unwrapAngular(glm::vec2 uv[3], const glm::vec3 p[3]) {
    bool pole[3];
    for (int i = 0; i < 3; ++i) pole[i] = p[i].x * p[i].x + p[i].y * p[i].y <= 1e-12f * glm::dot(p[i], p[i]);
    float lo = 2, hi = -1;
    for (int i = 0; i < 3; ++i)
        if (!pole[i]) lo = std::min(lo, uv[i].x), hi = std::max(hi, uv[i].x);
    if (hi - lo > 0.5f)
        for (int i = 0; i < 3; ++i)
            if (!pole[i] && uv[i].x < 0.5f) uv[i].x += 1.0f;
    for (int i = 0; i < 3; ++i) {
        if (!pole[i]) continue;
        float sum = 0;
        int n = 0;
        for (int j = 0; j < 3; ++j)
            if (!pole[j]) sum += uv[j].x, ++n;
        uv[i].x = n ? sum / float(n) : 0.5f;
    }
}

void triangleTexcoords(const TextureDesc& td, const glm::vec3 p[3], glm::vec2 uv[3]) {
    if (td.projection == Projection::Box) {
        // One plane for the whole triangle, chosen by its face normal: each fragment's geometric
        // normal. The map is affine in p, so perspective-correct interpolation of these
        // coordinates is the per-pixel projection, and the seams lie on triangle edges.
        const glm::vec3 n = glm::cross(p[1] - p[0], p[2] - p[0]);
        for (int i = 0; i < 3; ++i) uv[i] = boxTexcoord(p[i], n);
    } else if (td.projection != Projection::Uv) {
        for (int i = 0; i < 3; ++i) uv[i] = projectTexcoord(td.projection, p[i], uv[i]);
        if (isAngular(td.projection)) unwrapAngular(uv, p);
    }
    for (int i = 0; i < 3; ++i) uv[i] = applyScaleOffset(td, uv[i]);
}

}  // namespace texview
