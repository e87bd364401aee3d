#include "parallel.h"

#include <algorithm>
#include <chrono>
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

namespace {

// How long a thread spins on a condition before it sleeps on it.
constexpr std::chrono::microseconds kSpin{200};

// Spins until done() holds or kSpin has passed; returns done().
template <class Done>
bool spinUntil(Done done) {
    const auto until = std::chrono::steady_clock::now() + kSpin;
    for (;;) {
        for (int i = 0; i < 64; ++i) {
            if (done()) return true;
#if defined(__x86_64__) || defined(__i386__)
            __builtin_ia32_pause();
#endif
        }
        if (std::chrono::steady_clock::now() > until) return done();
    }
}

}  // namespace

void WorkerPool::workerLoop(int index) {
    unsigned seen = 0;
    for (;;) {
        const auto posted = [&] { return generation_.load(std::memory_order_acquire) != seen; };
        if (!spinUntil(posted)) {
            std::unique_lock<std::mutex> lock(mutex_);
            wake_.wait(lock, [&] { return stop_ || posted(); });
        }
        bool joins;
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (stop_) return;
            seen = generation_.load(std::memory_order_relaxed);
            joins = index < active_;
        }
        if (!joins) continue;
        drain(index + 1);
        if (running_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
            std::lock_guard<std::mutex> lock(mutex_);  // the caller is either spinning or waiting
            done_.notify_all();
        }
    }
}

void WorkerPool::run(int threads, int count, Thunk thunk, void* body, const int* bounds) {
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
            shares_[k].next = bounds ? bounds[k] : int(std::int64_t(count) * k / shareCount_);
            shares_[k].end = bounds ? bounds[k + 1] : int(std::int64_t(count) * (k + 1) / shareCount_);
        }
        active_ = helpers;
        running_.store(helpers, std::memory_order_relaxed);
        generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    drain(0);
    const auto finished = [&] { return running_.load(std::memory_order_acquire) == 0; };
    if (!spinUntil(finished)) {
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, finished);
    }
    std::lock_guard<std::mutex> errorLock(errorMutex_);
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

}  // namespace texview
