// The SIMD shading kernels against the scalar ones, on every instruction set this machine and
// the build have: random triangles go through setup and the rasterizer, and each covered run of
// pixels is shaded by both kernels. The SIMD kernels read the scalar kernels' texels and noise
// cells and round differently (fused arithmetic): the colours agree within the bar of
// 1/255 per channel, on at most 1 % of the pixels not exactly. The vertex stage and setup agree
// bit for bit.
#include "setup.h"
#include "shade.h"
#include "shade_simd.h"
#include "surface_detail.h"
#include "shadow.h"
#include "clip.h"
#include "raster.h"
#include "raster_simd.h"
#include "vertex.h"
#include "procedural_noise.h"

#include <texview/image.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>

#include <hwy/targets.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

using namespace texview;

namespace {

constexpr int kSize = 64;  // one tile

struct Fixture {
    std::mt19937 rng{1234};
    float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); }
    glm::vec3 vec(float lo, float hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
    glm::vec3 unit() { return glm::normalize(vec(-1, 1) + glm::vec3(0, 0, 0.01f)); }
    LightingContext light() { return {vec(-5, 5), vec(0.5f, 1.5f), vec(0, 0.2f), vec(-5, 5)}; }

    ClipVertex vertex() {
        ClipVertex v;
        const float w = uniform(0.3f, 6.0f);
        v.clip = {uniform(-1.2f, 1.2f) * w, uniform(-1.2f, 1.2f) * w, uniform(-0.9f, 0.9f) * w, w};
        v.var.world = vec(-3, 3);
        v.var.normal = unit();
        v.var.object = vec(-1, 1);
        v.var.uv = {uniform(-2, 3), uniform(-2, 3)};
        v.var.diffuse = vec(0, 1.2f);
        v.var.specular = vec(0, 0.5f);
        return v;
    }

    // count random triangles, with random flat terms, through setup into one tile's batch; with
    // `size` > 0 each one's corners lie within `size` of a random point (in normalised device
    // units: 0.1 is about three pixels of the tile).
    void triangles(Batch& batch, int count, float size = 0, int samples = 1) {
        RenderSettings rs;
        FrameConstants fc;
        fc.width = fc.height = kSize;
        fc.samples = samples;
        fc.sampleMargin = samplePattern(samples).margin;
        fc.tilesX = 1;
        fc.settings = &rs;
        batch.reset(1);
        for (int k = 0; k < count; ++k) {
            std::uint32_t g[3];
            glm::vec2 uv[3];
            glm::vec2 centre{0};
            if (size > 0) centre = {uniform(-1.0f, 1.0f), uniform(-1.0f, 1.0f)};
            for (int i = 0; i < 3; ++i) {
                ClipVertex v = vertex();
                if (size > 0) {
                    v.clip.x = (centre.x + uniform(-size, size)) * v.clip.w;
                    v.clip.y = (centre.y + uniform(-size, size)) * v.clip.w;
                }
                g[i] = batch.addVertex(fc, v);
                uv[i] = v.var.uv;
            }
            batch.emitTriangle(fc, g, uv, LightTerms{vec(0, 1), vec(0, 0.5f)}, 0);
        }
        batch.finishBins();
    }
};

Image randomImage(std::mt19937& rng, int w, int h) {
    Image img(w, h);
    for (std::uint8_t& b : img.rgba) b = std::uint8_t(rng() & 255u);
    return img;
}

int channelDifference(std::uint32_t a, std::uint32_t b) {
    int d = 0;
    for (int c = 0; c < 32; c += 8) d = std::max(d, std::abs(int((a >> c) & 255u) - int((b >> c) & 255u)));
    return d;
}

// The batch's triangles rasterized into the one tile: each pixel's triangle id.
std::vector<std::uint32_t> rasterizeOneTile(const Batch& batch) {
    std::vector<float> depth(kSize * kSize, std::numeric_limits<float>::infinity());
    std::vector<std::uint32_t> ids(kSize * kSize, kNoTriangle);
    const TileTarget target{0, 0, kSize, kSize, kSize, depth.data(), ids.data(), nullptr};
    rasterizeTile(target, batch.rasterTriangles.data(), batch.bin(0).data(), batch.bin(0).size(), 0);
    return ids;
}

// What the shade kernels read of the batch, for one draw state.
ShadeInputs shadeInputs(const Batch& batch, const DrawState* st, const LightingContext& light, Filter filter) {
    return {batch.screen.data(), batch.varyings.data(), batch.triangles.data(),
            batch.texcoords.data(), batch.flats.data(), st, light, filter, 16, 8};
}

// Shades every covered run of the tile with both kernels, then every triangle's pixels once more
// as one list gathered from all its rows (the form shadeTile uses for short runs); returns the
// largest channel difference and counts the pixels that differ at all.
int compareKernels(const ShadeInputs& in, const Batch& batch, ShadeRunFn scalar, ShadeRunFn simd,
                   ShadePixelsFn simdPixels, std::size_t& pixels, std::size_t& differing) {
    const std::vector<std::uint32_t> ids = rasterizeOneTile(batch);
    int worst = 0;
    std::uint32_t a[kSize], b[kSize];
    std::vector<std::uint32_t> reference(kSize * kSize, 0);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize;) {
            const std::uint32_t id = ids[std::size_t(y) * kSize + x];
            int end = x + 1;
            while (end < kSize && ids[std::size_t(y) * kSize + end] == id) ++end;
            if (id != kNoTriangle) {
                const Triangle& t = batch.triangles[id];
                scalar(in, t, y, x, end, a, nullptr);
                simd(in, t, y, x, end, b, nullptr);
                for (int i = 0; i < end - x; ++i) {
                    reference[std::size_t(y) * kSize + x + i] = a[i];
                    const int d = channelDifference(a[i], b[i]);
                    worst = std::max(worst, d);
                    pixels += 1;
                    differing += d != 0;
                }
            }
            x = end;
        }
    // Lists: each triangle's pixels in row order, then the whole list again reversed.
    std::vector<std::int32_t> xs, ys;
    std::vector<std::uint32_t> out;
    for (std::uint32_t id = 0; id < batch.triangles.size(); ++id) {
        xs.clear();
        ys.clear();
        for (int i = 0; i < kSize * kSize; ++i)
            if (ids[std::size_t(i)] == id) xs.push_back(i % kSize), ys.push_back(i / kSize);
        if (xs.empty()) continue;
        for (int pass = 0; pass < 2; ++pass) {
            if (pass == 1) {
                std::reverse(xs.begin(), xs.end());
                std::reverse(ys.begin(), ys.end());
            }
            const int n = int(xs.size());
            std::vector<std::int32_t> px(xs), py(ys);
            px.resize(std::size_t(n + 16), xs.back());
            py.resize(std::size_t(n + 16), ys.back());
            out.assign(std::size_t(n), 0);
            simdPixels(in, batch.triangles[id], px.data(), py.data(), n, out.data(), nullptr);
            for (int k = 0; k < n; ++k) {
                const int d = channelDifference(reference[std::size_t(py[k]) * kSize + px[k]], out[std::size_t(k)]);
                worst = std::max(worst, d);
                pixels += 1;
                differing += d != 0;
            }
        }
    }
    return worst;
}

void buildPyramid(ShadowCube& cube);

// A cube map of noise for the shadow tests: a caster at a random depth in [0.2, maxDepth] in
// most texels, none in an `empty` share, so that one texel off changes a lookup's vis.
ShadowCube noiseCube(Fixture& f, int resolution, glm::vec3 light, float empty, float maxDepth) {
    ShadowCube cube;
    cube.resolution = resolution;
    cube.light = light;
    cube.depth.resize(std::size_t(6 * resolution * resolution));
    for (float& z : cube.depth) z = f.uniform(0, 1) < empty ? std::numeric_limits<float>::infinity() : f.uniform(0.2f, maxDepth);
    buildPyramid(cube);
    return cube;
}

// PCSS's min/max pyramid of the map, as the shadow cache builds it.
void buildPyramid(ShadowCube& cube) {
    const std::size_t face = std::size_t(cube.resolution) * std::size_t(cube.resolution);
    layoutShadowPyramid(cube.pyramid, cube.resolution);
    for (int f = 0; f < 6; ++f) buildShadowPyramidFace(cube.pyramid, f, cube.depth.data() + std::size_t(f) * face);
    finishShadowPyramid(cube.pyramid);
}

// A cube map of blocks: squares of `block` texels each empty or one caster at a random depth,
// so that PCSS's pyramid finds regions with no blocker, only blockers, and edges between.
ShadowCube blockCube(Fixture& f, int resolution, int block, glm::vec3 light) {
    ShadowCube cube;
    cube.resolution = resolution;
    cube.light = light;
    cube.depth.resize(std::size_t(6 * resolution * resolution));
    const int blocks = (resolution + block - 1) / block;
    std::vector<float> depthOf(std::size_t(6 * blocks * blocks));
    for (float& z : depthOf) z = f.uniform(0, 1) < 0.5f ? std::numeric_limits<float>::infinity() : f.uniform(0.3f, 2);
    for (int face = 0; face < 6; ++face)
        for (int j = 0; j < resolution; ++j)
            for (int i = 0; i < resolution; ++i)
                cube.depth[std::size_t((face * resolution + j) * resolution + i)] =
                    depthOf[std::size_t((face * blocks + j / block) * blocks + i / block)];
    buildPyramid(cube);
    return cube;
}

// A shadow method: the filter, its kernel and the light's radius (> 0: PCSS).
struct ShadowMethod {
    ShadowFilter filter;
    int kernel;
    float radius;
    ShadowLookup lookup(const ShadowCube& cube) const {
        ShadowLookup l;
        l.cube = &cube;
        l.settings.filter = filter;
        l.settings.kernel = kernel;
        l.radius = radius;
        return l;
    }
};

