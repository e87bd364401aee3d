#pragma once
// Data that flows between the stages of a frame: vertex -> clip -> raster -> shade.
#include <texview/scene.h>
#include <texview/texture.h>

#include "lighting.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <utility>
#include <vector>

namespace texview {

// Everything interpolated across a triangle. Clipping blends these linearly in clip space; the
// shade stage blends them perspective-correctly (SPEC §3 Gouraud: D and S too).
struct Varyings {
    glm::vec3 world;     // world-space position
    glm::vec3 normal;    // world-space shading normal (unit at the vertices)
    glm::vec3 object;    // object-space position, for projections and solid textures
    glm::vec2 uv;        // the shape's own parametrisation
    glm::vec3 diffuse;   // Gouraud D
    glm::vec3 specular;  // Gouraud S
};
static_assert(sizeof(Varyings) == 17 * sizeof(float), "Varyings is blended as a flat float array");

Varyings lerp(const Varyings& a, const Varyings& b, float t);

struct ClipVertex {
    glm::vec4 clip;      // clip-space position (OpenGL convention)
    Varyings var;
};

// A vertex after the vertex stage's first pass: all that culling and clipping read of it.
struct TransformedVertex {
    glm::vec4 clip;      // clip-space position (OpenGL convention)
    glm::vec3 world;     // world-space position
};

// A vertex after the perspective divide and viewport transform.
struct ScreenVertex {
    float x, y;          // pixels, y down, pixel centres at +0.5
    float z;             // window depth in [0,1]
    float invW;          // 1 / clip.w
};

// How a draw's texture coordinates are produced per pixel.
enum class TexKind { None, TriangleUv, ProjectPerPixel, Procedural };

struct DetailState;  // surface_detail.h

// Per-draw uniforms the shade stage reads, prepared once per frame from the object (the shade
// stage never reads Scene objects).
struct DrawState {
    std::int32_t objectIndex = -1;
    Material material;
    Projection projection = Projection::Uv;  // per-pixel projections
    glm::vec2 texScale{1, 1}, texOffset{0, 0};
    ProceduralParams procedural;
    float bumpAmplitude = 0, bumpFrequency = 0;
    const Texture* texture = nullptr;// image texture (nullptr for procedural)
    bool bumpPerPixel = false;       // noise bump evaluated per pixel (Phong)
    bool proceduralFilter = false;   // the solid texture and the per-pixel bump filtered over the pixel's footprint
    bool backSide = false;           // two-sided plane seen from behind: lit with -N
    // The mesh has vertex colours (Mesh::colors): under Phong the vertices' `diffuse` carries the
    // colour, which multiplies the pixel's D; under Gouraud and flat D is multiplied already.
    bool vertexColors = false;
    bool shadowed = false;           // light.shadows and a shadow may reach the draw: its kernels apply vis
    glm::mat3 normalFromObject{1.0f};
    // Surface detail (SPEC §8): set, the draw is shaded by detailShadeKernel, its vertices carry
    // their tangents in Varyings::specular (surface_detail.h), and it is lit per pixel.
    const DetailState* detail = nullptr;
};

// A triangle that reached the rasterizer, in submission order (lower object index first): what
// every shading kernel reads. Setup writes one for each triangle that covers a pixel centre, and
// on scenes of small triangles those stores are most of setup: what only some draws read lives
// in TriangleTexcoords and TriangleFlat, written only for those draws.
struct Triangle {
    // Made without zeroing: setup builds each record in place and writes every field (value
    // initialisation by emplace_back() was a quarter of setup's stores on sphere500).
    Triangle() {}
    std::uint32_t v[3];              // indices into the frame's vertex arrays
    std::uint32_t state;             // index into the frame's DrawStates
    float invW[3];                   // 1/w at the vertices, for perspective correction
    float x0, y0;                    // screen position of v[0]
    float l1x, l1y, l2x, l2y;        // screen-space gradients of barycentrics 1 and 2
    float qx, qy;                    // d(1/w)/dx and /dy, set up once, read by every run
};
static_assert(sizeof(Triangle) == 60, "every set-up triangle writes one: keep it small");

// The per-triangle texture coordinates of a draw with TexKind::TriangleUv, by triangle index.
struct TriangleTexcoords {
    TriangleTexcoords() {}           // not zeroed, as Triangle
    glm::vec2 uv[3];                 // texture coordinates, scale/offset applied, seams unwrapped
    glm::vec2 uvOverWdx, uvOverWdy;  // screen gradients of uv/w (the mip level's derivatives)
};

// The flat shading terms (centroid, face normal) of a frame shaded flat, by triangle index.
struct TriangleFlat {
    TriangleFlat() {}
    glm::vec3 diffuse, specular;
};

struct ShadowLookup;  // shadow.h

// What every stage of one frame reads: the viewport, the view transform, the light and the settings.
struct FrameConstants {
    int width = 0, height = 0, tilesX = 0;
    int samples = 1;                 // render.msaa
    std::int32_t sampleMargin = 0;   // SamplePattern::margin: how far past a pixel centre a sample lies
    glm::mat4 clipFromWorld{1.0f};
    LightingContext light{};
    const RenderSettings* settings = nullptr;
    const ShadowLookup* shadow = nullptr;  // light.shadows: the cube map's lookup (shadow.h), else none
};

// The perspective divide and viewport transform of a clip-space position inside the frustum
// (vertex_simd.cpp performs the same operations in vectors).
inline ScreenVertex toScreen(const FrameConstants& fc, const glm::vec4& clip) {
    const float invW = 1.0f / clip.w;
    const glm::vec3 ndc = glm::vec3(clip) * invW;
    return {(ndc.x * 0.5f + 0.5f) * float(fc.width), (0.5f - ndc.y * 0.5f) * float(fc.height), ndc.z * 0.5f + 0.5f,
            invW};
}

// An allocator whose resize() leaves new elements uninitialised (for records whose every field
// is written right after: zeroing them first doubles the stores).
template <class T>
struct NoInitAllocator : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = NoInitAllocator<U>;
    };
    NoInitAllocator() = default;
    template <class U>
    NoInitAllocator(const NoInitAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... A>
    void construct(U* p, A&&... a) {
        ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
};

}  // namespace texview
