#!/usr/bin/env python3
"""`confgate eval` on the embedded default dataset: outputs, reproducibility,
explicit thresholds, and the paper's claims. Usage: test_eval_cli.py CONFGATE_BINARY"""
import csv
import math
import json
import os
import re
import subprocess
import sys
import tempfile
import unittest

BINARY = sys.argv[1]
OUTPUTS = ["results.csv", "results.json", "tables.md", "report.md", "calibration.csv", "timeseries.csv",
           "calibration.png", "centroid_freeze.png", "centroid_blend.png", "area_freeze.png", "area_blend.png",
           "timeseries.png", "tradeoff.png", "closed_loop.csv", "closed_loop_trajectories.csv",
           "closed_loop_trajectories.png", "closed_loop_sweeps.png"]
BASELINES = ["ema", "rate_limit", "median"]
GOLDEN = ["results.csv", "calibration.csv", "timeseries.csv", "closed_loop.csv"]
CLOSED_LOOP_COLUMNS = ["condition", "level", "gate", "policy", "align_mae", "align_rmse", "align_p95", "yaw_rate_rms",
                       "reversals", "realign_s", "align_max", "time_over_10_s", "time_over_20_s", "trials",
                       "align_mae_ci_lo", "align_mae_ci_hi", "time_over_10_s_ci_hi"]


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
        self.assertEqual(len(self.rows), (1 + 6 + 5 + 4 * 3) * (4 * 2 + len(BASELINES)))  # + 4 failure models x 3 rates
        self.assertEqual({r["policy"] for r in self.rows if r["policy"] in BASELINES} and
                         {r["gate"] for r in self.rows if r["policy"] in BASELINES}, {"always"})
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
        for title in ["Clean sequence, freeze", "Clean sequence, blend", "highest centroid noise", "freeze vs blend",
                      "Always + ema (time_constant_s = ", "[", "95% interval"]:
            self.assertIn(title, tables)
        closed = rows(os.path.join(self.full, "closed_loop.csv"))
        self.assertEqual(len(closed), (1 + 6 + 5 + 4 * 3) * (4 * 2 + len(BASELINES)))
        for col in CLOSED_LOOP_COLUMNS:
            self.assertIn(col, closed[0])
        self.assertEqual({r["trials"] for r in closed}, {"8"})
        for r in closed:
            self.assertTrue(float(r["align_mae"]) <= float(r["align_rmse"]) + 1e-12, r)  # MAE <= RMSE always
            self.assertTrue(float(r["align_mae_ci_lo"]) <= float(r["align_mae"]) <= float(r["align_mae_ci_hi"]))

    def test_clean_protocol_training_data_is_disjoint_and_reported(self):
        with open(os.path.join(self.full, "results.json")) as f:
            j = json.load(f)
        t = j["training"]
        self.assertTrue(t["known"])
        self.assertEqual(t["data"], "default_training.csv")
        self.assertGreater(t["rows"], 10000)
        self.assertEqual(t["calibration_rows_in_training"], 0)
        self.assertEqual(t["test_rows_in_training"], 0)
        with open(os.path.join(self.full, "report.md")) as f:
            report = f.read()
        self.assertIn("disjoint from this data", report)
        self.assertNotIn("WARNING", report)
        # A model trained on the evaluated file's calibration half: the overlap is counted and warned about.
        data = j["data"]
        model = os.path.join(self.tmp.name, "in_sample.yml")
        r = subprocess.run([BINARY, "train", data, "--iterations", "200", "--out", model], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        cfg = os.path.join(self.tmp.name, "in_sample.yaml")
        with open(cfg, "w") as f:
            f.write(f"experiment:\n  data: {data}\n  trials: 2\n  predictor: {{name: ann, model: {model}}}\n")
        out = os.path.join(self.tmp.name, "in_sample")
        r = run("--config", cfg, "--out", out, "--no-figures")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("WARNING: the predictor was trained on rows evaluated here", r.stdout)
        with open(os.path.join(out, "results.json")) as f:
            t = json.load(f)["training"]
        self.assertEqual(t["calibration_rows_in_training"], j["calibration_frames"])  # the first half, every row
        self.assertEqual(t["test_rows_in_training"], 0)
        self.assertIsNotNone(re.search(r"closed loop: off", r.stdout))  # --data-like: closed loop off unless enabled

    def test_inactive_and_identical_gates_are_flagged(self):
        with open(os.path.join(self.full, "results.json")) as f:
            j = json.load(f)
        activity = {a["proxy"]: a for a in j["proxy_activity"]}
        # The calibrated tau_area is the smallest area: the area proxy never fails, so
        # area-only = always and full = stability, and the report says so.
        self.assertEqual(activity["area"]["failed"], 0)
        self.assertGreater(activity["stability"]["failed"], 0)
        self.assertIn(["always", "area"], j["identical_gates"])
        self.assertIn(["stability", "full"], j["identical_gates"])
        findings = "\n".join(j["findings"])
        self.assertIn("**Inactive proxy**: `area`", findings)
        self.assertIn("**Identical decisions**: Always-execute = Area-only", findings)

    def test_baselines_match_the_reference_smoothness_on_calibration(self):
        with open(os.path.join(self.full, "results.json")) as f:
            j = json.load(f)
        self.assertEqual([b["id"] for b in j["baselines"]], BASELINES)
        self.assertEqual(j["baseline_reference"], "full / blend")
        for b in j["baselines"]:
            self.assertEqual(len(b["choices"]), 1 + 6 + 5 + 4 * 3)
            for c in b["choices"]:
                if c["matched"]:
                    self.assertLessEqual(c["calibration_jerk"], c["reference_jerk"], (b["id"], c))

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
            for f in GOLDEN:
                with open(os.path.join(out, f)) as a:
                    outputs[(name, f)] = a.read()
                if compare_golden:
                    with open(os.path.join(golden, f)) as b:
                        self.assertEqual(outputs[(name, f)], b.read(), f"{name}: {f}")
        for f in GOLDEN:
            self.assertEqual(outputs[("default", f)], outputs[("spelled", f)], f)

    def run_example(self, name, trials):
        """`confgate eval` of examples/NAME at `trials` trials (once per class); returns its output folder."""
        cfg = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", name)
        out = os.path.join(self.tmp.name, f"{os.path.splitext(name)[0]}-{trials}")
        if not os.path.isdir(out):
            r = run("--config", cfg, "--trials", trials, "--out", out, "--no-figures")
            self.assertEqual(r.returncode, 0, r.stderr)
        return out

    def test_a_predictor_that_cannot_know_holds_those_frames(self):
        # `motion` has no heading for a box that barely moves (NaN, "cannot know"): those frames HOLD
        # (NO_HEADING), count in exec_frac's denominator and are left out of the MAEs. Checked against
        # `confgate predict` of the same data and the protocol's split (the first half of the stream).
        with open(os.path.join(self.full, "results.json")) as f:
            data = json.load(f)["data"]
        cfg = os.path.join(self.tmp.name, "motion.yaml")
        with open(cfg, "w") as f:
            f.write("experiment:\n  predictor: {name: motion}\n  trials: 2\n  centroid_levels: [0.01]\n"
                    "  area_levels: []\n  perturbations: []\n  closed_loop: {enabled: false}\n")
        out = os.path.join(self.tmp.name, "motion")
        r = run("--config", cfg, "--out", out, "--no-figures", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        predicted = os.path.join(self.tmp.name, "motion_predicted.csv")
        r = subprocess.run([BINARY, "predict", data, "--predictor", "motion", "--out", predicted, "-q"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        test = rows(predicted)
        test = test[len(test) // 2:]
        known = [x for x in test if x["theta_hat"] not in ("", "nan")]
        self.assertGreater(len(known), 0)
        self.assertLess(len(known), len(test))
        mae = sum(abs((float(x["theta_hat"]) - float(x["theta_gt"]) + 180) % 360 - 180) for x in known) / len(known)
        got = {(x["condition"], x["gate"], x["policy"]): x for x in rows(os.path.join(out, "results.csv"))}
        always = got[("clean", "always", "freeze")]
        self.assertAlmostEqual(float(always["exec_frac"]), len(known) / len(test), places=12)
        self.assertAlmostEqual(float(always["mae_exec"]), mae, places=9)
        self.assertAlmostEqual(float(always["mae_pred"]), mae, places=9)
        for x in got.values():
            for col in ("exec_frac", "mae_issued", "mean_jerk"):
                self.assertTrue(math.isfinite(float(x[col])), (x["condition"], x["gate"], x["policy"], col))

    def test_two_recordings_calibrate_on_one_and_test_on_the_other(self):
        # The default data cut at the ordered split into two files gives the same evaluation as the
        # one file split by calibration_fraction 0.5 (to the ANN's last bits: its vector kernel puts
        # a row in another SIMD lane when the file starts elsewhere).
        share = os.path.join(os.path.dirname(os.path.abspath(BINARY)), "..", "share", "confgate")
        data, model = os.path.join(share, "datasets", "default.csv"), os.path.join(share, "models", "default_ann.yml")
        with open(data) as f:
            header, *body = f.read().splitlines()
        half = len(body) // 2
        files = {}
        for name, part in (("day1.csv", body[:half]), ("day2.csv", body[half:])):
            files[name] = os.path.join(self.tmp.name, name)
            with open(files[name], "w") as f:
                f.write("\n".join([header] + part) + "\n")
        common = f"  trials: 2\n  predictor: {{name: ann, model: {model}}}\n"
        outputs = {}
        for name, data_key in (("one", f"  data: {data}\n"),
                               ("two", f"  data: {{calibration: {files['day1.csv']}, test: {files['day2.csv']}}}\n")):
            cfg = os.path.join(self.tmp.name, name + ".yaml")
            with open(cfg, "w") as f:
                f.write("experiment:\n" + data_key + common)
            out = os.path.join(self.tmp.name, "recordings-" + name)
            r = run("--config", cfg, "--out", out, "--no-figures")
            self.assertEqual(r.returncode, 0, r.stderr)
            outputs[name] = {f: open(os.path.join(out, f)).read() for f in ("results.csv", "calibration.csv")}
            with open(os.path.join(out, "results.json")) as f:
                outputs[name]["data"] = json.load(f)["data"]
        for f in ("results.csv", "calibration.csv"):
            one, two = (list(csv.reader(outputs[k][f].splitlines())) for k in ("one", "two"))
            self.assertEqual(len(one), len(two), f)
            for a, b in zip(one, two):
                self.assertEqual(len(a), len(b), f)
                for x, y in zip(a, b):
                    try:
                        self.assertAlmostEqual(float(x), float(y), delta=1e-6 * max(1.0, abs(float(x))), msg=f)
                    except ValueError:
                        self.assertEqual(x, y, f)
        self.assertIn("day1.csv (calibration) + ", outputs["two"]["data"])
        cfg = os.path.join(self.tmp.name, "both.yaml")
        with open(cfg, "w") as f:
            f.write(f"experiment:\n  data: {{calibration: {files['day1.csv']}}}\n")
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"), "--no-figures")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("need both", r.stderr)

    def test_each_gate_is_written_ready_for_replay(self):
        # gates/<id>.yaml: the thresholds results.json reports, and confgate replay runs it as it is.
        with open(os.path.join(self.full, "results.json")) as f:
            thresholds = json.load(f)["thresholds"]
        for gate in ("always", "area", "stability", "full"):
            path = os.path.join(self.full, "gates", gate + ".yaml")
            with open(path) as f:
                text = f.read()
            self.assertIn("# Gate '" + gate + "' as confgate eval ran it", text)
            r = subprocess.run([BINARY, "replay", "--config", path, "--metrics", "-", "-q"], capture_output=True,
                               text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("exec_frac", json.loads(r.stdout))
        with open(os.path.join(self.full, "gates", "full.yaml")) as f:
            full = f.read()
        for proxy, t in thresholds.items():
            self.assertIn(f"    {t['parameter']}: {t['value']!r}\n", full)
        self.assertIn("  proxies: [area, stability]\n", full)
        with open(os.path.join(self.full, "gates", "always.yaml")) as f:
            self.assertIn("  proxies: []\n", f.read())

    def test_failure_models_leave_the_other_conditions_alone(self):
        # Without perturbations the clean, centroid and area rows are the same numbers; with them,
        # each failure model adds its rows at its levels.
        cfg = os.path.join(self.tmp.name, "no_failures.yaml")
        with open(cfg, "w") as f:
            f.write("experiment:\n  trials: 2\n  perturbations: []\n")
        rows = {}
        for name, args in [("with", ["--trials", 2]), ("without", ["--config", cfg])]:
            out = os.path.join(self.tmp.name, "failures-" + name)
            r = run(*args, "--out", out, "--no-figures")
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(os.path.join(out, "results.csv")) as f:
                rows[name] = list(csv.DictReader(f))
        plain = {"clean", "centroid", "area"}
        self.assertEqual([x for x in rows["with"] if x["condition"] in plain], rows["without"])
        failures = {(x["condition"], x["level"]) for x in rows["with"] if x["condition"] not in plain}
        self.assertEqual(failures, {(c, l) for c in ("outlier_burst", "flip", "dropout", "occlusion")
                                    for l in ("0.05", "0.2", "1")})
        # A flip burst turns the always-execute command by 180 deg: its p95 error is far above clean.
        flip = next(x for x in rows["with"] if x["condition"] == "flip" and x["level"] == "1"
                    and x["gate"] == "always" and x["policy"] == "freeze")
        clean = next(x for x in rows["with"] if x["condition"] == "clean" and x["gate"] == "always"
                     and x["policy"] == "freeze")
        self.assertGreater(float(flip["p95_issued"]), 90)
        self.assertLess(float(clean["p95_issued"]), 5)

    def test_an_innovation_gate_beats_every_filter_on_outlier_bursts_and_flips(self):
        # examples/failure_gates.yaml at 10 trials: at 0.2 bursts per second the innovation gate's p95
        # issued error is below every always-execute + filter baseline's (on flips by far: the median
        # filter, the best of them, still passes the middle of an 8-frame flip).
        out = self.run_example("failure_gates.yaml", 10)
        with open(os.path.join(out, "results.csv")) as f:
            rows = list(csv.DictReader(f))
        baselines = {"ema", "rate_limit", "median", "freeze", "blend"}
        for condition in ("outlier_burst", "flip"):
            at = [x for x in rows if x["condition"] == condition and x["level"] == "0.2"]
            gate = next(x for x in at if x["gate"] == "innovation" and x["policy"] == "freeze")
            best = min((x for x in at if x["gate"] == "always" and x["policy"] in baselines),
                       key=lambda x: float(x["p95_issued"]))
            self.assertLess(float(gate["p95_issued"]), float(best["p95_issued"]), (condition, best["policy"]))
            if condition == "flip":
                self.assertLess(float(gate["p95_issued_ci_hi"]), float(best["p95_issued_ci_lo"]))
        with open(os.path.join(out, "report.md")) as f:
            report = f.read()
        self.assertIn("## Failure models", report)
        self.assertIn("In the closed loop", report)
        with open(os.path.join(out, "closed_loop.csv")) as f:
            closed = [x for x in csv.DictReader(f) if x["condition"] == "flip" and x["level"] == "1"]
        # A flip every second turns the vehicle: more than 10 deg off for a while, at most 180.
        always = next(x for x in closed if x["gate"] == "always" and x["policy"] == "freeze")
        self.assertGreater(float(always["time_over_10_s"]), 0.5)
        self.assertGreater(float(always["align_max"]), 20)
        self.assertLessEqual(float(always["align_max"]), 180)
        self.assertGreaterEqual(float(always["time_over_10_s"]), float(always["time_over_20_s"]))
        self.assertRegex(report, r"\| flip \| 0.2 \| `innovation` \+ freeze \|.*\*\*gate better\*\* \|")
        # The closed loop on the path with turns: at 0.2 flips per second the best gated composition is
        # less time more than 10 deg off than every baseline, by the intervals and trial by trial.
        closed_table = report[report.index("In the closed loop"):]
        self.assertRegex(closed_table, r"\| flip \| 0.2 \| `innovation[^|]*` \+ freeze \|"
                                       r"[^\n]*\| \*\*gate better\*\* \|[^|\n]*\| \*\*gate better\*\* \|")

    @unittest.expectedFailure
    def test_closed_loop_gate_beats_every_filter_on_outlier_bursts(self):
        # Fails: a 5-frame outlier burst lasts 0.17 s and the vehicle's lag (tau = 0.3 s) keeps it under
        # 10 deg off whatever the composition; the time over 10 deg is the tour's detours, common to all.
        out = self.run_example("failure_gates.yaml", 10)
        with open(os.path.join(out, "report.md")) as f:
            report = f.read()
        closed_table = report[report.index("In the closed loop"):]
        self.assertRegex(closed_table, r"\| outlier_burst \| 0.2 \|[^\n]*\| \*\*gate better\*\* \|[^|\n]*"
                                       r"\| \*\*gate better\*\* \|")

    def test_plugins_beyond_the_paper_are_calibrated_and_reported(self):
        out = self.run_example("beyond_the_paper.yaml", 2)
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
        # The default baselines run too; one shares its id with a policy here and is renamed.
        baselines = {("always", b) for b in ["ema", "baseline_rate_limit", "median"]}
        self.assertEqual(got, {(g, p) for g in gates for p in policies} | baselines)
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
        self.assertEqual(j["thresholds"]["area"], {"parameter": "tau_area", "value": 0.025583, "calibrated": False,
                                                   "calibrated_on": None})
        self.assertEqual(j["thresholds"]["stability"]["value"], 0.256323)
        self.assertIn("explicitly", j["threshold_selection"])
        # Clean, full gate, blend equals what `confgate replay --gate full` gives on the test half.
        clean = [r for r in rows(os.path.join(out, "results.csv")) if r["condition"] == "clean"]
        self.assertEqual(len(clean), 8 + len(BASELINES))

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

    def top(self):
        return max(float(r["level"]) for r in self.rows if r["condition"] == "centroid")

    def test_claim_highest_centroid_noise_blend_recovers_from_freeze(self):
        for gate in ["stability", "full"]:
            freeze = self.row("centroid", self.top(), gate, "freeze")
            blend = self.row("centroid", self.top(), gate, "blend")
            self.assertLess(float(blend["mae_issued"]), 0.5 * float(freeze["mae_issued"]), gate)

    @unittest.expectedFailure
    def test_claim_highest_centroid_noise_gate_executes_rarely_and_freeze_goes_stale(self):
        # Fails under the clean protocol: calibrated on predictions of a predictor that never saw the
        # calibration part, tau_sigma is looser (about 0.74 deg, not 0.26), so at sigma_c = 0.02 the gate
        # still executes about 15% of frames and freeze's issued MAE stays near always-execute's.
        always = float(self.row("centroid", self.top(), "always", "freeze")["mae_issued"])
        for gate in ["stability", "full"]:
            freeze = self.row("centroid", self.top(), gate, "freeze")
            self.assertLess(float(freeze["exec_frac"]), 0.10, gate)
            self.assertGreater(float(freeze["mae_issued"]), 2.0 * always, gate)

    @unittest.expectedFailure
    def test_blend_beats_every_filter_baseline_of_equal_smoothness(self):
        # Fails: at the highest centroid noise, always-execute + a plain low-pass filter tuned on the
        # calibration part to the full gate's smoothness issues a more accurate command than full + blend.
        blend = float(self.row("centroid", self.top(), "full", "blend")["mae_issued"])
        for b in BASELINES:
            self.assertLess(blend, float(self.row("centroid", self.top(), "always", b)["mae_issued"]), b)

    def closed(self, condition, level, gate, policy):
        for r in rows(os.path.join(self.full, "closed_loop.csv")):
            if r["condition"] == condition and r["gate"] == gate and r["policy"] == policy and \
                    (condition == "clean" or abs(float(r["level"]) - level) < 1e-12):
                return r
        self.fail(f"no closed-loop row {condition} {level} {gate} {policy}")

    def test_closed_loop_blend_aligns_better_than_freeze_and_gating_cuts_steering_effort(self):
        freeze = self.closed("centroid", self.top(), "full", "freeze")
        blend = self.closed("centroid", self.top(), "full", "blend")
        always = self.closed("centroid", self.top(), "always", "freeze")
        clean = self.closed("clean", 0, "always", "freeze")
        self.assertLess(float(blend["align_mae"]), float(freeze["align_mae"]))
        # On a path with turns the yaw rate is the turns' (the clean loop's) plus the noise's: gating
        # removes most of the noise's share of the mean square.
        def noise_share(r):
            return float(r["yaw_rate_rms"]) ** 2 - float(clean["yaw_rate_rms"]) ** 2
        self.assertGreater(noise_share(always), 0)
        self.assertLess(noise_share(blend), 0.5 * noise_share(always))
        self.assertLess(float(blend["reversals"]), 0.5 * float(always["reversals"]))

    def test_closed_loop_drives_a_path_with_turns(self):
        # The UAV flies and the target bearing turns: within the kept trial the true bearing sweeps
        # tens of degrees (a hovering camera: about 1 deg in 20 s), and the vehicle's yaw follows it.
        path = [r for r in rows(os.path.join(self.full, "closed_loop_trajectories.csv"))
                if r["gate"] == "always" and r["policy"] == "freeze"]
        truth = [float(r["truth"]) for r in path]
        yaw = [float(r["yaw"]) for r in path]
        self.assertEqual(len(path), 600)
        self.assertGreater(max(truth) - min(truth), 20)
        self.assertGreater(max(yaw) - min(yaw), 20)
        error = [abs((y - t + 180) % 360 - 180) for y, t in zip(yaw, truth)]
        self.assertLess(sum(error) / len(error), 3)

    @unittest.expectedFailure
    def test_closed_loop_gate_aligns_the_vehicle_better_than_always_execute(self):
        # Fails: the vehicle's own lag (tau = 0.3 s) already smooths always-execute's noisy commands, and
        # on the path with turns the stability proxy fails in every turn (the predictions move), so the
        # gate holds while the bearing turns; the gate's gain in the loop is steering effort (yaw rate,
        # reversals), not alignment.
        blend = self.closed("centroid", self.top(), "full", "blend")
        always = self.closed("centroid", self.top(), "always", "freeze")
        self.assertLess(float(blend["align_mae"]), float(always["align_mae"]))

    def test_risk_calibration_certifies_and_its_validity_study_runs(self):
        cfg = os.path.join(self.tmp.name, "risk.yaml")
        with open(cfg, "w") as f:
            f.write("experiment:\n  closed_loop: {enabled: false}\n"
                    "  calibration: {method: risk, error_deg: 1, alpha: 0.1, delta: 0.1, block_frames: 30}\n")
        out = os.path.join(self.tmp.name, "risk")
        r = run("--config", cfg, "--out", out, "--no-figures", "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        results = json.load(open(os.path.join(out, "results.json")))
        risk = results["risk"]
        self.assertTrue(risk["certified"])
        self.assertGreaterEqual(risk["calibration_blocks"], 22)  # (1 - 0.1)^n <= 0.1 needs n >= 22
        # The certificate on its own numbers: the exact binomial p-value and the Clopper-Pearson bound.
        k, n = risk["calibration_errors"], risk["calibration_blocks"]
        p = sum(math.comb(n, i) * 0.1 ** i * 0.9 ** (n - i) for i in range(k + 1))
        self.assertAlmostEqual(risk["p_value"], p, delta=1e-9 + 1e-6 * p)
        self.assertLessEqual(risk["p_value"], 0.1)
        self.assertLessEqual(risk["bound"], 0.1 + 1e-9)
        self.assertLessEqual(risk["test_risk"], 0.1)  # clean tours: ~2% of predictions more than 1 deg off
        self.assertIn("risk:", results["threshold_selection"])
        # The validity study: one row per pair, the summary beside it.
        study = os.path.join(self.tmp.name, "study")
        r = run("--config", cfg, "--risk-validity", "3", "--out", study, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        pairs = rows(os.path.join(study, "risk_validity.csv"))
        self.assertEqual([int(p["test_seed"]) - int(p["calibration_seed"]) for p in pairs], [1, 1, 1])
        for p in pairs:
            self.assertGreater(float(p["ann_over_error"]), 0.1)  # centroid noise 0.01: ~22% more than 1 deg off
            if p["certified"] == "0":
                self.assertEqual(float(p["test_exec_frac"]), 0.0)  # nothing certified: nothing executes
        summary = open(os.path.join(study, "risk_validity.md")).read()
        self.assertIn("pairs whose test risk exceeds", summary)
        self.assertIn("Population oracle:", summary)
        # Risk settings without the method are refused.
        with open(cfg, "w") as f:
            f.write("experiment:\n  calibration: {alpha: 0.1}\n")
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("only means something with method: risk", r.stderr)

    def test_an_out_folder_that_cannot_be_made_is_said_before_the_run(self):
        for out, why in (("/dev/null", "is not a folder"), ("/dev/null/x", "cannot be made as a folder")):
            r = run("--out", out, "--trials", 1, "--no-figures")
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("--out " + out + ": " + why, r.stderr)
            self.assertNotIn("filesystem error", r.stderr)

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
        # Joint calibration: a free threshold outside the calibration gate is refused with the fix;
        # staged (the default), each gate calibrates its own; a proxy in no gate is refused.
        two_gates = ("experiment:\n  trials: 1\n  proxies:\n    a: {plugin: confgate/AreaProxy}\n"
                     "    s: {plugin: confgate/ScoreProxy}\n  gates:\n    - {id: g1, proxies: [a]}\n")
        with open(cfg, "w") as f:
            f.write(two_gates + "    - {id: g2, proxies: [s]}\n  calibration: {mode: joint}\n")
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("proxy 's' has a free threshold (min_score) that the calibration gate", r.stderr)
        self.assertIn("set experiment.calibration.gate", r.stderr)
        with open(cfg, "w") as f:
            f.write(two_gates + "    - {id: g2, proxies: [s]}\n")
        out = os.path.join(self.tmp.name, "staged")
        r = run("--config", cfg, "--out", out, "--no-figures")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(os.path.join(out, "results.json")) as f:
            t = json.load(f)["thresholds"]
        self.assertEqual((t["a"]["calibrated_on"], t["s"]["calibrated_on"]), ("g1", "g2"))
        with open(cfg, "w") as f:
            f.write(two_gates)
        r = run("--config", cfg, "--out", os.path.join(self.tmp.name, "x"))
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("proxy 's' has a free threshold (min_score) that no gate uses", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
