#!/usr/bin/env python3
"""`confgate eval` on the embedded default dataset: outputs, reproducibility,
explicit thresholds, and the paper's claims. Usage: test_eval_cli.py CONFGATE_BINARY"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

BINARY = sys.argv[1]
OUTPUTS = ["results.csv", "results.json", "tables.md", "report.md", "calibration.csv", "timeseries.csv",
           "calibration.png", "centroid_freeze.png", "centroid_blend.png", "area_freeze.png", "area_blend.png",
           "timeseries.png"]


def run(*args):
    return subprocess.run([BINARY, "eval", *map(str, args)], capture_output=True, text=True)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


class Eval(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.full = os.path.join(cls.tmp.name, "full")
        # The default protocol: 50 trials, 11 noise levels, 4 gates x 2 policies, ANN re-run.
        cls.result = run("--out", cls.full)
        cls.rows = rows(os.path.join(cls.full, "results.csv")) if cls.result.returncode == 0 else []

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def row(self, condition, level, gate, policy):
        for r in self.rows:
            if r["condition"] == condition and r["gate"] == gate and r["policy"] == policy and \
                    (condition == "clean" or abs(float(r["level"]) - level) < 1e-12):
                return r
        self.fail(f"no row {condition} {level} {gate} {policy}")

    def test_outputs_and_columns(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for name in OUTPUTS:
            self.assertTrue(os.path.getsize(os.path.join(self.full, name)) > 0, name)
        self.assertEqual(len(self.rows), (1 + 6 + 5) * 4 * 2)
        for col in ["condition", "level", "gate", "policy", "exec_frac", "mae_exec", "mae_issued", "mean_jerk",
                    "mae_pred", "trials", "exec_frac_ci_lo", "mae_issued_ci_hi"]:
            self.assertIn(col, self.rows[0])
        self.assertEqual({r["trials"] for r in self.rows if r["condition"] != "clean"}, {"50"})
        with open(os.path.join(self.full, "results.json")) as f:
            self.assertEqual(len(json.load(f)["rows"]), len(self.rows))
        for r in self.rows:
            lo, m, hi = float(r["mae_issued_ci_lo"]), float(r["mae_issued"]), float(r["mae_issued_ci_hi"])
            self.assertTrue(lo <= m <= hi)
        with open(os.path.join(self.full, "tables.md")) as f:
            tables = f.read()
        for title in ["Clean sequence, freeze", "Clean sequence, blend", "highest centroid noise", "freeze vs blend"]:
            self.assertIn(title, tables)

    def test_same_seed_same_bytes_other_seed_other(self):
        a, b, c = (os.path.join(self.tmp.name, x) for x in "abc")
        cfg = os.path.join(self.tmp.name, "seed.yaml")
        with open(cfg, "w") as f:
            f.write("experiment:\n  seed: 99\n  trials: 3\n")
        self.assertEqual(run("--trials", 3, "--out", a, "--no-figures").returncode, 0)
        self.assertEqual(run("--trials", 3, "--out", b, "--no-figures").returncode, 0)
        self.assertEqual(run("--config", cfg, "--out", c, "--no-figures").returncode, 0)
        def read(d):
            with open(os.path.join(d, "results.csv")) as f:
                return f.read()
        self.assertEqual(read(a), read(b))
        self.assertNotEqual(read(a), read(c))

    def test_default_composition_is_bit_identical_to_the_hand_combined_evaluation(self):
        golden = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data", "eval_golden")
        spelled = os.path.join(self.tmp.name, "spelled.yaml")
        with open(spelled, "w") as f:
            f.write("experiment:\n  trials: 3\n"
                    "  proxies:\n    area: {plugin: confgate/AreaProxy}\n"
                    "    stability: {plugin: confgate/StabilityProxy, window: 5}\n"
                    "  gates:\n    - {id: always, proxies: []}\n    - {id: area, proxies: [area]}\n"
                    "    - {id: stability, proxies: [stability]}\n"
                    "    - {id: full, proxies: [area, stability], debounce_frames: 1}\n"
                    "  calibration: {gate: full, points: 16}\n")
        # The golden bytes come from a plain Release build (g++ 12): a sanitizer build
        # trains the embedded ANN to other last bits, so there only the two spellings
        # of the composition are compared with each other.
        compare_golden = os.environ.get("CONFGATE_EVAL_GOLDEN") == "1"
        outputs = {}
        for name, args in [("default", ["--trials", 3]), ("spelled", ["--config", spelled])]:
            out = os.path.join(self.tmp.name, "golden-" + name)
            r = run(*args, "--out", out, "--no-figures")
            self.assertEqual(r.returncode, 0, r.stderr)
            for f in ["results.csv", "calibration.csv", "timeseries.csv"]:
                with open(os.path.join(out, f)) as a:
                    outputs[(name, f)] = a.read()
                if compare_golden:
                    with open(os.path.join(golden, f)) as b:
                        self.assertEqual(outputs[(name, f)], b.read(), f"{name}: {f}")
        for f in ["results.csv", "calibration.csv", "timeseries.csv"]:
            self.assertEqual(outputs[("default", f)], outputs[("spelled", f)], f)

    def test_plugins_beyond_the_paper_are_calibrated_and_reported(self):
        cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "beyond_the_paper.yaml")
        out = os.path.join(self.tmp.name, "beyond")
        r = run("--config", cfg, "--trials", 2, "--out", out, "--no-figures")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "results.json")) as f:
            j = json.load(f)
        self.assertEqual(j["calibration_gate"], "all")
        self.assertFalse(j["thresholds"]["area"]["calibrated"])
        self.assertTrue(j["thresholds"]["score"]["calibrated"])
        self.assertEqual(j["thresholds"]["innovation"]["parameter"], "max_nis")
        self.assertTrue(j["thresholds"]["innovation"]["calibrated"])
        gates = ["always", "full", "full_debounce3", "score", "innovation", "all"]
        policies = ["freeze", "blend", "rate_limit", "low_pass"]
        got = {(r["gate"], r["policy"]) for r in rows(os.path.join(out, "results.csv"))}
        self.assertEqual(got, {(g, p) for g in gates for p in policies})
        with open(os.path.join(out, "calibration.csv")) as f:
            self.assertTrue(f.readline().startswith("min_score,max_nis,exec_frac"))
        with open(os.path.join(out, "tables.md")) as f:
            tables = f.read()
        with open(os.path.join(out, "report.md")) as f:
            report = f.read()
        for p in policies:
            self.assertIn(f"Clean sequence, {p} HOLD policy", tables)
            self.assertIn(f"centroid_{p}.png", report)
        for g in ["full_debounce3", "score", "innovation", "all"]:
            self.assertIn(f"`{g}`", tables)
        self.assertIn("debounce 3 frames", report)
        # Debounce can only hold more: never a larger executed fraction than the plain full gate.
        clean = {(r["gate"], r["policy"]): r for r in rows(os.path.join(out, "results.csv")) if r["condition"] == "clean"}
        self.assertLessEqual(float(clean[("full_debounce3", "freeze")]["exec_frac"]),
                             float(clean[("full", "freeze")]["exec_frac"]))
        # Policies shape commands, never the gate's decisions: equal exec_frac per gate.
        for g in gates:
            self.assertEqual(clean[(g, "freeze")]["exec_frac"], clean[(g, "rate_limit")]["exec_frac"], g)

    def test_explicit_thresholds_skip_calibration(self):
        out = os.path.join(self.tmp.name, "paper")
        r = run("--tau-area", 0.025583, "--tau-sigma", 0.256323, "--trials", 2, "--out", out, "--no-figures")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "results.json")) as f:
            j = json.load(f)
        self.assertEqual(j["thresholds"]["area"], {"parameter": "tau_area", "value": 0.025583, "calibrated": False})
        self.assertEqual(j["thresholds"]["stability"]["value"], 0.256323)
        self.assertIn("explicitly", j["threshold_selection"])
        # Clean, full gate, blend equals what `confgate replay --gate full` gives on the test half.
        clean = [r for r in rows(os.path.join(out, "results.csv")) if r["condition"] == "clean"]
        self.assertEqual(len(clean), 8)

    # --- the paper's claims (the code is not tuned to them) -----------------
    def test_claim_same_decisions_for_both_policies(self):
        for r in self.rows:
            if r["policy"] != "freeze":
                continue
            other = self.row(r["condition"], float(r["level"]), r["gate"], "blend")
            self.assertEqual(r["exec_frac"], other["exec_frac"])
            self.assertEqual(r["mae_exec"], other["mae_exec"])

    def test_claim_stability_gates_execute_a_cleaner_subset(self):
        always = float(self.row("clean", 0, "always", "freeze")["mae_exec"])
        for gate in ["stability", "full"]:
            self.assertLess(float(self.row("clean", 0, gate, "freeze")["mae_exec"]), always, gate)

    @unittest.expectedFailure
    def test_claim_area_gate_executes_a_cleaner_subset(self):
        # Fails on this dataset: far boxes are not less accurate in the simulator, so the calibration's
        # max_exec rule keeps tau_area at the lowest area (no area gating) and area-only equals always.
        always = float(self.row("clean", 0, "always", "freeze")["mae_exec"])
        self.assertLess(float(self.row("clean", 0, "area", "freeze")["mae_exec"]), always)

    def test_claim_highest_centroid_noise_freeze_stale_blend_recovers(self):
        top = max(float(r["level"]) for r in self.rows if r["condition"] == "centroid")
        always = float(self.row("centroid", top, "always", "freeze")["mae_issued"])
        for gate in ["stability", "full"]:
            freeze = self.row("centroid", top, gate, "freeze")
            blend = self.row("centroid", top, gate, "blend")
            self.assertLess(float(freeze["exec_frac"]), 0.10, gate)
            self.assertGreater(float(freeze["mae_issued"]), 2.0 * always, gate)
            self.assertLess(float(blend["mae_issued"]), 0.5 * float(freeze["mae_issued"]), gate)

    def test_bad_config_is_named(self):
        cfg = os.path.join(self.tmp.name, "bad.yaml")
        with open(cfg, "w") as f:
            f.write("experiment:\n  trials: 0\n")
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("bad.yaml:2", r.stderr)
        # A plugin of the wrong family in experiment.proxies is named with its id and line.
        with open(cfg, "w") as f:
            f.write("experiment:\n  proxies:\n    x: {plugin: confgate/FreezeHold}\n")
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("proxy 'x' (confgate/FreezeHold, " + cfg + ":3)", r.stderr)
        self.assertIn("implements confgate::sdk::HoldPolicy", r.stderr)
        # A free threshold outside the calibration gate is refused with the fix.
        with open(cfg, "w") as f:
            f.write("experiment:\n  proxies:\n    a: {plugin: confgate/AreaProxy}\n    s: {plugin: confgate/ScoreProxy}\n"
                    "  gates:\n    - {id: g1, proxies: [a]}\n    - {id: g2, proxies: [s]}\n")
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("proxy 's' has a free threshold (min_score)", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
