#pragma once
// SIMD shading kernels (shade_simd.cpp), one build per instruction set, chosen at run time.
#include "shade.h"

namespace texview {

// The kernels that exist in SIMD form: flat, Gouraud and Phong, untextured or with per-vertex
// texture coordinates interpolated perspective-correctly, any filter.
enum class SimdKernel { FlatPlain, FlatTextured, GouraudPlain, GouraudTextured, PhongPlain, PhongTextured };

// The SIMD kernel for a draw, or nullptr where only the scalar kernel exists (affine and
// subdivided texture coordinates, per-pixel projections, procedural textures, Phong with the
// per-pixel bump).
ShadeRunFn selectSimdShadeKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel);

}  // namespace texview
