#include <texview/modelgen.h>

#include "teapot_data.h"

#include <stb_perlin.h>

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

namespace texview {

std::size_t GenMesh::triangleCount() const {
    std::size_t n = 0;
    for (std::uint8_t s : faceSizes) n += s - 2u;
    return n;
}

namespace {

constexpr double kPi = 3.14159265358979323846;

void addFace(GenMesh& m, std::initializer_list<std::uint32_t> corners) {
    m.corners.insert(m.corners.end(), corners);
    m.faceSizes.push_back(std::uint8_t(corners.size()));
}

void beginGroup(GenMesh& m, const std::string& name, const std::string& material) {
    if (!m.groups.empty()) m.groups.back().faceCount = m.faceCount() - m.groups.back().firstFace;
    m.groups.push_back({name, material, m.faceCount(), 0});
}

void endGroups(GenMesh& m) {
    if (!m.groups.empty()) m.groups.back().faceCount = m.faceCount() - m.groups.back().firstFace;
}

// A number as OBJ text: at most 5 decimals, trailing zeros dropped, never "-0".
void appendNumber(std::string& out, double v) {
    char buf[32];
    int n = std::snprintf(buf, sizeof buf, "%.5f", v);
    while (n > 0 && buf[n - 1] == '0') --n;
    if (n > 0 && buf[n - 1] == '.') --n;
    buf[n] = 0;
    out += (std::string(buf) == "-0") ? "0" : buf;
}

void appendLine(std::string& out, const char* tag, std::initializer_list<double> values) {
    out += tag;
    for (double v : values) {
        out += ' ';
        appendNumber(out, v);
    }
    out += '\n';
}

// ---- Teapot ----------------------------------------------------------------------------------

// Cubic Bernstein weights at t.
std::array<double, 4> bernstein(double t) {
    const double s = 1 - t;
    return {s * s * s, 3 * t * s * s, 3 * t * t * s, t * t * t};
}

glm::dvec3 patchPoint(int patch, double u, double v) {
    const std::array<double, 4> bu = bernstein(u), bv = bernstein(v);
    glm::dvec3 p(0);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            const float* c = teapot::kPoints[teapot::kPatches[patch][i * 4 + j] - 1];
            p += bu[i] * bv[j] * glm::dvec3(c[0], c[1], c[2]);
        }
    return p;
}

// Index of the position `p` as it is written to the file: points that print the same are one
// vertex, so the patches' shared edges (and the body's bottom edge, which the bottom patches
// repeat under other indices) weld exactly.
class Welder {
public:
    explicit Welder(GenMesh& mesh) : mesh_(mesh) {}
    std::uint32_t operator()(glm::dvec3 p) {
        std::string key;
        appendLine(key, "", {p.x, p.y, p.z});
        auto [it, fresh] = index_.try_emplace(key, std::uint32_t(mesh_.positions.size()));
        if (fresh) mesh_.positions.push_back(glm::vec3(p));
        return it->second;
    }

private:
    GenMesh& mesh_;
    std::unordered_map<std::string, std::uint32_t> index_;
};

}  // namespace

GenMesh utahTeapot(int cellsPerPatch) {
    const int n = std::max(1, cellsPerPatch);
    GenMesh m;
    Welder weld(m);
    std::vector<std::uint32_t> grid((n + 1) * (n + 1));
    for (int patch = 0; patch < teapot::kPatchCount; ++patch) {
        for (int i = 0; i <= n; ++i)
            for (int j = 0; j <= n; ++j) grid[i * (n + 1) + j] = weld(patchPoint(patch, double(i) / n, double(j) / n));
        // The table's patches face inward along (row, column); the quad (i,j) (i,j+1) (i+1,j+1)
        // (i+1,j) therefore winds counter-clockwise seen from outside.
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const std::uint32_t q[4] = {grid[i * (n + 1) + j], grid[i * (n + 1) + j + 1],
                                            grid[(i + 1) * (n + 1) + j + 1], grid[(i + 1) * (n + 1) + j]};
                std::uint32_t f[4];
                int k = 0;
                for (int c = 0; c < 4; ++c)
                    if (std::find(f, f + k, q[c]) == f + k) f[k++] = q[c];
                if (k == 4) addFace(m, {f[0], f[1], f[2], f[3]});
                else if (k == 3) addFace(m, {f[0], f[1], f[2]});
            }
    }
    return m;
}

