#!/usr/bin/env python3
"""`confgate replay` agrees with the independent Python reference on every
gate x policy. Usage: test_against_reference.py CONFGATE_BINARY DATA.csv"""
import csv
import json
import os
import sys
import tempfile
import subprocess
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import replay_reference as ref  # noqa: E402

BINARY, DATA = sys.argv[1], sys.argv[2]
TAU_SIGMA = 0.256323


class AgainstReference(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.rows = ref.read(DATA)

    def check(self, gate, policy):
        with tempfile.TemporaryDirectory() as d:
            out, met = os.path.join(d, "d.csv"), os.path.join(d, "m.json")
            r = subprocess.run([BINARY, "replay", DATA, "--gate", gate, "--policy", policy, "--out", out,
                                "--metrics", met, "--quiet"], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            with open(out) as f:
                got = list(csv.DictReader(f))
            with open(met) as f:
                got_metrics = json.load(f)
        actions, holds, u, sigmas = ref.replay(self.rows, gate, policy)
        self.assertEqual(len(got), len(self.rows))
        for t, row in enumerate(got):
            if sigmas[t] is not None and abs(sigmas[t] - TAU_SIGMA) < 1e-9:
                continue  # a tie at the threshold may round either way
            self.assertEqual(row["action"], actions[t], f"frame {t + 1}")
            self.assertEqual(int(row["hold_count"]), holds[t], f"frame {t + 1}")
            self.assertAlmostEqual(float(row["u"]), u[t], delta=1e-9, msg=f"frame {t + 1}")
            if sigmas[t] is not None and row["sigma"] != "":
                self.assertAlmostEqual(float(row["sigma"]), sigmas[t], delta=1e-9)
        want = ref.metrics(self.rows, actions, u)
        for key, value in want.items():
            if value is None:
                self.assertIsNone(got_metrics[key], key)
            else:
                self.assertAlmostEqual(got_metrics[key], value, delta=1e-9, msg=key)
        return want

    def test_all_gates_and_policies(self):
        results = {}
        for gate in ["always", "area", "stability", "full"]:
            for policy in ["freeze", "blend"]:
                with self.subTest(gate=gate, policy=policy):
                    results[gate, policy] = self.check(gate, policy)
        # Same gate decisions under both policies (the paper's premise).
        for gate in ["always", "area", "stability", "full"]:
            self.assertEqual(results[gate, "freeze"]["exec_frac"], results[gate, "blend"]["exec_frac"])
        # The sample exercises the gate: something is held, something executed.
        self.assertLess(results["full", "blend"]["exec_frac"], 1.0)
        self.assertGreater(results["full", "blend"]["exec_frac"], 0.5)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
