#pragma once
// A small persistent worker pool: parallelFor(n, f) runs f(i) for i in [0,n) on `threads` threads
// (the caller is one of them) and returns when all are done. An exception thrown by f is
// rethrown to the caller. f is called through a plain pointer, never copied into a
// std::function, so a frame's parallel loops allocate nothing.
#include <atomic>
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

    template <class F>
    void parallelFor(int threads, int count, F&& body) {
        using Body = std::remove_reference_t<F>;
        run(threads, count, [](void* b, int i) { (*static_cast<Body*>(b))(i); },
            const_cast<void*>(static_cast<const void*>(std::addressof(body))));
    }

private:
    using Thunk = void (*)(void*, int);
    void run(int threads, int count, Thunk thunk, void* body);
    void ensureWorkers(int n);
    void workerLoop(int index);
    void drain();

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    Thunk thunk_ = nullptr;
    void* body_ = nullptr;
    std::atomic<int> next_{0};
    int count_ = 0;
    int active_ = 0;          // workers asked to join the current job
    int running_ = 0;         // workers still inside the current job
    unsigned generation_ = 0;
    bool stop_ = false;
    std::mutex errorMutex_;
    std::exception_ptr error_;
};

}  // namespace texview
