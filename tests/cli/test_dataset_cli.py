#!/usr/bin/env python3
"""`confgate dataset import-dut` on every real clip in ../shared/datasets/dut.
Usage: test_dataset_cli.py CONFGATE_BINARY DUT_DIR"""
import csv
import math
import os
import statistics
import subprocess
import sys
import tempfile
import unittest

BINARY, DUT = sys.argv[1], sys.argv[2]


def wrap(x):
    return ((x + 180.0) % 360.0) - 180.0


class DutImport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.out = cls.tmp.name
        cls.result = subprocess.run([BINARY, "dataset", "import-dut", DUT, "--out", cls.out], capture_output=True, text=True)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_clip_imported_with_all_rows(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        with open(os.path.join(DUT, "frames.csv")) as f:
            clips = {r["clip"]: r for r in csv.DictReader(f)}
        traj = sorted(n[:-len("_traj_veh.csv")] for n in os.listdir(os.path.join(DUT, "trajectories")))
        self.assertEqual(sorted(n[:-4] for n in os.listdir(self.out)), traj)
        skipped = {line.split()[0]: int(line.split()[4]) for line in self.result.stdout.splitlines()[1:-1]}
        total = 0
        for clip in traj:
            with open(os.path.join(DUT, "trajectories", clip + "_traj_veh.csv")) as f:
                raw = list(csv.DictReader(f))
            with open(os.path.join(self.out, clip + ".csv")) as f:
                got = list(csv.DictReader(f))
            self.assertEqual(len(got) + skipped[clip], len(raw), clip)
            self.assertEqual({r["stream"] for r in got}, {"veh" + r["id"] for r in raw}, clip)
            fps = float(clips[clip]["fps"])
            for r in got:
                self.assertTrue(0 < float(r["cx"]) < 1 and 0 < float(r["cy"]) < 1, clip)
                self.assertTrue(0 < float(r["area"]) <= 1, clip)
                self.assertGreater(float(r["aspect_ratio"]), 0)
                self.assertTrue(-180 <= float(r["theta_gt"]) < 180)
                self.assertAlmostEqual(float(r["stamp"]), int(r["frame"]) / fps, places=9)
            total += len(got)
        self.assertGreater(total, 16000)

    def test_box_and_heading_of_a_known_row(self):
        # intersection_01, vehicle 0, frame 22, computed by hand from the raw corners and psi_est.
        with open(os.path.join(self.out, "intersection_01.csv")) as f:
            row = next(r for r in csv.DictReader(f) if r["stream"] == "veh0" and r["frame"] == "22")
        xs = [365.0008544921875, 328.016845703125, 335.0047912597656, 374.9975891113281]
        ys = [160.96978759765625, 157.97499084472656, 39.99794387817383, 46.99760818481445]
        w, h = 757.0, 677.0
        self.assertAlmostEqual(float(row["cx"]), (min(xs) + max(xs)) / 2 / w, places=12)
        self.assertAlmostEqual(float(row["cy"]), (min(ys) + max(ys)) / 2 / h, places=12)
        self.assertAlmostEqual(float(row["area"]), (max(xs) - min(xs)) * (max(ys) - min(ys)) / (w * h), places=12)
        self.assertAlmostEqual(float(row["aspect_ratio"]), (max(ys) - min(ys)) / (max(xs) - min(xs)), places=12)
        self.assertAlmostEqual(float(row["theta_gt"]), math.degrees(1.6438917205750274), places=9)
        # The oriented box: rear midpoint -> front midpoint is its long axis, undirected into [-90, 90).
        fx, fy = (xs[0] + xs[1]) / 2, (ys[0] + ys[1]) / 2
        bx, by = (xs[2] + xs[3]) / 2, (ys[2] + ys[3]) / 2
        axis = math.degrees(math.atan2(fy - by, fx - bx))
        self.assertAlmostEqual(float(row["box_angle"]), (axis + 90) % 180 - 90, places=9)
        side = (math.hypot(xs[0] - xs[1], ys[0] - ys[1]) + math.hypot(xs[3] - xs[2], ys[3] - ys[2])) / 2
        self.assertAlmostEqual(float(row["box_elongation"]), math.hypot(fx - bx, fy - by) / side, places=9)
        self.assertTrue(math.isfinite(float(row["speed_gt"])))  # the EKF's vel_est

    def test_heading_agrees_with_the_corners(self):
        with open(os.path.join(DUT, "trajectories", "intersection_01_traj_veh.csv")) as f:
            raw = {(r["id"], r["frame"]): r for r in csv.DictReader(f)}
        with open(os.path.join(self.out, "intersection_01.csv")) as f:
            got = list(csv.DictReader(f))
        diffs = []
        for r in got:
            c = raw[(r["stream"][3:], r["frame"])]
            fx, fy = (float(c["x_fl"]) + float(c["x_fr"])) / 2, (float(c["y_fl"]) + float(c["y_fr"])) / 2
            bx, by = (float(c["x_rr"]) + float(c["x_rl"])) / 2, (float(c["y_rr"]) + float(c["y_rl"])) / 2
            diffs.append(abs(wrap(math.degrees(math.atan2(fy - by, fx - bx)) - float(r["theta_gt"]))))
        self.assertLess(statistics.median(diffs), 2.0)

    def test_imported_clip_replays(self):
        clip = os.path.join(self.out, "intersection_01.csv")
        model = os.path.join(self.out, "..", os.path.basename(self.out) + "_m.yml")
        r = subprocess.run([BINARY, "train", clip, "--out", model, "--iterations", "500", "-q"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        r = subprocess.run([BINARY, "replay", clip, "--predictor", "ann", "--model", model], capture_output=True, text=True)
        os.remove(model)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("veh0", r.stdout)  # one stream per vehicle

    def replay_decisions(self, name, predictor, *extra):
        clip = os.path.join(self.out, name + ".csv")
        out = os.path.join(self.out, "..", os.path.basename(self.out) + "_" + predictor + ".csv")
        with open(os.path.join(DUT, "frames.csv")) as f:
            info = next(r for r in csv.DictReader(f) if r["clip"] == name)
        metres = str(1 / float(info["px_per_m"]))  # the homography's unit: the metre
        r = subprocess.run([BINARY, "replay", clip, "--predictor", predictor, "--param",
                            "image_width=" + info["width_px"], "--param", "image_height=" + info["height_px"],
                            "--param", f"homography={metres} 0 0 0 {metres} 0 0 0 1", "--out", out, "-q", *extra],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            decisions = list(csv.DictReader(f))
        os.remove(out)
        with open(clip) as f:
            speed = {(r["stream"], r["frame"]): float(r["speed_gt"]) for r in csv.DictReader(f)}
        return decisions, speed

    def test_the_motion_predictor_heads_moving_vehicles_and_holds_without_a_heading(self):
        decisions, speed = self.replay_decisions("roundabout_01", "motion", "--gate", "always")
        moving = [abs(wrap(float(d["theta_hat"]) - float(d["theta_gt"]))) for d in decisions
                  if d["action"] == "EXECUTE" and speed[(d["stream"], d["frame"])] >= 1.0]
        self.assertGreater(len(moving), 150)
        self.assertLess(statistics.mean(moving), 4.0)  # 2.4 deg; the paper's ANN is ~60 deg off on these clips
        # Every frame without a heading holds with a typed reason and no prediction.
        for d in decisions:
            if d["action"] != "EXECUTE":
                self.assertIn(d["reason"], ("NO_HEADING", "NO_COMMAND_YET"), d)
                self.assertEqual(d["theta_hat"], "", d)

    def test_a_gate_on_the_predictors_own_sigma_executes_only_sure_oriented_headings(self):
        with tempfile.TemporaryDirectory() as d:
            config = os.path.join(d, "gate.yaml")
            with open(config, "w") as f:
                f.write("gate:\n  proxies: [sure]\n  sure: {plugin: confgate/UncertaintyProxy, max_sigma: 2.5}\n"
                        "  hold_policy: {plugin: confgate/FreezeHold}\n")
            decisions, speed = self.replay_decisions("intersection_01", "oriented", "--config", config)
        executed = [abs(wrap(float(r["theta_hat"]) - float(r["theta_gt"]))) for r in decisions
                    if r["action"] == "EXECUTE"]
        self.assertGreater(len(executed), 200)
        self.assertLess(statistics.mean(executed), 2.5)
        reasons = {r["reason"] for r in decisions}
        self.assertLessEqual(reasons, {"EXECUTED", "NO_HEADING", "NO_COMMAND_YET", "PROXY_FAILED"})

    def test_missing_layout_is_named(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([BINARY, "dataset", "import-dut", d, "--out", os.path.join(d, "o")], capture_output=True,
                               text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("trajectories", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
