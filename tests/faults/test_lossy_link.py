#!/usr/bin/env python3
"""20% packet loss and 20% reordering on the UGV's link (netem is not
available here: the kernel has no sch_netem, so the UGV's participant runs
confgate's impaired UDP transport, which loses datagrams both ways and
swaps received ones). Reliable heading commands must all arrive, in order:
sequence numbers checked end to end, latency reported.
Usage: test_lossy_link.py CONFGATE_BINARY"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import finish_all, test_domain  # noqa: E402

BINARY = sys.argv[1]
DOMAIN = test_domain(160, 60)


def node_yaml(name, duration, body):
    return (f"node:\n  name: {name}\n  domain: {DOMAIN}\n  transport: udp\n  interfaces: [127.0.0.1]\n"
            f"  duration_s: {duration}\n  report: {name}.json\n" + body)


LOSSY = "  impairment: {loss_percent: 20, reorder_percent: 20, seed: 7}\n"
# Discovery over a lossy link repairs a lost announcement on the builtin
# endpoints' next heartbeat, a second apart. With the gate's link impaired,
# the gate matched the camera's writer 0, 1, 2 or 4 s into the stream in 12
# runs here, and in two CI runs not within 5 s (the gate got 1 and 0 of 149
# frames). So that test streams for 20 s and counts detection loss from the
# gate's first frame. The camera waits up to CAMERA_WAIT_S for a matched
# reader first; gate and UGV outlive the wait and the stream.
DISCOVERY_S = 3.0
CAMERA_WAIT_S = 8.0


class LossyLink(unittest.TestCase):
    def run_link(self, camera_s, gate_impairment="", ugv_impairment=""):
        gate_s = DISCOVERY_S + CAMERA_WAIT_S + camera_s + 2.0
        with tempfile.TemporaryDirectory() as d:
            def start(name, text):
                path = os.path.join(d, name + ".yaml")
                with open(path, "w") as f:
                    f.write(text)
                return subprocess.Popen([BINARY, "node", "--config", path, "-q"], stdout=subprocess.PIPE,
                                        stderr=subprocess.STDOUT, text=True)
            procs = [start("gate", node_yaml("gate", gate_s, gate_impairment + "  gate:\n    namespaces: [uav1]\n")),
                     start("ugv", node_yaml("ugv", gate_s + 2.0, ugv_impairment + "  consumer:\n    namespace: uav1\n    deadline_s: 1.0\n"
                                        f"    command_log: {d}/commands.csv\n"))]
            time.sleep(DISCOVERY_S)  # discovery over the lossy link takes longer
            procs.append(start("cam", node_yaml("cam", camera_s, "  camera:\n    namespace: uav1\n    rate_hz: 30\n"
                                                "    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
                                                "    predictor: {name: pinhole}\n"
                                                f"    wait_for_subscribers_s: {CAMERA_WAIT_S}\n")))
            finish_all(self, procs)
            reports = {}
            for n in ("gate", "ugv", "cam"):
                with open(os.path.join(d, n + ".json")) as f:
                    reports[n] = json.load(f)
            with open(os.path.join(d, "commands.csv")) as f:
                reports["commands"] = list(csv.DictReader(f))
            return reports

    def test_twenty_percent_loss_and_reordering_lose_no_command(self):
        r = self.run_link(5.0, ugv_impairment=LOSSY)
        g, u, link = r["gate"]["gate"][0], r["ugv"]["consumer"], r["ugv"]["impairment"]
        # Every command the gate published: after the camera stops, the gate
        # goes on publishing (stale HOLDs, then SAFE once it escalates).
        published = g["executed"] + g["held"] + g["safe_commands"]
        print(json.dumps({"impairment": link, "latency_ms": u["latency_ms"], "commands": published,
                          "received": u["received"], "first_sequence": [g["first_sequence"], u["first_sequence"]]}))
        # The link really was bad: about a fifth of the datagrams lost each way, some swapped.
        self.assertGreater(link["receive_dropped"], 0.12 * link["received"])
        self.assertGreater(link["send_dropped"], 0.12 * link["sent"])
        self.assertGreater(link["reordered"], 0.05 * link["received"])
        self.assertGreater(g["received"], 120)  # ~30 Hz for 5 s
        # From the first command on (commands written before the gate had
        # discovered the UGV over the lossy link reach nobody: the topic is
        # volatile), every command reached the UGV, in order, none missing.
        startup_gap = u["first_sequence"] - g["first_sequence"]
        self.assertLessEqual(startup_gap, 120)
        self.assertEqual(u["lost_on_topic"], 0)  # RTPS sequence numbers of the command writer: no gap
        self.assertEqual(u["lost"], 0)           # detection sequence numbers carried by the commands: no gap
        self.assertEqual(u["fresh"], g["received"] - g["rejected"] - startup_gap)
        self.assertEqual(u["received"], published - startup_gap)
        # Latency once discovery is done: commands written before the UGV's reader
        # matched wait in the 100-deep history and arrive in one late burst
        # (about 3 s when discovery over the lossy link is slow, with the cores busy).
        rows = r["commands"]
        first = float(rows[0]["wall_time"])
        steady = sorted(float(c["latency_ms"]) for c in rows if float(c["wall_time"]) > first + 1.0)
        self.assertGreater(len(steady), 60)
        self.assertLess(steady[len(steady) // 2], 100.0)

    def test_best_effort_detections_go_missing_on_the_same_link(self):
        # The gate's own link impaired: sensor-data detections are best effort
        # and really go missing (the impairment bites user data), while its
        # reliable commands still all reach the UGV.
        r = self.run_link(20.0, gate_impairment=LOSSY)
        g, u, published = r["gate"]["gate"][0], r["ugv"]["consumer"], r["cam"]["camera"]["published"]
        self.assertGreater(g["received"], 0, "the gate never matched the camera's writer over the lossy link")
        # Frames before the gate's first one went out before the gate had
        # matched the camera's writer: not losses on the link.
        offered = published - g["first_sequence"] + 1
        print(json.dumps({"published": published, "offered": offered, "gate_received": g["received"],
                          "ugv_received": u["received"], "camera_waited_s": r["cam"]["camera"]["waited_for_subscribers_s"]}))
        self.assertGreater(offered, 90)  # at least 3 s of the stream after discovery
        # A fifth is lost, and a best-effort reader also drops a swapped
        # (older) frame arriving after its successor: 0.64-0.76 of the frames
        # offered arrived in 12 runs of a 5 s stream here.
        self.assertLess(g["received"], 0.9 * offered)
        self.assertGreater(g["received"], 0.5 * offered)
        # Commands carry the detection's sequence number, so lost detections
        # show as gaps there; the command topic itself lost nothing.
        self.assertGreater(u["lost"], 0)
        self.assertEqual(u["lost_on_topic"], 0)
        self.assertEqual(u["command_writers"], 1)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
