"""What an exported controller promises, whatever its format: inputs, outputs, units, rates,
motor order and memory layout. The ONNX metadata, the C header and ``export.json`` all state
these same facts, taken from here."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.errors import PolicyLoadError
from quadcurr.task.observers import ObserverSettings, low_pass_gain, mixer_matrix
from quadcurr.vehicle import Vehicle

STATE_LAYOUT = (
    "x y z (m, world, z up), roll pitch yaw (rad, R = Rz(yaw) Ry(pitch) Rx(roll)), "
    "vx vy vz (m/s, world), wx wy wz (rad/s, angular velocity in the world frame)"
)
TARGET_LAYOUT = "x y z (m, world), yaw (rad)"
MOTOR_ORDER = "0 front-right (M1), 1 back-right (M2), 2 back-left (M3), 3 front-left (M4); x forward, y left"
MEMORY_PARTS = {  # name: (floats, what they are), in the order they are kept
    "integral": (4, "integral of x y z (world) and yaw error"),
    "integral_target": (
        4,
        "the target position of the last step (3, m, world; a jump past the integral zone clears the integral), started flag",
    ),
    "previous_action": (4, "the last actions, the newest first"),  # 4 floats per action kept
    "previous_rates": (3, "the angular velocities observed at the last steps (rad/s, as observed), the newest first"),
    "disturbance": (10, "disturbance estimate (3, world), previous velocity (3), expected acceleration (3), stepped flag"),
    "observers": (
        25,
        "motor correction: lift estimate (1, m/s^2 along body z), horizontal estimate (2, m/s^2, world), "
        "torque estimate (3, rad/s^2, body), modelled motor torques (3, N m, body), previous velocity (3), "
        "previous body z axis (3), expected acceleration (3), previous body rates (3), "
        "expected angular acceleration (3), corrected flag",
    ),
    "attitude_filter": (
        7,
        "the attitude filter: roll, pitch, yaw as observed (3, rad), the angular velocity it last saw (3, rad/s, world), "
        "started flag",
    ),
}


@dataclass(frozen=True)
class CorrectionConstants:
    """The numbers an exported motor correction (``MotorCorrection``) is built from, per step of
    ``dt``: the C and ONNX exports both take them from here."""

    lift: bool
    horizontal: bool
    torque: bool
    mixer: np.ndarray  # (4, 4): (thrust, τx, τy, τz) = mixer · per-motor thrusts
    unmix: np.ndarray  # its inverse
    inertia: np.ndarray  # (3,) kg m², body axes
    thrust_curve: tuple[float, float, float]  # the vehicle's ThrustCurve: quadratic, linear, constant
    rising_from: float  # RPM where that curve starts to rise
    mass: float
    gravity: float
    max_rpm: float
    lift_gain: float  # min(1, dt / lift_tau)
    lift_limit: float
    torque_gain: float
    torque_limit: float
    motor_decay: float  # exp(−dt / motor_tau); 0 for instant motors
    motor_mean: float  # (1 − decay) · motor_tau / dt: the lag's mean share over a step; 0 for instant motors
    stiffness: float  # horizontal_stiffness (1 when the shift is off)


def correction_constants(vehicle: Vehicle, settings: ObserverSettings, dt: float) -> CorrectionConstants:
    """What :class:`~quadcurr.task.observers.MotorCorrection` computes with, for ``vehicle``."""
    mixer = mixer_matrix(vehicle)
    lagging = settings.motor_tau > 0
    decay = float(np.exp(-dt / settings.motor_tau)) if lagging else 0.0
    return CorrectionConstants(
        lift=settings.lift_tau is not None,
        horizontal=settings.horizontal_stiffness is not None,
        torque=settings.torque_tau is not None,
        mixer=mixer,
        unmix=np.linalg.inv(mixer),
        inertia=np.asarray(vehicle.inertia, dtype=np.float64),
        thrust_curve=(vehicle.thrust.quadratic, vehicle.thrust.linear, vehicle.thrust.constant),
        rising_from=vehicle.thrust.rising_from,
        mass=vehicle.mass,
        gravity=vehicle.gravity,
        max_rpm=vehicle.max_rpm,
        lift_gain=low_pass_gain(dt, settings.lift_tau) if settings.lift_tau is not None else 0.0,
        lift_limit=settings.lift_limit,
        torque_gain=low_pass_gain(dt, settings.torque_tau) if settings.torque_tau is not None else 0.0,
        torque_limit=settings.torque_limit,
        motor_decay=decay,
        motor_mean=(1.0 - decay) * settings.motor_tau / dt if lagging else 0.0,
        stiffness=settings.horizontal_stiffness or 1.0,
    )


@dataclass(frozen=True)
class ExportContract:
    """The facts about one policy's exported controller."""

    control_hz: int
    hover_rpm: float
    max_rpm: float
    rpm_min: float  # the lowest RPM the action range can command
    rpm_max: float
    vehicle: str  # the vehicle the export's thrust curve is
    thrust_curve: tuple[float, float, float]  # per motor, N = c[0]·rpm² + c[1]·rpm + c[2], at least 0
    rising_from: float  # RPM: the curve's vertex, where its inverse starts (0 for a pure quadratic)
    memory: tuple[str, ...]  # the memory parts (MEMORY_PARTS), in order
    action_history: int  # how many actions the previous_action part keeps
    rate_history: int  # how many observed angular velocities the previous_rates part keeps
    gravity: float | None  # m/s², for the disturbance observer's model
    weight_count: int
    multiply_adds: int
    observers: dict[str, Any] | None = None  # the motor correction's settings (ObserverSettings), if any

    def part_width(self, name: str) -> int:
        """Floats of memory part ``name``: MEMORY_PARTS' width, times the steps kept for the
        previous actions and rates."""
        kept = {"previous_action": self.action_history, "previous_rates": self.rate_history}.get(name, 1)
        return MEMORY_PARTS[name][0] * kept

    @property
    def memory_width(self) -> int:
        return sum(self.part_width(m) for m in self.memory)

    def metadata(self) -> dict[str, str]:
        """ASCII key/values for the ONNX model's metadata and the C header's comment."""
        memory = ", ".join(f"{MEMORY_PARTS[m][1]} ({self.part_width(m)})" for m in self.memory) or "none"
        return {
            "state": STATE_LAYOUT,
            "target": TARGET_LAYOUT,
            "rpm": f"motor speeds in RPM, {self.rpm_min:.1f} to {self.rpm_max:.1f} (hover {self.hover_rpm:.1f})",
            "motor_order": MOTOR_ORDER,
            "control_hz": f"{self.control_hz:g}",
            "vehicle": self.vehicle,
            "thrust_map": "thrust per motor (N) = max(0, {:.10g} * rpm^2 + {:.10g} * rpm + {:.10g})".format(*self.thrust_curve),
            "memory": f"{self.memory_width} floats: {memory}; all zeros at the start of every flight (reset)",
            "motor_correction": (
                "none"
                if self.observers is None
                else "the RPMs are corrected after the policy by disturbance observers ("
                + ", ".join(f"{k} {v}" for k, v in self.observers.items())
                + "); the policy's own RPM band does not bound them"
            ),
        }

    def as_json(self) -> dict[str, Any]:
        return asdict(self) | {"memory_width": self.memory_width, "weight_bytes_float32": 4 * self.weight_count}


