#include <texview/reference.h>

#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/texgen.h>

#include "displace.h"
#include "mesh_intersect.h"
#include "parallel.h"
#include "pipeline.h"
#include "surface_detail.h"

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <thread>

namespace texview {
namespace {

using glm::dvec3;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A height map's surface is intersected as its cut at this tolerance, well under a truth sample's
// spacing (16 a pixel per axis: 1/16 px), and at most this many triangles (past it the cut's own
// guard doubles the tolerance).
constexpr float kTruthTolerancePx = 0.05f;
constexpr int kTruthTriangles = 6 << 20;

// Which part of a shape a ray entered: the sphere, the cylinder's side or a cap (face = 1 top,
// -1 bottom), a cube face (axis k and sign), the plane.
struct Hit {
    double t = kInf;         // along the pixel ray, whose direction has view depth 1: t is the view depth
    int part = 0;            // 0: curved side or plane; 1: cap or cube face
    int axis = 2;
    double sign = 1;
    std::uint32_t triangle = 0;  // a mesh's: the triangle and the barycentrics of its 2nd and 3rd vertices
    double b1 = 0, b2 = 0;
};

// The slab |o[k] + t d[k]| <= 1 as an interval of t; false when the ray misses it.
bool slab(double o, double d, double& t0, double& t1) {
    if (d == 0) {
        t0 = -kInf, t1 = kInf;
        return std::fabs(o) <= 1;
    }
    t0 = (-1 - o) / d, t1 = (1 - o) / d;
    if (t0 > t1) std::swap(t0, t1);
    return true;
}

// The outward-facing entry of the ray into the shape, object space. A closed shape is seen only
// where the ray enters it (where it leaves, the surface faces away and is culled); the plane
// is two-sided. t may lie outside [near, far]: the caller cuts.
bool intersect(Shape shape, dvec3 o, dvec3 d, Hit& h) {
    switch (shape) {
    case Shape::Sphere: {
        const double a = glm::dot(d, d), b = glm::dot(o, d), c = glm::dot(o, o) - 1;
        const double disc = b * b - a * c;
        if (disc < 0) return false;
        h.t = (-b - std::sqrt(disc)) / a;
        return true;
    }
    case Shape::Cylinder: {
        double s0 = -kInf, s1 = kInf;
        const double a = d.x * d.x + d.y * d.y, b = o.x * d.x + o.y * d.y, c = o.x * o.x + o.y * o.y - 1;
        if (a == 0) {
            if (c > 0) return false;
        } else {
            const double disc = b * b - a * c;
            if (disc < 0) return false;
            s0 = (-b - std::sqrt(disc)) / a, s1 = (-b + std::sqrt(disc)) / a;
        }
        double z0, z1;
        if (!slab(o.z, d.z, z0, z1)) return false;
        const double enter = std::max(s0, z0), exit = std::min(s1, z1);
        if (!(enter < exit)) return false;
        h.t = enter;
        h.part = z0 > s0 ? 1 : 0;
        h.sign = d.z < 0 ? 1 : -1;
        return true;
    }
    case Shape::Cube: {
        double enter = -kInf, exit = kInf;
        for (int k = 0; k < 3; ++k) {
            double t0, t1;
            if (!slab(o[k], d[k], t0, t1)) return false;
            if (t0 > enter) enter = t0, h.axis = k;
            exit = std::min(exit, t1);
        }
        if (!(enter < exit)) return false;
        h.t = enter;
        h.part = 1;
        h.sign = d[h.axis] < 0 ? 1 : -1;
        return true;
    }
    case Shape::Plane: {
        if (d.z == 0) return false;
        h.t = -o.z / d.z;
        const dvec3 p = o + h.t * d;
        return std::fabs(p.x) <= 1 && std::fabs(p.y) <= 1;
    }
    case Shape::Mesh: break;  // intersectMesh, with the object's MeshBvh
    }
    return false;
}

// The outward normal of the part hit, object space (not unit for the sphere off its surface).
glm::vec3 objectNormal(Shape shape, const Hit& h, glm::vec3 p) {
    if (shape == Shape::Sphere) return p;
    if (shape == Shape::Plane) return {0, 0, 1};
    if (shape == Shape::Cylinder && h.part == 0) return {p.x, p.y, 0};
    glm::vec3 n{0, 0, 0};
    n[h.axis] = float(h.sign);
    return n;
}

// SPEC §4: the shape's own parametrisation at an object-space point of the part hit. Points a
// little off the surface (the footprint's ends) map as their projection onto it would.
glm::vec2 shapeUv(Shape shape, const Hit& h, glm::vec3 p) {
    const auto angle = [](glm::vec3 q) {
        float b = std::atan2(q.y, q.x);
        if (b < 0) b += glm::two_pi<float>();
        return b / glm::two_pi<float>();
    };
    switch (shape) {
    case Shape::Sphere: {
        const float r = glm::length(p);
        return {angle(p), std::acos(std::clamp(r > 0 ? p.z / r : 0.0f, -1.0f, 1.0f)) / glm::pi<float>()};
    }
    case Shape::Cylinder:
        if (h.part == 0) return {angle(p), (p.z + 1) / 2};
        return {(p.x + 1) / 2, (p.y + 1) / 2};
    case Shape::Cube: {
        const int ax = (h.axis + 1) % 3, ay = (h.axis + 2) % 3;
        return {(p[ax] + 1) / 2, (p[ay] + 1) / 2};
    }
    case Shape::Plane: return {(p.x + 1) / 2, (p.y + 1) / 2};
    case Shape::Mesh: break;  // MeshSurface::uvAt
    }
    return {0, 0};
}

// Texture coordinates with a seam at u = 0/1: the shape's own on the sphere and the cylinder's
// side, and the angular projections.
bool angularUv(Shape shape, const Hit& h, Projection projection) {
    if (projection == Projection::Uv) return shape == Shape::Sphere || (shape == Shape::Cylinder && h.part == 0);
    return isAngular(projection);
}

std::uint32_t toBytes(glm::vec3 c) {  // SPEC §3: round(255 * colour)
    c = glm::clamp(c, 0.0f, 1.0f);
    return std::uint32_t(c.r * 255.0f + 0.5f) | (std::uint32_t(c.g * 255.0f + 0.5f) << 8) |
           (std::uint32_t(c.b * 255.0f + 0.5f) << 16) | 0xff000000u;
}

// Window depth as the rasterizer stores it: NDC z of view depth t, mapped to [0,1].
float windowDepth(double t, double n, double f) {
    return float(((f + n) / (f - n) - 2 * f * n / ((f - n) * t)) * 0.5 + 0.5);
}

// A well-mixed 32-bit hash (the murmur3 finaliser): the jitter of each sample is a pure function
// of the pixel and the sample, so a frame is the same on any number of threads.
std::uint32_t mix32(std::uint32_t h) {
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

// A number in [0, 1) from a hash's top 24 bits.
double unitOf(std::uint32_t h) { return double(h >> 8) * (1.0 / 16777216.0); }

// The library's normal maps are baked by gen-textures from known height fields
// (docs/textures.md): X_normal.png beside X_height.png in the library folder. The height field's
// resolved path for such a map, or "" (another folder, another name, no height map beside it).
std::string bakedHeightOf(const std::string& normalMap, const std::string& sceneDir) {
    namespace fs = std::filesystem;
    static const std::string suffix = "_normal.png";
    if (normalMap.size() <= suffix.size() || normalMap.compare(normalMap.size() - suffix.size(), suffix.size(), suffix) != 0)
        return "";
    const std::string resolved = TextureLibrary::resolve(normalMap, sceneDir);
    if (resolved.empty()) return "";
    std::error_code ec;
    const fs::path dir = fs::weakly_canonical(fs::path(resolved), ec).parent_path();
    const fs::path library = fs::weakly_canonical(fs::path(TextureLibrary::libraryDir()), ec);
    if (ec || dir != library) return "";
    const std::string stem = fs::path(resolved).filename().string();
    const fs::path height = dir / (stem.substr(0, stem.size() - suffix.size()) + "_height.png");
    return fs::is_regular_file(height, ec) ? height.string() : "";
}

// The height scale whose displaced surface has the normals that a baked normal map at this
// strength gives (docs/displacement.md, "The truth"). The bake tilts by k = kDetailBakeScale /
// kDetailBakeSize per unit of the map's u and v; P + s g N tilts by s |M n| / a, a = |dP/du| in
// world units. Over the whole object a is taken as L = sqrt(world area / map-coordinate area)
// and |M n| as its area-weighted mean: exact on the plane, the cube, a cylinder's side or caps
// under a uniform texture scale, the mean elsewhere (the sphere's a runs from 0 to 2 pi).
float bakedHeightScale(const Object& o, float strength) {
    std::vector<const Mesh*> parts;
    Mesh own;
    if (o.shape == Shape::Mesh) {
        if (o.model)
            for (const ModelPart& part : o.model->levels[0].parts) parts.push_back(&part.mesh);
    } else {
        own = buildMesh(o.shape, 64, o.shape == Shape::Cylinder ? 2 : 1);
        parts.push_back(&own);
    }
    const glm::dmat3 m(glm::mat3(worldFromObject(o)));
    const glm::dvec2 ts(o.texture.scale);
    const bool angular = o.shape == Shape::Sphere || o.shape == Shape::Cylinder;  // u wraps at 0/1
    double area = 0, uvArea = 0, height = 0;
    for (const Mesh* mesh : parts) {
        if (mesh->uvs.size() != mesh->positions.size()) continue;
        for (std::size_t t = 0; t + 2 < mesh->indices.size(); t += 3) {
            const std::uint32_t i0 = mesh->indices[t], i1 = mesh->indices[t + 1], i2 = mesh->indices[t + 2];
            const glm::dvec3 e1 = glm::dvec3(mesh->positions[i1] - mesh->positions[i0]);
            const glm::dvec3 e2 = glm::dvec3(mesh->positions[i2] - mesh->positions[i0]);
            glm::dvec2 d1 = glm::dvec2(mesh->uvs[i1] - mesh->uvs[i0]), d2 = glm::dvec2(mesh->uvs[i2] - mesh->uvs[i0]);
            if (angular) d1.x -= std::round(d1.x), d2.x -= std::round(d2.x);  // a triangle across the seam
            d1 *= ts, d2 *= ts;
            const glm::dvec3 face = glm::cross(e1, e2);
            const double a = glm::length(glm::cross(m * e1, m * e2)) / 2, u = std::fabs(d1.x * d2.y - d1.y * d2.x) / 2;
            if (!(a > 0) || !(u > 0)) continue;  // degenerate
            area += a, uvArea += u;
            height += a * glm::length(m * glm::normalize(face));
        }
    }
    if (!(area > 0) || !(uvArea > 0) || !(height > 0)) return 0;
    const double l = std::sqrt(area / uvArea), h = height / area;
    return float(double(strength) * (double(kDetailBakeScale) / double(kDetailBakeSize)) * l / h);
}

// SPEC §8's analytic tangent dP/du of a primitive (docs/scene-format.md, "Tangent frame") and
// its sign, from the base surface's object-space normal there (the displaced surface's base
// normal: the tangent is the base's).
glm::vec4 primitiveTangent(Shape shape, glm::vec3 baseNormal) {
    switch (shape) {
    case Shape::Sphere:
    case Shape::Cylinder: {
        if (shape == Shape::Cylinder && std::fabs(baseNormal.z) > 0.5f) return {1, 0, 0, baseNormal.z > 0 ? 1 : -1};
        const float b = std::atan2(baseNormal.y, baseNormal.x);
        return {-std::sin(b), std::cos(b), 0, shape == Shape::Sphere ? -1 : 1};
    }
    case Shape::Cube: {
        int k = 0;
        for (int i = 1; i < 3; ++i)
            if (std::fabs(baseNormal[i]) > std::fabs(baseNormal[k])) k = i;
        glm::vec4 t{0, 0, 0, baseNormal[k] > 0 ? 1 : -1};
        t[(k + 1) % 3] = 1;
        return t;
    }
    case Shape::Plane: return {1, 0, 0, 1};
    case Shape::Mesh: break;
    }
    return {1, 0, 0, 1};
}

// A mesh part's surface at the hit: the file's normals and texture coordinates interpolated
// (meshPointAt), the geometric normal for the box projection.
struct MeshSurface {
    const Mesh* mesh = nullptr;
    std::uint32_t triangle = 0;
    glm::vec3 normal(glm::dvec2 b) const { return meshPointAt(*mesh, triangle, b.x, b.y).normal; }
    glm::vec3 geometric() const {
        const std::uint32_t* i = &mesh->indices[3 * triangle];
        return glm::cross(mesh->positions[i[1]] - mesh->positions[i[0]], mesh->positions[i[2]] - mesh->positions[i[0]]);
    }
    glm::vec2 uvAt(glm::vec3 q) const {
        const glm::dvec2 b = barycentricAt(*mesh, triangle, glm::dvec3(q));
        return meshPointAt(*mesh, triangle, b.x, b.y).uv;
    }
};

struct RefObject {
    const Object* object = nullptr;  // a mesh part's own Object (meshPartObject)
    int index = 0;                   // in the scene
    const MeshBvh* bvh = nullptr;    // a mesh part's triangles at full resolution
    // A height map's surface P' (SPEC §8, whatever its mode): bvh holds its cut, part `part` of
    // it, finer than any pixel, and the exact surface's normal shades it.
    const DisplacedSurface* displaced = nullptr;
    std::uint32_t part = 0;
    glm::dmat4 objectFromWorld{1.0};
    glm::mat3 normalFromObject{1.0f};
    glm::mat3 worldFromObject{1.0f};  // the linear part, for tangents
    const Texture* texture = nullptr;
    // A normal map the truth shades with (one whose height field is not known: see bakedHeightOf).
    const Texture* normalMap = nullptr;
    float strength = 1;
    bool yDown = false;
    bool procedural = false;
    glm::vec3 centre{0};
    float radius = 0;
};

}  // namespace

struct ReferenceCaster::Impl {
    Scene scene;
    View view;
    TextureLibrary textures;
    DetailLibrary detail;
    std::vector<RefObject> objects;
    std::deque<Object> partObjects;               // stable: RefObject points at them
    std::vector<std::unique_ptr<MeshBvh>> bvhs;
    DisplaceCache displace;
    std::vector<std::string> messages;
    LightingContext light{};
    dvec3 eye{0};
    glm::dmat3 worldFromView{1.0};
    double tanHalf = 0, aspect = 1;
    int tilesX = 0, tilesY = 0;

