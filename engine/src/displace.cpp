#include "displace.h"

#include <texview/image.h>
#include <texview/model.h>
#include <texview/texture.h>

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_map>

namespace texview {

// ---- HeightField ---------------------------------------------------------------------------

namespace {
int wrapInt(int i, int n) {
    const int r = i % n;
    return r < 0 ? r + n : r;
}
int floorDiv(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
}  // namespace

HeightField::HeightField(int width, int height, std::vector<float> g)
    : width_(std::max(1, width)), height_(std::max(1, height)), g_(std::move(g)) {
    g_.resize(std::size_t(width_) * std::size_t(height_), 0.0f);
    Level base;
    base.w = width_, base.h = height_;
    const std::size_t n = g_.size();
    base.lo.resize(n), base.hi.resize(n), base.slope.resize(n), base.gx.resize(2 * n), base.gy.resize(2 * n);
    base.kinkX.resize(n), base.kinkY.resize(n), base.twist.resize(n);
    for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
            const float g00 = texel(x, y), g10 = texel(x + 1, y), g01 = texel(x, y + 1), g11 = texel(x + 1, y + 1);
            const std::size_t i = std::size_t(y) * std::size_t(width_) + std::size_t(x);
            base.lo[i] = std::min({g00, g10, g01, g11});
            base.hi[i] = std::max({g00, g10, g01, g11});
            const float dx = std::max(std::fabs(g10 - g00), std::fabs(g11 - g01));
            const float dy = std::max(std::fabs(g01 - g00), std::fabs(g11 - g10));
            base.slope[i] = std::sqrt(dx * dx + dy * dy);
            // Within the cell dg/dx runs from g10 - g00 to g11 - g01, dg/dy likewise.
            base.gx[2 * i] = std::min(g10 - g00, g11 - g01), base.gx[2 * i + 1] = std::max(g10 - g00, g11 - g01);
            base.gy[2 * i] = std::min(g01 - g00, g11 - g10), base.gy[2 * i + 1] = std::max(g01 - g00, g11 - g10);
            maxSlope_ = std::max(maxSlope_, base.slope[i]);
            // The kinks on the cell's own left and lower texel lines, at both their ends.
            const auto d2x = [&](int xx, int yy) { return std::fabs(texel(xx + 1, yy) - 2 * texel(xx, yy) + texel(xx - 1, yy)); };
            const auto d2y = [&](int xx, int yy) { return std::fabs(texel(xx, yy + 1) - 2 * texel(xx, yy) + texel(xx, yy - 1)); };
            base.kinkX[i] = std::max(d2x(x, y), d2x(x, y + 1));
            base.kinkY[i] = std::max(d2y(x, y), d2y(x + 1, y));
            base.twist[i] = std::fabs(g00 - g10 - g01 + g11);
        }
    near_.resize(n);
    for (int y = 0; y < height_; ++y)
        for (int x = 0; x < width_; ++x) {
            Kinks k{0, 0, 0};
            for (int dy = 0; dy < 2; ++dy)
                for (int dx = 0; dx < 2; ++dx) {
                    const std::size_t j = std::size_t(wrapInt(y + dy, height_)) * std::size_t(width_) + std::size_t(wrapInt(x + dx, width_));
                    k.kinkX = std::max(k.kinkX, base.kinkX[j]), k.kinkY = std::max(k.kinkY, base.kinkY[j]);
                    k.twist = std::max(k.twist, base.twist[j]);
                }
            near_[std::size_t(y) * std::size_t(width_) + std::size_t(x)] = k;
        }
    levels_.push_back(std::move(base));
    while (levels_.back().w > 1 || levels_.back().h > 1) {
        const Level& c = levels_.back();
        Level p;
        p.w = (c.w + 1) / 2, p.h = (c.h + 1) / 2;
        const std::size_t m = std::size_t(p.w) * std::size_t(p.h);
        p.lo.assign(m, std::numeric_limits<float>::infinity());
        p.hi.assign(m, -std::numeric_limits<float>::infinity());
        p.slope.assign(m, 0.0f), p.kinkX.assign(m, 0.0f), p.kinkY.assign(m, 0.0f), p.twist.assign(m, 0.0f);
        p.gx.resize(2 * m), p.gy.resize(2 * m);
        for (std::size_t j = 0; j < m; ++j) {
            p.gx[2 * j] = p.gy[2 * j] = std::numeric_limits<float>::infinity();
            p.gx[2 * j + 1] = p.gy[2 * j + 1] = -std::numeric_limits<float>::infinity();
        }
        for (int y = 0; y < c.h; ++y)
            for (int x = 0; x < c.w; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(c.w) + std::size_t(x);
                const std::size_t j = std::size_t(y / 2) * std::size_t(p.w) + std::size_t(x / 2);
                p.lo[j] = std::min(p.lo[j], c.lo[i]);
                p.hi[j] = std::max(p.hi[j], c.hi[i]);
                p.slope[j] = std::max(p.slope[j], c.slope[i]);
                p.kinkX[j] = std::max(p.kinkX[j], c.kinkX[i]), p.kinkY[j] = std::max(p.kinkY[j], c.kinkY[i]);
                p.twist[j] = std::max(p.twist[j], c.twist[i]);
                p.gx[2 * j] = std::min(p.gx[2 * j], c.gx[2 * i]), p.gx[2 * j + 1] = std::max(p.gx[2 * j + 1], c.gx[2 * i + 1]);
                p.gy[2 * j] = std::min(p.gy[2 * j], c.gy[2 * i]), p.gy[2 * j + 1] = std::max(p.gy[2 * j + 1], c.gy[2 * i + 1]);
            }
        levels_.push_back(std::move(p));
    }
}

float HeightField::texel(int x, int y) const {
    return g_[std::size_t(wrapInt(y, height_)) * std::size_t(width_) + std::size_t(wrapInt(x, width_))];
}

HeightField::Sample HeightField::sample(glm::vec2 tc) const {
    const float x = tc.x * float(width_) - 0.5f, y = tc.y * float(height_) - 0.5f;
    if (!(std::fabs(x) < 1e9f && std::fabs(y) < 1e9f)) return {0, {0, 0}};
    const float fx0 = std::floor(x), fy0 = std::floor(y);
    const int ix = int(fx0), iy = int(fy0);
    const float fx = x - fx0, fy = y - fy0;
    const float g00 = texel(ix, iy), g10 = texel(ix + 1, iy), g01 = texel(ix, iy + 1), g11 = texel(ix + 1, iy + 1);
    const float top = g00 + (g10 - g00) * fx, bottom = g01 + (g11 - g01) * fx;
    const float dgdx = (1 - fy) * (g10 - g00) + fy * (g11 - g01);
    const float dgdy = bottom - top;
    return {top + (bottom - top) * fy, {dgdx * float(width_), dgdy * float(height_)}};
}

HeightField::Bounds HeightField::bounds(glm::vec2 lo, glm::vec2 hi) const {
    const float x0 = lo.x * float(width_) - 0.5f, x1 = hi.x * float(width_) - 0.5f;
    const float y0 = lo.y * float(height_) - 0.5f, y1 = hi.y * float(height_) - 0.5f;
    const Level& top = levels_.back();
    const Bounds all{top.lo[0], top.hi[0], top.slope[0], std::hypot(top.gx[1] - top.gx[0], top.gy[1] - top.gy[0]),
                     top.kinkX[0], top.kinkY[0], top.twist[0]};
    if (!(std::fabs(x0) < 1e8f && std::fabs(x1) < 1e8f && std::fabs(y0) < 1e8f && std::fabs(y1) < 1e8f)) return all;
    const int cx0 = int(std::floor(x0)), cx1 = int(std::floor(x1)), cy0 = int(std::floor(y0)), cy1 = int(std::floor(y1));
    const int span = std::max(cx1 - cx0, cy1 - cy0) + 1;
    int k = 0;
    while ((span >> k) > 2 && k + 1 < int(levels_.size())) ++k;
    const Level& l = levels_[std::size_t(k)];
    // The blocks of level k that hold cells c0..c1 (unwrapped) of an axis of n cells.
    int bx[8], by[8];
    const auto blocks = [&](int c0, int c1, int n, int nb, int* out) {
        int count = 0;
        if (c1 - c0 + 1 >= n) {
            for (int b = 0; b < nb && count < 8; ++b) out[count++] = b;
            return count;
        }
        for (int c = c0; c <= c1 && count < 8;) {
            const int w = wrapInt(c, n), b = w >> k;
            out[count++] = b;
            c += std::min((b + 1) << k, n) - w;
        }
        return count;
    };
    if (span >= 2 * std::max(width_, height_)) return all;
    const int nx = blocks(cx0, cx1, width_, l.w, bx), ny = blocks(cy0, cy1, height_, l.h, by);
    Bounds b{std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(), 0, 0, 0, 0, 0};
    float gx0 = std::numeric_limits<float>::infinity(), gx1 = -gx0, gy0 = gx0, gy1 = -gx0;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const std::size_t at = std::size_t(by[j]) * std::size_t(l.w) + std::size_t(bx[i]);
            b.lo = std::min(b.lo, l.lo[at]);
            b.hi = std::max(b.hi, l.hi[at]);
            b.slope = std::max(b.slope, l.slope[at]);
            b.kinkX = std::max(b.kinkX, l.kinkX[at]), b.kinkY = std::max(b.kinkY, l.kinkY[at]);
            b.twist = std::max(b.twist, l.twist[at]);
            gx0 = std::min(gx0, l.gx[2 * at]), gx1 = std::max(gx1, l.gx[2 * at + 1]);
            gy0 = std::min(gy0, l.gy[2 * at]), gy1 = std::max(gy1, l.gy[2 * at + 1]);
        }
    b.turn = std::hypot(gx1 - gx0, gy1 - gy0);
    (void)floorDiv;
    return b;
}

