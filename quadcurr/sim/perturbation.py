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
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from quadcurr.vehicle import Vehicle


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
