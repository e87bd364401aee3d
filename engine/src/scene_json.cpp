// Scene files: the validating JSON reader (types and keys here, ranges in validate()) and the
// writer, which writes every field so a saved scene reloads to the same Scene.
#include <texview/fileio.h>
#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/scene.h>

#include "json_node.h"
#include "json_read.h"
#include "scene_overrides.h"
#include "scene_tables.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string_view>

namespace texview {

using namespace detail;
using Json = json::Json;
using json::fail;
using json::failType;
using json::Node;
using json::ReadError;
using json::shown;

namespace {

// A scene file is text; anything larger is not one (and would only exhaust memory).
constexpr std::size_t kMaxSceneBytes = std::size_t(64) << 20;

// ---------------------------------------------------------------------------------------------
// Reading: a walk over the JSON document. The first problem ends the walk with a ReadError
// naming the field's path; parseScene turns it into the one-line message.


void readCamera(const Node& n, Camera& c) {
    n.requireObject();
    n.checkKeys({"position", "target", "up", "fov_y_deg", "near", "far"});
    if (n.has("position")) c.position = n.child("position").vec<3>();
    if (n.has("target")) c.target = n.child("target").vec<3>();
    if (n.has("up")) c.up = n.child("up").vec<3>();
    if (n.has("fov_y_deg")) c.fovYDeg = n.child("fov_y_deg").real();
    if (n.has("near")) c.near = n.child("near").real();
    if (n.has("far")) c.far = n.child("far").real();
}

void readLight(const Node& n, Light& l) {
    n.requireObject();
    n.checkKeys({"position", "color", "intensity", "ambient", "shadows", "radius"});
    if (n.has("position")) l.position = n.child("position").vec<3>();
    if (n.has("color")) l.color = n.child("color").vec<3>();
    if (n.has("intensity")) l.intensity = n.child("intensity").real();
    if (n.has("ambient")) l.ambient = n.child("ambient").vec<3>();
    if (n.has("shadows")) l.shadows = n.child("shadows").boolean();
    if (n.has("radius")) l.radius = n.child("radius").real();
}

// render.shadow (SPEC §9; the ranges are validate()'s, the resolution's also here so that a
// number past an int names its field).
void readShadow(const Node& n, ShadowSettings& s) {
    n.requireObject();
    n.checkKeys({"resolution", "bias", "slope_bias", "normal_offset", "filter", "kernel"});
    if (n.has("resolution")) {
        const Node r = n.child("resolution");
        s.autoResolution = r.json().is_string();
        if (s.autoResolution && r.json().get<std::string>() != "auto")
            fail(r.path(), "must be \"auto\" or an integer in [" + std::to_string(kMinShadowResolution) + "," +
                               std::to_string(kMaxShadowResolution) + "], got " + shown(r.json()));
        if (!s.autoResolution) s.resolution = r.integer32(kMinShadowResolution, kMaxShadowResolution);
    }
    if (n.has("bias")) s.bias = n.child("bias").real();
    if (n.has("slope_bias")) s.slopeBias = n.child("slope_bias").real();
    if (n.has("normal_offset")) s.normalOffset = n.child("normal_offset").real();
    if (n.has("filter")) s.filter = n.child("filter").enumeration(kShadowFilters);
    if (n.has("kernel")) s.kernel = n.child("kernel").integer32(1, kMaxShadowKernel, "must be an odd integer in [1,15]");
}

void readRender(const Node& n, RenderSettings& r) {
    n.requireObject();
    n.checkKeys({"width", "height", "shading", "texcoords", "span", "filter", "max_anisotropy", "textures", "background",
                 "threads", "debug", "lod_tolerance_px", "msaa", "procedural_filter", "shadow"});
    if (n.has("width")) r.width = n.child("width").integer32(1, kMaxFrameSide);
    if (n.has("height")) r.height = n.child("height").integer32(1, kMaxFrameSide);
    if (n.has("shading")) r.shading = n.child("shading").enumeration(kShadings);
    if (n.has("texcoords")) r.texcoords = n.child("texcoords").enumeration(kTexCoordModes);
    if (n.has("span")) r.span = n.child("span").integer32(1, std::numeric_limits<int>::max());
    if (n.has("filter")) r.filter = n.child("filter").enumeration(kFilters);
    if (n.has("max_anisotropy")) r.maxAnisotropy = n.child("max_anisotropy").integer32(1, kMaxAnisotropy);
    if (n.has("textures")) r.textures = n.child("textures").boolean();
    if (n.has("procedural_filter")) r.proceduralFilter = n.child("procedural_filter").boolean();
    if (n.has("background")) r.background = n.child("background").vec<3>();
    if (n.has("threads")) r.threads = n.child("threads").integer32(0, kMaxThreads);
    if (n.has("debug")) r.debug = n.child("debug").enumeration(kDebugViews);
    if (n.has("lod_tolerance_px")) r.lodTolerancePx = n.child("lod_tolerance_px").real();
    if (n.has("msaa")) r.msaa = n.child("msaa").integer32(1, 8, "must be 1, 4 or 8");
    if (n.has("shadow")) readShadow(n.child("shadow"), r.shadow);
}

void readMaterial(const Node& n, Material& m) {
    n.requireObject();
    n.checkKeys({"color", "ka", "kd", "ks", "shininess"});
    if (n.has("color")) m.color = n.child("color").vec<3>();
    if (n.has("ka")) m.ka = n.child("ka").real();
    if (n.has("kd")) m.kd = n.child("kd").real();
    if (n.has("ks")) m.ks = n.child("ks").real();
    if (n.has("shininess")) m.shininess = n.child("shininess").real();
}

void readTexture(const Node& n, TextureDesc& t) {
    n.requireObject();
    if (n.has("type")) {
        t.type = n.child("type").enumeration(kTextureTypes);
    } else if (n.has("image")) {
        t.type = TextureType::Image;
    } else if (n.has("function")) {
        t.type = TextureType::Procedural;
    } else {
        fail(join(n.path(), "type"), "required when neither \"image\" nor \"function\" is given "
                                     "(one of none, image, procedural)");
    }

    switch (t.type) {
    case TextureType::None: n.checkKeys({"type", "projection", "scale", "offset"}); break;
    case TextureType::Image: n.checkKeys({"type", "image", "projection", "scale", "offset"}); break;
    case TextureType::Procedural:
        n.checkKeys({"type", "function", "projection", "scale", "offset", "color0", "color1", "frequency",
                     "turbulence", "octaves", "rings", "radius"});
        break;
    }
    if (t.type == TextureType::Image) {
        if (!n.has("image")) fail(join(n.path(), "image"), "required for \"type\": \"image\"");
        t.image = n.child("image").string();
    }
    if (n.has("projection")) t.projection = n.child("projection").enumeration(kProjections);
    if (n.has("scale")) t.scale = n.child("scale").vec<2>();
    if (n.has("offset")) t.offset = n.child("offset").vec<2>();

    if (t.type != TextureType::Procedural) return;
    ProceduralParams& p = t.procedural;
    if (!n.has("function")) fail(join(n.path(), "function"), "required for \"type\": \"procedural\"");
    p.function = n.child("function").enumeration(kFunctions);
    if (n.has("color0")) p.color0 = n.child("color0").vec<3>();
    if (n.has("color1")) p.color1 = n.child("color1").vec<3>();
    if (n.has("frequency")) p.frequency = n.child("frequency").real();
    if (n.has("turbulence")) p.turbulence = n.child("turbulence").real();
    if (n.has("octaves")) p.octaves = n.child("octaves").integer32(kMinOctaves, kMaxOctaves);
    if (n.has("rings")) p.rings = n.child("rings").real();
    if (n.has("radius")) p.radius = n.child("radius").real();
}

void readBump(const Node& n, Bump& b) {
    n.requireObject();
    n.checkKeys({"amplitude", "frequency", "mode", "seed"});
    if (n.has("amplitude")) b.amplitude = n.child("amplitude").real();
    if (n.has("frequency")) b.frequency = n.child("frequency").real();
    if (n.has("mode")) b.mode = n.child("mode").enumeration(kBumpModes);
    if (n.has("seed")) {
        const Node s = n.child("seed");
        const long long v = s.integer();
        if (v < 0 || v > 4294967295LL) fail(s.path(), "must be an integer in [0,4294967295], got " + shown(s.json()));
        b.seed = std::uint32_t(v);
    }
}

// SPEC §8
void readNormalMap(const Node& n, NormalMapDesc& m) {
    n.requireObject();
    n.checkKeys({"image", "strength", "y"});
    if (!n.has("image")) fail(join(n.path(), "image"), "required (a normal map image)");
    m.image = n.child("image").string();
    if (m.image.empty()) fail(n.child("image").path(), "must not be empty (leave out \"normal_map\" for none)");
    if (n.has("strength")) m.strength = n.child("strength").real();
    if (n.has("y")) {
        const std::string y = n.child("y").string();
        if (y != "up" && y != "down") fail(n.child("y").path(), "must be \"up\" or \"down\", got \"" + oneLine(y) + "\"");
        m.yDown = y == "down";
    }
}

void readHeightMap(const Node& n, HeightMapDesc& h) {
    n.requireObject();
    n.checkKeys({"image", "scale", "mode"});
    if (!n.has("image")) fail(join(n.path(), "image"), "required (a height map image)");
    h.image = n.child("image").string();
    if (h.image.empty()) fail(n.child("image").path(), "must not be empty (leave out \"height_map\" for none)");
    if (n.has("scale")) h.scale = n.child("scale").real();
    if (n.has("mode")) h.mode = n.child("mode").enumeration(kHeightModes);
}

void readSegments(const Node& n, Object& o) {
    if (o.shape == Shape::Mesh) {
        // A mesh has no segment count: its simplified levels, or the file as it is.
        const std::string s = n.json().is_string() ? n.json().get<std::string>() : "";
        if (s != "auto" && s != "full") fail(n.path(), "must be \"auto\" or \"full\" for a mesh, got " + shown(n.json()));
        o.autoSegments = s == "auto";
        return;
    }
    if (n.json().is_string()) {
        if (n.json().get<std::string>() != "auto")
            fail(n.path(), "must be an integer or \"auto\", got " + shown(n.json()));
        o.autoSegments = true;
        return;
    }
    if (!n.json().is_number()) failType(n.path(), "an integer or \"auto\"", n.json());
    o.segments = n.integer32(minSegments(o.shape), maxSegments(o.shape), segmentsRule(o.shape));
    o.autoSegments = false;
}

void readObject(const Node& n, Object& o) {
    n.requireObject();
    n.checkKeys({"name", "shape", "segments", "position", "rotation_deg", "scale", "material", "texture", "bump",
                 "normal_map", "height_map", "file", "crease_deg", "sides", "up"});
    if (!n.has("shape")) fail(join(n.path(), "shape"), "required (one of cube, sphere, cylinder, plane, mesh)");
    o.shape = n.child("shape").enumeration(kShapes);
    if (o.shape == Shape::Mesh) {
        if (!n.has("file")) fail(join(n.path(), "file"), "required for a mesh (an .obj file)");
        o.file = n.child("file").string();
        if (n.has("crease_deg")) o.creaseDeg = n.child("crease_deg").real();
        if (n.has("sides")) {
            const Node s = n.child("sides");
            if (s.json().is_string() && s.json().get<std::string>() == "auto") o.sides = 0;
            else if (s.json().is_number_integer() && (s.json().get<long long>() == 1 || s.json().get<long long>() == 2))
                o.sides = int(s.json().get<long long>());
            else fail(s.path(), "must be \"auto\", 1 or 2, got " + shown(s.json()));
        }
        o.up = defaultUpAxis(o.file);  // y for OBJ, as Blender and most exporters write it (docs/scene-format.md)
        if (n.has("up")) {
            const std::string up = n.child("up").string();
            if (up != "y" && up != "z") fail(n.child("up").path(), "must be \"y\" or \"z\", got \"" + oneLine(up) + "\"");
            o.up = up[0];
        }
        o.autoSegments = true;  // the default for a mesh
        o.fileMaterial = !n.has("material");
        o.fileTexture = !n.has("texture");
    } else {
        for (const char* key : {"file", "crease_deg", "sides", "up"})
            if (n.has(key)) fail(join(n.path(), key), std::string("only for a mesh, not a ") + toString(o.shape));
    }
    if (n.has("name")) o.name = n.child("name").string();
    if (n.has("segments")) readSegments(n.child("segments"), o);
    if (n.has("position")) o.position = n.child("position").vec<3>();
    if (n.has("rotation_deg")) o.rotationDeg = n.child("rotation_deg").vec<3>();
    if (n.has("scale")) o.scale = n.child("scale").vec<3>();
    if (n.has("material")) readMaterial(n.child("material"), o.material);
    if (n.has("texture")) readTexture(n.child("texture"), o.texture);
    if (n.has("bump")) readBump(n.child("bump"), o.bump);
    if (n.has("normal_map")) readNormalMap(n.child("normal_map"), o.normalMap);
    if (n.has("height_map")) readHeightMap(n.child("height_map"), o.heightMap);
}

void readScene(const Json& root, Scene& s) {
    const Node n(root, "");
    if (!root.is_object()) failType("", "an object", root);
    n.checkKeys({"camera", "light", "render", "objects"});
    if (n.has("camera")) readCamera(n.child("camera"), s.camera);
    if (n.has("light")) readLight(n.child("light"), s.light);
    if (n.has("render")) readRender(n.child("render"), s.render);
    if (n.has("objects")) {
        const Node list = n.child("objects");
        if (!list.json().is_array()) failType(list.path(), "an array", list.json());
        for (std::size_t i = 0; i < list.json().size(); ++i) {
            Object o;
            readObject(Node(list.json()[i], index(list.path(), i)), o);
            s.objects.push_back(std::move(o));
        }
    }
}

}  // namespace

std::string loadModels(Scene& scene) {
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        Object& o = scene.objects[i];
        if (o.shape != Shape::Mesh || o.file.empty()) continue;
        const std::string at = index("objects", i) + ".file: ";
        if (!std::isfinite(o.creaseDeg) || o.creaseDeg < 0 || o.creaseDeg > 180) continue;  // validate() says so
        const std::string path = resolveModelPath(o.file, scene.sourceDir);
        if (path.empty())
            return at + o.file + " not found in " + (scene.sourceDir.empty() ? std::string(".") : scene.sourceDir) +
                   "/ or " + modelLibraryDir();
        Result<std::shared_ptr<const Model>> model = loadModelCached(path, o.creaseDeg, o.up);
        if (!model) return at + model.error();
        o.model = *model;
        // SPEC §8's maps read the file's texture coordinates: without them there is nothing to read through.
        for (const char* field : {"normal_map", "height_map"}) {
            const bool set = field[0] == 'n' ? !o.normalMap.image.empty() : !o.heightMap.image.empty();
            if (set && !o.model->hasUvs)
                return index("objects", i) + "." + field + ": " + oneLine(o.file) +
                       " has no texture coordinates to read the map through (the box projection is for colour only)";
        }
        for (const std::string& w : o.model->warnings) scene.warnings.push_back(at + w);
        if (!o.model->hasUvs && o.texture.type == TextureType::Image && o.texture.projection == Projection::Uv)
            scene.warnings.push_back(index("objects", i) + ".texture.projection: " + o.file +
                                     " has no texture coordinates; drawn with the box projection");
    }
    return "";
}

