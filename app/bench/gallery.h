#pragma once
// Where methods fail (docs/study.md's gallery): each case renders a scene with the method that
// fails and with its remedy, measures both against the reference ray caster, and keeps the
// images and heat maps. Every case also measures both frames against the ground truth of its
// scene (N x N rays a pixel, cast once a case): what the user sees, all pixels and interior. tests/study_test.cpp pins the direction of every number, and
// `texview study gallery` writes the figures.
#include <texview/image.h>
#include <texview/reference.h>

#include <string>
#include <vector>

namespace texview::app {

struct GalleryCase {
    std::string id;            // file stem, e.g. "affine-grazing"
    std::string title;
    std::string metric;        // what `bad` and `good` measure, and which way is better
    std::string badLabel, goodLabel;
    double bad = 0, good = 0;
    bool higherIsBetter = true;
    int truthSamples = 16;           // the ground truth's rays a pixel per axis (set before the case runs)
    ImageError badSeen, goodSeen;    // both frames against the ground truth
    Image badImage, goodImage, reference, badDiff, goodDiff, truth;
};

std::vector<std::string> galleryCaseIds();
// Renders one case at width x height (threads: render threads; truthSamples: the ground truth's
// rays a pixel per axis). Empty id on an unknown name.
GalleryCase runGalleryCase(const std::string& id, int width, int height, int threads = 2, int truthSamples = 16);

// `texview study gallery`: every case (or those named) into outDir: ID_bad.png, ID_good.png,
// ID_reference.png, ID_bad_diff.png, ID_good_diff.png, ID_truth.png, and gallery.csv. Returns the exit status.
int runGallery(const std::string& outDir, const std::vector<std::string>& cases, int width, int height, int threads,
               int truthSamples = 16);

}  // namespace texview::app
