#include "glbench.h"
#include "stats.h"

#include <texview/camera.h>
#include <texview/displaced.h>
#include <texview/model_import.h>
#include <texview/mesh.h>
#include <texview/model.h>
#include <texview/renderer.h>
#include <texview/shadow_pyramid.h>
#include <texview/shadow_fit.h>
#include <texview/shadow_reach.h>
#include <texview/texture.h>

#include <GLFW/glfw3.h>

#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <map>
#include <numeric>
#include <optional>
#include <set>
#include <tuple>

#include <malloc.h>


namespace texview::app {
namespace {

using Clock = std::chrono::steady_clock;

// ---- shaders ---------------------------------------------------------------------------------
// One source per stage, specialised by #defines (SHADING_*, TEX_*), as the engine specialises its
// shade kernels. SPEC §3 is written once, in kLighting, and shared by every stage that lights.

const char* kCommon = R"(
uniform vec3 lightPosition;
uniform vec3 lightRadiance;   // colour * intensity
uniform vec3 ambient;
uniform vec3 eye;
uniform vec3 materialColor;
uniform vec4 material;        // ka, kd, ks, shininess
uniform vec4 texTransform;    // scale, offset

// Each variant passes on only what its fragments read: llvmpipe sets up and interpolates every
// varying of every triangle. The texture's coordinates: the mesh's uv (scaled, offset; linear, so
// exact before interpolation) or the object-space point a projection maps per pixel.
#if defined(TEX_UV)
#define TEX_VARYING vec2 uv;
#define COPY_TEX(to, from) to.uv = from.uv;
#elif defined(TEX_PLANAR) || defined(TEX_CYLINDRICAL) || defined(TEX_SPHERICAL) || defined(TEX_BOX)
#define TEX_VARYING vec3 object;
#define COPY_TEX(to, from) to.object = from.object;
#else
#define TEX_VARYING
#define COPY_TEX(to, from)
#endif
// A normal or height map (SPEC §8) reads the shape's uv after the texture's scale and offset (the
// albedo's own uv when it is uv-mapped) and the tangent frame; it lights per pixel whatever the
// shading, so PER_PIXEL stands for Phong then.
#if defined(HEIGHT_BUMP) || defined(PARALLAX)
#define HEIGHT_MAP
#endif
#if defined(NORMAL_MAP) || defined(HEIGHT_MAP)
#define PER_PIXEL
#if defined(TEX_UV)
#define DETAIL_VARYING vec4 tangent;
#define DETAIL_UV vary.uv
#else
#define DETAIL_VARYING vec2 detailUv; vec4 tangent;
#define DETAIL_UV vary.detailUv
#endif
#elif defined(SHADING_PHONG)
#define PER_PIXEL
#define DETAIL_VARYING
#endif
// A shadow lookup (SPEC §9) needs the surface point and the interpolated normal at the pixel.
#if defined(SHADOWS) && !defined(PER_PIXEL)
#define SHADOW_VARYING vec3 world; vec3 normal;
#define SHADOW_VARYING_FLAT vec3 world; vec3 normal;
#else
#define SHADOW_VARYING
#define SHADOW_VARYING_FLAT
#endif
// Phong lights per fragment; Gouraud per vertex and flat per triangle (the geometry stage) pass
// the lit terms, the material's colour already in the diffuse one (without the ambient term when
// a shadow is to scale the light's terms per pixel).
#if defined(PER_PIXEL)
#define FRAGMENT_IN { TEX_VARYING DETAIL_VARYING vec3 world; vec3 normal; }
#elif defined(SHADING_FLAT)
#define FRAGMENT_IN { TEX_VARYING SHADOW_VARYING_FLAT flat vec3 diffuse; flat vec3 specular; }
#else
#define FRAGMENT_IN { TEX_VARYING SHADOW_VARYING vec3 diffuse; vec3 specular; }
#endif
// Flat: what the geometry stage reads (with shadows the vertex normal too: the engine looks the
// map up with the interpolated vertex normal under every shading).
#if defined(SHADOWS)
#define VERTEX_OUT { TEX_VARYING vec3 world; vec3 normal; }
#else
#define VERTEX_OUT { TEX_VARYING vec3 world; }
#endif

// SPEC §3 Blinn-Phong's light terms (not the ambient one); N unit, P and N in world space.
// pow(0, 0) is 1, as in C++.
void lightTerms(vec3 p, vec3 n, out vec3 diffuse, out vec3 specular) {
    vec3 l = normalize(lightPosition - p);
    vec3 v = normalize(eye - p);
    float nl = dot(n, l);
    diffuse = material.y * max(nl, 0.0) * lightRadiance;
    specular = vec3(0.0);
    if (nl > 0.0) {
        vec3 h = normalize(l + v);
        float nh = max(dot(n, h), 0.0);
        specular = material.z * (material.w > 0.0 ? pow(nh, material.w) : 1.0) * lightRadiance;
    }
}
// SPEC §3 whole: the diffuse term with the ambient one and the material's colour.
void blinnPhong(vec3 p, vec3 n, out vec3 diffuse, out vec3 specular) {
    lightTerms(p, n, diffuse, specular);
    diffuse = (material.x * ambient + diffuse) * materialColor;
}
)";

const char* kVertex = R"(
layout(location = 0) in vec3 objectPosition;
layout(location = 1) in vec3 objectNormal;
layout(location = 2) in vec2 objectUv;
layout(location = 3) in vec4 objectTangent;   // xyz along dP/du, w the sign of B (SPEC §8)
uniform mat4 clipFromObject;
uniform mat4 worldFromObject;
uniform mat3 normalFromObject;
uniform float normalSign;     // -1: a two-sided plane seen from behind is lit with -N
#ifdef SHADING_FLAT
#ifndef PER_PIXEL
#define VERTEX_TO_GEOMETRY
#endif
#endif
#ifdef VERTEX_TO_GEOMETRY
out VertexOut VERTEX_OUT vary;
#else
out FragmentIn FRAGMENT_IN vary;
#endif
void main() {
    gl_Position = clipFromObject * vec4(objectPosition, 1.0);
    vec3 world = (worldFromObject * vec4(objectPosition, 1.0)).xyz;
#if defined(TEX_UV)
    vary.uv = objectUv * texTransform.xy + texTransform.zw;
#elif defined(TEX_PLANAR) || defined(TEX_CYLINDRICAL) || defined(TEX_SPHERICAL) || defined(TEX_BOX)
    vary.object = objectPosition;
#endif
#if defined(VERTEX_TO_GEOMETRY)
    vary.world = world;
#if defined(SHADOWS)
    vary.normal = normalize(normalFromObject * objectNormal) * normalSign;
#endif
#elif defined(PER_PIXEL)
    vary.world = world;
    vary.normal = normalize(normalFromObject * objectNormal) * normalSign;
#if defined(NORMAL_MAP) || defined(HEIGHT_MAP)
#if !defined(TEX_UV)
    vary.detailUv = objectUv * texTransform.xy + texTransform.zw;
#endif
    vary.tangent = vec4(mat3(worldFromObject) * objectTangent.xyz, objectTangent.w);
#endif
#else
    vec3 n = normalize(normalFromObject * objectNormal) * normalSign;
#if defined(SHADOWS)
    lightTerms(world, n, vary.diffuse, vary.specular);
    vary.diffuse *= materialColor;
    vary.world = world;
    vary.normal = n;
#else
    blinnPhong(world, n, vary.diffuse, vary.specular);
#endif
#endif
}
)";

// Flat: once per triangle at its centroid with the face normal (the engine's cross product of
// the world-space edges, flipped by a mirroring transform and for a plane's back).
const char* kGeometry = R"(
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;
uniform float faceSign;
in VertexOut VERTEX_OUT inVary[];
out FragmentIn FRAGMENT_IN vary;
void main() {
    vec3 w0 = inVary[0].world, w1 = inVary[1].world, w2 = inVary[2].world;
    vec3 n = normalize(cross(w1 - w0, w2 - w0)) * faceSign;
    vec3 diffuse, specular;
#if defined(SHADOWS)
    lightTerms((w0 + w1 + w2) / 3.0, n, diffuse, specular);
    diffuse *= materialColor;
#else
    blinnPhong((w0 + w1 + w2) / 3.0, n, diffuse, specular);
#endif
    for (int i = 0; i < 3; ++i) {
        gl_Position = gl_in[i].gl_Position;
        COPY_TEX(vary, inVary[i])
        vary.diffuse = diffuse;
        vary.specular = specular;
#if defined(SHADOWS)
        vary.world = inVary[i].world;
        vary.normal = inVary[i].normal;
#endif
        EmitVertex();
    }
    EndPrimitive();
}
)";

// SPEC §9 through the cube shadow map of CONTRACT §2 and docs/scene-format.md "Shadows": a cube
// map of major-axis distances from the light (GL's own face selection and (s, t), nearest
// texel), the normal offset and the constant and slope-scaled biases in texels of the receiver's
// footprint, and the filter: KERNEL x KERNEL percentage-closer taps, or 16 rotated Poisson taps
// (SHADOW_POISSON), or for a light of radius > 0 the PCSS blocker search and penumbra-sized
// kernel (SHADOW_PCSS). A tap steps across the lookup face's (s, t), reaching the neighbour face
// past its edge, and compares with the lookup point's distance along its own face's axis.
const char* kShadow = R"(
#if defined(SHADOWS)
uniform samplerCube shadowMap;
uniform vec4 shadowParams;    // resolution R, bias, slope bias, normal offset (texels)
uniform float lightRadius;
// The lookup point's face: its axis, the world axes of its s and t (GL's cube-map table), its
// index; ties go to the lower axis.
void faceOf(vec3 d, out vec3 axis, out vec3 es, out vec3 et, out int face) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        float g = d.x > 0.0 ? 1.0 : -1.0;
        axis = vec3(g, 0.0, 0.0); es = vec3(0.0, 0.0, -g); et = vec3(0.0, -1.0, 0.0); face = d.x > 0.0 ? 0 : 1;
    } else if (a.y >= a.z) {
        float g = d.y > 0.0 ? 1.0 : -1.0;
        axis = vec3(0.0, g, 0.0); es = vec3(1.0, 0.0, 0.0); et = vec3(0.0, 0.0, g); face = d.y > 0.0 ? 2 : 3;
    } else {
        float g = d.z > 0.0 ? 1.0 : -1.0;
        axis = vec3(0.0, 0.0, g); es = vec3(g, 0.0, 0.0); et = vec3(0.0, -1.0, 0.0); face = d.z > 0.0 ? 4 : 5;
    }
}
float majorAxis(vec3 d) { vec3 a = abs(d); return max(a.x, max(a.y, a.z)); }
// The distance of d along the axis of the face that direction `dir` lands on.
float alongFaceOf(vec3 d, vec3 dir) {
    vec3 a = abs(dir);
    return a.x >= a.y && a.x >= a.z ? d.x * sign(dir.x) : a.y >= a.z ? d.y * sign(dir.y) : d.z * sign(dir.z);
}
vec3 tapD, tapS, tapT;   // the lookup point from the light, and one texel along s and t
float tapBias;           // bias + slope bias * tan(theta), texels
// 1 where the tap at texel offset o is lit, 0 where it is shadowed; `stored` what it read.
float tapLit(vec2 o, out float stored) {
    vec3 dir = tapD + o.x * tapS + o.y * tapT;
    stored = texture(shadowMap, dir).r;
    float z = alongFaceOf(tapD, dir);
    return stored < z - (2.0 * z / shadowParams.x) * tapBias ? 0.0 : 1.0;
}
#if defined(SHADOW_POISSON)
const vec2 kPoisson[16] = vec2[16](
    vec2(-0.4837, -0.6527), vec2(0.7041, 0.6416), vec2(-0.6455, 0.6842), vec2(0.6423, -0.7228),
    vec2(0.0476, 0.0224), vec2(-0.8964, -0.0302), vec2(0.8581, -0.0762), vec2(0.0371, 0.8788),
    vec2(0.0995, -0.6562), vec2(-0.4281, 0.2299), vec2(0.2535, 0.4319), vec2(0.4132, -0.2463),
    vec2(-0.2674, -0.3154), vec2(-0.1668, -0.9463), vec2(-0.1398, 0.5079), vec2(0.6360, 0.2455));