Result<Scene> parseScene(const std::string& jsonText, const std::string& label, const std::string& sceneDir,
                         const std::vector<std::string>& overrides) {
    const std::string name = oneLine(label);  // a newline in a file name cannot split the message
    try {
        Json root;
        std::string error;
        if (!json::parse(jsonText, root, error)) return Result<Scene>::failure(name + ": " + oneLine(error));
        // Before --set, which would make a null document an object and blame an array on itself.
        if (!root.is_object()) failType("", "an object", root);
        for (const std::string& o : overrides) {
            std::string error = applyOverride(root, o);
            if (!error.empty()) return Result<Scene>::failure(oneLine(error));
        }
        Scene scene;
        scene.sourceDir = sceneDir;
        readScene(root, scene);
        if (std::string e = loadModels(scene); !e.empty()) return Result<Scene>::failure(name + ": " + oneLine(e));
        if (std::string invalid = validate(scene); !invalid.empty()) return Result<Scene>::failure(name + ": " + oneLine(invalid));
        return scene;
    } catch (const ReadError& e) {
        return Result<Scene>::failure(name + ": " + oneLine((e.path.empty() ? "" : e.path + ": ") + e.what));
    } catch (const std::exception& e) {
        return Result<Scene>::failure(name + ": " + oneLine(e.what()));
    }
}

