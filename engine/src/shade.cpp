#include "shade.h"

#include "lighting.h"
#include "shade_simd.h"
#include "shadow.h"
#include "texcoord.h"

#include <texview/texture.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace texview {
namespace {

// Screen-space barycentrics at a pixel centre, and their perspective-correct counterparts:
// with q = 1/w interpolated linearly, b_i = l_i * q_i / q.
struct Bary {
    float l1, l2;   // screen-linear
    float b1, b2;   // perspective-correct
    float invQ;     // 1 / (interpolated 1/w), i.e. w
};

struct TriangleFrame {
    const Varyings* v[3];
    float iw0, diw1, diw2;
    float qx, qy;   // d(1/w)/dx, d(1/w)/dy

    TriangleFrame(const ShadeInputs& in, const Triangle& t) {
        for (int i = 0; i < 3; ++i) v[i] = &in.varyings[t.v[i]];
        iw0 = t.invW[0];
        diw1 = t.invW[1] - iw0;
        diw2 = t.invW[2] - iw0;
        qx = t.qx;
        qy = t.qy;
    }

    Bary at(const Triangle& t, float px, float py) const {
        Bary b;
        b.l1 = t.l1x * px + t.l1y * py;
        b.l2 = t.l2x * px + t.l2y * py;
        const float inv = 1.0f / (iw0 + b.l1 * diw1 + b.l2 * diw2);
        b.invQ = inv;
        b.b1 = b.l1 * (iw0 + diw1) * inv;
        b.b2 = b.l2 * (iw0 + diw2) * inv;
        return b;
    }
};

template <class T>
inline T blend3(const T& a, const T& b, const T& c, float w1, float w2) {
    return a + (b - a) * w1 + (c - a) * w2;
}

// Whether a draw reads the pixel's footprint in object space: a solid texture or the per-pixel
// bump, filtered (DrawState::proceduralFilter).
inline bool filtersSolid(const DrawState& st, TexKind kind) {
    return st.proceduralFilter && (kind == TexKind::Procedural || st.bumpPerPixel);
}

// The object-space point's footprint: its screen derivatives.
inline ObjectFootprint footprintAt(const PerspectiveGradient<glm::vec3>& g, const TriangleFrame& f, glm::vec3 p, float invQ) {
    return {g.dx(f, p, invQ), g.dy(f, p, invQ)};
}

// The interpolated normal, renormalised, with the per-pixel bump applied (Phong's N); pGrad, the
// object point's gradient, where the bump is filtered.
inline glm::vec3 shadingNormal(const DrawState& st, const TriangleFrame& f, const Bary& b,
                               const PerspectiveGradient<glm::vec3>* pGrad) {
    const glm::vec3 n = glm::normalize(blend3(f.v[0]->normal, f.v[1]->normal, f.v[2]->normal, b.b1, b.b2));
    if (!st.bumpPerPixel) return n;
    const glm::vec3 po = blend3(f.v[0]->object, f.v[1]->object, f.v[2]->object, b.b1, b.b2);
    const glm::vec3 g = pGrad ? bumpGradient(po, st.bumpFrequency, footprintAt(*pGrad, f, po, b.invQ))
                              : bumpGradient(po, st.bumpFrequency);
    return perturbNormal(n, st.normalFromObject * g, st.bumpAmplitude);
}

// SPEC §9: the light's visible share at the pixel scales D's light term and S, never ka * ambient
// (the same at every vertex of a draw, so taken out of an interpolated D exactly).
inline void applyShadow(const ShadeInputs& in, const DrawState& st, const TriangleFrame& f, const Bary& b,
                        glm::vec3& diffuse, glm::vec3& specular) {
    const glm::vec3 p = blend3(f.v[0]->world, f.v[1]->world, f.v[2]->world, b.b1, b.b2);
    const glm::vec3 n = glm::normalize(blend3(f.v[0]->normal, f.v[1]->normal, f.v[2]->normal, b.b1, b.b2));
    const float vis = in.shadow->visibility(p, n);
    const glm::vec3 ambient = st.material.ka * in.light.ambient;
    diffuse = ambient + vis * (diffuse - ambient);
    specular *= vis;
}

template <Shading S, TexKind K, TexCoordMode M>
void shadeRun(const ShadeInputs& in, const Triangle& t, int y, int xBegin, int xEnd, std::uint32_t* out,
              glm::vec2* uvOut) {
    const DrawState& st = in.states[t.state];
    const Material& mat = st.material;
    const TriangleFrame f(in, t);
    const float py = float(y) + 0.5f - t.y0;
    const bool footprint = readsFootprint(in.filter);

    // Per-run constants for texture-coordinate derivatives (the footprint of trilinear and anisotropic).
    glm::vec2 affineDx{0}, affineDy{0};
    PerspectiveGradient<glm::vec2> uvGrad;
    PerspectiveGradient<glm::vec3> pGrad;
    // The triangle's texture coordinates (read only by draws that have them).
    const TriangleTexcoords* tc = K == TexKind::TriangleUv ? &in.texcoords[&t - in.triangles] : nullptr;
    if (footprint && K == TexKind::TriangleUv) uvGrad = {tc->uvOverWdx, tc->uvOverWdy};
    const bool solidFootprint = filtersSolid(st, K);
    if ((footprint && K == TexKind::ProjectPerPixel) || solidFootprint)
        pGrad = {t, f.iw0, f.iw0 + f.diw1, f.iw0 + f.diw2, f.v[0]->object, f.v[1]->object, f.v[2]->object};
    if constexpr (K == TexKind::TriangleUv && M == TexCoordMode::Affine) {
        affineDx = (tc->uv[1] - tc->uv[0]) * t.l1x + (tc->uv[2] - tc->uv[0]) * t.l2x;
        affineDy = (tc->uv[1] - tc->uv[0]) * t.l1y + (tc->uv[2] - tc->uv[0]) * t.l2y;
    }

    const bool angular = isAngular(st.projection);

    // Subdivided: exact coordinates at screen columns that are multiples of `span`, linear between.
    int segEnd = xBegin;
    glm::vec2 segUv0{0}, segStep{0};
    int segStart = xBegin;

    for (int x = xBegin; x < xEnd; ++x) {
        const float px = float(x) + 0.5f - t.x0;
        const Bary b = f.at(t, px, py);

        glm::vec3 albedo = mat.color;
        if constexpr (K != TexKind::None) {
            glm::vec2 uv{0}, dx{0}, dy{0};
            if constexpr (K == TexKind::TriangleUv) {
                if constexpr (M == TexCoordMode::Perspective) {
                    uv = blend3(tc->uv[0], tc->uv[1], tc->uv[2], b.b1, b.b2);
                } else if constexpr (M == TexCoordMode::Affine) {
                    uv = blend3(tc->uv[0], tc->uv[1], tc->uv[2], b.l1, b.l2);
                    dx = affineDx;
                    dy = affineDy;
                } else {
                    if (x == segEnd) {
                        // Exact here and at the next multiple of span, or at the run's last pixel
                        // if that comes first (so 1/w is never extrapolated past the triangle).
                        segStart = x;
                        segEnd = (x / in.span + 1) * in.span;
                        const int last = std::min(segEnd, xEnd - 1);
                        segUv0 = blend3(tc->uv[0], tc->uv[1], tc->uv[2], b.b1, b.b2);
                        segStep = glm::vec2(0);
                        if (last > x) {
                            const Bary e = f.at(t, float(last) + 0.5f - t.x0, py);
                            const glm::vec2 segUv1 = blend3(tc->uv[0], tc->uv[1], tc->uv[2], e.b1, e.b2);
                            segStep = (segUv1 - segUv0) / float(last - segStart);
                        }
                    }
                    uv = segUv0 + segStep * float(x - segStart);
                }
                if (footprint && M != TexCoordMode::Affine) {
                    dx = uvGrad.dx(f, uv, b.invQ);
                    dy = uvGrad.dy(f, uv, b.invQ);
                }
            }
            if constexpr (K == TexKind::ProjectPerPixel || K == TexKind::Procedural) {
                const glm::vec3 p = blend3(f.v[0]->object, f.v[1]->object, f.v[2]->object, b.b1, b.b2);
                if constexpr (K == TexKind::Procedural) {
                    albedo *= solidFootprint ? evalProcedural(st.procedural, p, footprintAt(pGrad, f, p, b.invQ))
                                        : evalProcedural(st.procedural, p);
                } else {
                    const glm::vec2 raw = projectTexcoord(st.projection, p, glm::vec2(0));  // never Uv here
                    uv = raw * st.texScale + st.texOffset;  // applyScaleOffset
                    if (footprint) {
                        auto delta = [&](glm::vec3 dp) {
                            glm::vec2 d = projectTexcoord(st.projection, p + dp, glm::vec2(0)) - raw;
                            if (angular) d.x = wrapDelta(d.x);  // seam of the angular projections
                            return d * st.texScale;
                        };
                        dx = delta(pGrad.dx(f, p, b.invQ));
                        dy = delta(pGrad.dy(f, p, b.invQ));
                    }
                }
            }
            if constexpr (K != TexKind::Procedural) {
                albedo *= st.texture->sample(in.filter, uv, dx, dy, in.maxAnisotropy);
                if (uvOut) uvOut[x - xBegin] = uv;
            }
        }

        glm::vec3 diffuse, specular;
        if constexpr (S == Shading::Flat) {
            const TriangleFlat& flat = in.flats[&t - in.triangles];
            diffuse = flat.diffuse;
            specular = flat.specular;
            if (in.shadow && st.shadowed) applyShadow(in, st, f, b, diffuse, specular);
        } else if constexpr (S == Shading::Gouraud) {
            diffuse = blend3(f.v[0]->diffuse, f.v[1]->diffuse, f.v[2]->diffuse, b.b1, b.b2);
            specular = blend3(f.v[0]->specular, f.v[1]->specular, f.v[2]->specular, b.b1, b.b2);
            if (in.shadow && st.shadowed) applyShadow(in, st, f, b, diffuse, specular);
        } else {
            const glm::vec3 p = blend3(f.v[0]->world, f.v[1]->world, f.v[2]->world, b.b1, b.b2);
            const LightTerms lt = blinnPhong(in.light, mat, p, shadingNormal(st, f, b, solidFootprint ? &pGrad : nullptr));
            diffuse = lt.diffuse;
            specular = lt.specular;
            if (in.shadow && st.shadowed) applyShadow(in, st, f, b, diffuse, specular);
            if (st.vertexColors) diffuse *= blend3(f.v[0]->diffuse, f.v[1]->diffuse, f.v[2]->diffuse, b.b1, b.b2);
        }
        out[x - xBegin] = packColor(albedo * diffuse + specular);
    }
}

void normalsRun(const ShadeInputs& in, const Triangle& t, int y, int xBegin, int xEnd, std::uint32_t* out,
                glm::vec2*) {
    const DrawState& st = in.states[t.state];
    const TriangleFrame f(in, t);
    const float py = float(y) + 0.5f - t.y0;
    const bool solidFootprint = filtersSolid(st, TexKind::None);
    PerspectiveGradient<glm::vec3> pGrad;
    if (solidFootprint) pGrad = {t, f.iw0, f.iw0 + f.diw1, f.iw0 + f.diw2, f.v[0]->object, f.v[1]->object, f.v[2]->object};
    for (int x = xBegin; x < xEnd; ++x) {
        const Bary b = f.at(t, float(x) + 0.5f - t.x0, py);
        out[x - xBegin] = packColor(shadingNormal(st, f, b, solidFootprint ? &pGrad : nullptr) * 0.5f + 0.5f);
    }
}

template <Shading S, TexKind K>
ShadeRunFn byMode(TexCoordMode mode) {
    switch (mode) {
    case TexCoordMode::Affine: return &shadeRun<S, K, TexCoordMode::Affine>;
    case TexCoordMode::Subdivided: return &shadeRun<S, K, TexCoordMode::Subdivided>;
    default: return &shadeRun<S, K, TexCoordMode::Perspective>;
    }
}

template <Shading S>
ShadeRunFn byKind(TexKind kind, TexCoordMode mode) {
    switch (kind) {
    case TexKind::TriangleUv: return byMode<S, TexKind::TriangleUv>(mode);
    case TexKind::ProjectPerPixel: return &shadeRun<S, TexKind::ProjectPerPixel, TexCoordMode::Perspective>;
    case TexKind::Procedural: return &shadeRun<S, TexKind::Procedural, TexCoordMode::Perspective>;
    default: return &shadeRun<S, TexKind::None, TexCoordMode::Perspective>;
    }
}

}  // namespace