#define TAPS 16
#define TAP(n) (rotation * kPoisson[n])
#define SEARCH_STEP(width) (width)
#define FILTER_STEP(width) (width)
#elif defined(SHADOW_PCSS)
// PCSS's taps: the 7 x 7 grid's points within the disc i^2 + j^2 <= 10; the search steps them by
// its half-width / 3, the filter by hp sqrt(pi / 37).
const vec2 kPcssTaps[37] = vec2[37](
    vec2(-1, -3), vec2(0, -3), vec2(1, -3), vec2(-2, -2), vec2(-1, -2), vec2(0, -2), vec2(1, -2),
    vec2(2, -2), vec2(-3, -1), vec2(-2, -1), vec2(-1, -1), vec2(0, -1), vec2(1, -1), vec2(2, -1),
    vec2(3, -1), vec2(-3, 0), vec2(-2, 0), vec2(-1, 0), vec2(0, 0), vec2(1, 0), vec2(2, 0), vec2(3, 0),
    vec2(-3, 1), vec2(-2, 1), vec2(-1, 1), vec2(0, 1), vec2(1, 1), vec2(2, 1), vec2(3, 1), vec2(-2, 2),
    vec2(-1, 2), vec2(0, 2), vec2(1, 2), vec2(2, 2), vec2(-1, 3), vec2(0, 3), vec2(1, 3));
#define TAPS 37
#define TAP(n) kPcssTaps[n]
#define SEARCH_STEP(width) ((width) / 3.0)
#define FILTER_STEP(width) ((width) * 0.2913896)
#else
#define TAPS (KERNEL * KERNEL)
#define TAP(n) vec2(float((n) % KERNEL - (KERNEL - 1) / 2), float((n) / KERNEL - (KERNEL - 1) / 2))
#define FILTER_STEP(width) 1.0
#endif
#if defined(SHADOW_PCSS)
// The map's min/max pyramid (texview/shadow_pyramid.h), its flat layout in a buffer texture:
// level l, face f, texel (i, j) at pyramidOffset[l] + (f side + j) side + i, (least, greatest).
uniform samplerBuffer shadowPyramid;
uniform int pyramidOffset[16];
uniform int pyramidSide[16];
uniform int pyramidLevels;
uniform float pyramidLeast;   // the map's nearest caster
int texelOf(float c, float ma) { return int(clamp(floor((c / ma + 1.0) * 0.5 * shadowParams.x), 0.0, shadowParams.x - 1.0)); }
#endif
// The share of the light P sees, N its interpolated unit normal (before any normal map).
float shadowVisibility(vec3 p, vec3 n) {
    float res = shadowParams.x;
    vec3 l = normalize(lightPosition - p);
    tapD = p + n * (shadowParams.w * 2.0 * majorAxis(p - lightPosition) / res) - lightPosition;
    vec3 axis, es, et;
    int face;
    faceOf(tapD, axis, es, et, face);
    float ma = dot(tapD, axis);
    tapS = es * (2.0 * ma / res);
    tapT = et * (2.0 * ma / res);
    float c = max(dot(n, l), 1e-4);
    tapBias = shadowParams.y + shadowParams.z * min(sqrt(max(1.0 - c * c, 0.0)) / c, 10.0);
#if defined(SHADOW_POISSON)
    // The rotation is fixed on the surface: a hash of the lookup point's own texel and face.
    uint i = uint(clamp(floor((dot(tapD, es) / ma + 1.0) * 0.5 * res), 0.0, res - 1.0));
    uint j = uint(clamp(floor((dot(tapD, et) / ma + 1.0) * 0.5 * res), 0.0, res - 1.0));
    uint h = (i * 73856093u) ^ (j * 19349663u) ^ (uint(face) * 83492791u);
    float angle = 6.283185307179586 * float(h % 1024u) / 1024.0;
    mat2 rotation = mat2(cos(angle), sin(angle), -sin(angle), cos(angle));
#endif
    float stored, lit = 0.0;
#if defined(SHADOW_PCSS)
    // PCSS (docs/scene-format.md "PCSS"): reach(z) = k (ma - z) / z texels.
    float k = 0.5 * res * lightRadius / ma;
    float search = 1.5 * res * lightRadius / ma;
    if (pyramidLevels > 0 && pyramidLeast > 0.0) search = min(search, k * (ma - pyramidLeast) / pyramidLeast);
    search = clamp(search, 1.0, res / 8.0);
    float sc = dot(tapD, es), tc = dot(tapD, et), step = 2.0 * ma / res;
    float reference = ma - step * tapBias;
    float e = search * step;
    if (pyramidLevels > 0 && abs(sc - e) < ma && abs(sc + e) < ma && abs(tc - e) < ma && abs(tc + e) < ma) {
        // The pyramid over what the search reaches: lit, umbra, or the search shrunk, twice.
        for (int pass = 0; pass < 2; ++pass) {
            e = search * step;
            int i0 = texelOf(sc - e, ma), i1 = texelOf(sc + e, ma), j0 = texelOf(tc - e, ma), j1 = texelOf(tc + e, ma);
            int span = max(i1 - i0, j1 - j0), l = 1;
            while (l < pyramidLevels && (1 << l) <= span) ++l;
            int side = pyramidSide[l], base = pyramidOffset[l] + face * side * side;
            vec2 a = texelFetch(shadowPyramid, base + (j0 >> l) * side + (i0 >> l)).rg;
            vec2 b = texelFetch(shadowPyramid, base + (j0 >> l) * side + (i1 >> l)).rg;
            vec2 c = texelFetch(shadowPyramid, base + (j1 >> l) * side + (i0 >> l)).rg;
            vec2 d = texelFetch(shadowPyramid, base + (j1 >> l) * side + (i1 >> l)).rg;
            float lo = min(min(a.x, b.x), min(c.x, d.x)), hi = max(max(a.y, b.y), max(c.y, d.y));
            if (lo >= reference) return 1.0;
            if (hi < reference) return 0.0;
            search = min(search, max(1.0, k * (ma - lo) / lo));
        }
        // The cells one level finer (at most 3 x 3): lit where none can hold a blocker within
        // its reach (the nearest point of the cell, less half a texel).
        e = search * step;
        int i0 = texelOf(sc - e, ma), i1 = texelOf(sc + e, ma), j0 = texelOf(tc - e, ma), j1 = texelOf(tc + e, ma);
        int span = max(i1 - i0, j1 - j0), l = 1;
        while (l < pyramidLevels && (1 << l) <= span) ++l;
        l = max(1, l - 1);
        int side = pyramidSide[l], base = pyramidOffset[l] + face * side * side;
        vec2 uv = (vec2(sc, tc) / ma + 1.0) * 0.5 * res;
        float size = float(1 << l);
        bool reaches = false;
        for (int y = j0 >> l; y <= j1 >> l; ++y)
            for (int x = i0 >> l; x <= i1 >> l; ++x) {
                float zc = texelFetch(shadowPyramid, base + y * side + x).r;
                vec2 gap = max(vec2(0.0), max(vec2(x, y) * size - uv, uv - vec2(x + 1, y + 1) * size));
                if (zc < reference && zc * (max(0.0, length(gap) - 0.5) + k) <= k * ma) reaches = true;
            }
        if (!reaches) return 1.0;
    }
    // The search: a blocker counts within its own reach of the lookup point.
    float blockers = 0.0, blockerDepth = 0.0;
    for (int t = 0; t < TAPS; ++t) {
        vec2 o = TAP(t) * SEARCH_STEP(search);
        if (tapLit(o, stored) == 0.0 && stored * (length(TAP(t)) * SEARCH_STEP(search) + k) <= k * ma) {
            blockers += 1.0;
            blockerDepth += stored;
        }
    }
    if (blockers == 0.0) return 1.0;
    float zb = blockerDepth / blockers;
    float width = clamp(k * (ma - zb) / zb, 0.5, search);
#else
    float width = float(KERNEL) * 0.5;
#endif
    for (int t = 0; t < TAPS; ++t) lit += tapLit(TAP(t) * FILTER_STEP(width), stored);
    return lit * (1.0 / float(TAPS));
}
#endif
)";

