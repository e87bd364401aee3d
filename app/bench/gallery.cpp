#include "gallery.h"

#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/reference.h>
#include <texview/renderer.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace texview::app {
namespace {

Scene baseScene(int width, int height, int threads) {
    Scene s;
    s.render.width = width;
    s.render.height = height;
    s.render.threads = threads;
    s.render.background = {0.5f, 0.56f, 0.64f};
    s.light.ambient = glm::vec3(0.15f);
    return s;
}

Object texturedPlane(glm::vec3 scale, const std::string& image, glm::vec2 texScale) {
    Object o;
    o.shape = Shape::Plane;
    o.segments = 1;
    o.scale = scale;
    o.material = {{1, 1, 1}, 1, 0.8f, 0.2f, 16};
    o.texture.type = TextureType::Image;
    o.texture.image = image;
    o.texture.scale = texScale;
    return o;
}

Framebuffer raster(const Scene& s) {
    Renderer r;
    Framebuffer fb;
    r.render(s, fb);
    return fb;
}

Framebuffer reference(const Scene& s) {
    Framebuffer fb;
    renderReference(s, fb);
    return fb;
}

GroundTruth groundTruth(const Scene& s, int samplesPerAxis) {
    GroundTruth t;
    renderGroundTruth(s, samplesPerAxis, t);
    return t;
}

// Fraction of the reference's pixels of `object` (away from its silhouette) where the frame shows another object.
double wrongCoverage(const Framebuffer& frame, const Framebuffer& ref, int object) {
    const std::vector<std::uint8_t> edge = silhouetteMask(Framebuffer{}, ref);
    std::size_t total = 0, wrong = 0;
    for (std::size_t i = 0; i < edge.size(); ++i) {
        if (edge[i] || ref.objectId[i] != object) continue;
        ++total;
        wrong += frame.objectId[i] != object;
    }
    return total ? double(wrong) / double(total) : 0;
}

// Pixels whose object differs between the frame and the reference, as a fraction of all pixels:
// the coverage error along silhouettes and cuts.
double coverageError(const Framebuffer& frame, const Framebuffer& ref) {
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < ref.objectId.size(); ++i) wrong += frame.objectId[i] != ref.objectId[i];
    return ref.objectId.empty() ? 0 : double(wrong) / double(ref.objectId.size());
}

// The case's images, and both frames against the ground truth of `scene` (cast here unless the
// case cast it already for its own number).
void keep(GalleryCase& g, const Scene& scene, const Framebuffer& bad, const Framebuffer& good, const Framebuffer& ref,
          const GroundTruth* truth = nullptr) {
    const GroundTruth cast = truth ? GroundTruth{} : groundTruth(scene, g.truthSamples);
    const GroundTruth& t = truth ? *truth : cast;
    g.badSeen = measureError(bad, t);
    g.goodSeen = measureError(good, t);
    g.truth = toImage(t.frame);
    g.badImage = toImage(bad);
    g.goodImage = toImage(good);
    g.reference = toImage(ref);
    g.badDiff = errorHeatMap(bad, ref);
    g.goodDiff = errorHeatMap(good, ref);
}

// A case of one scene and two settings, both measured against the same reference with
// metric(frame, reference).
template <class Bad, class Good, class Metric>
GalleryCase compareSettings(GalleryCase g, const Scene& scene, const Framebuffer& ref, Bad setBad, Good setGood,
                            Metric metric, const GroundTruth* truth = nullptr) {
    Scene a = scene, b = scene;
    setBad(a);
    setGood(b);
    const Framebuffer fa = raster(a), fb = raster(b);
    g.bad = metric(fa, ref);
    g.good = metric(fb, ref);
    keep(g, scene, fa, fb, ref, truth);
    return g;
}

// A PSNR case: over the interior (silhouettes excluded) or over all pixels.
template <class Bad, class Good>
GalleryCase psnrCase(GalleryCase g, const Scene& scene, const Framebuffer& ref, Bad setBad, Good setGood, bool interior,
                     const GroundTruth* truth = nullptr) {
    return compareSettings(
        g, scene, ref, setBad, setGood,
        [interior](const Framebuffer& frame, const Framebuffer& r) {
            const ImageError e = measureError(frame, r);
            return interior ? e.psnrInterior : e.psnrAll;
        },
        truth);
}

void everyObject(Scene& s, int segments) {
    for (Object& o : s.objects) o.autoSegments = segments == 0, o.segments = segments ? segments : o.segments;
}

