#pragma once
// The vertex stage: object -> world -> clip, normals through the inverse transpose, the bump at
// the vertices, Gouraud lighting per vertex (SPEC §3) and the clip outcodes.
#include <texview/mesh.h>

#include "pipeline.h"
#include "vertex_simd.h"

#include <vector>

namespace texview {

// The coursework's §2.8 rough surface: a fixed random vector per vertex position (not per vertex
// index, so split seam vertices agree), reproducible from the seed.
glm::vec3 vertexRandom(glm::vec3 p, std::uint32_t seed);

// The vertex stage runs in two passes, so that no work goes into a vertex that only back faces
// or off-screen triangles use (half of a closed shape's vertices):
// 1. transformPositions, every vertex: clip and world position and the clip outcode, all that
//    culling reads. out and outcodes are resized to the mesh's vertex count.
// 2. VertexShading, only the vertices of triangles that survive culling: the shading normal
//    (with the bump), the texture coordinates, for Gouraud the lighting, and the screen position,
//    written straight into the slots of the batch's vertex arrays that the vertex is given.
void transformPositions(const FrameConstants& fc, const Mesh& m, const glm::mat4& worldFromObj,
                        std::vector<TransformedVertex>& out, std::vector<unsigned>& outcodes);
// The same for the vertices [begin, end) into out[0..) and outcodes[0..), and where snap.fixed
// is given their snapped screen positions into it (vertex_simd.h, SnapTarget).
void transformPositions(const glm::mat4& clipFromObject, const glm::mat4& worldFromObj, const Mesh& m,
                        std::uint32_t begin, std::uint32_t end, TransformedVertex* out, unsigned* outcodes,
                        const SnapTarget& snap = {});

// Culling, between the two passes: a triangle survives unless one clip plane has all three of its
// vertices outside, or its mesh is closed and it faces away from the eye (outward is -1 under a
// mirroring transform, which flips the winding).
bool triangleSurvives(const std::uint32_t idx[3], const TransformedVertex* tv, const unsigned* outcodes,
                      glm::vec3 eye, float outward, bool closed);
// The indices of m's surviving triangles, in order, into survivors: in vectors (vertex_simd.h),
// with triangleSurvives' floating-point operations in its order.
void cullTriangles(const Mesh& m, const TransformedVertex* tv, const unsigned* outcodes, glm::vec3 eye, float outward,
                   std::vector<std::uint32_t>& survivors);

// Culling a mesh's clusters (MeshCluster) before any vertex work, for one view: its clip-from-object
// transform (any view: the camera's, a shadow map face's), the eye and the draw's back-face sign.
// A cluster is culled only where per-triangle culling and the rasterizer would draw none of its
// triangles: outside the view volume widened by kClusterMarginPx pixels (whatever the clip
// planes' guard band keeps there covers no sample), or, for a closed mesh, every face turned away
// from the eye by more than the rounding of the per-triangle test in world space can turn it
// (the cone and the bounding sphere, in object space, in double). cluster_test.cpp checks it
// against per-triangle culling over many views.
inline constexpr double kClusterMarginPx = 2;
class ClusterCuller {
public:
    // outward as triangleSurvives takes it (-1 where the transform mirrors, flipped again for a
    // back-face draw); cullBackFaces for a closed mesh.
    ClusterCuller(const glm::mat4& clipFromWorld, const glm::mat4& worldFromObject, glm::vec3 eyeWorld, float outward,
                  bool cullBackFaces, int width, int height);
    bool visible(const MeshCluster& c) const;

private:
    double plane_[6][4];   // the widened view volume's planes in object space, inside >= 0
    glm::dvec3 eye_;       // object space
    double side_ = 1;      // +1: faces whose normals look away from the eye are culled; -1 the other way
    bool backFaces_ = true;
    double worldOffset_ = 0, scaleMax_ = 1, scaleMin_ = 1, eyeWorld_ = 0;
};

class VertexShading {
public:
    VertexShading(const FrameConstants& fc, const Object& o, const Mesh& m, const DrawState& st);
    // Mesh vertex i, transformed to tv: its varyings and its screen position (toScreen; not
    // meaningful for a vertex outside the frustum, which only clipped triangles read).
    void operator()(std::size_t i, const TransformedVertex& tv, Varyings& var, ScreenVertex& screen) const;
    // The same for the vertices list[0..n), into var[k] and screen[k] for vertex list[k]: in
    // vectors (vertex_simd.h) unless the draw has a bump at the vertices.
    // tv holds the vertices from vertexBase on (vertex i at tv[i - vertexBase]).
    void shadeList(const std::uint32_t* list, std::size_t n, const TransformedVertex* tv, Varyings* var,
                   ScreenVertex* screen, std::uint32_t vertexBase = 0) const;

private:
    const FrameConstants& fc_;
    const Object& o_;
    const Mesh& m_;
    const DrawState& st_;
    bool bumpNoise_, bumpRandom_, gouraud_;
};

}  // namespace texview
