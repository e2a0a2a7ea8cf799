#!/usr/bin/env python3
"""confgate's MCAP writer and reader against the reference implementation
(@mcap/core from the npm registry, with its zstd and lz4 codecs): a node
records a bag (node.record) that the reference reads, indexed and streaming
with CRCs checked; the reference rewrites it with each compression and
confgate replays every version; the replay of the recorded detections
reproduces the commands the node issued live.
Usage: test_mcap_interop.py CONFGATE_BINARY JS_SOURCE_DIR WORK_DIR"""
import csv
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

BINARY, JS_SOURCE, WORK = sys.argv[1], sys.argv[2], sys.argv[3]
SHARED = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import test_domain  # noqa: E402

DOMAIN = test_domain(150, 50)
TOPICS = {"/uav1/detections": "confgate_msgs/msg/Detection",
          "/uav1/heading_command": "confgate_msgs/msg/HeadingCommand",
          "/uav1/gate_status": "confgate_msgs/msg/GateStatus"}


def npm_install():
    """@mcap/core and its codecs, pinned, into WORK (once)."""
    os.makedirs(WORK, exist_ok=True)
    for f in ("package.json", "check_mcap.js"):
        shutil.copy(os.path.join(JS_SOURCE, f), WORK)
    if not os.path.isdir(os.path.join(WORK, "node_modules", "@mcap", "core")):
        r = subprocess.run(["npm", "install", "--no-audit", "--no-fund", "--loglevel=error"], cwd=WORK,
                           capture_output=True, text=True, timeout=600)
        if r.returncode != 0:
            sys.exit("npm install of @mcap/core failed (the npm registry must be reachable):\n" + r.stdout + r.stderr)


def js(*args):
    r = subprocess.run(["node", os.path.join(WORK, "check_mcap.js"), *args], capture_output=True, text=True,
                       timeout=120)
    if r.returncode != 0:
        raise AssertionError(f"@mcap/core {' '.join(args)} failed:\n{r.stderr}")
    return json.loads(r.stdout) if args[0] == "info" else None