constexpr const char* kPsnrInterior = "PSNR against the reference, silhouettes excluded (dB, higher is better)";

// --- the cases: each sets its labels and scene on the base scene, then measures ---

// The grazing plane of the two grazing cases: a checker floor seen about 85 degrees from its normal.
void grazingPlane(Scene& s) {
    s.camera = {{0, -40, 1.5f}, {0, 0, 0}, {0, 0, 1}, 50, 0.1f, 200};
    s.light.position = {0, -20, 30};
    s.objects.push_back(texturedPlane({4, 40, 1}, "checker.png", {2, 20}));
}

GalleryCase affineGrazing(GalleryCase g, Scene s) {
    g.title = "Affine texture coordinates at a grazing angle (about 85 degrees from the normal)";
    g.metric = kPsnrInterior;
    g.badLabel = "affine", g.goodLabel = "perspective";
    grazingPlane(s);
    return psnrCase(g, s, reference(s), [](Scene& x) { x.render.texcoords = TexCoordMode::Affine; },
                    [](Scene& x) { x.render.texcoords = TexCoordMode::Perspective; }, true);
}

// Trilinear sizes its one lookup by the footprint's long axis, so the far checker blurs to grey;
// the anisotropic probes (max_anisotropy 16) keep it as the area-averaged truth does.
GalleryCase anisotropicGrazing(GalleryCase g, Scene s) {
    g.title = "Trilinear blurring a checker at a grazing angle, and the anisotropic filter";
    g.metric = "PSNR against the ground truth, silhouettes excluded (dB, higher is better)";
    g.badLabel = "trilinear", g.goodLabel = "anisotropic";
    grazingPlane(s);
    const GroundTruth truth = groundTruth(s, g.truthSamples);
    return psnrCase(g, s, truth.frame, [](Scene& x) { x.render.filter = Filter::Trilinear; },
                    [](Scene& x) { x.render.filter = Filter::Anisotropic, x.render.maxAnisotropy = 16; }, true, &truth);
}

GalleryCase gouraudHighlight(GalleryCase g, Scene s) {
    g.title = "Gouraud missing a highlight inside a large triangle (the coursework's 1.6.2 caveat)";
    g.metric = kPsnrInterior;
    g.badLabel = "gouraud, one quad", g.goodLabel = "gouraud, segments auto";
    s.camera = {{0, -4, 4}, {0, 0, 0}, {0, 0, 1}, 50, 0.1f, 100};
    s.light.position = {0, 4, 4};  // the mirror of the eye: the highlight sits at the centre
    Object o;
    o.shape = Shape::Plane;
    o.scale = {3, 3, 1};
    o.material = {{0.3f, 0.5f, 0.8f}, 1, 0.7f, 0.8f, 64};
    s.objects.push_back(o);
    s.render.shading = Shading::Gouraud;
    return psnrCase(g, s, reference(s), [](Scene& x) { everyObject(x, 1); }, [](Scene& x) { everyObject(x, 0); }, true);
}

GalleryCase sphericalSeamPoles(GalleryCase g, Scene s) {
    g.title = "Per-vertex spherical coordinates across the seam and at the pole";
    g.metric = kPsnrInterior;
    g.badLabel = "per vertex (subdivided, span 1, 32 segments)", g.goodLabel = "per pixel (perspective, 32 segments)";
    // The projection's seam is at -x (atan2 = +-pi); the north pole faces up.
    s.camera = {{-2.3f, -0.5f, 1.9f}, {0, 0, 0}, {0, 0, 1}, 40, 0.1f, 100};
    s.light.position = {-6, -3, 8};
    Object o;
    o.shape = Shape::Sphere;
    o.segments = 32;
    o.material = {{1, 1, 1}, 1, 0.8f, 0.2f, 16};
    o.texture.type = TextureType::Image;
    o.texture.image = "uvgrid.png";
    o.texture.projection = Projection::Spherical;
    s.objects.push_back(o);
    return psnrCase(g, s, reference(s), [](Scene& x) { x.render.texcoords = TexCoordMode::Subdivided, x.render.span = 1; },
                    [](Scene& x) { x.render.texcoords = TexCoordMode::Perspective; }, true);
}

