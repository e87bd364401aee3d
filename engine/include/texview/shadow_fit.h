#pragma once
// render.shadow.resolution "auto" (docs/scene-format.md "Shadows", an extension of SPEC §9): the
// cube map's resolution fitted to the on-screen size of a shadow texel at the receivers nearest
// the camera. The engine's shadow cache uses it with hysteresis between frames; the GL peer
// (app/bench/glbench.cpp) asks for the same resolution of a single view.
#include <texview/camera.h>
#include <texview/scene.h>
#include <texview/shadow_reach.h>

#include <cstddef>
#include <vector>

namespace texview {

// "auto" picks a power of two in [kMinAutoShadowResolution, kMaxAutoShadowResolution] (2048: six
// faces of 16 MiB, 96 MiB, a quarter of the 4096 cap's 384).
constexpr int kMinAutoShadowResolution = 256, kMaxAutoShadowResolution = 2048;

// The resolution at which one texel of the map (footprint 2 z / R at major-axis distance z from
// the light) covers one pixel of `view` at the receivers nearest the camera: the largest
// z(P) · H / (d(P) · tan(fovY / 2)) over sample points P (d the view depth), not rounded or
// clamped; 0 where no receiver is in view. The points: where 9 × 9 rays through the frame hit
// each receiver (a plane's rectangle exactly, any other object's bounding sphere), and the point
// of each receiver's bounding sphere nearest the camera where its centre is in view. `receivers`
// (by object, nonzero: may be shadowed) may be null: every object counts.
float shadowTexelFit(const Scene& scene, const View& view, const std::vector<ShadowBound>& bounds,
                     const std::vector<char>* receivers);

// What "auto" aims at: shadowTexelFit times render.shadow.kernel, so that the filter's k texels
// span about one pixel at the nearest receivers (one texel a pixel left PCF 3's edge 3 pixels
// wide: on default.json seen from 30 away that fit gave 256 and 37.45 dB against the truth,
// where 1024 gives 38.23; docs/shadows.md).
float autoShadowTarget(const Scene& scene, const View& view, const std::vector<ShadowBound>& bounds,
                       const std::vector<char>* receivers);

// The power of two "auto" draws with for a fit of `wanted` (autoShadowTarget): the nearest one in
// log2, clamped to [256, 2048]; with `previous` (the resolution drawn last, 0 for none) kept
// while the clamped fit stays within a factor 2 of it, so that a camera moving through the scene
// redraws the map only when the footprint has changed by about 2x. No receiver in view keeps
// `previous` (or 1024 without one).
int autoShadowResolution(float wanted, int previous);

// The resolution a single view of `scene` draws its map with: render.shadow.resolution, or for
// "auto" autoShadowResolution(autoShadowTarget(...), 0) over the scene's receivers.
int shadowResolutionFor(const Scene& scene, const View& view);

}  // namespace texview
