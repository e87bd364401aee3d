// Surface detail (SPEC §8): the height field's sampling, the maps' loading and the per-pixel
// kernel of normal maps, bump and parallax occlusion mapping. Every formula here is written out
// in docs/scene-format.md ("normal_map and height_map"); keep the two together.
#include "surface_detail.h"
#include "shadow.h"

#include "lighting.h"
#include "texcoord.h"

#include <texview/fileio.h>

#include <algorithm>
#include <cmath>

namespace texview {

// ---------------------------------------------------------------------------------------------
// The height field

HeightTexture::HeightTexture(const HeightImage& image) {
    // The sizes first, then every level into one array (tables_), each the 2x2 box of the one below.
    int w = std::max(1, image.width), h = std::max(1, image.height);
    std::size_t total = 0;
    for (;;) {
        tables_.width.push_back(w);
        tables_.height.push_back(h);
        tables_.widthF.push_back(float(w));
        tables_.heightF.push_back(float(h));
        tables_.offset.push_back(std::int32_t(total));
        tables_.pow2 = tables_.pow2 && (w & (w - 1)) == 0 && (h & (h - 1)) == 0;
        total += std::size_t(w) * std::size_t(h);
        if (w == 1 && h == 1) break;
        w = std::max(1, w >> 1);
        h = std::max(1, h >> 1);
    }
    tables_.g.assign(total, 0.0f);
    const std::size_t base = std::min(image.g.size(), std::size_t(tables_.width[0]) * std::size_t(tables_.height[0]));
    std::copy(image.g.begin(), image.g.begin() + std::ptrdiff_t(base), tables_.g.begin());
    for (std::size_t l = 0; l < tables_.width.size(); ++l) {
        levels_.push_back({tables_.width[l], tables_.height[l], tables_.g.data() + tables_.offset[l]});
        if (l == 0) continue;
        const Level& prev = levels_[l - 1];
        float* next = tables_.g.data() + tables_.offset[l];
        for (int y = 0; y < tables_.height[l]; ++y)
            for (int x = 0; x < tables_.width[l]; ++x) {
                const int x0 = std::min(2 * x, prev.width - 1), x1 = std::min(2 * x + 1, prev.width - 1);
                const int y0 = std::min(2 * y, prev.height - 1), y1 = std::min(2 * y + 1, prev.height - 1);
                auto at = [&](int i, int j) { return prev.g[std::size_t(j) * std::size_t(prev.width) + std::size_t(i)]; };
                next[std::size_t(y) * std::size_t(tables_.width[l]) + std::size_t(x)] =
                    0.25f * (at(x0, y0) + at(x1, y0) + at(x0, y1) + at(x1, y1));
            }
    }
    // The rows padded for paired loads (Tables::pairs).
    std::size_t padded = 0;
    for (std::size_t l = 0; l < tables_.width.size(); ++l) {
        tables_.pairOffset.push_back(std::int32_t(padded));
        padded += std::size_t(tables_.width[l] + 1) * std::size_t(tables_.height[l]);
    }
    tables_.pairs.assign(padded, 0.0f);
    for (std::size_t l = 0; l < tables_.width.size(); ++l) {
        const std::size_t w = std::size_t(tables_.width[l]);
        for (std::size_t y = 0; y < std::size_t(tables_.height[l]); ++y) {
            const float* row = levels_[l].g + y * w;
            float* to = tables_.pairs.data() + std::size_t(tables_.pairOffset[l]) + y * (w + 1);
            std::copy(row, row + w, to);
            to[w] = row[0];
        }
    }
}

float HeightTexture::lod(glm::vec2 duvdx, glm::vec2 duvdy) const {
    const float w = float(levels_[0].width), h = float(levels_[0].height);
    const float ax = duvdx.x * w, ay = duvdx.y * h, bx = duvdy.x * w, by = duvdy.y * h;
    const float f2 = std::max(ax * ax + ay * ay, bx * bx + by * by);
    if (!(f2 > 1.0f)) return 0.0f;  // magnified, and NaN
    return std::min(0.5f * std::log2(f2), float(levels() - 1));
}

float HeightTexture::sampleLevel(int level, glm::vec2 uv) const {
    const Level& l = levels_[std::size_t(std::clamp(level, 0, levels() - 1))];
    const float fx = detail::sanitizeTexelCoord(uv.x * float(l.width) - 0.5f);
    const float fy = detail::sanitizeTexelCoord(uv.y * float(l.height) - 0.5f);
    const float flx = std::floor(fx), fly = std::floor(fy);
    const int ix = int(flx), iy = int(fly);
    const float tx = fx - flx, ty = fy - fly;
    const int x0 = detail::wrapIndex(ix, l.width), x1 = detail::wrapIndex(ix + 1, l.width);
    const int y0 = detail::wrapIndex(iy, l.height), y1 = detail::wrapIndex(iy + 1, l.height);
    const float* r0 = l.g + std::size_t(y0) * std::size_t(l.width);
    const float* r1 = l.g + std::size_t(y1) * std::size_t(l.width);
    const float top = r0[x0] + (r0[x1] - r0[x0]) * tx;
    const float bottom = r1[x0] + (r1[x1] - r1[x0]) * tx;
    return top + (bottom - top) * ty;
}

float HeightTexture::sample(float lod, glm::vec2 uv) const {
    const int l0 = int(lod);
    const float t = lod - float(l0);
    const float g0 = sampleLevel(l0, uv);
    return t > 0 ? g0 + (sampleLevel(l0 + 1, uv) - g0) * t : g0;
}

glm::vec2 HeightTexture::gradientLevel(int level, glm::vec2 uv) const {
    const Level& l = levels_[std::size_t(std::clamp(level, 0, levels() - 1))];
    const float du = 1.0f / float(l.width), dv = 1.0f / float(l.height);
    return {(sampleLevel(level, {uv.x + du, uv.y}) - sampleLevel(level, {uv.x - du, uv.y})) / (2.0f * du),
            (sampleLevel(level, {uv.x, uv.y + dv}) - sampleLevel(level, {uv.x, uv.y - dv})) / (2.0f * dv)};
}

glm::vec2 HeightTexture::gradient(float lod, glm::vec2 uv) const {
    const int l0 = int(lod);
    const float t = lod - float(l0);
    const glm::vec2 g0 = gradientLevel(l0, uv);
    return t > 0 ? g0 + (gradientLevel(l0 + 1, uv) - g0) * t : g0;
}

// ---------------------------------------------------------------------------------------------
// Loading

namespace {
std::string fieldName(std::size_t object, const char* field) {
    return "objects[" + std::to_string(object) + "]." + field;
}
}  // namespace

const std::string& DetailLibrary::resolveOrReport(const std::string& name, const std::string& sceneDir,
                                                  std::size_t object, const char* field) {
    // Reused key buffer: a frame that finds its maps allocates nothing.
    key_.assign(sceneDir);
    key_.push_back('\0');
    key_.append(name);
    auto it = resolved_.find(key_);
    if (it == resolved_.end()) {
        it = resolved_.emplace(key_, TextureLibrary::resolve(name, sceneDir)).first;
        if (it->second.empty())
            messages_.push_back(fieldName(object, field) + ": " + oneLine(name) + ": no such file in " +
                                (sceneDir.empty() ? std::string(".") : oneLine(sceneDir)) + "/ or " +
                                TextureLibrary::libraryDir());
    }
    return it->second;
}

const Texture* DetailLibrary::normalMap(const std::string& name, const std::string& sceneDir, std::size_t object) {
    const std::string& path = resolveOrReport(name, sceneDir, object, "normal_map.image");
    if (path.empty()) return nullptr;
    if (auto it = normals_.find(path); it != normals_.end()) return it->second.get();
    if (failed_.count(path)) return nullptr;
    Result<Image> image = loadImage(path);
    std::string error;
    if (!image) error = image.error();
    else if (image->channels < 3)
        error = oneLine(path) + ": has " + std::to_string(image->channels) + " channel" + (image->channels == 1 ? "" : "s") +
                "; a normal map needs RGB (x, y, z)";
    if (!error.empty()) {
        failed_.insert(path);
        messages_.push_back(fieldName(object, "normal_map.image") + ": " + error);
        return nullptr;
    }
    return normals_.emplace(path, std::make_unique<Texture>(*image)).first->second.get();
}

const HeightTexture* DetailLibrary::heightMap(const std::string& name, const std::string& sceneDir, std::size_t object) {
    const std::string& path = resolveOrReport(name, sceneDir, object, "height_map.image");
    if (path.empty()) return nullptr;
    if (auto it = heights_.find(path); it != heights_.end()) return it->second.get();
    if (failed_.count(path)) return nullptr;
    Result<HeightImage> image = loadHeightImage(path);
    if (!image) {
        failed_.insert(path);
        messages_.push_back(fieldName(object, "height_map.image") + ": " + image.error());
        return nullptr;
    }
    return heights_.emplace(path, std::make_unique<HeightTexture>(*image)).first->second.get();
}

void DetailLibrary::clear() {
    normals_.clear();
    heights_.clear();
    resolved_.clear();
    failed_.clear();
    messages_.clear();
}

std::vector<std::string> DetailLibrary::takeMessages() {
    std::vector<std::string> out = std::move(messages_);
    messages_.clear();
    return out;
}

bool prepareDetail(const Object& o, std::size_t objectIndex, const std::string& normalDir,
                   const std::string& heightDir, bool backSide, const glm::mat3& worldFromObject,
                   DetailLibrary& library, DetailState& out) {
    out = DetailState{};
    // Loaded even when they draw as nothing, so a broken file is always reported.
    if (!o.normalMap.image.empty()) {
        const Texture* map = library.normalMap(o.normalMap.image, normalDir, objectIndex);
        if (o.normalMap.strength > 0) out.normalMap = map;
        out.strength = o.normalMap.strength;
        out.yDown = o.normalMap.yDown;
    }
    if (!o.heightMap.image.empty()) {
        const HeightTexture* map = library.heightMap(o.heightMap.image, heightDir, objectIndex);
        if (o.heightMap.scale > 0 && o.heightMap.mode != HeightMode::Displace) out.height = map;
        out.heightScale = o.heightMap.scale;
        out.parallax = o.heightMap.mode == HeightMode::Parallax;
    }
    if (!out.normalMap && !out.height) return false;
    out.worldFromObject = worldFromObject;
    const glm::vec2 s = o.texture.scale;
    out.tangentSign = s.x < 0 ? -1.0f : 1.0f;
    out.sigmaSign = ((s.x < 0) != (s.y < 0) ? -1.0f : 1.0f) * (backSide ? -1.0f : 1.0f);
    return true;
}

// ---------------------------------------------------------------------------------------------
// The kernel

namespace {

template <class T>
inline T blend3(const T& a, const T& b, const T& c, float w1, float w2) {
    return a + (b - a) * w1 + (c - a) * w2;
}

template <class T>
using Gradient = PerspectiveGradient<T>;  // shade.h

// What the triangle's pixels share: its vertices, the maps' coordinates and their world scales.
struct DetailTriangle {
    const Varyings* v[3];
    glm::vec2 uv[3];        // the maps' coordinates: the shape's uv after texture scale and offset
    Gradient<glm::vec2> uvGrad;
    float a = 1, b = 1;     // |dP/du|, |dP/dv| in world units
    float h = 0;            // the world height of g = 1
    bool mapped = false;    // a uv area to read the maps through

