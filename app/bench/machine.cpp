#include "machine.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace texview::app {
namespace {

using Clock = std::chrono::steady_clock;

bool pinTo(int cpu) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
}

// 64 independent multiply-add chains (16 SSE registers): the floating-point throughput of the
// core, which a busy neighbour on the same physical core (another guest's hyperthread) takes
// from, ~20 ms.
double coreMs(int cpu) {
    double ms = 0;
    std::thread t([&] {
        if (!pinTo(cpu)) return;
        float a[64];
        for (int i = 0; i < 64; ++i) a[i] = float(i);
        const float b = 0.999999f;
        const auto t0 = Clock::now();
        for (int i = 0; i < 4'000'000; ++i)
            for (float& x : a) x = x * b + 0.5f;
        ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        volatile float sink = a[0] + a[7];
        (void)sink;
    });
    t.join();
    return ms;
}

// One cache line bounced between cpu a and cpu b: nanoseconds a round trip. At most 20 000 trips
// or 200 ms (two threads that end up on one core make a trip a time slice).
double roundTripNs(int a, int b) {
    alignas(64) std::atomic<int> flag{0};
    constexpr int kTrips = 20000, kStop = -1;
    std::atomic<bool> ready{false};
    std::thread other([&] {
        pinTo(b);
        ready = true;
        for (int i = 0;; ++i) {
            int f;
            while ((f = flag.load(std::memory_order_acquire)) != 2 * i + 1)
                if (f == kStop) return;
            flag.store(2 * i + 2, std::memory_order_release);
        }
    });
    double ns = 0;
    std::thread self([&] {
        pinTo(a);
        while (!ready) std::this_thread::yield();
        const auto t0 = Clock::now();
        const auto limit = t0 + std::chrono::milliseconds(200);
        int trips = 0;
        for (; trips < kTrips; ++trips) {
            if (trips % 256 == 0 && Clock::now() > limit) break;
            flag.store(2 * trips + 1, std::memory_order_release);
            while (flag.load(std::memory_order_acquire) != 2 * trips + 2) {
            }
        }
        ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / std::max(1, trips);
        flag.store(kStop, std::memory_order_release);
    });
    self.join();
    other.join();
    return ns;
}

}  // namespace

int runProbe() {
    cpu_set_t allowed;
    std::vector<int> cpus;
    if (sched_getaffinity(0, sizeof allowed, &allowed) == 0)
        for (int c = 0; c < CPU_SETSIZE; ++c)
            if (CPU_ISSET(c, &allowed)) cpus.push_back(c);
    if (cpus.empty()) cpus.push_back(0);
    std::vector<double> ms;
    for (int c : cpus) ms.push_back(coreMs(c));
    double sum = 0, best = 0;
    for (double m : ms) sum += 1 / m, best = std::max(best, 1 / m);
    std::printf("{\"cpus\": [");
    for (std::size_t i = 0; i < cpus.size(); ++i) std::printf("%s%d", i ? ", " : "", cpus[i]);
    std::printf("], \"core_ms\": [");
    for (std::size_t i = 0; i < ms.size(); ++i) std::printf("%s%.2f", i ? ", " : "", ms[i]);
    std::printf("], \"capacity\": %.2f, \"round_trip_ns\": [", sum / best);
    // With one thread per core a waiting side spins on a core of its own; with one core, none.
    for (std::size_t i = 1; i < cpus.size(); ++i) std::printf("%s%.0f", i > 1 ? ", " : "", roundTripNs(cpus[0], cpus[i]));
    std::printf("]}\n");
    return 0;
}

}  // namespace texview::app
