#!/usr/bin/env python3
"""The evaluation protocol written the way a researcher would in NumPy/pandas:
the peer that `bench/bench_eval.py` times `confgate eval` against.

Same data, same ANN weights (read from the model file), same split, the same
16x16 calibration grid and max_exec rule, the same 11 noise levels x N trials,
4 gates x {freeze, blend}. Vectorised where NumPy makes it natural (the ANN,
noise, the rolling std through pandas, gating, freeze via forward fill); the
bounded blend is a recurrence, so it is a Python loop.
Usage: eval_numpy_peer.py DATA.csv MODEL.yml TRIALS SEED"""
import math
import sys
import time

import numpy as np
import pandas as pd
import yaml

K, ALPHA, RHO, MAX_HOLD = 5, 0.1, 0.3, 15
CENTROID = [0.001, 0.002, 0.005, 0.01, 0.015, 0.02]
AREA = [0.02, 0.04, 0.06, 0.08, 0.10]


def load_ann(path):
    text = open(path).read().replace("%YAML:1.0", "%YAML 1.1", 1)
    doc = yaml.safe_load(text)
    ann = doc["ann"]
    sizes = ann["layer_sizes"]
    w_in = np.array(ann["input_scale"], dtype=float).reshape(-1, 2)
    w_out = np.array(ann["output_scale"], dtype=float).reshape(-1, 2)
    layers = []
    for i, w in enumerate(ann["weights"]):
        layers.append(np.array(w, dtype=float).reshape(sizes[i] + 1, sizes[i + 1]))
    return w_in, layers, w_out, float(doc["centre_deg"]), float(doc["activation_alpha"]), float(doc["activation_beta"])


def predict(model, x):
    w_in, layers, w_out, centre, a, b = model
    h = x * w_in[:, 0] + w_in[:, 1]
    for w in layers:
        s = h @ w[:-1] + w[-1]
        # OpenCV's SIGMOID_SYM, b (1 - e^{-as}) / (1 + e^{-as}), written as b tanh(as/2):
        # the quotient overflows to inf/inf = NaN for a saturated neuron.
        h = b * np.tanh(a * s / 2.0)
    y = h[:, 0] * w_out[0, 0] + w_out[0, 1] + centre
    return (y + 180.0) % 360.0 - 180.0


def wrap(x):
    return (x + 180.0) % 360.0 - 180.0


def issued(p, ok, policy):
    u = np.empty_like(p)
    if policy == "freeze":
        s = pd.Series(np.where(ok, p, np.nan))
        s.iloc[0] = p[0]
        return s.ffill().to_numpy()
    h = 0
    for t in range(len(p)):
        if t == 0 or ok[t]:
            h = 0 if ok[t] else h + 1
            u[t] = wrap(p[t])
        else:
            h += 1
            b = ALPHA if h <= MAX_HOLD else RHO
            u[t] = wrap(u[t - 1] + b * wrap(p[t] - u[t - 1]))
    return u


def metrics(g, p, u, ok):
    err = np.abs(wrap(g - p))
    jerk = np.abs(wrap(u[2:] - u[1:-1]) - wrap(u[1:-1] - u[:-2]))
    return {"exec_frac": ok.mean(), "mae_exec": err[ok].mean() if ok.any() else float("nan"),
            "mae_issued": np.abs(wrap(g - u)).mean(), "mean_jerk": jerk.mean()}


def gates(area, sigma, tau_area, tau_sigma):
    a = area >= tau_area
    s = sigma <= tau_sigma  # NaN (not ready) compares False
    return {"always": np.ones_like(a), "area": a, "stability": s, "full": a & s}


def main(data, model_path, trials, seed):
    start = time.perf_counter()
    df = pd.read_csv(data)
    model = load_ann(model_path)
    n_cal = len(df) // 2
    cal, test = df.iloc[:n_cal].reset_index(drop=True), df.iloc[n_cal:].reset_index(drop=True)
    feats = ["cx", "cy", "area", "aspect_ratio"]

    # Calibration: grid of quantiles, full gate with freeze, max_exec rule.
    p_cal = predict(model, cal[feats].to_numpy())
    sig_cal = pd.Series(p_cal).rolling(K).std(ddof=0).to_numpy()
    g_cal = cal["theta_gt"].to_numpy()
    always = metrics(g_cal, p_cal, issued(p_cal, np.ones(n_cal, bool), "freeze"), np.ones(n_cal, bool))["mae_exec"]
    areas = np.unique(np.quantile(cal["area"], np.linspace(0, 0.3, 16), method="nearest"))
    sigmas = np.unique(np.nanquantile(sig_cal, np.linspace(0.5, 1.0, 16), method="nearest"))
    points = []
    for ta in areas:
        for ts in sigmas:
            ok = gates(cal["area"].to_numpy(), sig_cal, ta, ts)["full"]
            m = metrics(g_cal, p_cal, issued(p_cal, ok, "freeze"), ok)
            points.append((ta, ts, m["exec_frac"], m["mae_exec"], m["mean_jerk"]))
    pts = pd.DataFrame(points, columns=["ta", "ts", "e", "m", "j"]).dropna()
    front = [r for r in pts.itertuples() if not ((pts.e >= r.e) & (pts.m <= r.m) & (pts.j <= r.j) &
                                                 ((pts.e > r.e) | (pts.m < r.m) | (pts.j < r.j))).any()]
    ok_front = [r for r in front if r.m <= 0.95 * always]
    best = max(ok_front, key=lambda r: (r.e, -r.m)) if ok_front else min(front, key=lambda r: r.m)
    tau_area, tau_sigma = best.ta, best.ts

    rng = np.random.default_rng(seed)
    g = test["theta_gt"].to_numpy()
    x0 = test[feats].to_numpy()
    rows = []
    conditions = [("clean", 0.0, 1)] + [("centroid", s, trials) for s in CENTROID] + [("area", s, trials) for s in AREA]
    for cond, level, n in conditions:
        for _ in range(n):
            x = x0.copy()
            if cond == "centroid":
                x[:, 0] += rng.normal(0, level, len(x))
                x[:, 1] += rng.normal(0, level, len(x))
            elif cond == "area":
                x[:, 2] = np.clip(x[:, 2] * (1 + rng.normal(0, level, len(x))), 1e-12, 1)
            p = predict(model, x)
            sigma = pd.Series(p).rolling(K).std(ddof=0).to_numpy()
            for gate, ok in gates(x[:, 2], sigma, tau_area, tau_sigma).items():
                for policy in ["freeze", "blend"]:
                    rows.append({"condition": cond, "level": level, "gate": gate, "policy": policy,
                                 **metrics(g, p, issued(p, ok, policy), ok)})
    results = pd.DataFrame(rows).groupby(["condition", "level", "gate", "policy"]).mean().reset_index()
    elapsed = time.perf_counter() - start
    print(f"tau_area={tau_area:.6g} tau_sigma={tau_sigma:.6g}")
    clean = results[(results.condition == "clean") & (results.gate == "full") & (results.policy == "blend")].iloc[0]
    print(f"clean full blend: exec_frac={clean.exec_frac:.6f} mae_exec={clean.mae_exec:.6f} "
          f"mae_issued={clean.mae_issued:.6f} mean_jerk={clean.mean_jerk:.6f}")
    print(f"seconds={elapsed:.3f}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
