#include <texview/model.h>
#include <texview/tangents.h>

#include "model_source.h"
#include "mtl.h"

#include <texview/fileio.h>
#include <texview/scene.h>
#include <texview/texture.h>

#include <glm/gtc/matrix_transform.hpp>
#include <meshoptimizer.h>
#include <tiny_obj_loader.h>

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <istream>
#include <map>
#include <mutex>
#include <optional>
#include <streambuf>
#include <system_error>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>

namespace texview {

namespace {

// A map_Bump names a normal map in the files Blender writes ("map_Bump -bm 1 brick_normal.png"),
// a height map in the MTL spec: its name decides (docs/models.md).
bool namesNormalMap(const std::string& file) {
    std::string base = std::filesystem::path(file).stem().string();
    std::transform(base.begin(), base.end(), base.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    for (const char* word : {"normal", "nrm", "norm"})
        if (base.find(word) != std::string::npos) return true;
    return base.size() > 2 && (base.compare(base.size() - 2, 2, "_n") == 0 || base.compare(base.size() - 2, 2, "-n") == 0);
}

// The MTL material's norm, map_Bump/bump and disp as the ModelMaterial's maps; `find` resolves a
// file as map_Kd's are (a warning, and "", when it is not there).
template <class Find>
void addMtlDetail(const mtl::Material& t, ModelMaterial& m, Find find) {
    const bool bumpIsNormal = !t.bump.empty() && namesNormalMap(t.bump);
    if (!t.norm.empty()) {
        m.normalMapPath = find(t.norm, t.normLine, "normal map");
        m.normalStrength = t.normBm;
    } else if (bumpIsNormal) {
        m.normalMapPath = find(t.bump, t.bumpLine, "normal map");
        m.normalStrength = t.bumpBm;
    }
    if (!t.bump.empty() && !(bumpIsNormal && t.norm.empty())) {
        m.heightMapPath = find(t.bump, t.bumpLine, "bump map");
        m.heightScale = 0.05f * t.bumpBm;
        m.heightMode = HeightMode::Bump;
    } else if (!t.disp.empty()) {
        m.heightMapPath = find(t.disp, t.dispLine, "displacement map");
        m.heightMode = HeightMode::Displace;
    }
}

}  // namespace

Object meshPartObject(const Object& o, const Model& model, const ModelPart& part) {
    Object p;
    meshPartObject(o, model, part, p);
    return p;
}

void meshPartObject(const Object& o, const Model& model, const ModelPart& part, Object& p) {
    p = o;  // copy-assigned: p's strings keep their storage, so a steady frame allocates nothing
    const ModelMaterial& mm = model.materials[part.material];
    if (o.fileMaterial && mm.defined) {
        p.material.color = mm.kd;
        p.material.ks = std::max({mm.ks.x, mm.ks.y, mm.ks.z});
        p.material.shininess = mm.ns;
    } else if (o.fileMaterial) {
        p.material.color = glm::vec3(kModelDefaultGrey);
        p.material.ks = kModelDefaultKs;
        p.material.shininess = kModelDefaultShininess;
    }
    if (o.fileTexture) {
        std::string image = std::move(p.texture.image);  // its storage, taken past the reset
        p.texture = TextureDesc{};
        p.texture.image = std::move(image);
        p.texture.image.clear();
        if (!mm.mapKd.empty()) {
            p.texture.type = TextureType::Image;
            p.texture.image = mm.mapKdPath;
            p.texture.scale = mm.mapScale;
            p.texture.offset = mm.mapOffset;
        }
    }
    if (!model.hasUvs && p.texture.projection == Projection::Uv) p.texture.projection = Projection::Box;
    // The MTL file's maps where the scene gives none (SPEC §8 through MTL, docs/models.md).
    if (o.normalMap.image.empty() && !mm.normalMapPath.empty() && model.hasUvs) {
        p.normalMap.image = mm.normalMapPath;
        p.normalMap.strength = mm.normalStrength;
        p.normalMap.yDown = false;
    }
    if (o.heightMap.image.empty() && !mm.heightMapPath.empty() && model.hasUvs) {
        p.heightMap.image = mm.heightMapPath;
        p.heightMap.scale = mm.heightScale;
        p.heightMap.mode = mm.heightMode;
    }
}

std::string modelTextureSource(const Model& model, const std::string& resolvedImage) {
    for (const ModelMaterial& m : model.materials)
        if (!m.mapKd.empty() && m.mapKdPath == resolvedImage)
            return model.path + ": " + m.mapKdWhere + ": map_Kd " + oneLine(m.mapKd);
    return model.path;
}

bool drawsTwoSided(const Object& o) { return o.sides == 2 || (o.sides == 0 && o.model && o.model->open); }

glm::mat4 Model::fileFromObject() const {
    return glm::scale(glm::translate(glm::mat4(1.0f), centre), glm::vec3(halfExtent));
}

Mesh Model::fullMesh() const {
    Mesh full;
    full.closed = true;
    if (levels.empty()) return full;
    for (const ModelPart& part : levels[0].parts) {
        const std::uint32_t base = std::uint32_t(full.positions.size());
        const Mesh& m = part.mesh;
        full.positions.insert(full.positions.end(), m.positions.begin(), m.positions.end());
        full.normals.insert(full.normals.end(), m.normals.begin(), m.normals.end());
        full.uvs.insert(full.uvs.end(), m.uvs.begin(), m.uvs.end());
        full.colors.insert(full.colors.end(), m.colors.begin(), m.colors.end());
        full.tangents.insert(full.tangents.end(), m.tangents.begin(), m.tangents.end());
        for (const std::uint32_t i : m.indices) full.indices.push_back(base + i);
    }
    return full;
}

std::vector<std::uint32_t> Model::triangleMaterials() const {
    std::vector<std::uint32_t> out;
    if (!levels.empty())
        for (const ModelPart& part : levels[0].parts) out.insert(out.end(), part.mesh.triangleCount(), part.material);
    return out;
}

namespace {

// ---- Checking the text: tinyobjloader reads leniently (a bad number is 0, an index is not
// checked), so every line it will read is checked here first, where the line number is known. ----

struct Line {
    const char* begin;
    const char* end;
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// The next whitespace-separated token of [p, end), or an empty one at the end.
Line nextToken(const char*& p, const char* end) {
    while (p < end && isSpace(*p)) ++p;
    const char* b = p;
    while (p < end && !isSpace(*p)) ++p;
    return {b, p};
}

std::string show(Line t) { return oneLine(std::string(t.begin, std::size_t(std::min<std::ptrdiff_t>(t.end - t.begin, 40)))); }

// A plain decimal number as tinyobjloader reads it: sign, digits, point, exponent. "nan", "inf"
// and hexadecimal floats are refused here, since tinyobjloader would read them as 0.
bool plainNumber(Line t, double& value) {
    const char* p = t.begin;
    if (p < t.end && (*p == '+' || *p == '-')) ++p;
    bool digits = false;
    while (p < t.end && *p >= '0' && *p <= '9') ++p, digits = true;
    if (p < t.end && *p == '.') {
        ++p;
        while (p < t.end && *p >= '0' && *p <= '9') ++p, digits = true;
    }
    if (!digits) return false;
    if (p < t.end && (*p == 'e' || *p == 'E')) {
        ++p;
        if (p < t.end && (*p == '+' || *p == '-')) ++p;
        bool exp = false;
        while (p < t.end && *p >= '0' && *p <= '9') ++p, exp = true;
        if (!exp) return false;
    }
    if (p != t.end) return false;
    // from_chars needs no copy of the token (a string and strtod per number were a quarter of
    // loading a 1 M-triangle file); out of range it leaves the value alone, so strtod says
    // whether that is an overflow (inf) or an underflow (0).
    const char* b = t.begin + (*t.begin == '+');
    if (std::from_chars(b, t.end, value).ec == std::errc::result_out_of_range)
        value = std::strtod(std::string(t.begin, t.end).c_str(), nullptr);
    return true;
}

// One index of a face corner: "" (absent) or a non-zero integer within int range.
bool plainIndex(const char* b, const char* e, long& value, bool& present) {
    present = b != e;
    if (!present) return true;
    const char* p = b;
    if (*p == '-' || *p == '+') ++p;
    if (p == e || e - p > 10) return false;
    long magnitude = 0;
    for (const char* q = p; q < e; ++q) {
        if (*q < '0' || *q > '9') return false;
        magnitude = magnitude * 10 + (*q - '0');
    }
    value = *b == '-' ? -magnitude : magnitude;
    return value != 0 && value >= -2147483647L && value <= 2147483647L;
}

struct Scan {
    std::size_t positions = 0, texcoords = 0, normals = 0;
    std::size_t triangles = 0;
    std::vector<std::uint32_t> faceLines;               // line of each face, in file order
    std::vector<std::uint32_t> usemtlLines;             // line of each usemtl, in file order
    std::vector<std::pair<std::string, std::uint32_t>> mtllibs;  // name, line
    // The largest positive index of each kind and its line: checked against the totals at the end,
    // since a face may name a vertex written after it.
    long maxIndex[3] = {0, 0, 0};
    std::uint32_t maxLine[3] = {0, 0, 0};
    // Vertex colours, `v x y z r g b`: empty, or one per vertex (white where a vertex has none).
    std::vector<glm::vec3> colors;
};

// The file as tinyobjloader must read it, or "" when it already reads as written. tinyobjloader
// splits fields only at spaces and tabs, so a form feed or vertical tab becomes a space; and it
// reads a face corner that ends in '/' ("f 1/ 2/ 3/") by taking the next corner's number as its
// texture coordinate, so those trailing slashes become spaces ("1/" is the vertex alone, as
// Blender reads it). Neither changes a line's length or the line count.
std::string tinyobjText(const std::string& text) {
    const auto trailingSlash = [&](std::size_t i) {
        const char n = i + 1 < text.size() ? text[i + 1] : '\n';
        return text[i] == '/' && (n == ' ' || n == '\t' || n == '\r' || n == '\n' || n == '\f' || n == '\v');
    };
    // One pass over the text: find_first_of("\f\v") called memchr once a character, and the
    // slashes' finds once a slash (six a face line of "f 1//1 2//2 3//3"): 3.5 % of the
    // 1 M-triangle model's load in perf.
    bool change = false;
    for (std::size_t i = 0; !change && i < text.size(); ++i) {
        const char c = text[i];
        change = c == '\f' || c == '\v' || (c == '/' && trailingSlash(i));
    }
    if (!change) return "";
    std::string out = text;
    for (char& c : out)
        if (c == '\f' || c == '\v') c = ' ';
    bool face = false, lineStart = true;
    for (std::size_t i = 0; i < out.size(); ++i) {
        const char c = out[i];
        if (c == '\n' || c == '\r') {
            lineStart = true, face = false;
            continue;
        }
        if (lineStart && c != ' ' && c != '\t') {
            face = c == 'f' && i + 1 < out.size() && (out[i + 1] == ' ' || out[i + 1] == '\t');
            lineStart = false;
        }
        if (!face || c != '/') continue;
        std::size_t j = i;
        while (j + 1 < out.size() && out[j + 1] == '/') ++j;  // "1//" ends in two
        const char n = j + 1 < out.size() ? out[j + 1] : '\n';
        if (n == ' ' || n == '\t' || n == '\r' || n == '\n')
            for (std::size_t k = i; k <= j; ++k) out[k] = ' ';
        i = j;
    }
    return out;
}

std::string checkText(const std::string& text, const std::string& label, Scan& scan) {
    if (text.empty()) return label + ": empty file";
    const char* const kinds[3] = {"vertex", "texture coordinate", "normal"};
    const char* p = text.data();
    const char* const end = p + text.size();
    std::uint32_t lineNo = 0;
    while (p < end) {
        ++lineNo;
        const char* eol = static_cast<const char*>(std::memchr(p, '\n', std::size_t(end - p)));
        if (!eol) eol = end;
        // A CR ends a line too, as tinyobjloader reads it: CR LF is one line end, a lone CR
        // (classic Mac files) another.
        const char* next = eol + 1;
        if (const char* cr = static_cast<const char*>(std::memchr(p, '\r', std::size_t(eol - p))); cr && cr + 1 != eol)
            eol = cr, next = cr + 1;
        const Line line{p, eol};
        p = next;
        // "FILE:LINE: ", made only for a message (once a line, it was a tenth of the check).
        const auto atLine = [&] { return label + ":" + std::to_string(lineNo) + ": "; };
        for (const char* c = line.begin; c < line.end; ++c) {
            const unsigned char u = static_cast<unsigned char>(*c);
            if (u < 0x20 && !isSpace(*c))
                return atLine() + "binary data (byte " + std::to_string(unsigned(u)) + "), not an OBJ text file";
        }
        const char* q = line.begin;
        const Line key = nextToken(q, line.end);
        const std::size_t keyLen = std::size_t(key.end - key.begin);
        const auto is = [&](const char* word) { return keyLen == std::strlen(word) && std::memcmp(key.begin, word, keyLen) == 0; };
        if (keyLen == 0 || key.begin[0] == '#') continue;
        if (is("v") || is("vt") || is("vn")) {
            const int need = is("vt") ? 1 : 3;
            const char* what = is("v") ? "vertex" : is("vt") ? "texture coordinate" : "normal";
            int count = 0;
            double values[6] = {0, 0, 0, 0, 0, 0};
            for (Line t = nextToken(q, line.end); t.begin != t.end; t = nextToken(q, line.end), ++count) {
                double value = 0;
                if (!plainNumber(t, value)) return atLine() + what + " coordinate '" + show(t) + "' is not a number";
                if (!std::isfinite(float(value))) return atLine() + what + " coordinate " + show(t) + " is not finite";
                // Past the scene's own coordinate limit the fit and the transforms overflow (a
                // vertex at 3e38 drew an empty frame): refused here, where the line is known.
                if (need == 3 && count < 3 && is("v") && std::fabs(value) > double(kMaxCoordinate))
                    return atLine() + "vertex coordinate " + show(t) + " is beyond +-1e9, the largest a scene may hold";
                if (count < 6) values[count] = value;
            }
            if (count < need)
                return atLine() + what + " has " + std::to_string(count) + " coordinates, needs " + std::to_string(need);
            if (is("v") && (count == 6 || !scan.colors.empty())) {
                // x y z r g b, as MeshLab, ZBrush and Blender write them; a vertex of 3 or 4
                // numbers among coloured ones is white.
                scan.colors.resize(scan.positions, glm::vec3(1));
                scan.colors.push_back(count == 6 ? glm::clamp(glm::vec3(values[3], values[4], values[5]), 0.0f, 1.0f)
                                                 : glm::vec3(1));
            }
            (is("v") ? scan.positions : is("vt") ? scan.texcoords : scan.normals) += 1;
        } else if (is("f")) {
            int corners = 0;
            int pattern = -1;  // which of v/vt/vn the corners carry: every corner the same
            for (Line t = nextToken(q, line.end); t.begin != t.end; t = nextToken(q, line.end), ++corners) {
                const char* parts[4] = {t.begin, nullptr, nullptr, nullptr};
                int n = 1;
                for (const char* c = t.begin; c < t.end; ++c)
                    if (*c == '/') {
                        if (n == 3) return atLine() + "face corner '" + show(t) + "' has more than 3 indices";
                        parts[n++] = c + 1;
                    }
                int mask = 0;
                for (int k = 0; k < n; ++k) {
                    const char* b = parts[k];
                    const char* e = k + 1 < n ? parts[k + 1] - 1 : t.end;
                    long value = 0;
                    bool present = false;
                    if (!plainIndex(b, e, value, present) || (k == 0 && !present))
                        return atLine() + "face corner '" + show(t) + "' is not a valid index";
                    if (!present) continue;
                    mask |= 1 << k;
                    const std::size_t count = k == 0 ? scan.positions : k == 1 ? scan.texcoords : scan.normals;
                    if (value < 0) {
                        if (std::size_t(-value) > count)
                            return atLine() + kinds[k] + " index " + std::to_string(value) + " out of range (" +
                                   std::to_string(count) + " before this line)";
                    } else if (value > scan.maxIndex[k]) {
                        scan.maxIndex[k] = value;
                        scan.maxLine[k] = lineNo;
                    }
                }
                if (pattern >= 0 && mask != pattern) return atLine() + "face corners mix index forms ('" + show(t) + "')";
                pattern = mask;
            }
            if (corners < 3) return atLine() + "face has " + std::to_string(corners) + " vertices, needs at least 3";
            scan.triangles += std::size_t(corners - 2);
            if (scan.triangles > kMaxSceneTriangles)
                return atLine() + "more than " + std::to_string(kMaxSceneTriangles) + " triangles, the most a frame may hold";
            scan.faceLines.push_back(lineNo);
        } else if (is("usemtl")) {
            scan.usemtlLines.push_back(lineNo);
        } else if (is("mtllib")) {
            // The rest of the line: mtl::readLibrary splits it into names.
            scan.mtllibs.emplace_back(std::string(q, line.end), lineNo);
        }
        // o, g, s, l, p and the rest: groups and smoothing groups draw as one mesh; lines, points and
        // free-form geometry are not drawn.
    }
    for (int k = 0; k < 3; ++k) {
        const std::size_t count = k == 0 ? scan.positions : k == 1 ? scan.texcoords : scan.normals;
        if (std::size_t(scan.maxIndex[k]) > count)
            return label + ":" + std::to_string(scan.maxLine[k]) + ": " + kinds[k] + " index " +
                   std::to_string(scan.maxIndex[k]) + " out of range (the file has " + std::to_string(count) + ")";
    }
    if (scan.triangles == 0) return label + ": no faces (a mesh needs at least one triangle)";
    return "";
}

// ---- Reading through tinyobjloader's callbacks: vertices, faces and materials in file order. ----

struct MemoryBuffer : std::streambuf {
    MemoryBuffer(const char* b, std::size_t n) {
        char* p = const_cast<char*>(b);  // read only: std::streambuf wants char*
        setg(p, p, p + n);
    }
};

struct Corner {
    std::uint32_t v, t, n;  // 0-based; kNone when absent
};
constexpr std::uint32_t kNone = ~0u;

// A job on a second thread beside the load's own (an OBJ's open-edge check beside level 0, a
// level's clusters beside the simplification of the next): what it computes is the same as when
// run in line, so the model does not depend on the threads. wait() joins and rethrows what the
// job threw; the destructor joins too, so an exception on the loading thread cannot leave it
// running. One core: run in line.
class Background {
public:
    template <class F>
    explicit Background(F&& f) {
        if (std::thread::hardware_concurrency() <= 1) {
            run(f);
            return;
        }
        try {
            thread_ = std::thread([this, f]() mutable { run(f); });
        } catch (const std::system_error&) {  // no thread to be had: in line
            run(f);
        }
    }
    Background(const Background&) = delete;
    Background& operator=(const Background&) = delete;
    ~Background() {
        if (thread_.joinable()) thread_.join();
    }
    void wait() {
        if (thread_.joinable()) thread_.join();
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    }

private:
    template <class F>
    void run(F& f) {
        try {
            f();
        } catch (...) {
            error_ = std::current_exception();
        }
    }
    std::thread thread_;
    std::exception_ptr error_;
};

struct Reader {
    const Scan* scan = nullptr;
    std::string label, dir;
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> texcoords;
    std::vector<Corner> corners;            // 3 per triangle
    std::vector<std::uint32_t> triMaterial;  // into `materials`
    std::vector<ModelMaterial> materials;
    std::map<std::string, std::uint32_t> byName;
    mtl::Library lib;                        // what the MTL files define
    std::uint32_t current = kNone;           // material of the faces that follow
    std::size_t faces = 0, usemtls = 0;
    std::string error;
    std::vector<std::string> warnings;
    std::vector<std::pair<std::string, std::uint32_t>> undefined;  // usemtl names no MTL file defines, first line

