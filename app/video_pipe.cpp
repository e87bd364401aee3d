#include "video_pipe.h"

#include <texview/fileio.h>

#include <cerrno>
#include <chrono>
#include <iterator>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <signal.h>
#include <poll.h>
#include <spawn.h>
#include <sstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace texview::app {
namespace {

// The last line of ffmpeg's messages that holds more than blanks.
std::string lastLine(const std::string& text) {
    std::istringstream in(text);
    std::string line, last;
    while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    return last;
}

// Every `from` in `text` as `to`: ffmpeg names the temporary file, the user knows the -o name.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
    if (from.empty()) return text;
    for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
        text.replace(at, from.size(), to);
    return text;
}

// CPU time the process has used (user + system, all its threads), in clock ticks; -1 if gone.
long long cpuTicks(pid_t pid) {
    std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = text.rfind(')');  // the command name may hold spaces
    if (close == std::string::npos) return -1;
    std::istringstream fields(text.substr(close + 2));
    std::string f;
    long long utime = 0, stime = 0;
    for (int i = 3; i <= 15 && fields >> f; ++i) {
        if (i == 14) utime = std::atoll(f.c_str());
        if (i == 15) stime = std::atoll(f.c_str());
    }
    return utime + stime;
}

long long sizeOf(const std::string& file) {
    struct stat st {};
    return ::stat(file.c_str(), &st) == 0 ? (long long)st.st_size : -1;
}

void napMs(int ms) {
    struct timespec t {0, long(ms) * 1000000L};
    while (nanosleep(&t, &t) != 0 && errno == EINTR) {
    }
}

// 30, 29.97, 23.976...: ffmpeg reads a decimal frame rate and keeps it as a fraction.
std::string rateText(double fps) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", fps);
    return buf;
}

}  // namespace

std::string ffmpegProgram() {
    const char* p = std::getenv("TEXVIEW_FFMPEG");
    return p && *p ? p : "ffmpeg";
}

VideoPipe::~VideoPipe() {
    if (isOpen()) close();
}

std::string VideoPipe::open(const std::string& file, const std::string& name, const VideoSettings& vs,
                            const std::atomic<bool>* cancel) {
    // A write to an ffmpeg that has gone must fail with EPIPE and be reported, not end texview.
    std::signal(SIGPIPE, SIG_IGN);
    file_ = file;
    name_ = oneLine(name);
    cancel_ = cancel;
    stopped_ = false;
    frameBytes_ = std::size_t(vs.width) * std::size_t(vs.height) * 4;
    // ffmpeg's messages go to a file, read when it fails: a pipe for them could fill up and stall
    // it. The file is unlinked at once (both ends keep it open), so even a SIGKILL leaves nothing.
    const char* tmp = std::getenv("TMPDIR");
    std::string logTemplate = std::string(tmp && *tmp ? tmp : "/tmp") + "/texview-ffmpeg-XXXXXX";
    std::vector<char> logName(logTemplate.begin(), logTemplate.end());
    logName.push_back('\0');
    const int logFd = mkostemp(logName.data(), O_CLOEXEC);
    if (logFd < 0) return name_ + ": cannot make a file for ffmpeg's messages: " + std::strerror(errno);
    unlink(logName.data());
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
        ::close(logFd);
        return name_ + ": cannot open a pipe to ffmpeg: " + std::strerror(errno);
    }

    const std::string program = ffmpegProgram();
    const std::string gop = std::to_string(std::max(1, int(std::lround(vs.fps))));
    std::vector<std::string> args = {
        program, "-hide_banner", "-nostdin", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba",
        "-video_size", std::to_string(vs.width) + "x" + std::to_string(vs.height), "-framerate", rateText(vs.fps),
        "-i", "pipe:0", "-an",
        // sRGB pixels to BT.709 4:2:0, tagged so players decode them with the same matrix.
        "-vf", std::string("scale=out_color_matrix=bt709:out_range=tv,format=") + (vs.fullChroma ? "yuv444p" : "yuv420p"),
        "-colorspace", "bt709",
        "-color_primaries", "bt709", "-color_trc", "bt709", "-color_range", "tv",
        "-c:v", "libx264", "-preset", "medium", "-crf", std::to_string(vs.crf),
        // A keyframe a second: seekable, and (MP4) a fragment a second.
        "-g", gop};
    if (vs.container == VideoContainer::Mp4) {
        // Fragmented: every finished fragment plays even if the file is never closed.
        for (const char* a : {"-movflags", "+frag_keyframe+empty_moov+default_base_moof", "-f", "mp4"}) args.push_back(a);
    } else {
        for (const char* a : {"-f", "matroska"}) args.push_back(a);
    }
    args.push_back("-y");
    args.push_back(file);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);

    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    posix_spawn_file_actions_adddup2(&actions, logFd, STDERR_FILENO);
    posix_spawn_file_actions_adddup2(&actions, logFd, STDOUT_FILENO);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    // Its own process group (a Ctrl+C reaches texview only, which then ends the input), and the
    // signals texview ignores (SIGPIPE) back to their defaults.
    sigset_t defaults;
    sigemptyset(&defaults);
    for (int sig : {SIGPIPE, SIGINT, SIGTERM}) sigaddset(&defaults, sig);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
    const int rc = posix_spawnp(&pid_, program.c_str(), &actions, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
    ::close(fds[0]);
    if (rc != 0) {
        pid_ = -1;
        ::close(fds[1]);
        ::close(logFd);
        if (rc == ENOENT)
            return name_ + ": a video needs the ffmpeg program (Debian package ffmpeg), and " + oneLine(program) +
                   " was not found";
        return name_ + ": cannot run " + oneLine(program) + ": " + std::strerror(rc);
    }
    logFd_ = logFd;
    fd_ = fds[1];
    // Non-blocking, so that a write to an ffmpeg that stopped reading waits in poll() and sees the
    // cancel flag, whichever thread the signal reached.
    fcntl(fd_, F_SETFL, fcntl(fd_, F_GETFL) | O_NONBLOCK);
    return "";
}

