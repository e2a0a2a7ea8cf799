#!/usr/bin/env python3
"""`confgate sim` (geometric, vision, footage) and `confgate train/predict/replay
--predictor`, end to end. Usage: test_sim_cli.py CONFGATE_BINARY"""
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
import unittest

BINARY = sys.argv[1]


def run(*args):
    return subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def wrap(x):
    return ((x + 180.0) % 360.0) - 180.0


class SimCli(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.dir, name)

    def test_geometric_rows_columns_and_ranges(self):
        r = run("sim", "--scenario", "figure8", "--frames", 900, "--seed", 3, "--out", self.path("a.csv"))
        self.assertEqual(r.returncode, 0, r.stderr)
        got = rows(self.path("a.csv"))
        self.assertEqual(list(got[0].keys()), ["frame", "stamp", "cx", "cy", "area", "aspect_ratio", "score", "theta_gt"])
        self.assertGreater(len(got), 850)  # a few frames without a box are left out
        self.assertLessEqual(len(got), 900)
        frames = [int(x["frame"]) for x in got]
        self.assertEqual(frames, sorted(set(frames)))
        for x in got:
            self.assertTrue(0 < float(x["area"]) <= 1)
            self.assertTrue(0 <= float(x["cx"]) <= 1 and 0 <= float(x["cy"]) <= 1)
            self.assertGreater(float(x["aspect_ratio"]), 0)
            self.assertTrue(-180 <= float(x["theta_gt"]) < 180)
            self.assertAlmostEqual(float(x["stamp"]), int(x["frame"]) / 30.0, places=9)

    def test_same_seed_same_bytes(self):
        for name in ("a.csv", "b.csv"):
            self.assertEqual(run("sim", "--frames", 500, "--seed", 11, "--out", self.path(name), "-q").returncode, 0)
        with open(self.path("a.csv")) as a, open(self.path("b.csv")) as b:
            self.assertEqual(a.read(), b.read())
        run("sim", "--frames", 500, "--seed", 12, "--out", self.path("c.csv"), "-q")
        with open(self.path("a.csv")) as a, open(self.path("c.csv")) as c:
            self.assertNotEqual(a.read(), c.read())

    def test_vision_mode_agrees_with_geometry(self):
        common = ["--scenario", "loop", "--frames", 120, "--seed", 5, "--source-param", "degradations=false"]
        self.assertEqual(run("sim", *common, "--out", self.path("g.csv"), "-q").returncode, 0)
        r = run("sim", *common, "--mode", "vision", "--out", self.path("v.csv"), "--render", self.path("png"),
                "--render-every", 40)
        self.assertEqual(r.returncode, 0, r.stderr)
        g = {x["frame"]: x for x in rows(self.path("g.csv"))}
        v = rows(self.path("v.csv"))
        self.assertGreater(len(v), 110)
        for x in v:
            self.assertAlmostEqual(float(x["cx"]), float(g[x["frame"]]["cx"]), delta=0.006)  # ~4 px at 640
            self.assertAlmostEqual(float(x["area"]), float(g[x["frame"]]["area"]), delta=0.15 * float(x["area"]))
        self.assertEqual(sorted(os.listdir(self.path("png"))), ["frame_000000.png", "frame_000040.png", "frame_000080.png"])

    def test_footage_folder_video_and_bad_inputs(self):
        # Rendered frames become "footage"; the detector finds the UGV in them again.
        run("sim", "--scenario", "loop", "--frames", 30, "--mode", "vision", "--out", self.path("v.csv"),
            "--render", self.path("frames"), "-q")
        r = run("sim", "--input", self.path("frames"), "--out", self.path("f.csv"))
        self.assertEqual(r.returncode, 0, r.stderr)
        got = rows(self.path("f.csv"))
        self.assertEqual(len(got), 30)
        self.assertNotIn("theta_gt", got[0])  # footage has no ground truth
        r = run("sim", "--input", self.path("frames/frame_%06d.png"), "--out", self.path("p.csv"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(rows(self.path("p.csv"))), 30)
        os.makedirs(self.path("empty"))
        r = run("sim", "--input", self.path("empty"), "--out", self.path("e.csv"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("holds no", r.stderr)
        self.assertIn("empty", r.stderr)
        with open(self.path("frames/frame_000010.png"), "wb") as f:
            f.write(b"\x89PNG\r\n\x1a\n this is not an image")
        r = run("sim", "--input", self.path("frames"), "--out", self.path("c.csv"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("frame_000010.png", r.stderr)
        self.assertFalse(os.path.exists(self.path("c.csv")))
        r = run("sim", "--input", self.path("nothing.mp4"), "--out", self.path("n.csv"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("nothing.mp4", r.stderr)

    def test_unknown_scenario_lists_the_known_ones(self):
        r = run("sim", "--scenario", "zigzag", "--out", self.path("z.csv"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("approach_retreat", r.stderr)

    def test_train_reports_progress_and_why_it_stopped(self):
        self.assertEqual(run("sim", "--frames", 3000, "--seed", 5, "--out", self.path("s.csv"), "-q").returncode, 0)
        r = run("train", self.path("s.csv"), "--out", self.path("m.yml"), "--validation-fraction", 0.1,
                "--iterations", 1200, "--patience", 5)
        self.assertEqual(r.returncode, 0, r.stderr)
        fitted = int(re.search(r"fitting (\d+) frames, layers 4-48-48-1, up to 1200 RPROP iterations, early stopping",
                               r.stderr).group(1))
        self.assertAlmostEqual(fitted, 1500, delta=10)  # the leading half of 3000
        # Held out: every 10th block of n // 100 consecutive frames (blocks 5, 15, ...).
        block = fitted // 100
        held_out = sum(1 for i in range(fitted) if (i // block) % 10 == 5)
        rounds = re.findall(r"iteration +(\d+)  training MAE ([\d.]+) deg  held-out MAE ([\d.]+) deg", r.stderr)
        self.assertEqual([int(i) for i, _, _ in rounds], [500, 1000, 1200])  # rounds of 500, the last cut to the limit
        best = min(rounds, key=lambda x: float(x[2]))
        self.assertIn("stopped after 1200 iterations: the iteration limit was reached", r.stderr)
        self.assertIn(f"kept the weights of iteration {best[0]} (held-out MAE {best[2]} deg on {held_out} frames)", r.stderr)
        self.assertNotIn("iteration", r.stdout)  # progress goes to standard error only
        # -q: nothing at all
        r = run("train", self.path("s.csv"), "--out", self.path("q.yml"), "--iterations", 50, "-q")
        self.assertEqual((r.returncode, r.stdout, r.stderr), (0, "", ""))
        r = run("train", self.path("s.csv"), "--out", self.path("x.yml"), "--validation-fraction", 0.9)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--validation-fraction", r.stderr)

    def test_train_predict_replay_chain(self):
        self.assertEqual(run("sim", "--frames", 3000, "--seed", 4, "--out", self.path("s.csv"), "-q").returncode, 0)
        r = run("train", self.path("s.csv"), "--out", self.path("m.yml"), "--iterations", 3000)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("test part", r.stdout)
        r = run("predict", self.path("s.csv"), "--predictor", "ann", "--model", self.path("m.yml"), "--out",
                self.path("p.csv"))
        self.assertEqual(r.returncode, 0, r.stderr)
        p = rows(self.path("p.csv"))
        self.assertEqual(list(p[0].keys())[-1], "theta_hat")
        mae = sum(abs(wrap(float(x["theta_hat"]) - float(x["theta_gt"]))) for x in p) / len(p)
        self.assertLess(mae, 1.0)
        # replay --predictor gives the same decisions as replaying the predicted file
        a = run("replay", self.path("p.csv"), "--metrics", self.path("a.json"), "-q")
        b = run("replay", self.path("s.csv"), "--predictor", "ann", "--model", self.path("m.yml"), "--metrics",
                self.path("b.json"), "-q")
        self.assertEqual(a.returncode, 0, a.stderr)
        self.assertEqual(b.returncode, 0, b.stderr)
        with open(self.path("a.json")) as fa, open(self.path("b.json")) as fb:
            self.assertEqual(fa.read(), fb.read())
        # pinhole needs no model
        r = run("replay", self.path("s.csv"), "--predictor", "pinhole", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        # a model file that is not one
        with open(self.path("bad.yml"), "w") as f:
            f.write("%YAML:1.0\n---\nkind: other\n")
        r = run("predict", self.path("s.csv"), "--predictor", "ann", "--model", self.path("bad.yml"), "--out",
                self.path("x.csv"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("bad.yml", r.stderr)

    def test_default_dataset_ann_accuracy(self):
        # The embedded default: ANN trained on the first half; its test half must stay <= 0.5 deg MAE.
        r = run("replay", "--out", self.path("d.csv"), "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        d = rows(self.path("d.csv"))
        self.assertGreaterEqual(len(d), 10000)
        test = d[len(d) // 2:]
        mae = sum(abs(wrap(float(x["theta_hat"]) - float(x["theta_gt"]))) for x in test) / len(test)
        self.assertLessEqual(mae, 0.5)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