ShadeRunFn selectScalarShadeKernel(Shading shading, TexKind kind, TexCoordMode mode) {
    switch (shading) {
    case Shading::Flat: return byKind<Shading::Flat>(kind, mode);
    case Shading::Phong: return byKind<Shading::Phong>(kind, mode);
    default: return byKind<Shading::Gouraud>(kind, mode);
    }
}

ShadeRunFn selectShadeKernel(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    if (ShadeRunFn simd = selectSimdShadeKernel(shading, kind, mode, bumpPerPixel)) return simd;
    return selectScalarShadeKernel(shading, kind, mode);
}

ShadeKernel selectShadeKernels(Shading shading, TexKind kind, TexCoordMode mode, bool bumpPerPixel) {
    return {selectShadeKernel(shading, kind, mode, bumpPerPixel), selectSimdPixelsKernel(shading, kind, mode, bumpPerPixel),
            selectSimdRunsKernel(shading, kind, mode, bumpPerPixel), selectSimdLanesKernel(shading, kind, mode, bumpPerPixel),
            selectSimdExactLanesKernel(shading, kind, mode, bumpPerPixel)};
}

ShadeRunFn normalsDebugKernel() { return &normalsRun; }

namespace {

// The runs of one triangle in a tile, gathered by shadeTile: its record, batch and kernel, and a
// chain through the tile's runs (head, then next[] until -1), in raster order.
struct RunGroup {
    const ShadeInputs* in;
    const Triangle* t;
    const ShadeKernel* kernel;
    std::int16_t head, tail;
};

// A triangle big enough that its short runs (its tips, or a sliver's rows) can fill half a
// vector when taken together: an area of at least half a vector's pixels. The screen gradients
// of the barycentrics are the inverse of the edge matrix, so their determinant is 1 / (twice the
// area). A smaller triangle's runs could not fill the list's minimum and are shaded where they
// stand. (The bar was two vectors' area while the lists were sorted; grouped by a hash table
// they cost little, and on default.json the triangles between the two bars were a tenth of the
// shading, run by run in the scalar kernel.)
inline bool spansRows(const Triangle& t, int lanes) {
    const float inverseDoubleArea = std::abs(t.l1x * t.l2y - t.l2x * t.l1y);
    return inverseDoubleArea * float(lanes) <= 1.0f;
}

constexpr int kPad = 16;  // the widest vector: lists are readable up to a multiple of it

// The lists' pixels a run at a time, four lanes a store, not a pixel at a time (building the
// lists had been a tenth of shadeTile on cube500-textured).
#if defined(__SSE2__)
inline void storeu4(void* p, __m128i v) { _mm_storeu_si128(static_cast<__m128i*>(p), v); }
#endif

// Appends run's pixels to the list (xs, ys) at n. Writes up to three entries past the run (the
// lists have kPad entries of room past their pixels, and the next run or the padding overwrites them).
inline void appendRun(std::int32_t* xs, std::int32_t* ys, int n, const PixelRun& run) {
#if defined(__SSE2__)
    __m128i x = _mm_add_epi32(_mm_set1_epi32(run.x), _mm_setr_epi32(0, 1, 2, 3));
    const __m128i y = _mm_set1_epi32(run.y), four = _mm_set1_epi32(4);
    for (int i = 0; i < run.length; i += 4, x = _mm_add_epi32(x, four)) {
        storeu4(xs + n + i, x);
        storeu4(ys + n + i, y);
    }
#else
    for (int i = 0; i < run.length; ++i) xs[n + i] = run.x + i, ys[n + i] = run.y;
#endif
}

// xs[n, n + 16) and ys likewise: the list's last pixel again (ShadePixelsFn's padding).
inline void padList(std::int32_t* xs, std::int32_t* ys, int n) {
#if defined(__SSE2__)
    const __m128i x = _mm_set1_epi32(xs[n - 1]), y = _mm_set1_epi32(ys[n - 1]);
    for (int i = 0; i < 16; i += 4) storeu4(xs + n + i, x), storeu4(ys + n + i, y);
#else
    for (int i = n; i < n + 16; ++i) xs[i] = xs[n - 1], ys[i] = ys[n - 1];
#endif
}

// shadeTile's pooled pixels of small triangles of one draw state, shaded a chunk at a time by the
// state's exact kernel, each colour then stored to the tile: a chunk shaded as it fills, and the
// last one by finish.
struct ExactChunk {
    static constexpr int kSize = 64;  // a multiple of every vector's lanes
    std::uint32_t state;
    int n;
    const ShadeInputs* ins[kSize];
    const Triangle* tris[kSize];
    alignas(64) std::int32_t xs[kSize + kPad], ys[kSize + kPad];

