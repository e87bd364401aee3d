// Crash-safe writes and safe reads (texview/fileio.h, docs/reliability.md): what each kind of
// target gets, planted links, concurrent writers, and SIGKILL at random points during large saves.
#include <texview/camera_path.h>
#include <texview/fileio.h>
#include <texview/image.h>
#include <texview/scene.h>

#include "support.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <mutex>
#include <thread>

#include <csignal>
#include <functional>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace texview;
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void spit(const std::string& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
}

std::string scratch(const std::string& name) {
    const std::string dir = test::outPath("fileio_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::string write(const std::string& path, const std::string& bytes) {
    return writeFileAtomic(path, bytes.data(), bytes.size());
}

// Files in `dir` other than the ones named.
std::vector<std::string> strays(const std::string& dir, std::initializer_list<std::string> known) {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (std::find(known.begin(), known.end(), name) == known.end()) out.push_back(name);
    }
    return out;
}

// The fsync and fdatasync calls of this process, while a test listens: the file or folder each
// was for, and what the test's probe saw at that moment. A SIGKILL cannot tell a write that
// skips them (the page cache keeps the data), so the test program stands in for libc's two
// functions (fsync below) and forwards them to the kernel.
struct SyncCall {
    std::string path;  // what the descriptor names (/proc/self/fd)
    bool folder = false;
    std::string probe;
};
struct SyncLog {
    std::mutex m;
    bool listening = false;
    std::function<std::string()> probe;
    std::vector<SyncCall> calls;
};
SyncLog& syncLog() {
    static SyncLog log;
    return log;
}

void noteSync(int fd) {
    SyncLog& log = syncLog();
    std::lock_guard<std::mutex> lock(log.m);
    if (!log.listening) return;
    char link[64], target[4096];
    std::snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    const ssize_t n = ::readlink(link, target, sizeof target - 1);
    struct stat st {};
    SyncCall c;
    c.path = n > 0 ? std::string(target, std::size_t(n)) : "?";
    c.folder = ::fstat(fd, &st) == 0 && S_ISDIR(st.st_mode);
    if (log.probe) c.probe = log.probe();
    log.calls.push_back(c);
}

}  // namespace

extern "C" int fsync(int fd) {
    noteSync(fd);
    return int(::syscall(SYS_fsync, fd));
}
extern "C" int fdatasync(int fd) {
    noteSync(fd);
    return int(::syscall(SYS_fdatasync, fd));
}

TEST_CASE("writeFileAtomic syncs the temporary file before the rename and the folder after it", "[fileio]") {
    // docs/reliability.md: the data reaches the disk before the new name points at it, and the
    // new name reaches the disk before the save reports success.
    const std::string dir = fs::canonical(scratch("sync")).string();
    const std::string path = dir + "/scene.json";
    for (const bool replacing : {false, true}) {
        INFO((replacing ? "replacing a file" : "a new file"));
        if (replacing) spit(path, "old");
        SyncLog& log = syncLog();
        {
            std::lock_guard<std::mutex> lock(log.m);
            log.calls.clear();
            log.probe = [&] { return fs::exists(path) ? slurp(path) : std::string("(none)"); };
            log.listening = true;
        }
        const std::string err = write(path, "new contents");
        {
            std::lock_guard<std::mutex> lock(log.m);
            log.listening = false;
            log.probe = nullptr;
        }
        REQUIRE(err == "");
        REQUIRE(slurp(path) == "new contents");
        const std::vector<SyncCall> calls = log.calls;
        std::string seen;
        for (const SyncCall& c : calls) seen += (c.folder ? "\n  folder " : "\n  file ") + c.path + ": " + c.probe;
        INFO("sync calls:" << seen);
        // The file: the temporary one beside the target (".scene.json.XXXXXX"), while the
        // target still holds the old contents (or is not there).
        const auto file = std::find_if(calls.begin(), calls.end(), [&](const SyncCall& c) {
            return !c.folder && c.path.rfind(dir + "/.scene.json.", 0) == 0;
        });
        REQUIRE(file != calls.end());
        CHECK(file->probe == (replacing ? "old" : "(none)"));
        // The folder: after the rename, so the target holds the new contents by then.
        const auto folder = std::find_if(file, calls.end(), [&](const SyncCall& c) { return c.folder && c.path == dir; });
        REQUIRE(folder != calls.end());
        CHECK(folder->probe == "new contents");
        CHECK(strays(dir, {"scene.json"}).empty());
    }
}

