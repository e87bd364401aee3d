#pragma once
// Rays against a loaded mesh for the reference caster (reference.cpp): a bounding-volume
// hierarchy over one Mesh's triangles, in object space. The one boundary the reference's mesh
// truth goes through, so that another tracer (Embree, issue 18 §4) can take its place.
#include <texview/mesh.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <limits>
#include <vector>

namespace texview {

struct MeshHit {
    double t = std::numeric_limits<double>::infinity();
    std::uint32_t triangle = 0;
    double b1 = 0, b2 = 0;  // barycentrics of the triangle's second and third vertices
};

class MeshBvh {
public:
    explicit MeshBvh(const Mesh& mesh);
    // The nearest front-facing triangle (counter-clockwise seen from the ray's origin, as the
    // rasterizer keeps them) the ray o + t d meets with t > 0; false when none.
    bool intersect(glm::dvec3 o, glm::dvec3 d, MeshHit& hit) const;
    const Mesh& mesh() const { return *mesh_; }

private:
    struct Node {
        glm::vec3 lo, hi;
        std::uint32_t first, count;  // count 0: an inner node, its left child next, its right at first
    };
    std::uint32_t build(std::uint32_t begin, std::uint32_t end);
    const Mesh* mesh_;
    std::vector<Node> nodes_;
    std::vector<std::uint32_t> order_;  // triangle indices, leaves' ranges
};

// The intersection the reference calls: the nearest hit of the ray on `bvh`'s mesh.
inline bool intersectMesh(const MeshBvh& bvh, glm::dvec3 o, glm::dvec3 d, MeshHit& hit) { return bvh.intersect(o, d, hit); }

// Barycentrics (b1, b2) of point q in the plane of the mesh's triangle: how texture coordinates and
// normals are read at points near a hit (the reference's ray footprint).
glm::dvec2 barycentricAt(const Mesh& mesh, std::uint32_t triangle, glm::dvec3 q);

}  // namespace texview
