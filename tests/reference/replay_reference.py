"""A deliberately plain re-implementation of the paper's decision layer and
metrics, written from the equations without looking at the C++ code paths:
exact rational arithmetic (statistics.pstdev) for the rolling std, Python's
floored % for wrap. Used to cross-check `confgate replay`."""
import csv
import math
import statistics


def wrap(x):
    return ((x + 180.0) % 360.0) - 180.0


def err(x, y):
    return abs(wrap(x - y))


def replay(rows, gate, policy, tau_area=0.025583, tau_sigma=0.256323, k=5, alpha=0.1, rho=0.3, max_hold=15):
    """rows: list of dicts with area, theta_hat. Returns (actions, holds, u, sigmas)."""
    actions, holds, commands, sigmas = [], [], [], []
    h = 0
    for t, row in enumerate(rows):
        p, a = row["theta_hat"], row["area"]
        sigma = None
        if t + 1 >= k:
            window = [rows[t - j]["theta_hat"] for j in range(k)]
            # unroll the window around the newest prediction, then the paper's std
            sigma = statistics.pstdev([p + wrap(w - p) for w in window])
        area_ok = a >= tau_area
        stab_ok = sigma is not None and sigma <= tau_sigma
        ok = {"always": True, "area": area_ok, "stability": stab_ok, "full": area_ok and stab_ok}[gate]
        h = 0 if ok else h + 1
        if t == 0:
            u = wrap(p)
        elif ok:
            u = wrap(p)
        elif policy == "freeze":
            u = commands[-1]
        else:
            b = alpha if h <= max_hold else rho
            u = wrap(commands[-1] + b * wrap(p - commands[-1]))
        actions.append("EXECUTE" if ok else "HOLD")
        holds.append(h)
        commands.append(u)
        sigmas.append(sigma)
    return actions, holds, commands, sigmas


def metrics(rows, actions, commands):
    T = len(rows)
    g = [r["theta_gt"] for r in rows]
    p = [r["theta_hat"] for r in rows]
    ex = [i for i in range(T) if actions[i] == "EXECUTE"]
    jerk = [abs(wrap(commands[t] - commands[t - 1]) - wrap(commands[t - 1] - commands[t - 2])) for t in range(2, T)]
    return {
        "frames": T,
        "exec_frac": len(ex) / T,
        "mae_exec": sum(err(g[i], p[i]) for i in ex) / len(ex) if ex else None,
        "mae_issued": sum(err(g[i], commands[i]) for i in range(T)) / T,
        "mean_jerk": sum(jerk) / len(jerk) if jerk else None,
        "mae_pred": sum(err(g[i], p[i]) for i in range(T)) / T,
        "rmse_pred": math.sqrt(sum(err(g[i], p[i]) ** 2 for i in range(T)) / T),
    }


def read(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items() if k in ("area", "theta_hat", "theta_gt")} for r in csv.DictReader(f)]