const char* kFragment = R"(
in FragmentIn FRAGMENT_IN vary;
uniform sampler2D albedoMap;
#if defined(HEIGHT_MAP)
// SPEC §8's height field g (HEIGHT_BUMP: its gradient shades; PARALLAX: the view ray is marched
// through it first) as docs/scene-format.md gives the maths: a float mip chain, bilinear within
// a level, the level from the colour texture's trilinear rule, repeating.
uniform sampler2D heightMap;
uniform vec4 heightParams;      // W, H, mip levels, scale
uniform mat4 worldFromObject;
// The normal of P + h g N to first order, the gradient taken one texel of each of the two levels
// the footprint blends; a and b the world lengths of dP/du and dP/dv.
vec3 bumpNormal(vec2 uv, float lod, vec3 n, vec3 t, vec3 b, float h, float a, float bl) {
    float l0 = floor(lod), l1 = min(l0 + 1.0, heightParams.z - 1.0), f = lod - l0;
    vec2 grad = vec2(0.0);
    for (int k = 0; k < 2; ++k) {
        float l = k == 0 ? l0 : l1;
        vec2 size = max(vec2(1.0), floor(heightParams.xy / exp2(l)));
        vec2 du = vec2(1.0 / size.x, 0.0), dv = vec2(0.0, 1.0 / size.y);
        vec2 g = vec2(textureLod(heightMap, uv + du, l).r - textureLod(heightMap, uv - du, l).r,
                      textureLod(heightMap, uv + dv, l).r - textureLod(heightMap, uv - dv, l).r) * size * 0.5;
        grad += g * (k == 0 ? 1.0 - f : f);
    }
    return normalize(n - (h * grad.x / a) * t - (h * grad.y / bl) * b);
}
#endif
#if defined(NORMAL_MAP)
uniform sampler2D normalMap;
uniform vec2 normalMapParams;   // strength, y sign (+1 up, -1 down)
#endif
uniform vec2 tangentFlip;       // x: t's sign (a texture scale mirroring u), y: B's (mirrored u or v, a face seen from behind)
out vec4 fragColor;
const float kInvTwoPi = 0.15915494309189535;
const float kInvPi = 0.3183098861837907;

// SPEC §4 projections of the object-space point, evaluated per pixel as the engine does in
// perspective mode.
vec2 project(vec3 p) {
#if defined(TEX_PLANAR)
    return vec2((p.x + 1.0) * 0.5, (p.y + 1.0) * 0.5);
#elif defined(TEX_CYLINDRICAL)
    return vec2(atan(p.y, p.x) * kInvTwoPi + 0.5, (p.z + 1.0) * 0.5);
#else
    float r = length(p);
    float cosA = r > 0.0 ? clamp(p.z / r, -1.0, 1.0) : 0.0;
    return vec2(atan(p.y, p.x) * kInvTwoPi + 0.5, acos(cosA) * kInvPi);
#endif
}

void main() {
    vec3 texel = vec3(1.0);
#if defined(TEX_UV) && defined(PARALLAX)
    // read below, at the marched coordinates
#elif defined(TEX_UV)
    texel = texture(albedoMap, vary.uv).rgb;
#elif defined(TEX_BOX)
    // The engine's box projection (boxTexcoord): the plane across the dominant axis of the
    // triangle's normal, which the screen derivatives of the object-space point span.
    vec3 n = abs(cross(dFdx(vary.object), dFdy(vary.object)));
    vec3 p = vary.object;
    vec2 raw = n.x >= n.y && n.x >= n.z ? p.yz : n.y >= n.z ? p.zx : p.xy;
    texel = texture(albedoMap, (raw + 1.0) * 0.5 * texTransform.xy + texTransform.zw).rgb;
#elif defined(TEX_PLANAR) || defined(TEX_CYLINDRICAL) || defined(TEX_SPHERICAL)
    vec2 raw = project(vary.object);
    vec2 dx = dFdx(raw), dy = dFdy(raw);
#if !defined(TEX_PLANAR)
    dx.x -= round(dx.x);   // the u = 0/1 seam is not a footprint
    dy.x -= round(dy.x);
#endif
    texel = textureGrad(albedoMap, raw * texTransform.xy + texTransform.zw, dx * texTransform.xy,
                        dy * texTransform.xy).rgb;
#endif
    vec3 diffuse, specular;
#if defined(PER_PIXEL)
    vec3 normal = normalize(vary.normal);
    vec3 shadingNormal = normal;
#if defined(NORMAL_MAP) || defined(HEIGHT_MAP)
    // The tangent frame: T = t Gram-Schmidt against N, B = sign * cross(N, T).
    vec3 tv = vary.tangent.xyz * tangentFlip.x;
    vec3 t = tv - normal * dot(normal, tv);
    t = dot(t, t) > 0.0 ? normalize(t) : t;
    float sigma = vary.tangent.w * tangentFlip.y;
    vec3 b = sigma * cross(normal, t);
    vec2 mapUv = DETAIL_UV;
    vec2 dux = dFdx(mapUv), duy = dFdy(mapUv);
#endif
#if defined(HEIGHT_MAP)
    // The triangle's world scales: dP/du and dP/dv of its plane (P and uv are affine in each
    // other across it, so the screen differences give them exactly), and h the world height of
    // g = 1 (scale times the transformed object-space face normal's length).
    vec3 dpx = dFdx(vary.world), dpy = dFdy(vary.world);
    float det = dux.x * duy.y - duy.x * dux.y;
    mat3 linear = mat3(worldFromObject);
    float a = length(dpx * duy.y - dpy * dux.y) / abs(det), bl = length(dpy * dux.x - dpx * duy.x) / abs(det);
    vec3 faceWorld = cross(dpx, dpy);
    float h = heightParams.w * length(linear * normalize(transpose(linear) * faceWorld));
    float lod = clamp(log2(max(length(dux * heightParams.xy), length(duy * heightParams.xy))), 0.0, heightParams.z - 1.0);
    if (det != 0.0 && a > 0.0 && bl > 0.0 && dot(faceWorld, faceWorld) > 0.0) {
#if defined(PARALLAX)
        // Parallax occlusion mapping: from the volume's top (g = 1, h above) down to P, one step
        // a texel of the footprint's finer level (2 to 64), then the secant between the last two.
        vec3 v = normalize(eye - vary.world);
        vec3 vt = vec3(dot(v, t), dot(v, b), max(dot(v, normal), 0.05));
        vec2 shift = vec2(vt.x / vt.z * h / a, vt.y / vt.z * h / bl);
        vec2 levelSize = max(vec2(1.0), floor(heightParams.xy / exp2(floor(lod))));
        int steps = int(clamp(ceil(length(shift * levelSize)), 2.0, 64.0));
        vec2 prevUv = mapUv + shift;
        float level = floor(lod);   // the march reads the step's own level alone
        float prevD = 1.0 - textureLod(heightMap, prevUv, level).r;
        vec2 hit = prevUv;
        if (prevD > 0.0) {
            for (int i = 1; i <= steps; ++i) {
                float si = 1.0 - float(i) / float(steps);
                vec2 uvi = mapUv + si * shift;
                float di = si - textureLod(heightMap, uvi, level).r;
                if (di <= 0.0 || i == steps) {
                    hit = prevUv + (prevD / (prevD - di)) * (uvi - prevUv);
                    break;
                }
                prevUv = uvi;
                prevD = di;
            }
        }
        mapUv = hit;
#endif
        shadingNormal = bumpNormal(mapUv, lod, normal, t, b, h, a, bl);
        t = normalize(t - shadingNormal * dot(shadingNormal, t));   // the frame re-orthogonalised
        b = sigma * cross(shadingNormal, t);
    }
#if defined(PARALLAX) && defined(TEX_UV)
    texel = textureGrad(albedoMap, mapUv, dux, duy).rgb;
#endif
#endif
#if defined(NORMAL_MAP)
    // SPEC §8: n = 2 rgb - 1 in (T, B, N), y flipped for "down", xy scaled by strength, renormalised.
    vec3 m = textureGrad(normalMap, mapUv, dux, duy).rgb * 2.0 - 1.0;
    m.xy *= vec2(normalMapParams.x, normalMapParams.x * normalMapParams.y);
    m = dot(m, m) > 0.0 ? normalize(m) : vec3(0.0, 0.0, 1.0);
    shadingNormal = normalize(m.x * t + m.y * b + m.z * shadingNormal);
#endif
#if defined(SHADOWS)
    lightTerms(vary.world, shadingNormal, diffuse, specular);
    float vis = shadowVisibility(vary.world, normal);
    diffuse = (material.x * ambient + vis * diffuse) * materialColor;
    specular *= vis;
#else
    blinnPhong(vary.world, shadingNormal, diffuse, specular);
#endif
#elif defined(SHADOWS)
    float vis = shadowVisibility(vary.world, normalize(vary.normal));
    diffuse = material.x * ambient * materialColor + vis * vary.diffuse;
    specular = vis * vary.specular;
#else
    diffuse = vary.diffuse;
    specular = vary.specular;
#endif
    fragColor = vec4(clamp(texel * diffuse + specular, 0.0, 1.0), 1.0);
}
)";

// The shadow pass: one face of the cube map at a time, every object both sides, each fragment's
// major-axis distance from the light (linear in the object's point, so exact when interpolated
// perspective-correctly) written to the R32F face beside the depth test.
const char* kShadowVertex = R"(
layout(location = 0) in vec3 objectPosition;
uniform mat4 clipFromObject;
uniform mat4 worldFromObject;
uniform vec4 faceAxis;   // the face's axis, signed; w: -dot(axis, light)
out float faceDepth;
void main() {
    gl_Position = clipFromObject * vec4(objectPosition, 1.0);
    faceDepth = dot(faceAxis.xyz, (worldFromObject * vec4(objectPosition, 1.0)).xyz) + faceAxis.w;
}
)";
const char* kShadowFragment = R"(
in float faceDepth;
out float depth;
void main() { depth = faceDepth; }
)";

enum class TexCode { None, Uv, Planar, Cylindrical, Spherical, Box };

// Texture units: the albedo on 0 (with the scene's sampler), the shadow cube map, the normal map.
constexpr int kShadowUnit = 1, kNormalMapUnit = 2, kHeightMapUnit = 3, kShadowPyramidUnit = 4;

const char* defineFor(Shading s) {
    switch (s) {
    case Shading::Flat: return "#define SHADING_FLAT\n";
    case Shading::Phong: return "#define SHADING_PHONG\n";
    default: return "#define SHADING_GOURAUD\n";
    }
}

const char* defineFor(TexCode t) {
    switch (t) {
    case TexCode::Uv: return "#define TEX_UV\n";
    case TexCode::Planar: return "#define TEX_PLANAR\n";
    case TexCode::Cylindrical: return "#define TEX_CYLINDRICAL\n";
    case TexCode::Spherical: return "#define TEX_SPHERICAL\n";
    case TexCode::Box: return "#define TEX_BOX\n";
    default: return "#define TEX_NONE\n";
    }
}

// What one program draws: the scene's shading, the object's texture mapping, and the surface
// detail and shadow filter that select further code.
struct Variant {
    Shading shading = Shading::Gouraud;
    TexCode tex = TexCode::None;
    bool normalMap = false;
    int height = 0;        // 0: no height map; 1: bump; 2: parallax (displace is not drawn)
    int shadowKernel = 0;  // 0: no shadows; else the filter's width in texels (render.shadow.kernel)
    bool poisson = false;  // render.shadow.filter "poisson"
    bool pcss = false;     // light.radius > 0
    bool perPixel() const { return shading == Shading::Phong || normalMap || height; }
    friend bool operator<(const Variant& a, const Variant& b) {
        return std::tie(a.shading, a.tex, a.normalMap, a.height, a.shadowKernel, a.poisson, a.pcss) <
               std::tie(b.shading, b.tex, b.normalMap, b.height, b.shadowKernel, b.poisson, b.pcss);
    }
};

