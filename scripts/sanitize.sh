#!/usr/bin/env bash
# The sanitizer pass of .ci/run (docs/testing.md, "Sanitizers"): the `sanitize` preset (clang-14,
# AddressSanitizer and UndefinedBehaviorSanitizer, no recovery, the libFuzzer targets, no
# benchmarks), then its unit, cli and fuzz tiers, each fuzz target for MRLOC_FUZZ_SECONDS (default
# 20) after its corpus. The study tier runs in Release only (scripts/test.sh); its tests that
# matter here have a reduced instantiation in the unit tier. Extra arguments go to ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
start=$SECONDS
cmake --preset sanitize -DMRLOC_FUZZ_SECONDS="${MRLOC_FUZZ_SECONDS:-20}" >/dev/null
cmake --build --preset sanitize -j"$(nproc)"
echo "sanitize.sh: sanitizer build in $((SECONDS - start)) s"
start=$SECONDS
bash scripts/ctest-slowest.sh build/sanitize --preset sanitize -j"$(nproc)" -L '^(unit|cli)$' "$@"
echo "sanitize.sh: sanitizer unit and cli tests in $((SECONDS - start)) s"
start=$SECONDS
bash scripts/ctest-slowest.sh build/sanitize --preset sanitize -j"$(nproc)" -L '^fuzz$' "$@"
echo "sanitize.sh: fuzz targets in $((SECONDS - start)) s"
