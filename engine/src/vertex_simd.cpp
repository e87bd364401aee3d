// The vertex stage in vectors (vertex_simd.h). Vertices are read and written lane by lane (the
// mesh and the batch's vertex arrays are arrays of structures); the arithmetic runs in vectors.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "vertex_simd.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>

#include "clip.h"
#include "lighting_simd-inl.h"
#include "raster.h"
#include "vertex_simd.h"

#include <algorithm>
#include <cstddef>

HWY_BEFORE_NAMESPACE();
namespace texview {
namespace HWY_NAMESPACE {

// glm's mat4 * vec4 with w = 1: (m0 x + m1 y) + (m2 z + m3 * 1), m3 * 1 being m3 exactly.
struct Affine {
    V m[4][4];
    Affine(D d, const glm::mat4& a) {
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = hn::Set(d, a[c][r]);
    }
    HWY_INLINE V row(int r, V x, V y, V z) const {
        return hn::Add(hn::Add(hn::Mul(m[0][r], x), hn::Mul(m[1][r], y)), hn::Add(hn::Mul(m[2][r], z), m[3][r]));
    }
};

void transformPositionsT(const glm::mat4& clipFromObject, const glm::mat4& worldFromObject, const glm::vec3* positions,
                         std::size_t n, TransformedVertex* out, unsigned* outcodes, const SnapTarget& snap) {
    const D d;
    const DI di;
    const std::size_t lanes = hn::Lanes(d);
    const Affine clip(d, clipFromObject), world(d, worldFromObject);
    const V guard = hn::Set(d, kGuardBand), zero = hn::Zero(d);
    const V half = hn::Set(d, 0.5f), one = hn::Set(d, 1.0f), sub = hn::Set(d, float(kSubpixelOne));
    const V width = hn::Set(d, snap.width), height = hn::Set(d, snap.height);
    HWY_ALIGN std::int32_t fx[kMaxLanes], fy[kMaxLanes];
    HWY_ALIGN float pad[3 * kMaxLanes] = {};
    HWY_ALIGN float c[4][kMaxLanes], w[3][kMaxLanes];
    HWY_ALIGN std::int32_t codes[kMaxLanes];
    for (std::size_t i = 0; i < n; i += lanes) {
        const std::size_t count = std::min(lanes, n - i);
        const float* src = &positions[i].x;
        if (count < lanes) {
            std::copy(src, src + 3 * count, pad);
            src = pad;
        }
        V px, py, pz;
        hn::LoadInterleaved3(d, src, px, py, pz);
        const V cx = clip.row(0, px, py, pz), cy = clip.row(1, px, py, pz);
        const V cz = clip.row(2, px, py, pz), cw = clip.row(3, px, py, pz);
        // outcode (clip.cpp): the signed distance to each plane, < 0 outside.
        const V gw = hn::Mul(guard, cw);
        const auto bit = [&](V dist, unsigned plane) {
            return hn::IfThenElseZero(hn::RebindMask(di, hn::Lt(dist, zero)), hn::Set(di, std::int32_t(plane)));
        };
        const VI code = hn::Or(hn::Or(hn::Or(bit(hn::Add(cz, cw), kClipNear), bit(hn::Sub(cw, cz), kClipFar)),
                                      hn::Or(bit(hn::Add(cx, gw), kClipLeft), bit(hn::Sub(gw, cx), kClipRight))),
                               hn::Or(bit(hn::Add(cy, gw), kClipBottom), bit(hn::Sub(gw, cy), kClipTop)));
        hn::Store(cx, d, c[0]);
        hn::Store(cy, d, c[1]);
        hn::Store(cz, d, c[2]);
        hn::Store(cw, d, c[3]);
        hn::Store(world.row(0, px, py, pz), d, w[0]);
        hn::Store(world.row(1, px, py, pz), d, w[1]);
        hn::Store(world.row(2, px, py, pz), d, w[2]);
        hn::Store(code, di, codes);
        if (snap.fixed) {
            // toScreen as shadeVerticesT computes it, then toFixed as setupTrianglesT does.
            const V invW = hn::Div(one, cw);
            const V x = hn::Mul(hn::Add(hn::Mul(hn::Mul(cx, invW), half), half), width);
            const V y = hn::Mul(hn::Sub(half, hn::Mul(hn::Mul(cy, invW), half)), height);
            hn::Store(hn::NearestInt(hn::Mul(x, sub)), di, fx);
            hn::Store(hn::NearestInt(hn::Mul(y, sub)), di, fy);
            for (std::size_t j = 0; j < count; ++j) {
                snap.fixed[2 * (i + j)] = fx[j];
                snap.fixed[2 * (i + j) + 1] = fy[j];
            }
        }
        for (std::size_t j = 0; j < count; ++j) {
            TransformedVertex& v = out[i + j];
            v.clip = {c[0][j], c[1][j], c[2][j], c[3][j]};
            v.world = {w[0][j], w[1][j], w[2][j]};
            outcodes[i + j] = unsigned(codes[j]);
        }
    }
}

// triangleSurvives (vertex.cpp) for a vector of triangles: outcodes and world positions gathered
// by vertex index, glm's cross and dot in their order.
std::size_t cullTrianglesT(const std::uint32_t* indices, std::size_t nt, const TransformedVertex* tv,
                           const unsigned* outcodes, std::uint32_t vertexBase, glm::vec3 eye, float outward,
                           bool closed, std::uint32_t firstId, std::uint32_t* survivors, const SmallTriangles& small) {
    const D d;
    const DI di;
    const hn::RebindToUnsigned<D> du;
    const std::size_t lanes = hn::Lanes(d);
    static_assert(sizeof(TransformedVertex) == 7 * sizeof(float) && offsetof(TransformedVertex, world) == 16,
                  "world x, y, z are floats 4, 5 and 6 of each vertex");
    const float* base = reinterpret_cast<const float*>(tv);
    const std::int32_t* codes = reinterpret_cast<const std::int32_t*>(outcodes);
    const V out = hn::Set(d, outward), zero = hn::Zero(d);
    const V3 e = set3(d, eye);
    const VI seven = hn::Set(di, 7), zeroI = hn::Zero(di);
    HWY_ALIGN std::uint32_t pad[3 * kMaxLanes];
    std::size_t kept = 0;
    for (std::size_t k = 0; k < nt; k += lanes) {
        const std::size_t count = std::min(lanes, nt - k);
        const std::uint32_t* src = indices + 3 * k;
        if (count < lanes) {  // spare lanes repeat the last triangle and are never kept
            for (std::size_t j = 0; j < lanes; ++j)
                for (int i = 0; i < 3; ++i) pad[3 * j + std::size_t(i)] = src[3 * std::min(j, count - 1) + std::size_t(i)];
            src = pad;
        }
        hn::Vec<decltype(du)> u0, u1, u2;
        hn::LoadInterleaved3(du, src, u0, u1, u2);
        const auto first = hn::Set(du, vertexBase);  // tv and outcodes hold the vertices from vertexBase on
        const VI i0 = hn::BitCast(di, hn::Sub(u0, first)), i1 = hn::BitCast(di, hn::Sub(u1, first));
        const VI i2 = hn::BitCast(di, hn::Sub(u2, first));
        const VI code0 = hn::GatherIndex(di, codes, i0), code1 = hn::GatherIndex(di, codes, i1);
        const VI code2 = hn::GatherIndex(di, codes, i2);
        const VI allOut = hn::And(hn::And(code0, code1), code2);
        auto keep = hn::RebindMask(d, hn::Eq(allOut, zeroI));
        if (small.fixed) {
            // setupRasterTriangle's first test, on the snapped vertices of a triangle inside the
            // frustum: no pixel centre (or sample within the margin) in its bounding box, no
            // record. Dropped here, it costs no vertex shading and no setup.
            const auto inside = hn::Eq(hn::Or(hn::Or(code0, code1), code2), zeroI);
            const VI two = hn::Set(di, 2), oneI = hn::Set(di, 1);
            const VI x0 = hn::GatherIndex(di, small.fixed, hn::Mul(i0, two));
            const VI x1 = hn::GatherIndex(di, small.fixed, hn::Mul(i1, two));
            const VI x2 = hn::GatherIndex(di, small.fixed, hn::Mul(i2, two));
            const VI y0 = hn::GatherIndex(di, small.fixed, hn::Add(hn::Mul(i0, two), oneI));
            const VI y1 = hn::GatherIndex(di, small.fixed, hn::Add(hn::Mul(i1, two), oneI));
            const VI y2 = hn::GatherIndex(di, small.fixed, hn::Add(hn::Mul(i2, two), oneI));
            const VI loHalf = hn::Set(di, kSubpixelOne / 2 + small.margin), hiHalf = hn::Set(di, kSubpixelOne / 2 - small.margin);
            const VI roundUp = hn::Set(di, kSubpixelOne - 1);
            const auto lo = [&](VI a) HWY_ATTR { return hn::ShiftRight<kSubpixelBits>(hn::Add(hn::Sub(a, loHalf), roundUp)); };
            const auto hi = [&](VI a) HWY_ATTR { return hn::ShiftRight<kSubpixelBits>(hn::Sub(a, hiHalf)); };
            const VI xLo = hn::Min(hn::Min(x0, x1), x2), xHi = hn::Max(hn::Max(x0, x1), x2);
            const VI yLo = hn::Min(hn::Min(y0, y1), y2), yHi = hn::Max(hn::Max(y0, y1), y2);
            const VI minX = hn::Max(zeroI, lo(xLo)), minY = hn::Max(zeroI, lo(yLo));
            const VI maxX = hn::Min(hn::Set(di, small.width - 1), hi(xHi));
            const VI maxY = hn::Min(hn::Set(di, small.height - 1), hi(yHi));
            auto empty = hn::And(inside, hn::Or(hn::Gt(minX, maxX), hn::Gt(minY, maxY)));
            if (small.centres) {
                // One pixel centre in the box of a triangle under two pixels across (so under 512
                // fixed-point units, which keeps every product below 2^20: exact in 32 bits): the
                // rasterizer's edge functions at that centre, wound as setup winds it, with the
                // top-left rule. Outside any of them (or no area), the triangle covers nothing.
                const VI two = hn::Set(di, 2 * kSubpixelOne);
                const auto one = hn::And(hn::And(hn::Eq(minX, maxX), hn::Eq(minY, maxY)),
                                         hn::And(hn::Lt(hn::Sub(xHi, xLo), two), hn::Lt(hn::Sub(yHi, yLo), two)));
                const VI centre = hn::Set(di, kSubpixelOne / 2);
                const VI px = hn::Sub(hn::Add(hn::ShiftLeft<kSubpixelBits>(minX), centre), x0);
                const VI py = hn::Sub(hn::Add(hn::ShiftLeft<kSubpixelBits>(minY), centre), y0);
                VI ax = hn::Sub(x1, x0), ay = hn::Sub(y1, y0), bx = hn::Sub(x2, x0), by = hn::Sub(y2, y0);
                const VI area = hn::Sub(hn::Mul(ax, by), hn::Mul(ay, bx));
                const auto flip = hn::Lt(area, zeroI);
                const VI tx = hn::IfThenElse(flip, bx, ax), ty = hn::IfThenElse(flip, by, ay);
                bx = hn::IfThenElse(flip, ax, bx), by = hn::IfThenElse(flip, ay, by);
                ax = tx, ay = ty;
                // Edge from (fx, fy) to (gx, gy): dx (P.y - f.y) - dy (P.x - f.x), less 1 unless top or left.
                const auto edge = [&](VI fx, VI fy, VI gx, VI gy) HWY_ATTR {
                    const VI dx = hn::Sub(gx, fx), dy = hn::Sub(gy, fy);
                    const auto topLeft = hn::Or(hn::And(hn::Eq(dy, zeroI), hn::Gt(dx, zeroI)), hn::Lt(dy, zeroI));
                    const VI e = hn::Sub(hn::Mul(dx, hn::Sub(py, fy)), hn::Mul(dy, hn::Sub(px, fx)));
                    return hn::Sub(e, hn::IfThenZeroElse(topLeft, oneI));
                };
                const VI e0 = edge(ax, ay, bx, by), e1 = edge(bx, by, zeroI, zeroI), e2 = edge(zeroI, zeroI, ax, ay);
                const auto covered = hn::And(hn::Ne(area, zeroI), hn::Eq(hn::ShiftRight<31>(hn::Or(hn::Or(e0, e1), e2)), zeroI));
                empty = hn::Or(empty, hn::And(inside, hn::AndNot(covered, one)));
            }
            keep = hn::AndNot(hn::RebindMask(d, empty), keep);
        }
        if (closed) {
            const auto world = [&](VI i) HWY_ATTR {
                const VI at = hn::Add(hn::Mul(i, seven), hn::Set(di, 4));
                return V3{hn::GatherIndex(d, base, at), hn::GatherIndex(d, base, hn::Add(at, hn::Set(di, 1))),
                          hn::GatherIndex(d, base, hn::Add(at, hn::Set(di, 2)))};
            };
            const V3 w0 = world(i0), w1 = world(i1), w2 = world(i2);
            const V3 a = {hn::Sub(w1.x, w0.x), hn::Sub(w1.y, w0.y), hn::Sub(w1.z, w0.z)};
            const V3 b = {hn::Sub(w2.x, w0.x), hn::Sub(w2.y, w0.y), hn::Sub(w2.z, w0.z)};
            // glm::cross(a, b) * outward, then glm::dot(face, eye - w0) as (x + y) + z.
            const V fx = hn::Mul(hn::Sub(hn::Mul(a.y, b.z), hn::Mul(b.y, a.z)), out);
            const V fy = hn::Mul(hn::Sub(hn::Mul(a.z, b.x), hn::Mul(b.z, a.x)), out);
            const V fz = hn::Mul(hn::Sub(hn::Mul(a.x, b.y), hn::Mul(b.x, a.y)), out);
            const V dot = hn::Add(hn::Add(hn::Mul(fx, hn::Sub(e.x, w0.x)), hn::Mul(fy, hn::Sub(e.y, w0.y))),
                                  hn::Mul(fz, hn::Sub(e.z, w0.z)));
            keep = hn::AndNot(hn::Le(dot, zero), keep);  // NaN faces survive, as in the scalar test
        }
        keep = hn::And(keep, hn::FirstN(d, count));
        const auto id = hn::Add(hn::Iota(du, 0), hn::Set(du, firstId + std::uint32_t(k)));
        kept += hn::CompressStore(id, hn::RebindMask(du, keep), du, survivors + kept);
    }
    return kept;
}

void shadeVerticesT(const VertexShadeInputs& in, const std::uint32_t* list, std::size_t n, const TransformedVertex* tv,
                    std::uint32_t vertexBase, Varyings* var, ScreenVertex* screen) {
    const D d;
    const std::size_t lanes = hn::Lanes(d);
    const glm::mat3& m = in.normalFromObject;
    V nm[3][3];
    for (int col = 0; col < 3; ++col)
        for (int r = 0; r < 3; ++r) nm[col][r] = hn::Set(d, m[col][r]);
    const V side = hn::Set(d, in.side), half = hn::Set(d, 0.5f), one = hn::Set(d, 1.0f);
    const V width = hn::Set(d, in.width), height = hn::Set(d, in.height);
    // In: object normal, world position, clip x y z w. Out: normal, D, S, screen x y z 1/w.
    HWY_ALIGN float a[13][kMaxLanes];
    for (std::size_t k = 0; k < n; k += lanes) {
        const std::size_t count = std::min(lanes, n - k);
        for (std::size_t j = 0; j < lanes; ++j) {
            const std::uint32_t i = list[k + std::min(j, count - 1)];  // spare lanes repeat the last
            const glm::vec3 nrm = in.normals[i], p = tv[i - vertexBase].world;
            const glm::vec4 c = tv[i - vertexBase].clip;
            a[0][j] = nrm.x, a[1][j] = nrm.y, a[2][j] = nrm.z;
            a[3][j] = p.x, a[4][j] = p.y, a[5][j] = p.z;
            a[6][j] = c.x, a[7][j] = c.y, a[8][j] = c.z, a[9][j] = c.w;
        }
        const V nx = hn::Load(d, a[0]), ny = hn::Load(d, a[1]), nz = hn::Load(d, a[2]);
        // glm::normalize(normalFromObject * n) * side, mat3 * vec3 being (m0 x + m1 y) + m2 z.
        const auto row = [&](int r) HWY_ATTR {
            return hn::Add(hn::Add(hn::Mul(nm[0][r], nx), hn::Mul(nm[1][r], ny)), hn::Mul(nm[2][r], nz));
        };
        V3 normal = normalize3(d, {row(0), row(1), row(2)});
        normal = {hn::Mul(normal.x, side), hn::Mul(normal.y, side), hn::Mul(normal.z, side)};
        V3 diffuse = {hn::Zero(d), hn::Zero(d), hn::Zero(d)}, specular = diffuse;
        if (in.gouraud) {
            const V3 p = {hn::Load(d, a[3]), hn::Load(d, a[4]), hn::Load(d, a[5])};
            blinnPhong<Arith::Exact>(d, in.light, in.material, p, normal, diffuse, specular);
        }
        // toScreen (pipeline.h): invW = 1 / w, ndc = clip * invW, then the viewport.
        const V invW = hn::Div(one, hn::Load(d, a[9]));
        const V ndcX = hn::Mul(hn::Load(d, a[6]), invW), ndcY = hn::Mul(hn::Load(d, a[7]), invW);
        const V ndcZ = hn::Mul(hn::Load(d, a[8]), invW);
        hn::Store(hn::Mul(hn::Add(hn::Mul(ndcX, half), half), width), d, a[9]);
        hn::Store(hn::Mul(hn::Sub(half, hn::Mul(ndcY, half)), height), d, a[10]);
        hn::Store(hn::Add(hn::Mul(ndcZ, half), half), d, a[11]);
        hn::Store(invW, d, a[12]);
        hn::Store(normal.x, d, a[0]);
        hn::Store(normal.y, d, a[1]);
        hn::Store(normal.z, d, a[2]);
        hn::Store(diffuse.x, d, a[3]);
        hn::Store(diffuse.y, d, a[4]);
        hn::Store(diffuse.z, d, a[5]);
        hn::Store(specular.x, d, a[6]);
        hn::Store(specular.y, d, a[7]);
        hn::Store(specular.z, d, a[8]);
        for (std::size_t j = 0; j < count; ++j) {
            const std::uint32_t i = list[k + j];
            Varyings& v = var[k + j];
            v.world = tv[i - vertexBase].world;
            v.normal = {a[0][j], a[1][j], a[2][j]};
            v.object = in.positions[i];
            v.uv = in.uvs[i];
            v.diffuse = {a[3][j], a[4][j], a[5][j]};
            v.specular = {a[6][j], a[7][j], a[8][j]};
            screen[k + j] = {a[9][j], a[10][j], a[11][j], a[12][j]};
        }
    }
}

}  // namespace HWY_NAMESPACE
}  // namespace texview
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace texview {

HWY_EXPORT(transformPositionsT);
HWY_EXPORT(shadeVerticesT);
HWY_EXPORT(cullTrianglesT);

std::size_t cullTrianglesSimd(const std::uint32_t* indices, std::size_t nt, const TransformedVertex* tv,
                              const unsigned* outcodes, std::uint32_t vertexBase, glm::vec3 eye, float outward,
                              bool closed, std::uint32_t firstId, std::uint32_t* survivors, const SmallTriangles& small) {
    return HWY_DYNAMIC_DISPATCH(cullTrianglesT)(indices, nt, tv, outcodes, vertexBase, eye, outward, closed, firstId,
                                                survivors, small);
}

void transformPositionsSimd(const glm::mat4& clipFromObject, const glm::mat4& worldFromObject,
                            const glm::vec3* positions, std::size_t n, TransformedVertex* out, unsigned* outcodes,
                            const SnapTarget& snap) {
    HWY_DYNAMIC_DISPATCH(transformPositionsT)(clipFromObject, worldFromObject, positions, n, out, outcodes, snap);
}

void shadeVerticesSimd(const VertexShadeInputs& in, const std::uint32_t* list, std::size_t n,
                       const TransformedVertex* tv, std::uint32_t vertexBase, Varyings* var, ScreenVertex* screen) {
    HWY_DYNAMIC_DISPATCH(shadeVerticesT)(in, list, n, tv, vertexBase, var, screen);
}

}  // namespace texview
#endif  // HWY_ONCE