    void add(const ShadeInputs* in, const Triangle* t, int x, int y, const ShadeKernel* kernels, const ShadeTarget& target) {
        ins[n] = in, tris[n] = t, xs[n] = x, ys[n] = y;
        if (++n == kSize) finish(kernels, target);
    }
    void finish(const ShadeKernel* kernels, const ShadeTarget& target) {
        if (n == 0) return;
        alignas(64) std::uint32_t out[kSize];
        padList(xs, ys, n);
        kernels[state].exact(ins, tris, xs, ys, n, out);
        for (int k = 0; k < n; ++k) target.color[std::size_t(ys[k]) * target.stride + std::size_t(xs[k])] = out[k];
        n = 0;
    }
};

// A tile's pooled pixels, a chunk per draw state (a tile has a few; past kMaxStates a state keeps
// the scalar kernel). slotFor finds or opens a state's chunk through a table on the state's low
// bits, then a search (a tile of sphere500 holds several spheres, each its own draw state).
struct ExactPool {
    static constexpr int kMaxStates = 32;
    ExactChunk chunks[kMaxStates];
    int count = 0;
    std::int8_t hint[64];
    ExactPool() { std::memset(hint, 0xff, sizeof hint); }
    int slotFor(std::uint32_t state) {
        std::int8_t& h = hint[state & 63];
        int e = h >= 0 && chunks[h].state == state ? h : 0;
        while (e < count && chunks[e].state != state) ++e;
        if (e == count) {
            if (count == kMaxStates) return -1;
            chunks[count].state = state, chunks[count++].n = 0;
        }
        h = std::int8_t(e);
        return e;
    }
    void finish(const ShadeKernel* kernels, const ShadeTarget& target) {
        for (int e = 0; e < count; ++e) chunks[e].finish(kernels, target);
    }
};

// Shades a tile's runs of triangles whose kernels take lists, triangle by triangle: a triangle's
// runs shorter than a vector, where they fill at least half a vector together, as one list of
// pixels; the others in one call of its kernel.
void shadeRuns(const ShadeTarget& target, const ShadeKernel* kernels, const PixelRun* runs, const std::int16_t* next,
               const RunGroup* groups, int groupCount, int shortRun, ExactPool& pool) {
    constexpr int kMaxPixels = kTileSize * kTileSize;
    const int minPixels = shortRun / 2;
    alignas(64) std::int32_t xs[kMaxPixels + kPad], ys[kMaxPixels + kPad];
    alignas(64) std::uint32_t out[kMaxPixels];
    alignas(64) glm::vec2 uv[kMaxPixels];
    alignas(64) PixelRun spans[kMaxPixels];
    const RunTarget whole{target.color, target.uv, target.stride, 0};
    for (int gi = 0; gi < groupCount; ++gi) {
        const ShadeInputs& in = *groups[gi].in;
        const Triangle& t = *groups[gi].t;
        const ShadeKernel& kernel = *groups[gi].kernel;
        int n = 0, spanCount = 0;
        for (int r = groups[gi].head; r >= 0; r = next[r]) {
            const PixelRun& run = runs[r];
            if (run.length < shortRun) {
                appendRun(xs, ys, n, run);
                n += run.length;
            } else {
                spans[spanCount++] = run;
            }
        }
        if (n > 0 && n < minPixels) {
            // Too few to fill half a vector even together: run by run, each shorter than half a
            // vector, so by the scalar kernel; or pooled with the tile's other such pixels.
            const int e = kernel.exact && exactLanesApply(in, in.states[t.state], target.uv != nullptr) ? pool.slotFor(t.state) : -1;
            for (int r = groups[gi].head; r >= 0; r = next[r]) {
                const PixelRun& run = runs[r];
                if (run.length >= shortRun) continue;
                if (e < 0) spans[spanCount++] = run;
                else
                    for (int i = 0; i < run.length; ++i) pool.chunks[e].add(&in, &t, run.x + i, run.y, kernels, target);
            }
            n = 0;
        }
        if (spanCount > 0) kernel.runs(in, t, spans, spanCount, whole);
        if (n == 0) continue;
        padList(xs, ys, n);
        // A kernel without texture coordinates (plain, procedural) writes none: those pixels
        // keep (0, 0), as in a run shaded where it stands, not what the stack held (the uv
        // debug view of default.json differed from run to run on two threads).
        if (target.uv) std::fill(uv, uv + n, glm::vec2(0));
        kernel.pixels(in, t, xs, ys, n, out, target.uv ? uv : nullptr);
        for (int k = 0; k < n; ++k) target.color[std::size_t(ys[k]) * target.stride + std::size_t(xs[k])] = out[k];
        if (target.uv)
            for (int k = 0; k < n; ++k) target.uv[std::size_t(ys[k]) * target.stride + std::size_t(xs[k])] = uv[k];
    }
}

// End of the run of equal ids that starts at x: the first index before x1 whose id differs,
// compared four at a time where SSE2 is there (the scan reads every pixel of the frame).
inline int runEnd(const std::uint32_t* ids, int x, int x1) {
    const std::uint32_t id = ids[x];
    int end = x + 1;
#if defined(__SSE2__)
    const __m128i want = _mm_set1_epi32(int(id));
    for (; end + 4 <= x1; end += 4) {
        const __m128i four = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids + end));
        const int same = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(four, want)));
        if (same != 0xf) return end + __builtin_ctz(unsigned(~same));
    }
