#!/usr/bin/env bash
# The check on the GL peer (issue 20): `texview bench --gl` against tools/plain_gl, a plain OpenGL
# program drawing the same frame, in interleaved rounds (A B A B), 2 llvmpipe threads, 1280x720.
# The peer passes where it takes at most 1.1x the plain program's time (docs/llvmpipe.md).
#   tools/gl_peer_check.sh [BUILD_DIR] [FRAMES] [ROUNDS] [SCENE...]
# Defaults: build, 20 frames a run, 5 rounds, the three 500-object textured study scenes. Exits 1
# when a scene is over 1.1x. Run it on a quiet machine: the figures are wall-clock times.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build} frames=${2:-20} rounds=${3:-5}
shift 3 2>/dev/null || shift $#
scenes=("$@")
((${#scenes[@]})) || scenes=(assets/scenes/study/{sphere,cube,cylinder}500-textured.json)
bin=$build/app/texview plain=$build/tools/plain_gl/plain_gl
median_ms() { grep -o '"median_ms": [0-9.]*' | awk '{print $2}'; }
echo "Machine: $(nproc) cores of $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(date -u '+%Y-%m-%d %H:%M'),"\
     "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "Probe: $("$bin" probe)"
tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for s in "${scenes[@]}"; do
    echo "gl $s $(xvfb-run -a "$bin" bench "$s" --gl --threads 2 --frames "$frames" 2>/dev/null | median_ms)"
    echo "plain $s $(LP_NUM_THREADS=2 xvfb-run -a "$plain" "$s" --frames "$frames" | median_ms)"
  done
done >"$tmp"
echo
echo "| scene | bench --gl ms | plain_gl ms | ratio (goal <= 1.1) |"
echo "|---|--:|--:|--:|"
status=0
python3 - "$tmp" "${scenes[@]}" <<'PY' || status=$?
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    who, scene, ms = line.split()
    runs.setdefault((who, scene), []).append(float(ms))
bad = 0
for s in sys.argv[2:]:
    g, p = statistics.median(runs[("gl", s)]), statistics.median(runs[("plain", s)])
    bad += g / p > 1.1
    print(f"| {s.rsplit('/', 1)[-1][:-5]} | {g:.2f} | {p:.2f} | {g / p:.2f} |")
sys.exit(1 if bad else 0)
PY
echo
echo "Probe: $("$bin" probe)"
exit $status
