#pragma once
// A small persistent worker pool: parallelFor(n, f) runs f(i) for i in [0,n) on `threads` threads
// (the caller is one of them) and returns when all are done. An exception thrown by f is
// rethrown to the caller. f is called through a plain pointer, never copied into a
// std::function, so a frame's parallel loops allocate nothing.
//
// Items are dealt out with affinity: thread p (the caller is 0, worker k is k + 1) first takes
// the items of its own contiguous share, [p*count/threads, (p+1)*count/threads), and only then
// takes what is left of the others' shares. A frame's loops run over the same tiles and batches
// every frame, so a tile's pixels and a batch's buffers stay in the cache of the core that used
// them last frame; dealt out first come first served, a tile changed core from one frame to the
// next about every other frame, and each of its cache lines had to be fetched from the other
// core (450 ns a round trip between this VM's two cores).
//
// A frame runs two jobs back to back, and the next frame follows at once in a flythrough, so a
// worker that has finished spins for a while before it sleeps, and the caller spins before it
// waits for the workers: waking a sleeping thread took 10-20 us each way on this VM, 2-3 % of a
// 1.2 ms frame.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <vector>

namespace texview {

class WorkerPool {
public:
    WorkerPool() = default;
    ~WorkerPool();
    WorkerPool(const WorkerPool&) = delete;
    WorkerPool& operator=(const WorkerPool&) = delete;

    // `bounds`, when given, sets the shares instead: share k is [bounds[k], bounds[k+1]), with
    // bounds[0] = 0 and bounds[min(threads, count)] = count.
    template <class F>
    void parallelFor(int threads, int count, F&& body, const int* bounds = nullptr) {
        using Body = std::remove_reference_t<F>;
        run(threads, count, [](void* b, int i) { (*static_cast<Body*>(b))(i); },
            const_cast<void*>(static_cast<const void*>(std::addressof(body))), bounds);
    }

    // The share that takes item i first in parallelFor(threads, count, ...): 0 is the caller's,
    // k the k-th worker's (shares are contiguous and as equal as they can be).
    static int shareOf(int i, int threads, int count) {
        const int shares = std::min({threads, count, kMaxShares});
        if (shares <= 1) return 0;
        int k = int(std::int64_t(i) * shares / count);  // a first guess, then the exact bounds
        while (k > 0 && i < int(std::int64_t(count) * k / shares)) --k;
        while (k + 1 < shares && i >= int(std::int64_t(count) * (k + 1) / shares)) ++k;
        return k;
    }

private:
    using Thunk = void (*)(void*, int);
    void run(int threads, int count, Thunk thunk, void* body, const int* bounds);
    void ensureWorkers(int n);
    void workerLoop(int index);
    void drain(int self);

    static constexpr int kMaxShares = 64;
    struct alignas(64) Share {
        std::atomic<int> next{0};
        int end = 0;
    };
    void take(int self);

    std::vector<std::thread> workers_;
    Share shares_[kMaxShares];
    int shareCount_ = 0;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    Thunk thunk_ = nullptr;
    void* body_ = nullptr;
    int active_ = 0;                       // workers asked to join the current job
    std::atomic<int> running_{0};          // workers still inside the current job
    std::atomic<unsigned> generation_{0};  // one more for each job
    bool stop_ = false;
    std::mutex errorMutex_;
    std::exception_ptr error_;
};

}  // namespace texview
