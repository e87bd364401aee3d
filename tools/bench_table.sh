#!/usr/bin/env bash
# Prints the markdown tables of docs/performance.md and docs/llvmpipe.md, at 1280x720.
#   tools/bench_table.sh [texview] [frames]            bench over the example scenes and every
#                                                      shading / texcoord / filter mode
#   tools/bench_table.sh --targets [texview] [frames]  the performance targets (issue 7)
#   tools/bench_table.sh --llvmpipe [texview] [frames] [rounds]
#                                                      texview against llvmpipe, 2 threads,
#                                                      interleaved rounds (needs xvfb-run), with
#                                                      tools/plain_gl beside the peer (issue 20)
#   tools/bench_table.sh --msaa [texview] [frames] [rounds]
#                                                      msaa 1, 4 and 8 on default.json and the 500
#                                                      textured spheres, 2 threads, interleaved
#                                                      rounds, and each count's cost over msaa 1
#                                                      (issue 25 §2: 4 <= 1.25x, 8 <= 1.5x)
# Run it on a quiet machine: every figure is a wall-clock time.
set -euo pipefail
mode=methods
case "${1:-}" in --targets) mode=targets; shift ;; --llvmpipe) mode=llvmpipe; shift ;; --msaa) mode=msaa; shift ;; esac
bin=${1:-build/app/texview}
frames=${2:-20}
rounds=${3:-8}
machine() {
  echo "Machine: $(nproc) cores of $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//'), $(date -u +%Y-%m-%d)," \
       "commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), load average $(cut -d' ' -f1-3 /proc/loadavg)."
  probe
}
# The cores' speeds, the best speed-up threads could give and the round trip between cores
# (texview probe): a virtual machine's change over minutes, and thread figures depend on them.
probe() { echo "Probe $(date -u +%H:%M:%S): $("$bin" probe)"; }
# Medians over runs of each run's median_ms, from "KEY<TAB>json" lines on stdin.
medians() {
  python3 -c '
import json, statistics, sys
runs = {}
for line in sys.stdin:
    key, _, js = line.rstrip("\n").partition("\t")
    runs.setdefault(key, []).append(json.loads(js))
for key, rs in runs.items():
    print(key, statistics.median(r["median_ms"] for r in rs),
          statistics.median(r.get("shade_ms", 0) for r in rs), statistics.median(r.get("geometry_ms", 0) for r in rs),
          rs[-1].get("pixels_shaded", 0), rs[-1].get("triangles_in", 0))' |
    awk '{printf "%s %.3f %.3f %.3f %s %s\n", $1, $2, $3, $4, $5, $6}'
}