    // The ray through a pixel position (pixels, y down), direction with view depth 1, world space.
    dvec3 rayDirection(double px, double py) const {
        const double nx = px / view.width * 2 - 1, ny = 1 - py / view.height * 2;
        return worldFromView * dvec3(nx * tanHalf * aspect, ny * tanHalf, -1);
    }

    bool tileSees(const RefObject& r, int tile) const;
    std::vector<int> allObjects() const {  // the candidates of a pixel cast without its tile
        std::vector<int> all(objects.size());
        for (std::size_t k = 0; k < all.size(); ++k) all[k] = int(k);
        return all;
    }
    // (sx, sy): the ray's point on screen, pixels. truth: the ground truth's sampling (finest
    // level, bilinear) instead of the scene's filter with the pixel's footprint.
    glm::vec3 shade(const RefObject& r, const Hit& h, dvec3 o, dvec3 d, double sx, double sy, bool truth) const;
    // SPEC §9: whether the segment from `from` to `to` meets a surface, and the light's visible
    // share from p (a ray to the point light, or the disc of light.radius sampled).
    bool occluded(dvec3 from, dvec3 to) const;
    double lightVisibility(dvec3 p, double sx, double sy, bool truth) const;
    glm::vec3 cast(double sx, double sy, const std::vector<int>& candidates, int* objectIndex, float* depth,
                   bool truth) const;
    // The samples of a truth pixel by object (-1: background): how many, and the nearest depth.
    struct Count {
        int object, samples;
        float depth;
    };
    struct TruthPixel {
        glm::vec3 color;  // the mean of the samples' clamped colours
        int object;       // the object most samples hit
        float depth;      // that object's nearest view depth
        bool mixed;       // the samples hit more than one object (or one and the background)
    };
    TruthPixel truthPixel(int x, int y, int n, const std::vector<int>& candidates, std::vector<Count>& counts) const;
    std::size_t castTruthTile(int tile, const std::vector<int>& candidates, int n, Framebuffer& fb,
                              std::vector<std::uint8_t>* mixed, const std::atomic<bool>* cancel) const;
};

ReferenceCaster::ReferenceCaster(const Scene& scene, const View& view) : impl_(std::make_unique<Impl>()) {
    Impl& s = *impl_;
    s.scene = scene;
    s.view = view;
    const Camera& cam = view.camera;
    s.light = {scene.light.position, scene.light.color * scene.light.intensity, scene.light.ambient, cam.position};
    s.eye = cam.position;
    s.worldFromView = glm::dmat3(glm::inverse(glm::dmat4(viewFromWorld(cam))));
    s.tanHalf = std::tan(glm::radians(double(cam.fovYDeg)) / 2);
    s.aspect = double(view.width) / double(view.height);
    s.tilesX = (view.width + kTileSize - 1) / kTileSize;
    s.tilesY = (view.height + kTileSize - 1) / kTileSize;
    const RenderSettings& rs = s.scene.render;
    // A normal map baked from a known height field stands for that field's displaced surface
    // (docs/displacement.md, "The truth"): the object is cast as that surface, and the map, which
    // only approximates it, is not applied on top. A height map of the object's own wins, and a
    // normal map paired with it is the same relief, applied once.
    for (Object& o : s.scene.objects) {
        if (o.normalMap.image.empty() || !(o.normalMap.strength > 0)) continue;
        const std::string baked = bakedHeightOf(o.normalMap.image, s.scene.sourceDir);
        if (baked.empty()) continue;
        if (!hasHeightSurface(o)) {
            const float scale = bakedHeightScale(o, o.normalMap.strength);
            if (!(scale > 0)) continue;
            o.heightMap = {baked, scale, HeightMode::Displace};
            o.normalMap = {};
        } else if (std::error_code ec; std::filesystem::weakly_canonical(TextureLibrary::resolve(o.heightMap.image, s.scene.sourceDir), ec) ==
                   std::filesystem::path(baked)) {
            o.normalMap = {};
        }
    }
    // Each mesh object as its parts at full resolution, each a RefObject of its own.
    // A height map's surface, whatever its mode, as its cut at kTruthTolerancePx.
    std::vector<std::pair<const Object*, std::size_t>> draws;
    std::vector<const Mesh*> meshes;
    std::vector<const DisplacedSurface*> surfaces;
    std::vector<std::uint32_t> parts;
    for (std::size_t i = 0; i < s.scene.objects.size(); ++i) {
        const Object& o = s.scene.objects[i];
        std::string why;
        const DisplacedSurface* ds =
            hasHeightSurface(o) ? s.displace.update(s.scene, i, view, kTruthTolerancePx, kTruthTriangles, &why) : nullptr;
        if (!why.empty()) s.messages.push_back(why);
        if (o.shape != Shape::Mesh) {
            draws.emplace_back(&o, i);
            meshes.push_back(ds ? &ds->meshes()[0] : nullptr);
            surfaces.push_back(ds);
            parts.push_back(0);
            continue;
        }
        if (!o.model) continue;
        const std::vector<ModelPart>& levelParts = o.model->levels[0].parts;
        for (const ModelPart& part : levelParts) {
            const std::uint32_t k = std::uint32_t(&part - levelParts.data());
            s.partObjects.push_back(meshPartObject(o, *o.model, part));
            draws.emplace_back(&s.partObjects.back(), i);
            meshes.push_back(ds ? &ds->meshes()[k] : &part.mesh);
            surfaces.push_back(ds);
            parts.push_back(k);
        }
    }
    for (std::size_t k = 0; k < draws.size(); ++k) {
        const Object& o = *draws[k].first;
        const std::size_t i = draws[k].second;
        RefObject r;
        r.object = &o;
        r.index = int(i);
        const glm::mat4 worldFromObj = worldFromObject(o);
        const glm::mat3 linear(worldFromObj);
        if (glm::determinant(linear) == 0) continue;  // flat to nothing: the rasterizer draws nothing either
        r.objectFromWorld = glm::inverse(glm::dmat4(worldFromObj));
        r.normalFromObject = glm::inverseTranspose(linear);
        r.worldFromObject = linear;
        r.centre = glm::vec3(worldFromObj[3]);
        r.displaced = surfaces[k];
        r.part = parts[k];
        // g <= 1: the surface stays within scale of the shape's (g >= 0: outside it).
        r.radius = (boundingRadius(o.shape) + (r.displaced ? o.heightMap.scale : 0.0f)) *
                   std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])}) * 1.001f;
        if (meshes[k]) {
            s.bvhs.push_back(std::make_unique<MeshBvh>(*meshes[k], meshes[k]->closed && !drawsTwoSided(o)));
            r.bvh = s.bvhs.back().get();
        }
        if (rs.textures && o.texture.type == TextureType::Image && meshes[k] && o.fileTexture) {
            r.texture = o.texture.image.empty() ? &s.textures.placeholder() : &s.textures.get(o.texture.image, "");
            for (std::string& m : s.textures.takeMessages())
                s.messages.push_back("objects[" + std::to_string(i) + "].file: " +
                                     (o.model ? modelTextureSource(*o.model, o.texture.image) : std::string()) + ": " + m);
        } else if (rs.textures && o.texture.type == TextureType::Image) {
            r.texture = &s.textures.get(o.texture.image, s.scene.sourceDir);
            for (std::string& m : s.textures.takeMessages())
                s.messages.push_back("objects[" + std::to_string(i) + "].texture.image: " + m);
        }
        r.procedural = rs.textures && o.texture.type == TextureType::Procedural;
        if (!o.normalMap.image.empty() && o.normalMap.strength > 0) {
            // Resolved as the rasterizer's (detailDir): a mesh part's map from its MTL was found at load.
            const bool fromFile = o.shape == Shape::Mesh && s.scene.objects[i].normalMap.image.empty();
            r.normalMap = s.detail.normalMap(o.normalMap.image, fromFile ? std::string() : s.scene.sourceDir, i);
            r.strength = o.normalMap.strength;
            r.yDown = o.normalMap.yDown;
            for (std::string& m : s.detail.takeMessages()) s.messages.push_back(std::move(m));
        }
        s.objects.push_back(r);
    }
}

