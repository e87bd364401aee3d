#include "parallel.h"

#include <algorithm>
#include <utility>

namespace texview {

WorkerPool::~WorkerPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    wake_.notify_all();
    for (auto& t : workers_) t.join();
}

void WorkerPool::ensureWorkers(int n) {
    while (int(workers_.size()) < n) {
        const int index = int(workers_.size());
        workers_.emplace_back([this, index] { workerLoop(index); });
    }
}

// An exception in any worker (say, out of memory) stops the job and reaches the caller.
void WorkerPool::drain() {
    for (int i = next_.fetch_add(1); i < count_; i = next_.fetch_add(1)) {
        try {
            thunk_(body_, i);
        } catch (...) {
            std::lock_guard<std::mutex> lock(errorMutex_);
            if (!error_) error_ = std::current_exception();
            next_ = count_;
        }
    }
}

void WorkerPool::workerLoop(int index) {
    unsigned seen = 0;
    for (;;) {
        {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || (generation_ != seen && index < active_); });
            if (stop_) return;
            seen = generation_;
        }
        drain();
        std::lock_guard<std::mutex> lock(mutex_);
        if (--running_ == 0) done_.notify_all();
    }
}

void WorkerPool::run(int threads, int count, Thunk thunk, void* body) {
    const int helpers = std::min(threads, count) - 1;
    if (helpers <= 0) {
        for (int i = 0; i < count; ++i) thunk(body, i);
        return;
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ensureWorkers(helpers);
        thunk_ = thunk;
        body_ = body;
        count_ = count;
        next_ = 0;
        active_ = helpers;
        running_ = helpers;
        ++generation_;
    }
    wake_.notify_all();
    drain();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return running_ == 0; });
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

}  // namespace texview
