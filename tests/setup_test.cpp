// Triangle setup on its own: the viewport transform, winding, barycentric gradients, binning and
// the triangle-id format.
#include "setup.h"

#include "texcoord.h"

#include <texview/camera.h>
#include <texview/texture.h>

#include <catch2/catch.hpp>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>

using namespace texview;

namespace {

ClipVertex at(float ndcX, float ndcY, float ndcZ, float w, glm::vec2 uv) {
    ClipVertex v{};
    v.clip = {ndcX * w, ndcY * w, ndcZ * w, w};
    v.var.uv = uv;
    return v;
}

struct Frame {
    RenderSettings rs;
    FrameConstants fc;
    Frame(int w, int h) {
        fc.width = w;
        fc.height = h;
        fc.tilesX = (w + kTileSize - 1) / kTileSize;
        fc.settings = &rs;
    }
};

}  // namespace

TEST_CASE("Triangle ids pack the batch above the local index", "[setup]") {
    // The field is as narrow as the batch count allows: 15 batches keep the 28-bit index.
    CHECK(idShiftFor(1) == 28);
    CHECK(idShiftFor(15) == 28);
    CHECK(idShiftFor(16) == 27);
    CHECK(idShiftFor(31) == 27);
    CHECK(idShiftFor(32) == 26);
    CHECK(idShiftFor(64) == 25);
    CHECK(idShiftFor(kMaxBatches) == 25);
    for (std::size_t batches : {std::size_t(1), std::size_t(15), std::size_t(16), std::size_t(64), std::size_t(kMaxBatches)}) {
        const int shift = idShiftFor(batches);
        for (std::size_t batch : {std::size_t(0), std::size_t(1), batches / 2, batches - 1})
            for (std::uint32_t local : {0u, 1u, 12345u, std::uint32_t(idCapacity(shift) - 1)}) {
                const std::uint32_t id = triangleIdBase(batch, shift) | local;
                CHECK(batchOfId(id, shift) == batch);
                CHECK(localOfId(id, shift) == local);
                CHECK(id != kNoTriangle);
            }
        CHECK(batches <= batchOfId(kNoTriangle, shift));
    }
}

TEST_CASE("Setup maps NDC to pixels and keeps 1/w", "[setup]") {
    Frame f(200, 100);
    Batch b;
    b.reset(std::size_t(f.fc.tilesX) * 2);
    const std::uint32_t i = b.addVertex(f.fc, at(-1, 1, -1, 2, {0, 0}));
    const std::uint32_t j = b.addVertex(f.fc, at(0.5f, -0.5f, 1, 4, {0, 0}));
    CHECK(b.screen[i].x == 0);
    CHECK(b.screen[i].y == 0);
    CHECK(b.screen[i].z == 0);
    CHECK(b.screen[i].invW == 0.5f);
    CHECK(b.screen[j].x == 150);
    CHECK(b.screen[j].y == 75);
    CHECK(b.screen[j].z == 1);
    CHECK(b.screen[j].invW == 0.25f);
}

TEST_CASE("Setup orders triangles clockwise, with gradients that reproduce the barycentrics", "[setup]") {
    Frame f(256, 192);
    for (bool counterClockwise : {false, true}) {
        Batch b;
        b.reset(std::size_t(f.fc.tilesX) * 3);
        std::uint32_t g[3] = {b.addVertex(f.fc, at(-0.8f, 0.7f, 0, 1, {0, 0})),
                              b.addVertex(f.fc, at(0.6f, 0.5f, 0, 2, {1, 0})),
                              b.addVertex(f.fc, at(-0.1f, -0.9f, 0, 3, {0, 1}))};
        glm::vec2 uv[3] = {{0, 0}, {1, 0}, {0, 1}};
        if (counterClockwise) std::swap(g[1], g[2]), std::swap(uv[1], uv[2]);
        b.emitTriangle(f.fc, g, uv, {glm::vec3(0), glm::vec3(0)}, 7);
        REQUIRE(b.triangles.size() == 1);
        const Triangle& t = b.triangles[0];
        CHECK(t.state == 7);
        // Whatever the input order, the stored order is clockwise on screen (y down) and each
        // vertex keeps its own texture coordinate.
        const ScreenVertex &s0 = b.screen[t.v[0]], &s1 = b.screen[t.v[1]], &s2 = b.screen[t.v[2]];
        CHECK((s1.x - s0.x) * (s2.y - s0.y) - (s1.y - s0.y) * (s2.x - s0.x) > 0);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t original = t.v[k] == g[0] ? 0 : t.v[k] == g[1] ? 1 : 2;
            CHECK(b.texcoords[0].uv[k] == uv[original]);
            CHECK(t.invW[k] == b.screen[t.v[k]].invW);
        }
        // l1 and l2 are 1 at their own vertex and 0 at the others.
        const auto l = [&](const ScreenVertex& s) {
            const float px = s.x - t.x0, py = s.y - t.y0;
            return glm::vec2(t.l1x * px + t.l1y * py, t.l2x * px + t.l2y * py);
        };
        CHECK(l(s0).x == Approx(0).margin(1e-6));
        CHECK(l(s0).y == Approx(0).margin(1e-6));
        CHECK(l(s1).x == Approx(1).margin(1e-5));
        CHECK(l(s1).y == Approx(0).margin(1e-5));
        CHECK(l(s2).x == Approx(0).margin(1e-5));
        CHECK(l(s2).y == Approx(1).margin(1e-5));
    }
}

