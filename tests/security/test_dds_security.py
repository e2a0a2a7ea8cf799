#!/usr/bin/env python3
"""DDS Security end to end (`confgate security init`, nodes with `security:`):
- the keystore's certificates and signed documents verify with openssl;
- participants without valid certificates (none at all, or signed by another
  CA) can neither read detections nor inject heading commands;
- a participant with a valid identity but no permission to publish
  heading_command (or to read it) is refused;
- forged commands reaching the secure consumer: exactly 0, while an
  unsecured control consumer does receive them (so the injection is real);
- the latency cost of the secure profile against the plain one.
Real processes on loopback, each test on its own domain. Usage:
test_dds_security.py CONFGATE_BINARY CONFGATE_BENCH_BINARY"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from node_processes import finish_all, test_domain  # noqa: E402

BINARY = sys.argv[1]
BENCH = sys.argv[2]
BASE_DOMAIN = test_domain(20, 198, width=6)  # +0..+3 the nodes, +4 and +5 the bench

# A camera publishes its frames (duration_s) once a reader has matched, or
# after this wait. The PKI-DH handshake usually takes a second or two, but
# once took over 8 s in CI with the suite running beside it. The wait is a
# margin that ends as soon as a reader matches (the nodes' fixed durations
# still have to cover it).
CAMERA_WAIT_S = 20
CAMERA = ("  camera:\n    namespace: uav1\n    rate_hz: 30\n    source: {plugin: confgate/SimulatedCamera, frames: 100000}\n"
          f"    predictor: {{name: pinhole}}\n    wait_for_subscribers_s: {CAMERA_WAIT_S}\n")
GATE = "  gate:\n    namespaces: [uav1]\n"
CONSUMER = "  consumer:\n    namespace: uav1\n    deadline_s: 1.0\n"


class Security(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.dir = cls.tmp.name
        cls.ks = os.path.join(cls.dir, "ks")
        cls.fake = os.path.join(cls.dir, "fake")
        for ks, parts in ((cls.ks, ["uav1-camera:camera", "gate:gate", "ugv1:consumer", "rogue:consumer", "spy:camera"]),
                          (cls.fake, ["gate:gate", "intruder:camera+gate"])):
            args = [BINARY, "security", "init", ks]
            for p in parts:
                args += ["--participant", p]
            r = subprocess.run(args, capture_output=True, text=True, timeout=120)
            assert r.returncode == 0, r.stdout + r.stderr

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def node_yaml(self, name, domain, duration, body, keystore=None, identity=None):
        sec = ""
        if keystore:
            sec = f"  security: {{keystore: {keystore}" + (f", identity: {identity}" if identity else "") + "}\n"
        text = (f"node:\n  name: {name}\n  domain: {domain}\n  interfaces: [127.0.0.1]\n  duration_s: {duration}\n"
                f"  report: {name}.json\n" + sec + body)
        path = os.path.join(self.run_dir, name + ".yaml")
        with open(path, "w") as f:
            f.write(text)
        return path

    def start(self, *args, **kw):
        return subprocess.Popen([BINARY, "node", "--config", self.node_yaml(*args, **kw), "-q"], stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)

    def report(self, name):
        with open(os.path.join(self.run_dir, name + ".json")) as f:
            return json.load(f)

    def finish(self, procs):
        finish_all(self, procs)

    def setUp(self):
        self.run_tmp = tempfile.TemporaryDirectory()
        self.run_dir = self.run_tmp.name

    def tearDown(self):
        self.run_tmp.cleanup()

    def secure_trio(self, domain, gate_s=7):
        return [self.start("gate", domain, gate_s, GATE, self.ks),
                self.start("ugv1", domain, gate_s + 1.5, CONSUMER, self.ks)]

    def test_keystore_documents_verify(self):
        ca = os.path.join(self.ks, "public", "ca.cert.pem")
        for name in ("uav1-camera", "gate", "ugv1"):
            e = os.path.join(self.ks, "enclaves", name)
            r = subprocess.run(["openssl", "verify", "-CAfile", ca, os.path.join(e, "cert.pem")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            subject = subprocess.run(["openssl", "x509", "-noout", "-subject", "-in", os.path.join(e, "cert.pem")],
                                     capture_output=True, text=True).stdout
            self.assertIn(f"CN = {name}", subject)
            for doc in ("permissions.p7s", "governance.p7s"):
                r = subprocess.run(["openssl", "smime", "-verify", "-text", "-in", os.path.join(e, doc), "-CAfile", ca],
                                   capture_output=True, text=True)
                self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(oct(os.stat(os.path.join(e, "key.pem")).st_mode & 0o777), "0o600")
        # The other CA's identity does not verify against ours (the control for the check above).
        r = subprocess.run(["openssl", "verify", "-CAfile", ca, os.path.join(self.fake, "enclaves", "gate", "cert.pem")],
                           capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        with open(os.path.join(self.ks, "enclaves", "gate", "permissions.xml")) as f:
            gate = f.read()
        with open(os.path.join(self.ks, "enclaves", "rogue", "permissions.xml")) as f:
            rogue = f.read()
        publish = lambda xml: re.search(r"<publish>(.*?)</publish>", xml, re.S)
        self.assertIn("rt/*/heading_command", publish(gate).group(1))
        self.assertIsNone(publish(rogue))  # a consumer publishes nothing
        with open(os.path.join(self.ks, "governance.xml")) as f:
            gov = f.read()
        self.assertIn("<allow_unauthenticated_participants>false", gov)
        self.assertIn("<data_protection_kind>ENCRYPT", gov)

    def test_outsiders_cannot_read_detections(self):
        d = BASE_DOMAIN
        # The camera's wait ends when its writer has matched a reader; the
        # gate's reader may match the camera's writer a second or more later
        # (frames sent before are lost to it). So the camera streams 6 s and
        # the gate's share is counted from the first frame it got. The gate
        # outlives the camera's start (1.5 s), its longest wait and its frames.
        stream_s = 6
        listen_s = 1.5 + CAMERA_WAIT_S + stream_s + 1.5
        procs = self.secure_trio(d, gate_s=listen_s)
        procs += [self.start("plain-listener", d, listen_s, GATE),
                  self.start("gate-other-ca", d, listen_s, GATE, self.fake, "gate")]
        time.sleep(1.5)
        procs.append(self.start("uav1-camera", d, stream_s, CAMERA, self.ks))
        self.finish(procs)
        gate, camera = self.report("gate")["gate"][0], self.report("uav1-camera")["camera"]
        offered = camera["published"] - gate["first_sequence"] + 1 if gate["received"] else 0
        print(json.dumps({"published": camera["published"], "first_sequence": gate["first_sequence"],
                          "offered": offered, "received": gate["received"]}))
        self.assertGreater(gate["received"], 0, "the secure gate never matched the camera's writer")
        self.assertGreater(offered, 90, camera)  # at least 3 s of frames after the gate's match
        self.assertGreaterEqual(gate["received"], 0.9 * offered)  # loopback: best effort loses next to nothing
        self.assertEqual(self.report("plain-listener")["gate"][0]["received"], 0)
        self.assertEqual(self.report("gate-other-ca")["gate"][0]["received"], 0)
        self.assertEqual(self.report("ugv1")["consumer"]["lost"], 0)

    def test_forged_commands_reach_the_consumer_zero_times(self):
        d = BASE_DOMAIN + 1
        procs = self.secure_trio(d)
        # A control consumer without security: it must see the plain injector's commands.
        procs.append(self.start("plain-ugv", d, 8.5, CONSUMER))
        time.sleep(1.5)
        procs.append(self.start("uav1-camera", d, 3, CAMERA, self.ks))
        # Injectors: a camera feeding a gate in one process, publishing rt/uav1/heading_command.
        procs.append(self.start("plain-injector", d, 4, CAMERA + GATE))
        procs.append(self.start("intruder", d, 4, CAMERA + GATE, self.fake))
        self.finish(procs)
        gate, ugv = self.report("gate")["gate"][0], self.report("ugv1")["consumer"]
        for injector in ("plain-injector", "intruder"):
            g = self.report(injector)["gate"][0]
            self.assertGreater(g["executed"] + g["held"] + g["safe_commands"], 60, injector)  # they did send
        control = self.report("plain-ugv")["consumer"]
        self.assertGreater(control["received"], 60)
        self.assertEqual(control["command_writers"], 1)  # the plain injector, nothing secure
        # Commands the real gate wrote before it had matched the UGV reach
        # nobody (volatile topic): the first sequence number tells how many.
        startup_gap = ugv["first_sequence"] - gate["first_sequence"]
        self.assertLessEqual(startup_gap, 30)
        gate_sent = gate["executed"] + gate["held"] + gate["safe_commands"]
        forged = ugv["received"] - (gate_sent - startup_gap)
        print(json.dumps({"gate_sent": gate_sent, "ugv_received": ugv["received"],
                          "forged_reaching_ugv": forged, "control_received": control["received"]}))
        self.assertEqual(forged, 0)
        self.assertEqual(ugv["command_writers"], 1)
        self.assertEqual(ugv["lost"], 0)

    def test_valid_identity_without_permission_is_refused(self):
        d = BASE_DOMAIN + 2
        cases = [("rogue", GATE, "publishing rt/uav1/heading_command"),       # a consumer may not command
                 ("spy", CONSUMER, "subscribing to rt/uav1/heading_command")]  # a camera may not listen to commands
        for identity, body, refused in cases:
            r = subprocess.run([BINARY, "node", "--config", self.node_yaml(identity, d, 2, body, self.ks)],
                               capture_output=True, text=True, timeout=60)
            self.assertNotEqual(r.returncode, 0, identity)
            self.assertIn("DDS access control refused it", r.stderr)
            self.assertIn(f"identity '{identity}'", r.stderr)
            self.assertIn(refused, r.stderr)

    def test_unknown_identity_is_a_clear_error(self):
        path = self.node_yaml("nobody", BASE_DOMAIN + 3, 1, CONSUMER, self.ks)
        r = subprocess.run([BINARY, "node", "--config", path], capture_output=True, text=True, timeout=60)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("node.security.identity", r.stderr)
        self.assertIn("no enclave 'nobody'", r.stderr)
        self.assertIn("confgate security init", r.stderr)
        r = subprocess.run([BINARY, "security", "init", os.path.join(self.run_dir, "x"), "--participant", "a:pilot"],
                           capture_output=True, text=True, timeout=60)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("unknown role 'pilot'", r.stderr)

    def test_latency_cost_of_the_secure_profile(self):
        r = subprocess.run([BENCH, "security", "--samples", "300", "--out", self.run_dir, "--domain", str(BASE_DOMAIN + 4)],
                           capture_output=True, text=True, timeout=120)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        print(r.stdout)
        rows = {m.group(1): (float(m.group(2)), int(m.group(3)))
                for m in re.finditer(r"\| (plain|secure)[^|]*\| ([\d.]+) \| [\d.]+ \| (\d+) / 300 \|", r.stdout)}
        self.assertEqual(set(rows), {"plain", "secure"})
        self.assertGreaterEqual(rows["secure"][1], 297)  # every round trip answered through the secure gate
        self.assertGreater(rows["secure"][0], rows["plain"][0])  # encryption and signing are not free


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
