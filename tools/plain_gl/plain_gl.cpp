// plain_gl: the check on `texview bench --gl` (issue 20). A plain OpenGL 3.3 program, written as a
// competent GL programmer would draw a texview scene on llvmpipe and nothing more: one static VBO
// and IBO per mesh, one program per texture mapping, per-object uniforms (matrices, material),
// lighting in the vertex shader for Gouraud, the texture bound only when it changes, face
// culling, and a glReadPixels of every frame. It shares no GL code with app/bench/glbench.cpp,
// so a slow peer cannot hide in code both use; it takes the scene, the meshes and the object
// placement from the engine, so it draws the same frame.
//
//   plain_gl SCENE.json [--frames N] [-o OUT.png] [--set PATH=VALUE ...]
// prints {"median_ms": ..., "min_ms": ..., "frames": N} after 3 unmeasured frames. Draws image
// textures with every projection; procedural textures and bump mapping draw untextured, flat
// shading draws as Gouraud (the study scenes, default.json, shapes and projections need neither).
#include <texview/camera.h>
#include <texview/image.h>
#include <texview/mesh.h>
#include <texview/scene.h>
#include <texview/shadow_pyramid.h>
#include <texview/shadow_fit.h>
#include <texview/texture.h>

#include "stats.h"

#include <GLFW/glfw3.h>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>


namespace {

using namespace texview;

// Both stages: the uniforms and SPEC §3 Blinn-Phong (with SHADOWS the diffuse term leaves out
// the ambient one, which the shadow does not scale).
const char* kLight = R"(
uniform vec3 lightPos, radiance, ambient, eye, color;
uniform vec4 k;               // ka, kd, ks, shininess
uniform vec4 uvTransform;     // scale, offset
#if defined(NORMAL_MAP) || defined(HEIGHT)
#define PHONG
#define FRAME
#endif
void light(vec3 p, vec3 n, out vec3 diffuse, out vec3 specular) {
    vec3 l = normalize(lightPos - p);
    float nl = dot(n, l);
#ifdef SHADOWS
    diffuse = k.y * max(nl, 0.0) * radiance;
#else
    diffuse = k.x * ambient + k.y * max(nl, 0.0) * radiance;
#endif
    specular = vec3(0.0);
    if (nl > 0.0) {
        float nh = max(dot(n, normalize(l + normalize(eye - p))), 0.0);
        specular = k.z * (k.w > 0.0 ? pow(nh, k.w) : 1.0) * radiance;
    }
}
)";

const char* kVertex = R"(
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec2 uv;
layout(location = 3) in vec4 tangent;
uniform mat4 mvp, model;
uniform mat3 normalMatrix;
uniform float normalSign;
out vec2 vUv;
out vec3 vObject;
#if defined(PHONG) || defined(SHADOWS)
out vec3 vWorld, vNormal;
#endif
#ifdef FRAME
out vec4 vTangent;
#endif
#ifndef PHONG
out vec3 vDiffuse, vSpecular;
#endif
void main() {
    gl_Position = mvp * vec4(position, 1.0);
    vec3 world = (model * vec4(position, 1.0)).xyz;
    vec3 n = normalize(normalMatrix * normal) * normalSign;
    vUv = uv * uvTransform.xy + uvTransform.zw;
    vObject = position;
#if defined(PHONG) || defined(SHADOWS)
    vWorld = world;
    vNormal = n;
#endif
#ifdef FRAME
    vTangent = vec4(mat3(model) * tangent.xyz, tangent.w);
#endif
#ifndef PHONG
    light(world, n, vDiffuse, vSpecular);
    vDiffuse *= color;
#endif
}
)";

// SPEC §9 by the cube map of CONTRACT §2 and docs/scene-format.md "Shadows": the lookup point
// moved along N by the normal offset; taps stepped along the lookup face's s and t axes (GL's
// cube-map table, so taps past an edge read the neighbouring face), each compared with the
// point's distance along its own face's axis less the bias; KERNEL x KERNEL of them, 16 rotated
// Poisson ones (POISSON), or PCSS's blocker search and penumbra-wide kernel (PCSS).
const char* kShadowLookup = R"(
#ifdef SHADOWS
uniform samplerCube shadowCube;   // depth: major-axis distance / far
uniform vec4 shadowSet;           // resolution, bias, slope bias, normal offset (texels)
uniform float shadowFar, lightRadius;
vec3 q, stepS, stepT;
float biasTexels;
bool lit(vec2 o, out float depth) {
    vec3 dir = q + o.x * stepS + o.y * stepT, a = abs(dir);
    float z = a.x >= a.y && a.x >= a.z ? q.x * sign(dir.x) : (a.y >= a.z ? q.y * sign(dir.y) : q.z * sign(dir.z));
    depth = texture(shadowCube, dir).r * shadowFar;
    return depth >= z - (2.0 * z / shadowSet.x) * biasTexels;
}
#if defined(PCSS) && !defined(POISSON)
// PCSS's taps: the 7 x 7 grid's points within the disc i^2 + j^2 <= 10 (a search steps them by
// its half-width / 3, the filter by hp sqrt(pi / 37)).
const vec2 kDisc[37] = vec2[37](
    vec2(-1, -3), vec2(0, -3), vec2(1, -3), vec2(-2, -2), vec2(-1, -2), vec2(0, -2), vec2(1, -2),
    vec2(2, -2), vec2(-3, -1), vec2(-2, -1), vec2(-1, -1), vec2(0, -1), vec2(1, -1), vec2(2, -1),
    vec2(3, -1), vec2(-3, 0), vec2(-2, 0), vec2(-1, 0), vec2(0, 0), vec2(1, 0), vec2(2, 0), vec2(3, 0),
    vec2(-3, 1), vec2(-2, 1), vec2(-1, 1), vec2(0, 1), vec2(1, 1), vec2(2, 1), vec2(3, 1), vec2(-2, 2),
    vec2(-1, 2), vec2(0, 2), vec2(1, 2), vec2(2, 2), vec2(-1, 3), vec2(0, 3), vec2(1, 3));
