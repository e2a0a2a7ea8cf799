#!/usr/bin/env python3
"""scripts/docs_commands.py: the docs' `run` blocks run, and a block
without a marker or a failing `run` block fails the check.
Usage: test_docs_commands.py BIN_DIR"""
import os
import subprocess
import sys
import tempfile
import unittest

BIN = os.path.abspath(sys.argv[1])
REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(REPO, "scripts", "docs_commands.py")


def check(docs=None):
    args = [sys.executable, SCRIPT, "--bin", BIN, "--check"] + (["--docs", docs] if docs else [])
    return subprocess.run(args, capture_output=True, text=True)


class DocsCommands(unittest.TestCase):
    def test_the_docs_blocks_run_or_say_why_not(self):
        r = check()
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn("0 unmarked", r.stdout)

    def test_an_unmarked_or_failing_block_fails(self):
        with tempfile.TemporaryDirectory() as docs:
            page = os.path.join(docs, "page.md")
            with open(page, "w") as f:
                f.write("```sh\nconfgate plugins list\n```\n")
            r = check(docs)
            self.assertEqual(r.returncode, 1)
            self.assertIn("without '<!-- commands: run -->'", r.stdout)
            with open(page, "w") as f:
                f.write("<!-- commands: run -->\n\n```sh\nconfgate plugins list > list.txt\ngrep -q AreaProxy list.txt\n"
                        "```\n\n<!-- commands: run -->\n```sh\ntest -s list.txt   # the page's folder is kept\n```\n"
                        "<!-- commands: not run: an example -->\n```sh\nfalse\n```\n")
            r = check(docs)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("2 blocks run (0 failed), 1 marked not run", r.stdout)
            with open(page, "w") as f:
                f.write("<!-- commands: run -->\n```sh\nconfgate replay no_such_file.csv\n```\n")
            r = check(docs)
            self.assertEqual(r.returncode, 1)
            self.assertIn("1 failed", r.stdout)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1])
