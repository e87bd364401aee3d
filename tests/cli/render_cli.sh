#!/usr/bin/env bash
# texview render / bench / gen-textures / gen-models from the command line: outputs, exit codes and messages.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3
mkdir -p "$out"
png_size() { od -An -tu1 -j16 -N8 "$1" | awk '{print $3*256+$4 "x" $7*256+$8}'; }

# render writes a PNG of the requested size
rm -f "$out/shapes.png"
"$bin" render "$src/assets/scenes/shapes.json" -o "$out/shapes.png" --width 160 --height 90 >/dev/null
check "render exits 0 and writes a PNG" test -s "$out/shapes.png"
check "render honours --width/--height" test "$(png_size "$out/shapes.png")" = "160x90"
"$bin" render "$src/assets/scenes/shapes.json" -o "$out/set.png" --set render.width=50 --set render.height=20 \
  --set render.shading=flat >/dev/null
check "render --set overrides fields" test "$(png_size "$out/set.png")" = "50x20"

# bad input: exit 2 with one line naming the file and the field
printf '{"render": {"shading": "phongg"}}' >"$out/bad_enum.json"
expect_error "bad enum names the field" 'bad_enum.json: render.shading: must be one of' render "$out/bad_enum.json" -o "$out/x.png"
printf '{"objects": [{"shape": "cube", "material": {"kd": 1.7}}]}' >"$out/bad_range.json"
expect_error "out of range names the path" 'objects\[0\]\.material\.kd: must be in \[0,1\], got 1.7' render "$out/bad_range.json" -o "$out/x.png"
printf '{"camera": {"fov": 60}}' >"$out/bad_key.json"
expect_error "unknown key" 'camera\.fov: unknown key' render "$out/bad_key.json" -o "$out/x.png"
printf '{"camera": [' >"$out/bad_json.json"
expect_error "malformed JSON gives line and column" 'bad_json.json: line 1, column' render "$out/bad_json.json" -o "$out/x.png"
expect_error "missing scene file" 'no_such.json: cannot open' render "$out/no_such.json" -o "$out/x.png"
expect_error "bad --set" 'render\.width' render "$src/assets/scenes/shapes.json" -o "$out/x.png" --set render.width=0
expect_error "missing -o" 'output' render "$src/assets/scenes/shapes.json"
expect_error "unknown subcommand option" 'frobnicate' bench "$src/assets/scenes/shapes.json" --frobnicate
expect_error "unwritable output" 'x.png' render "$src/assets/scenes/shapes.json" -o /nonexistent-dir/x.png --width 8 --height 8

# a texture that does not load: exit 2 with the field named, and nothing written (SPEC §5 as amended
# for issue 21 F1); the file is removed first, so a frame left by an earlier run cannot pass this
printf '{"render": {"width": 16, "height": 16}, "objects": [{"shape": "cube", "texture": {"image": "nope.png"}}]}' >"$out/missing_tex.json"
rm -f "$out/missing_tex.png"
expect_error "missing texture: exit 2 naming the field" 'objects\[0\]\.texture\.image: texture nope.png' render "$out/missing_tex.json" -o "$out/missing_tex.png"
check "missing texture: no frame is written" test ! -e "$out/missing_tex.png"
expect_error "bench refuses to time a placeholder frame" 'objects\[0\]\.texture\.image' bench "$out/missing_tex.json" --frames 1
printf '{"render": {"width": 16, "height": 16}, "objects": [{"shape": "cube", "segments": 4096}]}' >"$out/huge.json"
rm -f "$out/huge.png"
expect_error "a cube of 4096 segments is refused by the documented per-shape range" 'objects\[0\]\.segments: must be in \[1,1024\] for a cube, got 4096' render "$out/huge.json" -o "$out/huge.png"
check "a refused scene writes no PNG" test ! -e "$out/huge.png"
expect_error "a huge render.threads is refused by SPEC's range, not an abort" 'render\.threads: must be an integer in \[0,64\], got 100000' \
  render "$src/assets/scenes/shapes.json" -o "$out/threads.png" --width 64 --height 36 --set render.threads=100000

# bench prints one JSON line with the SPEC §6 fields
line=$("$bin" bench "$src/assets/scenes/grid50.json" --frames 2 --threads 1 --width 320 --height 180)
check "bench exits 0" test $? -eq 0
for key in median_ms min_ms max_ms triangles_in triangles_drawn pixels_shaded threads width height load_ms; do
  check "bench reports $key" grep -q "\"$key\": " <<<"$line"
done
check "bench reports the thread count asked for" grep -q '"threads": 1,' <<<"$line"
check "bench reports the overridden size" grep -q '"width": 320, "height": 180' <<<"$line"
check "bench output is one line" test "$(wc -l <<<"$line")" -eq 1

# probe prints one JSON line: one speed per allowed core, the capacity between 1 and the core
# count, and one round trip per core after the first
line=$("$bin" probe)
check "probe exits 0" test $? -eq 0
check "probe output is one line" test "$(wc -l <<<"$line")" -eq 1
check "probe gives valid JSON with a speed per core and a round trip per other core" python3 -c '
import json, os, sys
p = json.loads(sys.argv[1])
n = len(os.sched_getaffinity(0))
assert len(p["cpus"]) == n and len(p["core_ms"]) == n and len(p["round_trip_ns"]) == n - 1, p
assert all(m > 0 for m in p["core_ms"]) and all(r > 0 for r in p["round_trip_ns"]), p
assert 1 <= p["capacity"] <= n + 0.01, p' "$line"
line=$(taskset -c 0 "$bin" probe)
check "probe on one core has no round trip and capacity 1" grep -q '"cpus": \[0\], .*"capacity": 1.00, "round_trip_ns": \[\]' <<<"$line"

# gen-textures reproduces the committed library
"$bin" gen-textures "$out/textures" >/dev/null
for f in "$src"/assets/textures/*.png; do
  check "gen-textures reproduces $(basename "$f")" cmp -s "$f" "$out/textures/$(basename "$f")"
done

# gen-models reproduces the committed model library, and writes the displaced sphere on request
rm -rf "$out/models"
"$bin" gen-models "$out/models" >/dev/null
for f in "$src"/assets/models/*; do
  check "gen-models reproduces $(basename "$f")" cmp -s "$f" "$out/models/$(basename "$f")"
done
check "gen-models alone writes no displaced sphere" test ! -e "$out/models/displaced_sphere.obj"
"$bin" gen-models "$out/models" --displaced-sphere 1200 >/dev/null
check "gen-models --displaced-sphere 1200 writes 1200 triangles" \
  test "$(grep -c '^f [0-9]*//[0-9]* [0-9]*//[0-9]* [0-9]*//[0-9]*$' "$out/models/displaced_sphere.obj")" -eq 1200
check "the displaced sphere has one normal a vertex" \
  test "$(grep -c '^v ' "$out/models/displaced_sphere.obj")" -eq "$(grep -c '^vn ' "$out/models/displaced_sphere.obj")"
expect_error "gen-models --displaced-sphere 5 is refused" '^texview: --displaced-sphere: must be an integer in \[12,20000000\], got 5' \
  gen-models "$out/models" --displaced-sphere 5
expect_error "gen-models '' is refused" 'gen-models: the folder name is empty' gen-models ''

echo "$fails failed"
[ "$fails" -eq 0 ]