// ---- The displaced surface -----------------------------------------------------------------

namespace {

// Segment counts a patch or an edge is cut into: every count to 11, then about 1.19x apart (every
// other one is the old ladder's 1.4x step). A patch's triangles grow as the count squared, so at
// 1.4x a step the count that meets the tolerance overshot it by up to 2x in triangles; this
// ladder cut the bench sphere's 61.8 k triangles to 55.4 k at 0.5 px, the error staying at 0.48.
constexpr int kCounts[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 16, 19, 23, 27, 32, 38, 45, 54, 64, 76, 91, 108, 128, 152, 181, 215, 256};
constexpr int kLevels = int(sizeof(kCounts) / sizeof(kCounts[0]));
// The error of a cut is sampled on a finer lattice of about two points a texel (at most kMaxFine a
// patch side): between those points the bilinear surface departs from its interpolation only by
// what the height field's gradient turns within half a texel.
constexpr float kFinePerTexel = 2;
constexpr int kMaxFine = 64;
// Hysteresis: a count is kept while the view allows it, and made coarser only to one whose error is
// under kKeep times the tolerance.
constexpr float kKeep = 0.7f;
constexpr float kRing = 1.6f;
constexpr float kEdge = 2.5f;
// An edge whose patches all take counts of at least kEdgeInnerFrom on their own: its chords'
// deviation counts kEdgeInner times instead of kEdge (below).
constexpr float kEdgeInner = 2.0f;
constexpr int kEdgeInnerFrom = 5;

enum class Eval : std::uint8_t { Flat, Sphere, CylinderSide };

struct Base {
    glm::vec3 p, n, pu, pv, nu, nv;
    glm::vec2 uv;
};

struct Point {  // a point of the displaced surface
    glm::vec3 q, n, nb, pb;
    glm::vec4 t{1, 0, 0, 1};  // the displaced surface's tangent dP'/du (unit, in its tangent plane) and sigma
    float g;
    glm::vec2 uv;
};

struct Patch {
    std::uint32_t part = 0, tri = 0;
    std::uint32_t corner[3] = {0, 0, 0}, cornerSide[3] = {0, 0, 0};
    std::uint32_t edge[3] = {0, 0, 0};
    bool reversed[3] = {false, false, false};  // its edge k runs from the edge's hi end to its lo end
    std::uint32_t edgeSide[3] = {0, 0, 0};
    glm::vec3 p[3], n[3];
    glm::vec2 uv[3];
    Eval eval = Eval::Flat;
    glm::vec3 pu{0}, pv{0}, nu{0}, nv{0};
    glm::mat2 baryFromUv{1.0f};
    bool uvOk = false;
    glm::vec3 centre{0};
    float radius = 0;
    glm::vec3 axis{0, 0, 1};
    float cone = 0;  // half-angle of the displaced normals' cone, radians (>= pi/2: never culled)
    // For the error bound: points a side of the lattice the error is sampled on (about two a
    // texel), and what bends the surface between those points besides the height field's own
    // curvature: the base normal's turning per unit length, the height's slope per unit length.
    int fine = 1;
    float size = 0, bend = 0, slopePerUnit = 0;  // size: its longest side, object units
    float err[kLevels];
};

struct Side {
    std::uint32_t patch;
    std::uint8_t k;
};

struct EdgeRec {
    std::uint32_t lo, hi;
    std::vector<Side> sides;
    glm::vec3 centre{0};
    float radius = 0;
    int fine = 1;  // points along it the error is sampled at (about two a texel)
    float length = 0;
    float err[kLevels];
    float errInner[kLevels];  // the same with kEdgeInner for kEdge
    // The welded points of the count last cut: positions (1 .. L-1), and the normal of each side.
    int cutCount = 0;
    std::vector<glm::vec3> positions, normals;  // normals[(j - 1) * sides + s]
    std::vector<glm::vec4> tangents;            // likewise
};

struct CornerRec {
    std::vector<Side> sides;
    glm::vec3 position{0};
    std::vector<glm::vec3> normals;  // by side
    std::vector<glm::vec4> tangents;  // by side
};

// N floats compared and hashed (FNV-1a) by their bits.
template <int N>
struct FloatKey {
    float v[N];
    bool operator==(const FloatKey& o) const { return std::memcmp(v, o.v, sizeof(v)) == 0; }
};
struct FloatKeyHash {
    template <int N>
    std::size_t operator()(const FloatKey<N>& k) const {
        std::uint64_t h = 1469598103934665603ull;
        const unsigned char* b = reinterpret_cast<const unsigned char*>(k.v);
        for (std::size_t i = 0; i < sizeof(k.v); ++i) h = (h ^ b[i]) * 1099511628211ull;
        return std::size_t(h);
    }
};
using PosKey = FloatKey<8>;  // position, normal, uv: one vertex of the cut
using Vec3Key = FloatKey<3>;
Vec3Key keyOf(glm::vec3 p) {
    Vec3Key k;
    // -0 and +0 weld together.
    k.v[0] = p.x == 0 ? 0.0f : p.x, k.v[1] = p.y == 0 ? 0.0f : p.y, k.v[2] = p.z == 0 ? 0.0f : p.z;
    return k;
}

// The tangent frame of a normal map on the displaced surface (SPEC §8, CONTRACT §3 with P' for
// P): T the part of dP'/du in the plane of n, unit; sigma the side dP'/dv lies on.
glm::vec4 tangentOf(glm::vec3 n, glm::vec3 du, glm::vec3 dv) {
    glm::vec3 t = du - n * glm::dot(n, du);
    const float l = glm::length(t);
    if (!(l > 1e-12f)) {  // no derivative along u here (a pole): any direction in the plane
        t = std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
        t = glm::normalize(t - n * glm::dot(n, t));
    } else {
        t /= l;
    }
    return glm::vec4(t, glm::dot(glm::cross(n, t), dv) < 0 ? -1.0f : 1.0f);
}

float angleBetween(glm::vec3 a, glm::vec3 b) {
    const float la = glm::length(a), lb = glm::length(b);
    if (la == 0 || lb == 0) return glm::pi<float>();
    return std::acos(std::clamp(glm::dot(a, b) / (la * lb), -1.0f, 1.0f));
}

bool sameView(const DisplaceView& a, const DisplaceView& b) {
    return a.camera.position == b.camera.position && a.camera.target == b.camera.target && a.camera.up == b.camera.up &&
           a.camera.fovYDeg == b.camera.fovYDeg && a.camera.near == b.camera.near && a.camera.far == b.camera.far &&
           a.width == b.width && a.height == b.height && a.worldFromObject == b.worldFromObject &&
           a.tolerancePx == b.tolerancePx;
}

}  // namespace

struct DisplacedSurface::Impl {
    DisplaceSource src;
    DisplaceOptions opt;
    std::vector<Patch> patches;
    std::vector<EdgeRec> edges;
    std::vector<CornerRec> corners;
    std::vector<Mesh> meshes;
    std::vector<std::vector<std::uint32_t>> patchOf;
    DisplaceStats stats;
    bool built = false;
    DisplaceView lastView;
    std::vector<std::int8_t> patchLevel, edgeLevel;  // -1: not cut
    std::vector<std::int8_t> patchOwn;               // the patches' own counts, before their edges'
    std::vector<glm::vec3> scratchQ;
    std::vector<glm::vec2> scratchTc, scratchUv;
    std::vector<float> scratchDev;

