#!/usr/bin/env python3
"""scripts/docs_samples.py: the committed samples match the build, and a
sample changed by hand (or a build that prints something else) fails.
Usage: test_docs_samples.py BIN_DIR"""
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

BIN = os.path.abspath(sys.argv[1])
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, "scripts", "docs_samples.py")


def check(docs):
    return subprocess.run([sys.executable, SCRIPT, "--bin", BIN, "--docs", docs, "--check"], capture_output=True,
                          text=True)


class DocsSamples(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.docs = os.path.join(self.tmp.name, "docs")
        os.makedirs(self.docs)

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, text):
        with open(os.path.join(self.docs, "page.md"), "w") as f:
            f.write(text)

    def test_the_committed_samples_match_the_build(self):
        r = subprocess.run([sys.executable, SCRIPT, "--bin", BIN, "--check"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        listed = subprocess.run([sys.executable, SCRIPT, "--list"], capture_output=True, text=True).stdout
        self.assertIn("confgate replay", listed)  # the README's and replay.md's samples are checked

    def test_a_sample_changed_by_hand_fails_with_a_diff(self):
        # The default replay's table line, as the build prints it, then one digit changed.
        line = subprocess.run([os.path.join(BIN, "confgate"), "replay"], capture_output=True,
                              text=True).stdout.split("\n")
        row = next(x for x in line if x.startswith("all "))
        page = "<!-- sample: confgate replay | grep '^all ' -->\n\n```\n{}\n```\n\n<!-- /sample -->\n"
        self.write(page.format(row))
        self.assertEqual(check(self.docs).returncode, 0)
        changed = row.replace("11910", "11911")
        self.assertNotEqual(changed, row)
        self.write(page.format(changed))
        r = check(self.docs)
        self.assertEqual(r.returncode, 1)
        self.assertIn("differs from the build", r.stdout)
        self.assertIn("+" + row, r.stdout)

    def test_a_table_sample_and_update(self):
        self.write("text\n\n<!-- sample: printf '| a |\\n|---|\\n| 1 |\\n' -->\n<!-- /sample -->\nmore\n")
        self.assertEqual(check(self.docs).returncode, 1)  # empty: differs
        r = subprocess.run([sys.executable, SCRIPT, "--bin", BIN, "--docs", self.docs, "--update"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        text = open(os.path.join(self.docs, "page.md")).read()
        self.assertIn("-->\n\n| a |\n|---|\n| 1 |\n\n<!-- /sample -->", text)
        self.assertEqual(check(self.docs).returncode, 0)

    def test_a_failing_command_or_an_unclosed_sample_is_an_error(self):
        self.write("<!-- sample: exit 3 -->\n```\n```\n<!-- /sample -->\n")
        r = check(self.docs)
        self.assertEqual(r.returncode, 1)
        self.assertIn("exited with 3", r.stderr)
        self.write("<!-- sample: echo x -->\n```\nx\n```\n")
        r = check(self.docs)
        self.assertEqual(r.returncode, 1)
        self.assertIn("sample without", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
