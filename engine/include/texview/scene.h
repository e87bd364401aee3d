#pragma once
// The scene model of SPEC §5: a flat list of objects, one light, one camera, render settings.
// Every member's initialiser is the documented default.
#include <texview/result.h>

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace texview {

enum class Shape { Cube, Sphere, Cylinder, Plane, Mesh };
enum class Shading { Flat, Gouraud, Phong };
enum class TexCoordMode { Affine, Subdivided, Perspective };
enum class Filter { Nearest, Bilinear, Trilinear, Anisotropic };
enum class DebugView { None, Depth, Normals, Uv, Overdraw };
enum class Projection { Uv, Planar, Cylindrical, Spherical, Box };
enum class TextureType { None, Image, Procedural };
enum class ProceduralFunction { Checker, Stripes, Marble, Wood, Noise, Dots };
enum class BumpMode { Noise, VertexRandom };
enum class ShadowFilter { Pcf, Poisson };  // "pcf" | "poisson" (SPEC §9, docs/scene-format.md)
enum class HeightMode { Bump, Parallax, Displace };  // SPEC §8 height_map.mode

struct Camera {
    glm::vec3 position{0, -30, 12};
    glm::vec3 target{0, 0, 0};
    glm::vec3 up{0, 0, 1};
    float fovYDeg = 60;
    float near = 0.1f;
    float far = 200;
};

struct Light {
    glm::vec3 position{10, -20, 30};
    glm::vec3 color{1, 1, 1};
    float intensity = 1;
    glm::vec3 ambient{0.1f, 0.1f, 0.1f};
    bool shadows = false;         // JSON "shadows" (SPEC §9)
    float radius = 0;             // JSON "radius", >= 0, finite: 0 a point, else a sphere (soft shadows)
};

// The cube shadow map's settings (JSON render.shadow; docs/scene-format.md "Shadows" gives the
// method and what each means).
struct ShadowSettings {
    int resolution = 1024;        // texels per cube face side, [16, kMaxShadowResolution]
    // JSON "resolution": "auto" (an extension of SPEC §9, docs/scene-format.md): the resolution
    // is fitted to the receivers' footprint on screen (texview/shadow_fit.h) and `resolution`
    // is kept for when it is turned off again.
    bool autoResolution = false;
    float bias = 1.0f;            // constant bias, in texels of the receiver's footprint
    float slopeBias = 1.0f;       // JSON "slope_bias", times tan(angle(N, L)), in texels
    float normalOffset = 1.0f;    // JSON "normal_offset", in texels along the surface normal
    ShadowFilter filter = ShadowFilter::Pcf;
    int kernel = 3;               // PCF kernel width in texels, odd, [1, 15]
};

struct RenderSettings {
    int width = 1280;
    int height = 720;
    Shading shading = Shading::Phong;   // docs/study.md: the only default that reaches 40 dB on every accuracy scene
    TexCoordMode texcoords = TexCoordMode::Perspective;
    int span = 16;                      // pixels between exact texcoords in Subdivided mode
    Filter filter = Filter::Anisotropic;  // docs/study.md §5: +9 dB on default.json, +14 on a grazing plane
    int maxAnisotropy = 16;             // Filter::Anisotropic: most trilinear probes a pixel, [1,64]
    bool textures = true;               // false draws every object untextured (texel = 1)
    bool proceduralFilter = true;       // solid textures and the noise bump filtered over the pixel (issue 17 §4)
    glm::vec3 background{0, 0, 0};
    int threads = 0;                    // 0: all hardware threads
    DebugView debug = DebugView::None;
    float lodTolerancePx = 0.5f;        // "auto" tessellation: largest projected error, pixels
    int msaa = 1;                       // 1, 4 (rotated grid) or 8 (D3D/Vulkan); docs/study.md §5: 4 is 1.5x the time
    ShadowSettings shadow;              // read only where light.shadows
};

struct Material {
    glm::vec3 color{0.8f, 0.3f, 0.3f};
    float ka = 1.0f;
    float kd = 0.8f;
    float ks = 0.5f;
    float shininess = 32;
};

// Parameters of the solid textures C(p); which ones a function reads is documented in docs/textures.md.
struct ProceduralParams {
    ProceduralFunction function = ProceduralFunction::Checker;
    glm::vec3 color0{0.95f, 0.95f, 0.95f};
    glm::vec3 color1{0.15f, 0.15f, 0.15f};
    float frequency = 4;     // pattern repeats per object-space unit
    float turbulence = 1;    // marble, wood: noise added to the phase
    int octaves = 4;         // marble, wood, noise: fractal octaves
    float rings = 8;         // wood: rings per unit radius
    float radius = 0.3f;     // dots: dot radius as a fraction of the cell
};

struct TextureDesc {
    TextureType type = TextureType::None;
    std::string image;                  // as written in the scene file
    Projection projection = Projection::Uv;
    glm::vec2 scale{1, 1};
    glm::vec2 offset{0, 0};
    ProceduralParams procedural;
};

struct Bump {
    BumpMode mode = BumpMode::Noise;
    float amplitude = 0;     // 0: no bump
    float frequency = 8;
    std::uint32_t seed = 1;  // vertex-random only
};

// SPEC §8: a tangent-space normal map read through the object's uv (after the texture's scale
// and offset). image "" = no normal map. docs/scene-format.md gives the exact maths.
struct NormalMapDesc {
    std::string image;       // as written in the scene file
    float strength = 1;      // >= 0, finite; multiplies n.x and n.y; 0 is no map
    bool yDown = false;      // JSON "y": "up" (default, OpenGL/Blender/glTF) | "down" (Direct3D)
};
// SPEC §8: a height field g(u,v) in [0,1] (first channel), P' = P + scale * g * N_object.
// image "" = no height map.
struct HeightMapDesc {
    std::string image;       // as written in the scene file
    float scale = 0.05f;     // >= 0, finite: object-space units per unit of g
    HeightMode mode = HeightMode::Parallax;
};

struct Model;  // texview/model.h

struct Object {
    std::string name;        // optional label for the viewer
    Shape shape = Shape::Cube;
    int segments = 32;
    bool autoSegments = false;  // "segments": "auto"; on a mesh false is "full" (the file as it is)
    glm::vec3 position{0, 0, 0};
    glm::vec3 rotationDeg{0, 0, 0};
    glm::vec3 scale{1, 1, 1};
    Material material;
    TextureDesc texture;
    Bump bump;
    NormalMapDesc normalMap;    // JSON "normal_map": {"image", "strength", "y"}
    HeightMapDesc heightMap;    // JSON "height_map": {"image", "scale", "mode"}
    // Shape::Mesh only (SPEC §5): the OBJ file as written in the scene, the angle past which
    // computed normals split, and the model loaded from it (shared: the loader's cache).
    // Without "material" or "texture" in the scene the MTL file's apply (fileMaterial,
    // fileTexture); editing either in the viewer clears the flag and keeps the model.
    std::string file;
    float creaseDeg = 60;
    // "sides": 0 ("auto": two-sided when the model is open, texview/model.h drawsTwoSided), 1 (back
    // faces culled) or 2 (back faces drawn, lit with the flipped normal).
    int sides = 0;
    // "up": the file's up axis, 'y' or 'z' (OBJ declares none). A 'y' file is turned +90 degrees
    // about x into the scene's z-up (SPEC §1), as Blender imports it: the model is read turned
    // (loadModelCached's `up`; loadModels passes this), so its object space is z-up. Objects built
    // in code keep the file as it is ('z'); a scene file or the viewer's "add model" without "up"
    // reads 'y'. Changing it means reading the model again with the new axis.
    char up = 'z';
    bool fileMaterial = false;
    bool fileTexture = false;
    std::shared_ptr<const Model> model;
};

struct Scene {
    Camera camera;
    Light light;
    RenderSettings render;
    std::vector<Object> objects;
    std::string sourceDir;   // folder image paths resolve against ("" = current directory)
    // What loading found that still draws (a mesh's missing MTL file or texture), each
    // "objects[i].file: FILE:LINE: what"; `render` prints them and carries on.
    std::vector<std::string> warnings;
};

// world = T(position) * Rz * Ry * Rx * S(scale)  (SPEC §1)
glm::mat4 worldFromObject(const Object& object);

const char* toString(Shape);
const char* toString(Shading);
const char* toString(TexCoordMode);
const char* toString(Filter);
const char* toString(DebugView);
const char* toString(Projection);
const char* toString(TextureType);
const char* toString(ProceduralFunction);
const char* toString(BumpMode);
const char* toString(ShadowFilter);
const char* toString(HeightMode);

// ---- Validation: the rules every scene meets, whoever built it (docs/scene-format.md). ----------

// Limits past which float arithmetic stops being meaningful (docs/reliability.md says why each).
constexpr float kMaxCoordinate = 1e9f;       // camera, target, light and object positions, per axis
constexpr float kMinScale = 1e-6f, kMaxScale = 1e6f;  // |scale| per axis, object and texture
constexpr float kMaxDepthRatio = 1e5f;       // camera.far / camera.near
constexpr float kMaxPatternParameter = 1e4f; // procedural frequency/turbulence/rings, bump
constexpr int kMaxFrameSide = 16384;
constexpr int kMaxThreads = 64;           // render.threads and --threads (0 = all, capped here)
// render.shadow.resolution: a cube of 4096² faces holds 6 × 4096² floats (384 MiB); more is refused.
constexpr int kMinShadowResolution = 16, kMaxShadowResolution = 4096;
constexpr int kMaxShadowKernel = 15;      // render.shadow.kernel: odd, [1,15]
constexpr float kMaxShadowBias = 1000;    // bias, slope_bias, normal_offset: texels, [0,1000]
constexpr int kMaxAnisotropy = 64;        // render.max_anisotropy: trilinear probes a pixel at most
// Triangles one frame may hold (about 1 GB of frame memory); "auto" objects count at 32 segments.
constexpr std::size_t kMaxSceneTriangles = std::size_t(1) << 24;

// "" or the first broken rule as "json.path: what is wrong", the same message the file reader
// gives: "objects[3].material.kd: must be in [0,1], got 1.7".
std::string validate(const Scene& scene);
// The camera rules alone, with `path` naming the camera ("camera", "keyframes[2]").
std::string checkCamera(const Camera& camera, const std::string& path);
// The rule on `up` alone: non-zero and not parallel to target - position (checked in double).
bool upFitsView(const Camera& camera);
// Smallest `segments` for the shape (3 for sphere and cylinder, 1 for cube and plane); the largest
// is maxSegments() in texview/mesh.h.
int minSegments(Shape shape);
// Triangles the object is drawn with (at 32 segments for "auto").
std::size_t triangleCount(const Object& object);

// ---- Reading and writing JSON (scene_json.cpp, scene_overrides.cpp) ---------------------------

// Loading: errors read "FILE: json.path: what is wrong", e.g.
// "scene.json: objects[3].material.kd: must be in [0,1], got 1.7".
// `overrides` are "path=value" strings (the --set of SPEC §6) applied before validation; a value
// that parses as JSON is taken as JSON, otherwise as a string.
Result<Scene> loadScene(const std::string& path, const std::vector<std::string>& overrides = {});
Result<Scene> parseScene(const std::string& jsonText, const std::string& label, const std::string& sceneDir,
                         const std::vector<std::string>& overrides = {});

// Every mesh object's model read (resolveModelPath, loadModelCached in texview/model.h) and its
// warnings added to scene.warnings. Returns "" or "objects[i].file: FILE:LINE: what is wrong".
// parseScene calls it; the viewer calls it after it adds a mesh or changes a file.
std::string loadModels(Scene& scene);
// The scene with each mesh's `file` rewritten relative to `dir` (where it will be saved), so it
// still finds its model from there; names found in the model library stay as they are.
Scene withModelsRelativeTo(const Scene& scene, const std::string& dir);

// Saving writes every field, so a saved scene reloads to the same Scene. saveScene writes
// withModelsRelativeTo(scene, PATH's folder).
std::string sceneToJson(const Scene& scene);
// Crash-safe (writeFileAtomic, texview/fileio.h): keeps the previous file as PATH.bak, written the
// same way, then replaces PATH whole. Returns "" or the reason.
std::string saveScene(const std::string& path, const Scene& scene);

}  // namespace texview
