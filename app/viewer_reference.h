#pragma once
// See the error while choosing the method (issue 8):
// - Reference view (F5): the current view is cast by the reference ray caster on a background
//   thread, tile by tile, while the viewer stays interactive; finished tiles replace the frame
//   (as a heat map of the difference, or the reference itself, F7), and the stats panel shows
//   the reference's PSNR against the frame beside both timings. A changed view or scene restarts it.
// - Split view (F6): a vertical wiper ([ and ] move it) shows the frame with the scene's render
//   settings on the left and with a second set (shading, texture coordinates, filter, textures)
//   on the right.
#include <texview/framebuffer.h>
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace texview::app {

class ReferenceView {
public:
    ReferenceView();
    ~ReferenceView();
    ReferenceView(const ReferenceView&) = delete;
    ReferenceView& operator=(const ReferenceView&) = delete;

    bool referenceOn() const { return reference_; }
    bool splitOn() const { return split_; }
    void setReference(bool on);
    void setSplit(bool on) { split_ = on; }
    void toggleHeatMap() { heatMap_ = !heatMap_; }
    void moveWiper(float delta);

    // After the engine drew `frame` (of `scene`, whose camera and size are the view's): the
    // split's right side and the reference's finished tiles are written into frame.color
    // (object ids stay the engine's, so picking still works). Returns a line to log when a
    // reference frame has just been completed, else "".
    std::string compose(const Scene& scene, const View& view, Framebuffer& frame);

    // The panel section (toggles, split settings, wiper) and the stats lines.
    void drawControls();
    void drawStats(double engineMs) const;

    // Last finished reference: its ms, and the frame's error against it.
    bool complete() const { return done_; }
    double referenceMs() const { return referenceMs_; }
    const ImageError& error() const { return error_; }

private:
    void stop();
    void start(const Scene& scene, const View& view);

    bool reference_ = false, split_ = false, heatMap_ = true;
    float wiper_ = 0.5f;
    RenderSettings right_;             // the split's right-hand settings (scene's textures etc. otherwise)
    Renderer rightRenderer_;
    Framebuffer rightFrame_;

    // The cast in progress: its own scene copy, tiles flagged as they finish.
    std::unique_ptr<ReferenceCaster> caster_;
    Framebuffer refFrame_;
    std::unique_ptr<std::atomic<bool>[]> tileDone_;
    std::atomic<int> tilesDone_{0};
    std::atomic<bool> cancel_{false};
    std::atomic<double> castMs_{0};
    std::thread worker_;
    std::string key_;                  // the scene (with the view) the cast belongs to
    bool done_ = false;
    double referenceMs_ = 0;
    ImageError error_;
};

}  // namespace texview::app
