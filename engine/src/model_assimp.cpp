// Models in the formats assimp reads (issue 28 §2): PLY, STL, OFF, glTF 2.0, Collada, 3DS, FBX.
// Steps: the file read under the same caps as OBJ, the format checked by its own signature and
// header (what is known to crash assimp 5.2 refused first), assimp with only these importers
// registered, its meshes turned into the scene's z-up, then model.cpp's building step.
#include "model_source.h"

#include "json_read.h"

#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/model_import.h>
#include <texview/texture.h>

#include <assimp/BaseImporter.h>
#include <assimp/DefaultIOSystem.h>
#include <assimp/Importer.hpp>
#include <assimp/importerdesc.h>
#include <assimp/material.h>
#include <assimp/metadata.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <unordered_map>

// Debian builds assimp 5.2 without NDEBUG, so its internal asserts (ai_assert) are live and
// abort the process: its PLY reader trips one in the triangulation of every PLY file (assimp
// issue 4871). The library calls this exported function through the PLT, so this definition
// takes its place: the violation becomes an exception, which the import step catches and
// turns into the file's error message. The process never aborts on a model.
namespace Assimp {
void aiAssertViolation(const char* failedExpression, const char* file, int line) {
    const char* base = file ? std::strrchr(file, '/') : nullptr;
    throw std::runtime_error(std::string("internal check failed: ") + (failedExpression ? failedExpression : "?") + " (" +
                             (base ? base + 1 : file ? file : "?") + ":" + std::to_string(line) + ")");
}
}  // namespace Assimp

namespace texview {

namespace {

// ---- The formats ----

enum class Up { Y, Z, Metadata };  // how the format states its up axis (Metadata: FBX's UpAxis)

struct Format {
    const char* ext;        // lower case, with the dot
    const char* name;
    const char* importer;   // an extension assimp's importer for it lists
    Up up;
};

// PLY, STL and OFF state no up axis: their coordinates are taken as they are, like OBJ's. glTF is
// y-up by its specification; Collada's <up_axis> is applied by assimp, which hands over y-up;
// 3DS is z-up (3ds Max), and assimp's importer too hands it over y-up; FBX says it in
// GlobalSettings (UpAxis, UpAxisSign), which assimp passes on as scene metadata.
const Format kFormats[] = {
    {".ply", "PLY", "ply", Up::Z},         {".stl", "STL", "stl", Up::Z},
    {".off", "OFF", "off", Up::Z},         {".gltf", "glTF", "gltf", Up::Y},
    {".glb", "glTF binary", "glb", Up::Y}, {".dae", "Collada", "dae", Up::Y},
    {".3ds", "3DS", "3ds", Up::Y},         {".fbx", "FBX", "fbx", Up::Metadata},
};

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

const Format* formatOf(const std::string& ext) {
    for (const Format& f : kFormats)
        if (ext == f.ext) return &f;
    return nullptr;
}

// ---- Checks before assimp: the signature and what the header promises, against the file ----

bool startsWith(const std::string& b, const char* magic) {
    const std::size_t n = std::strlen(magic);
    return b.size() >= n && std::memcmp(b.data(), magic, n) == 0;
}

std::uint32_t le32(const std::string& b, std::size_t at) {
    std::uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + std::size_t(k)]);
    return v;
}

std::string head(const std::string& b) {
    std::string h = b.substr(0, 16);
    return "'" + oneLine(h) + "'";
}

constexpr std::size_t kMaxVertices = 3 * kMaxSceneTriangles;

std::string tooMany(const std::string& label, const char* what, unsigned long long n, unsigned long long most) {
    return label + ": " + what + " " + std::to_string(n) + " is more than " + std::to_string(most) +
           (most == kMaxSceneTriangles ? " triangles, the most a frame may hold" : "");
}

