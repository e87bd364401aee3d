#include <texview/scene.h>

#include "json_read.h"

#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string_view>

namespace texview {

using Json = json::Json;

glm::mat4 worldFromObject(const Object& object) {
    const glm::vec3 r = glm::radians(object.rotationDeg);
    glm::mat4 m = glm::translate(glm::mat4(1), object.position);
    m = glm::rotate(m, r.z, glm::vec3(0, 0, 1));
    m = glm::rotate(m, r.y, glm::vec3(0, 1, 0));
    m = glm::rotate(m, r.x, glm::vec3(1, 0, 0));
    return glm::scale(m, object.scale);
}

// ---------------------------------------------------------------------------------------------
// Enum spellings: one table per enum, shared by toString, the parser and the writer.

namespace {

template <class E>
struct Spelling {
    E value;
    const char* name;
};

constexpr Spelling<Shape> kShapes[] = {
    {Shape::Cube, "cube"}, {Shape::Sphere, "sphere"}, {Shape::Cylinder, "cylinder"}, {Shape::Plane, "plane"}};
constexpr Spelling<Shading> kShadings[] = {
    {Shading::Flat, "flat"}, {Shading::Gouraud, "gouraud"}, {Shading::Phong, "phong"}};
constexpr Spelling<TexCoordMode> kTexCoordModes[] = {{TexCoordMode::Affine, "affine"},
                                                     {TexCoordMode::Subdivided, "subdivided"},
                                                     {TexCoordMode::Perspective, "perspective"}};
constexpr Spelling<Filter> kFilters[] = {
    {Filter::Nearest, "nearest"}, {Filter::Bilinear, "bilinear"}, {Filter::Trilinear, "trilinear"}};
constexpr Spelling<DebugView> kDebugViews[] = {{DebugView::None, "none"},
                                               {DebugView::Depth, "depth"},
                                               {DebugView::Normals, "normals"},
                                               {DebugView::Uv, "uv"},
                                               {DebugView::Overdraw, "overdraw"}};
constexpr Spelling<Projection> kProjections[] = {{Projection::Uv, "uv"},
                                                 {Projection::Planar, "planar"},
                                                 {Projection::Cylindrical, "cylindrical"},
                                                 {Projection::Spherical, "spherical"}};
constexpr Spelling<TextureType> kTextureTypes[] = {
    {TextureType::None, "none"}, {TextureType::Image, "image"}, {TextureType::Procedural, "procedural"}};
constexpr Spelling<ProceduralFunction> kFunctions[] = {{ProceduralFunction::Checker, "checker"},
                                                       {ProceduralFunction::Stripes, "stripes"},
                                                       {ProceduralFunction::Marble, "marble"},
                                                       {ProceduralFunction::Wood, "wood"},
                                                       {ProceduralFunction::Noise, "noise"},
                                                       {ProceduralFunction::Dots, "dots"}};
constexpr Spelling<BumpMode> kBumpModes[] = {{BumpMode::Noise, "noise"}, {BumpMode::VertexRandom, "vertex-random"}};

template <class E, std::size_t N>
const char* spell(const Spelling<E> (&table)[N], E value) {
    for (const auto& s : table)
        if (s.value == value) return s.name;
    return "?";
}

}  // namespace

const char* toString(Shape v) { return spell(kShapes, v); }
const char* toString(Shading v) { return spell(kShadings, v); }
const char* toString(TexCoordMode v) { return spell(kTexCoordModes, v); }
const char* toString(Filter v) { return spell(kFilters, v); }
const char* toString(DebugView v) { return spell(kDebugViews, v); }
const char* toString(Projection v) { return spell(kProjections, v); }
const char* toString(TextureType v) { return spell(kTextureTypes, v); }
const char* toString(ProceduralFunction v) { return spell(kFunctions, v); }
const char* toString(BumpMode v) { return spell(kBumpModes, v); }

// ---------------------------------------------------------------------------------------------
// Reading: a validating walk over the JSON document. The first problem ends the walk with a
// ReadError naming the field's path; parseScene turns it into the one-line message.

namespace {

struct ReadError {
    std::string path;
    std::string what;
};

std::string join(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
}
std::string index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

// A value as it would appear in the file, shortened for one-line messages (bounded work).
std::string shown(const Json& j) { return json::shown(j); }

[[noreturn]] void fail(const std::string& path, std::string what) { throw ReadError{path, std::move(what)}; }

[[noreturn]] void failType(const std::string& path, const char* expected, const Json& j) {
    fail(path, std::string("must be ") + expected + ", got " + j.type_name());
}

// Shortest decimal rendering of a float that reads back to the same float ("0.1", not 0.100000001).
std::string floatText(float f) {
    char buf[32];
    for (int precision = 6; precision <= 9; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, double(f));
        if (std::strtof(buf, nullptr) == f) break;
    }
    return buf;
}

// A JSON node wrapper that knows its path and which keys were read, so leftovers are unknown keys.
class Node {
public:
    Node(const Json& j, std::string path) : j_(j), path_(std::move(path)) {}

