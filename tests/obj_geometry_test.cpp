// OBJ geometry as other tools write it (issues 28, 29, 30): relative indices, concave and huge
// polygons, separators and line endings, coordinates near the float range.
#include "support.h"

#include <texview/model.h>
#include <texview/reference.h>
#include <texview/renderer.h>

#include <catch2/catch.hpp>

#include <glm/glm.hpp>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

using namespace texview;

namespace {

Model load(const std::string& text, const std::string& label = "g.obj") {
    Result<Model> m = parseModel(text, label, "");
    INFO(text.substr(0, 200));
    REQUIRE(m);
    return std::move(*m);
}

std::string loadError(const std::string& text, const std::string& label = "g.obj") {
    Result<Model> m = parseModel(text, label, "");
    REQUIRE_FALSE(m);
    return m.error();
}

// The triangles in file units, corner by corner, in the order of `full`'s triangles sorted, so two
// loads of the same geometry compare equal whatever order the optimiser chose.
std::vector<std::array<glm::vec3, 3>> fileTriangles(const Model& m) {
    const glm::mat4 f = m.fileFromObject();
    std::vector<std::array<glm::vec3, 3>> out;
    const Mesh full = m.fullMesh();
    for (std::size_t t = 0; t < full.triangleCount(); ++t) {
        std::array<glm::vec3, 3> tri;
        for (int k = 0; k < 3; ++k) tri[std::size_t(k)] = glm::vec3(f * glm::vec4(full.positions[full.indices[3 * t + std::size_t(k)]], 1));
        // Rotated so that the smallest corner leads: the winding is kept.
        std::size_t lead = 0;
        const auto less = [](glm::vec3 a, glm::vec3 b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
        for (std::size_t k = 1; k < 3; ++k)
            if (less(tri[k], tri[lead])) lead = k;
        out.push_back({tri[lead], tri[(lead + 1) % 3], tri[(lead + 2) % 3]});
    }
    std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 p = a[std::size_t(k)], q = b[std::size_t(k)];
            if (p != q) return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
        }
        return false;
    });
    return out;
}

// An OBJ face of the given 2D outline (z = 0), counter-clockwise.
std::string polygonObj(const std::vector<glm::vec2>& outline) {
    std::ostringstream s;
    for (glm::vec2 p : outline) s << "v " << p.x << " " << p.y << " 0\n";
    s << "f";
    for (std::size_t i = 0; i < outline.size(); ++i) s << " " << i + 1;
    s << "\n";
    return s.str();
}

double signedArea(const std::vector<glm::vec2>& p) {
    double a = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const glm::dvec2 u(p[i]), v(p[(i + 1) % p.size()]);
        a += u.x * v.y - u.y * v.x;
    }
    return a / 2;
}

// Even-odd point in polygon: a ring's bridge is crossed twice, so the hole stays out.
bool inside(const std::vector<glm::vec2>& poly, glm::dvec2 q) {
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const glm::dvec2 a(poly[i]), b(poly[j]);
        if ((a.y > q.y) != (b.y > q.y) && q.x < (b.x - a.x) * (q.y - a.y) / (b.y - a.y) + a.x) in = !in;
    }
    return in;
}

// The cut covers the polygon exactly: every triangle faces +z (the outline's winding) and lies
// inside it, and their areas sum to the polygon's.
void checkCut(const std::vector<glm::vec2>& outline, std::size_t expectTriangles) {
    const Model m = load(polygonObj(outline));
    const auto tris = fileTriangles(m);
    CHECK(tris.size() == expectTriangles);
    double area = 0;
    for (const auto& t : tris) {
        const glm::dvec3 a(t[0]), b(t[1]), c(t[2]);
        const double z = glm::cross(b - a, c - a).z / 2;
        INFO("triangle " << a.x << "," << a.y << " " << b.x << "," << b.y << " " << c.x << "," << c.y);
        CHECK(z >= 0);
        area += z;
        if (z > 1e-9) CHECK(inside(outline, glm::dvec2((a + b + c) / 3.0)));
    }
    CHECK(area == Approx(signedArea(outline)).epsilon(1e-5));
}

}  // namespace