// PLY: the header ends with end_header, its element counts fit the file (a binary vertex record
// has a fixed size; a text one takes at least two bytes a property), and no list is counted by
// more than a byte-or-short type could hold (assimp's reader crashed on such headers: oss-fuzz
// 69196, 50589; VN#42386607).
std::string checkPly(const std::string& b, const std::string& label) {
    if (!startsWith(b, "ply\n") && !startsWith(b, "ply\r\n")) return label + ": not a PLY file (it starts with " + head(b) + ")";
    // end_header on a line of its own (inside a comment it ends nothing, and assimp then read the
    // body as header for over 10 s: tests/fuzz/regressions/assimp/ply_end_header_in_comment.ply).
    std::size_t end = b.find("\nend_header");
    while (end != std::string::npos && end + 11 < b.size() && b[end + 11] != '\n' && b[end + 11] != '\r')
        end = b.find("\nend_header", end + 1);
    if (end == std::string::npos || end > (std::size_t(1) << 16))
        return label + ": PLY header has no end_header line in its first 64 KiB";
    ++end;
    const std::size_t bodyStart = b.find('\n', end);
    const std::size_t body = bodyStart == std::string::npos ? 0 : b.size() - bodyStart - 1;
    bool binary = false;
    struct Element { std::string name; unsigned long long count = 0; std::size_t recordBytes = 0; bool hasList = false; int properties = 0; };
    std::vector<Element> elements;
    std::size_t p = 0;
    while (p < end) {
        std::size_t eol = b.find('\n', p);
        if (eol == std::string::npos || eol > end) eol = end;
        std::string line = b.substr(p, eol - p);
        p = eol + 1;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        char word[32] = {}, a[64] = {}, c[64] = {}, d[64] = {};
        const int n = std::sscanf(line.c_str(), "%31s %63s %63s %63s", word, a, c, d);
        if (n <= 0) continue;
        const std::string w = word;
        if (w == "format") {
            const std::string f = a;
            if (f != "ascii" && f != "binary_little_endian" && f != "binary_big_endian")
                return label + ": PLY format '" + oneLine(f) + "' is not ascii or binary";
            binary = f != "ascii";
        } else if (w == "element") {
            Element e;
            e.name = a;
            for (const Element& seen : elements)
                if (seen.name == e.name) return label + ": PLY element " + oneLine(e.name) + " declared twice";
            char* stop = nullptr;
            e.count = std::strtoull(c, &stop, 10);
            if (n < 3 || stop == c || *stop) return label + ": PLY element '" + oneLine(line) + "' has no count";
            elements.push_back(e);
        } else if (w == "property") {
            if (elements.empty()) return label + ": PLY property before any element";
            static const std::map<std::string, int> kSizes = {
                {"char", 1},  {"uchar", 1}, {"int8", 1},   {"uint8", 1},   {"short", 2},  {"ushort", 2},
                {"int16", 2}, {"uint16", 2}, {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
                {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
            Element& e = elements.back();
            ++e.properties;
            if (std::string(a) == "list") {
                if (!kSizes.count(c) || !kSizes.count(d)) return label + ": PLY list property '" + oneLine(line) + "' has an unknown type";
                e.hasList = true;
                e.recordBytes += std::size_t(kSizes.at(c));
            } else {
                if (!kSizes.count(a)) return label + ": PLY property '" + oneLine(line) + "' has an unknown type";
                e.recordBytes += std::size_t(kSizes.at(a));
            }
        } else if (w != "comment" && w != "obj_info" && w != "ply") {
            // Only what the PLY header may hold: assimp 5.2 freed memory it had not allocated for a
            // header of mangled lines and a repeated element (tests/fuzz/regressions/assimp/ply_mangled_header_bad_free.ply).
            return label + ": PLY header line '" + oneLine(line.substr(0, 40)) + "' is not format, comment, element or property";
        }
    }
    for (const Element& e : elements) {
        if (e.name == "vertex" && e.count > kMaxVertices) return tooMany(label, "PLY vertex count", e.count, kMaxVertices);
        if (e.name == "face" && e.count > kMaxSceneTriangles) return tooMany(label, "PLY face count", e.count, kMaxSceneTriangles);
        // The least each record of the element takes in the file.
        const unsigned long long least = binary ? e.recordBytes : 2ull * std::max(1, e.properties);
        if (least > 0 && e.count > body / least)
            return label + ": PLY element " + oneLine(e.name) + " counts " + std::to_string(e.count) +
                   " records, more than the file's " + std::to_string(body) + " bytes of data hold";
    }
    const auto counted = [&](const char* name) {
        for (const Element& e : elements)
            if (e.name == name && e.count > 0) return true;
        return false;
    };
    if (!counted("vertex") || !counted("face")) return label + ": no faces (a PLY mesh needs vertex and face elements)";
    return "";
}

// STL: binary when its size is 84 + 50 a facet exactly (many binary files begin with "solid"
// too), else ASCII ("solid").
std::string checkStl(const std::string& b, const std::string& label) {
    if (b.size() >= 84) {
        const std::uint64_t n = le32(b, 80);
        if (84 + 50 * n == b.size()) {
            if (n > kMaxSceneTriangles) return tooMany(label, "STL facet count", n, kMaxSceneTriangles);
            if (n == 0) return label + ": no faces (a mesh needs at least one triangle)";
            return "";
        }
    }
    if (startsWith(b, "solid")) {
        if (b.find('\0') != std::string::npos)
            return label + ": binary STL whose size is not 84 + 50 bytes a facet (" + std::to_string(b.size()) + " bytes)";
        return "";
    }
    if (b.size() >= 84)
        return label + ": binary STL of " + std::to_string(le32(b, 80)) + " facets should be " +
               std::to_string(84 + 50 * std::uint64_t(le32(b, 80))) + " bytes, is " + std::to_string(b.size());
    return label + ": not an STL file (" + std::to_string(b.size()) + " bytes, and no 'solid')";
}

// OFF: "[ST][C][N][4][n]OFF", then the vertex, face and edge counts (after comments).
std::string checkOff(const std::string& b, const std::string& label) {
    std::size_t p = 0;
    while (p < b.size() && std::isspace(static_cast<unsigned char>(b[p]))) ++p;
    const std::size_t word = p;
    while (p < b.size() && std::isalnum(static_cast<unsigned char>(b[p]))) ++p;
    const std::string key = b.substr(word, p - word);
    if (key.size() < 3 || key.compare(key.size() - 3, 3, "OFF") != 0) return label + ": not an OFF file (it starts with " + head(b) + ")";
    if (key.find('4') != std::string::npos || key.find('n') != std::string::npos)
        return label + ": " + oneLine(key) + " (4-D or n-D OFF) is not supported";
    if (startsWith(key, "ST") || key.find('C') != std::string::npos)
        return label + ": " + oneLine(key) + " is not supported (plain OFF or NOFF)";  // assimp 5.2 reads neither
    unsigned long long counts[2] = {0, 0};
    int got = 0;
    while (got < 2 && p < b.size()) {
        while (p < b.size() && std::isspace(static_cast<unsigned char>(b[p]))) ++p;
        if (p < b.size() && b[p] == '#') {
            while (p < b.size() && b[p] != '\n') ++p;
            continue;
        }
        const std::size_t s = p;
        while (p < b.size() && std::isdigit(static_cast<unsigned char>(b[p]))) ++p;
        if (s == p || p - s > 12) return label + ": OFF header has no vertex and face counts";
        counts[got++] = std::stoull(b.substr(s, p - s));
    }
    if (got < 2) return label + ": OFF header has no vertex and face counts";
    if (counts[0] > kMaxVertices) return tooMany(label, "OFF vertex count", counts[0], kMaxVertices);
    if (counts[1] > kMaxSceneTriangles) return tooMany(label, "OFF face count", counts[1], kMaxSceneTriangles);
    const std::size_t rest = b.size() - p;
    if (counts[0] > rest / 6 || counts[1] > rest / 8)  // "x y z\n" and "3 a b c\n" at least
        return label + ": OFF header counts " + std::to_string(counts[0]) + " vertices and " + std::to_string(counts[1]) +
               " faces, more than the file's " + std::to_string(rest) + " bytes hold";
    if (counts[1] == 0) return label + ": no faces (a mesh needs at least one triangle)";
    return "";
}

// glTF 2.0: every index points into its array, every accessor lies inside its buffer view and
// every view inside its buffer (computed without overflow), the node graph is a forest; sparse
// accessors and accessors without a view are refused. assimp 5.2 trusts these (oss-fuzz
// 483102963, 483501004, assimp issues 6488, 6634, 6876: overflows in Accessor::ExtractData,
// ImportMeshes and ImportNode). `glbBytes` is the GLB's BIN chunk length (or -1 for a .gltf).
struct GltfChecker {
    const json::Json& root;
    const std::string& label;
    std::string error;

    std::size_t size(const char* array) const {
        const auto it = root.find(array);
        return it != root.end() && it->is_array() ? it->size() : 0;
    }
    bool fail(const std::string& where, const std::string& what) {
        if (error.empty()) error = label + ": " + where + ": " + what;
        return false;
    }
    // A whole number in [0, most] (JSON numbers: unsigned, or a float that is whole).
    bool whole(const json::Json& j, const std::string& where, std::uint64_t most, std::uint64_t& out) {
        if (j.is_number_unsigned() && j.get<std::uint64_t>() <= most) return out = j.get<std::uint64_t>(), true;
        if (j.is_number_integer() && j.get<std::int64_t>() >= 0 && std::uint64_t(j.get<std::int64_t>()) <= most)
            return out = std::uint64_t(j.get<std::int64_t>()), true;
        return fail(where, "must be a whole number in [0," + std::to_string(most) + "], got " + json::shown(j));
    }
    // obj[key], if present, is an index into root[array].
    bool ref(const json::Json& obj, const char* key, const char* array, const std::string& where) {
        if (!obj.is_object()) return fail(where, "must be an object");
        const auto it = obj.find(key);
        if (it == obj.end()) return true;
        std::uint64_t i = 0;
        const std::size_t n = size(array);
        if (n == 0) return fail(where + "." + key, std::string("points into ") + array + ", which is empty");
        return whole(*it, where + "." + key, n - 1, i);
    }
    bool textureInfo(const json::Json& obj, const char* key, const std::string& where) {
        const auto it = obj.find(key);
        return it == obj.end() || ref(*it, "index", "textures", where + "." + key);
    }

    bool run(long long glbBytes) {
        const auto asset = root.find("asset");
        if (asset == root.end() || !asset->is_object() || !asset->contains("version") || !(*asset)["version"].is_string())
            return fail("asset.version", "missing (not a glTF 2.0 file)");
        if ((*asset)["version"].get<std::string>().rfind("2.", 0) != 0)
            return fail("asset.version", "glTF " + json::shown((*asset)["version"]) + " is not supported (glTF 2.0 only)");
        for (const char* array : {"buffers", "bufferViews", "accessors", "meshes", "nodes", "scenes", "materials",
                                  "textures", "images", "samplers", "skins", "animations", "cameras"})
            if (root.contains(array) && !root[array].is_array()) return fail(array, "must be an array");
        std::vector<std::uint64_t> bufferBytes, viewBytes, viewStride;
        for (std::size_t i = 0; i < size("buffers"); ++i) {
            const json::Json& buf = root["buffers"][i];
            const std::string where = "buffers[" + std::to_string(i) + "]";
            std::uint64_t n = 0;
            if (!buf.is_object() || !buf.contains("byteLength")) return fail(where, "has no byteLength");
            if (!whole(buf["byteLength"], where + ".byteLength", kMaxModelFileBytes, n)) return false;
            if (!buf.contains("uri")) {
                if (i != 0 || glbBytes < 0) return fail(where, "has no uri (only a .glb's first buffer may)");
                if (n > std::uint64_t(glbBytes))
                    return fail(where + ".byteLength", std::to_string(n) + " is more than the GLB's " + std::to_string(glbBytes) + "-byte BIN chunk");
            } else if (!buf["uri"].is_string()) {
                return fail(where + ".uri", "must be a string");
            }
            bufferBytes.push_back(n);
        }
        for (std::size_t i = 0; i < size("bufferViews"); ++i) {
            const json::Json& v = root["bufferViews"][i];
            const std::string where = "bufferViews[" + std::to_string(i) + "]";
            std::uint64_t buffer = 0, offset = 0, length = 0, stride = 0;
            if (!v.is_object() || !v.contains("buffer") || !v.contains("byteLength")) return fail(where, "needs buffer and byteLength");
            if (bufferBytes.empty()) return fail(where + ".buffer", "points into buffers, which is empty");
            if (!whole(v["buffer"], where + ".buffer", bufferBytes.size() - 1, buffer)) return false;
            if (v.contains("byteOffset") && !whole(v["byteOffset"], where + ".byteOffset", bufferBytes[buffer], offset)) return false;
            if (!whole(v["byteLength"], where + ".byteLength", bufferBytes[buffer] - offset, length)) return false;
            if (v.contains("byteStride") && (!whole(v["byteStride"], where + ".byteStride", 252, stride) || stride < 4))
                return fail(where + ".byteStride", "must be in [4,252]");
            viewBytes.push_back(length);
            viewStride.push_back(stride);
        }
        static const std::map<std::string, int> kComponents = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                               {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
        static const std::map<std::uint64_t, int> kComponentBytes = {{5120, 1}, {5121, 1}, {5122, 2},
                                                                     {5123, 2}, {5125, 4}, {5126, 4}};
        for (std::size_t i = 0; i < size("accessors"); ++i) {
            const json::Json& a = root["accessors"][i];
            const std::string where = "accessors[" + std::to_string(i) + "]";
            if (!a.is_object()) return fail(where, "must be an object");
            if (a.contains("sparse")) return fail(where + ".sparse", "sparse accessors are not supported");
            if (!a.contains("bufferView")) return fail(where, "has no bufferView (accessors of zeros are not supported)");
            std::uint64_t view = 0, offset = 0, count = 0, type = 0;
            if (viewBytes.empty()) return fail(where + ".bufferView", "points into bufferViews, which is empty");
            if (!whole(a["bufferView"], where + ".bufferView", viewBytes.size() - 1, view)) return false;
            if (!a.contains("componentType") || !whole(a["componentType"], where + ".componentType", 6000, type) ||
                !kComponentBytes.count(type))
                return fail(where + ".componentType", "must be one of 5120, 5121, 5122, 5123, 5125, 5126");
            if (!a.contains("type") || !a["type"].is_string() || !kComponents.count(a["type"].get<std::string>()))
                return fail(where + ".type", "must be SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4");
            if (!a.contains("count") || !whole(a["count"], where + ".count", kMaxVertices, count) || count == 0)
                return fail(where + ".count", "must be in [1," + std::to_string(kMaxVertices) + "]");
            if (a.contains("byteOffset") && !whole(a["byteOffset"], where + ".byteOffset", viewBytes[view], offset)) return false;
            const std::uint64_t element = std::uint64_t(kComponents.at(a["type"].get<std::string>())) * std::uint64_t(kComponentBytes.at(type));
            const std::uint64_t stride = viewStride[view] ? viewStride[view] : element;
            // At most 3 * 2^24 elements of at most 252 bytes: no overflow in 64 bits.
            if (offset + stride * (count - 1) + element > viewBytes[view])
                return fail(where, std::to_string(count) + " elements from byte " + std::to_string(offset) +
                                       " run past the end of its " + std::to_string(viewBytes[view]) + "-byte buffer view");
        }
        for (std::size_t i = 0; i < size("images"); ++i)
            if (!ref(root["images"][i], "bufferView", "bufferViews", "images[" + std::to_string(i) + "]")) return false;
        for (std::size_t i = 0; i < size("textures"); ++i) {
            const std::string where = "textures[" + std::to_string(i) + "]";
            if (!ref(root["textures"][i], "source", "images", where) || !ref(root["textures"][i], "sampler", "samplers", where)) return false;
        }
        for (std::size_t i = 0; i < size("materials"); ++i) {
            const json::Json& m = root["materials"][i];
            const std::string where = "materials[" + std::to_string(i) + "]";
            if (!m.is_object()) return fail(where, "must be an object");
            if (m.contains("pbrMetallicRoughness")) {
                const json::Json& pbr = m["pbrMetallicRoughness"];
                if (!pbr.is_object()) return fail(where + ".pbrMetallicRoughness", "must be an object");
                if (!textureInfo(pbr, "baseColorTexture", where + ".pbrMetallicRoughness") ||
                    !textureInfo(pbr, "metallicRoughnessTexture", where + ".pbrMetallicRoughness"))
                    return false;
            }
            for (const char* t : {"normalTexture", "occlusionTexture", "emissiveTexture"})
                if (!textureInfo(m, t, where)) return false;
        }
        for (std::size_t i = 0; i < size("meshes"); ++i) {
            const json::Json& mesh = root["meshes"][i];
            const std::string where = "meshes[" + std::to_string(i) + "]";
            if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array() || mesh["primitives"].empty())
                return fail(where + ".primitives", "must be a non-empty array");
            if (mesh.contains("weights") || mesh["primitives"][0].contains("targets"))
                return fail(where, "morph targets are not supported");
            for (std::size_t k = 0; k < mesh["primitives"].size(); ++k) {
                const json::Json& prim = mesh["primitives"][k];
                const std::string pw = where + ".primitives[" + std::to_string(k) + "]";
                if (!prim.is_object() || !prim.contains("attributes") || !prim["attributes"].is_object() ||
                    !prim["attributes"].contains("POSITION"))
                    return fail(pw + ".attributes", "must have POSITION");
                if (prim.contains("targets")) return fail(pw + ".targets", "morph targets are not supported");
                for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                    std::uint64_t a = 0;
                    if (size("accessors") == 0 || !whole(it.value(), pw + ".attributes." + it.key(), size("accessors") - 1, a)) return fail(pw + ".attributes." + it.key(), "points past accessors");
                }
                if (!ref(prim, "indices", "accessors", pw) || !ref(prim, "material", "materials", pw)) return false;
            }
        }
        // Nodes: indices in range, and each node the child of at most one other and never its
        // own ancestor (a cycle would recurse in assimp without end).
        const std::size_t nodes = size("nodes");
        std::vector<int> parent(nodes, -1);
        for (std::size_t i = 0; i < nodes; ++i) {
            const json::Json& n = root["nodes"][i];
            const std::string where = "nodes[" + std::to_string(i) + "]";
            if (!ref(n, "mesh", "meshes", where) || !ref(n, "skin", "skins", where) || !ref(n, "camera", "cameras", where)) return false;
            if (n.contains("skin")) return fail(where + ".skin", "skinned meshes are not supported");
            if (n.contains("children")) {
                if (!n["children"].is_array()) return fail(where + ".children", "must be an array");
                for (const json::Json& c : n["children"]) {
                    std::uint64_t child = 0;
                    if (!whole(c, where + ".children", nodes - 1, child)) return false;
                    if (parent[child] != -1 || child == i) return fail(where + ".children", "node " + std::to_string(child) + " has two parents");
                    parent[child] = int(i);
                }
            }
        }
        for (std::size_t i = 0; i < nodes; ++i) {
            std::size_t steps = 0;
            for (int p = parent[i]; p != -1; p = parent[std::size_t(p)])
                if (++steps > nodes) return fail("nodes[" + std::to_string(i) + "]", "is its own ancestor");
        }
        for (std::size_t i = 0; i < size("scenes"); ++i) {
            const json::Json& s = root["scenes"][i];
            if (!s.is_object()) return fail("scenes[" + std::to_string(i) + "]", "must be an object");
            if (s.contains("nodes")) {
                if (!s["nodes"].is_array()) return fail("scenes[" + std::to_string(i) + "].nodes", "must be an array");
                for (const json::Json& n : s["nodes"]) {
                    std::uint64_t k = 0;
                    if (nodes == 0 || !whole(n, "scenes[" + std::to_string(i) + "].nodes", nodes - 1, k)) return fail("scenes[" + std::to_string(i) + "].nodes", "points past nodes");
                }
            }
        }
        if (!ref(root, "scene", "scenes", "glTF")) return false;
        if (size("animations") > 0) return fail("animations", "animated files are not supported");
        return true;
    }
};

std::string checkGltfJson(std::string_view text, const std::string& label, long long glbBytes) {
    json::Json root;
    std::string error;
    if (!json::parse(text, root, error)) return label + ": glTF JSON: " + oneLine(error);
    if (!root.is_object()) return label + ": glTF JSON is not an object";
    GltfChecker check{root, label, ""};
    check.run(glbBytes);
    return oneLine(check.error);
}

std::string checkGlb(const std::string& b, const std::string& label) {
    if (!startsWith(b, "glTF") || b.size() < 20) return label + ": not a GLB file (it starts with " + head(b) + ")";
    if (le32(b, 4) != 2) return label + ": GLB version " + std::to_string(le32(b, 4)) + " is not supported (2 only)";
    if (le32(b, 8) != b.size())
        return label + ": GLB header says " + std::to_string(le32(b, 8)) + " bytes, the file has " + std::to_string(b.size());
    const std::uint64_t jsonLength = le32(b, 12);
    if (le32(b, 16) != 0x4E4F534Au || 20 + jsonLength > b.size()) return label + ": GLB's first chunk is not a whole JSON chunk";
    long long binBytes = 0;
    const std::uint64_t bin = 20 + jsonLength;
    if (bin + 8 <= b.size()) {
        const std::uint64_t binLength = le32(b, std::size_t(bin));
        if (le32(b, std::size_t(bin) + 4) != 0x004E4942u || bin + 8 + binLength > b.size())
            return label + ": GLB's second chunk is not a whole BIN chunk";
        binBytes = (long long)binLength;
    }
    return checkGltfJson(std::string_view(b).substr(20, std::size_t(jsonLength)), label, binBytes);
}

// Collada: every data array's start tag carries its count, a number the file can hold. assimp 5.2
// dereferences a null pointer for an array without one (found by fuzz_assimp:
// tests/fuzz/regressions/assimp/dae_array_without_count.dae).
std::string checkCollada(const std::string& b, const std::string& label) {
    if (b.substr(0, 4096).find("<COLLADA") == std::string::npos) return label + ": not a Collada file (no <COLLADA> element at its start)";
    for (const char* tag : {"<float_array", "<int_array", "<Name_array", "<IDREF_array", "<bool_array", "<SIDREF_array", "<token_array"}) {
        for (std::size_t at = b.find(tag); at != std::string::npos; at = b.find(tag, at + 1)) {
            const std::size_t close = b.find('>', at);
            const std::string start = b.substr(at, close == std::string::npos ? std::string::npos : close - at);
            const std::size_t c = start.find(" count=\"");
            char* end = nullptr;
            const unsigned long long n = c == std::string::npos ? 0 : std::strtoull(start.c_str() + c + 8, &end, 10);
            if (c == std::string::npos || !end || *end != '"')
                return label + ": Collada " + (tag + 1) + " without a count (byte " + std::to_string(at) + ")";
            if (n == 0) return label + ": Collada " + (tag + 1) + " of count 0 (byte " + std::to_string(at) + ")";  // null data in assimp too
            if (n > b.size() / 2 + 1 || n > 4 * kMaxVertices)
                return label + ": Collada " + (tag + 1) + " counts " + std::to_string(n) + " values, more than the file holds";
        }
    }
    // Index lists hold whole numbers a frame's vertices can reach: assimp 5.2 read a stray byte in
    // a <p> as a huge index and allocated 800 MB for it (tests/fuzz/regressions/assimp/dae_p_stray_byte_800mb.dae).
    for (const char* tag : {"<p>", "<vcount>", "<h>"}) {
        const std::string closing = std::string("</") + (tag + 1);
        for (std::size_t at = b.find(tag); at != std::string::npos; at = b.find(tag, at + 1)) {
            const std::size_t from = at + std::strlen(tag), to = b.find(closing, from);
            if (to == std::string::npos) return label + ": Collada " + tag + " not closed (byte " + std::to_string(at) + ")";
            unsigned long long value = 0;
            for (std::size_t i = from; i < to; ++i) {
                const unsigned char ch = static_cast<unsigned char>(b[i]);
                if (std::isdigit(ch)) {
                    value = value * 10 + (ch - '0');
                    if (value > kMaxVertices) return label + ": Collada " + tag + " index past " + std::to_string(kMaxVertices) + " (byte " + std::to_string(i) + ")";
                } else if (std::isspace(ch)) {
                    value = 0;
                } else {
                    return label + ": Collada " + tag + " holds '" + oneLine(std::string(1, char(ch))) + "', not an index (byte " + std::to_string(i) + ")";
                }
            }
        }
    }
    return "";
}

// An ASCII FBX's Connections: an "OO" link (child, parent) from an object to itself, or a chain of
// first parents that comes back to where it began, makes assimp's importer recurse without end (a
// stack overflow: the fuzzer's C: "OO",200,200, tests/fuzz/regressions/assimp).
std::string checkFbxConnections(const std::string& b, const std::string& label) {
    std::map<long long, long long> parent;
    for (std::size_t at = b.find("\"OO\""); at != std::string::npos; at = b.find("\"OO\"", at + 4)) {
        const char* p = b.c_str() + at + 4;
        long long ids[2];
        bool ok = true;
        for (long long& id : ids) {
            while (*p == ' ' || *p == '\t') ++p;
            if (*p != ',') { ok = false; break; }
            ++p;
            while (*p == ' ' || *p == '\t') ++p;
            char* end = nullptr;
            id = std::strtoll(p, &end, 10);
            if (end == p) { ok = false; break; }
            p = end;
        }
        if (!ok) continue;
        if (ids[0] == ids[1]) return label + ": Connections: object " + std::to_string(ids[0]) + " is its own parent";
        parent.emplace(ids[0], ids[1]);
    }
    for (const auto& link : parent) {
        std::size_t steps = 0;
        for (auto it = parent.find(link.first); it != parent.end(); it = parent.find(it->second))
            if (++steps > parent.size()) return label + ": Connections: object " + std::to_string(link.first) + " is its own ancestor";
    }
    return "";
}

std::string checkFormat(const Format& f, const std::string& b, const std::string& label) {
    if (b.empty()) return label + ": empty file";
    const std::string ext = f.ext;
    if (ext == ".ply") return checkPly(b, label);
    if (ext == ".stl") return checkStl(b, label);
    if (ext == ".off") return checkOff(b, label);
    if (ext == ".glb") return checkGlb(b, label);
    if (ext == ".gltf") {
        const std::size_t first = b.find_first_not_of(" \t\r\n");
        if (first == std::string::npos || b[first] != '{') return label + ": not a glTF file (no JSON object; it starts with " + head(b) + ")";
        return checkGltfJson(b, label, -1);
    }
    if (ext == ".dae") return checkCollada(b, label);
    if (ext == ".3ds") {
        if (b.size() < 6 || static_cast<unsigned char>(b[0]) != 0x4d || static_cast<unsigned char>(b[1]) != 0x4d)
            return label + ": not a 3DS file (it starts with " + head(b) + ")";
        if (le32(b, 2) > b.size() || le32(b, 2) < 6)
            return label + ": 3DS main chunk says " + std::to_string(le32(b, 2)) + " bytes, the file has " + std::to_string(b.size());
        return "";
    }
    if (ext == ".fbx") {
        if (startsWith(b, "Kaydara FBX Binary")) return "";
        if (b.substr(0, 4096).find("FBXHeaderExtension") != std::string::npos) return checkFbxConnections(b, label);
        return label + ": not an FBX file (no 'Kaydara FBX Binary' or FBXHeaderExtension at its start)";
    }
    return "";
}

// ---- assimp: only these importers, files opened only when regular and under the cap ----

// Opens what assimp asks for (the model, a .gltf's buffers, a texture it reads itself) only when
// it is a regular file under the model file cap: a FIFO or device is never opened, so loading
// never hangs.
class GuardedIO : public Assimp::DefaultIOSystem {
public:
    explicit GuardedIO(bool noFiles = false) : noFiles_(noFiles) {}
    bool Exists(const char* file) const override {
        return !noFiles_ && file && regularFileProblem(file).empty();  // the default's fopen would block on a FIFO
    }
    Assimp::IOStream* Open(const char* file, const char* mode) override {
        const std::string path = file ? file : "";
        if (noFiles_) return refuse(oneLine(path) + ": external files are not read from a model in memory");
        if (std::string p = regularFileProblem(path); !p.empty()) return refuse(path + ": " + p);
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0 || std::uint64_t(st.st_size) > kMaxModelFileBytes)
            return refuse(path + ": larger than the " + std::to_string(kMaxModelFileBytes >> 20) + " MiB model file limit");
        if (mode && std::strchr(mode, 'w')) return refuse(path + ": not opened for writing");
        return Assimp::DefaultIOSystem::Open(file, mode);
    }
    std::string refused;

private:
    bool noFiles_ = false;
    Assimp::IOStream* refuse(const std::string& why) {
        if (refused.empty()) refused = why;
        return nullptr;
    }
};

void keepOnlyOurImporters(Assimp::Importer& importer) {
    std::set<std::string> wanted;
    for (const Format& f : kFormats) wanted.insert(f.importer);
    std::vector<Assimp::BaseImporter*> drop;
    for (std::size_t i = 0; i < importer.GetImporterCount(); ++i) {
        const aiImporterDesc* d = importer.GetImporterInfo(i);
        bool keep = false;
        if (d && d->mFileExtensions) {
            std::string exts = d->mFileExtensions;
            std::size_t p = 0;
            while (p < exts.size()) {
                std::size_t q = exts.find(' ', p);
                if (q == std::string::npos) q = exts.size();
                keep = keep || wanted.count(exts.substr(p, q - p));
                p = q + 1;
            }
        }
        if (!keep) drop.push_back(importer.GetImporter(i));
    }
    // Unregistering hands the importer back to us (assimp does not delete it).
    for (Assimp::BaseImporter* b : drop)
        if (importer.UnregisterLoader(b) == aiReturn_SUCCESS) delete b;
}

// Read with validation alone (indices in range, counts consistent), then the rest once each
// mesh's primitive types say what its faces are: assimp 5.2's PLY reader marks triangle meshes
// as polygons, and its triangulation then fails its own check (assimp issue 4871).
constexpr unsigned kReadSteps = aiProcess_ValidateDataStructure;
constexpr unsigned kLaterSteps = aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType |
                                 aiProcess_PreTransformVertices;

void fixPrimitiveTypes(const aiScene& scene) {
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
        aiMesh* m = scene.mMeshes[i];
        if (!m) continue;
        unsigned types = 0;
        for (unsigned k = 0; k < m->mNumFaces; ++k) {
            const unsigned n = m->mFaces[k].mNumIndices;
            types |= n == 1 ? aiPrimitiveType_POINT : n == 2 ? aiPrimitiveType_LINE : n == 3 ? aiPrimitiveType_TRIANGLE : aiPrimitiveType_POLYGON;
        }
        m->mPrimitiveTypes = types;
    }
}

