#!/usr/bin/env bash
# Quick start command 2: install what is missing, build Release with the tests and benchmarks, and
# run every tier of tests (unit, cli, study; docs/testing.md, "Tiers") with ctest, then print the
# 10 slowest tests. Extra arguments go to ctest (e.g. -L unit). .ci/run follows this with
# scripts/sanitize.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
start=$SECONDS
bash scripts/build.sh -DMRLOC_BUILD_TESTS=ON -DMRLOC_BUILD_BENCH=ON
echo "test.sh: Release build in $((SECONDS - start)) s"
start=$SECONDS
bash scripts/ctest-slowest.sh build/release --preset release -j"$(nproc)" "$@"
echo "test.sh: Release tests in $((SECONDS - start)) s"