    const HeightField& field() const { return *src.field; }
    glm::vec2 tcOf(glm::vec2 uv) const { return uv * src.texScale + src.texOffset; }

    void build();
    Base baseAt(const Patch& pt, glm::vec3 b, glm::vec2 uv) const;
    Base baseFromUv(const Patch& pt, glm::vec3 b, glm::vec2 uv) const;
    Point pointFrom(const Base& base) const;
    Point pointAt(const Patch& pt, glm::vec3 b, glm::vec2 uv) const;
    Point pointAt(const Patch& pt, glm::vec3 b) const {
        return pointAt(pt, b, b.x * pt.uv[0] + b.y * pt.uv[1] + b.z * pt.uv[2]);
    }
    // Barycentrics of the point at canonical parameter t (lo -> hi) on edge side s.
    glm::vec3 edgeBary(const Patch& pt, int k, float t) const {
        glm::vec3 b(0);
        const float a = pt.reversed[k] ? t : 1 - t;  // weight of corner k
        b[k] = a;
        b[(k + 1) % 3] = 1 - a;
        return b;
    }
    glm::vec2 edgeUv(const Patch& pt, int k, float t) const {
        const int kl = pt.reversed[k] ? (k + 1) % 3 : k, kh = pt.reversed[k] ? k : (k + 1) % 3;
        return pt.uv[kl] * (1 - t) + pt.uv[kh] * t;
    }
    float patchError(Patch& pt, int level);
    float edgeError(EdgeRec& e, int level, bool inner);
    void cutEdge(EdgeRec& e, int count);
    // The welded position and per-side normals of points seen from several sides.
    void weldPoints(const std::vector<Point>& pts, glm::vec3& position, std::vector<glm::vec3>& normals,
                    std::vector<glm::vec4>& tangents) const;
    bool chooseLevels(const DisplaceView& view, float tolerance, std::vector<std::int8_t>& pl,
                      std::vector<std::int8_t>& el, std::vector<std::int8_t>& own, std::size_t& triangles);
    void cut();
};

// ---- Topology ------------------------------------------------------------------------------

void DisplacedSurface::Impl::build() {
    // Corners weld within a hair of each other (1e-6 of the base's size: the sphere's seam
    // vertices differ by sin(2 pi) in float), found through a grid of cells that size.
    float extent = 0;
    for (const Mesh* m : src.parts)
        for (glm::vec3 p : m->positions) extent = std::max({extent, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    const float eps = std::max(extent, 1e-30f) * 1e-6f;
    std::unordered_map<Vec3Key, std::vector<std::uint32_t>, FloatKeyHash> grid;
    std::vector<glm::vec3> cornerAt;
    const auto cellOf = [&](glm::vec3 p) { return glm::floor(p / eps); };
    const auto weldCorner = [&](glm::vec3 p) {
        const glm::vec3 c = cellOf(p);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const auto it = grid.find(keyOf(c + glm::vec3(dx, dy, dz)));
                    if (it == grid.end()) continue;
                    for (std::uint32_t id : it->second)
                        if (glm::length(cornerAt[id] - p) <= eps) return id;
                }
        const std::uint32_t id = std::uint32_t(corners.size());
        corners.emplace_back();
        cornerAt.push_back(p);
        grid[keyOf(c)].push_back(id);
        return id;
    };
    std::unordered_map<std::uint64_t, std::uint32_t> edgeIds;
    const float s = src.scale;
    const HeightField& f = field();
    const glm::vec2 texels(float(f.width()) * std::fabs(src.texScale.x), float(f.height()) * std::fabs(src.texScale.y));
    for (std::size_t part = 0; part < src.parts.size(); ++part) {
        const Mesh& m = *src.parts[part];
        for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
            Patch pt;
            pt.part = std::uint32_t(part), pt.tri = std::uint32_t(t / 3);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = m.indices[t + std::size_t(k)];
                pt.p[k] = m.positions[v];
                pt.n[k] = v < m.normals.size() ? m.normals[v] : glm::vec3(0, 0, 1);
                pt.uv[k] = v < m.uvs.size() ? m.uvs[v] : glm::vec2(0);
            }
            if (glm::length(glm::cross(pt.p[1] - pt.p[0], pt.p[2] - pt.p[0])) == 0) continue;  // no area: nothing to cut
            if (src.shape == Shape::Sphere) pt.eval = Eval::Sphere;
            else if (src.shape == Shape::Cylinder && std::fabs(pt.n[0].z) < 0.5f) pt.eval = Eval::CylinderSide;
            // Flat: derivatives along uv from the triangle's own map.
            const glm::vec2 du1 = pt.uv[1] - pt.uv[0], du2 = pt.uv[2] - pt.uv[0];
            const float det = du1.x * du2.y - du2.x * du1.y;
            pt.uvOk = std::fabs(det) > 1e-12f;
            if (pt.uvOk) {
                const glm::mat2 uvFromBary(du1, du2);
                pt.baryFromUv = glm::inverse(uvFromBary);
                // d/du = b1' (p1 - p0) + b2' (p2 - p0), (b1', b2') the first column of baryFromUv.
                const glm::vec2 bu = glm::vec2(pt.baryFromUv[0][0], pt.baryFromUv[0][1]);
                const glm::vec2 bv = glm::vec2(pt.baryFromUv[1][0], pt.baryFromUv[1][1]);
                pt.pu = bu.x * (pt.p[1] - pt.p[0]) + bu.y * (pt.p[2] - pt.p[0]);
                pt.pv = bv.x * (pt.p[1] - pt.p[0]) + bv.y * (pt.p[2] - pt.p[0]);
                pt.nu = bu.x * (pt.n[1] - pt.n[0]) + bu.y * (pt.n[2] - pt.n[0]);
                pt.nv = bv.x * (pt.n[1] - pt.n[0]) + bv.y * (pt.n[2] - pt.n[0]);
            }
            const std::uint32_t id = std::uint32_t(patches.size());
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t c = weldCorner(pt.p[k]);
                pt.corner[k] = c;
                pt.cornerSide[k] = std::uint32_t(corners[c].sides.size());
                corners[c].sides.push_back({id, std::uint8_t(k)});
            }
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = pt.corner[k], b = pt.corner[(k + 1) % 3];
                const std::uint32_t lo = std::min(a, b), hi = std::max(a, b);
                const std::uint64_t key = (std::uint64_t(lo) << 32) | hi;
                const auto [it, fresh] = edgeIds.emplace(key, std::uint32_t(edges.size()));
                if (fresh) {
                    edges.emplace_back();
                    edges.back().lo = lo, edges.back().hi = hi;
                }
                pt.edge[k] = it->second;
                pt.reversed[k] = a != lo;
                pt.edgeSide[k] = std::uint32_t(edges[it->second].sides.size());
                edges[it->second].sides.push_back({id, std::uint8_t(k)});
            }
            std::fill(pt.err, pt.err + kLevels, -1.0f);
            patches.push_back(pt);
        }
    }
    // Static bounds of each patch: a bounding sphere of the displaced patch and its normals' cone.
    const glm::vec3 probes[7] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {0.5f, 0.5f, 0}, {0, 0.5f, 0.5f}, {0.5f, 0, 0.5f},
                                 {1 / 3.0f, 1 / 3.0f, 1 / 3.0f}};
    for (Patch& pt : patches) {
        glm::vec2 lo = tcOf(pt.uv[0]), hi = lo;
        for (int k = 1; k < 3; ++k) lo = glm::min(lo, tcOf(pt.uv[k])), hi = glm::max(hi, tcOf(pt.uv[k]));
        const HeightField::Bounds hb = f.bounds(lo, hi);
        Base b[7];
        for (int i = 0; i < 7; ++i) b[i] = baseAt(pt, probes[i], probes[i].x * pt.uv[0] + probes[i].y * pt.uv[1] + probes[i].z * pt.uv[2]);
        glm::vec3 axis(0);
        for (const Base& x : b) axis += x.n;
        axis = glm::length(axis) > 0 ? glm::normalize(axis) : glm::vec3(0, 0, 1);
        float spread = 0, r = 0, stretch = 0, bend = 0;
        for (const Base& x : b) {
            spread = std::max(spread, angleBetween(axis, x.n));
            r = std::max(r, glm::length(x.p - b[6].p));
        }
        for (int k = 0; k < 3; ++k) {
            const int j = (k + 1) % 3;
            const float len = glm::length(b[j].p - b[k].p);
            const glm::vec2 dt = (tcOf(pt.uv[j]) - tcOf(pt.uv[k])) * glm::vec2(float(f.width()), float(f.height()));
            if (len > 0) {
                stretch = std::max(stretch, glm::length(dt) / len);
                bend = std::max(bend, glm::length(b[j].n - b[k].n) / len);
            }
        }
        pt.centre = b[6].p + axis * (s * 0.5f * (hb.lo + hb.hi));
        pt.radius = 1.2f * r + s * std::max(std::fabs(hb.lo), std::fabs(hb.hi)) + 1e-6f;
        // Tilt of the displaced normal: the height's slope along the surface (texels per unit
        // along the patch's edges, a half more for a skewed map) and the base normal's turning
        // times the height.
        const float tilt = std::atan(s * (1.5f * hb.slope * stretch + std::fabs(hb.hi) * bend));
        pt.cone = spread + tilt + 0.05f;
        float texelsLong = 0;
        for (int k = 0; k < 3; ++k)
            texelsLong = std::max(texelsLong, glm::length((tcOf(pt.uv[(k + 1) % 3]) - tcOf(pt.uv[k])) * glm::vec2(float(f.width()), float(f.height()))));
        pt.fine = std::clamp(int(std::ceil(kFinePerTexel * texelsLong)), 1, kMaxFine);
        pt.bend = bend;
        pt.size = std::max({glm::length(b[1].p - b[0].p), glm::length(b[2].p - b[1].p), glm::length(b[0].p - b[2].p)});
        pt.slopePerUnit = hb.slope * stretch;
        pt.axis = axis;
        (void)texels;
    }
    for (EdgeRec& e : edges) {
        std::fill(e.err, e.err + kLevels, -1.0f);
        std::fill(e.errInner, e.errInner + kLevels, -1.0f);
        const Patch& pt = patches[e.sides[0].patch];
        const int k = e.sides[0].k;
        const Point a = pointAt(pt, edgeBary(pt, k, 0), edgeUv(pt, k, 0));
        const Point b = pointAt(pt, edgeBary(pt, k, 1), edgeUv(pt, k, 1));
        const HeightField::Bounds hb = f.bounds(glm::min(tcOf(a.uv), tcOf(b.uv)), glm::max(tcOf(a.uv), tcOf(b.uv)));
        e.centre = 0.5f * (a.pb + b.pb);
        e.radius = 0.6f * glm::length(b.pb - a.pb) + s * std::max(std::fabs(hb.lo), std::fabs(hb.hi)) + 1e-6f;
        const float texelsLong = glm::length((tcOf(b.uv) - tcOf(a.uv)) * glm::vec2(float(f.width()), float(f.height())));
        e.length = glm::length(b.pb - a.pb);
        e.fine = std::clamp(int(std::ceil(kFinePerTexel * texelsLong)), 1, 4 * kMaxFine);
    }
    // Corners: every side's point, welded.
    std::vector<Point> pts;
    for (CornerRec& c : corners) {
        pts.clear();
        for (const Side& sd : c.sides) {
            const Patch& pt = patches[sd.patch];
            glm::vec3 b(0);
            b[sd.k] = 1;
            pts.push_back(pointAt(pt, b, pt.uv[sd.k]));
        }
        weldPoints(pts, c.position, c.normals, c.tangents);
    }
    meshes.assign(src.parts.size(), Mesh{});
    patchOf.assign(src.parts.size(), {});
    for (std::size_t p = 0; p < src.parts.size(); ++p) meshes[p].closed = src.parts[p]->closed;
    stats.patches = patches.size();
}