ReferenceCaster::~ReferenceCaster() = default;
int ReferenceCaster::width() const { return impl_->view.width; }
int ReferenceCaster::height() const { return impl_->view.height; }
int ReferenceCaster::tileCount() const { return impl_->tilesX * impl_->tilesY; }
std::vector<std::string> ReferenceCaster::takeMessages() { return std::move(impl_->messages); }

// Whether an object's bounding sphere reaches into a tile's slice of the view volume: the four
// planes through the eye and the tile's edges, and the near and far planes.
bool ReferenceCaster::Impl::tileSees(const RefObject& r, int tile) const {
    const double x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const double x1 = std::min<double>(x0 + kTileSize, view.width), y1 = std::min<double>(y0 + kTileSize, view.height);
    const dvec3 c = dvec3(r.centre) - eye;
    const dvec3 forward = worldFromView * dvec3(0, 0, -1);
    const double depth = glm::dot(c, forward);
    if (depth < view.camera.near - r.radius || depth > view.camera.far + r.radius) return false;
    const dvec3 a = rayDirection(x0, y0), b = rayDirection(x1, y0), e = rayDirection(x1, y1), f = rayDirection(x0, y1);
    const dvec3 corners[4] = {a, b, e, f};
    for (int k = 0; k < 4; ++k) {
        // Corners run clockwise on screen (y down), so cross(this, next) points into the tile.
        const dvec3 n = glm::normalize(glm::cross(corners[k], corners[(k + 1) % 4]));
        if (glm::dot(n, c) < -r.radius) return false;
    }
    return true;
}

