// Cluster culling (texview/mesh.h MeshCluster, vertex.h ClusterCuller): clusters cut in index
// order, bounds that bound, and culling that never drops a triangle that per-triangle culling and
// the rasterizer would draw, over many views, transforms, mirrors and back-face draws.
#include "support.h"

#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/modelgen.h>
#include <texview/renderer.h>

#include "clip.h"
#include "vertex.h"

#include <catch2/catch.hpp>

#include <glm/gtc/matrix_transform.hpp>

#include <array>
#include <memory>
#include <random>
#include <set>

using namespace texview;

namespace {

std::shared_ptr<const Model> displacedModel(int cells) {
    Result<Model> m = parseModel(objText(displacedSphere(cells), "test", ""), "sphere.obj", "");
    REQUIRE(m);
    return std::make_shared<const Model>(std::move(*m));
}

// A random placement: rotation, a scale of up to 3:1 between axes, sometimes mirrored.
glm::mat4 randomWorld(std::mt19937& rng, bool mirror) {
    std::uniform_real_distribution<float> u(-1, 1), s(0.5f, 1.5f);
    glm::mat4 w = glm::translate(glm::mat4(1), {u(rng) * 0.5f, u(rng) * 0.5f, u(rng) * 0.5f});
    w = glm::rotate(w, u(rng) * 3.1416f, glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(0, 0, 1e-3f)));
    return glm::scale(w, {s(rng) * (mirror ? -1.0f : 1.0f), s(rng), s(rng)});
}

// The eye anywhere from inside the mesh to far away, looking near the centre or past it.
Camera randomCamera(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(-1, 1), d(0.3f, 6.0f);
    Camera c;
    c.position = glm::normalize(glm::vec3(u(rng), u(rng), u(rng)) + glm::vec3(1e-3f)) * d(rng);
    c.target = glm::vec3(u(rng), u(rng), u(rng)) * 0.8f;
    c.up = {0, 0, 1};
    c.fovYDeg = 30 + 50 * (u(rng) + 1) / 2;
    c.near = 0.02f;
    c.far = 100;
    return c;
}

}  // namespace

TEST_CASE("clusters: consecutive triangles in index order, their bounds hold every vertex and normal", "[cluster]") {
    const std::shared_ptr<const Model> model = displacedModel(40);
    const Mesh& m = model->levels[0].parts[0].mesh;
    REQUIRE(m.triangleCount() >= kMinClusteredTriangles);
    REQUIRE(!m.clusters.empty());
    std::uint32_t next = 0;
    std::size_t coned = 0;
    for (const MeshCluster& c : m.clusters) {
        REQUIRE(c.firstTriangle == next);
        REQUIRE(c.triangleCount >= 1);
        REQUIRE(c.triangleCount <= kClusterTriangles);
        next += c.triangleCount;
        std::set<std::uint32_t> vertices;
        for (std::uint32_t t = c.firstTriangle; t < c.firstTriangle + c.triangleCount; ++t) {
            const std::uint32_t* idx = &m.indices[3 * std::size_t(t)];
            glm::vec3 p[3];
            for (int k = 0; k < 3; ++k) {
                vertices.insert(idx[k]);
                CHECK(idx[k] >= c.firstVertex);
                CHECK(idx[k] < c.vertexEnd);
                p[k] = m.positions[idx[k]];
                CHECK(glm::length(glm::dvec3(p[k]) - glm::dvec3(c.centre)) <= double(c.radius));
            }
            if (c.coneCos > 0) {
                const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(p[1] - p[0]), glm::dvec3(p[2] - p[0])));
                CHECK(glm::dot(n, glm::dvec3(c.axis)) >= double(c.coneCos));
            }
        }
        CHECK(vertices.size() <= kClusterVertices);
        coned += c.coneCos > 0;
    }
    CHECK(next == m.triangleCount());
    CHECK(coned * 10 >= m.clusters.size() * 9);  // a smooth surface: nearly every cluster has a cone
    // Small meshes go without (the teapot's coarse levels, the primitives).
    Mesh small = buildMesh(Shape::Sphere, 16);
    buildClusters(small);
    CHECK(small.clusters.empty());
    buildClusters(small, true);
    CHECK(!small.clusters.empty());
}