Result<Scene> loadScene(const std::string& path, const std::vector<std::string>& overrides) {
    std::string text;
    try {
        // A FIFO, a device or a folder is refused before it is opened, so loading never hangs.
        if (std::string err = readFileBytes(path, text, kMaxSceneBytes); !err.empty())
            return Result<Scene>::failure(err);
        return parseScene(text, path, std::filesystem::path(path).parent_path().string(), overrides);
    } catch (const std::exception& e) {
        return Result<Scene>::failure(path + ": " + e.what());
    }
}

// ---------------------------------------------------------------------------------------------
// Writing

namespace {

// Floats go out as their shortest decimal, whole numbers without ".0".
Json number(float f) {
    if (f == std::floor(f) && std::fabs(f) < 1e15f) return (long long)f;
    return std::strtod(floatText(f).c_str(), nullptr);
}
template <int N>
Json vec(const glm::vec<N, float>& v) {
    Json a = Json::array();
    for (int i = 0; i < N; ++i) a.push_back(number(v[i]));
    return a;
}

bool scalarArray(const Json& a) {
    for (const Json& e : a)
        if (e.is_structured()) return false;
    return true;
}

// One line: "[1, 2, 3]", {"ka": 1, "kd": 0.8}.
std::string oneLine(const Json& j) {
    if (!j.is_structured()) return j.dump();
    std::string out = j.is_array() ? "[" : "{";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
        out += first ? "" : ", ";
        first = false;
        if (j.is_object()) out += Json(it.key()).dump() + ": ";
        out += oneLine(it.value());
    }
    return out + (j.is_array() ? "]" : "}");
}

