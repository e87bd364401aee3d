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
                  libassimp-dev
                  # zlib: the deflate of the 16-bit height PNGs (third_party/packages.cmake finds it; until now
                  # it came only as a dependency of other -dev packages)
                  zlib1g-dev)

install_missing() {
  local missing=() installed p
  # One dpkg-query for the whole list (a query and a grep a package took 1.7 s on the busy machine,
  # 0.35 s this way); a package dpkg has never heard of is simply not in its answer.
  installed=" $(dpkg-query -W -f='${Package}:${Status}\n' "${TEXVIEW_PACKAGES[@]}" 2>/dev/null |
                sed -n 's/:install ok installed$//p' | tr '\n' ' ' || true) "
  for p in "${TEXVIEW_PACKAGES[@]}"; do
    [[ $installed == *" $p "* ]] || missing+=("$p")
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
