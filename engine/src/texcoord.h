#pragma once
// Texture coordinates in one place (SPEC §4): the projections (declared with the public texture
// API), seam unwrapping for the angular ones, and scale/offset. The setup stage uses them per
// vertex of a triangle; the shade stage per pixel, where a coordinate difference that crosses the
// seam is wrapped with wrapDelta.
#include <texview/scene.h>
#include <texview/texture.h>

#include <glm/glm.hpp>

#include <cmath>

namespace texview {

// Keeps u continuous across the u = 0/1 seam of an angular projection, and gives a pole vertex
// (where the angle is undefined) the mean u of the other two. p are the object-space points.
void unwrapAngular(glm::vec2 uv[3], const glm::vec3 p[3]);

// The texture coordinates of one triangle's vertices for a per-vertex (TriangleUv) draw:
// projected from the object-space points unless the projection is Uv, seams unwrapped, then
// scale/offset applied. uv holds the mesh's coordinates on entry.
void triangleTexcoords(const TextureDesc& td, const glm::vec3 p[3], glm::vec2 uv[3]);

// The angular projections' scales (u = atan2 / 2 pi + 1/2, v = acos / pi), shared with the
// SIMD kernels' form of projectTexcoord.
inline constexpr float kInvTwoPi = 1.0f / (2.0f * 3.14159265358979323846f);
inline constexpr float kInvPi = 1.0f / 3.14159265358979323846f;

// Wraps a coordinate difference across the u = 0/1 seam of the angular projections.
inline float wrapDelta(float d) { return d - std::round(d); }

}  // namespace texview