// Pretty printing with 2-space indents. Arrays of scalars, and short objects holding only
// scalars and such arrays, stay on one line.
void write(const Json& j, int indent, std::string& out) {
    constexpr std::size_t kShortObject = 96;
    const std::string pad(std::size_t(indent + 2), ' ');
    bool flat = j.is_object();
    for (auto it = j.begin(); flat && it != j.end(); ++it)
        flat = !it.value().is_object() && (!it.value().is_array() || scalarArray(it.value()));
    if (flat) {
        const std::string line = oneLine(j);
        if (line.size() <= kShortObject) {
            out += line;
            return;
        }
    }
    if (j.is_object() && !j.empty()) {
        out += "{\n";
        bool first = true;
        for (auto it = j.begin(); it != j.end(); ++it) {
            out += first ? "" : ",\n";
            first = false;
            out += pad + Json(it.key()).dump() + ": ";
            write(it.value(), indent + 2, out);
        }
        out += "\n" + std::string(std::size_t(indent), ' ') + "}";
    } else if (j.is_array() && !j.empty() && !scalarArray(j)) {
        out += "[\n";
        for (std::size_t i = 0; i < j.size(); ++i) {
            out += i ? ",\n" + pad : pad;
            write(j[i], indent + 2, out);
        }
        out += "\n" + std::string(std::size_t(indent), ' ') + "]";
    } else if (j.is_array()) {
        out += oneLine(j);
    } else {
        out += j.dump();
    }
}

