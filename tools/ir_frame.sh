#!/usr/bin/env bash
# Instructions (callgrind Ir) per frame of `texview bench`, total and per stage: repeatable on a
# busy machine, where wall-clock times are not.
#   tools/ir_frame.sh [texview] SCENE [bench options: --set PATH=VALUE ...]
# Runs bench under callgrind twice (1 and 3 measured frames, each after 3 warm-up frames) and
# prints the difference over 2 frames, then the inclusive Ir of the stage functions in the
# 3-frame run divided by its 6 frames, and those per unit of work (shade per shaded pixel, raster
# per sample, geometry per triangle set up). Valgrind has no AVX-512, so Highway's dispatch picks the
# AVX2 kernels here (the native run picks AVX-512): the figures compare engines, not targets.
set -euo pipefail
bin=build/app/texview
if [ -x "${1:-}" ] && [ ! -d "$1" ]; then bin=$1; shift; fi
scene=$1; shift
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
# Valgrind 3.19 has no rdtscp, which libhwy's initializer runs (through its own PLT, so a
# preloaded definition replaces it): a two-function shim, built here.
cat >"$tmp/shim.cpp" <<'SHIM'
#include <cstdint>
namespace hwy { namespace platform {
std::uint64_t TimerResolution() { return 1; }
double InvariantTicksPerSecond() { return 1e9; }
} }
SHIM
g++ -O2 -shared -fPIC -o "$tmp/shim.so" "$tmp/shim.cpp"
run() {
  local f=$1; shift
  LD_PRELOAD="$tmp/shim.so" valgrind --tool=callgrind --callgrind-out-file="$tmp/cg.$f" "$bin" bench "$scene" --frames "$f" --threads 1 "$@" \
    >"$tmp/json.$f" 2>"$tmp/log.$f"
}
run 1 "${@}"; run 3 "${@}"
total() { grep -E '^(summary|totals):' "$tmp/cg.$1" | head -1 | awk '{print $2}'; }
t1=$(total 1) t3=$(total 3)
frame=$(( (t3 - t1) / 2 ))
echo "scene $scene $* : Ir/frame $frame"
# Stages: geometry = drawGeometry (vertices, clipping, setup, binning), raster = rasterTile
# (coverage, depth and the msaa resolve), shade = shadeOneTile + shadeEdges; the kernels below.
callgrind_annotate --inclusive=yes "$tmp/cg.3" 2>/dev/null | FRAME=$frame JSON="$tmp/json.3" python3 -c '
import os
import re, sys
want = ["Renderer::Impl::drawGeometry", "Renderer::Impl::rasterTile", "Renderer::Impl::shadeOneTile",
        "Renderer::Impl::shadeEdges", "rasterizeTile", "rasterizeTileT", "rasterizeTriangle1", "resolveTileSamples",
        "shadeTile", "setupTrianglesT"]
got = {}
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+) \(.*?\)\s+\S*?:texview::(?:N_\w+::)?([\w:]+?)(?:<[^(]*>)?\(", line)
    if m and m.group(2) in want:
        got[m.group(2)] = got.get(m.group(2), 0) + int(m.group(1).replace(",", "")) / 6
raster = got.get("Renderer::Impl::rasterTile", 0)
shade = got.get("Renderer::Impl::shadeOneTile", 0) + got.get("Renderer::Impl::shadeEdges", 0)
print("  stages: raster %.0f  shade %.0f  geometry and the rest %.0f" % (raster, shade, int(os.environ["FRAME"]) - raster - shade))
for k in want:
    if k in got: print("  %-34s %14.0f" % (k, got[k]))
# Per unit of work (the roofline of docs/performance.md, in instructions): the bench line gives
# the pixels of the frame (times msaa: samples) and its triangles.
import json
b = json.load(open(os.environ["JSON"]))
px, msaa = max(b["pixels_shaded"], 1), b.get("msaa", 1)
# Geometry from the differenced frame (the inclusive drawGeometry above also holds the warm-up
# frames with their one-off mesh builds): the frame less raster and shade.
geometry = int(os.environ["FRAME"]) - raster - shade
print("  per unit: shade %.1f Ir/pixel, raster %.1f Ir/sample, geometry and the rest %.1f Ir/triangle set up (%d drawn, %d in), %d pixels"
      % (shade / px, raster / (px * msaa), geometry / max(b["triangles_drawn"], 1), b["triangles_drawn"], b["triangles_in"], px))
'
