#!/usr/bin/env bash
# texview render --path: a camera path to an image sequence or an H.264 video (docs/export.md).
# Frames against `render --time`, the frame count, resume, the video decoded back, a stop by
# signal, and the errors (exit 2, one line).
set -u
source "$(dirname "${BASH_SOURCE[0]}")/lib/harness.bash"
bin=$1 src=$2 out=$3/export
require_tools ffmpeg ffprobe compare python3
rm -rf "$out" && mkdir -p "$out"
scene=$src/assets/scenes/default.json
frames_in() { ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames -of csv=p=0 "$1"; }
# The times of frames 0 to N-1 as the shortest decimals that read back as the same doubles as
# k / fps: one python3 for all of them (a start of it is a third of a CPU second on the shared
# machine, more than a frame of this size costs texview).
times_of() { python3 -c "print(*(repr(k / $2) for k in range($1)))"; }
# at_least VALUE MIN: a PSNR (a number, or inf for identical images) is at least MIN
at_least() { awk -v v="$1" -v m="$2" 'BEGIN { exit !(v == "inf" || (v ~ /^[0-9]+(\.[0-9]*)?$/ && v + 0 >= m)) }'; }

# A 1 s path that turns and zooms, and one of 1.05 s (10.5 frames at 10 fps).
printf '{"keyframes": [{"time": 0, "position": [0,-30,12], "target": [0,0,0]},
  {"time": 1, "position": [14,-22,9], "target": [1,0,0], "fov_y_deg": 45}]}' >"$out/path.json"
printf '{"keyframes": [{"time": 0, "position": [0,-30,12], "target": [0,0,0]},
  {"time": 1.05, "position": [-12,-24,14], "target": [0,1,0]}]}' >"$out/odd.json"
size=(--width 160 --height 90)

# Frame k of a sequence is byte for byte `render --time k/F`; the count is ceil(duration x fps).
"$bin" render "$scene" --path "$out/path.json" --fps 12 -o "$out/seq/f%03d.png" "${size[@]}" >"$out/stdout.txt" 2>/dev/null
check "a sequence export exits 0" test $? -eq 0
check "1 s at 12 fps is 12 frames, f000 to f011" test "$(ls "$out/seq" | wc -l)" -eq 12 -a -e "$out/seq/f011.png"
check "it says what it wrote" grep -q "wrote $out/seq/f%03d.png (12 frames, 160x90 at 12 fps" "$out/stdout.txt"
same=0 k=0
for t in $(times_of 12 12); do
  "$bin" render "$scene" --path "$out/path.json" --time "$t" -o "$out/one.png" "${size[@]}" >/dev/null
  cmp -s "$out/one.png" "$(printf "$out/seq/f%03d.png" "$k")" && same=$((same + 1))
  k=$((k + 1))
done
check "every frame k is byte-identical to render --time k/12 (12 of 12, got $same)" test "$same" -eq 12
cmp -s "$out/seq/f000.png" "$out/seq/f011.png"
check "the frames differ along the path" test $? -ne 0
"$bin" render "$scene" --path "$out/odd.json" --fps 10 -o "$out/odd/%d.png" "${size[@]}" >/dev/null 2>&1
check "1.05 s at 10 fps rounds up to 11 frames (0 to 10)" test "$(ls "$out/odd" | wc -l)" -eq 11 -a -e "$out/odd/10.png"
printf '{"keyframes": [{"time": 0, "position": [0,-30,12], "target": [0,0,0]}]}' >"$out/still.json"
"$bin" render "$scene" --path "$out/still.json" --fps 25 -o "$out/still/%d.png" "${size[@]}" >/dev/null 2>&1
check "a path of one keyframe gives one frame" test "$(ls "$out/still" | wc -l)" -eq 1

# Threads over frames instead of tiles: the same files.
"$bin" render "$scene" --path "$out/path.json" --fps 12 -o "$out/byframes/f%03d.png" "${size[@]}" --split frames \
  --threads 3 >/dev/null 2>&1
check "--split frames writes the same frames as --split tiles" diff -r "$out/seq" "$out/byframes"