// The sphere's or the cylinder side's point at barycentrics b: the chord's point pushed out onto
// the shape (so that a point of an edge depends on that edge's ends alone, as its other side
// sees it: the uv triangles at a pole, or across the seam, would each bend the edge their own
// way), its u the angle's, unwrapped next to the interpolated u (which a pole keeps).
Base DisplacedSurface::Impl::baseAt(const Patch& pt, glm::vec3 b, glm::vec2 uv) const {
    if (pt.eval == Eval::Flat) return baseFromUv(pt, b, uv);
    const glm::vec3 c = b.x * pt.p[0] + b.y * pt.p[1] + b.z * pt.p[2];
    const glm::vec2 lerpUv = b.x * pt.uv[0] + b.y * pt.uv[1] + b.z * pt.uv[2];
    const float radial = std::sqrt(c.x * c.x + c.y * c.y);
    float u = lerpUv.x;
    if (radial > 1e-7f) {
        u = std::atan2(c.y, c.x) / glm::two_pi<float>();
        u += std::round(lerpUv.x - u);
    }
    if (pt.eval == Eval::Sphere) {
        const float len = glm::length(c);
        const float v = len > 0 ? std::acos(std::clamp(c.z / len, -1.0f, 1.0f)) / glm::pi<float>() : lerpUv.y;
        return baseFromUv(pt, b, {u, v});
    }
    return baseFromUv(pt, b, {u, (c.z + 1) / 2});
}

Base DisplacedSurface::Impl::baseFromUv(const Patch& pt, glm::vec3 b, glm::vec2 uv) const {
    Base r;
    r.uv = uv;
    switch (pt.eval) {
    case Eval::Sphere: {
        const float phi = glm::two_pi<float>() * uv.x, theta = glm::pi<float>() * uv.y;
        const float st = std::sin(theta), ct = std::cos(theta), sp = std::sin(phi), cp = std::cos(phi);
        r.p = {st * cp, st * sp, ct};
        r.n = r.p;
        r.pu = glm::two_pi<float>() * glm::vec3(-st * sp, st * cp, 0);
        r.pv = glm::pi<float>() * glm::vec3(ct * cp, ct * sp, -st);
        r.nu = r.pu, r.nv = r.pv;
        return r;
    }
    case Eval::CylinderSide: {
        const float phi = glm::two_pi<float>() * uv.x;
        const float sp = std::sin(phi), cp = std::cos(phi);
        r.p = {cp, sp, 2 * uv.y - 1};
        r.n = {cp, sp, 0};
        r.pu = glm::two_pi<float>() * glm::vec3(-sp, cp, 0);
        r.pv = {0, 0, 2};
        r.nu = r.pu, r.nv = glm::vec3(0);
        return r;
    }
    case Eval::Flat: break;
    }
    r.p = b.x * pt.p[0] + b.y * pt.p[1] + b.z * pt.p[2];
    const glm::vec3 n = b.x * pt.n[0] + b.y * pt.n[1] + b.z * pt.n[2];
    r.n = glm::length(n) > 0 ? glm::normalize(n) : glm::vec3(0, 0, 1);
    r.pu = pt.pu, r.pv = pt.pv, r.nu = pt.nu, r.nv = pt.nv;
    return r;
}

Point DisplacedSurface::Impl::pointAt(const Patch& pt, glm::vec3 b, glm::vec2 uv) const {
    Point r = pointFrom(baseAt(pt, b, uv));
    if (pt.eval == Eval::Flat && !pt.uvOk) r.n = r.nb;  // no parametrisation: the base normal
    return r;
}

Point DisplacedSurface::Impl::pointFrom(const Base& base) const {
    const glm::vec2 uv = base.uv;
    const float s = src.scale;
    const HeightField::Sample h = field().sample(tcOf(uv));
    Point r;
    r.pb = base.p, r.nb = base.n, r.g = h.g, r.uv = uv;
    r.q = base.p + s * h.g * base.n;
    // The displaced surface's normal: cross(dP'/du, dP'/dv), P' = P + s g N, oriented as N.
    const glm::vec2 grad = h.grad * src.texScale;
    const glm::vec3 du = base.pu + s * (grad.x * base.n + h.g * base.nu);
    const glm::vec3 dv = base.pv + s * (grad.y * base.n + h.g * base.nv);
    const glm::vec3 c0 = glm::cross(base.pu, base.pv);
    const float l0 = glm::length(c0);
    const glm::vec3 c = glm::cross(du, dv);
    const float l = glm::length(c);
    if (!(l0 > 1e-6f * glm::length(base.pu) * glm::length(base.pv)) || !(l > 0)) {
        r.n = base.n;  // no parametrisation here (a pole, degenerate uv): the base normal
    } else {
        r.n = (glm::dot(c0, base.n) < 0 ? -c : c) / l;
    }
    r.t = tangentOf(r.n, du, dv);
    return r;
}

