#!/usr/bin/env python3
"""Writes examples/data/sample_sequence.csv: a seeded synthetic sequence in the
replay CSV layout, standing in for a recorded UAV view of a slowly driving UGV
until the simulator front end provides the embedded dataset.

Model (per frame, 30 Hz): the UGV's distance from the camera oscillates, so the
normalised box area follows 0.3 / d^2; ground-truth heading turns slowly and
crosses the +-180 seam; the prediction is ground truth plus noise that grows
as the box shrinks. Scripted episodes make the proxies matter: occlusions
(area drops, noisier prediction) and detector-jitter bursts (large noise).
Standard library only, so it runs anywhere: python3 scripts/make_sample_sequence.py
"""
import math
import random
import sys


def wrap(x):
    return ((x + 180.0) % 360.0) - 180.0


def main(path="examples/data/sample_sequence.csv", frames=3000, seed=7):
    rng = random.Random(seed)
    occlusions = [(rng.randrange(100, frames - 60), rng.randrange(10, 40)) for _ in range(8)]
    jitters = [(rng.randrange(100, frames - 30), rng.randrange(5, 20)) for _ in range(10)]
    with open(path, "w") as out:
        out.write("frame,stamp,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n")
        for t in range(1, frames + 1):
            d = 2.2 + 1.1 * math.sin(2 * math.pi * t / 900.0)
            area = 0.3 / (d * d)
            noise = 0.05 + 0.0025 / area
            if any(s <= t < s + n for s, n in occlusions):
                area *= 0.45
                noise *= 3.0
            if any(s <= t < s + n for s, n in jitters):
                noise = 1.2
            area = min(1.0, max(1e-4, area * (1.0 + rng.gauss(0.0, 0.02))))
            gt = wrap(150.0 + 0.03 * t + 10.0 * math.sin(2 * math.pi * t / 1200.0))
            pred = wrap(gt + rng.gauss(0.0, noise))
            cx = 0.5 + 0.2 * math.sin(2 * math.pi * t / 700.0) + rng.gauss(0.0, 0.002)
            cy = 0.55 + 0.1 * math.cos(2 * math.pi * t / 500.0) + rng.gauss(0.0, 0.002)
            aspect = 1.0 + 0.4 * math.sin(math.radians(gt))
            out.write(f"{t},{t / 30.0:.6f},{cx:.6f},{cy:.6f},{area:.6f},{aspect:.6f},{pred:.6f},{gt:.6f}\n")


if __name__ == "__main__":
    main(*sys.argv[1:2])