# --resume keeps complete frames and redoes missing, cut-off and other-size ones.
rm "$out/byframes/f004.png"
head -c 200 "$out/seq/f007.png" >"$out/byframes/f007.png"
"$bin" render "$scene" --path "$out/path.json" --time 0 -o "$out/byframes/f009.png" --width 80 --height 46 >/dev/null
touch -d '2000-01-01' "$out/byframes/f001.png"
"$bin" render "$scene" --path "$out/path.json" --fps 12 -o "$out/byframes/f%03d.png" "${size[@]}" --resume \
  >"$out/stdout.txt" 2>/dev/null
check "--resume exits 0 and keeps 9 of 12" grep -q "(12 frames, 9 kept" "$out/stdout.txt"
check "--resume redoes the missing, cut-off and other-size frames" diff -r "$out/seq" "$out/byframes"
check "--resume leaves a kept frame untouched" test "$(stat -c %Y "$out/byframes/f001.png")" -lt 1000000000
# W8 (issue 29): a frame must decode, and the frames must be this export's (the record beside
# them: the scene and path's hash, the size, the fps).
python3 - "$out/byframes/f005.png" <<'PY'
import sys
b = bytearray(open(sys.argv[1], 'rb').read())
at = b.index(b'IDAT') + 8
for i in range(at, at + 64): b[i] ^= 0x5a  # the pixels scrambled; signature, size and end chunk kept
open(sys.argv[1], 'wb').write(b)
PY
"$bin" render "$scene" --path "$out/path.json" --fps 12 -o "$out/byframes/f%03d.png" "${size[@]}" --resume \
  >"$out/stdout.txt" 2>/dev/null
check "W8 --resume redoes a whole PNG that does not decode (11 kept)" grep -q "(12 frames, 11 kept" "$out/stdout.txt"
check "W8 and the frames are the sequence's again" diff -r "$out/seq" "$out/byframes"
expect_error "W8 --resume at another fps is refused" '--resume: .*/byframes/f%03d.png holds frames at 12 fps, this export is 6 fps; without --resume' \
  render "$scene" --path "$out/path.json" --fps 6 -o "$out/byframes/f%03d.png" "${size[@]}" --resume
expect_error "W8 --resume over another scene's frames is refused" 'holds frames of another scene or camera path' \
  render "$scene" --path "$out/odd.json" --fps 12 -o "$out/byframes/f%03d.png" "${size[@]}" --resume
expect_error "W8 --resume at another size is refused" 'holds frames at 160x90, this export is 80x46' \
  render "$scene" --path "$out/path.json" --fps 12 -o "$out/byframes/f%03d.png" --width 80 --height 46 --resume
mkdir -p "$out/norecord" && cp "$out/seq/f000.png" "$out/norecord/f000.png"
expect_error "W8 --resume over frames with no record is refused" 'has frames but no record of the export that wrote them' \
  render "$scene" --path "$out/path.json" --fps 12 -o "$out/norecord/f%03d.png" "${size[@]}" --resume
check "W8 and nothing was rewritten" diff -r "$out/seq" "$out/byframes"

# The video decodes to the same number of frames, and at --quality high within 40 dB of the
# sequence (ImageMagick's PSNR over R, G and B, the worst of the 12 frames).
worst_psnr() {  # worst_psnr VIDEO PATTERN FRAMES: decoded back to PNG, the lowest PSNR of any frame
  rm -rf "$out/decoded" && mkdir "$out/decoded"
  ffmpeg -v error -i "$1" -start_number 0 -pix_fmt rgb24 "$out/decoded/%d.png"
  for ((k = 0; k < $3; k++)); do
    compare -metric PSNR "$(printf "$2" "$k")" "$out/decoded/$k.png" null: 2>&1; echo
  done | sort -g | head -1
}
for ext in mp4 mkv; do
  "$bin" render "$scene" --path "$out/path.json" --fps 12 -o "$out/video.$ext" --quality high "${size[@]}" >/dev/null 2>&1
  check "the .$ext export exits 0" test $? -eq 0
  check "the .$ext holds 12 frames" test "$(frames_in "$out/video.$ext")" = 12
  check "the .$ext is H.264 4:4:4 at 12 fps" test "$(ffprobe -v error -show_entries stream=codec_name,pix_fmt,r_frame_rate -of csv=p=0 "$out/video.$ext")" = "h264,yuv444p,12/1"
  worst=$(worst_psnr "$out/video.$ext" "$out/seq/f%03d.png" 12)
  check "the .$ext decodes to the frames within 40 dB (worst frame $worst dB)" at_least "$worst" 40