TEST_CASE("a loaded model's levels carry the clusters cut from their own triangles", "[cluster][model]") {
    // The load makes each level's clusters on a second thread, beside the next level's
    // simplification: they must be what buildClusters cuts from the finished level, on every
    // level (the last included), and none where a level is under kMinClusteredTriangles.
    const std::shared_ptr<const Model> model = displacedModel(48);
    REQUIRE(model->levels.size() >= 4);
    std::size_t clustered = 0;
    for (std::size_t l = 0; l < model->levels.size(); ++l)
        for (const ModelPart& part : model->levels[l].parts) {
            INFO("level " << l);
            Mesh again = part.mesh;
            buildClusters(again);
            REQUIRE(part.mesh.clusters.size() == again.clusters.size());
            CHECK(part.mesh.clusters.empty() == (part.mesh.triangleCount() < kMinClusteredTriangles));
            for (std::size_t c = 0; c < again.clusters.size(); ++c) {
                const MeshCluster &a = part.mesh.clusters[c], &b = again.clusters[c];
                CHECK(a.firstTriangle == b.firstTriangle);
                CHECK(a.triangleCount == b.triangleCount);
                CHECK(a.firstVertex == b.firstVertex);
                CHECK(a.vertexEnd == b.vertexEnd);
                CHECK(a.ownBegin == b.ownBegin);
                CHECK(a.centre == b.centre);
                CHECK(a.radius == b.radius);
                CHECK(a.axis == b.axis);
                CHECK(a.coneCos == b.coneCos);
                CHECK(a.coneSin == b.coneSin);
                CHECK(a.minHeight == b.minHeight);
            }
            clustered += !part.mesh.clusters.empty();
        }
    CHECK(clustered >= 3);  // 27 648, 13 824 and 6 912 triangles
}

TEST_CASE("cluster culling drops no triangle that per-triangle culling keeps on screen, over many views", "[cluster]") {
    const std::shared_ptr<const Model> model = displacedModel(30);
    const Mesh& m = model->levels[0].parts[0].mesh;
    std::mt19937 rng(25);
    const int width = 160, height = 90;
    std::size_t clustersSeen = 0, clustersCulled = 0, backCulled = 0;
    for (int view = 0; view < 250; ++view) {
        const bool mirror = view % 4 == 1, backFaces = view % 4 == 2;
        const glm::mat4 world = randomWorld(rng, mirror);
        const Camera cam = randomCamera(rng);
        const glm::mat4 clipFromWorld = texview::clipFromWorld(cam, width, height);
        const float det = glm::determinant(glm::mat3(world));
        const float outward = (det < 0) != backFaces ? -1.0f : 1.0f;
        const ClusterCuller culler(clipFromWorld, world, cam.position, outward, true, width, height);
        const ClusterCuller frustumOnly(clipFromWorld, world, cam.position, outward, false, width, height);
        // The per-triangle stage as the renderer runs it, on every vertex.
        const glm::mat4 clipFromObject = clipFromWorld * world;
        std::vector<TransformedVertex> tv(m.positions.size());
        std::vector<unsigned> codes(m.positions.size());
        transformPositions(clipFromObject, world, m, 0, std::uint32_t(m.positions.size()), tv.data(), codes.data());
        for (const MeshCluster& c : m.clusters) {
            ++clustersSeen;
            if (culler.visible(c)) continue;
            ++clustersCulled;
            backCulled += frustumOnly.visible(c);
            for (std::uint32_t t = c.firstTriangle; t < c.firstTriangle + c.triangleCount; ++t) {
                const std::uint32_t* idx = &m.indices[3 * std::size_t(t)];
                if (!triangleSurvives(idx, tv.data(), codes.data(), cam.position, outward, true)) continue;
                // Kept per triangle: then it lies wholly outside the view, on the far side of one
                // of its planes (x, y in [-w, w], z in [-w, w]), and covers no sample.
                const glm::vec4 a = tv[idx[0]].clip, b = tv[idx[1]].clip, d = tv[idx[2]].clip;
                const auto outside = [&](auto dist) { return dist(a) < 0 && dist(b) < 0 && dist(d) < 0; };
                const bool off = outside([](glm::vec4 v) { return v.x + v.w; }) || outside([](glm::vec4 v) { return v.w - v.x; }) ||
                                 outside([](glm::vec4 v) { return v.y + v.w; }) || outside([](glm::vec4 v) { return v.w - v.y; }) ||
                                 outside([](glm::vec4 v) { return v.z + v.w; }) || outside([](glm::vec4 v) { return v.w - v.z; });
                INFO("view " << view << " cluster at triangle " << c.firstTriangle << " triangle " << t);
                REQUIRE(off);
            }
        }
    }
    // Not vacuous: a good share of the clusters go (a quarter here, where many views look past
    // the mesh or sit inside it), and back faces are a good part of it.
    CHECK(clustersCulled * 4 >= clustersSeen);
    INFO("culled " << clustersCulled << " of " << clustersSeen << ", " << backCulled << " as back faces");
    CHECK(backCulled * 4 >= clustersCulled);
}