struct Program {
    GLuint id = 0;
    GLint clipFromObject = -1, worldFromObject = -1, normalFromObject = -1, normalSign = -1, faceSign = -1;
    GLint materialColor = -1, material = -1, texTransform = -1;
    GLint lightPosition = -1, lightRadiance = -1, ambient = -1, eye = -1, albedoMap = -1;
    GLint shadowParams = -1, lightRadius = -1, normalMapParams = -1, tangentFlip = -1, heightParams = -1;
    GLint pyramidOffset = -1, pyramidSide = -1, pyramidLevels = -1, pyramidLeast = -1;  // PCSS's min/max pyramid
    mutable long frameLit = -1;  // the frame whose light and eye it holds
};

// Compiles one stage; "" or the compiler's log.
std::string compileStage(GLenum type, const std::string& source, GLuint& shader) {
    shader = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (ok) return "";
    char log[2048] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    shader = 0;
    return log;
}

// Links the stages given as (type, source); 0 and `error` set when one fails.
GLuint linkProgram(const std::vector<std::pair<GLenum, std::string>>& stages, const std::string& what, std::string& error) {
    GLuint id = glCreateProgram();
    std::vector<GLuint> shaders;
    for (const auto& [type, source] : stages) {
        GLuint shader = 0;
        const std::string log = compileStage(type, source, shader);
        if (!log.empty()) {
            for (GLuint s : shaders) glDeleteShader(s);
            glDeleteProgram(id);
            error = "GL shader (" + what + ") does not compile: " + log;
            return 0;
        }
        glAttachShader(id, shader);
        shaders.push_back(shader);
    }
    glLinkProgram(id);
    for (GLuint s : shaders) glDeleteShader(s);
    GLint ok = 0;
    glGetProgramiv(id, GL_LINK_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        glGetProgramInfoLog(id, sizeof log, nullptr, log);
        glDeleteProgram(id);
        error = "GL program (" + what + ") does not link: " + log;
        return 0;
    }
    return id;
}

Result<Program> buildProgram(const Variant& v) {
    std::string prefix = std::string("#version 330 core\n") + defineFor(v.shading) + defineFor(v.tex);
    if (v.normalMap) prefix += "#define NORMAL_MAP\n";
    if (v.height) prefix += v.height == 1 ? "#define HEIGHT_BUMP\n" : "#define PARALLAX\n";
    if (v.shadowKernel > 0) prefix += "#define SHADOWS\n#define KERNEL " + std::to_string(v.shadowKernel) + "\n";
    if (v.poisson) prefix += "#define SHADOW_POISSON\n";
    if (v.pcss) prefix += "#define SHADOW_PCSS\n";
    prefix += kCommon;
    std::vector<std::pair<GLenum, std::string>> stages{{GL_VERTEX_SHADER, prefix + kVertex},
                                                       {GL_FRAGMENT_SHADER, prefix + kShadow + kFragment}};
    if (v.shading == Shading::Flat && !v.perPixel()) stages.push_back({GL_GEOMETRY_SHADER, prefix + kGeometry});
    Program p;
    std::string error;
    p.id = linkProgram(stages, toString(v.shading), error);
    if (!p.id) return Result<Program>::failure(error);
    const auto at = [&](const char* name) { return glGetUniformLocation(p.id, name); };
    p.clipFromObject = at("clipFromObject");
    p.worldFromObject = at("worldFromObject");
    p.normalFromObject = at("normalFromObject");
    p.normalSign = at("normalSign");
    p.faceSign = at("faceSign");
    p.materialColor = at("materialColor");
    p.material = at("material");
    p.texTransform = at("texTransform");
    p.lightPosition = at("lightPosition");
    p.lightRadiance = at("lightRadiance");
    p.ambient = at("ambient");
    p.eye = at("eye");
    p.albedoMap = at("albedoMap");
    p.shadowParams = at("shadowParams");
    p.lightRadius = at("lightRadius");
    p.pyramidOffset = at("pyramidOffset");
    p.pyramidSide = at("pyramidSide");
    p.pyramidLevels = at("pyramidLevels");
    p.pyramidLeast = at("pyramidLeast");
    p.normalMapParams = at("normalMapParams");
    p.tangentFlip = at("tangentFlip");
    p.heightParams = at("heightParams");
    glUseProgram(p.id);
    glUniform1i(p.albedoMap, 0);
    glUniform1i(at("shadowMap"), kShadowUnit);
    glUniform1i(at("shadowPyramid"), kShadowPyramidUnit);
    glUniform1i(at("normalMap"), kNormalMapUnit);
    glUniform1i(at("heightMap"), kHeightMapUnit);
    glUseProgram(0);
    return p;
}

// The shadow pass's program: the object's point in the face's clip space, and its distance along
// the face's axis.
struct ShadowProgram {
    GLuint id = 0;
    GLint clipFromObject = -1, worldFromObject = -1, faceAxis = -1;
};

Result<ShadowProgram> buildShadowProgram() {
    const std::string prefix = "#version 330 core\n";
    std::string error;
    ShadowProgram p;
    p.id = linkProgram({{GL_VERTEX_SHADER, prefix + kShadowVertex}, {GL_FRAGMENT_SHADER, prefix + kShadowFragment}},
                       "shadow map", error);
    if (!p.id) return Result<ShadowProgram>::failure(error);
    p.clipFromObject = glGetUniformLocation(p.id, "clipFromObject");
    p.worldFromObject = glGetUniformLocation(p.id, "worldFromObject");
    p.faceAxis = glGetUniformLocation(p.id, "faceAxis");
    return p;
}

// ---- scene-side helpers, the same as the engine's object stage ----------------------------

// A height map (SPEC §8) as GL holds it: g in a GL_R32F texture with its mip chain.
struct HeightTexture {
    GLuint id = 0;
    int width = 0, height = 0, levels = 1;
};

struct GpuMesh {
    GLuint vao = 0, vbo = 0, ibo = 0, tangentVbo = 0;
    GLsizei indexCount = 0;
    std::size_t triangles = 0;
    bool closed = true;
};

std::string jsonEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) < 0x20) continue;
        out += c;
    }
    return out;
}


// What the shadow map draws of an object (docs/scene-format.md "Shadows"): its own segments, 32
// for "auto" (a mesh: its full level, 0), whatever the view.
Tessellation casterTessellation(const Object& o) {
    if (o.shape == Shape::Mesh) return {0, 1};
    return {std::min(o.autoSegments ? 32 : o.segments, maxSegments(o.shape)), 1};
}

// "" when `wanted` is within the GL's `limit`; else the message naming the scene's field.
std::string overLimit(GLenum limit, int wanted, const char* field, const char* unit) {
    GLint most = 0;
    glGetIntegerv(limit, &most);
    if (wanted <= most) return "";
    return std::string(field) + ": " + std::to_string(wanted) + " " + unit + " is more than this GL offers (" +
           std::to_string(most) + ")";
}

std::string g_glfwError;
void onGlfwError(int, const char* description) { g_glfwError = description ? description : "unknown error"; }

}  // namespace

// ---- GlBench ---------------------------------------------------------------------------------

struct GlBench::Impl {
    GLFWwindow* window = nullptr;
    GLuint fbo = 0, colorBuffer = 0, depthBuffer = 0;
    // render.msaa > 1: fbo's buffers are multisampled and resolved (glBlitFramebuffer) into this
    // single-sample colour buffer, which glReadPixels reads: what the engine's resolve does.
    GLuint resolveFbo = 0, resolveBuffer = 0;
    int targetWidth = 0, targetHeight = 0, targetSamples = 1;
    GLuint samplers[4] = {0, 0, 0, 0};  // indexed by Filter
    float maxAnisotropy = 1;            // the driver's GL_MAX_TEXTURE_MAX_ANISOTROPY (1: no extension)
    float anisotropySet = 0;            // what samplers[Anisotropic] holds now
    std::map<std::pair<int, Tessellation>, GpuMesh> meshes;
    std::map<std::string, GLuint> textures;  // key: resolved path, or "\0" + name for a placeholder
    std::map<std::string, HeightTexture> heightMaps;  // key: resolved path
    std::map<Variant, Program> programs;
    // The shadow cube map (CONTRACT §2): six R32F faces of major-axis distances, with a depth
    // buffer for the pass, drawn again only when what it was drawn from changes (shadowKey: the
    // light, the resolution and every caster's shape, placement and tessellation), as the
    // engine keeps its map while only the camera moves.
    GLuint shadowCube = 0, shadowDepth = 0, shadowFbo = 0;
    int shadowResolution = 0;
    std::optional<ShadowProgram> shadowProgram;
    std::string shadowKey;
    long shadowRenders = 0;  // times the map was drawn (a bench of a still scene: once)
    // PCSS's min/max pyramid of the map (texview/shadow_pyramid.h), built on the CPU with the
    // engine's functions from the faces read back, once a map, and read by texelFetch from a
    // buffer texture in the engine's layout.
    ShadowPyramid shadowPyramid;
    bool shadowPyramidCurrent = false;
    GLuint shadowPyramidBuffer = 0, shadowPyramidTexture = 0;
    std::string buildShadowPyramid();
    std::set<std::string> reported;
    std::vector<std::string> messages;
    std::vector<std::string> inputErrors;  // texture load failures since the last bench()
    // What a bench's frames draw of each object, decided once before them: what a GL program
    // sets up when it loads a scene, not in its frame. The tessellation (and with it the mesh)
    // follows the view, so it is looked up again when it changes.
    struct Draw {
        TexCode tex = TexCode::None;
        const Program* program = nullptr;
        const Program* litWhole = nullptr;  // with shadows: the variant without them, for an object no shadow reaches
        GLuint texture = 0, normalMap = 0;
        const HeightTexture* heightMap = nullptr;
        Tessellation tessellation{0, 0};
        const GpuMesh* mesh = nullptr;
        // A mesh object: one draw a part of its level, each as its material's Object
        // (meshPartObject, as the engine draws it), by material index.
        struct Part {
            Object object;
            TexCode tex = TexCode::None;
            const Program* program = nullptr;
            GLuint texture = 0, normalMap = 0;
            const HeightTexture* heightMap = nullptr;
        };
        std::vector<Part> parts;
    };
    std::map<const Mesh*, GpuMesh> partMeshes;  // a loaded model's levels, uploaded as drawn
    // Height maps in mode "displace": the engine's own cut for the view (texview/displaced.h), the
    // very triangles the rasterizer draws, uploaded again only when the cut changes (a still
    // camera: once), as a GL program would stream a CPU tessellation. By object, one a part.
    DisplacedMeshes displaced;
    std::map<std::size_t, std::vector<GpuMesh>> displacedGpu;
    std::vector<Draw> draws;
    std::vector<char> litWhole;        // by object: no shadow reaches it (with the scene's shadows)
    FrameTessellation tessellation;    // reused: the frame allocates nothing
    std::vector<std::uint8_t> pixels;  // every frame is read back, as the engine's ends in memory
    long frame = 0;