done
"$bin" render "$scene" --path "$out/path.json" --fps 12 -o "$out/standard.mp4" "${size[@]}" >/dev/null 2>&1
check "the standard quality is 4:2:0, which every player takes" test "$(ffprobe -v error -show_entries stream=pix_fmt,color_space -of csv=p=0 "$out/standard.mp4")" = "yuv420p,bt709"
worst=$(worst_psnr "$out/standard.mp4" "$out/seq/f%03d.png" 12)
check "the standard quality decodes within 33 dB (worst frame $worst dB)" at_least "$worst" 33
check "no partial file is left beside a finished video" test -z "$(ls "$out" | grep partial)"

# Colour, not only PSNR (issue 30): flat red, green and blue faces (ambient light only) decoded
# back from both qualities, each channel's mean over a patch of each face within 6 of the PNG's.
# Converting with the BT.601 matrix while tagging BT.709 passes every PSNR check above, but moves
# green by 39 levels here.
cat >"$out/colour.json" <<'EOF2'
{"camera": {"position": [0, -7, 0], "target": [0, 0, 0], "up": [0, 0, 1], "fov_y_deg": 40},
 "light": {"position": [0, -20, 0], "intensity": 0, "ambient": [1, 1, 1]},
 "render": {"width": 160, "height": 90, "background": [1, 1, 0]},
 "objects": [
  {"shape": "cube", "position": [-2.6, 0, 0], "scale": [2.4, 2.4, 2.4], "material": {"color": [1, 0, 0], "ka": 1, "kd": 0, "ks": 0}},
  {"shape": "cube", "position": [0, 0, 0], "scale": [2.4, 2.4, 2.4], "material": {"color": [0, 1, 0], "ka": 1, "kd": 0, "ks": 0}},
  {"shape": "cube", "position": [2.6, 0, 0], "scale": [2.4, 2.4, 2.4], "material": {"color": [0, 0, 1], "ka": 1, "kd": 0, "ks": 0}}]}
EOF2
printf '{"keyframes": [{"time": 0, "position": [0,-7,0], "target": [0,0,0]}, {"time": 0.25, "position": [0,-7,0], "target": [0,0,0]}]}' >"$out/still_colour.json"
patch_means() {  # the mean of R, G and B (0-255) over the red, green and blue patches
  local p
  for p in 30x40+25+25 20x40+90+25 20x40+132+25; do
    convert "$1" -crop "$p" +repage -format "%[fx:round(mean.r*255)] %[fx:round(mean.g*255)] %[fx:round(mean.b*255)] " info:
  done
}
"$bin" render "$out/colour.json" --path "$out/still_colour.json" --fps 4 -o "$out/colour/%d.png" >/dev/null 2>&1
png_means=$(patch_means "$out/colour/0.png")
check "the colour frame is saturated red, green and blue ($png_means)" test "$png_means" = "255 0 0 0 255 0 0 0 255 "
for q in standard high; do
  "$bin" render "$out/colour.json" --path "$out/still_colour.json" --fps 4 -o "$out/colour_$q.mp4" --quality $q >/dev/null 2>&1
  ffmpeg -v error -y -i "$out/colour_$q.mp4" -frames:v 1 -pix_fmt rgb24 "$out/colour_$q.png"
  video_means=$(patch_means "$out/colour_$q.png")
  check "$q: each channel's mean on each patch within 6 of the PNG's ($video_means)" python3 -c "
import sys; a = '$png_means'.split(); b = '$video_means'.split()
sys.exit(not (len(a) == 9 and len(b) == 9 and all(abs(int(x) - int(y)) <= 6 for x, y in zip(a, b))))"
done

