#!/usr/bin/env bash
# Quick start command 2: install what is missing, build Release with tests and benchmarks, and run
# every test with ctest; then build the `sanitize` preset (clang-14, AddressSanitizer and
# UndefinedBehaviorSanitizer, no recovery) and run every test again under it, with each libFuzzer
# target of tests/fuzz for MRLOC_FUZZ_SECONDS (default 20) on its corpus (docs/testing.md).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DMRLOC_BUILD_TESTS=ON -DMRLOC_BUILD_BENCH=ON
ctest --preset release -j"$(nproc)"
cmake --preset sanitize -DMRLOC_FUZZ_SECONDS="${MRLOC_FUZZ_SECONDS:-20}" >/dev/null
cmake --build --preset sanitize -j"$(nproc)"
ctest --preset sanitize -j"$(nproc)"
