#!/usr/bin/env python3
"""Times `confgate eval` (figures off) against the NumPy/pandas peer on the
same data and protocol, in the same run, and prints both and the ratio.
Usage: bench_eval.py BUILD_DIR [TRIALS]"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time

build = sys.argv[1]
trials = int(sys.argv[2]) if len(sys.argv) > 2 else 50
data = os.path.join(build, "share/confgate/datasets/default_features.csv")
model = os.path.join(build, "share/confgate/models/default_ann.yml")
here = os.path.dirname(os.path.abspath(__file__))

with tempfile.TemporaryDirectory() as out:
    t0 = time.perf_counter()
    subprocess.run([os.path.join(build, "bin/confgate"), "eval", "--trials", str(trials), "--out", out, "--no-figures",
                    "--no-closed-loop", "-q"], check=True)  # the peer has the open loop only
    ours = time.perf_counter() - t0
    with open(os.path.join(out, "results.json")) as f:
        j = json.load(f)
    row = next(r for r in j["rows"] if r["condition"] == "clean" and r["gate"] == "full" and r["policy"] == "blend")
t0 = time.perf_counter()
peer = subprocess.run(["/usr/bin/python3", os.path.join(here, "eval_numpy_peer.py"), data, model, str(trials), "1"],
                      check=True, capture_output=True, text=True).stdout
theirs = time.perf_counter() - t0
print(f"protocol: {trials} trials x 11 noise levels + clean, 4 gates x 2 policies, ANN re-run, 16x16 calibration grid")
print(f"confgate eval:      {ours:8.2f} s   (tau_area={j['thresholds']['area']['value']:.6g}, "
      f"tau_sigma={j['thresholds']['stability']['value']:.6g}; "
      f"clean full blend exec_frac={row['exec_frac']:.6f} mae_issued={row['mae_issued']:.6f})")
print(f"NumPy/pandas peer:  {theirs:8.2f} s   ({' '.join(peer.split()[:2])}; {peer.splitlines()[1]})")
print(f"ratio: confgate is {theirs / ours:.1f}x faster (target >= 50x)")
