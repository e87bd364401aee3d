#pragma once
// Shapes of SPEC §2 as indexed triangle meshes in object space. Triangles wind counter-clockwise
// seen from outside. Hard edges (cube edges, cylinder rims) have split vertices.
#include <texview/camera.h>
#include <texview/scene.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace texview {

struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec2> uvs;        // the shape's own parametrisation (SPEC §4)
    std::vector<std::uint32_t> indices;
    bool closed = true;                // closed meshes are back-face culled
    std::size_t triangleCount() const { return indices.size() / 3; }
};

Mesh buildMesh(Shape shape, int segments);

// Tessellation an object is drawn with in this view: its own `segments`, or for "auto" the level
// chosen from its projected error in pixels.
int segmentsFor(const Object& object, const View& view, const RenderSettings& render);

// Tessellation beyond which one object's mesh would outgrow a frame's memory.
int maxSegments(Shape shape);

// Radius of the shape's object-space bounding sphere about the origin.
float boundingRadius(Shape shape);

}  // namespace texview
