#pragma once
// The vertex stage: object -> world -> clip, normals through the inverse transpose, the bump at
// the vertices, Gouraud lighting per vertex (SPEC §3) and the clip outcodes.
#include <texview/mesh.h>

#include "pipeline.h"

#include <vector>

namespace texview {

// The coursework's §2.8 rough surface: a fixed random vector per vertex position (not per vertex
// index, so split seam vertices agree), reproducible from the seed.
glm::vec3 vertexRandom(glm::vec3 p, std::uint32_t seed);

// Transforms and lights every vertex of m for object o drawn with st; out and outcodes are
// resized to the mesh's vertex count.
void transformVertices(const FrameConstants& fc, const Object& o, const Mesh& m, const glm::mat4& worldFromObj,
                       const DrawState& st, std::vector<ClipVertex>& out, std::vector<unsigned>& outcodes);

}  // namespace texview
