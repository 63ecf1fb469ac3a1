"""The Crazyflie's physical parameters, shared by every simulator backend."""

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
class Vehicle:
    """Quadrotor rigid body and rotor model (thrust kf·rpm², reaction torque km·rpm²).

    No defaults: the values live in ``conf/vehicle/<name>.yaml`` only; :func:`load_vehicle`
    reads a packaged one outside Hydra.
    """

    name: str
    mass: float  # kg
    inertia: tuple[float, float, float]  # kg m², principal axes = body axes
    kf: float  # N / RPM²
    km: float  # N m / RPM²
    gravity: float  # m/s²
    thrust_to_weight: float  # sets the maximum RPM
    motors: tuple[Motor, ...]
    collision_box: tuple[float, float, float]  # m, the PyBullet collision box

    def __post_init__(self) -> None:
        for name in ("mass", "kf", "km", "gravity"):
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


def load_vehicle(name: str = "cf2x") -> Vehicle:
    """The packaged vehicle ``conf/vehicle/<name>.yaml``, as ``vehicle=<name>`` composes it."""
    import yaml

    resource = files("quadcurr.conf") / "vehicle" / f"{name}.yaml"
    if not resource.is_file():
        raise ConfigError("vehicle", f"no packaged vehicle {name!r}")
    return build(Vehicle, yaml.safe_load(resource.read_text()), "vehicle")
