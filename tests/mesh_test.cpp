// Shapes of SPEC §2: counts, winding, normals, texture coordinates and closedness.
#include <texview/mesh.h>

#include <catch2/catch.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <vector>

using namespace texview;

namespace {

using Key = std::tuple<long, long, long>;
Key quantise(glm::vec3 p) { return {std::lround(p.x * 1e5f), std::lround(p.y * 1e5f), std::lround(p.z * 1e5f)}; }

// Every edge, with split vertices merged by position, is used once in each direction.
bool watertight(const Mesh& m) {
    std::map<std::pair<Key, Key>, int> edges;
    for (std::size_t t = 0; t < m.triangleCount(); ++t)
        for (int i = 0; i < 3; ++i) {
            const Key a = quantise(m.positions[m.indices[3 * t + i]]);
            const Key b = quantise(m.positions[m.indices[3 * t + (i + 1) % 3]]);
            if (a == b) return false;  // degenerate triangle
            ++edges[{a, b}];
        }
    for (const auto& [e, n] : edges) {
        const auto back = edges.find({e.second, e.first});
        if (n != 1 || back == edges.end() || back->second != 1) return false;
    }
    return true;
}

// Counter-clockwise seen from outside: the face normal agrees with the vertex normals.
std::size_t inwardFaces(const Mesh& m) {
    std::size_t bad = 0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const std::uint32_t* i = &m.indices[3 * t];
        const glm::vec3 n = glm::cross(m.positions[i[1]] - m.positions[i[0]], m.positions[i[2]] - m.positions[i[0]]);
        const glm::vec3 vn = m.normals[i[0]] + m.normals[i[1]] + m.normals[i[2]];
        bad += glm::dot(n, vn) <= 0;
    }
    return bad;
}

}  // namespace

TEST_CASE("sphere: SPEC parametrisation, outward normals, closed", "[mesh]") {
    const Mesh m = buildMesh(Shape::Sphere, 32);
    CHECK(m.closed);
    CHECK(m.triangleCount() == 32u * 16u * 2u - 2u * 32u);  // pole rows are fans
    CHECK(watertight(m));
    CHECK(inwardFaces(m) == 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i];
        REQUIRE(glm::length(p) == Approx(1).margin(1e-5));
        REQUIRE(glm::length(m.normals[i] - p) < 1e-5f);
        // v = a / pi with z = cos a; u = b / 2pi with (x, y) = sin a (cos b, sin b)
        const float a = glm::pi<float>() * m.uvs[i].y, b = glm::two_pi<float>() * m.uvs[i].x;
        if (m.uvs[i].y > 0 && m.uvs[i].y < 1) {
            REQUIRE(p.x == Approx(std::sin(a) * std::cos(b)).margin(1e-5));
            REQUIRE(p.y == Approx(std::sin(a) * std::sin(b)).margin(1e-5));
        }
        REQUIRE(p.z == Approx(std::cos(a)).margin(1e-5));
    }
}

TEST_CASE("cylinder: radius 1, z in [-1,1], capped, hard rims, rows along the axis", "[mesh]") {
    for (const int rows : {1, 5}) {
        INFO("rows " << rows);
        const Mesh m = buildMesh(Shape::Cylinder, 24, rows);
        CHECK(m.triangleCount() == 24u * 2u * std::size_t(rows) + 2u * 24u);
        CHECK(watertight(m));
        CHECK(inwardFaces(m) == 0);
        std::size_t capVertices = 0, sideVertices = 0;
        for (std::size_t i = 0; i < m.positions.size(); ++i) {
            const glm::vec3 p = m.positions[i], n = m.normals[i];
            if (std::abs(n.z) == 1) {
                ++capVertices;
                REQUIRE(p.z == n.z);
                REQUIRE(m.uvs[i].x == Approx((p.x + 1) / 2));
                REQUIRE(m.uvs[i].y == Approx((p.y + 1) / 2));
            } else {
                ++sideVertices;
                REQUIRE(n.z == 0);
                REQUIRE(std::hypot(p.x, p.y) == Approx(1));
                REQUIRE(m.uvs[i].y == Approx((p.z + 1) / 2));
            }
        }
        CHECK(capVertices == 2u * 25u);  // each cap: centre + ring, apart from the side's rim vertices
        CHECK(sideVertices == std::size_t(rows + 1) * 25u);
    }
    // One row is the SPEC §2 mesh, vertex for vertex.
    const Mesh spec = buildMesh(Shape::Cylinder, 24), one = buildMesh(Shape::Cylinder, 24, 1);
    CHECK(spec.positions == one.positions);
    CHECK(spec.indices == one.indices);
}

