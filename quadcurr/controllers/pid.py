"""A classical baseline: cascaded position → attitude PID with an X-configuration mixer.

Outer loop (world frame): a desired acceleration from PID on the position error and D on the
velocity, plus gravity, with its horizontal part limited to ``max_tilt_deg``. Its direction
is the desired body z axis; its projection on the current body z the collective thrust.
Inner loop (body frame): PD on the tilt error (the rotation taking body z to the desired z)
and on the wrapped yaw error, scaled by the inertia into torques. The mixer inverts the
Crazyflie's thrust/torque map (the vehicle's motor order and spins) to per-motor thrusts, then RPMs.
The control law is the textbook one (as in gym-pybullet-drones' DSLPIDControl); the code is ours.
For a vehicle that differs from the model it has integrators on position, tilt and yaw and
disturbance observers (``disturbance_tau`` for acceleration, ``torque_disturbance_tau`` for
rotation) that cancel what the model did not predict.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quadcurr.configtools import check, check_positive_or_null
from quadcurr.controllers.inputs import as_batch, batch_targets
from quadcurr.sim.rotations import euler_to_matrix, wrap_angle
from quadcurr.task.observers import LowPassResidual, TorqueObserver, mixer_matrix
from quadcurr.vehicle import Vehicle


@dataclass(frozen=True)
class PIDGains:
    position_p: tuple[float, float, float] = (4.0, 4.0, 6.0)  # 1/s², per world axis
    position_i: tuple[float, float, float] = (0.2, 0.2, 1.0)  # 1/s³
    position_d: tuple[float, float, float] = (3.5, 3.5, 4.5)  # 1/s
    integral_limit: float = 0.05  # m·s, per axis
    integral_zone: float = 0.1  # m: integrate only this close to the target (no wind-up on the way)
    max_tilt_deg: float = 12.0  # the commanded tilt stays below the spec's 15°
    tilt_p: float = 100.0  # 1/s²
    tilt_i: float = 0.0  # 1/s³: removes a steady roll/pitch torque (unequal motors)
    tilt_integral_limit: float = 0.2  # rad·s
    tilt_d: float = 18.0  # 1/s
    yaw_p: float = 16.0  # 1/s²
    yaw_i: float = 0.0  # 1/s³: removes a steady yaw torque (unequal motors)
    yaw_integral_limit: float = 0.5  # rad·s
    yaw_d: float = 8.0  # 1/s
    max_yaw_error_deg: float = 45.0  # the yaw error the loop acts on is saturated here
    # A disturbance observer: the measured acceleration (velocity change per step) minus what
    # the last command should have given on the model, low-passed with this time constant (s),
    # is subtracted from the next command, so a weaker motor set, a heavier drone or a steady
    # force is cancelled in a few τ, whatever the position error. None: off.
    disturbance_tau: float | None = None
    disturbance_limit: float = 4.0  # m/s², per axis
    # The same for rotation: the measured angular acceleration (body rates' change per step)
    # minus what the last command's torques should have given, low-passed with this time
    # constant (s) and subtracted from the next angular command: unequal motors' steady
    # torques are cancelled without waiting for a tilt or yaw error to build. None: off.
    torque_disturbance_tau: float | None = None
    torque_disturbance_limit: float = 60.0  # rad/s², per body axis
    # The motors the torque observer expects: a first-order lag of this time constant (s) on
    # the commanded torques, so slow motors' transients are not taken for a disturbance. 0: instant.
    torque_model_tau: float = 0.0
    # None: motors use 0 … max RPM; a fraction b limits them to hover·(1 ± b), e.g. 0.05 for
    # the learned policy's ±5 % band, for a comparison with equal authority.
    rpm_band: float | None = None

    def __post_init__(self) -> None:
        check(0 < self.max_tilt_deg < 60, "max_tilt_deg", f"must lie in (0, 60), got {self.max_tilt_deg}")
        check(self.integral_limit >= 0, "integral_limit", f"must be non-negative, got {self.integral_limit}")
        check(self.integral_zone >= 0, "integral_zone", f"must be non-negative, got {self.integral_zone}")
        check(self.yaw_i >= 0, "yaw_i", f"must be non-negative, got {self.yaw_i}")
        check(self.tilt_i >= 0, "tilt_i", f"must be non-negative, got {self.tilt_i}")
        check(self.tilt_integral_limit >= 0, "tilt_integral_limit", f"must be non-negative, got {self.tilt_integral_limit}")
        check(self.yaw_integral_limit >= 0, "yaw_integral_limit", f"must be non-negative, got {self.yaw_integral_limit}")
        check(self.max_yaw_error_deg > 0, "max_yaw_error_deg", f"must be positive, got {self.max_yaw_error_deg}")
        check_positive_or_null(self.disturbance_tau, "disturbance_tau")
        check(self.disturbance_limit >= 0, "disturbance_limit", f"must be non-negative, got {self.disturbance_limit}")
        check_positive_or_null(self.torque_disturbance_tau, "torque_disturbance_tau")
        check(self.torque_model_tau >= 0, "torque_model_tau", f"must be non-negative, got {self.torque_model_tau}")
        check(
            self.torque_disturbance_limit >= 0,
            "torque_disturbance_limit",
            f"must be non-negative, got {self.torque_disturbance_limit}",
        )
        check(self.rpm_band is None or 0 < self.rpm_band <= 1, "rpm_band", f"must lie in (0, 1] or be null, got {self.rpm_band}")
        for name in ("position_p", "position_i", "position_d"):
            check(all(g >= 0 for g in getattr(self, name)), name, f"gains must be non-negative, got {getattr(self, name)}")


class PIDController:
    name = "pid"

    def __init__(self, vehicle: Vehicle, gains: PIDGains, dt: float) -> None:
        self.vehicle, self.gains, self.dt = vehicle, gains, dt
        self._unmix = np.linalg.inv(mixer_matrix(vehicle))
        self._inertia = np.asarray(vehicle.inertia)  # principal axes = body axes
        self._integral = np.zeros((0, 3))
        self._yaw_integral = np.zeros(0)
        self._tilt_integral = np.zeros((0, 2))
        self._disturbance = (
            None if gains.disturbance_tau is None else LowPassResidual(gains.disturbance_tau, gains.disturbance_limit, dt, (3,))
        )
        self._velocity = np.zeros((0, 3))  # at the last command
        self._expected = np.zeros((0, 3))  # the acceleration the last command should give
        self._torque_observer = (
            None
            if gains.torque_disturbance_tau is None
            else TorqueObserver(vehicle, dt, gains.torque_disturbance_tau, gains.torque_disturbance_limit, gains.torque_model_tau)
        )

    def reset(self, n: int) -> None:
        self._integral = np.zeros((n, 3))
        self._yaw_integral = np.zeros(n)
        self._tilt_integral = np.zeros((n, 2))
        if self._disturbance is not None:
            self._disturbance.reset(n)
        self._velocity, self._expected = np.zeros((n, 3)), np.zeros((n, 3))
        if self._torque_observer is not None:
            self._torque_observer.reset(n)

    def __call__(self, states: np.ndarray | Sequence[float], target: np.ndarray | Sequence[float]) -> np.ndarray:
        batch, single = as_batch(states, 12, "state")
        targets = batch_targets(target, len(batch))
        if len(self._integral) != len(batch):
            self.reset(len(batch))
        rpm = self._rpm(batch, targets)
        return rpm[0] if single else rpm

    def _rpm(self, s: np.ndarray, targets: np.ndarray) -> np.ndarray:
        g = self.gains
        error = targets[:, :3] - s[:, 0:3]
        near = np.linalg.norm(error, axis=1, keepdims=True) < g.integral_zone
        self._integral = np.clip(self._integral + near * error * self.dt, -g.integral_limit, g.integral_limit)
        accel = (
            np.asarray(g.position_p) * error + np.asarray(g.position_i) * self._integral - np.asarray(g.position_d) * s[:, 6:9]
        )
        if self._disturbance is not None:  # the low-passed acceleration the model did not predict
            accel -= self._disturbance.update((s[:, 6:9] - self._velocity) / self.dt - self._expected)
        gravity = self.vehicle.gravity
        accel[:, 2] = np.maximum(accel[:, 2] + gravity, 0.1 * gravity)
        horizontal = np.linalg.norm(accel[:, :2], axis=1, keepdims=True)
        limit = accel[:, 2:3] * np.tan(np.radians(g.max_tilt_deg))
        accel[:, :2] *= np.minimum(1.0, limit / np.maximum(horizontal, 1e-12))

        rot = euler_to_matrix(s[:, 3:6])  # (N, 3, 3) body → world
        body_z = rot[:, :, 2]
        thrust = self.vehicle.mass * np.einsum("ni,ni->n", accel, body_z)
        desired_z = accel / np.linalg.norm(accel, axis=1, keepdims=True)
        tilt_error = np.einsum("nji,nj->ni", rot, np.cross(body_z, desired_z))  # body frame
        omega_body = np.einsum("nji,nj->ni", rot, s[:, 9:12])
        yaw_limit = np.radians(g.max_yaw_error_deg)
        yaw_error = np.clip(wrap_angle(targets[:, 3] - s[:, 5]), -yaw_limit, yaw_limit)
        limit = g.tilt_integral_limit
        self._tilt_integral = np.clip(self._tilt_integral + tilt_error[:, :2] * self.dt, -limit, limit)
        near = near[:, 0]
        self._yaw_integral = np.clip(self._yaw_integral + near * yaw_error * self.dt, -g.yaw_integral_limit, g.yaw_integral_limit)
        angular_accel = np.stack(
            [
                g.tilt_p * tilt_error[:, 0] + g.tilt_i * self._tilt_integral[:, 0] - g.tilt_d * omega_body[:, 0],
                g.tilt_p * tilt_error[:, 1] + g.tilt_i * self._tilt_integral[:, 1] - g.tilt_d * omega_body[:, 1],
                g.yaw_p * yaw_error + g.yaw_i * self._yaw_integral - g.yaw_d * omega_body[:, 2],
            ],
            axis=1,
        )
        if self._torque_observer is not None:
            angular_accel -= self._torque_observer.estimate(omega_body)
        torque = angular_accel * self._inertia
        forces = np.concatenate([thrust[:, None], torque], axis=1) @ self._unmix.T
        rpm = self.vehicle.thrust.rpm(forces)
        if g.rpm_band is None:
            rpm = np.clip(rpm, 0.0, self.vehicle.max_rpm)
        else:
            hover = self.vehicle.hover_rpm
            rpm = np.clip(rpm, hover * (1 - g.rpm_band), min(hover * (1 + g.rpm_band), self.vehicle.max_rpm))
        if self._disturbance is not None:
            # what these RPMs should do on the model with the attitude asked for, checked next
            # step: an inner loop that does not reach that attitude counts as a disturbance too
            lift = np.sum(self.vehicle.thrust.thrust(rpm), axis=1, keepdims=True) / self.vehicle.mass
            self._velocity, self._expected = s[:, 6:9].copy(), lift * desired_z - np.array([0.0, 0.0, gravity])
            self._disturbance.expecting[:] = True
        if self._torque_observer is not None:
            self._torque_observer.expect(omega_body, rpm)
        return rpm
