#include <texview/mesh.h>
#include <texview/tangents.h>

#include <texview/model.h>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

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

// Radius 1, z in [-1,1], the side cut into `rows` along z; the side and each cap have their own
// vertices so the rims stay hard.
Mesh cylinder(int segments, int rows) {
    Mesh m;
    const int n = segments;
    for (int j = 0; j <= n; ++j) {
        const float b = glm::two_pi<float>() * float(j) / float(n);
        const glm::vec3 radial{std::cos(b), std::sin(b), 0};
        const float u = float(j) / float(n);
        for (int i = 0; i <= rows; ++i) {
            const float v = float(i) / float(rows);
            addVertex(m, radial + glm::vec3(0, 0, 2 * v - 1), radial, {u, v});
        }
    }
    const auto at = [&](int j, int i) { return std::uint32_t(j * (rows + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < rows; ++i) {
            addTriangle(m, at(j, i), at(j + 1, i), at(j + 1, i + 1));
            addTriangle(m, at(j, i), at(j + 1, i + 1), at(j, i + 1));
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
    case Shape::Mesh: return std::sqrt(3.0f);  // fitted into [-1,1]^3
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

Mesh buildMesh(Shape shape, int segments, int rows) {
    Mesh m;
    switch (shape) {
    case Shape::Sphere: m = sphere(std::max(3, segments)); break;
    case Shape::Cylinder: m = cylinder(std::max(3, segments), std::max(1, rows)); break;
    case Shape::Cube: m = cube(std::max(1, segments)); break;
    case Shape::Plane: m = plane(std::max(1, segments)); break;
    case Shape::Mesh: return m;  // a model's levels are loaded, not built (texview/model.h)
    }
    addAnalyticTangents(shape, m);  // SPEC §8's frame, dP/du of the shape's own uv
    return m;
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
    case Shape::Cube:
    case Shape::Mesh:  // the box it is fitted into: never farther than the mesh, so never coarser
        p = glm::clamp(q, glm::vec3(-1), glm::vec3(1));
        break;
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
// bounds c, and c gives the segment count. Flat shading holds one colour per facet, a
// first-order error: the lighting is shifted by up to c / 2 whatever L is, so under it the
// facet itself may be only 2 * tolerance pixels across (on screen, so a far object stays cheap).
// A cylinder is straight along its axis: its rows answer only the terms that do not come from
// its curvature.
Tessellation segmentsFor(const Object& o, const View& view, const RenderSettings& render) {
    if (o.shape == Shape::Mesh) return {int(meshLevelFor(o, view, render.lodTolerancePx)), 1};
    if (!o.autoSegments) return {o.segments, 1};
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
    const bool lit = o.material.kd > 0 || o.material.ks > 0;

    // 1 / L for each error the tessellation controls (0: that error does not shrink with it):
    // `around` the curved direction (or across a flat face), `along` a cylinder's axis.
    float around = 0, along = 0;
    const auto both = [&](float inverseFeature) {
        around = std::max(around, inverseFeature);
        along = std::max(along, inverseFeature);
    };
    // Silhouette; a texture shifts across an oblique facet by a few sagittas (3: measured on the
    // 500 textured spheres of SPEC §7, where 2 left auto 3.6 dB under 32 segments, docs/study.md).
    if (curved) around = (textured ? 3.0f : 1.0f) / radius;
    if (render.shading == Shading::Gouraud && lit) {
        // Lighting interpolated linearly: the highlight is about 1/sqrt(shininess) radians wide,
        // on a curved surface radius/sqrt(shininess); on a flat one the view direction (and so
        // the half vector) turns over about twice the distance to the eye.
        const float sharp = o.material.ks > 0 ? std::sqrt(std::max(1.0f, o.material.shininess)) : 1.0f;
        around = std::max(around, sharp * ((curved ? 1.0f / radius : 0.0f) + 1.0f / (2.0f * d)));
        along = std::max(along, sharp / (2.0f * d));
        // A bump lit per vertex: its bumps are about 1/frequency object units across.
        if (o.bump.amplitude > 0) {
            around = std::max(around, 4.0f * o.bump.frequency / radius);
            along = std::max(along, 4.0f * o.bump.frequency / glm::length(linear[2]));
        }
    }
    // Affine coordinates: only an image reads per-vertex coordinates (a solid texture reads the
    // interpolated point, which perspective-corrects as every varying does).
    if (render.textures && o.texture.type == TextureType::Image && render.texcoords == TexCoordMode::Affine)
        both(2.0f / d);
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
            if (cut * focalPx / near > render.lodTolerancePx) around = std::max(around, 1.0f / cut);
        }
    }

    // The largest facet, world units, that keeps each error under the tolerance:
    // c^2 / 8 * inverseFeature * f / d <= tolerance, and under flat shading c * f / d <= 2 * tolerance.
    const bool flat = render.shading == Shading::Flat && lit;
    const auto maxFacet = [&](float inverseFeature) {
        float c = inverseFeature > 0 ? std::sqrt(8.0f * render.lodTolerancePx * d / (inverseFeature * focalPx))
                                     : std::numeric_limits<float>::infinity();
        if (flat) c = std::min(c, 2.0f * render.lodTolerancePx * d / focalPx);
        return std::max(c, 1e-9f);
    };
    const auto levelFor = [](float wanted, const int* levels, int count) {
        for (int i = 0; i < count; ++i)
            if (float(levels[i]) >= wanted) return levels[i];
        return levels[count - 1];
    };
    // The facet across the segments: the circumference over n around a curved shape, the side over n on a flat face.
    const float span = curved ? glm::two_pi<float>() * radius : 2.0f * radius;
    Tessellation t;
    t.segments = curved ? levelFor(span / maxFacet(around), kCurvedLevels, int(std::size(kCurvedLevels)))
                        : levelFor(span / maxFacet(around), kFlatLevels, int(std::size(kFlatLevels)));
    if (o.shape == Shape::Cylinder)
        t.rows = levelFor(2.0f * glm::length(linear[2]) / maxFacet(along), kFlatLevels, int(std::size(kFlatLevels)));
    return t;
}

// A mesh's level (SPEC §5, docs/scene-format.md): "full" is level 0, the file; "auto" the
// coarsest whose error (meshoptimizer's bound on the distance between the level's surface and
// the file's, object units) projects under the tolerance from the nearest point of the box the
// model is fitted into, as the primitives' sagitta does. Only the surface's error is weighed:
// a level keeps the file's normals and texture coordinates at the vertices it keeps.
std::size_t meshLevelFor(const Object& o, const View& view, float tolerancePx) {
    if (!o.autoSegments || !o.model) return 0;
    const glm::mat4 worldFromObj = worldFromObject(o);
    const glm::mat3 linear(worldFromObj);
    const float scale = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    const float focalPx = 0.5f * float(view.height) / std::tan(glm::radians(view.camera.fovYDeg) * 0.5f);
    const float d = std::max(std::max(view.camera.near, 1e-6f), nearestDistance(o, worldFromObj, view.camera.position));
    return modelLevelFor(*o.model, scale, d, focalPx, tolerancePx);
}

std::size_t triangleCount(const Object& o, Tessellation t) {
    if (o.shape != Shape::Mesh) return triangleCount(o.shape, t);
    if (!o.model || o.model->levels.empty()) return 0;
    return o.model->levels[std::min(std::size_t(std::max(0, t.segments)), o.model->levels.size() - 1)].triangles;
}

std::size_t triangleCount(Shape shape, Tessellation t) {
    const std::size_t n = std::size_t(std::max(t.segments, shape == Shape::Sphere || shape == Shape::Cylinder ? 3 : 1));
    switch (shape) {
    case Shape::Sphere: return 2 * n * std::max<std::size_t>(2, n / 2) - 2 * n;  // one triangle per pole quad
    case Shape::Cylinder: return 2 * n * std::size_t(std::max(1, t.rows)) + 2 * n;
    case Shape::Cube: return 12 * n * n;
    case Shape::Plane: return 2 * n * n;
    case Shape::Mesh: break;  // triangleCount(object, tessellation)
    }
    return 0;
}

double autoTriangleBudget(const View& view) {
    return std::clamp(double(kAutoTrianglesPerPixel) * double(view.width) * double(view.height), kMinAutoTriangles,
                      kMaxAutoTriangles);
}

void tessellateFrame(const Scene& scene, const View& view, FrameTessellation& out) {
    out.objects.resize(scene.objects.size());
    out.counted.resize(scene.objects.size());
    const Frustum frustum(clipFromWorld(view.camera, view.width, view.height));
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
        out.counted[i] = scene.objects[i].autoSegments && placeObject(scene.objects[i], frustum, view.camera.position).visible;
    const double budget = autoTriangleBudget(view);
    RenderSettings rs = scene.render;
    for (int attempt = 0;; ++attempt) {
        double autoTriangles = 0;
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            const Object& o = scene.objects[i];
            Tessellation& t = out.objects[i];
            t = segmentsFor(o, view, rs);  // the renderer caps it at maxSegments, and says so
            if (out.counted[i])
                autoTriangles += double(triangleCount(o, {std::min(t.segments, maxSegments(o.shape)), t.rows}));
        }
        // Each doubling about halves a curved level and quarters the triangles: a few suffice.
        if (autoTriangles <= budget || attempt == 16) break;
        rs.lodTolerancePx *= 2;
    }
    out.tolerancePx = rs.lodTolerancePx;
}

}  // namespace texview
