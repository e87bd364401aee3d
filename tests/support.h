#pragma once
// Shared test helpers: where outputs go, and image comparison with a diff image on failure.
#include <texview/framebuffer.h>
#include <texview/image.h>
#include <texview/scene.h>

#include <string>
#include <vector>

namespace texview::test {

std::string sourcePath(const std::string& relative);  // path inside the source tree
std::string outPath(const std::string& name);         // path under the build's test output folder

// A UV sphere of radius 1 as OBJ text, `n` steps around and n/2 from pole to pole, with texture
// coordinates (a seam at u = 0/1, split vertices); with `twoMaterials` its two halves are groups using
// materials of two.mtl (not written): "red" where x > 0, "blue" where x < 0.
std::string sphereObj(int n, bool twoMaterials = false);
// Writes `text` to outPath(name), making its folder; returns the path.
std::string writeTextFile(const std::string& name, const std::string& text);

// A scene file's text parsed as "scene.json" in folder "dir", with --set overrides; and the error
// of a text that must fail to load (a failed REQUIRE where it loads).
Result<Scene> parse(const std::string& text, const std::vector<std::string>& overrides = {});
std::string errorOf(const std::string& text, const std::vector<std::string>& overrides = {});

// A minimal scene: camera at (0,-5,0) looking at the origin, small frame, no objects.
Scene tinyScene(int width = 64, int height = 48);

struct ImageDiff {
    int maxChannelDiff = 0;     // largest |a-b| over all channels
    std::size_t pixelsOver = 0; // pixels whose largest channel difference exceeds the tolerance
    std::string diffPath;       // written when pixelsOver > 0
};
// Compares two images channel by channel; on mismatch writes a diff image (red = difference).
ImageDiff compareImages(const Image& actual, const Image& expected, int tolerance, const std::string& name);

}  // namespace texview::test