#endif
#if defined(PCSS)
// The map's min/max pyramid (texview/shadow_pyramid.h) in a buffer texture, the engine's layout:
// level l, face f, texel (i, j) at pyramidOffset[l] + (f side + j) side + i; depths / far.
uniform samplerBuffer pyramid;
uniform int pyramidOffset[16];
uniform int pyramidSide[16];
uniform int pyramidLevels;
uniform float pyramidLeast;   // the map's nearest caster, / far
#endif
vec2 tapOffset(int n, float size, float angle) {
#if defined(POISSON)
    const vec2 disc[16] = vec2[16](vec2(-0.4837, -0.6527), vec2(0.7041, 0.6416), vec2(-0.6455, 0.6842),
        vec2(0.6423, -0.7228), vec2(0.0476, 0.0224), vec2(-0.8964, -0.0302), vec2(0.8581, -0.0762),
        vec2(0.0371, 0.8788), vec2(0.0995, -0.6562), vec2(-0.4281, 0.2299), vec2(0.2535, 0.4319),
        vec2(0.4132, -0.2463), vec2(-0.2674, -0.3154), vec2(-0.1668, -0.9463), vec2(-0.1398, 0.5079),
        vec2(0.6360, 0.2455));
    vec2 v = disc[n];
    return vec2(cos(angle) * v.x - sin(angle) * v.y, sin(angle) * v.x + cos(angle) * v.y) * size;
#elif defined(PCSS)
    return kDisc[n] * size;
#else
    return vec2(n % KERNEL - KERNEL / 2, n / KERNEL - KERNEL / 2);
#endif
}
#if defined(POISSON)
const int kTaps = 16;
#elif defined(PCSS)
const int kTaps = 37;
#else
const int kTaps = KERNEL * KERNEL;
#endif
float visibility(vec3 p, vec3 n) {
    float res = shadowSet.x;
    vec3 a = abs(p - lightPos);
    q = p + n * (shadowSet.w * 2.0 * max(a.x, max(a.y, a.z)) / res) - lightPos;
    a = abs(q);
    bool xMajor = a.x >= a.y && a.x >= a.z, yMajor = !xMajor && a.y >= a.z;
    float ma = xMajor ? a.x : yMajor ? a.y : a.z;
    int face = xMajor ? (q.x > 0.0 ? 0 : 1) : yMajor ? (q.y > 0.0 ? 2 : 3) : (q.z > 0.0 ? 4 : 5);
    vec3 s = xMajor ? vec3(0.0, 0.0, -sign(q.x)) : yMajor ? vec3(1.0, 0.0, 0.0) : vec3(sign(q.z), 0.0, 0.0);
    vec3 t = yMajor ? vec3(0.0, 0.0, sign(q.y)) : vec3(0.0, -1.0, 0.0);
    stepS = s * (2.0 * ma / res);
    stepT = t * (2.0 * ma / res);
    float c = max(dot(n, normalize(lightPos - p)), 1e-4);
    biasTexels = shadowSet.y + shadowSet.z * min(sqrt(max(1.0 - c * c, 0.0)) / c, 10.0);
    float angle = 0.0;
#if defined(POISSON)
    uint ti = uint(clamp(floor((dot(q, s) / ma + 1.0) * 0.5 * res), 0.0, res - 1.0));
    uint tj = uint(clamp(floor((dot(q, t) / ma + 1.0) * 0.5 * res), 0.0, res - 1.0));
    angle = 6.283185307179586 * float(((ti * 73856093u) ^ (tj * 19349663u) ^ (uint(face) * 83492791u)) % 1024u) / 1024.0;
#endif
    float depth, size = float(KERNEL) * 0.5;
#if defined(PCSS)
    // PCSS (docs/scene-format.md): a blocker at depth z reaches reach(z) = r0 (ma - z) / z texels.
#if defined(POISSON)
    const float searchStep = 1.0, filterStep = 1.0;
#else
    const float searchStep = 1.0 / 3.0, filterStep = 0.2913896;
#endif
    float r0 = 0.5 * res * lightRadius / ma;
    float search = 1.5 * res * lightRadius / ma, found = 0.0, sum = 0.0, zn = pyramidLeast * shadowFar;
    if (pyramidLevels > 0 && zn > 0.0) search = min(search, r0 * (ma - zn) / zn);
    search = clamp(search, 1.0, res / 8.0);
    float sc = dot(q, s), tc = dot(q, t), texel = 2.0 * ma / res, cut = ma - texel * biasTexels;
    float e = search * texel;
    if (pyramidLevels > 0 && abs(sc - e) < ma && abs(sc + e) < ma && abs(tc - e) < ma && abs(tc + e) < ma) {
        for (int pass = 0; pass < 2; ++pass) {
            e = search * texel;
            ivec4 ij = ivec4(clamp(floor((vec4(sc - e, sc + e, tc - e, tc + e) / ma + 1.0) * 0.5 * res), 0.0, res - 1.0));
            int span = max(ij.y - ij.x, ij.w - ij.z), l = 1;
            while (l < pyramidLevels && (1 << l) <= span) ++l;
            int side = pyramidSide[l], base = pyramidOffset[l] + face * side * side;
            float lo = 1e30, hi = -1e30;
            for (int c = 0; c < 4; ++c) {
                vec2 m = texelFetch(pyramid, base + ((c < 2 ? ij.z : ij.w) >> l) * side + ((c % 2 == 0 ? ij.x : ij.y) >> l)).rg * shadowFar;
                lo = min(lo, m.x);
                hi = max(hi, m.y);
            }
            if (lo >= cut) return 1.0;
            if (hi < cut) return 0.0;
            search = min(search, max(1.0, r0 * (ma - lo) / lo));
        }
        // The cells one level finer (at most 3 x 3): lit where none can hold a blocker within
        // its reach (the cell's nearest point, less half a texel).
        e = search * texel;
        ivec4 ij = ivec4(clamp(floor((vec4(sc - e, sc + e, tc - e, tc + e) / ma + 1.0) * 0.5 * res), 0.0, res - 1.0));
        int span = max(ij.y - ij.x, ij.w - ij.z), l = 1;
        while (l < pyramidLevels && (1 << l) <= span) ++l;
        l = max(1, l - 1);
        int side = pyramidSide[l], base = pyramidOffset[l] + face * side * side;
        vec2 at = (vec2(sc, tc) / ma + 1.0) * 0.5 * res;
        float cell = float(1 << l);
        bool reaches = false;
        for (int y = ij.z >> l; y <= ij.w >> l; ++y)
            for (int x = ij.x >> l; x <= ij.y >> l; ++x) {
                float zc = texelFetch(pyramid, base + y * side + x).r * shadowFar;
                vec2 gap = max(vec2(0.0), max(vec2(x, y) * cell - at, at - vec2(x + 1, y + 1) * cell));
                if (zc < cut && zc * (max(0.0, length(gap) - 0.5) + r0) <= r0 * ma) reaches = true;
            }
        if (!reaches) return 1.0;
    }
    for (int k = 0; k < kTaps; ++k) {
        vec2 o = tapOffset(k, search * searchStep, angle);
        if (!lit(o, depth) && depth * (length(o) + r0) <= r0 * ma) { found += 1.0; sum += depth; }
    }
    if (found == 0.0) return 1.0;
    float zb = sum / found;
    size = clamp(r0 * (ma - zb) / zb, 0.5, search) * filterStep;
#endif
    float count = 0.0;
    for (int k = 0; k < kTaps; ++k)
        if (lit(tapOffset(k, size, angle), depth)) count += 1.0;
    return count / float(kTaps);
}
#endif
)";

