#!/usr/bin/env python3
"""`confgate-bench latency` and `fleet` on a small scale: they run, every
ping gets its reply, nothing is lost on the reliable topic. (The full-size
numbers in the README come from the same commands with their defaults.)
Usage: test_dds_bench.py CONFGATE_BENCH_BINARY"""
import re
import subprocess
import sys
import tempfile
import unittest

BINARY = sys.argv[1]


class Bench(unittest.TestCase):
    def test_latency_small(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([BINARY, "latency", "--samples", "100", "--out", d], capture_output=True,
                               text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertRegex(r.stdout, r"raw Fast DDS echo .*\| 100 / 100 \|")
            self.assertRegex(r.stdout, r"confgate gate node .*\| 100 / 100 \|")
            self.assertIn("gate adds", r.stdout)

    def test_fleet_small(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([BINARY, "fleet", "--pairs", "10", "--seconds", "2", "--out", d],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("| commands lost on the reliable topic | 0 |", r.stdout)
            handled = int(re.search(r"sent / handled by the gate \| \d+ / (\d+)", r.stdout).group(1))
            self.assertGreater(handled, 500)  # 10 pairs x 30 Hz x 2 s = 600 sent


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
