#!/usr/bin/env python3
"""`confgate node --respawn`: a gate whose proxy plugin segfaults is
restarted by its supervisor with backoff; the UGV is in its safe behaviour
meanwhile and leaves it when the restarted gate's fresh commands arrive; the
restart is counted in the report. A node that keeps dying is given up on.
Usage: test_respawn.py CONFGATE_BINARY FIXTURE_DIR"""
import json
import os
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import ProcessTest, test_domain  # noqa: E402

BINARY, FIXTURES = sys.argv[1], sys.argv[2]
DOMAIN = test_domain(20, 10)


class Respawn(ProcessTest):
    def start(self, name, body, duration, *flags):
        path = os.path.join(self.dir, name + ".yaml")
        with open(path, "w") as f:
            # UDP: a process killed inside a shared-memory read can leave its port
            # unusable for the restarted node, which gets the same port (Fast DDS 2.9).
            f.write(f"node:\n  name: {name}\n  domain: {DOMAIN}\n  transport: udp\n  interfaces: [127.0.0.1]\n"
                    f"  duration_s: {duration}\n"
                    f"  report: {name}.json\n" + body)
        p = subprocess.Popen([BINARY, "node", "--config", path, "-q", *flags], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, env=dict(os.environ, CONFGATE_PLUGIN_PATH=FIXTURES))
        self.procs.append(p)
        return p

    def report(self, name):
        with open(os.path.join(self.dir, name + ".json")) as f:
            return json.load(f)

    def gate_config(self, mode):
        with open(os.path.join(self.dir, "gate_plugins.yaml"), "w") as f:
            f.write("gate:\n  proxies: [area, bad]\n  area:\n    plugin: confgate/AreaProxy\n"
                    f"  bad:\n    plugin: fixture/MisbehavingProxy\n    mode: {mode}\n    first: 40\n    every: 1000000\n"
                    f"    marker: {self.dir}/crashed\n  hold_policy:\n    plugin: confgate/FreezeHold\n")
        return "  gate:\n    namespaces: [uav1]\n    config: gate_plugins.yaml\n"

    def test_a_gate_that_segfaults_is_restarted(self):
        ugv = self.start("ugv", "  consumer:\n    namespace: uav1\n    deadline_s: 0.3\n", 9)
        gate = self.start("gate", "  record: gate.mcap\n" + self.gate_config("crash_once"), 8, "--respawn")
        time.sleep(1.0)
        cam = self.start("cam", "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
                         "    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n", 6.5)
        for p in (cam, gate, ugv):
            out, _ = p.communicate(timeout=60)
            self.assertEqual(p.returncode, 0, out)
        g = self.report("gate")
        sup = g["supervisor"]
        self.assertEqual(sup["restarts"], 1)
        self.assertIn(sup["crashes"][0]["signal"], (11, 6))  # SIGSEGV (SIGABRT when ASan catches it first)
        self.assertEqual(sup["outcome"], "finished")
        # The restarted gate served the rest of the run.
        print(json.dumps({k: g["gate"][0][k] for k in ("received", "executed", "held", "first_sequence")}))
        self.assertGreater(g["gate"][0]["received"], 30)
        u = self.report("ugv")["consumer"]
        self.assertGreaterEqual(u["safe_entries"], 1)   # no commands while the gate was down
        self.assertGreaterEqual(u["recoveries"], 1)     # fresh commands again from the new gate
        # The recording of the run that died keeps its closed chunks (one per second); the restart
        # records to a file of its own instead of truncating it. Both read back.
        self.assertEqual(g["record"]["file"], os.path.join(self.dir, "gate.restart1.mcap"))
        cut = subprocess.run([BINARY, "bag", "info", "--json", os.path.join(self.dir, "gate.mcap")],
                             capture_output=True, text=True, timeout=60)
        self.assertEqual(cut.returncode, 0, cut.stderr)
        self.assertIn("warning", cut.stderr)
        before = json.loads(cut.stdout)
        self.assertTrue(before["cut"].endswith("(no footer)") or "past the end" in before["cut"], before["cut"])
        self.assertGreater(before["messages"], 0)
        replayed = subprocess.run([BINARY, "replay", os.path.join(self.dir, "gate.mcap"), "--topic", "/uav1/detections",
                                   "-q"], capture_output=True, text=True, timeout=60)
        self.assertEqual(replayed.returncode, 0, replayed.stderr)
        self.assertIn("read the complete chunks before the cut", replayed.stderr)
        after = subprocess.run([BINARY, "bag", "info", "--json", os.path.join(self.dir, "gate.restart1.mcap")],
                               capture_output=True, text=True, timeout=60)
        self.assertEqual(after.returncode, 0, after.stderr)
        self.assertNotIn("cut", json.loads(after.stdout))
        self.assertEqual(json.loads(after.stdout)["messages"], g["record"]["messages"])
        print(json.dumps({"recording of the run that died": before["messages"], "cut": before["cut"]}))
        recovery = u["recovery_events"][0] - u["safe_events"][0]
        print(json.dumps({"respawn": {"ugv_safe_for_s": recovery, "supervisor": sup}}))
        self.assertLess(recovery, 5.0)  # backoff 0.5 s + start-up + discovery

    def run_gate_whose_plugin_exits(self, gate_extra, *flags):
        """A gate whose proxy calls _Exit(0) from the 5th frame on, fed by a camera; its output."""
        with open(os.path.join(self.dir, "gate_plugins.yaml"), "w") as f:
            f.write("gate:\n  proxies: [bad]\n  bad:\n    plugin: fixture/MisbehavingProxy\n    mode: exit\n"
                    "    first: 5\n    every: 1\n")
        gate = self.start("gate", "  gate:\n    namespaces: [uav1]\n    config: gate_plugins.yaml\n" + gate_extra, 20,
                          *flags)
        time.sleep(0.5)
        cam = self.start("cam", "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
                         "    predictor: {name: pinhole}\n", 12)
        out, _ = gate.communicate(timeout=40)
        cam.kill()
        self.assertEqual(gate.returncode, 3, out)
        self.assertIn("exited with status 0 before its run ended", out)
        return self.report("gate")["supervisor"]

    def test_a_plugin_that_exits_with_status_0_is_a_fault_not_an_end(self):
        # _Exit(0) inside a proxy: the child never says its run ended, so the
        # supervisor restarts it (and here gives up) instead of calling it finished.
        sup = self.run_gate_whose_plugin_exits("", "--respawn", "--max-restarts", "1")
        self.assertEqual(sup["outcome"], "gave up")
        self.assertEqual([c["signal"] for c in sup["crashes"]], [0, 0])

    def test_without_respawn_a_plugins_exit_is_still_a_fault(self):
        # The node runs under its supervisor even without --respawn: _Exit(0)
        # from a proxy (in a worker thread) ends it with status 3 and a report
        # that says so, never with 0 as if the run had ended.
        sup = self.run_gate_whose_plugin_exits("    isolation: thread\n")
        self.assertEqual(sup["outcome"], "ended by a plugin")
        self.assertEqual(sup["restarts"], 0)

    def test_a_node_that_keeps_dying_is_given_up_on(self):
        # crash_once with a marker that cannot be written: it crashes every time.
        with open(os.path.join(self.dir, "gate_plugins.yaml"), "w") as f:
            f.write("gate:\n  proxies: [bad]\n  bad:\n    plugin: fixture/MisbehavingProxy\n    mode: crash_once\n"
                    "    first: 1\n    every: 1\n    marker: /nonexistent/dir/marker\n")
        gate = self.start("gate", "  gate:\n    namespaces: [uav1]\n    config: gate_plugins.yaml\n", 20,
                          "--respawn", "--max-restarts", "2")
        time.sleep(0.5)
        cam = self.start("cam", "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
                         "    predictor: {name: pinhole}\n", 12)
        out, _ = gate.communicate(timeout=40)
        cam.kill()
        self.assertEqual(gate.returncode, 3, out)
        self.assertIn("not restarting: --max-restarts 2 reached", out)
        sup = self.report("gate")["supervisor"]
        self.assertEqual(sup["restarts"], 2)
        self.assertEqual(len(sup["crashes"]), 3)
        self.assertEqual(sup["outcome"], "gave up")
        # Backoff doubles: 0.5 s then 1 s between the crashes, at least.
        gaps = [b["after_s"] - a["after_s"] for a, b in zip(sup["crashes"], sup["crashes"][1:])]
        self.assertGreater(gaps[0], 0.5)
        self.assertGreater(gaps[1], 1.0)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