// Jobs for the kernels that take a triangle a lane: every covered pixel of the batch's tile with
// its triangle, and with its right-hand neighbour's where that differs (an edge: shaded past the
// triangle), shuffled; xs and ys padded with the last job for the vectors' reads.
struct LaneJobs {
    std::vector<const ShadeInputs*> ins;
    std::vector<const Triangle*> tris;
    std::vector<std::int32_t> xs, ys;
    int n = 0;
};
LaneJobs laneJobs(std::mt19937& rng, const Batch& batch, const ShadeInputs& in) {
    const std::vector<std::uint32_t> ids = rasterizeOneTile(batch);
    std::vector<std::pair<std::uint32_t, int>> jobs;
    for (int i = 0; i < kSize * kSize; ++i) {
        if (ids[std::size_t(i)] == kNoTriangle) continue;
        jobs.push_back({ids[std::size_t(i)], i});
        const std::uint32_t right = i % kSize + 1 < kSize ? ids[std::size_t(i) + 1] : kNoTriangle;
        if (right != kNoTriangle && right != ids[std::size_t(i)]) jobs.push_back({right, i});
    }
    std::shuffle(jobs.begin(), jobs.end(), rng);
    LaneJobs j;
    j.n = int(jobs.size());
    j.ins.assign(jobs.size(), &in);
    for (const auto& [id, at] : jobs) {
        j.tris.push_back(&batch.triangles[id]);
        j.xs.push_back(at % kSize);
        j.ys.push_back(at / kSize);
    }
    if (j.n > 0) {
        j.xs.resize(jobs.size() + 16, j.xs.back());
        j.ys.resize(jobs.size() + 16, j.ys.back());
    }
    return j;
}

}  // namespace

TEST_CASE("the msaa edge kernel shades a triangle a lane to the bits the list kernel gives each", "[simd][shade][msaa]") {
    // shadeEdgePixels hands a tile's edge jobs of one draw state to the lanes kernel, each lane its
    // own triangle, where it had shaded each triangle's jobs as one list: the colours must not move.
    Fixture f;
    const Texture pow2(randomImage(f.rng, 64, 32));
    const Texture odd(randomImage(f.rng, 37, 23));
    for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong})
            for (TexKind kind : {TexKind::None, TexKind::TriangleUv})
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Anisotropic})
                    for (const Texture* texture : {&pow2, &odd})
                        for (bool vertexColors : {false, true}) {
                            if (kind == TexKind::None && (filter != Filter::Nearest || texture != &pow2)) continue;
                            if (vertexColors && shading != Shading::Phong) continue;
                            DrawState st;
                            st.material = {f.vec(0.2f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 200)};
                            st.objectIndex = 0;
                            st.texture = texture;
                            st.vertexColors = vertexColors;
                            Batch batch;
                            f.triangles(batch, 60);
                            const ShadeInputs in = shadeInputs(batch, &st, f.light(), filter);
                            const ShadeKernel kernel = selectShadeKernels(shading, kind, TexCoordMode::Perspective, false);
                            REQUIRE(kernel.lanes != nullptr);
                            const LaneJobs j = laneJobs(f.rng, batch, in);
                            const int n = j.n;
                            REQUIRE(n > 1000);
                            std::vector<std::uint32_t> lanes(static_cast<std::size_t>(n)), reference(static_cast<std::size_t>(n));
                            for (int k = 0; k < n; ++k) {
                                std::int32_t px[16], py[16];
                                std::fill(px, px + 16, j.xs[std::size_t(k)]);
                                std::fill(py, py + 16, j.ys[std::size_t(k)]);
                                kernel.pixels(in, *j.tris[std::size_t(k)], px, py, 1, &reference[std::size_t(k)], nullptr);
                            }
                            kernel.lanes(j.ins.data(), j.tris.data(), j.xs.data(), j.ys.data(), n, lanes.data());
                            std::size_t differing = 0;
                            for (int k = 0; k < n; ++k) differing += lanes[std::size_t(k)] != reference[std::size_t(k)];
                            INFO("target " << hwy::TargetName(target) << ", shading " << int(shading) << ", texture kind "
                                           << int(kind) << ", filter " << int(filter) << ", vertex colours " << vertexColors);
                            CHECK(differing == 0);
                        }
    }
    hwy::SetSupportedTargetsForTest(0);
    // The bump, procedural and projected kernels have none: their edges stay a triangle a list.
    CHECK(selectShadeKernels(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, true).lanes == nullptr);
    CHECK(selectShadeKernels(Shading::Gouraud, TexKind::Procedural, TexCoordMode::Perspective, false).lanes == nullptr);
    CHECK(selectShadeKernels(Shading::Phong, TexKind::ProjectPerPixel, TexCoordMode::Perspective, false).lanes == nullptr);
}

TEST_CASE("the small-triangle kernel shades a triangle a lane to the scalar kernel's bits", "[simd][shade]") {
    // shadeTile pools the pixels of small triangles' short runs, which the run kernel gives the
    // scalar kernel one at a time, and hands them to the exact lanes kernel: the colours must be
    // the scalar kernel's, bit for bit, at every pixel and past the triangle (a pixel it does not
    // cover, as a neighbour's pixel is).
    Fixture f;
    const Texture pow2(randomImage(f.rng, 64, 32));
    const Texture odd(randomImage(f.rng, 37, 23));
    for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (Shading shading : {Shading::Flat, Shading::Gouraud})
            for (TexKind kind : {TexKind::None, TexKind::TriangleUv})
                for (Filter filter : {Filter::Nearest, Filter::Bilinear})
                    for (const Texture* texture : {&pow2, &odd}) {
                        if (kind == TexKind::None && (filter != Filter::Nearest || texture != &pow2)) continue;
                        DrawState st;
                        st.material = {f.vec(0.2f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 200)};
                        st.texture = texture;
                        Batch batch;
                        f.triangles(batch, 60);
                        const ShadeInputs in = shadeInputs(batch, &st, f.light(), filter);
                        const ShadeKernel kernel = selectShadeKernels(shading, kind, TexCoordMode::Perspective, false);
                        const ShadeRunFn scalar = selectScalarShadeKernel(shading, kind, TexCoordMode::Perspective);
                        REQUIRE(kernel.exact != nullptr);
                        REQUIRE(exactLanesApply(in, st, false));
                        const LaneJobs j = laneJobs(f.rng, batch, in);
                        const int n = j.n;
                        REQUIRE(n > 1000);
                        std::vector<std::uint32_t> lanes(static_cast<std::size_t>(n)), reference(static_cast<std::size_t>(n));
                        for (int k = 0; k < n; ++k)
                            scalar(in, *j.tris[std::size_t(k)], j.ys[std::size_t(k)], j.xs[std::size_t(k)], j.xs[std::size_t(k)] + 1,
                                   &reference[std::size_t(k)], nullptr);
                        kernel.exact(j.ins.data(), j.tris.data(), j.xs.data(), j.ys.data(), n, lanes.data());
                        std::size_t differing = 0;
                        for (int k = 0; k < n; ++k) differing += lanes[std::size_t(k)] != reference[std::size_t(k)];
                        INFO("target " << hwy::TargetName(target) << ", shading " << int(shading) << ", texture kind "
                                       << int(kind) << ", filter " << int(filter) << ", texture " << (texture == &pow2 ? "64x32" : "37x23"));
                        CHECK(differing == 0);
                    }
    }
    hwy::SetSupportedTargetsForTest(0);

    // shadeTile with the pooled pixels leaves every pixel and object id as without them, on a tile
    // of small triangles (most of their runs shorter than half a vector).
    {
        DrawState st;
        st.objectIndex = 2;
        st.texture = &pow2;
        Batch batch;
        f.triangles(batch, 400, 0.1f);
        const std::vector<std::uint32_t> ids = rasterizeOneTile(batch);
        const ShadeInputs in = shadeInputs(batch, &st, f.light(), Filter::Bilinear);
        const ShadeKernel pooled = selectShadeKernels(Shading::Gouraud, TexKind::TriangleUv, TexCoordMode::Perspective, false);
        ShadeKernel alone = pooled;
        alone.exact = nullptr;
        std::vector<std::uint32_t> colorA(kSize * kSize, 0), colorB(kSize * kSize, 0);
        std::vector<std::int32_t> objectA(kSize * kSize, 0), objectB(kSize * kSize, 0);
        const ShadeTarget a{0, 0, kSize, kSize, kSize, ids.data(), colorA.data(), objectA.data(), nullptr, 0xff000000u};
        const ShadeTarget b{0, 0, kSize, kSize, kSize, ids.data(), colorB.data(), objectB.data(), nullptr, 0xff000000u};
        const std::size_t shaded = shadeTile(&in, idShiftFor(1), &alone, a);
        CHECK(shadeTile(&in, idShiftFor(1), &pooled, b) == shaded);
        CHECK(shaded > 1000);
        int shortRuns = 0;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize;) {
                int end = x + 1;
                while (end < kSize && ids[std::size_t(y) * kSize + end] == ids[std::size_t(y) * kSize + x]) ++end;
                shortRuns += ids[std::size_t(y) * kSize + x] != kNoTriangle && end - x < simdShortRun() / 2;
                x = end;
            }
        CHECK(shortRuns > 100);
        CHECK(colorA == colorB);
        CHECK(objectA == objectB);
    }

    // Where the scalar kernel's bits are out of reach, there is no exact kernel, or it does not apply.
    CHECK(selectShadeKernels(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, false).exact == nullptr);
    CHECK(selectShadeKernels(Shading::Gouraud, TexKind::Procedural, TexCoordMode::Perspective, false).exact == nullptr);
    CHECK(selectShadeKernels(Shading::Gouraud, TexKind::ProjectPerPixel, TexCoordMode::Perspective, false).exact == nullptr);
    {
        DrawState st;
        Batch batch;
        const ShadeInputs trilinear = shadeInputs(batch, &st, f.light(), Filter::Trilinear);
        CHECK_FALSE(exactLanesApply(trilinear, st, false));
        const ShadeInputs bilinear = shadeInputs(batch, &st, f.light(), Filter::Bilinear);
        CHECK_FALSE(exactLanesApply(bilinear, st, true));  // the uv debug view
        ShadowLookup lookup;
        ShadeInputs shadowed = bilinear;
        shadowed.shadow = &lookup;
        st.shadowed = true;
        CHECK_FALSE(exactLanesApply(shadowed, st, false));
    }
}