def record(folder, compression, frames=90):
    cfg = os.path.join(folder, f"node_{compression}.yaml")
    bag = f"run_{compression}.mcap"
    with open(cfg, "w") as f:
        f.write(f"node:\n  name: rec\n  domain: {DOMAIN}\n  interfaces: [127.0.0.1]\n  duration_s: 4\n"
                f"  report: node_{compression}.json\n  record: {{file: {bag}, compression: {compression}}}\n"
                f"  camera:\n    namespace: uav1\n"
                f"    source: {{plugin: confgate/SimulatedCamera, scenario: tour, frames: {frames}, seed: 3}}\n"
                f"    predictor: {{name: pinhole}}\n"
                f"  gate:\n    namespaces: [uav1]\n"
                f"  consumer:\n    namespace: uav1\n    command_log: commands_{compression}.csv\n")
    r = subprocess.run([BINARY, "node", "--config", cfg, "-q"], capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise AssertionError(r.stdout + r.stderr)
    with open(os.path.join(folder, f"node_{compression}.json")) as f:
        return os.path.join(folder, bag), json.load(f)


def replay(folder, bag, name):
    out = os.path.join(folder, name + ".csv")
    r = subprocess.run([BINARY, "replay", bag, "--out", out, "-q"], capture_output=True, text=True, timeout=60)
    if r.returncode != 0:
        raise AssertionError(r.stdout + r.stderr)
    with open(out) as f:
        return list(csv.DictReader(f))


class McapInterop(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        npm_install()
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = cls.tmp.name
        cls.bag, cls.report = record(cls.dir, "zstd")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_bag_info_agrees_with_the_reference_on_real_rosbag2_bags(self):
        bags = sorted(glob.glob(os.path.join(SHARED, "datasets", "mcap", "rosbag2", "**", "*.mcap"), recursive=True))
        self.assertGreater(len(bags), 5, SHARED)
        for bag in bags:
            with self.subTest(os.path.relpath(bag, SHARED)):
                ref = js("info", bag)
                r = subprocess.run([BINARY, "bag", "info", bag, "--json"], capture_output=True, text=True)
                self.assertEqual(r.returncode, 0, r.stderr)
                mine = json.loads(r.stdout)
                self.assertEqual(set(mine["topics"]), set(ref["topics"]))
                for topic, t in ref["topics"].items():
                    self.assertEqual(mine["topics"][topic]["count"], t["indexed_count"], topic)
                    self.assertEqual(mine["topics"][topic]["type"], t["schema_name"], topic)
                    self.assertEqual(mine["topics"][topic]["serialization"], t["message_encoding"], topic)
                self.assertEqual(mine["messages"], sum(t["indexed_count"] for t in ref["topics"].values()))
                if ref["message_count"] is not None:
                    self.assertEqual(mine["messages"], ref["message_count"])
                self.assertEqual(mine["chunks"], ref["chunks"])
                self.assertEqual(set(mine["compressions"]), {c or "none" for c in ref["compressions"]})
                text = subprocess.run([BINARY, "bag", "info", bag], capture_output=True, text=True)
                self.assertEqual(text.returncode, 0, text.stderr)
                self.assertIn(f"Messages:      {mine['messages']}\n", text.stdout)
        # A git-lfs pointer named .mcap (as the conformance vectors are here) is said to be one.
        pointers = [f for f in glob.glob(os.path.join(SHARED, "datasets", "mcap", "conformance", "**", "*.mcap"),
                                         recursive=True) if open(f, "rb").read(8) != b"\x89MCAP0\r\n"]
        if pointers:
            r = subprocess.run([BINARY, "bag", "info", pointers[0]], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertIn("is not an MCAP file", r.stderr)

    def test_the_reference_reads_a_recording_as_rosbag2_lays_it_out(self):
        info = js("info", self.bag)
        self.assertEqual(info["header"]["profile"], "ros2")
        self.assertEqual(info["compressions"], ["zstd"])
        self.assertTrue(info["ordered"])
        self.assertEqual(set(info["topics"]), set(TOPICS))
        total = 0
        for topic, t in info["topics"].items():
            self.assertEqual(t["schema_name"], TOPICS[topic])
            self.assertEqual(t["schema_encoding"], "ros2msg")
            self.assertEqual(t["message_encoding"], "cdr")
            self.assertEqual(t["indexed_count"], t["streamed_count"])
            self.assertIn("- history: 1\n  depth:", t["metadata"]["offered_qos_profiles"])
            total += t["indexed_count"]
        self.assertEqual(total, self.report["record"]["messages"])
        self.assertEqual(info["message_count"], total)
        self.assertEqual(info["topics"]["/uav1/detections"]["indexed_count"], self.report["camera"]["published"])
        self.assertEqual(info["topics"]["/uav1/heading_command"]["indexed_count"],
                         self.report["consumer"]["received"])
        self.assertIn("reliability: 2", info["topics"]["/uav1/detections"]["metadata"]["offered_qos_profiles"])
        # The schema is the .msg text with its dependencies, as rosbag2 writes it.
        text = info["topics"]["/uav1/detections"]["schema_text"]
        self.assertIn("std_msgs/Header header", text)
        self.assertIn("=" * 80 + "\nMSG: std_msgs/Header\n", text)
        self.assertIn("=" * 80 + "\nMSG: builtin_interfaces/Time\n", text)
        # CDR with its encapsulation header (XCDR1 little endian).
        self.assertTrue(info["first_message_hex"]["/uav1/detections"].startswith("00010000"))

    def test_replaying_the_recording_reproduces_the_live_commands(self):
        decisions = {int(r["frame"]): r for r in replay(self.dir, self.bag, "replayed")}
        with open(os.path.join(self.dir, "commands_zstd.csv")) as f:
            live = [r for r in csv.DictReader(f) if r["source"] == "detection"]
        self.assertGreater(len(live), 80)
        for c in live:
            d = decisions[int(c["sequence"])]
            self.assertEqual(d["action"], c["action"], c["sequence"])
            self.assertAlmostEqual(float(d["u"]), float(c["heading"]), places=9)

    def test_files_the_reference_writes_replay_identically_in_every_compression(self):
        original = replay(self.dir, self.bag, "original")
        for compression in ("none", "zstd", "lz4"):
            with self.subTest(compression):
                rewritten = os.path.join(self.dir, f"js_{compression}.mcap")
                js("rewrite", self.bag, rewritten, compression)
                info = js("info", rewritten)
                self.assertEqual(info["compressions"], ["" if compression == "none" else compression])
                self.assertEqual(replay(self.dir, rewritten, "js_" + compression), original)

    def test_the_reference_reads_every_compression_confgate_writes(self):
        for compression in ("none", "lz4"):
            with self.subTest(compression):
                bag, report = record(self.dir, compression, frames=30)
                info = js("info", bag)
                self.assertEqual(info["compressions"], ["" if compression == "none" else compression])
                self.assertEqual(info["message_count"], report["record"]["messages"])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