TEST_CASE("writeFileAtomic replaces a regular file whole and keeps its mode", "[fileio]") {
    const std::string dir = scratch("regular");
    const std::string path = dir + "/out.bin";
    REQUIRE(write(path, "first") == "");
    REQUIRE(slurp(path) == "first");
    REQUIRE(::chmod(path.c_str(), 0640) == 0);
    REQUIRE(write(path, "second, longer") == "");
    REQUIRE(slurp(path) == "second, longer");
    struct stat st {};
    REQUIRE(::stat(path.c_str(), &st) == 0);
    REQUIRE((st.st_mode & 0777) == 0640);
    REQUIRE(strays(dir, {"out.bin"}).empty());
    REQUIRE(write(path, "") == "");  // an empty file is a valid file
    REQUIRE(slurp(path).empty());
}

TEST_CASE("writeFileAtomic gives a new file the mode 0666 less the umask, as open(2) would", "[fileio]") {
    // The temporary file starts at mkstemp's 0600; a new file must not keep it, or a saved scene
    // or frame would be unreadable to the rest of the team.
    const std::string dir = scratch("new_mode");
    const mode_t saved = ::umask(0);
    for (const mode_t mask : {mode_t(022), mode_t(002), mode_t(077)}) {
        ::umask(mask);
        const std::string path = dir + "/new" + std::to_string(unsigned(mask)) + ".png";
        const std::string err = write(path, "frame");
        struct stat st {};
        const bool there = ::stat(path.c_str(), &st) == 0;
        INFO("umask " << std::oct << unsigned(mask));
        CHECK(err == "");
        CHECK(there);
        CHECK((st.st_mode & 07777) == (0666 & ~mask));
    }
    ::umask(saved);
}

TEST_CASE("writeFileAtomic refuses a write-protected file, as cp does, even as root", "[fileio][hostile]") {
    // Issue 21, F5: the rename replaced a mode-0400 file silently (it needs only the folder).
    const std::string dir = scratch("protected");
    const std::string path = dir + "/ro.png";
    spit(path, "precious");
    const std::string link = dir + "/link.png";
    fs::create_symlink("ro.png", link);
    for (mode_t mode : {0400, 0444, 0500}) {
        REQUIRE(::chmod(path.c_str(), mode) == 0);
        char expected[64];
        std::snprintf(expected, sizeof expected, ": is write-protected (mode %04o)", unsigned(mode));
        CHECK(write(path, "new frame") == "cannot write " + path + expected);
        CHECK(write(link, "new frame") == "cannot write " + link + expected);
        CHECK(slurp(path) == "precious");
    }
    REQUIRE(::chmod(path.c_str(), 0600) == 0);
    CHECK(write(path, "new frame") == "");
    CHECK(slurp(path) == "new frame");
    CHECK(strays(dir, {"ro.png", "link.png"}).empty());
}

TEST_CASE("writeFileAtomic never follows a planted link and keeps the user's own", "[fileio][hostile]") {
    const std::string dir = scratch("links");
    const std::string victim = dir + "/victim.txt";
    spit(victim, "precious");
    const std::string path = dir + "/out.png";
    // The old code wrote through a fixed OUT.tmp: a link planted there overwrote its target.
    fs::create_symlink(victim, path + ".tmp");
    REQUIRE(write(path, "new frame") == "");
    REQUIRE(slurp(victim) == "precious");
    REQUIRE(slurp(path) == "new frame");
    REQUIRE(fs::is_symlink(path + ".tmp"));

    // A link the user made to a file of theirs stays a link; the file it names gets the bytes.
    const std::string real = dir + "/real.png";
    spit(real, "old");
    const std::string link = dir + "/link.png";
    fs::create_symlink("real.png", link);
    REQUIRE(write(link, "through the link") == "");
    REQUIRE(fs::is_symlink(link));
    REQUIRE(slurp(real) == "through the link");

    // Dangling links and loops are refused by what they are.
    fs::create_symlink(dir + "/nowhere", dir + "/dangling.png");
    REQUIRE(write(dir + "/dangling.png", "x") == "cannot write " + dir + "/dangling.png: is a dangling symbolic link");
    REQUIRE_FALSE(fs::exists(dir + "/nowhere"));
    fs::create_symlink("loop2", dir + "/loop1");
    fs::create_symlink("loop1", dir + "/loop2");
    REQUIRE(write(dir + "/loop1", "x") == "cannot write " + dir + "/loop1: is a symbolic link loop");
}

