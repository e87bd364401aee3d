#include <texview/fileio.h>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string_view>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace texview {

namespace {

std::string errnoText(int err) { return std::strerror(err); }

// Writes all of [data, data+size) to fd, retrying partial writes and EINTR. 0 or the errno.
int writeAll(int fd, const void* data, std::size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, p, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        if (n == 0) return EIO;
        p += n;
        size -= std::size_t(n);
    }
    return 0;
}

const char* kindOf(mode_t mode) {
    if (S_ISDIR(mode)) return "is a folder";
    if (S_ISFIFO(mode)) return "is a FIFO";
    if (S_ISSOCK(mode)) return "is a socket";
    if (S_ISCHR(mode)) return "is a character device";
    if (S_ISBLK(mode)) return "is a block device";
    return "is not a regular file";
}

// Straight to an already open stream-like fd (stdout, a device, a FIFO).
std::string writeStraight(const std::string& name, int fd, bool closeIt, const void* data, std::size_t size) {
    int err = writeAll(fd, data, size);
    if (closeIt && ::close(fd) != 0 && err == 0) err = errno;
    if (err != 0) return "cannot write " + oneLine(name) + ": " + errnoText(err);
    return "";
}

void syncFolder(const std::string& dir) {
    const int d = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (d < 0) return;
    ::fsync(d);  // best effort: some filesystems refuse fsync on a folder
    ::close(d);
}

}  // namespace

std::string oneLine(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (unsigned char c : text) {
        if (c == '\n') out += "\\n";
        else if (c == '\r') out += "\\r";
        else if (c == '\t') out += "\\t";
        else if (c < 0x20 || c == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", c);
            out += buf;
        } else {
            out += char(c);
        }
    }
    return out;
}

unsigned newFileMode() {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    return 0666 & ~unsigned(mask);
}

std::string writeFileAtomic(const std::string& path, const void* data, std::size_t size) {
    if (path.empty()) return "cannot write an empty file name";
    if (path == "-") return writeStraight("standard output", STDOUT_FILENO, false, data, size);

    std::string target = path;
    struct stat st {};
    bool exists = ::stat(path.c_str(), &st) == 0;
    if (!exists && errno != ENOENT) {
        if (errno == ELOOP) return "cannot write " + oneLine(path) + ": is a symbolic link loop";
        return "cannot write " + oneLine(path) + ": " + errnoText(errno);
    }
    if (!exists) {
        struct stat lst {};
        if (::lstat(path.c_str(), &lst) == 0)  // a link whose target does not exist
            return "cannot write " + oneLine(path) + ": is a dangling symbolic link";
    }
    if (exists && !S_ISREG(st.st_mode)) {
        if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
            const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
            if (fd < 0) return "cannot write " + oneLine(path) + ": " + errnoText(errno);
            return writeStraight(path, fd, true, data, size);
        }
        return "cannot write " + oneLine(path) + ": " + kindOf(st.st_mode);
    }
    if (exists) {  // keep a link: replace what it points at
        struct stat lst {};
        if (::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
            char resolved[PATH_MAX];
            if (!::realpath(path.c_str(), resolved)) return "cannot write " + oneLine(path) + ": " + errnoText(errno);
            target = resolved;
        }
    }

    // A write-protected file is refused, as cp refuses it: the rename would replace it anyway
    // (the folder is what a rename needs), and root passes access(), so the mode bits are read.
    if (exists && ((st.st_mode & 0222) == 0 || ::access(target.c_str(), W_OK) != 0)) {
        char mode[8];
        std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
        return "cannot write " + oneLine(path) + ": is write-protected (mode " + mode + ")";
    }

    const std::filesystem::path p(target);
    const std::string dir = p.parent_path().string();
    std::string tmpl = (dir.empty() ? std::string() : dir + "/") + "." + p.filename().string() + ".XXXXXX";
    const int fd = ::mkostemp(tmpl.data(), O_CLOEXEC);  // O_CREAT | O_EXCL: never follows a link
    if (fd < 0) return "cannot write " + oneLine(path) + ": " + errnoText(errno);
    const std::string tmp = tmpl;

    auto abandon = [&](const std::string& what, int err) {
        ::unlink(tmp.c_str());
        return "cannot write " + oneLine(path) + ": " + what + errnoText(err);
    };
    // mkstemp makes 0600; give the file the mode the old one had, or the usual 0666 & ~umask.
    mode_t mode = st.st_mode & 07777;
    if (!exists) mode = mode_t(newFileMode());
    if (::fchmod(fd, mode) != 0) {
        const int err = errno;
        ::close(fd);
        return abandon("", err);
    }
    if (int err = writeAll(fd, data, size); err != 0) {
        ::close(fd);
        return abandon("", err);
    }
    if (::fsync(fd) != 0) {
        const int err = errno;
        ::close(fd);
        return abandon("", err);
    }
    if (::close(fd) != 0) return abandon("", errno);
    if (::rename(tmp.c_str(), target.c_str()) != 0) return abandon("cannot rename into place: ", errno);
    syncFolder(dir);
    return "";
}

std::string regularFileProblem(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) {
        const int err = errno;
        if (err == ELOOP) return "is a symbolic link loop";
        if (err == ENOENT) {  // "no such file" unless a link points nowhere
            struct stat lst {};
            if (::lstat(path.c_str(), &lst) == 0) return "is a dangling symbolic link";
            return "no such file";
        }
        return errnoText(err);
    }
    if (!S_ISREG(st.st_mode)) return kindOf(st.st_mode);
    return "";
}

std::string readFileBytes(const std::string& path, std::string& out, std::size_t maxBytes) {
    out.clear();
    if (std::string problem = regularFileProblem(path); !problem.empty()) {
        if (problem == "no such file") return oneLine(path) + ": cannot open: " + errnoText(ENOENT);
        return oneLine(path) + ": " + problem;
    }
    // O_NONBLOCK: if the file was swapped for a FIFO since the check, open does not hang.
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) return oneLine(path) + ": cannot open: " + errnoText(errno);
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        ::close(fd);
        return oneLine(path) + ": not a regular file";
    }
    if (std::size_t(st.st_size) > maxBytes) {
        ::close(fd);
        return oneLine(path) + ": too large (" + std::to_string(st.st_size) + " bytes, at most " +
               std::to_string(maxBytes) + ")";
    }
    out.reserve(std::size_t(st.st_size));
    char buf[65536];
    for (;;) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n < 0) {
            if (errno == EINTR) continue;
            const int err = errno;
            ::close(fd);
            return oneLine(path) + ": cannot read: " + errnoText(err);
        }
        if (n == 0) break;
        out.append(buf, std::size_t(n));
        if (out.size() > maxBytes) {
            ::close(fd);
            return oneLine(path) + ": too large (more than " + std::to_string(maxBytes) + " bytes)";
        }
    }
    ::close(fd);
    return "";
}

}  // namespace texview