# Stopped by a signal: what was done stays playable, and the exit status says which signal.
# The soak's path slowed to 120 s (3600 frames), so that a fast machine is still busy at the signal.
python3 - "$src/tools/soak_path.json" <<'PY' >"$out/long.json"
import json, sys
p = json.load(open(sys.argv[1]))
for k in p["keyframes"]:
    k["time"] *= 5
print(json.dumps(p))
PY
long=(--width 320 --height 180 --fps 30 --path "$out/long.json")
rm -f "$out/stderr.txt"
cp "$out/video.mkv" "$out/stopped.mkv"  # a complete video of the same name, kept as .bak
"$bin" render "$src/assets/scenes/study/sphere500-textured.json" "${long[@]}" -o "$out/stopped.mkv" 2>"$out/stderr.txt" &
pid=$!
wait_for 30 test -s "$out/stderr.txt"  # the first frame's progress line
sleep 1
kill -TERM "$pid"
wait "$pid"
check "SIGTERM stops the export with status 143" test $? -eq 143
held=$(sed -n 's/.*holds the first \([0-9]*\) of 3600 frames.*/\1/p' "$out/stderr.txt")
check "it says how many frames the video holds ($held)" test -n "$held"
check "the stopped video plays and holds those frames" test "$(frames_in "$out/stopped.mkv")" = "${held:-none}"
check "it says the previous video is kept as stopped.mkv.bak" grep -q "; the previous video is kept as $out/stopped.mkv.bak$" "$out/stderr.txt"
check "and stopped.mkv.bak is the previous video, byte for byte" cmp -s "$out/stopped.mkv.bak" "$out/video.mkv"
rm -f "$out/stderr.txt"
"$bin" render "$src/assets/scenes/study/sphere500-textured.json" "${long[@]}" -o "$out/stopped/%04d.png" 2>"$out/stderr.txt" &
pid=$!
wait_for 30 test -s "$out/stderr.txt"
kill -INT "$pid"
wait "$pid"
check "SIGINT stops a sequence with status 130" test $? -eq 130
check "and says --resume finishes it" grep -q "with --resume finishes" "$out/stderr.txt"
check "the frames it kept are there ($(ls "$out/stopped" | wc -l))" test "$(ls "$out/stopped" | wc -l)" -gt 0
check "no half-written frame is left (the export's record aside)" test -z "$(ls -a "$out/stopped" | grep -v '\.png$' | grep -v '^\.\.\?$' | grep -vx '\.%04d\.png\.export')"

