#!/usr/bin/env bash
# Soak: drive the viewer under Xvfb on the 2000-object stress scene (assets/scenes/stress2000.json,
# from tools/stress_scene.py) with its camera path looping, while xdotool toggles textures (T),
# cycles the shading and filter combos, and adds and deletes objects. Every 5 s it records the
# viewer's resident memory and the frame times of the frames drawn since the last sample.
#   tools/soak.sh [SECONDS] [OUT]      defaults: 600 s, build/soak; BIN=path/to/texview
# Pass (exit 0): no crash, nothing on stderr, every action took effect (checked in the scene the
# viewer saves at the end), and after the warm-up (the first 20% of the run) the resident memory
# stays within 5% of its warm-up value. OUT gets samples.csv, stats.csv, the viewer's stdout and
# stderr, summary.txt and memory.png (gnuplot). Not part of ./test.sh: it takes 10 minutes.
set -u
cd "$(dirname "$0")/.."
seconds=${1:-600}
out=$(realpath -m "${2:-build/soak}")
bin=$(realpath "${BIN:-build/app/texview}")
src=$PWD
if [ -z "${TEXVIEW_SOAK_X:-}" ]; then
  TEXVIEW_SOAK_X=1 exec xvfb-run -a -s "-screen 0 1280x1024x24" bash "$0" "$@"
fi
for tool in xdotool gnuplot python3; do
  command -v "$tool" >/dev/null || { echo "soak: $tool is missing (tools/setup.sh installs it)"; exit 1; }
done
rm -rf "$out"
mkdir -p "$out"
cp assets/scenes/stress2000.json "$out/stress2000.json"  # the viewer saves its edits here at the end
cd "$out" || exit 1

W=1280 H=1000
"$bin" stress2000.json --width $W --height $H --play "$src/tools/soak_path.json" --stats stats.csv \
  >stdout.txt 2>stderr.txt &
viewer=$!
wid=$(timeout 60 xdotool search --sync --onlyvisible --name texview | head -1)
if [ -z "$wid" ]; then echo "soak: FAIL: no viewer window"; cat stderr.txt; kill "$viewer" 2>/dev/null; exit 1; fi
xdotool windowfocus --sync "$wid"

rows() { wc -l <stats.csv; }
frames() {  # frames N: wait (up to 60 s) until N more frames are drawn, so every input is seen
  local want=$(($(rows) + $1)) i
  for ((i = 0; i < 600; i++)); do [ "$(rows)" -ge "$want" ] && return 0; sleep 0.1; done
  echo "soak: no frames for 60 s" >>soak_errors.txt
}
click() { xdotool mousemove --window "$wid" "$1" "$2" click 1; frames 3; }  # an input shows one or two frames later
press() { xdotool key --window "$wid" "$@"; frames 3; }

# Where the widgets are at 1280x1000 with the UI scale of 1 (fixed layout, docs/viewer.md): the
# View panel on the right (Camera: the path's loop checkbox; Render: the shading and filter
# combos, whose list opens below them, one 17-px row per value) and the Editor's "Add in front of
# the camera" buttons on the left (a new object is selected, so Delete removes it again).
LOOP_X=1145 LOOP_Y=294 COMBO_X=1070 SHADING_Y=541 FILTER_Y=587 FIRST_ROW=25 ROW=17
ADD_X=(26 77 141 204) ADD_Y=218  # cube, sphere, cylinder, plane
shading=1 filter=1 textures=1 added=0 deleted=0 loops=0 toggles=0 shadings_set=0 filters_set=0

choose() {  # choose COMBO_Y INDEX: open the combo and pick the INDEX-th value
  click $COMBO_X "$1"
  click $COMBO_X $(($1 + FIRST_ROW + ROW * $2))
}

frames 3
click $LOOP_X $LOOP_Y  # loop the camera path that --play started

# The sampler runs on its own clock, so that slow frames delay the actions, not the samples.
sample() {
  local t0=$SECONDS last=1 now rss
  echo "t_s,rss_kb,frames,frame_ms_median,frame_ms_max" >samples.csv
  while kill -0 "$viewer" 2>/dev/null; do
    rss=$(awk '/^VmRSS/ {print $2}' "/proc/$viewer/status" 2>/dev/null)
    now=$(rows)
    # frame_ms of the rows written since the last sample: median and maximum
    read -r median max < <(sed -n "$((last + 1)),${now}p" stats.csv | awk -F, '{print $3}' | sort -g |
      awk '{v[NR]=$1} END {if (NR) print v[int((NR+1)/2)], v[NR]; else print "nan nan"}')
    [ -n "$rss" ] && echo "$((SECONDS - t0)),$rss,$((now - last)),$median,$max" >>samples.csv
    last=$now
    sleep 5
  done
}
sample &
sampler=$!