// The shadow pass: six 90-degree faces, depth written as major-axis distance / far.
const char* kDepthVertex = R"(
layout(location = 0) in vec3 position;
uniform mat4 mvp, model;
out vec3 vFromLight;
uniform vec3 lightPos;
void main() {
    gl_Position = mvp * vec4(position, 1.0);
    vFromLight = (model * vec4(position, 1.0)).xyz - lightPos;
}
)";
const char* kDepthFragment = R"(
in vec3 vFromLight;
uniform vec3 axis;
uniform float far;
void main() { gl_FragDepth = dot(vFromLight, axis) / far; }
)";

const char* kFragment = R"(
in vec2 vUv;
in vec3 vObject;
#if defined(PHONG) || defined(SHADOWS)
in vec3 vWorld, vNormal;
#endif
#ifdef FRAME
in vec4 vTangent;
uniform sampler2D normalMap;
uniform vec4 normalSet;   // strength, y sign, t's sign (u mirrored by the texture scale), B's sign (u or v mirrored, a back)
#endif
#ifdef HEIGHT
uniform sampler2D heightMap;   // g, float, its mip chain
uniform vec4 heightSet;        // W, H, levels, scale
uniform mat4 model;
#endif
#ifndef PHONG
in vec3 vDiffuse, vSpecular;
#endif
uniform sampler2D albedo;
out vec4 fragColor;
void main() {
    vec3 texel = vec3(1.0);
#if defined(TEX_UV)
    texel = texture(albedo, vUv).rgb;
#elif defined(TEX_PROJECTED)
    vec3 p = vObject;
#if PROJECTION == 1
    vec2 raw = vec2(p.x + 1.0, p.y + 1.0) * 0.5;
#elif PROJECTION == 2
    vec2 raw = vec2(atan(p.y, p.x) * 0.15915494 + 0.5, (p.z + 1.0) * 0.5);
#else
    float r = length(p);
    vec2 raw = vec2(atan(p.y, p.x) * 0.15915494 + 0.5, acos(r > 0.0 ? clamp(p.z / r, -1.0, 1.0) : 0.0) * 0.31830989);
#endif
    vec2 dx = dFdx(raw), dy = dFdy(raw);
#if PROJECTION != 1
    dx.x -= round(dx.x);
    dy.x -= round(dy.x);
#endif
    texel = textureGrad(albedo, raw * uvTransform.xy + uvTransform.zw, dx * uvTransform.xy, dy * uvTransform.xy).rgb;
#endif
#ifdef PHONG
    vec3 diffuse, specular, nrm = normalize(vNormal), lit = nrm;
#ifdef FRAME
    vec3 tu = normalize(vTangent.xyz * normalSet.z - nrm * dot(nrm, vTangent.xyz * normalSet.z));
    float sg = vTangent.w * normalSet.w;
    vec3 bv = sg * cross(nrm, tu);
    vec2 uv = vUv, gx = dFdx(vUv), gy = dFdy(vUv);
#endif
#ifdef HEIGHT
    // SPEC §8 (docs/scene-format.md): the triangle's |dP/du|, |dP/dv| and world height of g = 1,
    // the footprint's level; HEIGHT 2 marches the view ray first (POM, secant refinement).
    vec3 px = dFdx(vWorld), py = dFdy(vWorld), fn = cross(px, py);
    float jac = gx.x * gy.y - gy.x * gx.y;
    float lenU = length(px * gy.y - py * gx.y) / abs(jac), lenV = length(py * gx.x - px * gy.x) / abs(jac);
    mat3 m3 = mat3(model);
    float hh = heightSet.w * length(m3 * normalize(transpose(m3) * fn));
    float lod = clamp(log2(max(length(gx * heightSet.xy), length(gy * heightSet.xy))), 0.0, heightSet.z - 1.0);
    if (jac != 0.0 && lenU > 0.0 && lenV > 0.0 && dot(fn, fn) > 0.0) {
#if HEIGHT == 2
        vec3 vv = normalize(eye - vWorld);
        float vz = max(dot(vv, nrm), 0.05);
        vec2 delta = vec2(dot(vv, tu) / vz * hh / lenU, dot(vv, bv) / vz * hh / lenV);
        vec2 wl = max(vec2(1.0), floor(heightSet.xy / exp2(floor(lod))));
        int n = int(clamp(ceil(length(delta * wl)), 2.0, 64.0));
        vec2 lastUv = uv + delta, found = lastUv;
        float level = floor(lod);   // the march reads the step's own level alone
        float lastD = 1.0 - textureLod(heightMap, lastUv, level).r;
        for (int i = 1; i <= n && lastD > 0.0; ++i) {
            float si = 1.0 - float(i) / float(n);
            vec2 ui = uv + si * delta;
            float di = si - textureLod(heightMap, ui, level).r;
            if (di <= 0.0) {
                found = lastUv + lastD / (lastD - di) * (ui - lastUv);
                break;
            }
            lastUv = ui;
            lastD = di;
        }
        uv = found;
#if defined(TEX_UV)
        texel = textureGrad(albedo, uv, gx, gy).rgb;
#endif
#endif
        float l0 = floor(lod), l1 = min(l0 + 1.0, heightSet.z - 1.0), fr = lod - l0;
        vec2 grad = vec2(0.0);
        for (int k = 0; k < 2; ++k) {
            float l = k == 0 ? l0 : l1;
            vec2 sz = max(vec2(1.0), floor(heightSet.xy / exp2(l)));
            vec2 du = vec2(1.0 / sz.x, 0.0), dv = vec2(0.0, 1.0 / sz.y);
            grad += vec2((textureLod(heightMap, uv + du, l).r - textureLod(heightMap, uv - du, l).r) * sz.x,
                         (textureLod(heightMap, uv + dv, l).r - textureLod(heightMap, uv - dv, l).r) * sz.y) *
                    (0.5 * (k == 0 ? 1.0 - fr : fr));
        }
        lit = normalize(nrm - hh * grad.x / lenU * tu - hh * grad.y / lenV * bv);
        tu = normalize(tu - lit * dot(lit, tu));
        bv = sg * cross(lit, tu);
    }
#endif
#ifdef NORMAL_MAP
    vec3 m = textureGrad(normalMap, uv, gx, gy).rgb * 2.0 - 1.0;
    m = vec3(m.x * normalSet.x, m.y * normalSet.x * normalSet.y, m.z);
    m = dot(m, m) > 0.0 ? normalize(m) : vec3(0.0, 0.0, 1.0);
    lit = normalize(m.x * tu + m.y * bv + m.z * lit);
#endif
    light(vWorld, lit, diffuse, specular);
#ifdef SHADOWS
    float v = visibility(vWorld, nrm);
    diffuse = k.x * ambient + v * diffuse;
    specular *= v;
#endif
    fragColor = vec4(clamp(texel * color * diffuse + specular, 0.0, 1.0), 1.0);
#elif defined(SHADOWS)
    float v = visibility(vWorld, normalize(vNormal));
    fragColor = vec4(clamp(texel * (k.x * ambient * color + v * vDiffuse) + v * vSpecular, 0.0, 1.0), 1.0);
#else
    fragColor = vec4(clamp(texel * vDiffuse + vSpecular, 0.0, 1.0), 1.0);
#endif
}
)";

