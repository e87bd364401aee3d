#include "export.h"

#include "outputs.h"
#include "video_pipe.h"

#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/renderer.h>

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstdint>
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

constexpr double kMaxFps = 1000;  // the message in checkExport says both
// A frame every 1000 s. ffmpeg's MP4 muxer fails below about 1e-5 fps ("av_interleaved_write_frame():
// Invalid argument", after every frame was rendered); one bound for videos and sequences alike.
constexpr double kMinFps = 0.001;
// 10 million frames: 46 hours at 60 fps. A path file's times are unbounded, and the export keeps
// a byte a frame (--resume's list).
constexpr int kMaxFrames = 10000000;

// Case-blind: x.MP4 is a video, F%d.PNG a sequence.
bool endsWith(const std::string& s, const std::string& tail) {
    if (s.size() < tail.size()) return false;
    for (std::size_t i = 0; i < tail.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i]) return false;
    return true;
}

// The shortest decimal that reads back as `v` (1000.0001, not 1000).
std::string shortest(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

// 64-bit FNV-1a, as 16 hex digits.
std::string hashText(const std::string& text) {
    std::uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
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

// Where a video named `out` goes: `out` itself, or the file a symbolic link there points at (the
// link is kept, as writeFileAtomic keeps it for a PNG). Refused as a PNG would be: a folder, a
// FIFO or a device, a dangling or looping link, a write-protected file.
Result<std::string> videoTarget(const std::string& out) {
    const std::string problem = regularFileProblem(out);
    if (problem == "no such file") return out;
    if (!problem.empty()) return Result<std::string>::failure("cannot write " + oneLine(out) + ": " + problem);
    struct stat st {};
    if (::stat(out.c_str(), &st) != 0) return Result<std::string>::failure("cannot write " + oneLine(out) + ": " + std::strerror(errno));
    std::string target = out;
    struct stat lst {};
    if (::lstat(out.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
        std::error_code ec;
        target = fs::canonical(out, ec).string();
        if (ec) return Result<std::string>::failure("cannot write " + oneLine(out) + ": " + ec.message());
    }
    if ((st.st_mode & 0222) == 0 || ::access(target.c_str(), W_OK) != 0) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
        return Result<std::string>::failure("cannot write " + oneLine(out) + ": is write-protected (mode " + mode + ")");
    }
    return target;
}

// Beside the video, under a name of its own: "fly.partial-Ab12Cd.mp4" (renamed to fly.mp4 at the
// end; a killed export leaves it there, and it plays). It takes the mode of the file it replaces.
Result<std::string> makeVideoTemp(const std::string& target, const std::string& out) {
    const fs::path p(target);
    const std::string ext = p.extension().string();
    std::string name = (p.parent_path() / (p.stem().string() + ".partial-XXXXXX" + ext)).string();
    const int fd = mkstemps(name.data(), int(ext.size()));
    if (fd < 0) return Result<std::string>::failure(oneLine(out) + ": cannot write beside it: " + std::strerror(errno));
    struct stat st {};
    fchmod(fd, ::stat(target.c_str(), &st) == 0 ? st.st_mode & 07777 : mode_t(newFileMode()));
    ::close(fd);
    return name;
}

// The finished (or stopped) video to its name: its bytes to disk first, then the rename, then
// the folder, so a crash leaves the old file or the new one. An empty file (an ffmpeg that
// exited 0 and wrote nothing) is refused, the old video kept. With `backup`, a file already at
// `target` is kept as TARGET.bak first (a hard link, so `target` is never missing).
std::string publish(const std::string& temp, const std::string& target, const std::string& out, std::string* backup) {
    struct stat st {};
    if (::stat(temp.c_str(), &st) != 0 || st.st_size == 0)
        return oneLine(out) + ": ffmpeg exited without writing the video (0 bytes); nothing was replaced";
    const int fd = ::open(temp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
        fsync(fd);
        ::close(fd);
    }
    if (backup && regularFileProblem(target).empty()) {
        const std::string bak = target + ".bak";
        unlink(bak.c_str());
        if (::link(target.c_str(), bak.c_str()) != 0 && std::rename(target.c_str(), bak.c_str()) != 0)
            return oneLine(out) + ": cannot keep the previous video as " + oneLine(bak) + ": " + std::strerror(errno);
        *backup = target == out ? out + ".bak" : bak;
    }
    if (std::rename(temp.c_str(), target.c_str()) != 0)
        return oneLine(out) + ": cannot rename " + oneLine(temp) + " to it: " + std::strerror(errno);
    const int dir = ::open(folderOf(target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        fsync(dir);
        ::close(dir);
    }
    return "";
}

// The sequence's file names already on disk that frames 0..total-1 would write: each must be a
// regular file (a FIFO would block the export, a folder fail it after rendering), writable,
// and none of the inputs (the scene, its textures and meshes, the path file named like a frame
// would be replaced by it). Listed from the folder, so a link or another spelling is caught.
std::string frameFilesProblem(const ExportJob& job, int total) {
    const fs::path pattern(job.out);
    const std::string folder = folderOf(job.out), patternName = pattern.filename().string();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return "";
    std::vector<InputFile> inputs = sceneInputs(job.scene, job.scenePath);
    for (const auto& [file, role] : job.inputs) inputs.push_back({file, role});
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const std::optional<int> k = frameOfName(patternName, name);
        if (!k || *k >= total) continue;
        const std::string file = (fs::path(folder) / name).string();
        const std::string shown = "cannot write " + oneLine(sequenceFileName(job.out, *k)) + " (frame " +
                                  std::to_string(*k) + " of " + oneLine(job.out) + "): ";
        if (std::string problem = regularFileProblem(file); !problem.empty()) return shown + problem;
        for (const InputFile& in : inputs)
            if (!in.path.empty() && sameFile(file, in.path)) return shown + "it is " + in.role;
        struct stat st {};
        if (::stat(file.c_str(), &st) == 0 && ((st.st_mode & 0222) == 0 || ::access(file.c_str(), W_OK) != 0)) {
            char mode[8];
            std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
            return shown + "is write-protected (mode " + mode + ")";
        }
    }
    return "";
}

// --resume keeps frames only of the same export: the record beside them must be this job's
// (scene and path, size, fps). No record and no frames: nothing to keep, nothing refused.
std::string resumeProblem(const ExportJob& job, int total) {
    const std::string recordFile = sequenceRecordName(job.out);
    std::string old;
    const std::string readErr = regularFileProblem(recordFile).empty() ? readFileBytes(recordFile, old, 4096) : "absent";
    const std::string redo = "; without --resume every frame is written again";
    if (!readErr.empty()) {
        for (int k = 0; k < total; ++k)
            if (::access(sequenceFileName(job.out, k).c_str(), F_OK) == 0)
                return "--resume: " + oneLine(job.out) + " has frames but no record of the export that wrote them (" +
                       oneLine(recordFile) + ")" + redo;
        return "";
    }
    const std::string now = sequenceRecord(job);
    if (old == now) return "";
    const auto field = [](const std::string& text, const std::string& key) {
        const std::size_t at = text.find("\"" + key + "\": ");
        if (at == std::string::npos) return std::string("?");
        const std::size_t from = at + key.size() + 4, to = text.find_first_of(",}\n", from);
        std::string v = text.substr(from, to == std::string::npos ? std::string::npos : to - from);
        v.erase(std::remove(v.begin(), v.end(), '"'), v.end());
        return oneLine(v);
    };
    std::string what;
    if (field(old, "width") != field(now, "width") || field(old, "height") != field(now, "height"))
        what = "at " + field(old, "width") + "x" + field(old, "height") + ", this export is " + field(now, "width") + "x" +
               field(now, "height");
    else if (field(old, "fps") != field(now, "fps"))
        what = "at " + field(old, "fps") + " fps, this export is " + field(now, "fps") + " fps";
    else
        what = "of another scene or camera path (" + field(old, "scene") + ", this export is " + field(now, "scene") + ")";
    return "--resume: " + oneLine(job.out) + " holds frames " + what + redo;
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

std::optional<int> frameOfName(const std::string& patternName, const std::string& name) {
    const Result<Conversion> c = findConversion(patternName);
    if (!c) return std::nullopt;
    // The text around the conversion as written (%% as %): the name must start and end with it.
    std::string head = sequenceFileName(patternName.substr(0, c->at) + "%d", 0);
    head.pop_back();  // the 0
    const std::string tail = sequenceFileName("%d" + patternName.substr(c->at + c->length), 0).substr(1);
    if (name.size() <= head.size() + tail.size() || name.compare(0, head.size(), head) != 0 ||
        name.compare(name.size() - tail.size(), tail.size(), tail) != 0)
        return std::nullopt;
    std::string number = name.substr(head.size(), name.size() - head.size() - tail.size());
    number.erase(0, std::min(number.find_first_not_of(' '), number.size()));
    if (number.empty() || number.size() > 10 || number.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const long long k = std::atoll(number.c_str());
    if (k > INT_MAX || sequenceFileName(patternName, int(k)) != name) return std::nullopt;
    return int(k);
}

bool isCompletePng(const std::string& file, int width, int height) {
    if (!regularFileProblem(file).empty()) return false;  // a FIFO would block the open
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

std::string sequenceRecordName(const std::string& pattern) {
    const fs::path p(pattern);
    return (fs::path(folderOf(pattern)) / ("." + p.filename().string() + ".export")).string();
}

std::string sequenceRecord(const ExportJob& job) {
    Scene scene = job.scene;
    scene.render.threads = 0;  // the same pixels on any number of threads
    Camera camera;             // the path gives the pose; only near and far are the scene's
    camera.near = job.scene.camera.near;
    camera.far = job.scene.camera.far;
    scene.camera = camera;
    std::string text;
    try {
        text = sceneToJson(scene) + cameraPathToJson(job.path);
    } catch (const std::exception&) {
        text = "unhashable";
    }
    return "{\"texview_export\": 1, \"scene\": \"" + hashText(text) + "\", \"width\": " +
           std::to_string(job.scene.render.width) + ", \"height\": " + std::to_string(job.scene.render.height) +
           ", \"fps\": " + shortest(job.fps) + "}\n";
}

std::string checkExport(const ExportJob& job) {
    if (!(job.fps >= kMinFps && job.fps <= kMaxFps))
        return "frames a second (--fps) must be in [0.001, 1000], got " + shortest(job.fps);
    Result<ExportKind> kind = exportKindOf(job.out);
    if (!kind) return kind.error();
    if (*kind == ExportKind::Sequence && (job.crf || job.qualityGiven))
        return oneLine(job.out) + ": --crf and --quality set a video's quality; a PNG sequence is lossless";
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
        Result<std::string> target = videoTarget(job.out);
        if (!target) return target.error();
        return checkFolder(folderOf(*target));
    }
    const int total = pathFrameCount(job.path, job.fps);
    if (std::string err = frameFilesProblem(job, total); !err.empty()) return err;
    if (job.resume)
        if (std::string err = resumeProblem(job, total); !err.empty()) return err;
    if (std::string err = checkFolder(folderOf(job.out)); !err.empty()) return err;
    const std::string record = sequenceRecordName(job.out);
    if (std::string problem = regularFileProblem(record); !problem.empty() && problem != "no such file")
        return "cannot write " + oneLine(record) + " (the export's record): " + problem;
    return "";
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
    std::string temp, target;
    if (video) {
        Result<std::string> where = videoTarget(job.out);
        if (!where) {
            r.error = where.error();
            return r;
        }
        target = *where;
        Result<std::string> t = makeVideoTemp(target, job.out);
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
        r.error = pipe.open(temp, job.out, vs, &cancel);
        if (!r.error.empty()) {
            unlink(temp.c_str());
            return r;
        }
    }
    std::vector<char> skip(std::size_t(r.total), 0);
    if (!video && job.resume)  // checkExport found the record to be this export's
        for (int k = 0; k < r.total; ++k) {
            const std::string file = sequenceFileName(job.out, k);
            if (!isCompletePng(file, width, height)) continue;
            const Result<Image> decoded = loadImage(file);  // a whole file can still hold bad data
            if (!decoded || decoded->width != width || decoded->height != height) continue;
            skip[std::size_t(k)] = 1;
            ++r.skipped;
        }
    if (!video) {  // the record first: a stopped export's frames are then this export's
        const std::string record = sequenceRecord(job);
        r.error = writeFileAtomic(sequenceRecordName(job.out), record.data(), record.size());
        if (!r.error.empty()) return r;
    }

    // The frames are claimed in order. A video takes them in order too: a frame rendered early
    // waits for its turn. A sequence's files are written by whichever thread rendered them.
    const int threads = resolvedThreads(job.scene);
    const int workers = job.split == ExportSplit::Frames ? std::max(1, std::min(threads, r.total - r.skipped)) : 1;
    std::atomic<int> next{0};
    std::mutex m;
    std::condition_variable turn;
    int nextToWrite = 0, done = r.skipped, rendered = 0;
    bool halted = false;  // the video's pipe took no more after a stop: the frames waiting are dropped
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
                turn.wait(lock, [&] { return nextToWrite == k || !error.empty() || halted; });
                if (!error.empty() || halted) return;
                if (why.empty()) why = pipe.write(fb.bytes());
                if (!why.empty()) return fail(why);
                if (pipe.stopped()) {
                    halted = true;
                    turn.notify_all();
                    return;
                }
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
        if (r.error.empty() && done > 0) r.error = publish(temp, target, job.out, r.stopped ? &r.backup : nullptr);
        if (!r.error.empty() || done == 0) unlink(temp.c_str());
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
}

}  // namespace texview::app