# Errors: exit 2 and one line, before anything is written.
cp "$out/video.mp4" "$out/kept.mp4" && cp "$out/video.mp4" "$out/before.mp4"
expect_error "fps 0" 'frames a second \(--fps\) must be in \[0.001, 1000\], got 0$' render "$scene" --path "$out/path.json" --fps 0 -o "$out/kept.mp4"
expect_error "a pattern without %d" 'frames.png: no %d for the frame number' render "$scene" --path "$out/path.json" --fps 5 -o "$out/frames.png"
expect_error "a pattern with another conversion" 'takes one %d' render "$scene" --path "$out/path.json" --fps 5 -o "$out/f%s%d.png"
expect_error "a pattern that is not PNG" 'must end in .png' render "$scene" --path "$out/path.json" --fps 5 -o "$out/f%d.jpg"
expect_error "no such path file" 'nope.json: cannot open' render "$scene" --path "$out/nope.json" --fps 5 -o "$out/kept.mp4"
printf '{"keyframes": [{"time": 1, "position": [0,-30,12], "target": [0,0,0]}, {"time": 0.5, "position": [0,-30,12], "target": [0,0,0]}]}' >"$out/bad.json"
expect_error "a bad path file names the field" 'bad.json: keyframes\[1\]\.time' render "$scene" --path "$out/bad.json" --fps 5 -o "$out/kept.mp4"
TEXVIEW_FFMPEG=/nonexistent/ffmpeg expect_error "no ffmpeg" 'kept.mp4: a video needs the ffmpeg program .* not found' render "$scene" --path "$out/path.json" --fps 5 -o "$out/kept.mp4"
touch "$out/afile"
expect_error "an unwritable folder" 'afile/sub: cannot make the folder' render "$scene" --path "$out/path.json" --fps 5 -o "$out/afile/sub/%d.png"
expect_error "an odd size for H.264" 'needs an even width and height, got 161x90' render "$scene" --path "$out/path.json" --fps 5 -o "$out/kept.mp4" --width 161 --height 90
expect_error "--resume on a video" '--resume continues an image sequence' render "$scene" --path "$out/path.json" --fps 5 -o "$out/kept.mp4" --resume
expect_error "--crf out of range" '--crf: must be an integer in \[0,51\], got 52' render "$scene" --path "$out/path.json" --fps 5 -o "$out/kept.mp4" --crf 52
ln -sf "$out/path.json" "$out/path.mp4"
expect_error "a video over its own camera path is refused" 'it is the --path camera path' render "$scene" --path "$out/path.json" --fps 5 -o "$out/path.mp4"
printf '{"keyframes": [{"time": 0, "position": [0,-30,12], "target": [0,0,0]}, {"time": 1e9, "position": [0,-30,12], "target": [0,0,0]}]}' >"$out/endless.json"
expect_error "a path of 1e9 s is too many frames" '1e\+09 s at 30 fps is 3e\+10 frames, more than the 10000000' render "$scene" --path "$out/endless.json" --fps 30 -o "$out/kept.mp4"
expect_error "--path without --fps or --time" '--path needs --fps' render "$scene" --path "$out/path.json" -o "$out/kept.mp4"
expect_error "--fps without --path" 'need --path' render "$scene" --fps 5 -o "$out/kept.mp4"
printf '{"objects": [{"shape": "cube", "texture": {"image": "nope.png"}}]}' >"$out/missing_tex.json"
expect_error "a missing texture stops the export" 'objects\[0\]\.texture\.image' render "$out/missing_tex.json" --path "$out/path.json" --fps 5 -o "$out/kept.mp4" "${size[@]}"
check "a failed export leaves the previous video byte for byte" cmp -s "$out/kept.mp4" "$out/before.mp4"
check "and no partial file" test -z "$(ls "$out" | grep partial)"

# --- issue 29: export ----------------------------------------------------------------------------
expect_last() {  # expect_last NAME PATTERN ARGS...: exit 2, the last stderr line (after progress) matching
  local name=$1 pattern=$2; shift 2
  "$bin" "$@" >"$out/stdout.txt" 2>"$out/stderr.txt"
  local rc=$?
  if [ "$rc" -eq 2 ] && tail -n 1 "$out/stderr.txt" | grep -Eq -- "$pattern" && ! grep -v ' frames/s, ' "$out/stderr.txt" | head -n -1 | grep -q .; then
    echo "ok   $name"
  else
    echo "FAIL $name (exit $rc): $(cat "$out/stderr.txt")"; fails=$((fails + 1))
  fi
}
q=(render "$scene" --path "$out/path.json" --fps 4 "${size[@]}")
expect_error "W9 --crf with a PNG pattern" '/q/%d.png: --crf and --quality set a video.s quality; a PNG sequence is lossless' \
  "${q[@]}" -o "$out/q/%d.png" --crf 10
expect_error "W9 --quality with a PNG pattern" '--crf and --quality set a video' "${q[@]}" -o "$out/q/%d.png" --quality high
check "W9 and no frame written" test ! -e "$out/q/0.png"
expect_error "W4 --fps 1e-6: the lower bound" 'frames a second \(--fps\) must be in \[0.001, 1000\], got 1e-06$' \
  render "$scene" --path "$out/path.json" --fps 1e-6 -o "$out/kept.mp4" "${size[@]}"
expect_error "W4 --fps 1e-9" 'got 1e-09$' render "$scene" --path "$out/path.json" --fps 1e-9 -o "$out/kept.mp4" "${size[@]}"
"$bin" render "$scene" --path "$out/path.json" --fps 0.001 -o "$out/slow.mp4" "${size[@]}" >/dev/null 2>&1
check "W4 --fps 0.001, the bound itself, writes a video" test $? -eq 0 -a "$(frames_in "$out/slow.mp4")" = 1

