"""A reference controller that is told each drone's true dynamics: the frontier's yardstick.

It answers whether a spread of vehicles can be flown to the spec at a control rate at all, or
whether a controller is what falls short. Per drone it is given the true perturbation
(:meth:`ReferenceController.know`, called by the rollout before the flight) and builds:

- the exact equilibrium: per-motor RPMs whose thrusts carry the true weight against the true
  constant force with zero torque on the true (unequal) motors, and the tilt that force needs;
- a discrete-time model of one control period, linearized at that equilibrium the way the
  simulators step (per physics step: motors, then semi-implicit Euler), with the motors'
  first-order lag (the mean of the rising and falling time constants) and the latency as
  commands still in the line;
- an infinite-horizon LQR gain on that model, and an exact predictor of the hidden motor speeds
  and queued commands (the true asymmetric lag and latency, driven by its own commands).

The state it feeds back is expressed in the drone's own heading frame, so one gain serves every
heading; far from the target the position and yaw errors are saturated so the linear law
asks for no more tilt or turn than it can hold. Nothing about the drone is unknown to it, yet it
integrates the position and yaw errors near the target: observation noise through motors that
rise faster than they fall pushes the mean thrust off the equilibrium, a bias no model of the
mean removes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import solve_discrete_are

from quadcurr.configtools import check
from quadcurr.controllers.inputs import as_batch, batch_targets
from quadcurr.sim.base import SimSettings
from quadcurr.sim.perturbation import Perturbation
from quadcurr.sim.rotations import wrap_angle, yaw_rotation
from quadcurr.vehicle import Vehicle

BODY = 12  # position, attitude error, velocity, angular velocity
PHYSICAL = BODY + 4  # and the four motors' speeds


@dataclass(frozen=True)
class ReferenceWeights:
    """LQR weights, each the inverse square of the deviation that costs one unit, and the
    saturation of the errors fed back."""

    position_m: float = 0.1
    altitude_m: float = 0.1
    tilt_rad: float = 0.1
    yaw_rad: float = 0.05
    velocity_mps: float = 0.3
    rates_radps: float = 2.0
    motor_share: float = 0.5  # a motor's deviation from its equilibrium, as a share of hover RPM
    command_share: float = 0.1  # a command's deviation from the equilibrium, as a share of hover RPM
    position_clip_m: float = 0.4  # the position error fed back, per horizontal norm and in z
    yaw_clip_deg: float = 60.0
    integral_m_s: float = 0.2  # the integral of the position (m·s) and yaw (rad·s) errors
    integral_zone_m: float = 0.1  # it integrates only this close to the target: no wind-up on the way in
    # controller=lqr designs for the model with these (the reference is told each drone's): the
    # latency, and the motors' rising and falling time constants (None: the vehicle's)
    assumed_latency_s: float = 0.0
    assumed_motor_tau_up_s: float | None = None
    assumed_motor_tau_down_s: float | None = None

    def __post_init__(self) -> None:
        assumed = ("assumed_latency_s", "assumed_motor_tau_up_s", "assumed_motor_tau_down_s")
        for name, value in vars(self).items():
            if name not in assumed:
                check(value > 0, name, f"must be positive, got {value}")
            elif value is not None:
                check(value >= 0, name, f"must be non-negative, got {value}")


@dataclass(frozen=True)
class DroneModel:
    """One drone's equilibrium and its linear model of a control period."""

    rpm: np.ndarray  # (4,) equilibrium motor RPMs
    thrust_direction: np.ndarray  # (3,) world frame
    yaw_part: np.ndarray  # (4, 4) projects a command deviation onto what only turns the drone
    transition: np.ndarray  # (Z, Z) augmented state → next augmented state
    control: np.ndarray  # (Z, 4)
    queued: int  # past control commands the latency keeps in the line


def equilibrium(vehicle: Vehicle, truth: Perturbation, i: int) -> tuple[np.ndarray, np.ndarray]:
    """Drone ``i``'s hover: per-motor RPMs and the world thrust vector they give (N)."""
    mass = vehicle.mass * truth.mass_scale[i]
    needed = mass * vehicle.gravity * np.array([0.0, 0.0, 1.0]) - truth.external_force_N[i]
    scale = truth.thrust_scale[i]
    xy = vehicle.motor_xy
    gain = vehicle.torque_to_thrust * truth.torque_scale[i]
    # rows: thrust, roll, pitch, yaw torque per unit of each motor's curve thrust
    wrench = np.stack([scale, xy[:, 1] * scale, -xy[:, 0] * scale, vehicle.motor_spin * gain])
    curve_thrust = np.linalg.solve(wrench, np.array([np.linalg.norm(needed), 0.0, 0.0, 0.0]))
    return vehicle.thrust.rpm(curve_thrust), needed


