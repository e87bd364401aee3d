#pragma once
// True displacement (SPEC §8, height_map.mode "displace"; docs/displacement.md): the surface
// P' = P + scale * g(u, v) * N, N the object-space normal before the object's transform, cut
// into triangles as finely as render.lod_tolerance_px asks for in this view, and only where
// the view sees it. The rasterizer draws the result as a mesh; the reference (reference.cpp)
// intersects a much finer one and shades it with the surface's exact normal (evaluate()).
//
// How it is cut. The object's base mesh (a primitive's SPEC §2 mesh, a model's parts) is a
// set of patches, one per base triangle. Each patch edge gets a segment count from the edge
// alone, each patch an inner count from its own interior; the patch is a regular triangular
// grid at the inner count whose outer ring is zipped to the edges' own points (as Direct3D's
// tessellator does), so two patches that share an edge share its points exactly: no
// T-junctions. Edges and corners are welded by position, across UV seams, hard edges and a
// model's material parts, and a welded point is displaced once, from the mean of its sides'
// points, heights and normals (a mitred normal at a hard edge), so both sides of a seam move
// the same. Counts come from a bound on each element's object-space error (the chord's
// deviation from the curve, plus what the height field can do inside it: its range, or its
// largest slope times the element's size), projected at the element's nearest depth.
#include <texview/camera.h>
#include <texview/displaced.h>
#include <texview/mesh.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace texview {

// A height map's first channel, g in [0,1], sampled bilinearly with texel centres at
// (i + 0.5) / W and coordinates wrapped, as texview/texture.h samples images. Row 0 is v in [0, 1/H).
class HeightField {
public:
    HeightField(int width, int height, std::vector<float> g);
    int width() const { return width_; }
    int height() const { return height_; }
    float texel(int x, int y) const;  // wrapped
    // g and its derivatives along texture coordinates (per unit of u and of v).
    struct Sample {
        float g;
        glm::vec2 grad;
    };
    Sample sample(glm::vec2 tc) const;
    // What the bilinear surface does over the texture-coordinate box [lo, hi]: the least and
    // largest g, the largest slope (g per texel) and how far the gradient turns (the length of
    // the box its components span, g per texel): a chord h texels long over the box is off the
    // surface by at most turn * h / 4 (along a segment; h / 2 across a triangle).
    // And, for a chord shorter than a texel: the largest kinks of the bilinear surface across the
    // texel lines in the box (the jumps of dg/dx across a vertical line, of dg/dy across a
    // horizontal one: second differences of the texels) and the largest twist of a cell
    // (g00 - g10 - g01 + g11), all per texel: a lattice triangle h texels across is off the
    // surface by at most (kinkX + kinkY) * h / 4 + twist * h^2 / 4.
    struct Bounds {
        float lo = 0, hi = 0, slope = 0, turn = 0;
        float kinkX = 0, kinkY = 0, twist = 0;
    };
    Bounds bounds(glm::vec2 lo, glm::vec2 hi) const;
    float maxSlope() const { return maxSlope_; }
    // kinkX, kinkY and twist over the 2 x 2 cells from cell (cx, cy) (wrapped): what bounds()
    // gives for a box under a texel wide whose lower corner lies in that cell, in one read.
    struct Kinks {
        float kinkX, kinkY, twist;
    };
    const Kinks& kinksNear(int cx, int cy) const {
        return near_[std::size_t(wrapCell(cy, height_)) * std::size_t(width_) + std::size_t(wrapCell(cx, width_))];
    }

private:
    int width_, height_;
    std::vector<float> g_;
    // Level k: blocks of 2^k x 2^k texels (wrapped texels [bx 2^k, (bx+1) 2^k)), each the range of
    // the bilinear cells whose lower-left texel lies in it.
    struct Level {
        int w, h;
        std::vector<float> lo, hi, slope, kinkX, kinkY, twist;
        std::vector<float> gx, gy;  // per block: least and largest dg/dx, dg/dy (pairs)
    };
    std::vector<Level> levels_;
    std::vector<Kinks> near_;
    float maxSlope_ = 0;
    static int wrapCell(int i, int n) {
        const int r = i % n;
        return r < 0 ? r + n : r;
    }
};

// What is displaced: the base meshes (one per material part; a primitive has one), the shape
// they come from (the sphere and the cylinder's side are evaluated exactly from their uv), the
// height field and how it is read.
struct DisplaceSource {
    Shape shape = Shape::Mesh;
    std::vector<const Mesh*> parts;
    std::shared_ptr<const HeightField> field;
    float scale = 0.05f;
    glm::vec2 texScale{1, 1}, texOffset{0, 0};
    bool cullBackFaces = true;  // closed and one-sided: patches facing away are skipped
};