// One import: `read` reads and validates; the later steps run on what it read. assimp's errors,
// its exceptions and its internal checks (above) all end as nullptr and a reason.
// Debian's assimp is built ASSIMP_BUILD_SINGLETHREADED ("not thread-safe"): one import at a time.
std::mutex assimpMutex;

// STL facets whose corners run against their stored normals: a file that does so for most of
// its facets was written inside out (issue 28 §6), and its facets are turned around, as the OBJ
// reader turns a file wound against its `vn`. Returns how many facets were turned.
std::size_t windWithFacetNormals(const aiScene& scene) {
    std::size_t against = 0, with = 0;
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
        const aiMesh* m = scene.mMeshes[i];
        if (!m || !m->mNormals) continue;
        for (unsigned k = 0; k < m->mNumFaces; ++k) {
            const aiFace& face = m->mFaces[k];
            if (face.mNumIndices != 3) continue;
            const aiVector3D a = m->mVertices[face.mIndices[0]], b = m->mVertices[face.mIndices[1]],
                             c = m->mVertices[face.mIndices[2]];
            const float d = ((b - a) ^ (c - a)) * m->mNormals[face.mIndices[0]];
            if (d < 0) ++against;
            else if (d > 0) ++with;
        }
    }
    if (against <= with) return 0;
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
        aiMesh* m = scene.mMeshes[i];
        if (!m) continue;
        for (unsigned k = 0; k < m->mNumFaces; ++k)
            if (m->mFaces[k].mNumIndices == 3) std::swap(m->mFaces[k].mIndices[1], m->mFaces[k].mIndices[2]);
    }
    return against;
}

