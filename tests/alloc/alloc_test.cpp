// The steady-state frame allocates nothing: every global operator new is counted, and frames
// after the first few (which size the renderer's buffers, load textures, tessellate) of a scene
// whose view does not change must not call it. Its own executable, because replacing the global
// operator new would count every other test's allocations too.
// The same counter keeps the bytes held (malloc_usable_size), so that a loaded model's memory is
// checked against its own level 0: a second copy of the file's triangles (Model::full was one,
// 32 MB of the 1 M-triangle mesh) fails it.
#include <texview/framebuffer.h>
#include <texview/model.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
std::atomic<long long> heldBytes{0};  // every block operator new handed out and not yet freed

void* held(void* p) {
    heldBytes.fetch_add(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed);
    return p;
}
void release(void* p) noexcept {
    if (!p) return;
    heldBytes.fetch_sub(static_cast<long long>(malloc_usable_size(p)), std::memory_order_relaxed);
    std::free(p);
}
void* allocate(std::size_t n) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return held(p);
    throw std::bad_alloc();
}
void* allocateAligned(std::size_t n, std::align_val_t a) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    const std::size_t align = std::max(sizeof(void*), std::size_t(a));
    void* p = nullptr;
    if (posix_memalign(&p, align, n ? n : 1) == 0) return held(p);
    throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void operator delete(void* p) noexcept { release(p); }
