"""How a real vehicle differs from the model, drone by drone: what both backends apply.

Every field is an array over the N drones of a simulator; :meth:`Perturbation.nominal` is no
difference from the vehicle at all, and a simulator given it computes exactly what it computes
without one.

- ``mass_scale``, ``inertia_scale``: the rigid body's mass and principal inertias;
- ``thrust_scale``, ``torque_scale``: each motor's kf and km;
- ``motor_tau_up_s``, ``motor_tau_down_s``: first-order motor dynamics, integrated at the
  physics rate, the rise time constant when the command is above the motor's speed and the
  fall one below (0: the motor follows at once); absolute, the vehicle's own in ``nominal``;
- ``latency_steps``: physics steps between a command and the motors receiving it;
- ``external_force_N``: a constant force in the world frame at the centre of mass (wind, an
  off-centre battery's share of weight).

At a reset the motors spin at hover RPM of the nominal model and the latency line is full
of that command, as for a drone handed over in flight.

:meth:`Perturbation.features` is the same difference as a few numbers of order one, for a
critic that is told each drone's dynamics (``ppo.critic_observes_dynamics``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from quadcurr.vehicle import Vehicle

# What one unit of each feature is: about the half-width of the realistic spread
# (conf/dynamics/realistic.yaml), so every feature of a stock Crazyflie lies within about ±1.
FEATURE_UNITS = {
    "mass_scale": 0.1,
    "inertia_scale": 0.3,
    "thrust_scale": 0.1,
    "yaw_ratio": 0.3,
    "motor_tau_s": 0.2,
    "latency_s": 0.02,
    "external_force_N": 0.01,
}
N_FEATURES = 15  # mass, 3 inertias, 4 thrusts, the yaw ratio, 2 motor constants, latency, 3 forces


@dataclass(frozen=True)
class Perturbation:
    mass_scale: np.ndarray  # (N,)
    inertia_scale: np.ndarray  # (N, 3)
    thrust_scale: np.ndarray  # (N, 4)
    torque_scale: np.ndarray  # (N, 4)
    motor_tau_up_s: np.ndarray  # (N,)
    motor_tau_down_s: np.ndarray  # (N,)
    latency_steps: np.ndarray  # (N,) integers
    external_force_N: np.ndarray  # (N, 3)

    def __post_init__(self) -> None:
        n = len(self.mass_scale)
        shapes = {"inertia_scale": (n, 3), "thrust_scale": (n, 4), "torque_scale": (n, 4), "external_force_N": (n, 3)}
        for f in fields(self):
            value = getattr(self, f.name)
            expected = shapes.get(f.name, (n,))
            if np.shape(value) != expected:
                raise ValueError(f"perturbation {f.name} must have shape {expected}, got {np.shape(value)}")
        for name in ("mass_scale", "inertia_scale", "thrust_scale", "torque_scale"):
            if not np.all(getattr(self, name) > 0):
                raise ValueError(f"perturbation {name} must be positive")
        if np.any(self.motor_tau_up_s < 0) or np.any(self.motor_tau_down_s < 0) or np.any(self.latency_steps < 0):
            raise ValueError("motor time constants and latency must be non-negative")

    @classmethod
    def nominal(cls, n: int, vehicle: Vehicle) -> Perturbation:
        """``n`` drones exactly as ``vehicle`` is modelled (its own motors)."""
        return cls(
            np.ones(n),
            np.ones((n, 3)),
            np.ones((n, 4)),
            np.ones((n, 4)),
            np.full(n, vehicle.motor_tau_up_s),
            np.full(n, vehicle.motor_tau_down_s),
            np.zeros(n, np.int64),
            np.zeros((n, 3)),
        )

    def __len__(self) -> int:
        return len(self.mass_scale)

    def subset(self, indices: np.ndarray) -> Perturbation:
        return Perturbation(*(np.asarray(getattr(self, f.name))[indices] for f in fields(self)))

    def where(self, keep: np.ndarray, other: Perturbation) -> Perturbation:
        """Per drone, this perturbation where ``keep`` (N,) is true, else ``other``'s."""

        def pick(name: str) -> np.ndarray:
            mine = np.asarray(getattr(self, name))
            return np.where(keep.reshape((-1,) + (1,) * (mine.ndim - 1)), mine, getattr(other, name))

        return Perturbation(*(pick(f.name) for f in fields(self)))

    def features(self, vehicle: Vehicle, physics_hz: int) -> np.ndarray:
        """(N, ``N_FEATURES``) each drone's difference from ``vehicle`` in ``FEATURE_UNITS``:
        scales as their offset from 1, the yaw torque's ratio to thrust (one draw per drone),
        the motor time constants' offsets from the vehicle's, latency, the force per world
        axis. The model itself is all zeros."""
        u = FEATURE_UNITS
        yaw_ratio = self.torque_scale[:, :1] / self.thrust_scale[:, :1]
        return np.hstack(
            [
                (self.mass_scale[:, None] - 1.0) / u["mass_scale"],
                (self.inertia_scale - 1.0) / u["inertia_scale"],
                (self.thrust_scale - 1.0) / u["thrust_scale"],
                (yaw_ratio - 1.0) / u["yaw_ratio"],
                (self.motor_tau_up_s[:, None] - vehicle.motor_tau_up_s) / u["motor_tau_s"],
                (self.motor_tau_down_s[:, None] - vehicle.motor_tau_down_s) / u["motor_tau_s"],
                self.latency_steps[:, None] / physics_hz / u["latency_s"],
                self.external_force_N / u["external_force_N"],
            ]
        )

    def motor_alphas(self, physics_dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Per drone, the fraction of the gap a motor closes in one physics step when speeding
        up and when slowing down: 1 − exp(−dt/τ), exactly 1 for τ = 0 (no lag)."""

        def alpha(tau: np.ndarray) -> np.ndarray:
            out = np.ones(len(tau))
            lag = tau > 0
            out[lag] = -np.expm1(-physics_dt / tau[lag])
            return out

        return alpha(np.asarray(self.motor_tau_up_s, dtype=np.float64)), alpha(
            np.asarray(self.motor_tau_down_s, dtype=np.float64)
        )


def motor_step(command: np.ndarray, speed: np.ndarray, alpha_up: np.ndarray, alpha_down: np.ndarray) -> np.ndarray:
    """One physics step of first-order motors: the speeds after ``command`` acted for one step
    (arrays broadcast: (N, 4) commands and speeds, (N, 1) alphas). PyBullet's backend uses it;
    the numba kernel inlines the same arithmetic."""
    alpha = np.where(command > speed, alpha_up, alpha_down)
    return np.where(alpha >= 1.0, command, speed + alpha * (command - speed))