// Switches for the gallery's failure cases and the tests; the defaults are the method.
struct DisplaceOptions {
    bool weld = true;    // false: each patch displaces its own edges (seams and hard edges crack)
    bool stitch = true;  // false: each patch cuts its edges at its own inner count (T-junctions crack)
    bool cull = true;    // false: patches off screen or facing away are cut too
    int maxTriangles = 1 << 23;  // past this, the tolerance is doubled until the surface fits
};

struct DisplaceView {
    Camera camera;
    int width = 0, height = 0;
    glm::mat4 worldFromObject{1.0f};
    float tolerancePx = 0.5f;
};

struct DisplaceStats {
    std::size_t patches = 0, patchesVisible = 0, triangles = 0;
    bool rebuilt = false;        // the meshes were cut again this update
    bool levelsChanged = false;  // some count changed (what a moving camera pops on)
    float tolerancePx = 0;       // used (above the asked one when maxTriangles cut in)
};

// The surface at a point of a patch: position, the base's normal, the displaced surface's unit
// normal, shape uv.
struct DisplacedPoint {
    glm::vec3 position, baseNormal, normal;
    glm::vec2 uv;
};

class DisplacedSurface {
public:
    explicit DisplacedSurface(DisplaceSource source, DisplaceOptions options = {});
    ~DisplacedSurface();
    DisplacedSurface(const DisplacedSurface&) = delete;
    DisplacedSurface& operator=(const DisplacedSurface&) = delete;

    // Cuts the surface for this view. A view that asks for the same counts as the last keeps
    // the meshes as they are (stats().rebuilt false); the same view again costs nothing.
    const DisplaceStats& update(const DisplaceView& view);
    const DisplaceStats& stats() const;
    // By part: the displaced triangles, with the displaced surface's normals, the base's uv and
    // colours, and for each triangle the patch (base triangle, counted over all parts) it cuts.
    const std::vector<Mesh>& meshes() const;
    const std::vector<std::uint32_t>& patchOf(std::size_t part) const;
    // The exact surface of a patch at shape coordinates uv (inside or near the patch).
    DisplacedPoint evaluate(std::uint32_t patch, glm::vec2 uv) const;
    // The exact surface at barycentrics (b1, b2) of a patch's corners 2 and 3.
    DisplacedPoint evaluateAt(std::uint32_t patch, float b1, float b2) const;
    std::size_t patchCount() const;

    struct Impl;

private:
    std::unique_ptr<Impl> impl_;
};

// ---- Objects of a scene --------------------------------------------------------------------

// hasHeightSurface, drawsDisplaced: texview/displaced.h.

// Height maps read once per resolved file (an image's first channel; a 16-bit PNG at full precision).
class HeightFieldLibrary {
public:
    // nullptr and `error` set ("FILE: why") when the image cannot be read.
    std::shared_ptr<const HeightField> get(const std::string& image, const std::string& sceneDir, std::string* error);

private:
    std::map<std::string, std::shared_ptr<const HeightField>> fields_;
};

// Each displaced object's surface, kept between frames (the renderer's and the reference's).
class DisplaceCache {
public:
    DisplaceOptions options;
    // Object i of the scene cut for this view, or nullptr where it is not displaced (or its map
    // failed: `message` then says so, naming the field). tolerancePx and maxTriangles as
    // DisplaceView and DisplaceOptions.
    DisplacedSurface* update(const Scene& scene, std::size_t object, const View& view, float tolerancePx,
                             int maxTriangles, std::string* message);
    // Forgets the objects from `count` on, and those not updated since the last trim.
    void trim(std::size_t count);

private:
    struct Entry {
        std::string image;
        float scale = 0;
        glm::vec2 texScale{1}, texOffset{0};
        Shape shape = Shape::Cube;
        const void* model = nullptr;
        bool cull = true;
        int maxTriangles = 0;
        DisplaceOptions options;
        Mesh base;  // a primitive's
        std::unique_ptr<DisplacedSurface> surface;
        bool used = false;
    };
    std::map<std::size_t, Entry> entries_;
    HeightFieldLibrary fields_;
};

// The base mesh a displaced primitive is cut from: its patches (a fixed mesh, whatever its
// `segments`: the tolerance decides how finely it is cut).
Mesh displacementBase(Shape shape);

}  // namespace texview
