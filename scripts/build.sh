#!/usr/bin/env bash
# Configures and builds the Release preset (build/release). Extra arguments go to cmake configure.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release "$@" >/dev/null
cmake --build --preset release -j"$(nproc)"
