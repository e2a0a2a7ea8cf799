#!/usr/bin/env python3
"""Runs the safety fault tests RUNS times and prints the range of each timing
they report (the figures in docs/reliability.md):
  camera kill -> UGV safe, gate SAFE, resume and recovery after a restart;
  a plugin hang -> SAFE; primary/standby takeover; respawn after a segfault.
Usage: scripts/measure_safety.py [BUILD_DIR] [RUNS]   (default: build 3)"""
import json
import os
import re
import subprocess
import sys

BUILD = sys.argv[1] if len(sys.argv) > 1 else "build"
RUNS = int(sys.argv[2]) if len(sys.argv) > 2 else 3
SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BINARY = os.path.join(BUILD, "bin", "confgate")
FIXTURES = os.path.join(BUILD, "tests", "fixtures", "misbehaving")
TESTS = [["faults/test_kill.py", BINARY], ["faults/test_respawn.py", BINARY, FIXTURES],
         ["faults/test_plugin_isolation.py", BINARY, FIXTURES]]


def flatten(prefix, value, out):
    if isinstance(value, dict):
        for k, v in value.items():
            flatten(f"{prefix}.{k}" if prefix else k, v, out)
    elif isinstance(value, (int, float)) and not isinstance(value, bool):
        out.setdefault(prefix, []).append(float(value))


samples = {}
for run in range(RUNS):
    for test in TESTS:
        r = subprocess.run([sys.executable, os.path.join(SOURCE, "tests", test[0]), *test[1:]], capture_output=True,
                           text=True, timeout=600, env=dict(os.environ, CONFGATE_PLUGIN_PATH=FIXTURES))
        if r.returncode != 0:
            sys.exit(f"{test[0]} failed on run {run + 1}:\n{r.stdout}{r.stderr}")
        for line in (r.stdout + r.stderr).splitlines():
            m = re.search(r"(\{.*\})\s*$", line)
            if m and "_s" in m.group(1):
                try:
                    flatten("", json.loads(m.group(1)), samples)
                except json.JSONDecodeError:
                    pass
    print(f"run {run + 1}/{RUNS} done", file=sys.stderr)
for key in sorted(samples):
    if key.endswith("_s") or key.endswith("after_s"):
        v = samples[key]
        print(f"{key:58s} {min(v):7.3f} - {max(v):7.3f} s  ({len(v)} samples)")
