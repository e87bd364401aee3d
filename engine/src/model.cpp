#include <texview/model.h>

#include "model_source.h"

#include <texview/fileio.h>
#include <texview/scene.h>
#include <texview/texture.h>

#include <glm/gtc/matrix_transform.hpp>
#include <meshoptimizer.h>
#include <tiny_obj_loader.h>

#include <sys/stat.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <istream>
#include <map>
#include <mutex>
#include <streambuf>
#include <tuple>

namespace texview {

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
    }
    if (o.fileTexture) {
        std::string image = std::move(p.texture.image);  // its storage, taken past the reset
        p.texture = TextureDesc{};
        p.texture.image = std::move(image);
        p.texture.image.clear();
        if (!mm.mapKd.empty() || mm.missing) {
            p.texture.type = TextureType::Image;
            p.texture.image = mm.mapKdPath;
        }
    }
    if (!model.hasUvs && p.texture.projection == Projection::Uv) p.texture.projection = Projection::Box;
}

glm::mat4 Model::fileFromObject() const {
    return glm::scale(glm::translate(glm::mat4(1.0f), centre), glm::vec3(halfExtent));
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
};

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
        const Line line{p, eol};
        p = eol + 1;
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
            for (Line t = nextToken(q, line.end); t.begin != t.end; t = nextToken(q, line.end), ++count) {
                double value = 0;
                if (!plainNumber(t, value)) return atLine() + what + " coordinate '" + show(t) + "' is not a number";
                if (!std::isfinite(float(value))) return atLine() + what + " coordinate " + show(t) + " is not finite";
            }
            if (count < need)
                return atLine() + what + " has " + std::to_string(count) + " coordinates, needs " + std::to_string(need);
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
            // As tinyobjloader splits it: names separated by spaces.
            for (Line t = nextToken(q, line.end); t.begin != t.end; t = nextToken(q, line.end))
                scan.mtllibs.emplace_back(std::string(t.begin, t.end), lineNo);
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

struct Reader {
    const Scan* scan = nullptr;
    std::string label, dir;
    std::vector<glm::vec3> positions, normals;
    std::vector<glm::vec2> texcoords;
    std::vector<Corner> corners;            // 3 per triangle
    std::vector<std::uint32_t> triMaterial;  // into `materials`
    std::vector<ModelMaterial> materials;
    std::map<std::string, std::uint32_t> byName;
    std::vector<tinyobj::material_t> mtl;    // what the MTL files defined so far
    std::uint32_t current = kNone;           // material of the faces that follow
    std::size_t faces = 0, usemtls = 0;
    std::string error;
    std::vector<std::string> warnings;

    std::uint32_t materialNamed(const std::string& name, int mtlId) {
        if (auto it = byName.find(name); it != byName.end()) return it->second;
        ModelMaterial m;
        m.name = name;
        if (mtlId >= 0 && std::size_t(mtlId) < mtl.size()) {
            const tinyobj::material_t& t = mtl[std::size_t(mtlId)];
            m.defined = true;
            m.kd = glm::clamp(glm::vec3(t.diffuse[0], t.diffuse[1], t.diffuse[2]), 0.0f, 1.0f);
            m.ks = glm::clamp(glm::vec3(t.specular[0], t.specular[1], t.specular[2]), 0.0f, 1.0f);
            m.ns = std::isfinite(t.shininess) ? std::clamp(float(t.shininess), 0.0f, 1e4f) : 32.0f;
            m.mapKd = t.diffuse_texname;
            if (!m.mapKd.empty()) {
                m.mapKdPath = TextureLibrary::resolve(m.mapKd, dir);
                if (m.mapKdPath.empty())
                    warnings.push_back(label + ": material " + oneLine(name) + ": texture " + oneLine(m.mapKd) +
                                       " not found in " + (dir.empty() ? "." : dir) + "/ or " +
                                       TextureLibrary::libraryDir() + "; drawing the placeholder");
            }
        } else if (!name.empty()) {
            m.missing = true;
            const std::size_t k = usemtls - 1;
            const std::uint32_t line = k < scan->usemtlLines.size() ? scan->usemtlLines[k] : 0;
            warnings.push_back(label + ":" + std::to_string(line) + ": material " + oneLine(name) +
                               " is defined in no MTL file read; drawing the placeholder");
        }
        const std::uint32_t index = std::uint32_t(materials.size());
        materials.push_back(std::move(m));
        byName.emplace(name, index);
        return index;
    }