TEST_CASE("SIMD shading kernels match the scalar ones on every dispatch target", "[simd][shade]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    REQUIRE(!targets.empty());
    Fixture f;
    // A power-of-two chain takes the gathering sampler, an odd one the per-lane scalar sampler.
    const Texture pow2(randomImage(f.rng, 64, 32));
    const Texture odd(randomImage(f.rng, 37, 23));
    REQUIRE(pow2.mipTables().pow2);
    REQUIRE(!odd.mipTables().pow2);

    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong})
            for (TexKind kind : {TexKind::None, TexKind::TriangleUv, TexKind::Procedural, TexKind::ProjectPerPixel})
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Trilinear, Filter::Anisotropic})
                    for (const Texture* texture : {&pow2, &odd})
                        for (bool bump : {false, true})
                        for (bool filtered : {false, true})
                        for (int function = 0; function < 6; ++function) {
                        const bool sampled = kind == TexKind::TriangleUv || kind == TexKind::ProjectPerPixel;
                        if (!sampled && (filter != Filter::Nearest || texture != &pow2)) continue;
                        if (bump && shading != Shading::Phong) continue;  // the per-pixel bump is Phong's
                        // Filtered over the footprint: the solid textures and the bump, in Phong's kernels
                        // (flat and Gouraud call the same filtering code; kept out for the test's time).
                        if (filtered && ((kind != TexKind::Procedural && !bump) || shading != Shading::Phong)) continue;
                        // `function`: the procedural function, or for projections 1-3 the projection.
                        if (function > 0 && kind != TexKind::Procedural && !(kind == TexKind::ProjectPerPixel && function <= 3))
                            continue;
                        if (kind == TexKind::ProjectPerPixel && function == 0) continue;
                        Object object;
                        object.material = {f.vec(0.2f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 1),
                                           f.uniform(0, 200)};
                        DrawState st;
                        st.material = object.material;
                        st.objectIndex = 0;
                        st.texture = texture;
                        // Procedural: every function, the noise-based ones with any octave count.
                        st.procedural.function = ProceduralFunction(function);
                        // Filtered, at frequencies where a pixel spans about a cell (the octaves fade,
                        // the boxes and the phase filters are wide).
                        st.procedural.frequency = f.uniform(1, 8) * (filtered ? 8.0f : 1.0f);
                        st.procedural.octaves = 1 + int(f.uniform(0, 11.99f));
                        st.procedural.turbulence = f.uniform(0, 3);
                        st.procedural.color0 = f.vec(0, 1);
                        st.procedural.color1 = f.vec(0, 1);
                        if (kind == TexKind::ProjectPerPixel) {
                            st.projection = Projection(function);  // planar, cylindrical, spherical
                            st.texScale = {f.uniform(0.5f, 3), f.uniform(0.5f, 3)};
                            st.texOffset = {f.uniform(-1, 1), f.uniform(-1, 1)};
                        }
                        st.bumpPerPixel = bump;
                        st.proceduralFilter = filtered;
                        st.bumpAmplitude = f.uniform(0.01f, 0.3f);
                        st.bumpFrequency = f.uniform(1, 10) * (filtered ? 8.0f : 1.0f);
                        st.normalFromObject = glm::mat3(f.vec(-1, 1), f.vec(-1, 1), f.vec(-1, 1));
                        const LightingContext light = f.light();
                        Batch batch;
                        f.triangles(batch, 60);
                        REQUIRE(batch.triangles.size() > 20);
                        const ShadeInputs in = shadeInputs(batch, &st, light, filter);
                        const ShadeRunFn scalar = selectScalarShadeKernel(shading, kind, TexCoordMode::Perspective);
                        const ShadeRunFn simd = selectSimdShadeKernel(shading, kind, TexCoordMode::Perspective, bump);
                        const ShadePixelsFn simdPixels =
                            selectSimdPixelsKernel(shading, kind, TexCoordMode::Perspective, bump);
                        REQUIRE(simd != nullptr);
                        REQUIRE(simdPixels != nullptr);
                        std::size_t pixels = 0, differing = 0;
                        const int worst = compareKernels(in, batch, scalar, simd, simdPixels, pixels, differing);
                        INFO("target " << hwy::TargetName(target) << ", shading " << int(shading) << ", texture kind "
                                       << int(kind) << ", filter " << int(filter) << ", bump " << bump << ", filtered " << filtered
                                       << ", procedural function or projection " << function << ": "
                                       << differing << " of "
                                       << pixels << " pixels differ, by up to " << worst);
                        CHECK(pixels > 500);
                        CHECK(worst <= 1);
                        // The lanes read the scalar kernel's texels and noise cells and differ
                        // only in rounding (fused arithmetic): a step of 1/255 on a few pixels
                        // (at most 0.13 % of any draw here), never a different texel's colour.
                        CHECK(differing * 100 <= pixels);
                        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// The vector detail kernel through compareKernels' one-run form.
static ShadeRunsFn detailRuns = nullptr;
static void detailRunsAsRun(const ShadeInputs& in, const Triangle& t, int y, int xBegin, int xEnd, std::uint32_t* out,
                     glm::vec2* uvOut) {
    const PixelRun run{std::uint16_t(y), std::uint16_t(xBegin), std::uint16_t(xEnd - xBegin)};
    detailRuns(in, t, &run, 1, {out, uvOut, 0, xBegin});
}

// Normal maps, bump and parallax, with and without the shadow lookup and the noise bump. The height field is
// smooth waves plus noise, so that rays march many steps and a step off shows; its scale makes
// the march take from 2 to 64 steps across the triangles' view angles.
TEST_CASE("The SIMD detail kernel matches the scalar one on every dispatch target", "[simd][detail]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    REQUIRE(!targets.empty());
    Fixture f;
    const Texture colour(randomImage(f.rng, 64, 32));
    Image tilted(32, 64);  // a normal map of random normals facing out, as maps do (b > 0.5)
    for (std::size_t i = 0; i < tilted.rgba.size(); i += 4) {
        tilted.rgba[i] = std::uint8_t(f.rng() & 255u);
        tilted.rgba[i + 1] = std::uint8_t(f.rng() & 255u);
        tilted.rgba[i + 2] = std::uint8_t(128 + (f.rng() & 127u));
    }
    const Texture normalMap(tilted);
    REQUIRE(normalMap.mipTables().pow2);
    const Texture colourLikeMap(randomImage(f.rng, 32, 64));  // the normal map's sizes: one lookup reads both
    HeightImage field;
    field.width = 64, field.height = 32;
    for (int y = 0; y < field.height; ++y)
        for (int x = 0; x < field.width; ++x)
            field.g.push_back(0.45f + 0.3f * std::sin(0.4f * float(x)) * std::cos(0.7f * float(y)) + f.uniform(0, 0.2f));
    const HeightTexture height(field);
    REQUIRE(height.tables().pow2);
    const ShadowCube cube = noiseCube(f, 32, f.vec(-1, 1), 0.3f, 4);
    const ShadowLookup lookup = ShadowMethod{ShadowFilter::Pcf, 3, 0}.lookup(cube);
    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        for (int mode : {0, 1, 2})  // no height map, bump, parallax
            for (bool normals : {true, false})
                for (TexKind kind : {TexKind::None, TexKind::TriangleUv})
                    for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Trilinear, Filter::Anisotropic})
                        for (bool mirrored : {false, true})
                        for (bool same : {false, true})
                        for (bool flat : {false, true}) {
                            if (mode == 0 && !normals) continue;  // no detail
                            // flat: one normal and tangent at every vertex (a plane's), the frame found
                            // once a triangle; the kernel does so only without a height map or noise bump
                            if (flat && (mode != 0 || filter == Filter::Nearest || filter == Filter::Anisotropic)) continue;
                            // one lookup for both textures: a textured draw with a normal map (under parallax
                            // both read at the shifted coordinates, where the shift keeps them bit for bit equal)
                            if (same && (kind != TexKind::TriangleUv || !normals)) continue;
                            const bool shadowed = mirrored == (filter == Filter::Trilinear || filter == Filter::Bilinear);
                            DetailState ds;
                            ds.normalMap = normals ? &normalMap : nullptr;
                            ds.strength = f.uniform(0.2f, 2.0f);
                            ds.yDown = mirrored;
                            ds.height = mode > 0 ? &height : nullptr;
                            ds.heightScale = f.uniform(0.02f, 0.4f);
                            ds.parallax = mode == 2;
                            DrawState st;
                            st.material = {f.vec(0.2f, 1), f.uniform(0.1f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 200)};
                            st.texture = same ? &colourLikeMap : &colour;
                            // same: the colour texture at the maps' coordinates (scale 1, offset 0)
                            st.texScale = same ? glm::vec2(1) : glm::vec2(f.uniform(0.5f, 3), f.uniform(0.5f, 3));
                            st.texOffset = same ? glm::vec2(0) : glm::vec2(f.uniform(-1, 1), f.uniform(-1, 1));
                            st.detail = &ds;
                            st.vertexColors = mirrored;
                            st.objectIndex = 0;
                            st.shadowed = shadowed;
                            // The noise bump under the maps (the drum of default.json), filtered or not.
                            st.bumpPerPixel = filter == Filter::Nearest || filter == Filter::Anisotropic;
                            st.proceduralFilter = mirrored;
                            st.bumpAmplitude = f.uniform(0.01f, 0.3f);
                            st.bumpFrequency = f.uniform(1, 10) * (mirrored ? 8.0f : 1.0f);
                            st.normalFromObject = glm::mat3(f.vec(-1, 1), f.vec(-1, 1), f.vec(-1, 1));
                            const LightingContext light = f.light();
                            Batch batch;
                            f.triangles(batch, 60);
                            // The tangents the vertices carry (encodeTangent): sigma -1 when mirrored.
                            for (Varyings& v : batch.varyings) v.specular = encodeTangent(f.unit(), mirrored ? -1.0f : 1.0f);
                            if (flat) {
                                const glm::vec3 n = f.unit(), tangent = batch.varyings[0].specular;
                                for (Varyings& v : batch.varyings) v.normal = n, v.specular = tangent;
                            }
                            ShadeInputs in = shadeInputs(batch, &st, light, filter);
                            if (shadowed) in.shadow = &lookup;
                            const ShadeKernel simd = selectSimdDetailKernel(kind);
                            REQUIRE(simd.runs != nullptr);
                            REQUIRE(simd.pixels != nullptr);
                            REQUIRE(detailVectorDraw(st, kind == TexKind::TriangleUv));
                            detailRuns = simd.runs;
                            std::size_t pixels = 0, differing = 0;
                            const int worst = compareKernels(in, batch, detailShadeKernel(kind).run, &detailRunsAsRun, simd.pixels,
                                                             pixels, differing);
                            INFO("target " << hwy::TargetName(target) << ", height mode " << mode << ", normal map " << normals
                                           << ", texture kind " << int(kind) << ", filter " << int(filter) << ", mirrored "
                                           << mirrored << ", shadowed " << shadowed << ", noise bump " << st.bumpPerPixel << ", one lookup " << same << ", flat " << flat << ": " << differing << " of " << pixels
                                           << " pixels differ, by up to " << worst);
                            CHECK(pixels > 500);
                            CHECK(worst <= 1);
                            CHECK(differing * 100 <= pixels);
                        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// The shadow lookup in vectors (shade_simd.cpp visibilityOf) against ShadowLookup::visibility,
// bit for bit: points all around the light (most lookups inside one face, in vectors; those
// within a kernel of a face edge or corner, lane by lane), normals any way, and every method
// (hard, PCF 3 and 7, Poisson, PCSS with either). The map is noise, so that one texel off
// changes vis; and for PCSS a map of blocks too, where its pyramid ends many lookups lit or in
// umbra and shrinks the others' search.
TEST_CASE("The SIMD shadow lookup matches the scalar one bit for bit on every dispatch target", "[simd][shadow]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    Fixture f;
    const ShadowCube noise = noiseCube(f, 64, {0.3f, -0.2f, 0.7f}, 0.2f, 3);
    const ShadowCube blocks = blockCube(f, 64, 16, {0.3f, -0.2f, 0.7f});
    constexpr int kPoints = 4096;
    std::vector<glm::vec3> p(kPoints), n(kPoints);
    for (int i = 0; i < kPoints; ++i) {
        glm::vec3 dir = f.vec(-1, 1);
        if (i % 4 == 0) dir.y = std::copysign(std::fabs(dir.x) * f.uniform(0.97f, 1.03f), dir.y);  // near an edge
        p[std::size_t(i)] = noise.light + dir * f.uniform(0.5f, 3);
        n[std::size_t(i)] = f.vec(-1, 1) * f.uniform(0.5f, 2);  // not unit: the kernels normalise it
    }
    p[0] = noise.light;  // at the light: lit
    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        for (const ShadowMethod m : {ShadowMethod{ShadowFilter::Pcf, 1, 0}, ShadowMethod{ShadowFilter::Pcf, 3, 0},
                                     ShadowMethod{ShadowFilter::Pcf, 7, 0}, ShadowMethod{ShadowFilter::Poisson, 3, 0},
                                     ShadowMethod{ShadowFilter::Pcf, 3, 0.2f}, ShadowMethod{ShadowFilter::Poisson, 3, 0.2f},
                                     ShadowMethod{ShadowFilter::Pcf, 3, -0.1f}, ShadowMethod{ShadowFilter::Pcf, 3, -0.3f}}) {
            // A negative radius here: PCSS of that radius on the map of blocks.
            const bool onBlocks = m.radius < 0;
            const ShadowCube& cube = onBlocks ? blocks : noise;
            ShadowLookup lookup = m.lookup(cube);
            lookup.radius = std::fabs(m.radius);
            lookup.settings.bias = f.uniform(0, 2);
            lookup.settings.slopeBias = f.uniform(0, 2);
            lookup.settings.normalOffset = f.uniform(0, 2);
            std::vector<float> vis(kPoints, -1);
            shadowVisibilityLanes(lookup, p.data(), n.data(), kPoints, vis.data());
            int differ = 0, partial = 0, lit = 0, dark = 0;
            for (int i = 0; i < kPoints; ++i) {
                const float want = lookup.visibility(p[std::size_t(i)], glm::normalize(n[std::size_t(i)]));
                differ += std::memcmp(&want, &vis[std::size_t(i)], sizeof want) != 0;
                partial += want > 0 && want < 1;
                lit += want == 1;
                dark += want == 0;
            }
            INFO("target " << hwy::TargetName(target) << ", filter " << int(m.filter) << " kernel " << m.kernel << " radius "
                           << m.radius << ": " << differ << " of " << kPoints << " differ; " << lit << " lit, " << dark
                           << " dark, " << partial << " partly");
            CHECK(differ == 0);
            if (onBlocks) {  // the blocks: lit, umbra and penumbra lookups, each many
                CHECK(lit > kPoints / 40);
                CHECK(dark > kPoints / 40);
                CHECK(partial > kPoints / 40);
            } else if (m.kernel > 1) {
                CHECK(partial > kPoints / 4);  // the noise map: most lookups partly lit
            }
        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// Shadowed draws (SPEC §9) take the SIMD kernels too: each lane looks the cube map up at the
// scalar kernel's point and normal (blended Exact), so its vis is the scalar one bit for bit, and
// the colour differs only in the lighting's rounding. The map here is noise (a caster at a random
// depth in most texels, none in the rest), so that neighbouring pixels' vis differ and a lane
// that looked up the wrong point, or left vis off a term, shows. Hard PCF, Poisson and PCSS.
TEST_CASE("SIMD kernels with a shadow lookup match the scalar ones on every dispatch target", "[simd][shade][shadow]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    REQUIRE(!targets.empty());
    Fixture f;
    const Texture pow2(randomImage(f.rng, 64, 32));
    const ShadowCube cube = noiseCube(f, 32, f.vec(-1, 1), 0.3f, 4);
    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        for (const ShadowMethod m : {ShadowMethod{ShadowFilter::Pcf, 3, 0}, ShadowMethod{ShadowFilter::Pcf, 1, 0},
                                     ShadowMethod{ShadowFilter::Poisson, 3, 0}, ShadowMethod{ShadowFilter::Pcf, 3, 0.3f}})
            for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong})
                for (TexKind kind : {TexKind::None, TexKind::TriangleUv}) {
                    const ShadowLookup lookup = m.lookup(cube);
                    DrawState st;
                    st.material = {f.vec(0.2f, 1), f.uniform(0.1f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 200)};
                    st.objectIndex = 0;
                    st.texture = &pow2;
                    st.shadowed = true;
                    Batch batch;
                    f.triangles(batch, 60);
                    ShadeInputs in = shadeInputs(batch, &st, f.light(), Filter::Bilinear);
                    in.shadow = &lookup;
                    std::size_t pixels = 0, differing = 0;
                    const int worst = compareKernels(in, batch, selectScalarShadeKernel(shading, kind, TexCoordMode::Perspective),
                                                     selectSimdShadeKernel(shading, kind, TexCoordMode::Perspective, false),
                                                     selectSimdPixelsKernel(shading, kind, TexCoordMode::Perspective, false),
                                                     pixels, differing);
                    // The map must matter: against the same draw lit whole, some of the pixels darkened.
                    std::size_t darkened = 0;
                    {
                        const std::vector<std::uint32_t> ids = rasterizeOneTile(batch);
                        const ShadeRunFn scalar = selectScalarShadeKernel(shading, kind, TexCoordMode::Perspective);
                        DrawState whole = st;
                        whole.shadowed = false;
                        ShadeInputs lit = in;
                        lit.states = &whole;
                        for (int y = 0; y < kSize; ++y)
                            for (int x = 0; x < kSize; ++x) {
                                const std::uint32_t id = ids[std::size_t(y) * kSize + x];
                                if (id == kNoTriangle) continue;
                                std::uint32_t a, b;
                                scalar(in, batch.triangles[id], y, x, x + 1, &a, nullptr);
                                scalar(lit, batch.triangles[id], y, x, x + 1, &b, nullptr);
                                darkened += a != b;
                            }
                    }
                    INFO("target " << hwy::TargetName(target) << ", shading " << int(shading) << ", kind " << int(kind)
                                   << ", filter " << int(m.filter) << " kernel " << m.kernel << " radius " << m.radius << ": "
                                   << differing << " of " << pixels << " pixels differ, by up to " << worst);
                    CHECK(pixels > 500);
                    CHECK(worst <= 1);
                    CHECK(differing * 100 <= pixels);
                    // pixels counts each pixel three times (a run, two lists): over 3 % of the draw darkened
                    // (many pixels face away from the light, where vis changes nothing).
                    CHECK(darkened * 100 >= pixels);
                }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// The anisotropic sampler repeats the scalar one's operations in order (Arith::Exact), so its
// colours are the scalar ones bit for bit, whatever the lanes' probe counts and levels.
TEST_CASE("The SIMD anisotropic sampler matches the scalar one bit for bit on every dispatch target", "[simd][anisotropic]") {
    std::mt19937 rng(77);
    const auto uniform = [&](float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); };
    const Texture square(randomImage(rng, 256, 256)), wide(randomImage(rng, 64, 16));
    constexpr int kPoints = 4096;  // a multiple of every vector length
    std::vector<float> u(kPoints), v(kPoints), dux(kPoints), dvx(kPoints), duy(kPoints), dvy(kPoints);
    for (int i = 0; i < kPoints; ++i) {
        u[i] = uniform(-2, 3), v[i] = uniform(-2, 3);
        // Lengths from a tenth of a texel to past the chain, any direction and skew.
        const float a = uniform(0, 6.2831853f), skew = uniform(0, 6.2831853f);
        const float la = std::exp2(uniform(-10, 1)), lb = std::exp2(uniform(-10, 1));
        dux[i] = std::cos(a) * la, dvx[i] = std::sin(a) * la;
        duy[i] = std::cos(a + skew) * lb, dvy[i] = std::sin(a + skew) * lb;
        if (i % 97 == 0) duy[i] = dux[i], dvy[i] = dvx[i];           // a line
        if (i % 89 == 0) duy[i] = -dvx[i], dvy[i] = dux[i];          // round
        if (i % 499 == 0) dux[i] = i % 2 ? NAN : INFINITY;           // not finite
    }
    const SampleLanes in{u.data(), v.data(), dux.data(), dvx.data(), duy.data(), dvy.data(), kPoints};
    std::vector<glm::vec3> out(kPoints);
    for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (const Texture* tex : {&square, &wide})
            for (int most : {1, 2, 5, 16, 64}) {
                sampleLanes(*tex, Filter::Anisotropic, most, in, out.data());
                int differing = 0, probed = 0;
                for (int i = 0; i < kPoints; ++i) {
                    const glm::vec2 dx(dux[i], dvx[i]), dy(duy[i], dvy[i]);
                    const glm::vec3 want = tex->sampleAnisotropic({u[i], v[i]}, dx, dy, most);
                    differing += std::memcmp(&want, &out[std::size_t(i)], sizeof want) != 0;
                    probed += tex->anisotropicProbes(dx, dy, most).count > 1;
                }
                INFO("target " << hwy::TargetName(target) << ", " << tex->width() << "x" << tex->height()
                               << ", max_anisotropy " << most << ": " << differing << " of " << kPoints << " differ");
                CHECK(differing == 0);
                if (most > 1) CHECK(probed > kPoints / 4);
            }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// The checker's, the stripes' and the dots' box filters run in vectors with the scalar code's operations
// (double where it is double), so every lane's colour is the scalar one bit for bit: footprints
// from a hundredth of a cell to thousands, any direction, grazing ones that take up to 8 taps,
// boxes inside one cell and across many, far from the origin, and footprints that are not finite.
TEST_CASE("The SIMD checker, stripes and dots box filters match the scalar ones bit for bit on every dispatch target",
          "[simd][filter]") {
    std::mt19937 rng(2512);
    const auto uniform = [&](float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); };
    const auto direction = [&] {
        const glm::vec3 v(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
        return glm::length(v) > 1e-3f ? glm::normalize(v) : glm::vec3(1, 0, 0);
    };
    constexpr int kPoints = 8192;  // a multiple of every vector length
    std::vector<glm::vec3> p(kPoints);
    std::vector<ObjectFootprint> fp(kPoints);
    for (int i = 0; i < kPoints; ++i) {
        p[i] = glm::vec3(uniform(-3, 3), uniform(-3, 3), uniform(-3, 3)) * (i % 7 == 0 ? 2000.0f : 1.0f);
        if (i % 5 == 0) p[i].z = 0.25f;  // a plane at a constant lattice coordinate
        glm::vec3 a = direction() * std::exp2(uniform(-9, 4)), b = direction() * std::exp2(uniform(-9, 4));
        if (i % 3 == 0) b = glm::normalize(glm::cross(a, direction())) * glm::length(a) * std::exp2(uniform(-6, -2));  // grazing
        if (i % 11 == 0) b = a;                          // a line
        if (i % 13 == 0) a = b = glm::vec3(0);           // no footprint
        if (i % 211 == 0) a.x = i % 2 ? NAN : INFINITY;  // not finite
        if (i % 223 == 0) b.y = 1e30f;                   // past the cells' clamp
        fp[i] = {a, b};
    }
    std::vector<glm::vec3> out(kPoints);
    for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (ProceduralFunction function : {ProceduralFunction::Checker, ProceduralFunction::Stripes, ProceduralFunction::Dots})
            for (float frequency : {1.0f, 8.0f, 40.0f}) {
                ProceduralParams params;
                params.function = function;
                params.frequency = frequency;
                params.color0 = {0.9f, 0.8f, 0.1f};
                params.color1 = {0.05f, 0.3f, 0.7f};
                filteredProceduralLanes(params, p.data(), fp.data(), kPoints, out.data());
                int differing = 0, blended = 0;
                for (int i = 0; i < kPoints; ++i) {
                    const glm::vec3 want = evalProcedural(params, p[i], fp[i]);
                    differing += std::memcmp(&want, &out[std::size_t(i)], sizeof want) != 0;
                    blended += want != params.color0 && want != params.color1;
                }
                INFO("target " << hwy::TargetName(target) << ", " << toString(function) << ", frequency " << frequency
                               << ": " << differing << " of " << kPoints << " differ, " << blended << " blended");
                CHECK(differing == 0);
                CHECK(blended > kPoints / 4);  // the boxes were filtered, not only point values
            }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// Marble's veins are 1 - |sin|, and the halo takes its square root: a vector sine a unit in the
// last place above 1 gave NaN colours (12 pixels of the study's bumped marble cylinder, by up to
// 216/255). Half a million pixels at 40 frequencies, on every target (AVX2 and AVX-512 found
// such pixels before the fix).
TEST_CASE("SIMD marble stays within 1/255 of the scalar one where the sine peaks", "[simd][shade]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    Fixture f;
    DrawState st;
    st.objectIndex = 0;
    st.material = {glm::vec3(1), 0.2f, 0.7f, 0.3f, 20};
    st.procedural.function = ProceduralFunction::Marble;
    st.procedural.turbulence = 0;  // phase = q.x / 2: the crests are planes x = (2k + 1) / frequency
    st.procedural.octaves = 2;
    st.procedural.color0 = glm::vec3(0.9f);
    st.procedural.color1 = glm::vec3(0.1f, 0.2f, 0.3f);
    const LightingContext light = f.light();
    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        int worst = 0;
        std::size_t pixels = 0;
        for (int round = 0; round < 40; ++round) {
            st.procedural.frequency = 3.0f + 2.5f * float(round);
            Batch batch;
            f.triangles(batch, 60);
            const ShadeInputs in = shadeInputs(batch, &st, light, Filter::Nearest);
            std::size_t n = 0, differing = 0;
            worst = std::max(worst, compareKernels(in, batch, selectScalarShadeKernel(Shading::Gouraud, TexKind::Procedural,
                                                                                       TexCoordMode::Perspective),
                                                   selectSimdShadeKernel(Shading::Gouraud, TexKind::Procedural,
                                                                         TexCoordMode::Perspective, false),
                                                   selectSimdPixelsKernel(Shading::Gouraud, TexKind::Procedural,
                                                                          TexCoordMode::Perspective, false),
                                                   n, differing));
            pixels += n;
        }
        INFO("target " << hwy::TargetName(target) << ": " << pixels << " pixels, worst " << worst);
        CHECK(pixels > 100000);
        CHECK(worst <= 1);
    }
    hwy::SetSupportedTargetsForTest(0);
}

TEST_CASE("The noise tables repeat with period 256, which the SIMD noise's paired lookups read", "[simd][shade]") {
    const std::int32_t* tables[2] = {perlinPermutation(), perlinGradientIndex()};
    for (const std::int32_t* t : tables) {
        int mismatches = 0, outOfRange = 0;
        for (int i = 0; i < 256; ++i) {
            mismatches += t[i] != t[i + 256];
            outOfRange += t[i] < 0 || t[i] > 255;
        }
        CHECK(mismatches == 0);
        CHECK(outOfRange == 0);
    }
}

TEST_CASE("Draws without a SIMD kernel fall back to the scalar one", "[simd][shade]") {
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Affine, false) == nullptr);
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Subdivided, false) == nullptr);
    CHECK(selectShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Affine, false) ==
          selectScalarShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Affine));
    // Procedural textures, per-pixel projections and the per-pixel bump have SIMD kernels, in
    // every texcoord mode (they have no per-vertex coordinates to interpolate).
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::Procedural, TexCoordMode::Affine, true) != nullptr);
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::ProjectPerPixel, TexCoordMode::Subdivided, false) != nullptr);
    CHECK(selectSimdShadeKernel(Shading::Gouraud, TexKind::ProjectPerPixel, TexCoordMode::Perspective, false) != nullptr);
    CHECK(selectShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, false) ==
          selectSimdShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, false));
    CHECK(selectShadeKernel(Shading::Phong, TexKind::None, TexCoordMode::Perspective, true) !=
          selectShadeKernel(Shading::Phong, TexKind::None, TexCoordMode::Perspective, false));
}

