#pragma once
// SIMD shading kernels (shade_simd.cpp), one build per instruction set, chosen at run time.
#include "shade.h"

namespace texview {

// The kernels that exist in SIMD form: flat, Gouraud and Phong; untextured, with per-vertex
// texture coordinates interpolated perspective-correctly (any filter), or procedural; Phong also
// with the per-pixel noise bump.
enum class SimdKernel {
    FlatPlain, FlatTextured, FlatProcedural, FlatProjected,
    GouraudPlain, GouraudTextured, GouraudProcedural, GouraudProjected,
    PhongPlain, PhongTextured, PhongProcedural, PhongProjected,
    PhongPlainBump, PhongTexturedBump, PhongProceduralBump, PhongProjectedBump
};

// The SIMD kernel for a draw, or nullptr where only the scalar kernel exists (affine and
// subdivided texture coordinates, the per-pixel projections).
ShadeRunFn selectSimdShadeKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
// The same kernel over a list of pixels gathered from several rows (nullptr where there is none).
ShadePixelsFn selectSimdPixelsKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
// The same kernel over all the runs of one triangle (nullptr where there is none).
ShadeRunsFn selectSimdRunsKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
// The same kernel over msaa edge jobs of one draw state, a triangle a lane (nullptr where there is
// none: the bump, procedural and projected kernels).
ShadeLanesFn selectSimdLanesKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
// The same kernels a triangle a lane with the scalar kernel's operations, bit for bit, for the
// pixels of small triangles that would go to the scalar kernel one at a time (nullptr where there
// is none: Phong, the bump, procedural and projected kernels). They match the scalar kernel where
// exactLanesApply holds.
ShadeLanesFn selectSimdExactLanesKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);
// The vector length of the kernels the CPU runs: runs shorter than this fill no vector alone.
int simdShortRun();

// The kernels of a draw with surface detail (surface_detail.h; shade_detail_simd.cpp):
// detailShadeKernel(kind), with vector `runs` and `pixels` for an untextured draw or one with
// per-vertex texture coordinates. Those shade normal maps, bump and parallax (with the noise bump
// and the shadow lookup) in vectors and hand every other draw (maps whose levels are not powers
// of two, a triangle with no uv area) to the scalar kernel.
ShadeKernel selectSimdDetailKernel(TexKind kind);

// The vector sampler the kernels use (sample_simd-inl.h) on `count` points, for simd_test.cpp:
// count a multiple of 16; the texture's levels powers of two.
struct SampleLanes {
    const float *u, *v, *dux, *dvx, *duy, *dvy;
    int count;
};
void sampleLanes(const Texture& tex, Filter filter, int maxAnisotropy, const SampleLanes& in, glm::vec3* out);
// The kernels' shadow lookup (light.shadows) on `count` points p with interpolated normals n
// (normalised inside, as the scalar kernel does), for simd_test.cpp: out[i] must equal
// lookup.visibility(p[i], glm::normalize(n[i])) bit for bit.
struct ShadowLookup;
void shadowVisibilityLanes(const ShadowLookup& lookup, const glm::vec3* p, const glm::vec3* n, int count, float* out);
// The kernels' filtered solid texture (evalProcedural(params, p[i], footprint[i])) on
// `count` points, for simd_test.cpp: count a multiple of 16; checker, stripes and dots in vectors, the
// other functions lane by lane with the scalar code, as the kernels do.
void filteredProceduralLanes(const ProceduralParams& params, const glm::vec3* p, const ObjectFootprint* footprint,
                             int count, glm::vec3* out);

}  // namespace texview
