#pragma once
// Where methods fail (docs/study.md's gallery): each case renders a scene with the method that
// fails and with its remedy, measures both against the reference ray caster, and keeps the
// images and heat maps. tests/study_test.cpp pins the direction of every number, and
// `texview study gallery` writes the figures.
#include <texview/image.h>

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
    Image badImage, goodImage, reference, badDiff, goodDiff;
};

std::vector<std::string> galleryCaseIds();
// Renders one case at width x height (threads: render threads). Empty id on an unknown name.
GalleryCase runGalleryCase(const std::string& id, int width, int height, int threads = 2);

// `texview study gallery`: every case (or those named) into outDir: ID_bad.png, ID_good.png,
// ID_reference.png, ID_bad_diff.png, ID_good_diff.png, and gallery.csv. Returns the exit status.
int runGallery(const std::string& outDir, const std::vector<std::string>& cases, int width, int height, int threads);

}  // namespace texview::app