#endif
    while (end < x1 && ids[end] == id) ++end;
    return end;
}

// How fill32 stores: through the cache, or around it (non-temporal: for pixels nothing reads
// again this frame, where a store through the cache would first read the line it writes).
enum class Stores { Cached, Streamed };

// p[x0, x1) = value, four at a time (GCC 12 at -O2 stores a std::fill of 32-bit values one by
// one, and the object ids of every run were a sixth of shadeTile on default.json). Streamed
// stores cover the 16-byte-aligned middle; the caller fences them.
template <Stores S = Stores::Cached>
inline void fill32(std::uint32_t* p, int x0, int x1, std::uint32_t value) {
    int x = x0;
#if defined(__SSE2__)
    if (S == Stores::Streamed)
        for (; x < x1 && (reinterpret_cast<std::uintptr_t>(p + x) & 15) != 0; ++x) p[x] = value;
    const __m128i v = _mm_set1_epi32(int(value));
    for (; x + 4 <= x1; x += 4) {
        if (S == Stores::Streamed) _mm_stream_si128(reinterpret_cast<__m128i*>(p + x), v);
        else _mm_storeu_si128(reinterpret_cast<__m128i*>(p + x), v);
    }
#endif
    for (; x < x1; ++x) p[x] = value;
}

// Pixels [x0, x1) of the row starting at `row`: the background colour, and no object.
inline void background(const ShadeTarget& target, std::size_t row, int x0, int x1) {
    fill32(target.color + row, x0, x1, target.background);
    fill32(reinterpret_cast<std::uint32_t*>(target.objectId) + row, x0, x1, ~0u);  // -1
}

}  // namespace