    std::uint32_t materialNamed(const std::string& name) {
        if (auto it = byName.find(name); it != byName.end()) return it->second;
        ModelMaterial m;
        m.name = name;
        if (auto it = name.empty() ? lib.byName.end() : lib.byName.find(name); it != lib.byName.end()) {
            const mtl::Material& t = lib.materials[it->second];
            m.defined = true;
            m.kd = glm::clamp(t.kd, 0.0f, 1.0f);
            m.ks = glm::clamp(t.ks, 0.0f, 1.0f);
            m.ns = std::clamp(t.ns, 0.0f, 1e4f);
            // illum 0 (colour) and 1 (colour and ambient) have no highlight. Ns 0, and no Ns outside
            // illum 2, are Blender's roughness 1: no highlight; no Ns under illum 2 is its roughness
            // 0, as Ns 1000 reads there (docs/models.md, "MTL files as other tools write them").
            if (t.illum == 0 || t.illum == 1 || (t.hasNs && t.ns <= 0) || (!t.hasNs && t.illum != 2)) m.ks = glm::vec3(0);
            if (!t.hasNs && t.illum == 2) m.ns = 1000;
            m.mapKd = t.mapKd;
            m.mapScale = t.mapScale;
            // MTL's v runs up the image, texview's down (SPEC §4): v' = 1 - (v * s + o) on v' = 1 - v.
            m.mapOffset = glm::vec2(t.mapOffset.x, 1.0f - t.mapScale.y - t.mapOffset.y);
            m.mapKdWhere = t.file + ":" + std::to_string(t.mapKdLine);
            const std::string mtlDir = std::filesystem::path(t.file).parent_path().string();
            std::vector<std::string> dirs{dir};
            if (mtlDir != dir) dirs.push_back(mtlDir);
            const std::string library = TextureLibrary::libraryDir();
            // Where tools put textures beside the model, then the project's texture library.
            for (const char* sub : {"textures", "Textures", "tex", "maps", "images"}) {
                std::error_code ec;
                const std::filesystem::path p = std::filesystem::path(dir.empty() ? "." : dir) / sub;
                if (std::filesystem::is_directory(p, ec)) dirs.push_back(dir.empty() ? std::string(sub) : p.string());
            }
            dirs.push_back(library);
            // A map's file found, or "" with a warning naming the MTL line.
            auto find = [&](const std::string& written, const std::string& where, const char* what) {
                bool asWritten = false;
                const std::string path = mtl::findFile(written, dirs, asWritten);
                const std::string at = where + ": material " + oneLine(name) + ": " + what + " " + oneLine(written);
                if (path.empty())
                    warnings.push_back(at + " not found in " + (dir.empty() ? "." : dir) + "/ or " + library +
                                       " (nor by its name, in any letter case); " +
                                       (std::string(what) == "texture" ? "drawing the placeholder" : "drawn without it"));
                else if (!asWritten)
                    warnings.push_back(at + " not found as written; using " + oneLine(path));
                return path;
            };
            if (!m.mapKd.empty()) m.mapKdPath = find(m.mapKd, m.mapKdWhere, "texture");
            addMtlDetail(t, m, [&](const std::string& written, std::uint32_t line, const char* what) {
                return find(written, t.file + ":" + std::to_string(line), what);
            });
        } else if (!name.empty()) {
            m.missing = true;
            const std::size_t k = usemtls - 1;
            undefined.emplace_back(name, k < scan->usemtlLines.size() ? scan->usemtlLines[k] : 0);
        }
        const std::uint32_t index = std::uint32_t(materials.size());
        materials.push_back(std::move(m));
        byName.emplace(name, index);
        return index;
    }