TEST_CASE("writeFileAtomic writes devices and FIFOs straight and refuses folders", "[fileio][hostile]") {
    // /dev/full used to be replaced by a regular file with exit 0.
    REQUIRE(write("/dev/full", "frame") == "cannot write /dev/full: No space left on device");
    struct stat st {};
    REQUIRE(::stat("/dev/full", &st) == 0);
    REQUIRE(S_ISCHR(st.st_mode));
    REQUIRE(write("/dev/null", "frame") == "");
    REQUIRE(::stat("/dev/null", &st) == 0);
    REQUIRE(S_ISCHR(st.st_mode));

    const std::string dir = scratch("special");
    const std::string fifo = dir + "/pipe";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    std::string received;
    std::thread reader([&] { received = slurp(fifo); });
    const std::string bytes(200000, 'p');  // more than a pipe buffer: partial writes are retried
    REQUIRE(write(fifo, bytes) == "");
    reader.join();
    REQUIRE(received == bytes);
    REQUIRE(::stat(fifo.c_str(), &st) == 0);
    REQUIRE(S_ISFIFO(st.st_mode));

    REQUIRE(write(dir, "x") == "cannot write " + dir + ": is a folder");
    REQUIRE(write(dir + "/no/such/out.png", "x") == "cannot write " + dir + "/no/such/out.png: No such file or directory");
    REQUIRE(write("", "x") == "cannot write an empty file name");
}

TEST_CASE("two writers to one path each land whole", "[fileio][hostile]") {
    // The old fixed OUT.tmp made one fail and could leave one image followed by the other's bytes.
    const std::string dir = scratch("race");
    const std::string path = dir + "/out.png";
    const std::string small(1000, 's'), large(3 << 20, 'L');
    std::vector<std::string> errors;
    std::mutex m;
    auto writer = [&](const std::string& bytes) {
        for (int i = 0; i < 20; ++i)
            if (std::string e = write(path, bytes); !e.empty()) {
                std::lock_guard<std::mutex> lock(m);
                errors.push_back(e);
            }
    };
    std::thread a(writer, std::cref(small)), b(writer, std::cref(large));
    a.join();
    b.join();
    REQUIRE(errors.empty());
    const std::string final = slurp(path);
    REQUIRE((final == small || final == large));
    REQUIRE(strays(dir, {"out.png"}).empty());
}

TEST_CASE("readFileBytes refuses what is not a regular file without blocking", "[fileio][hostile]") {
    const std::string dir = scratch("read");
    std::string out;
    const std::string fifo = dir + "/scene.json";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    REQUIRE(readFileBytes(fifo, out) == fifo + ": is a FIFO");  // used to hang forever
    REQUIRE(readFileBytes(dir, out) == dir + ": is a folder");
    REQUIRE(readFileBytes("/dev/zero", out) == "/dev/zero: is a character device");
    fs::create_symlink("l2", dir + "/l1");
    fs::create_symlink("l1", dir + "/l2");
    REQUIRE(readFileBytes(dir + "/l1", out) == dir + "/l1: is a symbolic link loop");
    REQUIRE(readFileBytes(dir + "/absent", out) == dir + "/absent: cannot open: No such file or directory");
    spit(dir + "/big", std::string(100, 'b'));
    REQUIRE(readFileBytes(dir + "/big", out, 99) == dir + "/big: too large (100 bytes, at most 99)");
    REQUIRE(readFileBytes(dir + "/big", out, 100) == "");
    REQUIRE(out == std::string(100, 'b'));
}

TEST_CASE("oneLine escapes what would split a message", "[fileio][hostile]") {
    REQUIRE(oneLine("a\nb") == "a\\nb");
    REQUIRE(oneLine("tab\there\r") == "tab\\there\\r");
    REQUIRE(oneLine(std::string("nul\0x", 5)) == "nul\\x00x");
    REQUIRE(oneLine("\x1b[31mred") == "\\x1b[31mred");
    REQUIRE(oneLine("plain/\xc3\xa9.png") == "plain/\xc3\xa9.png");  // UTF-8 passes through
}

