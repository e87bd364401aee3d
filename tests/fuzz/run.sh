#!/usr/bin/env bash
# Build the libFuzzer targets with clang (ASan + UBSan) and run each, one process a target, as many
# at once as there are cores (FUZZ_PARALLEL sets how many).
#   tests/fuzz/run.sh [SECONDS] [TARGET...]      SECONDS per target (default 600); targets: scene,
#                                          camera_path, image, obj, assimp (default all five)
# test.sh runs `tests/fuzz/run.sh 30`. New corpus units collect in build-fuzz/corpus/TARGET (the seeds
# in tests/fuzz/corpus/TARGET are read, never written); a crash leaves its input in
# build-fuzz/findings/TARGET/ and makes this script fail. FUZZ_ARGS adds libFuzzer flags.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-600}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(scene camera_path image obj assimp)
clang=${CLANGXX:-$(command -v clang++-14 || command -v clang++)}

if [ ! -f build-fuzz/CMakeCache.txt ]; then
  launcher=(); command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$clang" -DTEXVIEW_FUZZ=ON \
        "${launcher[@]}" >/dev/null
fi
cmake --build build-fuzz -j"$(nproc)" >/dev/null
(cd build-fuzz && ctest --output-on-failure -L fuzz >/dev/null) || { echo "fuzz: a seed or regression input fails"; exit 1; }

# One target's run into its log; its exit status into build-fuzz/status-TARGET (read below).
fuzz_one() {
  local t=$1 limits dict status=0
  # -timeout: an input that takes longer is a hang and a finding; -rss_limit_mb and -malloc_limit_mb
  # bound its memory. assimp gets tighter bounds: its record of hangs and huge allocations on bad
  # files is long, and a seed-sized model needs neither seconds nor hundreds of MB.
  limits=(-timeout=25 -rss_limit_mb=2560)
  case $t in
    image) dict=() ;;
    obj) dict=(-dict=tests/fuzz/obj.dict) ;;
    assimp) dict=(-dict=tests/fuzz/assimp.dict); limits=(-timeout=10 -rss_limit_mb=1024 -malloc_limit_mb=512) ;;
    *) dict=(-dict=tests/fuzz/json.dict) ;;
  esac
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/findings/$t"
  # ${FUZZ_ARGS} is split on purpose.
  # shellcheck disable=SC2086
  # tools/lsan.supp: third-party modules' own leaks only (the GL driver, assimp's FBX parser).
  UBSAN_OPTIONS=print_stacktrace=1 ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0" \
    "build-fuzz/tests/fuzz/fuzz_$t" -max_total_time="$seconds" "${limits[@]}" -print_final_stats=1 \
      "${dict[@]}" -artifact_prefix="build-fuzz/findings/$t/" ${FUZZ_ARGS:-} \
      "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" >"build-fuzz/fuzz-$t.log" 2>&1 || status=$?
  echo "$status" >"build-fuzz/status-$t"
}

# Each libFuzzer process is single-threaded: the targets run FUZZ_PARALLEL at a time (default: one
# a core), so on two cores the five 30 s runs of test.sh take 90 s rather than 150, for the same
# CPU time and the same executions per target.
parallel=${FUZZ_PARALLEL:-$(nproc)}
for t in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || true; done
  echo "== fuzz $t for ${seconds}s (log: build-fuzz/fuzz-$t.log)"
  rm -f "build-fuzz/status-$t"
  fuzz_one "$t" &
done
wait
failed=0
for t in "${targets[@]}"; do
  log="build-fuzz/fuzz-$t.log"
  status=$(cat "build-fuzz/status-$t" 2>/dev/null || echo "no status")
  echo "== fuzz $t:"
  grep -E "^#[0-9]+ +DONE|stat::number_of_executed_units|stat::peak_rss_mb" "$log" | sed 's/^/   /' || true
  if [ "$status" != 0 ]; then
    grep -E "ERROR|runtime error|texview fuzz:|Test unit written" "$log" | head -5 || true
    echo "fuzz $t: FAILED (status $status), see $log"
    failed=1
  fi
done
exit "$failed"
