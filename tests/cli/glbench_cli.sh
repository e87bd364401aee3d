#!/usr/bin/env bash
# texview bench --gl draws the same scene as the engine: the OpenGL frame (llvmpipe here) and
# `texview render` agree pixel for pixel within a stated tolerance, and a real difference
# (textures off, flat instead of Phong) exceeds it, so the comparison can fail.
#
# Tolerance: at most 0.5% of the pixels (288 of 320x180) may differ by more than 2% (-fuzz 2%,
# about 5/255). Why not zero: the two rasterizers snap vertices to different subpixel grids, so a
# pixel centre within a subpixel of a silhouette can fall on either side; GL's float maths (pow,
# normalize) may round a channel one level the other way (under the fuzz); and the study's checker
# is minified without mip maps (bilinear), so a texture coordinate that differs by a fraction of a
# texel can land in the other cell (llvmpipe also blends with 8-bit weights). Measured:
# untextured scenes 0-1 pixels over the fuzz; the textured study scenes 15 and 53 while the engine
# filtered its mip chain in float, 0 and 0 since it keeps RGBA8 texels as GL does.
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/glbench
if [ -z "${DISPLAY:-}" ]; then
  exec xvfb-run -a -s "-screen 0 640x480x24" bash "$0" "$@"
fi
require_tools compare
mkdir -p "$out"

width=320 height=180
fuzz=2%
limit=$((width * height / 200))  # 0.5% of the pixels

# differing NAME A.png B.png: pixels further apart than the fuzz; a diff image is left beside them.
# A missing or unreadable image counts as every pixel differing.
differing() {
  local n
  n=$(compare -metric AE -fuzz "$fuzz" "$2" "$3" "$out/diff_$1.png" 2>&1 >/dev/null)
  if [[ "$n" =~ ^[0-9.e+]+$ ]]; then awk -v n="$n" 'BEGIN { printf "%d\n", n }'; else echo 999999999; fi
}

# render_both NAME SCENE [--set ...]: gl_NAME.png by bench --gl, cpu_NAME.png by render.
render_both() {
  local name=$1 scene=$2; shift 2
  rm -f "$out/gl_$name.png" "$out/cpu_$name.png"
  "$bin" bench "$scene" --gl --frames 2 -o "$out/gl_$name.png" --width $width --height $height "$@" \
    >"$out/gl_$name.json" 2>"$out/gl_$name.err"
  check "$name: bench --gl exits 0" test $? -eq 0
  "$bin" render "$scene" -o "$out/cpu_$name.png" --width $width --height $height "$@" >/dev/null
  check "$name: render exits 0" test $? -eq 0
}

agree() {  # agree NAME: GL and engine images within the tolerance
  local n; n=$(differing "$1" "$out/gl_$1.png" "$out/cpu_$1.png")
  echo "     $1: $n of $((width * height)) pixels differ by more than $fuzz (limit $limit)"
  check "$1: GL and engine images agree" test "$n" -le "$limit"
}

shapes=$src/assets/scenes/shapes.json
# shapes.json casts shadows (issue 27); the comparisons of shading, multisampling and the frame's
# set-up draw it without them, as before: the shadows have their own cases below.
noshadow=(--set light.shadows=false)
study=$src/assets/scenes/study/sphere50-textured.json

render_both gouraud "$shapes" "${noshadow[@]}" --set render.shading=gouraud
agree gouraud
render_both phong "$shapes" "${noshadow[@]}" --set render.shading=phong
agree phong
render_both textured "$study"
agree textured
render_both cube_textured "$src/assets/scenes/study/cube50-textured.json"
agree cube_textured
# Multisampled (render.msaa 4): GL's multisampled framebuffer, resolved by glBlitFramebuffer,
# against the engine's resolve: both shade at the pixel centre, so they agree as at msaa 1
# (measured 0 pixels over the fuzz on both scenes).
render_both msaa4 "$shapes" "${noshadow[@]}" --set render.shading=phong --set render.msaa=4
agree msaa4
render_both msaa4_textured "$study" --set render.msaa=4
agree msaa4_textured
check "bench --gl reports the sample count" grep -q '"msaa": 4' "$out/gl_msaa4.json"
# llvmpipe offers at most 4 samples: 8 is refused by name rather than timed at another count.
"$bin" bench "$shapes" --gl --frames 1 --width 64 --height 36 "${noshadow[@]}" --set render.msaa=8 -o "$out/gl_msaa8.png" \
  >"$out/gl_msaa8.json" 2>"$out/gl_msaa8.err"