// shadeTile sets a triangle's short runs aside and shades them as one list at the end of the
// tile; the tile must come out as when every run is shaded where it stands.
TEST_CASE("shadeTile's gathered short runs leave every pixel as run-by-run shading does", "[simd][shade]") {
    Fixture f;
    const Texture texture(randomImage(f.rng, 64, 64));
    DrawState st;
    st.objectIndex = 3;
    st.texture = &texture;
    Batch batch;
    f.triangles(batch, 40);
    std::vector<std::uint32_t> ids = rasterizeOneTile(batch);
    const ShadeInputs in = shadeInputs(batch, &st, f.light(), Filter::Trilinear);
    const ShadeKernel gathered = selectShadeKernels(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, false);
    REQUIRE(gathered.pixels != nullptr);
    const ShadeKernel runByRun{gathered.run, nullptr};

    struct Out {
        std::vector<std::uint32_t> color = std::vector<std::uint32_t>(kSize * kSize, 0);
        std::vector<std::int32_t> object = std::vector<std::int32_t>(kSize * kSize, 0);
        std::vector<glm::vec2> uv = std::vector<glm::vec2>(kSize * kSize, glm::vec2(0));
    } a, b;
    const auto shade = [&](const ShadeKernel& kernel, Out& o) {
        const ShadeTarget t{0, 0, kSize, kSize, kSize, ids.data(), o.color.data(), o.object.data(), o.uv.data(), 0xff000000u};
        return shadeTile(&in, idShiftFor(1), &kernel, t);
    };
    const std::size_t shadedA = shade(runByRun, a), shadedB = shade(gathered, b);
    CHECK(shadedA == shadedB);
    CHECK(shadedA > 1000);
    // Short runs exist: the tips of these triangles, a few pixels wide.
    int shortRuns = 0;
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize;) {
            int end = x + 1;
            while (end < kSize && ids[std::size_t(y) * kSize + end] == ids[std::size_t(y) * kSize + x]) ++end;
            shortRuns += ids[std::size_t(y) * kSize + x] != kNoTriangle && end - x < simdShortRun();
            x = end;
        }
    CHECK(shortRuns > 50);
    // A short run is shaded by the scalar kernel in `a` and by the SIMD list kernel in `b`: equal
    // within the kernels' 1/255 (the test above), and every other pixel bit for bit.
    int worst = 0, differing = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        const int d = channelDifference(a.color[i], b.color[i]);
        worst = std::max(worst, d);
        differing += d != 0;
    }
    INFO(differing << " pixels differ, by up to " << worst);
    CHECK(worst <= 1);
    CHECK(differing * 100 <= int(shadedA));
    CHECK(a.object == b.object);
    CHECK(std::memcmp(a.uv.data(), b.uv.data(), a.uv.size() * sizeof(glm::vec2)) == 0);

    // The runs kernel, given all of a triangle's runs at once, shades each as the run kernel
    // does, bit for bit.
    REQUIRE(gathered.runs != nullptr);
    Out c;
    int multiRunCalls = 0;
    for (std::size_t tri = 0; tri < batch.triangles.size(); ++tri) {
        std::vector<PixelRun> runs;
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize;) {
                const std::uint32_t id = ids[std::size_t(y) * kSize + x];
                int end = x + 1;
                while (end < kSize && ids[std::size_t(y) * kSize + end] == id) ++end;
                if (id == std::uint32_t(tri)) runs.push_back({std::uint16_t(y), std::uint16_t(x), std::uint16_t(end - x)});
                x = end;
            }
        if (runs.empty()) continue;
        multiRunCalls += runs.size() > 1;
        gathered.runs(in, batch.triangles[tri], runs.data(), int(runs.size()), {c.color.data(), c.uv.data(), kSize, 0});
    }
    CHECK(multiRunCalls > 10);
    int wrong = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i)
        wrong += ids[i] != kNoTriangle && (a.color[i] != c.color[i] || std::memcmp(&a.uv[i], &c.uv[i], sizeof(glm::vec2)) != 0);
    CHECK(wrong == 0);
}