    const Json& json() const { return j_; }
    const std::string& path() const { return path_; }

    void requireObject() const {
        if (!j_.is_object()) failType(path_, "an object", j_);
    }
    // Every key of this object must be one of `allowed`.
    void checkKeys(std::initializer_list<std::string_view> allowed) const {
        for (auto it = j_.begin(); it != j_.end(); ++it) {
            bool known = false;
            for (std::string_view a : allowed) known = known || it.key() == a;
            if (!known) fail(join(path_, it.key()), "unknown key");
        }
    }
    bool has(const char* key) const { return j_.contains(key); }
    Node child(const char* key) const { return Node(j_.at(key), join(path_, key)); }

    double number() const {
        if (!j_.is_number()) failType(path_, "a number", j_);
        const double v = j_.get<double>();
        if (!std::isfinite(v) || std::fabs(v) > double(std::numeric_limits<float>::max()))
            fail(path_, "must be a finite number, got " + shown(j_));
        return v;
    }
    // Integers may be written 32 or 32.0.
    long long integer() const {
        if (j_.is_number_integer()) return j_.get<long long>();
        if (j_.is_number_float()) {
            const double v = j_.get<double>();
            if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9e15) return (long long)v;
            fail(path_, "must be an integer, got " + shown(j_));
        }
        failType(path_, "an integer", j_);
    }
    bool boolean() const {
        if (!j_.is_boolean()) failType(path_, "a boolean", j_);
        return j_.get<bool>();
    }
    std::string string() const {
        if (!j_.is_string()) failType(path_, "a string", j_);
        return j_.get<std::string>();
    }

    template <class E, std::size_t N>
    E enumeration(const Spelling<E> (&table)[N]) const {
        if (j_.is_string()) {
            const std::string s = j_.get<std::string>();
            for (const auto& e : table)
                if (s == e.name) return e.value;
        }
        std::string names;
        for (std::size_t i = 0; i < N; ++i) names += (i ? ", " : "") + std::string(table[i].name);
        fail(path_, "must be one of " + names + ", got " + shown(j_));
    }

    template <int N>
    glm::vec<N, float> vec() const {
        const char* what = N == 3 ? "an array of 3 numbers" : "an array of 2 numbers";
        if (!j_.is_array()) failType(path_, what, j_);
        if (j_.size() != std::size_t(N))
            fail(path_, std::string("must be ") + what + ", got " + std::to_string(j_.size()) + " element" +
                            (j_.size() == 1 ? "" : "s"));
        glm::vec<N, float> v;
        for (int i = 0; i < N; ++i) {
            if (!j_[i].is_number()) fail(path_, std::string("must be ") + what + ", element " + std::to_string(i) +
                                                     " is " + j_[i].type_name());
            v[i] = float(Node(j_[i], index(path_, i)).number());
        }
        return v;
    }

private:
    const Json& j_;
    std::string path_;
};

