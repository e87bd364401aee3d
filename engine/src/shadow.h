#pragma once
// Shadows from the point light (SPEC §9): an omnidirectional cube shadow map, rendered depth only
// by its own small rasterizer on the frame's worker threads, cached until the light or a caster
// changes, and looked up per pixel with a constant, slope-scaled and normal-offset bias, PCF or
// rotated Poisson taps, and PCSS for a light of radius > 0. docs/scene-format.md "Shadows" gives
// every formula; the GL peer (bench --gl, tools/plain_gl) follows that text.
#include <texview/camera.h>
#include <texview/scene.h>
#include <texview/shadow_pyramid.h>
#include <texview/shadow_reach.h>

#include <glm/glm.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace texview {

class WorkerPool;

// The six faces in OpenGL's cube-map order (+X, -X, +Y, -Y, +Z, -Z) and orientation (the GL
// spec's table 8.19): for a direction d on face f, ma = dot(d, kCubeAxis[f]) > 0,
// sc = dot(d, kCubeS[f]), tc = dot(d, kCubeT[f]), s = (sc/ma + 1)/2, t = (tc/ma + 1)/2.
extern const glm::vec3 kCubeAxis[6], kCubeS[6], kCubeT[6];

// PCSS's taps (PCF): the points (i, j) of the 7 x 7 grid within the disc i^2 + j^2 <= 10, in rows
// (j, then i, ascending), with their distance from the centre. The search steps them by hs / 3
// (reaching hs along the axes); the filter by hp sqrt(pi / 37), so that the 37 taps sample the
// disc of radius hp at its area.
struct PcssTap {
    float i, j, length;
};
inline constexpr int kPcssTapCount = 37;
inline constexpr PcssTap kPcssTaps[kPcssTapCount] = {
    {-1, -3, 3.1622777f}, {0, -3, 3.0000000f}, {1, -3, 3.1622777f}, {-2, -2, 2.8284271f}, {-1, -2, 2.2360680f},
    {0, -2, 2.0000000f}, {1, -2, 2.2360680f}, {2, -2, 2.8284271f}, {-3, -1, 3.1622777f}, {-2, -1, 2.2360680f},
    {-1, -1, 1.4142136f}, {0, -1, 1.0000000f}, {1, -1, 1.4142136f}, {2, -1, 2.2360680f}, {3, -1, 3.1622777f},
    {-3, 0, 3.0000000f}, {-2, 0, 2.0000000f}, {-1, 0, 1.0000000f}, {0, 0, 0.0000000f}, {1, 0, 1.0000000f},
    {2, 0, 2.0000000f}, {3, 0, 3.0000000f}, {-3, 1, 3.1622777f}, {-2, 1, 2.2360680f}, {-1, 1, 1.4142136f},
    {0, 1, 1.0000000f}, {1, 1, 1.4142136f}, {2, 1, 2.2360680f}, {3, 1, 3.1622777f}, {-2, 2, 2.8284271f},
    {-1, 2, 2.2360680f}, {0, 2, 2.0000000f}, {1, 2, 2.2360680f}, {2, 2, 2.8284271f}, {-1, 3, 3.1622777f},
    {0, 3, 3.0000000f}, {1, 3, 3.1622777f}};
inline constexpr float kPcssSpacing = 0.2913896f;  // sqrt(pi / 37)
// The min/max pyramid's passes before the search (each may end the lookup or shrink the search).
inline constexpr int kPcssPasses = 2;

struct CubeCoord {
    int face;
    float sc, tc, ma;  // ma > 0: the major-axis distance
};
// The face of direction d: the largest |d_i|, ties to the lower axis (x before y before z).
CubeCoord cubeCoord(glm::vec3 d);

// The depth image: per face R x R texels, texel (i, j) at depth[(face * R + j) * R + i], each the
// nearest caster's major-axis distance (+inf where none).
struct ShadowCube {
    int resolution = 0;
    glm::vec3 light{0};
    float near = 0, far = 0;
    std::vector<float> depth;
    // The min/max pyramid of the faces (shadow_pyramid.h), built with the map when the light has
    // a radius (PCSS reads it); levels 0: none (hard shadows never read it).
    ShadowPyramid pyramid;
    float texel(int face, int i, int j) const {
        return depth[(std::size_t(face) * std::size_t(resolution) + std::size_t(j)) * std::size_t(resolution) + std::size_t(i)];
    }
    // The stored depth in direction d (nearest texel).
    float lookup(glm::vec3 d) const;
};

// What the shade stage carries to look the map up: the map and the settings.
struct ShadowLookup {
    const ShadowCube* cube = nullptr;
    ShadowSettings settings;
    float radius = 0;  // light.radius: > 0 is PCSS
    // The light's visible share at world point p with unit surface normal n (interpolated,
    // before any normal map), in [0,1].
    float visibility(glm::vec3 p, glm::vec3 n) const;
};

// The cube map of a scene, rendered again only when what it depends on changes: the light's
// position, the resolution (for "auto", fitted to the view with hysteresis: texview/shadow_fit.h),
// and every object's shape, tessellation, transform and model.
class ShadowCache {
public:
    // Makes the map current for `scene` seen through `view` (which only "auto" reads) on
    // `threads` threads of `pool`. Returns true when it rendered (false: the cached map still holds).
    bool update(const Scene& scene, const View& view, WorkerPool& pool, int threads);
    const ShadowCube& cube() const { return cube_; }
    int renders() const { return renders_; }  // maps rendered so far
    double lastMs() const { return lastMs_; } // the last render's time
    std::size_t triangles() const { return triangles_; }
    // Whether object i may receive a shadow from a light of `radius`: false where no other
    // object's bounding volume reaches between the light and it and it is a convex primitive
    // (which cannot shadow its own lit side), so that its vis is 1 everywhere. Kept with the map.
    bool mayBeShadowed(std::size_t object, float radius);
    void clear();

private:
    void buildPyramid(WorkerPool& pool, int threads);  // cube_.pyramid from cube_.depth
    std::vector<char> receivers_;    // by object: mayBeShadowed, for receiversRadius_
    float receiversRadius_ = -1;
    std::vector<ShadowBound> bounds_;  // by object: shadowBoundOf
    std::vector<double> key_;
    std::vector<const void*> models_;
    std::vector<double> keyScratch_;          // update()'s key of this frame
    std::vector<const void*> modelsScratch_;
    ShadowCube cube_;
    int renders_ = 0;
    bool pyramidCurrent_ = false;  // cube_.pyramid is of the map as it is now
    double lastMs_ = 0;
    std::size_t triangles_ = 0;
    std::vector<glm::vec3> world_;  // scratch: every caster triangle's three corners, world space
    struct FaceTriangle {
        float x[3], y[3], iw[3];  // texel coordinates (x along s, y along t) and 1/ma
    };
    std::vector<FaceTriangle> faceTriangles_[6];
};

// The caster tessellation of an object in the shadow map: its own segments, 32 for "auto"
// (a view-independent choice, so that a fly-through does not re-render the map).
int shadowCasterSegments(const Object& object);

// The map's faces as one image, 4R x 3R in the usual cross layout (+Y above, -Y below the
// row -X +Z +X -Z), the depth linear from near (white) to far (black), no caster dark red.
struct Image;
Image shadowFacesImage(const ShadowCube& cube, int maxSide = 1024);

}  // namespace texview