start=$SECONDS step=0 finished=0
while kill -0 "$viewer" 2>/dev/null && ((SECONDS - start < seconds)); do
  # Should the path end all the same, the viewer says so: play it again.
  now_finished=$(grep -c 'path playback finished' stdout.txt)
  if ((now_finished > finished)); then press p; loops=$((loops + 1)); finished=$now_finished; fi
  case $((step % 4)) in
    0) press t; textures=$((1 - textures)); toggles=$((toggles + 1)) ;;
    1) shading=$(((shading + 1) % 3)); choose $SHADING_Y $shading; shadings_set=$((shadings_set + 1)) ;;
    2) filter=$(((filter + 1) % 3)); choose $FILTER_Y $filter; filters_set=$((filters_set + 1)) ;;
    3) if ((step % 8 == 3)); then
         click "${ADD_X[$(((step / 8) % 4))]}" $ADD_Y; added=$((added + 1))  # the new object is selected
       else
         press Delete; deleted=$((deleted + 1))
       fi ;;
  esac
  step=$((step + 1))
  sleep 1
done

# The samples end with the soak: the save below builds the whole scene as JSON once, and the
# memory that takes is not what the soak measures.
kill "$sampler" 2>/dev/null
wait "$sampler" 2>/dev/null
alive=0; kill -0 "$viewer" 2>/dev/null && alive=1
if ((alive)); then
  frames 3
  press Escape  # stop playback, so that the save below is the last thing that happens
  press ctrl+s
  for ((i = 0; i < 300; i++)); do grep -q 'saved' stdout.txt && break; sleep 0.1; done
  kill -TERM "$viewer"
fi
wait "$viewer"
status=$?

python3 - "$seconds" "$shading" "$filter" "$textures" "$added" "$deleted" "$loops" "$toggles" "$shadings_set" "$filters_set" "$status" "$alive" <<'PY' | tee summary.txt
import csv, json, sys
seconds, shading, filt, textures, added, deleted, loops, toggles, nshading, nfilter, status, alive = map(int, sys.argv[1:])
rows = list(csv.DictReader(open("samples.csv")))
fails = []
if not alive: fails.append("the viewer died during the soak (exit %d)" % status)
if status != 0: fails.append("exit status %d" % status)
err = open("stderr.txt", errors="replace").read().strip()
if err: fails.append("stderr is not empty: " + err.splitlines()[0])
try:
    errors = open("soak_errors.txt").read().strip()
    if errors: fails.append(errors.splitlines()[0])
except FileNotFoundError:
    pass
warm = [r for r in rows if int(r["t_s"]) >= seconds * 0.2]
rss = [int(r["rss_kb"]) for r in warm]
if len(rss) < 2:
    fails.append("too few samples after the warm-up")
else:
    base = rss[0]
    lo, hi = min(rss), max(rss)
    drift = max(hi - base, base - lo) / base
    print("resident memory after warm-up: %.1f MiB at %s s, min %.1f, max %.1f, last %.1f MiB: within %.1f%%"
          % (base / 1024, warm[0]["t_s"], lo / 1024, hi / 1024, rss[-1] / 1024, 100 * drift))
    if drift > 0.05: fails.append("resident memory moved %.1f%% after the warm-up (limit 5%%)" % (100 * drift))
ms = sorted(float(r["frame_ms_median"]) for r in rows if r["frame_ms_median"] != "nan")
frames = sum(int(r["frames"]) for r in rows)
if ms: print("frames drawn: %d; median of the 5-s frame-time medians %.1f ms, slowest 5-s median %.1f ms"
             % (frames, ms[len(ms) // 2], ms[-1]))
print("actions: %d texture toggles, %d shading and %d filter changes, %d objects added, %d deleted, path replayed %d times"
      % (toggles, nshading, nfilter, added, deleted, loops))
try:
    saved = json.load(open("stress2000.json"))
    want = 2000 + added - deleted
    r = saved.get("render", {})
    got = (len(saved["objects"]), r.get("shading"), r.get("filter"), r.get("textures", True))
    expect = (want, ["flat", "gouraud", "phong"][shading], ["nearest", "bilinear", "trilinear"][filt], bool(textures))
    print("saved scene: %d objects, shading %s, filter %s, textures %s (expected %s)" % (got + (expect,)))
    if got != expect: fails.append("the saved scene does not show the soak's edits: %s, expected %s" % (got, expect))
except Exception as e:
    fails.append("the scene was not saved at the end: %s" % e)
print("soak: " + ("PASS" if not fails else "FAIL: " + "; ".join(fails)))
sys.exit(1 if fails else 0)
PY
result=$?
gnuplot <<GP
set terminal pngcairo size 900,420 noenhanced
set output "memory.png"
set datafile separator ","
set title "texview viewer: resident memory and frame time over the soak (stress2000.json)"
set xlabel "time (s)"
set ylabel "resident memory (MiB)"
set y2label "median frame time (ms)"
set y2tics
set key bottom right
set grid
set yrange [0:*]
set y2range [0:*]
plot "samples.csv" using 1:(\$2/1024) with linespoints title "RSS (MiB)", \
     "" using 1:4 axes x1y2 with lines title "frame time, 5-s median (ms)"
GP
exit $result
