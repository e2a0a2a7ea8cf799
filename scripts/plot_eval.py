#!/usr/bin/env python3
"""Figures of a `confgate eval` output directory, with matplotlib:
calibration.png, {centroid,area}_{policy}.png, timeseries.png, tradeoff.png,
closed_loop_trajectories.png, closed_loop_sweeps.png, and sources.png when the
directory compares data sources (sources.csv).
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


# Fixed, distinct colours: gates by position, baselines after them, so a
# colour means the same thing in every figure.
PALETTE = list(plt.cm.tab20.colors[0::2]) + list(plt.cm.tab20.colors[1::2])  # tab10, then its light shades


def results_json(out):
    path = os.path.join(out, "results.json")
    return json.load(open(path)) if os.path.exists(path) else {}


def twins(out):
    """gate -> the earlier gate it decides identically to (results.json identical_gates)."""
    same = {}
    for group in results_json(out).get("identical_gates", []):
        for g in group[1:]:
            same[g] = group[0]
    return same


def level_axis(ax, levels, condition, symbol):
    # Levels as evenly spaced categories: 0.001 and 0.002 would overlap on a linear axis.
    ax.set_xticks(range(len(levels)))
    ax.set_xticklabels(["clean" if v == 0 else f"{v:g}" for v in levels], rotation=45, fontsize=8)
    ax.set_xlabel(f"{condition} noise {symbol}")


METRICS = [("exec_frac", "executed fraction"), ("mae_exec", "executed-only MAE [deg]"),
           ("mae_issued", "issued-stream MAE [deg]"), ("mean_jerk", "mean jerk [deg/step$^2$]")]


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def value(row, key):
    v = row.get(key, "")
    return float(v) if v != "" else float("nan")


def sweeps(out, rows):
    info = results_json(out)
    policies = info.get("policies") or list(dict.fromkeys(r["policy"] for r in rows))
    gates = info.get("gates") or list(dict.fromkeys(r["gate"] for r in rows))
    baselines = [b["id"] for b in info.get("baselines", [])]
    same = twins(out)
    for condition, symbol in [("centroid", r"$\sigma_c$"), ("area", r"$\sigma_a$")]:
        levels = [0.0] + sorted({float(r["level"]) for r in rows if r["condition"] == condition})
        if len(levels) == 1:
            continue

        def series(gate, policy, metric):
            pts = []
            for lv in levels:
                cond = "clean" if lv == 0 else condition
                hit = [r for r in rows if r["condition"] == cond and r["gate"] == gate and r["policy"] == policy
                       and (cond == "clean" or abs(float(r["level"]) - lv) < 1e-12)]
                pts.append(hit[0] if hit else {})
            return ([value(r, metric) for r in pts], [value(r, metric + "_ci_lo") for r in pts],
                    [value(r, metric + "_ci_hi") for r in pts])

        for policy in policies:
            fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), sharex=True)
            for ax, (metric, label) in zip(axes.flat, METRICS):
                xs = list(range(len(levels)))
                for i, gate in enumerate(gates):
                    ys, lo, hi = series(gate, policy, metric)
                    twin = same.get(gate)
                    name = gate_label(gate) + (f" (= {gate_label(twin)})" if twin else "")
                    # A gate that coincides with another is drawn dashed with hollow markers over it.
                    ax.plot(xs, ys, marker="o", ms=7 if twin else 3, mfc="none" if twin else None,
                            ls="--" if twin else "-", color=PALETTE[i % len(PALETTE)], label=name)
                    ax.fill_between(xs, lo, hi, color=PALETTE[i % len(PALETTE)], alpha=0.15, linewidth=0)
                for j, b in enumerate(baselines):
                    ys, lo, hi = series(info.get("baseline_gate", "always"), b, metric)
                    ax.plot(xs, ys, marker="s", ms=3, ls=":", color=PALETTE[(len(gates) + j) % len(PALETTE)],
                            label=f"Always + {b}")
                ax.set_ylabel(label)
                ax.grid(alpha=0.3)
            for ax in axes[1]:
                level_axis(ax, levels, condition, symbol)
            axes[0][0].legend(fontsize=7)
            fig.suptitle(f"{condition} perturbation, {policy} HOLD policy (mean and 95% CI over trials)")
            fig.tight_layout()
            fig.savefig(os.path.join(out, f"{condition}_{policy}.png"), dpi=110)
            plt.close(fig)


def tradeoff(out, rows):
    """Issued-stream MAE against mean jerk per noise level; the Pareto front (both lower is better) joined."""
    info = results_json(out)
    panels = [("clean", 0.0)] + [(c, lv) for c in ("centroid", "area")
                                  for lv in sorted({float(r["level"]) for r in rows if r["condition"] == c})]
    names = list(dict.fromkeys((r["gate"], r["policy"]) for r in rows))
    baselines = {b["id"] for b in info.get("baselines", [])}
    colours = {n: PALETTE[i % len(PALETTE)] for i, n in enumerate(names)}
    cols = 4
    fig, axes = plt.subplots((len(panels) + cols - 1) // cols, cols, figsize=(16, 3.6 * ((len(panels) + cols - 1) // cols)),
                             squeeze=False)
    for ax, (cond, lv) in zip(axes.flat, panels):
        pts = []
        for r in rows:
            if r["condition"] != cond or (cond != "clean" and abs(float(r["level"]) - lv) > 1e-12):
                continue
            x, y = value(r, "mean_jerk"), value(r, "mae_issued")
            if x != x or y != y:
                continue
            key = (r["gate"], r["policy"])
            pts.append((x, y, key))
            marker = "s" if r["policy"] in baselines else ("o" if r["policy"] == "freeze" else "^")
            ax.scatter([x], [y], color=colours[key], marker=marker, s=30, zorder=3)
        front, best = [], float("inf")
        for x, y, _ in sorted(pts):
            if y < best:
                front.append((x, y))
                best = y
        ax.plot([p[0] for p in front], [p[1] for p in front], color="black", lw=0.8, zorder=2)
        ax.set_title("clean" if cond == "clean" else f"{cond} {lv:g}", fontsize=9)
        ax.set_xlabel("mean jerk [deg/step$^2$]", fontsize=8)
        ax.set_ylabel("issued MAE [deg]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    handles = [plt.Line2D([], [], color=colours[n], ls="", marker="s" if n[1] in baselines else
                          ("o" if n[1] == "freeze" else "^"),
                          label=(f"Always + {n[1]}" if n[1] in baselines else f"{gate_label(n[0])} / {n[1]}"))
               for n in names]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=8)
    fig.suptitle("Issued-command MAE vs mean jerk (line: Pareto front, lower-left is better)")
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    fig.savefig(os.path.join(out, "tradeoff.png"), dpi=100)
    plt.close(fig)


def closed_loop(out):
    path = os.path.join(out, "closed_loop.csv")
    if not os.path.exists(path):
        return
    rows = read(path)
    names = list(dict.fromkeys((r["gate"], r["policy"]) for r in rows))
    baselines = {b["id"] for b in results_json(out).get("baselines", [])}
    colours = {n: PALETTE[i % len(PALETTE)] for i, n in enumerate(names)}

    def name(n):
        return f"Always + {n[1]}" if n[1] in baselines else f"{gate_label(n[0])} / {n[1]}"

    # Trajectories: the clean first trial, for the compositions that decide differently.
    tpath = os.path.join(out, "closed_loop_trajectories.csv")
    traj = read(tpath) if os.path.exists(tpath) else []
    if traj:
        shown = [n for n in names if n in {("always", "freeze"), ("full", "freeze"), ("full", "blend")}
                 or n[1] in baselines]
        fig, (ax_xy, ax_err) = plt.subplots(1, 2, figsize=(13, 5))
        for n in shown:
            sel = [r for r in traj if (r["gate"], r["policy"]) == n]
            ax_xy.plot([value(r, "x") for r in sel], [value(r, "y") for r in sel], color=colours[n], lw=1.2,
                       label=name(n))
            err = [((value(r, "yaw") - value(r, "truth") + 180) % 360) - 180 for r in sel]
            ax_err.plot([int(r["step"]) / 30.0 for r in sel], err, color=colours[n], lw=0.9, label=name(n))
        sel = [r for r in traj if (r["gate"], r["policy"]) == shown[0]]
        t = [int(r["step"]) / 30.0 for r in sel]
        dist = [r["disturbed"] == "1" for r in sel]
        start = None
        for i, d in enumerate(dist + [False]):
            if d and start is None:
                start = i
            elif not d and start is not None:
                ax_err.axvspan(t[start], t[i - 1], color="grey", alpha=0.18, linewidth=0)
                start = None
        ax_xy.plot([value(sel[0], "x")], [value(sel[0], "y")], "k*", ms=12, label="start")
        ax_xy.set_xlabel("x [m]")
        ax_xy.set_ylabel("y [m]")
        ax_xy.set_aspect("equal", adjustable="datalim")
        ax_xy.set_title(f"UGV path ({results_json(out).get('closed_loop_trajectory_condition', '')}, first trial)")
        ax_xy.grid(alpha=0.3)
        ax_xy.legend(fontsize=7)
        ax_err.set_xlabel("time [s]")
        ax_err.set_ylabel("heading - true bearing [deg]")
        ax_err.set_title("Alignment error (disturbances shaded)")
        ax_err.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(out, "closed_loop_trajectories.png"), dpi=110)
        plt.close(fig)

    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    for col, (condition, symbol) in enumerate([("centroid", r"$\sigma_c$"), ("area", r"$\sigma_a$")]):
        levels = [0.0] + sorted({float(r["level"]) for r in rows if r["condition"] == condition})
        for row_i, (metric, label) in enumerate([("align_mae", "alignment MAE [deg]"),
                                                 ("yaw_rate_rms", "yaw-rate RMS [deg/s]")]):
            ax = axes[row_i][col]
            for n in names:
                ys = []
                for lv in levels:
                    cond = "clean" if lv == 0 else condition
                    hit = [r for r in rows if r["condition"] == cond and (r["gate"], r["policy"]) == n
                           and (cond == "clean" or abs(float(r["level"]) - lv) < 1e-12)]
                    ys.append(value(hit[0], metric) if hit else float("nan"))
                ax.plot(range(len(levels)), ys, marker="s" if n[1] in baselines else "o", ms=3,
                        ls=":" if n[1] in baselines else "-", color=colours[n], label=name(n))
            level_axis(ax, levels, condition, symbol)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
    axes[0][0].legend(fontsize=7, ncol=2)
    fig.suptitle("Closed loop: mean over trials (intervals in closed_loop.csv)")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "closed_loop_sweeps.png"), dpi=110)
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
        ax.plot(x, [value(r, "theta_hat") for r in sel], ".", ms=2, color="0.55", label="prediction")
        ax.plot(x, [value(r, "theta_gt") for r in sel], color="black", lw=1.2, label="ground truth")
        for i, p in enumerate(policies):  # never the prediction's grey
            ax.plot(x, [value(r, "u_" + p) for r in sel], lw=1.1, color=PALETTE[i % len(PALETTE)],
                    label=f"issued ({p})")
        title = "clean" if cond == "clean" else f"{cond} noise {float(level):g}"
        ax.set_title(f"{gate_label(series_gate)}, {title}: HOLD intervals shaded")
        ax.set_xlabel("frame")
        ax.set_ylabel("heading [deg]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, ncol=4)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "timeseries.png"), dpi=110)
    plt.close(fig)


def sources(out):
    """Issued MAE against each noise level, one column per data source (own y scale: DUT's errors are larger)."""
    path = os.path.join(out, "sources.csv")
    if not os.path.exists(path):
        return
    rows = read(path)
    names = list(dict.fromkeys(r["source"] for r in rows))
    titles = {r["source"]: r.get("source_title") or r["source"] for r in rows}
    pairs = list(dict.fromkeys((r["gate"], r["policy"]) for r in rows))
    colours = {p: PALETTE[i % len(PALETTE)] for i, p in enumerate(pairs)}
    conditions = [c for c in ("centroid", "area") if any(r["condition"] == c for r in rows)]
    if not conditions:
        return
    fig, axes = plt.subplots(len(conditions), len(names), figsize=(5.2 * len(names), 3.8 * len(conditions)),
                             squeeze=False)
    for i, condition in enumerate(conditions):
        levels = [0.0] + sorted({float(r["level"]) for r in rows if r["condition"] == condition})
        for j, name in enumerate(names):
            ax = axes[i][j]
            for pair in pairs:
                ys = []
                for lv in levels:
                    cond = "clean" if lv == 0 else condition
                    hit = [r for r in rows if r["source"] == name and r["condition"] == cond and
                           (r["gate"], r["policy"]) == pair and (cond == "clean" or abs(float(r["level"]) - lv) < 1e-12)]
                    ys.append(value(hit[0], "mae_issued") if hit else float("nan"))
                baseline = pair[1] not in ("freeze", "blend") and pair[0] == "always"
                ax.plot(range(len(levels)), ys, marker="s" if baseline else "o", ms=3, ls=":" if baseline else "-",
                        color=colours[pair], label=(f"Always + {pair[1]}" if baseline else
                                                    f"{gate_label(pair[0])} / {pair[1]}"))
            level_axis(ax, levels, condition, r"$\sigma$")
            ax.set_ylabel("issued MAE [deg]", fontsize=8)
            ax.set_title(titles.get(name, name), fontsize=10)
            ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=6, fontsize=8)
    fig.suptitle("The same protocol on each data source: issued-command MAE (mean over trials)")
    fig.tight_layout(rect=(0, 0.08, 1, 0.96))
    fig.savefig(os.path.join(out, "sources.png"), dpi=100)
    plt.close(fig)


def main(out):
    rows = read(os.path.join(out, "results.csv"))
    sweeps(out, rows)
    tradeoff(out, rows)
    calibration(out)
    timeseries(out)
    closed_loop(out)
    sources(out)


if __name__ == "__main__":
    main(sys.argv[1])
