#!/usr/bin/env bash
# ctest's run of one fuzz target: TARGET CORPUS SECONDS. Every corpus input first (a regression
# test of every finding kept there), then SECONDS of fuzzing from it, into a scratch corpus so
# that the committed one stays as it is. Any finding fails the test; libFuzzer prints the input.
set -euo pipefail
target=$1 corpus=$2 seconds=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$target" -runs=0 "$corpus"
"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
  -artifact_prefix="$work/" "$work" "$corpus" 2>&1 | tail -n 30
exit "${PIPESTATUS[0]}"