glm::vec3 ReferenceCaster::Impl::shade(const RefObject& r, const Hit& h, dvec3 o, dvec3 d, double sx, double sy,
                                       bool truth) const {
    const Object& obj = *r.object;
    const RenderSettings& rs = scene.render;
    const glm::vec3 p = glm::vec3(o + h.t * d);
    const MeshSurface surface{r.bvh ? &r.bvh->mesh() : nullptr, h.triangle};
    glm::vec3 nObj = r.bvh ? surface.normal({h.b1, h.b2}) : objectNormal(obj.shape, h, p);
    glm::vec3 baseObj = nObj;
    glm::vec2 mapUv{0};  // the shape's own uv (SPEC §8: the maps read it whatever the projection)
    if (r.displaced) {
        // The exact surface's normal where its cut was hit (at the hit's shape uv).
        const DisplacedPoint dp = r.displaced->evaluate(r.displaced->patchOf(r.part)[h.triangle],
                                                        meshPointAt(r.bvh->mesh(), h.triangle, h.b1, h.b2).uv);
        nObj = dp.normal, baseObj = dp.baseNormal, mapUv = dp.uv;
    } else if (r.normalMap) {
        mapUv = r.bvh ? meshPointAt(r.bvh->mesh(), h.triangle, h.b1, h.b2).uv : shapeUv(obj.shape, h, p);
    }
    const dvec3 world = eye + h.t * rayDirection(sx, sy);
    glm::vec3 n = glm::normalize(r.normalFromObject * nObj);
    bool back = false;
    // Two-sided: lit with -N (a displaced plane by the side its base shows, as the rasterizer).
    if (obj.shape == Shape::Plane && glm::dot(glm::dvec3(r.normalFromObject * baseObj), eye - world) < 0) n = -n, back = true;
    // A two-sided mesh's back face (by its winding, as the rasterizer's back-face draw): lit with -N.
    if (r.bvh && drawsTwoSided(obj) && glm::dot(dvec3(surface.geometric()), d) > 0) n = -n, back = true;

    // Ray differentials (Igehy): a one-pixel step of the ray direction moves the hit point along
    // the tangent plane by dp = t (dd - (dd.n / d.n) d), all in object space: the pixel's exact
    // footprint, for the mip level and for the filtered solid textures and bump.
    const glm::dmat3 objFromWorld(r.objectFromWorld);
    const dvec3 centre = rayDirection(sx, sy);
    const dvec3 nd = r.bvh ? dvec3(surface.geometric()) : dvec3(nObj);  // the tangent plane
    const auto objectStep = [&](dvec3 worldStep) {
        const dvec3 dd = objFromWorld * worldStep;
        const double dn = glm::dot(d, nd);
        return dn != 0 ? h.t * (dd - (glm::dot(dd, nd) / dn) * d) : dvec3(0);
    };
    if (r.normalMap) {
        // SPEC §8's normal map on the frame of the surface hit (docs/scene-format.md, "Tangent
        // frame"), exactly filtered: the ground truth reads the finest level bilinearly at each
        // sample (and averages the shaded samples), the one-ray reference filters with the
        // scene's filter over the pixel's exact footprint.
        glm::vec4 t{0};
        if (obj.shape != Shape::Mesh) {
            t = primitiveTangent(obj.shape, baseObj);
        } else if (!r.displaced && r.bvh->mesh().tangents.size() == r.bvh->mesh().positions.size()) {
            const std::uint32_t* i = &r.bvh->mesh().indices[3 * h.triangle];
            const std::vector<glm::vec4>& tv = r.bvh->mesh().tangents;
            t = tv[i[0]] * float(1 - h.b1 - h.b2) + tv[i[1]] * float(h.b1) + tv[i[2]] * float(h.b2);
        }  // a displaced mesh's cut carries no tangents: no map (docs/displacement.md)
        if (t != glm::vec4(0)) {
            const TextureDesc& td = obj.texture;
            const glm::vec2 uv = applyScaleOffset(td, mapUv);
            glm::vec3 c;
            if (truth) {
                c = r.normalMap->sampleBilinear(uv, 0);
            } else {
                const bool angular = angularUv(obj.shape, h, Projection::Uv);
                const auto uvStep = [&](dvec3 worldStep) {
                    const dvec3 dp = objectStep(worldStep);
                    const glm::vec3 a = p + glm::vec3(dp) * 0.5f, b = p - glm::vec3(dp) * 0.5f;
                    glm::vec2 delta = r.bvh ? surface.uvAt(a) - surface.uvAt(b) : shapeUv(obj.shape, h, a) - shapeUv(obj.shape, h, b);
                    if (angular) delta.x -= std::round(delta.x);
                    return delta * td.scale;
                };
                c = r.normalMap->sample(rs.filter, uv, uvStep(rayDirection(sx + 1, sy) - centre),
                                        uvStep(rayDirection(sx, sy + 1) - centre), rs.maxAnisotropy);
            }
            glm::vec3 m = c * 2.0f - 1.0f;
            if (r.yDown) m.y = -m.y;
            m.x *= r.strength, m.y *= r.strength;
            m = glm::dot(m, m) > 0 ? glm::normalize(m) : glm::vec3(0, 0, 1);
            // World tangent (a mirrored u negates it and the sign, a mirrored v the sign, and so
            // does the back of a face), projected onto the shading normal's plane.
            const float mirror = ((td.scale.x < 0) != (td.scale.y < 0) ? -1.0f : 1.0f) * (back ? -1.0f : 1.0f);
            glm::vec3 tw = r.worldFromObject * glm::vec3(t) * (td.scale.x < 0 ? -1.0f : 1.0f);
            tw -= n * glm::dot(n, tw);
            if (glm::dot(tw, tw) > 0) {
                tw = glm::normalize(tw);
                const glm::vec3 bw = (t.w < 0 ? -1.0f : 1.0f) * mirror * glm::cross(n, tw);
                const glm::vec3 mapped = m.x * tw + m.y * bw + m.z * n;
                if (glm::dot(mapped, mapped) > 0) n = glm::normalize(mapped);
            }
        }
    }
    const bool filterProcedural = !truth && rs.proceduralFilter;
    ObjectFootprint footprint;
    if (filterProcedural)
        footprint = {glm::vec3(objectStep(rayDirection(sx + 1, sy) - centre)),
                     glm::vec3(objectStep(rayDirection(sx, sy + 1) - centre))};
    if (obj.bump.amplitude > 0 && obj.bump.mode == BumpMode::Noise) {
        const glm::vec3 g = filterProcedural ? bumpGradient(p, obj.bump.frequency, footprint)
                                             : bumpGradient(p, obj.bump.frequency);
        n = perturbNormal(n, r.normalFromObject * g, obj.bump.amplitude);
    }

    glm::vec3 albedo = obj.material.color;
    if (r.bvh && !r.bvh->mesh().colors.empty()) albedo *= meshPointAt(r.bvh->mesh(), h.triangle, h.b1, h.b2).color;
    if (r.procedural)
        albedo *= filterProcedural ? evalProcedural(obj.texture.procedural, p, footprint)
                                   : evalProcedural(obj.texture.procedural, p);
    if (r.texture) {
        const TextureDesc& td = obj.texture;
        const auto uvAt = [&](glm::vec3 q) {
            if (td.projection == Projection::Box) return boxTexcoord(q, r.bvh ? surface.geometric() : nObj);
            if (!r.bvh) return projectTexcoord(td.projection, q, shapeUv(obj.shape, h, q));
            if (td.projection == Projection::Uv) return surface.uvAt(q);
            return projectTexcoord(td.projection, q, glm::vec2(0));
        };
        const glm::vec2 uv = applyScaleOffset(td, uvAt(p));
        glm::vec2 duvdx{0}, duvdy{0};
        if (!truth && readsFootprint(rs.filter)) {
            const bool angular = angularUv(obj.shape, h, td.projection);
            const auto uvStep = [&](dvec3 worldStep) {
                const dvec3 dp = objectStep(worldStep);
                glm::vec2 delta = uvAt(p + glm::vec3(dp) * 0.5f) - uvAt(p - glm::vec3(dp) * 0.5f);
                if (angular) delta.x -= std::round(delta.x);
                return delta * td.scale;
            };
            duvdx = uvStep(rayDirection(sx + 1, sy) - centre);
            duvdy = uvStep(rayDirection(sx, sy + 1) - centre);
        }
        albedo *= truth ? r.texture->sampleBilinear(uv, 0) : r.texture->sample(rs.filter, uv, duvdx, duvdy, rs.maxAnisotropy);
    }
    LightTerms lt = blinnPhong(light, obj.material, glm::vec3(world), n);
    if (scene.light.shadows && glm::dot(n, glm::vec3(dvec3(light.lightPosition) - world)) > 0) {
        const float vis = float(lightVisibility(world, sx, sy, truth));
        const glm::vec3 ambient = obj.material.ka * light.ambient;
        lt.diffuse = ambient + vis * (lt.diffuse - ambient);
        lt.specular *= vis;
    }
    return albedo * lt.diffuse + lt.specular;
}