    void face(const tinyobj::index_t* idx, int n) {
        if (!error.empty()) return;
        const std::uint32_t line = faces < scan->faceLines.size() ? scan->faceLines[faces] : 0;
        ++faces;
        if (current == kNone) current = materialNamed("", -1);
        // OBJ indices are 1-based, negative ones count back from the last vertex read.
        const auto resolve = [&](int i, std::size_t count, std::uint32_t& out) {
            if (i == 0) return out = kNone, true;
            const long long r = i > 0 ? (long long)i - 1 : (long long)count + i;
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
            if (!resolve(idx[k].vertex_index, scan->positions, cs[k].v) || cs[k].v == kNone ||
                !resolve(idx[k].texcoord_index, scan->texcoords, cs[k].t) ||
                !resolve(idx[k].normal_index, scan->normals, cs[k].n)) {
                error = label + ":" + std::to_string(line) + ": index out of range";
                return;
            }
        }
        // A fan from the first corner: exact for the convex polygons OBJ files hold.
        for (int k = 1; k + 1 < n; ++k) {
            corners.push_back(cs[0]);
            corners.push_back(cs[k]);
            corners.push_back(cs[k + 1]);
            triMaterial.push_back(current);
        }
    }
};

// ---- Building the mesh: normals, vertex splits, parts, levels. ----

struct Vertex {
    glm::vec3 p, n;
    glm::vec2 uv;
};
static_assert(sizeof(Vertex) == 32, "meshoptimizer reads vertices as 32-byte records");

float cornerAngle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    const glm::vec3 u = b - a, v = c - a;
    const float lu = glm::length(u), lv = glm::length(v);
    if (lu <= 0 || lv <= 0) return 0;
    return std::acos(std::clamp(glm::dot(u, v) / (lu * lv), -1.0f, 1.0f));
}

Mesh toMesh(const std::vector<Vertex>& vs, std::vector<std::uint32_t> indices) {
    Mesh m;
    m.positions.resize(vs.size());
    m.normals.resize(vs.size());
    m.uvs.resize(vs.size());
    for (std::size_t i = 0; i < vs.size(); ++i) {
        m.positions[i] = vs[i].p;
        m.normals[i] = vs[i].n;
        m.uvs[i] = vs[i].uv;
    }
    m.indices = std::move(indices);
    m.closed = true;  // one-sided, as the closed primitives: back faces culled (docs/scene-format.md)
    return m;
}

// Vertex-cache order for the triangles, then the vertices in the order they are first used
// (dropping those no triangle uses).
Mesh optimisedMesh(std::vector<Vertex> vs, std::vector<std::uint32_t> indices) {
    if (indices.empty()) return toMesh({}, {});
    meshopt_optimizeVertexCache(indices.data(), indices.data(), indices.size(), vs.size());
    std::vector<Vertex> out(vs.size());
    const std::size_t used =
        meshopt_optimizeVertexFetch(out.data(), indices.data(), indices.size(), vs.data(), vs.size(), sizeof(Vertex));
    out.resize(used);
    return toMesh(out, std::move(indices));
}

std::vector<Vertex> verticesOf(const Mesh& m) {
    std::vector<Vertex> vs(m.positions.size());
    for (std::size_t i = 0; i < vs.size(); ++i) vs[i] = {m.positions[i], m.normals[i], m.uvs[i]};
    return vs;
}

