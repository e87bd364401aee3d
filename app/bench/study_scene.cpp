#include "study_scene.h"

#include <cmath>

namespace texview {

// SPEC §7: a grid of s x s cells, s = ceil(sqrt N), centred on the origin with integer halving.
Scene makeStudyScene(Shape shape, int count, bool textured) {
    Scene scene;
    scene.camera.position = {0, -30, 12};
    scene.camera.target = {0, 0, 0};
    scene.camera.up = {0, 0, 1};
    scene.camera.fovYDeg = 60;
    scene.camera.near = 0.1f;
    scene.camera.far = 200;
    scene.light.position = {10, -20, 30};
    scene.light.color = {1, 1, 1};
    scene.light.intensity = 1;
    scene.light.ambient = {0.1f, 0.1f, 0.1f};
    scene.render.width = 1280;
    scene.render.height = 720;
    scene.render.shading = Shading::Gouraud;
    scene.render.filter = Filter::Bilinear;

    int s = 0;
    while (s * s < count) ++s;
    const int half = s / 2;
    for (int i = 0; i < count; ++i) {
        Object o;
        o.shape = shape;
        o.segments = (shape == Shape::Sphere || shape == Shape::Cylinder) ? 32 : 4;
        o.position = {float(i % s - half) * 2.5f, float(i / s - half) * 2.5f, 0};
        o.rotationDeg = {0, 0, float((37 * i) % 360)};
        o.material.color = {0.5f + 0.5f * std::sin(float(i)), 0.5f + 0.5f * std::cos(float(i)), 0.7f};
        o.material.ka = 1;
        o.material.kd = 0.8f;
        o.material.ks = 0.5f;
        o.material.shininess = 32;
        if (textured) {
            o.texture.type = TextureType::Image;
            o.texture.image = "checker.png";
            o.texture.projection = Projection::Uv;
        }
        scene.objects.push_back(std::move(o));
    }
    return scene;
}

}  // namespace texview
