#!/usr/bin/env python3
"""Figures of a `confgate eval` output directory, with matplotlib:
calibration.png, {centroid,area}_{policy}.png, timeseries.png.
Usage: plot_eval.py DIR"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's names for its four gates; any other gate is shown by its id.
LABELS = {"always": "Always-execute", "area": "Area-only", "stability": "Stability-only", "full": "Full gate"}


def gate_label(gate):
    return LABELS.get(gate, gate)
METRICS = [("exec_frac", "executed fraction"), ("mae_exec", "executed-only MAE [deg]"),
           ("mae_issued", "issued-stream MAE [deg]"), ("mean_jerk", "mean jerk [deg/step$^2$]")]


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def value(row, key):
    v = row.get(key, "")
    return float(v) if v != "" else float("nan")


def sweeps(out, rows):
    policies = list(dict.fromkeys(r["policy"] for r in rows))
    gates = list(dict.fromkeys(r["gate"] for r in rows))
    clean = {(r["gate"], r["policy"]): r for r in rows if r["condition"] == "clean"}
    for condition, symbol in [("centroid", r"$\sigma_c$"), ("area", r"$\sigma_a$")]:
        levels = sorted({float(r["level"]) for r in rows if r["condition"] == condition})
        if not levels:
            continue
        for policy in policies:
            fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
            for ax, (metric, label) in zip(axes.flat, METRICS):
                for gate in gates:
                    sel = sorted((r for r in rows if r["condition"] == condition and r["gate"] == gate
                                  and r["policy"] == policy), key=lambda r: float(r["level"]))
                    c = clean.get((gate, policy))
                    xs = ([0.0] if c else []) + [float(r["level"]) for r in sel]
                    pts = ([c] if c else []) + sel
                    ys = [value(r, metric) for r in pts]
                    lo = [value(r, metric + "_ci_lo") for r in pts]
                    hi = [value(r, metric + "_ci_hi") for r in pts]
                    line, = ax.plot(xs, ys, marker="o", ms=3, label=gate_label(gate))
                    ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
                ax.set_ylabel(label)
                ax.grid(alpha=0.3)
            for ax in axes[1]:
                ax.set_xlabel(f"{condition} noise {symbol} (0 = clean)")
            axes[0][0].legend(fontsize=8)
            fig.suptitle(f"{condition} perturbation, {policy} HOLD policy (mean and 95% CI over trials)")
            fig.tight_layout()
            fig.savefig(os.path.join(out, f"{condition}_{policy}.png"), dpi=110)
            plt.close(fig)


def calibration(out):
    path = os.path.join(out, "calibration.csv")
    rows = [r for r in read(path) if r["mae_exec"] != ""] if os.path.exists(path) else []
    if not rows:
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    sc = ax.scatter([value(r, "exec_frac") for r in rows], [value(r, "mae_exec") for r in rows],
                    c=[value(r, "mean_jerk") for r in rows], cmap="viridis", s=14)
    fig.colorbar(sc, label="mean jerk [deg/step$^2$]")
    front = sorted((r for r in rows if r["pareto"] == "1"), key=lambda r: value(r, "exec_frac"))
    ax.plot([value(r, "exec_frac") for r in front], [value(r, "mae_exec") for r in front], "o", mfc="none", mec="red",
            ms=7, label="Pareto front")
    thresholds = [k for k in rows[0] if k not in ("exec_frac", "mae_exec", "mean_jerk", "pareto", "chosen")]
    for r in rows:
        if r["chosen"] == "1":
            chosen = ", ".join(f"{k}={value(r, k):.4g}" for k in thresholds)
            ax.plot(value(r, "exec_frac"), value(r, "mae_exec"), "*", color="red", ms=16, label=f"chosen: {chosen}")
    ax.set_xlabel("executed fraction (calibration part)")
    ax.set_ylabel("executed-only MAE [deg]")
    gate = json.load(open(os.path.join(out, "results.json"))).get("calibration_gate", "") \
        if os.path.exists(os.path.join(out, "results.json")) else ""
    ax.set_title(f"Threshold calibration grid ({gate_label(gate)})" if gate else "Threshold calibration grid")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "calibration.png"), dpi=110)
    plt.close(fig)


def timeseries(out):
    path = os.path.join(out, "timeseries.csv")
    rows = read(path) if os.path.exists(path) else []
    groups = list(dict.fromkeys((r["condition"], r["level"]) for r in rows))
    if not groups:
        return
    policies = [k[2:] for k in rows[0] if k.startswith("u_")]
    results = os.path.join(out, "results.json")
    series_gate = json.load(open(results)).get("series_gate", "full") if os.path.exists(results) else "full"
    fig, axes = plt.subplots(len(groups), 1, figsize=(11, 3.6 * len(groups)), squeeze=False)
    for ax, (cond, level) in zip(axes[:, 0], groups):
        sel = [r for r in rows if r["condition"] == cond and r["level"] == level]
        x = [int(r["frame"]) for r in sel]
        hold = [r["hold"] == "1" for r in sel]
        start = None
        for i, h in enumerate(hold + [False]):
            if h and start is None:
                start = i
            elif not h and start is not None:
                ax.axvspan(x[start] - 0.5, x[i - 1] + 0.5, color="grey", alpha=0.18, linewidth=0)
                start = None
        ax.plot(x, [value(r, "theta_hat") for r in sel], ".", ms=2, color="orange", label="prediction")
        ax.plot(x, [value(r, "theta_gt") for r in sel], color="black", lw=1.2, label="ground truth")
        for p in policies:
            ax.plot(x, [value(r, "u_" + p) for r in sel], lw=1.1, label=f"issued ({p})")
        title = "clean" if cond == "clean" else f"{cond} noise {float(level):g}"
        ax.set_title(f"{gate_label(series_gate)}, {title}: HOLD intervals shaded")
        ax.set_xlabel("frame")
        ax.set_ylabel("heading [deg]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=4)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "timeseries.png"), dpi=110)
    plt.close(fig)


def main(out):
    sweeps(out, read(os.path.join(out, "results.csv")))
    calibration(out)
    timeseries(out)


if __name__ == "__main__":
    main(sys.argv[1])