namespace {

// Leaves a pattern in the stack below the caller, where the next call's locals will be.
[[gnu::noinline]] void dirtyStack() {
    volatile std::uint32_t junk[64 * 1024];
    for (std::size_t i = 0; i < 64 * 1024; ++i) junk[i] = 0x3f2aaaabu;  // 0.6667f
    (void)junk[0];  // a volatile read: the stores are not dead
}

}  // namespace

// The uv debug view: the pixels of a draw without texture coordinates keep (0, 0) in the uv
// buffer, gathered as short runs or not (the list kept what the stack held before).
TEST_CASE("shadeTile leaves no stale texture coordinates for draws without them", "[simd][shade]") {
    Fixture f;
    DrawState st;
    st.objectIndex = 1;
    st.procedural.function = ProceduralFunction(1);
    Batch batch;
    f.triangles(batch, 40);
    std::vector<std::uint32_t> ids = rasterizeOneTile(batch);
    const ShadeInputs in = shadeInputs(batch, &st, f.light(), Filter::Trilinear);
    for (TexKind kind : {TexKind::None, TexKind::Procedural}) {
        const ShadeKernel kernel = selectShadeKernels(Shading::Phong, kind, TexCoordMode::Perspective, false);
        REQUIRE(kernel.pixels != nullptr);
        std::vector<std::uint32_t> color(kSize * kSize, 0);
        std::vector<std::int32_t> object(kSize * kSize, 0);
        std::vector<glm::vec2> uv(kSize * kSize, glm::vec2(0));
        const ShadeTarget t{0, 0, kSize, kSize, kSize, ids.data(), color.data(), object.data(), uv.data(), 0xff000000u};
        dirtyStack();
        CHECK(shadeTile(&in, idShiftFor(1), &kernel, t) > 1000);
        int stale = 0;
        for (const glm::vec2 c : uv) stale += c != glm::vec2(0);
        INFO("texture kind " << int(kind));
        CHECK(stale == 0);
    }
}

