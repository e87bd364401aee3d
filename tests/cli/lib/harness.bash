# Shared by the command-line and window tests in tests/cli (sourced, not run by ctest).
fails=0

check() {  # check NAME CONDITION...: count a failure when the condition fails
  local name=$1; shift
  if "$@"; then echo "ok   $name"; else echo "FAIL $name"; fails=$((fails + 1)); fi
}

wait_for() {  # wait_for SECONDS COMMAND...: poll until the command succeeds
  local limit=$1; shift
  local i
  for ((i = 0; i < limit * 10; i++)); do "$@" && return 0; sleep 0.1; done
  return 1
}

require_tools() {  # require_tools TOOL...: fail clearly when test.sh's packages are missing
  local tool
  for tool in "$@"; do
    command -v "$tool" >/dev/null || { echo "FAIL: $tool is missing (./test.sh installs imagemagick, python3, xdotool)"; exit 1; }
  done
}
