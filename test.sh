#!/usr/bin/env bash
# Install what is missing, build, and run every test (unit, golden, command-line and window).
set -euo pipefail
cd "$(dirname "$0")"
source tools/setup.sh
install_missing
build build
cd build
if [ -z "${DISPLAY:-}" ]; then
  # Window tests need a display: run the whole suite under a virtual X server.
  exec xvfb-run -a -s "-screen 0 1920x1080x24" ctest --output-on-failure -j2
fi
exec ctest --output-on-failure -j2