def contract_for(policy: LearnedPolicy, vehicle: Vehicle, control_hz: int) -> ExportContract:
    """The contract of ``policy``; a policy whose header names another rate than ``control_hz``
    is refused (it integrates over its own period)."""
    header = policy.header
    if header.observation.kind == "paper":
        raise PolicyLoadError(
            "a policy observing the paper's raw state flies only to its training target; export needs kind relative or heading"
        )
    if header.control_dt is not None and not np.isclose(1.0 / header.control_dt, control_hz):
        raise PolicyLoadError(f"the policy runs at {1.0 / header.control_dt:g} Hz, the export was asked for {control_hz:g} Hz")
    if not np.isclose(vehicle.hover_rpm, header.hover_rpm, rtol=1e-9):
        raise PolicyLoadError(
            f"the policy was trained on a vehicle hovering at {header.hover_rpm:.1f} RPM, vehicle {vehicle.name} hovers at {vehicle.hover_rpm:.1f}"
        )
    observers = header.action.observers
    if observers is not None and header.vehicle != vehicle:
        raise PolicyLoadError(f"the policy's motor correction models its own vehicle, not vehicle {vehicle.name} as given")
    scale = header.action.scale
    low, high = (float(np.clip(header.hover_rpm * (1.0 + scale * a), 0.0, header.max_rpm)) for a in (-1.0, 1.0))
    if observers is not None:  # the correction may command anything the motors can do
        low, high = 0.0, float(header.max_rpm)
    observation = header.observation
    used = {
        "integral": observation.integral_gain > 0,
        "integral_target": observation.integral_gain > 0 and observation.integral_zone is not None,
        "previous_action": observation.previous_action,
        "previous_rates": observation.rate_history > 0,
        "disturbance": observation.disturbance_tau is not None,
        "observers": observers is not None,
        "attitude_filter": observation.attitude_filter_tau is not None,
    }
    memory = tuple(name for name in MEMORY_PARTS if used[name])
    return ExportContract(
        control_hz=int(control_hz),
        hover_rpm=header.hover_rpm,
        max_rpm=header.max_rpm,
        rpm_min=low,
        rpm_max=high,
        vehicle=vehicle.name,
        thrust_curve=(vehicle.thrust.quadratic, vehicle.thrust.linear, vehicle.thrust.constant),
        rising_from=vehicle.thrust.rising_from,
        memory=memory,
        action_history=max(1, observation.action_history),  # the C memory struct keeps at least one (unused without)
        rate_history=max(1, observation.rate_history),
        gravity=header.gravity,
        weight_count=sum(w.size + b.size for w, b in zip(policy.weights, policy.biases)),
        multiply_adds=sum(w.size for w in policy.weights),
        observers=None if observers is None else asdict(observers),
    )