// A child process saves large files in a loop (alternating two versions) and is killed with
// SIGKILL at a random moment, many times. After every kill the target must be exactly the old
// or the new version: never a prefix, never a mix, never missing. Covers saveScene (and its
// .bak), saveCameraPath and writePng, which are render -o, screenshots and recorded paths.
TEST_CASE("SIGKILL at random points during large saves leaves the old or the new file whole", "[fileio][kill]") {
    const std::string dir = scratch("kill");
    const std::string scenePath = dir + "/scene.json", camPath = dir + "/path.json", pngPath = dir + "/frame.png";
    const std::string rawPath = dir + "/raw.bin";
    // Raw writes of 16 MB make much of the child's time a write in progress.
    const std::string raws[2] = {std::string(16 << 20, 'a'), std::string((16 << 20) + 1, 'b')};
    REQUIRE(write(rawPath, raws[0]) == "");

    // Two versions of each, large enough that a save takes a while.
    Scene sceneA, sceneB;
    for (int i = 0; i < 1500; ++i) {
        Object o;
        o.shape = Shape::Sphere;
        o.position = {float(i), 0, 0};
        sceneA.objects.push_back(o);
        o.position.y = 1;
        sceneB.objects.push_back(o);
    }
    sceneB.objects.pop_back();
    CameraPath camA, camB;
    for (int i = 0; i < 5000; ++i) {
        CameraKeyframe k;
        k.timeS = i;
        k.position = {0, -30.f - float(i % 7), 12};
        camA.keyframes.push_back(k);
        k.position.z = 13;
        camB.keyframes.push_back(k);
    }
    Image imgA(512, 512), imgB(512, 384);
    std::mt19937 noise(7);
    for (auto& byte : imgA.rgba) byte = std::uint8_t(noise());  // incompressible: a ~1 MB PNG
    for (auto& byte : imgB.rgba) byte = std::uint8_t(noise());

    REQUIRE(saveScene(scenePath, sceneA) == "");
    REQUIRE(saveScene(scenePath, sceneB) == "");  // the .bak now exists too
    REQUIRE(saveCameraPath(camPath, camA) == "");
    REQUIRE(writePng(pngPath, imgA) == "");
    const std::string sceneTexts[2] = {sceneToJson(sceneA), sceneToJson(sceneB)};
    const std::string camTexts[2] = {cameraPathToJson(camA), cameraPathToJson(camB)};
    std::string pngs[2];
    REQUIRE(writePng(dir + "/a.ref", imgA) == "");
    REQUIRE(writePng(dir + "/b.ref", imgB) == "");
    pngs[0] = slurp(dir + "/a.ref");
    pngs[1] = slurp(dir + "/b.ref");
    fs::remove(dir + "/a.ref");
    fs::remove(dir + "/b.ref");

    // Kill until enough kills have landed inside a save (how often they do depends on the build
    // and the machine's load: 5 in 40 under ASan on a busy machine, a third in Release), within
    // a bound on the rounds. Every round checks the files, mid-save or not.
    std::mt19937 rng(20261216);
    constexpr int kMidSaveKills = 8, kMaxRounds = 400;
    int killedMidSave = 0, round = 0;
    for (; round < kMaxRounds && killedMidSave < kMidSaveKills; ++round) {
        const pid_t child = ::fork();
        REQUIRE(child >= 0);
        if (child == 0) {
            for (int i = 0;; ++i) {
                const int v = i % 2;
                write(rawPath, raws[v]);
                saveScene(scenePath, v ? sceneA : sceneB);
                write(rawPath, raws[1 - v]);
                saveCameraPath(camPath, v ? camB : camA);
                write(rawPath, raws[v]);
                writePng(pngPath, v ? imgB : imgA);
            }
        }
        std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 200000));
        ::kill(child, SIGKILL);
        int status = 0;
        ::waitpid(child, &status, 0);
        REQUIRE(WIFSIGNALED(status));

        const std::string scene = slurp(scenePath), bak = slurp(scenePath + ".bak");
        const std::string cam = slurp(camPath), png = slurp(pngPath);
        INFO("round " << round);
        REQUIRE((scene == sceneTexts[0] || scene == sceneTexts[1]));
        REQUIRE((bak == sceneTexts[0] || bak == sceneTexts[1]));
        REQUIRE((cam == camTexts[0] || cam == camTexts[1]));
        REQUIRE((png == pngs[0] || png == pngs[1]));
        const std::string raw = slurp(rawPath);
        REQUIRE((raw == raws[0] || raw == raws[1]));
        // A kill that landed inside a save leaves its temporary file, under a hidden name only.
        const std::vector<std::string> left = strays(dir, {"scene.json", "scene.json.bak", "path.json", "frame.png", "raw.bin"});
        for (const std::string& name : left) {
            REQUIRE(name.front() == '.');
            fs::remove(dir + "/" + name);
        }
        killedMidSave += left.empty() ? 0 : 1;
    }
    // The test proves something only if kills really land inside saves.
    WARN(killedMidSave << " of " << round << " kills landed inside a save");
    CHECK(killedMidSave >= kMidSaveKills);
}
