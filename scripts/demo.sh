#!/usr/bin/env bash
# The main job: install, build (which also simulates the embedded default
# dataset and trains its ANN predictor), run the distributed demo (UGV, gate
# and UAV camera nodes over DDS), then the paper's experiments on the
# embedded dataset. $1: output directory (default demo-output).
# One line per stage; the build's output is in ${CONFGATE_LOG:-/tmp/confgate-build.log}.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/stages.sh
export CONFGATE_LOG
bash scripts/bootstrap.sh

BIN=${CONFGATE_BUILD_DIR:-build}/bin/confgate
OUT=${1:-demo-output}
mkdir -p "$OUT"

# 1. The distributed run: UGV, gate and UAV camera as three processes over DDS.
echo "==> the distributed demo: UGV, gate and UAV camera nodes over DDS (${CONFGATE_DEMO_SECONDS:-10} s)"
"$BIN" demo --out "$OUT/dds" --duration "${CONFGATE_DEMO_SECONDS:-10}"
echo
# 2. The paper's experiments on the embedded default dataset.
echo "==> the paper's experiments on the embedded dataset (confgate eval, about 30 s)"
"$BIN" eval --out "$OUT/eval"
echo
echo "Distributed run: $OUT/dds/demo_report.md; experiments: $OUT/eval/report.md (figures alongside)"
