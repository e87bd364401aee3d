#pragma once
// The min/max pyramid of a cube shadow map (SPEC §9, docs/scene-format.md "PCSS"): PCSS reads it
// to find in a few texels whether a region of the map holds no blocker (lit), only blockers
// (umbra), and how near the light its nearest blocker is (how far it can reach). The engine
// builds it with the map (engine/src/shadow.cpp); the GL peers build it with these functions from
// the faces they drew and read it in their shaders, so both read the same texels.
#include <cstddef>
#include <vector>

namespace texview {

// Level l >= 1 of a face of R x R texels has side ceil(R / 2^l) (each level halves the one below,
// rounding up); its texel (i, j) holds the least and the greatest depth of level l-1's texels
// (2i .. 2i+1, 2j .. 2j+1) that exist, so of level 0's texels [i 2^l, (i+1) 2^l) x [j 2^l, (j+1) 2^l)
// within the face. Levels run 1 .. levels, the last 1 x 1.
struct ShadowPyramid {
    int resolution = 0;
    int levels = 0;
    int side[16] = {};    // by level; side[0] = R
    int offset[16] = {};  // by level: where face 0's texel (0, 0) is, in texel pairs
    // The least depth of the whole map (its six top texels' least), which bounds how far any
    // blocker can reach.
    float least = 0;
    // Level l, face f, texel (i, j): minMax[2 (offset[l] + (f side[l] + j) side[l] + i)] the least,
    // + 1 the greatest.
    std::vector<float> minMax;
    std::size_t at(int level, int face, int i, int j) const {
        return 2 * (std::size_t(offset[level]) +
                    (std::size_t(face) * std::size_t(side[level]) + std::size_t(j)) * std::size_t(side[level]) + std::size_t(i));
    }
};

// Sizes `p` for faces of `resolution` texels a side (keeping minMax's memory when it fits).
void layoutShadowPyramid(ShadowPyramid& p, int resolution);
// Fills face `face` of every level from the depth texels of that face, depth[j * R + i].
void buildShadowPyramidFace(ShadowPyramid& p, int face, const float* depth);
// Sets p.least once every face is built.
void finishShadowPyramid(ShadowPyramid& p);

// The smallest level l >= 1 at which the texels [i0, i1] x [j0, j1] of level 0 fall in at most 2 x 2
// of its texels: the least l with max(i1 - i0, j1 - j0) < 2^l (at most p.levels).
int shadowPyramidLevel(const ShadowPyramid& p, int i0, int i1, int j0, int j1);

}  // namespace texview
