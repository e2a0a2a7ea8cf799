#!/usr/bin/env python3
"""Runs two fault scenarios with real nodes and draws what the UGV received:
(a) a proxy that hangs 600 ms three times inside a running gate (camera, gate
    and consumer in one process): the commands, by where they came from, with
    the hang windows the gate reported;
(b) the same camera -> gate -> UGV chain with 20% loss and 20% reordering on
    the UGV's link: latency of every command, against a clean link.
Loopback only. Writes docs/figures/faults.png (or the path given).
Usage: plot_faults.py BUILD_DIR [OUT.png]"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

BUILD = os.path.abspath(sys.argv[1])
OUT = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(__file__), "..", "docs", "figures", "faults.png")
BINARY = os.path.join(BUILD, "bin", "confgate")
FIXTURES = os.path.join(BUILD, "tests", "fixtures", "misbehaving")
DOMAIN = 150 + os.getpid() % 50
CAMERA = ("  camera:\n    namespace: uav1\n    rate_hz: 30\n    source: {plugin: confgate/SimulatedCamera, scenario: tour, "
          "frames: 100000, seed: 3}\n    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n")


def node(d, name, duration, body, env=None):
    path = os.path.join(d, name + ".yaml")
    with open(path, "w") as f:
        f.write(f"node:\n  name: {name}\n  domain: {DOMAIN}\n  transport: udp\n  interfaces: [127.0.0.1]\n"
                f"  duration_s: {duration}\n  report: {name}.json\n" + body)
    return subprocess.Popen([BINARY, "node", "--config", path, "-q"], env=env, stdout=subprocess.DEVNULL)


def read_log(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def hang_scenario(d):
    with open(os.path.join(d, "gate.yaml"), "w") as f:
        f.write("gate:\n  proxies: [area, bad]\n  area:\n    plugin: confgate/AreaProxy\n  bad:\n"
                "    plugin: fixture/MisbehavingProxy\n    mode: hang\n    first: 45\n    every: 60\n    hang_ms: 600\n"
                "  hold_policy:\n    plugin: confgate/BoundedBlendHold\n")
    env = dict(os.environ, CONFGATE_PLUGIN_PATH=FIXTURES)
    p = node(d, "hang", 7, CAMERA + "  gate:\n    namespaces: [uav1]\n    config: gate.yaml\n"
             "  consumer:\n    namespace: uav1\n    command_log: hang_commands.csv\n", env)
    p.wait(timeout=60)
    with open(os.path.join(d, "hang.json")) as f:
        gate = json.load(f)["gate"][0]
    return read_log(os.path.join(d, "hang_commands.csv")), gate


def link_scenario(d, impairment, tag):
    gate = node(d, f"gate_{tag}", 8, "  gate:\n    namespaces: [uav1]\n")
    ugv = node(d, f"ugv_{tag}", 9.5, impairment + f"  consumer:\n    namespace: uav1\n    deadline_s: 1.0\n"
               f"    command_log: {tag}_commands.csv\n")
    time.sleep(3.0)
    cam = node(d, f"cam_{tag}", 4, CAMERA)
    for p in (cam, gate, ugv):
        p.wait(timeout=60)
    return read_log(os.path.join(d, f"{tag}_commands.csv"))


def main():
    with tempfile.TemporaryDirectory() as d:
        print("plot_faults: plugin hang scenario (7 s) ...", flush=True)
        hang_log, gate = hang_scenario(d)
        print("plot_faults: clean and lossy links (2 x 10 s) ...", flush=True)
        clean = link_scenario(d, "", "clean")
        lossy = link_scenario(d, "  impairment: {loss_percent: 20, reorder_percent: 20, seed: 7}\n", "lossy")

    fig, (a, b) = plt.subplots(2, 1, figsize=(10, 7.5))
    t0 = float(hang_log[0]["wall_time"])
    for start, end in zip(gate["hang_events"], gate["unhang_events"] + [None] * len(gate["hang_events"])):
        a.axvspan(start - t0 - 0.1, (end if end else start + 0.6) - t0, color="tab:red", alpha=0.12)
    styles = {("detection", "EXECUTE"): ("tab:green", "o", "EXECUTE"),
              ("detection", "HOLD"): ("tab:orange", "o", "HOLD (proxies)"),
              ("plugin_timeout", "HOLD"): ("tab:red", "x", "freeze HOLD while a plugin hangs"),
              ("stale", "HOLD"): ("tab:gray", "s", "HOLD (stream stale)")}
    for (source, action), (colour, marker, label) in styles.items():
        rows = [r for r in hang_log if r["source"] == source and r["action"] == action]
        if rows:
            a.plot([float(r["wall_time"]) - t0 for r in rows], [float(r["heading"]) for r in rows], marker, ms=3,
                   color=colour, label=label, linestyle="none")
    a.set_xlabel("time [s]")
    a.set_ylabel("commanded heading [deg]")
    a.set_title(f"(a) a proxy hangs 600 ms, {gate['plugin_hangs']} times (shaded): the UGV keeps getting commands")
    a.legend(loc="best", fontsize=8)
    for rows, colour, label in ((clean, "tab:blue", "clean link"), (lossy, "tab:red", "20% loss + 20% reordering")):
        fresh = [r for r in rows if r["source"] == "detection"]
        t = float(fresh[0]["wall_time"])
        b.plot([float(r["wall_time"]) - t for r in fresh], [float(r["latency_ms"]) for r in fresh], ".", ms=3,
               color=colour, label=f"{label}: {len(fresh)} commands")
    b.set_yscale("log")
    b.set_xlabel("time since the first command [s]")
    b.set_ylabel("detection -> command at the UGV [ms]")
    b.set_title("(b) reliable commands through a lossy link: none lost, repairs cost latency")
    b.legend(loc="best", fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(OUT)), exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"-> {OUT}")


if __name__ == "__main__":
    main()
