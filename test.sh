#!/usr/bin/env bash
# Install what is missing, build, and run every test: unit, golden, command-line and window tests
# on the Release build, then the unit tests again under AddressSanitizer and UBSan.
# TEXVIEW_SKIP_SANITIZE=1 skips the sanitizer pass (for quick local iterations).
set -euo pipefail
cd "$(dirname "$0")"
source tools/setup.sh
install_missing

build build
echo "== tests (Release)"
if [ -z "${DISPLAY:-}" ]; then
  # Window tests need a display: run the suite under a virtual X server.
  (cd build && xvfb-run -a -s "-screen 0 1920x1080x24" ctest --output-on-failure -j2)
else
  (cd build && ctest --output-on-failure -j2)
fi

if [ "${TEXVIEW_SKIP_SANITIZE:-0}" != 1 ]; then
  build build-asan -DTEXVIEW_SANITIZE=ON -DTEXVIEW_BUILD_APP=OFF
  echo "== unit tests (AddressSanitizer + UBSan)"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     ctest --output-on-failure -j2)
fi