std::string VideoPipe::write(const std::uint8_t* rgba) {
    if (!isOpen()) return name_ + ": the video is not open";
    using Clock = std::chrono::steady_clock;
    auto lastTaken = Clock::now();
    std::size_t done = 0;
    while (done < frameBytes_) {
        const ssize_t n = ::write(fd_, rgba + done, frameBytes_ - done);
        if (n > 0) {
            done += std::size_t(n);
            lastTaken = Clock::now();
            continue;
        }
        if (n < 0 && errno != EINTR && errno != EAGAIN) return failure("stopped taking frames");
        // Stopped: the frame is finished while ffmpeg keeps taking bytes; one it has taken none of
        // for a second is dropped (ffmpeg drops a cut-off last frame), and the frames before it
        // are the video.
        if (cancel_ && cancel_->load() && std::chrono::duration<double>(Clock::now() - lastTaken).count() > 1.0) {
            stopped_ = true;
            return "";
        }
        struct pollfd p {fd_, POLLOUT, 0};
        poll(&p, 1, 100);
    }
    return "";
}

std::string VideoPipe::close() {
    if (!isOpen()) return "";
    ::close(fd_);
    fd_ = -1;
    // Waits for ffmpeg to finish the file. Once the export is stopped, an ffmpeg that neither uses
    // CPU nor writes for kStallS is hung (or never read its input): it is ended, so that the
    // first Ctrl+C always ends the export.
    int status = 0;
    bool ended = false;
    using Clock = std::chrono::steady_clock;
    auto lastProgress = Clock::now();
    long long lastCpu = -2, lastSize = -2;
    for (int polls = 0;; ++polls) {
        const pid_t got = waitpid(pid_, &status, WNOHANG);
        if (got == pid_) break;
        if (got < 0 && errno != EINTR) break;
        if (cancel_ && cancel_->load() && polls % 5 == 0) {
            const long long cpu = cpuTicks(pid_), size = sizeOf(file_);
            if (cpu != lastCpu || size != lastSize) {
                lastCpu = cpu;
                lastSize = size;
                lastProgress = Clock::now();
            } else if (std::chrono::duration<double>(Clock::now() - lastProgress).count() > kStallS && !ended) {
                kill(-pid_, SIGKILL);  // its process group: a wrapper script and what it runs
                kill(pid_, SIGKILL);
                ended = true;
            }
        }
        napMs(20);
    }
    pid_ = -1;
    std::string err;
    if (ended) {
        err = name_ + ": ffmpeg made no progress for " + std::to_string(int(kStallS)) + " s after the stop and was ended";
    } else if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        const std::string why = ffmpegSaid();
        err = name_ + ": ffmpeg failed" + (why.empty() ? "" : ": " + why);
        if (WIFSIGNALED(status)) err += " (signal " + std::to_string(WTERMSIG(status)) + ")";
        else err += " (exit " + std::to_string(WEXITSTATUS(status)) + ")";
    }
    ::close(logFd_);
    logFd_ = -1;
    return err;
}

// ffmpeg's last line of messages, one line, the temporary file called by the user's name.
std::string VideoPipe::ffmpegSaid() {
    std::string text;
    if (logFd_ >= 0 && lseek(logFd_, 0, SEEK_SET) == 0) {
        char buf[4096];
        ssize_t n;
        while ((n = ::read(logFd_, buf, sizeof buf)) > 0 && text.size() < (std::size_t(1) << 20)) text.append(buf, std::size_t(n));
    }
    return oneLine(replaced(lastLine(text), file_, name_));
}

// ffmpeg went away mid-stream: wait for it and report what it said.
std::string VideoPipe::failure(const std::string& what) {
    const std::string err = close();
    return err.empty() ? name_ + ": ffmpeg " + what : err;
}

}  // namespace texview::app