void DisplacedSurface::Impl::weldPoints(const std::vector<Point>& pts, glm::vec3& position,
                                        std::vector<glm::vec3>& normals, std::vector<glm::vec4>& tangents) const {
    // Sides whose base normals agree form a group (a smooth surface, both sides of a UV seam);
    // a hard edge has two, a cube's corner three.
    std::vector<int> group(pts.size(), -1);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        if (group[i] >= 0) continue;
        for (std::size_t j = i; j < pts.size(); ++j)
            if (group[j] < 0 && glm::dot(pts[i].nb, pts[j].nb) > 0.9995f) group[j] = int(i);
    }
    glm::vec3 p(0), m(0);
    float g = 0;
    int groups = 0;
    normals.assign(pts.size(), glm::vec3(0));
    tangents.resize(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
        p += pts[i].pb, g += pts[i].g;
        if (group[i] != int(i)) continue;
        // The group's mean base normal, and each side's normal: the mean of its group's.
        glm::vec3 nb(0), sum(0);
        for (std::size_t j = i; j < pts.size(); ++j)
            if (group[j] == int(i)) nb += pts[j].nb, sum += pts[j].n;
        m += glm::length(nb) > 0 ? glm::normalize(nb) : nb;
        ++groups;
        const glm::vec3 n = glm::length(sum) > 0 ? glm::normalize(sum) : pts[i].n;
        for (std::size_t j = i; j < pts.size(); ++j)
            if (group[j] == int(i)) {
                normals[j] = n;
                // Each side keeps its own tangent (a UV seam may mirror it), in the welded normal's plane.
                const glm::vec3 t(pts[j].t);
                const glm::vec3 tp = t - n * glm::dot(n, t);
                tangents[j] = glm::vec4(glm::length(tp) > 0 ? glm::normalize(tp) : t, pts[j].t.w);
            }
    }
    const float inv = 1.0f / float(pts.size());
    p *= inv, g *= inv, m /= float(groups);
    // Mitred: moved s g along each group's normal (exactly, for up to three orthogonal faces).
    const float mm = glm::dot(m, m);
    position = p + (mm > 1e-6f ? src.scale * g * m / std::max(mm, 0.25f) : glm::vec3(0));
}

// ---- Errors --------------------------------------------------------------------------------

// The largest object-space error of the patch cut `level` (count n), sampled. The cut's chord is
// compared with the exact surface at every point of a lattice of N = n k points a side (k so
// that N reaches the patch's `fine` count, about two points a texel): since N is a multiple of n,
// each of the lattice's triangles lies in one of the cut's, so the two piecewise-linear surfaces
// (the cut, and the lattice's interpolation of the exact surface) differ most at lattice points.
// The exact surface departs from the lattice's interpolation by at most what the height field
// can do inside one lattice triangle (its gradient's turn times half its size, or its range) and
// the base's own bending over that size; both are added. They are added triangle by triangle:
// within a lattice triangle the cut minus the lattice's interpolation is linear (both are), so it
// is at most its largest value at the triangle's three points, and the whole error there at most
// that plus the triangle's own between-points term. The largest of those sums over the lattice is
// the bound (adding the largest deviation anywhere to the largest between-points term anywhere, as
// before, counted peaks that lie in different places: 3.5 % more triangles on the bench sphere).
float DisplacedSurface::Impl::patchError(Patch& pt, int level) {
    if (pt.err[level] >= 0) return pt.err[level];
    const int n = kCounts[level];
    const int k = std::max(1, (pt.fine + n - 1) / n), N = n * k;
    const float s = src.scale;
    const HeightField& f = field();
    const glm::vec2 tex(float(f.width()), float(f.height()));
    const auto at = [](int m, int a, int b) { return std::size_t(b * (m + 1) - b * (b - 1) / 2 + a); };
    const auto bary = [](int m, int a, int b) {
        return glm::vec3(float(m - a - b) / float(m), float(a) / float(m), float(b) / float(m));
    };
    std::vector<glm::vec3>& q = scratchQ;
    std::vector<glm::vec2>& quv = scratchUv;
    q.resize(std::size_t((n + 1) * (n + 2) / 2));
    quv.resize(q.size());
    for (int b = 0; b <= n; ++b)
        for (int a = 0; a + b <= n; ++a) {
            const Point x = pointAt(pt, bary(n, a, b));
            q[at(n, a, b)] = x.q;
            quv[at(n, a, b)] = x.uv;
        }
    std::vector<glm::vec2>& tc = scratchTc;
    tc.resize(std::size_t((N + 1) * (N + 2) / 2));
    std::vector<float>& dev = scratchDev;
    dev.assign(tc.size(), 0.0f);  // at the cut's own points: 0
    const float invK = 1.0f / float(k);
    for (int B = 0; B <= N; ++B)
        for (int A = 0; A + B <= N; ++A) {
            const int a0 = A / k, b0 = B / k, fa = A % k, fb = B % k;
            if (fa == 0 && fb == 0) {  // a point of the cut
                tc[at(N, A, B)] = tcOf(quv[at(n, a0, b0)]);
                continue;
            }
            // The cut's point here and its texture coordinates, interpolated in the cut's triangle.
            std::size_t i0, i1, i2;
            float w1, w2;
            if (fa + fb <= k) i0 = at(n, a0, b0), i1 = at(n, a0 + 1, b0), i2 = at(n, a0, b0 + 1), w1 = float(fa) * invK, w2 = float(fb) * invK;
            else i0 = at(n, a0 + 1, b0 + 1), i1 = at(n, a0, b0 + 1), i2 = at(n, a0 + 1, b0), w1 = float(k - fa) * invK, w2 = float(k - fb) * invK;
            const glm::vec3 chord = q[i0] + w1 * (q[i1] - q[i0]) + w2 * (q[i2] - q[i0]);
            const glm::vec2 uv = quv[i0] + w1 * (quv[i1] - quv[i0]) + w2 * (quv[i2] - quv[i0]);
            // The exact surface at those coordinates (what a texel of the map lands on), so that
            // a texture coordinate's drift across the cut's triangle counts as the shift it is.
            const glm::vec3 exact = pointFrom(baseFromUv(pt, bary(N, A, B), uv)).q;
            tc[at(N, A, B)] = tcOf(uv);
            dev[at(N, A, B)] = glm::length(exact - chord);
        }
    // Inside the lattice's triangles.
    const float size = pt.size / float(N);  // a lattice triangle's longest side, object units
    const float bending = 0.25f * pt.bend * size * size * (1 + s * (1 + size * pt.slopePerUnit * 4));
    float worst = 0;
    const auto lattice = [&](std::size_t i0, std::size_t i1, std::size_t i2) {
        const glm::vec2 t0 = tc[i0], t1 = tc[i1], t2 = tc[i2];
        float here = 0;
        const glm::vec2 lo = glm::min(t0, glm::min(t1, t2)), hi = glm::max(t0, glm::max(t1, t2));
        const float h = std::max({glm::length((t1 - t0) * tex), glm::length((t2 - t1) * tex), glm::length((t0 - t2) * tex)});
        const glm::vec2 span = (hi - lo) * tex;
        if (span.x < 1 && span.y < 1 && std::fabs(lo.x) < 1e6f && std::fabs(lo.y) < 1e6f) {
            // Under a texel: its box lies in the 2 x 2 cells from its lower corner's (the common case).
            const HeightField::Kinks& k = f.kinksNear(int(std::floor(lo.x * tex.x - 0.5f)), int(std::floor(lo.y * tex.y - 0.5f)));
            here = s * ((k.kinkX + k.kinkY) * h * 0.25f + k.twist * h * h * 0.25f);
        } else {
            const HeightField::Bounds hb = f.bounds(lo, hi);
            here = s * std::min({hb.hi - hb.lo, hb.turn * h * 0.5f, (hb.kinkX + hb.kinkY) * h * 0.25f + hb.twist * h * h * 0.25f});
        }
        worst = std::max(worst, kRing * std::max({dev[i0], dev[i1], dev[i2]}) + here);
    };
    for (int b = 0; b < N; ++b)
        for (int a = 0; a + b < N; ++a) {
            lattice(at(N, a, b), at(N, a + 1, b), at(N, a, b + 1));
            if (a + b + 2 <= N) lattice(at(N, a + 1, b), at(N, a + 1, b + 1), at(N, a, b + 1));
        }
    // The deviation counted 1.4 times: the ring's triangles (zipped to the edges' points) reach
    // from a corner or an edge point to the inner row, longer than the grid's (measured on the
    // bench sphere: up to 15 % over the grid's error without it).
    pt.err[level] = worst + bending;
    return pt.err[level];
}

