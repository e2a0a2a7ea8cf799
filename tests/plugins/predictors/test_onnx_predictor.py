#!/usr/bin/env python3
"""The onnx predictor against the same weights evaluated by hand.
Builds a tiny ONNX regressor with python3-onnx (Gemm 4->3, Tanh, Gemm 3->1,
dynamic batch), runs `confgate predict --predictor onnx`, and compares with a
plain-Python evaluation of the same network. Also: models of the wrong shape
and corrupt files are refused with the file named.
Usage: test_onnx_predictor.py CONFGATE_BINARY"""
import csv
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

BINARY = sys.argv[1]
W1 = [[0.5, -1.0, 2.0], [1.5, 0.25, -0.5], [10.0, -3.0, 4.0], [0.1, 0.2, -0.3]]  # 4x3
B1 = [0.1, -0.2, 0.05]
W2 = [[20.0], [-15.0], [7.5]]  # 3x1
B2 = [90.0]


def by_hand(x):
    hidden = [math.tanh(sum(x[i] * W1[i][j] for i in range(4)) + B1[j]) for j in range(3)]
    return sum(hidden[j] * W2[j][0] for j in range(3)) + B2[0]


def save(graph, path):
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 11)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, path)


def make_model(path):
    graph = helper.make_graph(
        # transB=1 with [out, in] weights: how PyTorch exports Linear layers
        # (OpenCV 4.6 mis-imports Gemm without it).
        [helper.make_node("Gemm", ["x", "w1", "b1"], ["h"], transB=1),
         helper.make_node("Tanh", ["h"], ["t"]),
         helper.make_node("Gemm", ["t", "w2", "b2"], ["y"], transB=1)],
        "heading",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 4])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", 1])],
        [numpy_helper.from_array(np.array(W1, dtype=np.float32).T.copy(), "w1"),
         numpy_helper.from_array(np.array(B1, dtype=np.float32), "b1"),
         numpy_helper.from_array(np.array(W2, dtype=np.float32).T.copy(), "w2"),
         numpy_helper.from_array(np.array(B2, dtype=np.float32), "b2")])
    save(graph, path)


def make_linear(path, inputs, outputs):
    """One Gemm inputs -> outputs: a model of the wrong shape."""
    graph = helper.make_graph(
        [helper.make_node("Gemm", ["x", "w", "b"], ["y"], transB=1)], "wrong",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", inputs])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", outputs])],
        [numpy_helper.from_array(np.ones((outputs, inputs), dtype=np.float32), "w"),
         numpy_helper.from_array(np.zeros(outputs, dtype=np.float32), "b")])
    save(graph, path)


def make_constant_bomb(path, side):
    """The hand-checked network beside a ConstantOfShape of side x side floats: 250 bytes on disk,
    side * side * 4 bytes once OpenCV's importer folds it (25000: 2.5 GB)."""
    graph = helper.make_graph(
        [helper.make_node("ConstantOfShape", ["shape"], ["big"],
                          value=numpy_helper.from_array(np.array([1.0], dtype=np.float32))),
         helper.make_node("Gemm", ["x", "w1", "b1"], ["h"], transB=1),
         helper.make_node("Tanh", ["h"], ["t"]),
         helper.make_node("Gemm", ["t", "w2", "b2"], ["y"], transB=1)],
        "bomb",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 4])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", 1])],
        [numpy_helper.from_array(np.array([side, side], dtype=np.int64), "shape"),
         numpy_helper.from_array(np.array(W1, dtype=np.float32).T.copy(), "w1"),
         numpy_helper.from_array(np.array(B1, dtype=np.float32), "b1"),
         numpy_helper.from_array(np.array(W2, dtype=np.float32).T.copy(), "w2"),
         numpy_helper.from_array(np.array(B2, dtype=np.float32), "b2")])
    save(graph, path)


def make_first_rows(path, rows):
    """The hand-checked network on the first `rows` rows of the batch only: a
    model whose output lies about the batch (rows headings for any batch)."""
    graph = helper.make_graph(
        [helper.make_node("Slice", ["x", "starts", "ends", "axes"], ["x_head"]),
         helper.make_node("Gemm", ["x_head", "w1", "b1"], ["h"], transB=1),
         helper.make_node("Tanh", ["h"], ["t"]),
         helper.make_node("Gemm", ["t", "w2", "b2"], ["y"], transB=1)],
        "liar",
        [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 4])],
        [helper.make_tensor_value_info("y", TensorProto.FLOAT, ["M", 1])],
        [numpy_helper.from_array(np.array([0], dtype=np.int64), "starts"),
         numpy_helper.from_array(np.array([rows], dtype=np.int64), "ends"),
         numpy_helper.from_array(np.array([0], dtype=np.int64), "axes"),
         numpy_helper.from_array(np.array(W1, dtype=np.float32).T.copy(), "w1"),
         numpy_helper.from_array(np.array(B1, dtype=np.float32), "b1"),
         numpy_helper.from_array(np.array(W2, dtype=np.float32).T.copy(), "w2"),
         numpy_helper.from_array(np.array(B2, dtype=np.float32), "b2")])
    save(graph, path)


