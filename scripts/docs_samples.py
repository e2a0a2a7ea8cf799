#!/usr/bin/env python3
"""Sample outputs in the docs, produced by the build.

A sample is written in a page as

    <!-- sample: COMMAND -->
    ```
    what COMMAND prints
    ```
    <!-- /sample -->

COMMAND runs in bash (pipefail) in an empty temporary folder, with the
build's binaries first on PATH, CONFGATE_REPO set to the checkout and
LC_ALL=C; its standard output, trailing spaces stripped, is the sample.
Inside a fenced block only the lines between the fences are the sample; a
sample without fences (a table) is the whole text between the markers.
Blank lines next to the markers are not part of it (Markdown needs them).

  docs_samples.py --bin BUILD/bin --check    fail, with a diff, when a sample differs
  docs_samples.py --bin BUILD/bin --update   rewrite the samples from the build
  docs_samples.py --list                     the commands, one per line
"""
import argparse
import difflib
import os
import re
import subprocess
import sys
import tempfile

import docs_pages

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OPEN = re.compile(r"^<!-- sample: (.*) -->$")
CLOSE = "<!-- /sample -->"


def samples(text):
    """(command, first line, end line, fenced) of every sample: lines[first:end] is its body."""
    lines = text.split("\n")
    found, i, fence = [], 0, None
    while i < len(lines):
        line = lines[i]
        # A marker shown inside a code block (as in the docs that explain samples) is not a sample.
        ticks = re.match(r"^(`{3,})", line)
        if fence:
            if ticks and ticks.group(1) == fence and line.strip() == fence:
                fence = None
            i += 1
            continue
        if ticks:
            fence = ticks.group(1)
            i += 1
            continue
        m = OPEN.match(line)
        if not m:
            i += 1
            continue
        j = i + 1
        while j < len(lines) and lines[j] != CLOSE:
            if OPEN.match(lines[j]):
                raise ValueError(f"line {j + 1}: a sample opens inside the sample of line {i + 1}")
            j += 1
        if j == len(lines):
            raise ValueError(f"line {i + 1}: sample without {CLOSE}")
        first, end = i + 1, j
        # A blank line on each side keeps Markdown from reading the body as part of the comment.
        while first < end and lines[first] == "":
            first += 1
        while end > first and lines[end - 1] == "":
            end -= 1
        fenced = end > first and lines[first].startswith("```")
        if fenced:
            if end - 1 <= first or not lines[end - 1].startswith("```"):
                raise ValueError(f"line {i + 1}: a fenced sample must close its fence before {CLOSE}")
            first, end = first + 1, end - 1
        found.append((m.group(1), first, end, fenced))
        i = j + 1
    return found


def run(command, bin_dir):
    env = dict(os.environ, PATH=os.path.abspath(bin_dir) + os.pathsep + os.environ.get("PATH", ""),
               CONFGATE_REPO=REPO, LC_ALL="C")
    with tempfile.TemporaryDirectory() as cwd:
        r = subprocess.run(["bash", "-o", "pipefail", "-c", command], cwd=cwd, env=env, capture_output=True,
                           text=True, timeout=600)
    if r.returncode != 0:
        raise RuntimeError(f"`{command}` exited with {r.returncode}:\n{r.stderr[-2000:]}")
    return [line.rstrip() for line in r.stdout.rstrip("\n").split("\n")]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", help="the build's bin folder (confgate, confgate-bench)")
    ap.add_argument("--docs", default=os.path.join(REPO, "docs"), help="the pages (default: the checkout's docs/)")
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--update", action="store_true")
    mode.add_argument("--list", action="store_true")
    a = ap.parse_args()
    pages = docs_pages.pages(a.docs)
    if not a.list and not a.bin:
        ap.error("--bin is required with --check and --update")
    differ, count = 0, 0
    for page in pages:
        text = open(page).read()
        try:
            found = samples(text)
        except ValueError as e:
            print(f"{page}: {e}", file=sys.stderr)
            return 1
        if not found:
            continue
        lines = text.split("\n")
        # From the last sample up, so earlier line numbers stay valid while rewriting.
        for command, first, end, fenced in reversed(found):
            count += 1
            if a.list:
                print(command)
                continue
            try:
                got = run(command, a.bin)
            except RuntimeError as e:
                print(f"{os.path.relpath(page, REPO)}: {e}", file=sys.stderr)
                return 1
            want = lines[first:end]
            if got == want:
                continue
            if a.check:
                differ += 1
                print(f"{os.path.relpath(page, REPO)}:{first + 1}: the sample of `{command}` differs from the build:")
                sys.stdout.writelines(difflib.unified_diff([w + "\n" for w in want], [g + "\n" for g in got],
                                                           "docs", "build"))
            elif first == end and not fenced:  # an empty table's first fill: blank lines around it
                lines[first:end] = ["", *got, ""]
            else:
                lines[first:end] = got
        if a.update:
            with open(page, "w") as f:
                f.write("\n".join(lines))
    if a.check:
        print(f"docs samples: {count - differ} of {count} match the build"
              + ("" if not differ else "; update them with scripts/docs_samples.py --bin BUILD/bin --update"))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