template <class Read>
const aiScene* importWith(Assimp::Importer& importer, const Format& f, Read read, std::string& why, std::string& note) {
    try {
        const aiScene* scene = read();
        if (!scene) return why = importer.GetErrorString(), nullptr;
        fixPrimitiveTypes(*scene);
        // STL's normals are its facets': dropped, so that facets sharing a corner share a vertex
        // (simplification needs them joined) and the normals are made at the crease angle; first
        // they say which way the file winds.
        const bool facetNormals = std::strcmp(f.ext, ".stl") == 0;
        if (facetNormals)
            if (const std::size_t turned = windWithFacetNormals(*scene))
                note = std::to_string(turned) + " facets run against their stored normals: the file was turned around";
        scene = importer.ApplyPostProcessing(kLaterSteps | (facetNormals ? unsigned(aiProcess_DropNormals) : 0u));
        if (!scene) why = importer.GetErrorString();
        return scene;
    } catch (const std::exception& e) {
        why = e.what();
        return nullptr;
    }
}

void configure(Assimp::Importer& importer) {
    keepOnlyOurImporters(importer);
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
}

// ---- From assimp's scene to the building step's source ----

// The turn into z-up (SPEC §1), as the matrix that maps the file's axes to the scene's.
glm::mat3 upTurn(const Format& f, const aiScene& scene) {
    const glm::mat3 yUp(glm::vec3(1, 0, 0), glm::vec3(0, 0, 1), glm::vec3(0, -1, 0));  // +90 deg about x: y -> z, z -> -y
    if (f.up == Up::Z) return glm::mat3(1);
    if (f.up == Up::Y) return yUp;
    int axis = 1, sign = 1;  // FBX's default: y up
    if (scene.mMetaData) {
        std::int32_t a = 1, g = 1;
        if (scene.mMetaData->Get("UpAxis", a)) axis = a;
        if (scene.mMetaData->Get("UpAxisSign", g)) sign = g;
    }
    const glm::vec3 up = glm::vec3(axis == 0, axis == 1, axis == 2) * float(sign < 0 ? -1 : 1);
    if (up == glm::vec3(0, 0, 1)) return glm::mat3(1);
    if (up == glm::vec3(0, 1, 0)) return yUp;
    // Any other: the rotation taking `up` to +z about their common perpendicular (or x for -z).
    const glm::vec3 z(0, 0, 1);
    glm::vec3 axisOf = glm::cross(up, z);
    if (glm::length(axisOf) < 0.5f) axisOf = glm::vec3(1, 0, 0);
    const float angle = std::acos(std::clamp(glm::dot(up, z), -1.0f, 1.0f));
    const glm::vec3 k = glm::normalize(axisOf);
    const glm::mat3 K(glm::vec3(0, k.z, -k.y), glm::vec3(-k.z, 0, k.x), glm::vec3(k.y, -k.x, 0));
    return glm::mat3(1) + std::sin(angle) * K + (1 - std::cos(angle)) * K * K;
}