void clearEmptyTile(const ShadeTarget& target, float* depth) {
    std::uint32_t farBits;
    const float far = std::numeric_limits<float>::infinity();
    std::memcpy(&farBits, &far, sizeof far);
    for (int y = target.y0; y < target.y1; ++y) {
        const std::size_t row = std::size_t(y) * target.stride;
        fill32<Stores::Streamed>(reinterpret_cast<std::uint32_t*>(depth) + row, target.x0, target.x1, farBits);
        fill32<Stores::Streamed>(target.color + row, target.x0, target.x1, target.background);
        fill32<Stores::Streamed>(reinterpret_cast<std::uint32_t*>(target.objectId) + row, target.x0, target.x1, ~0u);
    }
#if defined(__SSE2__)
    _mm_sfence();  // streaming stores are weakly ordered: done before the tile counts as drawn
#endif
}

namespace {

// A colour's three channels in 16-bit fields of a 64-bit sum: a pixel's samples add up with one
// multiply each (eight samples of 255 are 2 040, far from a field's limit).
inline std::uint64_t spreadColor(std::uint32_t c) {
    return std::uint64_t(c & 0xff) | (std::uint64_t(c & 0xff00) << 8) | (std::uint64_t(c & 0xff0000) << 16);
}

// The edge pixels' samples by id (see shadeEdgePixels): each pixel's sum started with its
// sample-0 colour and any uncovered samples' background, and a job (id, edge pixel, samples)
// for every other triangle, in edge order. A pass over the distinct ids of a pixel (two, mostly),
// each found with one compare of its samples, not a compare of every pair. Returns the jobs.
template <int S>
int gatherEdgeJobs(const ShadeTarget& target, const SampleTile& tile, const std::uint16_t* edges, int count,
                   std::uint64_t* jobs, std::uint64_t* sums) {
    const std::uint64_t background = spreadColor(target.background);
    int n = 0;
    for (int e = 0; e < count; ++e) {
        const int local = edges[e];
        const std::size_t at = std::size_t(target.y0 + local / kTileSize) * target.stride + std::size_t(target.x0 + local % kTileSize);
        const std::uint32_t* ids = tile.triangleId + std::size_t(local) * S;
#if defined(__SSE2__)
        __m128i four[S / 4];
        for (int q = 0; q < S / 4; ++q) four[q] = _mm_loadu_si128(reinterpret_cast<const __m128i*>(ids + 4 * q));
#endif
        unsigned remaining = (1u << S) - 1;
        std::uint64_t sum = 0;
        for (bool first = true; remaining != 0; first = false) {
            const std::uint32_t id = ids[__builtin_ctz(remaining)];
            // The samples not yet grouped that hold id: every earlier one with id was grouped with it.
            unsigned mask = 0;
#if defined(__SSE2__)
            const __m128i want = _mm_set1_epi32(int(id));
            for (int q = 0; q < S / 4; ++q)
                mask |= unsigned(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(four[q], want)))) << (4 * q);
#else
            for (int r = 0; r < S; ++r) mask |= unsigned(ids[r] == id) << r;
#endif
            mask &= remaining;
            remaining &= ~mask;
            const std::uint32_t k = std::uint32_t(__builtin_popcount(mask));
            if (first) sum += k * spreadColor(target.color[at]);
            else if (id == kNoTriangle) sum += k * background;
            else jobs[n++] = std::uint64_t(id) << 32 | std::uint64_t(e) << 4 | k;
        }
        sums[e] = sum;
    }
    return n;
}

