#pragma once
// Checks on the command line's output files before anything is rendered: an output must not be
// one of the inputs (it would replace them with PNG bytes), two outputs must not be one file,
// and a single frame goes to a name a PNG can have. Each returns "" or one line naming the file.
#include <texview/scene.h>

#include <string>
#include <vector>

namespace texview::app {

// An input file and what it is to the user: "the scene file", "objects[2].texture.image".
struct InputFile {
    std::string path;
    std::string role;
};

// The scene file and every image texture as the renderer would resolve them.
std::vector<InputFile> sceneInputs(const Scene& scene, const std::string& scenePath);

// "cannot write OUT: it is ROLE" when `out` is one of `inputs` (the same device and inode, so a
// link or another spelling is caught too).
std::string outputIsInput(const std::string& out, const std::vector<InputFile>& inputs);

// True when the two names are one file: the same inode where both exist, else the same path
// once "." and ".." and links are resolved.
bool sameFile(const std::string& a, const std::string& b);

// "cannot write OUT: WHO writes PNG only (name it .png)" for a name with another extension
// (pic.jpg); a name without one (/dev/stdout) and "-" are taken as they are.
std::string pngOnly(const std::string& out, const char* who);

}  // namespace texview::app
