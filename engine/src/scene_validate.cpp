// validate(const Scene&): every rule of SPEC §5 and docs/scene-format.md, on a Scene however it
// was made (read from JSON, edited in the viewer, built in code). The reader checks types and
// keys and then calls this, so a file and an edit get the same path-named message.
#include <texview/fileio.h>
#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/scene.h>

#include "scene_tables.h"

#include <glm/glm.hpp>

#include <cmath>

namespace texview {

using namespace detail;

namespace {

struct Invalid {
    std::string path;
    std::string what;
};

[[noreturn]] void fail(const std::string& path, std::string what) { throw Invalid{path, std::move(what)}; }

std::string num(float v) { return floatText(v); }

void finite(const std::string& path, float v) {
    if (!std::isfinite(v)) fail(path, "must be a finite number, got " + num(v));
}
template <int N>
void finite(const std::string& path, const glm::vec<N, float>& v) {
    for (int i = 0; i < N; ++i) finite(index(path, std::size_t(i)), v[i]);
}

void in01(const std::string& path, float v) {
    finite(path, v);
    if (v < 0 || v > 1) fail(path, "must be in [0,1], got " + num(v));
}
void color01(const std::string& path, const glm::vec3& c) {
    for (int i = 0; i < 3; ++i) in01(index(path, std::size_t(i)), c[i]);
}
void atLeast0(const std::string& path, float v) {
    finite(path, v);
    if (v < 0) fail(path, "must be >= 0, got " + num(v));
}
void nonNegative3(const std::string& path, const glm::vec3& c) {
    for (int i = 0; i < 3; ++i) atLeast0(index(path, std::size_t(i)), c[i]);
}
void above0(const std::string& path, float v) {
    finite(path, v);
    if (v <= 0) fail(path, "must be > 0, got " + num(v));
}
// Pattern parameters: past this, lattice coordinates and phases stop being meaningful floats.
void parameter(const std::string& path, float v, bool zeroAllowed) {
    zeroAllowed ? atLeast0(path, v) : above0(path, v);
    if (v > kMaxPatternParameter) fail(path, "must be at most " + num(kMaxPatternParameter) + ", got " + num(v));
}
void intIn(const std::string& path, long long v, long long lo, long long hi) {
    if (v < lo || v > hi)
        fail(path, "must be an integer in [" + std::to_string(lo) + "," + std::to_string(hi) + "], got " +
                       std::to_string(v));
}
void intAtLeast(const std::string& path, long long v, long long lo) {
    if (v < lo) fail(path, "must be an integer >= " + std::to_string(lo) + ", got " + std::to_string(v));
}
// A point the camera or the light may sit at, or an object be placed at: its differences with
// other points must stay finite in float (a view vector of 3e38 - -3e38 is infinite).
void coordinate(const std::string& path, const glm::vec3& p) {
    finite(path, p);
    for (int i = 0; i < 3; ++i)
        if (std::fabs(p[i]) > kMaxCoordinate)
            fail(index(path, std::size_t(i)), "must be in [-" + num(kMaxCoordinate) + "," + num(kMaxCoordinate) +
                                                  "], got " + num(p[i]));
}
// Scales: zero is singular, and past these magnitudes the inverse transpose is not a float.
template <int N>
void scale(const std::string& path, const glm::vec<N, float>& s) {
    finite(path, s);
    for (int i = 0; i < N; ++i) {
        const std::string at = index(path, std::size_t(i));
        if (s[i] == 0) fail(at, "must be non-zero, got 0");
        if (std::fabs(s[i]) < kMinScale || std::fabs(s[i]) > kMaxScale)
            fail(at, "must have a magnitude in [" + num(kMinScale) + "," + num(kMaxScale) + "], got " + num(s[i]));
    }
}

void checkRender(const RenderSettings& r) {
    intIn("render.width", r.width, 1, kMaxFrameSide);
    intIn("render.height", r.height, 1, kMaxFrameSide);
    intAtLeast("render.span", r.span, 1);
    intIn("render.threads", r.threads, 0, kMaxThreads);
    intIn("render.max_anisotropy", r.maxAnisotropy, 1, kMaxAnisotropy);
    above0("render.lod_tolerance_px", r.lodTolerancePx);
    if (r.msaa != 1 && r.msaa != 4 && r.msaa != 8) fail("render.msaa", "must be 1, 4 or 8, got " + std::to_string(r.msaa));
    color01("render.background", r.background);
    const ShadowSettings& s = r.shadow;
    if (s.resolution < kMinShadowResolution || s.resolution > kMaxShadowResolution)
        fail("render.shadow.resolution", "must be an integer in [" + std::to_string(kMinShadowResolution) + "," +
                                             std::to_string(kMaxShadowResolution) + "] texels a cube face side (" +
                                             std::to_string(kMaxShadowResolution) + " already holds " +
                                             std::to_string(6ll * kMaxShadowResolution * kMaxShadowResolution * 4 >> 20) +
                                             " MiB), got " + std::to_string(s.resolution));
    for (const auto& [path, v] : {std::pair{"render.shadow.bias", s.bias}, std::pair{"render.shadow.slope_bias", s.slopeBias},
                                  std::pair{"render.shadow.normal_offset", s.normalOffset}}) {
        atLeast0(path, v);
        if (v > kMaxShadowBias) fail(path, "must be at most " + num(kMaxShadowBias) + " texels, got " + num(v));
    }
    if (s.kernel < 1 || s.kernel > kMaxShadowKernel || s.kernel % 2 == 0)
        fail("render.shadow.kernel", "must be an odd integer in [1," + std::to_string(kMaxShadowKernel) + "], got " +
                                         std::to_string(s.kernel));
}

void checkLight(const Light& l) {
    coordinate("light.position", l.position);
    nonNegative3("light.color", l.color);
    atLeast0("light.intensity", l.intensity);
    nonNegative3("light.ambient", l.ambient);
    atLeast0("light.radius", l.radius);
    if (l.radius > kMaxCoordinate) fail("light.radius", "must be at most " + num(kMaxCoordinate) + ", got " + num(l.radius));
}

void checkTexture(const std::string& path, const TextureDesc& t) {
    if (t.type == TextureType::Image && t.image.empty()) fail(join(path, "image"), "must not be empty");
    // A file name ends at a NUL, so "checker.png\u0000evil" would load checker.png.
    if (t.type == TextureType::Image && t.image.find('\0') != std::string::npos)
        fail(join(path, "image"), "must not contain a NUL character, got \"" + oneLine(t.image) + "\"");
    scale(join(path, "scale"), t.scale);
    finite(join(path, "offset"), t.offset);
    for (int i = 0; i < 2; ++i)
        if (std::fabs(t.offset[i]) > kMaxScale)
            fail(index(join(path, "offset"), std::size_t(i)),
                 "must be in [-" + num(kMaxScale) + "," + num(kMaxScale) + "], got " + num(t.offset[i]));
    if (t.type != TextureType::Procedural) return;
    const ProceduralParams& p = t.procedural;
    color01(join(path, "color0"), p.color0);
    color01(join(path, "color1"), p.color1);
    parameter(join(path, "frequency"), p.frequency, false);
    parameter(join(path, "turbulence"), p.turbulence, true);
    intIn(join(path, "octaves"), p.octaves, kMinOctaves, kMaxOctaves);
    parameter(join(path, "rings"), p.rings, false);
    finite(join(path, "radius"), p.radius);
    if (p.radius <= 0 || p.radius >= 1) fail(join(path, "radius"), "must be in (0,1), got " + num(p.radius));
}

// An image path as texture.image is checked: present and without a NUL.
void imagePath(const std::string& path, const std::string& image) {
    if (image.find('\0') != std::string::npos)
        fail(path, "must not contain a NUL character, got \"" + oneLine(image) + "\"");
}

// SPEC §8. The images themselves are checked when they load (the renderer, `render`).
void checkSurfaceDetail(const std::string& path, const Object& o) {
    if (!o.normalMap.image.empty()) {
        const std::string n = join(path, "normal_map");
        imagePath(join(n, "image"), o.normalMap.image);
        atLeast0(join(n, "strength"), o.normalMap.strength);
        if (o.normalMap.strength > kMaxPatternParameter)
            fail(join(n, "strength"), "must be at most " + num(kMaxPatternParameter) + ", got " + num(o.normalMap.strength));
    }
    if (!o.heightMap.image.empty()) {
        const std::string h = join(path, "height_map");
        imagePath(join(h, "image"), o.heightMap.image);
        atLeast0(join(h, "scale"), o.heightMap.scale);
        if (o.heightMap.scale > kMaxScale)
            fail(join(h, "scale"), "must be at most " + num(kMaxScale) + ", got " + num(o.heightMap.scale));
        if (o.heightMap.mode != HeightMode::Bump && o.heightMap.mode != HeightMode::Parallax &&
            o.heightMap.mode != HeightMode::Displace)
            fail(join(h, "mode"), "must be one of bump, parallax, displace");
    }
}

void checkObject(const std::string& path, const Object& o) {
    if (o.shape == Shape::Mesh) {
        if (o.file.empty()) fail(join(path, "file"), "required for a mesh (an .obj file)");
        if (o.file.find('\0') != std::string::npos)
            fail(join(path, "file"), "must not contain a NUL character, got \"" + oneLine(o.file) + "\"");
        finite(join(path, "crease_deg"), o.creaseDeg);
        if (o.creaseDeg < 0 || o.creaseDeg > 180)
            fail(join(path, "crease_deg"), "must be in [0,180], got " + num(o.creaseDeg));
        if (o.sides < 0 || o.sides > 2) fail(join(path, "sides"), "must be \"auto\", 1 or 2, got " + std::to_string(o.sides));
        if (o.up != 'y' && o.up != 'z') fail(join(path, "up"), "must be \"y\" or \"z\"");
        if (!o.model) fail(join(path, "file"), "not loaded (" + oneLine(o.file) + ")");
    } else if (!o.autoSegments) {
        if (o.segments < minSegments(o.shape) || o.segments > maxSegments(o.shape))
            fail(join(path, "segments"), segmentsRule(o.shape) + ", got " + std::to_string(o.segments));
    }
    coordinate(join(path, "position"), o.position);
    finite(join(path, "rotation_deg"), o.rotationDeg);
    scale(join(path, "scale"), o.scale);
    const std::string m = join(path, "material");
    color01(join(m, "color"), o.material.color);
    in01(join(m, "ka"), o.material.ka);
    in01(join(m, "kd"), o.material.kd);
    in01(join(m, "ks"), o.material.ks);
    atLeast0(join(m, "shininess"), o.material.shininess);
    checkTexture(join(path, "texture"), o.texture);
    const std::string b = join(path, "bump");
    parameter(join(b, "amplitude"), o.bump.amplitude, true);
    parameter(join(b, "frequency"), o.bump.frequency, false);
    checkSurfaceDetail(path, o);
}

}  // namespace

int minSegments(Shape shape) { return shape == Shape::Sphere || shape == Shape::Cylinder ? 3 : 1; }

std::size_t triangleCount(const Object& o) {
    if (o.shape == Shape::Mesh) return o.model ? o.model->triangleCount() : 0;  // "auto" counts the file's
    const std::size_t n = std::size_t(o.autoSegments ? 32 : std::max(o.segments, minSegments(o.shape)));
    switch (o.shape) {
    case Shape::Sphere: return 2 * n * std::max<std::size_t>(2, n / 2);
    case Shape::Cylinder: return 4 * n;
    case Shape::Cube: return 12 * n * n;
    case Shape::Plane: return 2 * n * n;
    case Shape::Mesh: break;
    }
    return 0;
}

std::string checkCamera(const Camera& c, const std::string& path) {
    try {
        coordinate(join(path, "position"), c.position);
        coordinate(join(path, "target"), c.target);
        finite(join(path, "up"), c.up);
        finite(join(path, "fov_y_deg"), c.fovYDeg);
        if (c.fovYDeg <= 0 || c.fovYDeg >= 180) fail(join(path, "fov_y_deg"), "must be in (0,180), got " + num(c.fovYDeg));
        above0(join(path, "near"), c.near);
        above0(join(path, "far"), c.far);
        if (!(c.near < c.far))
            fail(join(path, "near"), "must be less than far (" + num(c.far) + "), got " + num(c.near));
        // Float depth resolves about 24 bits: with far / near past 1e5 surfaces break up, and
        // at 1e7 every one lands on the far plane and vanishes.
        if (c.far / c.near > kMaxDepthRatio)
            fail(join(path, "near"), "must be at least far / " + num(kMaxDepthRatio) + " (" +
                                         num(c.far / kMaxDepthRatio) + ") for depth to resolve, got " + num(c.near));
        if (glm::dvec3(c.target) == glm::dvec3(c.position)) fail(join(path, "target"), "must differ from " + join(path, "position"));
        if (!upFitsView(c)) fail(join(path, "up"), "must not be zero or parallel to the view direction (target - position)");
    } catch (const Invalid& e) {
        return e.path + ": " + e.what;
    }
    return "";
}

bool upFitsView(const Camera& c) {
    // In double: the difference and its length stay exact where float would overflow.
    const glm::dvec3 view = glm::dvec3(c.target) - glm::dvec3(c.position), up(c.up);
    const double viewLength = glm::length(view), upLength = glm::length(up);
    return viewLength > 0 && upLength > 0 && glm::length(glm::cross(view / viewLength, up / upLength)) >= 1e-6;
}

namespace detail {

std::string segmentsRule(Shape shape) {
    return "must be in [" + std::to_string(minSegments(shape)) + "," + std::to_string(maxSegments(shape)) + "] for a " +
           toString(shape);
}

}  // namespace detail

std::string validate(const Scene& scene) {
    if (std::string camera = checkCamera(scene.camera, "camera"); !camera.empty()) return camera;
    try {
        checkLight(scene.light);
        checkRender(scene.render);
        std::size_t triangles = 0;
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            checkObject(index("objects", i), scene.objects[i]);
            triangles += triangleCount(scene.objects[i]);
        }
        if (triangles > kMaxSceneTriangles)
            fail("objects", "the scene holds " + std::to_string(triangles) + " triangles, over the " +
                                std::to_string(kMaxSceneTriangles) + " a frame can hold (fewer objects or segments)");
    } catch (const Invalid& e) {
        return e.path + ": " + e.what;
    }
    return "";
}

}  // namespace texview
