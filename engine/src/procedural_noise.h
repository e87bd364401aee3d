#pragma once
// evalProcedural (texview/texture.h) in two parts, so that the SIMD kernels can compute the
// expensive part, the lattice noise, with one pixel per lane (shade_simd.cpp) and finish each
// pixel with the scalar code: evalProcedural(params, p) is
// finishProcedural(params, p, proceduralNoise(params, p)), bit for bit.
//
// What each function reads, at q = boundLattice(p * frequency) (octaves clamped to [1, 12]):
//   marble: a = turbulence(q * 0.5, octaves), b = fbm(q * 0.75 + kMarbleCloudShift, min(octaves, 3))
//   wood:   a = fbm((q.x, q.y, q.z * 0.25), octaves), b = perlinNoise(q.x * 8, q.y * 8, q.z * 0.5, seed 0)
//   noise:  a = fbm(q, octaves)
//   checker, stripes, dots: nothing.
// perlinNoise is stb_perlin_noise3_internal with no wrap; turbulence and fbm are stb's, step for
// step, with lacunarity 2, gain 0.5 and the octave as the seed, normalised by
// 2 (1 - 2^-octaves).
#include <texview/scene.h>
#include <texview/texture.h>

#include <glm/glm.hpp>

#include <cstdint>

namespace texview {

struct ProceduralNoise {
    float a = 0, b = 0;
};

inline constexpr glm::vec3 kMarbleCloudShift(31.7f, 7.3f, 3.1f);
// The patterns' constants, shared with the SIMD kernels' form of finishProcedural.
inline constexpr float kPi = 3.14159265358979323846f;
// Cell boundaries are nudged by this many cells so that a face lying exactly on a boundary
// (a cube face at x = 1 with frequency 4) falls on one side consistently instead of flickering.
inline constexpr float kCellBias = 1.0e-3f;
inline constexpr float kWoodFall = 0.94f;  // ring phase where late wood turns back to early wood
inline constexpr float kDotEdge = 0.01f;   // half the width of a dot's soft edge, in cells

inline bool proceduralReadsNoise(ProceduralFunction f) {
    return f == ProceduralFunction::Marble || f == ProceduralFunction::Wood || f == ProceduralFunction::Noise;
}

ProceduralNoise proceduralNoise(const ProceduralParams& params, glm::vec3 p);
glm::vec3 finishProcedural(const ProceduralParams& params, glm::vec3 p, ProceduralNoise noise);

// The filtered form (issue 17 §4): evalProcedural(params, p, footprint) is
// finishProcedural(params, p, footprint, proceduralNoise(params, p, footprintCells(params, footprint))).
// `cells`: the footprint's longer side in cells of q; the octave of frequency 2^i (times the
// function's own scale of q) keeps 1 - smoothstep(kOctaveFadeStart, kOctaveFadeEnd, 2^i cells) of itself and gives way to
// its mean for the rest: 0 for fbm, kMeanAbsNoise for turbulence's |noise|. cells 0 is
// proceduralNoise(params, p), bit for bit.
float footprintCells(const ProceduralParams& params, const ObjectFootprint& footprint);
ProceduralNoise proceduralNoise(const ProceduralParams& params, glm::vec3 p, float cells);
glm::vec3 finishProcedural(const ProceduralParams& params, glm::vec3 p, const ObjectFootprint& footprint, ProceduralNoise noise);

// E|noise| and the RMS of |grad noise| (per cell) of stb_perlin's noise: 2 000 000 points at
// random in [-100, 100]^3, the seeds 0-11 (central differences of 10^-3 cells for the slope).
// An octave fades out (1 - smoothstep) between these footprints, in cells of its lattice a pixel.
inline constexpr float kOctaveFadeStart = 0.75f, kOctaveFadeEnd = 2.0f;
inline constexpr float kMeanAbsNoise = 0.2226f;
inline constexpr float kNoiseSlope = 1.2297f;

// stb_perlin's permutation and gradient-index tables (512 entries each) widened to 32 bits, for
// vector lookups. Each is its first 256 entries twice (the SIMD noise relies on it and
// simd_test.cpp checks it).
const std::int32_t* perlinPermutation();
const std::int32_t* perlinGradientIndex();

}  // namespace texview
