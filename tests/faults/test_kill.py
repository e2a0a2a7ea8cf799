#!/usr/bin/env python3
"""Faults with real processes (loopback, default transport with shared memory):
- kill -9 of the UAV camera mid-stream: the gate reports the stream stale
  within 1 s and HOLDs; a restarted camera gets commands flowing within 2 s;
- kill -9 of the gate: the UGV notices within its deadline and enters its
  safe behaviour; a restarted gate takes over;
- the shared-memory files a killed process leaves in /dev/shm never stop a
  new start.
Each test bounds its own duration and kills what it started.
Usage: test_kill.py CONFGATE_BINARY"""
import glob
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest

BINARY = sys.argv[1]
DOMAIN = 60 + os.getpid() % 100


def node_yaml(name, duration, body, report):
    return (f"node:\n  name: {name}\n  domain: {DOMAIN}\n  interfaces: [127.0.0.1]\n  duration_s: {duration}\n"
            f"  report: {report}\n" + body)


CAMERA = ("  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
          "    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n")


class Kill(unittest.TestCase):
    @classmethod
    def tearDownClass(cls):
        # Killed processes leave shared-memory files behind; remove the unused ones.
        subprocess.run(["fastdds", "shm", "clean"], capture_output=True, timeout=60)

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.procs = []

    def tearDown(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()
        self.tmp.cleanup()

    def start(self, name, text):
        path = os.path.join(self.dir, name + ".yaml")
        with open(path, "w") as f:
            f.write(text)
        p = subprocess.Popen([BINARY, "node", "--config", path, "-q"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True)
        self.procs.append(p)
        return p

    def report(self, name):
        with open(os.path.join(self.dir, name)) as f:
            return json.load(f)

    def finish(self, *procs):
        for p in procs:
            out, _ = p.communicate(timeout=60)
            self.assertEqual(p.returncode, 0, out)

    def test_kill_uav_then_restart(self):
        gate = self.start("gate", node_yaml("gate", 9, "  gate:\n    namespaces: [uav1]\n", "gate.json"))
        ugv = self.start("ugv", node_yaml("ugv", 9.5, "  consumer:\n    namespace: uav1\n    deadline_s: 1.0\n", "ugv.json"))
        time.sleep(1.0)
        cam = self.start("cam1", node_yaml("cam1", 0, CAMERA, "cam1.json"))
        time.sleep(2.0)
        cam.send_signal(signal.SIGKILL)
        killed = time.time()
        cam.wait()
        time.sleep(1.5)
        restarted = time.time()
        cam2 = self.start("cam2", node_yaml("cam2", 2.5, CAMERA, "cam2.json"))
        self.finish(cam2, gate, ugv)
        g = self.report("gate.json")["gate"][0]
        stale_after = [t - killed for t in g["stale_events"] if t > killed]
        resumed_after = [t - restarted for t in g["resume_events"] if t > restarted]
        self.assertTrue(stale_after, g)
        self.assertLess(stale_after[0], 1.0)           # stale reported within 1 s of the kill
        self.assertGreaterEqual(g["stale_commands"], 3)  # and HOLD commands issued meanwhile
        self.assertTrue(resumed_after, g)
        self.assertLess(resumed_after[0], 2.0)           # commands again within 2 s of the restart
        self.assertEqual(g["rejected"], 0)
        print(f"UAV kill -9: stale after {stale_after[0]:.3f} s; restart: resumed after {resumed_after[0]:.3f} s")

    def test_kill_gate_then_restart(self):
        ugv = self.start("ugv", node_yaml("ugv", 10, "  consumer:\n    namespace: uav1\n    deadline_s: 0.3\n", "ugv.json"))
        gate = self.start("gate1", node_yaml("gate1", 0, "  gate:\n    namespaces: [uav1]\n", "gate1.json"))
        time.sleep(1.0)
        cam = self.start("cam", node_yaml("cam", 8, CAMERA, "cam.json"))
        time.sleep(2.5)
        gate.send_signal(signal.SIGKILL)
        killed = time.time()
        gate.wait()
        leftovers = glob.glob("/dev/shm/fastrtps_*")
        time.sleep(1.0)
        restarted = time.time()
        gate2 = self.start("gate2", node_yaml("gate2", 4, "  gate:\n    namespaces: [uav1]\n", "gate2.json"))
        self.finish(gate2, cam, ugv)
        u = self.report("ugv.json")["consumer"]
        safe_after = [t - killed for t in u["safe_events"] if t > killed]
        recovered_after = [t - restarted for t in u["recovery_events"] if t > restarted]
        self.assertTrue(safe_after, u)
        self.assertLess(safe_after[0], 0.3 + 0.15)  # its deadline plus one watchdog tick
        self.assertTrue(recovered_after, u)
        self.assertLess(recovered_after[0], 5.0)    # the restarted gate took over (process start + discovery)
        self.assertGreater(self.report("gate2.json")["gate"][0]["received"], 30)
        print(f"gate kill -9: UGV safe after {safe_after[0]:.3f} s; new gate took over after {recovered_after[0]:.3f} s; "
              f"{len(leftovers)} shared-memory files left by the killed gate did not stop it")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