GalleryCase coarseSilhouette(GalleryCase g, Scene s) {
    g.title = "Coarse tessellation on a silhouette";
    g.metric = "PSNR against the reference over all pixels, silhouettes included (dB, higher is better)";
    g.badLabel = "8 segments", g.goodLabel = "segments auto";
    s.camera = {{0, -3.2f, 0.4f}, {0, 0, 0}, {0, 0, 1}, 50, 0.1f, 100};
    s.light.position = {4, -6, 5};
    Object o;
    o.shape = Shape::Sphere;
    o.material = {{0.8f, 0.3f, 0.3f}, 1, 0.8f, 0.4f, 32};
    s.objects.push_back(o);
    return psnrCase(g, s, reference(s), [](Scene& x) { everyObject(x, 8); }, [](Scene& x) { everyObject(x, 0); }, false);
}

GalleryCase staircaseEdges(GalleryCase g, Scene s) {
    g.title = "Stair-stepped edges: a cube, a thin cylinder and a sphere against the sky";
    g.metric = "PSNR against the ground truth over all pixels, silhouettes included (dB, higher is better)";
    g.badLabel = "1 sample a pixel", g.goodLabel = "msaa 4 (rotated grid)";
    s.camera = {{0, -6, 1.2f}, {0, 0, 0.2f}, {0, 0, 1}, 45, 0.1f, 100};
    s.light.position = {5, -8, 9};
    s.render.background = {0.85f, 0.9f, 1.0f};
    Object cube;
    cube.shape = Shape::Cube;
    cube.segments = 1;
    cube.position = {-1.3f, 0, 0};
    cube.rotationDeg = {0, 0, 27};
    cube.scale = glm::vec3(0.6f);
    cube.material = {{0.2f, 0.25f, 0.6f}, 1, 0.8f, 0.2f, 16};
    Object pole;
    pole.shape = Shape::Cylinder;
    pole.position = {0.1f, 0.6f, 0.4f};
    pole.rotationDeg = {0, 12, 0};
    pole.scale = {0.04f, 0.04f, 1.4f};
    pole.material = {{0.1f, 0.1f, 0.1f}, 1, 0.6f, 0.1f, 8};
    Object ball;
    ball.shape = Shape::Sphere;
    ball.autoSegments = true;
    ball.position = {1.2f, 0, 0.1f};
    ball.scale = glm::vec3(0.7f);
    ball.material = {{0.8f, 0.3f, 0.2f}, 1, 0.8f, 0.4f, 32};
    s.objects = {cube, pole, ball};
    const GroundTruth truth = groundTruth(s, g.truthSamples);
    return psnrCase(g, s, truth.frame, [](Scene& x) { x.render.msaa = 1; }, [](Scene& x) { x.render.msaa = 4; }, false,
                    &truth);
}

GalleryCase nearCut(GalleryCase g, Scene s) {
    g.title = "A large sphere cut by the near plane: the cut follows the facets";
    g.metric = "pixels whose object differs from the reference's (fraction of the frame, lower is better)";
    g.badLabel = "32 segments", g.goodLabel = "segments auto";
    g.higherIsBetter = false;
    s.camera = {{0, -10.99f, 0}, {0, 0, 0}, {0, 0, 1}, 60, 1.0f, 100};
    s.light.position = {6, -16, 12};
    Object o;
    o.shape = Shape::Sphere;
    o.scale = glm::vec3(10);
    o.material = {{1, 1, 1}, 1, 0.8f, 0.3f, 24};
    o.texture.type = TextureType::Image;
    o.texture.image = "uvgrid.png";
    o.texture.scale = {4, 2};
    s.objects.push_back(o);
    return compareSettings(g, s, reference(s), [](Scene& x) { everyObject(x, 32); }, [](Scene& x) { everyObject(x, 0); },
                           coverageError);
}

GalleryCase zFighting(GalleryCase g, Scene s) {
    g.title = "Z-fighting as far/near grows: a decal 0.002 above a floor, 20 units away";
    g.metric = "fraction of the decal's pixels where the floor shows through (lower is better)";
    g.badLabel = "near 0.0005 (far/near 200000)", g.goodLabel = "near 0.5 (far/near 200)";
    g.higherIsBetter = false;
    s.camera = {{0, -20, 4}, {0, 0, 0}, {0, 0, 1}, 40, 0.5f, 100};
    s.light.position = {0, -10, 20};
    Object floor;
    floor.shape = Shape::Plane;
    floor.segments = 3;
    floor.scale = {8, 8, 1};
    floor.material = {{0.9f, 0.9f, 0.9f}, 1, 0.7f, 0, 1};
    Object decal = floor;
    decal.segments = 1;
    decal.scale = {4, 4, 1};
    decal.position = {0, 0, 0.002f};
    decal.material.color = {0.9f, 0.2f, 0.2f};
    s.objects = {floor, decal};
    return compareSettings(g, s, reference(s), [](Scene& x) { x.camera.near = 0.0005f; }, [](Scene&) {},
                           [](const Framebuffer& frame, const Framebuffer& ref) { return wrongCoverage(frame, ref, 1); });
}

