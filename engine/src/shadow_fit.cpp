// render.shadow.resolution "auto": the cube map's resolution fitted to the receivers' footprint on
// screen (texview/shadow_fit.h; docs/scene-format.md "Shadows" and docs/shadows.md say why).
#include <texview/shadow_fit.h>

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>

namespace texview {

namespace {

constexpr int kFitRays = 9;  // 9 x 9 rays through the frame, its corners and edges included

float majorAxisDistance(glm::vec3 d) { return std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)}); }

}  // namespace

float shadowTexelFit(const Scene& scene, const View& view, const std::vector<ShadowBound>& bounds,
                     const std::vector<char>* receivers) {
    const Camera& cam = view.camera;
    const float tanHalf = std::tan(glm::radians(0.5f * cam.fovYDeg));
    const float aspect = float(view.width) / float(std::max(1, view.height));
    if (!(tanHalf > 0) || !std::isfinite(tanHalf)) return 0;
    const glm::mat4 worldFromView = glm::inverse(viewFromWorld(cam));
    const glm::vec3 eye = cam.position;
    const glm::vec3 forward = glm::vec3(worldFromView * glm::vec4(0, 0, -1, 0));  // unit: a rigid view
    const glm::vec3 light = scene.light.position;
    const float near = std::max(cam.near, 1e-6f);
    // One texel per pixel at P: 2 z / R = 2 d tan(fovY / 2) / H.
    const float perDepth = float(view.height) / tanHalf;
    float best = 0;
    const auto sample = [&](glm::vec3 p, float depth) {
        if (!(depth >= near)) depth = near;
        const float r = majorAxisDistance(p - light) * perDepth / depth;
        if (std::isfinite(r)) best = std::max(best, r);
    };
    // A ray through NDC (x, y), scaled so that its view depth grows by 1 a unit of t.
    const auto ray = [&](int i, int j) {
        const float x = -1 + 2 * float(i) / float(kFitRays - 1), y = -1 + 2 * float(j) / float(kFitRays - 1);
        return glm::vec3(worldFromView * glm::vec4(x * tanHalf * aspect, y * tanHalf, -1, 0));
    };
    for (std::size_t k = 0; k < scene.objects.size() && k < bounds.size(); ++k) {
        if (receivers && k < receivers->size() && !(*receivers)[k]) continue;
        const ShadowBound& b = bounds[k];
        if (b.radius < 0) continue;
        if (b.plane) {
            // The rays that meet the plane's rectangle, |x|, |y| <= 1 at z = 0 in object space.
            const glm::mat4 objectFromWorld = glm::inverse(worldFromObject(scene.objects[k]));
            const glm::vec3 o = glm::vec3(objectFromWorld * glm::vec4(eye, 1));
            for (int j = 0; j < kFitRays; ++j)
                for (int i = 0; i < kFitRays; ++i) {
                    const glm::vec3 dir = ray(i, j);
                    const glm::vec3 d = glm::vec3(objectFromWorld * glm::vec4(dir, 0));
                    if (d.z == 0) continue;
                    const float t = -o.z / d.z;
                    if (!(t >= near)) continue;
                    const glm::vec3 q = o + t * d;
                    if (std::fabs(q.x) <= 1 && std::fabs(q.y) <= 1) sample(eye + t * dir, t);
                }
            continue;
        }
        // Any other receiver: its bounding sphere, nearer than its surface (a finer fit, never a
        // coarser one). The camera inside it: the surface may be as near as the near plane.
        const glm::vec3 oc = eye - b.centre;
        const float c = glm::dot(oc, oc) - b.radius * b.radius;
        if (c <= 0) {
            sample(eye + near * forward, near);
            continue;
        }
        for (int j = 0; j < kFitRays; ++j)
            for (int i = 0; i < kFitRays; ++i) {
                const glm::vec3 dir = ray(i, j);
                const float a = glm::dot(dir, dir), h = glm::dot(dir, oc);
                const float disc = h * h - a * c;
                if (disc < 0) continue;
                const float t = (-h - std::sqrt(disc)) / a;
                if (t >= near) sample(eye + t * dir, t);
            }
        // A receiver smaller than the rays' spacing: the sphere's point nearest the camera, where
        // its centre is in view.
        const float depth = glm::dot(b.centre - eye, forward);
        if (depth < near) continue;
        const glm::vec3 v = glm::vec3(viewFromWorld(cam) * glm::vec4(b.centre, 1));
        if (std::fabs(v.x) > -v.z * tanHalf * aspect || std::fabs(v.y) > -v.z * tanHalf) continue;
        const glm::vec3 p = b.centre + glm::normalize(oc) * b.radius;
        sample(p, glm::dot(p - eye, forward));
    }
    return best;
}

float autoShadowTarget(const Scene& scene, const View& view, const std::vector<ShadowBound>& bounds,
                       const std::vector<char>* receivers) {
    return shadowTexelFit(scene, view, bounds, receivers) * float(std::max(1, scene.render.shadow.kernel));
}

int autoShadowResolution(float wanted, int previous) {
    if (!(wanted > 0)) return previous > 0 ? previous : 1024;
    const float fit = std::clamp(wanted, float(kMinAutoShadowResolution), float(kMaxAutoShadowResolution));
    if (previous > 0 && fit < 2.0f * float(previous) && fit > 0.5f * float(previous)) return previous;
    const int r = 1 << int(std::lround(std::log2(fit)));
    return std::clamp(r, kMinAutoShadowResolution, kMaxAutoShadowResolution);
}

int shadowResolutionFor(const Scene& scene, const View& view) {
    if (!scene.render.shadow.autoResolution) return scene.render.shadow.resolution;
    std::vector<ShadowBound> bounds;
    for (const Object& o : scene.objects) bounds.push_back(shadowBoundOf(o));
    std::vector<char> receivers(bounds.size());
    for (std::size_t i = 0; i < bounds.size(); ++i)
        receivers[i] = mayBeShadowed(bounds, i, scene.light.position, scene.light.radius);
    return autoShadowResolution(autoShadowTarget(scene, view, bounds, &receivers), 0);
}

}  // namespace texview
