#!/usr/bin/env python3
"""`confgate-bench latency` and `fleet` on a small scale: they run, every
ping gets its reply, every detection of the fleet gets its command back,
and the printed figures add up. (The full-size numbers in docs/performance.md come
from the same commands with larger arguments.)
Usage: test_dds_bench.py CONFGATE_BENCH_BINARY"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import test_domain  # noqa: E402

BINARY = sys.argv[1]
LAST_LINE = re.compile(r"^pairs=(\d+) gates=(\d+) sent=(\d+) handled=(\d+) lost=(-?\d+) p50_ms=([\d.]+) "
                       r"p99_ms=([\d.]+) gate_cpu_percent=([\d.]+) rss_mb=([\d.]+)$")


class Bench(unittest.TestCase):
    def test_latency_small(self):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([BINARY, "latency", "--samples", "100", "--transport", "udp", "--out", d,
                                "--domain", str(test_domain(120, 90, width=3))],
                               capture_output=True, text=True, timeout=120)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            for peer in ("minimal Fast DDS ping-pong, udp", "raw echo \\(confgate DDS layer\\), udp",
                         "confgate gate node \\(isolation auto\\), udp"):
                self.assertRegex(r.stdout, peer + r" \| [\d.]+ \| [\d.]+ \| 100 / 100 \|")
            ratio = float(re.search(r"gate / minimal ping-pong, udp: ([\d.]+)", r.stdout).group(1))
            self.assertGreater(ratio, 0.5)  # a ratio of real round trips, not a placeholder
            self.assertLess(ratio, 20)

    def run_fleet(self, *args):
        with tempfile.TemporaryDirectory() as d:
            r = subprocess.run([BINARY, "fleet", *args, "--out", d, "--domain", str(test_domain(20, 100))],
                               capture_output=True, text=True, timeout=240)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            last = r.stdout.strip().splitlines()[-1]
            m = LAST_LINE.match(last)
            self.assertIsNotNone(m, r.stdout)
            return r.stdout, [float(x) for x in m.groups()]

    def test_fleet_one_gate_with_receive_port_groups(self):
        # 70 namespaces > 32: the gate's input readers listen on 3 ports of their own.
        out, (pairs, gates, sent, handled, lost, p50, p99, cpu, rss) = self.run_fleet(
            "--pairs", "70", "--seconds", "2")
        self.assertEqual((pairs, gates), (70, 1))
        self.assertEqual(sent, 70 * 30 * 2)
        self.assertEqual(handled, sent)
        self.assertEqual(lost, 0)
        self.assertLessEqual(p50, p99)
        self.assertGreater(cpu, 0)
        self.assertGreater(rss, 10)
        self.assertIn("| gate processes (shards) / namespaces gated | 1 / 70 |", out)
        self.assertIn("load from 1 Cyclone DDS process", out)  # the default generator
        # Then the same load through a raw echo: every detection answered, and the gate's CPU per
        # detection as a ratio to the echo's, both measured in this run.
        m = re.search(r"^cpu_per_detection: gate_us=([\d.]+) echo_us=([\d.]+) ratio=([\d.]+)$", out, re.M)
        self.assertIsNotNone(m, out)
        gate_us, echo_us, ratio = (float(x) for x in m.groups())
        self.assertGreater(echo_us, 0)
        self.assertAlmostEqual(ratio, gate_us / echo_us, delta=0.01 + 0.01 * ratio)
        self.assertIn("| raw echo (same DDS layer and types, no gating): lost / CPU per detection beyond idle | 0 /",
                      out)

    def test_fleet_with_fast_dds_load_generators(self):
        # The other generator: Fast DDS, two processes, each its share of the pairs.
        out, (pairs, gates, sent, handled, lost, *_rest) = self.run_fleet(
            "--pairs", "12", "--loaders", "2", "--seconds", "2", "--load", "fastdds", "--echo", "false")
        self.assertIn("load from 2 Fast DDS processes", out)
        self.assertEqual(sent, 12 * 30 * 2)
        self.assertEqual(handled, sent)
        self.assertEqual(lost, 0)

    def test_fleet_sharded_over_two_gates(self):
        # Without offered deadlines (node.offer_deadlines: false), gates and generators alike.
        out, (pairs, gates, sent, handled, lost, *_rest) = self.run_fleet(
            "--pairs", "20", "--gates", "2", "--seconds", "2", "--offer-deadlines", "false", "--echo", "false")
        self.assertIn("no deadlines offered", out)
        self.assertEqual((pairs, gates), (20, 2))
        self.assertEqual(handled, sent)  # every detection reached the one shard that gates it
        self.assertEqual(lost, 0)
        self.assertIn("| gate processes (shards) / namespaces gated | 2 / 20 |", out)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