bool ReferenceCaster::Impl::occluded(dvec3 from, dvec3 to) const {
    // Started 1e-4 of the way, so the surface the ray leaves does not stop it.
    const dvec3 o = from + (to - from) * 1e-4, d = (to - from) * (1 - 1e-4);
    const double dd = glm::dot(d, d);
    for (const RefObject& r : objects) {
        // The segment's nearest point to the bounding sphere's centre.
        const dvec3 c = dvec3(r.centre) - o;
        const double t = dd > 0 ? std::clamp(glm::dot(c, d) / dd, 0.0, 1.0) : 0.0;
        const dvec3 miss = c - t * d;
        if (glm::dot(miss, miss) > double(r.radius) * double(r.radius)) continue;
        const dvec3 oo = dvec3(r.objectFromWorld * glm::dvec4(o, 1)), od = glm::dmat3(r.objectFromWorld) * d;
        if (r.bvh) {
            MeshHit mh;
            if (intersectMesh(*r.bvh, oo, od, mh) && mh.t > 0 && mh.t < 1) return true;
            continue;
        }
        Hit h;
        if (intersect(r.object->shape, oo, od, h) && h.t > 0 && h.t < 1) return true;
    }
    return false;
}

double ReferenceCaster::Impl::lightVisibility(dvec3 p, double sx, double sy, bool truth) const {
    const dvec3 c(light.lightPosition);
    const double radius = scene.light.radius;
    if (radius <= 0) return occluded(p, c) ? 0.0 : 1.0;
    // The disc facing p: M x M strata of the unit square, each jittered by a hash of the sample's
    // screen position and the cell, through Shirley's concentric map.
    const dvec3 w = glm::normalize(p - c);
    const dvec3 a = std::fabs(w.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
    const dvec3 u = glm::normalize(glm::cross(a, w)), v = glm::cross(w, u);
    const int m = truth ? 4 : 8;
    float fx = float(sx), fy = float(sy);
    std::uint32_t bx, by;
    std::memcpy(&bx, &fx, 4);
    std::memcpy(&by, &fy, 4);
    const std::uint32_t seed = mix32(bx * 0x9e3779b9u ^ mix32(by));
    int lit = 0;
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
            const std::uint32_t h = mix32(seed ^ std::uint32_t(j * m + i) * 0x85ebca6bu);
            const double su = 2 * (i + unitOf(h)) / m - 1, sv = 2 * (j + unitOf(mix32(h))) / m - 1;
            double rr = 0, phi = 0;
            if (su != 0 || sv != 0) {
                if (std::fabs(su) > std::fabs(sv)) rr = su, phi = glm::quarter_pi<double>() * (sv / su);
                else rr = sv, phi = glm::half_pi<double>() - glm::quarter_pi<double>() * (su / sv);
            }
            const dvec3 q = c + radius * rr * (std::cos(phi) * u + std::sin(phi) * v);
            lit += !occluded(p, q);
        }
    return double(lit) / double(m * m);
}

