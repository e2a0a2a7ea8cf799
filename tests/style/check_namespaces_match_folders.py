#!/usr/bin/env python3
"""Namespaces match folders: code under runtime/X/ and plugins/X/ is in
confgate::X (or a namespace nested in it), under proxies/ in
confgate::proxies, under policies/ in confgate::policies.
Usage: check_namespaces_match_folders.py SOURCE_DIR"""
import os
import re
import sys

NAMESPACE = re.compile(r"^\s*namespace\s+(confgate(?:::\w+)*)\s*\{")
root = sys.argv[1]
found, checked = [], 0
for top in ("runtime", "plugins", "proxies", "policies"):
    for folder, _, files in os.walk(os.path.join(root, top)):
        rel = os.path.relpath(folder, root).split(os.sep)
        if top in ("proxies", "policies"):
            expected = "confgate::" + top
        elif len(rel) >= 2:
            expected = "confgate::" + rel[1]
        else:
            continue
        for name in sorted(files):
            if not name.endswith((".cpp", ".hpp", ".h")):
                continue
            path = os.path.join(folder, name)
            for number, line in enumerate(open(path, encoding="utf-8"), 1):
                m = NAMESPACE.match(line)
                if not m:
                    continue
                checked += 1
                ns = m.group(1)
                if ns != expected and not ns.startswith(expected + "::"):
                    found.append(f"{os.path.relpath(path, root)}:{number}: namespace {ns}, expected {expected}")
if found:
    print("namespaces that do not match their folder:\n" + "\n".join(found))
    sys.exit(1)
if checked < 100:
    print(f"only {checked} namespace blocks found under {root}: wrong source folder?")
    sys.exit(1)
print(f"{checked} namespace blocks, each matching its folder")
