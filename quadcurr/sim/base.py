"""What every simulator backend offers, and its settings.

A simulator holds N drones. Its state is the 12-vector the paper observes, in SI units:
position (3, world), Euler angles roll/pitch/yaw (3, rad), linear velocity (3, world) and
angular velocity (3, world frame, as PyBullet's ``getBaseVelocity`` reports it).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from quadcurr.configtools import check
from quadcurr.sim.perturbation import Perturbation

STATE_DIM = 12
POS, EULER, VEL, OMEGA = slice(0, 3), slice(3, 6), slice(6, 9), slice(9, 12)


@dataclass(frozen=True)
class SimSettings:
    """Integration and environment settings; both backends honour all of them."""

    backend: Literal["vector", "pybullet"] = "vector"
    physics_hz: int = 240
    control_hz: int = 30
    damping: float = 0.04
    ground: bool = True

    def __post_init__(self) -> None:
        check(self.physics_hz > 0, "physics_hz", f"must be positive, got {self.physics_hz}")
        check(self.control_hz > 0, "control_hz", f"must be positive, got {self.control_hz}")
        check(
            self.physics_hz % self.control_hz == 0,
            "control_hz",
            f"physics_hz ({self.physics_hz}) must be a multiple of control_hz ({self.control_hz})",
        )
        check(self.damping >= 0, "damping", f"must be non-negative, got {self.damping}")

    @property
    def substeps(self) -> int:
        return self.physics_hz // self.control_hz

    @property
    def dt(self) -> float:
        """Control period in seconds."""
        return 1.0 / self.control_hz


class Simulator(Protocol):
    """N drones driven by motor RPMs, one control step at a time."""

    n: int

    def reset(self, states: np.ndarray, indices: np.ndarray | None = None) -> None:
        """Place drones ``indices`` (all when None) at (k, 12) ``states``; their motors turn at
        hover RPM and their latency line holds that command."""

    def set_perturbation(self, perturbation: Perturbation, indices: np.ndarray | None = None) -> None:
        """How drones ``indices`` (all when None) differ from the model from now on."""

    def push(self, delta_v: np.ndarray) -> None:
        """Add (N, 3) ``delta_v`` to every drone's linear velocity (an impulse J gives J / m)."""

    def step(self, rpm: np.ndarray) -> None:
        """Hold (N, 4) RPMs for one control step (``substeps`` physics steps)."""

    def states(self) -> np.ndarray:
        """(N, 12) current states."""

    def motor_speeds(self) -> np.ndarray:
        """(N, 4) the RPM each motor turns at now."""

    def close(self) -> None:
        """Release what the backend holds (PyBullet servers)."""


def check_states(states: np.ndarray, n: int) -> np.ndarray:
    states = np.asarray(states, dtype=np.float64)
    if states.shape != (n, STATE_DIM):
        raise ValueError(f"expected states of shape ({n}, {STATE_DIM}), got {states.shape}")
    if not np.all(np.isfinite(states)):
        raise ValueError("states contain NaN or infinity")
    return states
