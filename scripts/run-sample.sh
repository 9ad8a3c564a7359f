#!/usr/bin/env bash
# The main job on the bundled samples:
# 1. `mrloc process` on the recorded sample run (datasets/sample/run: two robots, wheel encoders,
#    onboard and overhead camera images), every stage from images to the error table;
# 2. a Monte Carlo study: 20 simulated trials of a 5-robot team with pose measurements
#    (configs/sim/default.yaml), every default estimator on each trial (mrloc batch), the
#    bias/std/RMS tables.
# Outputs go to out/sample/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
MRLOC=build/release/pipeline/mrloc
OUT=${1:-out/sample}
TRIALS=${TRIALS:-20}
# Comma-separated estimators; empty: every estimator the registry runs by default.
ESTIMATORS=${ESTIMATORS:-}
JOBS=${JOBS:-$(nproc)}

echo "== mrloc process datasets/sample/run (report: $OUT/run/report.md)"
"$MRLOC" process datasets/sample/run --out "$OUT/run"
echo

echo "== Monte Carlo: $TRIALS simulated trials"
"$MRLOC" simulate --config configs/sim/default.yaml --trials "$TRIALS" --seed 1 --out "$OUT/sim"
"$MRLOC" batch "$OUT"/sim/trial_*/ --out "$OUT/batch" --steps 0,100,200 --jobs "$JOBS" \
  ${ESTIMATORS:+--estimators "$ESTIMATORS"}
echo
echo "Results in $OUT/: run/report.md (the recorded run); batch/summary.{csv,md,tex} (per-step bias, std, RMS"
echo "across trials with 95% bootstrap intervals), batch/robots.{csv,md} (per robot), batch/bias.png, batch/std.png"
