#!/usr/bin/env bash
# The main job on the bundled default: simulate 20 trials of a 5-robot team with pose
# measurements (configs/sim/default.yaml), run every estimator on each trial (in parallel over
# the cores), and print the bias/std/RMS table of each. Outputs go to out/sample/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
MRLOC=build/release/pipeline/mrloc
OUT=${1:-out/sample}
TRIALS=${TRIALS:-20}
ESTIMATORS=${ESTIMATORS:-dr drpgo rpgo}
JOBS=${JOBS:-$(nproc)}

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
echo "Results in $OUT/: per-step errors eval_*/errors.csv, summaries eval_*/summary.csv"
