#!/usr/bin/env bash
# What a feature costs llvmpipe: `texview bench SCENE --gl` with and without sets of --set
# overrides (shadows, normal maps, ...), in interleaved rounds, LP_NUM_THREADS=2, 1280x720.
#   tools/gl_feature_cost.sh [BUILD_DIR] [FRAMES] [ROUNDS] SCENE 'LABEL=--set A --set B' ...
# The first case is the base ("none" with no overrides is added before the others). Per case it
# prints the median over the rounds of each run's median frame (wall clock) and the CPU time a
# frame of the whole process (user + system, all llvmpipe threads: a run of FRAMES frames minus a
# run of 1, over FRAMES - 1), which a busy machine disturbs less than the wall clock. Ratios are
# to the base. GL_COST_SETS (optional): --set overrides every case starts from, e.g.
# GL_COST_SETS='--set light.shadows=false' for default.json without its shadows.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build} frames=${2:-20} rounds=${3:-3} scene=${4:?scene}
shift 4
bin=$build/app/texview
cases=("none=" "$@")
echo "Machine: $(nproc) cores, $(date -u '+%Y-%m-%d %H:%M'), commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), sets ${GL_COST_SETS:-none}," \
     "load average $(cut -d' ' -f1-3 /proc/loadavg)"
tmp=$(mktemp); trap 'rm -f "$tmp"' EXIT
cpu() {  # cpu FRAMES SETS...: the run's median_ms and its CPU seconds
  local n=$1; shift
  local t0 t1 line me=$BASHPID  # this subshell, which waits for the run: its children's times
  t0=$(awk '{print $14 + $15 + $16 + $17}' /proc/$me/stat)
  # shellcheck disable=SC2086
  line=$(xvfb-run -a "$bin" bench "$scene" --gl --threads 2 --frames "$n" ${GL_COST_SETS:-} "$@" 2>/dev/null)
  t1=$(awk '{print $14 + $15 + $16 + $17}' /proc/$me/stat)
  echo "$(grep -o '"median_ms": [0-9.]*' <<<"$line" | awk '{print $2}') $(((t1 - t0)))"
}
tick=$(getconf CLK_TCK)
for r in $(seq "$rounds"); do
  for c in "${cases[@]}"; do
    label=${c%%=*} sets=${c#*=}
    # shellcheck disable=SC2086
    read -r ms ticks_n <<<"$(cpu "$frames" $sets)"
    # shellcheck disable=SC2086
    read -r _ ticks_1 <<<"$(cpu 1 $sets)"
    echo "$label $ms $(awk -v a="$ticks_n" -v b="$ticks_1" -v t="$tick" -v f="$frames" 'BEGIN { printf "%.3f", (a - b) * 1000 / t / (f - 1) }')"
  done
done >"$tmp"
echo
echo "| case | median ms (wall) | / none | CPU ms a frame | / none |"
echo "|---|--:|--:|--:|--:|"
python3 - "$tmp" "${cases[@]%%=*}" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    label, ms, cpu = line.split()
    runs.setdefault(label, []).append((float(ms), float(cpu)))
base = None
for label in sys.argv[2:]:
    ms = statistics.median(r[0] for r in runs[label])
    cpu = statistics.median(r[1] for r in runs[label])
    if base is None: base = (ms, cpu)
    print(f"| {label} | {ms:.2f} | {ms / base[0]:.2f} | {cpu:.2f} | {cpu / base[1]:.2f} |")
PY
