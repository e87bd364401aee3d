#!/usr/bin/env bash
# Mutation run (docs/testing.md): apply each mutant of tools/mutants/ alone to a scratch clone of
# the committed tree, build it incrementally (ccache), run the tests, and print which tests caught
# it; a mutant that no test fails survived. First the unit tests of the mutant's stage; if none of
# them fails, the whole Release ctest suite (less the window tests and the GL peer). Not part of
# ./test.sh: a run takes about an hour on two busy cores.
#
#   tools/mutate.sh [options] [NAME-PATTERN...]
#     --check            only check that every mutant applies to the committed tree (no build)
#     --tests-from REV   run the tests of REV (tests/ checked out from it) against today's engine
#     --before FILE      also say, for each mutant, whether the tests named in FILE (one ctest name
#                        a line: an older suite's entries) were among those that failed. Where the
#                        first pass decided, that is among the stage's tests only.
#     --exclude REGEX    ctest entries left out (default: the window tests and the GL peer, see below)
#     --jobs N           build and ctest parallelism (default 2)
#     --skip-baseline-tests  build the unmutated tree but do not run its tests first (saves the
#                        suite's minutes when the same tests just passed; a test failing anyway
#                        then counts as a catch)
#     --dir DIR          scratch folder (default build-mutate/; reused, so later runs build less)
#   NAME-PATTERN: run only the mutants whose file name contains one of them.
#
# A mutant is a file tools/mutants/NN-name.mutant of "key: value" lines:
#   file:    the source it changes, from the repository root
#   stage:   the pipeline stage (vertex, clip, setup, raster, msaa, shade, texture, procedural, ...)
#   bug:     the plausible bug it stands for, in words
#   find:    one line's text (leading and trailing blanks ignored) that occurs exactly once in file
#   replace: what that text becomes
#   tests:   (optional) the Catch2 test spec of the first pass; by default the stage's tags
# Find/replace pairs of a single line, not diffs, so a mutant survives edits elsewhere in the file.
# A mutant whose find text no longer occurs exactly once is reported STALE and not counted: fix
# its find line (or retire it) rather than trusting a result it cannot give.
#
# Results: a line a mutant as it goes, then a table (also written as DIR/results.md, with the
# build and test logs beside it under DIR/logs/).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD

check_only=0 skip_baseline=0 tests_from="" before="" jobs=2 dir="$root/build-mutate" patterns=()
# The window tests drive the viewer under xvfb for minutes and the GL peer times llvmpipe; both
# exercise the app's windowing far more than the engine stages these mutants change, which the
# unit, golden and command-line tests reach directly.
exclude='^cli\.(viewer_|glbench)'
while (($#)); do
  case $1 in
    --check) check_only=1 ;;
    --skip-baseline-tests) skip_baseline=1 ;;
    --tests-from) tests_from=$2; shift ;;
    --before) before=$(realpath "$2"); shift ;;
    --exclude) exclude=$2; shift ;;
    --jobs) jobs=$2; shift ;;
    --dir) dir=$(realpath -m "$2"); shift ;;
    -h|--help) sed -n "2,30p" "$0"; exit 0 ;;
    -*) echo "mutate.sh: unknown option $1" >&2; exit 2 ;;
    *) patterns+=("$1") ;;
  esac
  shift
done

