#include "setup.h"

#include "clip.h"
#include "lighting.h"
#include "texcoord.h"
#include "vertex.h"
#include "vertex_simd.h"

#include <algorithm>

namespace texview {

void Batch::reset(std::size_t tiles) {
    screen.clear();
    varyings.clear();
    triangles.clear();
    rasterTriangles.clear();
    texcoords.clear();
    flats.clear();
    binEntries.clear();
    binIds.clear();
    binStart.assign(tiles + 1, 0);  // every bin empty until finishBins
    runs.clear();
}

void Batch::finishBins() {
    const std::size_t tiles = binStart.size() - 1;
    std::fill(binStart.begin(), binStart.end(), 0u);
    for (const std::uint64_t e : binEntries) ++binStart[std::size_t(e >> 32) + 1];
    for (std::size_t t = 0; t < tiles; ++t) binStart[t + 1] += binStart[t];
    binCursor.assign(binStart.begin(), binStart.end() - 1);
    binIds.resize(binEntries.size());
    for (const std::uint64_t e : binEntries) binIds[binCursor[std::size_t(e >> 32)]++] = std::uint32_t(e);
}

std::uint32_t Batch::addVertex(const FrameConstants& fc, const ClipVertex& v) {
    screen.push_back(toScreen(fc, v.clip));
    varyings.push_back(v.var);
    return std::uint32_t(screen.size() - 1);
}

void Batch::emitTriangle(const FrameConstants& fc, std::uint32_t g[3], glm::vec2 uv[3], const LightTerms& flat,
                         std::uint32_t state) {
    glm::i64vec2 p[3];
    for (int i = 0; i < 3; ++i) p[i] = toFixed(screen[g[i]].x, screen[g[i]].y);
    const std::int64_t area = orientation(p[0], p[1], p[2]);
    if (area == 0) return;
    if (area < 0) {
        std::swap(g[1], g[2]);
        std::swap(uv[1], uv[2]);
        std::swap(p[1], p[2]);
    }
    // Both records are built where they are stored (a triangle is 224 bytes, and setup is
    // store-bound on scenes of small triangles), and dropped again if it covers nothing.
    const float z[3] = {screen[g[0]].z, screen[g[1]].z, screen[g[2]].z};
    RasterTriangle& rt = rasterTriangles.emplace_back();
    if (!setupRasterTriangle(p, z, fc.width, fc.height, rt, fc.sampleMargin)) {
        rasterTriangles.pop_back();
        return;
    }

    // Barycentric gradients from the unsnapped positions that 1/w and the attributes belong to:
    // snapping moves a vertex by up to 1/512 pixel, which a minified texture turns into texels.
    const ScreenVertex &s0 = screen[g[0]], &s1 = screen[g[1]], &s2 = screen[g[2]];
    const double x0 = s0.x, y0 = s0.y;
    const double d1x = double(s1.x) - x0, d1y = double(s1.y) - y0;
    const double d2x = double(s2.x) - x0, d2y = double(s2.y) - y0;
    const double det = d1x * d2y - d2x * d1y;
    if (det == 0) {
        rasterTriangles.pop_back();
        return;
    }
    Triangle& t = triangles.emplace_back();
    const double invDet = 1.0 / det;
    t.x0 = float(x0);
    t.y0 = float(y0);
    t.l1x = float(d2y * invDet);
    t.l1y = float(-d2x * invDet);
    t.l2x = float(-d1y * invDet);
    t.l2y = float(d1x * invDet);
    for (int i = 0; i < 3; ++i) {
        t.v[i] = g[i];
        t.invW[i] = screen[g[i]].invW;
    }
    const float iw0 = t.invW[0], diw1 = t.invW[1] - iw0, diw2 = t.invW[2] - iw0;
    t.qx = t.l1x * diw1 + t.l2x * diw2;
    t.qy = t.l1y * diw1 + t.l2y * diw2;
    t.state = state;
    // The reference writes both side records; the queued path only where the draw reads them.
    const std::size_t id = triangles.size() - 1;
    TriangleTexcoords& tc = sideRecord(texcoords, id);
    const float iw1 = iw0 + diw1, iw2 = iw0 + diw2;
    for (int i = 0; i < 3; ++i) tc.uv[i] = uv[i];
    const glm::vec2 d1 = tc.uv[1] * iw1 - tc.uv[0] * iw0, d2 = tc.uv[2] * iw2 - tc.uv[0] * iw0;
    tc.uvOverWdx = d1 * t.l1x + d2 * t.l2x;
    tc.uvOverWdy = d1 * t.l1y + d2 * t.l2y;
    TriangleFlat& tf = sideRecord(flats, id);
    tf.diffuse = flat.diffuse;
    tf.specular = flat.specular;

    binTriangles(fc, id, id + 1);
}

void SetupQueue::padTail() {
    for (int j = count; j % kSetupPad != 0; ++j) {
        for (int i = 0; i < 3; ++i) g[i][j] = g[i][count - 1], u[i][j] = u[i][count - 1], v[i][j] = v[i][count - 1];
        state[j] = state[count - 1];
    }
}

int Batch::queueIndices(const std::uint32_t g[3], std::uint32_t state) {
    const int j = queue_.count++;
    for (int i = 0; i < 3; ++i) queue_.g[i][j] = g[i];
    queue_.state[j] = state;
    return j;
}

void Batch::queueTriangle(const FrameConstants& fc, const std::uint32_t g[3], const glm::vec2 uv[3],
                          const LightTerms& flat, std::uint32_t state) {
    const int j = queueIndices(g, state);
    for (int i = 0; i < 3; ++i) {
        queue_.u[i][j] = uv[i].x;
        queue_.v[i][j] = uv[i].y;
    }
    queuedFlat_[j] = flat;
    if (queue_.count == kSetupQueue) flushTriangles(fc);
}

void Batch::readsSideRecords(bool texcoords, bool flat) {
    // The queue is flushed at the end of every object, so it holds none of another draw's.
    queueTexcoords_ = texcoords;
    queueFlat_ = flat;
}

void Batch::flushTriangles(const FrameConstants& fc) {
    if (queue_.count == 0) return;
    queue_.padTail();
    // Room for every queued triangle's records, written by setup in place, then cut to those kept.
    const std::size_t base = triangles.size(), room = base + std::size_t(queue_.count);
    triangles.resize(room);
    rasterTriangles.resize(room);
    if (queueTexcoords_) texcoords.resize(room);
    const int kept = setupTrianglesSimd(screen.data(), queue_, fc.width, fc.height, fc.sampleMargin,
                                        {rasterTriangles.data() + base, triangles.data() + base,
                                         queueTexcoords_ ? texcoords.data() + base : nullptr, kept_});
    const std::size_t end = base + std::size_t(kept);
    triangles.resize(end);
    rasterTriangles.resize(end);
    if (queueTexcoords_) texcoords.resize(end);
    if (queueFlat_) {
        flats.resize(end);
        for (int n = 0; n < kept; ++n) {
            TriangleFlat& tf = flats[base + std::size_t(n)];
            tf.diffuse = queuedFlat_[kept_[n]].diffuse;
            tf.specular = queuedFlat_[kept_[n]].specular;
        }
    }
    binTriangles(fc, base, end);
    queue_.count = 0;
}

void Batch::binTriangles(const FrameConstants& fc, std::size_t begin, std::size_t end) {
    // Most triangles of a many-object frame lie inside one 64-pixel tile: one
    // entry each, stored through a pointer into room made for the whole range at once (no
    // push_back's capacity test an entry); a triangle over several tiles makes more room.
    static_assert(kTileSize == 64, "tiles of 64 pixels: a pixel's tile is x >> 6");
    constexpr int kTileShift = 6;
    std::size_t n = binEntries.size();
    binEntries.resize(n + (end - begin));
    std::uint64_t* out = binEntries.data();
    const std::uint64_t tilesX = std::uint64_t(fc.tilesX);
    for (std::size_t id = begin; id < end; ++id) {
        const RasterTriangle& rt = rasterTriangles[id];
        // The bounds are inside the viewport (setupRasterTriangle), so never negative.
        const int tx0 = rt.minX >> kTileShift, tx1 = rt.maxX >> kTileShift;
        const int ty0 = rt.minY >> kTileShift, ty1 = rt.maxY >> kTileShift;
        if (tx0 == tx1 && ty0 == ty1) {
            out[n++] = (std::uint64_t(ty0) * tilesX + std::uint64_t(tx0)) << 32 | id;
            continue;
        }
        const std::size_t tiles = std::size_t(tx1 - tx0 + 1) * std::size_t(ty1 - ty0 + 1);
        binEntries.resize(binEntries.size() + tiles - 1);
        out = binEntries.data();
        for (int ty = ty0; ty <= ty1; ++ty)
            for (int tx = tx0; tx <= tx1; ++tx)
                out[n++] = (std::uint64_t(ty) * tilesX + std::uint64_t(tx)) << 32 | id;
    }
    binEntries.resize(n);
}

// Whether the triangles of a draw's surviving clusters (clusterList) are about a pixel or less,
// which makes the small-triangle test of the cull worth its cost: each cluster's bounding
// sphere projected at its centre's depth, as a disc of which half faces the eye, shared by its
// triangles. A cluster near or behind the eye counts as large. The spheres hold strips of the
// vertex-cache order, so the disc is 7 to 12 times the pixels the triangles cover: on the
// displaced sphere filling the view it gives 8.2-8.7 pixels a triangle at 1 M triangles (about
// 0.7 covered) and 42-57 at 100 k (7 covered, where the test found too few to pay: +4 %
// geometry Ir).
bool Batch::trianglesUnderAPixel(const FrameConstants& fc, const glm::mat4& clipFromObject, const glm::mat4& worldFromObj,
                                 const Mesh& m) const {
    constexpr double kSmallTriangleArea = 16;  // pixels of the estimate a triangle
    const glm::mat3 lin(worldFromObj);
    const double stretch = std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])});
    // Pixels per unit at depth w = 1: the projection's y scale (the length of clipFromWorld's y
    // row, the view being a rotation) times half the height.
    const glm::mat4& cw = fc.clipFromWorld;
    const double focal = glm::length(glm::vec3(cw[0][1], cw[1][1], cw[2][1])) * 0.5 * fc.height;
    double area = 0, triangles = 0;
    for (const std::uint32_t c : clusterList) {
        const MeshCluster& cl = m.clusters[c];
        const double w = double(clipFromObject[0][3]) * cl.centre.x + double(clipFromObject[1][3]) * cl.centre.y +
                         double(clipFromObject[2][3]) * cl.centre.z + double(clipFromObject[3][3]);
        const double r = double(cl.radius) * stretch;
        if (!(w > 2 * r)) return false;
        const double px = r * focal / w;
        area += 0.5 * 3.14159265358979 * px * px;
        triangles += cl.triangleCount;
    }
    return area < kSmallTriangleArea * triangles;
}