Json textureJson(const TextureDesc& t) {
    Json j;
    j["type"] = toString(t.type);
    if (t.type == TextureType::Image) j["image"] = t.image;
    if (t.type == TextureType::Procedural) {
        const ProceduralParams& p = t.procedural;
        j["function"] = toString(p.function);
        j["color0"] = vec(p.color0);
        j["color1"] = vec(p.color1);
        j["frequency"] = number(p.frequency);
        j["turbulence"] = number(p.turbulence);
        j["octaves"] = p.octaves;
        j["rings"] = number(p.rings);
        j["radius"] = number(p.radius);
    }
    j["projection"] = toString(t.projection);
    j["scale"] = vec(t.scale);
    j["offset"] = vec(t.offset);
    return j;
}

Json objectJson(const Object& o) {
    Json j;
    if (!o.name.empty()) j["name"] = o.name;
    j["shape"] = toString(o.shape);
    if (o.shape == Shape::Mesh) {
        j["file"] = o.file;
        j["crease_deg"] = number(o.creaseDeg);
        j["sides"] = o.sides == 0 ? Json("auto") : Json(o.sides);
        j["up"] = std::string(1, o.up);
        j["segments"] = o.autoSegments ? "auto" : "full";
    } else {
        j["segments"] = o.autoSegments ? Json("auto") : Json(o.segments);
    }
    j["position"] = vec(o.position);
    j["rotation_deg"] = vec(o.rotationDeg);
    j["scale"] = vec(o.scale);
    const Material& m = o.material;
    if (!(o.shape == Shape::Mesh && o.fileMaterial)) j["material"] = {{"color", vec(m.color)},
                     {"ka", number(m.ka)},
                     {"kd", number(m.kd)},
                     {"ks", number(m.ks)},
                     {"shininess", number(m.shininess)}};
    // An untextured object with default mapping needs no "texture" at all (SPEC §5).
    const TextureDesc& t = o.texture;
    const bool plain = t.type == TextureType::None && t.projection == Projection::Uv &&
                       t.scale == glm::vec2(1, 1) && t.offset == glm::vec2(0, 0);
    // A mesh without its own texture shows its MTL file's; one with any (even "none") says so.
    if (o.shape == Shape::Mesh ? !o.fileTexture : !plain) j["texture"] = textureJson(t);
    j["bump"] = {{"amplitude", number(o.bump.amplitude)},
                 {"frequency", number(o.bump.frequency)},
                 {"mode", toString(o.bump.mode)},
                 {"seed", o.bump.seed}};
    // SPEC §8: only when set, so scenes without maps save as they always did.
    if (!o.normalMap.image.empty())
        j["normal_map"] = {{"image", o.normalMap.image},
                           {"strength", number(o.normalMap.strength)},
                           {"y", o.normalMap.yDown ? "down" : "up"}};
    if (!o.heightMap.image.empty())
        j["height_map"] = {{"image", o.heightMap.image},
                           {"scale", number(o.heightMap.scale)},
                           {"mode", toString(o.heightMap.mode)}};
    return j;
}

}  // namespace

