#!/usr/bin/env bash
# Surface detail from the command line (SPEC §8, issue 26): bad maps are refused with one line
# naming the file and the field, exit 2, and no output written; the example scene renders.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/detail
mkdir -p "$out"

scene() {  # scene FILE OBJECT-FIELDS: a plane facing the camera
  cat >"$out/$1" <<JSON
{"camera": {"position": [0, -4, 0]}, "render": {"width": 32, "height": 24},
 "objects": [{"shape": "plane", "rotation_deg": [90, 0, 0], $2}]}
JSON
}

scene missing.json '"normal_map": {"image": "nowhere_normal.png"}'
rm -f "$out/missing.png"
expect_error "a missing normal map" '^texview: .*missing\.json: objects\[0\]\.normal_map\.image: nowhere_normal\.png: no such file' \
  render "$out/missing.json" -o "$out/missing.png"
check "a refused render writes nothing" test ! -e "$out/missing.png"

printf 'not a png' >"$out/broken_height.png"
scene broken.json '"height_map": {"image": "broken_height.png", "mode": "bump"}'
expect_error "an undecodable height map" 'objects\[0\]\.height_map\.image: .*broken_height\.png: corrupt or truncated image' \
  render "$out/broken.json" -o "$out/broken.png"

scene grey.json '"normal_map": {"image": "bricks_height.png"}'
expect_error "a 1-channel normal map" 'objects\[0\]\.normal_map\.image: .*bricks_height\.png: has 1 channel; a normal map needs RGB' \
  render "$out/grey.json" -o "$out/grey.png"

scene negative.json '"height_map": {"image": "bricks_height.png", "scale": -0.1}'
expect_error "a negative scale" 'negative\.json: objects\[0\]\.height_map\.scale: must be >= 0, got -0\.1' \
  render "$out/negative.json" -o "$out/negative.png"

printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$out/bare.obj"
echo '{"objects": [{"shape": "mesh", "file": "bare.obj", "normal_map": {"image": "bricks_normal.png"}}]}' >"$out/bare.json"
expect_error "a map on a mesh without texture coordinates" 'bare\.json: objects\[0\]\.normal_map: bare\.obj has no texture coordinates' \
  render "$out/bare.json" -o "$out/bare.png"

"$bin" render "$src/assets/scenes/detail.json" -o "$out/detail.png" --width 160 --height 90 2>"$out/stderr.txt"
check "the example scene renders (exit $?: $(head -c 300 "$out/stderr.txt"))" test -s "$out/detail.png"
exit $fails