// Range checks report the value as written.
float inRange01(const Node& n) {
    const double v = n.number();
    if (v < 0 || v > 1) fail(n.path(), "must be in [0,1], got " + shown(n.json()));
    return float(v);
}
float atLeast0(const Node& n) {
    const double v = n.number();
    if (v < 0) fail(n.path(), "must be >= 0, got " + shown(n.json()));
    return float(v);
}
float above0(const Node& n) {
    const double v = n.number();
    if (v <= 0) fail(n.path(), "must be > 0, got " + shown(n.json()));
    return float(v);
}
long long intInRange(const Node& n, long long lo, long long hi) {
    const long long v = n.integer();
    if (v < lo || v > hi) {
        if (hi == std::numeric_limits<int>::max())
            fail(n.path(), "must be an integer >= " + std::to_string(lo) + ", got " + shown(n.json()));
        fail(n.path(), "must be an integer in [" + std::to_string(lo) + "," + std::to_string(hi) + "], got " +
                           shown(n.json()));
    }
    return v;
}
glm::vec3 color01(const Node& n) {
    const glm::vec3 c = n.vec<3>();
    for (int i = 0; i < 3; ++i)
        if (c[i] < 0 || c[i] > 1)
            fail(index(n.path(), i), "must be in [0,1], got " + shown(n.json()[i]));
    return c;
}
glm::vec3 nonNegative3(const Node& n) {
    const glm::vec3 c = n.vec<3>();
    for (int i = 0; i < 3; ++i)
        if (c[i] < 0) fail(index(n.path(), i), "must be >= 0, got " + shown(n.json()[i]));
    return c;
}
template <int N>
glm::vec<N, float> nonZero(const Node& n) {
    const glm::vec<N, float> v = n.vec<N>();
    for (int i = 0; i < N; ++i)
        if (v[i] == 0) fail(index(n.path(), i), "must be non-zero, got " + shown(n.json()[i]));
    return v;
}

void readCamera(const Node& n, Camera& c) {
    n.requireObject();
    n.checkKeys({"position", "target", "up", "fov_y_deg", "near", "far"});
    if (n.has("position")) c.position = n.child("position").vec<3>();
    if (n.has("target")) c.target = n.child("target").vec<3>();
    if (n.has("up")) c.up = n.child("up").vec<3>();
    if (n.has("fov_y_deg")) {
        const Node f = n.child("fov_y_deg");
        const double v = f.number();
        if (v <= 0 || v >= 180) fail(f.path(), "must be in (0,180), got " + shown(f.json()));
        c.fovYDeg = float(v);
    }
    if (n.has("near")) c.near = above0(n.child("near"));
    if (n.has("far")) c.far = above0(n.child("far"));
}

void checkCamera(const Camera& c, const std::string& path) {
    if (!(c.near < c.far))
        fail(join(path, "near"), "must be less than far (" + floatText(c.far) + "), got " + floatText(c.near));
    const glm::vec3 view = c.target - c.position;
    if (glm::length(view) == 0) fail(join(path, "target"), "must differ from camera.position");
    const float upLength = glm::length(c.up);
    if (upLength == 0 || glm::length(glm::cross(view / glm::length(view), c.up / upLength)) < 1e-6f)
        fail(join(path, "up"), "must not be zero or parallel to the view direction (target - position)");
}

void readLight(const Node& n, Light& l) {
    n.requireObject();
    n.checkKeys({"position", "color", "intensity", "ambient"});
    if (n.has("position")) l.position = n.child("position").vec<3>();
    if (n.has("color")) l.color = nonNegative3(n.child("color"));
    if (n.has("intensity")) l.intensity = atLeast0(n.child("intensity"));
    if (n.has("ambient")) l.ambient = nonNegative3(n.child("ambient"));
}

void readRender(const Node& n, RenderSettings& r) {
    constexpr long long kIntMax = std::numeric_limits<int>::max();
    n.requireObject();
    n.checkKeys({"width", "height", "shading", "texcoords", "span", "filter", "textures", "background", "threads",
                 "debug"});
    if (n.has("width")) r.width = int(intInRange(n.child("width"), 1, 16384));
    if (n.has("height")) r.height = int(intInRange(n.child("height"), 1, 16384));
    if (n.has("shading")) r.shading = n.child("shading").enumeration(kShadings);
    if (n.has("texcoords")) r.texcoords = n.child("texcoords").enumeration(kTexCoordModes);
    if (n.has("span")) r.span = int(intInRange(n.child("span"), 1, kIntMax));
    if (n.has("filter")) r.filter = n.child("filter").enumeration(kFilters);
    if (n.has("textures")) r.textures = n.child("textures").boolean();
    if (n.has("background")) r.background = color01(n.child("background"));
    if (n.has("threads")) r.threads = int(intInRange(n.child("threads"), 0, kIntMax));
    if (n.has("debug")) r.debug = n.child("debug").enumeration(kDebugViews);
}