Scene withModelsRelativeTo(const Scene& scene, const std::string& dir) {
    namespace fs = std::filesystem;
    Scene out = scene;
    const fs::path library = fs::absolute(modelLibraryDir()).lexically_normal();
    const fs::path base = fs::absolute(dir.empty() ? fs::path(".") : fs::path(dir)).lexically_normal();
    for (Object& o : out.objects) {
        if (o.shape != Shape::Mesh || !o.model || o.model->path.empty()) continue;
        const fs::path file = fs::absolute(o.model->path).lexically_normal();
        // Found in the model library by its name: the name still finds it from anywhere.
        const fs::path inLibrary = file.lexically_relative(library);
        if (!inLibrary.empty() && *inLibrary.begin() != ".." && fs::path(o.file) == inLibrary) continue;
        const fs::path relative = file.lexically_relative(base);
        o.file = relative.empty() ? file.string() : relative.string();
    }
    return out;
}

std::string sceneToJson(const Scene& scene) {
    Json j;
    const Camera& c = scene.camera;
    j["camera"] = {{"position", vec(c.position)}, {"target", vec(c.target)}, {"up", vec(c.up)},
                   {"fov_y_deg", number(c.fovYDeg)}, {"near", number(c.near)},  {"far", number(c.far)}};
    const Light& l = scene.light;
    j["light"] = {{"position", vec(l.position)},
                  {"color", vec(l.color)},
                  {"intensity", number(l.intensity)},
                  {"ambient", vec(l.ambient)}};
    // SPEC §9's fields only where they differ from the defaults: a scene without shadows saves
    // byte for byte as it did before they existed.
    if (l.shadows) j["light"]["shadows"] = true;
    if (l.radius != 0) j["light"]["radius"] = number(l.radius);
    const RenderSettings& r = scene.render;
    j["render"] = {{"width", r.width},
                   {"height", r.height},
                   {"shading", toString(r.shading)},
                   {"texcoords", toString(r.texcoords)},
                   {"span", r.span},
                   {"filter", toString(r.filter)},
                   {"max_anisotropy", r.maxAnisotropy},
                   {"textures", r.textures},
                   {"background", vec(r.background)},
                   {"threads", r.threads},
                   {"debug", toString(r.debug)},
                   {"lod_tolerance_px", number(r.lodTolerancePx)},
                   {"msaa", r.msaa},
                   {"procedural_filter", r.proceduralFilter}};
    const ShadowSettings& sh = r.shadow, plainShadow;
    if (sh.resolution != plainShadow.resolution || sh.autoResolution || sh.bias != plainShadow.bias || sh.slopeBias != plainShadow.slopeBias ||
        sh.normalOffset != plainShadow.normalOffset || sh.filter != plainShadow.filter || sh.kernel != plainShadow.kernel)
        j["render"]["shadow"] = {{"resolution", sh.autoResolution ? Json("auto") : Json(sh.resolution)}, {"bias", number(sh.bias)},
                                 {"slope_bias", number(sh.slopeBias)}, {"normal_offset", number(sh.normalOffset)},
                                 {"filter", toString(sh.filter)}, {"kernel", sh.kernel}};
    j["objects"] = Json::array();
    for (const Object& o : scene.objects) j["objects"].push_back(objectJson(o));
    std::string out;
    write(j, 0, out);
    out += "\n";
    return out;
}

std::string saveScene(const std::string& path, const Scene& scene) {
    try {
        const std::string text = sceneToJson(withModelsRelativeTo(scene, std::filesystem::path(path).parent_path().string()));
        // The previous version survives as PATH.bak; PATH itself is only ever replaced whole.
        // The backup is written the same crash-safe way, so it too is always whole.
        std::string previous;
        if (regularFileProblem(path).empty() && readFileBytes(path, previous).empty()) {
            const std::string bak = path + ".bak";
            if (std::string err = writeFileAtomic(bak, previous.data(), previous.size()); !err.empty())
                return "cannot keep a backup: " + err;
        }
        return writeFileAtomic(path, text.data(), text.size());
    } catch (const std::exception& e) {
        return "cannot save " + path + ": " + e.what();
    }
}

}  // namespace texview
