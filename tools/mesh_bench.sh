#!/usr/bin/env bash
# The million-triangle mesh benchmark of issue 18 section 7 and issue 25 target 3
# (docs/performance.md): generates the displaced sphere (gen-models --displaced-sphere 1000000:
# 1 002 252 triangles, 73.5 MB, never committed) and prints, at 1280x720 on 2 threads:
#   - the frame at "full" with the sphere filling the view's height (issue 25: <= 25 ms), its
#     loading with the simplified levels (bench's load_ms) and the peak memory of that bench run
#     (/usr/bin/time -v, issue 25: <= 300 MB);
#   - `render` at "auto" from the same place, start to PNG (issue 25: <= 2.5 s), and its peak memory;
#   - the frame at "auto" from farther and farther away: the level drawn and its time;
#   - the same "full" frame through OpenGL on llvmpipe (bench --gl, LP_NUM_THREADS=2) and the
#     engine's time over llvmpipe's (issue 25: <= 0.33), A B A B interleaved.
# Usage: tools/mesh_bench.sh [BUILD_DIR (build)] [WORK_DIR (/tmp/texview_mesh_bench)] [FRAMES (30)]
# Run it on a quiet machine: the figures are only as steady as the cores are free.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/texview_mesh_bench}
frames=${3:-30}
bin=$build/app/texview
[ -x "$bin" ] || { echo "mesh_bench: $bin not found (build first, or give the build folder)" >&2; exit 2; }
mkdir -p "$work"
obj=$work/displaced_sphere.obj
if [ ! -s "$obj" ]; then
  "$bin" gen-models "$work" --displaced-sphere 1000000 >/dev/null
fi

# scene SEGMENTS DISTANCE: the sphere seen from DISTANCE (object units; radius 1) on the -y axis,
# a little from above. At 2.1 it fills the frame's height (fov 60: tan 30 x 2.1 = 1.2).
scene() {
  local file=$work/sphere_$1_$2.json
  cat >"$file" <<JSON
{
  "camera": {"position": [0, -$2, $(awk "BEGIN{print $2 * 0.2}")], "target": [0, 0, 0], "fov_y_deg": 60,
             "near": 0.05, "far": 1000},
  "light": {"position": [10, -20, 30]},
  "render": {"width": 1280, "height": 720},
  "objects": [{"shape": "mesh", "file": "$obj", "segments": "$1",
               "material": {"color": [0.8, 0.75, 0.7]}}]
}
JSON
  echo "$file"
}
# bench --gl needs a display: a virtual one where there is none.
gl_run() { if [ -n "${DISPLAY:-}" ]; then "$@"; else xvfb-run -a "$@"; fi; }
field() { python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$1" "$2"; }

echo "# texview mesh benchmark: $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "# load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# mesh: $(grep -c '^f ' "$obj") triangles, $(du -m "$obj" | cut -f1) MB"
echo

full=$(scene full 2.1)
echo "## full, filling the view (1280x720, 2 threads, $frames frames)"
/usr/bin/time -v "$bin" bench "$full" --frames "$frames" --threads 2 >"$work/full.json" 2>"$work/full.time"
line=$(cat "$work/full.json")
rss=$(awk -F: '/Maximum resident set size/ {gsub(/ /, "", $2); print $2}' "$work/full.time")
echo "median_ms $(field "$line" median_ms), min_ms $(field "$line" min_ms), geometry_ms $(field "$line" geometry_ms), raster_ms $(field "$line" raster_ms), shade_ms $(field "$line" shade_ms)"
echo "triangles_in $(field "$line" triangles_in), triangles_drawn $(field "$line" triangles_drawn), pixels_shaded $(field "$line" pixels_shaded)"
echo "load_ms $(field "$line" load_ms) (reading the OBJ and making the levels)"
echo "peak memory $((rss / 1024)) MB (maximum resident set size of the bench process)"
echo

echo "## render at auto: load, levels, one frame, PNG (1280x720, 2 threads)"
for run in 1 2 3; do
  /usr/bin/time -f "%e s, %M KB" "$bin" render "$(scene auto 2.1)" -o "$work/auto.png" --set render.threads=2 \
    >/dev/null 2>"$work/auto.time"
  echo "run $run: $(tail -1 "$work/auto.time") (wall clock, peak resident set)"
done
echo

echo "## auto, from farther away (1280x720, 2 threads, $frames frames)"
echo "| distance | triangles drawn from (level) | triangles after culling | median ms | load ms |"
echo "|---:|---:|---:|---:|---:|"
for d in 2.1 4 8 16 32 64 128; do
  line=$("$bin" bench "$(scene auto "$d")" --frames "$frames" --threads 2)
  echo "| $d | $(field "$line" triangles_in) | $(field "$line" triangles_drawn) | $(field "$line" median_ms) | $(field "$line" load_ms) |"
done
echo

echo "## engine against llvmpipe on the full frame (2 threads each, A B A B)"
echo "| run | engine median ms | llvmpipe median ms | engine / llvmpipe |"
echo "|---:|---:|---:|---:|"
for run in 1 2; do
  cpu=$("$bin" bench "$full" --frames "$frames" --threads 2)
  gl=$(gl_run "$bin" bench "$full" --frames "$frames" --threads 2 --gl)
  a=$(field "$cpu" median_ms) b=$(field "$gl" median_ms)
  echo "| $run | $a | $b | $(awk "BEGIN{printf \"%.2f\", $a / $b}") |"
done
echo
echo "# load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