// The next coarser level of one part: half its triangles, its border (where it meets another
// material, or an open edge) locked so that parts still meet without cracks. meshoptimizer 0.18
// has no attribute-aware simplification; its error is the surface's, relative to the part's
// extent. UV seams are vertex splits of equal positions, which it keeps together.
ModelPart simplifiedPart(const ModelPart& part, float& errorObject) {
    const Mesh& m = part.mesh;
    const std::size_t target = std::max<std::size_t>(3, (m.indices.size() / 6) * 3);
    std::vector<std::uint32_t> out(m.indices.size());
    float relative = 0;
    const std::size_t count =
        meshopt_simplify(out.data(), m.indices.data(), m.indices.size(), &m.positions[0].x, m.positions.size(),
                         sizeof(glm::vec3), target, 1.0f, meshopt_SimplifyLockBorder, &relative);
    out.resize(count);
    errorObject = relative * meshopt_simplifyScale(&m.positions[0].x, m.positions.size(), sizeof(glm::vec3));
    ModelPart coarse;
    coarse.material = part.material;
    coarse.mesh = optimisedMesh(verticesOf(m), std::move(out));
    return coarse;
}

// Levels are made until a level keeps more than this share of the one before (the locked borders
// and the error bound stop it) or has fewer triangles than kMinLevelTriangles.
constexpr double kLevelStall = 0.8;
constexpr std::size_t kMinLevelTriangles = 64;
constexpr int kMaxLevels = 16;

void buildLevels(Model& model) {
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
    }
}

Result<Model> buildModel(Reader& r, const Scan& scan, float creaseDeg) {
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

    // Face normals, and for each position the faces around it (compressed rows).
    std::vector<glm::vec3> faceNormal(triangles);
    std::vector<std::uint32_t> start(pos.size() + 1, 0), around(3 * triangles);
    for (std::size_t f = 0; f < triangles; ++f) {
        const Corner* c = &r.corners[3 * f];
        const glm::vec3 n = glm::cross(pos[c[1].v] - pos[c[0].v], pos[c[2].v] - pos[c[0].v]);
        const float len = glm::length(n);
        faceNormal[f] = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0);
        for (int k = 0; k < 3; ++k) ++start[c[k].v + 1];
    }
    for (std::size_t i = 0; i < pos.size(); ++i) start[i + 1] += start[i];
    {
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
    bool allUv = true, allNormals = true;
    for (std::size_t f = 0; f < triangles; ++f) {
        const Corner* c = &r.corners[3 * f];
        const bool fileNormals = c[0].n != kNone && c[1].n != kNone && c[2].n != kNone;
        allNormals = allNormals && fileNormals;
        for (int k = 0; k < 3; ++k) {
            Vertex v;
            v.p = pos[c[k].v];
            allUv = allUv && c[k].t != kNone;
            // OBJ's v runs up the image; texview's row 0 is the file's first (SPEC §4).
            v.uv = c[k].t != kNone ? glm::vec2(r.texcoords[c[k].t].x, 1.0f - r.texcoords[c[k].t].y) : glm::vec2(0);
            glm::vec3 n(0);
            if (fileNormals) n = r.normals[c[k].n];
            if (!fileNormals || !(glm::length(n) > 0)) {
                n = glm::vec3(0);
                for (std::uint32_t a = start[c[k].v]; a < start[c[k].v + 1]; ++a) {
                    const std::uint32_t g = around[a] / 3, gk = around[a] % 3;
                    if (g != f && glm::dot(faceNormal[g], faceNormal[f]) < cosCrease) continue;
                    const Corner* gc = &r.corners[3 * std::size_t(g)];
                    n += faceNormal[g] * cornerAngle(pos[gc[gk].v], pos[gc[(gk + 1) % 3].v], pos[gc[(gk + 2) % 3].v]);
                }
                if (!(glm::length(n) > 0)) n = faceNormal[f];
            }
            const float len = glm::length(n);
            v.n = len > 0 && std::isfinite(len) ? n / len : glm::vec3(0, 0, 1);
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
    for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
        std::vector<std::uint32_t> idx;
        for (std::size_t f = 0; f < triangles; ++f)
            if (r.triMaterial[f] == m)
                for (int k = 0; k < 3; ++k) idx.push_back(cornerVertex[3 * f + std::size_t(k)]);
        if (idx.empty()) continue;
        ModelPart part;
        part.material = m;
        part.mesh = optimisedMesh(verts, std::move(idx));
        full.triangles += part.mesh.triangleCount();
        full.parts.push_back(std::move(part));
    }
    (void)scan;
    model.full.closed = true;
    for (const ModelPart& part : full.parts) {
        const std::uint32_t base = std::uint32_t(model.full.positions.size());
        const Mesh& m = part.mesh;
        model.full.positions.insert(model.full.positions.end(), m.positions.begin(), m.positions.end());
        model.full.normals.insert(model.full.normals.end(), m.normals.begin(), m.normals.end());
        model.full.uvs.insert(model.full.uvs.end(), m.uvs.begin(), m.uvs.end());
        for (const std::uint32_t i : m.indices) model.full.indices.push_back(base + i);
        model.triangleMaterial.insert(model.triangleMaterial.end(), m.triangleCount(), part.material);
    }
    model.levels.push_back(std::move(full));
    buildLevels(model);
    return model;
}

}  // namespace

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
    return buildModel(r, scan, creaseDeg);
}