GalleryCase minification(GalleryCase g, Scene s) {
    g.title = "Minification without mip maps: a fine checker receding";
    g.metric = "PSNR against the ground truth, silhouettes excluded (dB, higher is better)";
    g.badLabel = "bilinear", g.goodLabel = "trilinear";
    s.camera = {{0, -12, 3}, {0, 6, 0}, {0, 0, 1}, 50, 0.1f, 200};
    s.light.position = {0, -10, 20};
    Object o = texturedPlane({12, 24, 1}, "checker.png", {12, 24});
    o.material.ks = 0;
    s.objects.push_back(o);
    const GroundTruth truth = groundTruth(s, g.truthSamples);
    return psnrCase(g, s, truth.frame, [](Scene& x) { x.render.filter = Filter::Bilinear; },
                    [](Scene& x) { x.render.filter = Filter::Trilinear; }, true, &truth);
}

GalleryCase solidTextureDistance(GalleryCase g, Scene s) {
    g.title = "Solid textures at a distance: a checker and a marble floor receding to the horizon";
    g.metric = "PSNR against the ground truth over all pixels (dB, higher is better)";
    g.badLabel = "point-sampled (procedural_filter false)", g.goodLabel = "filtered over the footprint";
    s.camera = {{0, -12, 2.2f}, {0, 10, 0}, {0, 0, 1}, 50, 0.1f, 200};
    s.light.position = {5, -10, 20};
    s.light.ambient = glm::vec3(0.2f);
    for (ProceduralFunction f : {ProceduralFunction::Checker, ProceduralFunction::Marble}) {
        Object o;
        o.shape = Shape::Plane;
        o.segments = 8;
        o.scale = {30, 30, 1};  // 40 cells to 60 units: a cell is 1.5 units, a pixel's width from the middle distance on
        o.position = {f == ProceduralFunction::Checker ? -30.0f : 30.0f, 0, 0};
        o.material = {{1, 1, 1}, 1, 0.8f, 0.0f, 8};
        o.texture.type = TextureType::Procedural;
        o.texture.procedural.function = f;
        o.texture.procedural.frequency = 40;
        s.objects.push_back(o);
    }
    const GroundTruth truth = groundTruth(s, g.truthSamples);
    return psnrCase(g, s, truth.frame, [](Scene& x) { x.render.proceduralFilter = false; },
                    [](Scene& x) { x.render.proceduralFilter = true; }, false, &truth);
}

constexpr int kOffObject = 1 << 20;  // an error value for a pixel off the object: not counted

// The error against the reference per channel of the object's pixels (object 0), kOffObject elsewhere.
void errorOverObject(const Framebuffer& frame, const Framebuffer& ref, std::vector<int>& error) {
    error.assign(3 * frame.color.size(), kOffObject);
    for (std::size_t k = 0; k < frame.color.size(); ++k)
        if (frame.objectId[k] == 0 && ref.objectId[k] == 0)
            for (int c = 0; c < 3; ++c)
                error[3 * k + std::size_t(c)] = int((frame.color[k] >> (8 * c)) & 255u) - int((ref.color[k] >> (8 * c)) & 255u);
}

// The RMS change of the error between two frames, over the pixels on the object in both (0 if none).
double rmsChange(const std::vector<int>& prevError, const std::vector<int>& error) {
    double sq = 0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < error.size(); ++k) {
        if (error[k] == kOffObject || prevError[k] == kOffObject) continue;
        const double d = double(error[k] - prevError[k]);
        sq += d * d;
        ++n;
    }
    return n ? std::sqrt(sq / double(n)) : 0;
}