class OnnxPredictor(unittest.TestCase):
    def assert_hand_checked(self, out):
        """Every heading in `out` is the hand-checked network's for its row."""
        with open(out) as f:
            got = [float(row["theta_hat"]) for row in csv.DictReader(f)]
        self.assertEqual(len(got), len(self.rows))
        for g, x in zip(got, self.rows):
            self.assertAlmostEqual(g, by_hand(x), delta=1e-3)  # float32 inside the network

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.data = os.path.join(self.dir, "in.csv")
        self.rows = [(0.1 * i % 1.0, 0.37 * i % 1.0, 0.01 + 0.003 * i, 0.5 + 0.05 * i) for i in range(1, 40)]
        with open(self.data, "w") as f:
            f.write("frame,cx,cy,area,aspect_ratio\n")
            for i, r in enumerate(self.rows):
                f.write(f"{i},{r[0]!r},{r[1]!r},{r[2]!r},{r[3]!r}\n")

    def tearDown(self):
        self.tmp.cleanup()

    def predict(self, model):
        out = os.path.join(self.dir, "out.csv")
        r = subprocess.run([BINARY, "predict", self.data, "--predictor", "onnx", "--model", model, "--out", out],
                           capture_output=True, text=True)
        return r, out

    def test_matches_hand_evaluation(self):
        model = os.path.join(self.dir, "m.onnx")
        make_model(model)
        r, out = self.predict(model)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_hand_checked(out)

    def test_wrong_output_shape_is_refused(self):
        model = os.path.join(self.dir, "two.onnx")
        make_linear(model, 4, 2)
        r, _ = self.predict(model)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("two.onnx", r.stderr)
        self.assertIn("expected exactly 1", r.stderr)

    def test_an_output_that_lies_about_the_batch_is_never_read(self):
        # Two headings for any batch: found at configure time (batches of 2 and 3 probed), so the
        # model runs frame by frame and every heading is its own frame's.
        model = os.path.join(self.dir, "two_rows.onnx")
        make_first_rows(model, 2)
        r, out = self.predict(model)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_hand_checked(out)
        os.remove(out)
        # Three headings for any batch passes the probes and lies at 39 rows: no row is read from that
        # output, the run stops with the row named, and no output is written (no garbage heading at all).
        model = os.path.join(self.dir, "three_rows.onnx")
        make_first_rows(model, 3)
        r, out = self.predict(model)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("the predictor returned no finite heading", r.stderr)
        self.assertFalse(os.path.exists(out))
        decisions = os.path.join(self.dir, "d.csv")
        r = subprocess.run([BINARY, "replay", self.data, "--predictor", "onnx", "--model", model, "--out", decisions],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertFalse(os.path.exists(decisions))

    def test_wrong_input_shape_is_refused(self):
        model = os.path.join(self.dir, "five.onnx")
        make_linear(model, 5, 1)
        r, _ = self.predict(model)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("five.onnx", r.stderr)

    @unittest.skipIf(os.environ.get("CONFGATE_SANITIZED") == "1",
                     "sanitized builds load ONNX models in process, unbounded")
    def test_a_huge_folded_constant_is_refused_in_bounded_memory_and_time(self):
        # Before: OpenCV's importer allocated the 2.5 GB constant (2.4 GB max RSS, 5.4 s). The load is
        # probed in a child whose address space may grow by max_load_memory_mb (1024 MiB).
        model = os.path.join(self.dir, "bomb.onnx")
        make_constant_bomb(model, 25000)
        self.assertLess(os.path.getsize(model), 1024)
        started = time.monotonic()
        r, out = self.predict(model)
        elapsed = time.monotonic() - started
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn("bomb.onnx", r.stderr)
        self.assertIn("max_load_memory_mb", r.stderr)
        self.assertFalse(os.path.exists(out))
        self.assertLess(elapsed, 20.0)
        # ru_maxrss of the children waited for so far (KiB): the predict run and its loader child.
        self.assertLess(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, 1200 * 1024)
        # The same graph with a small constant loads and predicts as the plain network does.
        small = os.path.join(self.dir, "small_constant.onnx")
        make_constant_bomb(small, 8)
        r, out = self.predict(small)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assert_hand_checked(out)

    def test_corrupt_file_is_refused(self):
        model = os.path.join(self.dir, "corrupt.onnx")
        with open(model, "wb") as f:
            f.write(b"\x08\x07garbage" * 10)
        r, _ = self.predict(model)
        self.assertNotEqual(r.returncode, 0)
        self.assertIn("corrupt.onnx", r.stderr)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1], verbosity=2)