if [ $? -ne 0 ]; then
  check "bench --gl: a sample count the GL lacks is named" grep -q 'render.msaa: 8 samples' "$out/gl_msaa8.err"
  check "bench --gl: no timings at another sample count" test ! -s "$out/gl_msaa8.json"
else
  check "bench --gl at 8 samples reports them" grep -q '"msaa": 8' "$out/gl_msaa8.json"
fi

# The JSON line has the bench's shape plus the GL renderer.
line=$(cat "$out/gl_gouraud.json")
for key in median_ms min_ms max_ms frames threads width height renderer; do
  check "bench --gl reports $key" grep -q "\"$key\": " <<<"$line"
done
check "bench --gl reports the size" grep -q '"width": 320, "height": 180' <<<"$line"
check "bench --gl output is one line" test "$(wc -l <"$out/gl_gouraud.json")" -eq 1
check "bench --gl is quiet on supported scenes" test ! -s "$out/gl_gouraud.err"
LP_NUM_THREADS=1 "$bin" bench "$shapes" --gl --frames 1 --width 64 --height 36 "${noshadow[@]}" >"$out/lp.json"
check "bench --gl reports LP_NUM_THREADS" grep -q '"threads": 1,' "$out/lp.json"
"$bin" bench "$shapes" --gl --frames 1 --threads 2 --width 64 --height 36 "${noshadow[@]}" >"$out/lp2.json"
check "bench --gl --threads sets LP_NUM_THREADS" grep -q '"threads": 2,' "$out/lp2.json"

# Controls: differences the test must see. Textures off and flat shading both exceed the limit.
"$bin" render "$study" -o "$out/cpu_untextured.png" --width $width --height $height \
  --set render.textures=false >/dev/null
n=$(differing control_textures "$out/gl_textured.png" "$out/cpu_untextured.png")
echo "     control: textured GL vs untextured engine: $n pixels differ"
check "control: a missing texture is seen" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999
"$bin" render "$shapes" -o "$out/cpu_flat.png" --width $width --height $height "${noshadow[@]}" --set render.shading=flat >/dev/null
n=$(differing control_flat "$out/gl_phong.png" "$out/cpu_flat.png")
echo "     control: Phong GL vs flat engine: $n pixels differ"
check "control: other shading is seen" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999
"$bin" render "$shapes" -o "$out/cpu_single.png" --width $width --height $height "${noshadow[@]}" --set render.shading=phong --set render.msaa=1 >/dev/null
n=$(differing control_msaa "$out/gl_msaa4.png" "$out/cpu_single.png")
echo "     control: 4-sample GL vs 1-sample engine: $n pixels differ"
check "control: one sample a pixel against four is seen" test "$n" -gt "$((2 * limit))" -a "$n" -lt 999999999

# Anisotropic filtering (issue 17 section 2): GL samples with GL_TEXTURE_MAX_ANISOTROPY at the
# scene's max_anisotropy, so the grazing plane changes in GL as in the engine, and the engine's
# probes come nearer llvmpipe's anisotropic frame than its trilinear one (RMSE: the two
# anisotropic filters differ in detail, so pixel counts over the fuzz say little here).
grazing=$src/assets/scenes/grazing.json
render_both grazing_tri "$grazing" --set render.filter=trilinear
agree grazing_tri
render_both grazing_aniso "$grazing" --set render.filter=anisotropic
n=$(differing control_aniso "$out/gl_grazing_tri.png" "$out/gl_grazing_aniso.png")
echo "     GL trilinear vs GL anisotropic on the grazing plane: $n pixels differ"
check "bench --gl: anisotropic changes GL's grazing plane" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999
rmse() { compare -metric RMSE "$1" "$2" null: 2>&1 | sed -n 's/.*(\([0-9.e-]*\)).*/\1/p'; }
near=$(rmse "$out/cpu_grazing_aniso.png" "$out/gl_grazing_aniso.png")
far=$(rmse "$out/cpu_grazing_aniso.png" "$out/gl_grazing_tri.png")
echo "     engine anisotropic: RMSE $near against GL anisotropic, $far against GL trilinear"
check "bench --gl: the engine's anisotropic is nearer GL's anisotropic than its trilinear" \
  awk -v a="$near" -v b="$far" 'BEGIN { exit !(a != "" && b != "" && a + 0 < 0.85 * b) }'
"$bin" bench "$grazing" --gl --frames 1 --width 64 --height 36 --set render.filter=anisotropic \
  --set render.max_anisotropy=64 >/dev/null 2>"$out/aniso64.err"
