// The parallel frame gives the same pixels at any thread count (architecture.md: batches keep
// object order, every pixel is shaded once). test.sh also runs these under ThreadSanitizer
// (build-tsan, TEXVIEW_TSAN=ON), which is where a data race between the stages would show.
#include "support.h"

#include <texview/renderer.h>

#include "parallel.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

using namespace texview;

namespace {

// Renders `scenePath` on one renderer at each thread count in turn (so the worker pool grows and
// shrinks, and meshes and textures are built once) and returns the frames. The example scenes
// cast shadows: their maps at 256 texels (still 8 bands a face on the threads), 16x fewer texels
// to draw than the default 1024 (this test took a quarter more CPU with them).
std::vector<Framebuffer> renderAt(const std::string& scenePath, const std::vector<int>& threads,
                                  std::vector<std::string> sets, std::vector<FrameStats>* stats = nullptr) {
    sets.push_back("render.shadow.resolution=256");
    Result<Scene> scene = loadScene(test::sourcePath(scenePath), sets);
    REQUIRE(scene.ok());
    Renderer renderer;
    std::vector<Framebuffer> frames;
    for (int n : threads) {
        scene->render.threads = n;
        frames.emplace_back();
        const FrameStats st = renderer.render(*scene, frames.back());
        if (stats) stats->push_back(st);
    }
    return frames;
}

void requireSameFrame(const Framebuffer& a, const Framebuffer& b) {
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    std::size_t colour = 0, ids = 0, depth = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        colour += a.color[i] != b.color[i];
        ids += a.objectId[i] != b.objectId[i];
        depth += !(a.depth[i] == b.depth[i]);
    }
    CHECK(colour == 0);
    CHECK(ids == 0);
    CHECK(depth == 0);
}

void requireAllSame(const std::vector<Framebuffer>& frames, const std::vector<int>& threads) {
    for (std::size_t k = 1; k < frames.size(); ++k) {
        INFO(threads[k] << " threads against " << threads[0]);
        requireSameFrame(frames[0], frames[k]);
    }
}

}  // namespace

TEST_CASE("every example scene renders the same pixels, ids and depth with 1, 2, 3 and 8 threads", "[threads]") {
    const std::vector<int> threads = {1, 2, 3, 8, 1};
    for (const char* scene : {"assets/scenes/default.json", "assets/scenes/shapes.json", "assets/scenes/procedural.json",
                              "assets/scenes/bump.json", "assets/scenes/grid50.json"}) {
        INFO(scene);
        requireAllSame(renderAt(scene, threads, {"render.width=160", "render.height=90"}), threads);
    }
}

TEST_CASE("frames with more tiles than threads and Phong, trilinear and debug views agree across thread counts",
          "[threads]") {
    const std::vector<int> threads = {1, 4};
    for (const std::vector<std::string>& sets :
         {std::vector<std::string>{"render.width=333", "render.height=201", "render.shading=phong", "render.filter=trilinear"},
          std::vector<std::string>{"render.width=200", "render.height=120", "render.debug=overdraw"},
          std::vector<std::string>{"render.width=200", "render.height=120", "render.texcoords=subdivided"}}) {
        INFO(sets[2]);
        requireAllSame(renderAt("assets/scenes/default.json", threads, sets), threads);
    }
}

TEST_CASE("multisampled frames agree across thread counts, edges resolved and debug views alike", "[threads][msaa]") {
    // Each thread draws its tiles' samples in a sample tile of its own (renderer.cpp takeSlot):
    // a slot shared or left dirty between tiles would show here, and as a race under TSan.
    const std::vector<int> threads = {1, 2, 3};
    for (const std::vector<std::string>& sets :
         {std::vector<std::string>{"render.width=160", "render.height=100", "render.msaa=4"},
          std::vector<std::string>{"render.width=160", "render.height=100", "render.msaa=8", "render.shading=phong"},
          std::vector<std::string>{"render.width=130", "render.height=70", "render.msaa=4", "render.debug=overdraw"}}) {
        INFO(sets[2]);
        requireAllSame(renderAt("assets/scenes/default.json", threads, sets), threads);
    }
    requireAllSame(renderAt("assets/scenes/study/cube100.json", threads, {"render.width=256", "render.height=144", "render.msaa=4"}),
                   threads);
}

TEST_CASE("batches by screen region keep submission order where equal depths meet", "[threads]") {
    // On two or more threads each thread sets up the objects whose centres fall in its band of
    // tiles, so a tile's triangles come from batches whose objects interleave in submission order;
    // the first of equally near triangles must still win. The study's cubes touch: drawing a
    // tile's batches one after the other changed pixels of cube100 at 640x360 on two threads, and
    // batches not in object order inside changed cube500 at 320x180. Two frames at each count:
    // the second one's bands come from the first one's times.
    const std::vector<int> threads = {1, 2, 2, 3, 3, 1};
    requireAllSame(renderAt("assets/scenes/study/cube100.json", threads, {"render.width=640", "render.height=360"}), threads);
    requireAllSame(renderAt("assets/scenes/study/cube500.json", threads, {"render.width=320", "render.height=180"}), threads);
}

TEST_CASE("the worker pool runs every item exactly once at any thread count", "[threads][pool]") {
    WorkerPool pool;
    for (int threads : {1, 2, 3, 8, 64, 100})
        for (int count : {0, 1, 2, 7, 240, 1000}) {
            std::vector<std::atomic<int>> runs(std::size_t(count) + 1);
            pool.parallelFor(threads, count, [&](int i) { runs[std::size_t(i)].fetch_add(1); });
            int wrong = 0;
            for (int i = 0; i < count; ++i) wrong += runs[std::size_t(i)].load() != 1;
            INFO(threads << " threads, " << count << " items");
            CHECK(wrong == 0);
            CHECK(runs[std::size_t(count)].load() == 0);
        }
}