    // One warning for every usemtl name no MTL file defines (5 000 of them are still one line).
    void warnUndefined() {
        if (undefined.empty()) return;
        const std::string first = label + ":" + std::to_string(undefined[0].second) + ": material ";
        if (undefined.size() == 1) {
            warnings.push_back(first + oneLine(undefined[0].first) + " is defined in no MTL file read; drawing it light grey");
            return;
        }
        std::string names;
        const std::size_t shown = std::min<std::size_t>(undefined.size(), 3);
        for (std::size_t i = 0; i < shown; ++i) names += (i ? ", " : "") + oneLine(undefined[i].first);
        if (undefined.size() > shown) names += " and " + std::to_string(undefined.size() - shown) + " more";
        warnings.push_back(label + ":" + std::to_string(undefined[0].second) + ": " + std::to_string(undefined.size()) +
                           " materials are defined in no MTL file read (" + names + "); drawing them light grey");
    }

    void face(const tinyobj::index_t* idx, int n) {
        if (!error.empty()) return;
        const std::uint32_t line = faces < scan->faceLines.size() ? scan->faceLines[faces] : 0;
        ++faces;
        if (current == kNone) current = materialNamed("");
        // OBJ indices are 1-based, negative ones count back from the last vertex read before this
        // face (`read`); a positive one may name a vertex written after it (of `count` in all).
        const auto resolve = [&](int i, std::size_t read, std::size_t count, std::uint32_t& out) {
            if (i == 0) return out = kNone, true;
            const long long r = i > 0 ? (long long)i - 1 : (long long)read + i;
            if (r < 0 || r >= (long long)count) return false;
            out = std::uint32_t(r);
            return true;
        };
        Corner c[64];
        std::vector<Corner> many;
        Corner* cs = c;
        if (n > 64) {
            many.resize(std::size_t(n));
            cs = many.data();
        }
        for (int k = 0; k < n; ++k) {
            // Checked before: this catches only a disagreement between the check and tinyobjloader.
            if (!resolve(idx[k].vertex_index, positions.size(), scan->positions, cs[k].v) || cs[k].v == kNone ||
                !resolve(idx[k].texcoord_index, texcoords.size(), scan->texcoords, cs[k].t) ||
                !resolve(idx[k].normal_index, normals.size(), scan->normals, cs[k].n)) {
                error = label + ":" + std::to_string(line) + ": index out of range";
                return;
            }
        }
        // A fan from the first corner: exact for convex polygons. A face of more corners may name
        // vertices written after it, so concave ones are cut again once every vertex is read
        // (cutConcavePolygons), into the same n - 2 triangles.
        if (n > 3) polygons.push_back({triMaterial.size(), std::uint32_t(n), line});
        for (int k = 1; k + 1 < n; ++k) {
            corners.push_back(cs[0]);
            corners.push_back(cs[k]);
            corners.push_back(cs[k + 1]);
            triMaterial.push_back(current);
        }
    }