// ---- Torus knot ------------------------------------------------------------------------------

namespace {

constexpr double kKnotTube = 0.18;

// The knot's centre line at t in [0, 2π): p turns around z while it winds q times around the
// circle of radius 1 (radius 0.5..1.5, height ±0.5).
glm::dvec3 knotCurve(int p, int q, double t) {
    const double r = 1 + 0.5 * std::cos(q * t);
    return {r * std::cos(p * t), r * std::sin(p * t), 0.5 * std::sin(q * t)};
}

}  // namespace

GenMesh torusKnot(int p, int q, int along, int around) {
    along = std::max(3, along);
    around = std::max(3, around);
    GenMesh m;
    // Frame: the tangent T by a small step along the curve, the other two axes from T and the
    // curve point's own direction (as three.js's TorusKnotGeometry). It depends on t alone, so
    // the tube closes on itself with the first ring's positions.
    std::vector<glm::dvec3> centre(along), axisN(along), axisB(along);
    double length = 0;
    for (int i = 0; i < along; ++i) {
        const double t = 2 * kPi * i / along;
        const glm::dvec3 c = knotCurve(p, q, t), ahead = knotCurve(p, q, t + 0.01);
        const glm::dvec3 tangent = ahead - c;
        glm::dvec3 b = glm::normalize(glm::cross(tangent, ahead + c));
        centre[i] = c;
        axisN[i] = glm::normalize(glm::cross(b, tangent));
        axisB[i] = b;
        length += glm::length(knotCurve(p, q, 2 * kPi * (i + 1) / along) - c);
    }
    // u repeats along the tube so that a texel spans as much along it as around it.
    const double repeats = std::max(1.0, std::round(length / (2 * kPi * kKnotTube)));
    for (int i = 0; i <= along; ++i)
        for (int j = 0; j <= around; ++j) {
            const int ii = i % along;
            const double a = 2 * kPi * (j % around) / around;
            const glm::dvec3 normal = std::cos(a) * axisN[ii] + std::sin(a) * axisB[ii];
            m.positions.push_back(glm::vec3(centre[ii] + kKnotTube * normal));
            m.normals.push_back(glm::vec3(normal));
            m.uvs.push_back(glm::vec2(float(repeats * i / along), float(double(j) / around)));
        }
    const auto at = [&](int i, int j) { return std::uint32_t(i * (around + 1) + j); };
    for (int i = 0; i < along; ++i)
        for (int j = 0; j < around; ++j) addFace(m, {at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)});
    return m;
}

// ---- Displaced sphere ------------------------------------------------------------------------

namespace {

// About ±8 % of the radius: five octaves of Perlin noise at 2.5 cycles per unit.
double sphereDisplacement(glm::dvec3 onSphere) {
    const glm::dvec3 p = onSphere * 2.5;
    return 0.08 * double(stb_perlin_fbm_noise3(float(p.x), float(p.y), float(p.z), 2.0f, 0.5f, 5));
}

}  // namespace

int displacedSphereCells(double triangles) {
    return std::max(1, int(std::lround(std::sqrt(std::max(0.0, triangles) / 12.0))));
}