    ~Impl();
    void warnOnce(const std::string& m) {
        if (reported.insert(m).second) messages.push_back(m);
    }
    // The anisotropic sampler's probe count, the scene's as far as the driver goes (llvmpipe: 16).
    void setAnisotropy(int wanted) {
        const float a = std::min(float(wanted), maxAnisotropy);
        if (float(wanted) > maxAnisotropy)
            warnOnce("gl: render.max_anisotropy " + std::to_string(wanted) + " is above this driver's " +
                     std::to_string(int(maxAnisotropy)) + "; it filters with " + std::to_string(int(maxAnisotropy)));
        if (a == anisotropySet) return;
        if (maxAnisotropy > 1) glSamplerParameterf(samplers[int(Filter::Anisotropic)], GL_TEXTURE_MAX_ANISOTROPY, a);
        anisotropySet = a;
    }
    const GpuMesh& mesh(Shape shape, Tessellation tessellation);
    const GpuMesh& partMesh(const Mesh& m);
    // Object i's displaced cut for this view, uploaded; nullptr where it is not displaced.
    const std::vector<GpuMesh>* displacedMeshes(const Scene& scene, std::size_t object, const View& view);
    GpuMesh upload(const Mesh& m);
    GLuint texture(const std::string& name, const std::string& sceneDir);
    const HeightTexture* heightTexture(const std::string& name, const std::string& sceneDir);
    Result<const Program*> program(const Variant& v);
    Variant variant(const Scene& scene, const Object& o, TexCode tex) const;
    std::string shadowMap(const Scene& scene);
    std::string resizeTarget(int width, int height, int samples);
    TexCode textureCode(const Scene& scene, const Object& o);
    std::string prepare(const Scene& scene);
    Result<std::size_t> drawFrame(const Scene& scene);
    Image lastFrame() const;
};

GlBench::Impl::~Impl() {
    if (!window) return;
    const auto release = [](GpuMesh& m) {
        glDeleteVertexArrays(1, &m.vao);
        glDeleteBuffers(1, &m.vbo);
        glDeleteBuffers(1, &m.ibo);
        glDeleteBuffers(1, &m.tangentVbo);
    };
    for (auto& [key, m] : meshes) release(m);
    for (auto& [key, m] : partMeshes) release(m);
    for (auto& [key, ms] : displacedGpu)
        for (GpuMesh& m : ms) release(m);
    for (auto& [key, t] : textures) glDeleteTextures(1, &t);
    for (auto& [key, t] : heightMaps) glDeleteTextures(1, &t.id);
    for (auto& [key, p] : programs) glDeleteProgram(p.id);
    if (shadowProgram) glDeleteProgram(shadowProgram->id);
    glDeleteTextures(1, &shadowCube);
    glDeleteTextures(1, &shadowPyramidTexture);
    glDeleteBuffers(1, &shadowPyramidBuffer);
    glDeleteRenderbuffers(1, &shadowDepth);
    glDeleteFramebuffers(1, &shadowFbo);
    glDeleteSamplers(GLsizei(std::size(samplers)), samplers);
    glDeleteFramebuffers(1, &fbo);
    glDeleteRenderbuffers(1, &colorBuffer);
    glDeleteRenderbuffers(1, &depthBuffer);
    glDeleteFramebuffers(1, &resolveFbo);
    glDeleteRenderbuffers(1, &resolveBuffer);
    glfwDestroyWindow(window);
    glfwTerminate();
}

const GpuMesh& GlBench::Impl::mesh(Shape shape, Tessellation tessellation) {
    const auto key = std::make_pair(int(shape), tessellation);
    if (auto it = meshes.find(key); it != meshes.end()) return it->second;
    return meshes.emplace(key, upload(buildMesh(shape, tessellation.segments, tessellation.rows))).first->second;
}

const std::vector<GpuMesh>* GlBench::Impl::displacedMeshes(const Scene& scene, std::size_t object, const View& view) {
    bool rebuilt = false;
    std::string message;
    const std::vector<Mesh>* cut = displaced.update(scene, object, view, &rebuilt, &message);
    if (!message.empty()) warnOnce("gl: " + message);
    std::vector<GpuMesh>& gpu = displacedGpu[object];
    if (!cut || rebuilt) {
        for (GpuMesh& m : gpu) {
            glDeleteVertexArrays(1, &m.vao);
            glDeleteBuffers(1, &m.vbo);
            glDeleteBuffers(1, &m.ibo);
            glDeleteBuffers(1, &m.tangentVbo);
        }
        gpu.clear();
    }
    if (!cut) {
        displacedGpu.erase(object);
        return nullptr;
    }
    if (gpu.empty())
        for (const Mesh& m : *cut) gpu.push_back(upload(m));
    return gpu.empty() ? nullptr : &gpu;
}

const GpuMesh& GlBench::Impl::partMesh(const Mesh& m) {
    if (auto it = partMeshes.find(&m); it != partMeshes.end()) return it->second;
    return partMeshes.emplace(&m, upload(m)).first->second;
}

GpuMesh GlBench::Impl::upload(const Mesh& m) {
    // Interleaved position, normal, uv: 8 floats a vertex.
    std::vector<float> vertices;
    vertices.reserve(m.positions.size() * 8);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
        const glm::vec3 p = m.positions[i], n = m.normals[i];
        const glm::vec2 uv = m.uvs[i];
        vertices.insert(vertices.end(), {p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y});
    }
    GpuMesh g;
    g.indexCount = GLsizei(m.indices.size());
    g.triangles = m.triangleCount();
    g.closed = m.closed;
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &g.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(std::uint32_t)), m.indices.data(),
                 GL_STATIC_DRAW);
    const GLsizei stride = 8 * sizeof(float);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(0));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
    // The tangent frame for normal and height maps, in a buffer of its own: the variants without
    // a map do not read it, and their vertices stay as they were.
    // The mesh's own (texview/tangents.h): the primitives' analytic dP/du, MikkTSpace for models.
    const std::vector<glm::vec4>& tangents = m.tangents;
    if (!tangents.empty()) {
        glGenBuffers(1, &g.tangentVbo);
        glBindBuffer(GL_ARRAY_BUFFER, g.tangentVbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(tangents.size() * sizeof(glm::vec4)), tangents.data(), GL_STATIC_DRAW);
        glEnableVertexAttribArray(3);
        glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, sizeof(glm::vec4), nullptr);
    }
    glBindVertexArray(0);
    return g;
}

// Resolved like the engine's TextureLibrary; a missing or broken image becomes the placeholder.
GLuint GlBench::Impl::texture(const std::string& name, const std::string& sceneDir) {
    const std::string resolved = TextureLibrary::resolve(name, sceneDir);
    const std::string key = resolved.empty() ? std::string(1, '\0') + sceneDir + '\0' + name : resolved;
    if (auto it = textures.find(key); it != textures.end()) return it->second;
    Image image;
    if (name.empty()) {  // a mesh's missing map_Kd: the placeholder, warned about at load
        image = placeholderImage();
    } else if (resolved.empty()) {
        inputErrors.push_back("texture " + name + ": not found in " + (sceneDir.empty() ? std::string(".") : sceneDir) +
                              "/ or " + TextureLibrary::libraryDir());
        image = placeholderImage();
    } else if (Result<Image> loaded = loadImage(resolved); loaded) {
        image = std::move(*loaded);
    } else {
        inputErrors.push_back("texture " + name + ": " + loaded.error());
        image = placeholderImage();
    }
    // Row 0 of the file is t = 0, as SPEC §4 puts row 0 at v = 0.
    GLuint id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, 0);
    textures.emplace(key, id);
    return id;
}