# Programs that stand in for ffmpeg ($TEXVIEW_FFMPEG): one that never reads its input, one that
# reads it and never exits, one that exits 0 having written nothing, one that fails naming the
# file it was given.
mkdir -p "$out/fake"
printf '#!/bin/sh\necho $$ >"$0.pid"\nexec sleep 600\n' >"$out/fake/deaf"
printf '#!/bin/sh\necho $$ >"$0.pid"\ncat >/dev/null\nexec sleep 600\n' >"$out/fake/stuck"
printf '#!/bin/sh\ncat >/dev/null\nexit 0\n' >"$out/fake/empty"
printf '#!/bin/sh\ncat >/dev/null\nfor a; do last=$a; done\necho "$last: Permission denied" >&2\nexit 1\n' >"$out/fake/fails"
chmod +x "$out"/fake/*
mkdir -p "$out/h5"
for fake in deaf stuck; do
  cp "$out/before.mp4" "$out/h5/$fake.mp4"
  rm -f "$out/stderr.txt"
  TEXVIEW_FFMPEG=$out/fake/$fake "$bin" render "$scene" --path "$out/long.json" --fps 30 --width 160 --height 90 \
    -o "$out/h5/$fake.mp4" 2>"$out/stderr.txt" &
  pid=$!
  wait_for 30 test -s "$out/stderr.txt"
  sleep 0.5
  kill -INT "$pid"
  wait_for 20 bash -c "! kill -0 $pid 2>/dev/null"
  check "H5 an ffmpeg that $([ $fake = deaf ] && echo "stops reading" || echo "never exits"): the first SIGINT ends the export" bash -c "! kill -0 $pid 2>/dev/null"
  kill -KILL "$pid" 2>/dev/null
  wait "$pid"
  check "H5 ($fake) exit 2" test $? -eq 2
  kill -KILL "$(cat "$out/fake/$fake.pid")" 2>/dev/null  # where texview did not end it
  check "H5 ($fake) says ffmpeg was ended" grep -q "h5/$fake.mp4: ffmpeg made no progress for 3 s after the stop and was ended" "$out/stderr.txt"
  check "H5 ($fake) the previous video kept, no partial file" bash -c "cmp -s '$out/h5/$fake.mp4' '$out/before.mp4' && test \$(ls -A '$out/h5' | grep -c partial) -eq 0"
done
cp "$out/before.mp4" "$out/d4.mp4"
TEXVIEW_FFMPEG=$out/fake/empty expect_last "D4 an ffmpeg that exits 0 without writing" 'd4.mp4: ffmpeg exited without writing the video \(0 bytes\); nothing was replaced$' \
  "${q[@]}" -o "$out/d4.mp4"
check "D4 the old video kept byte for byte, no partial file" bash -c "cmp -s '$out/d4.mp4' '$out/before.mp4' && ! ls '$out' | grep -q partial"
TEXVIEW_FFMPEG=$out/fake/fails expect_last "U3 an ffmpeg failure names the -o name" "^texview: $out/u3.mp4: ffmpeg failed: $out/u3.mp4: Permission denied \(exit 1\)$" \
  "${q[@]}" -o "$out/u3.mp4"

# W10: a SIGKILL leaves nothing in $TMPDIR (ffmpeg's log is unlinked once both ends hold it).
mkdir -p "$out/tmpdir" "$out/w10"
rm -f "$out/stderr.txt"
TMPDIR=$out/tmpdir "$bin" render "$scene" --path "$out/long.json" --fps 30 --width 160 --height 90 -o "$out/w10/killed.mp4" \
  2>"$out/stderr.txt" &
pid=$!
wait_for 30 test -s "$out/stderr.txt"
kill -KILL "$pid"
wait "$pid" 2>/dev/null
check "W10 SIGKILL mid-export leaves no file in \$TMPDIR ($(ls -A "$out/tmpdir" | head -c 80))" test -z "$(ls -A "$out/tmpdir")"

echo "$fails failed"
[ "$fails" -eq 0 ]
