"""The Crazyflie's physical parameters, shared by every simulator backend."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from quadcurr.configtools import check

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
class Vehicle:
    """Quadrotor rigid body and rotor model (thrust kf·rpm², reaction torque km·rpm²)."""

    name: str = "cf2x"
    mass: float = 0.027
    arm: float = 0.03973
    prop_radius: float = 0.0231348
    inertia: tuple[float, float, float] = (1.395e-5, 1.436e-5, 2.173e-5)
    kf: float = 3.16e-10
    km: float = 7.94e-12
    gravity: float = 9.8
    thrust_to_weight: float = 2.25
    motors: tuple[Motor, ...] = field(
        default_factory=lambda: (
            Motor(0.028, -0.028, -1),
            Motor(-0.028, -0.028, 1),
            Motor(-0.028, 0.028, -1),
            Motor(0.028, 0.028, 1),
        )
    )
    collision_box: tuple[float, float, float] = (0.08, 0.08, 0.025)

    def __post_init__(self) -> None:
        for name in ("mass", "arm", "prop_radius", "kf", "km", "gravity"):
            check(getattr(self, name) > 0, name, f"must be positive, got {getattr(self, name)}")
        for i, value in enumerate(self.inertia):
            check(value > 0, f"inertia[{i}]", f"must be positive, got {value}")
        for i, value in enumerate(self.collision_box):
            check(value > 0, f"collision_box[{i}]", f"must be positive, got {value}")
        check(self.thrust_to_weight > 1, "thrust_to_weight", f"must exceed 1 to hover, got {self.thrust_to_weight}")
        check(
            len(self.motors) == N_MOTORS,
            "motors",
            f"a quadrotor has {N_MOTORS} motors, got {len(self.motors)}",
        )
        check(sum(m.spin for m in self.motors) == 0, "motors", "spins must cancel (two +1, two -1)")

    @property
    def hover_rpm(self) -> float:
        """RPM at which the four motors together carry the weight."""
        return math.sqrt(self.mass * self.gravity / (N_MOTORS * self.kf))

    @property
    def max_rpm(self) -> float:
        return math.sqrt(self.thrust_to_weight * self.mass * self.gravity / (N_MOTORS * self.kf))

    @property
    def motor_xy(self) -> np.ndarray:
        """(4, 2) body-frame motor positions."""
        return np.array([[m.x, m.y] for m in self.motors], dtype=np.float64)

    @property
    def motor_spin(self) -> np.ndarray:
        return np.array([m.spin for m in self.motors], dtype=np.float64)