    struct Polygon {
        std::size_t firstTriangle;
        std::uint32_t corners, line;
    };
    std::vector<Polygon> polygons;  // faces of more than 3 corners, as fans
    void cutConcavePolygons();
    bool open() const;
    void windWithNormals();
};

// Some edge between positions (equal by value: files of unshared corners count as joined) has
// one triangle.
bool Reader::open() const {
    // Positions numbered by value (-0 as 0) through an open-addressed table of first occurrences,
    // sized once: std::unordered_map's node per position and its rehashes were three quarters of
    // this check (277 of 375 ms of thread time for the 1 M-triangle file's 500 k positions).
    std::vector<std::uint32_t> id(positions.size());
    std::size_t slots = 16;
    while (slots < 2 * positions.size()) slots *= 2;
    std::vector<std::uint32_t> table(slots, kNone);  // index of the first position of each value
    std::uint32_t distinct = 0;
    const auto bits = [&](std::size_t i) {
        const glm::vec3 p = positions[i] + glm::vec3(0.0f);  // -0 as 0: equal values, equal bits
        std::array<std::uint32_t, 3> b;
        std::memcpy(b.data(), &p, sizeof b);
        return b;
    };
    for (std::size_t i = 0; i < positions.size(); ++i) {
        const std::array<std::uint32_t, 3> b = bits(i);
        std::uint64_t h = (std::uint64_t(b[0]) * 0x9E3779B97F4A7C15ull) ^ (std::uint64_t(b[1]) * 0xC2B2AE3D27D4EB4Full) ^
                          (std::uint64_t(b[2]) * 0x165667B19E3779F9ull);
        h ^= h >> 29;
        for (std::size_t s = std::size_t(h) & (slots - 1);; s = (s + 1) & (slots - 1)) {
            if (table[s] == kNone) {
                table[s] = std::uint32_t(i);
                id[i] = distinct++;
                break;
            }
            if (bits(table[s]) == b) {
                id[i] = id[table[s]];
                break;
            }
        }
    }
    std::vector<std::uint32_t>().swap(table);
    // The edges (a < b) bucketed by a in two linear passes, then each bucket's few b sorted: a
    // sort of all 3 M edges of a 1 M-triangle file was a sixth of its loading.
    const auto forEachEdge = [&](auto&& f) {
        for (std::size_t t = 0; 3 * t < corners.size(); ++t)
            for (int k = 0; k < 3; ++k) {
                std::uint32_t a = id[corners[3 * t + std::size_t(k)].v], b = id[corners[3 * t + std::size_t(k + 1) % 3].v];
                if (a == b) continue;
                if (a > b) std::swap(a, b);
                f(a, b);
            }
    };
    std::vector<std::uint32_t> start(distinct + 1, 0);
    forEachEdge([&](std::uint32_t a, std::uint32_t) { ++start[a + 1]; });
    for (std::size_t i = 0; i < distinct; ++i) start[i + 1] += start[i];
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1), other(start.back());
    forEachEdge([&](std::uint32_t a, std::uint32_t b) { other[fill[a]++] = b; });
    for (std::size_t a = 0; a < distinct; ++a) {
        const auto begin = other.begin() + std::ptrdiff_t(start[a]), end = other.begin() + std::ptrdiff_t(start[a + 1]);
        std::sort(begin, end);
        for (auto i = begin; i != end;) {
            auto j = i;
            while (j != end && *j == *i) ++j;
            if (j - i == 1) return true;
            i = j;
        }
    }
    return false;
}

// A file whose faces wind against the normals it gives for them (exporters that flip one and not
// the other; STL converted with its facets reversed) would be drawn inside out: when most faces
// that carry normals disagree, every face is turned around, with a warning.
void Reader::windWithNormals() {
    std::size_t against = 0, along = 0;
    for (std::size_t t = 0; 3 * t < corners.size(); ++t) {
        const Corner* c = &corners[3 * t];
        if (c[0].n == kNone || c[1].n == kNone || c[2].n == kNone) continue;
        const glm::vec3 face = glm::cross(positions[c[1].v] - positions[c[0].v], positions[c[2].v] - positions[c[0].v]);
        const float s = glm::dot(face, normals[c[0].n] + normals[c[1].n] + normals[c[2].n]);
        against += s < 0, along += s > 0;
    }
    if (against <= along) return;
    for (std::size_t t = 0; 3 * t < corners.size(); ++t) std::swap(corners[3 * t + 1], corners[3 * t + 2]);
    warnings.push_back(label + ": " + std::to_string(against) + " of " + std::to_string(against + along) +
                       " triangles wind against their normals; all faces turned around to match them");
}

// ---- Cutting polygons: the fan stays for convex ones (the triangles OBJ files always got), ear
// clipping on the polygon projected to its plane for the rest. ----

// Concave faces of more corners than this stay fans, with a warning: ear clipping is quadratic in
// the corners (4096 corners cut in about 0.1 s); convex faces of any size are checked in linear
// time and stay fans.
constexpr std::uint32_t kMaxConcaveCorners = 4096;
// Convex faces of more corners than this are cut as a zigzag strip rather than a fan.
constexpr std::uint32_t kMaxFanCorners = 256;

double cross2(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

// The polygon's corners in 2D, counter-clockwise in its best-fit plane (Newell's normal), or false
// for a polygon of no area.
bool projectPolygon(const std::vector<glm::vec3>& positions, const Corner* cs, std::uint32_t n,
                    std::vector<glm::dvec2>& out) {
    glm::dvec3 normal(0), centre(0);
    for (std::uint32_t i = 0; i < n; ++i) centre += glm::dvec3(positions[cs[i].v]);
    centre /= double(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        const glm::dvec3 a = glm::dvec3(positions[cs[i].v]) - centre, b = glm::dvec3(positions[cs[(i + 1) % n].v]) - centre;
        normal += glm::cross(a, b);
    }
    const double len = glm::length(normal);
    if (!(len > 0) || !std::isfinite(len)) return false;
    normal /= len;
    const glm::dvec3 helper = std::fabs(normal.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(helper, normal)), v = glm::cross(normal, u);
    out.resize(n);
    for (std::uint32_t i = 0; i < n; ++i) {
        const glm::dvec3 d = glm::dvec3(positions[cs[i].v]) - centre;
        out[i] = {glm::dot(d, u), glm::dot(d, v)};
    }
    return true;
}

// Convex (collinear corners allowed) and winding once: the fan from corner 0 covers it exactly.
// A corner counts as reflex when it dents the outline by more than a millionth of the polygon's
// size: less is the rounding of the file's coordinates (a circle of 20 000 corners written to 7
// digits has dents of 1e-8 of its radius either way).
bool convexPolygon(const std::vector<glm::dvec2>& p) {
    const std::size_t n = p.size();
    glm::dvec2 lo = p[0], hi = p[0];
    for (const glm::dvec2& q : p) lo = glm::min(lo, q), hi = glm::max(hi, q);
    const double tolerance = 1e-6 * std::max(hi.x - lo.x, hi.y - lo.y);
    double turning = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec2 a = p[(i + n - 1) % n], b = p[i], c = p[(i + 1) % n];
        const glm::dvec2 e0 = b - a, e1 = c - b;
        const double l0 = glm::length(e0), l1 = glm::length(e1);
        const double turn = e0.x * e1.y - e0.y * e1.x;
        if (turn < -tolerance * (l0 + l1)) return false;  // turn / (l0 + l1): about the dent's depth
        if (l0 > 0 && l1 > 0) turning += std::atan2(turn, glm::dot(e0, e1));
    }
    return turning < 3 * 3.14159265358979;  // once around is 2 pi, twice (a pentagram) 4 pi
}

// Ear clipping: writes n - 2 triangles of corner numbers into `tris`, in the polygon's winding.
void clipEars(const std::vector<glm::dvec2>& p, std::vector<std::uint32_t>& tris) {
    const std::uint32_t n = std::uint32_t(p.size());
    std::vector<std::uint32_t> prev(n), next(n);
    for (std::uint32_t i = 0; i < n; ++i) prev[i] = (i + n - 1) % n, next[i] = (i + 1) % n;
    tris.clear();
    // A corner that coincides with one of the ear's (a ring's bridge visits its two ends twice)
    // does not block it; any other corner on or inside it does.
    const auto blocks = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t q) {
        if (p[q] == p[a] || p[q] == p[b] || p[q] == p[c]) return false;
        return cross2(p[a], p[b], p[q]) >= 0 && cross2(p[b], p[c], p[q]) >= 0 && cross2(p[c], p[a], p[q]) >= 0;
    };
    const auto isEar = [&](std::uint32_t b) {
        const std::uint32_t a = prev[b], c = next[b];
        if (!(cross2(p[a], p[b], p[c]) > 0)) return false;
        for (std::uint32_t q = next[c]; q != a; q = next[q]) {
            // Only a reflex (or straight) corner can lie inside an ear of a simple polygon.
            if (cross2(p[prev[q]], p[q], p[next[q]]) > 0) continue;
            if (blocks(a, b, c, q)) return false;
        }
        return true;
    };
    std::uint32_t left = n, at = 0, tried = 0;
    int pass = 0;  // 0: ears; 1: any convex corner (the polygon crosses itself); 2: any corner
    while (left > 3) {
        const std::uint32_t a = prev[at], c = next[at];
        const bool cut = pass == 0 ? isEar(at) : pass == 1 ? cross2(p[a], p[at], p[c]) > 0 : true;
        if (cut) {
            tris.insert(tris.end(), {a, at, c});
            next[a] = c;
            prev[c] = a;
            --left;
            at = c;
            tried = 0;
            pass = 0;
        } else {
            at = next[at];
            if (++tried >= left) tried = 0, ++pass;
        }
    }
    tris.insert(tris.end(), {prev[at], at, next[at]});
}

void Reader::cutConcavePolygons() {
    std::vector<Corner> ring;
    std::vector<glm::dvec2> flat;
    std::vector<std::uint32_t> tris;
    std::size_t capped = 0;
    for (const Polygon& poly : polygons) {
        Corner* fan = &corners[3 * poly.firstTriangle];
        ring.resize(poly.corners);
        ring[0] = fan[0];
        for (std::uint32_t k = 1; k < poly.corners; ++k) ring[k] = k == 1 ? fan[1] : fan[3 * (k - 2) + 2];
        // A fan of many corners is slivers around one vertex in that many triangles, which the
        // vertex-cache optimiser handles in quadratic time (100 000 corners: 26 s): a zigzag
        // strip instead, each vertex in at most 4 triangles.
        const auto zigzag = [&] {
            std::uint32_t i = 0, j = poly.corners - 1, t = 0;
            for (bool left = true; i + 1 < j; left = !left, ++t) {
                const std::uint32_t tri[3] = {i, left ? i + 1 : j - 1, j};
                for (int k = 0; k < 3; ++k) fan[3 * t + std::uint32_t(k)] = ring[tri[k]];
                if (left) ++i; else --j;
            }
        };
        const bool flatOk = projectPolygon(positions, ring.data(), poly.corners, flat);
        if (!flatOk || convexPolygon(flat)) {
            if (poly.corners > kMaxFanCorners) zigzag();
            continue;
        }
        if (poly.corners > kMaxConcaveCorners) {
            if (capped++ < 10)
                warnings.push_back(label + ":" + std::to_string(poly.line) + ": concave face of " +
                                   std::to_string(poly.corners) + " corners cut as a strip across it, not along its "
                                   "outline (concave faces of up to " + std::to_string(kMaxConcaveCorners) +
                                   " corners are)");
            zigzag();
            continue;
        }
        clipEars(flat, tris);
        for (std::size_t k = 0; k < tris.size(); ++k) fan[k] = ring[tris[k]];
    }
    if (capped > 10)
        warnings.push_back(label + ": " + std::to_string(capped - 10) + " more concave faces over " +
                           std::to_string(kMaxConcaveCorners) + " corners cut as strips");
}

// ---- Building the mesh: normals, vertex splits, parts, levels. ----

struct Vertex {
    glm::vec3 p, n;
    glm::vec2 uv;
    glm::vec3 color;  // white where the file has no vertex colours
};
static_assert(sizeof(Vertex) == 44, "meshoptimizer reads vertices as records of sizeof(Vertex)");

float cornerAngle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    const glm::vec3 u = b - a, v = c - a;
    const float lu = glm::length(u), lv = glm::length(v);
    if (lu <= 0 || lv <= 0) return 0;
    return std::acos(std::clamp(glm::dot(u, v) / (lu * lv), -1.0f, 1.0f));
}

// The clusters a draw culls by, in the order the mesh has been given (they keep the triangles'
// order).
void addClusters(Mesh& m) {
    buildClusters(m);
    m.clusters.shrink_to_fit();
}

// Vertex-cache order for the triangles, then the vertices in the order they are first used
// (dropping those no triangle uses), then (unless the caller adds them later) the clusters.
// `vertexAt(i)` is vertex i of `vertexCount` before: each used one is read once, straight into
// the mesh's arrays (meshopt_optimizeVertexFetch's order, without its copy of every vertex as a
// record and the mesh's copy from that).
template <class VertexAt>
Mesh optimisedMesh(std::size_t vertexCount, VertexAt&& vertexAt, std::vector<std::uint32_t> indices, bool colors,
                   bool clusters) {
    Mesh m;
    m.closed = true;  // one-sided, as the closed primitives: back faces culled (docs/scene-format.md)
    if (indices.empty()) return m;
    meshopt_optimizeVertexCache(indices.data(), indices.data(), indices.size(), vertexCount);
    std::vector<std::uint32_t> remap(vertexCount);
    const std::size_t used = meshopt_optimizeVertexFetchRemap(remap.data(), indices.data(), indices.size(), vertexCount);
    meshopt_remapIndexBuffer(indices.data(), indices.data(), indices.size(), remap.data());
    m.positions.resize(used);
    m.normals.resize(used);
    m.uvs.resize(used);
    if (colors) m.colors.resize(used);
    for (std::size_t i = 0; i < vertexCount; ++i) {
        const std::uint32_t to = remap[i];
        if (to == ~0u) continue;
        const Vertex v = vertexAt(i);
        m.positions[to] = v.p;
        m.normals[to] = v.n;
        m.uvs[to] = v.uv;
        if (colors) m.colors[to] = v.color;
    }
    m.indices = std::move(indices);
    // The index lists were grown by push_back or cut from a longer one (simplification): their
    // spare capacity was a quarter of the 1 M-triangle model's memory.
    m.indices.shrink_to_fit();
    if (clusters) addClusters(m);
    return m;
}

// Triangles in groups joined by shared vertices: the regions between a part's creases and UV
// seams (both vertex splits). Returns the group of each triangle and the count.
std::size_t vertexConnectedGroups(const Mesh& m, std::vector<std::uint32_t>& group) {
    std::vector<std::uint32_t> parent(m.positions.size());
    for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    const auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        for (int k = 1; k < 3; ++k) parent[find(m.indices[3 * t + std::size_t(k)])] = find(m.indices[3 * t]);
    std::vector<std::uint32_t> id(parent.size(), kNone);
    std::size_t groups = 0;
    group.resize(m.triangleCount());
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        std::uint32_t& g = id[find(m.indices[3 * t])];
        if (g == kNone) g = std::uint32_t(groups++);
        group[t] = g;
    }
    return groups;
}

