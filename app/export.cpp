#include "export.h"

#include "video_pipe.h"

#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/renderer.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>
#include <unistd.h>
#include <vector>

namespace texview::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr double kMaxFps = 1000;  // the message in checkExport says it too
// 10 million frames: 46 hours at 60 fps. A path file's times are unbounded, and the export keeps
// a byte a frame (--resume's list).
constexpr int kMaxFrames = 10000000;

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// The one integer conversion of a sequence pattern: where it starts, its length, its width and
// whether it pads with zeros. Anything else after a '%' but "%%" is refused (the pattern is never
// handed to printf).
struct Conversion {
    std::size_t at = std::string::npos, length = 0;
    int width = 0;
    bool zeros = false;
};

Result<Conversion> findConversion(const std::string& pattern) {
    Conversion c;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (pattern[i] != '%') continue;
        if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        const bool zeros = j < pattern.size() && pattern[j] == '0';
        if (zeros) ++j;
        int width = 0;
        while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100)
            width = width * 10 + (pattern[j++] - '0');
        if (j >= pattern.size() || pattern[j] != 'd' || width > 12)
            return Result<Conversion>::failure(oneLine(pattern) + ": a frame pattern takes one %d (such as %05d) and "
                                               "%% for a percent sign, nothing else after a %");
        if (c.at != std::string::npos)
            return Result<Conversion>::failure(oneLine(pattern) + ": a frame pattern takes one %d, this one has two");
        c = {i, j + 1 - i, width, zeros};
        i = j;
    }
    if (c.at == std::string::npos)
        return Result<Conversion>::failure(oneLine(pattern) + ": no %d for the frame number (a video ends in .mp4 or "
                                           ".mkv, a frame sequence is a pattern such as frames/%05d.png)");
    return c;
}

std::string folderOf(const std::string& file) {
    const fs::path parent = fs::path(file).parent_path();
    return parent.empty() ? "." : parent.string();
}

// The folder exists (made if missing) and takes a new file: tried with one, then removed.
std::string checkFolder(const std::string& folder) {
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) return oneLine(folder) + ": cannot make the folder: " + ec.message();
    std::string probe = (fs::path(folder) / ".texview-export-XXXXXX").string();
    const int fd = mkstemp(probe.data());
    if (fd < 0) return oneLine(folder) + ": cannot write in this folder: " + std::strerror(errno);
    ::close(fd);
    unlink(probe.c_str());
    return "";
}

// Whether `program` can be run: a path, or a name found on the PATH.
bool canRun(const std::string& program) {
    if (program.find('/') != std::string::npos) return access(program.c_str(), X_OK) == 0;
    const char* path = std::getenv("PATH");
    std::string dirs = path ? path : "/usr/bin:/bin";
    std::size_t from = 0;
    while (from <= dirs.size()) {
        std::size_t to = dirs.find(':', from);
        if (to == std::string::npos) to = dirs.size();
        const std::string dir = to > from ? dirs.substr(from, to - from) : ".";
        const std::string candidate = dir + "/" + program;
        if (access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return true;
        from = to + 1;
    }
    return false;
}

// Beside the video, under a name of its own: "fly.partial-Ab12Cd.mp4" (renamed to fly.mp4 at the
// end; a killed export leaves it there, and it plays).
Result<std::string> makeVideoTemp(const std::string& out) {
    const fs::path p(out);
    const std::string ext = p.extension().string();
    std::string name = (p.parent_path() / (p.stem().string() + ".partial-XXXXXX" + ext)).string();
    const int fd = mkstemps(name.data(), int(ext.size()));
    if (fd < 0) return Result<std::string>::failure(oneLine(out) + ": cannot write beside it: " + std::strerror(errno));
    fchmod(fd, mode_t(newFileMode()));
    ::close(fd);
    return name;
}

// The finished (or stopped) video to its name: its bytes to disk first, then the rename, then
// the folder, so a crash leaves the old file or the new one.
std::string publish(const std::string& temp, const std::string& out) {
    const int fd = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
        fsync(fd);
        ::close(fd);
    }
    if (std::rename(temp.c_str(), out.c_str()) != 0)
        return oneLine(out) + ": cannot rename " + oneLine(temp) + " to it: " + std::strerror(errno);
    const int dir = ::open(folderOf(out).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        fsync(dir);
        ::close(dir);
    }
    return "";
}

int resolvedThreads(const Scene& scene) {
    const int hardware = std::max(1, int(std::thread::hardware_concurrency()));
    return std::min(scene.render.threads > 0 ? scene.render.threads : hardware, 64);
}

}  // namespace

