#!/usr/bin/env python3
"""A confgate gate node (Fast DDS, UDP-only transport) serves a Cyclone DDS
peer on the ROS 2 topic and type names: the peer publishes detections and
checks the heading commands it gets back. The peer's QoS are exactly
rclcpp's profiles (sensor data in, default out), as rmw_cyclonedds_cpp sets
them: nothing configured to suit confgate. Loopback only.
A second Cyclone program plays a foreign gate publishing commands to a
confgate consumer.
A third plays a ROS 2 subscriber of a confgate camera node.
Usage: test_cyclone_peer.py CONFGATE_BINARY CYCLONE_PEER CYCLONE_COMMANDER CYCLONE_PEER_APPENDABLE
       CYCLONE_GRAPH_READER CYCLONE_LISTENER CYCLONE_LISTENER_APPENDABLE"""
import csv
import json
import os
import subprocess
import sys
import tempfile
import time
import unittest

BINARY, PEER, COMMANDER, PEER_APPENDABLE, GRAPH_READER, LISTENER, LISTENER_APPENDABLE = sys.argv[1:8]
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import test_domain  # noqa: E402

DOMAIN = test_domain(30, 100)
CYCLONE_LOOPBACK = ('<CycloneDDS><Domain id="any"><General><Interfaces>'
                    '<NetworkInterface address="127.0.0.1" multicast="true"/>'
                    '</Interfaces></General></Domain></CycloneDDS>')