GenMesh displacedSphere(int cellsPerEdge) {
    const int n = std::max(1, cellsPerEdge);
    GenMesh m;
    // Lattice points of the cube [0,n]³'s surface, one vertex each however many faces share it.
    std::unordered_map<std::uint64_t, std::uint32_t> index;
    index.reserve(std::size_t(6) * (n + 1) * (n + 1));
    const auto vertex = [&](glm::ivec3 l) {
        const std::uint64_t key = (std::uint64_t(l.x) * (n + 1) + std::uint64_t(l.y)) * (n + 1) + std::uint64_t(l.z);
        auto [it, fresh] = index.try_emplace(key, std::uint32_t(m.positions.size()));
        if (fresh) {
            // Cube point to sphere by the tangent warp, which spreads the cells evenly.
            glm::dvec3 c = glm::dvec3(l) * (2.0 / n) - 1.0;
            c = glm::tan(c * (kPi / 4));
            const glm::dvec3 s = glm::normalize(c);
            m.positions.push_back(glm::vec3(s * (1 + sphereDisplacement(s))));
        }
        return it->second;
    };
    // Each face: an axis, the side (0 or n) and two in-face axes chosen so that (a × b) points out.
    struct Face { int axis, side, a, b; };
    const Face faces[6] = {{0, 1, 1, 2}, {0, 0, 2, 1}, {1, 1, 2, 0}, {1, 0, 0, 2}, {2, 1, 0, 1}, {2, 0, 1, 0}};
    for (const Face& f : faces)
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const auto at = [&](int di, int dj) {
                    glm::ivec3 l(0);
                    l[f.axis] = f.side * n;
                    l[f.a] = i + di;
                    l[f.b] = j + dj;
                    return vertex(l);
                };
                const std::uint32_t v00 = at(0, 0), v10 = at(1, 0), v11 = at(1, 1), v01 = at(0, 1);
                addFace(m, {v00, v10, v11});
                addFace(m, {v00, v11, v01});
            }
    // Area-weighted vertex normals.
    std::vector<glm::dvec3> sum(m.positions.size(), glm::dvec3(0));
    for (std::size_t t = 0; t < m.corners.size(); t += 3) {
        const std::uint32_t a = m.corners[t], b = m.corners[t + 1], c = m.corners[t + 2];
        const glm::dvec3 pa(m.positions[a]), pb(m.positions[b]), pc(m.positions[c]);
        const glm::dvec3 cross = glm::cross(pb - pa, pc - pa);
        sum[a] += cross;
        sum[b] += cross;
        sum[c] += cross;
    }
    m.normals.reserve(sum.size());
    for (const glm::dvec3& s : sum) m.normals.push_back(glm::vec3(glm::normalize(s)));
    return m;
}

// ---- House -----------------------------------------------------------------------------------

namespace {

// The parallelepiped o + [0,1]·a + [0,1]·b + [0,1]·c as six quads wound outward.
void addBox(GenMesh& m, glm::dvec3 o, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    if (glm::dot(glm::cross(a, b), c) < 0) {
        o += a;
        a = -a;
    }
    const std::uint32_t base = std::uint32_t(m.positions.size());
    for (int k = 0; k < 8; ++k)
        m.positions.push_back(glm::vec3(o + double(k & 1) * a + double((k >> 1) & 1) * b + double((k >> 2) & 1) * c));
    const auto v = [&](int ia, int ib, int ic) { return base + std::uint32_t(ia | ib << 1 | ic << 2); };
    addFace(m, {v(0, 0, 0), v(0, 1, 0), v(1, 1, 0), v(1, 0, 0)});  // -c
    addFace(m, {v(0, 0, 1), v(1, 0, 1), v(1, 1, 1), v(0, 1, 1)});  // +c
    addFace(m, {v(0, 0, 0), v(0, 0, 1), v(0, 1, 1), v(0, 1, 0)});  // -a
    addFace(m, {v(1, 0, 0), v(1, 1, 0), v(1, 1, 1), v(1, 0, 1)});  // +a
    addFace(m, {v(0, 0, 0), v(1, 0, 0), v(1, 0, 1), v(0, 0, 1)});  // -b
    addFace(m, {v(0, 1, 0), v(0, 1, 1), v(1, 1, 1), v(1, 1, 0)});  // +b
}

void addAxisBox(GenMesh& m, glm::dvec3 lo, glm::dvec3 hi) {
    addBox(m, lo, {hi.x - lo.x, 0, 0}, {0, hi.y - lo.y, 0}, {0, 0, hi.z - lo.z});
}

}  // namespace

