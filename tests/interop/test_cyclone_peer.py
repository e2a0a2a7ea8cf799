#!/usr/bin/env python3
"""A confgate gate node (Fast DDS, UDP-only transport) serves a Cyclone DDS
peer on the ROS 2 topic and type names: the peer publishes detections and
checks the heading commands it gets back. Loopback only.
A second Cyclone program plays a foreign gate publishing commands to a
confgate consumer.
Usage: test_cyclone_peer.py CONFGATE_BINARY CYCLONE_PEER CYCLONE_COMMANDER"""
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

BINARY, PEER, COMMANDER = sys.argv[1], sys.argv[2], sys.argv[3]
DOMAIN = 30 + os.getpid() % 100
CYCLONE_LOOPBACK = ('<CycloneDDS><Domain id="any"><General><Interfaces>'
                    '<NetworkInterface address="127.0.0.1" multicast="true"/>'
                    '</Interfaces></General></Domain></CycloneDDS>')


def start_node(folder, name, duration, body):
    """A confgate node on UDP (what a foreign DDS peer can reach), loopback only."""
    cfg = os.path.join(folder, name + ".yaml")
    with open(cfg, "w") as f:
        f.write(f"node:\n  name: {name}\n  domain: {DOMAIN}\n  transport: udp\n  interfaces: [127.0.0.1]\n"
                f"  duration_s: {duration}\n  report: {name}.json\n" + body)
    return subprocess.Popen([BINARY, "node", "--config", cfg, "-q"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


class CyclonePeer(unittest.TestCase):
    def run_peer(self, *extra):
        with tempfile.TemporaryDirectory() as d:
            gate = start_node(d, "gate", 12, "  gate:\n    namespaces: [peer1]\n")
            time.sleep(1.0)
            env = dict(os.environ, CYCLONEDDS_URI=CYCLONE_LOOPBACK)
            peer = subprocess.run([PEER, str(DOMAIN), "peer1", "150", "30", *extra], capture_output=True, text=True,
                                  timeout=60, env=env)
            gate_out, _ = gate.communicate(timeout=60)
            self.assertEqual(gate.returncode, 0, gate_out)
            result = json.loads(peer.stdout.strip().splitlines()[-1])
            self.assertEqual(peer.returncode, 0, peer.stdout + peer.stderr)
            self.assertEqual(result["invalid"], 0)  # every command finite, in [-180, 180), well formed
            with open(os.path.join(d, "gate.json")) as f:
                g = json.load(f)["gate"][0]
            print(f"cyclone peer: {result}")
            return result, g

    def test_cyclone_detections_in_commands_out(self):
        result, g = self.run_peer()
        self.assertGreaterEqual(result["received"], 135)
        self.assertGreaterEqual(g["received"], 135)
        self.assertEqual(g["rejected"], 0)

    def test_bad_samples_from_a_foreign_peer_are_rejected_by_reason(self):
        # 15 bad frames (i % 10 == 5 of 150), defects in turn (see cyclone_peer.c).
        result, g = self.run_peer("bad")
        self.assertEqual(result["bad_sent"], 15)
        by = g["rejected_by_reason"]
        self.assertEqual(by["non_finite"], 2)  # NaN cx twice
        self.assertEqual(by["aspect_ratio_not_positive"], 1)
        self.assertEqual(by["area_out_of_range"], 4)
        self.assertEqual(by["centre_far_outside"], 2)
        self.assertEqual(by["timestamp_from_future"], 2)
        self.assertEqual(by["timestamp_backwards"], 2)
        self.assertEqual(by["sequence_repeated_or_back"], 2)
        self.assertEqual(g["rejected"], 15)
        self.assertEqual(g["skipped_sequences"], 15)  # each rejected frame leaves a gap in the accepted numbers
        # Each rejection made the gate HOLD, and the peer got that HOLD, by its typed reason.
        self.assertEqual(g["commands_by_reason"]["REJECTED_INPUT"], 15)
        self.assertEqual(result["rejected_holds"], 15)
        self.assertGreaterEqual(result["received"], 135 - 15)

    # Issue 9, finding 1 over DDS: 146 of 150 such frames used to EXECUTE.
    def test_huge_predictions_never_execute(self):
        result, g = self.run_peer("huge")
        self.assertLessEqual(result["executes"], 3)  # only the first three frames (prediction 10) may
        self.assertEqual(g["rejected_by_reason"]["prediction_out_of_range"], 147)
        self.assertEqual(g["executed"], result["executes"])
        # Rejected input HOLDs for escalation.after_s (2 s, 60 frames), then SAFE
        # (for the rest of the stream, and the stale period after it).
        by = g["commands_by_reason"]
        self.assertEqual(by["EXECUTED"], result["executes"])
        self.assertGreaterEqual(by["REJECTED_INPUT"], 50)
        self.assertLessEqual(by["REJECTED_INPUT"], 66)
        self.assertGreaterEqual(by["ESCALATED"], 147 - by["REJECTED_INPUT"])
        self.assertEqual(g["escalation"]["escalations"], 1)

    # Issue 9, finding 2 over DDS: before the first valid detection, no heading.
    def test_first_sample_rejected_gives_no_heading(self):
        result, g = self.run_peer("first_bad")
        self.assertEqual(g["commands_by_reason"]["NO_COMMAND_YET"], 1)
        self.assertEqual(result["no_command"], 1)
        self.assertGreaterEqual(result["received"], 135)


    def run_consumer(self, *commander_args):
        with tempfile.TemporaryDirectory() as d:
            ugv = start_node(d, "ugv", 6, "  consumer:\n    namespace: peer1\n    deadline_s: 0.3\n")
            time.sleep(1.0)
            env = dict(os.environ, CYCLONEDDS_URI=CYCLONE_LOOPBACK)
            peer = subprocess.run([COMMANDER, str(DOMAIN), "peer1", *commander_args], capture_output=True, text=True,
                                  timeout=60, env=env)
            self.assertEqual(peer.returncode, 0, peer.stdout + peer.stderr)
            out, _ = ugv.communicate(timeout=60)
            self.assertEqual(ugv.returncode, 0, out)
            with open(os.path.join(d, "ugv.json")) as f:
                return json.loads(peer.stdout.strip().splitlines()[-1]), json.load(f)["consumer"]

    # Issue 9, finding 3: NaN and other non-fresh commands used to reset the
    # consumer's deadline and end its safe behaviour.
    def test_malformed_and_non_fresh_commands_never_keep_a_vehicle_alive(self):
        sent, u = self.run_consumer("30", "2.0", "30")
        print(f"commander: {sent}")
        self.assertEqual(u["invalid_commands"], sent["malformed_sent"])  # counted, never applied
        self.assertEqual(u["safe_entries_by_cause"]["deadline"], 1)      # 0.3 s after the last fresh one
        self.assertEqual(u["recoveries"], 0)
        self.assertTrue(u["safe_at_exit"])
        self.assertEqual(u["last_heading"], 30.0)
        self.assertEqual(u["commands_by_reason"]["EXECUTED"], 30)

    def test_a_safe_command_enters_the_safe_behaviour_at_once(self):
        sent, u = self.run_consumer("60", "0", "30", "safe")
        self.assertEqual(sent["safe_sent"], 1)
        self.assertEqual(u["safe_entries_by_cause"]["gate_safe"], 1)
        self.assertEqual(u["safe_commands"], 1)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
