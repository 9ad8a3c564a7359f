#!/usr/bin/env bash
# ctest-slowest.sh BUILD_DIR CTEST_ARGS...: runs ctest with CTEST_ARGS, keeps its output in
# BUILD_DIR/ctest.log, and prints the 10 slowest tests with their times, also when tests fail.
# Exits with ctest's status.
set -uo pipefail
dir=$1
shift
ctest "$@" 2>&1 | tee "$dir/ctest.log"
rc=${PIPESTATUS[0]}
echo "The 10 slowest tests:"
sed -nE 's/^ *[0-9]+\/[0-9]+ Test +#[0-9]+: (.*[^ .])[ .]+(\*\*\*)?(Passed|Failed|Timeout|Exception|Skipped|Not Run)[^0-9]* ([0-9.]+) sec$/\4 \1/p' "$dir/ctest.log" |
  sort -rn | head -n 10 | awk '{ t = $1; $1 = ""; printf "  %8.2f s %s\n", t, $0 }'
exit "$rc"
