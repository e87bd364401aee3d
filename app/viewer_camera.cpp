#include "viewer_camera.h"

#include <texview/camera.h>

#include <glm/gtc/constants.hpp>
#include <glm/gtx/rotate_vector.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace texview::app {

namespace {

// Radius of the shape's [-1,1] box corners that the shape reaches.
float shapeRadius(Shape shape) {
    switch (shape) {
    case Shape::Cube: return std::sqrt(3.0f);
    case Shape::Sphere: return 1.0f;
    case Shape::Cylinder: return std::sqrt(2.0f);
    case Shape::Plane: return std::sqrt(2.0f);
    case Shape::Mesh: return std::sqrt(3.0f);  // fitted into [-1,1]^3
    }
    return 1.0f;
}

constexpr float kMinPoleDeg = 1.0f;  // keep the view direction this far from the up axis

// Angle in degrees between unit vectors a and b.
float angleDeg(glm::vec3 a, glm::vec3 b) { return glm::degrees(std::acos(std::clamp(glm::dot(a, b), -1.0f, 1.0f))); }

}  // namespace

Sphere objectBounds(const Object& object) {
    if (object.shape == Shape::Mesh) {  // about the fitted box's centre, the file's size
        const glm::mat4 world = worldFromObject(object);
        const glm::mat3 l(world);
        const float s = std::max({glm::length(l[0]), glm::length(l[1]), glm::length(l[2])});
        return {glm::vec3(world[3]), s * shapeRadius(object.shape)};
    }
    glm::vec3 s = glm::abs(object.scale);
    return {object.position, std::max({s.x, s.y, s.z}) * shapeRadius(object.shape)};
}

Sphere sceneBounds(const Scene& scene) {
    // Planes are mostly floors and walls much larger than what stands on them, so they count
    // only when the scene has nothing else.
    std::vector<Sphere> spheres;
    for (const Object& o : scene.objects)
        if (o.shape != Shape::Plane) spheres.push_back(objectBounds(o));
    if (spheres.empty())
        for (const Object& o : scene.objects) spheres.push_back(objectBounds(o));
    if (spheres.empty()) return {glm::vec3(0), 1.0f};
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const Sphere& b : spheres) {
        lo = glm::min(lo, b.centre - b.radius);
        hi = glm::max(hi, b.centre + b.radius);
    }
    Sphere all{(lo + hi) * 0.5f, 0.0f};
    for (const Sphere& b : spheres) all.radius = std::max(all.radius, glm::length(b.centre - all.centre) + b.radius);
    return all;
}

void CameraController::reset(const Camera& camera, float sceneRadius) {
    camera_ = camera;
    // Crossing the scene takes about four seconds at the default speed.
    baseSpeed_ = std::max(sceneRadius, 0.5f) * 0.5f;
    speedScale_ = 1;
}

float CameraController::speed() const { return baseSpeed_ * speedScale_; }

// Through scaledUp: a scene's up of 1e-30 or 1e20 per axis is valid, but normalize() in float
// underflows or overflows on it.
glm::vec3 CameraController::unitUp() const { return glm::normalize(scaledUp(camera_.up)); }

glm::vec3 CameraController::forward() const { return glm::normalize(camera_.target - camera_.position); }

glm::vec3 CameraController::right() const {
    return glm::normalize(glm::cross(forward(), unitUp()));
}

void CameraController::yawPitch(float yawDeg, float pitchDeg) {
    glm::vec3 up = unitUp();
    glm::vec3 f = forward();
    float dist = glm::length(camera_.target - camera_.position);
    // Positive yaw turns left (counter-clockwise about up); positive pitch looks up.
    f = glm::rotate(f, glm::radians(yawDeg), up);
    float fromUp = angleDeg(f, up);
    float clamped = std::clamp(fromUp - pitchDeg, kMinPoleDeg, 180.0f - kMinPoleDeg);
    glm::vec3 r = glm::normalize(glm::cross(f, up));
    f = glm::normalize(glm::rotate(f, glm::radians(fromUp - clamped), r));
    camera_.target = camera_.position + f * dist;
}

void CameraController::orbit(glm::vec3 pivot, float yawDeg, float pitchDeg) {
    glm::vec3 up = unitUp();
    glm::vec3 offset = camera_.position - pivot;
    float dist = glm::length(offset);
    if (dist < 1e-6f) return;
    offset = glm::rotate(offset, glm::radians(yawDeg), up);
    glm::vec3 dir = offset / dist;
    glm::vec3 r = glm::cross(-dir, up);
    if (glm::length(r) < 1e-6f) return;
    r = glm::normalize(r);
    // Rotating about r by +a moves the camera away from the up pole; keep it off both poles.
    float fromUp = angleDeg(dir, up);
    float clamped = std::clamp(fromUp + pitchDeg, kMinPoleDeg, 180.0f - kMinPoleDeg);
    offset = glm::rotate(offset, glm::radians(clamped - fromUp), r);
    camera_.position = pivot + offset;
    camera_.target = pivot;
}

void CameraController::update(const CameraInput& in, CameraMode mode, glm::vec3 pivot) {
    float factor = (in.faster ? kFasterFactor : 1.0f) * (in.slower ? kSlowerFactor : 1.0f);

    // Looking: mouse right turns right, mouse down looks down; keys turn at a fixed rate.
    float yaw = -in.lookPx.x * kLookDegPerPx + in.turn.x * kTurnDegPerS * in.dtS;
    float pitch = -in.lookPx.y * kLookDegPerPx + in.turn.y * kTurnDegPerS * in.dtS;
    if (yaw != 0 || pitch != 0) yawPitch(yaw, pitch);

    // Moving along the view direction, its right and the world up, target carried along.
    glm::vec3 move = in.move;
    if (glm::length(move) > 1) move = glm::normalize(move);
    if (move != glm::vec3(0)) {
        glm::vec3 d = right() * move.x + forward() * move.y + unitUp() * move.z;
        d *= speed() * factor * in.dtS;
        camera_.position += d;
        camera_.target += d;
    }

    if (mode == CameraMode::Orbit) {
        // Grab-the-scene orbit: dragging right swings the camera left around the pivot.
        if (in.orbitPx != glm::vec2(0)) orbit(pivot, -in.orbitPx.x * kLookDegPerPx * 2, -in.orbitPx.y * kLookDegPerPx * 2);
        if (in.wheel != 0) {
            glm::vec3 offset = camera_.position - pivot;
            float dist = std::max(glm::length(offset) * std::pow(kWheelZoomStep, in.wheel), 1e-3f);
            if (glm::length(offset) > 1e-6f) camera_.position = pivot + glm::normalize(offset) * dist;
            camera_.target = pivot;
        }
    } else if (in.wheel != 0) {
        speedScale_ = std::clamp(speedScale_ * std::pow(kWheelSpeedStep, in.wheel), 1.0f / 256, 256.0f);
    }
}

void CameraController::frame(const Sphere& sphere, float aspect) {
    float halfY = glm::radians(camera_.fovYDeg) * 0.5f;
    float halfX = std::atan(std::tan(halfY) * aspect);
    float half = std::min(halfY, halfX);
    float dist = sphere.radius / std::sin(half) * 1.05f;
    glm::vec3 f = forward();
    camera_.target = sphere.centre;
    camera_.position = sphere.centre - f * dist;
}

}  // namespace texview::app
