#include <texview/camera.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace texview {

glm::vec3 scaledUp(glm::vec3 up) {
    const float largest = std::max({std::fabs(up.x), std::fabs(up.y), std::fabs(up.z)});
    if (largest == 0 || !std::isfinite(largest)) return up;
    int exponent = 0;
    std::frexp(largest, &exponent);
    return {std::ldexp(up.x, -exponent), std::ldexp(up.y, -exponent), std::ldexp(up.z, -exponent)};
}

glm::mat4 viewFromWorld(const Camera& c) { return glm::lookAt(c.position, c.target, scaledUp(c.up)); }

glm::mat4 clipFromView(const Camera& c, float aspect) {
    return glm::perspective(glm::radians(c.fovYDeg), aspect, c.near, c.far);
}

glm::mat4 clipFromWorld(const Camera& c, int width, int height) {
    return clipFromView(c, float(width) / float(height)) * viewFromWorld(c);
}

Frustum::Frustum(const glm::mat4& m) {
    const glm::mat4 t = glm::transpose(m);
    for (int i = 0; i < 3; ++i) {
        plane_[2 * i] = t[3] + t[i];
        plane_[2 * i + 1] = t[3] - t[i];
    }
}

bool Frustum::outside(glm::vec3 centre, float radius) const {
    for (const glm::vec4& p : plane_)
        if (glm::dot(glm::vec3(p), centre) + p.w < -radius * glm::length(glm::vec3(p))) return true;
    return false;
}

glm::vec4 projectToScreen(const Camera& c, int width, int height, glm::vec3 world) {
    const glm::vec4 clip = clipFromWorld(c, width, height) * glm::vec4(world, 1);
    if (clip.w <= 0) return {0, 0, 0, clip.w};
    const glm::vec3 ndc = glm::vec3(clip) / clip.w;
    return {(ndc.x * 0.5f + 0.5f) * float(width), (0.5f - ndc.y * 0.5f) * float(height), ndc.z * 0.5f + 0.5f, clip.w};
}

}  // namespace texview