struct Program {
    GLuint id = 0;
    GLint mvp, model, normalMatrix, normalSign, lightPos, radiance, ambient, eye, color, k, uvTransform;
    GLint shadowSet, shadowFar, lightRadius, normalSet, heightSet;
    GLint pyramidOffset, pyramidSide, pyramidLevels, pyramidLeast;
};

GLuint compile(GLenum type, const std::string& source) {
    GLuint s = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(s, 1, &text, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[2048] = {};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        std::fprintf(stderr, "plain_gl: shader: %s\n", log);
        std::exit(1);
    }
    return s;
}

GLuint link(const std::string& vertex, const std::string& fragment) {
    GLuint id = glCreateProgram();
    GLuint vs = compile(GL_VERTEX_SHADER, vertex), fs = compile(GL_FRAGMENT_SHADER, fragment);
    glAttachShader(id, vs);
    glAttachShader(id, fs);
    glLinkProgram(id);
    glDeleteShader(vs);
    glDeleteShader(fs);
    return id;
}

// tex: 0 none, 1 uv, 2 planar, 3 cylindrical, 4 spherical; kernel: 0 no shadows, else PCF's width
Program makeProgram(bool phong, int tex, int kernel, ShadowFilter filter, bool pcss, bool normalMap, int height) {
    std::string prefix = "#version 330 core\n";
    if (phong) prefix += "#define PHONG\n";
    if (tex == 1) prefix += "#define TEX_UV\n";
    if (tex >= 2) prefix += "#define TEX_PROJECTED\n#define PROJECTION " + std::to_string(tex - 1) + "\n";
    if (kernel) prefix += "#define SHADOWS\n#define KERNEL " + std::to_string(kernel) + "\n";
    if (kernel && filter == ShadowFilter::Poisson) prefix += "#define POISSON\n";
    if (kernel && pcss) prefix += "#define PCSS\n";
    if (normalMap) prefix += "#define NORMAL_MAP\n";
    if (height) prefix += "#define HEIGHT " + std::to_string(height) + "\n";
    prefix += kLight;
    Program p;
    p.id = link(prefix + kVertex, prefix + kShadowLookup + kFragment);
    const auto at = [&](const char* n) { return glGetUniformLocation(p.id, n); };
    p.mvp = at("mvp"), p.model = at("model"), p.normalMatrix = at("normalMatrix"), p.normalSign = at("normalSign");
    p.lightPos = at("lightPos"), p.radiance = at("radiance"), p.ambient = at("ambient"), p.eye = at("eye");
    p.color = at("color"), p.k = at("k"), p.uvTransform = at("uvTransform");
    p.shadowSet = at("shadowSet"), p.shadowFar = at("shadowFar"), p.lightRadius = at("lightRadius"), p.normalSet = at("normalSet"), p.heightSet = at("heightSet");
    p.pyramidOffset = at("pyramidOffset"), p.pyramidSide = at("pyramidSide"), p.pyramidLevels = at("pyramidLevels"), p.pyramidLeast = at("pyramidLeast");
    glUseProgram(p.id);
    glUniform1i(at("shadowCube"), 1);
    glUniform1i(at("normalMap"), 2);
    glUniform1i(at("heightMap"), 3);
    glUniform1i(at("pyramid"), 4);
    return p;
}

