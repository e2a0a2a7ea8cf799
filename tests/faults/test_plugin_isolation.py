#!/usr/bin/env python3
"""Plugins that misbehave inside a running gate node (fixtures in
tests/fixtures/misbehaving): a proxy that throws, one that returns NaN, one
that hangs for a while, one that never returns, a policy that throws. Each
time the frame HOLDs, the fault is reported, the commands stay finite, the
UGV is never left without commands, and the node runs to its end. A hang
longer than the UGV's deadline puts it in its safe behaviour (the watchdog's
PLUGIN_TIMEOUT holds never revive it) until fresh commands return; a hang
longer than escalation.after_s makes the gate publish SAFE.
One process per case: camera, gate and consumer stages together.
Usage: test_plugin_isolation.py CONFGATE_BINARY FIXTURE_DIR"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

BINARY, FIXTURES = sys.argv[1], sys.argv[2]
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import test_domain  # noqa: E402

DOMAIN = test_domain(90, 60)


def gate_yaml(proxy_params, policy="plugin: confgate/FreezeHold"):
    return ("gate:\n  proxies: [area, bad]\n  area:\n    plugin: confgate/AreaProxy\n"
            f"  bad:\n    plugin: fixture/MisbehavingProxy\n{proxy_params}  hold_policy:\n    {policy}\n")


class PluginIsolation(unittest.TestCase):
    def run_node(self, gate, duration=4, isolation="thread"):
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "gate.yaml"), "w") as f:
                f.write(gate)
            with open(os.path.join(d, "node.yaml"), "w") as f:
                f.write(f"node:\n  name: iso\n  domain: {DOMAIN}\n  interfaces: [127.0.0.1]\n  duration_s: {duration}\n"
                        "  report: report.json\n"
                        "  camera:\n    namespace: uav1\n    rate_hz: 30\n"
                        "    source: {plugin: confgate/SimulatedCamera, scenario: loop, frames: 100000}\n"
                        "    predictor: {name: pinhole}\n    wait_for_subscribers_s: 3\n"
                        "  gate:\n    namespaces: [uav1]\n    config: gate.yaml\n    plugin_budget_ms: 100\n"
                        f"    isolation: {isolation}\n"
                        "  consumer:\n    namespace: uav1\n    deadline_s: 0.3\n    command_log: commands.csv\n")
            env = dict(os.environ, CONFGATE_PLUGIN_PATH=FIXTURES)
            r = subprocess.run([BINARY, "node", "--config", os.path.join(d, "node.yaml"), "-q"], env=env,
                               capture_output=True, text=True, timeout=duration + 30)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(os.path.join(d, "report.json")) as f:
                rep = json.load(f)
            with open(os.path.join(d, "commands.csv")) as f:
                self.commands = list(csv.DictReader(f))
        return rep["gate"][0], rep["consumer"], rep["camera"]

    def assert_ugv_safe(self, u, g):
        self.assertEqual(u["invalid_commands"], 0)
        self.assertEqual(u["lost_on_topic"], 0)
        # every command the gate issued arrived
        self.assertEqual(u["received"], g["executed"] + g["held"] + g["safe_commands"])

    def assert_safe_through_each_hang(self, u, g):
        # Each 600 ms hang outlasts the 0.3 s deadline: safe once per hang, back when it returns.
        self.assertEqual(u["safe_entries_by_cause"]["deadline"], g["plugin_hangs"])
        self.assertEqual(u["recoveries"], g["plugin_hangs"] - (1 if g["hung_at_exit"] else 0))
        self.assertEqual(g["escalation"]["escalations"], 0)  # 0.6 s < after_s = 2 s

    def test_proxy_that_throws(self):
        g, u, cam = self.run_node(gate_yaml("    mode: throw\n    first: 10\n    every: 10\n"))
        faults = g["plugin_faults"]
        # Every 10th frame throws: about a tenth of the frames, each held.
        self.assertGreaterEqual(faults["proxy_threw"], cam["published"] // 10 - 1)
        self.assertLessEqual(faults["proxy_threw"], cam["published"] // 10 + 1)
        self.assertEqual(faults["frames"], faults["proxy_threw"])
        self.assertGreaterEqual(g["held"], faults["proxy_threw"])
        self.assertIn("proxy 'bad' (fixture/MisbehavingProxy) threw", g["last_error"])
        self.assertEqual(u["safe_entries"], 0)
        self.assert_ugv_safe(u, g)

    def test_proxy_that_returns_nan(self):
        g, u, cam = self.run_node(gate_yaml("    mode: nan\n    first: 5\n    every: 5\n"))
        self.assertGreaterEqual(g["plugin_faults"]["proxy_non_finite"], cam["published"] // 5 - 1)
        self.assertIn("non-finite value", g["last_error"])
        self.assert_ugv_safe(u, g)

    def test_a_thread_a_plugin_leaves_running_never_crashes_the_shutdown(self):
        # The library stays mapped until exit (RTLD_NODELETE): unloading the
        # plugin never pulls its code from under the thread (it was a SIGSEGV).
        for isolation in ("thread", "inline"):
            with self.subTest(isolation=isolation):
                g, u, cam = self.run_node(gate_yaml("    mode: thread\n    first: 5\n    every: 1000000\n"),
                                          duration=3, isolation=isolation)
                self.assertGreater(g["executed"], 0)
                self.assert_ugv_safe(u, g)

    def test_policy_that_throws(self):
        # The proxy fails every 2nd frame (NaN), so the gate HOLDs and asks the
        # policy, which throws every time: each HOLD freezes instead.
        g, u, _ = self.run_node(gate_yaml("    mode: nan\n    first: 2\n    every: 2\n",
                                          "plugin: fixture/MisbehavingPolicy\n    mode: throw\n    every: 1"))
        self.assertGreater(g["held"], 40)
        self.assertEqual(g["plugin_faults"]["policy_threw"], g["held"])
        self.assertIn("threw: the previous command was held", g["last_error"])
        self.assert_ugv_safe(u, g)

    def test_proxy_that_hangs_for_a_while(self):
        # 600 ms hangs on frames 30, 70, 110: past the 100 ms budget each time.
        g, u, _ = self.run_node(gate_yaml("    mode: hang\n    first: 30\n    every: 40\n    hang_ms: 600\n"), duration=5)
        self.assertGreaterEqual(g["plugin_hangs"], 3)
        self.assertGreaterEqual(g["timeout_commands"], 3)  # freeze HOLDs while it hung
        self.assertEqual(len(g["unhang_events"]), g["plugin_hangs"] - (1 if g["hung_at_exit"] else 0))
        self.assert_safe_through_each_hang(u, g)
        self.assertEqual(g["rejected"], 0)      # 18 frames per hang fit the queue; none dropped
        self.assert_ugv_safe(u, g)
        # The UGV's command log: one row per command, the freeze HOLDs repeat the last heading.
        self.assertEqual(len(self.commands), u["received"])
        timeouts = [i for i, c in enumerate(self.commands) if c["source"] == "plugin_timeout"]
        self.assertEqual(len(timeouts), g["timeout_commands"])
        for i in timeouts:
            self.assertEqual(self.commands[i]["action"], "HOLD")
            self.assertEqual(self.commands[i]["reason"], "PLUGIN_TIMEOUT")
            # The last published command, hold count and sequence as one unit (finding 8):
            self.assertEqual(float(self.commands[i]["heading"]), float(self.commands[i - 1]["heading"]))
            self.assertEqual(self.commands[i]["sequence"], self.commands[i - 1]["sequence"])
            self.assertEqual(int(self.commands[i]["hold_count"]), int(self.commands[i - 1]["hold_count"]) + 1)
        # ...and never after the fresh command of the frame it covered for.
        for i in timeouts:
            later = [c for c in self.commands[i + 1:] if c["reason"] != "PLUGIN_TIMEOUT"]
            if later:  # (none when the run ended inside a hang)
                self.assertGreater(int(later[0]["sequence"]), int(self.commands[i]["sequence"]))

    def test_inline_isolation_still_feeds_the_ugv_during_a_hang(self):
        # Plugins on the DDS thread: the watchdog (status thread) still freezes commands.
        g, u, _ = self.run_node(gate_yaml("    mode: hang\n    first: 30\n    every: 40\n    hang_ms: 600\n"), duration=5,
                                isolation="inline")
        self.assertGreaterEqual(g["plugin_hangs"], 3)
        self.assertGreaterEqual(g["timeout_commands"], 3)
        self.assert_safe_through_each_hang(u, g)
        self.assert_ugv_safe(u, g)

    def assert_escalated_during_the_hang(self, g, u):
        # Safe at the UGV's deadline, SAFE from the gate 2 s (after_s) into the hang, safe to the end.
        self.assertEqual(u["safe_entries"], 1)
        self.assertEqual(u["recoveries"], 0)
        self.assertTrue(u["safe_at_exit"])
        self.assertEqual(g["escalation"]["escalations"], 1)
        self.assertGreater(g["commands_by_reason"]["ESCALATED"], 0)
        hang_to_safe = g["escalation"]["escalation_events"][0] - g["hang_events"][0]
        print(json.dumps({"hang_to_safe_s": hang_to_safe}))
        # The hang is noticed budget (0.1 s) after it began; SAFE when the HOLD period passes 2 s.
        self.assertGreater(hang_to_safe, 1.7)
        self.assertLess(hang_to_safe, 2.4)

    def test_proxy_that_never_returns_on_the_dds_thread(self):
        # Isolation inline: DDS cannot be torn down under a running callback;
        # the node still ends on time, with its report written.
        g, u, _ = self.run_node(gate_yaml("    mode: hang\n    first: 20\n    every: 1000000\n    hang_ms: 100000000\n"),
                                duration=4, isolation="inline")
        self.assertTrue(g["hung_at_exit"])
        self.assertGreaterEqual(g["timeout_commands"], 10)
        self.assert_escalated_during_the_hang(g, u)
        self.assertEqual(u["invalid_commands"], 0)

    def test_proxy_that_never_returns(self):
        g, u, _ = self.run_node(gate_yaml("    mode: hang\n    first: 20\n    every: 1000000\n    hang_ms: 100000000\n"),
                                duration=4)
        self.assertEqual(g["plugin_hangs"], 1)
        self.assertTrue(g["hung_at_exit"])
        self.assertGreaterEqual(g["timeout_commands"], 10)  # ~3 s of freeze HOLDs every 0.2 s
        self.assertGreater(g["rejected"], 0)  # the queue filled up: further detections dropped and counted
        self.assert_escalated_during_the_hang(g, u)
        self.assert_ugv_safe(u, g)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