// The jobs grouped by triangle into `grouped`, each triangle's in edge order (as a sort by key
// put them; the triangles in the order they first appear): an open-addressed table from id to
// group (a slot holds id << 32 | group + 1, 0 when empty, and all are empty between calls: the
// slots used are cleared after, not the whole table before, which had cost 8 M Ir a frame), the
// groups counted, then placed. Returns the group count; starts[g] is where group g begins,
// starts[groups] the end.
int groupEdgeJobs(const std::uint64_t* jobs, int count, const EdgeScratch& scratch) {
    int bits = 1;
    while ((1 << bits) < 2 * count) ++bits;
    const std::uint32_t slotMask = (1u << bits) - 1;
    std::uint64_t* slotOf = scratch.grouped;  // each group's slot, until the jobs are placed there
    std::uint32_t groups = 0;
    for (int j = 0; j < count; ++j) {
        const std::uint32_t id = std::uint32_t(jobs[j] >> 32);
        std::uint32_t slot = (id * 0x9e3779b1u) >> (32 - bits);
        while (scratch.slots[slot] != 0 && std::uint32_t(scratch.slots[slot] >> 32) != id) slot = (slot + 1) & slotMask;
        if (scratch.slots[slot] == 0) {
            scratch.slots[slot] = std::uint64_t(id) << 32 | (groups + 1);
            slotOf[groups] = slot;
            scratch.starts[groups++] = 0;
        }
        const std::uint32_t g = std::uint32_t(scratch.slots[slot]) - 1;
        scratch.group[j] = g;
        ++scratch.starts[g];
    }
    for (std::uint32_t g = 0; g < groups; ++g) scratch.slots[slotOf[g]] = 0;
    std::uint32_t at = 0;
    for (std::uint32_t g = 0; g < groups; ++g) {
        const std::uint32_t size = scratch.starts[g];
        scratch.starts[g] = at;
        at += size;
    }
    for (int j = 0; j < count; ++j) scratch.grouped[scratch.starts[scratch.group[j]]++] = jobs[j];
    // Each start has moved to its group's end: shift them back by one group.
    for (std::uint32_t g = groups; g > 0; --g) scratch.starts[g] = scratch.starts[g - 1];
    scratch.starts[0] = 0;
    return int(groups);
}

}  // namespace

