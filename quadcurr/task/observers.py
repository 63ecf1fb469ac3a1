"""Disturbance observers: what the last command should have done on the model, compared with
what the vehicle did, low-passed. A weaker motor set, a heavier drone or unequal motors show up
here within a few time constants, whatever the position error, so a controller can cancel them
directly instead of waiting for an integrator to wind up.

:class:`MotorCorrection` turns two of them into a correction of any controller's motor
commands (applied after the controller, so not bound by a learned policy's narrow RPM band)
and, optionally, a shift of the target it is given against a horizontal force; training
(``task.action.observers``) and the deployed policy apply it alike. The PID uses the same
pieces inside its own loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadcurr.configtools import check, check_positive_or_null
from quadcurr.sim.rotations import euler_to_matrix
from quadcurr.vehicle import Vehicle


def mixer_matrix(vehicle: Vehicle) -> np.ndarray:
    """M with (thrust, τx, τy, τz) = M · (f0, f1, f2, f3) for per-motor thrusts f (N)."""
    xy = vehicle.motor_xy  # body frame; thrust along body z, so τ = r × f ẑ = (y f, −x f, 0)
    return np.stack([np.ones(4), xy[:, 1], -xy[:, 0], vehicle.torque_to_thrust * vehicle.motor_spin])


def low_pass_gain(dt: float, tau: float) -> float:
    """A first-order low-pass's share of the way to its input per step of ``dt``: min(1, dt/τ).
    Every filter here, in Python and in the exports, steps with this one gain."""
    return min(1.0, dt / tau)


class LowPassResidual:
    """``estimate += min(1, dt/τ) · (residual − estimate)`` where an expectation exists,
    clipped to ±``limit`` per component; drones can be cleared one by one (a new episode)."""

    def __init__(self, tau: float, limit: float, dt: float, shape: tuple[int, ...]) -> None:
        self.gain, self.limit, self.shape = low_pass_gain(dt, tau), limit, shape
        self.estimate = np.zeros((0, *shape))
        self.expecting = np.zeros(0, dtype=bool)  # whether the last step left an expectation

    def reset(self, n: int) -> None:
        self.estimate = np.zeros((n, *self.shape))
        self.expecting = np.zeros(n, dtype=bool)

    def clear(self, idx: np.ndarray) -> None:
        self.estimate[idx] = 0.0
        self.expecting[idx] = False

    def update(self, residual: np.ndarray) -> np.ndarray:
        moved = np.clip(self.estimate + self.gain * (residual - self.estimate), -self.limit, self.limit)
        self.estimate = np.where(self.expecting.reshape(-1, *([1] * len(self.shape))), moved, self.estimate)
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
        self._rates = np.zeros((0, 3))  # body rates when the last command was given
        self._expected = np.zeros((0, 3))  # the angular acceleration it should give

    def reset(self, n: int) -> None:
        self._filter.reset(n)
        self._modelled, self._rates, self._expected = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))

    def clear(self, idx: np.ndarray) -> None:
        self._filter.clear(idx)
        self._modelled[idx] = 0.0

    def estimate(self, omega_body: np.ndarray) -> np.ndarray:
        """(N, 3): the estimate after the step that ends at body rates ``omega_body``."""
        return self._filter.update((omega_body - self._rates) / self.dt - self._expected)

    @property
    def current(self) -> np.ndarray:
        """(N, 3): the last estimate."""
        return self._filter.estimate

    def expect(self, omega_body: np.ndarray, rpm: np.ndarray) -> None:
        """Record what ``rpm``, commanded at body rates ``omega_body``, should do over the next step."""
        torques = self.vehicle.thrust.thrust(rpm) @ self._torque_rows.T
        if self.motor_tau > 0:  # the mean over the coming step of a lag towards them
            start = self._modelled
            decay = np.exp(-self.dt / self.motor_tau)
            self._modelled = torques + (start - torques) * decay
            torques = torques + (start - torques) * (1 - decay) * self.motor_tau / self.dt
        self._rates, self._expected = omega_body.copy(), torques / self._inertia
        self._filter.expecting[:] = True


class LiftObserver:
    """The acceleration along body z (m/s²) the model did not predict: measured from the
    velocity's change over a step, expected from the commanded RPMs' total thrust along the
    body z axis the vehicle had, less gravity. Thrust and weight offsets show up here; with
    ``horizontal`` also the world-horizontal part (a constant force, a steady tilt error)."""

    def __init__(self, vehicle: Vehicle, dt: float, tau: float, limit: float, horizontal: bool = False) -> None:
        self.vehicle, self.dt = vehicle, dt
        self._filter = LowPassResidual(tau, limit, dt, ())
        self._horizontal = LowPassResidual(tau, limit, dt, (2,)) if horizontal else None
        self._velocity, self._body_z, self._expected = np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3))

    def reset(self, n: int) -> None:
        self._filter.reset(n)
        if self._horizontal is not None:
            self._horizontal.reset(n)
        self._velocity, self._body_z, self._expected = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))

    def clear(self, idx: np.ndarray) -> None:
        self._filter.clear(idx)
        if self._horizontal is not None:
            self._horizontal.clear(idx)

    def estimate(self, velocity: np.ndarray) -> np.ndarray:
        """(N,): the estimate after the step that ends at world ``velocity``."""
        residual = (velocity - self._velocity) / self.dt - self._expected
        if self._horizontal is not None:
            self._horizontal.update(residual[:, :2])
        return self._filter.update(np.einsum("ni,ni->n", residual, self._body_z))

    @property
    def current(self) -> np.ndarray:
        """(N,): the last estimate along body z."""
        return self._filter.estimate

    @property
    def horizontal(self) -> np.ndarray:
        """(N, 2): the last world-horizontal estimate (built with ``horizontal`` only)."""
        assert self._horizontal is not None, "a LiftObserver built without horizontal=True"
        return self._horizontal.estimate

    def expect(self, velocity: np.ndarray, body_z: np.ndarray, rpm: np.ndarray) -> None:
        """Record what ``rpm``, commanded at ``velocity`` with body z axis ``body_z``, should do."""
        lift = np.sum(self.vehicle.thrust.thrust(rpm), axis=1, keepdims=True) / self.vehicle.mass
        self._velocity, self._body_z = velocity.copy(), body_z.copy()
        self._expected = lift * body_z - np.array([0.0, 0.0, self.vehicle.gravity])
        self._filter.expecting[:] = True
        if self._horizontal is not None:
            self._horizontal.expecting[:] = True


@dataclass(frozen=True)
class ObserverSettings:
    lift_tau: float | None = 0.3  # s, the thrust/weight observer's time constant (None: off)
    lift_limit: float = 4.0  # m/s²
    torque_tau: float | None = 0.3  # s, the torque observer's (None: off)
    torque_limit: float = 60.0  # rad/s², per body axis
    motor_tau: float = 0.1  # s, the motor lag the torque observer expects (0: instant)
    # 1/s²: a horizontal disturbance estimate d moves the target the policy sees by −d/this (the
    # policy's own position-error-to-acceleration gain), so it leans into a constant force
    # instead of being pushed off; needs the lift observer. None: off.
    horizontal_stiffness: float | None = None

    def __post_init__(self) -> None:
        check_positive_or_null(self.lift_tau, "lift_tau")
        check_positive_or_null(self.torque_tau, "torque_tau")
        check(self.lift_limit >= 0, "lift_limit", f"must be non-negative, got {self.lift_limit}")
        check(self.torque_limit >= 0, "torque_limit", f"must be non-negative, got {self.torque_limit}")
        check(self.motor_tau >= 0, "motor_tau", f"must be non-negative, got {self.motor_tau}")
        check_positive_or_null(self.horizontal_stiffness, "horizontal_stiffness")
        check(
            self.horizontal_stiffness is None or self.lift_tau is not None,
            "horizontal_stiffness",
            "needs the lift observer (lift_tau) to estimate the horizontal disturbance",
        )


class MotorCorrection:
    """Once per control step, in order: :meth:`observe` the states the controller sees (the
    estimates of the step that ended there), :meth:`shift` the target it is given, then
    call it with the RPMs it chose: they come back with the collective thrust and body torques
    that cancel what the observers estimate the model missed."""

    def __init__(self, vehicle: Vehicle, settings: ObserverSettings, dt: float) -> None:
        self.vehicle, self.settings = vehicle, settings
        self._mixer = mixer_matrix(vehicle)
        self._unmix = np.linalg.inv(self._mixer)
        self._inertia = np.asarray(vehicle.inertia)
        s = settings
        horizontal = s.horizontal_stiffness is not None
        self._lift = None if s.lift_tau is None else LiftObserver(vehicle, dt, s.lift_tau, s.lift_limit, horizontal)
        self._torque = None if s.torque_tau is None else TorqueObserver(vehicle, dt, s.torque_tau, s.torque_limit, s.motor_tau)
        self.n = 0

    def reset(self, n: int) -> None:
        for observer in (self._lift, self._torque):
            if observer is not None:
                observer.reset(n)
        self.n = n

    def clear(self, idx: np.ndarray) -> None:
        """Forget drones ``idx`` (their flights start anew)."""
        for observer in (self._lift, self._torque):
            if observer is not None:
                observer.clear(idx)

    def observe(self, states: np.ndarray) -> None:
        """Update the estimates with the step that ended at ``states``."""
        if self.n != len(states):
            self.reset(len(states))
        if self._lift is not None:
            self._lift.estimate(states[:, 6:9])
        if self._torque is not None:
            self._torque.estimate(_body_rates(states))

    def shift(self, targets: np.ndarray) -> np.ndarray:
        """``targets`` moved against the horizontal disturbance (as they are when that is off)."""
        stiffness = self.settings.horizontal_stiffness
        if stiffness is None:
            return targets
        assert self._lift is not None  # ObserverSettings: a shift needs the lift observer
        shifted = np.array(targets, dtype=np.float64)
        shifted[:, :2] -= self._lift.horizontal / stiffness
        return shifted

    def __call__(self, states: np.ndarray, rpm: np.ndarray) -> np.ndarray:
        if self.n != len(states):
            self.reset(len(states))
        body_z = euler_to_matrix(states[:, 3:6])[:, :, 2]
        omega_body = _body_rates(states)
        wrench = self.vehicle.thrust.thrust(rpm) @ self._mixer.T  # thrust, τx, τy, τz
        if self._lift is not None:
            wrench[:, 0] -= self.vehicle.mass * self._lift.current
        if self._torque is not None:
            wrench[:, 1:] -= self._inertia * self._torque.current
        forces = np.maximum(wrench @ self._unmix.T, 0.0)
        corrected = np.clip(self.vehicle.thrust.rpm(forces), 0.0, self.vehicle.max_rpm)
        if self._lift is not None:
            self._lift.expect(states[:, 6:9], body_z, corrected)
        if self._torque is not None:
            self._torque.expect(omega_body, corrected)
        return corrected

    def requested(self, rpm: np.ndarray) -> np.ndarray:
        """The RPMs a controller must give now for a call to command (N, 4) ``rpm``, as near as
        non-negative thrusts allow: the inverse of a call, leaving the observers as they are."""
        wrench = self.vehicle.thrust.thrust(rpm) @ self._mixer.T
        if self._lift is not None:
            wrench[:, 0] += self.vehicle.mass * self._lift.current
        if self._torque is not None:
            wrench[:, 1:] += self._inertia * self._torque.current
        forces = np.maximum(wrench @ self._unmix.T, 0.0)
        return np.clip(self.vehicle.thrust.rpm(forces), 0.0, self.vehicle.max_rpm)


def _body_rates(states: np.ndarray) -> np.ndarray:
    """(N, 3) body-frame angular rates from (N, 12) states (world-frame rates)."""
    return np.einsum("nji,nj->ni", euler_to_matrix(states[:, 3:6]), states[:, 9:12])