void Batch::drawObject(const FrameConstants& fc, const Object& o, const ObjectPrep& prep, const DrawState& st,
                       std::uint32_t clusterBegin, std::uint32_t clusterEnd, std::uint32_t piece) {
    runs.push_back({std::uint32_t(triangles.size()), prep.state, piece});
    const RenderSettings& rs = *fc.settings;
    const Mesh& m = *prep.mesh;
    const glm::vec3 eye = fc.light.eye;
    const bool bumpNoise = o.bump.amplitude > 0 && o.bump.mode == BumpMode::Noise;
    // A mirroring transform flips the winding; a back-face draw keeps the faces turned away.
    const float outward = (prep.det < 0) != prep.backFaces ? -1.0f : 1.0f;
    readsSideRecords(prep.kind == TexKind::TriangleUv, rs.shading == Shading::Flat);
    neededList.clear();
    survivors.clear();

    // The vertex arrays (transformed, outcodes, remap) hold the vertices [vlo, vhi) of the mesh.
    std::uint32_t vlo = 0, vhi = std::uint32_t(m.positions.size());
    if (m.clusters.empty()) {
        transformPositions(fc, m, prep.worldFromObj, transformed, outcodes);
        remap.assign(m.positions.size(), kNoTriangle);
        cullTriangles(m, transformed.data(), outcodes.data(), eye, outward, survivors);
    } else {
        // Clusters first: those outside the view or turned away cost no vertex work at all.
        const ClusterCuller culler(fc.clipFromWorld, prep.worldFromObj, eye, outward, m.closed, fc.width, fc.height);
        clusterList.clear();
        vlo = ~0u, vhi = 0;
        for (std::uint32_t c = clusterBegin; c < clusterEnd; ++c)
            if (culler.visible(m.clusters[c])) {
                clusterList.push_back(c);
                vlo = std::min(vlo, m.clusters[c].firstVertex);
                vhi = std::max(vhi, m.clusters[c].vertexEnd);
            }
        if (clusterList.empty()) return;
        transformed.resize(vhi - vlo);
        outcodes.resize(vhi - vlo);
        remap.resize(vhi - vlo);
        // Each surviving cluster's own vertices (a range: those no earlier cluster reads) in
        // vectors, then those it shares that no surviving cluster before it transformed, one by
        // one (a cluster's border with a culled one, a seam). remap marks what is done.
        const glm::mat4 clipFromObject = fc.clipFromWorld * prep.worldFromObj;
        const bool smallTriangles = trianglesUnderAPixel(fc, clipFromObject, prep.worldFromObj, m);
        if (smallTriangles) fixedXY.resize(2 * std::size_t(vhi - vlo));
        constexpr std::uint32_t kUntransformed = kNoTriangle - 1;
        std::fill(remap.begin(), remap.end(), kUntransformed);
        const auto transform = [&](std::uint32_t a, std::uint32_t b) {
            transformPositions(clipFromObject, prep.worldFromObj, m, a, b, transformed.data() + (a - vlo),
                               outcodes.data() + (a - vlo),
                               {smallTriangles ? fixedXY.data() + 2 * std::size_t(a - vlo) : nullptr, float(fc.width),
                                float(fc.height)});
            std::fill(remap.begin() + (a - vlo), remap.begin() + (b - vlo), kNoTriangle);
        };
        // Consecutive surviving clusters own consecutive vertex ranges and hold consecutive
        // triangles: each run of them is one call of the transform and one of the culling.
        std::uint32_t runBegin = 0, runEnd = 0;
        for (const std::uint32_t c : clusterList) {
            const MeshCluster& cl = m.clusters[c];
            if (cl.ownBegin >= cl.vertexEnd) continue;
            if (cl.ownBegin != runEnd) {
                if (runEnd > runBegin) transform(runBegin, runEnd);
                runBegin = cl.ownBegin;
            }
            runEnd = cl.vertexEnd;
        }
        if (runEnd > runBegin) transform(runBegin, runEnd);
        for (const std::uint32_t c : clusterList) {
            const MeshCluster& cl = m.clusters[c];
            const std::uint32_t* idx = m.indices.data() + 3 * std::size_t(cl.firstTriangle);
            for (std::uint32_t k = 0; k < 3 * cl.triangleCount; ++k)
                if (idx[k] < cl.ownBegin && remap[idx[k] - vlo] == kUntransformed) transform(idx[k], idx[k] + 1);
        }
        // Triangles inside the frustum whose snapped bounding box holds no pixel centre go with
        // the culled ones, before their vertices are shaded and set up: setup would refuse them
        // (setupRasterTriangle's bounding box). With one sample a pixel, so do those under two
        // pixels across whose box holds one centre that they do not cover: setup would make a
        // record that draws nothing (fewer triangles set up, the same pixels).
        // Only where the clusters say the triangles are that small (trianglesUnderAPixel).
        const SmallTriangles small{smallTriangles ? fixedXY.data() : nullptr, fc.width, fc.height, fc.sampleMargin,
                                   fc.samples == 1 && fc.sampleMargin == 0};
        const auto cull = [&](std::uint32_t first, std::uint32_t end) {
            const std::size_t at = survivors.size();
            survivors.resize(at + (end - first) + kCullSlack);
            survivors.resize(at + cullTrianglesSimd(m.indices.data() + 3 * std::size_t(first), end - first,
                                                    transformed.data(), outcodes.data(), vlo, eye, outward, m.closed,
                                                    first, survivors.data() + at, small));
        };
        runBegin = runEnd = 0;
        for (const std::uint32_t c : clusterList) {
            const MeshCluster& cl = m.clusters[c];
            if (cl.firstTriangle != runEnd) {
                if (runEnd > runBegin) cull(runBegin, runEnd);
                runBegin = cl.firstTriangle;
            }
            runEnd = cl.firstTriangle + cl.triangleCount;
        }
        if (runEnd > runBegin) cull(runBegin, runEnd);
    }

    // Cull first (outcodes, then back faces), and give each vertex the survivors read a slot in
    // the batch's vertex arrays, in the order of first use: only those get the second pass of the
    // vertex stage, all at once, in vectors, written straight into their slots.
    const std::uint32_t base = std::uint32_t(screen.size());
    const TransformedVertex* tv = transformed.data();
    for (const std::uint32_t k : survivors) {
        const std::uint32_t* idx = &m.indices[3 * k];
        for (int i = 0; i < 3; ++i)
            if (remap[idx[i] - vlo] == kNoTriangle) {
                remap[idx[i] - vlo] = base + std::uint32_t(neededList.size());
                neededList.push_back(idx[i]);
            }
    }
    screen.resize(base + neededList.size());
    varyings.resize(base + neededList.size());
    VertexShading(fc, o, m, st).shadeList(neededList.data(), neededList.size(), tv, varyings.data() + base,
                                          screen.data() + base, vlo);

    // A draw whose triangles take the mesh's own texture coordinates (projection "uv": what
    // triangleTexcoords gives is each vertex's uv scaled and offset) and no flat terms: each
    // surviving vertex's coordinates made once, by slot, not three times a triangle.
    const bool uvBySlot = prep.kind == TexKind::TriangleUv && o.texture.projection == Projection::Uv &&
                          rs.shading != Shading::Flat;
    if (uvBySlot) {
        slotUvs.resize(neededList.size());
        for (std::size_t k = 0; k < neededList.size(); ++k) slotUvs[k] = applyScaleOffset(o.texture, m.uvs[neededList[k]]);
    }

    // Primitive stage: per-triangle terms, clip, emit. Most triangles of most draws need neither
    // flat terms nor their own texture coordinates, nor clipping: those go to the queue directly.
    const bool perTriangleTerms = rs.shading == Shading::Flat || prep.kind == TexKind::TriangleUv;
    for (const std::uint32_t k : survivors) {
        const std::uint32_t idx[3] = {m.indices[3 * k], m.indices[3 * k + 1], m.indices[3 * k + 2]};
        const unsigned c0 = outcodes[idx[0] - vlo], c1 = outcodes[idx[1] - vlo], c2 = outcodes[idx[2] - vlo];
        const std::uint32_t g[3] = {remap[idx[0] - vlo], remap[idx[1] - vlo], remap[idx[2] - vlo]};
        if ((c0 | c1 | c2) == 0 && (!perTriangleTerms || uvBySlot)) {
            // No flat terms, and no texture coordinates or the vertices' own: queued directly.
            const int j = queueIndices(g, prep.state);
            if (uvBySlot)
                for (int i = 0; i < 3; ++i) {
                    const glm::vec2 uv = slotUvs[g[i] - base];
                    queue_.u[i][j] = uv.x;
                    queue_.v[i][j] = uv.y;
                }
            if (queue_.count == kSetupQueue) flushTriangles(fc);
            continue;
        }
        const glm::vec3 w[3] = {tv[idx[0] - vlo].world, tv[idx[1] - vlo].world, tv[idx[2] - vlo].world};

        LightTerms flat{glm::vec3(0), glm::vec3(0)};
        if (rs.shading == Shading::Flat) {
            const glm::vec3 face = glm::cross(w[1] - w[0], w[2] - w[0]) * outward;
            const glm::vec3 centroid = (w[0] + w[1] + w[2]) / 3.0f;
            // `face` already faces the eye on a back-face draw (outward); backSide is for the vertices.
            glm::vec3 n = glm::normalize(face) * (st.backSide != prep.backFaces ? -1.0f : 1.0f);
            if (bumpNoise) {
                const glm::vec3 po = (m.positions[idx[0]] + m.positions[idx[1]] + m.positions[idx[2]]) / 3.0f;
                n = perturbNormal(n, st.normalFromObject * bumpGradient(po, o.bump.frequency), o.bump.amplitude);
            }
            flat = blinnPhong(fc.light, o.material, centroid, n);
            if (!m.colors.empty()) flat.diffuse *= (m.colors[idx[0]] + m.colors[idx[1]] + m.colors[idx[2]]) / 3.0f;
        }

        glm::vec2 uv[3] = {m.uvs[idx[0]], m.uvs[idx[1]], m.uvs[idx[2]]};
        if (prep.kind == TexKind::TriangleUv) {
            const glm::vec3 p[3] = {m.positions[idx[0]], m.positions[idx[1]], m.positions[idx[2]]};
            triangleTexcoords(o.texture, p, uv);
        }

        if ((c0 | c1 | c2) == 0) {
            queueTriangle(fc, g, uv, flat, prep.state);
            continue;
        }
        // Crosses a clip plane: clip a copy that carries this triangle's texture coordinates.
        ClipVertex local[3];
        for (int i = 0; i < 3; ++i) {
            local[i].clip = tv[idx[i] - vlo].clip;
            local[i].var = varyings[g[i]];
            local[i].var.uv = uv[i];
        }
        const ClipVertex* in[3] = {&local[0], &local[1], &local[2]};
        ClipVertex poly[kMaxClipVertices];
        const int n = clipTriangle(in, c0 | c1 | c2, poly);
        if (n < 3) continue;
        const std::uint32_t first = std::uint32_t(screen.size());
        for (int i = 0; i < n; ++i) addVertex(fc, poly[i]);
        for (int i = 1; i + 1 < n; ++i) {
            std::uint32_t pg[3] = {first, first + std::uint32_t(i), first + std::uint32_t(i + 1)};
            glm::vec2 puv[3] = {poly[0].var.uv, poly[i].var.uv, poly[i + 1].var.uv};
            queueTriangle(fc, pg, puv, flat, prep.state);
        }
    }
    flushTriangles(fc);
}

}  // namespace texview