TEST_CASE("obj: relative indices count back from the vertices read before the face", "[model]") {
    // Issue 30: vertices after a face, and faces of each index kind, written both ways.
    const std::string relative =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
        "f -3/-3/-1 -2/-2/-1 -1/-1/-1\n"
        "v 5 5 5\nv 6 5 5\nv 5 6 5\nvt 0.5 0.5\n"
        "f -3/-1/-1 -2/-2/-1 -1/-3/-1\n"
        "f -6/-4/-1 -2/-2/-1 -1/-1/-1\n"
        "v 9 0 1\n"
        "f -1/1/1 1/-1/1 2/2/1\n";
    const std::string absolute =
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
        "f 1/1/1 2/2/1 3/3/1\n"
        "v 5 5 5\nv 6 5 5\nv 5 6 5\nvt 0.5 0.5\n"
        "f 4/4/1 5/3/1 6/2/1\n"
        "f 1/1/1 5/3/1 6/4/1\n"
        "v 9 0 1\n"
        "f 7/1/1 1/4/1 2/2/1\n";
    const Model r = load(relative), a = load(absolute);
    REQUIRE(r.triangleCount() == 4);
    CHECK(fileTriangles(r) == fileTriangles(a));
    // Texture coordinates too: the same set of (position, uv) corners.
    std::map<std::tuple<float, float, float>, std::vector<std::pair<float, float>>> ur, ua;
    const Mesh rf = r.fullMesh(), af = a.fullMesh();
    for (std::size_t i = 0; i < rf.positions.size(); ++i) {
        const glm::vec3 p = rf.positions[i];
        ur[{p.x, p.y, p.z}].push_back({rf.uvs[i].x, rf.uvs[i].y});
    }
    for (std::size_t i = 0; i < af.positions.size(); ++i) {
        const glm::vec3 p = af.positions[i];
        ua[{p.x, p.y, p.z}].push_back({af.uvs[i].x, af.uvs[i].y});
    }
    for (auto* m : {&ur, &ua})
        for (auto& [k, v] : *m) std::sort(v.begin(), v.end());
    CHECK(ur == ua);
    // The issue's own file: the face is the first three vertices, not the last three.
    const Model issue = load("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\n");
    const auto t = fileTriangles(issue);
    REQUIRE(t.size() == 1);
    CHECK(t[0] == std::array<glm::vec3, 3>{glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)});
}

