#pragma once
// MTL files as other tools write them (docs/models.md, of that name): read for model.cpp, which
// turns each material into a ModelMaterial. Windows separators, names from another machine,
// letter case, byte-order marks and outer spaces are all taken as the tool meant them; FIFOs,
// devices and oversized files are refused as OBJ files are.
#include <texview/model.h>  // kMaxMtlFileBytes

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace texview::mtl {


struct Material {
    std::string name;              // outer spaces trimmed
    std::string file;              // the MTL file it was read from
    std::uint32_t line = 0;        // its newmtl line
    glm::vec3 kd{0, 0, 0};         // absent: 0, or 0.6 with a map_Kd (as tinyobjloader read it)
    bool hasKd = false;
    glm::vec3 ks{0, 0, 0};
    float ns = 0;
    bool hasNs = false;
    int illum = -1;                // -1: no illum line
    std::string mapKd;             // the file name of map_Kd, options removed, as written
    std::uint32_t mapKdLine = 0;
    glm::vec2 mapScale{1, 1};      // -s u v, as the MTL file means it (v up the image)
    glm::vec2 mapOffset{0, 0};     // -o u v
    // Surface detail (SPEC §8, docs/models.md): `norm` (a tangent-space normal map), `map_Bump` or
    // `bump` (a height map, or a normal map as Blender writes it) with its -bm multiplier, and
    // `disp` (a height map for displacement). File names as written, options removed.
    std::string norm, bump, disp;
    std::uint32_t normLine = 0, bumpLine = 0, dispLine = 0;
    float normBm = 1, bumpBm = 1;
};

struct Library {
    std::vector<Material> materials;
    std::map<std::string, std::size_t> byName;  // the first definition of a name wins
    std::vector<std::string> files;             // the MTL files read, in order
};

// `s` without spaces, tabs and CRs at either end.
std::string trimmed(const std::string& s);

// Reads the MTL files of one `mtllib` line (`written`: the rest of the line) of the OBJ `objLabel`
// at line `objLine`, resolved against `dir` (the OBJ's folder) as findFile does. A file that is
// not there is a warning; one that is there but a FIFO, a device, a folder or larger than
// kMaxMtlFileBytes is the error returned ("" when none).
std::string readLibrary(const std::string& written, std::uint32_t objLine, const std::string& objLabel,
                        const std::string& dir, Library& lib, std::vector<std::string>& warnings);

// Parses one MTL text (a byte-order mark skipped) into `lib`; warnings name `label` and the line.
void parseLibrary(const std::string& text, const std::string& label, Library& lib, std::vector<std::string>& warnings);

// A file named in an MTL or OBJ as another tool wrote it: backslashes are separators; first as
// written against each of `dirs` (an absolute name as it is); then its base name in each of
// `dirs`; then that base name in each, letter case ignored. `asWritten` says whether the first
// step found it (so the caller says which file was used when it did not). "" if none.
std::string findFile(const std::string& written, const std::vector<std::string>& dirs, bool& asWritten);

}  // namespace texview::mtl