glm::vec3 ReferenceCaster::Impl::cast(double sx, double sy, const std::vector<int>& candidates, int* objectIndex,
                                      float* depth, bool truth) const {
    const dvec3 dir = rayDirection(sx, sy);
    const double near = view.camera.near, far = view.camera.far;
    Hit best;
    int bestIndex = -1;
    dvec3 bestO{0}, bestD{0};
    for (int k : candidates) {
        const RefObject& r = objects[std::size_t(k)];
        const dvec3 o = dvec3(r.objectFromWorld * glm::dvec4(eye, 1)), d = glm::dmat3(r.objectFromWorld) * dir;
        Hit h;
        if (r.bvh) {
            MeshHit mh;
            if (!intersectMesh(*r.bvh, o, d, mh)) continue;
            h.t = mh.t, h.triangle = mh.triangle, h.b1 = mh.b1, h.b2 = mh.b2;
        } else if (!intersect(r.object->shape, o, d, h)) {
            continue;
        }
        if (h.t < near || h.t > far || !(h.t < best.t)) continue;  // cut, or behind a nearer (or earlier) one
        best = h, bestIndex = k, bestO = o, bestD = d;
    }
    if (depth) *depth = float(best.t);
    if (bestIndex < 0) {
        if (objectIndex) *objectIndex = -1;
        return scene.render.background;
    }
    const RefObject& r = objects[std::size_t(bestIndex)];
    if (objectIndex) *objectIndex = r.index;
    return shade(r, best, bestO, bestD, sx, sy, truth);
}

