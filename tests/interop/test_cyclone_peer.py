#!/usr/bin/env python3
"""A confgate gate node (Fast DDS, UDP-only transport) serves a Cyclone DDS
peer on the ROS 2 topic and type names: the peer publishes detections and
checks the heading commands it gets back. Loopback only.
Usage: test_cyclone_peer.py CONFGATE_BINARY CYCLONE_PEER"""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

BINARY, PEER = sys.argv[1], sys.argv[2]
DOMAIN = 30 + os.getpid() % 100
CYCLONE_LOOPBACK = ('<CycloneDDS><Domain id="any"><General><Interfaces>'
                    '<NetworkInterface address="127.0.0.1" multicast="true"/>'
                    '</Interfaces></General></Domain></CycloneDDS>')


class CyclonePeer(unittest.TestCase):
    def test_cyclone_detections_in_commands_out(self):
        with tempfile.TemporaryDirectory() as d:
            cfg = os.path.join(d, "gate.yaml")
            with open(cfg, "w") as f:
                f.write(f"node:\n  name: gate\n  domain: {DOMAIN}\n  transport: udp\n  interfaces: [127.0.0.1]\n"
                        f"  duration_s: 12\n  report: gate.json\n  gate:\n    namespaces: [peer1]\n")
            gate = subprocess.Popen([BINARY, "node", "--config", cfg, "-q"], stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, text=True)
            time.sleep(1.0)
            env = dict(os.environ, CYCLONEDDS_URI=CYCLONE_LOOPBACK)
            peer = subprocess.run([PEER, str(DOMAIN), "peer1", "150", "30"], capture_output=True, text=True,
                                  timeout=60, env=env)
            gate_out, _ = gate.communicate(timeout=60)
            self.assertEqual(gate.returncode, 0, gate_out)
            result = json.loads(peer.stdout.strip().splitlines()[-1])
            self.assertEqual(peer.returncode, 0, peer.stdout + peer.stderr)
            self.assertEqual(result["invalid"], 0)
            self.assertGreaterEqual(result["received"], 135)
            with open(os.path.join(d, "gate.json")) as f:
                g = json.load(f)["gate"][0]
            self.assertGreaterEqual(g["received"], 135)
            self.assertEqual(g["rejected"], 0)
            print(f"cyclone peer: {result}")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
