#pragma once
// The reference renderer: ground truth for the rasterizer. One ray through each pixel centre
// against the exact analytic shapes of SPEC §2 (sphere, cylinder with its caps, cube, plane),
// cut by the near and far planes as the rasterizer cuts (visible view depth in [near, far]) and
// culled as it culls (a closed shape shows only its outward side; the plane is two-sided).
// Every pixel is lit by SPEC §3 with the exact normal (whatever render.shading says), takes the
// exact SPEC §4 texture coordinates of its hit point, and filters with the pixel's exact
// footprint (analytic ray differentials: for trilinear, and for the solid textures and the noise
// bump where render.procedural_filter is on). It shares with the rasterizer only the
// scene, the texture sampling and the lighting formula.
//
// Not modelled: the vertex-random bump (a property of a mesh's vertices, not of the surface; the
// reference draws that surface unbumped) and the debug views.
//
// The same caster also makes the ground truth (issue 17, SPEC §5 `--samples N`): N x N rays a
// pixel over the pixel's area, one in each cell of an N x N grid at a jittered spot (stratified
// sampling), averaged with equal weights (the pixel's box filter). Image textures are read at
// the finest level with bilinear reconstruction (the continuous image every filter
// approximates), procedural textures and the noise bump are evaluated unfiltered at each sample
// point, and each sample is shaded and clamped to [0,1] as a one-ray pixel is. So the one-ray
// reference measures a method's geometry error, and the ground truth what the user sees.
#include <texview/camera.h>
#include <texview/framebuffer.h>
#include <texview/scene.h>
#include <texview/texture.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace texview {

struct ReferenceStats {
    double ms = 0;
    int threads = 1;
    std::size_t pixelsHit = 0;
};

// The largest N of N x N rays a pixel (4 096 rays).
constexpr int kMaxTruthSamples = 64;

// The ground truth of a frame: `frame.color` the box-filtered average of the samples,
// `frame.objectId` the object most of the pixel's samples hit (-1: background), `frame.depth`
// the nearest depth of that object's samples; `mixed` is 1 where the samples hit more than one
// object, or an object and the background: the pixels a silhouette or a cut crosses.
struct GroundTruth {
    Framebuffer frame;
    std::vector<std::uint8_t> mixed;  // row-major, frame.width x frame.height
    int samplesPerAxis = 0;
};

// A frame prepared for casting: textures loaded, per-object inverses and tile lists built.
// Tiles may be cast in any order and on any threads (each writes only its own pixels), so a
// viewer can fill a frame progressively in the background. The caster owns a copy of the scene
// and its own texture library.
class ReferenceCaster {
public:
    ReferenceCaster(const Scene& scene, const View& view);
    ~ReferenceCaster();
    ReferenceCaster(const ReferenceCaster&) = delete;
    ReferenceCaster& operator=(const ReferenceCaster&) = delete;

    static constexpr int kTileSize = 32;
    int width() const;
    int height() const;
    int tileCount() const;
    // Casts one tile into fb (which must already be width() x height(): colour, depth, object id).
    // samplesPerAxis 0: one ray through each pixel centre with the scene's filter (the one-ray
    // reference); N in [1, kMaxTruthSamples]: the ground truth with N x N rays a pixel, and
    // `mixed` (width() x height(), if given) marks the pixels whose samples hit more than one
    // object. Returns the number of pixels that hit a surface (the majority's, for the truth).
    // `cancel`, when given and set, stops the truth between rows (a tile of 256 rays a pixel
    // takes a tenth of a second; the rows left are not written).
    std::size_t castTile(int tile, Framebuffer& fb, int samplesPerAxis = 0, std::vector<std::uint8_t>* mixed = nullptr,
                         const std::atomic<bool>* cancel = nullptr) const;
    // The colour of one pixel centre, its object index (-1: background) and view depth.
    glm::vec3 castPixel(int x, int y, int* objectIndex = nullptr, float* viewDepth = nullptr) const;
    // The ground truth of one pixel as castTile casts it (before rounding to bytes): the mean of
    // samplesPerAxis^2 rays, the object most of them hit, and whether they hit more than one.
    glm::vec3 castTruthPixel(int x, int y, int samplesPerAxis, int* objectIndex = nullptr, bool* mixed = nullptr) const;

    // Bad input met while preparing (an image that did not load), naming the object's field.
    std::vector<std::string> takeMessages();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The whole frame of scene.camera at scene.render.width x height, on render.threads threads
// (0: all hardware threads). `messages`, if given, receives the caster's messages.
ReferenceStats renderReference(const Scene& scene, Framebuffer& fb, std::vector<std::string>* messages = nullptr);
ReferenceStats renderReference(const Scene& scene, const View& view, Framebuffer& fb,
                               std::vector<std::string>* messages = nullptr);
// The ground truth of the frame with samplesPerAxis^2 rays a pixel (1 to kMaxTruthSamples), on
// render.threads threads like renderReference.
ReferenceStats renderGroundTruth(const Scene& scene, int samplesPerAxis, GroundTruth& out,
                                 std::vector<std::string>* messages = nullptr);
ReferenceStats renderGroundTruth(const Scene& scene, const View& view, int samplesPerAxis, GroundTruth& out,
                                 std::vector<std::string>* messages = nullptr);

// The error of a frame against the reference, over all pixels and again with silhouette pixels
// left out: a pixel is a silhouette pixel when its object in the reference differs from one of
// its 8 neighbours' or from the candidate's object there (geometric error: coverage, cuts).
struct ImageError {
    double psnrAll = 0, psnrInterior = 0;        // dB over RGB, peak 255; inf when identical
    double overAll = 0, overInterior = 0;        // fraction of pixels off by more than 8/255 in a channel
    double maxAll = 0;                           // largest channel difference, in 1/255
    std::size_t pixels = 0, interiorPixels = 0;
};
// Both frames the same size; candidate.objectId may be empty (then only the reference's
// neighbourhood marks silhouettes).
ImageError measureError(const Framebuffer& candidate, const Framebuffer& reference);
// The error against the ground truth: what the user sees. Interior leaves out 1 px of
// silhouette: the pixels the truth marks mixed, and those where the candidate shows another
// object than the one that covers the pixel wholly in the truth.
ImageError measureError(const Framebuffer& candidate, const GroundTruth& truth);
std::vector<std::uint8_t> silhouetteMask(const Framebuffer& candidate, const GroundTruth& truth);
// The silhouette mask measureError uses (1 = silhouette), row-major.
std::vector<std::uint8_t> silhouetteMask(const Framebuffer& candidate, const Framebuffer& reference);
// A heat map of the difference: black where equal, through red to yellow and white at 64/255 and
// above; grey where the reference marks a silhouette pixel (when `markSilhouettes`).
Image errorHeatMap(const Framebuffer& candidate, const Framebuffer& reference, bool markSilhouettes = false);

}  // namespace texview