def physics_step_model(
    vehicle: Vehicle, truth: Perturbation, i: int, rpm: np.ndarray, sim: SimSettings
) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of one physics step at hover for the 16-state [p, attitude, v, ω, motors],
    input the command the motors receive; the simulators' order: motors, then forces, then
    velocities, then positions and attitude from the new velocities."""
    dt = 1.0 / sim.physics_hz
    alpha_up, alpha_down = truth.subset(np.array([i])).motor_alphas(dt)
    alpha = 0.5 * (alpha_up[0] + alpha_down[0])
    mass = vehicle.mass * truth.mass_scale[i]
    inertia = np.asarray(vehicle.inertia) * truth.inertia_scale[i]
    slope = truth.thrust_scale[i] * vehicle.thrust.slope(rpm)  # N per RPM per motor
    curve_slope = vehicle.thrust.slope(rpm)
    xy = vehicle.motor_xy
    gain = vehicle.torque_to_thrust * truth.torque_scale[i]
    force_z = slope / mass
    torque = np.stack([xy[:, 1] * slope, -xy[:, 0] * slope, vehicle.motor_spin * gain * curve_slope]) / inertia[:, None]
    g = np.sum(truth.thrust_scale[i] * vehicle.thrust.thrust(rpm)) / mass  # thrust acceleration at hover
    keep = 1.0 - dt * sim.damping

    # motors first: w' = (1 − α) w + α c; everything after sees w'
    motor_a, motor_b = (1.0 - alpha) * np.eye(4), alpha * np.eye(4)
    a, b = np.zeros((PHYSICAL, PHYSICAL)), np.zeros((PHYSICAL, 4))
    a[12:, 12:], b[12:] = motor_a, motor_b
    # ω' = keep·ω + dt·J⁻¹τ(w')
    a[9:12, 9:12] = keep * np.eye(3)
    a[9:12, 12:] = dt * torque @ motor_a
    b[9:12] = dt * torque @ motor_b
    # v' = keep·v + dt·(g·(θ, −φ) horizontally from the attitude before the step, thrust in z)
    a[6:9, 6:9] = keep * np.eye(3)
    a[6, 4], a[7, 3] = dt * g, -dt * g
    a[8, 12:] = dt * force_z @ motor_a
    b[8] = dt * force_z @ motor_b
    # p' = p + dt·v', attitude' = attitude + dt·ω'
    a[0:3] += np.eye(3, PHYSICAL) + dt * a[6:9]
    b[0:3] = dt * b[6:9]
    a[3:6] += np.eye(3, PHYSICAL, 3) + dt * a[9:12]
    b[3:6] = dt * b[9:12]
    return a, b


def control_period_model(a: np.ndarray, b: np.ndarray, substeps: int, latency: int) -> tuple[np.ndarray, np.ndarray, int]:
    """One control period of ``substeps`` physics steps whose commands arrive ``latency``
    physics steps late: (F, G, m) for the augmented state [x, u_{k−1}, …, u_{k−m}]."""
    queued = -(-latency // substeps)  # ceil
    z = PHYSICAL + 4 * queued
    # x as a linear function of [z; u_k]
    x = np.zeros((PHYSICAL, z + 4))
    x[:, :PHYSICAL] = np.eye(PHYSICAL)
    for s in range(substeps):
        late = max(0, -(-(latency - s) // substeps))  # control periods this command is behind
        command = np.zeros((4, z + 4))
        if late == 0:
            command[:, z:] = np.eye(4)
        else:
            start = PHYSICAL + 4 * (late - 1)
            command[:, start : start + 4] = np.eye(4)
        x = a @ x + b @ command
    full = np.zeros((z, z + 4))
    full[:PHYSICAL] = x
    if queued:
        full[PHYSICAL : PHYSICAL + 4, z:] = np.eye(4)  # u_k becomes u_{k−1}
        for j in range(1, queued):
            full[PHYSICAL + 4 * j : PHYSICAL + 4 * j + 4, PHYSICAL + 4 * (j - 1) : PHYSICAL + 4 * j] = np.eye(4)
    return full[:, :z], full[:, z:], queued


class ReferenceController:
    """LQR per drone on its true model; see the module docstring. With ``told_truth`` off it
    is the same LQR on the vehicle's model alone (``controller=lqr``): a deployable model-based
    controller, what the truth is worth."""

    def __init__(self, vehicle: Vehicle, weights: ReferenceWeights, sim: SimSettings, told_truth: bool = True) -> None:
        self.vehicle, self.weights, self.sim, self.told_truth = vehicle, weights, sim, told_truth
        self.name = "reference" if told_truth else "lqr"
        self._truth: Perturbation | None = None
        self._gains: list[np.ndarray] = []
        self._models: list[DroneModel] = []

    def know(self, truth: Perturbation | None) -> None:
        """The drones' true dynamics for the next flight (None: the model itself); an LQR not
        told the truth keeps to the model."""
        self._truth = truth if self.told_truth else None

    def reset(self, n: int) -> None:
        truth = self._truth if self._truth is not None and len(self._truth) == n else self._assumed(n)
        self._active = truth
        self._models = [self._model(truth, i) for i in range(n)]
        self._gains = [self._gain(m) for m in self._models]
        hover = self.vehicle.hover_rpm  # what a simulator's motors and line hold at a reset
        self._motor = np.full((n, 4), hover)
        self._line = [np.full((m.queued, 4), hover) for m in self._models]  # newest first
        self._integral = np.zeros((n, 4))  # world x, y, z (m·s) and yaw (rad·s)
        self._alphas = truth.motor_alphas(1.0 / self.sim.physics_hz)

    def _assumed(self, n: int) -> Perturbation:
        """What a controller not told the truth designs for: the model, with its assumed latency
        and motors."""
        w, nominal = self.weights, Perturbation.nominal(n, self.vehicle)
        up = nominal.motor_tau_up_s if w.assumed_motor_tau_up_s is None else np.full(n, w.assumed_motor_tau_up_s)
        down = nominal.motor_tau_down_s if w.assumed_motor_tau_down_s is None else np.full(n, w.assumed_motor_tau_down_s)
        steps = np.full(n, round(w.assumed_latency_s * self.sim.physics_hz), np.int64)
        return replace(nominal, latency_steps=steps, motor_tau_up_s=up, motor_tau_down_s=down)

    def _model(self, truth: Perturbation, i: int) -> DroneModel:
        rpm, needed = equilibrium(self.vehicle, truth, i)
        a, b = physics_step_model(self.vehicle, truth, i, rpm, self.sim)
        f, g, queued = control_period_model(a, b, self.sim.substeps, int(truth.latency_steps[i]))
        direction = needed / np.linalg.norm(needed)
        # the wrench per RPM of each motor: thrust, then roll, pitch and yaw torque
        wrench = b[[8, 9, 10, 11]]
        yaw_only = np.linalg.solve(wrench, np.eye(4)[:, 3:]) @ wrench[3:]
        return DroneModel(rpm, direction, yaw_only, f, g, queued)

    def _gain(self, model: DroneModel) -> np.ndarray:
        w, hover = self.weights, self.vehicle.hover_rpm
        body = [w.position_m] * 2 + [w.altitude_m] + [w.tilt_rad] * 2 + [w.yaw_rad] + [w.velocity_mps] * 3 + [w.rates_radps] * 3
        scales = body + [w.motor_share * hover] * 4 + [w.command_share * hover] * (4 * model.queued)
        q = np.diag(1.0 / np.square(scales + [w.integral_m_s] * 4))
        r = np.eye(4) / (w.command_share * hover) ** 2
        # the integral of the position and yaw errors over each control period
        size = len(model.transition)
        f = np.zeros((size + 4, size + 4))
        f[:size, :size], f[size:, size:] = model.transition, np.eye(4)
        f[size:, [0, 1, 2, 5]] = self.sim.dt * np.eye(4)
        g = np.vstack([model.control, np.zeros((4, 4))])
        p = solve_discrete_are(f, g, q, r)
        return np.linalg.solve(r + g.T @ p @ g, g.T @ p @ f)

    def __call__(self, states: np.ndarray | Sequence[float], target: np.ndarray | Sequence[float]) -> np.ndarray:
        batch, single = as_batch(states, 12, "state")
        rpm = self.advise(batch, batch_targets(target, len(batch)))
        self.follow(rpm)
        return rpm[0] if single else rpm

    def advise(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """(N, 4) RPMs for (N, 12) ``states`` without sending them: :meth:`follow` must be told
        what the motors were sent instead (a teacher whose student flies)."""
        if len(self._models) != len(states):
            self.reset(len(states))
        return self._rpm(states, targets)

    def follow(self, command: np.ndarray) -> None:
        """The (N, 4) RPMs the motors were sent this control period: the predictor of the
        motor speeds and the latency line goes on from them."""
        self._predict(command)

    def _deviation(self, s: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """(N, 12) the state's deviation from each drone's equilibrium in the drone's own heading
        frame, where its roll and pitch act: the linear model holds at any heading."""
        w = self.weights
        heading = s[:, 5]
        error = yaw_rotation(heading, s[:, 0:3] - targets[:, :3])
        horizontal = np.linalg.norm(error[:, :2], axis=1, keepdims=True)
        error[:, :2] *= np.minimum(1.0, w.position_clip_m / np.maximum(horizontal, 1e-12))
        error[:, 2] = np.clip(error[:, 2], -w.position_clip_m, w.position_clip_m)
        direction = yaw_rotation(heading, np.stack([m.thrust_direction for m in self._models]))
        # R(φ, θ, 0)·ẑ = (cos φ sin θ, −sin φ, cos φ cos θ)
        tilt = np.stack([np.arcsin(-direction[:, 1]), np.arctan2(direction[:, 0], direction[:, 2])], axis=1)
        yaw_limit = np.radians(w.yaw_clip_deg)
        yaw_error = np.clip(wrap_angle(heading - targets[:, 3]), -yaw_limit, yaw_limit)
        attitude = np.concatenate([s[:, 3:5] - tilt, yaw_error[:, None]], axis=1)
        return np.concatenate([error, attitude, yaw_rotation(heading, s[:, 6:9]), yaw_rotation(heading, s[:, 9:12])], axis=1)

    def _rpm(self, s: np.ndarray, targets: np.ndarray) -> np.ndarray:
        body = self._deviation(s, targets)
        integral = np.concatenate([yaw_rotation(s[:, 5], self._integral[:, :3]), self._integral[:, 3:]], axis=1)
        out = np.empty((len(s), 4))
        for i, (model, gain) in enumerate(zip(self._models, self._gains)):
            z = np.concatenate([body[i], self._motor[i] - model.rpm, (self._line[i] - model.rpm).ravel(), integral[i]])
            out[i] = self._allocate(model, -gain @ z)
        self._integrate(s, targets)
        return out

    def _integrate(self, s: np.ndarray, targets: np.ndarray) -> None:
        error = np.concatenate([s[:, :3] - targets[:, :3], wrap_angle(s[:, 5:6] - targets[:, 3:4])], axis=1)
        near = np.linalg.norm(error[:, :3], axis=1) < self.weights.integral_zone_m
        self._integral[near] += self.sim.dt * error[near]

    def _allocate(self, model: DroneModel, deviation: np.ndarray) -> np.ndarray:
        """The commanded RPMs, yaw given up first where the motors cannot give everything:
        thrust and tilt keep a drone in the air, the heading can wait (weak yaw authority
        would otherwise saturate the motors and flip it)."""
        turn = model.yaw_part @ deviation
        rest = model.rpm + deviation - turn
        room = np.where(turn > 0, self.vehicle.max_rpm - rest, rest) / np.maximum(np.abs(turn), 1e-9)
        share = float(np.clip(np.min(room), 0.0, 1.0))
        return np.clip(rest + share * turn, 0.0, self.vehicle.max_rpm)

    def _predict(self, command: np.ndarray) -> None:
        """Advance the motor speeds and the latency line by one control period of ``command``."""
        up, down = self._alphas
        substeps = self.sim.substeps
        for i, model in enumerate(self._models):
            latency = int(self._active.latency_steps[i])
            for s in range(substeps):
                late = max(0, -(-(latency - s) // substeps))
                received = command[i] if late == 0 else self._line[i][late - 1]
                alpha = np.where(received > self._motor[i], up[i], down[i])
                self._motor[i] += alpha * (received - self._motor[i])
            if model.queued:
                self._line[i] = np.concatenate([command[i][None], self._line[i][:-1]])
