"""The whole controller as one ONNX graph (float32, any batch size N).

Inputs ``state`` (N, 12) and ``target`` (N, 4), plus ``memory`` (N, M) for a policy with
memory; outputs ``rpm`` (N, 4) and ``memory_out`` (N, M), which the caller feeds back as
``memory`` at the next step (zeros at the start of a flight). The graph repeats
``PolicyMemory.observe``, ``LearnedPolicy.__call__`` and ``MotorCorrection`` op for op; the yaw wrap is numpy's
(x + π) mod 2π − π, written with Floor since ONNX has no atan2.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.export.contract import CorrectionConstants, ExportContract, correction_constants
from quadcurr.task.observers import low_pass_gain

OPSET = 17
# The motor correction's memory part (MEMORY_PARTS["observers"]), in order: name, floats.
CORRECTION_MEMORY = (
    ("lift", 1),
    ("horizontal", 2),
    ("torque", 3),
    ("modelled", 3),
    ("velocity", 3),
    ("body_z", 3),
    ("expected_linear", 3),
    ("rates", 3),
    ("expected_angular", 3),
    ("flag", 1),
)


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

    def ones_like(self, x: str) -> str:
        """Ones shaped like x (the batch comes only at run time): a memory flag set after a step."""
        return self.op("Add", self.op("Mul", x, self.const(0.0)), self.const(1.0))

    def norm(self, x: str) -> str:
        return self.op("Sqrt", self.op("ReduceSum", self.op("Mul", x, x), self.const([1], np.int64), keepdims=1))

    def heading(self, vec: str, cos: str, sin: str) -> str:
        """(N, 3) world vectors rotated into the heading frame (yaw_rotation)."""
        x, y, z = (self.columns(vec, i, i + 1) for i in range(3))
        new_x = self.op("Add", self.op("Mul", cos, x), self.op("Mul", sin, y))
        new_y = self.op("Sub", self.op("Mul", cos, y), self.op("Mul", sin, x))
        return self.op("Concat", new_x, new_y, z, axis=1)

    def rotation(self, euler: str) -> list[str]:
        """The nine (N, 1) entries, row by row, of the body-to-world rotation R = Rz·Ry·Rx."""
        (cr, sr), (cp, sp), (cy, sy) = (
            (self.op("Cos", a), self.op("Sin", a)) for a in (self.columns(euler, i, i + 1) for i in range(3))
        )
        mul, add, sub = (lambda a, b, kind=kind: self.op(kind, a, b) for kind in ("Mul", "Add", "Sub"))
        return [
            mul(cy, cp),
            sub(mul(cy, mul(sp, sr)), mul(sy, cr)),
            add(mul(cy, mul(sp, cr)), mul(sy, sr)),
            mul(sy, cp),
            add(mul(sy, mul(sp, sr)), mul(cy, cr)),
            sub(mul(sy, mul(sp, cr)), mul(cy, sr)),
            self.op("Neg", sp),
            mul(cp, sr),
            mul(cp, cr),
        ]

    def body_z(self, euler: str) -> str:
        """(N, 3) body z axis in the world frame for roll, pitch, yaw."""
        r = self.rotation(euler)
        return self.op("Concat", r[2], r[5], r[8], axis=1)

    def low_pass(self, estimate: str, residual: str, gain: float, limit: float, active: str) -> str:
        """``LowPassResidual.update``: the estimate moved and clipped where ``active``."""
        moved = self.op("Add", estimate, self.op("Mul", self.const(gain), self.op("Sub", residual, estimate)))
        return self.op("Where", active, self.op("Clip", moved, self.const(-limit), self.const(limit)), estimate)

    def wrap(self, angle: str) -> str:
        two_pi = self.const(2.0 * np.pi)
        shifted = self.op("Add", angle, self.const(np.pi))
        turns = self.op("Floor", self.op("Div", shifted, two_pi))
        return self.op("Sub", self.op("Sub", shifted, self.op("Mul", turns, two_pi)), self.const(np.pi))


def build_onnx(policy: LearnedPolicy, contract: ExportContract) -> onnx.ModelProto:
    """``policy`` as a checked ONNX model whose metadata states ``contract``."""
    settings, header = policy.header.observation, policy.header
    g = _Graph()
    offsets, start = {}, 0
    for name in contract.memory:
        offsets[name], start = start, start + contract.part_width(name)
    correction = None
    goal = "target"
    if "observers" in contract.memory:
        constants = correction_constants(header.vehicle, header.action.observers, 1.0 / contract.control_hz)
        correction = _observe(g, constants, offsets["observers"], float(contract.control_hz))
        goal = correction["goal"]
    memory_out: dict[str, str] = {}  # each memory part's next value, by name
    seen = "state"  # the state as the policy observes it
    if "attitude_filter" in contract.memory:
        seen, memory_out["attitude_filter"] = _filter_attitude(
            g, offsets["attitude_filter"], settings.attitude_filter_tau, settings.attitude_filter_rates, contract.control_hz
        )
    error = g.op("Sub", g.columns(seen, 0, 3), g.columns(goal, 0, 3))
    if settings.clip_position is not None:
        clip = g.const(settings.clip_position)
        factor = g.op("Min", g.const(1.0), g.op("Div", clip, g.op("Max", g.norm(error), g.const(1e-12))))
        error = g.op("Mul", error, factor)
    yaw = g.columns(seen, 5, 6)
    yaw_error = g.wrap(g.op("Sub", yaw, g.columns(goal, 3, 4)))
    roll_pitch = g.columns(seen, 3, 5)
    velocity, rates = g.columns(seen, 6, 9), g.columns(seen, 9, 12)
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
    observed_rates = parts[-1]
    if "integral" in contract.memory:
        integrand = g.op("Concat", error, yaw_error, axis=1)
        if settings.integral_zone is not None:
            inside = g.op("Cast", g.op("Less", g.norm(error), g.const(settings.integral_zone)), to=TensorProto.FLOAT)
            integrand = g.op("Mul", integrand, inside)
        step = g.op("Mul", integrand, g.const(1.0 / contract.control_hz))
        limit = settings.integral_limit
        held = g.columns("memory", 0, 4)
        if "integral_target" in contract.memory:  # a target that jumped past the zone clears it
            base = offsets["integral_target"]
            last, started = g.columns("memory", base, base + 3), g.columns("memory", base + 3, base + 4)
            position = g.columns(goal, 0, 3)
            beyond = g.op("Greater", g.norm(g.op("Sub", position, last)), g.const(settings.integral_zone))
            jumped = g.op("Mul", g.op("Cast", beyond, to=TensorProto.FLOAT), started)
            held = g.op("Mul", held, g.op("Sub", g.const(1.0), jumped))
            ones = g.ones_like(started)
            memory_out["integral_target"] = g.op("Concat", position, ones, axis=1)
        integral = g.op("Clip", g.op("Add", held, step), g.const(-limit), g.const(limit))
        memory_out["integral"] = integral
        if settings.kind == "heading":  # integrated in the world frame, observed in the heading frame
            integral = g.op("Concat", g.heading(g.columns(integral, 0, 3), cos, sin), g.columns(integral, 3, 4), axis=1)
        parts.append(g.op("Mul", integral, g.const(settings.integral_gain)))
    if "previous_action" in contract.memory:
        actions = g.columns(
            "memory", offsets["previous_action"], offsets["previous_action"] + contract.part_width("previous_action")
        )
        parts.append(actions)
    if "previous_rates" in contract.memory:  # the steps before this one; this step's enter, the oldest drop
        base, width = offsets["previous_rates"], contract.part_width("previous_rates")
        history = g.columns("memory", base, base + width)
        parts.append(history)
        kept = [g.columns(history, 0, width - 3)] if width > 3 else []
        memory_out["previous_rates"] = g.op("Concat", observed_rates, *kept, axis=1)
    if "disturbance" in contract.memory:
        base = offsets["disturbance"]
        estimate, previous_velocity = g.columns("memory", base, base + 3), g.columns("memory", base + 3, base + 6)
        expected, stepped = g.columns("memory", base + 6, base + 9), g.columns("memory", base + 9, base + 10)
        residual = g.op(
            "Sub", g.op("Mul", g.op("Sub", velocity, previous_velocity), g.const(float(contract.control_hz))), expected
        )
        gain = low_pass_gain(1.0 / contract.control_hz, settings.disturbance_tau)
        change = g.op("Mul", stepped, g.op("Mul", g.const(gain), g.op("Sub", residual, estimate)))
        estimate = g.op("Add", estimate, change)
        observed = g.op("Mul", estimate, g.const(1.0 / contract.gravity))
        parts.append(g.heading(observed, cos, sin) if settings.kind == "heading" else observed)
        body_z = g.body_z(g.columns(seen, 3, 6))
    h = g.op("Concat", *parts, axis=1)
    activation = {"tanh": "Tanh", "relu": "Relu"}[header.activation]
    for i, (w, b) in enumerate(zip(policy.weights, policy.biases)):
        h = g.op("Add", g.op("MatMul", h, g.const(w.T)), g.const(b))
        if i < len(policy.weights) - 1:
            h = g.op(activation, h)
    if header.bounded_mean:
        h = g.op("Tanh", h)
    action = g.op("Clip", h, g.const(-1.0), g.const(1.0))
    if "previous_action" in contract.memory:  # the newest first, the oldest dropped
        kept = [g.columns(actions, 0, 4 * (contract.action_history - 1))] if contract.action_history > 1 else []
        memory_out["previous_action"] = g.op("Concat", action, *kept, axis=1)
    rpm = g.op("Mul", g.op("Add", g.const(1.0), g.op("Mul", action, g.const(header.action.scale))), g.const(header.hover_rpm))
    rpm = g.op("Clip", rpm, g.const(0.0), g.const(header.max_rpm))
    if "disturbance" in contract.memory:  # what these RPMs should do, checked at the next step
        ratio = g.op("Div", rpm, g.const(header.hover_rpm))
        sum_square = g.op("ReduceSum", g.op("Mul", ratio, ratio), g.const([1], np.int64), keepdims=1)
        lift = g.op("Mul", sum_square, g.const(contract.gravity / 4))  # g · mean((rpm / hover)²)
        expected = g.op("Sub", g.op("Mul", lift, body_z), g.const([0.0, 0.0, contract.gravity]))
        ones = g.ones_like(stepped)
        memory_out["disturbance"] = g.op("Concat", estimate, velocity, expected, ones, axis=1)
    if correction is not None:
        rpm, memory_out["observers"] = _correct(g, constants, correction, rpm, velocity)
    g.op("Identity", rpm, out="rpm")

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


def _filter_attitude(g: _Graph, base: int, tau: float, rates: bool, hz: float) -> tuple[str, str]:
    """``PolicyMemory``'s attitude filter: the state with its roll, pitch, yaw filtered, and
    the filter's memory out."""
    previous, seen_rates = g.columns("memory", base, base + 3), g.columns("memory", base + 3, base + 6)
    started = g.columns("memory", base + 6, base + 7)
    measured, now = g.columns("state", 3, 6), g.columns("state", 9, 12)
    predicted = previous
    if rates:
        turned = g.op("Add", _euler_rates(g, previous, seen_rates), _euler_rates(g, previous, now))
        predicted = g.op("Add", previous, g.op("Mul", turned, g.const(0.5 / hz)))
    gain = g.const(low_pass_gain(1.0 / hz, tau))
    moved = g.op("Add", predicted, g.op("Mul", gain, g.wrap(g.op("Sub", measured, predicted))))
    filtered = g.wrap(g.op("Where", g.op("Greater", started, g.const(0.5)), moved, measured))
    seen = g.op("Concat", g.columns("state", 0, 3), filtered, g.columns("state", 6, 12), axis=1)
    ones = g.ones_like(started)
    return seen, g.op("Concat", filtered, now, ones, axis=1)


