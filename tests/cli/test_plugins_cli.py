#!/usr/bin/env python3
"""`confgate plugins list|describe`. Usage: test_plugins_cli.py CONFGATE_BINARY"""
import os
import subprocess
import sys
import unittest

BINARY = sys.argv[1]


def run(*args):
    env = {k: v for k, v in os.environ.items() if k != "CONFGATE_PLUGIN_PATH"}
    return subprocess.run([BINARY, *args], capture_output=True, text=True, env=env)


class PluginsCli(unittest.TestCase):
    def test_list_shows_builtins_without_environment(self):
        r = run("plugins", "list")
        self.assertEqual(r.returncode, 0, r.stderr)
        for name in ["confgate/AreaProxy", "confgate/StabilityProxy", "confgate/FreezeHold", "confgate/BoundedBlendHold"]:
            self.assertIn(name, r.stdout)

    def test_describe_shows_parameters_defaults_and_units(self):
        r = run("plugins", "describe", "confgate/StabilityProxy")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertRegex(r.stdout, r"window\s+integer\s+default 5\s+unit frames")
        self.assertRegex(r.stdout, r"tau_sigma\s+number\s+default 0.256323\s+unit deg")

    def test_describe_unknown_lists_available(self):
        r = run("plugins", "describe", "confgate/Nope")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("unknown plugin class 'confgate/Nope'", r.stderr)
        self.assertIn("confgate/AreaProxy", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