    DetailTriangle(const ShadeInputs& in, const Triangle& t, const DrawState& st, const DetailState& d) {
        for (int i = 0; i < 3; ++i) {
            v[i] = &in.varyings[t.v[i]];
            uv[i] = v[i]->uv * st.texScale + st.texOffset;
        }
        uvGrad = Gradient<glm::vec2>(t, t.invW[0], t.invW[1], t.invW[2], uv[0], uv[1], uv[2]);
        const glm::vec2 t1 = uv[1] - uv[0], t2 = uv[2] - uv[0];
        const float area = t1.x * t2.y - t2.x * t1.y;
        mapped = std::fabs(area) >= 1e-12f;
        if (!mapped) return;
        const glm::vec3 e1 = v[1]->world - v[0]->world, e2 = v[2]->world - v[0]->world;
        const float r = 1.0f / area;
        a = glm::length((e1 * t2.y - e2 * t1.y) * r);
        b = glm::length((e2 * t1.x - e1 * t2.x) * r);
        const glm::vec3 faceObject = glm::cross(v[1]->object - v[0]->object, v[2]->object - v[0]->object);
        const float len = glm::length(faceObject);
        h = len > 0 ? d.heightScale * glm::length(d.worldFromObject * (faceObject / len)) : 0.0f;
        mapped = a > 0 && b > 0 && std::isfinite(a) && std::isfinite(b);
    }
};

// The tangent frame at a pixel (docs/scene-format.md, "Tangent frame").
struct Frame {
    glm::vec3 t, b, n;
    float sigma;
};

inline Frame frameAt(glm::vec3 n, glm::vec3 encodedTangent) {
    const float sigma = tangentSigma(encodedTangent);
    glm::vec3 t = encodedTangent - n * glm::dot(n, encodedTangent);
    const float tt = glm::dot(t, t);
    t = tt > 0 ? t * glm::inversesqrt(tt) : glm::normalize(glm::cross(n, std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
    return {t, sigma * glm::cross(n, t), n, sigma};
}

// The frame re-orthogonalised about a new normal.
inline Frame reframe(const Frame& f, glm::vec3 n) {
    glm::vec3 t = f.t - n * glm::dot(n, f.t);
    const float tt = glm::dot(t, t);
    t = tt > 0 ? t * glm::inversesqrt(tt) : f.t;
    return {t, f.sigma * glm::cross(n, t), n, f.sigma};
}

// Parallax occlusion mapping: the coordinates where the view ray meets the height field.
glm::vec2 parallaxUv(const HeightTexture& height, const DetailTriangle& tri, const Frame& f, glm::vec3 toEye,
                     glm::vec2 uv, float lod) {
    const glm::vec3 vt(glm::dot(toEye, f.t), glm::dot(toEye, f.b), glm::dot(toEye, f.n));
    const float vz = std::max(vt.z, 0.05f);
    const glm::vec2 delta(vt.x / vz * tri.h / tri.a, vt.y / vz * tri.h / tri.b);
    const int level = int(lod);
    const glm::vec2 texels = delta * glm::vec2(float(height.width(level)), float(height.height(level)));
    const float span = std::sqrt(glm::dot(texels, texels));
    const int n = std::clamp(span < 64.0f ? int(std::ceil(span)) : 64, 2, 64);  // NaN takes 64, never UB
    // The march reads the step's own level alone (the finer of the two the footprint blends: a
    // step is one of its texels), half the texels of g_lod.
    float prevD = 1.0f - height.sampleLevel(level, uv + delta);  // i = 0: the volume's top
    glm::vec2 prevUv = uv + delta;
    if (prevD <= 0) return prevUv;
    for (int i = 1; i <= n; ++i) {
        const float s = 1.0f - float(i) / float(n);
        const glm::vec2 at = uv + delta * s;
        const float d = s - height.sampleLevel(level, at);
        if (d <= 0) {
            const float w = prevD / (prevD - d);
            return prevUv + (at - prevUv) * w;
        }
        prevD = d;
        prevUv = at;
    }
    return uv;
}

// The normal of P + h g N (the `bump` formula) at uv.
inline glm::vec3 heightNormal(const HeightTexture& height, const DetailTriangle& tri, const Frame& f, glm::vec2 uv,
                              float lod) {
    const glm::vec2 g = height.gradient(lod, uv);
    const glm::vec3 n = f.n - f.t * (tri.h * g.x / tri.a) - f.b * (tri.h * g.y / tri.b);
    const float nn = glm::dot(n, n);
    return nn > 0 && std::isfinite(nn) ? n * glm::inversesqrt(nn) : f.n;
}

inline glm::vec3 mappedNormal(const DetailState& d, const ShadeInputs& in, const Frame& f, glm::vec2 uv, glm::vec2 dx,
                              glm::vec2 dy) {
    const glm::vec3 c = d.normalMap->sample(in.filter, uv, dx, dy, in.maxAnisotropy);
    glm::vec3 n = c * 2.0f - 1.0f;
    if (d.yDown) n.y = -n.y;
    n.x *= d.strength;
    n.y *= d.strength;
    const float nn = glm::dot(n, n);
    n = nn > 0 ? n * glm::inversesqrt(nn) : glm::vec3(0, 0, 1);
    const glm::vec3 m = n.x * f.t + n.y * f.b + n.z * f.n;
    const float mm = glm::dot(m, m);
    return mm > 0 ? m * glm::inversesqrt(mm) : f.n;
}

// Normals: render.debug "normals", the mapped normal as colour (n * 0.5 + 0.5), as normalsRun.
template <TexKind K, bool Normals = false>
void detailRun(const ShadeInputs& in, const Triangle& t, int y, int xBegin, int xEnd, std::uint32_t* out,
               glm::vec2* uvOut) {
    const DrawState& st = in.states[t.state];
    const DetailState& d = *st.detail;
    const Material& mat = st.material;
    const DetailTriangle tri(in, t, st, d);
    const TriangleTexcoords* tc = K == TexKind::TriangleUv ? &in.texcoords[&t - in.triangles] : nullptr;
    Gradient<glm::vec2> texGrad;
    if constexpr (K == TexKind::TriangleUv) texGrad.ax = tc->uvOverWdx, texGrad.ay = tc->uvOverWdy;
    Gradient<glm::vec3> pGrad;
    const bool solidFootprint = st.proceduralFilter && (K == TexKind::Procedural || st.bumpPerPixel);
    if (K == TexKind::ProjectPerPixel || solidFootprint)
        pGrad = Gradient<glm::vec3>(t, t.invW[0], t.invW[1], t.invW[2], tri.v[0]->object, tri.v[1]->object, tri.v[2]->object);
    const bool angular = isAngular(st.projection);
    const float iw0 = t.invW[0], diw1 = t.invW[1] - iw0, diw2 = t.invW[2] - iw0;
    const float py = float(y) + 0.5f - t.y0;

    for (int x = xBegin; x < xEnd; ++x) {
        const float px = float(x) + 0.5f - t.x0;
        const float l1 = t.l1x * px + t.l1y * py, l2 = t.l2x * px + t.l2y * py;
        const float w = 1.0f / (iw0 + l1 * diw1 + l2 * diw2);
        const float b1 = l1 * (iw0 + diw1) * w, b2 = l2 * (iw0 + diw2) * w;

        const glm::vec3 world = blend3(tri.v[0]->world, tri.v[1]->world, tri.v[2]->world, b1, b2);
        const glm::vec3 ng = glm::normalize(blend3(tri.v[0]->normal, tri.v[1]->normal, tri.v[2]->normal, b1, b2));
        glm::vec3 n = ng;  // ng stays the interpolated normal, for the shadow lookup
        if (st.bumpAmplitude > 0 && st.bumpPerPixel) {
            const glm::vec3 po = blend3(tri.v[0]->object, tri.v[1]->object, tri.v[2]->object, b1, b2);
            const glm::vec3 g = solidFootprint
                                    ? bumpGradient(po, st.bumpFrequency, ObjectFootprint{pGrad.dx(t, po, w), pGrad.dy(t, po, w)})
                                    : bumpGradient(po, st.bumpFrequency);
            n = perturbNormal(n, st.normalFromObject * g, st.bumpAmplitude);
        }

        // The maps' coordinates, their footprint, and where parallax moves them.
        const glm::vec2 uv = blend3(tri.uv[0], tri.uv[1], tri.uv[2], b1, b2);
        const glm::vec2 dx = tri.uvGrad.dx(t, uv, w), dy = tri.uvGrad.dy(t, uv, w);
        glm::vec2 shift{0};
        if (tri.mapped) {
            Frame f = frameAt(n, blend3(tri.v[0]->specular, tri.v[1]->specular, tri.v[2]->specular, b1, b2));
            glm::vec2 at = uv;
            if (d.height) {
                const float lod = d.height->lod(dx, dy);
                if (d.parallax) {
                    at = parallaxUv(*d.height, tri, f, unitOr(in.light.eye - world, f.n), uv, lod);
                    shift = at - uv;
                }
                f = reframe(f, heightNormal(*d.height, tri, f, at, lod));
            }
            n = d.normalMap ? mappedNormal(d, in, f, at, dx, dy) : f.n;
        }
        if constexpr (Normals) {
            out[x - xBegin] = packColor(n * 0.5f + 0.5f);
            continue;
        }

        glm::vec3 albedo = mat.color;
        if constexpr (K == TexKind::TriangleUv) {
            const glm::vec2 tuv = blend3(tc->uv[0], tc->uv[1], tc->uv[2], b1, b2);
            const glm::vec2 su = st.projection == Projection::Uv ? tuv + shift : tuv;
            albedo *= st.texture->sample(in.filter, su, texGrad.dx(t, tuv, w), texGrad.dy(t, tuv, w), in.maxAnisotropy);
            if (uvOut) uvOut[x - xBegin] = su;
        } else if constexpr (K == TexKind::ProjectPerPixel || K == TexKind::Procedural) {
            const glm::vec3 p = blend3(tri.v[0]->object, tri.v[1]->object, tri.v[2]->object, b1, b2);
            if constexpr (K == TexKind::Procedural) {
                albedo *= solidFootprint ? evalProcedural(st.procedural, p, ObjectFootprint{pGrad.dx(t, p, w), pGrad.dy(t, p, w)})
                                         : evalProcedural(st.procedural, p);
            } else {
                const glm::vec2 raw = projectTexcoord(st.projection, p, glm::vec2(0));
                const glm::vec2 tuv = raw * st.texScale + st.texOffset;
                auto delta = [&](glm::vec3 dp) {
                    glm::vec2 e = projectTexcoord(st.projection, p + dp, glm::vec2(0)) - raw;
                    if (angular) e.x = wrapDelta(e.x);
                    return e * st.texScale;
                };
                albedo *= st.texture->sample(in.filter, tuv, delta(pGrad.dx(t, p, w)), delta(pGrad.dy(t, p, w)),
                                             in.maxAnisotropy);
                if (uvOut) uvOut[x - xBegin] = tuv;
            }
        }

        LightTerms lt = blinnPhong(in.light, mat, world, n);
        if (in.shadow && st.shadowed) {  // SPEC §9, as shade.cpp's applyShadow: at the interpolated normal, before the maps
            const float vis = in.shadow->visibility(world, ng);
            const glm::vec3 ambient = mat.ka * in.light.ambient;
            lt.diffuse = ambient + vis * (lt.diffuse - ambient);
            lt.specular *= vis;
        }
        if (st.vertexColors) lt.diffuse *= blend3(tri.v[0]->diffuse, tri.v[1]->diffuse, tri.v[2]->diffuse, b1, b2);
        out[x - xBegin] = packColor(albedo * lt.diffuse + lt.specular);
    }
}

}  // namespace

bool detailVectorDraw(const DrawState& st, bool textured) {
    const DetailState& d = *st.detail;
    return (!d.normalMap || d.normalMap->mipTables().pow2) &&
           (!d.height || d.height->tables().pow2) && (!textured || st.texture->mipTables().pow2);
}

DetailScales detailScales(const ShadeInputs& in, const Triangle& t, const DrawState& st) {
    const DetailTriangle tri(in, t, st, *st.detail);
    return {tri.a, tri.b, tri.h, tri.mapped};
}

ShadeKernel detailNormalsKernel() { return {&detailRun<TexKind::None, true>, nullptr, nullptr}; }

ShadeKernel detailShadeKernel(TexKind kind) {
    switch (kind) {
    case TexKind::TriangleUv: return {&detailRun<TexKind::TriangleUv>, nullptr, nullptr};
    case TexKind::ProjectPerPixel: return {&detailRun<TexKind::ProjectPerPixel>, nullptr, nullptr};
    case TexKind::Procedural: return {&detailRun<TexKind::Procedural>, nullptr, nullptr};
    case TexKind::None: break;
    }
    return {&detailRun<TexKind::None>, nullptr, nullptr};
}

}  // namespace texview
