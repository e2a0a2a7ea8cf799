#!/usr/bin/env python3
"""Converts a ROS 2 .msg file to IDL the way rosidl_adapter lays it out
(module pkg { module msg { struct Type {...}; }; };), with every struct
@final and no @key so Fast DDS, Cyclone DDS and ROS 2 agree on the encoding.
Usage: msg_to_idl.py PKG/msg/Type.msg OUT.idl [--dds-names]
--dds-names writes ROS 2's DDS type names (pkg::msg::dds_::Type_), which a
non-rosidl DDS peer (Cyclone's idlc) needs spelled out."""
import os
import re
import sys

PRIMITIVES = {"bool": "boolean", "byte": "octet", "char": "uint8", "float32": "float", "float64": "double",
              "int8": "int8", "uint8": "uint8", "int16": "int16", "uint16": "uint16", "int32": "int32",
              "uint32": "uint32", "int64": "int64", "uint64": "uint64", "string": "string", "wstring": "wstring"}
FIELD = re.compile(r"^([\w/]+)(<=\d+)?(\[(<=)?(\d*)\])?\s+(\w+)(\s*=\s*(.+)|\s+.+)?$")


def convert(path, dds_names):
    parts = os.path.normpath(path).split(os.sep)
    pkg, name = parts[-3], os.path.splitext(parts[-1])[0]
    includes, fields, constants = [], [], []

    def scoped(p, t):
        return f"{p}::msg::dds_::{t}_" if dds_names else f"{p}::msg::{t}"

    for raw in open(path):
        line = raw.split("#")[0].strip()
        if not line:
            continue
        m = FIELD.match(line)
        if not m:
            sys.exit(f"{path}: cannot read '{line}'")
        base, bound, array, upto, size, field, _, constant = m.groups()
        if base in PRIMITIVES:
            idl = PRIMITIVES[base] + (f"<{bound[2:]}>" if bound else "")
        else:
            p, t = base.split("/") if "/" in base else (pkg, base)
            include = f"{p}/msg/{t}.idl"
            if include not in includes:
                includes.append(include)
            idl = scoped(p, t)
        if constant is not None:
            constants.append(f"const {idl} {field} = {constant.strip()};")
        elif array is None:
            fields.append(f"{idl} {field};")
        elif size and not upto:
            fields.append(f"{idl} {field}[{size}];")
        else:
            fields.append(f"sequence<{idl}{', ' + size if size else ''}> {field};")
    struct = f"{name}_" if dds_names else name
    guard = f"CONFGATE_IDL_{pkg.upper()}_MSG_{name.upper()}{'_DDS' if dds_names else ''}"
    out = [f"// Generated from {pkg}/msg/{name}.msg by idl/msg_to_idl.py: do not edit.",
           f"#ifndef {guard}", f"#define {guard}"]
    out += [f'#include "{i}"' for i in includes]
    out.append(f"module {pkg} {{\n  module msg {{")
    if dds_names:
        out.append("  module dds_ {")
    if constants:
        out.append(f"    module {name}_Constants {{")
        out += [f"      {c}" for c in constants]
        out.append("    };")
    out.append("    @final")
    out.append(f"    struct {struct} {{")
    out += [f"      {f}" for f in fields]
    out.append("    };")
    if dds_names:
        out.append("  };")
    out.append("  };\n};")
    out.append(f"#endif  // {guard}\n")
    return "\n".join(out)


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    text = convert(sys.argv[1], len(sys.argv) == 4 and sys.argv[3] == "--dds-names")
    os.makedirs(os.path.dirname(sys.argv[2]) or ".", exist_ok=True)
    with open(sys.argv[2], "w") as f:
        f.write(text)