def start_node(folder, name, duration, body):
    """A confgate node on UDP (what a foreign DDS peer can reach), loopback only."""
    cfg = os.path.join(folder, name + ".yaml")
    with open(cfg, "w") as f:
        f.write(f"node:\n  name: \"{name}\"\n  domain: {DOMAIN}\n  transport: udp\n  interfaces: [127.0.0.1]\n"
                f"  duration_s: {duration}\n  report: {name}.json\n" + body)
    return subprocess.Popen([BINARY, "node", "--config", cfg, "-q"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


class CyclonePeer(unittest.TestCase):
    def run_peer(self, *extra, gate_body="  gate:\n    namespaces: [peer1]\n", peer=PEER, expect_ok=True, after=None):
        with tempfile.TemporaryDirectory() as d:
            gate = start_node(d, "gate", 12, gate_body)
            time.sleep(1.0)
            env = dict(os.environ, CYCLONEDDS_URI=CYCLONE_LOOPBACK)
            run = subprocess.run([peer, str(DOMAIN), "peer1", "150", "30", *extra], capture_output=True, text=True,
                                 timeout=60, env=env)
            gate_out, _ = gate.communicate(timeout=60)
            self.assertEqual(gate.returncode, 0, gate_out)
            result = json.loads(run.stdout.strip().splitlines()[-1])
            if expect_ok:
                self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
            self.assertEqual(result["invalid"], 0)  # every command finite, in [-180, 180), well formed
            # Every command carries, bit for bit, the header.stamp of the detection whose sequence number it
            # carries (its own, or for a rejected, stale or timed-out hold the last accepted one's).
            if expect_ok:
                self.assertGreater(result["stamps_checked"], 0, run.stderr)
            self.assertEqual(result["stamp_mismatches"], 0, run.stderr)
            with open(os.path.join(d, "gate.json")) as f:
                g = json.load(f)["gate"][0]
            print(f"cyclone peer: {result}")
            if after:
                after(d, g)
            return result, g, gate_out

    def test_a_flood_of_8_mb_detection_arrays_is_refused_cheaply(self):
        # Every 10th frame carries 20000 more detections (about 8 MB): refused before decoding
        # (max_payload_bytes, 1 MiB), counted, and the other frames served as before.
        body = ("  gate:\n    namespaces: [peer1]\n    input: vision_msgs\n"
                "    vision_msgs: {image_width: 640, image_height: 640, class_id: ugv, min_score: 0.5}\n"
                "    predictor: {name: ann, model: default}\n")
        report = {}

        def keep_report(d, g):
            with open(os.path.join(d, "gate.json")) as f:
                report.update(json.load(f))

        result, g, _ = self.run_peer("vision", "flood", gate_body=body, after=keep_report)
        self.assertEqual(result["bad_sent"], 15)
        # Best effort: under load most 8 MB samples lose a fragment and never surface; those that do
        # are refused before decoding (RosType.RefusesPayloadsBeyondTheMessagesLimitBeforeDecoding).
        self.assertLessEqual(g["input_payloads"]["oversized"], 15)
        self.assertGreaterEqual(g["received"], 0.9 * 135)
        print(f"flood: gate max RSS {report['max_rss_mb']:.1f} MB, oversized {g['input_payloads']['oversized']}")
        self.assertLess(report["max_rss_mb"], 300)

    def test_cyclone_detections_in_commands_out(self):
        # Stock rclcpp profiles on the peer: sensor data in, default QoS out.
        result, g, _ = self.run_peer()
        self.assertGreaterEqual(result["received"], 135)  # one command per detection
        self.assertGreaterEqual(g["received"], 135)
        self.assertEqual(g["rejected"], 0)
        self.assertGreater(result["statuses"], 20)  # GateStatus to a default-QoS subscriber (5 Hz for ~6 s)
        self.assertEqual(g["dds_diagnostics"]["count"], 0)
        self.assertEqual(g["input_payloads"]["undecodable"], 0)
        # No XCDR2-only writer, no Cyclone reader: Fast DDS 2.9 would send it a copy of every sample.
        self.assertFalse(g["xcdr2_reader_open"])

    def test_deadline_and_liveliness_offering_publishers_are_served(self):
        # rclcpp publishers with QoS::deadline() (and liveliness with a lease):
        # the gate's reader requests neither, so they match like stock ones.
        for mode in ("deadline", "deadline_liveliness"):
            with self.subTest(mode=mode):
                result, g, out = self.run_peer(mode)
                self.assertGreaterEqual(result["received"], 135)
                self.assertGreaterEqual(g["received"], 135)
                self.assertEqual(g["dds_diagnostics"]["count"], 0, out)

    def test_vision_msgs_detection2darray_in_commands_out(self):
        body = ("  record: gate.mcap\n"
                "  gate:\n    namespaces: [peer1]\n    input: vision_msgs\n"
                "    vision_msgs: {image_width: 640, image_height: 640, class_id: ugv, min_score: 0.5}\n"
                "    predictor: {name: ann, model: default}\n")

        def replay_the_recording(d, g):
            # The bag holds the Detection2DArray messages as received, and the gate's image size,
            # class and minimum score: replayed offline with no flags, same decisions.
            out = os.path.join(d, "replayed.csv")
            r = subprocess.run([BINARY, "replay", os.path.join(d, "gate.mcap"), "--topic", "/peer1/detections_2d",
                                "--out", out, "-q"], capture_output=True, text=True, timeout=60)
            info = subprocess.run([BINARY, "bag", "info", "--json", os.path.join(d, "gate.mcap")],
                                  capture_output=True, text=True, timeout=60)
            channel = json.loads(info.stdout)["topics"]["/peer1/detections_2d"]["metadata"]
            self.assertEqual(channel["confgate.image_width"], "640")
            self.assertEqual(channel["confgate.class_id"], "ugv")
            # Only read by the node: recorded with what the peer's writer offers (SensorDataQoS:
            # best effort = 2, volatile = 2), its history unknown (3) as rmw reports a peer's.
            qos = channel["offered_qos_profiles"]
            self.assertIn("- history: 3\n  depth: 0\n  reliability: 2\n  durability: 2\n", qos)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            with open(out) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(len(rows), g["received"])
            self.assertEqual(sum(x["reason"] == "NO_DETECTION" for x in rows), 15)
            self.assertEqual(sum(x["action"] == "EXECUTE" for x in rows), g["commands_by_reason"]["EXECUTED"])

        result, g, _ = self.run_peer("vision", gate_body=body, after=replay_the_recording)
        self.assertEqual(result["absent_sent"], 15)  # i % 10 == 7 of 150: no "ugv" in the frame
        self.assertEqual(g["input"], "vision_msgs")
        self.assertEqual(g["input_topic"], "rt/peer1/detections_2d")
        self.assertGreaterEqual(g["received"], 135)
        self.assertEqual(g["rejected"], 0)  # the "person" (higher score) was never taken for the UGV
        self.assertEqual(g["no_detection_frames"], 15)
        self.assertEqual(g["commands_by_reason"]["NO_DETECTION"], 15)
        self.assertEqual(result["no_detection_holds"], 15)
        self.assertGreaterEqual(result["received"], 135)  # one command per frame, NO_DETECTION ones included
        # Not all HOLD: how many execute depends on the embedded model's predictions for the
        # peer's synthetic boxes (57 of 135 with the model of the clean protocol, issue 12);
        # the replay above checks the count itself.
        self.assertGreater(result["executes"], 40)

    def test_an_xcdr2_writer_delivers_one_command_per_detection(self):
        # Fast DDS 2.9 cannot announce XCDR2 in discovery: the node's Cyclone
        # DDS readers (xcdr2_readers, on by default) take these writers.
        result, g, out = self.run_peer("xcdr2")
        self.assertGreaterEqual(result["received"], 135)
        self.assertGreaterEqual(g["received"], 135)
        self.assertTrue(g["xcdr2_reader_open"])  # opened when the writer was discovered
        self.assertEqual(g["xcdr2_only_samples"], g["received"])  # all through the XCDR2 reader, none twice
        self.assertGreaterEqual(g["input_payloads"]["xcdr2"], g["received"])
        self.assertEqual(g["input_payloads"]["undecodable"], 0)
        self.assertEqual(g["rejected"], 0)
        self.assertNotIn("WARN", out)

    def test_without_the_xcdr2_readers_an_xcdr2_writer_is_diagnosed_not_silent(self):
        body = "  xcdr2_readers: false\n  gate:\n    namespaces: [peer1]\n"
        result, g, out = self.run_peer("xcdr2", gate_body=body, expect_ok=False)
        self.assertEqual(g["received"], 0)
        self.assertIn("writes XCDR2 only", g["last_error"])
        self.assertGreaterEqual(g["dds_diagnostics"]["count"], 1)
        self.assertIn("WARN: unreachable writer on rt/peer1/detections", out)

    def test_appendable_types_of_another_vendor_are_served_both_ways(self):
        # Types without @final and Cyclone's default representation for them:
        # the peer's detection writer and its command and status readers all
        # take XCDR2 only. The node's Cyclone readers and writers of the
        # appendable types serve them (each opened once such a peer is seen).
        result, g, out = self.run_peer(peer=PEER_APPENDABLE)
        self.assertGreaterEqual(result["received"], 135)  # one command per detection, in XCDR2
        self.assertGreaterEqual(g["received"], 135)
        self.assertTrue(g["xcdr2_reader_open"])
        self.assertEqual(g["xcdr2_only_samples"], g["received"])
        self.assertTrue(g["xcdr2_writers_open"])
        self.assertGreaterEqual(g["xcdr2_commands"], result["received"])
        self.assertGreater(result["statuses"], 20)
        self.assertGreaterEqual(g["xcdr2_statuses"], result["statuses"])
        self.assertEqual(g["rejected"], 0)
        self.assertNotIn("WARN", out)

    def test_the_node_is_in_the_ros2_graph_with_its_endpoints(self):
        # ros_discovery_info as `ros2 node list` / `ros2 node info` read it; every
        # GID resolves, through DDS discovery, to the endpoint it names.
        with tempfile.TemporaryDirectory() as d:
            node = start_node(d, "uav gate-1", 6, "  gate:\n    namespaces: [peer1]\n")
            env = dict(os.environ, CYCLONEDDS_URI=CYCLONE_LOOPBACK)
            r = subprocess.run([GRAPH_READER, str(DOMAIN), "uav_gate_1", "5"], capture_output=True, text=True,
                               timeout=30, env=env)
            out, _ = node.communicate(timeout=30)
            self.assertEqual(node.returncode, 0, out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        graph = json.loads(r.stdout.strip().splitlines()[-1])
        print(f"ros_discovery_info: {graph}")
        self.assertTrue(graph["participant"].endswith("000001c1"))  # the participant's entity id
        [n] = graph["nodes"]
        self.assertEqual(n["namespace"], "/")
        self.assertEqual(n["name"], "uav_gate_1")  # from node.name "uav gate-1"
        self.assertEqual(n["readers"], ["rt/peer1/detections"])
        self.assertEqual(sorted(n["writers"]), ["rt/peer1/gate_status", "rt/peer1/heading_command"])

    def test_a_type_mismatch_is_diagnosed(self):
        # Detection messages where the gate reads Detection2DArray.
        body = ("  gate:\n    namespaces: [peer1]\n    input: vision_msgs\n"
                "    vision_msgs: {image_width: 640, image_height: 640}\n    predictor: {name: ann, model: default}\n")
        result, g, out = self.run_peer("wrong_type", gate_body=body, expect_ok=False)
        self.assertEqual(g["received"], 0)
        self.assertRegex(out, r"WARN: type mismatch on rt/peer1/detections_2d: peer [0-9a-f.]+\|[0-9a-f.]+ writes "
                              r"confgate_msgs::msg::dds_::Detection_, our reader uses "
                              r"vision_msgs::msg::dds_::Detection2DArray_")
        self.assertIn("type mismatch", g["last_error"])

    def test_an_incompatible_reader_is_diagnosed(self):
        # A command reader requesting TRANSIENT_LOCAL from the gate's volatile writer.
        result, g, out = self.run_peer("transient_local", expect_ok=False)
        self.assertEqual(result["received"], 0)
        # Detections still flow (the peer waits 10 s for a command match first, so only the last ones arrive).
        self.assertGreater(g["received"], 0)
        self.assertRegex(out, r"WARN: incompatible QoS on rt/peer1/heading_command: peer [0-9a-f.]+\|[0-9a-f.]+ "
                              r"requests more than our writer offers \(policy DURABILITY\)")
        self.assertIn("DURABILITY", g["dds_diagnostics"]["last"])
        self.assertGreaterEqual(g["dds_diagnostics"]["count"], 1)

    def test_bad_samples_from_a_foreign_peer_are_rejected_by_reason(self):
        # 15 bad frames (i % 10 == 5 of 150), defects in turn (see cyclone_peer.c).
        result, g, _ = self.run_peer("bad")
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
        # A rejected frame was heard, so it is no gap; but the two frames sent
        # with the previous frame's number left their own numbers unsent.
        self.assertEqual(g["skipped_sequences"], 2)
        # Each rejection made the gate HOLD, and the peer got that HOLD, by its typed reason.
        self.assertEqual(g["commands_by_reason"]["REJECTED_INPUT"], 15)
        self.assertEqual(result["rejected_holds"], 15)
        self.assertGreaterEqual(result["received"], 135 - 15)

    # Issue 9, finding 1 over DDS: 146 of 150 such frames used to EXECUTE.
    def test_huge_predictions_never_execute(self):
        result, g, _ = self.run_peer("huge")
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
        result, g, _ = self.run_peer("first_bad")
        # The peer sends only once the gate's status names its writer: the bad first frame is heard.
        self.assertTrue(result["gate_heard_writer"])
        self.assertEqual(g["rejected"], 1)
        self.assertEqual(g["commands_by_reason"]["NO_COMMAND_YET"], 1)
        self.assertEqual(result["no_command"], 1)
        self.assertGreaterEqual(result["received"], 135)


    def run_camera(self, output, listener, seconds=4):
        with tempfile.TemporaryDirectory() as d:
            body = (f"  record: camera.mcap\n  camera:\n    namespace: peer1\n    rate_hz: 30\n    output: {output}\n"
                    "    wait_for_subscribers_s: 5\n")
            cam = start_node(d, "camera", seconds, body)
            env = dict(os.environ, CYCLONEDDS_URI=CYCLONE_LOOPBACK)
            args = [listener, str(DOMAIN), "peer1", str(seconds + 2)] + (["vision"] if output == "vision_msgs" else [])
            r = subprocess.run(args, capture_output=True, text=True, timeout=60, env=env)
            out, _ = cam.communicate(timeout=60)
            self.assertEqual(cam.returncode, 0, out)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            heard = json.loads(r.stdout.strip().splitlines()[-1])
            with open(os.path.join(d, "camera.json")) as f:
                c = json.load(f)["camera"]
            print(f"camera -> {os.path.basename(listener)}: {heard}; camera: {c}")
            # Replayed with no flags: the recording holds the image size and class.
            replay = subprocess.run([BINARY, "replay", os.path.join(d, "camera.mcap"), "--out",
                                     os.path.join(d, "replayed.csv")], capture_output=True, text=True, timeout=60)
            return heard, c, out, replay

    def test_a_camera_node_reaches_a_ros2_subscriber(self):
        # confgate Detection to a stock subscriber (final types, XCDR1 accepted).
        heard, c, out, replay = self.run_camera("confgate", LISTENER)
        self.assertGreaterEqual(heard["messages"], 0.9 * c["published"])
        self.assertEqual(heard["not_finite"], 0)
        self.assertEqual(heard["out_of_order"], 0)  # stamps strictly increase, integer nanoseconds
        self.assertEqual(c["xcdr2_copies"], 0)  # nobody needed one
        self.assertNotIn("WARN", out)

    def test_a_camera_node_publishes_detection2darray_for_ros2_and_its_recording_replays_without_flags(self):
        for listener, copies in ((LISTENER, False), (LISTENER_APPENDABLE, True)):
            with self.subTest(listener=os.path.basename(listener)):
                heard, c, out, replay = self.run_camera("vision_msgs", listener)
                self.assertEqual(c["output"], "vision_msgs")
                self.assertEqual(c["topic"], "rt/peer1/detections_2d")
                self.assertGreaterEqual(heard["messages"], 0.9 * c["published"])
                self.assertEqual(heard["boxes"] + heard["empty"], heard["messages"])
                self.assertEqual(heard["wrong_class"], 0)  # one "ugv" hypothesis per box
                self.assertEqual(heard["not_finite"], 0)
                self.assertEqual(heard["out_of_order"], 0)
                # The appendable subscriber takes XCDR2 only: served by the camera's XCDR2 writer.
                if copies:
                    self.assertGreaterEqual(c["xcdr2_copies"], heard["messages"])
                else:
                    self.assertEqual(c["xcdr2_copies"], 0)
                self.assertNotIn("WARN", out)
                self.assertEqual(replay.returncode, 0, replay.stdout + replay.stderr)
                self.assertIn("predicting with the embedded model", replay.stderr)
                self.assertIn(f"{c['published']} frames)", replay.stdout)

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

    def test_an_xcdr2_only_command_writer_reaches_the_consumer(self):
        # The UGV node opens its Cyclone DDS command reader once it discovers
        # such a writer (not before: Fast DDS writers would send it copies).
        sent, u = self.run_consumer("30", "0", "30", "xcdr2")
        self.assertEqual(sent["fresh_sent"], 30)
        self.assertEqual(u["commands_by_reason"]["EXECUTED"], 30)
        self.assertEqual(u["invalid_commands"], 0)

    def test_a_safe_command_enters_the_safe_behaviour_at_once(self):
        sent, u = self.run_consumer("60", "0", "30", "safe")
        self.assertEqual(sent["safe_sent"], 1)
        self.assertEqual(u["safe_entries_by_cause"]["gate_safe"], 1)
        self.assertEqual(u["safe_commands"], 1)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
