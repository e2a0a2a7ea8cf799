#!/usr/bin/env python3
"""End-to-end tests of `confgate replay`: outputs, flags, config, bad input.
Usage: test_replay_cli.py CONFGATE_BINARY SOURCE_DIR"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

BINARY, SOURCE = sys.argv[1], sys.argv[2]
HEADER = "frame,cx,cy,area,aspect_ratio,theta_hat,theta_gt\n"
# The hand-worked 7-frame sequence of tests/runtime/test_decision_engine.cpp.
SEQUENCE = HEADER + "".join(
    f"{t},0.5,0.5,{a},1,{p},10\n"
    for t, (a, p) in enumerate([(0.05, 10), (0.05, 11), (0.05, 10), (0.01, 10.1),
                                (0.05, 10.2), (0.05, 10.1), (0.05, 10.2)], start=1))


def run(*args, env=None):
    return subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True, env=env)


class ReplayCli(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, text):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_hand_sequence_outputs(self):
        src = self.write("in.csv", SEQUENCE)
        out, met = os.path.join(self.dir, "d.csv"), os.path.join(self.dir, "m.json")
        r = run("replay", src, "--window", 2, "--out", out, "--metrics", met)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("exec_frac", r.stdout)
        with open(out) as f:
            rows = list(csv.DictReader(f))
        with open(out) as f:
            header = f.readline().strip().split(",")
        self.assertEqual(header[:8], ["frame", "theta_hat", "theta_gt", "area", "sigma", "action", "hold_count", "u"])
        self.assertEqual([r["action"] for r in rows], ["HOLD"] * 4 + ["EXECUTE"] * 3)
        self.assertEqual([int(r["hold_count"]) for r in rows], [1, 2, 3, 4, 0, 0, 0])
        for got, want in zip([float(r["u"]) for r in rows], [10, 10.1, 10.09, 10.091, 10.2, 10.1, 10.2]):
            self.assertAlmostEqual(got, want, places=12)
        self.assertEqual(rows[0]["sigma"], "")
        self.assertEqual(float(rows[1]["sigma"]), 0.5)
        self.assertEqual(rows[3]["failed"], "area")
        with open(met) as f:
            m = json.load(f)
        self.assertEqual(set(m), {"frames", "exec_frac", "mae_exec", "mae_issued", "mean_jerk", "mae_pred", "rmse_pred"})
        self.assertEqual(m["frames"], 7)
        self.assertAlmostEqual(m["exec_frac"], 3 / 7, places=15)
        self.assertAlmostEqual(m["mae_issued"], 0.781 / 7, places=12)
        self.assertAlmostEqual(m["mean_jerk"], 0.638 / 5, places=12)
        self.assertAlmostEqual(m["rmse_pred"], math.sqrt(1.1 / 7), places=12)

    def test_values_round_trip(self):
        src = self.write("in.csv", HEADER + "1,0.5,0.5,0.1,1,0.1234567890123456789,0\n2,0.5,0.5,0.1,1,1e-20,0\n")
        out = os.path.join(self.dir, "d.csv")
        self.assertEqual(run("replay", src, "--gate", "always", "--out", out).returncode, 0)
        with open(out) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual(float(rows[0]["u"]), 0.1234567890123456789)
        self.assertEqual(float(rows[1]["u"]), 1e-20)

    def test_freeze_flag_and_config_file(self):
        src = self.write("in.csv", SEQUENCE)
        cfg = self.write("g.yaml", "gate:\n  proxies: [area, stability]\n  stability:\n"
                         "    plugin: confgate/StabilityProxy\n    window: 2\n"
                         "  hold_policy:\n    plugin: confgate/FreezeHold\n")
        met = os.path.join(self.dir, "m.json")
        r = run("replay", src, "--config", cfg, "--metrics", met)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(met) as f:
            self.assertAlmostEqual(json.load(f)["mae_issued"], 0.5 / 7, places=12)
        # Flags override the file: blend with alpha 0.1 gives the blend numbers.
        r = run("replay", src, "--config", cfg, "--policy", "blend", "--metrics", met)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(met) as f:
            self.assertAlmostEqual(json.load(f)["mae_issued"], 0.781 / 7, places=12)

    def test_defaults_are_full_gate_paper_thresholds_and_blend(self):
        r = run("replay", os.path.join(SOURCE, "examples/data/sample_sequence.csv"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("confgate/AreaProxy tau_area=0.025583", r.stdout)
        self.assertIn("confgate/StabilityProxy window=5 tau_sigma=0.256323", r.stdout)
        self.assertIn("confgate/BoundedBlendHold alpha=0.1 rho=0.3 max_hold=15", r.stdout)

    def test_example_config_is_the_default_gate(self):
        data = os.path.join(SOURCE, "examples/data/sample_sequence.csv")
        a, b = os.path.join(self.dir, "a.json"), os.path.join(self.dir, "b.json")
        self.assertEqual(run("replay", data, "--metrics", a, "-q").returncode, 0)
        r = run("replay", data, "--config", os.path.join(SOURCE, "examples/gate.yaml"), "--metrics", b, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(a) as fa, open(b) as fb:
            self.assertEqual(json.load(fa), json.load(fb))

    def test_bad_samples_are_rejected_counted_and_held(self):
        # Rows 3 (area 1.5), 4 (NaN prediction) and 6 (frame going back) are
        # bad samples: held, counted with their reasons, left out of the metrics.
        text = HEADER + ("1,0.5,0.5,0.1,1,10,10\n2,0.5,0.5,0.1,1,10,10\n3,0.5,0.5,1.5,1,10,10\n"
                         "4,0.5,0.5,0.1,1,NaN,10\n5,0.5,0.5,0.1,1,10,10\n2,0.5,0.5,0.1,1,10,10\n")
        src = self.write("bad.csv", text)
        out, met = os.path.join(self.dir, "d.csv"), os.path.join(self.dir, "m.json")
        r = run("replay", src, "--out", out, "--metrics", met, "--gate", "area", "--policy", "freeze")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("rejected samples: 3 (held, not scored): non_finite=1 area_out_of_range=1 sequence_repeated_or_back=1",
                      r.stdout)
        self.assertIn("bad.csv:4: area: 1.5 is outside (0, 1]", r.stdout)
        self.assertIn("bad.csv:7: frame: 2 does not increase (the previous one was 5)", r.stdout)
        with open(out) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([row["failed"] for row in rows], [""] * 6)  # proxy ids only: no proxy judged a rejected row
        self.assertEqual([row["reason"] for row in rows],
                         ["EXECUTED", "EXECUTED", "REJECTED_INPUT", "REJECTED_INPUT", "EXECUTED", "REJECTED_INPUT"])
        self.assertEqual([row["rejection"] for row in rows],
                         ["", "", "area_out_of_range", "non_finite", "", "sequence_repeated_or_back"])
        self.assertEqual([row["action"] for row in rows], ["EXECUTE", "EXECUTE", "HOLD", "HOLD", "EXECUTE", "HOLD"])
        self.assertEqual({row["u"] for row in rows}, {"10"})  # finite, and frozen at the last command
        with open(met) as f:
            self.assertEqual(json.load(f)["frames"], 3)  # only the good rows are scored

    def test_bad_input_stops_without_output(self):
        cases = {
            "missing column": ("frame,cx,cy,area,aspect_ratio\n1,0.5,0.5,0.1,1\n", "column 'theta_hat'"),
            "non-number": (HEADER + "1,0.5,0.5,0.1,1,10,10\n2,0.5,0.5,x,1,10,10\n", ":3: column 'area'"),
            "nan": (HEADER + "1,0.5,0.5,0.1,1,NaN,10\n", ":2: column 'theta_hat'"),
            "area": (HEADER + "1,0.5,0.5,1.5,1,10,10\n", ":2: column 'area'"),
            "frames": (HEADER + "5,0.5,0.5,0.1,1,10,10\n4,0.5,0.5,0.1,1,10,10\n", ":3: column 'frame'"),
        }
        for name, (text, expect) in cases.items():
            with self.subTest(name):
                src = self.write("bad.csv", text)
                out, met = os.path.join(self.dir, "d.csv"), os.path.join(self.dir, "m.json")
                r = run("replay", src, "--out", out, "--metrics", met, "--strict")
                self.assertNotEqual(r.returncode, 0)
                self.assertIn("bad.csv", r.stderr)
                self.assertIn(expect, r.stderr)
                self.assertFalse(os.path.exists(out))
                self.assertFalse(os.path.exists(met))
                self.assertEqual(os.listdir(self.dir), ["bad.csv"])

    def test_error_messages_carry_no_control_bytes(self):
        # A crafted file name, column name or field cannot drive the terminal
        # (ESC [2J clears it) or forge a second line in a log.
        cases = {
            "field": ("bad.csv", HEADER + "1,0.5,0.5,0.1\x1b[2J,1,10,10\n", "'0.1\\x1b[2J' is not a number"),
            "column": ("bad.csv", "frame,cx,cy,area,aspect_ratio,\x1b]0;x\x07\n1,0.5,0.5,0.1,1,2\n",
                       "aspect_ratio,\\x1b]0;x\\x07"),  # the missing-column message lists the header
            "file name": ("bad\x1b[31m\nFAKE.csv", HEADER + "1,0.5,0.5,0.1,1,NaN,10\n", "bad\\x1b[31m\\x0aFAKE.csv"),
        }
        for name, (file_name, text, expect) in cases.items():
            with self.subTest(name):
                src = self.write(file_name, text)
                r = run("replay", src, "--out", os.path.join(self.dir, "d.csv"), "--strict")
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn(expect, r.stderr)
                self.assertNotIn("\x1b", r.stderr)
                self.assertNotIn("\x07", r.stderr)
                self.assertEqual(r.stderr.count("\n"), 1, r.stderr)  # one line
                os.remove(src)

    def test_prediction_limit_and_standard_output_are_checked(self):
        src = self.write("in.csv", SEQUENCE)
        for bad in ("nan", "0", "179.9", "1e7", "inf", "x"):
            with self.subTest(bad):
                r = run("replay", src, "--prediction-limit", bad, "-q")
                self.assertNotEqual(r.returncode, 0)
                self.assertIn("--prediction-limit takes a number of degrees from 180 to 1e6", r.stderr)
        self.assertEqual(run("replay", src, "--prediction-limit", "180", "-q").returncode, 0)
        r = run("replay", src, "--out", "-", "--metrics", "-")
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("would mix CSV rows and JSON on standard output", r.stderr)
        self.assertEqual(r.stdout, "")

    def test_a_file_named_mcap_that_is_not_one_is_said_so(self):
        # A git-lfs pointer, as some of the format's published test vectors are when fetched without LFS.
        pointer = ("version https://git-lfs.github.com/spec/v1\n"
                   "oid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\nsize 1234\n")
        for name, text, expect in (("OneMessage.mcap", pointer, "(a git-lfs pointer: fetch the file itself"),
                                   ("empty.MCAP", "", "is not an MCAP file: it is empty"),
                                   ("rows.mcap", SEQUENCE, "it starts with 'frame,cx,cy,area")):
            with self.subTest(name):
                src = self.write(name, text)
                out = os.path.join(self.dir, "d.csv")
                r = run("replay", src, "--out", out)
                self.assertEqual(r.returncode, 2, r.stderr)
                self.assertIn(f"{name} is not an MCAP file", r.stderr)
                self.assertIn(expect, r.stderr)
                self.assertFalse(os.path.exists(out))  # not read as a CSV
        # The same rows under a CSV name replay.
        self.assertEqual(run("replay", self.write("rows.csv", SEQUENCE), "-q").returncode, 0)

    # Issue 9, finding 6: outputs that destroyed data.
    def test_output_equal_to_an_input_or_another_output_is_refused(self):
        src = self.write("in.csv", SEQUENCE)
        link = os.path.join(self.dir, "link.csv")
        os.symlink(src, link)
        for args, expect in [(["--out", src], "the output of --out is the same file as the input"),
                             (["--out", link], "the output of --out is the same file as the input"),
                             (["--metrics", os.path.join(self.dir, "..", os.path.basename(self.dir), "in.csv")],
                              "the output of --metrics is the same file as the input"),
                             (["--out", os.path.join(self.dir, "x"), "--metrics", os.path.join(self.dir, "x")],
                              "the output of --metrics is the same file as that of --out")]:
            with self.subTest(args):
                r = run("replay", src, *args)
                self.assertNotEqual(r.returncode, 0)
                self.assertIn(expect, r.stderr)
                with open(src) as f:
                    self.assertEqual(f.read(), SEQUENCE)  # untouched
                self.assertFalse(os.path.exists(os.path.join(self.dir, "x")))

    def test_stamps_come_back_to_the_nanosecond(self):
        # The decisions CSV's stamp column is each row's stamp as written, and
        # reads back (as a replay input's stamp) to the same integer nanoseconds.
        stamps = ["1797752457.617372484", "1797752457.650705817", "2147483647.999999999", "2147483648",
                  "2147483648.000000001", "4294967295.999999999", "4294967296.5"]
        text = "frame,stamp,cx,cy,area,aspect_ratio,theta_hat\n" + "".join(
            f"{i + 1},{s},0.5,0.5,0.05,1,10\n" for i, s in enumerate(stamps))
        src = self.write("stamped.csv", text)
        out = os.path.join(self.dir, "d.csv")
        r = run("replay", src, "--out", out, "-q")
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out) as f:
            rows = list(csv.DictReader(f))
        self.assertEqual([x["stamp"] for x in rows], stamps)
        again = os.path.join(self.dir, "again.csv")
        with open(again, "w") as f:
            f.write("frame,stamp,cx,cy,area,aspect_ratio,theta_hat\n" + "".join(
                f"{x['frame']},{x['stamp']},0.5,0.5,0.05,1,10\n" for x in rows))
        out2 = os.path.join(self.dir, "d2.csv")
        self.assertEqual(run("replay", again, "--out", out2, "-q").returncode, 0)
        with open(out2) as f:
            self.assertEqual([x["stamp"] for x in csv.DictReader(f)], stamps)

    def test_a_model_that_is_a_fifo_is_refused_not_waited_on(self):
        # It used to hang the replay until something wrote to the FIFO.
        fifo = os.path.join(self.dir, "model.onnx")
        os.mkfifo(fifo)
        src = self.write("in.csv", SEQUENCE)
        for predictor in ("onnx", "ann"):
            r = subprocess.run([BINARY, "replay", src, "--predictor", predictor, "--model", fifo, "-q"],
                               capture_output=True, text=True, timeout=20)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn("is not a regular file", r.stderr)

    def test_devices_fifos_and_stdout_are_written_in_place(self):
        src = self.write("in.csv", SEQUENCE)
        r = run("replay", src, "--out", "-")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(r.stdout.startswith("frame,theta_hat,theta_gt,area,sigma,action"), r.stdout)
        self.assertEqual(len(r.stdout.splitlines()), 8)  # the table is not mixed into it
        r = run("replay", src, "--metrics", "/dev/stdout", "-q")
        self.assertEqual(json.loads(r.stdout)["frames"], 7)
        # A character device stays one (as root the old temp-and-rename replaced it with a file).
        dev = os.path.join(self.dir, "null")
        os.mknod(dev, 0o666 | __import__("stat").S_IFCHR, os.makedev(1, 3))
        self.assertEqual(run("replay", src, "--out", dev, "-q").returncode, 0)
        self.assertTrue(__import__("stat").S_ISCHR(os.stat(dev).st_mode))
        fifo = os.path.join(self.dir, "fifo")
        os.mkfifo(fifo)
        p = subprocess.Popen([BINARY, "replay", src, "--out", fifo, "-q"], stderr=subprocess.PIPE, text=True)
        with open(fifo) as f:
            lines = f.read().splitlines()
        self.assertEqual(p.wait(timeout=30), 0, p.stderr.read())
        self.assertEqual(len(lines), 8)
        self.assertTrue(__import__("stat").S_ISFIFO(os.stat(fifo).st_mode))

    # Issue 9, finding 7: a stream without newlines ate memory, then said "is empty".
    def test_dev_zero_fails_fast_with_the_right_message(self):
        r = subprocess.run([BINARY, "replay", "/dev/zero"], capture_output=True, text=True, timeout=20)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("/dev/zero:1: line is longer than 1048576 bytes", r.stderr)
        self.assertLess(len(r.stderr), 400)

    def test_flag_for_unused_plugin_is_an_error(self):
        src = self.write("in.csv", SEQUENCE)
        r = run("replay", src, "--policy", "freeze", "--alpha", 0.2)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("--alpha", r.stderr)

    def test_bad_config_names_file_and_line(self):
        src = self.write("in.csv", SEQUENCE)
        cfg = self.write("g.yaml", "gate:\n  proxies: [area]\n  area:\n    plugin: confgate/AreaProxy\n"
                         "    tau_areaa: 0.1\n")
        r = run("replay", src, "--config", cfg)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("g.yaml:5", r.stderr)
        self.assertIn("unknown parameter 'tau_areaa'", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