void operator delete[](void* p) noexcept { release(p); }
void operator delete(void* p, std::size_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t) noexcept { release(p); }
void operator delete(void* p, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { release(p); }

namespace {

// Renders `scene` a few times to warm up, then counts the allocations of `frames` more frames.
long steadyAllocations(const std::string& file, const std::vector<std::string>& sets, int frames) {
    texview::Result<texview::Scene> scene = texview::loadScene(std::string(TEXVIEW_SOURCE_DIR) + "/" + file, sets);
    if (!scene) {
        std::fprintf(stderr, "alloc_test: %s: %s\n", file.c_str(), scene.error().c_str());
        std::exit(2);
    }
    texview::Renderer renderer;
    texview::Framebuffer fb;
    for (int i = 0; i < 3; ++i) renderer.render(*scene, fb);
    const texview::View view = texview::viewOf(*scene);
    allocations = 0;
    counting = true;
    for (int i = 0; i < frames; ++i) renderer.render(*scene, view, fb);
    counting = false;
    return allocations.load();
}

// The bytes of a level's meshes: their vectors' contents.
template <class T>
double bytesOf(const std::vector<T>& v) {
    return double(v.size() * sizeof(T));
}
double levelBytes(const texview::ModelLevel& level) {
    double n = 0;
    for (const texview::ModelPart& part : level.parts) {
        const texview::Mesh& m = part.mesh;
        n += bytesOf(m.positions) + bytesOf(m.normals) + bytesOf(m.uvs) + bytesOf(m.colors) + bytesOf(m.tangents) +
             bytesOf(m.indices) + bytesOf(m.clusters);
    }
    return n;
}

// What a loaded model holds against what its levels' meshes hold: level 0 once, the coarser
// levels (about as much again, each half the one before), and a little for the vectors' spare
// capacity (MikkTSpace's vertex splits on the knot's levels) and the materials. A second copy of
// level 0's triangles would add half of it again.
bool modelHoldsLevel0Once(const char* file, char up) {
    const long long before = heldBytes.load();
    texview::Result<texview::Model> model = texview::loadModel(std::string(TEXVIEW_SOURCE_DIR) + "/" + file, 60, up);
    if (!model) {
        std::fprintf(stderr, "alloc_test: %s: %s\n", file, model.error().c_str());
        std::exit(2);
    }
    const double held = double(heldBytes.load() - before), level0 = levelBytes(model->levels[0]);
    double coarser = 0;
    for (std::size_t l = 1; l < model->levels.size(); ++l) coarser += levelBytes(model->levels[l]);
    const double allowed = 1.25 * (level0 + coarser);
    const bool ok = held <= allowed;
    std::printf("%s %s: the loaded model holds %.0f KB, level 0 %.0f KB and the coarser levels %.0f KB (%.2f of them)\n",
                ok ? "ok  " : "FAIL", file, held / 1024, level0 / 1024, coarser / 1024, held / (level0 + coarser));
    return ok;
}

}  // namespace

int main() {
    struct Case {
        const char* scene;
        std::vector<std::string> sets;
    };
    // default.json and shapes.json cast shadows: their maps at 256 (the first frame draws the map,
    // the steady frames look it up at any size; a 1024 map only made this test slower).
    const Case cases[] = {
        {"assets/scenes/default.json", {"render.width=320", "render.height=180", "render.threads=1", "render.shadow.resolution=256"}},
        {"assets/scenes/default.json", {"render.width=320", "render.height=180", "render.threads=2", "render.shadow.resolution=256"}},
        // "auto": the fit runs every frame and allocates nothing (kernel 1: a 512 map at this size).
        {"assets/scenes/default.json", {"render.width=160", "render.height=90", "render.threads=2",
                                        "render.shadow.resolution=\"auto\"", "render.shadow.kernel=1"}},
        {"assets/scenes/shapes.json", {"render.width=160", "render.height=120", "render.threads=2",
                                       "render.shading=gouraud", "render.texcoords=subdivided", "render.shadow.resolution=256"}},
        {"assets/scenes/shapes.json", {"render.width=160", "render.height=120", "render.debug=depth"}},
        {"assets/scenes/shapes.json", {"render.width=160", "render.height=120", "render.debug=overdraw"}},
        {"assets/scenes/shapes.json", {"render.width=160", "render.height=120", "render.debug=uv"}},
        {"assets/scenes/grid50.json", {"render.width=320", "render.height=180", "render.threads=2"}},
        // Multisampled: the sample tiles are made once, in the first frames.
        {"assets/scenes/default.json", {"render.width=320", "render.height=180", "render.threads=2", "render.msaa=4",
                                        "render.shadow.resolution=256"}},
        {"assets/scenes/shapes.json", {"render.width=160", "render.height=120", "render.threads=2", "render.msaa=8",
                                       "render.shading=flat", "render.shadow.resolution=256"}},
        {"assets/scenes/shapes.json", {"render.width=160", "render.height=120", "render.debug=overdraw", "render.msaa=4"}},
        {"assets/scenes/study/sphere500-textured.json", {"render.width=320", "render.height=180", "render.threads=2"}},
        // Meshes: one draw per material part, each part's Object assigned into kept storage.
        {"assets/scenes/teapot.json", {"render.width=320", "render.height=180", "render.threads=2"}},
        {"assets/scenes/knot.json", {"render.width=320", "render.height=180", "render.threads=2"}},
        {"assets/scenes/materials.json", {"render.width=320", "render.height=180", "render.threads=2"}},
        // Soft shadows: PCSS's pyramid is built with the map, in the first frame.
        {"assets/scenes/default.json", {"render.width=320", "render.height=180", "render.threads=2", "light.shadows=true",
                                        "light.radius=0.5", "render.shadow.resolution=256"}},
    };
    // The counter itself: one allocation while counting is seen.
    counting = true;
    delete new int(1);
    counting = false;
    if (allocations.load() != 1) {
        std::printf("FAIL the counting operator new saw %ld allocations, not 1\n", allocations.load());
        return 1;
    }
    int failures = 0;
    // A model is held once: its level 0 and its levels, no copy beside them.
    for (const auto& [file, up] : {std::pair<const char*, char>{"assets/models/teapot.obj", 'y'}, {"assets/models/knot.obj", 'y'}})
        if (!modelHoldsLevel0Once(file, up)) ++failures;
    for (const Case& c : cases) {
        const long n = steadyAllocations(c.scene, c.sets, 3);
        std::string label = c.scene;
        for (const std::string& s : c.sets) label += " " + s;
        std::printf("%s %s: %ld allocations in 3 steady frames\n", n == 0 ? "ok  " : "FAIL", label.c_str(), n);
        if (n != 0) ++failures;
    }
    return failures == 0 ? 0 : 1;
}