GenMesh twoMaterialHouse() {
    GenMesh m;
    // Walls: a pentagonal prism 2 long (x), 1.4 deep (y), eaves at z = 1 and the ridge at 1.6.
    beginGroup(m, "walls", "walls");
    const glm::dvec3 p[10] = {{-1, -0.7, 0}, {1, -0.7, 0}, {1, 0.7, 0}, {-1, 0.7, 0},  // floor
                              {-1, -0.7, 1}, {1, -0.7, 1}, {1, 0.7, 1}, {-1, 0.7, 1},  // eaves
                              {-1, 0, 1.6},  {1, 0, 1.6}};                             // ridge
    for (const glm::dvec3& q : p) m.positions.push_back(glm::vec3(q));
    addFace(m, {0, 3, 2, 1});     // floor
    addFace(m, {0, 1, 5, 4});     // front
    addFace(m, {2, 3, 7, 6});     // back
    addFace(m, {1, 2, 6, 9, 5});  // gable, +x
    addFace(m, {3, 0, 4, 8, 7});  // gable, -x
    addFace(m, {4, 5, 9, 8});     // under the front roof
    addFace(m, {6, 7, 8, 9});     // under the back roof

    // Roof: a slab 0.06 thick on each slope, overhanging 0.12 at the gables and 0.15 at the eaves.
    beginGroup(m, "roof", "roof");
    for (double side : {-1.0, 1.0}) {
        const glm::dvec3 down(0, side * 0.7, -0.6);
        const double slope = glm::length(down);
        const glm::dvec3 outward = glm::normalize(glm::dvec3(0, side * 0.6, 0.7));
        // Each slab starts 0.03 past the ridge, inside the other, so that the tops meet without
        // a notch and the two slabs share no edge.
        const glm::dvec3 start = glm::dvec3(-1.12, 0, 1.6) - down * (0.03 / slope);
        addBox(m, start, {2.24, 0, 0}, down * ((slope + 0.18) / slope), outward * 0.06);
    }
    beginGroup(m, "chimney", "walls");
    addAxisBox(m, {0.45, 0.2, 1.0}, {0.7, 0.45, 1.95});
    beginGroup(m, "door", "roof");
    addAxisBox(m, {-0.2, -0.73, 0}, {0.2, -0.7, 0.62});
    beginGroup(m, "windows", "roof");
    addAxisBox(m, {0.4, -0.72, 0.4}, {0.75, -0.7, 0.75});
    addAxisBox(m, {-0.75, -0.72, 0.4}, {-0.4, -0.7, 0.75});
    endGroups(m);
    return m;
}

// ---- OBJ and MTL text ------------------------------------------------------------------------

std::string objText(const GenMesh& m, const std::string& header, const std::string& mtllib) {
    std::string out;
    out.reserve(m.positions.size() * 80 + m.corners.size() * 24);
    std::size_t start = 0;
    while (start < header.size()) {
        std::size_t end = header.find('\n', start);
        if (end == std::string::npos) end = header.size();
        out += "# " + header.substr(start, end - start) + "\n";
        start = end + 1;
    }
    if (!mtllib.empty()) out += "mtllib " + mtllib + "\n";
    // y-up, as Blender exports (texview/modelgen.h): z-up (x, y, z) is y-up (x, z, -y).
    for (const glm::vec3& v : m.positions) appendLine(out, "v", {v.x, v.z, -double(v.y)});
    for (const glm::vec2& t : m.uvs) appendLine(out, "vt", {t.x, t.y});
    for (const glm::vec3& n : m.normals) appendLine(out, "vn", {n.x, n.z, -double(n.y)});

    const bool hasUv = !m.uvs.empty(), hasNormal = !m.normals.empty();
    std::vector<GenMesh::Group> groups = m.groups;
    if (groups.empty()) groups.push_back({"", "", 0, m.faceCount()});
    std::size_t corner = 0;
    std::vector<std::size_t> faceCorner(m.faceCount() + 1, 0);
    for (std::size_t f = 0; f < m.faceCount(); ++f) faceCorner[f + 1] = faceCorner[f] + m.faceSizes[f];
    char buf[48];
    for (const GenMesh::Group& g : groups) {
        if (!g.name.empty()) out += "g " + g.name + "\n";
        if (!g.material.empty()) out += "usemtl " + g.material + "\n";
        for (std::size_t f = g.firstFace; f < g.firstFace + g.faceCount; ++f) {
            out += 'f';
            for (corner = faceCorner[f]; corner < faceCorner[f + 1]; ++corner) {
                const unsigned k = m.corners[corner] + 1;
                if (hasUv && hasNormal) std::snprintf(buf, sizeof buf, " %u/%u/%u", k, k, k);
                else if (hasUv) std::snprintf(buf, sizeof buf, " %u/%u", k, k);
                else if (hasNormal) std::snprintf(buf, sizeof buf, " %u//%u", k, k);
                else std::snprintf(buf, sizeof buf, " %u", k);
                out += buf;
            }
            out += '\n';
        }
    }
    return out;
}

