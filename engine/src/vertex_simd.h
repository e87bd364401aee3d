#pragma once
// The vertex stage's two passes (vertex.h) in vectors of 4, 8 or 16 vertices (SSE4, AVX2,
// AVX-512), compiled once per target by Highway and chosen at run time. Every lane performs the
// scalar functions' floating-point operations in their order, so the results are the same bits;
// simd_test.cpp checks it on every target.
#include "pipeline.h"

#include <cstddef>
#include <cstdint>

namespace texview {

// transformPositions for positions[0..n): clip and world position and the clip outcode.
void transformPositionsSimd(const glm::mat4& clipFromObject, const glm::mat4& worldFromObject,
                            const glm::vec3* positions, std::size_t n, TransformedVertex* out, unsigned* outcodes);

// cullTriangles for the nt triangles indices[3k..3k+2]: writes firstId + k for the survivors to
// survivors[0..), which has room for nt + kCullSlack, and returns their count. tv and outcodes
// hold the vertices from vertexBase on (vertex i at tv[i - vertexBase]).
constexpr std::size_t kCullSlack = 16;  // a whole vector may be stored at the end
std::size_t cullTrianglesSimd(const std::uint32_t* indices, std::size_t nt, const TransformedVertex* tv,
                              const unsigned* outcodes, std::uint32_t vertexBase, glm::vec3 eye, float outward,
                              bool closed, std::uint32_t firstId, std::uint32_t* survivors);

// What VertexShading reads for a draw without a bump at the vertices.
struct VertexShadeInputs {
    const glm::vec3* positions;
    const glm::vec3* normals;
    const glm::vec2* uvs;
    glm::mat3 normalFromObject;
    float side;                    // -1 for a two-sided plane seen from behind, else 1
    bool gouraud;
    LightingContext light;
    Material material;
    float width, height;           // the viewport, for the screen positions
};

// VertexShading for the vertices list[0..n), transformed to tv (vertex i at tv[i - vertexBase]):
// into var[k] and screen[k] for vertex list[k].
void shadeVerticesSimd(const VertexShadeInputs& in, const std::uint32_t* list, std::size_t n,
                       const TransformedVertex* tv, std::uint32_t vertexBase, Varyings* var, ScreenVertex* screen);

}  // namespace texview