TEST_CASE("Setup bins a triangle into exactly the tiles its bounding box touches", "[setup]") {
    Frame f(320, 200);  // 5 x 4 tiles, the last row and column partial
    Batch b;
    const int tiles = f.fc.tilesX * 4;
    b.reset(std::size_t(tiles));
    // Pixels (70..250) x (10..140): tile columns 1..3, rows 0..2.
    const auto ndc = [&](float px, float py) { return glm::vec2(px / 160.0f - 1, 1 - py / 100.0f); };
    const glm::vec2 a = ndc(70, 10), c = ndc(250, 60), e = ndc(90, 140);
    std::uint32_t g[3] = {b.addVertex(f.fc, at(a.x, a.y, 0, 1, {})), b.addVertex(f.fc, at(c.x, c.y, 0, 1, {})),
                          b.addVertex(f.fc, at(e.x, e.y, 0, 1, {}))};
    glm::vec2 uv[3] = {};
    b.emitTriangle(f.fc, g, uv, {glm::vec3(0), glm::vec3(0)}, 0);
    b.finishBins();
    REQUIRE(b.triangles.size() == 1);
    for (int tile = 0; tile < tiles; ++tile) {
        const int tx = tile % f.fc.tilesX, ty = tile / f.fc.tilesX;
        const bool inside = tx >= 1 && tx <= 3 && ty >= 0 && ty <= 2;
        INFO("tile " << tx << "," << ty);
        CHECK(b.bin(std::size_t(tile)).size() == (inside ? 1u : 0u));
    }
}

TEST_CASE("The scalar setup's edges follow the top-left rule at pixel centres on them", "[setup]") {
    // The square of pixel centres (2.5..8.5)^2 split along its diagonal x + y = 11 (y down), all six
    // vertices on pixel centres, so a row of centres lies on every edge. Top-left rule: a centre on
    // a top edge (horizontal, going +x clockwise) or a left edge (going up) is inside, one on a
    // right or bottom edge is not. Upper-left triangle: its top and left edges own their centres,
    // the diagonal (its right edge) does not. Lower-right: the diagonal is its left edge and owns
    // them, its right and bottom edges do not. This is setupRasterTriangle itself, the setup that
    // clipped triangles take, not its agreement with the vector setup.
    const auto fixedPoint = [](double x, double y) {
        return glm::i64vec2(std::llround(x * kSubpixelOne), std::llround(y * kSubpixelOne));
    };
    const auto covers = [](const RasterTriangle& t, int x, int y) {
        const std::int64_t px = std::int64_t(x) * kSubpixelOne + kSubpixelOne / 2;
        const std::int64_t py = std::int64_t(y) * kSubpixelOne + kSubpixelOne / 2;
        bool in = true;
        for (int i = 0; i < 3; ++i) in = in && std::int64_t(t.a[i]) * px + std::int64_t(t.b[i]) * py + t.c[i] >= 0;
        return in && x >= t.minX && x <= t.maxX && y >= t.minY && y <= t.maxY;
    };
    struct Case {
        const char* name;
        glm::dvec2 v[3];
        bool (*expected)(double cx, double cy);
        int centres;  // together 36: the 6 x 6 of the square less its right column and bottom row
    };
    const Case cases[] = {
        {"upper left", {{2.5, 2.5}, {8.5, 2.5}, {2.5, 8.5}},
         [](double cx, double cy) { return cx >= 2.5 && cy >= 2.5 && cx + cy < 11; }, 21},
        {"lower right", {{8.5, 2.5}, {8.5, 8.5}, {2.5, 8.5}},
         [](double cx, double cy) { return cx < 8.5 && cy < 8.5 && cx + cy >= 11; }, 15},
    };
    const float z[3] = {0.5f, 0.5f, 0.5f};
    for (const Case& c : cases) {
        // Both vertex orders: setup takes the clockwise one (orientation > 0) and refuses the other.
        for (int flip = 0; flip < 2; ++flip) {
            glm::i64vec2 p[3] = {fixedPoint(c.v[0].x, c.v[0].y), fixedPoint(c.v[1].x, c.v[1].y),
                                 fixedPoint(c.v[2].x, c.v[2].y)};
            if (flip) std::swap(p[1], p[2]);
            RasterTriangle t;
            const bool kept = setupRasterTriangle(p, z, 16, 16, t);
            INFO(c.name << (flip ? ", flipped" : ""));
            REQUIRE(kept == (orientation(p[0], p[1], p[2]) > 0));
            if (!kept) continue;
            int covered = 0, onEdges = 0;
            for (int y = 0; y < 16; ++y)
                for (int x = 0; x < 16; ++x) {
                    const double cx = x + 0.5, cy = y + 0.5;
                    INFO("pixel (" << x << ", " << y << ")");
                    CHECK(covers(t, x, y) == c.expected(cx, cy));
                    covered += covers(t, x, y);
                    onEdges += c.expected(cx, cy) && (cx == 2.5 || cy == 2.5 || cx + cy == 11);
                }
            CHECK(covered == c.centres);
            CHECK(onEdges >= 5);  // centres on the edges that own them: what the rule decides
        }
    }
}