# In file order, or in the order of the patterns given (so a run cut short has done the first).
mutants=()
if ((${#patterns[@]})); then
  for p in "${patterns[@]}"; do
    for m in tools/mutants/*"$p"*.mutant; do
      [ -f "$m" ] && [[ " ${mutants[*]} " != *" $m "* ]] && mutants+=("$m")
    done
  done
else
  mutants=(tools/mutants/*.mutant)
fi
((${#mutants[@]})) || { echo "mutate.sh: no mutants match" >&2; exit 2; }

# apply.py MUTANT SRC-ROOT [--dry]: exit 0 applied, 3 stale (find text not there exactly once),
# 2 malformed. Prints the file it changed.
apply() {
  python3 - "$@" <<'PY'
import sys, pathlib
mutant, src = sys.argv[1], pathlib.Path(sys.argv[2])
dry = len(sys.argv) > 3
fields = {}
for line in pathlib.Path(mutant).read_text().splitlines():
    if not line.strip() or line.startswith('#'):
        continue
    key, sep, value = line.partition(':')
    if not sep:
        print(f"{mutant}: not a 'key: value' line: {line}", file=sys.stderr); sys.exit(2)
    fields[key.strip()] = value.strip()
for k in ('file', 'find', 'replace', 'bug', 'stage'):
    if k not in fields:
        print(f"{mutant}: no '{k}:' line", file=sys.stderr); sys.exit(2)
path = src / fields['file']
if not path.is_file():
    print(f"{fields['file']}: no such file"); sys.exit(3)
text = path.read_text()
n = text.count(fields['find'])
if n != 1:
    print(f"{fields['file']}: find text occurs {n} times"); sys.exit(3)
if not dry:
    path.write_text(text.replace(fields['find'], fields['replace'], 1))
print(fields['file'])
PY
}
field() { sed -n "s/^$2:[[:space:]]*//p" "$1" | head -1; }

if ((check_only)); then
  bad=0
  for m in "${mutants[@]}"; do
    if out=$(apply "$m" "$root" --dry 2>&1); then printf 'ok     %s\n' "$(basename "$m")"
    else printf 'STALE  %s (%s)\n' "$(basename "$m")" "$out"; bad=1; fi
  done
  exit $bad
fi

export CCACHE_BASEDIR=${CCACHE_BASEDIR:-/work} CCACHE_DIR=${CCACHE_DIR:-/work/.ccache}
src=$dir/src build=$dir/src/build logs=$dir/logs
mkdir -p "$dir" "$logs"
rm -f "$logs"/*
rev=$(git rev-parse HEAD)
[ -z "$(git status --porcelain --untracked-files=no)" ] || echo "mutate.sh: note: uncommitted changes are not in the run (it uses $rev)"
if [ ! -d "$src/.git" ]; then git clone -q --shared "$root" "$src"; fi
git -C "$src" checkout -q --force --detach "$rev"  # a --shared clone sees every object of this repository
git -C "$src" clean -q -fdx -e build
if [ -n "$tests_from" ]; then
  tests_rev=$(git rev-parse --verify "$tests_from^{commit}")
  git -C "$src" checkout -q "$tests_rev" -- tests
  echo "mutate.sh: tests/ from ${tests_rev:0:7}, engine and app from ${rev:0:7}"
fi

launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache"
command -v ccache >/dev/null || launcher=""
# shellcheck disable=SC2086
cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release $launcher >"$logs/configure.log" 2>&1 ||
  { echo "mutate.sh: configure failed, see $logs/configure.log" >&2; exit 1; }

build_tree() { cmake --build "$build" -j"$jobs" ${2:+--target "$2"} >"$1" 2>&1; }

# The suite in two parts, each printing the names of the ctest entries that failed, one a line:
# - the unit tests: texview_tests run once, in one process, with Catch2's XML report (its test
#   cases are the ctest entries of the same names; one process is 4-8 times quicker than 230).
#   If it crashes or hangs, the unit entries run one by one under ctest instead.
# - the rest: the command-line scripts, the allocation and fuzz replays, under ctest.
# A mutant that the unit tests catch skips the second part (it cannot turn caught into survived;
# the table then lists the unit tests that caught it).
unit_tests() {  # unit_tests LOG [CATCH-SPEC]
  local log=$1 xml=$1.xml rc=0 spec=()
  [ -n "${2:-}" ] && spec=("$2")
  (cd "$src" && timeout 900 "$build/tests/texview_tests" "${spec[@]}" -r xml -o "$xml" >"$log" 2>&1) || rc=$?
  # Catch2's exit status counts failures; only a report that parses whole says the run finished.
  if python3 - "$xml" <<'PY'
import sys, xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except Exception:
    sys.exit(1)
for tc in root.iter('TestCase'):
    r = tc.find('OverallResult')
    if r is None or r.get('success') != 'true':
        print(tc.get('name').strip())
PY
  then return 0; fi
  ((${#spec[@]})) && return 0  # a first pass that crashed decides nothing: the full pass follows
  echo "(the unit tests crashed or hung, rc $rc: running them one by one)" >>"$log"
  rm -f "$build/Testing/Temporary/LastTestsFailed.log"
  (cd "$build" && ctest -j"$jobs" --timeout 300 -E "$exclude|^(cli|fuzz|alloc|meta)\." >>"$log" 2>&1) || true
  [ -f "$build/Testing/Temporary/LastTestsFailed.log" ] && sed 's/^[0-9]*://' "$build/Testing/Temporary/LastTestsFailed.log"
  return 0
}
other_tests() {
  local log=$1
  rm -f "$build/Testing/Temporary/LastTestsFailed.log"
  (cd "$build" && ctest -j"$jobs" --timeout 300 -R '^(cli|fuzz|alloc|meta)\.' -E "$exclude" >"$log" 2>&1) || true
  [ -f "$build/Testing/Temporary/LastTestsFailed.log" ] && sed 's/^[0-9]*://' "$build/Testing/Temporary/LastTestsFailed.log"
  return 0
}
# First pass: the unit tests of the mutant's stage (its tests: line, or stage_tests below), in
# seconds rather than minutes. A mutant they catch is recorded as caught by those of them that
# failed (a lower bound on its catchers); otherwise the whole suite runs, so a survivor is one
# that no test of the suite fails. Writes which pass decided to LOG-PREFIX.pass.
stage_tests() {
  case $1 in
    vertex) echo '[vertex],[clip],[raster],[golden],[simd],[bump]' ;;
    clip) echo '[clip],[raster],[golden]' ;;
    setup) echo '[setup],[raster],[msaa],[golden],[simd]' ;;
    raster) echo '[raster],[depth],[msaa],[golden]' ;;
    msaa) echo '[msaa],[raster]' ;;
    shade) echo '[shade],[texcoord],[simd],[golden]' ;;
    texture) echo '[texture],[filter],[mip],[anisotropic],[simd]' ;;
    procedural) echo '[procedural],[simd]' ;;
    reference) echo '[reference],[truth]' ;;
    loader) echo '[scene],[model],[image],[hostile],[fuzz]' ;;
    export) echo '[camera_path],[fileio]' ;;
    "file write") echo '[fileio]' ;;
  esac
}
run_suite() {  # run_suite LOG-PREFIX [full | CATCH-SPEC]
  local mode=${2:-}
  echo full >"$1.pass"
  if [ -n "$mode" ] && [ "$mode" != full ]; then
    local quick; quick=$(unit_tests "$1.quick.log" "$mode" | sort -u)
    if [ -n "$quick" ]; then
      echo first >"$1.pass"
      echo "$quick"
      return 0
    fi
    build_tree "$1.build-rest.log" || true  # the command-line scripts need the app and the rest
  fi
  local unit; unit=$(unit_tests "$1.unit.log" | sort -u)
  local need_rest=1
  [ -n "$unit" ] && [ "$mode" != full ] && need_rest=0
  { [ -n "$unit" ] && echo "$unit"; ((need_rest)) && other_tests "$1.other.log"; } | sed '/^$/d' | sort -u
  return 0
}

start=$SECONDS
echo "== baseline: building the unmutated tree"
build_tree "$logs/baseline.build.log" || { echo "mutate.sh: the unmutated tree does not build, see $logs/baseline.build.log" >&2; exit 1; }
baseline=""
((skip_baseline)) || baseline=$(run_suite "$logs/baseline" full)
entries=$(cd "$build" && ctest -N -E "$exclude" | sed -n 's/^ *Total Tests: //p')
if [ -n "$baseline" ]; then
  echo "mutate.sh: these fail before any mutant and cannot count as a catch:"
  sed 's/^/  /' <<<"$baseline"
fi
echo "== $entries ctest entries (excluded: $exclude), baseline $((SECONDS - start)) s; ${#mutants[@]} mutants"

results=$dir/results.md
{
  echo "| mutant | stage | where | the bug | caught by |"
  echo "|---|---|---|---|---|"
} >"$results"
caught=0 survived=0 stale=0 broken=0 caught_before=0 survivors=()
for m in "${mutants[@]}"; do
  name=$(basename "$m" .mutant)
  file=$(field "$m" file) bug=$(field "$m" bug) stage=$(field "$m" stage) find=$(field "$m" find)
  t0=$SECONDS
  line=$(grep -nF -- "$find" "$src/$file" 2>/dev/null | head -1 | cut -d: -f1 || true)
  if ! out=$(apply "$m" "$src" 2>&1); then
    printf '%-34s STALE (%s)\n' "$name" "$out"
    echo "| $name | $stage | \`$file\` | $bug | stale: $out |" >>"$results"
    ((++stale)); continue
  fi
  where="$file:${line:-?}"
  spec=$(field "$m" tests); [ -n "$spec" ] || spec=$(stage_tests "$stage")
  if ! build_tree "$logs/$name.build.log" ${spec:+texview_tests}; then
    git -C "$src" checkout -q -- "$file"
    printf '%-34s DOES NOT BUILD (%s): fix the mutant\n' "$name" "$logs/$name.build.log"
    echo "| $name | $stage | \`$where\` | $bug | does not build |" >>"$results"
    ((++broken)); continue
  fi
  failed=$(run_suite "$logs/$name" "${spec:-full}")
  pass=$(cat "$logs/$name.pass")
  git -C "$src" checkout -q -- "$file"
  if [ -n "$baseline" ] && [ -n "$failed" ]; then failed=$(comm -23 <(echo "$failed") <(echo "$baseline")); fi
  n=0; [ -n "$failed" ] && n=$(grep -c . <<<"$failed")
  before_note=""
  if [ -n "$before" ]; then
    nb=0; [ -n "$failed" ] && nb=$(grep -cxF -f "$before" <<<"$failed" || true)
    if ((nb)); then ((++caught_before)); before_note=" (older suite: $nb)"
    elif [ "$pass" = first ]; then before_note=" (older suite: none of these)"
    else before_note=" (older suite: survived)"; fi
  fi
  if ((n)); then
    ((++caught))
    among=""; [ "$pass" = first ] && among=" of the stage's tests $spec"
    printf '%-34s caught by %d%s%s  [%ds]\n' "$name" "$n" "$among" "$before_note" $((SECONDS - t0))
    sed 's/^/    /' <<<"$failed"
    list=$(sed 's/|/\\|/g' <<<"$failed" | awk 'NR<=6 {printf "%s%s", (NR>1?"; ":""), $0} END {if (NR>6) printf "; and %d more", NR-6}')
    echo "| $name | $stage | \`$where\` | $bug | $n${among:+ of $spec}: $list$before_note |" >>"$results"
  else
    ((++survived)); survivors+=("$name")
    printf '%-34s SURVIVED%s  [%ds]\n' "$name" "$before_note" $((SECONDS - t0))
    echo "| $name | $stage | \`$where\` | $bug | **survived** |" >>"$results"
  fi
done
# Leave the scratch tree as committed, so the next run starts from a clean incremental build.
git -C "$src" checkout -q --force --detach "$rev"

counted=$((caught + survived))
echo "== $caught of $counted mutants caught, $survived survived, $stale stale, $broken do not build ($((SECONDS - start)) s)"
[ -n "$before" ] && echo "== the older suite ($before) caught $caught_before of $counted"
((survived)) && printf '   survivor: %s\n' "${survivors[@]}"
echo "== table: $results"
exit 0
