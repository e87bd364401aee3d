// The cube shadow map (SPEC §9; docs/scene-format.md "Shadows" is the method's text).
#include "shadow.h"

#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/shadow_fit.h>

#include "parallel.h"

#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace texview {

const glm::vec3 kCubeAxis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
const glm::vec3 kCubeS[6] = {{0, 0, -1}, {0, 0, 1}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
const glm::vec3 kCubeT[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The 16 taps of the Poisson filter in the unit disc (docs/scene-format.md lists them too).
constexpr float kPoisson[16][2] = {
    {-0.4837f, -0.6527f}, {0.7041f, 0.6416f},  {-0.6455f, 0.6842f}, {0.6423f, -0.7228f},
    {0.0476f, 0.0224f},   {-0.8964f, -0.0302f}, {0.8581f, -0.0762f}, {0.0371f, 0.8788f},
    {0.0995f, -0.6562f},  {-0.4281f, 0.2299f},  {0.2535f, 0.4319f},  {0.4132f, -0.2463f},
    {-0.2674f, -0.3154f}, {-0.1668f, -0.9463f}, {-0.1398f, 0.5079f}, {0.6360f, 0.2455f}};

// |q| of each Poisson tap: a blocker's distance from the lookup point is |q| times the radius.
constexpr float kPoissonLength[16] = {
    0.81239f, 0.95258f, 0.94064f, 0.96695f, 0.05261f, 0.89691f, 0.86148f, 0.87958f,
    0.66370f, 0.48593f, 0.50080f, 0.48104f, 0.41350f, 0.96089f, 0.52679f, 0.68174f};

int texelIndex(float sc, float ma, int r) {
    const float s = (sc / ma + 1) * 0.5f;
    return std::clamp(int(std::floor(s * float(r))), 0, r - 1);
}

// One tap: the direction rebuilt from the lookup face's (sc, tc) moved by (du, dv) texels, looked
// up nearest-texel on whatever face it lands on; shadowed when the caster there is nearer than
// the receiver's lookup point Ps along that face's axis, less the bias.
struct TapContext {
    const ShadowCube* cube;
    CubeCoord at;       // the lookup point's face and coordinates
    glm::vec3 ps;       // the lookup point relative to the light
    float step;         // 2 |ma| / R: one texel in sc, tc
    float biasTexels;   // bias + slopeBias * min(tan, 10)
    // The stored depth of the tap and the reference it is compared with.
    void tap(float du, float dv, float& stored, float& reference) const {
        const int r = cube->resolution;
        const float sc = at.sc + du * step, tc = at.tc + dv * step;
        // Inside the lookup face (most taps): the face and coordinates the rebuilt direction would
        // give, without rebuilding it (its components are exactly ma, sc and tc).
        if (std::fabs(sc) < at.ma && std::fabs(tc) < at.ma) {
            stored = cube->texel(at.face, texelIndex(sc, at.ma, r), texelIndex(tc, at.ma, r));
            reference = at.ma - 2 * at.ma / float(r) * biasTexels;
            return;
        }
        const glm::vec3 d = at.ma * kCubeAxis[at.face] + sc * kCubeS[at.face] + tc * kCubeT[at.face];
        const CubeCoord c = cubeCoord(d);
        stored = cube->texel(c.face, texelIndex(c.sc, c.ma, r), texelIndex(c.tc, c.ma, r));
        const float z = c.face == at.face ? at.ma : glm::dot(ps, kCubeAxis[c.face]);
        reference = z - 2 * z / float(r) * biasTexels;
    }
    bool lit(float du, float dv) const {
        float stored, reference;
        tap(du, dv, stored, reference);
        return !(stored < reference);
    }
};

// The per-pixel rotation of the Poisson taps: a hash of the lookup texel, so that it stays put
// on the surface while the camera moves.
float poissonAngle(const CubeCoord& c, int r) {
    const std::uint32_t i = std::uint32_t(texelIndex(c.sc, c.ma, r)), j = std::uint32_t(texelIndex(c.tc, c.ma, r));
    const std::uint32_t h = (i * 73856093u) ^ (j * 19349663u) ^ (std::uint32_t(c.face) * 83492791u);
    return float(h & 1023u) * (6.28318531f / 1024.0f);
}

}  // namespace

CubeCoord cubeCoord(glm::vec3 d) {
    const float ax = std::fabs(d.x), ay = std::fabs(d.y), az = std::fabs(d.z);
    int f;
    if (ax >= ay && ax >= az) f = d.x >= 0 ? 0 : 1;
    else if (ay >= az) f = d.y >= 0 ? 2 : 3;
    else f = d.z >= 0 ? 4 : 5;
    return {f, glm::dot(d, kCubeS[f]), glm::dot(d, kCubeT[f]), glm::dot(d, kCubeAxis[f])};
}

float ShadowCube::lookup(glm::vec3 d) const {
    const CubeCoord c = cubeCoord(d);
    if (!(c.ma > 0)) return kInf;
    return texel(c.face, texelIndex(c.sc, c.ma, resolution), texelIndex(c.tc, c.ma, resolution));
}

float ShadowLookup::visibility(glm::vec3 p, glm::vec3 n) const {
    if (!cube || cube->resolution == 0) return 1;
    const glm::vec3 d = p - cube->light;
    const float zp = std::max({std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
    if (!(zp > 0)) return 1;
    const float r = float(cube->resolution);
    const glm::vec3 l = -d / glm::length(d);
    const float cosT = std::max(glm::dot(n, l), 1e-4f);
    const float tanT = std::min(std::sqrt(std::max(0.0f, 1 - cosT * cosT)) / cosT, 10.0f);
    TapContext tc;
    tc.cube = cube;
    tc.ps = d + n * (settings.normalOffset * 2 * zp / r);
    tc.at = cubeCoord(tc.ps);
    if (!(tc.at.ma > 0)) return 1;
    tc.step = 2 * tc.at.ma / r;
    tc.biasTexels = settings.bias + settings.slopeBias * tanT;
    const bool poisson = settings.filter == ShadowFilter::Poisson;
    const float angle = poisson ? poissonAngle(tc.at, cube->resolution) : 0;
    const float ca = std::cos(angle), sa = std::sin(angle);
    // Rotated Poisson taps scaled to `radius` texels: the lit share.
    const auto poissonLit = [&](float radius) {
        int lit = 0;
        for (const auto& q : kPoisson) lit += tc.lit((ca * q[0] - sa * q[1]) * radius, (sa * q[0] + ca * q[1]) * radius);
        return float(lit) / 16.0f;
    };

    if (radius <= 0) {
        if (poisson) return poissonLit(0.5f * float(settings.kernel));
        const int h = (settings.kernel - 1) / 2;
        int lit = 0;
        for (int dv = -h; dv <= h; ++dv)
            for (int du = -h; du <= h; ++du) lit += tc.lit(float(du), float(dv));
        return float(lit) / float(settings.kernel * settings.kernel);
    }

    // PCSS (docs/scene-format.md "PCSS"). A blocker at depth z can hide part of the disc from
    // the receiver only within reach(z) = k (zr - z) / z texels of the lookup point (the cone
    // from the receiver to the disc, cut at z). The search starts over hs: blockers as near the
    // light as a quarter of the receiver's distance.
    const float zr = tc.at.ma;
    const float k = 0.5f * r * radius / zr;
    // With the pyramid, no further than the nearest caster of the whole map reaches.
    const ShadowPyramid& pyr = cube->pyramid;
    const float zn = pyr.levels > 0 && std::isfinite(pyr.least) ? pyr.least : 0.0f;
    float hs = std::clamp(zn > 0 ? std::min(1.5f * r * radius / zr, k * (zr - zn) / zn) : 1.5f * r * radius / zr, 1.0f, r / 8);
    // 1. Where the search stays inside the lookup face, the map's min/max pyramid over the texels
    // it can reach: no blocker there, lit; nothing but blockers, umbra; else the search shrinks
    // to the reach of the nearest blocker there, twice.
    const float reachTexels = 3 * hs / 3;  // the search's outermost tap, as the taps compute it
    if (pyr.levels > 0 && std::fabs(tc.at.sc + -reachTexels * tc.step) < zr && std::fabs(tc.at.sc + reachTexels * tc.step) < zr &&
        std::fabs(tc.at.tc + -reachTexels * tc.step) < zr && std::fabs(tc.at.tc + reachTexels * tc.step) < zr) {
        const float reference = zr - 2 * zr / r * tc.biasTexels;
        const int res = cube->resolution;
        for (int pass = 0; pass < kPcssPasses; ++pass) {
            const float e = 3 * hs / 3;
            const int i0 = texelIndex(tc.at.sc + -e * tc.step, zr, res), i1 = texelIndex(tc.at.sc + e * tc.step, zr, res);
            const int j0 = texelIndex(tc.at.tc + -e * tc.step, zr, res), j1 = texelIndex(tc.at.tc + e * tc.step, zr, res);
            const int l = shadowPyramidLevel(pyr, i0, i1, j0, j1);
            float lo = kInf, hi = -kInf;
            for (int j : {j0 >> l, j1 >> l})
                for (int i : {i0 >> l, i1 >> l}) {
                    const std::size_t at = pyr.at(l, tc.at.face, i, j);
                    lo = std::min(lo, pyr.minMax[at]);
                    hi = std::max(hi, pyr.minMax[at + 1]);
                }
            if (!(lo < reference)) return 1;
            if (hi < reference) return 0;
            hs = std::min(hs, std::max(1.0f, k * (zr - lo) / lo));
        }
        // The cells one level finer (at most 3 x 3): a cell can hold a blocker the search would
        // count only if its least depth is a blocker's and its nearest point (less half a texel,
        // for the taps' rounding) lies within that depth's reach. None: lit, as the search
        // would find.
        const float e = 3 * hs / 3;
        const int i0 = texelIndex(tc.at.sc + -e * tc.step, zr, res), i1 = texelIndex(tc.at.sc + e * tc.step, zr, res);
        const int j0 = texelIndex(tc.at.tc + -e * tc.step, zr, res), j1 = texelIndex(tc.at.tc + e * tc.step, zr, res);
        const int l = std::max(1, shadowPyramidLevel(pyr, i0, i1, j0, j1) - 1);
        const float u = (tc.at.sc / zr + 1) * 0.5f * r, v = (tc.at.tc / zr + 1) * 0.5f * r;
        const float size = float(1 << l), kzr = k * zr;
        bool reaches = false;
        for (int cj = j0 >> l; cj <= j1 >> l; ++cj)
            for (int ci = i0 >> l; ci <= i1 >> l; ++ci) {
                const float zc = pyr.minMax[pyr.at(l, tc.at.face, ci, cj)];
                const float dx = std::max(std::max(0.0f, float(ci) * size - u), u - float(ci + 1) * size);
                const float dy = std::max(std::max(0.0f, float(cj) * size - v), v - float(cj + 1) * size);
                const float dc = std::max(0.0f, std::sqrt(dx * dx + dy * dy) - 0.5f);
                reaches = reaches || (zc < reference && zc * (dc + k) <= kzr);
            }
        if (!reaches) return 1;
    }
    // 2. The blocker search: taps over hs; a blocker counts where it lies within its own reach of
    // the lookup point (so the far side of a ball, or a box's foot beyond its top edge, does not
    // set the depth of a penumbra it cannot cast). None: lit.
    float sum = 0;
    int blockers = 0;
    const float kzr = k * zr;
    const auto searchTap = [&](float du, float dv, float distance) {
        float stored, reference;
        tc.tap(du, dv, stored, reference);
        if (stored < reference && stored * (distance + k) <= kzr) sum += stored, ++blockers;
    };
    if (poisson) {
        for (int t = 0; t < 16; ++t) {
            const float* q = kPoisson[t];
            searchTap((ca * q[0] - sa * q[1]) * hs, (sa * q[0] + ca * q[1]) * hs, kPoissonLength[t] * hs);
        }
    } else {
        for (const PcssTap& t : kPcssTaps) searchTap(t.i * hs / 3, t.j * hs / 3, t.length * hs / 3);
    }
    if (blockers == 0) return 1;
    const float zb = sum / float(blockers);
    // 3. The penumbra's half-width on the map, in texels: the reach of the blockers' mean depth.
    const float hp = std::clamp(k * (zr - zb) / zb, 0.5f, hs);
    // 4. The filter over the disc of radius hp: the lit share.
    if (poisson) return poissonLit(hp);
    const float spacing = hp * kPcssSpacing;
    int lit = 0;
    for (const PcssTap& t : kPcssTaps) lit += tc.lit(t.i * spacing, t.j * spacing);
    return float(lit) / float(kPcssTapCount);
}

void layoutShadowPyramid(ShadowPyramid& p, int resolution) {
    p.resolution = resolution;
    p.side[0] = resolution;
    p.levels = 0;
    std::size_t pairs = 0;
    for (int side = resolution; side > 1;) {
        side = (side + 1) / 2;
        ++p.levels;
        p.side[p.levels] = side;
        p.offset[p.levels] = int(pairs);
        pairs += std::size_t(6) * std::size_t(side) * std::size_t(side);
    }
    p.minMax.resize(2 * pairs);
}

void buildShadowPyramidFace(ShadowPyramid& p, int face, const float* depth) {
    for (int l = 1; l <= p.levels; ++l) {
        const int side = p.side[l], below = p.side[l - 1];
        for (int j = 0; j < side; ++j)
            for (int i = 0; i < side; ++i) {
                float lo = kInf, hi = -kInf;
                for (int y = 2 * j; y <= std::min(2 * j + 1, below - 1); ++y)
                    for (int x = 2 * i; x <= std::min(2 * i + 1, below - 1); ++x) {
                        float a, b;
                        if (l == 1) {
                            a = b = depth[std::size_t(y) * std::size_t(below) + std::size_t(x)];
                        } else {
                            const std::size_t at = p.at(l - 1, face, x, y);
                            a = p.minMax[at], b = p.minMax[at + 1];
                        }
                        lo = std::min(lo, a);
                        hi = std::max(hi, b);
                    }
                const std::size_t at = p.at(l, face, i, j);
                p.minMax[at] = lo;
                p.minMax[at + 1] = hi;
            }
    }
}

void finishShadowPyramid(ShadowPyramid& p) {
    p.least = kInf;
    for (int f = 0; f < 6 && p.levels > 0; ++f) p.least = std::min(p.least, p.minMax[p.at(p.levels, f, 0, 0)]);
}

int shadowPyramidLevel(const ShadowPyramid& p, int i0, int i1, int j0, int j1) {
    const int span = std::max(i1 - i0, j1 - j0);
    int l = 1;
    while (l < p.levels && (1 << l) <= span) ++l;
    return l;
}

int shadowCasterSegments(const Object& o) { return o.autoSegments ? 32 : std::max(o.segments, minSegments(o.shape)); }

ShadowBound shadowBoundOf(const Object& o) {
    const glm::mat4 w = worldFromObject(o);
    const glm::mat3 linear(w);
    if (glm::determinant(linear) == 0) return {};
    const float scale = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
    return {glm::vec3(w[3]), boundingRadius(o.shape) * scale * 1.01f + 1e-4f, o.shape == Shape::Plane,
            glm::normalize(glm::inverseTranspose(linear) * glm::vec3(0, 0, 1)), o.shape != Shape::Mesh};
}

bool mayBeShadowed(const std::vector<ShadowBound>& bounds, std::size_t i, glm::vec3 l, float radius) {
    const ShadowBound& d = bounds[i];
    if (!d.convex) return true;
    const glm::vec3 seg = d.centre - l;
    const float segLength2 = glm::dot(seg, seg);
    for (std::size_t j = 0; j < bounds.size(); ++j) {
        const ShadowBound& o = bounds[j];
        if (j == i || o.radius < 0) continue;
        if (o.plane) {
            // A plane blocks only what lies across it from the light (the light's ball included).
            const float sl = glm::dot(o.normal, l - o.centre), sd = glm::dot(o.normal, d.centre - o.centre);
            if (!(sl * sd > 0 && std::fabs(sd) > d.radius && std::fabs(sl) > radius)) return true;
            continue;
        }
        // Every segment from the light's ball to d's sphere lies within max(radius, d.radius)
        // of the segment between their centres.
        const float t = segLength2 > 0 ? std::clamp(glm::dot(o.centre - l, seg) / segLength2, 0.0f, 1.0f) : 0.0f;
        const glm::vec3 miss = o.centre - (l + t * seg);
        const float reach = o.radius + std::max(radius, d.radius);
        if (glm::dot(miss, miss) < reach * reach) return true;
    }
    return false;
}

std::vector<char> litWholeObjects(const Scene& scene) {
    std::vector<ShadowBound> bounds;
    for (const Object& o : scene.objects) bounds.push_back(shadowBoundOf(o));
    std::vector<char> whole(bounds.size(), 0);
    for (std::size_t i = 0; i < bounds.size(); ++i)
        whole[i] = !mayBeShadowed(bounds, i, scene.light.position, scene.light.radius);
    return whole;
}

bool ShadowCache::mayBeShadowed(std::size_t object, float radius) {
    if (radius != receiversRadius_ || receivers_.size() != bounds_.size()) {
        receiversRadius_ = radius;
        receivers_.assign(bounds_.size(), 0);
        for (std::size_t i = 0; i < bounds_.size(); ++i) receivers_[i] = texview::mayBeShadowed(bounds_, i, cube_.light, radius);
    }
    return object >= receivers_.size() || receivers_[object];
}

void ShadowCache::clear() {
    receivers_.clear();
    bounds_.clear();
    receiversRadius_ = -1;
    key_.clear();
    models_.clear();
    cube_ = ShadowCube{};
    pyramidCurrent_ = false;
}

void ShadowCache::buildPyramid(WorkerPool& pool, int threads) {
    const int res = cube_.resolution;
    layoutShadowPyramid(cube_.pyramid, res);
    pool.parallelFor(threads, 6, [&](int f) {
        buildShadowPyramidFace(cube_.pyramid, f, cube_.depth.data() + std::size_t(f) * std::size_t(res) * std::size_t(res));
    });
    finishShadowPyramid(cube_.pyramid);
    pyramidCurrent_ = true;
}

bool ShadowCache::update(const Scene& scene, const View& view, WorkerPool& pool, int threads) {
    // The key: everything the map's texels depend on but the resolution, built in scratch kept
    // between frames (a steady frame allocates nothing: alloc.steady_frame on the scenes that
    // cast shadows).
    std::vector<double>& key = keyScratch_;
    std::vector<const void*>& models = modelsScratch_;
    key.clear();
    models.clear();
    key.reserve(8 + 12 * scene.objects.size());
    const Light& l = scene.light;
    key.insert(key.end(), {double(l.position.x), double(l.position.y), double(l.position.z)});
    for (const Object& o : scene.objects) {
        key.insert(key.end(), {double(o.shape), double(shadowCasterSegments(o)), double(o.up), double(o.position.x),
                               double(o.position.y), double(o.position.z), double(o.rotationDeg.x), double(o.rotationDeg.y),
                               double(o.rotationDeg.z), double(o.scale.x), double(o.scale.y), double(o.scale.z)});
        models.push_back(o.shape == Shape::Mesh ? static_cast<const void*>(o.model.get()) : nullptr);
    }
    const bool castersChanged = !(key == key_ && models == models_) || bounds_.size() != scene.objects.size();
    if (castersChanged) {
        key_.swap(key);
        models_.swap(models);
        bounds_.clear();
        for (const Object& o : scene.objects) bounds_.push_back(shadowBoundOf(o));
        receivers_.clear();
        cube_.light = l.position;
    }
    // The resolution: as given, or "auto" fitted to this view (texview/shadow_fit.h), kept while
    // the fit stays within 2x of the map drawn last.
    int res = scene.render.shadow.resolution;
    if (scene.render.shadow.autoResolution) {
        mayBeShadowed(0, l.radius);  // receivers_ for this radius
        res = autoShadowResolution(autoShadowTarget(scene, view, bounds_, &receivers_), cube_.resolution);
    }
    if (!castersChanged && res == cube_.resolution && cube_.resolution > 0) {
        if (l.radius > 0 && !pyramidCurrent_) buildPyramid(pool, threads);
        return false;
    }
    const auto t0 = std::chrono::steady_clock::now();

    // Every caster's triangles in world space, and the far plane: the farthest bounding sphere's far side.
    world_.clear();
    float far = 0;
    const auto add = [&](const Mesh& m, const glm::mat4& w) {
        for (std::uint32_t idx : m.indices) world_.push_back(glm::vec3(w * glm::vec4(m.positions[idx], 1)));
    };
    for (std::size_t k = 0; k < scene.objects.size(); ++k) {
        const Object& o = scene.objects[k];
        const glm::mat4 w = worldFromObject(o);
        const glm::mat3 linear(w);
        if (bounds_[k].radius < 0) continue;  // draws nothing, blocks nothing
        const float scale = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
        far = std::max(far, glm::length(glm::vec3(w[3]) - l.position) + boundingRadius(o.shape) * scale);
        if (o.shape == Shape::Mesh) {
            if (!o.model) continue;
            for (const ModelPart& part : o.model->levels[0].parts) add(part.mesh, w);
        } else {
            add(buildMesh(o.shape, shadowCasterSegments(o)), w);
        }
    }
    triangles_ = world_.size() / 3;
    cube_.resolution = res;
    cube_.far = std::max(far, 1e-6f);
    cube_.near = 1e-3f * cube_.far;
    cube_.depth.assign(std::size_t(6) * std::size_t(res) * std::size_t(res), kInf);

    // 1. Per face (in parallel): the triangles clipped to ma >= near and put in texel coordinates.
    const float near = cube_.near, fr = float(res);
    pool.parallelFor(threads, 6, [&](int f) {
        std::vector<FaceTriangle>& out = faceTriangles_[f];
        out.clear();
        const glm::vec3 A = kCubeAxis[f], S = kCubeS[f], T = kCubeT[f];
        for (std::size_t k = 0; k + 2 < world_.size(); k += 3) {
            glm::vec3 v[3];
            bool anyFront = false, allFront = true;
            for (int c = 0; c < 3; ++c) {
                const glm::vec3 d = world_[k + std::size_t(c)] - l.position;
                v[c] = {glm::dot(d, S), glm::dot(d, T), glm::dot(d, A)};
                anyFront = anyFront || v[c].z >= near;
                allFront = allFront && v[c].z >= near;
            }
            if (!anyFront) continue;
            // Outside the face's frustum side planes entirely: |sc| > ma for all three the same way.
            bool outside = false;
            for (int axis = 0; axis < 2 && !outside; ++axis)
                for (float sign : {-1.0f, 1.0f}) {
                    bool all = true;
                    for (int c = 0; c < 3; ++c) all = all && sign * v[c][axis] > v[c].z;
                    if (all) outside = true;
                }
            if (outside) continue;
            // Clip the polygon against ma >= near (Sutherland-Hodgman on one plane), then fan it.
            glm::vec3 poly[4];
            int n = 0;
            if (allFront) {
                poly[0] = v[0], poly[1] = v[1], poly[2] = v[2], n = 3;
            } else {
                for (int c = 0; c < 3; ++c) {
                    const glm::vec3 a = v[c], b = v[(c + 1) % 3];
                    const bool ina = a.z >= near, inb = b.z >= near;
                    if (ina) poly[n++] = a;
                    if (ina != inb) poly[n++] = a + (b - a) * ((near - a.z) / (b.z - a.z));
                }
            }
            const auto project = [&](const glm::vec3& q, FaceTriangle& t, int c) {
                t.iw[c] = 1.0f / q.z;
                t.x[c] = (q.x * t.iw[c] + 1) * 0.5f * fr;
                t.y[c] = (q.y * t.iw[c] + 1) * 0.5f * fr;
            };
            for (int c = 1; c + 1 < n; ++c) {
                FaceTriangle t;
                project(poly[0], t, 0);
                project(poly[c], t, 1);
                project(poly[c + 1], t, 2);
                out.push_back(t);
            }
        }
    });

    // 2. Bands of rows of each face (in parallel): every triangle's texels, both sides, the
    // nearest kept. A texel centre on an edge counts for both triangles (the nearer wins).
    const int bands = res >= 256 ? 8 : 1;
    pool.parallelFor(threads, 6 * bands, [&](int job) {
        const int f = job / bands, band = job % bands;
        const int y0 = res * band / bands, y1 = res * (band + 1) / bands;
        float* depth = cube_.depth.data() + std::size_t(f) * std::size_t(res) * std::size_t(res);
        for (const FaceTriangle& t : faceTriangles_[f]) {
            const float minY = std::min({t.y[0], t.y[1], t.y[2]}), maxY = std::max({t.y[0], t.y[1], t.y[2]});
            const int ty0 = std::max(y0, int(std::ceil(minY - 0.5f))), ty1 = std::min(y1 - 1, int(std::floor(maxY - 0.5f)));
            if (ty0 > ty1) continue;
            const float minX = std::min({t.x[0], t.x[1], t.x[2]}), maxX = std::max({t.x[0], t.x[1], t.x[2]});
            const int tx0 = std::max(0, int(std::ceil(minX - 0.5f))), tx1 = std::min(res - 1, int(std::floor(maxX - 0.5f)));
            if (tx0 > tx1) continue;
            // Edge functions in double: a triangle near the light projects far past the face.
            const double ax = t.x[0], ay = t.y[0], bx = t.x[1], by = t.y[1], cx = t.x[2], cy = t.y[2];
            const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
            if (area == 0 || !std::isfinite(area)) continue;
            const double inv = 1.0 / area;
            // The weights of a and b, and 1/ma, step by constants along a row.
            const double d1x = -(cy - by) * inv, d2x = -(ay - cy) * inv;
            const double qx = d1x * (t.iw[0] - t.iw[2]) + d2x * (t.iw[1] - t.iw[2]);
            for (int y = ty0; y <= ty1; ++y) {
                const double py = y + 0.5, px = tx0 + 0.5;
                float* row = depth + std::size_t(y) * std::size_t(res);
                double w1 = ((cx - bx) * (py - by) - (cy - by) * (px - bx)) * inv;  // weight of a
                double w2 = ((ax - cx) * (py - cy) - (ay - cy) * (px - cx)) * inv;  // of b
                double q = w1 * t.iw[0] + w2 * t.iw[1] + (1 - w1 - w2) * t.iw[2];
                for (int x = tx0; x <= tx1; ++x, w1 += d1x, w2 += d2x, q += qx) {
                    if (w1 < 0 || w2 < 0 || 1 - w1 - w2 < 0) continue;
                    const float z = float(1.0 / q);
                    if (z < row[x]) row[x] = z;
                }
            }
        }
    });
    pyramidCurrent_ = false;
    cube_.pyramid.levels = 0;  // the last map's pyramid is of no use
    if (l.radius > 0) buildPyramid(pool, threads);
    ++renders_;
    lastMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return true;
}

Image shadowFacesImage(const ShadowCube& cube, int maxSide) {
    const int r = std::max(1, std::min(cube.resolution, std::max(1, maxSide / 4)));
    Image img(4 * r, 3 * r);
    for (std::size_t k = 0; k < img.rgba.size(); k += 4) img.rgba[k + 3] = 255;
    if (cube.resolution == 0) return img;
    // Cross layout: column, row of each face.
    const int at[6][2] = {{2, 1}, {0, 1}, {1, 0}, {1, 2}, {1, 1}, {3, 1}};
    for (int f = 0; f < 6; ++f)
        for (int y = 0; y < r; ++y)
            for (int x = 0; x < r; ++x) {
                const int i = x * cube.resolution / r, j = y * cube.resolution / r;
                const float z = cube.texel(f, i, j);
                std::uint8_t* p = img.texel(at[f][0] * r + x, at[f][1] * r + y);
                if (!std::isfinite(z)) {
                    p[0] = 64, p[1] = 0, p[2] = 0;
                    continue;
                }
                const float g = 1 - std::clamp((z - cube.near) / (cube.far - cube.near), 0.0f, 1.0f);
                p[0] = p[1] = p[2] = std::uint8_t(g * 255 + 0.5f);
            }
    return img;
}

}  // namespace texview