glm::vec3 rgb(const aiColor4D& c) { return glm::clamp(glm::vec3(c.r, c.g, c.b), 0.0f, 1.0f); }

std::string embeddedName(const std::string& label, int index) {
    return label + " [embedded texture " + std::to_string(index) + "]";
}

// An embedded texture as an Image: compressed bytes (PNG, JPEG, ...) through the image loader's
// checks and stb_image; an uncompressed one is BGRA texels.
Result<Image> embeddedImage(const aiTexture& t, const std::string& name) {
    if (t.mHeight == 0) {
        if (!t.pcData || t.mWidth == 0) return Result<Image>::failure(name + ": empty");
        return decodeImage(std::string(reinterpret_cast<const char*>(t.pcData), t.mWidth), name);
    }
    if (t.mWidth > unsigned(kMaxImageSide) || t.mHeight > unsigned(kMaxImageSide) || !t.pcData)
        return Result<Image>::failure(name + ": " + std::to_string(t.mWidth) + "x" + std::to_string(t.mHeight) + " is over the limit");
    Image image(int(t.mWidth), int(t.mHeight));
    for (std::size_t i = 0; i < std::size_t(t.mWidth) * t.mHeight; ++i) {
        const aiTexel& s = t.pcData[i];
        std::uint8_t* d = &image.rgba[i * 4];
        d[0] = s.r, d[1] = s.g, d[2] = s.b, d[3] = s.a;
    }
    return image;
}

