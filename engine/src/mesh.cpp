#include <texview/mesh.h>

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>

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
    m.closed = false;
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

int segmentsFor(const Object& o, const View& view, const RenderSettings& /*render*/) {
    if (!o.autoSegments) return o.segments;
    if (o.shape == Shape::Cube || o.shape == Shape::Plane) return 1;  // flat faces: exact silhouette
    // Smallest n whose polygon stays within half a pixel of the circle it approximates:
    // r (1 - cos(pi/n)) <= 0.5, with r the projected radius in pixels.
    const glm::mat3 linear(worldFromObject(o));
    const float radius = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    const float dist = glm::length(o.position - view.camera.position);
    const float focalPx = 0.5f * float(view.height) / std::tan(glm::radians(view.camera.fovYDeg) * 0.5f);
    constexpr int kMin = 8, kMax = 512;
    if (dist <= radius * 1.01f) return kMax;
    const float rPx = radius * focalPx / std::sqrt(dist * dist - radius * radius);
    if (rPx <= 1.0f) return kMin;
    const int n = int(std::ceil(glm::pi<float>() / std::acos(1.0f - 0.5f / rPx)));
    return std::clamp((n + 1) / 2 * 2, kMin, kMax);
}


}  // namespace texview