glm::vec3 ReferenceCaster::castPixel(int x, int y, int* objectIndex, float* viewDepth) const {
    return impl_->cast(x + 0.5, y + 0.5, impl_->allObjects(), objectIndex, viewDepth, false);
}

std::size_t ReferenceCaster::castTile(int tile, Framebuffer& fb, int samplesPerAxis, std::vector<std::uint8_t>* mixed,
                                      const std::atomic<bool>* cancel) const {
    const Impl& s = *impl_;
    std::vector<int> candidates;
    for (std::size_t k = 0; k < s.objects.size(); ++k)
        if (s.tileSees(s.objects[k], tile)) candidates.push_back(int(k));
    if (samplesPerAxis > 0)
        return s.castTruthTile(tile, candidates, std::min(samplesPerAxis, kMaxTruthSamples), fb, mixed, cancel);
    const int x0 = (tile % s.tilesX) * kTileSize, y0 = (tile / s.tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, s.view.width), y1 = std::min(y0 + kTileSize, s.view.height);
    const double n = s.view.camera.near, f = s.view.camera.far;
    std::size_t hits = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
            int object = -1;
            float t = 0;
            const glm::vec3 c = s.cast(x + 0.5, y + 0.5, candidates, &object, &t, false);
            const std::size_t i = fb.index(x, y);
            fb.color[i] = toBytes(c);
            fb.objectId[i] = object;
            fb.depth[i] = object < 0 ? std::numeric_limits<float>::infinity() : windowDepth(t, n, f);
            hits += object >= 0;
        }
    return hits;
}

// The ground truth of one pixel: sample (i, j) of pixel (x, y) sits at
// (x + (i + jx) / n, y + (j + jy) / n), (jx, jy) a hashed jitter in [0,1)^2, one sample per cell
// (stratified); the pixel is the plain mean of its samples' clamped colours.
ReferenceCaster::Impl::TruthPixel ReferenceCaster::Impl::truthPixel(int x, int y, int n, const std::vector<int>& candidates,
                                                                    std::vector<Count>& counts) const {
    counts.clear();
    glm::dvec3 sum{0};
    const std::uint32_t pixelSeed = mix32(std::uint32_t(y) * 0x9e3779b9u ^ std::uint32_t(x));
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t h = mix32(pixelSeed ^ std::uint32_t(j * n + i) * 0x632be5abu);
            const double sx = x + (i + unitOf(h)) / n, sy = y + (j + unitOf(mix32(h))) / n;
            int object = -1;
            float t = 0;
            sum += glm::dvec3(glm::clamp(cast(sx, sy, candidates, &object, &t, true), 0.0f, 1.0f));
            auto c = std::find_if(counts.begin(), counts.end(), [&](const Count& k) { return k.object == object; });
            if (c == counts.end()) {
                counts.push_back({object, 0, t});
                c = counts.end() - 1;
            }
            ++c->samples;
            c->depth = std::min(c->depth, t);
        }
    const Count& major = *std::max_element(counts.begin(), counts.end(), [](const Count& a, const Count& b) {
        return a.samples != b.samples ? a.samples < b.samples : a.object > b.object;  // ties: the lower id
    });
    return {glm::vec3(sum / double(n * n)), major.object, major.depth, counts.size() > 1};
}

std::size_t ReferenceCaster::Impl::castTruthTile(int tile, const std::vector<int>& candidates, int n, Framebuffer& fb,
                                                 std::vector<std::uint8_t>* mixed, const std::atomic<bool>* cancel) const {
    const int x0 = (tile % tilesX) * kTileSize, y0 = (tile / tilesX) * kTileSize;
    const int x1 = std::min(x0 + kTileSize, view.width), y1 = std::min(y0 + kTileSize, view.height);
    const double near = view.camera.near, far = view.camera.far;
    std::vector<Count> counts;
    std::size_t hits = 0;
    for (int y = y0; y < y1 && !(cancel && cancel->load(std::memory_order_relaxed)); ++y)
        for (int x = x0; x < x1; ++x) {
            const TruthPixel p = truthPixel(x, y, n, candidates, counts);
            const std::size_t k = fb.index(x, y);
            fb.color[k] = toBytes(p.color);
            fb.objectId[k] = p.object;
            fb.depth[k] = p.object < 0 ? std::numeric_limits<float>::infinity() : windowDepth(p.depth, near, far);
            if (mixed) (*mixed)[k] = p.mixed;
            hits += p.object >= 0;
        }
    return hits;
}

glm::vec3 ReferenceCaster::castTruthPixel(int x, int y, int samplesPerAxis, int* objectIndex, bool* mixed) const {
    std::vector<Impl::Count> counts;
    const Impl::TruthPixel p =
        impl_->truthPixel(x, y, std::clamp(samplesPerAxis, 1, kMaxTruthSamples), impl_->allObjects(), counts);
    if (objectIndex) *objectIndex = p.object;
    if (mixed) *mixed = p.mixed;
    return p.color;
}

ReferenceStats renderReference(const Scene& scene, Framebuffer& fb, std::vector<std::string>* messages) {
    return renderReference(scene, viewOf(scene), fb, messages);
}

namespace {

// Every tile of the frame cast on render.threads threads (0: all hardware threads).
ReferenceStats castFrame(const Scene& scene, const View& view, int samplesPerAxis, Framebuffer& fb,
                         std::vector<std::uint8_t>* mixed, std::vector<std::string>* messages) {
    const auto t0 = std::chrono::steady_clock::now();
    ReferenceCaster caster(scene, view);
    if (messages)
        for (std::string& m : caster.takeMessages()) messages->push_back(std::move(m));
    if (fb.width != view.width || fb.height != view.height) fb.resize(view.width, view.height);
    fb.invalidateTiles();  // every pixel is cast anew
    fb.overdraw.clear();
    fb.uv.clear();
    if (mixed) mixed->assign(std::size_t(view.width) * std::size_t(view.height), 0);
    ReferenceStats stats;
    const int hardware = std::max(1, int(std::thread::hardware_concurrency()));
    stats.threads = std::clamp(scene.render.threads > 0 ? scene.render.threads : hardware, 1, 64);
    std::vector<std::size_t> hits(std::size_t(caster.tileCount()), 0);
    WorkerPool pool;
    pool.parallelFor(stats.threads, caster.tileCount(),
                     [&](int tile) { hits[std::size_t(tile)] = caster.castTile(tile, fb, samplesPerAxis, mixed); });
    for (std::size_t h : hits) stats.pixelsHit += h;
    stats.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return stats;
}

}  // namespace