void readMaterial(const Node& n, Material& m) {
    n.requireObject();
    n.checkKeys({"color", "ka", "kd", "ks", "shininess"});
    if (n.has("color")) m.color = color01(n.child("color"));
    if (n.has("ka")) m.ka = inRange01(n.child("ka"));
    if (n.has("kd")) m.kd = inRange01(n.child("kd"));
    if (n.has("ks")) m.ks = inRange01(n.child("ks"));
    if (n.has("shininess")) m.shininess = atLeast0(n.child("shininess"));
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
        const Node image = n.child("image");
        t.image = image.string();
        if (t.image.empty()) fail(image.path(), "must not be empty");
    }
    if (n.has("projection")) t.projection = n.child("projection").enumeration(kProjections);
    if (n.has("scale")) t.scale = nonZero<2>(n.child("scale"));
    if (n.has("offset")) t.offset = n.child("offset").vec<2>();

    if (t.type != TextureType::Procedural) return;
    ProceduralParams& p = t.procedural;
    if (!n.has("function")) fail(join(n.path(), "function"), "required for \"type\": \"procedural\"");
    p.function = n.child("function").enumeration(kFunctions);
    if (n.has("color0")) p.color0 = color01(n.child("color0"));
    if (n.has("color1")) p.color1 = color01(n.child("color1"));
    if (n.has("frequency")) p.frequency = above0(n.child("frequency"));
    if (n.has("turbulence")) p.turbulence = atLeast0(n.child("turbulence"));
    if (n.has("octaves")) p.octaves = int(intInRange(n.child("octaves"), 1, 12));
    if (n.has("rings")) p.rings = above0(n.child("rings"));
    if (n.has("radius")) {
        const Node r = n.child("radius");
        const double v = r.number();
        if (v <= 0 || v >= 1) fail(r.path(), "must be in (0,1), got " + shown(r.json()));
        p.radius = float(v);
    }
}

void readBump(const Node& n, Bump& b) {
    n.requireObject();
    n.checkKeys({"amplitude", "frequency", "mode", "seed"});
    if (n.has("amplitude")) b.amplitude = atLeast0(n.child("amplitude"));
    if (n.has("frequency")) b.frequency = above0(n.child("frequency"));
    if (n.has("mode")) b.mode = n.child("mode").enumeration(kBumpModes);
    if (n.has("seed")) b.seed = std::uint32_t(intInRange(n.child("seed"), 0, 4294967295LL));
}

void readSegments(const Node& n, Object& o) {
    const long long lo = (o.shape == Shape::Sphere || o.shape == Shape::Cylinder) ? 3 : 1;
    if (n.json().is_string()) {
        if (n.json().get<std::string>() != "auto")
            fail(n.path(), "must be an integer or \"auto\", got " + shown(n.json()));
        o.autoSegments = true;
        return;
    }
    if (!n.json().is_number()) failType(n.path(), "an integer or \"auto\"", n.json());
    const long long v = n.integer();
    if (v < lo || v > 4096)
        fail(n.path(), "must be in [" + std::to_string(lo) + ",4096] for a " + toString(o.shape) + ", got " +
                           shown(n.json()));
    o.segments = int(v);
    o.autoSegments = false;
}

