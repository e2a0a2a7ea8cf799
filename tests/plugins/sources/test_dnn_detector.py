#!/usr/bin/env python3
"""confgate/DnnDetector against boxes worked out by hand.
Each test builds a tiny ONNX "detector" with python3-onnx whose output is
known whatever the image (a convolution with zero weights over the whole
input: its output is its bias), writes a few BMP frames, runs
`confgate sim --input FRAMES --detector dnn` and checks the detected box.
A 64 x 48 frame letterboxed into the 32 x 32 input is scaled by 0.5 and
padded 4 px top and bottom, so the network's box (16, 14, 10, 6) is the
frame's (32, 20, 20, 12). No weights are downloaded.
Usage: test_dnn_detector.py CONFGATE_BINARY"""
import csv
import math
import os
import struct
import subprocess
import sys
import tempfile
import unittest

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

BINARY = sys.argv[1]
SIZE = 32


def constant_detector(path, output, folded_side=0):
    """folded_side > 0 adds a ConstantOfShape of folded_side x folded_side floats, which OpenCV's
    importer allocates at load."""
    c = np.array(output, dtype=np.float32)
    nodes = [helper.make_node("Conv", ["images", "w", "b"], ["y"], kernel_shape=[SIZE, SIZE]),
             helper.make_node("Reshape", ["y", "shape"], ["output0"])]
    extra = []
    if folded_side:
        nodes.insert(0, helper.make_node("ConstantOfShape", ["folded_shape"], ["folded"],
                                         value=numpy_helper.from_array(np.array([1.0], dtype=np.float32))))
        extra = [numpy_helper.from_array(np.array([folded_side, folded_side], dtype=np.int64), "folded_shape")]
    graph = helper.make_graph(
        nodes, "constant", [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, SIZE, SIZE])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, list(c.shape))],
        [numpy_helper.from_array(np.zeros((c.size, 3, SIZE, SIZE), dtype=np.float32), "w"),
         numpy_helper.from_array(c.reshape(-1), "b"),
         numpy_helper.from_array(np.array(c.shape, dtype=np.int64), "shape")] + extra)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, path)


def v8(candidates):
    """[1, attributes, N] from candidate rows."""
    return np.array(candidates, dtype=np.float32).T[np.newaxis]


def write_bmp(path, width, height):
    row = b"\x40\x80\x40" * width + b"\x00" * ((4 - width * 3 % 4) % 4)
    pixels = row * height
    header = struct.pack("<2sIHHI", b"BM", 54 + len(pixels), 0, 0, 54)
    info = struct.pack("<IiiHHIIiiII", 40, width, height, 1, 24, 0, len(pixels), 2835, 2835, 0, 0)
    with open(path, "wb") as f:
        f.write(header + info + pixels)


class DnnDetector(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.frames = os.path.join(self.tmp.name, "frames")
        os.makedirs(self.frames)
        for i in range(3):
            write_bmp(os.path.join(self.frames, f"frame_{i:03d}.bmp"), 64, 48)

    def tearDown(self):
        self.tmp.cleanup()

    def detect(self, output, *params, folded_side=0):
        model = os.path.join(self.tmp.name, "detector.onnx")
        constant_detector(model, output, folded_side)
        out = os.path.join(self.tmp.name, "detections.csv")
        args = [BINARY, "sim", "--input", self.frames, "--detector", "dnn", "--out", out, "-q",
                "--source-param", "model=" + model, "--source-param", f"input_size={SIZE}"]
        for p in params:
            args += ["--source-param", p]
        r = subprocess.run(args, capture_output=True, text=True)
        if r.returncode != 0:
            return r, []
        with open(out) as f:
            return r, list(csv.DictReader(f))

    def test_yolov8_the_best_box_of_the_class_in_the_frames_pixels(self):
        r, rows = self.detect(v8([[16, 14, 10, 6, 0.9, 0.1], [4, 8, 2, 2, 0.95, 0.0], [24, 20, 4, 4, 0.1, 0.99]]),
                              "layout=yolov8", "class_index=0", "score_threshold=0.5")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(rows), 3)
        # The class-0 box scoring 0.95 at network (4, 8, 2, 2): frame (8, 8, 4, 4).
        row = rows[0]
        self.assertAlmostEqual(float(row["cx"]), 8 / 64, places=9)
        self.assertAlmostEqual(float(row["cy"]), 8 / 48, places=9)
        self.assertAlmostEqual(float(row["area"]), 16 / (64 * 48), places=9)
        self.assertAlmostEqual(float(row["score"]), 0.95, places=6)

    def test_yolov8_obb_gives_the_oriented_box(self):
        r, rows = self.detect(v8([[16, 14, 10, 6, 0.9, math.pi / 6]]), "layout=yolov8-obb")
        self.assertEqual(r.returncode, 0, r.stderr)
        row = rows[0]
        w = 20 * math.cos(math.pi / 6) + 12 * 0.5
        h = 20 * 0.5 + 12 * math.cos(math.pi / 6)
        self.assertAlmostEqual(float(row["cx"]), 32 / 64, places=6)
        self.assertAlmostEqual(float(row["cy"]), 20 / 48, places=6)
        self.assertAlmostEqual(float(row["area"]), w * h / (64 * 48), places=6)
        self.assertAlmostEqual(float(row["aspect_ratio"]), h / w, places=6)
        self.assertAlmostEqual(float(row["box_angle"]), 30.0, places=4)
        self.assertAlmostEqual(float(row["box_elongation"]), 20 / 12, places=5)

    def test_yolov5_rows_and_objectness(self):
        out = np.array([[[16, 14, 10, 6, 0.5, 0.9], [16, 14, 8, 8, 0.9, 0.2]]], dtype=np.float32)  # [1, N, 5 + C]
        r, rows = self.detect(out, "layout=yolov5", "score_threshold=0.3")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertAlmostEqual(float(rows[0]["score"]), 0.45, places=6)  # 0.5 x 0.9 beats 0.9 x 0.2

    def test_a_model_of_another_layout_is_refused_with_both_named(self):
        r, _ = self.detect(v8([[16, 14, 10, 6]]), "layout=yolov8")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("no class scores", r.stderr)
        r, _ = self.detect(v8([[16, 14, 10, 6, 0.9]]), "layout=yolov7")
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("yolov5, yolov8 or yolov8-obb", r.stderr)

    @unittest.skipIf(os.environ.get("CONFGATE_SANITIZED") == "1",
                     "sanitized builds load ONNX models in process, unbounded")
    def test_a_model_that_needs_more_memory_to_load_than_allowed_is_refused(self):
        # 25000 x 25000 floats (2.5 GB) folded at load: refused by the bounded probe (default 1024 MiB).
        box = v8([[16, 14, 10, 6, 0.9]])
        r, _ = self.detect(box, "layout=yolov8", folded_side=25000)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("max_load_memory_mb", r.stderr)
        self.assertIn("1024 MiB", r.stderr)
        # 3000 x 3000 floats (36 MB): loads under the default, refused under 16 MiB.
        r, rows = self.detect(box, "layout=yolov8", folded_side=3000)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(len(rows), 3)
        r, _ = self.detect(box, "layout=yolov8", "max_load_memory_mb=16", folded_side=3000)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("16 MiB", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
