#!/usr/bin/env python3
"""Distributed runtime end to end: `confgate demo`, one gate serving two
namespaces, a stale stream, bad node configs. Real processes over Fast DDS on
this machine, each on its own domain id. Usage: test_node_cli.py CONFGATE_BINARY"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

BINARY = sys.argv[1]
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import test_domain  # noqa: E402

DOMAIN = test_domain(100, 100)


def node_yaml(name, duration, body, report):
    # Loopback only: test traffic stays on this machine.
    return (f"node:\n  name: {name}\n  domain: {DOMAIN}\n  interfaces: [127.0.0.1]\n  duration_s: {duration}\n"
            f"  report: {report}\n" + body)


class Nodes(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def start(self, name, text):
        path = os.path.join(self.dir, name + ".yaml")
        with open(path, "w") as f:
            f.write(text)
        return subprocess.Popen([BINARY, "node", "--config", path, "-q"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)

    def report(self, name):
        with open(os.path.join(self.dir, name)) as f:
            return json.load(f)

    def wait(self, *procs):
        for p in procs:
            out, _ = p.communicate(timeout=60)
            self.assertEqual(p.returncode, 0, out)

    def stop(self, *procs):
        # Nodes that run until told: SIGINT ends them cleanly, with their report.
        import signal
        import time
        for p in procs:
            time.sleep(0.5)  # frames and commands still in flight arrive
            p.send_signal(signal.SIGINT)
        self.wait(*procs)

    def assert_accounted(self, g, sent):
        # Every published frame is accounted for by its sequence number: heard,
        # skipped mid-stream, or numbered before the gate's reader heard its
        # writer (best effort sends nothing until the reader's side of
        # discovery is done, which may lag the writer's under load).
        accounted = g["received"] + g["skipped_sequences"] + g["unheard_at_start"]
        self.assertLessEqual(accounted, sent, g)
        self.assertGreaterEqual(accounted, sent - 2, g)  # at most a lost last frame or two
        self.assertLessEqual(g["skipped_sequences"], 0.05 * sent, g)  # loopback: no loss once matched
        self.assertGreaterEqual(g["received"], 0.6 * sent, g)

    def test_demo_three_processes(self):
        out = os.path.join(self.dir, "demo")
        r = subprocess.run([BINARY, "demo", "--out", out, "--duration", "4", "--domain", str(DOMAIN)],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        with open(os.path.join(out, "demo_report.json")) as f:
            rep = json.load(f)
        published = rep["uav"]["camera"]["published"]
        gate = rep["gate"]["gate"][0]
        ugv = rep["ugv"]["consumer"]
        self.assertGreater(published, 100)                     # ~30 Hz for 4 s
        self.assert_accounted(gate, published)                 # best effort, same host
        self.assertEqual(gate["rejected"], 0)
        self.assertEqual(ugv["lost"], 0)                        # reliable topic: nothing lost
        self.assertGreaterEqual(ugv["received"], gate["received"])
        self.assertTrue(0 < gate["exec_frac"] <= 1)
        self.assertLess(gate["mae_issued"], 2.0)
        self.assertLess(ugv["latency_ms"]["p99"], 50.0)
        self.assertIn("end-to-end latency", r.stdout)
        self.assertLess(ugv["mean_yaw_tracking_error"], 5.0)  # the vehicle's yaw follows the commands

    def test_a_gate_written_by_eval_runs_in_a_node(self):
        ev = os.path.join(self.dir, "ev")
        r = subprocess.run([BINARY, "eval", "--trials", "1", "--no-figures", "--out", ev, "-q"], capture_output=True,
                           text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        written = os.path.join(ev, "gates", "full.yaml")
        gate = self.start("gate", node_yaml("gate", 3.5, f"  gate:\n    namespaces: [uav1]\n    config: {written}\n",
                                            "gate.json"))
        import time
        time.sleep(0.8)
        cam = self.start("cam", node_yaml("cam", 2, "  camera:\n    namespace: uav1\n    source: {plugin: "
                                          "confgate/SimulatedCamera, frames: 60}\n    predictor: {name: pinhole}\n"
                                          "    wait_for_subscribers_s: 5\n", "cam.json"))
        self.wait(cam, gate)
        g = self.report("gate.json")["gate"][0]
        self.assertGreater(g["received"], 30)

    def test_one_gate_serves_two_namespaces(self):
        cam = "  camera:\n    namespace: {ns}\n    rate_hz: 30\n    source: {{plugin: confgate/SimulatedCamera, scenario: {sc}, frames: 400, seed: {seed}}}\n    predictor: {{name: pinhole}}\n    wait_for_subscribers_s: 5\n"
        gate = self.start("gate", node_yaml("gate", 5.5, "  gate:\n    namespaces: [uav1, uav2]\n", "gate.json"))
        ugv1 = self.start("ugv1", node_yaml("ugv1", 6, "  consumer:\n    namespace: uav1\n", "ugv1.json"))
        ugv2 = self.start("ugv2", node_yaml("ugv2", 6, "  consumer:\n    namespace: uav2\n", "ugv2.json"))
        import time
        time.sleep(0.8)
        c1 = self.start("cam1", node_yaml("cam1", 3, cam.format(ns="uav1", sc="loop", seed=1), "cam1.json"))
        c2 = self.start("cam2", node_yaml("cam2", 3, cam.format(ns="uav2", sc="figure8", seed=2), "cam2.json"))
        self.wait(c1, c2, gate, ugv1, ugv2)
        g = {s["namespace"]: s for s in self.report("gate.json")["gate"]}
        self.assertEqual(set(g), {"uav1", "uav2"})
        for ns in ("uav1", "uav2"):
            self.assertGreater(g[ns]["received"], 60, ns)
            u = self.report(f"ugv{ns[-1]}.json")["consumer"]
            self.assertEqual(u["namespace"], ns)
            self.assertGreaterEqual(u["received"], g[ns]["received"])
            self.assertEqual(u["lost"], 0)

    def test_stale_stream_holds_and_reports(self):
        gate = self.start("gate", node_yaml("gate", 4, "  gate:\n    namespaces: [uav1]\n    stale_timeout_s: 0.4\n", "gate.json"))
        ugv = self.start("ugv", node_yaml("ugv", 4.5, "  consumer:\n    namespace: uav1\n    deadline_s: 1.0\n", "ugv.json"))
        import time
        time.sleep(0.8)
        cam = self.start("cam", node_yaml("cam", 1.0, "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100}\n    predictor: {name: pinhole}\n", "cam.json"))
        self.wait(cam, gate, ugv)
        g = self.report("gate.json")["gate"][0]
        u = self.report("ugv.json")["consumer"]
        # The camera stopped ~2 s before the gate: stale after 0.4 s, a HOLD every 0.2 s.
        self.assertGreaterEqual(g["stale_commands"], 5)
        self.assertGreaterEqual(u["received"], g["received"] + 5)
        self.assertEqual(u["commands_by_reason"]["STALE"], g["commands_by_reason"]["STALE"])
        # Issue 9, finding 3: stale HOLDs used to reset the UGV's deadline and end its
        # safe behaviour. They repeat the last command but never revive the vehicle.
        self.assertEqual(u["safe_entries_by_cause"]["deadline"], 1)
        self.assertEqual(u["recoveries"], 0)
        self.assertTrue(u["safe_at_exit"])

    def test_discovery_server_instead_of_multicast(self):
        # A Fast DDS Discovery Server (fastdds-tools) as the only discovery path.
        port = 21000 + os.getpid() % 1000
        server = subprocess.Popen(["fastdds", "discovery", "-i", "0", "-l", "127.0.0.1", "-p", str(port)],
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            ds = f"  discovery_server: 127.0.0.1:{port}\n  transport: udp\n"
            gate = self.start("gate", node_yaml("gate", 7, ds + "  gate:\n    namespaces: [uav1]\n", "gate.json"))
            ugv = self.start("ugv", node_yaml("ugv", 7.5, ds + "  consumer:\n    namespace: uav1\n", "ugv.json"))
            import time
            time.sleep(1.5)
            cam = self.start("cam", node_yaml("cam", 3, ds + "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100}\n    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n", "cam.json"))
            self.wait(cam, gate, ugv)
        finally:
            server.terminate()
            server.wait(timeout=10)
        # Endpoint discovery through the server takes a moment: the first
        # best-effort frames may go unheard; the rest must flow end to end.
        published = self.report("cam.json")["camera"]["published"]
        received = self.report("gate.json")["gate"][0]["received"]
        self.assertGreater(published, 70)
        self.assertGreaterEqual(received, 0.6 * published)
        self.assertGreaterEqual(self.report("ugv.json")["consumer"]["received"], received)

    def test_fast_dds_xml_profile(self):
        xml = os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../runtime/dds/profiles/confgate_profiles.xml")
        prof = f"  profiles: {os.path.abspath(xml)}\n  participant_profile: confgate_udp_only\n"
        gate = self.start("gate", node_yaml("gate", 60, prof + "  gate:\n    namespaces: [uav1]\n", "gate.json"))
        ugv = self.start("ugv", node_yaml("ugv", 60, prof + "  consumer:\n    namespace: uav1\n", "ugv.json"))
        import time
        time.sleep(0.8)
        cam = self.start("cam", node_yaml("cam", 2, prof + "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100}\n    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n", "cam.json"))
        self.wait(cam)
        self.stop(gate, ugv)
        published = self.report("cam.json")["camera"]["published"]
        self.assertLess(self.report("cam.json")["camera"]["waited_for_subscribers_s"], 5)  # the gate matched
        g = self.report("gate.json")["gate"][0]
        self.assert_accounted(g, published)
        self.assertGreaterEqual(self.report("ugv.json")["consumer"]["received"], g["received"])
        # An unknown profile is a clear error.
        bad = os.path.join(self.dir, "bad_profile.yaml")
        with open(bad, "w") as f:
            f.write(node_yaml("x", 1, f"  profiles: {os.path.abspath(xml)}\n  participant_profile: nope\n  consumer: {{}}\n", "x.json"))
        r = subprocess.run([BINARY, "node", "--config", bad], capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("no participant profile 'nope'", r.stderr)

    def test_restarted_camera_resumes_without_restarting_the_gate(self):
        cam_body = "  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 200}\n    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n"
        gate = self.start("gate", node_yaml("gate", 60, "  gate:\n    namespaces: [uav1]\n", "gate.json"))
        ugv = self.start("ugv", node_yaml("ugv", 60, "  consumer:\n    namespace: uav1\n", "ugv.json"))
        import time
        time.sleep(0.8)
        first = self.start("cam1", node_yaml("cam1", 2.5, cam_body, "cam1.json"))
        self.wait(first)
        time.sleep(1.0)  # the stream goes stale; the gate HOLDs
        second = self.start("cam2", node_yaml("cam2", 2.5, cam_body, "cam2.json"))  # sequence starts at 1 again
        self.wait(second)
        self.stop(gate, ugv)
        g = self.report("gate.json")["gate"][0]
        sent = self.report("cam1.json")["camera"]["published"] + self.report("cam2.json")["camera"]["published"]
        self.assertEqual(g["rejected"], 0, g)
        self.assertEqual(g["source_restarts"], 1)
        self.assert_accounted(g, sent)
        self.assertGreaterEqual(self.report("ugv.json")["consumer"]["received"], g["received"])

    def test_second_writer_on_the_input_is_reported(self):
        # Two cameras on one namespace: the gate gates both as one stream and says so.
        cam_body = ("  camera:\n    namespace: uav1\n    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
                    "    predictor: {name: pinhole}\n    wait_for_subscribers_s: 5\n")
        gate = self.start("gate", node_yaml("gate", 5, "  gate:\n    namespaces: [uav1]\n", "gate.json"))
        import time
        time.sleep(0.8)
        cams = [self.start(f"cam{i}", node_yaml(f"cam{i}", 2.5, cam_body, f"cam{i}.json")) for i in (1, 2)]
        self.wait(*cams)
        out, _ = gate.communicate(timeout=60)
        self.assertEqual(gate.returncode, 0, out)
        g = self.report("gate.json")["gate"][0]
        self.assertEqual(g["max_input_writers"], 2)
        self.assertEqual(len(g["extra_input_writer_guids"]), 1)
        self.assertRegex(g["extra_input_writer_guids"][0], r"^[0-9a-f.]+\|[0-9a-f.]+$")
        self.assertIn("WARN: 2 writers on rt/uav1/detections", out)
        self.assertIn(g["extra_input_writer_guids"][0], out)

    def test_bad_node_config_is_named(self):
        path = os.path.join(self.dir, "bad.yaml")
        cases = [("node:\n  name: x\n  transport: carrier-pigeon\n  gate: {}\n", "bad.yaml:3", "node.transport"),
                 ("node:\n  name: x\n  camera:\n    wait_for_subscribers_s: -1\n", "bad.yaml:4",
                  "node.camera.wait_for_subscribers_s"),
                 # Issue 9, finding 5: configs that switched safety off were accepted.
                 ("node:\n  consumer:\n    deadline_s: .inf\n", "bad.yaml:3", "node.consumer.deadline_s"),
                 ("node:\n  consumer:\n    deadline_s: .nan\n", "bad.yaml:3", "node.consumer.deadline_s"),
                 ("node:\n  consumer:\n    deadline_s: 0\n", "bad.yaml:3", "node.consumer.deadline_s"),
                 ("node:\n  consumer:\n    max_yaw_rate_deg_s: .nan\n", "bad.yaml:3", "node.consumer.max_yaw_rate_deg_s"),
                 ("node:\n  duration_s: .nan\n  consumer: {}\n", "bad.yaml:2", "node.duration_s"),
                 ("node:\n  duration_s: -1\n  consumer: {}\n", "bad.yaml:2", "node.duration_s"),
                 ("node:\n  gate:\n    namespaces: [uav1, uav1]\n", "bad.yaml:3", "'uav1' is listed twice"),
                 ("node:\n  gate:\n    namespaces: ['']\n", "bad.yaml:3", "node.gate.namespaces"),
                 ("node:\n  gate:\n    namespaces: [uav-1]\n", "bad.yaml:3", "ROS 2 names take letters"),
                 ("node:\n  gate:\n    namespaces: [1uav]\n", "bad.yaml:3", "starting with a digit"),
                 ("node:\n  consumer:\n    namespace: a//b\n", "bad.yaml:3", "node.consumer.namespace"),
                 ("node:\n  interfaces: [10.254.254.254]\n  consumer: {}\n", "bad.yaml:2",
                  "is not an address of this host"),
                 ("node:\n  gate:\n    stale_timeout_s: .inf\n", "bad.yaml:3", "node.gate.stale_timeout_s"),
                 ("node:\n  gate:\n    escalation: {after_s: .nan}\n", "bad.yaml:3", "node.gate.escalation.after_s"),
                 ("node:\n  gate:\n    escalation: {resume_frames: 0}\n", "bad.yaml:3", "node.gate.escalation.resume_frames"),
                 ("node:\n  gate:\n    prediction_limit_deg: 90\n", "bad.yaml:3", "node.gate.prediction_limit_deg"),
                 ("node:\n  name: x\n  name: y\n  consumer: {}\n", "bad.yaml:3", "node.name"),
                 ("node:\n  consumer:\n    deadline_s: 0.3\n    deadline_s: 5\n", "bad.yaml:4", "appears twice"),
                 ("node:\n  report: r.json\n  consumer:\n    command_log: r.json\n", "r.json",
                  "is the same file as"),
                 ("node:\n  report: r.mcap\n  record: r.mcap\n  consumer: {}\n", "r.mcap", "is the same file as"),
                 ("node:\n  record: {file: r.mcap, compression: brotli}\n  consumer: {}\n", "bad.yaml:2",
                  "node.record.compression"),
                 ("node:\n  record: {compression: lz4}\n  consumer: {}\n", "bad.yaml:2", "node.record.file"),
                 ("node:\n  ros_graph: {distro: hydro}\n  consumer: {}\n", "bad.yaml:2", "node.ros_graph.distro"),
                 ("node:\n  ros_graph: maybe\n  consumer: {}\n", "bad.yaml:2", "node.ros_graph"),
                 ("node:\n  gate:\n    input: darknet\n", "bad.yaml:3", "node.gate.input"),
                 ("node:\n  gate:\n    vision_msgs: {image_width: 640}\n", "bad.yaml:3",
                  "only means something with input: vision_msgs"),
                 ("node:\n  gate:\n    input: vision_msgs\n    predictor: {name: ann, model: default}\n", "bad.yaml:3",
                  "image_width: PX"),
                 ("node:\n  gate:\n    input: vision_msgs\n    vision_msgs: {image_width: 640, image_height: 480}\n",
                  "bad.yaml:3", "node.gate.predictor"),
                 ("node:\n  gate:\n    input: vision_msgs\n    vision_msgs: {image_width: -5}\n", "bad.yaml:4",
                  "node.gate.vision_msgs.image_width"),
                 ("node:\n  gate:\n    input: vision_msgs\n    vision_msgs: {min_score: 1.5}\n", "bad.yaml:4",
                  "node.gate.vision_msgs.min_score")]
        for text, where, key in cases:
            with open(path, "w") as f:
                f.write(text)
            r = subprocess.run([BINARY, "node", "--config", path], capture_output=True, text=True)
            self.assertNotEqual(r.returncode, 0)
            self.assertIn(where, r.stderr)
            self.assertIn(key, r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
