#include "parallel.h"

#include <algorithm>
#include <cstdint>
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

// Runs the items of one share until it is used up. An exception in any worker (say, out of
// memory) stops the job and reaches the caller.
void WorkerPool::take(int owner) {
    Share& share = shares_[owner];
    for (int i = share.next.fetch_add(1); i < share.end; i = share.next.fetch_add(1)) {
        try {
            thunk_(body_, i);
        } catch (...) {
            std::lock_guard<std::mutex> lock(errorMutex_);
            if (!error_) error_ = std::current_exception();
            for (int k = 0; k < shareCount_; ++k) shares_[k].next = shares_[k].end;
        }
    }
}

// Its own share first, then what the others have left.
void WorkerPool::drain(int self) {
    for (int k = 0; k < shareCount_; ++k) take((self + k) % shareCount_);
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
        drain(index + 1);
        std::lock_guard<std::mutex> lock(mutex_);
        if (--running_ == 0) done_.notify_all();
    }
}

void WorkerPool::run(int threads, int count, Thunk thunk, void* body) {
    const int helpers = std::min({threads, count, kMaxShares}) - 1;
    if (helpers <= 0) {
        for (int i = 0; i < count; ++i) thunk(body, i);
        return;
    }
    {
        std::lock_guard<std::mutex> lock(mutex_);
        ensureWorkers(helpers);
        thunk_ = thunk;
        body_ = body;
        shareCount_ = helpers + 1;
        for (int k = 0; k < shareCount_; ++k) {
            shares_[k].next = int(std::int64_t(count) * k / shareCount_);
            shares_[k].end = int(std::int64_t(count) * (k + 1) / shareCount_);
        }
        active_ = helpers;
        running_ = helpers;
        ++generation_;
    }
    wake_.notify_all();
    drain(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return running_ == 0; });
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

}  // namespace texview
