// Clipping in homogeneous clip space (engine/src/clip.h), called directly: what two triangles
// that share a clipped edge compute for it.
#include "clip.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <random>
#include <vector>

using namespace texview;

namespace {

bool sameBits(const glm::vec4& a, const glm::vec4& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The polygon's vertices that the clip made (none of the triangle's own), as clip coordinates.
std::vector<glm::vec4> madeByClip(const ClipVertex* poly, int n, const ClipVertex* const in[3]) {
    std::vector<glm::vec4> out;
    for (int i = 0; i < n; ++i) {
        bool original = false;
        for (int k = 0; k < 3; ++k) original = original || sameBits(poly[i].clip, in[k]->clip);
        if (!original) out.push_back(poly[i].clip);
    }
    return out;
}

}  // namespace

TEST_CASE("two triangles sharing an edge that a plane cuts get the same new vertex, bit for bit", "[clip]") {
    // The triangles (P, Q, R) and (Q, P, S) walk their shared edge in opposite directions. If each
    // blended from its own first vertex, P + (Q - P) t and Q + (P - Q)(1 - t) would differ in the
    // last bits and the two could snap the cut to different points: a crack or a pixel drawn twice
    // along the cut. Blending from the inside vertex outwards makes them one computation.
    std::mt19937 rng(30);
    // Inside the guard band and the far plane (z <= w), so the near plane is the only cut.
    std::uniform_real_distribution<float> xy(-2, 2), front(-0.9f, 0.9f), behind(-8, -1.5f);
    int pairs = 0;
    for (int k = 0; k < 200; ++k) {
        const float w = 1;
        ClipVertex p, q, r, s;
        p.clip = {xy(rng), xy(rng), front(rng), w};    // in front of the near plane (z > -w)
        q.clip = {xy(rng), xy(rng), behind(rng), w};   // behind it
        r.clip = {xy(rng), xy(rng), front(rng), w};
        s.clip = {xy(rng), xy(rng), front(rng), w};
        const ClipVertex* first[3] = {&p, &q, &r};
        const ClipVertex* second[3] = {&q, &p, &s};
        const unsigned planes = outcode(p.clip) | outcode(q.clip) | outcode(r.clip) | outcode(s.clip);
        REQUIRE(planes == kClipNear);
        ClipVertex a[kMaxClipVertices], b[kMaxClipVertices];
        const int na = clipTriangle(first, planes, a), nb = clipTriangle(second, planes, b);
        REQUIRE(na >= 3);
        REQUIRE(nb >= 3);
        // Each polygon has two new vertices, one of them the cut of the shared edge: the same.
        const std::vector<glm::vec4> ma = madeByClip(a, na, first), mb = madeByClip(b, nb, second);
        REQUIRE(ma.size() == 2);
        REQUIRE(mb.size() == 2);
        bool shared = false;
        for (const glm::vec4& u : ma)
            for (const glm::vec4& v : mb) shared = shared || sameBits(u, v);
        INFO("pair " << k);
        CHECK(shared);
        ++pairs;
    }
    CHECK(pairs == 200);
}

namespace {

// Sutherland-Hodgman in double, written from the definition with nothing shared with clip.cpp
// but the planes: x, y within kGuardBand w, z within w.
std::vector<glm::dvec4> referenceClip(const glm::dvec4 (&tri)[3], unsigned planes) {
    const auto distance = [](int plane, const glm::dvec4& c) {
        const double g = kGuardBand;
        switch (plane) {
        case 0: return c.z + c.w;
        case 1: return c.w - c.z;
        case 2: return c.x + g * c.w;
        case 3: return g * c.w - c.x;
        case 4: return c.y + g * c.w;
        default: return g * c.w - c.y;
        }
    };
    std::vector<glm::dvec4> poly(tri, tri + 3);
    for (int plane = 0; plane < 6; ++plane) {
        if (!(planes & (1u << plane))) continue;
        std::vector<glm::dvec4> next;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const glm::dvec4 a = poly[i], b = poly[(i + 1) % poly.size()];
            const double da = distance(plane, a), db = distance(plane, b);
            if (da >= 0) next.push_back(a);
            if ((da >= 0) != (db >= 0)) next.push_back(a + (b - a) * (da / (da - db)));
        }
        poly = next;
    }
    return poly.size() < 3 ? std::vector<glm::dvec4>{} : poly;
}

}  // namespace

TEST_CASE("a triangle cut by several planes keeps every corner of its clipped polygon", "[clip]") {
    // Random triangles reaching past the near plane and the guard band on several sides at once,
    // against an independent clipper in double: the same polygon, corner for corner, up to the
    // nine corners six planes can make.
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> xy(-12, 12), z(-3, 3), w(0.3f, 2);
    int multi = 0, five = 0;
    for (int k = 0; k < 2000; ++k) {
        ClipVertex v[3];
        glm::dvec4 ref[3];
        for (int i = 0; i < 3; ++i) {
            v[i].clip = {xy(rng), xy(rng), z(rng), w(rng)};
            ref[i] = glm::dvec4(v[i].clip);
        }
        const unsigned planes = outcode(v[0].clip) | outcode(v[1].clip) | outcode(v[2].clip);
        const ClipVertex* in[3] = {&v[0], &v[1], &v[2]};
        ClipVertex out[kMaxClipVertices];
        const int n = clipTriangle(in, planes, out);
        const std::vector<glm::dvec4> expected = referenceClip(ref, planes);
        INFO("triangle " << k << ", planes " << planes);
        REQUIRE(n == int(expected.size()));
        for (int i = 0; i < n; ++i) {
            const glm::dvec4 d = glm::dvec4(out[i].clip) - expected[std::size_t(i)];
            CHECK(glm::length(d) <= 1e-4 * std::max(1.0, glm::length(expected[std::size_t(i)])));
        }
        multi += __builtin_popcount(planes) >= 2 && n > 0;
        five += n >= 5;
    }
    CHECK(multi > 200);
    CHECK(five > 50);
}