TEST_CASE("frames drawn with clusters are the frames drawn triangle by triangle", "[cluster][render]") {
    const std::shared_ptr<const Model> model = displacedModel(30);
    // The same model with its clusters taken away: every draw culls triangle by triangle.
    Model plainModel = *model;
    for (ModelLevel& level : plainModel.levels)
        for (ModelPart& part : level.parts) part.mesh.clusters.clear();
    const std::shared_ptr<const Model> plain = std::make_shared<const Model>(std::move(plainModel));
    std::mt19937 rng(7);
    Scene s = test::tinyScene(128, 72);
    Object o;
    o.shape = Shape::Mesh;
    o.autoSegments = false;
    s.objects = {o};
    s.render.msaa = 1;
    Renderer withClusters, without;
    Framebuffer a, b;
    std::size_t fewer = 0;  // triangles set up without clusters that cover no pixel centre
    for (int view = 0; view < 15; ++view) {
        s.camera = randomCamera(rng);
        std::uniform_real_distribution<float> u(-1, 1), sc(0.5f, 1.5f);
        s.objects[0].position = glm::vec3(u(rng), u(rng), u(rng)) * 0.5f;
        s.objects[0].rotationDeg = glm::vec3(u(rng), u(rng), u(rng)) * 180.0f;
        s.objects[0].scale = {sc(rng) * (view % 3 == 1 ? -1.0f : 1.0f), sc(rng), sc(rng)};  // mirrored too
        s.objects[0].sides = view % 3 == 2 ? 2 : 0;  // both sides: a back-face draw too
        s.render.threads = std::array<int, 5>{1, 2, 3, 8, 64}[std::size_t(view % 5)];
        s.render.msaa = view % 4 == 3 ? 4 : 1;
        s.objects[0].model = model;
        const FrameStats sa = withClusters.render(s, a);
        s.objects[0].model = plain;
        const FrameStats sb = without.render(s, b);
        INFO("view " << view);
        // With one sample a pixel the clustered cull also drops small triangles whose box holds
        // one pixel centre they do not cover (vertex_simd.h, SmallTriangles): fewer set up, the
        // same pixels. Multisampled, the same triangles.
        if (s.render.msaa == 1) {
            CHECK(sa.trianglesDrawn <= sb.trianglesDrawn);
            fewer += sb.trianglesDrawn - std::min(sa.trianglesDrawn, sb.trianglesDrawn);
        } else {
            CHECK(sa.trianglesDrawn == sb.trianglesDrawn);
        }
        std::size_t colour = 0, depth = 0;
        for (std::size_t i = 0; i < a.color.size(); ++i) {
            colour += a.color[i] != b.color[i];
            depth += !(a.depth[i] == b.depth[i]);
        }
        CHECK(colour == 0);
        CHECK(depth == 0);
    }
    CHECK(fewer > 0);  // the small triangles' test ran
}