// The height field as the engine reads it (loadHeightImage: 16 bits at full precision), in float
// with glGenerateMipmap's box-filtered chain; repeating, bilinear within a level, levels blended.
// nullptr (and an input error) when it does not load.
const HeightTexture* GlBench::Impl::heightTexture(const std::string& name, const std::string& sceneDir) {
    const std::string resolved = TextureLibrary::resolve(name, sceneDir);
    if (auto it = heightMaps.find(resolved); !resolved.empty() && it != heightMaps.end()) return &it->second;
    if (resolved.empty()) {
        inputErrors.push_back("height map " + name + ": not found in " + (sceneDir.empty() ? std::string(".") : sceneDir) +
                              "/ or " + TextureLibrary::libraryDir());
        return nullptr;
    }
    Result<HeightImage> loaded = loadHeightImage(resolved);
    if (!loaded) {
        inputErrors.push_back("height map " + name + ": " + loaded.error());
        return nullptr;
    }
    HeightTexture t;
    t.width = loaded->width;
    t.height = loaded->height;
    for (int side = std::max(t.width, t.height); side > 1; side /= 2) ++t.levels;
    glGenTextures(1, &t.id);
    glBindTexture(GL_TEXTURE_2D, t.id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, t.width, t.height, 0, GL_RED, GL_FLOAT, loaded->g.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
    glBindTexture(GL_TEXTURE_2D, 0);
    return &heightMaps.emplace(resolved, t).first->second;
}

Result<const Program*> GlBench::Impl::program(const Variant& v) {
    if (auto it = programs.find(v); it != programs.end()) return &it->second;
    Result<Program> p = buildProgram(v);
    if (!p) return Result<const Program*>::failure(p.error());
    return &programs.emplace(v, *p).first->second;
}

Variant GlBench::Impl::variant(const Scene& scene, [[maybe_unused]] const Object& o, TexCode tex) const {
    Variant v;
    v.shading = scene.render.shading;
    v.tex = tex;
    v.normalMap = !o.normalMap.image.empty() && o.normalMap.strength > 0;
    if (!o.heightMap.image.empty() && o.heightMap.scale > 0 && o.heightMap.mode != HeightMode::Displace)
        v.height = o.heightMap.mode == HeightMode::Bump ? 1 : 2;
    if (scene.light.shadows) {
        v.shadowKernel = std::max(1, scene.render.shadow.kernel | 1);
        v.poisson = scene.render.shadow.filter == ShadowFilter::Poisson;
        v.pcss = scene.light.radius > 0;
    }
    return v;
}

// The shadow cube map of CONTRACT §2 for this frame, drawn only when the light, its resolution
// or a caster changed since it was last drawn. Each face: a 90-degree square frustum from the
// light, oriented as GL's cube-map table (so a lookup by direction finds the texel the engine's
// (s, t) rule does), near 1e-3 far, far the farthest side of any object's bounding sphere; every
// object that meets the face's frustum drawn with both sides, with the engine's view-independent
// tessellation (its own segments, 32 for "auto", a mesh's full level), so the camera never
// changes the map.
std::string GlBench::Impl::shadowMap(const Scene& scene) {
    const glm::vec3 light = scene.light.position;
    const int res = scene.render.shadow.resolution;
    std::string key;
    const auto put = [&](const auto& value) { key.append(reinterpret_cast<const char*>(&value), sizeof value); };
    put(light);
    put(res);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        put(o.shape), put(o.position), put(o.rotationDeg), put(o.scale), put(o.up), put(casterTessellation(o)), put(o.model.get());
    }
    if (key == shadowKey && res == shadowResolution) return scene.light.radius > 0 && !shadowPyramidCurrent ? buildShadowPyramid() : "";
    if (!shadowProgram) {
        Result<ShadowProgram> p = buildShadowProgram();
        if (!p) return p.error();
        shadowProgram = *p;
    }
    if (res != shadowResolution) {
        if (std::string err = overLimit(GL_MAX_CUBE_MAP_TEXTURE_SIZE, res, "render.shadow.resolution", "texels a face");
            !err.empty())
            return err;
        if (!shadowFbo) {
            glGenTextures(1, &shadowCube);
            glGenRenderbuffers(1, &shadowDepth);
            glGenFramebuffers(1, &shadowFbo);
        }
        glBindTexture(GL_TEXTURE_CUBE_MAP, shadowCube);
        for (int f = 0; f < 6; ++f)
            glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_R32F, res, res, 0, GL_RED, GL_FLOAT, nullptr);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAX_LEVEL, 0);
        for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
            glTexParameteri(GL_TEXTURE_CUBE_MAP, wrap, GL_CLAMP_TO_EDGE);
        glBindTexture(GL_TEXTURE_CUBE_MAP, 0);
        glBindRenderbuffer(GL_RENDERBUFFER, shadowDepth);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, res, res);
        glBindFramebuffer(GL_FRAMEBUFFER, shadowFbo);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, shadowDepth);
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X, shadowCube, 0);
        if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
            return "GL shadow map framebuffer " + std::to_string(res) + "x" + std::to_string(res) + " is incomplete";
        shadowResolution = res;
    }
    shadowKey = std::move(key);
    ++shadowRenders;
    float far = 0;
    for (const Object& o : scene.objects) {
        const glm::mat4 world = worldFromObject(o);
        const glm::mat3 linear(world);
        const float bound = std::max({glm::length(linear[0]), glm::length(linear[1]), glm::length(linear[2])});
        far = std::max(far, glm::length(glm::vec3(world[3]) - light) + boundingRadius(o.shape) * bound);
    }
    if (!(far > 0)) far = 1;
    const glm::mat4 projection = glm::perspective(glm::half_pi<float>(), 1.0f, 1e-3f * far, far);
    // GL's cube-map faces in order: the axis each looks along and the up that orients its (s, t).
    static const glm::vec3 axis[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    static const glm::vec3 up[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
    const ShadowProgram& sp = *shadowProgram;
    glBindFramebuffer(GL_FRAMEBUFFER, shadowFbo);
    glViewport(0, 0, res, res);
    glDisable(GL_CULL_FACE);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glUseProgram(sp.id);
    const GLfloat empty[4] = {3.0e38f, 0, 0, 0};  // no caster: farther than any receiver
    for (int f = 0; f < 6; ++f) {
        glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), shadowCube, 0);
        glClearBufferfv(GL_COLOR, 0, empty);
        glClear(GL_DEPTH_BUFFER_BIT);
        const glm::mat4 faceClip = projection * glm::lookAt(light, light + axis[f], up[f]);
        const Frustum frustum(faceClip);
        glUniform4f(sp.faceAxis, axis[f].x, axis[f].y, axis[f].z, -glm::dot(axis[f], light));
        const auto cast = [&](const GpuMesh& m, const Placement& place) {
            const glm::mat4 clip = faceClip * place.worldFromObject;
            glUniformMatrix4fv(sp.clipFromObject, 1, GL_FALSE, glm::value_ptr(clip));
            glUniformMatrix4fv(sp.worldFromObject, 1, GL_FALSE, glm::value_ptr(place.worldFromObject));
            glBindVertexArray(m.vao);
            glDrawElements(GL_TRIANGLES, m.indexCount, GL_UNSIGNED_INT, nullptr);
        };
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            const Object& o = scene.objects[i];
            const Placement place = placeObject(o, frustum, light);
            if (!place.visible) continue;
            if (o.shape == Shape::Mesh) {
                if (o.model)
                    for (const ModelPart& part : o.model->levels.front().parts) cast(partMesh(part.mesh), place);
                continue;
            }
            cast(mesh(o.shape, casterTessellation(o)), place);
        }
    }
    glBindVertexArray(0);
    shadowPyramidCurrent = false;
    return scene.light.radius > 0 ? buildShadowPyramid() : "";
}

std::string GlBench::Impl::buildShadowPyramid() {
    const int res = shadowResolution;
    layoutShadowPyramid(shadowPyramid, res);
    std::vector<float> face(std::size_t(res) * std::size_t(res));
    glBindTexture(GL_TEXTURE_CUBE_MAP, shadowCube);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    for (int f = 0; f < 6; ++f) {
        glGetTexImage(GLenum(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f), 0, GL_RED, GL_FLOAT, face.data());
        buildShadowPyramidFace(shadowPyramid, f, face.data());
    }
    finishShadowPyramid(shadowPyramid);
    glBindTexture(GL_TEXTURE_CUBE_MAP, 0);
    if (!shadowPyramidBuffer) {
        glGenBuffers(1, &shadowPyramidBuffer);
        glGenTextures(1, &shadowPyramidTexture);
    }
    GLint most = 0;
    glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &most);
    if (shadowPyramid.minMax.size() / 2 > std::size_t(most))
        return "GL shadow pyramid of " + std::to_string(shadowPyramid.minMax.size() / 2) + " texels is over GL_MAX_TEXTURE_BUFFER_SIZE " +
               std::to_string(most) + " (render.shadow.resolution " + std::to_string(res) + ")";
    glBindBuffer(GL_TEXTURE_BUFFER, shadowPyramidBuffer);
    glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(shadowPyramid.minMax.size() * sizeof(float)), shadowPyramid.minMax.data(), GL_STATIC_DRAW);
    glBindBuffer(GL_TEXTURE_BUFFER, 0);
    glBindTexture(GL_TEXTURE_BUFFER, shadowPyramidTexture);
    glTexBuffer(GL_TEXTURE_BUFFER, GL_RG32F, shadowPyramidBuffer);
    glBindTexture(GL_TEXTURE_BUFFER, 0);
    shadowPyramidCurrent = true;
    return "";
}

std::string GlBench::Impl::resizeTarget(int width, int height, int samples) {
    if (width == targetWidth && height == targetHeight && samples == targetSamples) return "";
    if (samples > 1)
        if (std::string err = overLimit(GL_MAX_SAMPLES, samples, "render.msaa", "samples a pixel"); !err.empty()) return err;
    if (!fbo) {
        glGenFramebuffers(1, &fbo);
        glGenRenderbuffers(1, &colorBuffer);
        glGenRenderbuffers(1, &depthBuffer);
    }
    const auto storage = [&](GLuint buffer, GLenum format, int n) {
        glBindRenderbuffer(GL_RENDERBUFFER, buffer);
        if (n > 1) glRenderbufferStorageMultisample(GL_RENDERBUFFER, n, format, width, height);
        else glRenderbufferStorage(GL_RENDERBUFFER, format, width, height);
    };
    const auto complete = [&](const char* what) -> std::string {
        const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
        if (status == GL_FRAMEBUFFER_COMPLETE) return "";
        char hex[16];
        std::snprintf(hex, sizeof hex, "0x%04x", unsigned(status));
        return std::string("GL ") + what + " " + std::to_string(width) + "x" + std::to_string(height) + " is incomplete (" +
               hex + ")";
    };
    storage(colorBuffer, GL_RGBA8, samples);
    storage(depthBuffer, GL_DEPTH_COMPONENT24, samples);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colorBuffer);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depthBuffer);
    if (std::string err = complete(samples > 1 ? "multisampled framebuffer" : "framebuffer"); !err.empty()) return err;
    if (samples > 1) {
        if (!resolveFbo) {
            glGenFramebuffers(1, &resolveFbo);
            glGenRenderbuffers(1, &resolveBuffer);
        }
        storage(resolveBuffer, GL_RGBA8, 1);
        glBindFramebuffer(GL_FRAMEBUFFER, resolveFbo);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolveBuffer);
        if (std::string err = complete("resolve framebuffer"); !err.empty()) return err;
    }
    targetWidth = width;
    targetHeight = height;
    targetSamples = samples;
    return "";
}

// What the GL path draws of an object's texture; what it cannot draw is named once.
TexCode GlBench::Impl::textureCode(const Scene& scene, const Object& o) {
    if (o.bump.amplitude > 0) warnOnce("gl: bump mapping is not drawn (objects keep their smooth normals)");
    const TextureDesc& td = o.texture;
    if (!scene.render.textures || td.type == TextureType::None) return TexCode::None;
    if (td.type == TextureType::Procedural) {
        warnOnce("gl: procedural textures are not drawn (those objects are untextured)");
        return TexCode::None;
    }
    switch (td.projection) {
    case Projection::Planar: return TexCode::Planar;
    case Projection::Cylindrical: return TexCode::Cylindrical;
    case Projection::Spherical: return TexCode::Spherical;
    case Projection::Box: return TexCode::Box;
    default: return TexCode::Uv;
    }
}

