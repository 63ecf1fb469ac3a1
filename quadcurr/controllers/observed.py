"""Any controller with disturbance observers around it: its motor commands are corrected by
the collective thrust and body torques that cancel what the observers measured the model
missed (:mod:`quadcurr.controllers.observers`). The correction is applied in motor space
after the controller, so it is not bound by a learned policy's narrow RPM band: the nominal
policy then holds thrust, weight and unequal-motor offsets it was never trained on. Constant
horizontal forces, motor lag and latency it does not address."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadcurr.configtools import check, check_positive_or_null
from quadcurr.controllers import Controller
from quadcurr.controllers.inputs import as_batch, batch_targets
from quadcurr.controllers.observers import LiftObserver, TorqueObserver, mixer_matrix
from quadcurr.sim.rotations import euler_to_matrix
from quadcurr.vehicle import Vehicle


@dataclass(frozen=True)
class ObserverSettings:
    lift_tau: float | None = 0.3  # s, the thrust/weight observer's time constant (None: off)
    lift_limit: float = 4.0  # m/s²
    torque_tau: float | None = 0.3  # s, the torque observer's (None: off)
    torque_limit: float = 60.0  # rad/s², per body axis
    motor_tau: float = 0.1  # s, the motor lag the torque observer expects (0: instant)

    def __post_init__(self) -> None:
        check_positive_or_null(self.lift_tau, "lift_tau")
        check_positive_or_null(self.torque_tau, "torque_tau")
        check(self.lift_limit >= 0, "lift_limit", f"must be non-negative, got {self.lift_limit}")
        check(self.torque_limit >= 0, "torque_limit", f"must be non-negative, got {self.torque_limit}")
        check(self.motor_tau >= 0, "motor_tau", f"must be non-negative, got {self.motor_tau}")


class ObservedController:
    """``inner``'s RPMs, corrected by the observers' estimates."""

    def __init__(self, inner: Controller, vehicle: Vehicle, settings: ObserverSettings, dt: float) -> None:
        self.inner, self.vehicle, self.settings = inner, vehicle, settings
        self.name = f"{inner.name}_observed"
        self._mixer = mixer_matrix(vehicle)
        self._unmix = np.linalg.inv(self._mixer)
        self._inertia = np.asarray(vehicle.inertia)
        s = settings
        self._lift = None if s.lift_tau is None else LiftObserver(vehicle, dt, s.lift_tau, s.lift_limit)
        self._torque = None if s.torque_tau is None else TorqueObserver(vehicle, dt, s.torque_tau, s.torque_limit, s.motor_tau)
        self._n = -1

    def reset(self, n: int) -> None:
        self.inner.reset(n)
        for observer in (self._lift, self._torque):
            if observer is not None:
                observer.reset(n)
        self._n = n

    def __call__(self, states: np.ndarray | Sequence[float], target: np.ndarray | Sequence[float]) -> np.ndarray:
        batch, single = as_batch(states, 12, "state")
        targets = batch_targets(target, len(batch))
        if self._n != len(batch):
            self.reset(len(batch))
        rot = euler_to_matrix(batch[:, 3:6])  # body → world
        body_z = rot[:, :, 2]
        omega_body = np.einsum("nji,nj->ni", rot, batch[:, 9:12])
        wrench = (self.vehicle.kf * np.asarray(self.inner(batch, targets)) ** 2) @ self._mixer.T  # thrust, τx, τy, τz
        if self._lift is not None:
            wrench[:, 0] -= self.vehicle.mass * self._lift.estimate(batch[:, 6:9])
        if self._torque is not None:
            wrench[:, 1:] -= self._inertia * self._torque.estimate(omega_body)
        forces = np.maximum(wrench @ self._unmix.T, 0.0)
        rpm = np.clip(np.sqrt(forces / self.vehicle.kf), 0.0, self.vehicle.max_rpm)
        if self._lift is not None:
            self._lift.expect(batch[:, 6:9], body_z, rpm)
        if self._torque is not None:
            self._torque.expect(omega_body, rpm)
        return rpm[0] if single else rpm