check "bench --gl: a max_anisotropy above the driver's is said" grep -q "render.max_anisotropy 64 is above this driver's" "$out/aniso64.err"

# Shadows (issue 27, CONTRACT §2): GL renders the cube shadow map itself (six 90-degree faces of
# major-axis distances) and looks it up with the engine's biases and filter, so its shadowed frame
# agrees with the engine's within the same tolerance: hard, PCF under Gouraud (the light's terms
# interpolated apart from the ambient one), and PCSS with Poisson taps. Control: the engine's frame
# without shadows is far from GL's with them, so a missing or misplaced shadow is seen.
shadowed=(--set light.shadows=true --set render.shadow.resolution=512)
render_both shadow_hard "$shapes" --set render.shading=phong "${shadowed[@]}" --set render.shadow.kernel=1
agree shadow_hard
render_both shadow_pcf "$shapes" --set render.shading=gouraud "${shadowed[@]}" --set render.shadow.kernel=5
agree shadow_pcf
render_both shadow_soft "$shapes" --set render.shading=phong "${shadowed[@]}" --set light.radius=0.5 \
  --set 'render.shadow.filter="poisson"'
agree shadow_soft
# PCSS with PCF's disc of taps, a light large enough that the min/max pyramid's exits and shrunk
# search decide most pixels; control: the hard shadow is far from it.
render_both shadow_soft_pcf "$shapes" --set render.shading=phong "${shadowed[@]}" --set light.radius=1.5
agree shadow_soft_pcf
n=$(differing control_soft "$out/gl_shadow_soft_pcf.png" "$out/cpu_shadow_hard.png")
echo "     control: GL's soft shadow vs the engine's hard one: $n pixels differ"
check "control: the penumbra is seen" test "$n" -gt "$limit" -a "$n" -lt 999999999

# "resolution": "auto" (docs/scene-format.md): GL draws its map at the resolution the engine fits
# to the view (512 from this farther camera, not the 1024 a fixed map has), and the frames agree.
far_auto=(--set render.shading=phong --set light.shadows=true --set 'render.shadow.resolution="auto"'
          --set render.shadow.kernel=1 --set 'camera.position=[4,-22,9]')
render_both shadow_auto "$shapes" "${far_auto[@]}"
agree shadow_auto
"$bin" bench "$shapes" --frames 1 --width $width --height $height "${far_auto[@]}" >"$out/cpu_shadow_auto.json"
check "auto: bench --gl drew the map at the engine's resolution, 512" test "$(grep -ho '"shadow_resolution": 512' "$out/gl_shadow_auto.json" "$out/cpu_shadow_auto.json" | wc -l)" -eq 2
n=$(differing control_shadow "$out/gl_shadow_hard.png" "$out/cpu_phong.png")
echo "     control: shadowed GL vs the engine without shadows: $n pixels differ"
check "control: a missing shadow is seen" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999

# Normal maps (issue 26, CONTRACT §3): GL decodes the map as the engine does (2 rgb - 1 in the
# tangent frame the engine's meshes carry, y flipped for "down", xy times the strength) and
# lights it per pixel whatever the shading. The map: ridges across u and v (ImageMagick, made
# here); the scene: a uv-textured cube, a sphere (tangents from the analytic dP/du, poles
# included), and the floor with an untextured, planar-mapped albedo (the map still reads the
# shape's uv). Controls: the engine without the maps, and with their y flipped, are far from GL's.
convert -size 64x64 xc: -channel R -fx '0.5+0.35*sin(2*pi*i/16)' -channel G -fx '0.5+0.35*cos(2*pi*j/16)' \
  -channel B -fx '0.5+0.5*sqrt(1-0.49*(sin(2*pi*i/16)^2+cos(2*pi*j/16)^2))' +channel -depth 8 -type TrueColor \
  "$out/ridges_normal.png"
