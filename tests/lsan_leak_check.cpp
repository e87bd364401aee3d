// Leaks 100 bytes from our own code, on purpose. CTest runs it in the sanitizer build with
// tools/lsan.supp and requires LeakSanitizer to report the leak: the GL driver's suppressions
// must not hide a leak of ours.
#include <cstdlib>

namespace {
void* volatile sink = nullptr;
}

int main() {
    sink = std::malloc(100);
    sink = nullptr;  // the only pointer is gone: a real leak
    return 0;
}
