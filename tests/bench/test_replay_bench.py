#!/usr/bin/env python3
"""`confgate-bench replay` as a smoke test (its numbers are not asserted:
speed is measured by the bench, not by tests), and the property streaming
replay exists for: its memory does not grow with the input's length.
Usage: test_replay_bench.py CONFGATE_BENCH_BINARY"""
import re
import subprocess
import sys
import tempfile
import unittest

BINARY = sys.argv[1]


def bench(rows, directory, repeats=1):
    r = subprocess.run([BINARY, "replay", "--rows", str(rows), "--repeats", str(repeats), "--dir", directory, "--keep"],
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        raise AssertionError(r.stdout + r.stderr)
    last = r.stdout.strip().splitlines()[-1]
    return dict(kv.split("=", 1) for kv in last.split()), r.stdout + r.stderr


class ReplayBench(unittest.TestCase):
    def test_prints_ratios_and_rss_against_the_parse_limit(self):
        with tempfile.TemporaryDirectory() as d:
            values, text = bench(20000, d)
            for key in ("rows", "parse_s", "start_s", "replay_s", "replay_out_s", "ratio_metrics", "ratio_out",
                        "ratio_metrics_no_start", "ratio_out_no_start", "ratio_metrics_min", "ratio_metrics_max",
                        "ratio_out_min", "ratio_out_max", "rss_mb", "rss_out_mb"):
                self.assertIn(key, values)
            self.assertEqual(values["rows"], "20000")
            self.assertGreater(float(values["ratio_metrics"]), 0)
            self.assertGreater(float(values["start_s"]), 0)
            # The ratios follow from the printed times, within their rounding
            # (seconds to 3 decimals, ratios to 2).
            parse, start = float(values["parse_s"]), float(values["start_s"])
            for ratio, seconds in (("ratio_metrics", "replay_s"), ("ratio_out", "replay_out_s")):
                for key, t in ((ratio, float(values[seconds])), (ratio + "_no_start", float(values[seconds]) - start)):
                    expected = t / parse
                    slack = 0.006 + expected * 0.0005 * (2 / t + 1 / parse)
                    self.assertAlmostEqual(float(values[key]), expected, delta=slack, msg=key)
            # One repeat: its ratio is the median and both ends of the range.
            for ratio in ("ratio_metrics", "ratio_out"):
                self.assertEqual(values[ratio + "_min"], values[ratio])
                self.assertEqual(values[ratio + "_max"], values[ratio])
            self.assertRegex(text, r"metrics only .* the parse limit \[")
            with open(f"{d}/decisions.csv") as f:
                self.assertEqual(sum(1 for _ in f), 20001)  # every row decided, plus the header

    def test_headline_ratio_is_the_median_of_the_repeats_ratios(self):
        with tempfile.TemporaryDirectory() as d:
            values, text = bench(20000, d, repeats=3)
            # Each repeat's times, as printed on stderr (3 decimals).
            repeats = [tuple(float(x) for x in m) for m in re.findall(
                r"repeat \d+: process start ([\d.]+) s, parse ([\d.]+) s, replay ([\d.]+) s, replay --out ([\d.]+) s",
                text)]
            self.assertEqual(len(repeats), 3)
            for ratio, column in (("ratio_metrics", 2), ("ratio_out", 3)):
                # The true ratio of each repeat lies between the ratios of its
                # printed times moved by their rounding (0.0005 s each); the
                # k-th smallest true ratio then lies between the k-th smallest
                # of those ends. 0.006: the printed ratio's own rounding.
                lower = sorted((r[column] - 0.0005) / (r[1] + 0.0005) for r in repeats)
                upper = sorted((r[column] + 0.0005) / max(r[1] - 0.0005, 1e-9) for r in repeats)
                own = [r[column] / r[1] for r in repeats]
                for k, key in enumerate(("_min", "", "_max")):
                    printed = float(values[ratio + key])
                    self.assertGreaterEqual(printed, lower[k] - 0.006, msg=(ratio + key, own))
                    self.assertLessEqual(printed, upper[k] + 0.006, msg=(ratio + key, own))
            row = next(line for line in text.splitlines() if "metrics only" in line)
            self.assertIn(f"{float(values['ratio_metrics']):.2f}x the parse limit "
                          f"[{float(values['ratio_metrics_min']):.2f}-{float(values['ratio_metrics_max']):.2f}]", row)

    def test_replay_memory_does_not_grow_with_the_input(self):
        # Held in memory, 20x the rows cost about 250 bytes each (95 MB here); streamed, nothing.
        with tempfile.TemporaryDirectory() as small, tempfile.TemporaryDirectory() as large:
            a, _ = bench(20000, small)
            b, _ = bench(400000, large)
            for key in ("rss_mb", "rss_out_mb"):
                self.assertLess(float(b[key]) - float(a[key]), 8.0, (key, a[key], b[key]))


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