namespace {

bool sameBits(const void* a, const void* b, std::size_t n) { return std::memcmp(a, b, n) == 0; }

}  // namespace

// The vertex stage in vectors (vertex_simd.cpp) against glm and the scalar VertexShading: the
// same bits for every vertex, on every target, with vertex counts that leave partial vectors.
TEST_CASE("The SIMD vertex stage matches the scalar one bit for bit on every dispatch target", "[simd][vertex]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    REQUIRE(!targets.empty());
    Fixture f;
    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        for (int n : {1, 5, 16, 37, 200}) {
            Mesh mesh;
            for (int i = 0; i < n; ++i) {
                mesh.positions.push_back(f.vec(-2, 2));
                mesh.normals.push_back(f.unit());
                mesh.uvs.push_back({f.uniform(0, 1), f.uniform(0, 1)});
            }
            glm::mat4 world(1.0f), view(1.0f);
            for (int c = 0; c < 4; ++c) world[c] = glm::vec4(f.vec(-2, 2), c == 3 ? 1.0f : 0.0f), view[c] = glm::vec4(f.vec(-1, 1), f.uniform(-1, 1));
            RenderSettings rs;
            for (Shading shading : {Shading::Flat, Shading::Gouraud, Shading::Phong})
                for (bool back : {false, true}) {
                    rs.shading = shading;
                    FrameConstants fc;
                    fc.width = fc.height = kSize;
                    fc.clipFromWorld = view;
                    fc.light = {f.vec(-5, 5), f.vec(0.5f, 1.5f), f.vec(0, 0.2f), f.vec(-5, 5)};
                    fc.settings = &rs;
                    std::vector<TransformedVertex> simd;
                    std::vector<unsigned> codes;
                    transformPositions(fc, mesh, world, simd, codes);
                    REQUIRE(simd.size() == std::size_t(n));
                    int wrongPosition = 0, wrongCode = 0;
                    for (int i = 0; i < n; ++i) {
                        const glm::vec4 p(mesh.positions[std::size_t(i)], 1);
                        const glm::vec4 clip = (view * world) * p;
                        const glm::vec3 w = glm::vec3(world * p);
                        wrongPosition += !sameBits(&clip, &simd[std::size_t(i)].clip, sizeof clip) ||
                                         !sameBits(&w, &simd[std::size_t(i)].world, sizeof w);
                        wrongCode += outcode(clip) != codes[std::size_t(i)];
                    }
                    // Every other vertex, last first: a list with gaps, out of order.
                    std::vector<std::uint32_t> list;
                    for (int i = n - 1; i >= 0; i -= 2) list.push_back(std::uint32_t(i));
                    Object object;
                    object.material = {f.vec(0.2f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 200)};
                    DrawState st;
                    st.material = object.material;
                    st.backSide = back;
                    st.normalFromObject = glm::mat3(f.vec(-1, 1), f.vec(-1, 1), f.vec(-1, 1));
                    const VertexShading shade(fc, object, mesh, st);
                    std::vector<Varyings> vars(list.size());
                    std::vector<ScreenVertex> screens(list.size());
                    shade.shadeList(list.data(), list.size(), simd.data(), vars.data(), screens.data());
                    int wrongVaryings = 0, wrongScreen = 0;
                    for (std::size_t k = 0; k < list.size(); ++k) {
                        Varyings var;
                        ScreenVertex screen;
                        shade(list[k], simd[list[k]], var, screen);
                        wrongVaryings += !sameBits(&var, &vars[k], sizeof(Varyings));
                        // The vertex stage's screen position is the divide and viewport of addVertex.
                        Batch batch;
                        const std::uint32_t at = batch.addVertex(fc, ClipVertex{simd[list[k]].clip, var});
                        wrongScreen += !sameBits(&screen, &screens[k], sizeof screen) ||
                                       !sameBits(&batch.screen[at], &screens[k], sizeof screen);
                    }
                    INFO("target " << hwy::TargetName(target) << ", " << n << " vertices, shading " << int(shading)
                                   << ", back side " << back);
                    CHECK(wrongPosition == 0);
                    CHECK(wrongCode == 0);
                    CHECK(wrongVaryings == 0);
                    CHECK(wrongScreen == 0);
                }
        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// Culling in vectors (cullTriangles) against triangleSurvives: the same survivors in the same
// order on every target, for closed and open meshes, both windings, vertices outside the clip
// planes, degenerate (zero-area, NaN-free) faces and triangle counts that leave partial vectors.
TEST_CASE("SIMD culling keeps the triangles the scalar test keeps on every dispatch target", "[simd][vertex]") {
    Fixture f;
    for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        for (int nt : {1, 7, 16, 33, 500}) {
            const int nv = 40;
            std::vector<TransformedVertex> tv(nv);
            std::vector<unsigned> codes(nv);
            for (int i = 0; i < nv; ++i) {
                tv[std::size_t(i)].world = f.vec(-2, 2);
                codes[std::size_t(i)] = (i % 5 == 0) ? kClipLeft : (i % 7 == 0 ? kClipLeft | kClipNear : 0u);
            }
            tv[3].world = tv[4].world;  // a triangle with two equal corners has no face
            Mesh mesh;
            for (int k = 0; k < nt; ++k)
                for (int i = 0; i < 3; ++i)
                    mesh.indices.push_back(k % 9 == 4 && i > 0 ? std::uint32_t(2 + i) : std::uint32_t(f.rng() % nv));
            for (const bool closed : {true, false})
                for (const float outward : {1.0f, -1.0f}) {
                    mesh.closed = closed;
                    const glm::vec3 eye = f.vec(-4, 4);
                    std::vector<std::uint32_t> simd, scalar;
                    cullTriangles(mesh, tv.data(), codes.data(), eye, outward, simd);
                    for (int k = 0; k < nt; ++k)
                        if (triangleSurvives(&mesh.indices[3 * std::size_t(k)], tv.data(), codes.data(), eye, outward,
                                             closed))
                            scalar.push_back(std::uint32_t(k));
                    INFO("target " << hwy::TargetName(target) << ", " << nt << " triangles, closed " << closed
                                   << ", outward " << outward);
                    CHECK(simd == scalar);
                    if (nt == 500) CHECK((scalar.size() > 0 && scalar.size() < std::size_t(nt)));  // both kinds of cull happen
                }
        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// Setup in vectors (setup_simd.cpp, Batch::queueTriangle) against the scalar emitTriangle: the
// same triangles survive, in the same order, with the same bits in every field, on every target,
// for triangles of both windings, slivers, degenerate and off-screen ones, and queue lengths that
// leave partial vectors; and with the bounding boxes widened for 8 samples a pixel.
TEST_CASE("SIMD triangle setup matches emitTriangle bit for bit on every dispatch target", "[simd][setup]") {
    const std::vector<std::int64_t> targets = hwy::SupportedAndGeneratedTargets();
    Fixture f;
    for (std::int64_t target : targets) {
        hwy::SetSupportedTargetsForTest(target);
        for (int count : {1, 3, 63, 64, 65, 300, -300}) {
            RenderSettings rs;
            FrameConstants fc;
            if (count < 0) {
                count = -count;
                fc.samples = 8;
                fc.sampleMargin = samplePattern(8).margin;
            }
            fc.width = 200;
            fc.height = 120;
            fc.tilesX = (fc.width + kTileSize - 1) / kTileSize;
            fc.settings = &rs;
            const std::size_t tiles = std::size_t(fc.tilesX) * 2;
            Batch scalar, simd;
            scalar.reset(tiles);
            simd.reset(tiles);
            for (int k = 0; k < count; ++k) {
                std::uint32_t g[3];
                glm::vec2 uv[3];
                for (int i = 0; i < 3; ++i) {
                    ClipVertex v = f.vertex();
                    if (k % 7 == 3 && i == 2) v.clip = {v.clip.x * 0.001f, v.clip.y * 0.001f, v.clip.z, v.clip.w};
                    g[i] = scalar.addVertex(fc, v);
                    simd.addVertex(fc, v);
                    uv[i] = v.var.uv;
                }
                if (k % 11 == 5) g[2] = g[1];  // no area
                const LightTerms flat{f.vec(0, 1), f.vec(0, 0.5f)};
                std::uint32_t gs[3] = {g[0], g[1], g[2]};
                glm::vec2 uvs[3] = {uv[0], uv[1], uv[2]};
                scalar.emitTriangle(fc, gs, uvs, flat, std::uint32_t(k));
                simd.queueTriangle(fc, g, uv, flat, std::uint32_t(k));
            }
            simd.flushTriangles(fc);
            scalar.finishBins();
            simd.finishBins();
            INFO("target " << hwy::TargetName(target) << ", " << count << " triangles, " << fc.samples << " samples");
            REQUIRE(simd.triangles.size() == scalar.triangles.size());
            REQUIRE(simd.texcoords.size() == simd.triangles.size());  // the queue's default: both side records
            REQUIRE(simd.flats.size() == simd.triangles.size());
            REQUIRE(simd.rasterTriangles.size() == scalar.rasterTriangles.size());
            CHECK(scalar.triangles.size() > std::size_t(count) / 4);
            int wrong = 0;
            for (std::size_t t = 0; t < scalar.triangles.size(); ++t) {
                const RasterTriangle &a = scalar.rasterTriangles[t], &b = simd.rasterTriangles[t];
                wrong += a.minX != b.minX || a.minY != b.minY || a.maxX != b.maxX || a.maxY != b.maxY ||
                         !sameBits(a.a, b.a, sizeof a.a) || !sameBits(a.b, b.b, sizeof a.b) ||
                         !sameBits(a.c, b.c, sizeof a.c) || !sameBits(&a.zx, &b.zx, 3 * sizeof(float)) ||
                         !sameBits(&scalar.triangles[t], &simd.triangles[t], sizeof(Triangle)) ||
                         !sameBits(&scalar.texcoords[t], &simd.texcoords[t], sizeof(TriangleTexcoords)) ||
                         !sameBits(&scalar.flats[t], &simd.flats[t], sizeof(TriangleFlat));
            }
            CHECK(wrong == 0);
            int wrongBins = 0;
            for (std::size_t tile = 0; tile < tiles; ++tile) {
                const BinView a = scalar.bin(tile), b = simd.bin(tile);
                wrongBins += a.size() != b.size() || !sameBits(a.data(), b.data(), a.size() * sizeof(std::uint32_t));
            }
            CHECK(wrongBins == 0);
        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

// Triangles over a W x H frame from sub-pixel slivers to ones whose edge values leave 32 bits
// inside a tile (the vector kernels hand those to the scalar path), vertices on a coarse grid of
// pixel centres (edges along rows and columns and through centres: ties of the top-left rule),
// and one in seven drawn twice (every depth a tie: the earlier must stay). `margin` widens the
// boxes for multisampling.
std::vector<RasterTriangle> rasterTestTriangles(int W, int H, std::int32_t margin) {
    std::mt19937 rng(77);
    std::vector<RasterTriangle> tris;
    const auto coord = [&](float lo, float hi, bool snap) {
        const float v = std::uniform_real_distribution<float>(lo, hi)(rng);
        return snap ? std::floor(v / 4.0f) * 4.0f + 0.5f : v;  // a coarse grid: edges along rows and columns
    };
    for (int k = 0; tris.size() < 1500; ++k) {
        const float size = k % 5 == 0 ? 4000.0f : k % 5 == 1 ? 300.0f : k % 5 == 2 ? 40.0f : k % 5 == 3 ? 6.0f : 1.5f;
        const float cx = coord(-20, W + 20, false), cy = coord(-20, H + 20, false);
        const bool snap = k % 3 == 0;
        glm::i64vec2 p[3];
        float z[3];
        for (int i = 0; i < 3; ++i) {
            p[i] = toFixed(coord(cx - size, cx + size, snap), coord(cy - size, cy + size, snap));
            z[i] = coord(0.1f, 1.0f, false);
        }
        if (orientation(p[0], p[1], p[2]) < 0) std::swap(p[1], p[2]), std::swap(z[1], z[2]);
        RasterTriangle t;
        if (!setupRasterTriangle(p, z, W, H, t, margin)) continue;
        tris.push_back(t);
        if (k % 7 == 0) tris.push_back(t);  // the same triangle again: every depth a tie
    }
    return tris;
}

TEST_CASE("the vector rasterizer covers and depth-tests exactly as the scalar one on every target", "[simd][raster]") {
    // A 192 x 128 frame of 64-pixel tiles; triangles from sub-pixel slivers to ones whose edge
    // values leave 32 bits inside a tile (the vector kernel hands those to the scalar path),
    // vertices on pixel centres and sample positions (ties of the top-left rule), and every
    // triangle drawn twice at the same depth in part (ties of the depth test keep the earlier).
    constexpr int W = 192, H = 128;
    const std::vector<RasterTriangle> tris = rasterTestTriangles(W, H, 0);
    std::vector<std::uint32_t> list(tris.size());
    for (std::size_t i = 0; i < list.size(); ++i) list[i] = std::uint32_t(i);

    const auto render = [&](bool simd, const std::vector<std::uint32_t>& list, std::vector<float>& depth,
                            std::vector<std::uint32_t>& ids) {
        depth.assign(std::size_t(W) * H, std::numeric_limits<float>::infinity());
        ids.assign(std::size_t(W) * H, kNoTriangle);
        for (int y0 = 0; y0 < H; y0 += kTileSize)
            for (int x0 = 0; x0 < W; x0 += kTileSize) {
                TileTarget target{x0, y0, std::min(W, x0 + kTileSize), std::min(H, y0 + kTileSize), W, depth.data(),
                                  ids.data(), nullptr};
                REQUIRE(rasterSimdFits(target));
                if (simd) {
                    rasterizeTileSimd(target, tris.data(), list.data(), list.size(), 0x40000000u);
                    continue;
                }
                for (std::uint32_t id : list) {
                    const RasterTriangle& t = tris[id];
                    const int xs = std::max(t.minX, x0), xe = std::min(t.maxX + 1, target.x1);
                    const int ys = std::max(t.minY, y0), ye = std::min(t.maxY + 1, target.y1);
                    if (xs < xe && ys < ye) rasterizeTriangle1(target, t, 0x40000000u | id, xs, xe, ys, ye);
                }
            }
    };
    std::vector<float> refDepth, depth;
    std::vector<std::uint32_t> refIds, ids;
    render(false, list, refDepth, refIds);
    std::size_t covered = 0;
    for (std::uint32_t id : refIds) covered += id != kNoTriangle;
    REQUIRE(covered > std::size_t(W) * H * 9 / 10);  // the test reaches most of the frame
    for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
        hwy::SetSupportedTargetsForTest(target);
        render(true, list, depth, ids);
        INFO("target " << hwy::TargetName(target));
        CHECK(std::memcmp(depth.data(), refDepth.data(), depth.size() * sizeof(float)) == 0);
        CHECK(ids == refIds);
    }
    // Each of the first 300 alone, so that no later triangle hides a pixel the kernels disagree on.
    std::size_t mismatched = 0;
    for (std::uint32_t id = 0; id < 300; ++id) {
        hwy::SetSupportedTargetsForTest(0);
        render(false, {id}, refDepth, refIds);
        for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
            hwy::SetSupportedTargetsForTest(target);
            render(true, {id}, depth, ids);
            mismatched += ids != refIds || std::memcmp(depth.data(), refDepth.data(), depth.size() * sizeof(float)) != 0;
        }
    }
    CHECK(mismatched == 0);
    hwy::SetSupportedTargetsForTest(0);
}

TEST_CASE("the multisampled vector rasterizer fills the sample buffers exactly as the scalar one", "[simd][raster][msaa]") {
    constexpr int W = 192, H = 128;
    for (int samples : {4, 8}) {
        const std::vector<RasterTriangle> tris = rasterTestTriangles(W, H, samplePattern(samples).margin);
        std::vector<std::uint32_t> list(tris.size());
        for (std::size_t i = 0; i < list.size(); ++i) list[i] = std::uint32_t(i);
        const std::size_t tileSamples = std::size_t(kTileSize) * kTileSize * samples;
        // Every tile's sample buffers, one after the other (W / 64 x H / 64 of them).
        const auto render = [&](bool simd, const std::vector<std::uint32_t>& list, std::vector<float>& depth,
                                std::vector<std::uint32_t>& ids) {
            depth.assign(tileSamples * 6, std::numeric_limits<float>::infinity());
            ids.assign(tileSamples * 6, kNoTriangle);
            std::vector<float> frameDepth(std::size_t(W) * H);
            std::vector<std::uint32_t> frameIds(std::size_t(W) * H);
            int tile = 0;
            for (int y0 = 0; y0 < H; y0 += kTileSize)
                for (int x0 = 0; x0 < W; x0 += kTileSize, ++tile) {
                    TileTarget target{x0, y0, x0 + kTileSize, y0 + kTileSize, W, frameDepth.data(), frameIds.data(), nullptr,
                                      samples, {depth.data() + tileSamples * tile, ids.data() + tileSamples * tile}};
                    if (simd) {
                        if (!rasterizeTileSamplesSimd(target, tris.data(), list.data(), list.size(), 0x40000000u)) return false;
                        continue;
                    }
                    for (std::uint32_t id : list) {
                        const RasterTriangle& t = tris[id];
                        const int xs = std::max(t.minX, x0), xe = std::min(t.maxX + 1, target.x1);
                        const int ys = std::max(t.minY, y0), ye = std::min(t.maxY + 1, target.y1);
                        if (xs < xe && ys < ye) rasterizeTriangleSamples(target, t, 0x40000000u | id, xs, xe, ys, ye);
                    }
                }
            return true;
        };
        std::vector<float> refDepth, depth;
        std::vector<std::uint32_t> refIds, ids;
        render(false, list, refDepth, refIds);
        std::size_t covered = 0;
        for (std::uint32_t id : refIds) covered += id != kNoTriangle;
        REQUIRE(covered > tileSamples * 6 * 9 / 10);
        int ran = 0;
        for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
            hwy::SetSupportedTargetsForTest(target);
            INFO("target " << hwy::TargetName(target) << ", " << samples << " samples");
            if (!render(true, list, depth, ids)) continue;  // fewer lanes than samples: the scalar path draws
            ++ran;
            CHECK(std::memcmp(depth.data(), refDepth.data(), depth.size() * sizeof(float)) == 0);
            CHECK(std::memcmp(ids.data(), refIds.data(), ids.size() * sizeof(std::uint32_t)) == 0);
        }
        // The small boxes (the one-pixel-a-vector path) alone, 120 of them, so that no later
        // triangle hides a sample the kernels disagree on.
        std::size_t alone = 0, mismatched = 0;
        for (std::uint32_t id = 0; id < tris.size() && alone < 120; ++id) {
            const RasterTriangle& t = tris[id];
            if ((t.maxX - t.minX + 1) * (t.maxY - t.minY + 1) > 12) continue;
            ++alone;
            hwy::SetSupportedTargetsForTest(0);
            render(false, {id}, refDepth, refIds);
            for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
                hwy::SetSupportedTargetsForTest(target);
                if (!render(true, {id}, depth, ids)) continue;
                mismatched += std::memcmp(ids.data(), refIds.data(), ids.size() * sizeof(std::uint32_t)) != 0 ||
                              std::memcmp(depth.data(), refDepth.data(), depth.size() * sizeof(float)) != 0;
            }
        }
        CHECK(alone == 120);
        CHECK(mismatched == 0);
        hwy::SetSupportedTargetsForTest(0);
        // The vector kernel must have drawn on some target where one with 8 or more lanes exists
        // (the sanitizer builds compile only the 4-lane ones, where the scalar path may draw).
        bool wide = false;
        for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) wide |= (target & (HWY_AVX2 | HWY_AVX3)) != 0;
        if (wide) CHECK(ran >= 1);
    }
}

TEST_CASE("the vector rasterizer covers and depths as the scalar one at 1, 4 and 8 samples on every dispatch target",
          "[simd][raster][msaa]") {
    // Small triangles (a few pixels: the kernels that start a vector at a box's left pixel and mask
    // the lanes past its right edge), mid-sized and large ones, over one tile whose frame row runs
    // on past it (the next tile's pixels, which another thread draws) and whose sample buffer has
    // more after it: every depth and id bit for bit the scalar path's (rasterizeTriangle1,
    // rasterizeTriangleSamples), and nothing outside the tile written.
    constexpr int kStride = kSize + 24, kRows = kSize + 2;
    constexpr float kGuardDepth = std::numeric_limits<float>::max();  // any write there is nearer
    constexpr std::uint32_t kGuardId = 0xdeadbeefu;
    Fixture f;
    const struct {
        int count;
        float size;
    } sets[] = {{3000, 0.06f}, {600, 0.25f}, {40, 0.0f}};
    for (int samples : {1, 4, 8})
        for (const auto& set : sets) {
        Batch batch;
        f.triangles(batch, set.count, set.size, samples);
        const std::uint32_t* list = batch.bin(0).data();
        const std::size_t count = batch.bin(0).size();
        REQUIRE(count > std::size_t(set.count) / 3);
        const std::size_t sampleCount = std::size_t(kSize) * kSize * std::size_t(samples), guard = 64;
        struct Buffers {
            std::vector<float> depth, sampleDepth;
            std::vector<std::uint32_t> ids, sampleIds;
        };
        const auto fresh = [&] {
            Buffers b;
            b.depth.assign(std::size_t(kStride) * kRows, kGuardDepth);
            b.ids.assign(std::size_t(kStride) * kRows, kGuardId);
            for (int y = 0; y < kSize; ++y)
                for (int x = 0; x < kSize; ++x) {
                    b.depth[std::size_t(y) * kStride + x] = std::numeric_limits<float>::infinity();
                    b.ids[std::size_t(y) * kStride + x] = kNoTriangle;
                }
            b.sampleDepth.assign(sampleCount + guard, std::numeric_limits<float>::infinity());
            b.sampleIds.assign(sampleCount + guard, kNoTriangle);
            std::fill(b.sampleDepth.begin() + std::ptrdiff_t(sampleCount), b.sampleDepth.end(), kGuardDepth);
            std::fill(b.sampleIds.begin() + std::ptrdiff_t(sampleCount), b.sampleIds.end(), kGuardId);
            return b;
        };
        const auto targetOf = [&](Buffers& b) {
            TileTarget t{0, 0, kSize, kSize, kStride, b.depth.data(), b.ids.data(), nullptr};
            if (samples > 1) t.samples = samples, t.tile = {b.sampleDepth.data(), b.sampleIds.data()};
            return t;
        };
        Buffers reference = fresh();
        const TileTarget rt = targetOf(reference);
        for (TileBoxes b{rt, batch.rasterTriangles.data(), list, count}; b.next();) {
            if (samples == 1) rasterizeTriangle1(rt, *b.t, b.id, b.xs, b.xe, b.ys, b.ye);
            else rasterizeTriangleSamples(rt, *b.t, b.id, b.xs, b.xe, b.ys, b.ye);
        }
        std::size_t covered = 0;
        for (std::uint32_t id : samples == 1 ? reference.ids : reference.sampleIds) covered += id != kNoTriangle && id != kGuardId;
        REQUIRE(covered > std::size_t(kSize) * kSize * std::size_t(samples) / 2);
        for (std::int64_t target : hwy::SupportedAndGeneratedTargets()) {
            hwy::SetSupportedTargetsForTest(target);
            Buffers got = fresh();
            rasterizeTile(targetOf(got), batch.rasterTriangles.data(), list, count, 0);
            INFO("target " << hwy::TargetName(target) << ", samples " << samples);
            CHECK(std::memcmp(got.depth.data(), reference.depth.data(), got.depth.size() * sizeof(float)) == 0);
            CHECK(got.ids == reference.ids);
            CHECK(std::memcmp(got.sampleDepth.data(), reference.sampleDepth.data(), got.sampleDepth.size() * sizeof(float)) == 0);
            CHECK(got.sampleIds == reference.sampleIds);
        }
        hwy::SetSupportedTargetsForTest(0);
    }
}