int crfOf(VideoQuality q) { return q == VideoQuality::High ? 6 : 18; }

Result<ExportKind> exportKindOf(const std::string& out) {
    if (endsWith(out, ".mp4") || endsWith(out, ".mkv")) return ExportKind::Video;
    Result<Conversion> c = findConversion(out);
    if (!c) return Result<ExportKind>::failure(c.error());
    if (out.find('/', c->at) != std::string::npos)
        return Result<ExportKind>::failure(oneLine(out) + ": the frame number (%d) belongs in the file name, not a folder");
    if (!endsWith(out, ".png"))
        return Result<ExportKind>::failure(oneLine(out) + ": frames are written as PNG: the pattern must end in .png");
    return ExportKind::Sequence;
}

std::string sequenceFileName(const std::string& pattern, int frame) {
    const Result<Conversion> c = findConversion(pattern);
    std::string number = std::to_string(frame);
    std::string out;
    for (std::size_t i = 0; i < pattern.size(); ++i) {
        if (c && i == c->at) {
            if (int(number.size()) < c->width) out.append(std::size_t(c->width) - number.size(), c->zeros ? '0' : ' ');
            out += number;
            i += c->length - 1;
        } else {
            out += pattern[i];
            if (pattern[i] == '%' && i + 1 < pattern.size() && pattern[i + 1] == '%') ++i;
        }
    }
    return out;
}

bool isCompletePng(const std::string& file, int width, int height) {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    if (!in) return false;
    const std::streamoff size = in.tellg();
    static const unsigned char kHead[16] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    static const unsigned char kEnd[12] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
    if (size < 57) return false;
    unsigned char head[24], end[12];
    in.seekg(0);
    in.read(reinterpret_cast<char*>(head), sizeof head);
    in.seekg(size - 12);
    in.read(reinterpret_cast<char*>(end), sizeof end);
    if (!in || std::memcmp(head, kHead, sizeof kHead) != 0 || std::memcmp(end, kEnd, sizeof kEnd) != 0) return false;
    const auto be32 = [](const unsigned char* p) { return (long(p[0]) << 24) | (long(p[1]) << 16) | (long(p[2]) << 8) | p[3]; };
    return be32(head + 16) == width && be32(head + 20) == height;
}

std::string checkExport(const ExportJob& job) {
    if (!(job.fps > 0 && job.fps <= kMaxFps)) {
        char got[32];
        std::snprintf(got, sizeof got, "%g", job.fps);
        return "frames a second (--fps) must be in (0, 1000], got " + std::string(got);
    }
    Result<ExportKind> kind = exportKindOf(job.out);
    if (!kind) return kind.error();
    if (const int n = pathFrameCount(job.path, job.fps); n > kMaxFrames) {
        char got[96];
        std::snprintf(got, sizeof got, "%.6g s at %g fps is %.6g frames", pathDuration(job.path), job.fps,
                      std::max(double(n), std::ceil(pathDuration(job.path) * job.fps)));
        return "the camera path's " + std::string(got) + ", more than the 10000000 an export takes";
    }
    const int w = job.scene.render.width, h = job.scene.render.height;
    if (*kind == ExportKind::Video) {
        if (job.resume) return oneLine(job.out) + ": --resume continues an image sequence; a video is written whole";
        if (job.crf && (*job.crf < 0 || *job.crf > 51))
            return "video quality (--crf) must be in [0, 51], got " + std::to_string(*job.crf);
        if (w % 2 != 0 || h % 2 != 0)
            return oneLine(job.out) + ": H.264 (4:2:0) needs an even width and height, got " + std::to_string(w) + "x" +
                   std::to_string(h);
        if (!canRun(ffmpegProgram()))
            return oneLine(job.out) + ": a video needs the ffmpeg program (Debian package ffmpeg), and " +
                   oneLine(ffmpegProgram()) + " was not found";
    }
    return checkFolder(folderOf(job.out));
}

