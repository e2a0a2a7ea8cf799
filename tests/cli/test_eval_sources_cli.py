#!/usr/bin/env python3
"""`confgate eval` on more data sources (vision mode, DUT) beside the primary
data: disjoint training, caching, and the side-by-side report.
Usage: test_eval_sources_cli.py CONFGATE_BINARY DUT_DIR"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

BINARY, DUT = sys.argv[1], os.path.abspath(sys.argv[2])
DUT_VEHICLE_FRAMES = 16581  # the dataset's README: every vehicle-frame of its 23 clips


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def config(directory, cache, **vision):
    settings = {"frames": 600, "training_frames": 1200, **vision}
    path = os.path.join(directory, "experiment.yaml")
    with open(path, "w") as f:
        f.write("experiment:\n  trials: 3\n  closed_loop: {trials: 1}\n  training_iterations: 300\n"
                f"  vision: {json.dumps(settings)}\n  dut: {DUT}\n  cache: {cache}\n")
    return path


def run(*args):
    return subprocess.run([BINARY, "eval", "--no-figures", *map(str, args)], capture_output=True, text=True)


def cache_entries(cache, prefix):
    return sorted(e for e in os.listdir(cache) if e.startswith(prefix + "-") and ".building" not in e)


def fingerprint(row):
    return tuple(row[k] for k in ("cx", "cy", "area", "aspect_ratio", "theta_gt"))


class Sources(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.cache = os.path.join(cls.tmp.name, "cache")
        cls.config = config(cls.tmp.name, cls.cache)
        cls.out = os.path.join(cls.tmp.name, "out")
        cls.first = run("--config", cls.config, "--out", cls.out)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def entry(self, prefix):
        entries = cache_entries(self.cache, prefix)
        self.assertEqual(len(entries), 1, entries)
        return os.path.join(self.cache, entries[0])

    def test_every_source_is_evaluated_and_compared(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        for sub in ("", "vision", "dut"):
            for name in ("results.csv", "results.json", "report.md"):
                self.assertTrue(os.path.getsize(os.path.join(self.out, sub, name)) > 0, (sub, name))
        table = open(os.path.join(self.out, "sources.md")).read()
        for title in ("sim geometric", "sim vision (rendered + detected)", "DUT (real drone-view tracks)"):
            self.assertIn(title, table)
        self.assertIn("## The paper's claims", table)
        # sources.csv repeats every source's results.csv rows, value for value.
        side = rows(os.path.join(self.out, "sources.csv"))
        for source, sub in (("primary", ""), ("vision", "vision"), ("dut", "dut")):
            own = rows(os.path.join(self.out, sub, "results.csv"))
            mine = [r for r in side if r["source"] == source]
            self.assertEqual(len(mine), len(own), source)
            for a, b in zip(mine, own):
                for k in ("condition", "level", "gate", "policy", "exec_frac", "mae_issued", "mean_jerk"):
                    self.assertEqual(a[k], b[k], (source, k))
        # The recorded and the re-rendered sources cannot be steered: said, not silently skipped.
        self.assertIn("recorded tracks cannot be steered", table)
        self.assertFalse(os.path.exists(os.path.join(self.out, "dut", "closed_loop.csv")))

    def test_the_dut_heading_table_meets_its_targets_on_clips_never_trained_on(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        got = {(r["family"], r["corner_noise_px"]): r for r in rows(os.path.join(self.out, "dut", "headings.csv"))
               if r["split"] == "test" and r["chosen"] == "1"}
        f = lambda family, noise, key: float(got[(family, noise)][key])
        self.assertGreater(f("ann (paper, 4 features)", "0", "mae_moving"), 30)  # the paper's features alone
        self.assertLessEqual(f("motion", "0", "mae_moving"), 8.0)  # axis-aligned boxes plus track motion
        self.assertLessEqual(f("oriented", "2", "mae_moving"), 3.0)  # oriented boxes, 2 px on each corner
        for gate, target in (("gate: motion + uncertainty", 4.0), ("gate: fusion motion+oriented + uncertainty", 2.5)):
            self.assertGreaterEqual(f(gate, "0", "executed_moving"), 0.70, gate)
            self.assertLessEqual(f(gate, "0", "mae_moving"), target, gate)
        # Standing vehicles: motion cannot know, and holds (NO_HEADING) instead of guessing.
        self.assertLess(f("motion", "0", "standing_executed"), 0.5)
        self.assertIn("heading by predictor family", open(os.path.join(self.out, "sources.md")).read())

    def test_on_real_tracks_a_gate_beats_every_filter_on_outlier_bursts_and_occlusion(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        failures = rows(os.path.join(self.out, "dut", "failures.csv"))
        kinds = {r["failure"] for r in failures}
        self.assertEqual(kinds, {"outlier_burst", "flip", "dropout", "occlusion"})
        for kind in kinds:
            mine = [r for r in failures if r["failure"] == kind]
            gates = [r for r in mine if r["gated"] == "1"]
            baselines = [r for r in mine if r["gated"] == "0"]
            self.assertEqual(len(baselines), 1 + 16 + 16 + 14)  # always, then every value of ema, rate_limit, median
            best = lambda rs: min(rs, key=lambda r: float(r["p95_issued_moving"]))  # noqa: E731
            gate, base = best(gates), best(baselines)
            always = next(r for r in mine if r["composition"] == "always")
            if kind in ("outlier_burst", "occlusion"):
                # Intervals apart, although the baseline's grid value was chosen on these very clips.
                self.assertLess(float(gate["p95_ci_hi"]), float(base["p95_ci_lo"]), (kind, gate, base))
            if kind == "flip":
                self.assertLess(float(gate["p95_issued_moving"]), float(always["p95_issued_moving"]) / 5)
        self.assertIn("## Failure models on the test clips", open(os.path.join(self.out, "dut", "headings.md")).read())

    def test_training_rows_are_disjoint_from_calibration_and_test(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        for sub in ("vision", "dut"):
            training = json.load(open(os.path.join(self.out, sub, "results.json")))["training"]
            self.assertTrue(training["known"], sub)
            self.assertGreater(training["rows"], 0)
            self.assertEqual(training["calibration_rows_in_training"], 0, sub)
            self.assertEqual(training["test_rows_in_training"], 0, sub)
        # Independently of the fingerprints eval uses: the files themselves.
        vision = self.entry("vision")
        train, data = rows(os.path.join(vision, "training.csv")), rows(os.path.join(vision, "data.csv"))
        self.assertFalse({fingerprint(r) for r in train} & {fingerprint(r) for r in data})
        self.assertGreater(len(train), 1000)  # frames without a box are left out: most have one
        self.assertGreater(len(data), 500)
        dut = self.entry("dut")
        train, data = rows(os.path.join(dut, "training.csv")), rows(os.path.join(dut, "data.csv"))
        clips = lambda rs: {r["stream"].split("/")[0] for r in rs}  # noqa: E731
        self.assertFalse(clips(train) & clips(data))
        # No vehicle-frame lost: the two parts hold the whole dataset.
        self.assertEqual(len(train) + len(data), DUT_VEHICLE_FRAMES)
        # The rule, worked out here: per location, the 2nd, 4th, ... clip by name trains.
        names = sorted(f[:-len("_traj_veh.csv")] for f in os.listdir(os.path.join(DUT, "trajectories")))
        expected, seen = set(), {}
        for n in names:
            loc = n.rsplit("_", 1)[0]
            seen[loc] = seen.get(loc, 0) + 1
            if seen[loc] % 2 == 0:
                expected.add(n)
        self.assertEqual(clips(train), expected)
        self.assertEqual(clips(data), set(names) - expected)
        # One stream per clip and vehicle.
        self.assertEqual(json.load(open(os.path.join(self.out, "dut", "results.json")))["streams"],
                         len({r["stream"] for r in data}))

    def test_a_rerun_comes_from_the_cache_with_the_same_results(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        vision, dut = self.entry("vision"), self.entry("dut")
        stamps = {p: os.path.getmtime(os.path.join(p, "model.yml")) for p in (vision, dut)}
        out = os.path.join(self.tmp.name, "again")
        again = run("--config", self.config, "--out", out)
        self.assertEqual(again.returncode, 0, again.stderr)
        self.assertIn("vision: from the cache", again.stderr)
        self.assertIn("dut: from the cache", again.stderr)
        for p, t in stamps.items():
            self.assertEqual(os.path.getmtime(os.path.join(p, "model.yml")), t)
        for sub in ("vision", "dut"):
            self.assertEqual(open(os.path.join(self.out, sub, "results.csv")).read(),
                             open(os.path.join(out, sub, "results.csv")).read(), sub)

    def test_another_setting_is_another_cache_entry(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        before = cache_entries(self.cache, "vision")
        directory = os.path.join(self.tmp.name, "other")
        os.makedirs(directory)
        result = run("--config", config(directory, self.cache, frames=500), "--out", os.path.join(directory, "out"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("vision: rendering", result.stderr)
        self.assertIn("dut: from the cache", result.stderr)
        added = sorted(set(cache_entries(self.cache, "vision")) - set(before))
        self.assertEqual(len(added), 1, added)
        self.assertIn("frames=500 ", open(os.path.join(self.cache, added[0], "key.txt")).read())
        shutil.rmtree(os.path.join(self.cache, added[0]))  # the other tests expect setUpClass's entry alone

    def test_a_run_without_sources_removes_an_old_comparison(self):
        self.assertEqual(self.first.returncode, 0, self.first.stderr)
        out = os.path.join(self.tmp.name, "plain")
        os.makedirs(out)
        with open(os.path.join(out, "sources.md"), "w") as f:
            f.write("stale\n")
        result = run("--out", out, "--trials", "2", "--no-closed-loop")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "sources.md")))

    def test_bad_source_settings_are_named(self):
        directory = os.path.join(self.tmp.name, "bad")
        os.makedirs(directory, exist_ok=True)
        path = os.path.join(directory, "same_seed.yaml")
        with open(path, "w") as f:
            f.write("experiment:\n  vision: {seed: 4, training_seed: 4}\n")
        result = run("--config", path, "--out", os.path.join(directory, "out"))
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertIn("experiment.vision", result.stderr)
        self.assertIn("training_seed must differ", result.stderr)
        path = os.path.join(directory, "pinhole.yaml")
        with open(path, "w") as f:
            f.write("experiment:\n  predictor: {name: pinhole}\n  vision: true\n")
        result = run("--config", path, "--out", os.path.join(directory, "out"))
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("must be ann", result.stderr)
        result = run("--dut", os.path.join(directory, "missing"), "--out", os.path.join(directory, "out"))
        self.assertNotEqual(result.returncode, 0)
        self.assertIn("--dut", result.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