def _euler_rates(g: _Graph, euler: str, omega: str) -> str:
    """``rotations.euler_rates``: (N, 3) roll, pitch, yaw rates for a world angular velocity."""
    pitch, yaw = g.columns(euler, 1, 2), g.columns(euler, 2, 3)
    cy, sy = g.op("Cos", yaw), g.op("Sin", yaw)
    wx, wy, wz = (g.columns(omega, i, i + 1) for i in range(3))
    roll_rate = g.op("Div", g.op("Add", g.op("Mul", cy, wx), g.op("Mul", sy, wy)), g.op("Cos", pitch))
    pitch_rate = g.op("Sub", g.op("Mul", cy, wy), g.op("Mul", sy, wx))
    yaw_rate = g.op("Add", wz, g.op("Mul", roll_rate, g.op("Sin", pitch)))
    return g.op("Concat", roll_rate, pitch_rate, yaw_rate, axis=1)


def _observe(g: _Graph, c: CorrectionConstants, base: int, hz: float) -> dict[str, str]:
    """``MotorCorrection.observe`` and ``shift``: the estimates after the step that ended at
    ``state`` and the shifted target (``goal``), with what the correction needs later."""
    part, first = {}, base
    for name, width in CORRECTION_MEMORY:
        part[name], first = g.columns("memory", first, first + width), first + width
    r = g.rotation(g.columns("state", 3, 6))
    w = [g.columns("state", 9 + j, 10 + j) for j in range(3)]
    body_rates = g.op(
        "Concat",
        *(
            g.op("Add", g.op("Add", g.op("Mul", r[i], w[0]), g.op("Mul", r[3 + i], w[1])), g.op("Mul", r[6 + i], w[2]))
            for i in range(3)
        ),
        axis=1,
    )
    active = g.op("Greater", part["flag"], g.const(0.5))
    velocity = g.columns("state", 6, 9)
    residual = g.op("Sub", g.op("Mul", g.op("Sub", velocity, part["velocity"]), g.const(hz)), part["expected_linear"])
    lift, horizontal, torque = part["lift"], part["horizontal"], part["torque"]
    if c.lift:
        along = g.op("ReduceSum", g.op("Mul", residual, part["body_z"]), g.const([1], np.int64), keepdims=1)
        lift = g.low_pass(lift, along, c.lift_gain, c.lift_limit, active)
    if c.horizontal:
        horizontal = g.low_pass(horizontal, g.columns(residual, 0, 2), c.lift_gain, c.lift_limit, active)
    if c.torque:
        angular = g.op("Sub", g.op("Mul", g.op("Sub", body_rates, part["rates"]), g.const(hz)), part["expected_angular"])
        torque = g.low_pass(torque, angular, c.torque_gain, c.torque_limit, active)
    goal = "target"
    if c.horizontal:
        shift = g.op("MatMul", horizontal, g.const(np.eye(2, 4) / c.stiffness))  # (dx, dy, 0, 0) / stiffness
        goal = g.op("Sub", "target", shift)
    return {
        "goal": goal,
        "lift": lift,
        "horizontal": horizontal,
        "torque": torque,
        "modelled": part["modelled"],
        "rates": body_rates,
        "body_z": g.op("Concat", r[2], r[5], r[8], axis=1),
    }


