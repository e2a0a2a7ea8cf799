#!/usr/bin/env python3
"""The CLI loads the DDS and evaluation commands' libraries only for those
commands (runtime/cli/module_commands.hpp), and they behave as built-in
commands do: same listing, same errors, same exit codes.
Usage: test_command_modules_cli.py CONFGATE_BINARY SAMPLE_CSV"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

BINARY, SAMPLE = sys.argv[1], sys.argv[2]
HEAVY = ("libfastrtps", "libddsc", "libopencv", "libssl", "libconfgate_cli_")


def run(*args):
    # LD_DEBUG=files: the dynamic loader names every library it loads, on stderr.
    env = dict(os.environ, LD_DEBUG="files")
    r = subprocess.run([BINARY, *args], capture_output=True, text=True, env=env, timeout=120)
    loaded = set(re.findall(r"file=(\S+)\s+\[\d+\];\s+(?:needed by|dynamically loaded by)", r.stderr))
    stderr = "\n".join(line for line in r.stderr.splitlines() if not re.match(r"\s*\d+:", line))
    return r.returncode, r.stdout, stderr, loaded


def heavy(loaded):
    return sorted(f for f in loaded if f.startswith(HEAVY))


class CommandModules(unittest.TestCase):
    def test_replay_loads_no_dds_and_no_opencv(self):
        with tempfile.TemporaryDirectory() as d:
            code, _, err, loaded = run("replay", SAMPLE, "--out", f"{d}/decisions.csv", "--quiet")
            self.assertEqual(code, 0, err)
            self.assertIn("libconfgate_core.so.0", loaded)  # the loader's report was read
            self.assertEqual(heavy(loaded), [])

    def test_help_lists_every_command_without_loading_one(self):
        code, out, err, loaded = run("--help")
        self.assertEqual(code, 0, err)
        for name in ("replay", "plugins", "sim", "predict", "dataset", "train", "eval", "node", "demo", "security"):
            self.assertRegex(out, rf"\n  {name}\s+\S", name)
        self.assertEqual(heavy(loaded), [])

    def test_a_module_command_loads_its_library_and_shows_the_listed_description(self):
        _, listing, _, _ = run("--help")
        for name, library in (("node", "libconfgate_cli_dds.so"), ("security", "libconfgate_cli_dds.so"),
                              ("eval", "libconfgate_cli_evaluation.so"), ("train", "libconfgate_cli_evaluation.so")):
            code, out, err, loaded = run(name, "--help")
            self.assertEqual(code, 0, err)
            self.assertTrue(any(f.endswith(library) for f in loaded), (name, sorted(loaded)))
            description = re.search(rf"\n  {name}\s+(.+)", listing).group(1).strip()
            self.assertEqual(out.splitlines()[0].strip(), description, name)

    def test_option_errors_of_a_module_command_read_as_a_builtin_commands(self):
        code, _, err, _ = run("node")
        self.assertEqual(code, 106, err)  # CLI11's RequiredError
        self.assertIn("--config is required", err)
        builtin_code, _, builtin_err, _ = run("predict")  # a built-in command without its required input
        self.assertEqual(builtin_code, code)
        self.assertIn("input is required", builtin_err)

    def test_a_module_commands_failure_is_one_error_line_and_exit_2(self):
        with tempfile.TemporaryDirectory() as d:
            config = f"{d}/node.yaml"
            with open(config, "w") as f:
                f.write("node:\n  nonsense_key: 1\n")
            code, _, err, _ = run("node", "--config", config)
            self.assertEqual(code, 2, err)
            self.assertRegex(err, r"^confgate: error: .*nonsense_key")


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
