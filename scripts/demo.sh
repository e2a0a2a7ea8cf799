#!/usr/bin/env bash
# The main job: install, build (which also simulates the embedded default
# dataset and trains its ANN predictor), replay it through the paper's full
# gate (printing the metrics table), then compare the four gates under both
# HOLD policies. Pass a CSV as $2 to use your own data.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh > /tmp/confgate-build.log 2>&1 || { tail -50 /tmp/confgate-build.log; exit 1; }

BIN=${CONFGATE_BUILD_DIR:-build}/bin/confgate
OUT=${1:-demo-output}
DATA=${2:-}
mkdir -p "$OUT"

"$BIN" replay $DATA --out "$OUT/decisions.csv" --metrics "$OUT/metrics.json"
echo
echo "Four gates x two HOLD policies on the same data (paper thresholds):"
printf '%-10s %-7s %9s %10s %11s %10s\n' gate policy exec_frac mae_exec mae_issued mean_jerk
for gate in always area stability full; do
  for policy in freeze blend; do
    "$BIN" replay $DATA --gate "$gate" --policy "$policy" --metrics "$OUT/metrics_${gate}_${policy}.json" --quiet
    python3 - "$OUT/metrics_${gate}_${policy}.json" "$gate" "$policy" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
f = lambda v: "n/a" if v is None else f"{v:.6f}"
print(f"{sys.argv[2]:<10} {sys.argv[3]:<7} {m['exec_frac']:9.4f} {f(m['mae_exec']):>10} {f(m['mae_issued']):>11} {f(m['mean_jerk']):>10}")
PY
  done
done
echo
echo "Per-frame decisions: $OUT/decisions.csv; metrics: $OUT/metrics*.json"
