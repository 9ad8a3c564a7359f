#!/usr/bin/env bash
# Quick start command 2: install what is missing, build Release with tests and benchmarks, and run
# every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DMRLOC_BUILD_TESTS=ON -DMRLOC_BUILD_BENCH=ON
ctest --preset release -j"$(nproc)"
