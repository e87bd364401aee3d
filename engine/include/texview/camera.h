#pragma once
// SPEC §1: view = lookAt(position, target, up); projection = perspective(fovY, width/height, near, far)
// in OpenGL clip space. Pixel (0,0) is the top-left pixel; NDC y = +1 is the top row.
//
//            | f/aspect  0       0             0          |
//   clip  =  |   0       f       0             0          | * view,   f = 1 / tan(fovY / 2)
//            |   0       0  (far+near)/(near-far)  2 far near/(near-far) |
//            |   0       0      -1             0          |
#include <texview/scene.h>

#include <glm/glm.hpp>

namespace texview {

// What a frame looks through: the camera and the image size in pixels. The renderer takes it
// apart from the scene, so a viewer can fly its own camera without writing into the scene.
struct View {
    Camera camera;
    int width = 1280, height = 720;
};
inline View viewOf(const Scene& scene) { return {scene.camera, scene.render.width, scene.render.height}; }

// lookAt with the camera's up scaled by scaledUp(), so any up the validator accepts works in float.
glm::mat4 viewFromWorld(const Camera& camera);
// `up` times the power of two that brings its largest component into [0.5,1). The validator
// checks up in double; in float its squared length underflows at 1e-30 and overflows at 1e20,
// and lookAt or normalize() then give NaN. A power of two is exact, so an ordinary up gives the
// same matrix bit for bit and no render changes.
glm::vec3 scaledUp(glm::vec3 up);
glm::mat4 clipFromView(const Camera& camera, float aspect);
glm::mat4 clipFromWorld(const Camera& camera, int width, int height);

// The six planes of the view volume of a clip-from-world matrix (Gribb-Hartmann), for
// whole-object culling: a bounding sphere wholly outside one plane is off screen.
class Frustum {
public:
    explicit Frustum(const glm::mat4& clipFromWorld);
    bool outside(glm::vec3 centre, float radius) const;

private:
    glm::vec4 plane_[6];
};

// Pixel position (x right, y down, pixel centres at +0.5) of a world point; w <= 0 means behind.
glm::vec4 projectToScreen(const Camera& camera, int width, int height, glm::vec3 world);

}  // namespace texview