struct GpuMesh {
    GLuint vao = 0;
    GLsizei count = 0;
};

GpuMesh upload(const Mesh& m) {
    std::vector<float> v;
    for (std::size_t i = 0; i < m.positions.size(); ++i)
        v.insert(v.end(), {m.positions[i].x, m.positions[i].y, m.positions[i].z, m.normals[i].x, m.normals[i].y,
                           m.normals[i].z, m.uvs[i].x, m.uvs[i].y});
    GpuMesh g;
    GLuint vbo, ibo;
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
    glGenBuffers(1, &ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * 4), m.indices.data(), GL_STATIC_DRAW);
    for (int a = 0; a < 3; ++a) glEnableVertexAttribArray(a);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<void*>(0));
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<void*>(12));
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<void*>(24));
    const std::vector<glm::vec4>& tangents = m.tangents;  // the engine's (SPEC §8): xyz along dP/du, w B's sign
    GLuint tbo;
    glGenBuffers(1, &tbo);
    glBindBuffer(GL_ARRAY_BUFFER, tbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(tangents.size() * sizeof(glm::vec4)), tangents.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 16, nullptr);
    glBindVertexArray(0);
    g.count = GLsizei(m.indices.size());
    return g;
}

GLuint uploadTexture(const std::string& name, const std::string& sceneDir, Filter filter, int maxAnisotropy) {
    Image image = placeholderImage();
    if (std::string path = TextureLibrary::resolve(name, sceneDir); !path.empty())
        if (Result<Image> loaded = loadImage(path)) image = std::move(*loaded);
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    const bool mip = filter == Filter::Trilinear || filter == Filter::Anisotropic;
    if (mip) glGenerateMipmap(GL_TEXTURE_2D);
    const GLint mag = filter == Filter::Nearest ? GL_NEAREST : GL_LINEAR;
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, mip ? GL_LINEAR_MIPMAP_LINEAR : mag);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, mag);
    if (!mip) glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
    // Anisotropic: trilinear with GL_TEXTURE_MAX_ANISOTROPY, clamped by the driver (llvmpipe: 16).
    if (filter == Filter::Anisotropic) {
        GLfloat most = 1;
        glGetFloatv(GL_MAX_TEXTURE_MAX_ANISOTROPY, &most);
        glTexParameterf(GL_TEXTURE_2D, GL_TEXTURE_MAX_ANISOTROPY, std::min(float(maxAnisotropy), float(most)));
    }
    return t;
}

struct Draw {  // one visible object, everything per frame is uniforms
    const Object* object;
    const Program* program;
    GpuMesh mesh;
    int tex;
    GLuint texture;
    Placement place;
    bool closed;
    GLuint normalMap;
    GLuint heightMap = 0;
    glm::vec3 heightSize{0.0f};  // W, H, mip levels
};

}  // namespace

