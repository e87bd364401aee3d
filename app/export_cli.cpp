// The export on the command line: progress on stderr and a stop on Ctrl+C or kill that leaves
// what was done usable (export.h).
#include "export.h"

#include <texview/fileio.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <unistd.h>

namespace texview::app {
namespace {

std::atomic<int> gStopSignal{0};
std::atomic<bool> gStop{false};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<bool>::is_always_lock_free,
              "set from a signal handler");

// The first SIGINT or SIGTERM asks the export to stop after the frames in flight; a second one
// ends texview at once (a video's ffmpeg still finishes the partial file, export.h).
extern "C" void onStopSignal(int sig) {
    if (gStopSignal.exchange(sig) != 0) {
        std::signal(sig, SIG_DFL);
        std::raise(sig);
    }
    gStop = true;
}

// Where stderr is not a terminal (a log, CI), a line this often.
constexpr double kLogIntervalS = 5;
constexpr double kTerminalIntervalS = 0.25;

std::string clock(double s) {
    const long t = long(s + 0.5);
    char buf[32];
    if (t >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
    else std::snprintf(buf, sizeof buf, "%ld:%02ld", t / 60, t % 60);
    return buf;
}

}  // namespace

int runExportCommand(const ExportJob& job) {
    std::string err = checkExport(job);
    if (!err.empty()) {
        std::fprintf(stderr, "texview: %s\n", err.c_str());
        return 2;
    }
    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    struct sigaction oldInt {}, oldTerm {};
    sigaction(SIGINT, &sa, &oldInt);
    sigaction(SIGTERM, &sa, &oldTerm);

    const bool terminal = isatty(STDERR_FILENO) == 1;
    const std::string name = oneLine(job.out);  // a newline in the name never splits a message
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    double lastS = -1e9;
    bool drawn = false;
    const auto progress = [&](const ExportProgress& p) {
        const double s = std::chrono::duration<double>(Clock::now() - t0).count();
        const bool last = p.done == p.total;
        if (s - lastS < (terminal ? kTerminalIntervalS : kLogIntervalS) && !(last && terminal)) return;
        lastS = s;
        char line[256];
        std::snprintf(line, sizeof line, "%s: %d of %d frames%s, %.1f frames/s, %s left", name.c_str(), p.done,
                      p.total, p.skipped ? (" (" + std::to_string(p.skipped) + " kept)").c_str() : "", p.framesPerS,
                      clock(p.secondsLeft).c_str());
        if (terminal) std::fprintf(stderr, "\r\033[Ktexview: %s", line);
        else std::fprintf(stderr, "texview: %s\n", line);
        drawn = terminal;
    };
    const ExportResult r = runExport(job, gStop, progress);
    if (drawn) std::fputc('\n', stderr);
    sigaction(SIGINT, &oldInt, nullptr);
    sigaction(SIGTERM, &oldTerm, nullptr);

    if (!r.error.empty()) {
        std::fprintf(stderr, "texview: %s\n", r.error.c_str());
        return 2;
    }
    const int sig = gStopSignal.load();
    const double rate = r.seconds > 0 ? (r.frames - r.skipped) / r.seconds : 0;
    if (r.stopped) {
        const std::string kept = r.backup.empty() ? "" : "; the previous video is kept as " + oneLine(r.backup);
        if (*exportKindOf(job.out) == ExportKind::Video)
            std::fprintf(stderr, "texview: stopped: %s holds the first %d of %d frames (%.2f s of video)%s\n", name.c_str(),
                         r.frames, r.total, r.frames / job.fps, kept.c_str());
        else
            std::fprintf(stderr, "texview: stopped after %d of %d frames; the same command with --resume finishes %s\n",
                         r.frames, r.total, name.c_str());
        return 128 + (sig ? sig : SIGINT);
    }
    std::printf("wrote %s (%d frames%s, %dx%d at %g fps, %.1f s in %.1f s: %.1f frames/s)\n", name.c_str(), r.frames,
                r.skipped ? (", " + std::to_string(r.skipped) + " kept").c_str() : "", job.scene.render.width,
                job.scene.render.height, job.fps, r.total / job.fps, r.seconds, rate);
    return 0;
}

}  // namespace texview::app
