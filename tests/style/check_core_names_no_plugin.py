#!/usr/bin/env python3
"""runtime/core names no plugin class in its code (comments may give examples):
the paper's classes live in the shipped preset (runtime/presets).
Usage: check_core_names_no_plugin.py RUNTIME_CORE_DIR"""
import os
import re
import sys

CLASS = re.compile(r'"confgate/[A-Z][A-Za-z0-9]*"')
found = []
for folder, _, files in os.walk(sys.argv[1]):
    for name in sorted(files):
        if not name.endswith((".cpp", ".hpp")):
            continue
        path = os.path.join(folder, name)
        for number, line in enumerate(open(path), 1):
            code = line.split("//", 1)[0]
            if CLASS.search(code):
                found.append(f"{path}:{number}: {line.strip()}")
if found:
    print("runtime/core names plugin classes (move them to runtime/presets):\n" + "\n".join(found))
    sys.exit(1)
print("runtime/core names no plugin class")
