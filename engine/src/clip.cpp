#include "clip.h"

#include <array>
#include <utility>

namespace texview {
namespace {

// Signed distance to each plane; >= 0 is inside.
float distance(unsigned plane, const glm::vec4& c) {
    switch (plane) {
    case kClipNear: return c.z + c.w;
    case kClipFar: return c.w - c.z;
    case kClipLeft: return c.x + kGuardBand * c.w;
    case kClipRight: return kGuardBand * c.w - c.x;
    case kClipBottom: return c.y + kGuardBand * c.w;
    default: return kGuardBand * c.w - c.y;
    }
}

ClipVertex blend(const ClipVertex& a, const ClipVertex& b, float t) {
    return {a.clip + (b.clip - a.clip) * t, lerp(a.var, b.var, t)};
}

}  // namespace

Varyings lerp(const Varyings& a, const Varyings& b, float t) {
    Varyings r;
    const float* pa = &a.world.x;
    const float* pb = &b.world.x;
    float* pr = &r.world.x;
    for (int i = 0; i < 17; ++i) pr[i] = pa[i] + (pb[i] - pa[i]) * t;
    return r;
}

unsigned outcode(const glm::vec4& c) {
    unsigned code = 0;
    for (unsigned plane = kClipNear; plane <= kClipTop; plane <<= 1)
        if (distance(plane, c) < 0) code |= plane;
    return code;
}

int clipTriangle(const ClipVertex* const in[3], unsigned planes, ClipVertex out[kMaxClipVertices]) {
    // Sutherland-Hodgman, one plane at a time, ping-ponging between two small buffers.
    std::array<ClipVertex, kMaxClipVertices + 1> bufA, bufB;
    ClipVertex* src = bufA.data();
    ClipVertex* dst = bufB.data();
    int n = 3;
    for (int i = 0; i < 3; ++i) src[i] = *in[i];
    for (unsigned plane = kClipNear; plane <= kClipTop && n > 0; plane <<= 1) {
        if (!(planes & plane)) continue;
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const ClipVertex& a = src[i];
            const ClipVertex& b = src[(i + 1) % n];
            const float da = distance(plane, a.clip), db = distance(plane, b.clip);
            if (da >= 0) dst[m++] = a;
            // Blend from the inside vertex outwards, so the two triangles sharing a clipped edge
            // compute the same new vertex bit for bit.
            if ((da >= 0) != (db >= 0) && m < kMaxClipVertices)
                dst[m++] = da >= 0 ? blend(a, b, da / (da - db)) : blend(b, a, db / (db - da));
        }
        n = m;
        std::swap(src, dst);
    }
    if (n < 3) return 0;
    for (int i = 0; i < n; ++i) out[i] = src[i];
    return n;
}

}  // namespace texview