// The next coarser level of one part: half its triangles, its border (where it meets another
// material, or an open edge) locked so that parts still meet without cracks. meshoptimizer 0.18
// has no attribute-aware simplification and collapses along the vertex splits of a crease, which
// folded flat faces across it (a finely cut cube's second level had triangles turned 180
// degrees: streaks). So a part split by creases or UV seams is simplified region by region, each
// with its border locked: creases stay where they are and faces stay flat. Its error is the
// surface's, relative to the region's extent.
ModelPart simplifiedPart(const ModelPart& part, float& errorObject) {
    const Mesh& m = part.mesh;
    std::vector<std::uint32_t> group;
    const std::size_t groups = vertexConnectedGroups(m, group);
    std::vector<std::uint32_t> out;
    errorObject = 0;
    const auto simplify = [&](const std::vector<std::uint32_t>& indices, const std::vector<glm::vec3>& positions,
                              const std::vector<std::uint32_t>* toPart) {
        const std::size_t target = std::max<std::size_t>(3, (indices.size() / 6) * 3);
        std::vector<std::uint32_t> result(indices.size());
        float relative = 0;
        result.resize(meshopt_simplify(result.data(), indices.data(), indices.size(), &positions[0].x, positions.size(),
                                       sizeof(glm::vec3), target, 1.0f, meshopt_SimplifyLockBorder, &relative));
        errorObject = std::max(errorObject, relative * meshopt_simplifyScale(&positions[0].x, positions.size(), sizeof(glm::vec3)));
        for (const std::uint32_t i : result) out.push_back(toPart ? (*toPart)[i] : i);
    };
    if (groups <= 1) {
        simplify(m.indices, m.positions, nullptr);
    } else {
        // Triangles by group, each group's vertices numbered from 0.
        std::vector<std::size_t> start(groups + 1, 0);
        for (const std::uint32_t g : group) ++start[g + 1];
        for (std::size_t g = 0; g < groups; ++g) start[g + 1] += start[g];
        std::vector<std::uint32_t> order(group.size());
        {
            std::vector<std::size_t> fill(start.begin(), start.end() - 1);
            for (std::size_t t = 0; t < group.size(); ++t) order[fill[group[t]]++] = std::uint32_t(t);
        }
        std::vector<std::uint32_t> local(m.positions.size(), kNone), toPart, indices;
        std::vector<glm::vec3> positions;
        for (std::size_t g = 0; g < groups; ++g) {
            indices.clear(), positions.clear(), toPart.clear();
            for (std::size_t k = start[g]; k < start[g + 1]; ++k)
                for (int c = 0; c < 3; ++c) {
                    const std::uint32_t v = m.indices[3 * std::size_t(order[k]) + std::size_t(c)];
                    if (local[v] == kNone) {
                        local[v] = std::uint32_t(positions.size());
                        positions.push_back(m.positions[v]);
                        toPart.push_back(v);
                    }
                    indices.push_back(local[v]);
                }
            if (start[g + 1] - start[g] <= 2) {
                for (const std::uint32_t i : indices) out.push_back(toPart[i]);  // all border: nothing to take
            } else {
                simplify(indices, positions, &toPart);
            }
            for (const std::uint32_t v : toPart) local[v] = kNone;
        }
    }
    ModelPart coarse;
    coarse.material = part.material;
    const bool colors = !m.colors.empty();
    const auto vertexAt = [&m, colors](std::size_t i) {
        return Vertex{m.positions[i], m.normals[i], m.uvs[i], colors ? m.colors[i] : glm::vec3(1)};
    };
    coarse.mesh = optimisedMesh(m.positions.size(), vertexAt, std::move(out), colors, false);  // clusters: buildLevels
    return coarse;
}

