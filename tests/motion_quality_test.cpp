// The viewer's quality while the camera moves (app/motion_quality.h), driven by made-up frame
// times: pixels go first, triangles too when the frame is bound by geometry, and everything comes
// back when the camera stops.
#include "motion_quality.h"

#include <catch2/catch.hpp>

using texview::app::MotionChoice;
using texview::app::MotionFrame;
using texview::app::MotionQuality;

namespace {
constexpr float kFps = 60;  // budget 750 / 60 = 12.5 ms of engine time
}

TEST_CASE("a still camera, or dynamic resolution off, draws at the set scale and tolerance", "[viewer][motion]") {
    MotionQuality q;
    const MotionFrame slow{100, 90, 1};
    MotionChoice c = q.next(true, false, 0.8f, kFps, slow);
    CHECK(c.scale == 0.8f);
    CHECK(c.lodFactor == 1);
    c = q.next(false, true, 1, kFps, slow);
    CHECK(c.scale == 1);
    CHECK(c.lodFactor == 1);
}

TEST_CASE("a frame bound by pixels lowers the scale and keeps the levels", "[viewer][motion]") {
    MotionQuality q;
    // 50 ms, of which 5 ms geometry: four times the budget.
    MotionChoice c = q.next(true, true, 1, kFps, {50, 5, 1});
    CHECK(c.scale < 1);
    CHECK(c.lodFactor == 1);
    for (int i = 0; i < 10; ++i) c = q.next(true, true, 1, kFps, {50 * c.scale * c.scale, 5, c.scale});
    CHECK(c.scale == Approx(0.5f).margin(0.051f));  // sqrt(12.5 / 50)
    CHECK(c.lodFactor == 1);
}

TEST_CASE("a frame bound by geometry raises the tolerance to 4x, and the stop restores it", "[viewer][motion]") {
    MotionQuality q;
    // 40 ms, 30 of them geometry, whatever the scale.
    MotionChoice c = q.next(true, true, 1, kFps, {40, 30, 1});
    CHECK(c.lodFactor == 2);
    c = q.next(true, true, 1, kFps, {40, 30, c.scale});
    CHECK(c.lodFactor == 4);
    c = q.next(true, true, 1, kFps, {40, 30, c.scale});
    CHECK(c.lodFactor == 4);  // at most 4
    // Within budget but not well under it: kept.
    c = q.next(true, true, 1, kFps, {10, 6, c.scale});
    CHECK(c.lodFactor == 4);
    // Well under budget: back a step at a time.
    c = q.next(true, true, 1, kFps, {4, 2, c.scale});
    CHECK(c.lodFactor == 2);
    c = q.next(true, true, 1, kFps, {40, 30, c.scale});
    CHECK(c.lodFactor == 4);
    // The camera stops: the very next frame is at the scene's tolerance and the set scale.
    c = q.next(true, false, 1, kFps, {40, 30, c.scale});
    CHECK(c.lodFactor == 1);
    CHECK(c.scale == 1);
    // And a new move starts from the scene's tolerance again.
    c = q.next(true, true, 1, kFps, {5, 4, 1});
    CHECK(c.lodFactor == 1);
}

TEST_CASE("a frame still over budget at the lowest scale coarsens the levels too", "[viewer][motion]") {
    MotionQuality q;
    MotionChoice c{1, 1};
    // Pixel-bound at first (geometry 20 %), far over budget: the scale falls to its floor.
    for (int i = 0; i < 12; ++i) {
        c = q.next(true, true, 1, kFps, {200, 40, c.scale});
        if (c.scale > texview::app::kMinMotionScale) CHECK(c.lodFactor == 1);
    }
    CHECK(c.scale == texview::app::kMinMotionScale);
    CHECK(c.lodFactor == texview::app::kMaxMotionLodFactor);
}

TEST_CASE("a moderate overload lowers the scale only as far as the budget needs, in one frame", "[viewer][motion]") {
    MotionQuality q;
    // 20 ms at scale 1, 2 of them geometry: 2 + 18 s^2 fits 12.5 ms at s = sqrt(10.5 / 18) = 0.764.
    MotionChoice c = q.next(true, true, 1, kFps, {20, 2, 1});
    CHECK(c.scale == Approx(0.75f));
    for (int i = 0; i < 5; ++i) c = q.next(true, true, 1, kFps, {2 + 18 * c.scale * c.scale, 2, c.scale});
    CHECK(c.scale == Approx(0.75f));  // held: within 10 % of the budget
    CHECK(c.lodFactor == 1);
}

TEST_CASE("however heavy the frame, the scale stays at half or above", "[viewer][motion]") {
    MotionQuality q;
    MotionChoice c{1, 1};
    for (int i = 0; i < 6; ++i) {
        c = q.next(true, true, 1, kFps, {400 * c.scale * c.scale, 1, c.scale});
        CHECK(c.scale >= 0.5f);
    }
    CHECK(c.scale == texview::app::kMinMotionScale);
}

TEST_CASE("a lighter frame brings the scale back within two frames", "[viewer][motion]") {
    MotionQuality q;
    MotionChoice c = q.next(true, true, 1, kFps, {100, 1, 1});
    REQUIRE(c.scale == Approx(0.5f));
    c = q.next(true, true, 1, kFps, {3, 1, c.scale});  // the heavy part left the view
    CHECK(c.scale == Approx(0.75f));
    c = q.next(true, true, 1, kFps, {4, 1, c.scale});
    CHECK(c.scale == 1);
}
