// The SIMD shading kernels against the scalar ones, on every instruction set this machine and
// the build have: random triangles go through setup and the rasterizer, and each covered run of
// pixels is shaded by both kernels. The SIMD kernels repeat the scalar operations in order, so
// the colours agree exactly; the bar the issue sets is 1/255 per channel.
#include "setup.h"
#include "shade.h"
#include "shade_simd.h"

#include <texview/image.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>

#include <hwy/targets.h>

#include <random>

using namespace texview;

namespace {

constexpr int kSize = 64;  // one tile

struct Fixture {
    std::mt19937 rng{1234};
    float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); }
    glm::vec3 vec(float lo, float hi) { return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)}; }
    glm::vec3 unit() { return glm::normalize(vec(-1, 1) + glm::vec3(0, 0, 0.01f)); }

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
};

Image randomImage(std::mt19937& rng, int w, int h) {
    Image img(w, h);
    for (std::uint8_t& b : img.rgba) b = std::uint8_t(rng() & 255u);
    return img;
}

// Shades every covered run of the tile with both kernels; returns the largest channel difference
// and counts the pixels that differ at all.
int compareKernels(const ShadeInputs& in, const Batch& batch, ShadeRunFn scalar, ShadeRunFn simd,
                   std::size_t& pixels, std::size_t& differing) {
    std::vector<float> depth(kSize * kSize, std::numeric_limits<float>::infinity());
    std::vector<std::uint32_t> ids(kSize * kSize, kNoTriangle);
    const TileTarget target{0, 0, kSize, kSize, kSize, depth.data(), ids.data(), nullptr};
    rasterizeTile(target, batch.rasterTriangles.data(), batch.bins[0].data(), batch.bins[0].size(), 0);
    int worst = 0;
    std::uint32_t a[kSize], b[kSize];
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
                    int d = 0;
                    for (int c = 0; c < 32; c += 8)
                        d = std::max(d, std::abs(int((a[i] >> c) & 255u) - int((b[i] >> c) & 255u)));
                    worst = std::max(worst, d);
                    pixels += 1;
                    differing += d != 0;
                }
            }
            x = end;
        }
    return worst;
}

}  // namespace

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
            for (TexKind kind : {TexKind::None, TexKind::TriangleUv, TexKind::Procedural})
                for (Filter filter : {Filter::Nearest, Filter::Bilinear, Filter::Trilinear})
                    for (const Texture* texture : {&pow2, &odd})
                        for (bool bump : {false, true}) {
                        if (kind != TexKind::TriangleUv && (filter != Filter::Nearest || texture != &pow2)) continue;
                        if (bump && shading != Shading::Phong) continue;  // the per-pixel bump is Phong's
                        Object object;
                        object.material = {f.vec(0.2f, 1), f.uniform(0, 1), f.uniform(0, 1), f.uniform(0, 1),
                                           f.uniform(0, 200)};
                        DrawState st;
                        st.material = object.material;
                        st.objectIndex = 0;
                        st.texture = texture;
                        // Procedural: every function in turn, with noise-based ones among them.
                        static int function = 0;
                        st.procedural.function = ProceduralFunction(function++ % 6);
                        st.procedural.frequency = f.uniform(1, 8);
                        st.procedural.color0 = f.vec(0, 1);
                        st.procedural.color1 = f.vec(0, 1);
                        st.bumpPerPixel = bump;
                        st.bumpAmplitude = f.uniform(0.01f, 0.3f);
                        st.bumpFrequency = f.uniform(1, 10);
                        st.normalFromObject = glm::mat3(f.vec(-1, 1), f.vec(-1, 1), f.vec(-1, 1));
                        RenderSettings rs;
                        FrameConstants fc;
                        fc.width = fc.height = kSize;
                        fc.tilesX = 1;
                        fc.settings = &rs;
                        const LightingContext light{f.vec(-5, 5), f.vec(0.5f, 1.5f), f.vec(0, 0.2f), f.vec(-5, 5)};
                        Batch batch;
                        batch.reset(1);
                        for (int k = 0; k < 60; ++k) {
                            std::uint32_t g[3];
                            glm::vec2 uv[3];
                            for (int i = 0; i < 3; ++i) {
                                const ClipVertex v = f.vertex();
                                g[i] = batch.addVertex(fc, v);
                                uv[i] = v.var.uv;
                            }
                            const LightTerms flat{f.vec(0, 1), f.vec(0, 0.5f)};
                            batch.emitTriangle(fc, g, uv, flat, 0);
                        }
                        REQUIRE(batch.triangles.size() > 20);
                        const ShadeInputs in{batch.screen.data(), batch.varyings.data(), batch.triangles.data(), &st,
                                             light, filter, 8};
                        const ShadeRunFn scalar = selectScalarShadeKernel(shading, kind, TexCoordMode::Perspective);
                        const ShadeRunFn simd = selectSimdShadeKernel(shading, kind, TexCoordMode::Perspective, bump);
                        REQUIRE(simd != nullptr);
                        std::size_t pixels = 0, differing = 0;
                        const int worst = compareKernels(in, batch, scalar, simd, pixels, differing);
                        INFO("target " << hwy::TargetName(target) << ", shading " << int(shading) << ", texture kind "
                                       << int(kind) << ", filter " << int(filter) << ", bump " << bump << ": "
                                       << differing << " of "
                                       << pixels << " pixels differ, by up to " << worst);
                        CHECK(pixels > 500);
                        CHECK(worst <= 1);
                        // Stronger than the bar: the lanes repeat the scalar arithmetic exactly.
                        CHECK(differing == 0);
                        }
    }
    hwy::SetSupportedTargetsForTest(0);
}

TEST_CASE("Draws without a SIMD kernel fall back to the scalar one", "[simd][shade]") {
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Affine, false) == nullptr);
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Subdivided, false) == nullptr);
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::ProjectPerPixel, TexCoordMode::Perspective, false) == nullptr);
    CHECK(selectSimdShadeKernel(Shading::Gouraud, TexKind::ProjectPerPixel, TexCoordMode::Perspective, false) == nullptr);
    CHECK(selectShadeKernel(Shading::Phong, TexKind::ProjectPerPixel, TexCoordMode::Perspective, false) ==
          selectScalarShadeKernel(Shading::Phong, TexKind::ProjectPerPixel, TexCoordMode::Perspective));
    // Procedural textures and the per-pixel bump have SIMD kernels, in every texcoord mode (they
    // have no per-vertex coordinates to interpolate).
    CHECK(selectSimdShadeKernel(Shading::Phong, TexKind::Procedural, TexCoordMode::Affine, true) != nullptr);
    CHECK(selectShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, false) ==
          selectSimdShadeKernel(Shading::Phong, TexKind::TriangleUv, TexCoordMode::Perspective, false));
    CHECK(selectShadeKernel(Shading::Phong, TexKind::None, TexCoordMode::Perspective, true) !=
          selectShadeKernel(Shading::Phong, TexKind::None, TexCoordMode::Perspective, false));
}