// The same along an edge: its chord at count n against the exact curve at M = n k points (about
// two a texel), plus what the curve can do between those.
float DisplacedSurface::Impl::edgeError(EdgeRec& e, int level, bool inner) {
    if (e.err[level] >= 0) return inner ? e.errInner[level] : e.err[level];
    const int n = kCounts[level];
    const int k = std::max(1, (e.fine + n - 1) / n), M = n * k;
    const float s = src.scale;
    const HeightField& f = field();
    const glm::vec2 tex(float(f.width()), float(f.height()));
    const Patch& pt = patches[e.sides[0].patch];
    const int side = e.sides[0].k;
    float worst = 0, worstInner = 0, prevDev = 0;  // prevDev: the deviation at the last sample
    const auto pointOf = [&](int j) {
        const float t = float(j) / float(M);
        return pointAt(pt, edgeBary(pt, side, t), edgeUv(pt, side, t));
    };
    Point c0 = pointOf(0), prev = c0;
    for (int seg = 0; seg < n; ++seg) {
        const Point c1 = pointOf((seg + 1) * k);
        for (int j = 1; j <= k; ++j) {
            const Point x = j == k ? c1 : pointOf(seg * k + j);
            float d = 0;
            if (j < k) {
                const float w = float(j) / float(k);
                const glm::vec2 uv = c0.uv + (c1.uv - c0.uv) * w;
                const glm::vec3 exact = pointFrom(baseFromUv(pt, edgeBary(pt, side, float(seg * k + j) / float(M)), uv)).q;
                d = glm::length(exact - (c0.q + (c1.q - c0.q) * w));
            }
            const glm::vec2 ta = tcOf(prev.uv), tb = tcOf(x.uv);
            const HeightField::Bounds hb = f.bounds(glm::min(ta, tb), glm::max(ta, tb));
            const float h = glm::length((tb - ta) * tex);
            const float here = s * std::min({hb.hi - hb.lo, hb.turn * h * 0.25f, (hb.kinkX + hb.kinkY) * h * 0.25f + hb.twist * h * h * 0.125f});
            // Sample by sample, as the patch's lattice triangles.
            worst = std::max(worst, kEdge * std::max(prevDev, d) + here);
            worstInner = std::max(worstInner, kEdgeInner * std::max(prevDev, d) + here);
            prevDev = d;
            prev = x;
        }
        c0 = c1;
    }
    const float size = e.length / float(M);
    const float bending = 0.25f * pt.bend * size * size * (1 + s * (1 + size * pt.slopePerUnit * 4));
    // Twice the chord's deviation (the ring's triangles join these chords to the patch's inner
    // points: see chooseLevels), once what lies between the samples.
    e.err[level] = worst + bending;
    e.errInner[level] = worstInner + bending;
    return inner ? e.errInner[level] : e.err[level];
}

// ---- Levels for a view ---------------------------------------------------------------------

bool DisplacedSurface::Impl::chooseLevels(const DisplaceView& view, float tolerance, std::vector<std::int8_t>& pl,
                                          std::vector<std::int8_t>& el, std::vector<std::int8_t>& own,
                                          std::size_t& triangles) {
    const glm::mat4 clip = clipFromWorld(view.camera, view.width, view.height);
    const Frustum frustum(clip);
    const glm::mat4 viewM = viewFromWorld(view.camera);
    const glm::mat3 linear(view.worldFromObject);
    const float sigma = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    const float tanY = std::tan(glm::radians(view.camera.fovYDeg) * 0.5f);
    const float tanX = tanY * float(view.width) / float(std::max(1, view.height));
    const float focal = 0.5f * float(view.height) / tanY;
    const float near = std::max(view.camera.near, 1e-6f);
    const glm::vec3 eyeObj = glm::vec3(glm::inverse(view.worldFromObject) * glm::vec4(view.camera.position, 1));
    const bool flip = glm::determinant(linear) < 0;
    // Pixels per object unit of error at a bounding sphere's nearest point.
    const auto pixelsPerUnit = [&](glm::vec3 centreObj, float radiusObj) {
        const glm::vec3 v = glm::vec3(viewM * view.worldFromObject * glm::vec4(centreObj, 1));
        const float depth = -v.z;
        const float z = std::max(near, depth - radiusObj * sigma);
        const float tx = std::min(std::fabs(v.x) / std::max(depth, near), tanX);
        const float ty = std::min(std::fabs(v.y) / std::max(depth, near), tanY);
        return sigma * focal * std::sqrt(1 + tx * tx + ty * ty) / z;
    };
    // No finer than pieces of max(2 tolerance, 1) pixels: where the surface is torn (a sphere's
    // pole where g varies with u, a hard edge's mitre) its error never falls, and pieces under a
    // pixel would only multiply triangles there. radiusPx: the element's bounding radius on screen.
    const auto capCount = [&](float radiusPx) {
        return int(std::min(1e6f, std::ceil(2 * radiusPx / std::max(2 * tolerance, 1.0f))));
    };
    // The coarsest count whose error on screen is under the tolerance, but not coarser than the
    // last cut's count unless a coarser one is under kKeep times the tolerance: counts change
    // only when the view has moved the error well across a step (a fly-through does not cut
    // again at every frame, nor flicker between two counts), and the bound always holds.
    // The search is linear: the errors are not monotone in the count (a count that lines its
    // points up with the bumps can beat the next), and stepping two levels at a time, then back
    // one, cut 60.7 k triangles on the bench sphere against the linear search's 53.8 k.
    const auto pick = [&](auto errorPx, int cap, float tol, int last) {
        int level = 0;
        while (level + 1 < kLevels && kCounts[level] < cap && errorPx(level) > tol) ++level;
        if (last > level) {
            int keep = level;
            while (keep < last && kCounts[keep] < cap && errorPx(keep) > kKeep * tol) ++keep;
            level = keep;
        }
        return level;
    };
    pl.assign(patches.size(), -1);
    el.assign(edges.size(), -1);
    triangles = 0;
    for (std::size_t i = 0; i < patches.size(); ++i) {
        Patch& pt = patches[i];
        if (opt.cull) {
            const glm::vec3 cw = glm::vec3(view.worldFromObject * glm::vec4(pt.centre, 1));
            if (frustum.outside(cw, pt.radius * sigma)) continue;
            if (src.cullBackFaces && pt.cone < glm::half_pi<float>()) {
                const glm::vec3 e = eyeObj - pt.centre;
                const float d = glm::length(e);
                if (d > pt.radius) {
                    const float beta = angleBetween(flip ? -pt.axis : pt.axis, e) - pt.cone;
                    if (beta > 0 && d * std::cos(beta) + pt.radius < 0) continue;
                }
            }
        }
        const float ppu = pixelsPerUnit(pt.centre, pt.radius);
        const int cap = capCount(pt.radius * ppu);
        pl[i] = std::int8_t(pick([&](int l) { return patchError(pt, l) * ppu; }, cap, tolerance,
                                 i < patchOwn.size() ? patchOwn[i] : -1));
    }
    own.assign(pl.begin(), pl.end());
    for (std::size_t i = 0; i < patches.size(); ++i) {
        if (pl[i] < 0) continue;
        const Patch& pt = patches[i];
        int inner = pl[i];
        for (int k = 0; k < 3; ++k) {
            EdgeRec& e = edges[pt.edge[k]];
            std::int8_t& l = el[pt.edge[k]];
            if (l < 0) {
                const float ppu = pixelsPerUnit(e.centre, e.radius);
                // Stricter than the patches (edgeError counts its chords' deviation twice): the
                // ring's triangles join an edge's points to the patch's inner points, so chords as
                // long as the edge's segments run just inside it.
                // The factor on the chord's deviation stands for the ring's triangles that join the
                // edge's points to the inner points. Under count 5 the inner side shrinks to a
                // point or a small triangle (count 3: the centroid) and those triangles are long
                // spokes: 2.5 (measured: at 1.6 everywhere, 6 of 2 705 patches of the bench sphere,
                // all at count 3, passed 0.5 px by up to 27 %). From 5 on, where every patch beside
                // the edge is cut that fine for its own error, 2 (measured on the bench sphere at
                // 0.5-8 px: the largest error on screen stays as with 2.5, 0.48 px at 0.5 px; at
                // 1.6 from count 4 on it passed 1 px by 2 %, and the test sphere's 0.25 px by 14 %).
                bool fine = true;
                for (const Side& sd : e.sides) fine = fine && (own[sd.patch] < 0 || kCounts[own[sd.patch]] >= kEdgeInnerFrom);
                l = std::int8_t(pick([&](int lv) { return edgeError(e, lv, fine) * ppu; }, capCount(e.radius * ppu),
                                     tolerance, pt.edge[k] < edgeLevel.size() ? edgeLevel[pt.edge[k]] : -1));
            }
            inner = std::max(inner, int(l));
        }
        pl[i] = std::int8_t(inner);  // the grid is at least as fine as its edges
        const std::size_t n = std::size_t(kCounts[inner]);
        triangles += n * n;
    }
    return true;
}