std::size_t shadeEdgePixels(const ShadeInputs* inputs, int batchShift, const ShadeKernel* kernels,
                            const ShadeTarget& target, const SampleTile& tile, int samples, const std::uint16_t* edges,
                            int count, const EdgeScratch& scratch) {
    constexpr int kPad = 16;  // the widest vector: lists are readable up to a multiple of it
    constexpr int kMaxPixels = kTileSize * kTileSize;
    const std::uint32_t localMask = (1u << batchShift) - 1;
    // Each edge pixel's samples by id: sample 0's triangle (or the background) was shaded at the
    // centre by shadeTile, and the pixel holds its colour; every other triangle is a job, grouped
    // so that a triangle's pixels are shaded together, and then the triangles of a draw state
    // whose kernel takes a triangle a lane (sphere500's lists were 3.2 pixels long, and a vector
    // kernel's set-up and empty lanes were most of their cost). (Sorting the keys had cost a tenth
    // of the edges' shading on sphere500-textured; the group order changes no pixel, as each
    // pixel's sum is of integers and each lane's colour is the one its triangle's list gives.)
    const int jobs = samples == 8 ? gatherEdgeJobs<8>(target, tile, edges, count, scratch.jobs, scratch.sums)
                                  : gatherEdgeJobs<4>(target, tile, edges, count, scratch.jobs, scratch.sums);
    const int groups = groupEdgeJobs(scratch.jobs, jobs, scratch);
    alignas(64) std::int32_t xs[kMaxPixels + kPad], ys[kMaxPixels + kPad];
    alignas(64) std::uint32_t out[kMaxPixels];
    const auto place = [&](std::uint64_t job, int k) {
        const int local = edges[(job >> 4) & 0xfff];
        xs[k] = target.x0 + local % kTileSize;
        ys[k] = target.y0 + local / kTileSize;
    };
    const auto add = [&](std::uint64_t job, std::uint32_t colour) {
        scratch.sums[(job >> 4) & 0xfff] += (job & 15) * spreadColor(colour);
    };
    // The triangles whose kernel shades a triangle a lane, chained by draw state (a tile holds a
    // few): stateHead[s] the first group of the tile's s-th state, next[g] the group after g. Only
    // those with fewer jobs than a vector has lanes: a longer list fills its vectors alone, and a
    // lane's gathered constants cost more than its triangle's set-up shared by the list
    // (default.json at msaa 4, whose edge lists are mostly long: shadeEdges 44.5 M Ir a frame a
    // triangle a list, 46.0 M with every triangle in lanes; callgrind, AVX2).
    static const int laneLimit = simdShortRun();
    constexpr int kMaxStates = 32;
    std::uint32_t states[kMaxStates];
    int stateHead[kMaxStates], stateTail[kMaxStates], stateCount = 0;
    std::uint32_t* next = scratch.group;  // free once the jobs are grouped
    for (int g = 0; g < groups; ++g) {
        const std::uint64_t* job = scratch.grouped + scratch.starts[g];
        const int n = int(scratch.starts[g + 1] - scratch.starts[g]);
        const std::uint32_t id = std::uint32_t(job[0] >> 32);
        const ShadeInputs& in = inputs[id >> batchShift];
        const Triangle& t = in.triangles[id & localMask];
        const ShadeKernel& kernel = kernels[t.state];
        if (kernel.lanes && n < laneLimit) {
            int s = 0;
            while (s < stateCount && states[s] != t.state) ++s;
            if (s < kMaxStates) {
                if (s == stateCount) states[stateCount++] = t.state, stateHead[s] = g;
                else next[stateTail[s]] = std::uint32_t(g);
                stateTail[s] = g;
                next[g] = ~0u;
                continue;
            }
        }
        for (int k = 0; k < n; ++k) place(job[k], k);
        if (kernel.pixels) {
            for (int k = n; k < n + kPad; ++k) xs[k] = xs[n - 1], ys[k] = ys[n - 1];
            kernel.pixels(in, t, xs, ys, n, out, nullptr);
        } else {
            for (int k = 0; k < n; ++k) kernel.run(in, t, ys[k], xs[k], xs[k] + 1, out + k, nullptr);
        }
        for (int k = 0; k < n; ++k) add(job[k], out[k]);
    }
    // Each state's jobs, a triangle a lane, in chunks of kLaneChunk.
    constexpr int kLaneChunk = 1024;
    const ShadeInputs* laneInputs[kLaneChunk];
    const Triangle* laneTriangles[kLaneChunk];
    std::uint64_t laneJobs[kLaneChunk];
    for (int s = 0; s < stateCount; ++s) {
        const ShadeLanesFn lanes = kernels[states[s]].lanes;
        int n = 0;
        const auto flush = [&] {
            for (int k = n; k < n + kPad; ++k) xs[k] = xs[n - 1], ys[k] = ys[n - 1];
            lanes(laneInputs, laneTriangles, xs, ys, n, out);
            for (int k = 0; k < n; ++k) add(laneJobs[k], out[k]);
            n = 0;
        };
        for (std::uint32_t g = std::uint32_t(stateHead[s]); g != ~0u; g = next[g]) {
            const std::uint64_t* job = scratch.grouped + scratch.starts[g];
            const int count = int(scratch.starts[g + 1] - scratch.starts[g]);
            const std::uint32_t id = std::uint32_t(job[0] >> 32);
            const ShadeInputs& in = inputs[id >> batchShift];
            const Triangle& t = in.triangles[id & localMask];
            for (int k = 0; k < count; ++k) {
                if (n == kLaneChunk) flush();
                laneInputs[n] = &in;
                laneTriangles[n] = &t;
                laneJobs[n] = job[k];
                place(job[k], n++);
            }
        }
        if (n > 0) flush();
    }
    // The resolve: each pixel the rounded mean of its samples (a count of 4 or 8: a shift).
    const std::uint64_t half = std::uint64_t(samples) / 2;
    const int shift = __builtin_ctz(unsigned(samples));
    for (int e = 0; e < count; ++e) {
        const int local = edges[e];
        const std::uint64_t sum = scratch.sums[e];
        const auto channel = [&](int f) { return std::uint32_t((((sum >> (16 * f)) & 0xffff) + half) >> shift); };
        target.color[std::size_t(target.y0 + local / kTileSize) * target.stride + std::size_t(target.x0 + local % kTileSize)] =
            channel(0) | (channel(1) << 8) | (channel(2) << 16) | 0xff000000u;
    }
    return std::size_t(jobs);
}

namespace {


}  // namespace