ReferenceStats renderReference(const Scene& scene, const View& view, Framebuffer& fb,
                               std::vector<std::string>* messages) {
    return castFrame(scene, view, 0, fb, nullptr, messages);
}

ReferenceStats renderGroundTruth(const Scene& scene, int samplesPerAxis, GroundTruth& out,
                                 std::vector<std::string>* messages) {
    return renderGroundTruth(scene, viewOf(scene), samplesPerAxis, out, messages);
}

ReferenceStats renderGroundTruth(const Scene& scene, const View& view, int samplesPerAxis, GroundTruth& out,
                                 std::vector<std::string>* messages) {
    out.samplesPerAxis = std::clamp(samplesPerAxis, 1, kMaxTruthSamples);
    return castFrame(scene, view, out.samplesPerAxis, out.frame, &out.mixed, messages);
}

// ---------------------------------------------------------------------------------------------
// Error against the reference

std::vector<std::uint8_t> silhouetteMask(const Framebuffer& candidate, const Framebuffer& reference) {
    const int w = reference.width, h = reference.height;
    std::vector<std::uint8_t> mask(std::size_t(w) * std::size_t(h), 0);
    const bool withCandidate = candidate.objectId.size() == mask.size();
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = reference.index(x, y);
            const std::int32_t id = reference.objectId[i];
            bool edge = withCandidate && candidate.objectId[i] != id;
            for (int dy = -1; dy <= 1 && !edge; ++dy)
                for (int dx = -1; dx <= 1 && !edge; ++dx) {
                    const int nx = x + dx, ny = y + dy;
                    if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
                    edge = reference.objectId[reference.index(nx, ny)] != id;
                }
            mask[i] = edge;
        }
    return mask;
}

namespace {

int channelDiff(std::uint32_t a, std::uint32_t b, int c) {
    return std::abs(int((a >> (8 * c)) & 255u) - int((b >> (8 * c)) & 255u));
}

double psnrOf(double squared, std::size_t samples) {
    if (samples == 0) return 99;
    const double mse = squared / double(samples);
    return mse > 0 ? std::min(99.0, 10 * std::log10(255.0 * 255.0 / mse)) : 99.0;  // 99: identical
}

}  // namespace

namespace {

// PSNR and the over-8 fractions of candidate against reference, the interior leaving out `mask`'s pixels.
ImageError errorOver(const Framebuffer& candidate, const Framebuffer& reference, const std::vector<std::uint8_t>& mask) {
    ImageError e;
    double sqAll = 0, sqInterior = 0;
    std::size_t overAll = 0, overInterior = 0;
    int maxDiff = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        double sq = 0;
        int m = 0;
        for (int c = 0; c < 3; ++c) {
            const int d = channelDiff(candidate.color[i], reference.color[i], c);
            sq += double(d * d);
            m = std::max(m, d);
        }
        maxDiff = std::max(maxDiff, m);
        sqAll += sq;
        overAll += m > 8;
        if (!mask[i]) sqInterior += sq, overInterior += m > 8, ++e.interiorPixels;
    }
    e.pixels = mask.size();
    e.psnrAll = psnrOf(sqAll, 3 * e.pixels);
    e.psnrInterior = psnrOf(sqInterior, 3 * e.interiorPixels);
    e.overAll = e.pixels ? double(overAll) / double(e.pixels) : 0;
    e.overInterior = e.interiorPixels ? double(overInterior) / double(e.interiorPixels) : 0;
    e.maxAll = maxDiff;
    return e;
}

}  // namespace

ImageError measureError(const Framebuffer& candidate, const Framebuffer& reference) {
    if (candidate.width != reference.width || candidate.height != reference.height) return {};
    return errorOver(candidate, reference, silhouetteMask(candidate, reference));
}

std::vector<std::uint8_t> silhouetteMask(const Framebuffer& candidate, const GroundTruth& truth) {
    const Framebuffer& t = truth.frame;
    std::vector<std::uint8_t> mask(t.objectId.size(), 0);
    const bool withCandidate = candidate.objectId.size() == mask.size();
    for (std::size_t i = 0; i < mask.size(); ++i)
        mask[i] = (i < truth.mixed.size() && truth.mixed[i]) || (withCandidate && candidate.objectId[i] != t.objectId[i]);
    return mask;
}

ImageError measureError(const Framebuffer& candidate, const GroundTruth& truth) {
    if (candidate.width != truth.frame.width || candidate.height != truth.frame.height) return {};
    return errorOver(candidate, truth.frame, silhouetteMask(candidate, truth));
}

Image errorHeatMap(const Framebuffer& candidate, const Framebuffer& reference, bool markSilhouettes) {
    Image img(reference.width, reference.height);
    if (candidate.width != reference.width || candidate.height != reference.height) return img;
    const std::vector<std::uint8_t> mask =
        markSilhouettes ? silhouetteMask(candidate, reference) : std::vector<std::uint8_t>(img.rgba.size() / 4, 0);
    for (std::size_t i = 0; i < mask.size(); ++i) {
        int m = 0;
        for (int c = 0; c < 3; ++c) m = std::max(m, channelDiff(candidate.color[i], reference.color[i], c));
        const float t = std::min(1.0f, float(m) / 64.0f);
        glm::vec3 heat{std::min(1.0f, 3 * t), std::clamp(3 * t - 1, 0.0f, 1.0f), std::clamp(3 * t - 2, 0.0f, 1.0f)};
        if (mask[i] && m > 0) heat = glm::vec3(0.35f);
        const std::uint32_t bytes = toBytes(heat);
        std::memcpy(&img.rgba[4 * i], &bytes, 4);
    }
    return img;
}

}  // namespace texview