// ---- Cutting -------------------------------------------------------------------------------

void DisplacedSurface::Impl::cutEdge(EdgeRec& e, int count) {
    if (e.cutCount == count) return;
    e.cutCount = count;
    const std::size_t sides = e.sides.size();
    e.positions.assign(std::size_t(std::max(0, count - 1)), glm::vec3(0));
    e.normals.assign(e.positions.size() * sides, glm::vec3(0));
    e.tangents.assign(e.positions.size() * sides, glm::vec4(0));
    std::vector<glm::vec4> tangents;
    std::vector<Point> pts(sides);
    std::vector<glm::vec3> normals;
    for (int j = 1; j < count; ++j) {
        const float t = float(j) / float(count);
        for (std::size_t s = 0; s < sides; ++s) {
            const Patch& pt = patches[e.sides[s].patch];
            const int k = e.sides[s].k;
            pts[s] = pointAt(pt, edgeBary(pt, k, t), edgeUv(pt, k, t));
        }
        weldPoints(pts, e.positions[std::size_t(j - 1)], normals, tangents);
        std::copy(normals.begin(), normals.end(), e.normals.begin() + std::ptrdiff_t(std::size_t(j - 1) * sides));
        std::copy(tangents.begin(), tangents.end(), e.tangents.begin() + std::ptrdiff_t(std::size_t(j - 1) * sides));
    }
}

void DisplacedSurface::Impl::cut() {
    for (Mesh& m : meshes) {
        const bool closed = m.closed;
        m = Mesh{};
        m.closed = closed;
    }
    for (auto& p : patchOf) p.clear();
    std::vector<std::unordered_map<PosKey, std::uint32_t, FloatKeyHash>> shared(meshes.size());
    std::vector<std::uint32_t> inner, outer;
    stats.triangles = 0;
    stats.patchesVisible = 0;
    for (std::size_t pi = 0; pi < patches.size(); ++pi) {
        if (patchLevel[pi] < 0) continue;
        ++stats.patchesVisible;
        const Patch& pt = patches[pi];
        Mesh& m = meshes[pt.part];
        const Mesh& baseMesh = *src.parts[pt.part];
        const bool colors = !baseMesh.colors.empty();
        glm::vec3 cornerColor[3] = {glm::vec3(1), glm::vec3(1), glm::vec3(1)};
        if (colors)
            for (int k = 0; k < 3; ++k) cornerColor[k] = baseMesh.colors[baseMesh.indices[3 * std::size_t(pt.tri) + std::size_t(k)]];
        const auto add = [&](glm::vec3 q, glm::vec3 n, glm::vec4 t, glm::vec2 uv, glm::vec3 b, bool boundary) {
            if (boundary) {
                PosKey key{{q.x, q.y, q.z, n.x, n.y, n.z, uv.x, uv.y}};
                const auto [it, fresh] = shared[pt.part].emplace(key, std::uint32_t(m.positions.size()));
                if (!fresh) return it->second;
            }
            m.positions.push_back(q);
            m.normals.push_back(n);
            m.tangents.push_back(t);
            m.uvs.push_back(uv);
            if (colors) m.colors.push_back(b.x * cornerColor[0] + b.y * cornerColor[1] + b.z * cornerColor[2]);
            return std::uint32_t(m.positions.size() - 1);
        };
        const auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            m.indices.insert(m.indices.end(), {a, b, c});
            patchOf[pt.part].push_back(std::uint32_t(pi));
            ++stats.triangles;
        };
        const int n = kCounts[patchLevel[pi]];
        // Corners.
        std::uint32_t cornerIdx[3];
        for (int k = 0; k < 3; ++k) {
            glm::vec3 b(0);
            b[k] = 1;
            if (opt.weld) {
                const CornerRec& c = corners[pt.corner[k]];
                const glm::vec2 uv = pt.eval == Eval::Flat ? pt.uv[k] : baseAt(pt, b, pt.uv[k]).uv;
                cornerIdx[k] = add(c.position, c.normals[pt.cornerSide[k]], c.tangents[pt.cornerSide[k]], uv, b, true);
            } else {
                const Point x = pointAt(pt, b, pt.uv[k]);
                cornerIdx[k] = add(x.q, x.n, x.t, x.uv, b, true);
            }
        }
        if (n == 1) {
            tri(cornerIdx[0], cornerIdx[1], cornerIdx[2]);
            continue;
        }
        // Interior points: (a, b) = counts of corners 1 and 2, all three at least 1.
        const auto at = [n](int a, int b) { return std::size_t(b * (n + 1) + a); };
        inner.assign(std::size_t((n + 1) * (n + 1)), 0);
        std::uint32_t centroid = 0;
        if (n == 2) {
            const glm::vec3 w(1 / 3.0f);
            const Point x = pointAt(pt, w);
            centroid = add(x.q, x.n, x.t, x.uv, w, false);
        } else {
            for (int b = 1; b < n; ++b)
                for (int a = 1; a + b < n; ++a) {
                    const glm::vec3 w(float(n - a - b) / float(n), float(a) / float(n), float(b) / float(n));
                    const Point x = pointAt(pt, w);
                    inner[at(a, b)] = add(x.q, x.n, x.t, x.uv, w, false);
                }
        }
        // The ring: each side's outer points zipped to the inner triangle's side.
        for (int k = 0; k < 3; ++k) {
            EdgeRec& e = edges[pt.edge[k]];
            const int L = opt.stitch ? kCounts[edgeLevel[pt.edge[k]]] : n;
            if (opt.weld) cutEdge(e, L);
            outer.clear();
            outer.push_back(cornerIdx[k]);
            for (int i = 1; i < L; ++i) {
                const int j = pt.reversed[k] ? L - i : i;  // canonical index
                const float t = float(j) / float(L);
                const glm::vec3 w = edgeBary(pt, k, t);
                const glm::vec2 uv = pt.eval == Eval::Flat ? edgeUv(pt, k, t) : baseAt(pt, w, edgeUv(pt, k, t)).uv;
                if (opt.weld) {
                    const std::size_t sides = e.sides.size();
                    outer.push_back(add(e.positions[std::size_t(j - 1)], e.normals[std::size_t(j - 1) * sides + pt.edgeSide[k]],
                                        e.tangents[std::size_t(j - 1) * sides + pt.edgeSide[k]], uv, w, true));
                } else {
                    const Point x = pointAt(pt, w, uv);
                    outer.push_back(add(x.q, x.n, x.t, x.uv, w, true));
                }
            }
            outer.push_back(cornerIdx[(k + 1) % 3]);
            // The inner side k, from inner corner k to inner corner k + 1.
            const int m = n >= 3 ? n - 3 : 0;
            const auto innerPoint = [&](int t) -> std::uint32_t {
                if (n == 2) return centroid;
                switch (k) {
                case 0: return inner[at(1 + t, 1)];
                case 1: return inner[at(n - 2 - t, 1 + t)];
                default: return inner[at(1, n - 2 - t)];
                }
            };
            int i = 0, j = 0;
            while (i < L || j < m) {
                const float po = (float(i) + 0.5f) / float(L);
                const float pin = (float(j) + 1.5f) / float(n - 1);
                if (j == m || (i < L && po <= pin)) {
                    tri(outer[std::size_t(i)], outer[std::size_t(i + 1)], innerPoint(j));
                    ++i;
                } else {
                    tri(outer[std::size_t(i)], innerPoint(j + 1), innerPoint(j));
                    ++j;
                }
            }
        }
        // The inner triangle's grid.
        for (int b = 1; b < n; ++b)
            for (int a = 1; a + b < n; ++a) {
                if (a + b + 1 <= n - 1) tri(inner[at(a, b)], inner[at(a + 1, b)], inner[at(a, b + 1)]);
                if (a + b + 2 <= n - 1) tri(inner[at(a + 1, b)], inner[at(a + 1, b + 1)], inner[at(a, b + 1)]);
            }
    }
    // Clusters (as a model's parts have): the draw culls the cut a cluster at a time (the bumps
    // facing away, the parts of a patch off screen) and shares it among threads in pieces.
    for (Mesh& m : meshes) buildClusters(m);
}