// One aiMaterial as the scene's material model reads it (color, ks, shininess, map_Kd). A
// material that gives no colour is a neutral light grey; glTF's metallic-roughness becomes a
// highlight that narrows and brightens as roughness falls.
ModelMaterial materialOf(const aiScene& scene, const aiMaterial& m, const std::string& label, const std::string& dir,
                         bool vertexColours, std::vector<std::string>& warnings) {
    ModelMaterial out;
    out.defined = true;
    aiString name;
    if (m.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) out.name = name.C_Str();
    aiColor4D c;
    const bool base = m.Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS;
    const bool assimpDefault = out.name == AI_DEFAULT_MATERIAL_NAME;
    if (base || (!assimpDefault && m.Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)) out.kd = rgb(c);
    else out.kd = vertexColours ? glm::vec3(1) : glm::vec3(0.8f);  // vertex colours are the colour as authored
    float roughness = 0;
    if (m.Get(AI_MATKEY_ROUGHNESS_FACTOR, roughness) == AI_SUCCESS && std::isfinite(roughness)) {
        const float r = std::clamp(roughness, 0.05f, 1.0f);
        out.ks = glm::vec3(0.5f * (1 - r));
        out.ns = std::clamp(2.0f / (r * r * r * r) - 2.0f, 1.0f, 1000.0f);
    } else {
        aiColor4D s;
        float ns = 0;
        if (m.Get(AI_MATKEY_COLOR_SPECULAR, s) == AI_SUCCESS) out.ks = rgb(s);
        else out.ks = glm::vec3(0.2f);
        if (m.Get(AI_MATKEY_SHININESS, ns) == AI_SUCCESS && std::isfinite(ns) && ns > 0) out.ns = std::clamp(ns, 1.0f, 1e4f);
    }
    aiString tex;
    if (m.GetTexture(aiTextureType_BASE_COLOR, 0, &tex) != AI_SUCCESS && m.GetTexture(aiTextureType_DIFFUSE, 0, &tex) != AI_SUCCESS)
        return out;
    out.mapKd = tex.C_Str();
    const auto [texture, index] = scene.GetEmbeddedTextureAndIndex(tex.C_Str());
    if (texture) {
        const std::string key = embeddedName(label, index);
        Result<Image> image = embeddedImage(*texture, key);
        if (image) {
            TextureLibrary::registerEmbedded(key, std::make_shared<const Image>(std::move(*image)));
            out.mapKdPath = key;
        } else {
            warnings.push_back(label + ": material " + oneLine(out.name) + ": " + image.error() + "; drawing the placeholder");
        }
        return out;
    }
    if (out.mapKd.rfind("data:", 0) == 0 || out.mapKd.rfind("*", 0) == 0) {
        warnings.push_back(label + ": material " + oneLine(out.name) + ": embedded texture " + oneLine(out.mapKd.substr(0, 40)) +
                           " not found in the file; drawing the placeholder");
        return out;
    }
    out.mapKdPath = TextureLibrary::resolve(out.mapKd, dir);
    if (out.mapKdPath.empty())
        warnings.push_back(label + ": material " + oneLine(out.name) + ": texture " + oneLine(out.mapKd) + " not found in " +
                           (dir.empty() ? "." : dir) + "/ or " + TextureLibrary::libraryDir() + "; drawing the placeholder");
    return out;
}