// Levels are made until a level keeps more than this share of the one before (the locked borders
// and the error bound stop it) or has fewer triangles than kMinLevelTriangles.
constexpr double kLevelStall = 0.8;
constexpr std::size_t kMinLevelTriangles = 64;
constexpr int kMaxLevels = 16;

// The levels after the first. A level's clusters (buildClusters reads its positions and indices;
// the next level's simplification reads them and its vertices, and never the clusters) are made
// on a second thread while the next level is simplified: the same clusters as in line, off the
// chain of simplifications that the load waits for. `level0Clusters`: level 0's are still to be
// made too.
void buildLevels(Model& model, bool level0Clusters) {
    static_assert(std::is_nothrow_move_constructible_v<ModelLevel>,
                  "the levels' parts must stay where they are (moved, never copied) while their clusters are made");
    std::optional<Background> clusters;
    const auto clustersBeside = [&](ModelLevel& level) {
        if (clusters) clusters->wait();
        clusters.reset();
        clusters.emplace([parts = level.parts.data(), n = level.parts.size()] {
            for (std::size_t i = 0; i < n; ++i) addClusters(parts[i].mesh);
        });
    };
    if (level0Clusters) clustersBeside(model.levels.back());
    while (int(model.levels.size()) < kMaxLevels) {
        const ModelLevel& prev = model.levels.back();
        if (prev.triangles < kMinLevelTriangles) break;
        ModelLevel next;
        float worst = 0;
        for (const ModelPart& part : prev.parts) {
            float error = 0;
            ModelPart coarse = simplifiedPart(part, error);
            worst = std::max(worst, error);
            if (coarse.mesh.triangleCount() == 0) continue;
            next.triangles += coarse.mesh.triangleCount();
            next.parts.push_back(std::move(coarse));
        }
        if (next.parts.empty() || double(next.triangles) > kLevelStall * double(prev.triangles)) break;
        // Each level simplifies the one before, so its distance from the file is at most the sum.
        next.errorObject = prev.errorObject + worst;
        model.levels.push_back(std::move(next));
        clustersBeside(model.levels.back());
    }
    if (clusters) clusters->wait();
}

