#!/usr/bin/env bash
# Shared by run.sh and test.sh: install the Debian packages that are missing, then build.
set -euo pipefail

TEXVIEW_PACKAGES=(cmake g++ pkg-config libglfw3-dev libimgui-dev libglm-dev libstb-dev catch2
                  nlohmann-json3-dev libcli11-dev libhwy-dev libgl1-mesa-dri xvfb xauth xdotool imagemagick python3
                  # gnuplot-nox: the study's PNG charts and the soak's memory chart; clang and its
                  # runtime libraries: the libFuzzer targets; llvm-14: llvm-symbolizer for readable
                  # sanitizer stacks (docs/fuzzing.md)
                  gnuplot-nox clang libclang-rt-14-dev llvm-14
                  # ffmpeg: `render --path` writes H.264 through the program (docs/export.md), and
                  # tests/cli/export_cli.sh decodes the videos with it and ffprobe
                  ffmpeg
                  # OBJ meshes (issue 18): reading OBJ + MTL, and the simplified levels
                  libtinyobjloader-dev libmeshoptimizer-dev
                  # the reference's rays against meshes (issue 18 section 4)
                  libembree-dev
                  # models in PLY, STL, OFF, glTF, Collada, 3DS and FBX (issue 28; docs/models.md)
                  libassimp-dev)

install_missing() {
  local missing=()
  for p in "${TEXVIEW_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "texview: installing missing packages: ${missing[*]}"
    local sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

build() {  # build DIR [extra cmake args...]
  local dir=$1; shift
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  cmake --build "$dir" -j"$(nproc)"
}