// The bench's draw list: each object's texture mapping, program and texture, before any frame.
std::string GlBench::Impl::prepare(const Scene& scene) {
    draws.assign(scene.objects.size(), Draw{});
    litWhole = scene.light.shadows ? litWholeObjects(scene)  // the engine's own rule (texview/shadow_reach.h)
                                   : std::vector<char>(scene.objects.size(), 0);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        Draw& d = draws[i];
        d.tex = textureCode(scene, o);
        Variant dv = variant(scene, o, d.tex);
        Result<const Program*> pr = program(dv);
        if (!pr) return pr.error();
        d.program = d.litWhole = *pr;
        if (dv.shadowKernel) {
            dv.shadowKernel = 0, dv.poisson = dv.pcss = false;
            Result<const Program*> unshadowed = program(dv);
            if (!unshadowed) return unshadowed.error();
            d.litWhole = *unshadowed;
        }
        if (o.shape == Shape::Mesh && o.model) {
            for (std::size_t m = 0; m < o.model->materials.size(); ++m) {
                ModelPart any;
                any.material = std::uint32_t(m);
                Draw::Part part;
                part.object = meshPartObject(o, *o.model, any);
                part.tex = textureCode(scene, part.object);
                const Variant pv = variant(scene, part.object, part.tex);
                Result<const Program*> pp = program(pv);
                if (!pp) return pp.error();
                part.program = *pp;
                if (pv.normalMap) part.normalMap = texture(part.object.normalMap.image, o.fileTexture ? "" : scene.sourceDir);
                if (pv.height) part.heightMap = heightTexture(part.object.heightMap.image, o.fileTexture ? "" : scene.sourceDir);
                // The MTL's map_Kd was resolved at load ("" missing: the placeholder, warned then).
                if (part.tex != TexCode::None)
                    part.texture = o.fileTexture ? texture(part.object.texture.image, "")
                                                 : texture(o.texture.image, scene.sourceDir);
                d.parts.push_back(std::move(part));
            }
            d.tex = TexCode::None;
            continue;
        }
        if (d.tex != TexCode::None) d.texture = texture(o.texture.image, scene.sourceDir);
        const Variant v = variant(scene, o, d.tex);
        if (v.normalMap) d.normalMap = texture(o.normalMap.image, scene.sourceDir);
        if (v.height) d.heightMap = heightTexture(o.heightMap.image, scene.sourceDir);
    }
    return "";
}

// One frame: clear, every object as one draw call, in object order (GL_LESS keeps the first of
// two equal depths, as SPEC §2 asks), then the pixels read back. GL state changes only where it
// differs from the object before, as a GL program orders its calls. Returns the triangles
// submitted.
Result<std::size_t> GlBench::Impl::drawFrame(const Scene& scene) {
    const RenderSettings& rs = scene.render;
    ++frame;
    tessellateFrame(scene, viewOf(scene), tessellation);
    if (scene.light.shadows)
        if (std::string err = shadowMap(scene); !err.empty()) return Result<std::size_t>::failure(err);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, rs.width, rs.height);
    glClearColor(rs.background.r, rs.background.g, rs.background.b, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glCullFace(GL_BACK);
    glEnable(GL_CULL_FACE);
    // Multisampled, the frame is drawn upside down (GL's row 0 is then the image's top row): GL
    // places the standard sample pattern in its y-up window space, the engine in the image's
    // y-down one, as D3D and Vulkan do, and drawn the right way up llvmpipe's samples are the
    // engine's mirrored (shapes.json, 320x180, 4 samples: 332 pixels over the CLI test's fuzz
    // against 0 flipped). The flip mirrors the winding, so the front face turns with it.
    const bool yDown = targetSamples > 1;
    glFrontFace(yDown ? GL_CW : GL_CCW);
    glActiveTexture(GL_TEXTURE0);
    if (rs.filter == Filter::Anisotropic) setAnisotropy(rs.maxAnisotropy);
    glBindSampler(0, samplers[std::clamp(int(rs.filter), 0, 3)]);
    glBindSampler(kNormalMapUnit, samplers[std::clamp(int(rs.filter), 0, 3)]);  // sampled like the albedo (CONTRACT §3)
    if (scene.light.shadows) {
        glActiveTexture(GL_TEXTURE0 + kShadowUnit);
        glBindTexture(GL_TEXTURE_CUBE_MAP, shadowCube);
        glActiveTexture(GL_TEXTURE0 + kShadowPyramidUnit);
        glBindTexture(GL_TEXTURE_BUFFER, scene.light.radius > 0 ? shadowPyramidTexture : 0);
        glActiveTexture(GL_TEXTURE0);
    }
    const ShadowSettings& shadow = rs.shadow;

    const glm::mat4 clipFromWorldM = clipFromWorld(scene.camera, rs.width, rs.height);
    const Frustum frustum(clipFromWorldM);
    const glm::vec3 eye = scene.camera.position;
    const glm::vec3 radiance = scene.light.color * scene.light.intensity;
    std::size_t trianglesIn = 0;
    const Program* current = nullptr;
    GLuint boundTexture = 0, boundNormalMap = 0, boundHeightMap = 0;
    bool culling = true, clockwise = yDown;
    const glm::mat4 flip = yDown ? glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, -1, 0, 0), glm::vec4(0, 0, 1, 0),
                                             glm::vec4(0, 0, 0, 1))
                                 : glm::mat4(1.0f);
    // One draw call: an object, or one part of a mesh object's level.
    const auto draw = [&](const Object& o, const Program& p, TexCode tex, GLuint tx, GLuint normalTx,
                          const HeightTexture* height, const GpuMesh& m, const Placement& place) {
        if (&p != current) {
            current = &p;
            glUseProgram(p.id);
            if (p.frameLit != frame) {  // a program keeps its uniforms: light and eye once a frame
                p.frameLit = frame;
                glUniform3fv(p.lightPosition, 1, glm::value_ptr(scene.light.position));
                glUniform3fv(p.lightRadiance, 1, glm::value_ptr(radiance));
                glUniform3fv(p.ambient, 1, glm::value_ptr(scene.light.ambient));
                glUniform3fv(p.eye, 1, glm::value_ptr(eye));
                if (p.shadowParams >= 0) {
                    glUniform4f(p.shadowParams, float(shadowResolution), shadow.bias, shadow.slopeBias, shadow.normalOffset);
                    glUniform1f(p.lightRadius, scene.light.radius);
                    if (p.pyramidLevels >= 0) {
                        glUniform1iv(p.pyramidOffset, 16, shadowPyramid.offset);
                        glUniform1iv(p.pyramidSide, 16, shadowPyramid.side);
                        glUniform1i(p.pyramidLevels, shadowPyramidCurrent ? shadowPyramid.levels : 0);
                        glUniform1f(p.pyramidLeast, std::isfinite(shadowPyramid.least) ? shadowPyramid.least : 0.0f);
                    }
                }
            }
        }
        const float normalSign = place.backSide ? -1.0f : 1.0f;
        const glm::mat4 clipFromObject = flip * clipFromWorldM * place.worldFromObject;
        glUniformMatrix4fv(p.clipFromObject, 1, GL_FALSE, glm::value_ptr(clipFromObject));
        glUniformMatrix4fv(p.worldFromObject, 1, GL_FALSE, glm::value_ptr(place.worldFromObject));
        glUniformMatrix3fv(p.normalFromObject, 1, GL_FALSE, glm::value_ptr(place.normalFromObject));
        glUniform1f(p.normalSign, normalSign);
        glUniform1f(p.faceSign, (place.det < 0 ? -1.0f : 1.0f) * normalSign);
        const Material& mat = o.material;
        glUniform3fv(p.materialColor, 1, glm::value_ptr(mat.color));
        glUniform4f(p.material, mat.ka, mat.kd, mat.ks, mat.shininess);
        if (tex != TexCode::None || normalTx || height)
            glUniform4f(p.texTransform, o.texture.scale.x, o.texture.scale.y, o.texture.offset.x, o.texture.offset.y);
        if (height) {
            glUniform4f(p.heightParams, float(height->width), float(height->height), float(height->levels), o.heightMap.scale);
            if (height->id != boundHeightMap) {
                glActiveTexture(GL_TEXTURE0 + kHeightMapUnit);
                glBindTexture(GL_TEXTURE_2D, boundHeightMap = height->id);
                glActiveTexture(GL_TEXTURE0);
            }
        }
        if (tex != TexCode::None && tx != boundTexture) glBindTexture(GL_TEXTURE_2D, boundTexture = tx);
        if (normalTx || height) {
            glUniform2f(p.normalMapParams, o.normalMap.strength, o.normalMap.yDown ? -1.0f : 1.0f);
            const float flipU = o.texture.scale.x < 0 ? -1.0f : 1.0f, flipV = o.texture.scale.y < 0 ? -1.0f : 1.0f;
            glUniform2f(p.tangentFlip, flipU, flipU * flipV * (place.backSide ? -1.0f : 1.0f));
            if (normalTx && normalTx != boundNormalMap) {
                glActiveTexture(GL_TEXTURE0 + kNormalMapUnit);
                glBindTexture(GL_TEXTURE_2D, boundNormalMap = normalTx);
                glActiveTexture(GL_TEXTURE0);
            }
        }
        // Closed shapes lose their back faces; a mirroring transform turns CCW-outside into CW.
        if (m.closed != culling) (culling = m.closed) ? glEnable(GL_CULL_FACE) : glDisable(GL_CULL_FACE);
        const bool cw = (place.det < 0) != yDown;
        if (m.closed && cw != clockwise) glFrontFace((clockwise = cw) ? GL_CW : GL_CCW);
        glBindVertexArray(m.vao);
        glDrawElements(GL_TRIANGLES, m.indexCount, GL_UNSIGNED_INT, nullptr);
    };
    const View view = viewOf(scene);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        Draw& d = draws[i];
        Tessellation t = tessellation.objects[i];
        if (const std::vector<GpuMesh>* cut = displacedMeshes(scene, i, view)) {  // the engine's cut, part by part
            for (const GpuMesh& m : *cut) trianglesIn += m.triangles;
            const Placement place = placeObject(o, frustum, eye);
            if (!place.visible) continue;
            if (o.shape != Shape::Mesh) {
                draw(o, litWhole[i] ? *d.litWhole : *d.program, d.tex, d.texture, d.normalMap, d.heightMap, cut->front(), place);
                continue;
            }
            const std::vector<ModelPart>& parts = o.model->levels[0].parts;
            for (std::size_t k = 0; k < parts.size() && k < cut->size(); ++k) {
                const Draw::Part& pd = d.parts[parts[k].material];
                draw(pd.object, *pd.program, pd.tex, pd.texture, pd.normalMap, pd.heightMap, (*cut)[k], place);
            }
            continue;
        }
        if (o.shape == Shape::Mesh) {  // the level the engine draws, one call a material part
            if (!o.model) continue;
            const ModelLevel& level = o.model->levels[std::min(std::size_t(std::max(0, t.segments)), o.model->levels.size() - 1)];
            trianglesIn += level.triangles;
            const Placement place = placeObject(o, frustum, eye);
            if (!place.visible) continue;
            for (const ModelPart& part : level.parts) {
                const Draw::Part& pd = d.parts[part.material];
                draw(pd.object, *pd.program, pd.tex, pd.texture, pd.normalMap, pd.heightMap, partMesh(part.mesh), place);
            }
            continue;
        }
        t.segments = std::min(t.segments, maxSegments(o.shape));  // as the engine caps it
        if (!d.mesh || !(t == d.tessellation)) {
            d.mesh = &mesh(o.shape, t);
            d.tessellation = t;
        }
        const GpuMesh& m = *d.mesh;
        trianglesIn += m.triangles;
        const Placement place = placeObject(o, frustum, eye);
        if (!place.visible) continue;  // degenerate or off screen, as the engine skips it
        draw(o, litWhole[i] ? *d.litWhole : *d.program, d.tex, d.texture, d.normalMap, d.heightMap, m, place);
    }
    glBindVertexArray(0);
    displaced.trim(scene.objects.size());
    if (targetSamples > 1) {  // the samples averaged into the single-sample buffer, which is read
        glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
        glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFbo);
        glBlitFramebuffer(0, 0, targetWidth, targetHeight, 0, 0, targetWidth, targetHeight, GL_COLOR_BUFFER_BIT, GL_NEAREST);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo);
    }
    pixels.resize(std::size_t(targetWidth) * targetHeight * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, targetWidth, targetHeight, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());  // waits for the frame
    if (const GLenum e = glGetError(); e != GL_NO_ERROR)
        return Result<std::size_t>::failure("GL error 0x" + std::to_string(unsigned(e)) + " while drawing");
    return trianglesIn;
}

