#pragma once
// See the error while choosing the method (issue 8):
// - Reference view (F5): the current view is cast by the reference ray caster on a background
//   thread, tile by tile, while the viewer stays interactive; finished tiles replace the frame
//   (as a heat map of the difference, or the reference itself, F7), and the stats panel shows
//   the reference's PSNR against the frame beside both timings. The same thread then refines the
//   ground truth (issue 17): 1 ray a pixel, then 4, 16, 64 and 256; each finished level replaces
//   the last, and the heat map (against the truth, or the one-ray reference, in the panel) and the
//   figures follow it. The panel names both figures: against the one-ray reference the geometry
//   error, against the truth what the user sees. A changed view or scene restarts it.
// - Split view (F6): a vertical wiper ([ and ] move it) shows the frame with the scene's render
//   settings on the left and with a second set (shading, texture coordinates, filter, textures)
//   on the right.
#include <texview/framebuffer.h>
#include <texview/reference.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <atomic>
#include <memory>
#include <mutex>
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
    // The ground truth's finest finished level (rays a pixel per axis, 0: none yet), and the
    // frame's error against it.
    int truthSamples() const { return truthShownSamples_; }
    const ImageError& seenError() const { return seenError_; }
    // The levels the truth refines through, rays a pixel per axis.
    static constexpr int kTruthLevels[] = {1, 2, 4, 8, 16};

private:
    void stop();
    void refineTruth(int tiles);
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

    // The ground truth: the worker casts a level into truthCast_ and, when it is whole, swaps it
    // into truthReady_ under truthMutex_; compose() takes it from there into truthShown_.
    bool heatAgainstTruth_ = true;
    GroundTruth truthCast_, truthReady_, truthShown_;
    std::mutex truthMutex_;
    std::atomic<int> truthReadySamples_{0};
    int truthShownSamples_ = 0;
    std::atomic<double> truthMs_{0};
    ImageError seenError_;
};

}  // namespace texview::app
