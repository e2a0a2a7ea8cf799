#!/usr/bin/env python3
"""Beyond one machine: the UAV camera node and the gate (+ UGV) nodes run in
two network namespaces joined by a veth pair that this test creates and
removes (iproute2, root). Traffic crosses only that link, on addresses that
exist only inside those namespaces; UDP transport, so shared memory cannot
short-cut the network. Usage: test_netns.py CONFGATE_BINARY"""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

BINARY = sys.argv[1]
TAG = str(os.getpid() % 100000)
UAV_NS, GATE_NS = f"cg_uav{TAG}", f"cg_gate{TAG}"
UAV_IF, GATE_IF = f"cgu{TAG}", f"cgg{TAG}"
UAV_IP, GATE_IP = "10.77.0.1", "10.77.0.2"


def ip(*args):
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True)


class NetworkNamespaces(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if os.geteuid() != 0:
            raise RuntimeError("this test creates network namespaces and needs root (CI runs as root)")
        ip("netns", "add", UAV_NS)
        ip("netns", "add", GATE_NS)
        ip("link", "add", UAV_IF, "type", "veth", "peer", "name", GATE_IF)
        for ns, dev, addr in [(UAV_NS, UAV_IF, UAV_IP), (GATE_NS, GATE_IF, GATE_IP)]:
            ip("link", "set", dev, "netns", ns)
            ip("-n", ns, "addr", "add", addr + "/24", "dev", dev)
            ip("-n", ns, "link", "set", dev, "up")
            ip("-n", ns, "link", "set", "lo", "up")
            ip("-n", ns, "route", "add", "224.0.0.0/4", "dev", dev)  # DDS multicast discovery over the link

    @classmethod
    def tearDownClass(cls):
        for ns in (UAV_NS, GATE_NS):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)  # removes the veth pair too

    def test_commands_flow_across_the_link(self):
        with tempfile.TemporaryDirectory() as d:
            def config(name, addr, duration, body):
                path = os.path.join(d, name + ".yaml")
                with open(path, "w") as f:
                    f.write(f"node:\n  name: {name}\n  domain: 7\n  transport: udp\n  interfaces: [{addr}]\n"
                            f"  duration_s: {duration}\n  report: {name}.json\n{body}")
                return path

            def start(ns, path):
                return subprocess.Popen(["ip", "netns", "exec", ns, BINARY, "node", "--config", path, "-q"],
                                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

            gate = start(GATE_NS, config("gate", GATE_IP, 6, "  gate:\n    namespaces: [uav1]\n"))
            ugv = start(GATE_NS, config("ugv", GATE_IP, 6.5, "  consumer:\n    namespace: uav1\n"))
            time.sleep(1.5)
            cam = start(UAV_NS, config("cam", UAV_IP, 3, "  camera:\n    namespace: uav1\n"
                                       "    source: {plugin: confgate/SimulatedCamera, frames: 200}\n"
                                       "    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n"))
            for p in (cam, gate, ugv):
                out, _ = p.communicate(timeout=60)
                self.assertEqual(p.returncode, 0, out)
            report = lambda n: json.load(open(os.path.join(d, n + ".json")))
            published = report("cam")["camera"]["published"]
            received = report("gate")["gate"][0]["received"]
            commands = report("ugv")["consumer"]
            self.assertGreater(published, 70)
            self.assertGreaterEqual(received, 0.8 * published)
            self.assertGreaterEqual(commands["received"], received)
            self.assertEqual(commands["lost"], 0)
            print(f"across the veth link: published {published}, gate received {received}, "
                  f"UGV got {commands['received']}, p99 {commands['latency_ms']['p99']} ms")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