// Shimmer: how much the error against the reference changes from one frame to the next of a
// 12-frame dolly (the reference draws the noise bump exactly and the vertex-random surface
// unbumped). `last` gets the dolly's last frame.
double shimmer(const Scene& s, BumpMode mode, Framebuffer& last) {
    Scene x = s;
    x.objects[0].bump.mode = mode;
    Renderer r;
    Framebuffer cur, ref;
    std::vector<int> prevError, error;
    double worst = 0;
    for (int i = 0; i < 12; ++i) {
        const float dist = 6.0f - 3.0f * float(i) / 11.0f;
        x.camera = {{0, -dist, 0.5f}, {0, 0, 0}, {0, 0, 1}, 40, 0.1f, 100};
        r.render(x, cur);
        renderReference(x, ref);
        errorOverObject(cur, ref, error);
        if (i > 0) worst = std::max(worst, rmsChange(prevError, error));
        std::swap(prevError, error);
    }
    last = cur;
    return worst;
}

GalleryCase bumpShimmer(GalleryCase g, Scene s) {
    g.title = "Random-vertex bump against noise bump with the camera moving in (segments auto)";
    g.metric = "largest frame-to-frame RMS change of the error against the reference over the object, 12-frame dolly (1/255, lower is better)";
    g.badLabel = "vertex-random bump", g.goodLabel = "noise bump";
    g.higherIsBetter = false;
    s.light.position = {4, -6, 5};
    Object o;
    o.shape = Shape::Sphere;
    o.autoSegments = true;
    o.material = {{0.85f, 0.8f, 0.7f}, 1, 0.8f, 0.3f, 24};
    o.bump = {BumpMode::VertexRandom, 0.3f, 1.5f, 7};  // noise features wider than pixels: no aliasing of its own
    s.objects.push_back(o);
    Framebuffer fa, fb;
    g.bad = shimmer(s, BumpMode::VertexRandom, fa);
    g.good = shimmer(s, BumpMode::Noise, fb);
    Scene last = s;
    last.objects[0].bump.mode = BumpMode::Noise;
    last.camera = {{0, -3, 0.5f}, {0, 0, 0}, {0, 0, 1}, 40, 0.1f, 100};
    keep(g, last, fa, fb, reference(last));
    return g;
}

// Displacement's cracks: a displaced cube of constant height, each face moved out along its own
// normal. Unwelded, the faces part at every edge and the background shows through; welded (and
// mitred) the edges stay shut. The height map is written beside the figures' temporary files.
GalleryCase displaceCracks(GalleryCase g, Scene s) {
    g.title = "Displacement without its weld: a displaced cube's hard edges open";
    g.metric = "fraction of the cube's reference pixels where the background shows (lower is better)";
    g.badLabel = "each patch displaced alone", g.goodLabel = "welded and mitred";
    g.higherIsBetter = false;
    HeightImage one;
    one.width = one.height = 4;
    one.g.assign(16, 1.0f);
    const std::string image = (std::filesystem::temp_directory_path() / "texview-gallery-height-one.png").string();
    writeHeightPng16(image, one);
    s.camera = {{0, -6, 0}, {0, 0, 0}, {0, 0, 1}, 40, 0.1f, 100};
    Object o;
    o.shape = Shape::Cube;
    o.rotationDeg = {30, 20, 40};
    o.material = {{0.85f, 0.8f, 0.7f}, 1, 0.8f, 0.3f, 24};
    o.heightMap = {image, 0.25f, HeightMode::Displace};
    s.objects.push_back(o);
    const Framebuffer ref = reference(s);
    const auto draw = [&](bool weld) {
        Renderer r;
        r.setDisplaceSwitches(weld, true);
        Framebuffer fb;
        r.render(s, fb);
        return fb;
    };
    const Framebuffer bad = draw(false), good = draw(true);
    g.bad = wrongCoverage(bad, ref, 0);
    g.good = wrongCoverage(good, ref, 0);
    keep(g, s, bad, good, ref);
    return g;
}

struct CaseEntry {
    const char* id;
    GalleryCase (*run)(GalleryCase g, Scene base);
};
const CaseEntry kCases[] = {
    {"affine-grazing", affineGrazing}, {"anisotropic-grazing", anisotropicGrazing}, {"gouraud-highlight", gouraudHighlight},
    {"spherical-seam-poles", sphericalSeamPoles}, {"coarse-silhouette", coarseSilhouette}, {"staircase-edges", staircaseEdges},
    {"near-cut", nearCut}, {"z-fighting", zFighting},
    {"minification", minification}, {"bump-shimmer", bumpShimmer}, {"solid-texture-distance", solidTextureDistance},
    {"displace-cracks", displaceCracks},
};

}  // namespace

