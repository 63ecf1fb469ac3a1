"""Disturbance observers: what the last command should have done on the model, compared with
what the vehicle did, low-passed. A weaker motor set, a heavier drone or unequal motors show up
here within a few time constants, whatever the position error, so a controller can cancel them
directly instead of waiting for an integrator to wind up."""

from __future__ import annotations

import numpy as np

from quadcurr.vehicle import Vehicle


def mixer_matrix(vehicle: Vehicle) -> np.ndarray:
    """M with (thrust, τx, τy, τz) = M · (f0, f1, f2, f3) for per-motor thrusts f (N)."""
    xy = vehicle.motor_xy  # body frame; thrust along body z, so τ = r × f ẑ = (y f, −x f, 0)
    return np.stack([np.ones(4), xy[:, 1], -xy[:, 0], vehicle.km / vehicle.kf * vehicle.motor_spin])


class LowPassResidual:
    """``estimate += min(1, dt/τ) · (residual − estimate)``, clipped to ±``limit`` per component."""

    def __init__(self, tau: float, limit: float, dt: float, shape: tuple[int, ...]) -> None:
        self.gain, self.limit, self.shape = min(1.0, dt / tau), limit, shape
        self.estimate = np.zeros((0, *shape))

    def reset(self, n: int) -> None:
        self.estimate = np.zeros((n, *self.shape))

    def update(self, residual: np.ndarray) -> np.ndarray:
        self.estimate = np.clip(self.estimate + self.gain * (residual - self.estimate), -self.limit, self.limit)
        return self.estimate


class TorqueObserver:
    """The body angular acceleration (rad/s²) the model did not predict: measured from the
    body rates' change over a step, expected from the commanded RPMs' torques over the
    inertia, through a first-order motor lag of ``motor_tau`` (0: instant motors) so that slow
    motors' transients are not taken for a disturbance."""

    def __init__(self, vehicle: Vehicle, dt: float, tau: float, limit: float, motor_tau: float = 0.0) -> None:
        self.vehicle, self.dt, self.motor_tau = vehicle, dt, motor_tau
        self._torque_rows = mixer_matrix(vehicle)[1:]
        self._inertia = np.asarray(vehicle.inertia)  # principal axes = body axes
        self._filter = LowPassResidual(tau, limit, dt, (3,))
        self._modelled = np.zeros((0, 3))  # the torques the modelled (lagging) motors give now
        self._expected: tuple[np.ndarray, np.ndarray] | None = None  # (body rates, angular acceleration expected)

    def reset(self, n: int) -> None:
        self._filter.reset(n)
        self._modelled = np.zeros((n, 3))
        self._expected = None

    def estimate(self, omega_body: np.ndarray) -> np.ndarray:
        """(N, 3): the estimate after the step that ends at body rates ``omega_body``."""
        if self._expected is not None:
            previous, expected = self._expected
            self._filter.update((omega_body - previous) / self.dt - expected)
        return self._filter.estimate

    def expect(self, omega_body: np.ndarray, rpm: np.ndarray) -> None:
        """Record what ``rpm``, commanded at body rates ``omega_body``, should do over the next step."""
        torques = (self.vehicle.kf * rpm**2) @ self._torque_rows.T
        if self.motor_tau > 0:  # the mean over the coming step of a lag towards them
            start = self._modelled
            decay = np.exp(-self.dt / self.motor_tau)
            self._modelled = torques + (start - torques) * decay
            torques = torques + (start - torques) * (1 - decay) * self.motor_tau / self.dt
        self._expected = (omega_body.copy(), torques / self._inertia)


class LiftObserver:
    """The acceleration along body z (m/s²) the model did not predict: measured from the
    velocity's change over a step, expected from the commanded RPMs' total thrust along the
    body z axis the vehicle had, less gravity. Thrust and weight offsets show up here."""

    def __init__(self, vehicle: Vehicle, dt: float, tau: float, limit: float) -> None:
        self.vehicle, self.dt = vehicle, dt
        self._filter = LowPassResidual(tau, limit, dt, ())
        self._expected: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # (velocity, body z, acceleration)

    def reset(self, n: int) -> None:
        self._filter.reset(n)
        self._expected = None

    def estimate(self, velocity: np.ndarray) -> np.ndarray:
        """(N,): the estimate after the step that ends at world ``velocity``."""
        if self._expected is not None:
            previous, body_z, expected = self._expected
            measured = (velocity - previous) / self.dt
            self._filter.update(np.einsum("ni,ni->n", measured - expected, body_z))
        return self._filter.estimate

    def expect(self, velocity: np.ndarray, body_z: np.ndarray, rpm: np.ndarray) -> None:
        """Record what ``rpm``, commanded at ``velocity`` with body z axis ``body_z``, should do."""
        lift = self.vehicle.kf * np.sum(rpm**2, axis=1, keepdims=True) / self.vehicle.mass
        self._expected = (velocity.copy(), body_z.copy(), lift * body_z - np.array([0.0, 0.0, self.vehicle.gravity]))
