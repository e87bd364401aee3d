#pragma once
// Tangent frames for surface detail (SPEC §8; the maths in docs/scene-format.md): the analytic
// dP/du of the primitives' own uv (SPEC §4), and MikkTSpace's per-vertex tangents for meshes,
// written from Mikkelsen's thesis ("Simulation of wrinkled surfaces revisited", 2008).
#include <texview/mesh.h>
#include <texview/scene.h>

namespace texview {

// Fills mesh.tangents for a mesh built by buildMesh(shape, ...): xyz the unit object-space
// dP/du, w the sign sigma with B = sigma * cross(N, T) along dP/dv.
void addAnalyticTangents(Shape shape, Mesh& mesh);

// Fills mesh.tangents with MikkTSpace's per-vertex tangents and signs. Where one vertex's corners
// fall into tangent spaces that differ (a mirrored uv seam whose sides share coordinates) the
// vertex is split, one copy a tangent space, and the indices repointed; the drawn surface is
// unchanged. Needs mesh.uvs; a mesh without them gets no tangents.
void computeMikkTangents(Mesh& mesh);

}  // namespace texview
