#!/usr/bin/env bash
# The main job on the bundled samples:
# 1. `mrloc process` on the recorded sample run (datasets/sample/run: two robots, wheel encoders,
#    onboard and overhead camera images), every stage from images to the error table;
# 2. a Monte Carlo study: 20 simulated trials of a 5-robot team with pose measurements
#    (configs/sim/default.yaml), every estimator on each trial, the bias/std/RMS tables.
# Outputs go to out/sample/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
MRLOC=build/release/pipeline/mrloc
OUT=${1:-out/sample}
TRIALS=${TRIALS:-20}
ESTIMATORS=${ESTIMATORS:-dr drpgo rpgo}
JOBS=${JOBS:-$(nproc)}

echo "== mrloc process datasets/sample/run (report: $OUT/run/report.md)"
"$MRLOC" process datasets/sample/run --out "$OUT/run"
echo

echo "== Monte Carlo: $TRIALS simulated trials"
"$MRLOC" simulate --config configs/sim/default.yaml --trials "$TRIALS" --seed 1 --out "$OUT/sim"
for est in $ESTIMATORS; do
  echo "running $est on $TRIALS trials ($JOBS at a time)" >&2
  mkdir -p "$OUT/$est"
  ls -d "$OUT"/sim/trial_*/ | xargs -P "$JOBS" -I{} sh -c \
    '"$0" estimate "$1" --estimator "$2" --out "$3/$2/$(basename "$1").csv" -q' "$MRLOC" {} "$est" "$OUT"
done
for est in $ESTIMATORS; do
  echo
  "$MRLOC" evaluate --truth "$OUT"/sim/trial_0000/truth.csv --estimates "$OUT/$est"/trial_????.csv \
    --out "$OUT/eval_$est" --label "$est" --steps 0,100,200 -q
done
echo
echo "Results in $OUT/: run/report.md (the recorded run); per-step errors eval_*/errors.csv, summaries eval_*/summary.csv"
