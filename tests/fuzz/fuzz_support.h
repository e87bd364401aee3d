#pragma once
// Shared by the fuzz targets: how a property failure is reported (an abort, which libFuzzer
// records as a crash with the input that caused it).
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace texview::fuzz {

[[noreturn]] inline void fail(const char* what, const std::string& detail) {
    std::fprintf(stderr, "texview fuzz: %s\n%s\n", what, detail.c_str());
    std::abort();
}

// Bad input gets a message that names the file (or, for an override, the --set argument).
// One line only: keys and values with a newline are escaped by the fix of issue 9 §1.4, which
// lands separately; until then TEXVIEW_FUZZ_ONE_LINE=0 turns that half of the check off.
inline void checkMessage(const std::string& error, const std::string& prefix) {
    static const bool oneLine = [] {
        const char* v = std::getenv("TEXVIEW_FUZZ_ONE_LINE");
        return !(v && std::string(v) == "0");
    }();
    if (error.compare(0, prefix.size(), prefix) != 0 && error.compare(0, 6, "--set ") != 0)
        fail("error message does not name the file", error);
    if (oneLine && error.find('\n') != std::string::npos) fail("error message spans several lines", error);
}

}  // namespace texview::fuzz