struct Colours {
    std::vector<glm::vec3> perPosition;  // empty: the file has none
};

// aiScene -> ModelSource: every triangle mesh (PreTransformVertices has placed them in the
// file's space), turned z-up; the checks OBJ gets (finite coordinates, the triangle cap).
std::string toSource(const aiScene& scene, const Format& f, detail::ModelSource& src, Colours& colours) {
    const std::string& label = src.label;
    std::size_t triangles = 0;
    bool anyColour = false;
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
        const aiMesh* m = scene.mMeshes[i];
        if (!m || !(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        triangles += m->mNumFaces;
        anyColour = anyColour || m->HasVertexColors(0);
        if (triangles > kMaxSceneTriangles)
            return label + ": more than " + std::to_string(kMaxSceneTriangles) + " triangles, the most a frame may hold";
    }
    if (triangles == 0) return label + ": no faces (a mesh needs at least one triangle)";
    const glm::mat3 turn = upTurn(f, scene);
    std::vector<int> materialIndex(scene.mNumMaterials, -1);
    for (unsigned i = 0; i < scene.mNumMeshes; ++i) {
        const aiMesh* m = scene.mMeshes[i];
        if (!m || !(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
        const std::uint32_t base = std::uint32_t(src.positions.size());
        const bool uvs = m->HasTextureCoords(0), normals = m->HasNormals();
        for (unsigned v = 0; v < m->mNumVertices; ++v) {
            const aiVector3D& p = m->mVertices[v];
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || std::fabs(p.x) > kMaxCoordinate ||
                std::fabs(p.y) > kMaxCoordinate || std::fabs(p.z) > kMaxCoordinate)
                return label + ": a vertex coordinate reads as not finite (or past 1e9)";
            src.positions.push_back(turn * glm::vec3(p.x, p.y, p.z));
            glm::vec3 n(0);
            if (normals) {
                const aiVector3D& q = m->mNormals[v];
                n = turn * glm::vec3(q.x, q.y, q.z);
                if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) n = glm::vec3(0);
            }
            src.normals.push_back(n);
            glm::vec2 t(0);
            if (uvs) {
                t = glm::vec2(m->mTextureCoords[0][v].x, m->mTextureCoords[0][v].y);
                if (!std::isfinite(t.x) || !std::isfinite(t.y)) return label + ": a texture coordinate reads as not finite";
            }
            src.texcoords.push_back(t);
            if (anyColour)
                colours.perPosition.push_back(m->HasVertexColors(0) ? rgb(m->mColors[0][v]) : glm::vec3(1));
        }
        if (m->mMaterialIndex >= scene.mNumMaterials) return label + ": a mesh names material " + std::to_string(m->mMaterialIndex) + " past the list";
        int& mat = materialIndex[m->mMaterialIndex];
        if (mat < 0) {
            mat = int(src.materials.size());
            src.materials.push_back(materialOf(scene, *scene.mMaterials[m->mMaterialIndex], label, src.dir, anyColour, src.warnings));
        }
        for (unsigned k = 0; k < m->mNumFaces; ++k) {
            const aiFace& face = m->mFaces[k];
            if (face.mNumIndices != 3) continue;  // points and lines of a mixed mesh are not drawn
            for (int c = 0; c < 3; ++c) {
                const unsigned idx = face.mIndices[c];
                if (idx >= m->mNumVertices) return label + ": a face index past the mesh's vertices";
                const std::uint32_t at = base + idx;
                src.corners.push_back({at, uvs ? at : detail::kSourceNone, normals ? at : detail::kSourceNone});
            }
            src.triMaterial.push_back(std::uint32_t(mat));
        }
    }
    if (src.triMaterial.empty()) return label + ": no faces (a mesh needs at least one triangle)";
    return "";
}

// Vertex colours onto the built meshes of every level. The building step splits and reorders
// vertices but keeps each one's fitted position and texture coordinate as computed from the
// source, so a vertex finds its colour by them (where two colours meet at one point with one
// texture coordinate, the first read wins).
void attachColours(Model& model, const detail::ModelSource& src, const Colours& colours) {
    if (colours.perPosition.empty()) return;
    struct Key {
        glm::vec3 p;
        glm::vec2 uv;
        bool operator==(const Key& o) const { return std::memcmp(this, &o, sizeof(Key)) == 0; }
    };
    struct Hash {
        std::size_t operator()(const Key& k) const {
            std::uint32_t w[5];
            std::memcpy(w, &k, sizeof w);
            std::size_t h = 1469598103934665603ull;
            for (std::uint32_t x : w) h = (h ^ x) * 1099511628211ull;
            return h;
        }
    };
    static_assert(sizeof(Key) == 20, "Key is hashed as its bytes");
    std::unordered_map<Key, glm::vec3, Hash> byVertex;
    for (const detail::SourceCorner& c : src.corners) {
        const glm::vec3 p = (src.positions[c.v] - model.centre) / model.halfExtent;  // as buildModel fits it
        const glm::vec2 uv = c.t != detail::kSourceNone ? glm::vec2(src.texcoords[c.t].x, 1.0f - src.texcoords[c.t].y) : glm::vec2(0);
        byVertex.emplace(Key{p, uv}, colours.perPosition[c.v]);
    }
    const auto paint = [&](Mesh& m) {
        m.colors.resize(m.positions.size(), glm::vec3(1));
        for (std::size_t i = 0; i < m.positions.size(); ++i)
            if (const auto it = byVertex.find(Key{m.positions[i], m.uvs[i]}); it != byVertex.end()) m.colors[i] = it->second;
    };
    for (ModelLevel& level : model.levels)
        for (ModelPart& part : level.parts) paint(part.mesh);
}

Result<Model> fromScene(const aiScene* scene, std::string why, const Format& f, const std::string& label,
                        const std::string& dir, const std::string& refused, const std::string& note, float creaseDeg,
                        char up = 'z') {
    if (!scene) {
        if (!refused.empty()) return Result<Model>::failure(label + ": " + oneLine(refused));
        if (why.empty()) why = "assimp read nothing";
        return Result<Model>::failure(label + ": " + f.name + ": " + oneLine(why.substr(0, 200)));
    }
    detail::ModelSource src;
    src.label = label;
    src.dir = dir;
    if (!note.empty()) src.warnings.push_back(label + ": " + note);
    Colours colours;
    if (std::string e = toSource(*scene, f, src, colours); !e.empty()) return Result<Model>::failure(e);
    if (up == 'y') {  // the object's "up" on top of the format's own turn (texview/model.h)
        detail::turnIntoZUp(src.positions);
        detail::turnIntoZUp(src.normals);
    }
    // The building step moves the source's arrays; the colours need the positions and corners.
    detail::ModelSource kept;
    if (!colours.perPosition.empty()) {
        kept.positions = src.positions;
        kept.texcoords = src.texcoords;
        kept.corners = src.corners;
    }
    Result<Model> model = detail::buildModelFromSource(std::move(src), creaseDeg);
    if (model) model->up = up == 'y' ? 'y' : 'z';
    if (model) attachColours(*model, kept, colours);
    return model;
}

Result<Model> parseChecked(const std::string& bytes, const Format& f, const std::string& label, float creaseDeg) {
    if (bytes.size() > kMaxModelFileBytes) return Result<Model>::failure(label + ": file too large");
    if (std::string e = checkFormat(f, bytes, label); !e.empty()) return Result<Model>::failure(e);
    std::lock_guard<std::mutex> lock(assimpMutex);
    Assimp::Importer importer;
    configure(importer);
    auto* io = new GuardedIO(true);  // the importer owns it; ReadFileFromMemory reads the rest through it
    importer.SetIOHandler(io);
    std::string why, note;
    const aiScene* scene = importWith(
        importer, f, [&] { return importer.ReadFileFromMemory(bytes.data(), bytes.size(), kReadSteps, f.importer); }, why,
        note);
    return fromScene(scene, why, f, label, "", io->refused, note, creaseDeg);
}

}  // namespace