std::vector<std::string> galleryCaseIds() {
    std::vector<std::string> ids;
    for (const CaseEntry& c : kCases) ids.push_back(c.id);
    return ids;
}

GalleryCase runGalleryCase(const std::string& id, int width, int height, int threads, int truthSamples) {
    for (const CaseEntry& c : kCases) {
        if (id != c.id) continue;
        GalleryCase g;
        g.id = id;
        g.truthSamples = truthSamples;
        return c.run(g, baseScene(width, height, threads));
    }
    return {};  // an unknown name: empty id
}

int runGallery(const std::string& outDir, const std::vector<std::string>& cases, int width, int height, int threads,
               int truthSamples) {
    // Every name and the folder checked before anything is rendered or made.
    const std::vector<std::string> ids = galleryCaseIds();
    for (const std::string& id : cases)
        if (std::find(ids.begin(), ids.end(), id) == ids.end()) {
            std::string known;
            for (const std::string& k : ids) known += (known.empty() ? "" : ", ") + k;
            std::fprintf(stderr, "texview: study gallery: --case: no case named %s (the cases: %s)\n", oneLine(id).c_str(),
                         known.c_str());
            return 2;
        }
    std::error_code ec;
    if (std::filesystem::exists(outDir, ec) && !std::filesystem::is_directory(outDir, ec)) {
        std::fprintf(stderr, "texview: study gallery: --out %s: is not a folder\n", oneLine(outDir).c_str());
        return 2;
    }
    std::filesystem::create_directories(outDir, ec);
    if (ec) {
        std::fprintf(stderr, "texview: study gallery: --out %s: cannot make the folder: %s\n", oneLine(outDir).c_str(),
                     ec.message().c_str());
        return 2;
    }
    const std::filesystem::path dir(outDir);
    // seen_*: PSNR against the ground truth (what the user sees), all pixels and interior.
    std::string csv = "case,bad_method,bad,good_method,good,higher_is_better,metric,seen_bad_psnr_all,"
                      "seen_bad_psnr_interior,seen_good_psnr_all,seen_good_psnr_interior\n";
    for (const std::string& id : cases.empty() ? galleryCaseIds() : cases) {
        const GalleryCase g = runGalleryCase(id, width, height, threads, truthSamples);
        if (g.id.empty()) {
            std::fprintf(stderr, "texview: study gallery: --case: no case named %s\n", id.c_str());
            return 2;
        }
        for (auto [suffix, image] : {std::pair<const char*, const Image*>{"bad", &g.badImage}, {"good", &g.goodImage},
                                     {"reference", &g.reference}, {"bad_diff", &g.badDiff}, {"good_diff", &g.goodDiff},
                                     {"truth", &g.truth}})
            if (std::string err = writePng((dir / (id + "_" + suffix + ".png")).string(), *image); !err.empty()) {
                std::fprintf(stderr, "texview: %s\n", err.c_str());
                return 2;
            }
        char line[512];
        // Labels are quoted: "gouraud, one quad" holds a comma.
        std::snprintf(line, sizeof line, "%s,\"%s\",%.4f,\"%s\",%.4f,%d,\"%s\",%.3f,%.3f,%.3f,%.3f\n", id.c_str(),
                      g.badLabel.c_str(), g.bad, g.goodLabel.c_str(), g.good, int(g.higherIsBetter), g.metric.c_str(), g.badSeen.psnrAll,
                      g.badSeen.psnrInterior, g.goodSeen.psnrAll, g.goodSeen.psnrInterior);
        csv += line;
        std::printf("%-22s %-40s %10.4f   %-40s %10.4f   seen: %.2f / %.2f dB against %.2f / %.2f dB\n", id.c_str(),
                    g.badLabel.c_str(), g.bad, g.goodLabel.c_str(), g.good, g.badSeen.psnrAll, g.badSeen.psnrInterior,
                    g.goodSeen.psnrAll, g.goodSeen.psnrInterior);
    }
    const std::string path = (dir / "gallery.csv").string();
    if (std::string err = writeFileAtomic(path, csv.data(), csv.size()); !err.empty()) {
        std::fprintf(stderr, "texview: %s\n", err.c_str());
        return 2;
    }
    std::printf("wrote %s\n", path.c_str());
    return 0;
}

}  // namespace texview::app
