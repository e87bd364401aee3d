#!/usr/bin/env bash
# Re-runs the whole study of docs/study.md on this machine and rewrites its figures:
#   docs/study/accuracy.csv + accuracy_*.png   speed against accuracy, Pareto fronts (texview study accuracy)
#   docs/study/coursework.csv + coursework_*.png   the coursework's experiment (texview study --out)
#   docs/study/gallery/                        where methods fail (texview study gallery)
# Run it on a quiet machine (nothing else running): the ms figures are only as good as the machine
# is idle. Usage: tools/study.sh [BUILD_DIR]   (default: build). Takes about half an hour on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build}/app/texview
[ -x "$bin" ] || { echo "tools/study.sh: $bin is missing: build first (./run.sh or cmake --build build)"; exit 1; }
command -v gnuplot >/dev/null || { echo "tools/study.sh: gnuplot is missing (tools/setup.sh installs gnuplot-nox)"; exit 1; }
out=docs/study
mkdir -p "$out/gallery"
"$bin" study accuracy --out "$out" --threads 2 --frames 5 | tee "$out/accuracy.txt"
# The GL peer needs a display; xvfb-run gives one where there is none.
if [ -n "${DISPLAY:-}" ]; then
  "$bin" study --out "$out" --threads 2 --frames 10 | tee "$out/coursework.txt"
else
  xvfb-run -a -s "-screen 0 1280x1024x24" "$bin" study --out "$out" --threads 2 --frames 10 | tee "$out/coursework.txt"
fi
"$bin" study gallery --out "$out/gallery" --width 480 --height 270 | tee "$out/gallery/gallery.txt"
{ echo "# machine"; uname -srm; grep -m1 'model name' /proc/cpuinfo || true; nproc; } >"$out/machine.txt"
echo "tools/study.sh: done; update the TBD-measure figures in docs/study.md from $out/*.txt"
