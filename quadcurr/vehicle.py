"""The Crazyflie's physical parameters, shared by every simulator backend and controller."""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib.resources import files

import numpy as np

from quadcurr.configtools import build, check
from quadcurr.errors import ConfigError

N_MOTORS = 4


@dataclass(frozen=True)
class Motor:
    """One rotor: body-frame position and the sign of its reaction torque about body z."""

    x: float
    y: float
    spin: int

    def __post_init__(self) -> None:
        check(self.spin in (-1, 1), "spin", f"must be -1 or 1, got {self.spin}")


@dataclass(frozen=True)
class ThrustCurve:
    """One motor's thrust in N as the polynomial of its speed in RPM that identification fits,
    ``quadratic·rpm² + linear·rpm + constant``, never below zero (gym-pybullet-drones' cf2x:
    the quadratic alone; a measured Crazyflie 2.1 has a linear term too)."""

    quadratic: float  # N / RPM²
    linear: float  # N / RPM
    constant: float  # N

    def __post_init__(self) -> None:
        check(self.quadratic > 0, "quadratic", f"must be positive, got {self.quadratic}")

    @property
    def is_pure_quadratic(self) -> bool:
        return self.linear == 0.0 and self.constant == 0.0

    @property
    def rising_from(self) -> float:
        """The least RPM from which more speed gives more thrust: where the polynomial crosses
        zero on its rising side (below, the thrust is clipped to 0), else its vertex, or 0."""
        q, lin, const = self.quadratic, self.linear, self.constant
        discriminant = lin * lin - 4.0 * q * const
        if discriminant >= 0.0:
            return max(0.0, (-lin + math.sqrt(discriminant)) / (2.0 * q))
        return max(0.0, -lin / (2.0 * q))

    def thrust(self, rpm: np.ndarray | float) -> np.ndarray:
        """Thrust per motor, N, at ``rpm`` (any shape)."""
        rpm = np.asarray(rpm, dtype=np.float64)
        if self.is_pure_quadratic:  # the exact arithmetic of kf·rpm², bit for bit
            return self.quadratic * rpm**2
        return np.maximum(self.quadratic * rpm**2 + self.linear * rpm + self.constant, 0.0)

    def rpm(self, thrust: np.ndarray | float) -> np.ndarray:
        """The RPM (on the rising branch) giving ``thrust`` N; thrusts below the curve's least
        there give that least speed."""
        thrust = np.asarray(thrust, dtype=np.float64)
        if self.is_pure_quadratic:
            return np.sqrt(np.maximum(thrust, 0.0) / self.quadratic)
        q, lin = self.quadratic, self.linear
        discriminant = np.maximum(lin * lin - 4.0 * q * (self.constant - thrust), 0.0)
        return np.maximum((-lin + np.sqrt(discriminant)) / (2.0 * q), self.rising_from)

    def slope(self, rpm: np.ndarray | float) -> np.ndarray:
        """dThrust/dRPM, N per RPM, at ``rpm`` on the rising branch (what a linearization needs)."""
        return 2.0 * self.quadratic * np.asarray(rpm, dtype=np.float64) + self.linear


@dataclass(frozen=True)
class Vehicle:
    """Quadrotor rigid body, rotors (thrust curve, reaction torque proportional to thrust) and
    first-order motors.

    No defaults: the values live in ``conf/vehicle/<name>.yaml`` only, each with its source;
    :func:`load_vehicle` reads a packaged one outside Hydra.
    """

    name: str
    mass: float  # kg
    inertia: tuple[float, float, float]  # kg m², principal axes = body axes
    thrust: ThrustCurve  # per motor
    torque_to_thrust: float  # m: each motor's reaction torque about body z per N of its thrust
    max_rpm: float  # the fastest a motor turns
    motor_tau_up_s: float  # first-order time constant while a motor speeds up; 0: instant
    motor_tau_down_s: float  # while it slows down (propellers coast down: the slower one)
    gravity: float  # m/s²
    motors: tuple[Motor, ...]
    collision_box: tuple[float, float, float]  # m, the PyBullet collision box

    def __post_init__(self) -> None:
        for name in ("mass", "torque_to_thrust", "gravity", "max_rpm"):
            check(getattr(self, name) > 0, name, f"must be positive, got {getattr(self, name)}")
        for name in ("motor_tau_up_s", "motor_tau_down_s"):
            check(getattr(self, name) >= 0, name, f"must be non-negative, got {getattr(self, name)}")
        for i, value in enumerate(self.inertia):
            check(value > 0, f"inertia[{i}]", f"must be positive, got {value}")
        for i, value in enumerate(self.collision_box):
            check(value > 0, f"collision_box[{i}]", f"must be positive, got {value}")
        top = float(self.thrust.thrust(self.max_rpm))
        check(
            top > self.weight_per_motor,
            "thrust",
            f"gives {top:.4g} N per motor at max_rpm {self.max_rpm:g}, not more than the {self.weight_per_motor:.4g} N "
            f"each must carry to hover ({self.mass} kg at {self.gravity} m/s²)",
        )
        check(
            len(self.motors) == N_MOTORS,
            "motors",
            f"a quadrotor has {N_MOTORS} motors, got {len(self.motors)}",
        )
        check(sum(m.spin for m in self.motors) == 0, "motors", "spins must cancel (two +1, two -1)")

    @property
    def weight_per_motor(self) -> float:
        """N: the share of the weight each motor carries in a hover."""
        return self.mass * self.gravity / N_MOTORS

    @property
    def hover_rpm(self) -> float:
        """RPM at which the four motors together carry the weight."""
        if self.thrust.is_pure_quadratic:  # the closed form of kf·rpm² = m g / 4, bit for bit
            return math.sqrt(self.mass * self.gravity / (N_MOTORS * self.thrust.quadratic))
        return float(self.thrust.rpm(self.weight_per_motor))

    @property
    def max_thrust(self) -> float:
        """N per motor at ``max_rpm``."""
        return float(self.thrust.thrust(self.max_rpm))

    @property
    def thrust_to_weight(self) -> float:
        return N_MOTORS * self.max_thrust / (self.mass * self.gravity)

    @property
    def motor_xy(self) -> np.ndarray:
        """(4, 2) body-frame motor positions."""
        return np.array([[m.x, m.y] for m in self.motors], dtype=np.float64)

    @property
    def motor_spin(self) -> np.ndarray:
        return np.array([m.spin for m in self.motors], dtype=np.float64)


def load_vehicle(name: str = "cf2x") -> Vehicle:
    """The packaged vehicle ``conf/vehicle/<name>.yaml``, as ``vehicle=<name>`` composes it."""
    import yaml

    resource = files("quadcurr.conf") / "vehicle" / f"{name}.yaml"
    if not resource.is_file():
        raise ConfigError("vehicle", f"no packaged vehicle {name!r}")
    return build(Vehicle, yaml.safe_load(resource.read_text()), "vehicle")