TEST_CASE("obj: concave polygons are cut along their outline", "[model]") {
    // An L: a fan from its first corner would cover the notch.
    checkCut({{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 4);
    // The same L starting at its reflex corner, and turned.
    checkCut({{1, 1}, {1, 2}, {0, 2}, {0, 0}, {2, 0}, {2, 1}}, 4);
    // Collinear corners along the edges, a reflex one among them.
    checkCut({{0, 0}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {3, 2}, {2, 2}, {2, 1}, {1, 1}, {0, 1}}, 8);
    // A ring: outer square counter-clockwise, a bridge in, the hole clockwise, the bridge out.
    checkCut({{0, 0}, {4, 0}, {4, 4}, {0, 4}, {0, 0}, {1, 1}, {1, 3}, {3, 3}, {3, 1}, {1, 1}}, 8);
    // A comb of 40 teeth, and a star: many reflex corners.
    std::vector<glm::vec2> comb;
    for (int i = 0; i < 40; ++i) comb.insert(comb.end(), {{float(2 * i), 1}, {float(2 * i + 1), 5}, {float(2 * i + 2), 1}});
    comb.push_back({80, 0});
    comb.push_back({0, 0});
    std::reverse(comb.begin(), comb.end());  // counter-clockwise
    checkCut(comb, comb.size() - 2);
    std::vector<glm::vec2> star;
    for (int i = 0; i < 64; ++i) {
        const float a = float(i) * 6.2831853f / 64, r = i % 2 ? 1.0f : 0.4f;
        star.push_back({r * std::cos(a), r * std::sin(a)});
    }
    checkCut(star, 62);
    // Convex ones stay the fan from the first corner: the triangles files always got.
    const Model hexagon = load("v 0 0 0\nv 2 0 0\nv 3 1 0\nv 2 2 0\nv 0 2 0\nv -1 1 0\nf 1 2 3 4 5 6\n");
    const auto hex = fileTriangles(hexagon);
    REQUIRE(hex.size() == 4);
    int atFirst = 0;
    for (const auto& t : hex) atFirst += t[0] == glm::vec3(0, 0, 0) || t[1] == glm::vec3(0, 0, 0) || t[2] == glm::vec3(0, 0, 0);
    CHECK(atFirst == 4);  // every triangle has the first corner
}

TEST_CASE("obj: a ring drawn through its bridge shows the background in its hole", "[model][render]") {
    Scene s = test::tinyScene(64, 64);
    s.camera.position = {0, 0, 5};
    s.camera.up = {0, 1, 0};
    s.light.position = {0, 0, 5};
    Object o;
    o.shape = Shape::Mesh;
    o.model = std::make_shared<const Model>(
        load(polygonObj({{-2, -2}, {2, -2}, {2, 2}, {-2, 2}, {-2, -2}, {-1, -1}, {-1, 1}, {1, 1}, {1, -1}, {-1, -1}})));
    s.objects.push_back(o);
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    CHECK(fb.objectId[fb.index(32, 32)] == -1);  // the hole
    CHECK(fb.objectId[fb.index(32, 12)] == 0);   // the ring
    CHECK(fb.objectId[fb.index(12, 32)] == 0);
}

TEST_CASE("obj: one polygon of many corners is cut in linear time", "[model]") {
    // Issue 29 H3: a fan of N corners put one vertex in N triangles, which the vertex-cache
    // optimiser takes N^2 for (100 000 corners: 26 s). Past 256 corners a convex polygon is a
    // zigzag strip, no vertex in more than 4 triangles, covering it exactly.
    std::vector<glm::vec2> circle;
    for (int i = 0; i < 2000; ++i) {
        const float a = float(i) * 6.2831853f / 2000;
        circle.push_back({std::cos(a), std::sin(a)});
    }
    checkCut(circle, 1998);
    const Model m = load(polygonObj(circle));
    std::map<std::tuple<float, float, float>, int> valence;
    const Mesh full = m.fullMesh();
    for (std::uint32_t i : full.indices) {
        const glm::vec3 p = full.positions[i];
        ++valence[{p.x, p.y, p.z}];
    }
    int most = 0;
    for (const auto& [p, n] : valence) most = std::max(most, n);
    CHECK(most <= 4);
    // A concave one past the cap of 4096 corners is a strip too (bounded time), with a warning
    // that names its line.
    std::vector<glm::vec2> star;
    for (int i = 0; i < 5000; ++i) {
        const float a = float(i) * 6.2831853f / 5000, r = i % 2 ? 1.0f : 0.6f;
        star.push_back({r * std::cos(a), r * std::sin(a)});
    }
    const Model big = load(polygonObj(star), "star.obj");
    CHECK(big.triangleCount() == 4998);
    REQUIRE(big.warnings.size() == 1);
    CHECK(big.warnings[0] == "star.obj:5001: concave face of 5000 corners cut as a strip across it, not along its "
                             "outline (concave faces of up to 4096 corners are)");
}

TEST_CASE("obj: separators and line endings as other tools write them read as the plain file", "[model]") {
    // Issue 29 U2: each read as the plain file, or refused for the real cause.
    const std::string verts = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n", plain = verts + "f 1 2 4 3\n";
    const auto plainTris = fileTriangles(load(plain));
    REQUIRE(plainTris.size() == 2);
    CHECK(fileTriangles(load("v 0 0 0\nv\f1 0 0\nv 0\v1 0\nv 1\f1\v0\nf 1\f2 4\v3\n")) == plainTris);
    CHECK(fileTriangles(load("v 0 0 0\rv 1 0 0\rv 0 1 0\rv 1 1 0\rf 1 2 4 3\r")) == plainTris);
    CHECK(fileTriangles(load("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 1 1 0\r\nf 1 2 4 3")) == plainTris);
    CHECK(fileTriangles(load(verts + "f 1/ 2/ 4/ 3/\n")) == plainTris);
    CHECK(fileTriangles(load("vn 0 0 1\n" + verts + "f 1// 2// 4// 3//\n")) == plainTris);
    // "1/2/" is the corner with its texture coordinate.
    const Model uv = load("vt 0 0\nvt 1 0\nvt 0 1\n" + verts + "f 1/1/ 2/2/ 3/3/\n");
    CHECK(uv.hasUvs);
    // Line numbers count CR-only lines as lines.
    CHECK(loadError("v 0 0 0\rv 1 0 0\rv x 1 0\rf 1 2 3\r") == "g.obj:3: vertex coordinate 'x' is not a number");
    CHECK(loadError("v 0 0 0\r\nv 1 0 0\r\n\r\nf 1 2 9\r\n") == "g.obj:4: vertex index 9 out of range (the file has 2)");
}

TEST_CASE("obj: vertices beyond the scene's coordinate range are refused by line", "[model]") {
    // Issue 29 W5: at +-3e38 the fit overflowed and the frame came out empty, exit 0.
    CHECK(loadError("v -3e38 0 0\nv 3e38 0 0\nv 0 3e38 0\nf 1 2 3\n") ==
          "g.obj:1: vertex coordinate -3e38 is beyond +-1e9, the largest a scene may hold");
    CHECK(loadError("v 0 0 0\nv 1 0 0\nv 0 0 1.5e9\nf 1 2 3\n") ==
          "g.obj:3: vertex coordinate 1.5e9 is beyond +-1e9, the largest a scene may hold");
    // Up to the limit it loads, fitted into [-1,1] like any other model.
    const Model m = load("v -1e9 0 0\nv 1e9 0 0\nv 0 1e9 0\nf 1 2 3\n");
    CHECK(m.halfExtent == 1e9f);
    // Texture coordinates and normals are not positions: large ones are not refused.
    CHECK(load("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 1e20 0\nf 1/1 2/1 3/1\n").triangleCount() == 1);
}

TEST_CASE("obj: vertex colours are read per vertex and carried through the levels", "[model]") {
    const Model m = load("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nv 1 1 0\nf 1 2 3\nf 2 4 3\n");
    const Mesh full = m.fullMesh();
    REQUIRE(full.colors.size() == full.positions.size());
    const glm::mat4 f = m.fileFromObject();
    std::map<std::pair<float, float>, glm::vec3> byPosition;
    for (std::size_t i = 0; i < full.positions.size(); ++i) {
        const glm::vec3 p = glm::vec3(f * glm::vec4(full.positions[i], 1));
        byPosition[{p.x, p.y}] = full.colors[i];
    }
    CHECK(byPosition[{0.0f, 0.0f}] == glm::vec3(1, 0, 0));
    CHECK(byPosition[{1.0f, 0.0f}] == glm::vec3(0, 1, 0));
    CHECK(byPosition[{0.0f, 1.0f}] == glm::vec3(0, 0, 1));
    CHECK(byPosition[{1.0f, 1.0f}] == glm::vec3(1, 1, 1));  // none written: white
    for (const ModelLevel& level : m.levels)
        for (const ModelPart& part : level.parts) CHECK(part.mesh.colors.size() == part.mesh.positions.size());
    // Without colours the field stays empty, on every level.
    const Model plain = load("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    CHECK(plain.fullMesh().colors.empty());
    // A coloured sphere keeps them on its coarser levels.
    std::string sphere = test::sphereObj(48);
    std::string coloured;
    std::istringstream in(sphere);
    for (std::string line; std::getline(in, line);) coloured += line + (line.rfind("v ", 0) == 0 ? " 0.25 0.5 1\n" : "\n");
    const Model cs = load(coloured);
    REQUIRE(cs.levels.size() >= 2);
    for (const ModelPart& part : cs.levels.back().parts) {
        REQUIRE(part.mesh.colors.size() == part.mesh.positions.size());
        for (glm::vec3 c : part.mesh.colors) CHECK(c == glm::vec3(0.25f, 0.5f, 1));
    }
}

namespace {

// A hemisphere of 32 x 8 quads, open at its rim (z = 0), its dome towards +z, with or without
// its own normals; `inward` winds it clockwise seen from outside.
std::string hemisphereObj(bool normals, bool inward) {
    std::ostringstream s;
    const int n = 32, rows = 8;
    for (int j = 0; j <= rows; ++j)
        for (int i = 0; i < n; ++i) {
            const float th = float(j) / rows * 1.5707963f, ph = float(i) / n * 6.2831853f;
            const glm::vec3 p(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
            s << "v " << p.x << " " << p.y << " " << p.z << "\n";
            if (normals) s << "vn " << p.x << " " << p.y << " " << p.z << "\n";
        }
    const auto at = [&](int j, int i) { return j * n + (i % n) + 1; };
    for (int j = 0; j < rows; ++j)
        for (int i = 0; i < n; ++i) {
            int q[4] = {at(j, i), at(j + 1, i), at(j + 1, i + 1), at(j, i + 1)};  // counter-clockwise from outside
            if (inward) std::swap(q[1], q[3]);
            s << "f";
            for (int k : q) s << " " << k << (normals ? "//" + std::to_string(k) : "");
            s << "\n";
        }
    return s.str();
}

Object objectOf(const Model& m, int sides) {
    Object o;
    o.shape = Shape::Mesh;
    o.model = std::make_shared<const Model>(m);
    o.sides = sides;
    o.autoSegments = false;
    return o;
}

}  // namespace

TEST_CASE("obj: an open mesh draws both sides, lit with the flipped normal inside", "[model][render][reference]") {
    // Issue 28 §6: a bowl seen from above, its inside facing the camera and the light.
    const Model bowl = load(hemisphereObj(true, false));
    CHECK(bowl.open);
    CHECK(bowl.warnings.empty());
    CHECK_FALSE(load(test::sphereObj(16)).open);  // a closed sphere keeps back-face culling
    Scene s = test::tinyScene(48, 48);
    s.camera.position = {0, 0, -4};  // below the dome's open side: its inside faces the camera
    s.camera.up = {0, 1, 0};
    s.light.position = {0, 0, -6};
    s.render.msaa = 1;
    Renderer r;
    Framebuffer fb;
    for (int sides : {0, 2, 1}) {
        INFO("sides " << sides);
        s.objects = {objectOf(bowl, sides)};
        const FrameStats st = r.render(s, fb);
        CHECK(st.trianglesIn == bowl.triangleCount());  // a two-sided part counts once
        const std::uint32_t c = fb.color[fb.index(24, 24)];
        if (sides == 1) {
            CHECK(fb.objectId[fb.index(24, 24)] == -1);  // culled: the background, as before
            continue;
        }
        REQUIRE(fb.objectId[fb.index(24, 24)] == 0);
        // Lit from the camera's side with -N: bright, not the ambient-only black of +N.
        CHECK(int(c & 255) > 150);
        // The reference casts through the same faces and lights them the same way.
        ReferenceCaster caster(s, viewOf(s));
        int object = -2;
        const glm::vec3 ref = caster.castPixel(24, 24, &object, nullptr);
        CHECK(object == 0);
        CHECK(std::abs(int(c & 255) - int(std::lround(255 * glm::clamp(ref.x, 0.0f, 1.0f)))) <= 3);
    }
    // From outside, the dome draws its front faces only: the same pixels as a one-sided draw.
    s.camera.position = {0, 0, 4};
    s.light.position = {0, 0, 6};
    Framebuffer one, two;
    s.objects = {objectOf(bowl, 1)};
    r.render(s, one);
    s.objects = {objectOf(bowl, 0)};
    r.render(s, two);
    CHECK(one.color == two.color);
}

TEST_CASE("obj: a mesh is open by its edges between positions equal in value, -0 as 0", "[model]") {
    // A tetrahedron written as four faces of their own corners (12 positions, each equal in value
    // to two others), one of them written with -0 where the others say 0: closed. Without one of
    // its faces it is open, and so is a pair of faces sharing only a corner's value.
    const auto tetra = [](bool all) {
        const char* p[4] = {"0 0 0", "1 0 0", "0 1 0", "0 0 1"};
        const char* minusZero = "-0 0 -0";
        const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
        std::ostringstream s;
        int n = 0;
        for (int f = 0; f < (all ? 4 : 3); ++f) {
            for (int k = 0; k < 3; ++k) s << "v " << (f == 3 && faces[f][k] == 0 ? minusZero : p[faces[f][k]]) << "\n";
            s << "f " << n + 1 << " " << n + 2 << " " << n + 3 << "\n";
            n += 3;
        }
        return s.str();
    };
    CHECK_FALSE(load(tetra(true)).open);
    CHECK(load(tetra(false)).open);
    CHECK(load("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 0\nv -1 0 0\nv 0 -1 0\nf 1 2 3\nf 4 5 6\n").open);
    // Many positions of few values: the table's collisions and repeats (a closed sphere's
    // corners, each written once a face).
    std::istringstream sphere(test::sphereObj(24));
    std::vector<std::string> v;
    std::ostringstream unshared;
    std::size_t n = 0;
    for (std::string line; std::getline(sphere, line);) {
        if (line.rfind("v ", 0) == 0) v.push_back(line);
        if (line.rfind("f ", 0) != 0) continue;
        std::istringstream f(line.substr(2));
        std::string corner, face = "f";
        while (f >> corner) {
            unshared << v[std::size_t(std::stoul(corner.substr(0, corner.find('/')))) - 1] << "\n";
            face += " " + std::to_string(++n);
        }
        unshared << face << "\n";
    }
    const Model welded = load(unshared.str());
    CHECK(welded.levels[0].triangles == load(test::sphereObj(24)).levels[0].triangles);
    CHECK_FALSE(welded.open);
}

TEST_CASE("obj: a file wound against its normals is turned around, with a warning", "[model]") {
    const Model inward = load(hemisphereObj(true, true), "bowl.obj");
    REQUIRE(inward.warnings.size() == 1);
    CHECK(inward.warnings[0] == "bowl.obj: 480 of 480 triangles wind against their normals; all faces turned around to match them");
    const Model outward = load(hemisphereObj(true, false));
    CHECK(fileTriangles(inward) == fileTriangles(outward));
    // Without normals there is nothing to go by: the winding is the file's.
    const Model bare = load(hemisphereObj(false, true));
    CHECK(bare.warnings.empty());
    CHECK(fileTriangles(bare) != fileTriangles(load(hemisphereObj(false, false))));
}

TEST_CASE("obj: a mesh's up axis, y by default in a scene file, turns the file into the scene's z-up", "[model][scene]") {
    const std::string path = test::writeTextFile("models/upright.obj", "v 0 0 0\nv 1 0 0\nv 0 2 0\nf 1 2 3\n");
    const auto parse = [&](const std::string& fields) {
        return parseScene(R"({"objects": [{"shape": "mesh", "file": ")" + path + "\"" + fields + "}]}", "s.json", "");
    };
    Result<Scene> byDefault = parse("");
    REQUIRE(byDefault);
    CHECK(byDefault->objects[0].up == 'y');
    CHECK(byDefault->objects[0].sides == 0);
    // Where the file's top corner, (0, 2, 0), lands in the scene: the drawn vertex farthest from
    // the file's origin (the turn is made as the file is read, so the model holds it turned).
    const auto top = [](const Object& o) {
        glm::vec3 far(0);
        const Mesh full = o.model->fullMesh();
        for (const glm::vec3& p : full.positions) {
            const glm::vec3 w(worldFromObject(o) * glm::vec4(p, 1));
            if (glm::length(w) > glm::length(far)) far = w;
        }
        return far;
    };
    CHECK(glm::length(top(byDefault->objects[0]) - glm::vec3(0, 0, 2)) < 1e-5f);  // the file's +y is the scene's +z
    Result<Scene> z = parse(R"(, "up": "z", "sides": 2)");
    REQUIRE(z);
    CHECK(z->objects[0].up == 'z');
    CHECK(z->objects[0].sides == 2);
    CHECK(glm::length(top(z->objects[0]) - glm::vec3(0, 2, 0)) < 1e-5f);
    // One model per axis, each read turned as its object says: object space is the scene's z-up
    // (the projections and solid textures read it), so the y-up file's top is object +z.
    REQUIRE(byDefault->objects[0].model != z->objects[0].model);
    CHECK(byDefault->objects[0].model->up == 'y');
    CHECK(z->objects[0].model->up == 'z');
    const auto highest = [](const Model& m, int axis) {
        float h = -1e9f;
        const Mesh full = m.fullMesh();
        for (const glm::vec3& p : full.positions) h = std::max(h, p[axis]);
        return h;
    };
    CHECK(highest(*byDefault->objects[0].model, 2) == 1.0f);  // fitted: the top at object z = 1
    CHECK(highest(*z->objects[0].model, 1) == 1.0f);
    // Saved and read again: the same fields.
    Result<Scene> again = parseScene(sceneToJson(*z), "s.json", "");
    REQUIRE(again);
    CHECK(again->objects[0].up == 'z');
    CHECK(again->objects[0].sides == 2);
    CHECK(parse(R"(, "up": "x")").error() == "s.json: objects[0].up: must be \"y\" or \"z\", got \"x\"");
    CHECK(parse(R"(, "sides": 3)").error() == "s.json: objects[0].sides: must be \"auto\", 1 or 2, got 3");
    CHECK(parseScene(R"({"objects": [{"shape": "cube", "up": "y"}]})", "s.json", "").error() ==
          "s.json: objects[0].up: only for a mesh, not a cube");
}

TEST_CASE("obj: vertex colours multiply the material colour in every shading, as in the reference", "[model][render][reference]") {
    // A quad facing the camera: red corners on the left, blue on the right, lit by ambient only.
    const Model quad = load("v -1 -1 0 1 0 0\nv 1 -1 0 0 0 1\nv 1 1 0 0 0 1\nv -1 1 0 1 0 0\nf 1 2 3 4\n");
    Scene s = test::tinyScene(40, 40);
    s.camera.position = {0, 0, 3};
    s.camera.up = {0, 1, 0};
    s.light.intensity = 0;
    s.light.ambient = glm::vec3(1);
    s.render.msaa = 1;
    Object o = objectOf(quad, 1);
    o.material.color = {1, 1, 1};
    o.material.ka = 1;
    s.objects = {o};
    Renderer r;
    Framebuffer fb;
    for (Shading shading : {Shading::Phong, Shading::Gouraud, Shading::Flat}) {
        INFO("shading " << toString(shading));
        s.render.shading = shading;
        r.render(s, fb);
        const std::uint32_t left = fb.color[fb.index(12, 20)], right = fb.color[fb.index(28, 20)];
        REQUIRE(fb.objectId[fb.index(12, 20)] == 0);
        if (shading == Shading::Flat) {  // a colour a face: the mean of its corners'
            CHECK((left & 255) > 0);
            CHECK((left >> 16 & 255) > 0);
            continue;
        }
        CHECK(int(left & 255) > 200);         // red on the left
        CHECK(int(left >> 16 & 255) < 60);
        CHECK(int(right & 255) < 60);         // blue on the right
        CHECK(int(right >> 16 & 255) > 200);
        CHECK(int(left >> 8 & 255) == 0);     // no green anywhere
        ReferenceCaster caster(s, viewOf(s));
        int object = -2;
        const glm::vec3 ref = caster.castPixel(12, 20, &object, nullptr);
        CHECK(object == 0);
        CHECK(std::abs(int(left & 255) - int(std::lround(255 * ref.x))) <= 3);
        CHECK(std::abs(int(left >> 16 & 255) - int(std::lround(255 * ref.z))) <= 3);
    }
}

namespace {

// A cube of side 2 whose faces are n x n quads: hard edges, flat faces.
std::string finelyCutCube(int n) {
    std::ostringstream s;
    int base = 1;
    const glm::vec3 axes[6][3] = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},
                                  {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}}, {{0, 0, 1}, {0, 1, 0}, {-1, 0, 0}},
                                  {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}, {{1, 0, 0}, {0, 0, 1}, {0, -1, 0}}};
    for (const auto& a : axes) {
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) {
                const glm::vec3 p = a[2] + a[0] * (2.0f * float(i) / float(n) - 1) + a[1] * (2.0f * float(j) / float(n) - 1);
                s << "v " << p.x << " " << p.y << " " << p.z << "\n";
            }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const int q = base + j * (n + 1) + i;
                s << "f " << q << " " << q + 1 << " " << q + n + 2 << " " << q + n + 1 << "\n";
            }
        base += (n + 1) * (n + 1);
    }
    return s.str();
}

