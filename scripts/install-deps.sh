#!/usr/bin/env bash
# Installs the Debian 12 packages mrloc needs to build and test, skipping those already present.
# Run as root. Safe to run again.
set -euo pipefail

PACKAGES=(
  cmake ninja-build g++          # toolchain
  libeigen3-dev                  # estimate/: Lie groups and linear algebra
  libspectra-dev                 # estimate/solvers/sync_problem.cpp: Lanczos for λ_min of the certificate (header-only)
  libyaml-cpp-dev                # pipeline/: config files
  libcli11-dev                   # pipeline/: the mrloc CLI
  libopencv-dev                  # evaluate/: plots; calib/, detect/: the image stages
  libapriltag-dev                # detect/: AprilTag detection
  libmrpt-graphslam-dev          # estimate/: the `mrpt` estimator (MRPT's graph-SLAM LM)
  libgtest-dev                   # tests/
  libbenchmark-dev               # bench/
  clang-14 libclang-rt-14-dev    # the `sanitize` preset: ASan, UBSan (docs/testing.md)
  libfuzzer-14-dev               # tests/fuzz: libFuzzer
  libopenmpi-dev openmpi-bin     # pipeline/cluster.h: mpirun -np N mrloc batch (optional at build time)
  gnuplot-nox                    # evaluate/plot.h: the SVG and PDF of every figure
  libceres-dev                   # bench/bench_certified.cpp: Ceres' LM, the reference timings (optional at build time)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get -o DPkg::Lock::Timeout=300 update -qq
apt-get -o DPkg::Lock::Timeout=300 install -y --no-install-recommends "${missing[@]}"
