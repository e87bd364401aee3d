#include <texview/mesh.h>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>

namespace texview {
namespace {

void addVertex(Mesh& m, glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
    m.positions.push_back(p);
    m.normals.push_back(n);
    m.uvs.push_back(uv);
}

void addTriangle(Mesh& m, std::uint32_t a, std::uint32_t b, std::uint32_t c) {
    m.indices.insert(m.indices.end(), {a, b, c});
}

// x = sin a cos b, y = sin a sin b, z = cos a; rows of a from the north pole, columns of b.
Mesh sphere(int segments) {
    Mesh m;
    const int nb = segments, na = std::max(2, segments / 2);
    for (int i = 0; i <= na; ++i) {
        const float a = glm::pi<float>() * float(i) / float(na);
        for (int j = 0; j <= nb; ++j) {
            const float b = glm::two_pi<float>() * float(j) / float(nb);
            glm::vec3 p{std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a)};
            if (i == 0 || i == na) p = {0, 0, i == 0 ? 1.0f : -1.0f};
            addVertex(m, p, p, {float(j) / float(nb), float(i) / float(na)});
        }
    }
    const auto at = [&](int i, int j) { return std::uint32_t(i * (nb + 1) + j); };
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) {
            // d/da x d/db points outward, so (00,10,11) and (00,11,01) wind counter-clockwise outside.
            if (i != na - 1) addTriangle(m, at(i, j), at(i + 1, j), at(i + 1, j + 1));
            if (i != 0) addTriangle(m, at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
    return m;
}

// Radius 1, z in [-1,1]; the side and each cap have their own vertices so the rims stay hard.
Mesh cylinder(int segments) {
    Mesh m;
    const int n = segments;
    for (int j = 0; j <= n; ++j) {
        const float b = glm::two_pi<float>() * float(j) / float(n);
        const glm::vec3 radial{std::cos(b), std::sin(b), 0};
        const float u = float(j) / float(n);
        addVertex(m, radial + glm::vec3(0, 0, -1), radial, {u, 0});
        addVertex(m, radial + glm::vec3(0, 0, 1), radial, {u, 1});
    }
    for (int j = 0; j < n; ++j) {
        const std::uint32_t b0 = 2 * j, t0 = b0 + 1, b1 = b0 + 2, t1 = b0 + 3;
        addTriangle(m, b0, b1, t1);
        addTriangle(m, b0, t1, t0);
    }
    for (float z : {1.0f, -1.0f}) {
        const glm::vec3 normal{0, 0, z};
        const std::uint32_t centre = std::uint32_t(m.positions.size());
        addVertex(m, {0, 0, z}, normal, {0.5f, 0.5f});
        for (int j = 0; j < n; ++j) {
            const float b = glm::two_pi<float>() * float(j) / float(n);
            const glm::vec3 p{std::cos(b), std::sin(b), z};
            addVertex(m, p, normal, {(p.x + 1) / 2, (p.y + 1) / 2});
        }
        for (int j = 0; j < n; ++j) {
            const std::uint32_t a = centre + 1 + j, b = centre + 1 + (j + 1) % n;
            if (z > 0) addTriangle(m, centre, a, b);
            else addTriangle(m, centre, b, a);
        }
    }
    return m;
}

// A segments x segments grid on the face whose normal is +-axis k, spanned by axes (k+1)%3, (k+2)%3.
void cubeFace(Mesh& m, int k, float sign, int segments) {
    const int ax = (k + 1) % 3, ay = (k + 2) % 3;
    glm::vec3 normal{0, 0, 0};
    normal[k] = sign;
    const std::uint32_t base = std::uint32_t(m.positions.size());
    for (int j = 0; j <= segments; ++j)
        for (int i = 0; i <= segments; ++i) {
            const float s = -1 + 2 * float(i) / float(segments), t = -1 + 2 * float(j) / float(segments);
            glm::vec3 p;
            p[k] = sign;
            p[ax] = s;
            p[ay] = t;
            addVertex(m, p, normal, {(s + 1) / 2, (t + 1) / 2});
        }
    const auto at = [&](int i, int j) { return base + std::uint32_t(j * (segments + 1) + i); };
    for (int j = 0; j < segments; ++j)
        for (int i = 0; i < segments; ++i) {
            // e_ax x e_ay = e_k: counter-clockwise seen from outside on the + face, mirrored on the - face.
            if (sign > 0) {
                addTriangle(m, at(i, j), at(i + 1, j), at(i + 1, j + 1));
                addTriangle(m, at(i, j), at(i + 1, j + 1), at(i, j + 1));
            } else {
                addTriangle(m, at(i, j), at(i + 1, j + 1), at(i + 1, j));
                addTriangle(m, at(i, j), at(i, j + 1), at(i + 1, j + 1));
            }
        }
}

Mesh cube(int segments) {
    Mesh m;
    for (int k = 0; k < 3; ++k) {
        cubeFace(m, k, 1, segments);
        cubeFace(m, k, -1, segments);
    }
    return m;
}

Mesh plane(int segments) {
    Mesh m;
    cubeFace(m, 2, 1, segments);
    for (auto& p : m.positions) p.z = 0;
    m.closed = isClosed(Shape::Plane);
    return m;
}

}  // namespace

float boundingRadius(Shape shape) {
    switch (shape) {
    case Shape::Cube: return std::sqrt(3.0f);
    case Shape::Sphere: return 1.0f;
    default: return std::sqrt(2.0f);  // cylinder (rim), plane (corner)
    }
}

Placement placeObject(const Object& object, const Frustum& frustum, glm::vec3 eye) {
    Placement p;
    p.worldFromObject = worldFromObject(object);
    const glm::mat3 linear(p.worldFromObject);
    p.det = glm::determinant(linear);
    if (p.det == 0) return p;  // flattened to nothing: no pixel, and no inverse to light it with
    const glm::vec3 centre(p.worldFromObject[3]);
    const float scaleBound = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    if (frustum.outside(centre, boundingRadius(object.shape) * scaleBound)) return p;  // off screen: no work
    p.visible = true;
    p.normalFromObject = glm::inverseTranspose(linear);
    if (!isClosed(object.shape)) p.backSide = glm::dot(p.normalFromObject * glm::vec3(0, 0, 1), eye - centre) < 0;
    return p;
}

Mesh buildMesh(Shape shape, int segments) {
    switch (shape) {
    case Shape::Sphere: return sphere(std::max(3, segments));
    case Shape::Cylinder: return cylinder(std::max(3, segments));
    case Shape::Cube: return cube(std::max(1, segments));
    case Shape::Plane: return plane(std::max(1, segments));
    }
    return {};
}

// Tessellation beyond which one object's mesh would outgrow a frame's memory (about 16M
// triangles): validate() refuses more (docs/scene-format.md lists the caps), so the renderer's own cap
// only guards scenes built in code that skipped validation.
int maxSegments(Shape shape) {
    switch (shape) {
    case Shape::Cube: return 1024;
    case Shape::Plane: return 2048;
    default: return 4096;
    }
}

namespace {

// Distance from `eye` to the nearest point of the object's solid (0 inside), world units. The
// nearest point is found in object space and mapped back, exact for uniform scales.
float nearestDistance(const Object& o, const glm::mat4& worldFromObj, glm::vec3 eye) {
    const glm::vec3 q = glm::vec3(glm::inverse(worldFromObj) * glm::vec4(eye, 1));
    glm::vec3 p = q;
    switch (o.shape) {
    case Shape::Sphere:
        if (glm::length(q) > 1) p = glm::normalize(q);
        break;
    case Shape::Cylinder: {
        const float r = std::sqrt(q.x * q.x + q.y * q.y);
        if (r > 1) p.x /= r, p.y /= r;
        p.z = std::clamp(q.z, -1.0f, 1.0f);
        break;
    }
    case Shape::Cube: p = glm::clamp(q, glm::vec3(-1), glm::vec3(1)); break;
    case Shape::Plane: p = {std::clamp(q.x, -1.0f, 1.0f), std::clamp(q.y, -1.0f, 1.0f), 0}; break;
    }
    return glm::length(glm::vec3(worldFromObj * glm::vec4(p, 1)) - eye);
}

// The tessellations "auto" picks from: about 1.4x apart, so a moving camera steps through a few
// cached meshes per shape instead of building one per frame.
constexpr int kCurvedLevels[] = {8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512, 768, 1024};
constexpr int kFlatLevels[] = {1, 2, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64, 96, 128};

}  // namespace

// "auto" (SPEC §2, docs/study.md): the smallest level whose projected error stays under
// render.lod_tolerance_px. A facet of world size c across a surface feature of size L (the
// radius of curvature, the width of a highlight, the length over which perspective bends a
// texture) is wrong by about c^2 / (8 L) in world units: the sagitta of the silhouette, the
// shift of the texture and of the interpolated normal across the facet. Seen from the nearest
// point of the surface (d, at least the near plane: close-ups and near cuts), that is
// c^2 / (8 L) * f / d pixels, f the focal length in pixels; the smallest L of the terms that apply
// bounds c, and c gives the segment count.
int segmentsFor(const Object& o, const View& view, const RenderSettings& render) {
    if (!o.autoSegments) return o.segments;
    const bool curved = o.shape == Shape::Sphere || o.shape == Shape::Cylinder;
    const glm::mat4 worldFromObj = worldFromObject(o);
    const glm::mat3 linear(worldFromObj);
    // Size of the curved direction (the radius about z) and of the whole object, world units.
    const float radius = curved ? std::max(glm::length(linear[0]), glm::length(linear[1]))
                                : std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    const float focalPx = 0.5f * float(view.height) / std::tan(glm::radians(view.camera.fovYDeg) * 0.5f);
    const float near = std::max(view.camera.near, 1e-6f);
    const float d = std::max(near, nearestDistance(o, worldFromObj, view.camera.position));
    const bool textured = render.textures && o.texture.type != TextureType::None;

    // 1 / L for each error the tessellation controls (0: that error does not shrink with it).
    float inverseFeature = 0;
    // Silhouette; a texture shifts across an oblique facet by a few sagittas (3: measured on the
    // 500 textured spheres of SPEC §7, where 2 left auto 3.6 dB under 32 segments, docs/study.md).
    if (curved) inverseFeature = (textured ? 3.0f : 1.0f) / radius;
    if (render.shading == Shading::Gouraud) {
        // Lighting interpolated linearly: the highlight is about 1/sqrt(shininess) radians wide,
        // on a curved surface radius/sqrt(shininess); on a flat one the view direction (and so
        // the half vector) turns over about twice the distance to the eye.
        const float sharp = o.material.ks > 0 ? std::sqrt(std::max(1.0f, o.material.shininess)) : 1.0f;
        inverseFeature = std::max(inverseFeature, sharp * ((curved ? 1.0f / radius : 0.0f) + 1.0f / (2.0f * d)));
        // A bump lit per vertex: its bumps are about 1/frequency object units across.
        if (o.bump.amplitude > 0) inverseFeature = std::max(inverseFeature, 4.0f * o.bump.frequency / radius);
    }
    if (textured && render.texcoords == TexCoordMode::Affine) inverseFeature = std::max(inverseFeature, 2.0f / d);
    if (curved) {
        // The near plane cuts a curved shape along a curve much tighter than the shape: on a sphere
        // a circle of radius sqrt(R^2 - p^2), p the plane's distance from the centre. It is drawn
        // as the chords of the facets it crosses, at depth `near`, so that radius is a feature too
        // (unless the whole cut is under the tolerance on screen).
        const glm::vec3 forward = glm::normalize(view.camera.target - view.camera.position);
        const float bound = boundingRadius(o.shape) *
                            std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
        const float p = glm::dot(glm::vec3(worldFromObj[3]) - view.camera.position, forward) - near;
        if (std::fabs(p) < bound) {
            const float cut = std::sqrt(bound * bound - p * p);
            if (cut * focalPx / near > render.lodTolerancePx) inverseFeature = std::max(inverseFeature, 1.0f / cut);
        }
    }

    const int* levels = curved ? kCurvedLevels : kFlatLevels;
    const int count = curved ? int(std::size(kCurvedLevels)) : int(std::size(kFlatLevels));
    if (inverseFeature <= 0) return levels[0];
    // c^2 / 8 * inverseFeature * f / d <= tolerance.
    const float maxFacet = std::sqrt(8.0f * render.lodTolerancePx * d / (inverseFeature * focalPx));
    // The facet across the segments: the circumference over n around a curved shape, the side over n on a flat face.
    const float span = curved ? glm::two_pi<float>() * radius : 2.0f * radius;
    const float wanted = span / std::max(maxFacet, 1e-9f);
    for (int i = 0; i < count; ++i)
        if (float(levels[i]) >= wanted) return levels[i];
    return levels[count - 1];
}

}  // namespace texview