TEST_CASE("Setup drops triangles that cover no pixel centre or have no area", "[setup]") {
    Frame f(64, 64);
    Batch b;
    b.reset(1);
    // Collinear.
    std::uint32_t g[3] = {b.addVertex(f.fc, at(-0.5f, -0.5f, 0, 1, {})), b.addVertex(f.fc, at(0, 0, 0, 1, {})),
                          b.addVertex(f.fc, at(0.5f, 0.5f, 0, 1, {}))};
    glm::vec2 uv[3] = {};
    b.emitTriangle(f.fc, g, uv, {glm::vec3(0), glm::vec3(0)}, 0);
    // A sliver between pixel centres: x from 10.6 to 10.9 pixels.
    const auto ndcX = [](float px) { return px / 32.0f - 1; };
    std::uint32_t h[3] = {b.addVertex(f.fc, at(ndcX(10.6f), 0.5f, 0, 1, {})),
                          b.addVertex(f.fc, at(ndcX(10.9f), 0.5f, 0, 1, {})),
                          b.addVertex(f.fc, at(ndcX(10.7f), -0.5f, 0, 1, {}))};
    b.emitTriangle(f.fc, h, uv, {glm::vec3(0), glm::vec3(0)}, 0);
    b.finishBins();
    CHECK(b.triangles.empty());
    CHECK(b.bin(0).empty());
}

// A textured draw with projection "uv" and no flat terms queues each surviving vertex's
// coordinates, scaled and offset once (Batch::drawObject), not triangleTexcoords' three a
// triangle: every record holds what triangleTexcoords gives its vertices, bit for bit.
TEST_CASE("Setup gives a uv-projected draw's triangles triangleTexcoords' coordinates", "[setup]") {
    Frame f(320, 180);
    Camera cam;
    cam.position = {0.3f, -4, 1.2f};
    cam.target = {0, 0, 0};
    cam.up = {0, 0, 1};
    f.fc.clipFromWorld = clipFromWorld(cam, f.fc.width, f.fc.height);
    f.fc.light.eye = cam.position;
    f.rs.shading = Shading::Gouraud;
    const Mesh m = buildMesh(Shape::Sphere, 32);
    Object o;
    o.shape = Shape::Sphere;
    o.texture.type = TextureType::Image;
    o.texture.projection = Projection::Uv;
    o.texture.scale = {3, 0.7f};
    o.texture.offset = {0.25f, -0.1f};
    ObjectPrep prep;
    prep.mesh = &m;
    prep.worldFromObj = glm::rotate(glm::mat4(1), 0.4f, glm::vec3(0.2f, 0.3f, 1));
    prep.det = 1;
    prep.kind = TexKind::TriangleUv;
    prep.visible = true;
    DrawState st;
    st.normalFromObject = glm::inverseTranspose(glm::mat3(prep.worldFromObj));
    Batch b;
    b.reset(std::size_t(f.fc.tilesX * ((f.fc.height + kTileSize - 1) / kTileSize)));
    b.drawObject(f.fc, o, prep, st);
    b.finishBins();
    REQUIRE(b.triangles.size() > 300);
    REQUIRE(b.texcoords.size() == b.triangles.size());
    std::size_t wrong = 0;
    for (std::size_t id = 0; id < b.triangles.size(); ++id) {
        const Triangle& t = b.triangles[id];
        // The sphere lies inside the view: no vertex made by clipping, each the mesh's own.
        glm::vec3 p[3];
        glm::vec2 uv[3];
        for (int i = 0; i < 3; ++i) p[i] = b.varyings[t.v[i]].object, uv[i] = b.varyings[t.v[i]].uv;
        triangleTexcoords(o.texture, p, uv);
        for (int i = 0; i < 3; ++i) wrong += !(b.texcoords[id].uv[i] == uv[i]);
    }
    CHECK(wrong == 0);
}