if [ "$mode" = targets ]; then
  machine
  # One-core figures (2a, 3 and the 1-thread column) on the core the probe found fastest: an
  # unpinned run lands on either, and this VM's two vCPUs can differ by 1.7x.
  fast=$("$bin" probe | python3 -c 'import json, sys; p = json.load(sys.stdin); print(p["cpus"][p["core_ms"].index(min(p["core_ms"]))])')
  echo "One-thread runs pinned to cpu $fast (taskset)."
  study=(assets/scenes/study/*.json)
  tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
  for r in $(seq "$rounds"); do
    for s in assets/scenes/default.json assets/scenes/grid50.json "${study[@]}"; do
      printf '%s@1\t%s\n' "$s" "$(taskset -c "$fast" "$bin" bench "$s" --frames "$frames" --threads 1)"
      printf '%s@2\t%s\n' "$s" "$("$bin" bench "$s" --frames "$frames" --threads 2)"
    done
  done >"$tmp"
  medians <"$tmp" >"$tmp.m"
  get() { awk -v k="$1" -v c="$2" '$1 == k {print $c}' "$tmp.m"; }
  d2=$(get assets/scenes/default.json@2 2)
  shade=$(get assets/scenes/default.json@1 3) px=$(get assets/scenes/default.json@1 5)
  geom=$(get assets/scenes/study/sphere500.json@1 4) tris=$(get assets/scenes/study/sphere500.json@1 6)
  rss=$(/usr/bin/time -v "$bin" bench assets/scenes/study/sphere500-textured.json --frames "$frames" 2>&1 >/dev/null |
        awk '/Maximum resident/ {printf "%.1f", $6 / 1024}')
  echo
  echo "| target | goal | measured |"
  echo "|---|---|---|"
  echo "| default.json, 2 threads, median | <= 16.7 ms | $d2 ms |"
  echo "| Phong + trilinear shading, 1 thread | <= 20 ns/pixel | $(awk -v s="$shade" -v p="$px" 'BEGIN {printf "%.1f", s * 1e6 / p}') ns/pixel |"
  echo "| geometry, sphere500, 1 thread | >= 50 M triangles/s | $(awk -v g="$geom" -v t="$tris" 'BEGIN {printf "%.1f", t / g / 1000}') M/s ($geom ms for $tris in) |"
  echo "| peak RSS, sphere500-textured | <= 150 MB | $rss MB |"
  echo
  echo "| scene | 1 thread ms (fastest core) | 2 threads ms | speedup (goal >= 1.8) |"
  echo "|---|--:|--:|--:|"
  for s in assets/scenes/default.json assets/scenes/grid50.json "${study[@]}"; do
    a=$(get "$s@1" 2) b=$(get "$s@2" 2)
    echo "| $(basename "$s" .json) | $a | $b | $(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.2f", a / b}') |"
  done
  rm -f "$tmp.m"
  echo
  probe
  exit 0
fi

if [ "$mode" = msaa ]; then
  machine
  scenes=(assets/scenes/default.json assets/scenes/study/sphere500-textured.json)
  tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
  for r in $(seq "$rounds"); do
    for s in "${scenes[@]}"; do
      for m in 1 4 8; do
        printf '%s@%s\t%s\n' "$s" "$m" "$("$bin" bench "$s" --frames "$frames" --threads 2 --set render.msaa=$m)"
      done
    done
  done >"$tmp"
  medians <"$tmp" >"$tmp.m"
  echo
  echo "| scene | msaa 1 ms | msaa 4 ms | msaa 8 ms | 4 / 1 (goal <= 1.25) | 8 / 1 (goal <= 1.5) |"
  echo "|---|--:|--:|--:|--:|--:|"
  for s in "${scenes[@]}"; do
    a=$(awk -v k="$s@1" '$1 == k {print $2}' "$tmp.m") b=$(awk -v k="$s@4" '$1 == k {print $2}' "$tmp.m")
    c=$(awk -v k="$s@8" '$1 == k {print $2}' "$tmp.m")
    echo "| $(basename "$s" .json) | $a | $b | $c | $(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.2f", b / a}') |" \
         "$(awk -v a="$a" -v c="$c" 'BEGIN {printf "%.2f", c / a}') |"
  done
  rm -f "$tmp.m"
  echo
  probe
  exit 0
fi

if [ "$mode" = llvmpipe ]; then
  machine
  scenes=(assets/scenes/study/*.json assets/scenes/default.json assets/scenes/shapes.json assets/scenes/projections.json)
  # tools/plain_gl beside the binary: the plain GL program the peer is checked against (issue 20).
  plain=$(dirname "$bin")/../tools/plain_gl/plain_gl
  tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
  for r in $(seq "$rounds"); do
    for s in "${scenes[@]}"; do
      printf 'cpu %s\t%s\n' "$s" "$("$bin" bench "$s" --frames "$frames" --threads 2)"
      printf 'gl %s\t%s\n' "$s" "$(xvfb-run -a "$bin" bench "$s" --gl --frames "$frames" --threads 2 2>/dev/null | tail -1)"
      [ -x "$plain" ] && printf 'plain %s\t%s\n' "$s" "$(LP_NUM_THREADS=2 xvfb-run -a "$plain" "$s" --frames "$frames" | tail -1)"
    done
  done | sed 's/^\(cpu\|gl\|plain\) /\1@/' >"$tmp"
  medians <"$tmp" >"$tmp.m"
  echo
  echo "| scene | texview 2 threads ms | llvmpipe LP=2 ms | texview / llvmpipe (goal <= 0.5) | plain_gl ms | bench --gl / plain_gl (goal <= 1.1) |"
  echo "|---|--:|--:|--:|--:|--:|"
  for s in "${scenes[@]}"; do
    a=$(awk -v k="cpu@$s" '$1 == k {print $2}' "$tmp.m") b=$(awk -v k="gl@$s" '$1 == k {print $2}' "$tmp.m")
    p=$(awk -v k="plain@$s" '$1 == k {print $2}' "$tmp.m")
    echo "| $(basename "$s" .json) | $a | $b | $(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.2f", a / b}') | ${p:--} |" \
         "$([ -n "$p" ] && awk -v b="$b" -v p="$p" 'BEGIN {printf "%.2f", b / p}' || echo -) |"
  done
  rm -f "$tmp.m"
  echo
  probe
  exit 0
fi
field() { grep -o "\"$2\": [0-9.]*" <<<"$1" | awk '{print $2}'; }
row() {  # row LABEL SCENE ARGS...
  local label=$1 scene=$2; shift 2
  local out; out=$("$bin" bench "$scene" --frames "$frames" "$@")
  printf '| %s | %s | %s | %s | %s | %s | %s | %s |\n' "$label" "$(field "$out" median_ms)" "$(field "$out" min_ms)" \
    "$(field "$out" geometry_ms)" "$(field "$out" raster_ms)" "$(field "$out" shade_ms)" \
    "$(field "$out" triangles_drawn)" "$(field "$out" pixels_shaded)"
}
header() {
  echo "| $1 | median ms | min ms | geometry ms | raster ms | shade ms | triangles drawn | pixels shaded |"
  echo "|---|---|---|---|---|---|---|---|"
}

for threads in 1 2; do
  echo; echo "### Example scenes, $threads thread(s)"; echo
  header scene
  for s in shapes default grid50 procedural projections bump grazing; do
    row "$s" "assets/scenes/$s.json" --threads "$threads"
  done
done

echo; echo "### Cost of each method (default.json, 1 thread)"; echo
header setting
for v in flat gouraud phong; do row "shading=$v" assets/scenes/default.json --threads 1 --set render.shading=$v; done
for v in affine subdivided perspective; do row "texcoords=$v" assets/scenes/default.json --threads 1 --set render.texcoords=$v; done
for v in nearest bilinear trilinear; do row "filter=$v" assets/scenes/default.json --threads 1 --set render.filter=$v; done
row "textures=false" assets/scenes/default.json --threads 1 --set render.textures=false

echo; echo "### Cost of each texcoord mode on the grazing floor (grazing.json, 1 thread)"; echo
header setting
for v in affine subdivided perspective; do row "texcoords=$v" assets/scenes/grazing.json --threads 1 --set render.texcoords=$v; done
for v in 32 8 2; do row "subdivided, span $v" assets/scenes/grazing.json --threads 1 --set render.texcoords=subdivided --set render.span=$v; done
for v in nearest bilinear trilinear; do row "filter=$v" assets/scenes/grazing.json --threads 1 --set render.filter=$v; done
