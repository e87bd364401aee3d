#pragma once
// The vertex stage's two passes (vertex.h) in vectors of 4, 8 or 16 vertices (SSE4, AVX2,
// AVX-512), compiled once per target by Highway and chosen at run time. Every lane performs the
// scalar functions' floating-point operations in their order, so the results are the same bits;
// simd_test.cpp checks it on every target.
#include "pipeline.h"

#include <cstddef>
#include <cstdint>

namespace texview {

// Where transformPositionsSimd also writes each vertex's screen position as setup snaps it
// (toScreen, then x * kSubpixelOne rounded to nearest even, as setupTrianglesT): x and y of
// vertex k at fixed[2k], fixed[2k + 1]; meaningful for a vertex inside the frustum (outcode 0).
// fixed nullptr: not written.
struct SnapTarget {
    std::int32_t* fixed = nullptr;
    float width = 0, height = 0;   // the viewport
};

// transformPositions for positions[0..n): clip and world position and the clip outcode.
void transformPositionsSimd(const glm::mat4& clipFromObject, const glm::mat4& worldFromObject,
                            const glm::vec3* positions, std::size_t n, TransformedVertex* out, unsigned* outcodes,
                            const SnapTarget& snap = {});

// The small-triangle test of cullTrianglesSimd: a triangle wholly inside the frustum whose
// snapped bounding box holds no pixel centre (nor a sample within `margin` of one), which
// setupRasterTriangle would refuse, is dropped with the culled ones. fixed as SnapTarget writes
// it, for the same vertices as tv (vertex i at fixed[2 (i - vertexBase)]); nullptr: no test.
// centres (one sample a pixel, margin 0): also a triangle under two pixels across whose box holds
// one pixel centre that the triangle does not cover (the rasterizer's edge functions and top-left
// rule at that centre), which setup would set up for nothing.
struct SmallTriangles {
    const std::int32_t* fixed = nullptr;
    int width = 0, height = 0;
    std::int32_t margin = 0;       // FrameConstants::sampleMargin
    bool centres = false;
};

// cullTriangles for the nt triangles indices[3k..3k+2]: writes firstId + k for the survivors to
// survivors[0..), which has room for nt + kCullSlack, and returns their count. tv and outcodes
// hold the vertices from vertexBase on (vertex i at tv[i - vertexBase]).
constexpr std::size_t kCullSlack = 16;  // a whole vector may be stored at the end
std::size_t cullTrianglesSimd(const std::uint32_t* indices, std::size_t nt, const TransformedVertex* tv,
                              const unsigned* outcodes, std::uint32_t vertexBase, glm::vec3 eye, float outward,
                              bool closed, std::uint32_t firstId, std::uint32_t* survivors,
                              const SmallTriangles& small = {});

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
