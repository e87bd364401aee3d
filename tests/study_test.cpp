// The study's instruments (issue 8): the statistics, lod_tolerance_px in the scene file, and the
// failure gallery of docs/study.md, each case's number pinned in the direction the doc states,
// so a regression (or a fix that stops working) shows. Sizes are small; the doc's figures come
// from `texview study gallery` at 640x360.
#include "support.h"

#include "gallery.h"
#include "stats.h"

#include <texview/scene.h>

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>

using namespace texview;

namespace {

app::GalleryCase gallery(const std::string& id) {
    app::GalleryCase g = app::runGalleryCase(id, 192, 108, 2, 4);
    if (std::getenv("TEXVIEW_PRINT_MEASUREMENTS"))
        std::printf("%-22s %s %.4f | %s %.4f\n", id.c_str(), g.badLabel.c_str(), g.bad, g.goodLabel.c_str(), g.good);
    REQUIRE(g.id == id);
    REQUIRE(g.badImage.width == 192);
    REQUIRE(g.badDiff.height == 108);
    REQUIRE(g.truth.width == 192);
    // Both frames against the ground truth too: real figures, the interior no worse than all pixels by much.
    for (const ImageError* e : {&g.badSeen, &g.goodSeen}) {
        REQUIRE(e->pixels == 192 * 108);
        REQUIRE(e->psnrAll > 5);
        REQUIRE(e->psnrInterior + 0.5 > e->psnrAll);
    }
    return g;
}

}  // namespace

TEST_CASE("stats: median, quartiles and the least-squares line", "[study][stats]") {
    REQUIRE(app::median({}) == 0);
    REQUIRE(app::median({3, 1, 2}) == 2);
    REQUIRE(app::median({4, 1, 3, 2}) == 2.5);
    const app::Spread s = app::spreadOf({5, 1, 4, 2, 3});
    REQUIRE(s.min == 1);
    REQUIRE(s.q1 == 2);
    REQUIRE(s.median == 3);
    REQUIRE(s.q3 == 4);
    REQUIRE(s.max == 5);
    REQUIRE(app::spreadOf({1, 2}).q1 == Approx(1.25));
    const app::LinearFit f = app::fitLine({50, 100, 150, 200}, {6, 11, 16, 21});  // 1 + 0.1 N
    REQUIRE(f.intercept == Approx(1));
    REQUIRE(f.slope == Approx(0.1));
    REQUIRE(f.r2 == Approx(1));
    REQUIRE(app::fitLine({1, 2, 3}, {1, 3, 2}).r2 == Approx(0.25));
}

TEST_CASE("render.lod_tolerance_px is read, range-checked and saved", "[study][scene]") {
    Result<Scene> s = parseScene(R"({"render": {"lod_tolerance_px": 2.5}})", "t.json", "");
    REQUIRE(s.ok());
    REQUIRE(s->render.lodTolerancePx == 2.5f);
    REQUIRE(parseScene(sceneToJson(*s), "t.json", "")->render.lodTolerancePx == 2.5f);
    const Result<Scene> bad = parseScene(R"({"render": {"lod_tolerance_px": 0}})", "t.json", "");
    REQUIRE_FALSE(bad.ok());
    REQUIRE(bad.error() == "t.json: render.lod_tolerance_px: must be > 0, got 0");
}

TEST_CASE("gallery: perspective error is under a tenth of affine's at a grazing angle", "[study][gallery]") {
    const app::GalleryCase g = gallery("affine-grazing");
    REQUIRE(g.good > g.bad + 10);  // MSE ratio over 10
}

TEST_CASE("gallery: on the grazing plane anisotropic comes nearer the ground truth than trilinear", "[study][gallery]") {
    const app::GalleryCase g = gallery("anisotropic-grazing");
    CHECK(g.good > g.bad + 3);
    CHECK(g.goodSeen.psnrAll > g.badSeen.psnrAll + 3);
}

TEST_CASE("gallery: one Gouraud quad misses the highlight, and auto subdivides until it is there", "[study][gallery]") {
    const app::GalleryCase g = gallery("gouraud-highlight");
    REQUIRE(g.bad < 30);
    REQUIRE(g.good > 40);
}

TEST_CASE("gallery: per-vertex spherical coordinates break at the seam and pole, per-pixel ones do not", "[study][gallery]") {
    // The engine unwraps the seam and gives a pole vertex the mean u of the others, so what is
    // left is the distortion of the pole fans: a small but steady loss.
    const app::GalleryCase g = gallery("spherical-seam-poles");
    REQUIRE(g.good > g.bad + 0.5);
}

TEST_CASE("gallery: 8 segments show on the silhouette, auto does not", "[study][gallery]") {
    const app::GalleryCase g = gallery("coarse-silhouette");
    REQUIRE(g.good > g.bad + 6);
    // Against the ground truth too: the facets are what the user sees, not only a geometry error.
    REQUIRE(g.goodSeen.psnrAll > g.badSeen.psnrAll + 6);
}

TEST_CASE("gallery: 4 samples a pixel take the stairs off the edges, nearer the truth over all pixels", "[study][gallery][msaa]") {
    const app::GalleryCase g = gallery("staircase-edges");
    CHECK(g.good > g.bad + 4);
    CHECK(g.goodSeen.psnrAll == Approx(g.good));
}

TEST_CASE("gallery: along a near-plane cut auto's coverage error is a fraction of 32 segments'", "[study][gallery]") {
    const app::GalleryCase g = gallery("near-cut");
    REQUIRE(g.good < g.bad / 3);
}

TEST_CASE("gallery: z-fighting appears as far/near grows", "[study][gallery]") {
    const app::GalleryCase g = gallery("z-fighting");
    REQUIRE(g.good < 0.001);
    REQUIRE(g.bad > 0.05);
}

TEST_CASE("gallery: without mip maps a receding fine texture is further from the area average", "[study][gallery]") {
    const app::GalleryCase g = gallery("minification");
    REQUIRE(g.good > g.bad + 3);
}

TEST_CASE("gallery: the random-vertex bump shimmers as auto changes level, the noise bump does not", "[study][gallery]") {
    const app::GalleryCase g = gallery("bump-shimmer");
    REQUIRE(g.bad > 2 * g.good);
}

TEST_CASE("gallery: solid textures filtered over the footprint come nearer the ground truth at a distance", "[study][gallery]") {
    const app::GalleryCase g = gallery("solid-texture-distance");
    INFO("point-sampled " << g.bad << " dB, filtered " << g.good << " dB");
    REQUIRE(g.good > g.bad + 3);
}

TEST_CASE("gallery: a displaced cube's edges open without the weld and stay shut with it", "[study][gallery]") {
    const app::GalleryCase g = gallery("displace-cracks");
    INFO("background through the cube: unwelded " << g.bad << ", welded " << g.good);
    REQUIRE(g.bad > 0.02);
    REQUIRE(g.good < 0.002);
}

TEST_CASE("gallery: an unknown case is refused", "[study][gallery]") {
    REQUIRE(app::runGalleryCase("nope", 8, 8).id.empty());
    REQUIRE(app::galleryCaseIds().size() == 12);
}
