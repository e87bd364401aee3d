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
    std::vector<glm::vec3> colors;  // empty, or one linear RGB per vertex that multiplies the material colour
    // Empty, or per vertex the unit object-space tangent dP/du (xyz) and the sign sigma (w) of
    // B = sigma * cross(N, T): texview/tangents.h, SPEC §8.
    std::vector<glm::vec4> tangents;
    std::vector<std::uint32_t> indices;
    bool closed = true;                // closed meshes are back-face culled
    std::size_t triangleCount() const { return indices.size() / 3; }
};

// How finely a shape is cut: `segments` around a sphere or cylinder (and across each face of a
// cube or plane), and `rows` along the cylinder's axis. A fixed count has one row, the SPEC §2
// mesh; "auto" adds rows where an error along the axis (lighting, a bump, affine texture
// coordinates) needs them. Other shapes ignore `rows`.
struct Tessellation {
    int segments = 1;
    int rows = 1;
    friend bool operator==(Tessellation a, Tessellation b) { return a.segments == b.segments && a.rows == b.rows; }
    friend bool operator<(Tessellation a, Tessellation b) {
        return a.segments != b.segments ? a.segments < b.segments : a.rows < b.rows;
    }
};

Mesh buildMesh(Shape shape, int segments, int rows = 1);

// Tessellation an object is drawn with in this view: its own `segments`, or for "auto" the level
// chosen from its projected error in pixels.
Tessellation segmentsFor(const Object& object, const View& view, const RenderSettings& render);

// Triangles a tessellation of `shape` has, without building it.
std::size_t triangleCount(Shape shape, Tessellation tessellation);
// The same for an object: for a mesh, the triangles of level tessellation.segments.
std::size_t triangleCount(const Object& object, Tessellation tessellation);

// The level of a mesh object's model drawn in this view: 0 ("full", or no model) up to its
// coarsest (texview/model.h). segmentsFor gives it as Tessellation{level, 1}.
std::size_t meshLevelFor(const Object& object, const View& view, float tolerancePx);

// Every object's tessellation for one frame: segmentsFor each. The "auto"
// objects on screen may together ask for more triangles than the frame has pixels to show
// (facets under a pixel: 500 flat-shaded spheres would ask for 15 M); past
// kAutoTrianglesPerPixel per pixel they are all coarsened together, the tolerance doubled
// until they fit, and `tolerancePx` says what was used. The budget is at least
// kMinAutoTriangles (a whole object counts, on screen or not: a near-cut sphere of a million
// triangles shows a small part of them on a small frame) and at most kMaxAutoTriangles (about
// 2 GB of triangle records on a large frame).
inline constexpr float kAutoTrianglesPerPixel = 4;
inline constexpr double kMinAutoTriangles = double(1 << 21), kMaxAutoTriangles = double(1 << 23);
double autoTriangleBudget(const View& view);
struct FrameTessellation {
    std::vector<Tessellation> objects;
    std::vector<char> counted;  // the auto objects on screen, which the budget counts
    float tolerancePx = 0;
};
// Fills `out`, reusing its storage (a steady frame allocates nothing).
void tessellateFrame(const Scene& scene, const View& view, FrameTessellation& out);
inline FrameTessellation tessellateFrame(const Scene& scene, const View& view) {
    FrameTessellation out;
    tessellateFrame(scene, view, out);
    return out;
}

// Tessellation beyond which one object's mesh would outgrow a frame's memory.
int maxSegments(Shape shape);

// Radius of the shape's object-space bounding sphere about the origin.
float boundingRadius(Shape shape);

// Closed shapes show only their outward side and are back-face culled; the plane is two-sided.
inline bool isClosed(Shape shape) { return shape != Shape::Plane; }

// Where one object stands in a frame: what the rasterizer and the GL peer (texview bench --gl)
// both derive from it before drawing, computed in one place so that they draw the same thing.
struct Placement {
    glm::mat4 worldFromObject{1.0f};
    glm::mat3 normalFromObject{1.0f};  // inverse transpose of the linear part
    float det = 1;                     // of the linear part: < 0 mirrors (the winding flips)
    bool backSide = false;             // a two-sided shape seen from behind: lit with -N
    bool visible = false;              // not degenerate (det != 0) and its bounding sphere meets the view volume
};
Placement placeObject(const Object& object, const Frustum& frustum, glm::vec3 eye);

}  // namespace texview
