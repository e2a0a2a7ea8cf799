#!/usr/bin/env python3
"""Shell commands in the docs either run or say why not.

Every ```sh block in README.md and docs/ follows a marker line:

    <!-- commands: run -->
    <!-- commands: not run: WHY -->

A `run` block runs as one bash script (set -euo pipefail) in a scratch
checkout: a temporary folder holding links to the repository's examples/,
scripts/ and the build (build/), with ../shared beside it when the
repository has one, the build's binaries first on PATH. The blocks of one
page run in order in the same folder, so a later block may use what an
earlier one wrote.

  docs_commands.py --bin BUILD/bin --check   run the `run` blocks; fail on a block without a marker
  docs_commands.py --list                    every block with its marker
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile

import docs_pages

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MARKER = re.compile(r"^<!-- commands: (run|not run: .+) -->$")


def blocks(text):
    """(line number, marker or None, body) of every ```sh block."""
    lines = text.split("\n")
    found, i = [], 0
    while i < len(lines):
        if lines[i].strip() != "```sh":
            i += 1
            continue
        k = i - 1
        while k >= 0 and lines[k].strip() == "":
            k -= 1
        m = MARKER.match(lines[k].strip()) if k >= 0 else None
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        found.append((i + 1, m.group(1) if m else None, "\n".join(lines[i + 1:j])))
        i = j + 1
    return found


def scratch_checkout(root, build):
    checkout = os.path.join(root, "checkout")
    os.makedirs(checkout)
    for name in ("examples", "scripts"):
        os.symlink(os.path.join(REPO, name), os.path.join(checkout, name))
    os.symlink(os.path.abspath(build), os.path.join(checkout, "build"))
    shared = os.path.join(os.path.dirname(REPO), "shared")
    if os.path.isdir(shared):
        os.symlink(shared, os.path.join(root, "shared"))
    return checkout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", help="the build's bin folder")
    ap.add_argument("--docs", default=os.path.join(REPO, "docs"))
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--list", action="store_true")
    a = ap.parse_args()
    pages = docs_pages.pages(a.docs)
    if a.check and not a.bin:
        ap.error("--bin is required with --check")
    unmarked, failed, ran, skipped = [], [], 0, 0
    for page in pages:
        found = blocks(open(page).read())
        name = os.path.relpath(page, REPO) if page.startswith(REPO) else page
        if a.list:
            for line, marker, _ in found:
                print(f"{name}:{line}: {marker or 'NO MARKER'}")
            continue
        unmarked += [f"{name}:{line}" for line, marker, _ in found if marker is None]
        runs = [(line, body) for line, marker, body in found if marker == "run"]
        skipped += sum(1 for _, marker, _ in found if marker and marker != "run")
        if not runs:
            continue
        with tempfile.TemporaryDirectory() as root:
            checkout = scratch_checkout(root, os.path.dirname(os.path.abspath(a.bin)))
            env = dict(os.environ, PATH=os.path.abspath(a.bin) + os.pathsep + os.environ.get("PATH", ""),
                       LC_ALL="C", HOME=root)
            for line, body in runs:
                ran += 1
                r = subprocess.run(["bash", "-c", "set -euo pipefail\n" + body], cwd=checkout, env=env,
                                   capture_output=True, text=True, timeout=900)
                status = "ok" if r.returncode == 0 else f"exit {r.returncode}"
                print(f"{name}:{line}: {status}")
                if r.returncode != 0:
                    failed.append(f"{name}:{line}")
                    print(r.stderr[-3000:], file=sys.stderr)
    if a.list:
        return 0
    for u in unmarked:
        print(f"{u}: a ```sh block without '<!-- commands: run -->' or '<!-- commands: not run: WHY -->' before it")
    print(f"docs commands: {ran} blocks run ({len(failed)} failed), {skipped} marked not run, {len(unmarked)} unmarked")
    return 1 if failed or unmarked else 0


if __name__ == "__main__":
    sys.exit(main())