cat >"$out/normal_map.json" <<'JSON'
{
  "camera": {"position": [0.6, -6.5, 3.4], "target": [0, 0, -0.2], "fov_y_deg": 40},
  "light": {"position": [-4, -6, 8], "intensity": 1.1, "ambient": [0.12, 0.12, 0.14]},
  "render": {"shading": "gouraud", "filter": "bilinear", "background": [0.5, 0.6, 0.7]},
  "objects": [
    {"shape": "plane", "segments": 4, "position": [0, 0, -1], "scale": [5, 5, 1],
     "material": {"color": [0.8, 0.78, 0.74], "ks": 0.3, "shininess": 24},
     "texture": {"type": "image", "image": "checker.png", "projection": "planar", "scale": [2, 2]},
     "normal_map": {"image": "ridges_normal.png", "strength": 1.5}},
    {"shape": "cube", "segments": 2, "position": [-1.6, 0.3, 0], "rotation_deg": [0, 0, 30], "scale": [0.8, 0.8, 0.8],
     "material": {"color": [1, 1, 1], "ks": 0.4, "shininess": 32},
     "texture": {"type": "image", "image": "uvgrid.png"}, "normal_map": {"image": "ridges_normal.png"}},
    {"shape": "sphere", "segments": 48, "position": [1.4, 0.4, 0], "rotation_deg": [0, 0, -40],
     "material": {"color": [0.3, 0.6, 0.85], "ks": 0.6, "shininess": 64},
     "texture": {"type": "none", "scale": [4, 2]}, "normal_map": {"image": "ridges_normal.png", "y": "down"}}
  ]
}
JSON
normal_map=$out/normal_map.json
render_both normal_map "$normal_map"
agree normal_map
for control in "strength=0 --set objects[0].normal_map.strength=0 --set objects[1].normal_map.strength=0 --set objects[2].normal_map.strength=0" \
               "y --set objects[0].normal_map.y=\"down\" --set objects[1].normal_map.y=\"down\" --set objects[2].normal_map.y=\"up\""; do
  set -- $control
  name=$1; shift
  "$bin" render "$normal_map" -o "$out/cpu_nm_$name.png" --width $width --height $height "$@" >/dev/null
  n=$(differing "control_nm_$name" "$out/gl_normal_map.png" "$out/cpu_nm_$name.png")
  echo "     control: normal-mapped GL vs the engine with the maps' $name changed: $n pixels differ"
  check "control: a normal map's $name is seen" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999
done
# Parallax occlusion mapping: the library's baked tiles height map on the floor and
# the cube; control: the same maps in bump mode (no march) are far from GL's parallax frame.
pom=()
for o in 0 1; do pom+=(--set "objects[$o].height_map={\"image\":\"tiles_height.png\",\"scale\":0.08}"); done
render_both parallax "$normal_map" --set render.shading=phong "${pom[@]}"
agree parallax
"$bin" render "$normal_map" -o "$out/cpu_bump.png" --width $width --height $height --set render.shading=phong "${pom[@]}" \
  --set 'objects[0].height_map.mode="bump"' --set 'objects[1].height_map.mode="bump"' >/dev/null
n=$(differing control_pom "$out/gl_parallax.png" "$out/cpu_bump.png")
echo "     control: parallax GL vs bump engine: $n pixels differ"
check "control: the parallax march is seen" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999

# Displacement: GL draws the engine's own cut for the view (texview/displaced.h), so the two draw
# the same triangles; the library's tiles height map on a sphere and a cube (hard edges, welded)
# over a plain floor. Control: the engine without the displacement is far from GL's frame.
# Under the sanitizers (TEXVIEW_SANITIZED, set by tests/CMakeLists.txt) the map is that library
# map at 128 x 128: the cut's error set-up reads the map at about two points a texel, and at 512 x
# 512 this case's `render` and `bench --gl` (each builds it) took half the script's time under
# ASan (320 of 610 s wall on the busy machine). The same code draws the same comparison (Release:
# 1 pixel over the fuzz at 128, 0 at 512; the control 8337 and 8141 pixels, the limit 288); the
# Release stage keeps the library's own 512 map.
dmap=tiles_height.png
if [ -n "${TEXVIEW_SANITIZED:-}" ]; then
  dmap=tiles128_height.png
  convert "$src/assets/textures/tiles_height.png" -resize 128x128 -depth 16 "$out/$dmap"
fi
cat >"$out/displace.json" <<JSON
{
  "camera": {"position": [0.6, -6.5, 3.4], "target": [0, 0, -0.2], "fov_y_deg": 40},
  "light": {"position": [-4, -6, 8], "intensity": 1.1, "ambient": [0.12, 0.12, 0.14]},
  "render": {"shading": "phong", "filter": "bilinear", "background": [0.5, 0.6, 0.7]},
  "objects": [
    {"shape": "plane", "segments": 4, "position": [0, 0, -1], "scale": [5, 5, 1], "material": {"color": [0.8, 0.78, 0.74]}},
    {"shape": "cube", "segments": 2, "position": [-1.6, 0.3, 0], "rotation_deg": [0, 0, 30], "scale": [0.8, 0.8, 0.8],
     "material": {"color": [1, 1, 1], "ks": 0.4, "shininess": 32}, "texture": {"type": "image", "image": "uvgrid.png"},
     "height_map": {"image": "$dmap", "scale": 0.15, "mode": "displace"}},
    {"shape": "sphere", "segments": 48, "position": [1.4, 0.4, 0], "material": {"color": [0.3, 0.6, 0.85], "ks": 0.6, "shininess": 64},
     "texture": {"type": "none", "scale": [2, 1]}, "height_map": {"image": "$dmap", "scale": 0.15, "mode": "displace"}}
  ]
}
JSON
render_both displace "$out/displace.json"
agree displace
"$bin" render "$out/displace.json" -o "$out/cpu_undisplaced.png" --width $width --height $height \
  --set 'objects[1].height_map.scale=0' --set 'objects[2].height_map.scale=0' >/dev/null
