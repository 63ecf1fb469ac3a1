"""The whole controller as one ONNX graph (float32, any batch size N).

Inputs ``state`` (N, 12) and ``target`` (N, 4), plus ``memory`` (N, M) for a policy with
memory; outputs ``rpm`` (N, 4) and ``memory_out`` (N, M), which the caller feeds back as
``memory`` at the next step (zeros at the start of a flight). The graph repeats
``PolicyMemory.observe`` and ``LearnedPolicy.__call__`` op for op; the yaw wrap is numpy's
(x + π) mod 2π − π, written with Floor since ONNX has no atan2.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.export.contract import MEMORY_PARTS, ExportContract

OPSET = 17


class _Graph:
    """A few helpers that keep node and constant names unique."""

    def __init__(self) -> None:
        self.nodes: list[onnx.NodeProto] = []
        self.constants: list[onnx.TensorProto] = []
        self._count = 0

    def name(self, stem: str) -> str:
        self._count += 1
        return f"{stem}_{self._count}"

    def const(self, value: np.ndarray | float | list, dtype: type = np.float32) -> str:
        name = self.name("c")
        self.constants.append(numpy_helper.from_array(np.asarray(value, dtype=dtype), name))
        return name

    def op(self, kind: str, *inputs: str, out: str | None = None, **attrs: object) -> str:
        out = out or self.name(kind.lower())
        self.nodes.append(helper.make_node(kind, list(inputs), [out], name=self.name(kind), **attrs))
        return out

    def columns(self, x: str, first: int, last: int) -> str:
        """x[:, first:last]"""
        return self.op("Gather", x, self.const(list(range(first, last)), np.int64), axis=1)

    def norm(self, x: str) -> str:
        return self.op("Sqrt", self.op("ReduceSum", self.op("Mul", x, x), self.const([1], np.int64), keepdims=1))

    def heading(self, vec: str, cos: str, sin: str) -> str:
        """(N, 3) world vectors rotated into the heading frame (yaw_rotation)."""
        x, y, z = (self.columns(vec, i, i + 1) for i in range(3))
        new_x = self.op("Add", self.op("Mul", cos, x), self.op("Mul", sin, y))
        new_y = self.op("Sub", self.op("Mul", cos, y), self.op("Mul", sin, x))
        return self.op("Concat", new_x, new_y, z, axis=1)

    def body_z(self, euler: str) -> str:
        """(N, 3) body z axis in the world frame for roll, pitch, yaw (R = Rz·Ry·Rx)."""
        (cr, sr), (cp, sp), (cy, sy) = (
            (self.op("Cos", a), self.op("Sin", a)) for a in (self.columns(euler, i, i + 1) for i in range(3))
        )
        x = self.op("Add", self.op("Mul", cy, self.op("Mul", sp, cr)), self.op("Mul", sy, sr))
        y = self.op("Sub", self.op("Mul", sy, self.op("Mul", sp, cr)), self.op("Mul", cy, sr))
        return self.op("Concat", x, y, self.op("Mul", cp, cr), axis=1)

    def wrap(self, angle: str) -> str:
        two_pi = self.const(2.0 * np.pi)
        shifted = self.op("Add", angle, self.const(np.pi))
        turns = self.op("Floor", self.op("Div", shifted, two_pi))
        return self.op("Sub", self.op("Sub", shifted, self.op("Mul", turns, two_pi)), self.const(np.pi))


def build_onnx(policy: LearnedPolicy, contract: ExportContract) -> onnx.ModelProto:
    """``policy`` as a checked ONNX model whose metadata states ``contract``."""
    settings, header = policy.header.observation, policy.header
    g = _Graph()
    error = g.op("Sub", g.columns("state", 0, 3), g.columns("target", 0, 3))
    if settings.clip_position is not None:
        clip = g.const(settings.clip_position)
        factor = g.op("Min", g.const(1.0), g.op("Div", clip, g.op("Max", g.norm(error), g.const(1e-12))))
        error = g.op("Mul", error, factor)
    yaw = g.columns("state", 5, 6)
    yaw_error = g.wrap(g.op("Sub", yaw, g.columns("target", 3, 4)))
    roll_pitch = g.columns("state", 3, 5)
    velocity, rates = g.columns("state", 6, 9), g.columns("state", 9, 12)
    scaled = g.op("Mul", error, g.const(settings.position_scale))
    if settings.kind == "heading":
        cos, sin = g.op("Cos", yaw), g.op("Sin", yaw)
        parts = [
            g.heading(scaled, cos, sin),
            roll_pitch,
            g.op("Sin", yaw_error),
            g.op("Cos", yaw_error),
            g.heading(velocity, cos, sin),
            g.heading(rates, cos, sin),
        ]
    else:
        parts = [scaled, roll_pitch, yaw_error, velocity, rates]
    memory_out: dict[str, str] = {}  # each memory part's next value, by name
    offsets, start = {}, 0
    for name in contract.memory:
        offsets[name], start = start, start + MEMORY_PARTS[name][0]
    if "integral" in contract.memory:
        integrand = g.op("Concat", error, yaw_error, axis=1)
        if settings.integral_zone is not None:
            inside = g.op("Cast", g.op("Less", g.norm(error), g.const(settings.integral_zone)), to=TensorProto.FLOAT)
            integrand = g.op("Mul", integrand, inside)
        step = g.op("Mul", integrand, g.const(1.0 / contract.control_hz))
        limit = settings.integral_limit
        integral = g.op("Clip", g.op("Add", g.columns("memory", 0, 4), step), g.const(-limit), g.const(limit))
        memory_out["integral"] = integral
        if settings.kind == "heading":  # integrated in the world frame, observed in the heading frame
            integral = g.op("Concat", g.heading(g.columns(integral, 0, 3), cos, sin), g.columns(integral, 3, 4), axis=1)
        parts.append(g.op("Mul", integral, g.const(settings.integral_gain)))
    if "previous_action" in contract.memory:
        parts.append(g.columns("memory", offsets["previous_action"], offsets["previous_action"] + 4))
    if "disturbance" in contract.memory:
        base = offsets["disturbance"]
        estimate, previous_velocity = g.columns("memory", base, base + 3), g.columns("memory", base + 3, base + 6)
        expected, stepped = g.columns("memory", base + 6, base + 9), g.columns("memory", base + 9, base + 10)
        residual = g.op(
            "Sub", g.op("Mul", g.op("Sub", velocity, previous_velocity), g.const(float(contract.control_hz))), expected
        )
        gain = min(1.0, 1.0 / (contract.control_hz * settings.disturbance_tau))
        change = g.op("Mul", stepped, g.op("Mul", g.const(gain), g.op("Sub", residual, estimate)))
        estimate = g.op("Add", estimate, change)
        observed = g.op("Mul", estimate, g.const(1.0 / contract.gravity))
        parts.append(g.heading(observed, cos, sin) if settings.kind == "heading" else observed)
        body_z = g.body_z(g.columns("state", 3, 6))
    h = g.op("Concat", *parts, axis=1)
    activation = {"tanh": "Tanh", "relu": "Relu"}[header.activation]
    for i, (w, b) in enumerate(zip(policy.weights, policy.biases)):
        h = g.op("Add", g.op("MatMul", h, g.const(w.T)), g.const(b))
        if i < len(policy.weights) - 1:
            h = g.op(activation, h)
    if header.bounded_mean:
        h = g.op("Tanh", h)
    action = g.op("Clip", h, g.const(-1.0), g.const(1.0))
    if "previous_action" in contract.memory:
        memory_out["previous_action"] = action
    rpm = g.op("Mul", g.op("Add", g.const(1.0), g.op("Mul", action, g.const(header.action.scale))), g.const(header.hover_rpm))
    rpm = g.op("Clip", rpm, g.const(0.0), g.const(header.max_rpm), out="rpm")
    if "disturbance" in contract.memory:  # what these RPMs should do, checked at the next step
        ratio = g.op("Div", rpm, g.const(header.hover_rpm))
        sum_square = g.op("ReduceSum", g.op("Mul", ratio, ratio), g.const([1], np.int64), keepdims=1)
        lift = g.op("Mul", sum_square, g.const(contract.gravity / 4))  # g · mean((rpm / hover)²)
        expected = g.op("Sub", g.op("Mul", lift, body_z), g.const([0.0, 0.0, contract.gravity]))
        ones = g.op("Add", g.op("Mul", stepped, g.const(0.0)), g.const(1.0))
        memory_out["disturbance"] = g.op("Concat", estimate, velocity, expected, ones, axis=1)

    def tensor(name: str, width: int) -> onnx.ValueInfoProto:
        return helper.make_tensor_value_info(name, TensorProto.FLOAT, ["N", width])

    inputs, outputs = [tensor("state", 12), tensor("target", 4)], [tensor("rpm", 4)]
    if contract.memory:
        g.op("Concat", *(memory_out[name] for name in contract.memory), axis=1, out="memory_out")
        inputs.append(tensor("memory", contract.memory_width))
        outputs.append(tensor("memory_out", contract.memory_width))
    graph = helper.make_graph(g.nodes, "quadcurr_policy", inputs, outputs, g.constants)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)], producer_name="quadcurr")
    model.ir_version = 8  # readable by onnxruntime ≥ 1.15
    helper.set_model_props(model, contract.metadata())
    onnx.checker.check_model(model, full_check=True)
    return model


class OnnxController:
    """An exported ONNX model run by onnxruntime, carrying its memory between calls like the
    deployed controller must: ``memory_out`` of one step is ``memory`` of the next."""

    name = "onnx"

    def __init__(self, model: onnx.ModelProto | str | Path) -> None:
        import onnxruntime

        source = model.SerializeToString() if isinstance(model, onnx.ModelProto) else str(model)
        self._session = onnxruntime.InferenceSession(source, providers=["CPUExecutionProvider"])
        inputs = {i.name: i.shape[1] for i in self._session.get_inputs()}
        self._memory_width = int(inputs.get("memory", 0))
        self._memory = np.zeros((0, self._memory_width), np.float32)

    def reset(self, n: int) -> None:
        self._memory = np.zeros((n, self._memory_width), np.float32)

    def __call__(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        feed = {"state": np.asarray(states, np.float32), "target": np.asarray(targets, np.float32)}
        if self._memory_width:
            feed["memory"] = self._memory
        outputs = self._session.run(None, feed)
        if self._memory_width:
            self._memory = outputs[1]
        return outputs[0].astype(np.float64)