// ---- The class -----------------------------------------------------------------------------

DisplacedSurface::DisplacedSurface(DisplaceSource source, DisplaceOptions options) : impl_(std::make_unique<Impl>()) {
    impl_->src = std::move(source);
    impl_->opt = options;
    if (!impl_->src.field) impl_->src.field = std::make_shared<HeightField>(1, 1, std::vector<float>{0.0f});
    impl_->build();
}
DisplacedSurface::~DisplacedSurface() = default;

const DisplaceStats& DisplacedSurface::update(const DisplaceView& view) {
    Impl& s = *impl_;
    s.stats.rebuilt = false;
    s.stats.levelsChanged = false;
    if (s.built && sameView(view, s.lastView)) return s.stats;
    float tolerance = std::max(view.tolerancePx, 1e-4f);
    std::vector<std::int8_t> pl, el, own;
    std::size_t triangles = 0;
    for (int attempt = 0; attempt < 24; ++attempt) {
        s.chooseLevels(view, tolerance, pl, el, own, triangles);
        if (triangles <= std::size_t(std::max(1, s.opt.maxTriangles))) break;
        tolerance *= 2;
    }
    s.lastView = view;
    s.stats.tolerancePx = tolerance;
    s.patchOwn.swap(own);
    if (s.built && pl == s.patchLevel && el == s.edgeLevel) return s.stats;
    s.stats.levelsChanged = s.built;
    s.patchLevel.swap(pl);
    s.edgeLevel.swap(el);
    s.cut();
    s.built = true;
    s.stats.rebuilt = true;
    return s.stats;
}

const DisplaceStats& DisplacedSurface::stats() const { return impl_->stats; }
const std::vector<Mesh>& DisplacedSurface::meshes() const { return impl_->meshes; }
const std::vector<std::uint32_t>& DisplacedSurface::patchOf(std::size_t part) const { return impl_->patchOf[part]; }
std::size_t DisplacedSurface::patchCount() const { return impl_->patches.size(); }

DisplacedPoint DisplacedSurface::evaluateAt(std::uint32_t patch, float b1, float b2) const {
    const Impl& s = *impl_;
    const Patch& pt = s.patches[patch];
    const Point x = s.pointAt(pt, glm::vec3(1 - b1 - b2, b1, b2));
    return {x.q, x.nb, x.n, x.uv};
}

DisplacedPoint DisplacedSurface::evaluate(std::uint32_t patch, glm::vec2 uv) const {
    const Impl& s = *impl_;
    const Patch& pt = s.patches[patch];
    glm::vec3 b(1 / 3.0f);
    if (pt.uvOk) {
        const glm::vec2 w = pt.baryFromUv * (uv - pt.uv[0]);
        b = glm::vec3(1 - w.x - w.y, w.x, w.y);
    }
    Point x = s.pointFrom(s.baseFromUv(pt, b, uv));
    if (pt.eval == Eval::Flat && !pt.uvOk) x.n = x.nb;
    return {x.q, x.nb, x.n, x.uv};
}

// ---- Objects of a scene --------------------------------------------------------------------

std::shared_ptr<const HeightField> HeightFieldLibrary::get(const std::string& image, const std::string& sceneDir,
                                                           std::string* error) {
    const std::string path = TextureLibrary::resolve(image, sceneDir);
    if (path.empty()) {
        if (error) *error = image + ": no such file";
        return nullptr;
    }
    const auto it = fields_.find(path);
    if (it != fields_.end()) return it->second;
    Result<HeightImage> img = loadHeightImage(path);
    if (!img) {
        if (error) *error = img.error();
        return nullptr;
    }
    auto field = std::make_shared<const HeightField>(img->width, img->height, std::move(img->g));
    fields_.emplace(path, field);
    return field;
}

Mesh displacementBase(Shape shape) {
    switch (shape) {
    // A patch takes its worst sub-triangle's count, so smaller patches adapt better: on the bench
    // sphere (docs/displacement.md) 64 around instead of 32 cut 62 k triangles instead of 118 k at
    // 0.5 px (128: 55 k, but 9.7 k at any tolerance, one a patch).
    case Shape::Sphere: return buildMesh(shape, 64);
    case Shape::Cylinder: return buildMesh(shape, 64, 8);
    case Shape::Cube: return buildMesh(shape, 8);
    case Shape::Plane: return buildMesh(shape, 16);
    case Shape::Mesh: break;
    }
    return {};
}

DisplacedSurface* DisplaceCache::update(const Scene& scene, std::size_t i, const View& view, float tolerancePx,
                                        int maxTriangles, std::string* message) {
    const Object& o = scene.objects[i];
    if (!hasHeightSurface(o) || (o.shape == Shape::Mesh && !o.model)) return nullptr;
    Entry& e = entries_[i];
    const bool cull = o.shape == Shape::Mesh ? !drawsTwoSided(o) : isClosed(o.shape);
    const bool same = e.surface && e.image == o.heightMap.image && e.scale == o.heightMap.scale &&
                      e.texScale == o.texture.scale && e.texOffset == o.texture.offset && e.shape == o.shape &&
                      e.model == o.model.get() && e.cull == cull && e.maxTriangles == maxTriangles &&
                      e.options.weld == options.weld && e.options.stitch == options.stitch && e.options.cull == options.cull;
    if (!same) {
        std::string why;
        std::shared_ptr<const HeightField> field = fields_.get(o.heightMap.image, scene.sourceDir, &why);
        if (!field) {
            if (message) *message = "objects[" + std::to_string(i) + "].height_map.image: " + why;
            entries_.erase(i);
            return nullptr;
        }
        e.image = o.heightMap.image, e.scale = o.heightMap.scale;
        e.texScale = o.texture.scale, e.texOffset = o.texture.offset;
        e.shape = o.shape, e.model = o.model.get(), e.cull = cull, e.maxTriangles = maxTriangles;
        e.options = options;
        DisplaceSource src;
        src.shape = o.shape;
        if (o.shape == Shape::Mesh) {
            for (const ModelPart& part : o.model->levels[0].parts) src.parts.push_back(&part.mesh);
        } else {
            e.base = displacementBase(o.shape);
            src.parts = {&e.base};
        }
        src.field = std::move(field);
        src.scale = o.heightMap.scale;
        src.texScale = o.texture.scale, src.texOffset = o.texture.offset;
        src.cullBackFaces = cull;
        DisplaceOptions opt = options;
        opt.maxTriangles = maxTriangles;
        e.surface = std::make_unique<DisplacedSurface>(std::move(src), opt);
    }
    e.used = true;
    DisplaceView dv;
    dv.camera = view.camera;
    dv.width = view.width, dv.height = view.height;
    dv.worldFromObject = worldFromObject(o);
    dv.tolerancePx = tolerancePx;
    e.surface->update(dv);
    return e.surface.get();
}

void DisplaceCache::trim(std::size_t count) {
    for (auto it = entries_.begin(); it != entries_.end();) {
        if (it->first >= count || !it->second.used) it = entries_.erase(it);
        else it->second.used = false, ++it;
    }
}

// ---- The public face (texview/displaced.h) --------------------------------------------------

struct DisplacedMeshes::Impl {
    DisplaceCache cache;
};
DisplacedMeshes::DisplacedMeshes() : impl_(std::make_unique<Impl>()) {}
DisplacedMeshes::~DisplacedMeshes() = default;

const std::vector<Mesh>* DisplacedMeshes::update(const Scene& scene, std::size_t object, const View& view, bool* rebuilt,
                                                 std::string* message) {
    if (rebuilt) *rebuilt = false;
    if (object >= scene.objects.size() || !drawsDisplaced(scene.objects[object])) return nullptr;
    // As the renderer calls it (renderer.cpp, prepareObjects).
    DisplacedSurface* s = impl_->cache.update(scene, object, view, scene.render.lodTolerancePx,
                                              int(autoTriangleBudget(view)), message);
    if (!s) return nullptr;
    if (rebuilt) *rebuilt = s->stats().rebuilt;
    return &s->meshes();
}

void DisplacedMeshes::trim(std::size_t count) { impl_->cache.trim(count); }

}  // namespace texview