ExportResult runExport(const ExportJob& job, const std::atomic<bool>& cancel,
                       const std::function<void(const ExportProgress&)>& progress) {
    const auto t0 = Clock::now();
    ExportResult r;
    r.error = checkExport(job);
    if (!r.error.empty()) return r;
    r.total = pathFrameCount(job.path, job.fps);
    const bool video = *exportKindOf(job.out) == ExportKind::Video;
    const int width = job.scene.render.width, height = job.scene.render.height;

    // Output: a pipe into ffmpeg writing a temporary file beside the video, or one PNG a frame.
    VideoPipe pipe;
    std::string temp;
    if (video) {
        Result<std::string> t = makeVideoTemp(job.out);
        if (!t) {
            r.error = t.error();
            return r;
        }
        temp = *t;
        VideoSettings vs;
        vs.width = width;
        vs.height = height;
        vs.fps = job.fps;
        vs.crf = job.crf.value_or(crfOf(job.quality));
        vs.fullChroma = job.quality == VideoQuality::High;
        vs.container = endsWith(job.out, ".mkv") ? VideoContainer::Mkv : VideoContainer::Mp4;
        r.error = pipe.open(temp, vs);
        if (!r.error.empty()) {
            unlink(temp.c_str());
            return r;
        }
    }
    std::vector<char> skip(std::size_t(r.total), 0);
    if (!video && job.resume)
        for (int k = 0; k < r.total; ++k)
            if (isCompletePng(sequenceFileName(job.out, k), width, height)) {
                skip[std::size_t(k)] = 1;
                ++r.skipped;
            }

    // The frames are claimed in order. A video takes them in order too: a frame rendered early
    // waits for its turn. A sequence's files are written by whichever thread rendered them.
    const int threads = resolvedThreads(job.scene);
    const int workers = job.split == ExportSplit::Frames ? std::max(1, std::min(threads, r.total - r.skipped)) : 1;
    std::atomic<int> next{0};
    std::mutex m;
    std::condition_variable turn;
    int nextToWrite = 0, done = r.skipped, rendered = 0;
    std::string error;
    const auto report = [&] {  // under m
        ExportProgress p;
        p.done = done;
        p.skipped = r.skipped;
        p.total = r.total;
        const double s = std::chrono::duration<double>(Clock::now() - t0).count();
        p.framesPerS = s > 0 ? rendered / s : 0;
        p.secondsLeft = p.framesPerS > 0 ? (r.total - done) / p.framesPerS : 0;
        if (progress) progress(p);
    };
    const auto fail = [&](std::string why) {  // under m
        if (error.empty()) error = std::move(why);
        turn.notify_all();
    };
    const auto work = [&] {
        Renderer renderer;
        Framebuffer fb;
        Scene scene = job.scene;
        if (workers > 1) scene.render.threads = 1;
        for (;;) {
            {
                std::lock_guard<std::mutex> lock(m);
                if (cancel.load() || !error.empty()) return;
            }
            const int k = next.fetch_add(1);
            if (k >= r.total) return;
            if (skip[std::size_t(k)]) continue;
            scene.camera = cameraAt(job.path, pathFrameTime(k, job.fps), job.scene.camera);
            renderer.render(scene, fb);
            // A missing texture draws as the placeholder: no frame of it is kept (SPEC §5).
            const std::vector<std::string> messages = renderer.takeMessages();
            std::string why = messages.empty() ? "" : job.scenePath + ": " + messages.front();
            if (video) {
                std::unique_lock<std::mutex> lock(m);
                turn.wait(lock, [&] { return nextToWrite == k || !error.empty(); });
                if (!error.empty()) return;
                if (why.empty()) why = pipe.write(fb.bytes());
                if (!why.empty()) return fail(why);
                ++nextToWrite;
                ++done;
                ++rendered;
                turn.notify_all();
                report();
            } else {
                if (why.empty()) why = writePng(sequenceFileName(job.out, k), fb.width, fb.height, fb.bytes());
                std::lock_guard<std::mutex> lock(m);
                if (!why.empty()) return fail(why);
                ++done;
                ++rendered;
                report();
            }
        }
    };
    // Out of memory in any thread: the export stops with a message, never an abort.
    const auto guarded = [&] {
        try {
            work();
        } catch (const std::exception& e) {
            std::lock_guard<std::mutex> lock(m);
            fail(std::string("cannot finish the export: ") + e.what());
        }
    };
    std::vector<std::thread> pool;
    try {
        for (int w = 1; w < workers; ++w) pool.emplace_back(guarded);
    } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(m);
        fail(std::string("cannot start the export's threads: ") + e.what());
    }
    guarded();
    for (std::thread& t : pool) t.join();

    r.frames = done;
    r.stopped = error.empty() && done < r.total;
    r.error = error;
    if (video) {
        const std::string closed = pipe.close();
        if (r.error.empty()) r.error = closed;
        if (r.error.empty() && done > 0) r.error = publish(temp, job.out);
        else unlink(temp.c_str());
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
}

}  // namespace texview::app
