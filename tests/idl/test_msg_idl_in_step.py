#!/usr/bin/env python3
"""The ROS 2 .msg files (examples/ros2/confgate_msgs/msg) and the IDL (idl/)
declare the same fields, types, order and constants.
Usage: test_msg_idl_in_step.py SOURCE_DIR"""
import os
import re
import sys
import unittest

SOURCE = sys.argv[1]
MSG_TO_IDL = {"float64": "double", "float32": "float", "uint64": "uint64", "uint32": "uint32", "uint8": "uint8",
              "int32": "int32", "int64": "int64", "string": "string", "bool": "boolean",
              "std_msgs/Header": "std_msgs::msg::Header"}


def msg_fields(path):
    fields, consts = [], {}
    for line in open(path):
        line = line.split("#")[0].strip()
        if not line:
            continue
        typ, rest = line.split(None, 1)
        if "=" in rest:
            name, value = (x.strip() for x in rest.split("="))
            consts[name] = (MSG_TO_IDL[typ], value)
            continue
        if typ.endswith("[]"):
            typ = f"sequence<{MSG_TO_IDL[typ[:-2]]}>"
        else:
            typ = MSG_TO_IDL[typ]
        fields.append((typ, rest.strip()))
    return fields, consts


def idl_fields(path, name):
    text = re.sub(r"//[^\n]*", "", open(path).read())
    body = re.search(r"struct\s+" + name + r"\s*\{(.*?)\};", text, re.S).group(1)
    fields = [tuple(m) for m in re.findall(r"([\w:<>]+)\s+(\w+)\s*;", body)]
    consts = {}
    block = re.search(name + r"_Constants\s*\{(.*?)\};", text, re.S)
    if block:
        for typ, cname, value in re.findall(r"const\s+(\w+)\s+(\w+)\s*=\s*([^;]+);", block.group(1)):
            consts[cname] = (typ, value.strip())
    return fields, consts


class InStep(unittest.TestCase):
    def test_every_message(self):
        msg_dir = os.path.join(SOURCE, "examples/ros2/confgate_msgs/msg")
        names = sorted(f[:-4] for f in os.listdir(msg_dir) if f.endswith(".msg"))
        idl_names = sorted(f[:-4] for f in os.listdir(os.path.join(SOURCE, "idl/confgate_msgs/msg")))
        self.assertEqual(names, idl_names)
        for name in names:
            with self.subTest(name):
                m = msg_fields(os.path.join(msg_dir, name + ".msg"))
                i = idl_fields(os.path.join(SOURCE, "idl/confgate_msgs/msg", name + ".idl"), name)
                self.assertEqual(m[0], i[0])
                self.assertEqual(m[1], i[1])

    def test_ros_visible_types_are_final_without_keys(self):
        for root, _, files in os.walk(os.path.join(SOURCE, "idl")):
            for f in files:
                if f.endswith(".idl"):
                    text = open(os.path.join(root, f)).read()
                    self.assertNotIn("@key", text, f)
                    self.assertEqual(text.count("@final"), text.count("struct "), f)

    def test_header_and_time_match_ros2(self):
        self.assertEqual(idl_fields(os.path.join(SOURCE, "idl/std_msgs/msg/Header.idl"), "Header")[0],
                         [("builtin_interfaces::msg::Time", "stamp"), ("string", "frame_id")])
        self.assertEqual(idl_fields(os.path.join(SOURCE, "idl/builtin_interfaces/msg/Time.idl"), "Time")[0],
                         [("int32", "sec"), ("uint32", "nanosec")])


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
