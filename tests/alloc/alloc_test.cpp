// The steady-state frame allocates nothing: every global operator new is counted, and frames
// after the first few (which size the renderer's buffers, load textures, tessellate) of a scene
// whose view does not change must not call it. Its own executable, because replacing the global
// operator new would count every other test's allocations too.
#include <texview/framebuffer.h>
#include <texview/renderer.h>
#include <texview/scene.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* allocate(std::size_t n) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    if (void* p = std::malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void* allocateAligned(std::size_t n, std::align_val_t a) {
    if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1, std::memory_order_relaxed);
    const std::size_t align = std::max(sizeof(void*), std::size_t(a));
    void* p = nullptr;
    if (posix_memalign(&p, align, n ? n : 1) == 0) return p;
    throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return allocateAligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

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
    for (const Case& c : cases) {
        const long n = steadyAllocations(c.scene, c.sets, 3);
        std::string label = c.scene;
        for (const std::string& s : c.sets) label += " " + s;
        std::printf("%s %s: %ld allocations in 3 steady frames\n", n == 0 ? "ok  " : "FAIL", label.c_str(), n);
        if (n != 0) ++failures;
    }
    return failures == 0 ? 0 : 1;
}
