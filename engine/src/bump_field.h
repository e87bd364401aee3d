#pragma once
// Constants of the noise bump field (SPEC §6), shared by its scalar form (procedural.cpp) and the
// lane-parallel form in the SIMD kernels (shade_simd.cpp), which must agree bit for bit.
#include <glm/glm.hpp>

#include <cstdint>

namespace texview::bump {

// hashLattice(x, y, z): x * kHashX ^ y * kHashY ^ z * kHashZ, then an integer finaliser.
inline constexpr std::uint32_t kHashX = 0x8da6b343u, kHashY = 0xd8163841u, kHashZ = 0xcb1ab31fu;
inline constexpr std::uint32_t kFinalMul1 = 0x7feb352du, kFinalMul2 = 0x846ca68bu;

// Perlin's 12 cube-edge directions, four repeated to make 16, indexed by the hash's low 4 bits.
inline constexpr float kGradients[16][3] = {{1, 1, 0},  {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}, {1, 0, 1},  {-1, 0, 1},
                                            {1, 0, -1}, {-1, 0, -1}, {0, 1, 1}, {0, -1, 1},  {0, 1, -1}, {0, -1, -1},
                                            {1, 1, 0},  {-1, 1, 0},  {0, -1, 1}, {0, -1, -1}};

// Two octaves; the second is shifted so the lattice zeros of the two don't coincide.
inline constexpr glm::vec3 kOctaveShift(17.31f, 5.13f, 9.77f);
inline constexpr float kNorm = 1.0f / 1.5f;
// Lattice coordinates (the bump's and the solid textures') are clamped to +-kMaxLattice, where
// float-to-int stays defined.
inline constexpr float kMaxLattice = float(1 << 18);

}  // namespace texview::bump