// The largest angle, degrees, between a triangle's own normal and its vertices' normals, over a
// level: 0 where every face stays flat, large where a triangle spans a crease (a streak).
double worstNormalAngle(const ModelLevel& level) {
    double worst = 0;
    for (const ModelPart& part : level.parts) {
        const Mesh& m = part.mesh;
        for (std::size_t t = 0; t < m.triangleCount(); ++t) {
            const std::uint32_t* i = &m.indices[3 * t];
            const glm::vec3 f = glm::cross(m.positions[i[1]] - m.positions[i[0]], m.positions[i[2]] - m.positions[i[0]]);
            if (!(glm::length(f) > 1e-12f)) continue;
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, double(glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(f), m.normals[i[k]]), -1.0f, 1.0f)))));
        }
    }
    return worst;
}

}  // namespace

TEST_CASE("obj: the simplified levels of a hard-edged model keep its faces flat", "[model]") {
    // Issue 28 §8: meshoptimizer 0.18 collapsed along the crease splits, and level 2 of this cube
    // had triangles turned 180 degrees from their vertices' normals (streaks on flat faces).
    const Model cube = load(finelyCutCube(24));
    REQUIRE(cube.levels.size() >= 2);
    for (std::size_t l = 0; l < cube.levels.size(); ++l) {
        INFO("level " << l << ": " << cube.levels[l].triangles << " triangles");
        CHECK(worstNormalAngle(cube.levels[l]) < 1.0);
    }
}