TEST_CASE("cube: [-1,1]^3, segments x segments quads per face, SPEC face uv axes", "[mesh]") {
    const Mesh m = buildMesh(Shape::Cube, 3);
    CHECK(m.triangleCount() == 6u * 3u * 3u * 2u);
    CHECK(watertight(m));
    CHECK(inwardFaces(m) == 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i], n = m.normals[i];
        int k = 0;
        while (std::abs(n[k]) != 1) ++k;
        REQUIRE(p[k] == n[k]);
        REQUIRE(m.uvs[i].x == Approx((p[(k + 1) % 3] + 1) / 2));
        REQUIRE(m.uvs[i].y == Approx((p[(k + 2) % 3] + 1) / 2));
    }
}

TEST_CASE("plane: [-1,1]^2 at z = 0, normal +z, open", "[mesh]") {
    const Mesh m = buildMesh(Shape::Plane, 4);
    CHECK_FALSE(m.closed);
    CHECK(m.triangleCount() == 4u * 4u * 2u);
    CHECK(inwardFaces(m) == 0);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        REQUIRE(m.positions[i].z == 0);
        REQUIRE(m.normals[i] == glm::vec3(0, 0, 1));
        REQUIRE(m.uvs[i].x == Approx((m.positions[i].x + 1) / 2));
        REQUIRE(m.uvs[i].y == Approx((m.positions[i].y + 1) / 2));
    }
}

TEST_CASE("placeObject: the transform, its inverse transpose, mirroring, back side and culling", "[mesh]") {
    Camera cam;
    cam.position = {0, -5, 2};  // looking at the origin, from a little above the xy plane
    const Frustum frustum(clipFromWorld(cam, 320, 240));
    Object o;
    o.shape = Shape::Cube;
    o.scale = {2, 1, 1};
    Placement p = placeObject(o, frustum, cam.position);
    CHECK(p.visible);
    CHECK(p.det == Approx(2));
    CHECK(p.normalFromObject[0][0] == Approx(0.5f));  // a stretch along x shrinks normals along x
    CHECK_FALSE(p.backSide);                           // closed shapes are culled, never lit from behind

    o.scale = {-1, 1, 1};
    CHECK(placeObject(o, frustum, cam.position).det == Approx(-1));  // mirrored: the winding flips

    o.scale = {1, 0, 1};
    p = placeObject(o, frustum, cam.position);
    CHECK(p.det == 0);
    CHECK_FALSE(p.visible);  // flattened to nothing

    o.scale = {1, 1, 1};
    o.position = {0, -50, 0};  // behind the camera
    CHECK_FALSE(placeObject(o, frustum, cam.position).visible);
    o.position = {40, 0, 0};  // far off to the side
    CHECK_FALSE(placeObject(o, frustum, cam.position).visible);
    o.position = {3.0f, 0, 0};  // off centre, still in view
    CHECK(placeObject(o, frustum, cam.position).visible);

    o = Object{};
    o.shape = Shape::Plane;  // normal +z, and the camera above it: its front
    CHECK_FALSE(placeObject(o, frustum, cam.position).backSide);
    o.rotationDeg = {180, 0, 0};  // turned over: the camera sees its back, lit with -N
    CHECK(placeObject(o, frustum, cam.position).backSide);
}

#include <texview/renderer.h>

