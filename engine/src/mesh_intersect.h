#pragma once
// Rays against a loaded mesh for the reference caster (reference.cpp): Embree's bounding-volume
// hierarchy (libembree-dev, embree3) over one Mesh's triangles, in object space, built once per
// mesh. The one boundary the reference's mesh truth goes through.
#include <texview/mesh.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <limits>
#include <memory>

namespace texview {

struct MeshHit {
    double t = std::numeric_limits<double>::infinity();
    std::uint32_t triangle = 0;
    double b1 = 0, b2 = 0;  // barycentrics of the triangle's second and third vertices
};

class MeshBvh {
public:
    // Builds Embree's scene over `mesh`'s triangles (copied: Embree wants its own padded buffers);
    // `mesh` must outlive the MeshBvh.
    // With cullBackFaces false (a two-sided mesh, drawsTwoSided) a ray meets triangles from both sides.
    explicit MeshBvh(const Mesh& mesh, bool cullBackFaces = true);
    ~MeshBvh();
    MeshBvh(const MeshBvh&) = delete;
    MeshBvh& operator=(const MeshBvh&) = delete;
    // The nearest front-facing triangle (counter-clockwise seen from the ray's origin, as the
    // rasterizer keeps them) the ray o + t d meets with t > 0; false when none. Robust mode: a
    // ray through an edge or a vertex shared by triangles meets one of them, never slips between.
    // Thread-safe.
    bool intersect(glm::dvec3 o, glm::dvec3 d, MeshHit& hit) const;
    const Mesh& mesh() const { return *mesh_; }

private:
    struct Impl;
    const Mesh* mesh_;
    std::unique_ptr<Impl> impl_;
};

// The intersection the reference calls: the nearest hit of the ray on `bvh`'s mesh.
inline bool intersectMesh(const MeshBvh& bvh, glm::dvec3 o, glm::dvec3 d, MeshHit& hit) { return bvh.intersect(o, d, hit); }

// Barycentrics (b1, b2) of point q in the plane of the mesh's triangle: how texture coordinates and
// normals are read at points near a hit (the reference's ray footprint).
glm::dvec2 barycentricAt(const Mesh& mesh, std::uint32_t triangle, glm::dvec3 q);

// The mesh's surface at barycentrics (b1, b2) of a triangle: the point, the vertex normals and
// texture coordinates interpolated (the normal normalised), and the triangle's own unit normal
// (counter-clockwise side).
struct MeshPoint {
    glm::dvec3 position{0};
    glm::vec3 normal{0, 0, 1};
    glm::vec2 uv{0};
    glm::vec3 faceNormal{0, 0, 1};
    glm::vec3 color{1, 1, 1};  // Mesh::colors interpolated, white without them
};
MeshPoint meshPointAt(const Mesh& mesh, std::uint32_t triangle, double b1, double b2);

}  // namespace texview
