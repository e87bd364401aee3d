#include "video_pipe.h"

#include <texview/fileio.h>

#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <signal.h>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace texview::app {
namespace {

std::string lastLine(const std::string& path) {
    std::ifstream in(path);
    std::string line, last;
    while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    return last;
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

std::string VideoPipe::open(const std::string& file, const VideoSettings& vs) {
    // A write to an ffmpeg that has gone must fail with EPIPE and be reported, not end texview.
    std::signal(SIGPIPE, SIG_IGN);
    file_ = file;
    frameBytes_ = std::size_t(vs.width) * std::size_t(vs.height) * 4;
    // ffmpeg's messages go to a file, read when it fails: a pipe for them could fill up and stall it.
    const char* tmp = std::getenv("TMPDIR");
    std::string logTemplate = std::string(tmp && *tmp ? tmp : "/tmp") + "/texview-ffmpeg-XXXXXX";
    std::vector<char> name(logTemplate.begin(), logTemplate.end());
    name.push_back('\0');
    const int logFd = mkostemp(name.data(), O_CLOEXEC);
    if (logFd < 0) return file + ": cannot make a file for ffmpeg's messages: " + std::strerror(errno);
    logPath_ = name.data();
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
        ::close(logFd);
        return file + ": cannot open a pipe to ffmpeg: " + std::strerror(errno);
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
    ::close(logFd);
    if (rc != 0) {
        pid_ = -1;
        ::close(fds[1]);
        unlink(logPath_.c_str());
        if (rc == ENOENT)
            return file + ": a video needs the ffmpeg program (Debian package ffmpeg), and " + program +
                   " was not found";
        return file + ": cannot run " + program + ": " + std::strerror(rc);
    }
    fd_ = fds[1];
    return "";
}

std::string VideoPipe::write(const std::uint8_t* rgba) {
    if (!isOpen()) return file_ + ": the video is not open";
    std::size_t done = 0;
    while (done < frameBytes_) {
        const ssize_t n = ::write(fd_, rgba + done, frameBytes_ - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return failure("stopped taking frames");
        done += std::size_t(n);
    }
    return "";
}

std::string VideoPipe::close() {
    if (!isOpen()) return "";
    ::close(fd_);
    fd_ = -1;
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    std::string err;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        const std::string why = lastLine(logPath_);
        err = file_ + ": ffmpeg failed" + (why.empty() ? "" : ": " + oneLine(why));
        if (WIFSIGNALED(status)) err += " (signal " + std::to_string(WTERMSIG(status)) + ")";
        else err += " (exit " + std::to_string(WEXITSTATUS(status)) + ")";
    }
    unlink(logPath_.c_str());
    return err;
}

// ffmpeg went away mid-stream: wait for it and report what it said.
std::string VideoPipe::failure(const std::string& what) {
    const std::string err = close();
    return err.empty() ? file_ + ": ffmpeg " + what : err;
}

}  // namespace texview::app