TEST_CASE("segments auto: the smallest cached level whose projected error is under lod_tolerance_px", "[mesh][lod]") {
    Scene s;
    s.render.width = 1280;
    s.render.height = 720;
    s.render.shading = Shading::Phong;
    Object o;
    o.shape = Shape::Sphere;
    o.autoSegments = true;
    const float focal = 360.0f / std::tan(glm::radians(30.0f));
    const auto at = [&](float dist) {
        o.position = s.camera.position + glm::vec3(0, dist, 0);
        return segmentsFor(o, viewOf(s), s.render).segments;
    };
    // Untextured under Phong only the silhouette counts: the sagitta of a facet, (2 pi / n)^2 / 8 for
    // a unit sphere, seen from the nearest point of the surface (dist - 1).
    const auto silhouettePx = [&](int n, float dist) {
        const float c = glm::two_pi<float>() / float(n);
        return c * c / 8.0f * focal / (dist - 1.0f);
    };
    const std::vector<int> levels{8, 12, 16, 24, 32, 48, 64, 96, 128, 192, 256, 384, 512, 768, 1024};
    int previous = 1 << 20;
    for (float dist : {1.5f, 3.0f, 6.0f, 12.0f, 24.0f, 48.0f, 96.0f}) {
        const int n = at(dist);
        INFO("distance " << dist << ", segments " << n);
        const auto level = std::find(levels.begin(), levels.end(), n);
        REQUIRE(level != levels.end());  // one of a few cached meshes
        CHECK(n <= previous);            // farther never needs more
        if (n != levels.front() && n != levels.back()) {
            CHECK(silhouettePx(n, dist) <= 0.5f * 1.001f);
            CHECK(silhouettePx(*(level - 1), dist) > 0.5f);
        }
        previous = n;
    }
    // A texture shifts across an oblique facet too, Gouraud misses highlights, a looser
    // tolerance allows coarser meshes.
    const int plain = at(12);
    o.texture.type = TextureType::Image;
    CHECK(at(12) > plain);
    o.texture.type = TextureType::None;
    s.render.shading = Shading::Gouraud;
    CHECK(at(12) > plain);
    s.render.shading = Shading::Phong;
    s.render.lodTolerancePx = 4;
    CHECK(at(12) < plain);
    s.render.lodTolerancePx = 0.5f;

    // The near plane cutting a large sphere: its tight cut circle needs more than the silhouette.
    o.scale = glm::vec3(10);
    s.camera.near = 1;
    s.camera.target = s.camera.position + glm::vec3(0, 1, 0);  // looking straight at it
    const int outside = at(10 + 1.5f);
    const int cut = at(10 + 0.99f);
    CHECK(cut > outside);
    o.scale = glm::vec3(1);

    // Flat faces: exact under Phong and perspective texture coordinates; Gouraud subdivides a
    // large close face as its lighting needs, and a far one less.
    o.shape = Shape::Plane;
    o.scale = {10, 10, 1};
    o.position = s.camera.position + glm::vec3(0, 10, -2);
    CHECK(segmentsFor(o, viewOf(s), s.render).segments == 1);
    s.render.shading = Shading::Gouraud;
    const int closeFace = segmentsFor(o, viewOf(s), s.render).segments;
    CHECK(closeFace > 4);
    o.position = s.camera.position + glm::vec3(0, 150, -2);
    CHECK(segmentsFor(o, viewOf(s), s.render).segments < closeFace);
    o.shape = Shape::Cube;
    s.render.shading = Shading::Phong;
    CHECK(segmentsFor(o, viewOf(s), s.render).segments == 1);

    // Flat shading holds one colour per facet: the facet itself must be under 2 * tolerance pixels
    // on screen, so a sphere seen at 12 gets about its circumference in pixels, far more than
    // Gouraud needs; a far one fewer.
    o.shape = Shape::Sphere;
    o.scale = glm::vec3(1);
    s.render.shading = Shading::Gouraud;
    const int gouraud = at(12);
    s.render.shading = Shading::Flat;
    const int flat = at(12);
    CHECK(flat > gouraud);
    CHECK(float(flat) >= glm::two_pi<float>() * focal / 11.0f / (2 * s.render.lodTolerancePx));
    CHECK(at(48) < flat);
    o.material.kd = o.material.ks = 0;  // ambient alone: one colour everywhere, only the silhouette counts
    CHECK(at(12) == plain);
    o.material = Material{};

    // A cylinder is straight along its axis: one row under Phong, rows under Gouraud where a bump
    // or the highlight varies along it, and more for a bump than for the lighting alone.
    o.shape = Shape::Cylinder;
    o.scale = {1, 1, 3};
    o.position = s.camera.position + glm::vec3(0, 6, 0);
    s.render.shading = Shading::Phong;
    CHECK(segmentsFor(o, viewOf(s), s.render).rows == 1);
    s.render.shading = Shading::Gouraud;
    const int lightingRows = segmentsFor(o, viewOf(s), s.render).rows;
    CHECK(lightingRows > 1);
    o.bump.amplitude = 0.3f;
    o.bump.frequency = 6;
    CHECK(segmentsFor(o, viewOf(s), s.render).rows > lightingRows);
    o.bump = Bump{};
    // Affine texture coordinates bend an image across a facet, along the axis too; a solid
    // texture reads no per-vertex coordinates, so affine changes nothing for it.
    s.render.shading = Shading::Phong;
    s.render.texcoords = TexCoordMode::Affine;
    o.texture.type = TextureType::Image;
    CHECK(segmentsFor(o, viewOf(s), s.render).rows > 1);
    o.texture.type = TextureType::Procedural;
    const Tessellation affineSolid = segmentsFor(o, viewOf(s), s.render);
    s.render.texcoords = TexCoordMode::Perspective;
    CHECK(affineSolid == segmentsFor(o, viewOf(s), s.render));
    o.texture.type = TextureType::None;
    o.scale = glm::vec3(1);
    o.autoSegments = false;
    o.segments = 7;
    CHECK(segmentsFor(o, viewOf(s), s.render) == Tessellation{7, 1});
}

TEST_CASE("triangleCount(shape, tessellation) is the built mesh's", "[mesh][lod]") {
    for (const Shape shape : {Shape::Sphere, Shape::Cylinder, Shape::Cube, Shape::Plane})
        for (const int n : {1, 3, 8, 33})
            for (const int rows : {1, 4}) {
                INFO("shape " << int(shape) << ", segments " << n << ", rows " << rows);
                CHECK(triangleCount(shape, {n, rows}) == buildMesh(shape, n, rows).triangleCount());
            }
}