int main(int argc, char** argv) {
    std::string scenePath, out;
    std::vector<std::string> sets;
    int frames = 30;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc) frames = std::max(1, std::atoi(argv[++i]));
        else if (a == "-o" && i + 1 < argc) out = argv[++i];
        else if (a == "--set" && i + 1 < argc) sets.push_back(argv[++i]);
        else scenePath = a;
    }
    if (scenePath.empty()) {
        std::fprintf(stderr, "usage: plain_gl SCENE.json [--frames N] [-o OUT.png] [--set PATH=VALUE ...]\n");
        return 2;
    }
    Result<Scene> loaded = loadScene(scenePath, sets);
    if (!loaded) {
        std::fprintf(stderr, "plain_gl: %s\n", loaded.error().c_str());
        return 2;
    }
    Scene scene = *loaded;
    // "auto": the resolution the engine draws this view's map with (texview/shadow_fit.h).
    scene.render.shadow.resolution = shadowResolutionFor(scene, viewOf(scene));
    const RenderSettings& rs = scene.render;
    if (!glfwInit()) return 1;
    glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    GLFWwindow* window = glfwCreateWindow(16, 16, "plain_gl", nullptr, nullptr);
    if (!window) return 1;
    glfwMakeContextCurrent(window);

    // render.msaa > 1: multisampled colour and depth (rb[0], rb[1]), resolved each frame into a
    // single-sample colour buffer (rb[2] of resolveFbo) that glReadPixels reads.
    const int samples = rs.msaa;
    GLint mostSamples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &mostSamples);
    if (samples > 1 && samples > mostSamples) {
        std::fprintf(stderr, "plain_gl: render.msaa %d is more than this GL offers (%d)\n", samples, int(mostSamples));
        return 2;
    }
    GLuint fbo, resolveFbo = 0, rb[3];
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(3, rb);
    const auto storage = [&](GLuint buffer, GLenum format, int n) {
        glBindRenderbuffer(GL_RENDERBUFFER, buffer);
        if (n > 1) glRenderbufferStorageMultisample(GL_RENDERBUFFER, n, format, rs.width, rs.height);
        else glRenderbufferStorage(GL_RENDERBUFFER, format, rs.width, rs.height);
    };
    storage(rb[0], GL_RGBA8, samples);
    storage(rb[1], GL_DEPTH_COMPONENT24, samples);
    if (samples > 1) {
        storage(rb[2], GL_RGBA8, 1);
        glGenFramebuffers(1, &resolveFbo);
        glBindFramebuffer(GL_FRAMEBUFFER, resolveFbo);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[2]);
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);

    // Setup, once: meshes, textures, programs, and the list of what each frame draws.
    const bool phong = rs.shading == Shading::Phong;
    std::map<int, Program> programs;
    std::map<std::pair<int, Tessellation>, GpuMesh> meshes;
    std::map<std::string, GLuint> textures;
    const glm::mat4 clipFromWorldM = clipFromWorld(scene.camera, rs.width, rs.height);
    const Frustum frustum(clipFromWorldM);
    const FrameTessellation tess = tessellateFrame(scene, viewOf(scene));
    std::vector<Draw> draws;
    std::vector<std::pair<GpuMesh, glm::mat4>> casters;  // every object, on screen or not
    const int kernel = scene.light.shadows ? std::max(1, rs.shadow.kernel | 1) : 0;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        Draw d{&o, nullptr, {}, 0, 0, placeObject(o, frustum, scene.camera.position), isClosed(o.shape), 0};
        Tessellation t = tess.objects[i];
        t.segments = std::min(t.segments, maxSegments(o.shape));
        auto key = std::make_pair(int(o.shape), t);
        if (!meshes.count(key)) meshes[key] = upload(buildMesh(o.shape, t.segments, t.rows));
        d.mesh = meshes[key];
        if (kernel) {  // the shadow map's tessellation: the object's own segments, 32 for "auto"
            const Tessellation ct{std::min(o.autoSegments ? 32 : o.segments, maxSegments(o.shape)), 1};
            const auto ckey = std::make_pair(int(o.shape), ct);
            if (!meshes.count(ckey)) meshes[ckey] = upload(buildMesh(o.shape, ct.segments, ct.rows));
            casters.push_back({meshes[ckey], worldFromObject(o)});
        }
        if (!d.place.visible) continue;
        const bool normalMap = !o.normalMap.image.empty() && o.normalMap.strength > 0;
        const HeightMapDesc& hm = o.heightMap;
        const int height = hm.image.empty() || !(hm.scale > 0) || hm.mode == HeightMode::Displace ? 0 : hm.mode == HeightMode::Bump ? 1 : 2;
        if (height) {  // g as float with its box-filtered mip chain, repeating
            const std::string path = TextureLibrary::resolve(hm.image, scene.sourceDir);
            Result<HeightImage> g = loadHeightImage(path);
            if (!g) {
                std::fprintf(stderr, "plain_gl: %s: %s\n", hm.image.c_str(), g.error().c_str());
                return 2;
            }
            glGenTextures(1, &d.heightMap);
            glBindTexture(GL_TEXTURE_2D, d.heightMap);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, g->width, g->height, 0, GL_RED, GL_FLOAT, g->g.data());
            glGenerateMipmap(GL_TEXTURE_2D);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
            d.heightSize = glm::vec3(g->width, g->height, 1);
            for (int side = std::max(g->width, g->height); side > 1; side /= 2) d.heightSize.z += 1;
        }
        if (normalMap) {
            if (!textures.count(o.normalMap.image))
                textures[o.normalMap.image] = uploadTexture(o.normalMap.image, scene.sourceDir, rs.filter, rs.maxAnisotropy);
            d.normalMap = textures[o.normalMap.image];
        }
        if (rs.textures && o.texture.type == TextureType::Image) {
            d.tex = 1 + int(o.texture.projection);
            if (!textures.count(o.texture.image))
                textures[o.texture.image] = uploadTexture(o.texture.image, scene.sourceDir, rs.filter, rs.maxAnisotropy);
            d.texture = textures[o.texture.image];
        }
        // An object no shadow can reach is drawn without the lookup, as the engine lights it whole:
        // a primitive, no other bounding sphere near its way to the light, no plane across it.
        bool reachable = o.shape == Shape::Mesh;
        const glm::vec3 lp = scene.light.position;
        const auto sphere = [](const Object& x) {
            const glm::mat4 w = worldFromObject(x);
            const float grow = std::max({glm::length(glm::vec3(w[0])), glm::length(glm::vec3(w[1])), glm::length(glm::vec3(w[2]))});
            return std::make_pair(glm::vec3(w[3]), boundingRadius(x.shape) * grow * 1.01f + 1e-4f);
        };
        const auto [c, r] = sphere(o);
        for (std::size_t j = 0; kernel && j < scene.objects.size() && !reachable; ++j) {
            const Object& other = scene.objects[j];
            if (j == i || glm::determinant(glm::mat3(worldFromObject(other))) == 0) continue;
            const auto [oc, orad] = sphere(other);
            if (other.shape == Shape::Plane) {
                const glm::vec3 pn = glm::normalize(glm::inverseTranspose(glm::mat3(worldFromObject(other))) * glm::vec3(0, 0, 1));
                const float sl = glm::dot(pn, lp - oc), sd = glm::dot(pn, c - oc);
                reachable = !(sl * sd > 0 && std::fabs(sd) > r && std::fabs(sl) > scene.light.radius);
                continue;
            }
            const glm::vec3 seg = c - lp;
            const float t = glm::dot(seg, seg) > 0 ? std::clamp(glm::dot(oc - lp, seg) / glm::dot(seg, seg), 0.0f, 1.0f) : 0.0f;
            const glm::vec3 miss = oc - (lp + t * seg);
            reachable = glm::dot(miss, miss) < std::pow(orad + std::max(scene.light.radius, r), 2.0f);
        }
        const int shadowKernel = reachable ? kernel : 0;
        const int variant = d.tex + (normalMap ? 8 : 0) + 16 * height + (shadowKernel ? 64 : 0);
        if (!programs.count(variant))
            programs[variant] = makeProgram(phong, d.tex, shadowKernel, rs.shadow.filter, scene.light.radius > 0, normalMap, height);
        d.program = &programs[variant];  // std::map: the address stays
        draws.push_back(d);
    }
    const glm::vec3 radiance = scene.light.color * scene.light.intensity;
    for (auto& [tex, p] : programs) {
        glUseProgram(p.id);
        glUniform3fv(p.lightPos, 1, glm::value_ptr(scene.light.position));
        glUniform3fv(p.radiance, 1, glm::value_ptr(radiance));
        glUniform3fv(p.ambient, 1, glm::value_ptr(scene.light.ambient));
        glUniform3fv(p.eye, 1, glm::value_ptr(scene.camera.position));
    }
    if (kernel) {  // the shadow cube map, once: nothing in these frames moves the light or a caster
        const int res = rs.shadow.resolution;
        const glm::vec3 lp = scene.light.position;
        float far = 0;
        for (const Object& o : scene.objects) {
            const glm::mat4 w = worldFromObject(o);
            const float grow = std::max({glm::length(glm::vec3(w[0])), glm::length(glm::vec3(w[1])), glm::length(glm::vec3(w[2]))});
            far = std::max(far, glm::distance(glm::vec3(w[3]), lp) + grow * boundingRadius(o.shape));
        }
        if (far <= 0) far = 1;
        GLuint cube, shadowFbo;
        glGenTextures(1, &cube);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_CUBE_MAP, cube);
        for (int f = 0; f < 6; ++f)
            glTexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_DEPTH_COMPONENT32F, res, res, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        glTexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        glActiveTexture(GL_TEXTURE0);
        glGenFramebuffers(1, &shadowFbo);
        glBindFramebuffer(GL_FRAMEBUFFER, shadowFbo);
        glDrawBuffer(GL_NONE);
        glReadBuffer(GL_NONE);
        const GLuint depthProgram = link(std::string("#version 330 core\n") + kDepthVertex, std::string("#version 330 core\n") + kDepthFragment);
        glUseProgram(depthProgram);
        glUniform3fv(glGetUniformLocation(depthProgram, "lightPos"), 1, glm::value_ptr(lp));
        glUniform1f(glGetUniformLocation(depthProgram, "far"), far);
        const glm::mat4 lens = glm::perspective(glm::radians(90.0f), 1.0f, far * 1e-3f, far);
        // Face f looks along +-axis f/2; the up vectors give GL's cube-map (s, t) orientation.
        const glm::vec3 ups[6] = {{0, -1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {0, -1, 0}, {0, -1, 0}};
        glViewport(0, 0, res, res);
        glDisable(GL_CULL_FACE);
        glEnable(GL_DEPTH_TEST);
        for (int f = 0; f < 6; ++f) {
            glm::vec3 dir(0.0f);
            dir[f / 2] = f % 2 ? -1.0f : 1.0f;
            glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, cube, 0);
            glClear(GL_DEPTH_BUFFER_BIT);
            glUniform3fv(glGetUniformLocation(depthProgram, "axis"), 1, glm::value_ptr(dir));
            const glm::mat4 vp = lens * glm::lookAt(lp, lp + dir, ups[f]);
            for (const auto& [m, model] : casters) {
                const glm::mat4 mvp = vp * model;
                glUniformMatrix4fv(glGetUniformLocation(depthProgram, "mvp"), 1, GL_FALSE, glm::value_ptr(mvp));
                glUniformMatrix4fv(glGetUniformLocation(depthProgram, "model"), 1, GL_FALSE, glm::value_ptr(model));
                glBindVertexArray(m.vao);
                glDrawElements(GL_TRIANGLES, m.count, GL_UNSIGNED_INT, nullptr);
            }
        }
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        // PCSS's min/max pyramid: the faces read back, built by the engine's functions, once.
        ShadowPyramid pyramid;
        if (scene.light.radius > 0) {
            layoutShadowPyramid(pyramid, res);
            std::vector<float> face(std::size_t(res) * std::size_t(res));
            glActiveTexture(GL_TEXTURE1);
            for (int f = 0; f < 6; ++f) {
                glGetTexImage(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_DEPTH_COMPONENT, GL_FLOAT, face.data());
                buildShadowPyramidFace(pyramid, f, face.data());
            }
            finishShadowPyramid(pyramid);
            GLuint buffer, texture;
            glGenBuffers(1, &buffer);
            glBindBuffer(GL_TEXTURE_BUFFER, buffer);
            glBufferData(GL_TEXTURE_BUFFER, GLsizeiptr(pyramid.minMax.size() * sizeof(float)), pyramid.minMax.data(), GL_STATIC_DRAW);
            glGenTextures(1, &texture);
            glActiveTexture(GL_TEXTURE4);
            glBindTexture(GL_TEXTURE_BUFFER, texture);
            glTexBuffer(GL_TEXTURE_BUFFER, GL_RG32F, buffer);
            glActiveTexture(GL_TEXTURE0);
        }
        for (auto& [variant, p] : programs) {
            glUseProgram(p.id);
            glUniform4f(p.shadowSet, float(res), rs.shadow.bias, rs.shadow.slopeBias, rs.shadow.normalOffset);
            glUniform1f(p.shadowFar, far);
            glUniform1f(p.lightRadius, scene.light.radius);
            if (p.pyramidLevels >= 0) {
                glUniform1iv(p.pyramidOffset, 16, pyramid.offset);
                glUniform1iv(p.pyramidSide, 16, pyramid.side);
                glUniform1i(p.pyramidLevels, pyramid.levels);
                glUniform1f(p.pyramidLeast, std::isfinite(pyramid.least) ? pyramid.least : 0.0f);
            }
        }
    }
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    // Multisampled, drawn upside down so that GL's sample pattern (placed in its y-up window)
    // lands where the engine's is in the y-down image (app/bench/glbench.cpp says more).
    const bool yDown = samples > 1;
    const glm::mat4 flip = yDown ? glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, -1, 0, 0), glm::vec4(0, 0, 1, 0),
                                             glm::vec4(0, 0, 0, 1))
                                 : glm::mat4(1.0f);
    if (yDown) glFrontFace(GL_CW);
    glViewport(0, 0, rs.width, rs.height);
    glClearColor(rs.background.r, rs.background.g, rs.background.b, 1);
    std::vector<std::uint8_t> pixels(std::size_t(rs.width) * rs.height * 4);

    std::vector<double> times;
    for (int f = -3; f < frames; ++f) {
        const auto t0 = std::chrono::steady_clock::now();
        if (samples > 1) glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        const Program* current = nullptr;
        GLuint boundTexture = 0;
        bool culling = true, mirrored = false;  // mirrored: the winding turned from the start's
        for (const Draw& d : draws) {
            const Program& p = *d.program;
            if (&p != current) glUseProgram((current = &p)->id);
            if (d.texture && d.texture != boundTexture) glBindTexture(GL_TEXTURE_2D, boundTexture = d.texture);
            if (d.closed != culling) (culling = d.closed) ? glEnable(GL_CULL_FACE) : glDisable(GL_CULL_FACE);
            if ((d.place.det < 0) != mirrored) glFrontFace(((mirrored = d.place.det < 0) != yDown) ? GL_CW : GL_CCW);
            const glm::mat4 mvp = flip * clipFromWorldM * d.place.worldFromObject;
            const Material& m = d.object->material;
            glUniformMatrix4fv(p.mvp, 1, GL_FALSE, glm::value_ptr(mvp));
            glUniformMatrix4fv(p.model, 1, GL_FALSE, glm::value_ptr(d.place.worldFromObject));
            glUniformMatrix3fv(p.normalMatrix, 1, GL_FALSE, glm::value_ptr(d.place.normalFromObject));
            glUniform1f(p.normalSign, d.place.backSide ? -1.0f : 1.0f);
            glUniform3fv(p.color, 1, glm::value_ptr(m.color));
            glUniform4f(p.k, m.ka, m.kd, m.ks, m.shininess);
            glUniform4f(p.uvTransform, d.object->texture.scale.x, d.object->texture.scale.y, d.object->texture.offset.x,
                        d.object->texture.offset.y);
            if (d.heightMap) {
                glActiveTexture(GL_TEXTURE3);
                glBindTexture(GL_TEXTURE_2D, d.heightMap);
                glActiveTexture(GL_TEXTURE0);
                glUniform4f(p.heightSet, d.heightSize.x, d.heightSize.y, d.heightSize.z, d.object->heightMap.scale);
            }
            if (d.normalMap || d.heightMap) {
                glActiveTexture(GL_TEXTURE2);
                glBindTexture(GL_TEXTURE_2D, d.normalMap);
                glActiveTexture(GL_TEXTURE0);
                const NormalMapDesc& nm = d.object->normalMap;
                const glm::vec2 sc = d.object->texture.scale;
                glUniform4f(p.normalSet, nm.strength, nm.yDown ? -1.0f : 1.0f, sc.x < 0 ? -1.0f : 1.0f,
                            ((sc.x < 0) != (sc.y < 0)) != d.place.backSide ? -1.0f : 1.0f);
            }
            glBindVertexArray(d.mesh.vao);
            glDrawElements(GL_TRIANGLES, d.mesh.count, GL_UNSIGNED_INT, nullptr);
        }
        if (samples > 1) {
            glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo);
            glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolveFbo);
            glBlitFramebuffer(0, 0, rs.width, rs.height, 0, 0, rs.width, rs.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
            glBindFramebuffer(GL_READ_FRAMEBUFFER, resolveFbo);
        }
        glReadPixels(0, 0, rs.width, rs.height, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (f >= 0) times.push_back(ms);
    }
    if (!out.empty()) {
        Image image(rs.width, rs.height);
        const std::size_t stride = std::size_t(rs.width) * 4;
        for (int y = 0; y < rs.height; ++y)
            std::memcpy(image.rgba.data() + y * stride, pixels.data() + (yDown ? y : rs.height - 1 - y) * stride, stride);
        if (std::string err = writePng(out, image); !err.empty()) std::fprintf(stderr, "plain_gl: %s\n", err.c_str());
    }
    const auto [mn, mx] = std::minmax_element(times.begin(), times.end());
    std::printf("{\"scene\": \"%s\", \"frames\": %d, \"median_ms\": %.3f, \"min_ms\": %.3f, \"max_ms\": %.3f}\n",
                scenePath.c_str(), frames, texview::app::median(times), *mn, *mx);
    glfwDestroyWindow(window);
    glfwTerminate();
    return 0;
}
