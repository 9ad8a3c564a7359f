#!/usr/bin/env bash
# Long fuzzing runs (docs/testing.md, "Fuzzing"): scripts/fuzz.sh RUNS [TARGET...]. Runs each fuzz
# target of build/sanitize (cmake --preset sanitize) for RUNS executions, FUZZ_JOBS (2) at a time, from its
# committed corpus into a working corpus under ${FUZZ_WORK:-/tmp/mrloc_fuzz}/TARGET; findings go
# to that directory as crash-*, timeout-* or oom-* files. Prints each target's executions and
# whether it found anything.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:?usage: scripts/fuzz.sh RUNS [TARGET...]}
shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(measurement_set estimates config run camera targets overhead image_list mrclam g2o)
work=${FUZZ_WORK:-/tmp/mrloc_fuzz}
one() {
  local t=$1
  mkdir -p "$work/$t"
  if build/sanitize/tests/fuzz/fuzz_"$t" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$work/$t/" "$work/$t" "tests/fuzz/corpus/$t" >"$work/$t.log" 2>&1; then
    echo "$t: $(grep -m1 stat::number_of_executed_units "$work/$t.log" | awk '{print $2}') executions, no finding"
  else
    echo "$t: FINDING, see $work/$t.log"
  fi
}
export -f one
export runs work
printf '%s\n' "${targets[@]}" | xargs -P "${FUZZ_JOBS:-2}" -I{} bash -c 'one {}'
