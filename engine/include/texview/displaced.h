#pragma once
// The displaced objects' cut meshes (SPEC §8 height_map.mode "displace", docs/displacement.md),
// for drawing them elsewhere exactly as the rasterizer does: the GL peer (bench --gl) draws the
// very triangles the engine draws, so that the two are timed on the same work.
#include <texview/camera.h>
#include <texview/mesh.h>
#include <texview/scene.h>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace texview {

// A height map that describes a surface: an image and a scale above 0. The rasterizer moves the
// geometry only under mode "displace"; the reference intersects that surface whatever the mode.
inline bool hasHeightSurface(const Object& o) { return !o.heightMap.image.empty() && o.heightMap.scale > 0; }
inline bool drawsDisplaced(const Object& o) { return hasHeightSurface(o) && o.heightMap.mode == HeightMode::Displace; }

class DisplacedMeshes {
public:
    DisplacedMeshes();
    ~DisplacedMeshes();
    DisplacedMeshes(const DisplacedMeshes&) = delete;
    DisplacedMeshes& operator=(const DisplacedMeshes&) = delete;
    // Object i cut for this view as the renderer cuts it (render.lod_tolerance_px, the frame's
    // triangle budget): one mesh a material part (a primitive has one), or nullptr where it is
    // not drawn displaced or its map failed (`message` then names the field). `rebuilt` says
    // whether the meshes changed since the last call.
    const std::vector<Mesh>* update(const Scene& scene, std::size_t object, const View& view, bool* rebuilt,
                                    std::string* message);
    // Forgets the objects from `count` on, and those not updated since the last trim.
    void trim(std::size_t count);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace texview
