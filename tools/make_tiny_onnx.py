#!/usr/bin/env python3
"""Writes fixtures/models/tiny_yolov8.onnx: a tiny valid ONNX graph with the
YOLOv8 detection output layout, for testing the cv::dnn loading and decoding
code without a real model (no weights are downloaded).

Graph: images [1,3,64,64] -> Conv(8x8, stride 8, zero weights) -> [1,6,8,8]
-> Reshape [1,6,64] -> Add(constant anchors) -> output0 [1, 4+nc, 64] with
nc = 2 classes (fixtures/models/tiny_yolov8.names). The output is the
constant table below whatever the image (the zero Conv keeps the input in
the graph so the importer sees a real input). Rows: cx, cy, w, h (network
pixels, 64x64 letterboxed input), score(class 0), score(class 1).

Anchors (the test checks the decoded boxes against these):
  0: box (32,32,20,10) class 1 score 0.9
  1: box (33,32,20,10) class 1 score 0.8  -> suppressed by 0 (same class, IoU ~0.9)
  2: box (32,32,20,10) class 0 score 0.7  -> kept (per-class NMS)
  3: box (10,50,8,8)   class 0 score 0.1  -> below the 0.25 threshold
  others: zeros

Usage: /usr/bin/python3 tools/make_tiny_onnx.py [out.onnx]   (needs python3-onnx)
"""
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

NC = 2
C = 4 + NC
N = 64


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "fixtures/models/tiny_yolov8.onnx"
    anchors = np.zeros((1, C, N), dtype=np.float32)
    rows = [
        (32, 32, 20, 10, 0.0, 0.9),
        (33, 32, 20, 10, 0.0, 0.8),
        (32, 32, 20, 10, 0.7, 0.0),
        (10, 50, 8, 8, 0.1, 0.0),
    ]
    for i, r in enumerate(rows):
        anchors[0, :, i] = r
    w = numpy_helper.from_array(np.zeros((C, 3, 8, 8), dtype=np.float32), "conv_w")
    b = numpy_helper.from_array(np.zeros((C,), dtype=np.float32), "conv_b")
    shape = numpy_helper.from_array(np.array([1, C, N], dtype=np.int64), "shape")
    const = numpy_helper.from_array(anchors, "anchors")
    nodes = [
        helper.make_node("Conv", ["images", "conv_w", "conv_b"], ["feat"], kernel_shape=[8, 8], strides=[8, 8]),
        helper.make_node("Reshape", ["feat", "shape"], ["flat"]),
        helper.make_node("Add", ["flat", "anchors"], ["output0"]),
    ]
    graph = helper.make_graph(
        nodes, "tiny_yolov8",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, C, N])],
        initializer=[w, b, shape, const])
    model = helper.make_model(graph, producer_name="objslam-make_tiny_onnx",
                              opset_imports=[helper.make_opsetid("", 12)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    onnx.save(model, out)
    print("wrote", out)


if __name__ == "__main__":
    main()