std::size_t shadeTile(const ShadeInputs* inputs, int batchShift, const ShadeKernel* kernels, const ShadeTarget& target) {
    static const int shortRun = simdShortRun();
    constexpr int kMaxPixels = kTileSize * kTileSize;
    const std::uint32_t localMask = (1u << batchShift) - 1;
    // What a run needs of its triangle, for the triangles met last: a direct-mapped cache by id, so
    // that a triangle's runs on the rows after its first one skip the lookups of its record, kernel
    // and object and the table of groups (those had been a third of shadeTile on cube500-textured).
    // group is the triangle's RunGroup, or -1 where its runs are shaded where they stand.
    // exact is the triangle's draw's slot among exactStates where its short runs go to the exact
    // lanes kernel, else -1.
    struct Seen {
        std::uint32_t id, object;
        int group, exact;
        const ShadeInputs* in;
        const Triangle* t;
        const ShadeKernel* kernel;
    };
    constexpr int kSeen = 64;
    Seen seen[kSeen];
    for (Seen& c : seen) c.id = kNoTriangle;
    // The groups of the runs of triangles whose kernels take lists, in the order first met; an
    // open-addressed table from id to group for a triangle that the cache let go.
    alignas(64) PixelRun runs[kMaxPixels];
    alignas(64) std::int16_t next[kMaxPixels];
    alignas(64) RunGroup groups[kMaxPixels];
    alignas(64) std::uint32_t groupIds[kMaxPixels];
    // The table is the thread's, empty (-1) between tiles: the slots a tile fills are emptied after
    // it (emptying all 8 192 per tile had cost sphere500-textured 2.7 M Ir a frame).
    constexpr int kSlots = 2 * kMaxPixels;
    struct SlotTable {
        std::int16_t slot[kSlots];
        SlotTable() { std::fill(slot, slot + kSlots, std::int16_t(-1)); }
    };
    static thread_local SlotTable table;
    std::int16_t* const slots = table.slot;
    alignas(64) std::int16_t groupSlot[kMaxPixels];
    int runCount = 0, groupCount = 0;
    // The pixels of small triangles' runs shorter than half a vector, which the run kernel gives
    // the scalar kernel one at a time: pooled by draw state (a tile has a few) and shaded a
    // triangle a lane by the exact kernel, the scalar kernel's bits (sphere500-textured: 3-pixel
    // triangles, whose scalar shading had been the largest part of the shade stage).
    const int exactBelow = shortRun / 2;
    ExactPool pool;
    std::size_t shaded = 0;
    for (int y = target.y0; y < target.y1; ++y) {
        const std::size_t row = std::size_t(y) * target.stride;
        const std::uint32_t* ids = target.triangleId + row;
        int x = target.x0;
        while (x < target.x1) {
            const std::uint32_t id = ids[x];
            const int end = runEnd(ids, x, target.x1);
            if (id == kNoTriangle) {
                background(target, row, x, end);
                x = end;
                continue;
            }
            Seen& c = seen[id & (kSeen - 1)];
            if (c.id != id) {
                const ShadeInputs& in = inputs[id >> batchShift];
                const Triangle& t = in.triangles[id & localMask];
                const ShadeKernel& kernel = kernels[t.state];
                const DrawState& st = in.states[t.state];
                c = {id, std::uint32_t(st.objectIndex), -1, -1, &in, &t, &kernel};
                // The kernels' first read of a textured triangle's coordinates had missed the
                // cache (a third of the exact lanes kernel's time on sphere500-textured): asked
                // for here, a chunk of the pool or the tile's scan before the kernel reads them.
                if (in.texcoords) {
                    const char* tc = reinterpret_cast<const char*>(in.texcoords + (id & localMask));
                    __builtin_prefetch(tc);
                    __builtin_prefetch(tc + sizeof(TriangleTexcoords) - 1);
                }
                // A triangle too small to fill a list has a run or two in the tile: shaded where
                // it stands, not grouped (sphere500-textured: 6 % slower grouped).
                if (kernel.pixels && spansRows(t, shortRun)) {
                    int slot = int((id * 0x9e3779b1u) >> 7) & (kSlots - 1);
                    while (slots[slot] >= 0 && groupIds[slots[slot]] != id) slot = (slot + 1) & (kSlots - 1);
                    if (slots[slot] < 0) {
                        slots[slot] = std::int16_t(groupCount);
                        groupSlot[groupCount] = std::int16_t(slot);
                        groupIds[groupCount] = id;
                        groups[groupCount++] = {&in, &t, &kernel, -1, -1};
                    }
                    c.group = slots[slot];
                } else if (kernel.exact && exactLanesApply(in, st, target.uv != nullptr)) {
                    c.exact = pool.slotFor(t.state);
                }
            }
            if (c.group >= 0) {
                RunGroup& g = groups[c.group];
                runs[runCount] = {std::uint16_t(y), std::uint16_t(x), std::uint16_t(end - x)};
                next[runCount] = -1;
                if (g.head < 0) g.head = std::int16_t(runCount);
                else next[g.tail] = std::int16_t(runCount);
                g.tail = std::int16_t(runCount++);
            } else if (c.exact >= 0 && end - x < exactBelow) {
                for (int i = x; i < end; ++i) pool.chunks[c.exact].add(c.in, c.t, i, y, kernels, target);
            } else {
                c.kernel->run(*c.in, *c.t, y, x, end, target.color + row + x, target.uv ? target.uv + row + x : nullptr);
            }
            fill32(reinterpret_cast<std::uint32_t*>(target.objectId) + row, x, end, c.object);
            shaded += std::size_t(end - x);
            x = end;
        }
    }
    for (int g = 0; g < groupCount; ++g) slots[groupSlot[g]] = -1;
    if (groupCount > 0) shadeRuns(target, kernels, runs, next, groups, groupCount, shortRun, pool);
    pool.finish(kernels, target);
    return shaded;
}

}  // namespace texview