namespace {

struct MtlMaterial {
    std::string name;
    glm::vec3 kd, ks;
    float ns;
    std::string mapKd;
};

std::string mtlText(const std::string& header, const std::vector<MtlMaterial>& materials) {
    std::string out = "# " + header + "\n";
    for (const MtlMaterial& mat : materials) {
        out += "\nnewmtl " + mat.name + "\n";
        appendLine(out, "Kd", {mat.kd.x, mat.kd.y, mat.kd.z});
        appendLine(out, "Ks", {mat.ks.x, mat.ks.y, mat.ks.z});
        appendLine(out, "Ns", {mat.ns});
        if (!mat.mapKd.empty()) out += "map_Kd " + mat.mapKd + "\n";
    }
    return out;
}

constexpr int kTeapotCells = 12;
const char* kBy = "Made by `texview gen-models` (engine/modelgen); do not edit: regenerate.";

}  // namespace

std::vector<NamedFile> generateModelLibrary() {
    std::vector<NamedFile> files;
    const std::string cells = std::to_string(kTeapotCells);
    files.push_back({"teapot.obj", objText(utahTeapot(kTeapotCells),
                                           "Newell's teapot from its 32 Bezier patches, " + cells + " x " + cells +
                                               " quads each: positions only (no texture coordinates, no normals).\n" + kBy,
                                           "")});
    GenMesh knot = torusKnot(2, 3, 192, 16);
    knot.groups = {{"knot", "knot", 0, knot.faceCount()}};  // usemtl: the MTL's material applies
    files.push_back({"knot.obj", objText(knot,
                                         std::string("A (2,3) torus knot tube with texture coordinates and normals.\n") + kBy,
                                         "knot.mtl")});
    files.push_back({"knot.mtl", mtlText(std::string("The torus knot's material. ") + kBy,
                                         {{"knot", {1, 1, 1}, {0.5f, 0.5f, 0.5f}, 32, "bricks.png"}})});
    files.push_back({"house.obj", objText(twoMaterialHouse(),
                                          std::string("A house in five groups of two materials (house.mtl).\n") + kBy,
                                          "house.mtl")});
    files.push_back({"house.mtl", mtlText(std::string("The house's two materials. ") + kBy,
                                          {{"walls", {0.85f, 0.78f, 0.62f}, {0.1f, 0.1f, 0.1f}, 8, ""},
                                           {"roof", {0.62f, 0.16f, 0.12f}, {0.3f, 0.3f, 0.3f}, 24, ""}})});
    return files;
}

NamedFile generateDisplacedSphere(double triangles) {
    const int n = displacedSphereCells(triangles);
    const std::string header = "A sphere of radius 1 displaced by fractal noise: " + std::to_string(12ll * n * n) +
                               " triangles, with normals.\n" + kBy;
    return {"displaced_sphere.obj", objText(displacedSphere(n), header, "")};
}

}  // namespace texview
