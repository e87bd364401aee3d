#!/usr/bin/env bash
# Install what is missing, build (Release) and open the viewer on SCENE or the default scene.
set -euo pipefail
cd "$(dirname "$0")"
source tools/setup.sh
install_missing
build build
exec ./build/app/texview "${@:-assets/scenes/default.json}"
