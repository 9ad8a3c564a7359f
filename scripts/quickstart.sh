#!/usr/bin/env bash
# Quick start command 1: install what is missing, build Release, run the main job on the bundled
# default and print its table.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh -DMRLOC_BUILD_TESTS=OFF -DMRLOC_BUILD_BENCH=OFF
bash scripts/run-sample.sh