// The model of what `r` read; `open` is Reader::open's answer, worked out on a second thread
// beside level 0.
Result<Model> buildModel(Reader& r, const Scan& scan, float creaseDeg, bool& open) {
    open = false;
    Background openCheck([&r, &open] { open = r.open(); });  // reads r.positions and r.corners only
    Model model;
    model.creaseDeg = creaseDeg;
    model.textureDir = r.dir;
    model.warnings = std::move(r.warnings);
    const std::size_t triangles = r.triMaterial.size();

    // Fit: the bounding box of the vertices the faces use.
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const Corner& c : r.corners) {
        lo = glm::min(lo, r.positions[c.v]);
        hi = glm::max(hi, r.positions[c.v]);
    }
    model.centre = (lo + hi) * 0.5f;
    const glm::vec3 half = (hi - lo) * 0.5f;
    model.halfExtent = std::max({half.x, half.y, half.z});
    if (!(model.halfExtent > 0) || !std::isfinite(model.halfExtent)) model.halfExtent = 1;
    std::vector<glm::vec3> pos(r.positions.size());
    for (std::size_t i = 0; i < pos.size(); ++i) pos[i] = (r.positions[i] - model.centre) / model.halfExtent;

    // The file's normals made unit once each, not once a corner (a position's normal is named by
    // its six or so corners); zero where one has no length (its corners take the faces' normals).
    std::vector<glm::vec3> unitNormal(r.normals.size());
    for (std::size_t i = 0; i < unitNormal.size(); ++i) {
        const glm::vec3 n = r.normals[i];
        const float len = glm::length(n);
        unitNormal[i] = !(len > 0) ? glm::vec3(0) : std::isfinite(len) ? n / len : glm::vec3(0, 0, 1);
    }
    // Some corner takes its normal from the faces: a face without the file's normals at all three
    // corners, or one of no length. Else (the 1 M-triangle file) the faces' normals and the tables
    // below are never read, and not made.
    bool faceNormals = false;
    for (std::size_t f = 0; f < triangles && !faceNormals; ++f) {
        const Corner* c = &r.corners[3 * f];
        for (int k = 0; k < 3; ++k) faceNormals = faceNormals || c[k].n == kNone || unitNormal[c[k].n] == glm::vec3(0);
    }
    // Face normals, and for each position the faces around it (compressed rows).
    std::vector<glm::vec3> faceNormal(faceNormals ? triangles : 0);
    std::vector<std::uint32_t> start(faceNormals ? pos.size() + 1 : 0, 0), around(faceNormals ? 3 * triangles : 0);
    for (std::size_t f = 0; f < triangles && faceNormals; ++f) {
        const Corner* c = &r.corners[3 * f];
        const glm::vec3 n = glm::cross(pos[c[1].v] - pos[c[0].v], pos[c[2].v] - pos[c[0].v]);
        const float len = glm::length(n);
        faceNormal[f] = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0);
        for (int k = 0; k < 3; ++k) ++start[c[k].v + 1];
    }
    for (std::size_t i = 0; i < pos.size() && faceNormals; ++i) start[i + 1] += start[i];
    if (faceNormals) {
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t f = 0; f < triangles; ++f)
            for (int k = 0; k < 3; ++k) around[fill[r.corners[3 * f + std::size_t(k)].v]++] = std::uint32_t(3 * f) + std::uint32_t(k);
    }

    // Each corner's vertex: the file's normal where the face gives all three, else the
    // angle-weighted mean of the faces around the position within creaseDeg of this face.
    // Corners that agree on position, texture coordinate, normal and material share a vertex;
    // the rest are split (UV seams, creases, material boundaries).
    const float cosCrease = std::cos(glm::radians(std::clamp(creaseDeg, 0.0f, 180.0f)));
    std::vector<Vertex> verts;
    std::vector<std::uint32_t> vertMaterial, head(pos.size(), kNone), next;
    std::vector<std::uint32_t> cornerVertex(3 * triangles);
    std::vector<std::uint32_t> memoFace(faceNormals ? pos.size() : 0, kNone);
    std::vector<glm::vec3> memoNormal(faceNormals ? pos.size() : 0);
    bool allUv = true, allNormals = true;
    for (std::size_t f = 0; f < triangles; ++f) {
        const Corner* c = &r.corners[3 * f];
        const bool fileNormals = c[0].n != kNone && c[1].n != kNone && c[2].n != kNone;
        allNormals = allNormals && fileNormals;
        for (int k = 0; k < 3; ++k) {
            Vertex v;
            v.p = pos[c[k].v];
            v.color = scan.colors.empty() ? glm::vec3(1) : scan.colors[c[k].v];
            allUv = allUv && c[k].t != kNone;
            // OBJ's v runs up the image; texview's row 0 is the file's first (SPEC §4).
            v.uv = c[k].t != kNone ? glm::vec2(r.texcoords[c[k].t].x, 1.0f - r.texcoords[c[k].t].y) : glm::vec2(0);
            if (!fileNormals || (v.n = unitNormal[c[k].n]) == glm::vec3(0)) {
                glm::vec3 n(0);
                // The sum depends only on the position and this face's normal: faces of one normal
                // in a row at a position (a polygon's fan, all at its first corner) reuse it, so a
                // polygon of N corners is not N^2.
                const std::uint32_t pv = c[k].v;
                if (memoFace[pv] != kNone && faceNormal[memoFace[pv]] == faceNormal[f]) {
                    n = memoNormal[pv];
                } else {
                    n = glm::vec3(0);
                    for (std::uint32_t a = start[pv]; a < start[pv + 1]; ++a) {
                        const std::uint32_t g = around[a] / 3, gk = around[a] % 3;
                        if (g != f && glm::dot(faceNormal[g], faceNormal[f]) < cosCrease) continue;
                        const Corner* gc = &r.corners[3 * std::size_t(g)];
                        n += faceNormal[g] * cornerAngle(pos[gc[gk].v], pos[gc[(gk + 1) % 3].v], pos[gc[(gk + 2) % 3].v]);
                    }
                    if (!(glm::length(n) > 0)) n = faceNormal[f];
                    memoFace[pv] = std::uint32_t(f);
                    memoNormal[pv] = n;
                }
                const float len = glm::length(n);
                v.n = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0, 0, 1);
            }
            std::uint32_t found = kNone;
            for (std::uint32_t e = head[c[k].v]; e != kNone; e = next[e])
                if (vertMaterial[e] == r.triMaterial[f] && verts[e].n == v.n && verts[e].uv == v.uv) {
                    found = e;
                    break;
                }
            if (found == kNone) {
                found = std::uint32_t(verts.size());
                verts.push_back(v);
                vertMaterial.push_back(r.triMaterial[f]);
                next.push_back(head[c[k].v]);
                head[c[k].v] = found;
            }
            cornerVertex[3 * f + std::size_t(k)] = found;
        }
    }
    model.hasUvs = allUv;
    model.hasNormals = allNormals;
    model.materials = std::move(r.materials);

    // Level 0: one part per material, in material order.
    ModelLevel full;
    std::vector<std::size_t> materialTriangles(model.materials.size(), 0);
    for (const std::uint32_t m : r.triMaterial)
        if (m < materialTriangles.size()) ++materialTriangles[m];
    for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
        std::vector<std::uint32_t> idx;
        idx.reserve(3 * materialTriangles[m]);
        for (std::size_t f = 0; f < triangles; ++f)
            if (r.triMaterial[f] == m)
                for (int k = 0; k < 3; ++k) idx.push_back(cornerVertex[3 * f + std::size_t(k)]);
        if (idx.empty()) continue;
        ModelPart part;
        part.material = m;
        // Without maps the clusters are made beside the next level (buildLevels); tangents may
        // split vertices, so a model with maps has its clusters first, as it always did.
        part.mesh = optimisedMesh(
            verts.size(), [&verts](std::size_t i) { return verts[i]; }, std::move(idx), !scan.colors.empty(), model.hasUvs);
        // SPEC §8's frame, for the maps that read the file's texture coordinates (a model without
        // them takes no map: no tangents, and no time spent on them). May split a vertex where
        // two tangent spaces meet.
        if (model.hasUvs) computeMikkTangents(part.mesh);
        full.triangles += part.mesh.triangleCount();
        full.parts.push_back(std::move(part));
    }
    openCheck.wait();
    // What the levels do not read goes before they are made (the load's peak was here: the
    // file's corners, the vertex splits and the normals' tables beside level 0).
    for (auto* v : {&pos, &faceNormal, &memoNormal, &unitNormal}) std::vector<glm::vec3>().swap(*v);
    for (auto* v : {&start, &around, &vertMaterial, &head, &next, &cornerVertex, &memoFace, &r.triMaterial})
        std::vector<std::uint32_t>().swap(*v);
    std::vector<Vertex>().swap(verts);
    std::vector<Corner>().swap(r.corners);
    std::vector<glm::vec3>().swap(r.positions);
    std::vector<glm::vec3>().swap(r.normals);
    std::vector<glm::vec2>().swap(r.texcoords);
    model.levels.reserve(kMaxLevels);
    model.levels.push_back(std::move(full));
    buildLevels(model, !model.hasUvs);
    if (model.hasUvs)
        for (std::size_t l = 1; l < model.levels.size(); ++l)
            for (ModelPart& part : model.levels[l].parts) computeMikkTangents(part.mesh);
    return model;
}

}  // namespace

void detail::turnIntoZUp(std::vector<glm::vec3>& v) {
    // 0 - z rather than -z: a file's 0 stays +0 (as the z-up file's own 0 reads), so a y-up file
    // written from a z-up one by negating a coordinate reads back to the very same bits.
    for (glm::vec3& p : v) p = glm::vec3(p.x, 0.0f - p.z, p.y);
}

Result<Model> detail::buildModelFromSource(detail::ModelSource&& s, float creaseDeg) {
    Scan scan;
    Reader r;
    r.scan = &scan;
    r.label = std::move(s.label);
    r.dir = std::move(s.dir);
    r.positions = std::move(s.positions);
    r.normals = std::move(s.normals);
    r.texcoords = std::move(s.texcoords);
    r.corners.reserve(s.corners.size());
    for (const detail::SourceCorner& c : s.corners) r.corners.push_back({c.v, c.t, c.n});
    r.triMaterial = std::move(s.triMaterial);
    r.materials = std::move(s.materials);
    r.warnings = std::move(s.warnings);
    // As for OBJ: a file wound against its own normals is turned around, an open one drawn two-sided.
    r.windWithNormals();
    bool open = false;
    Result<Model> model = buildModel(r, scan, creaseDeg, open);
    if (model) model->open = open;
    return model;
}