TEST_CASE("each thread of the pool takes its own share of the items first", "[threads][pool]") {
    // Two threads, four slow items: the caller's share is items 0 and 1, the worker's 2 and 3.
    // Dealt first come first served, the caller would take 0 and then 2 while the worker ran 1.
    WorkerPool pool;
    const std::thread::id caller = std::this_thread::get_id();
    for (int frame = 0; frame < 2; ++frame) {
        std::vector<std::thread::id> ranBy(4);
        pool.parallelFor(2, 4, [&](int i) {
            ranBy[std::size_t(i)] = std::this_thread::get_id();
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        });
        CHECK(ranBy[0] == caller);
        CHECK(ranBy[1] == caller);
        CHECK(ranBy[2] != caller);
        CHECK(ranBy[3] != caller);
    }
}

TEST_CASE("the worker pool takes shares of the bounds it is given", "[threads][pool]") {
    // Two threads, five slow items, bounds {0, 1, 5}: the caller takes item 0 alone, and as it
    // is done first, it goes on with what the worker left of items 1-4 (from the front).
    WorkerPool pool;
    const std::thread::id caller = std::this_thread::get_id();
    const int bounds[] = {0, 1, 5};
    std::vector<std::thread::id> ranBy(5);
    pool.parallelFor(2, 5, [&](int i) {
        ranBy[std::size_t(i)] = std::this_thread::get_id();
        std::this_thread::sleep_for(std::chrono::milliseconds(i == 0 ? 50 : 200));
    }, bounds);
    CHECK(ranBy[0] == caller);
    CHECK(ranBy[1] != caller);
    CHECK(std::count(ranBy.begin(), ranBy.end(), caller) >= 2);  // it took a second item from the worker
}

TEST_CASE("WorkerPool::shareOf names the share that takes each item first", "[threads][pool]") {
    // Three threads, seven slow items: each thread's first item starts its share, and shareOf
    // (which the renderer uses to deal tiles to the thread that wrote their triangles) must name
    // the same shares: [0, 2) the caller's, [2, 4) and [4, 7) the workers'.
    WorkerPool pool;
    std::mutex m;
    std::map<std::thread::id, int> first;
    pool.parallelFor(3, 7, [&](int i) {
        {
            std::lock_guard<std::mutex> lock(m);
            first.emplace(std::this_thread::get_id(), i);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(60));
    });
    std::vector<int> starts;
    for (const auto& [id, i] : first) starts.push_back(i);
    std::sort(starts.begin(), starts.end());
    CHECK(starts == std::vector<int>{0, 2, 4});
    CHECK(first[std::this_thread::get_id()] == 0);
    const int expected[7] = {0, 0, 1, 1, 2, 2, 2};
    for (int i = 0; i < 7; ++i) CHECK(WorkerPool::shareOf(i, 3, 7) == expected[i]);
    // Fewer items than threads: one share per item; one thread: everything the caller's.
    for (int i = 0; i < 2; ++i) CHECK(WorkerPool::shareOf(i, 8, 2) == i);
    for (int i = 0; i < 5; ++i) CHECK(WorkerPool::shareOf(i, 1, 5) == 0);
}

TEST_CASE("an exception in any thread of the pool stops the job and reaches the caller", "[threads][pool]") {
    WorkerPool pool;
    for (int threads : {1, 2, 4}) {
        std::atomic<int> ran{0};
        INFO(threads << " threads");
        CHECK_THROWS_AS(pool.parallelFor(threads, 1000,
                                         [&](int i) {
                                             ran.fetch_add(1);
                                             if (i == 700) throw std::runtime_error("item 700");
                                         }),
                        std::runtime_error);
        // One thread stops at once. With several, how many items ran is a race (the others may
        // take every item left while the failing one records its error: all 1000 ran under
        // ThreadSanitizer once), so only one thread's count is checked.
        if (threads == 1) CHECK(ran.load() == 701);
        // The pool is usable again.
        std::atomic<int> after{0};
        pool.parallelFor(threads, 10, [&](int) { after.fetch_add(1); });
        CHECK(after.load() == 10);
    }
}

TEST_CASE("batches by screen region hold to 64 threads, with the pixels of one and two", "[threads]") {
    // The triangle id's batch field widens with the batch count (setup.h): at 16 threads and more
    // the frame still cuts its geometry by screen region (two batches a thread, one at 64) instead
    // of falling back to consecutive objects. 704x384 has 66 tiles, enough for 64 bands. Two frames
    // at each count: the second one's bands come from the first one's times.
    const std::vector<int> threads = {1, 2, 16, 16, 32, 32, 64, 64, 2, 1};
    for (const char* scene : {"assets/scenes/study/cube500.json", "assets/scenes/study/sphere500-textured.json",
                              "assets/scenes/default.json", "assets/scenes/shapes.json"}) {
        INFO(scene);
        std::vector<FrameStats> stats;
        requireAllSame(renderAt(scene, threads, {"render.width=704", "render.height=384"}, &stats), threads);
        for (std::size_t k = 0; k < threads.size(); ++k) {
            INFO(threads[k] << " threads");
            CHECK(stats[k].threads == threads[k]);
            CHECK(stats[k].batchesByRegion == (threads[k] > 1));
            if (threads[k] > 1) CHECK(stats[k].batches == (threads[k] < 64 ? 2 * threads[k] : threads[k]));
        }
    }
}
