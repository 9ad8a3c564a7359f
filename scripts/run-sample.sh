#!/usr/bin/env bash
# The main job on the bundled default: simulate 20 trials of a 5-robot team
# (configs/sim/default.yaml), run every estimator on each, and print the bias/std/RMS table.
# Outputs go to out/sample/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
MRLOC=build/release/pipeline/mrloc
OUT=${1:-out/sample}
TRIALS=${TRIALS:-20}
ESTIMATORS=${ESTIMATORS:-dr}

"$MRLOC" simulate --config configs/sim/default.yaml --trials "$TRIALS" --seed 1 --out "$OUT/sim"
for est in $ESTIMATORS; do
  files=()
  for trial in "$OUT"/sim/trial_*/; do
    name=$(basename "$trial")
    "$MRLOC" estimate "$trial" --estimator "$est" --out "$OUT/$est/$name.csv" -q
    files+=("$OUT/$est/$name.csv")
  done
  echo
  "$MRLOC" evaluate --truth "$OUT"/sim/trial_0000/truth.csv --estimates "${files[@]}" \
    --out "$OUT/eval_$est" --label "$est"
done
echo
echo "Results in $OUT/ (per-step errors: eval_*/errors.csv, summaries: eval_*/summary.csv)"