TEST_CASE("tessellateFrame: auto objects are coarsened together to the frame's triangle budget", "[mesh][lod]") {
    Scene s;
    s.render.width = 1280;
    s.render.height = 720;
    s.render.shading = Shading::Gouraud;
    s.camera.position = {0, -16, 0};
    s.camera.target = {0, 0, 0};
    s.camera.up = {0, 0, 1};
    for (int i = 0; i < 100; ++i) {  // a 10 x 10 wall of spheres filling the view
        Object o;
        o.shape = Shape::Sphere;
        o.autoSegments = true;
        o.position = {float(i % 10) * 2.2f - 9.9f, 0, float(i / 10) * 2.2f - 9.9f};
        s.objects.push_back(o);
    }
    const View view = viewOf(s);
    const auto autoTriangles = [&](const FrameTessellation& f) {
        double n = 0;
        for (std::size_t i = 0; i < s.objects.size(); ++i) n += double(triangleCount(s.objects[i].shape, f.objects[i]));
        return n;
    };
    const double budget = autoTriangleBudget(view);
    CHECK(budget == double(kAutoTrianglesPerPixel) * view.width * view.height);
    CHECK(autoTriangleBudget({s.camera, 160, 90}) == kMinAutoTriangles);  // a small frame keeps a floor
    // Under Gouraud the wall fits: every object gets its own segmentsFor, at the scene's tolerance.
    FrameTessellation f = tessellateFrame(s, view);
    CHECK(f.tolerancePx == s.render.lodTolerancePx);
    CHECK(autoTriangles(f) <= budget);
    for (std::size_t i = 0; i < s.objects.size(); ++i) CHECK(f.objects[i] == segmentsFor(s.objects[i], view, s.render));
    // Flat shading asks for facets of a pixel: over budget, so the tolerance doubles until it fits.
    s.render.shading = Shading::Flat;
    double wanted = 0;
    for (const Object& o : s.objects) wanted += double(triangleCount(o.shape, segmentsFor(o, view, s.render)));
    REQUIRE(wanted > budget);
    f = tessellateFrame(s, view);
    CHECK(f.tolerancePx > s.render.lodTolerancePx);
    CHECK(autoTriangles(f) <= budget);
    RenderSettings looser = s.render;
    looser.lodTolerancePx = f.tolerancePx / 2;  // the step before did not fit
    double before = 0;
    for (const Object& o : s.objects) before += double(triangleCount(o.shape, segmentsFor(o, view, looser)));
    CHECK(before > budget);
    // On a large frame the budget stops at kMaxAutoTriangles in all (the records' memory).
    const View big{s.camera, 4096, 4096};
    const FrameTessellation huge = tessellateFrame(s, big);
    double onScreen = 0;
    for (std::size_t i = 0; i < s.objects.size(); ++i)
        if (huge.counted[i]) onScreen += double(triangleCount(s.objects[i].shape, huge.objects[i]));
    CHECK(onScreen <= kMaxAutoTriangles);
    CHECK(onScreen > kMaxAutoTriangles / 8);  // coarsened only as far as needed
    CHECK(huge.tolerancePx > s.render.lodTolerancePx);
    // Fixed counts are the scene's own, whatever the budget.
    s.objects[0].autoSegments = false;
    s.objects[0].segments = 7;
    CHECK(tessellateFrame(s, view).objects[0] == Tessellation{7, 1});
}

TEST_CASE("Renderer::tessellationUsed reports what the last frame drew", "[mesh][lod]") {
    Scene s;
    s.render.width = 160;
    s.render.height = 90;
    Object o;
    o.shape = Shape::Cylinder;
    o.autoSegments = true;
    o.position = s.camera.target;
    s.render.shading = Shading::Gouraud;  // a bump lit per vertex: rows along the axis
    o.bump.amplitude = 0.3f;
    o.bump.frequency = 6;
    s.objects.push_back(o);
    o.bump = Bump{};
    o.autoSegments = false;
    o.segments = 7;
    s.objects.push_back(o);
    Renderer renderer;
    Framebuffer fb;
    CHECK(renderer.tessellationUsed(0) == Tessellation{0, 0});  // no frame yet
    renderer.render(s, fb);
    CHECK(renderer.tessellationUsed(0) == segmentsFor(s.objects[0], viewOf(s), s.render));
    CHECK(renderer.tessellationUsed(0).rows > 1);
    CHECK(renderer.tessellationUsed(1) == Tessellation{7, 1});
    CHECK(renderer.tessellationUsed(2) == Tessellation{0, 0});
}