void readObject(const Node& n, Object& o) {
    n.requireObject();
    n.checkKeys({"name", "shape", "segments", "position", "rotation_deg", "scale", "material", "texture", "bump"});
    if (!n.has("shape")) fail(join(n.path(), "shape"), "required (one of cube, sphere, cylinder, plane)");
    o.shape = n.child("shape").enumeration(kShapes);
    if (n.has("name")) o.name = n.child("name").string();
    if (n.has("segments")) readSegments(n.child("segments"), o);
    if (n.has("position")) o.position = n.child("position").vec<3>();
    if (n.has("rotation_deg")) o.rotationDeg = n.child("rotation_deg").vec<3>();
    if (n.has("scale")) o.scale = nonZero<3>(n.child("scale"));
    if (n.has("material")) readMaterial(n.child("material"), o.material);
    if (n.has("texture")) readTexture(n.child("texture"), o.texture);
    if (n.has("bump")) readBump(n.child("bump"), o.bump);
}

void readScene(const Json& root, Scene& s) {
    const Node n(root, "");
    if (!root.is_object()) failType("", "an object", root);
    n.checkKeys({"camera", "light", "render", "objects"});
    if (n.has("camera")) readCamera(n.child("camera"), s.camera);
    checkCamera(s.camera, "camera");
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

// ---- overrides: PATH=VALUE with PATH like objects[2].material.kd -----------------------------

struct PathStep {
    std::string key;      // empty for an index step
    std::size_t index = 0;
};

bool parsePath(const std::string& text, std::vector<PathStep>& steps) {
    std::size_t i = 0;
    while (i < text.size()) {
        std::size_t end = i;
        while (end < text.size() && text[end] != '.' && text[end] != '[') ++end;
        if (end == i) return false;
        steps.push_back({text.substr(i, end - i), 0});
        i = end;
        while (i < text.size() && text[i] == '[') {
            const std::size_t close = text.find(']', i);
            if (close == std::string::npos || close == i + 1) return false;
            std::size_t value = 0;
            for (std::size_t k = i + 1; k < close; ++k) {
                if (text[k] < '0' || text[k] > '9' || value > 100000000) return false;
                value = value * 10 + std::size_t(text[k] - '0');
            }
            steps.push_back({"", value});
            i = close + 1;
        }
        if (i < text.size()) {
            if (text[i] != '.' || i + 1 == text.size()) return false;
            ++i;
        }
    }
    return !steps.empty();
}

// Returns "" or the reason the override cannot be applied.
std::string applyOverride(Json& root, const std::string& fullText) {
    // The argument is echoed in messages: a long one is cut, so no message grows with the input.
    const std::string text = fullText.size() > 80 ? fullText.substr(0, 77) + "..." : fullText;
    const std::size_t eq = fullText.find('=');
    std::vector<PathStep> steps;
    if (eq == std::string::npos || !parsePath(fullText.substr(0, eq), steps))
        return "--set " + text + ": expected PATH=VALUE";
    if (steps.size() > std::size_t(json::kMaxDepth))
        return "--set " + text + ": the path is deeper than " + std::to_string(json::kMaxDepth) + " levels";
    const std::string valueText = fullText.substr(eq + 1);
    const std::string depth = json::depthError(valueText, int(steps.size()));
    if (!depth.empty()) return "--set " + text + ": value: " + depth;
    Json value = Json::parse(valueText, nullptr, false);
    if (value.is_discarded()) value = valueText;

    Json* node = &root;
    std::string path;
    for (const PathStep& step : steps) {
        if (!step.key.empty()) {
            if (node->is_null()) *node = Json::object();
            if (!node->is_object())
                return "--set " + text + ": " + (path.empty() ? "the scene" : path) + " is not an object";
            path = join(path, step.key);
            node = &(*node)[step.key];
        } else {
            if (!node->is_array()) return "--set " + text + ": " + path + " is not an array";
            if (step.index >= node->size())
                return "--set " + text + ": " + index(path, step.index) + ": index past the end (" + path +
                       " has " + std::to_string(node->size()) + ")";
            path = index(path, step.index);
            node = &(*node)[step.index];
        }
    }
    *node = std::move(value);
    return "";
}

}  // namespace

