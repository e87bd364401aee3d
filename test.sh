#!/usr/bin/env bash
# Install what is missing, build, and run every test: unit, golden, command-line and window tests
# on the Release build; a Debug build that is compiled, not run; then all of them again on one AddressSanitizer + UBSan build of the
# engine, the tests and the app; the multi-threaded renderer tests under ThreadSanitizer; and,
# when clang is present, each libFuzzer target for 30 s (docs/fuzzing.md).
# TEXVIEW_SKIP_SANITIZE=1 skips the sanitizer passes, TEXVIEW_SKIP_FUZZ=1 the fuzz smoke runs
# (for quick local iterations). The time of each stage is printed at the end.
set -euo pipefail
cd "$(dirname "$0")"
source tools/setup.sh
install_missing

timings=()
stage_start=$SECONDS
stage_done() { timings+=("$(printf '%5ds  %s' $((SECONDS - stage_start)) "$1")"); stage_start=$SECONDS; }
with_display() {  # window tests need a display: run under a virtual X server when there is none
  if [ -z "${DISPLAY:-}" ]; then xvfb-run -a -s "-screen 0 1920x1080x24" "$@"; else "$@"; fi
}

build build
stage_done "build (Release)"
echo "== tests (Release)"
(cd build && with_display ctest --output-on-failure -j2)
stage_done "tests (Release)"

# Every build type compiles (issue 28 §10): Debug has none of Release's -march flags, so code that
# needs an instruction set's header without including it fails there alone. The engine (every
# kernel) and the app are compiled and linked, not run; the tests are left out to keep ./test.sh
# under 20 minutes on two cores (the whole tree's Debug build is 231 s of CPU). Without -g
# (CMAKE_CXX_FLAGS_DEBUG empty: -O0 and no debug information): what a debugger reads cannot make
# a file fail to compile or link, and writing it was about a seventh of each file's compile time.
cmake -S . -B build-debug -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG= >/dev/null
cmake --build build-debug -j"$(nproc)" --target texview
stage_done "build (Debug: compile only)"

if [ "${TEXVIEW_SKIP_SANITIZE:-0}" != 1 ]; then
  build build-asan -DTEXVIEW_SANITIZE=ON
  stage_done "build (ASan + UBSan: engine, tests, app)"
  echo "== unit, command-line and window tests (AddressSanitizer + UBSan)"
  # The app runs through tools/sanitized_app.sh, which keeps the GL driver loaded so its 112 bytes
  # stay reachable; tools/lsan.supp names only driver modules, so a leak of ours still fails.
  (cd build-asan && with_display env ASAN_OPTIONS=detect_leaks=1 \
     LSAN_OPTIONS="suppressions=$PWD/../tools/lsan.supp:print_suppressions=0" \
     UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 ctest --output-on-failure -j2)
  stage_done "tests (ASan + UBSan)"

  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=Release -DTEXVIEW_TSAN=ON -DTEXVIEW_BUILD_APP=OFF >/dev/null
  cmake --build build-tsan -j"$(nproc)" --target texview_thread_tests
  stage_done "build (ThreadSanitizer: engine, threads and golden tests)"
  echo "== multi-threaded renderer tests (ThreadSanitizer)"
  (cd build-tsan && TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1" ./tests/texview_thread_tests "[threads],[golden]")
  stage_done "tests (ThreadSanitizer)"
fi

if [ "${TEXVIEW_SKIP_FUZZ:-0}" != 1 ]; then
  if command -v clang++-14 >/dev/null || command -v clang++ >/dev/null; then
    echo "== fuzz smoke runs (libFuzzer, ASan + UBSan, 30 s per target, one a core at a time)"
    tests/fuzz/run.sh 30
    stage_done "fuzz (build + 5 x 30 s, two at once on two cores)"
  else
    echo "== fuzz smoke runs skipped: no clang++ (tools/setup.sh installs it)"
  fi
fi

echo "== stage times"
printf '%s\n' "${timings[@]}"
