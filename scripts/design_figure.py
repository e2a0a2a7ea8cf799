#!/usr/bin/env python3
"""The design page's figure: the layers and a detection's path through them.
  python3 scripts/design_figure.py docs/figures/design.png"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch  # noqa: E402

fig, ax = plt.subplots(figsize=(12, 6.6))
ax.set_xlim(0, 12)
ax.set_ylim(0, 6.6)
ax.axis("off")


def box(x, y, w, h, title, lines=(), color="#dbe9f6"):
    ax.add_patch(FancyBboxPatch((x, y), w, h, boxstyle="round,pad=0.03", fc=color, ec="#33475b", lw=1.2))
    ax.text(x + w / 2, y + h - 0.22, title, ha="center", va="top", fontsize=10, weight="bold")
    for i, line in enumerate(lines):
        ax.text(x + w / 2, y + h - 0.55 - 0.27 * i, line, ha="center", va="top", fontsize=8)


def arrow(x0, y0, x1, y1, text="", dy=0.12):
    ax.add_patch(FancyArrowPatch((x0, y0), (x1, y1), arrowstyle="-|>", mutation_scale=14, lw=1.3, color="#33475b"))
    if text:
        ax.text((x0 + x1) / 2, (y0 + y1) / 2 + dy, text, ha="center", fontsize=8, style="italic")


# A detection's path, left to right (the node processes).
box(0.2, 3.7, 2.2, 2.5, "UAV: camera stage", ["node/camera_stage", "source plugin (frames)", "predictor plugin", "(optional)"])
box(3.2, 3.3, 5.0, 2.9, "gate stage (node/gate_stage)", [
    "DDS reader callback -> its stream's lane",
    "worker: sample_of_detection (one adapter per wire type)",
    "core::GateCore::on_sample:",
    "validate, order, staleness, predict,",
    "DecisionEngine: proxies judge -> EXECUTE / HOLD,",
    "HOLD policy issues the command, typed reason",
    "escalation (SAFE), command + status writers",
], color="#e3f1df")
box(9.0, 3.7, 2.8, 2.5, "UGV: consumer stage", ["node/consumer_stage", "deadline -> safe behaviour", "vehicle model"])
arrow(2.4, 5.0, 3.2, 5.0, "rt/NS/detections")
arrow(8.2, 5.0, 9.0, 5.0, "rt/NS/heading_command")

# The same GateCore off the wire.
box(0.2, 1.7, 2.2, 1.3, "replay", ["io/replay: CSV, MCAP", "(node/bag_input)"], color="#f6eedb")
box(9.0, 1.7, 2.8, 1.3, "evaluation", ["evaluation: protocol,", "closed loop, DUT study"], color="#f6eedb")
arrow(2.4, 2.5, 4.2, 3.3, "on_samples")
arrow(9.0, 2.5, 7.2, 3.3, "on_judged_samples")

# The layers, bottom to top.
layers = [
    ("plugins/sdk  (confgate::sdk)", "interfaces, decision codes, ABI: what a plugin sees"),
    ("runtime/core  (confgate::core)", "loader, GateCore, DecisionEngine, configs, metrics"),
    ("runtime/presets, io, dds, ros", "the paper's gate; files; DDS; ROS 2 wire"),
    ("runtime/evaluation, node, cli", "the protocol; composed nodes; the commands"),
]
for i, (name, what) in enumerate(layers):
    y = 0.15 + 0.36 * i
    ax.add_patch(FancyBboxPatch((2.5, y), 7.0, 0.3, boxstyle="round,pad=0.01", fc="#eeeeee", ec="#888888", lw=0.8))
    ax.text(2.6, y + 0.15, name, va="center", fontsize=8, weight="bold")
    ax.text(5.4, y + 0.15, what, va="center", ha="left", fontsize=7.5)
ax.text(6.0, 1.62, "layers (each depends only on those below it)", ha="center", fontsize=8.5, style="italic")
fig.savefig(sys.argv[1], dpi=110, bbox_inches="tight")
