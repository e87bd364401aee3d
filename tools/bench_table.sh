#!/usr/bin/env bash
# Prints the markdown tables of docs/performance.md: texview bench over the example scenes and
# every shading / texcoord / filter mode, at 1280x720. Usage: tools/bench_table.sh [texview] [frames]
set -euo pipefail
bin=${1:-build/app/texview}
frames=${2:-20}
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
