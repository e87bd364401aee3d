#pragma once
// SPEC §3 in one place: the Blinn-Phong terms D (ambient + diffuse) and S (specular). The vertex
// stage calls it per vertex (Gouraud), setup per face (flat), the shade stage per pixel (Phong).
#include <texview/scene.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace texview {

struct LightingContext {
    glm::vec3 lightPosition;
    glm::vec3 lightRadiance;         // colour * intensity
    glm::vec3 ambient;
    glm::vec3 eye;
};

struct LightTerms {
    glm::vec3 diffuse;
    glm::vec3 specular;
};

// x^y for x in [0,1], y >= 0, as exp2(y log2 x) with short polynomials: absolute error below
// 1e-6 (relative 2e-5 for y up to 1000), far under one 8-bit step, without a libm call.
[[gnu::always_inline]] inline float powUnit(float x, float y) {
    if (!(x > 0)) return y == 0 ? 1.0f : 0.0f;
    // log2 x = e + log2 m, m in [sqrt(1/2), sqrt(2)); log2 m = 2/ln2 atanh((m-1)/(m+1)).
    std::uint32_t bits;
    std::memcpy(&bits, &x, 4);
    int e = int((bits >> 23) & 0xff) - 127;
    bits = (bits & 0x7fffffu) | 0x3f800000u;
    float m;
    std::memcpy(&m, &bits, 4);
    if (m > 1.41421356f) m *= 0.5f, ++e;
    const float t = (m - 1) / (m + 1), t2 = t * t;
    const float log2m = t * (2.88539008f + t2 * (0.961796694f + t2 * (0.577078016f + t2 * 0.412198585f)));
    const float z = std::min(y * (float(e) + log2m), 127.0f);  // x may round a hair above 1
    if (z < -126) return 0;
    // 2^z = 2^i 2^f with i = round(z), f in [-1/2, 1/2].
    const float fi = std::nearbyint(z);
    const float f = (z - fi) * 0.693147181f;
    const float p = 1 + f * (1 + f * (0.5f + f * (0.166666667f + f * (0.0416666667f + f * (0.00833333333f + f * 0.00138888889f)))));
    const std::uint32_t scale = std::uint32_t(int(fi) + 127) << 23;
    float s;
    std::memcpy(&s, &scale, 4);
    return p * s;
}

// normalize(d), or `fallback` where d is zero (a light or eye exactly on the point), not NaN.
[[gnu::always_inline]] inline glm::vec3 unitOr(glm::vec3 d, glm::vec3 fallback) {
    const float dd = glm::dot(d, d);
    return dd > 0 ? d * glm::inversesqrt(dd) : fallback;
}

// SPEC §3, with P and N in world space and N unit length. A light or eye exactly at P counts as
// straight along N (the limit from outside the surface).
[[gnu::always_inline]] inline LightTerms blinnPhong(const LightingContext& lc, const Material& m, glm::vec3 p, glm::vec3 n) {
    const glm::vec3 l = unitOr(lc.lightPosition - p, n);
    const glm::vec3 v = unitOr(lc.eye - p, n);
    const float nl = glm::dot(n, l);
    LightTerms t;
    t.diffuse = m.ka * lc.ambient + m.kd * glm::max(nl, 0.0f) * lc.lightRadiance;
    t.specular = glm::vec3(0);
    if (nl > 0) {
        const glm::vec3 h = unitOr(l + v, n);
        t.specular = m.ks * powUnit(glm::max(glm::dot(n, h), 0.0f), m.shininess) * lc.lightRadiance;
    }
    return t;
}

}  // namespace texview