n=$(differing control_displace "$out/gl_displace.png" "$out/cpu_undisplaced.png")
echo "     control: displaced GL vs the engine without displacement: $n pixels differ"
check "control: the displacement is seen" test "$n" -gt "$((4 * limit))" -a "$n" -lt 999999999

# tools/plain_gl, the check on the peer's speed (docs/llvmpipe.md), must draw the frame bench --gl
# draws, or its timings check nothing: the same tolerance, on the textured study scene and on Phong.
# PLAIN_GL is set by CTest; PLAIN_GL_WRAP keeps the GL driver loaded under the sanitizers.
if [ -n "${PLAIN_GL:-}" ]; then
  for case in "textured $study" "phong $shapes ${noshadow[*]} --set render.shading=phong" "grazing_aniso $grazing --set render.filter=anisotropic" \
              "msaa4 $shapes ${noshadow[*]} --set render.shading=phong --set render.msaa=4" \
              "shadow_pcf $shapes --set render.shading=gouraud ${shadowed[*]} --set render.shadow.kernel=5" \
              "shadow_soft_pcf $shapes --set render.shading=phong ${shadowed[*]} --set light.radius=1.5" \
              "normal_map $normal_map" "parallax $normal_map --set render.shading=phong ${pom[*]}"; do
    set -- $case
    name=$1 scene=$2; shift 2
    ${PLAIN_GL_WRAP:-} "$PLAIN_GL" "$scene" --frames 1 -o "$out/plain_$name.png" \
      --set render.width=$width --set render.height=$height "$@" >/dev/null
    check "plain_gl $name exits 0" test $? -eq 0
    n=$(differing "plain_$name" "$out/plain_$name.png" "$out/gl_$name.png")
    echo "     plain_gl $name against bench --gl: $n pixels differ by more than $fuzz"
    check "plain_gl $name draws the frame bench --gl draws" test "$n" -le "$limit"
  done
else
  echo "     (PLAIN_GL not set: the plain program's agreement is not checked)"
fi

# A texture that does not load is bad input: exit 2 naming it, and no timings of the placeholder.
printf '{"objects": [{"shape": "cube", "texture": {"type": "image", "image": "no_such.png"}}]}' >"$out/missing.json"
"$bin" bench "$out/missing.json" --gl --frames 1 --width 64 --height 36 >"$out/missing.out" 2>"$out/missing.err"
check "bench --gl: a missing texture exits 2" test $? -eq 2
check "bench --gl: the error names the texture" grep -q 'no_such.png' "$out/missing.err"
check "bench --gl: no timings for a placeholder frame" test ! -s "$out/missing.out"

# -o belongs to --gl; without it the option is an error (exit 2).
"$bin" bench "$shapes" -o "$out/x.png" --frames 1 "${noshadow[@]}" >/dev/null 2>&1
check "bench -o without --gl is refused" test $? -eq 2

# Issue 21, F3: an up of 1e-30 per axis drew an empty GL frame (lookAt's float length underflowed).
"$bin" bench "$shapes" --gl --frames 1 --width 64 --height 36 "${noshadow[@]}" --set 'camera.up=[1e-30,0,1e-30]' -o "$out/up_tiny.png" >/dev/null 2>&1
"$bin" bench "$shapes" --gl --frames 1 --width 64 --height 36 "${noshadow[@]}" --set 'camera.up=[1,0,1]' -o "$out/up_unit.png" >/dev/null 2>&1
check "bench --gl: camera.up [1e-30,0,1e-30] draws as [1,0,1] does" cmp -s "$out/up_tiny.png" "$out/up_unit.png"

if [ "$fails" -ne 0 ]; then echo "$fails check(s) failed; images and diffs in $out"; exit 1; fi
echo "all GL bench checks passed"