bool detail::isAssimpPath(const std::string& path) { return formatOf(lowerExtension(path)) != nullptr; }

Result<Model> detail::loadModelAssimp(const std::string& path, float creaseDeg, char up) {
    const Format* f = formatOf(lowerExtension(path));
    if (!f) return Result<Model>::failure(oneLine(path) + ": not a model format texview reads");
    const std::string label = oneLine(path);
    std::string bytes;
    if (std::string e = readFileBytes(path, bytes, kMaxModelFileBytes); !e.empty()) return Result<Model>::failure(e);
    if (std::string e = checkFormat(*f, bytes, label); !e.empty()) return Result<Model>::failure(e);
    bytes = std::string();
    std::lock_guard<std::mutex> lock(assimpMutex);
    Assimp::Importer importer;
    configure(importer);
    auto* io = new GuardedIO;  // the importer owns it
    importer.SetIOHandler(io);
    std::string why, note;
    const aiScene* scene = importWith(importer, *f, [&] { return importer.ReadFile(path, kReadSteps); }, why, note);
    const std::string refused = io->refused;
    Result<Model> model =
        fromScene(scene, why, *f, label, std::filesystem::path(path).parent_path().string(), refused, note, creaseDeg, up);
    if (model) model->path = path;
    return model;
}

const std::vector<std::string>& modelExtensions() {
    static const std::vector<std::string> exts = [] {
        std::vector<std::string> e{".obj"};
        for (const Format& f : kFormats) e.push_back(f.ext);
        return e;
    }();
    return exts;
}

bool isModelPath(const std::string& path) {
    const std::string ext = lowerExtension(path);
    const auto& all = modelExtensions();
    return std::find(all.begin(), all.end(), ext) != all.end();
}

Result<Model> parseModelBytes(const std::string& bytes, const std::string& ext, const std::string& label, float creaseDeg) {
    std::string lower = ext;
    for (char& c : lower) c = char(std::tolower(static_cast<unsigned char>(c)));
    const Format* f = formatOf(lower);
    if (!f) return Result<Model>::failure(oneLine(label) + ": " + oneLine(ext) + " is not a format read through assimp");
    return parseChecked(bytes, *f, oneLine(label), creaseDeg);
}

}  // namespace texview