Result<Model> parseModel(const std::string& text, const std::string& label, const std::string& dir, float creaseDeg) {
    Scan scan;
    if (std::string e = checkText(text, label, scan); !e.empty()) return Result<Model>::failure(e);

    // Missing MTL files are warnings (tinyobjloader's own message names no line).
    std::vector<std::string> mtlWarnings;
    for (const auto& [name, line] : scan.mtllibs) {
        const std::filesystem::path p = dir.empty() ? std::filesystem::path(name) : std::filesystem::path(dir) / name;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(p, ec))
            mtlWarnings.push_back(label + ":" + std::to_string(line) + ": material library " + oneLine(name) +
                                  " not found in " + (dir.empty() ? "." : dir) + "/");
    }

    Reader r;
    r.scan = &scan;
    r.label = label;
    r.dir = dir;
    r.warnings = std::move(mtlWarnings);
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
    cb.usemtl_cb = [](void* u, const char* name, int id) {
        Reader& r = *static_cast<Reader*>(u);
        ++r.usemtls;
        r.current = r.materialNamed(name ? name : "", id);
    };
    cb.mtllib_cb = [](void* u, const tinyobj::material_t* m, int n) {
        static_cast<Reader*>(u)->mtl.assign(m, m + std::max(0, n));
    };
    MemoryBuffer buffer(text.data(), text.size());
    std::istream in(&buffer);
    tinyobj::MaterialFileReader mtlReader(dir.empty() ? std::string("./") : dir + "/");
    std::string warn, err;
    tinyobj::LoadObjWithCallback(in, cb, &r, &mtlReader, &warn, &err);
    if (!r.error.empty()) return Result<Model>::failure(r.error);
    if (r.positions.size() != scan.positions || r.triMaterial.size() != scan.triangles)
        return Result<Model>::failure(label + ": the file reads differently from how it was checked (" +
                                      std::to_string(r.triMaterial.size()) + " triangles, " +
                                      std::to_string(scan.triangles) + " counted)");
    for (const glm::vec3& p : r.positions)
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            return Result<Model>::failure(label + ": a vertex coordinate reads as not finite");
    return buildModel(r, scan, creaseDeg);
}

Result<Model> loadModel(const std::string& path, float creaseDeg) {
    if (detail::isAssimpPath(path)) return detail::loadModelAssimp(path, creaseDeg);  // PLY, STL, glTF, ...
    std::string text;
    if (std::string e = readFileBytes(path, text, kMaxModelFileBytes); !e.empty()) return Result<Model>::failure(e);
    const std::string dir = std::filesystem::path(path).parent_path().string();
    Result<Model> model = parseModel(text, path, dir, creaseDeg);
    if (model) model->path = path;
    return model;
}

Result<std::shared_ptr<const Model>> loadModelCached(const std::string& path, float creaseDeg) {
    using Key = std::tuple<std::string, float>;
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
    const Key key{ec ? path : canonical.string(), creaseDeg};
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (auto it = cache.find(key); known && it != cache.end() && it->second.mtimeNs == mtimeNs &&
                                       it->second.size == std::int64_t(st.st_size))
            if (std::shared_ptr<const Model> alive = it->second.model.lock()) return alive;
    }
    Result<Model> loaded = loadModel(path, creaseDeg);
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