Result<Scene> parseScene(const std::string& jsonText, const std::string& label, const std::string& sceneDir,
                         const std::vector<std::string>& overrides) {
    try {
        Json root;
        std::string error;
        if (!json::parse(jsonText, root, error)) return Result<Scene>::failure(label + ": " + error);
        for (const std::string& o : overrides) {
            std::string error = applyOverride(root, o);
            if (!error.empty()) return Result<Scene>::failure(error);
        }
        Scene scene;
        scene.sourceDir = sceneDir;
        readScene(root, scene);
        return scene;
    } catch (const ReadError& e) {
        return Result<Scene>::failure(label + ": " + (e.path.empty() ? "" : e.path + ": ") + e.what);
    } catch (const std::exception& e) {
        return Result<Scene>::failure(label + ": " + e.what());
    }
}

Result<Scene> loadScene(const std::string& path, const std::vector<std::string>& overrides) {
    std::string text;
    try {
        std::FILE* f = std::fopen(path.c_str(), "rb");
        if (!f) return Result<Scene>::failure(path + ": cannot open: " + std::strerror(errno));
        char buf[65536];
        std::size_t n;
        while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
        const bool bad = std::ferror(f);
        const int err = errno;
        std::fclose(f);
        if (bad) return Result<Scene>::failure(path + ": cannot read: " + std::strerror(err));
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
    j["segments"] = o.autoSegments ? Json("auto") : Json(o.segments);
    j["position"] = vec(o.position);
    j["rotation_deg"] = vec(o.rotationDeg);
    j["scale"] = vec(o.scale);
    const Material& m = o.material;
    j["material"] = {{"color", vec(m.color)},
                     {"ka", number(m.ka)},
                     {"kd", number(m.kd)},
                     {"ks", number(m.ks)},
                     {"shininess", number(m.shininess)}};
    // An untextured object with default mapping needs no "texture" at all (SPEC §5).
    const TextureDesc& t = o.texture;
    const bool plain = t.type == TextureType::None && t.projection == Projection::Uv &&
                       t.scale == glm::vec2(1, 1) && t.offset == glm::vec2(0, 0);
    if (!plain) j["texture"] = textureJson(t);
    j["bump"] = {{"amplitude", number(o.bump.amplitude)},
                 {"frequency", number(o.bump.frequency)},
                 {"mode", toString(o.bump.mode)},
                 {"seed", o.bump.seed}};
    return j;
}

}  // namespace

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
    const RenderSettings& r = scene.render;
    j["render"] = {{"width", r.width},
                   {"height", r.height},
                   {"shading", toString(r.shading)},
                   {"texcoords", toString(r.texcoords)},
                   {"span", r.span},
                   {"filter", toString(r.filter)},
                   {"textures", r.textures},
                   {"background", vec(r.background)},
                   {"threads", r.threads},
                   {"debug", toString(r.debug)}};
    j["objects"] = Json::array();
    for (const Object& o : scene.objects) j["objects"].push_back(objectJson(o));
    std::string out;
    write(j, 0, out);
    out += "\n";
    return out;
}

std::string writeFileAtomic(const std::string& path, const void* data, std::size_t size) {
    const std::string tmp = path + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return "cannot write " + tmp + ": " + std::strerror(errno);
    bool ok = std::fwrite(data, 1, size, f) == size;
    int err = ok ? 0 : errno;
    if (ok && std::fflush(f) != 0) ok = false, err = errno;
    if (std::fclose(f) != 0 && ok) ok = false, err = errno;
    if (!ok) {
        std::remove(tmp.c_str());
        return "cannot write " + tmp + ": " + std::strerror(err);
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        err = errno;
        std::remove(tmp.c_str());
        return "cannot rename " + tmp + " to " + path + ": " + std::strerror(err);
    }
    return "";
}

std::string saveScene(const std::string& path, const Scene& scene) {
    try {
        const std::string text = sceneToJson(scene);
        // The previous version survives as PATH.bak; PATH itself is only ever replaced whole.
        std::error_code ec;
        if (std::filesystem::is_regular_file(path, ec)) {
            const std::string bak = path + ".bak";
            std::filesystem::copy_file(path, bak, std::filesystem::copy_options::overwrite_existing, ec);
            if (ec) return "cannot keep a backup " + bak + ": " + ec.message();
        }
        return writeFileAtomic(path, text.data(), text.size());
    } catch (const std::exception& e) {
        return "cannot save " + path + ": " + e.what();
    }
}

}  // namespace texview