namespace {

// parseModel, letting go of the file's text (`owned`, when given: the text itself) once it is
// read, before the mesh is built: a 1 M-triangle file is 73 MB of the load's peak otherwise.
Result<Model> parseModelText(const std::string& textAsWritten, std::string* owned, const std::string& label,
                             const std::string& dir, float creaseDeg, char up) {
    // A UTF-8 byte-order mark (Notepad writes one) is not part of the first line.
    if (textAsWritten.compare(0, 3, "\xEF\xBB\xBF") == 0) {
        std::string rest = textAsWritten.substr(3);
        if (owned) std::string().swap(*owned);
        return parseModelText(rest, &rest, label, dir, creaseDeg, up);
    }
    Scan scan;
    std::string rewritten = tinyobjText(textAsWritten);
    const std::string& text = rewritten.empty() ? textAsWritten : rewritten;
    if (std::string e = checkText(text, label, scan); !e.empty()) return Result<Model>::failure(e);
    if (!scan.colors.empty()) scan.colors.resize(scan.positions, glm::vec3(1));

    // MTL files, all read before the faces (so a usemtl above its mtllib line finds its material):
    // a missing one is a warning, a FIFO, a device or an oversized one an error.
    mtl::Library lib;
    std::vector<std::string> mtlWarnings;
    for (const auto& [name, line] : scan.mtllibs)
        if (std::string e = mtl::readLibrary(name, line, label, dir, lib, mtlWarnings); !e.empty())
            return Result<Model>::failure(e);

    Reader r;
    r.scan = &scan;
    r.label = label;
    r.dir = dir;
    r.warnings = std::move(mtlWarnings);
    r.lib = std::move(lib);
    r.positions.reserve(scan.positions);
    r.texcoords.reserve(scan.texcoords);
    r.normals.reserve(scan.normals);
    r.corners.reserve(3 * scan.triangles);
    r.triMaterial.reserve(scan.triangles);

    tinyobj::callback_t cb;
    cb.vertex_cb = [](void* u, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z, tinyobj::real_t) {
        static_cast<Reader*>(u)->positions.emplace_back(x, y, z);
    };
    cb.normal_cb = [](void* u, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z) {
        static_cast<Reader*>(u)->normals.emplace_back(x, y, z);
    };
    cb.texcoord_cb = [](void* u, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t) {
        static_cast<Reader*>(u)->texcoords.emplace_back(x, y);
    };
    cb.index_cb = [](void* u, tinyobj::index_t* idx, int n) { static_cast<Reader*>(u)->face(idx, n); };
    cb.usemtl_cb = [](void* u, const char* name, int) {
        Reader& r = *static_cast<Reader*>(u);
        ++r.usemtls;
        r.current = r.materialNamed(mtl::trimmed(name ? name : ""));  // `usemtl mat  ` is `newmtl mat  `'s
    };
    MemoryBuffer buffer(text.data(), text.size());
    std::istream in(&buffer);
    std::string warn, err;
    tinyobj::LoadObjWithCallback(in, cb, &r, nullptr, &warn, &err);  // mtllib lines: read above
    std::string().swap(rewritten);
    if (owned) std::string().swap(*owned);
    scan.faceLines = {};  // lines for messages about faces: all given by now
    if (!r.error.empty()) return Result<Model>::failure(r.error);
    if (r.positions.size() != scan.positions || r.triMaterial.size() != scan.triangles)
        return Result<Model>::failure(label + ": the file reads differently from how it was checked (" +
                                      std::to_string(r.triMaterial.size()) + " triangles, " +
                                      std::to_string(scan.triangles) + " counted)");
    for (const glm::vec3& p : r.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return Result<Model>::failure(label + ": a vertex coordinate reads as not finite");
    if (up == 'y') {  // into the scene's z-up before anything reads the positions (texview/model.h)
        detail::turnIntoZUp(r.positions);
        detail::turnIntoZUp(r.normals);
    }
    r.warnUndefined();
    r.cutConcavePolygons();
    r.windWithNormals();
    bool open = false;
    Result<Model> model = buildModel(r, scan, creaseDeg, open);
    if (!model) return model;
    model->open = open;
    model->up = up == 'y' ? 'y' : 'z';
    model->mtlFiles = r.lib.files;
    if (std::vector<std::string>& w = model->warnings; w.size() > kMaxModelWarnings) {
        const std::size_t more = w.size() - (kMaxModelWarnings - 1);
        w.resize(kMaxModelWarnings - 1);
        w.push_back(label + ": " + std::to_string(more) + " more warnings like these");
    }
    return model;
}

}  // namespace

Result<Model> parseModel(const std::string& text, const std::string& label, const std::string& dir, float creaseDeg,
                         char up) {
    return parseModelText(text, nullptr, label, dir, creaseDeg, up);
}

Result<Model> loadModel(const std::string& path, float creaseDeg, char up) {
    if (detail::isAssimpPath(path)) return detail::loadModelAssimp(path, creaseDeg, up);  // PLY, STL, glTF, ...
    std::string text;
    if (std::string e = readFileBytes(path, text, kMaxModelFileBytes); !e.empty()) return Result<Model>::failure(e);
    const std::string dir = std::filesystem::path(path).parent_path().string();
    Result<Model> model = parseModelText(text, &text, path, dir, creaseDeg, up);
    if (model) model->path = path;
    return model;
}

Result<std::shared_ptr<const Model>> loadModelCached(const std::string& path, float creaseDeg, char up) {
    using Key = std::tuple<std::string, float, char>;
    struct Entry {
        std::int64_t mtimeNs = 0;
        std::int64_t size = 0;
        std::weak_ptr<const Model> model;
    };
    static std::mutex mutex;
    static std::map<Key, Entry> cache;
    struct stat st {};
    const bool known = ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
    const std::int64_t mtimeNs = known ? std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec : 0;
    // By the file itself: "a/../m.obj" and "m.obj" are one model.
    std::error_code ec;
    const std::filesystem::path canonical = std::filesystem::weakly_canonical(path, ec);
    const Key key{ec ? path : canonical.string(), creaseDeg, up};
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (auto it = cache.find(key); known && it != cache.end() && it->second.mtimeNs == mtimeNs &&
                                       it->second.size == std::int64_t(st.st_size))
            if (std::shared_ptr<const Model> alive = it->second.model.lock()) return alive;
    }
    Result<Model> loaded = loadModel(path, creaseDeg, up);
    if (!loaded) return Result<std::shared_ptr<const Model>>::failure(loaded.error());
    std::shared_ptr<const Model> model = std::make_shared<const Model>(std::move(*loaded));
    std::lock_guard<std::mutex> lock(mutex);
    for (auto it = cache.begin(); it != cache.end();) it = it->second.model.expired() ? cache.erase(it) : std::next(it);
    cache[key] = Entry{mtimeNs, std::int64_t(st.st_size), model};
    return model;
}

std::string modelLibraryDir() {
    const char* assets = std::getenv("TEXVIEW_ASSETS");
    if (assets && *assets) return std::string(assets) + "/models";
    return std::string(TEXVIEW_ASSET_DIR) + "/models";
}

char defaultUpAxis(const std::string& file) {
    std::string ext = std::filesystem::path(file).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext == ".obj" ? 'y' : 'z';
}

std::string resolveModelPath(const std::string& name, const std::string& sceneDir) {
    namespace fs = std::filesystem;
    if (name.empty()) return "";
    // Anything that is there resolves (a folder, a FIFO too), so that loading says what it is.
    const auto there = [](const fs::path& p) {
        std::error_code ec;
        return fs::exists(fs::symlink_status(p, ec));
    };
    const fs::path given(name);
    if (given.is_absolute()) return there(given) ? name : "";
    const fs::path inScene = sceneDir.empty() ? given : fs::path(sceneDir) / given;
    if (there(inScene)) return inScene.string();
    const fs::path inLibrary = fs::path(modelLibraryDir()) / given;
    return there(inLibrary) ? inLibrary.string() : "";
}

std::size_t modelLevelFor(const Model& model, float worldScale, float distance, float focalPx, float tolerancePx) {
    const float d = std::max(distance, 1e-9f);
    std::size_t chosen = 0;
    for (std::size_t l = 1; l < model.levels.size(); ++l)
        if (model.levels[l].errorObject * worldScale * focalPx / d <= tolerancePx) chosen = l;
    return chosen;
}

}  // namespace texview
