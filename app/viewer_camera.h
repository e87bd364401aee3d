#pragma once
// The viewer's camera controls: a fly camera (Unity/Unreal style) and an orbit around a pivot.
// Pure maths on texview::Camera; the window code turns keys and mouse motion into CameraInput.
#include <texview/scene.h>

#include <glm/glm.hpp>

namespace texview::app {

enum class CameraMode { Fly, Orbit };

struct CameraInput {
    float dtS = 0;
    glm::vec3 move{0};          // keys: x right, y forward, z up; each in [-1,1]
    glm::vec2 turn{0};          // keys: x yaw left, y pitch up; each in [-1,1]
    glm::vec2 lookPx{0};        // mouse motion while looking (right button), pixels
    glm::vec2 orbitPx{0};       // mouse motion while orbiting (left drag), pixels
    float wheel = 0;            // scroll notches this frame
    bool faster = false;        // Shift
    bool slower = false;        // Alt
};

// Bounding sphere of an object in world space (of its [-1,1]^3 shape box).
struct Sphere {
    glm::vec3 centre{0};
    float radius = 1;
};
Sphere objectBounds(const Object& object);
// Of every object but planes (floors, walls), unless the scene has only planes.
Sphere sceneBounds(const Scene& scene);

class CameraController {
public:
    // Starts from a scene camera; speeds scale with the scene's radius.
    void reset(const Camera& camera, float sceneRadius);

    // One frame of input. In orbit mode the left drag and the wheel act on `pivot`.
    void update(const CameraInput& input, CameraMode mode, glm::vec3 pivot);
    // Puts the sphere in the middle of the view at a distance where it fills most of it.
    void frame(const Sphere& sphere, float aspect);

    const Camera& camera() const { return camera_; }
    void setCamera(const Camera& camera) { camera_ = camera; }

    // Units per second with the current wheel setting, before Shift/Alt.
    float speed() const;
    float baseSpeed() const { return baseSpeed_; }
    float& speedScale() { return speedScale_; }
    glm::vec3 forward() const;
    glm::vec3 unitUp() const;
    glm::vec3 right() const;

    static constexpr float kLookDegPerPx = 0.15f;
    static constexpr float kTurnDegPerS = 90.0f;
    static constexpr float kFasterFactor = 4.0f;
    static constexpr float kSlowerFactor = 0.25f;
    static constexpr float kWheelSpeedStep = 1.25f;  // speed factor per notch
    static constexpr float kWheelZoomStep = 0.85f;   // orbit distance factor per notch

private:
    void yawPitch(float yawDeg, float pitchDeg);
    void orbit(glm::vec3 pivot, float yawDeg, float pitchDeg);

    Camera camera_;
    float baseSpeed_ = 1;
    float speedScale_ = 1;
};

}  // namespace texview::app