// The last frame read back, row 0 on top: GL's first row is the bottom one, the engine's and a
// PNG's the top one (except multisampled, drawn upside down: see drawFrame).
Image GlBench::Impl::lastFrame() const {
    Image image(targetWidth, targetHeight);
    const std::size_t stride = std::size_t(targetWidth) * 4;
    for (int y = 0; y < targetHeight; ++y) {
        const int row = targetSamples > 1 ? y : targetHeight - 1 - y;
        std::memcpy(image.rgba.data() + std::size_t(y) * stride, pixels.data() + std::size_t(row) * stride, stride);
    }
    return image;
}

GlBench::GlBench(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GlBench::~GlBench() = default;

std::unique_ptr<GlBench> GlBench::create(std::string& error) {
    // llvmpipe mallocs and frees blocks of a few hundred kB every frame (its scenes, the draw
    // module's vertices). glibc serves a block that size with mmap, or shrinks the heap after it,
    // until a larger free has raised its threshold, so each frame faulted its pages in again: a
    // third of the submitting thread's time, and the reason llvmpipe ran 3-4x faster inside
    // `texview study` (the engine's buffers had raised the threshold) and on textured scenes
    // (the texture's upload had) than on untextured ones (docs/llvmpipe.md, issue 20). Fixed
    // thresholds keep those blocks in the heap from the first frame, in every process alike.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    glfwSetErrorCallback(onGlfwError);
    if (!glfwInit()) {
        error = "gl: cannot initialise GLFW (" + g_glfwError + "); is DISPLAY set? try xvfb-run -a";
        return nullptr;
    }
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window = glfwCreateWindow(16, 16, "texview gl bench", nullptr, nullptr);
    if (!window) {
        error = "gl: cannot create an OpenGL 3.3 core context (" + g_glfwError + ")";
        glfwTerminate();
        return nullptr;
    }
    glfwMakeContextCurrent(window);
    glfwSwapInterval(0);

    auto impl = std::make_unique<Impl>();
    impl->window = window;
    glGenSamplers(4, impl->samplers);
    // Anisotropic: trilinear mip filtering with GL_TEXTURE_MAX_ANISOTROPY set to the scene's
    // render.max_anisotropy (GL 4.6 core, and EXT/ARB_texture_filter_anisotropic on this 3.3 context).
    const GLint minFilter[4] = {GL_NEAREST, GL_LINEAR, GL_LINEAR_MIPMAP_LINEAR, GL_LINEAR_MIPMAP_LINEAR};  // Filter order
    const GLint magFilter[4] = {GL_NEAREST, GL_LINEAR, GL_LINEAR, GL_LINEAR};
    if (glfwExtensionSupported("GL_EXT_texture_filter_anisotropic") || glfwExtensionSupported("GL_ARB_texture_filter_anisotropic"))
        glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY, &impl->maxAnisotropy);
    for (int i = 0; i < 4; ++i) {
        glSamplerParameteri(impl->samplers[i], GL_TEXTURE_MIN_FILTER, minFilter[i]);
        glSamplerParameteri(impl->samplers[i], GL_TEXTURE_MAG_FILTER, magFilter[i]);
        glSamplerParameteri(impl->samplers[i], GL_TEXTURE_WRAP_S, GL_REPEAT);
        glSamplerParameteri(impl->samplers[i], GL_TEXTURE_WRAP_T, GL_REPEAT);
    }
    static_assert(int(Filter::Nearest) == 0 && int(Filter::Bilinear) == 1 && int(Filter::Trilinear) == 2 &&
                  int(Filter::Anisotropic) == 3);
    return std::unique_ptr<GlBench>(new GlBench(std::move(impl)));
}

std::string GlBench::renderer() const {
    const GLubyte* name = glGetString(GL_RENDERER);
    return name ? reinterpret_cast<const char*>(name) : "unknown";
}

std::vector<std::string> GlBench::takeMessages() {
    std::vector<std::string> out;
    out.swap(impl_->messages);
    return out;
}

Result<GlFrameTimes> GlBench::bench(const Scene& sceneIn, int frames, const CameraPath* path, Image* lastFrame) {
    Scene scene = sceneIn;
    // render.shadow.resolution "auto": the resolution the engine's first frame of this view draws
    // (texview/shadow_fit.h), kept for the whole run (a camera path does not refit it here).
    scene.render.shadow.resolution = shadowResolutionFor(scene, viewOf(scene));
    const RenderSettings& rs = scene.render;
    if (rs.debug != DebugView::None) impl_->warnOnce("gl: debug views are not drawn (the shaded image is)");
    if (rs.texcoords != TexCoordMode::Perspective)
        impl_->warnOnce(std::string("gl: render.texcoords ") + toString(rs.texcoords) +
                        " is not drawn (GL interpolates perspective-correctly)");
    const Camera base = scene.camera;
    if (std::string err = impl_->resizeTarget(rs.width, rs.height, rs.msaa); !err.empty())
        return Result<GlFrameTimes>::failure(err);
    if (std::string err = impl_->prepare(scene); !err.empty()) return Result<GlFrameTimes>::failure(err);
    GlFrameTimes out;
    for (int i = -3; i < frames; ++i) {
        if (path) {
            const double t = frames > 1 ? std::max(0, i) * pathDuration(*path) / (frames - 1) : 0.0;
            scene.camera = cameraAt(*path, t, base);
        }
        const auto t0 = Clock::now();
        Result<std::size_t> drawn = impl_->drawFrame(scene);
        const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        if (!drawn) return Result<GlFrameTimes>::failure(drawn.error());
        out.trianglesIn = *drawn;
        if (i >= 0) out.frameMs.push_back(ms);
    }
    if (lastFrame) *lastFrame = impl_->lastFrame();
    if (scene.light.shadows) out.shadowResolution = impl_->shadowResolution;
    out.inputErrors.swap(impl_->inputErrors);
    return out;
}

// ---- LP_NUM_THREADS and the bench subcommand ------------------------------------------------

void setLlvmpipeThreads(int threads) {
    if (threads > 0) setenv("LP_NUM_THREADS", std::to_string(threads).c_str(), 1);
}

int llvmpipeThreads() {
    const char* v = std::getenv("LP_NUM_THREADS");
    return v && *v ? std::max(0, std::atoi(v)) : -1;
}

std::string llvmpipeThreadsJson() {
    const int n = llvmpipeThreads();
    return n >= 0 ? std::to_string(n) : "\"default\"";
}

int runGlBench(const std::string& scenePath, int frames, int threads, const std::string& pathFile,
               const std::vector<std::string>& sets, const std::string& outPng) {
    const auto fail = [](const std::string& message, int status) {
        std::fprintf(stderr, "texview: %s\n", message.c_str());
        return status;
    };
    Result<Scene> scene = openSceneOrModel(scenePath, sets);
    if (!scene) return fail(scene.error(), 2);
    std::optional<CameraPath> path;
    if (!pathFile.empty()) {
        Result<CameraPath> p = loadCameraPath(pathFile);
        if (!p) return fail(p.error(), 2);
        path = *p;
    }
    // --threads wins; otherwise render.threads; 0 leaves llvmpipe's own choice (all CPUs).
    setLlvmpipeThreads(threads >= 0 ? threads : scene->render.threads);

    std::string error;
    std::unique_ptr<GlBench> gl = GlBench::create(error);
    if (!gl) return fail(error, 1);
    Image last;
    Result<GlFrameTimes> r = gl->bench(*scene, frames, path ? &*path : nullptr, outPng.empty() ? nullptr : &last);
    for (const std::string& m : gl->takeMessages()) std::fprintf(stderr, "texview: warning: %s\n", m.c_str());
    if (!r) return fail(r.error(), 1);
    if (!r->inputErrors.empty()) {  // timings of a placeholder frame would mislead
        for (const std::string& m : r->inputErrors) fail(scenePath + ": " + m, 2);
        return 2;
    }
    if (!outPng.empty())
        if (std::string err = writePng(outPng, last); !err.empty()) return fail(err, 2);

    const std::vector<double>& t = r->frameMs;
    const auto [mn, mx] = std::minmax_element(t.begin(), t.end());
    const double mean = std::accumulate(t.begin(), t.end(), 0.0) / double(t.size());
    std::printf("{\"scene\": \"%s\", \"frames\": %d, \"median_ms\": %.3f, \"min_ms\": %.3f, \"max_ms\": %.3f, "
                "\"mean_ms\": %.3f, \"triangles_in\": %zu, \"threads\": %s, \"width\": %d, \"height\": %d, "
                "\"msaa\": %d, \"renderer\": \"%s\"%s}\n",
                jsonEscape(scenePath).c_str(), frames, median(t), *mn, *mx, mean, r->trianglesIn,
                llvmpipeThreadsJson().c_str(), scene->render.width, scene->render.height, scene->render.msaa,
                jsonEscape(gl->renderer()).c_str(),
                r->shadowResolution > 0 ? (", \"shadow_resolution\": " + std::to_string(r->shadowResolution)).c_str() : "");
    return 0;
}

}  // namespace texview::app
