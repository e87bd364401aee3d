#pragma once
// Writing files so that nothing is ever lost or half-written (docs/reliability.md).
#include <cstddef>
#include <string>

namespace texview {

// Replaces `path` with `size` bytes, whole or not at all. Returns "" or the reason, naming the file.
// - A regular file (or a missing one) is replaced atomically: the bytes go to a fresh temporary
//   file in the same folder (mkstemp: O_CREAT|O_EXCL, so a planted file or link there is never
//   followed), which is fsynced, renamed over `path`, and the folder fsynced. A crash at any
//   point leaves either the old file or the new one under `path`, never a mix; at worst a stray
//   ".NAME.XXXXXX.tmp" beside it. Two writers to the same path each land whole; the last wins.
//   The file keeps its permissions (a new one gets 0666 minus the umask).
//   A write-protected file (no write bit, or access(W_OK) fails) is refused as cp refuses it,
//   though the rename would replace it: "is write-protected (mode 0400)".
// - A symbolic link to a regular file is kept: its target is replaced as above.
// - "-" writes to standard output; a character device or a FIFO (/dev/null, /dev/full, a pipe) is
//   written straight, every write and the close checked (so /dev/full fails with ENOSPC).
// - Anything else (a folder, a socket, a block device, a dangling or looping link) is refused.
std::string writeFileAtomic(const std::string& path, const void* data, std::size_t size);

// The mode a new file gets from open(): 0666 less the umask (mkstemp makes 0600, so a temporary
// file that becomes the user's output is given this).
unsigned newFileMode();

// Reads a whole regular file into `out`. Returns "" or the reason ("PATH: not a regular file",
// "PATH: cannot open: ..."). Never blocks on a FIFO or a device: those are refused before they
// are opened for reading. Refuses files above `maxBytes`.
std::string readFileBytes(const std::string& path, std::string& out, std::size_t maxBytes = std::size_t(1) << 30);

// The reason `path` cannot be opened as a regular input file, or "". Says "is a folder",
// "is a symbolic link loop", "no such file", "is a FIFO"... as it is, never a blanket "not found".
std::string regularFileProblem(const std::string& path);

// `text` with control characters and backslashes escaped (\n, \t, \xHH), so a file name, key or
// image name from hostile input can never split a one-line message.
std::string oneLine(const std::string& text);

}  // namespace texview
