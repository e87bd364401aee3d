#pragma once
// scene in, pixels out. A frame runs: vertex stage -> clip -> bin into tiles -> raster (depth and
// triangle id) -> shade each visible pixel once.
#include <texview/camera.h>
#include <texview/framebuffer.h>
#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/scene.h>
#include <texview/texture.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace texview {

struct FrameStats {
    double totalMs = 0;
    double geometryMs = 0;   // vertex stage, clipping, setup, binning
    double rasterMs = 0;     // coverage and depth
    double shadeMs = 0;      // texturing and lighting of visible pixels
    std::size_t trianglesIn = 0;     // triangles of every object's mesh
    std::size_t trianglesDrawn = 0;  // triangles that reached the rasterizer (after culling/clipping)
    std::size_t pixelsShaded = 0;
    int threads = 1;
    // The batches the frame's geometry ran in, and whether they were cut by screen region (each
    // thread's objects near its own tiles) rather than as consecutive objects.
    int batches = 0;
    bool batchesByRegion = false;
    // Tolerance "auto" drew with: render.lod_tolerance_px, or more where the auto objects would
    // have outgrown the frame's triangle budget (tessellateFrame, texview/mesh.h).
    float lodTolerancePx = 0;
    // light.shadows (SPEC §9): the cube shadow map's part of geometryMs, and whether this frame
    // drew it (false: the cached map of an earlier frame held).
    double shadowMs = 0;
    bool shadowMapRendered = false;
};

class Renderer {
public:
    Renderer();
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Renders the scene through view (camera and size) into fb (resized as needed). The scene's
    // own camera and render size are not read, so a viewer flies its camera without touching it.
    FrameStats render(const Scene& scene, const View& view, Framebuffer& fb);
    // The scene's own view: render(scene, viewOf(scene), fb).
    FrameStats render(const Scene& scene, Framebuffer& fb);

    // Problems found while rendering (a texture that failed to load, a tessellation that was
    // capped), each reported once and naming the object's field.
    std::vector<std::string> takeMessages();
    TextureLibrary& textures();
    // Forgets the loaded normal and height maps (SPEC §8), so that they are read again: the
    // viewer's reload, with textures().clear().
    void clearDetailMaps();

    // Displacement's failure cases, for the gallery and tests (docs/displacement.md): weld false
    // lets each patch move its own edges (seams and hard edges open), stitch false lets each cut
    // its edges at its own count (T-junctions). Both true, the method, by default.
    void setDisplaceSwitches(bool weld, bool stitch);
    // The tessellation the last frame drew object i with ("auto" resolved, capped); {0, 0} for an
    // index the last frame did not have.
    Tessellation tessellationUsed(std::size_t object) const;
    // light.shadows: the cube shadow map the last frame used (its faces as an image, 4R x 3R in
    // a cross, for the viewer's debug view; empty without shadows), and how many maps it drew.
    Image shadowMapImage(int maxSide = 1024) const;
    int shadowMapRenders() const;
    // The resolution of that map (render.shadow.resolution, or what "auto" chose); 0 without one.
    int shadowMapResolution() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

struct Image;
// Colour buffer as an Image (for PNG output).
Image toImage(const Framebuffer& fb);

}  // namespace texview