def _thrust(g: _Graph, c: CorrectionConstants, rpm: str) -> str:
    """``ThrustCurve.thrust``: max(0, (q·rpm + l)·rpm + c) per motor."""
    q, lin, const = c.thrust_curve
    polynomial = g.op("Add", g.op("Mul", g.op("Add", g.op("Mul", rpm, g.const(q)), g.const(lin)), rpm), g.const(const))
    return g.op("Max", polynomial, g.const(0.0))


def _rpm_for_thrust(g: _Graph, c: CorrectionConstants, thrust: str) -> str:
    """``ThrustCurve.rpm``: the rising root of the curve at ``thrust``."""
    q, lin, const = c.thrust_curve
    discriminant = g.op("Sub", g.const(lin * lin - 4.0 * q * const), g.op("Mul", thrust, g.const(-4.0 * q)))
    root = g.op("Sqrt", g.op("Max", discriminant, g.const(0.0)))
    rpm = g.op("Mul", g.op("Sub", root, g.const(lin)), g.const(1.0 / (2.0 * q)))
    return g.op("Max", rpm, g.const(c.rising_from))


def _correct(g: _Graph, c: CorrectionConstants, seen: dict[str, str], rpm: str, velocity: str) -> tuple[str, str]:
    """``MotorCorrection.__call__``: the corrected RPMs and the correction's memory out."""
    thrust = _thrust(g, c, rpm)
    wrench = g.op("MatMul", thrust, g.const(c.mixer.T))
    missing = g.op("Concat", g.op("Mul", seen["lift"], g.const(c.mass)), g.op("Mul", seen["torque"], g.const(c.inertia)), axis=1)
    wrench = g.op("Sub", wrench, missing)  # an estimate that is off stays zero
    forces = g.op("Max", g.op("MatMul", wrench, g.const(c.unmix.T)), g.const(0.0))
    corrected = g.op("Clip", _rpm_for_thrust(g, c, forces), g.const(0.0), g.const(c.max_rpm))
    thrusts = _thrust(g, c, corrected)
    total = g.op("ReduceSum", thrusts, g.const([1], np.int64), keepdims=1)
    expected_linear = g.op(
        "Sub", g.op("Mul", g.op("Mul", total, g.const(1.0 / c.mass)), seen["body_z"]), g.const([0.0, 0.0, c.gravity])
    )
    torques = g.op("MatMul", thrusts, g.const(c.mixer[1:].T))
    modelled = seen["modelled"]
    if c.motor_decay > 0:  # the mean over the coming step of a first-order lag towards the torques
        lag = g.op("Sub", modelled, torques)
        modelled = g.op("Add", torques, g.op("Mul", lag, g.const(c.motor_decay)))
        torques = g.op("Add", torques, g.op("Mul", lag, g.const(c.motor_mean)))
    expected_angular = g.op("Mul", torques, g.const(1.0 / c.inertia))
    ones = g.ones_like(seen["lift"])
    out = seen | {
        "modelled": modelled,
        "velocity": velocity,
        "expected_linear": expected_linear,
        "expected_angular": expected_angular,
        "flag": ones,
    }
    return corrected, g.op("Concat", *(out[name] for name, _ in CORRECTION_MEMORY), axis=1)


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
