#pragma once
// Which objects a shadow can reach (SPEC §9). The engine lights the others whole (vis = 1, no
// cube-map lookups; engine/src/shadow.cpp), and the GL peer makes the same test before its frames
// (app/bench/glbench.cpp), so both skip the same objects.
#include <texview/scene.h>

#include <glm/glm.hpp>

#include <cstddef>
#include <vector>

namespace texview {

// An object's world bounding sphere, slightly grown (its tessellation and the bias must not matter
// at the edge), a plane's normal, and whether it is a convex primitive (a mesh is not: it may
// shadow itself). radius -1: a degenerate transform, which draws nothing and blocks nothing.
struct ShadowBound {
    glm::vec3 centre{0.0f};
    float radius = -1;
    bool plane = false;
    glm::vec3 normal{0.0f};  // a plane's
    bool convex = true;
};
ShadowBound shadowBoundOf(const Object& object);

// Whether bounds[i] may receive a shadow from a light at `light` of `radius`: false where it is
// convex (cannot shadow its own lit side) and no other bound reaches between the light's ball and
// it, nor does a plane lie across the way.
bool mayBeShadowed(const std::vector<ShadowBound>& bounds, std::size_t i, glm::vec3 light, float radius);

// By object of `scene`: 1 where no shadow can reach it (lit whole), from the scene's light.
std::vector<char> litWholeObjects(const Scene& scene);

}  // namespace texview
