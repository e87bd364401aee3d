#pragma once
// Micro-benchmark kernels of the roofline (roofline_kernels.cpp), in Highway: compiled for SSE4,
// AVX2 and AVX-512 and chosen at run time, as the engine's kernels are.
#include <cstddef>
#include <cstdint>

namespace roofline {

// Clear: writes depth (float), triangle id (u32) and colour (RGBA8) of n pixels, 12 bytes each.
void storeLoop(float* depth, std::uint32_t* ids, std::uint32_t* color, std::size_t n);
// Resolve: reads `samples` depths and ids of each of n pixels and writes the pixel's (the sample
// 0 ones) and whether its samples agree; returns the count of edge pixels.
std::size_t resolveLoop(const float* sdepth, const std::uint32_t* sids, float* depth, std::uint32_t* ids,
                        std::size_t n, int samples);
// Texel fetch: n bilinear lookups in an RGBA8 texture (size x size, a power of two) at the
// coordinates u[i], v[i] (texels, float): four gathered texels, unpacked, weighted; the sum of
// the results is returned so nothing is dropped.
float gatherLoop(const std::uint32_t* texels, int size, const float* u, const float* v, std::size_t n);
// Vertex math: n positions (x, y, z arrays) through a 4x4 matrix to clip space, stored as x, y,
// z, w arrays, and 3 normals through a 3x3 (28 FMA or multiplies a vertex).
void vertexLoop(const float* m, const float* px, const float* py, const float* pz, float* out, std::size_t n);
// Peak FMA: `iterations` steps of 8 independent vector FMA chains; returns the lanes a vector
// holds (FLOPs = 2 * 8 * lanes * iterations).
int fmaPeak(std::size_t iterations, float* sink);
// The Highway target these run on.
const char* targetName();

}  // namespace roofline
