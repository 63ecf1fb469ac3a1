"""What the policy sees: the paper's raw state, or the task relative to the target.

- ``paper``: the 12-dim state as is (the target is implicit, fixed at training time).
- ``relative``: position error p − p_T, roll, pitch, wrapped yaw error, velocities (12-dim):
  any target pose looks like the training target.
- ``heading``: ``relative`` with the position error and both velocities rotated into the
  drone's heading (yaw) frame and the yaw error as sin/cos (13-dim), so that the position loop
  learned at one heading holds at every other.

``clip_position`` saturates the length of the observed position error (direction kept), so
far starts look like the nearby ones the early stages trained on. ``position_scale``
multiplies the (clipped) error the network sees: an input scaling (1: metres, where the
spec's last centimetres are inputs of 0.01).

A policy that sees only the current state cannot remove a constant offset (a weaker motor,
a heavier battery, wind). Two options give it memory, kept by :class:`PolicyMemory` — the
same code in training and in the deployed controller, reset at every episode:

- ``integral_gain`` > 0 appends the integrated (clipped) position error and the integrated
  yaw error, I ← clip(I + e·dt, ±``integral_limit``) per axis (position in the world frame,
  observed in the heading frame for ``heading``), observed as gain · I: the policy's
  integral action, for thrust, weight and force offsets and for a yaw torque imbalance. With
  ``integral_zone`` it integrates only while the position error is below it (else holds), and
  a target that jumps farther than the zone in one step (the next waypoint) clears it: every
  training episode approached its target with a fresh integral, and one gathered for the
  last target would be held outside the new zone and keep the drone off it;
- ``action_history`` = k > 0 appends the last k actions, the newest first (zeros after a
  reset): with k = 1 the action of the step before, what a policy needs to act through motor
  lag and latency; more, what is still on its way through a lag of several control steps
  (slow motors, latency);
- ``rate_history`` = k > 0 appends the angular velocity observed at each of the last k steps,
  the newest first, as the state part showed it (zeros after a reset): with the actions beside
  it, how the drone answered its last commands, from which a policy can tell a drone whose
  commands arrive late or whose motors are slow from one that answers at once (what a
  controller told the latency and the motors does with that knowledge);
- ``disturbance_tau`` > 0 appends a disturbance observer's estimate: the measured acceleration
  (velocity change over the step) minus what the last action should have given on the model
  (its thrust along the body z axis, less gravity), low-passed with this time constant, in
  units of g (heading frame for ``heading``). Unlike the integral it shows a weaker motor set,
  a heavier drone or a steady force within a few τ, whatever the position error.

``attitude_filter_tau`` > 0 filters the measured roll, pitch and yaw before anything above
sees them (gain min(1, dt/τ) per step towards the measurement, started at the first
measurement after a reset): the attitude's noise, turned into thrust tilt by the policy, keeps
a drone jittering around its target. Alone it is a first-order low-pass, which trades the
noise for lag (docs/notes/robustness-2026-12-17.md: slow motors cannot afford it). With
``attitude_filter_rates`` the filter first turns its last estimate by the observed angular
velocity over the step (the trapezoid of the last and the current rates, converted to Euler
rates), then corrects it by the gain: a complementary filter, as an onboard estimator fuses
its gyro. The gyro carries the fast motion, so the estimate does not lag the attitude; only
the measurement's noise is averaged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from quadcurr.configtools import check, check_positive_or_null
from quadcurr.errors import ConfigError
from quadcurr.renamed import warn_renamed
from quadcurr.sim.base import EULER, OMEGA, POS, VEL
from quadcurr.sim.rotations import euler_rates, euler_to_matrix, wrap_angle, yaw_rotation
from quadcurr.task.actions import ActionSettings, actions_to_rpm
from quadcurr.task.observers import low_pass_gain

OBS_DIMS = {"paper": 12, "relative": 12, "heading": 13}


@dataclass(frozen=True)
class ObservationSettings:
    kind: Literal["paper", "relative", "heading"] = "paper"
    clip_position: float | None = None  # m; None: no saturation
    position_scale: float = 1.0  # observed error = scale · error (relative and heading kinds)
    integral_gain: float = 0.0  # 1/(m·s); 0: no integral in the observation
    integral_limit: float = 0.1  # m·s per axis (anti-windup)
    integral_zone: float | None = None  # m: integrate only this close to the target (None: always)
    action_history: int = 0  # how many of the last actions it observes, the newest first (0: none)
    rate_history: int = 0  # how many of the last observed angular velocities, the newest first (0: none)
    disturbance_tau: float | None = None  # s; None: no disturbance estimate in the observation
    attitude_filter_tau: float | None = None  # s; None: the attitude as measured
    attitude_filter_rates: bool = False  # the filter predicts with the observed angular velocity

    def __post_init__(self) -> None:
        check(self.position_scale > 0, "position_scale", f"must be positive, got {self.position_scale}")
        check(self.integral_gain >= 0, "integral_gain", f"must be non-negative, got {self.integral_gain}")
        check(self.integral_limit > 0, "integral_limit", f"must be positive, got {self.integral_limit}")
        check_positive_or_null(self.integral_zone, "integral_zone")
        check_positive_or_null(self.disturbance_tau, "disturbance_tau")
        check_positive_or_null(self.attitude_filter_tau, "attitude_filter_tau")
        check(
            not self.attitude_filter_rates or self.attitude_filter_tau is not None,
            "attitude_filter_rates",
            "predicts for the attitude filter: set attitude_filter_tau too",
        )
        check(self.action_history >= 0, "action_history", f"must be 0 or more, got {self.action_history}")
        check(self.rate_history >= 0, "rate_history", f"must be 0 or more, got {self.rate_history}")
        check(
            self.kind != "paper" or not self.has_memory,
            "kind",
            "the paper's raw state has no target to integrate or memory (or filter); use relative or heading",
        )
        check_positive_or_null(self.clip_position, "clip_position")

    @classmethod
    def upgrade_old_keys(cls, values: dict[str, Any], prefix: str) -> dict[str, Any]:
        """``previous_action: true`` with ``action_history: k`` (default 1) was k past actions,
        ``previous_action: false`` none: both are ``action_history`` alone now."""
        if "previous_action" not in values:
            return values
        observed = values.pop("previous_action")
        if observed is None:  # the key left in a config for the alias, unset
            return values
        if not isinstance(observed, bool):
            raise ConfigError(f"{prefix}.previous_action", f"expected true or false, got {observed!r}")
        warn_renamed(f"{prefix}.previous_action", f"{prefix}.action_history (0: none, 1: the last action, k: the last k)")
        history = values.get("action_history")
        if not observed and history not in (None, 0, 1):  # 1 was the default, unused without previous_action
            raise ConfigError(
                f"{prefix}.previous_action", f"false disagrees with action_history: {history}; give action_history alone"
            )
        values["action_history"] = (history or 1) if observed else 0
        return values

    @property
    def previous_action(self) -> bool:
        """Whether it observes past actions (the memory part's name in exports)."""
        return self.action_history > 0

    @property
    def blocks(self) -> tuple[tuple[str, int], ...]:
        """(name, width) of each part of the observation, in order: the state, then the memory."""
        parts = [(self.kind, OBS_DIMS[self.kind])]
        if self.integral_gain > 0:
            parts.append(("integral", 4))
        if self.previous_action:
            parts.append(("previous_action", 4 * self.action_history))
        if self.rate_history > 0:
            parts.append(("previous_rates", 3 * self.rate_history))
        if self.disturbance_tau is not None:
            parts.append(("disturbance", 3))
        return tuple(parts)

    @property
    def dim(self) -> int:
        return sum(width for _, width in self.blocks)

    @property
    def has_memory(self) -> bool:
        """Whether an observation depends on more than the current state and target."""
        return (
            self.integral_gain > 0
            or self.previous_action
            or self.rate_history > 0
            or self.disturbance_tau is not None
            or self.attitude_filter_tau is not None
        )


@dataclass(frozen=True)
class LiftModel:
    """The model's collective thrust acceleration for an action, what the disturbance
    observer compares the measured acceleration with."""

    gravity: float  # m/s²; at hover RPM the four motors carry exactly the weight
    hover_rpm: float
    max_rpm: float
    action: ActionSettings

    def acceleration(self, actions: np.ndarray) -> np.ndarray:
        """(N,) thrust / mass in m/s² for (N, 4) actions."""
        ratio = actions_to_rpm(actions, self.hover_rpm, self.max_rpm, self.action) / self.hover_rpm
        return self.gravity * np.mean(ratio**2, axis=1)


class PolicyMemory:
    """What a policy with memory carries from step to step, for N drones (see the module
    docstring): :meth:`observe` at every step, :meth:`record` the action taken."""

    def __init__(self, settings: ObservationSettings, n: int, dt: float, lift: LiftModel | None = None) -> None:
        if settings.disturbance_tau is not None and lift is None:
            raise ValueError("a disturbance observer needs the lift model")
        self.settings, self.dt, self.lift = settings, dt, lift
        self.integral = np.zeros((n, 4))  # x, y, z (world), yaw
        self.integrated_for = np.full((n, 3), np.nan)  # the target position of the last step; NaN: none since the reset
        # the last actions, the newest first; the last one kept even unobserved (the reward's action change)
        self.actions = np.zeros((n, 4 * max(1, settings.action_history)))
        self.rates = np.zeros((n, 3 * settings.rate_history))  # observed angular velocities, the newest first
        self.disturbance = np.zeros((n, 3))  # m/s², world frame
        self.previous_velocity = np.zeros((n, 3))
        self.expected_acceleration = np.full((n, 3), np.nan)  # NaN: no step taken since the reset
        self.body_z = np.zeros((n, 3))  # at the last observation, where the next action acts
        self.attitude = np.full((n, 3), np.nan)  # the filtered roll, pitch, yaw; NaN: none since the reset
        self.attitude_rates = np.zeros((n, 3))  # the angular velocity the filter saw last (world)

    def reset(self, indices: np.ndarray | slice = slice(None)) -> None:
        self.integral[indices] = 0.0
        self.integrated_for[indices] = np.nan
        self.actions[indices] = 0.0
        self.rates[indices] = 0.0
        self.disturbance[indices] = 0.0
        self.expected_acceleration[indices] = np.nan
        self.attitude[indices] = np.nan

    def observe(self, states: np.ndarray, targets: np.ndarray, indices: np.ndarray | slice = slice(None)) -> np.ndarray:
        """The observation of drones ``indices`` now, after integrating their current error."""
        s = self.settings
        if s.attitude_filter_tau is not None:
            states = self._filter_attitude(states, indices)
        obs = observe(states, targets, s)
        if not s.has_memory:
            return obs
        parts = [obs]
        if s.integral_gain > 0:
            yaw = states[:, EULER][:, 2]
            position_error = _clipped_error(states, targets, s)
            error = np.column_stack([position_error, wrap_angle(yaw - targets[:, 3])])
            if s.integral_zone is not None:  # far away the integral holds: no wind-up on the way in
                error *= np.linalg.norm(position_error, axis=1, keepdims=True) < s.integral_zone
                self._clear_on_a_new_target(targets[:, :3], indices)
            self.integral[indices] = np.clip(self.integral[indices] + error * self.dt, -s.integral_limit, s.integral_limit)
            integral = self.integral[indices].copy()
            if s.kind == "heading":
                integral[:, :3] = yaw_rotation(yaw, integral[:, :3])
            parts.append((s.integral_gain * integral).astype(np.float32))
        if s.previous_action:
            parts.append(self.actions[indices].astype(np.float32))
        if s.rate_history > 0:
            parts.append(self._shift_in_rates(obs[:, -3:], indices).astype(np.float32))
        if s.disturbance_tau is not None:
            parts.append(self._observe_disturbance(states, indices).astype(np.float32))
        return np.concatenate(parts, axis=1)

    @property
    def previous_action(self) -> np.ndarray:
        """(N, 4) the action each drone took at the step before (zeros after a reset)."""
        return self.actions[:, :4]

    def _shift_in_rates(self, observed: np.ndarray, indices: np.ndarray | slice) -> np.ndarray:
        """The rates drones ``indices`` observed at their last k steps; then this step's
        (``observed``, the state part's last three columns) becomes the newest."""
        before = self.rates[indices].copy()  # (a view for a slice)
        self.rates[indices] = np.concatenate([observed, before[:, :-3]], axis=1)
        return before

    def _filter_attitude(self, states: np.ndarray, indices: np.ndarray | slice) -> np.ndarray:
        """``states`` with the attitude of drones ``indices`` filtered (yaw across ±π)."""
        s = self.settings
        assert s.attitude_filter_tau is not None
        measured = states[:, EULER]
        predicted = self.attitude[indices]
        fresh = np.isnan(predicted[:, :1])
        if s.attitude_filter_rates:
            rates = states[:, OMEGA]
            before, now = euler_rates(predicted, self.attitude_rates[indices]), euler_rates(predicted, rates)
            predicted = predicted + 0.5 * (before + now) * self.dt
            self.attitude_rates[indices] = rates
        gain = low_pass_gain(self.dt, s.attitude_filter_tau)
        filtered = wrap_angle(np.where(fresh, measured, predicted + gain * wrap_angle(measured - predicted)))
        self.attitude[indices] = filtered
        states = states.copy()
        states[:, EULER] = filtered
        return states

    def _clear_on_a_new_target(self, target_position: np.ndarray, indices: np.ndarray | slice) -> None:
        """Clear the integral of drones whose target moved farther than the zone since the last
        step (never in training, where a target holds for its episode)."""
        jumped = np.linalg.norm(target_position - self.integrated_for[indices], axis=1) > self.settings.integral_zone
        integral = self.integral[indices]
        integral[jumped] = 0.0
        self.integral[indices] = integral
        self.integrated_for[indices] = target_position

    def _observe_disturbance(self, states: np.ndarray, indices: np.ndarray | slice) -> np.ndarray:
        """Update the estimate of drones ``indices`` with the step that led to ``states``."""
        assert self.lift is not None and self.settings.disturbance_tau is not None
        velocity = states[:, VEL]
        expected = self.expected_acceleration[indices]
        stepped = ~np.isnan(expected[:, 0])
        residual = (velocity - self.previous_velocity[indices]) / self.dt - np.where(stepped[:, None], expected, 0.0)
        gain = low_pass_gain(self.dt, self.settings.disturbance_tau)
        estimate = self.disturbance[indices]
        estimate = np.where(stepped[:, None], estimate + gain * (residual - estimate), estimate)
        self.disturbance[indices] = estimate
        self.previous_velocity[indices] = velocity
        self.body_z[indices] = euler_to_matrix(states[:, EULER])[:, :, 2]
        observed = estimate / self.lift.gravity
        return yaw_rotation(states[:, EULER][:, 2], observed) if self.settings.kind == "heading" else observed

    def record(self, actions: np.ndarray) -> None:
        """The actions (clipped to [−1, 1], as executed) all N drones just took; kept whether
        observed or not, since the reward's action change is measured from it."""
        self.actions[:, 4:] = self.actions[:, :-4]
        self.actions[:, :4] = np.clip(actions, -1.0, 1.0)
        if self.lift is not None and self.settings.disturbance_tau is not None:
            lift = self.lift.acceleration(actions)[:, None] * self.body_z
            self.expected_acceleration[:] = lift - np.array([0.0, 0.0, self.lift.gravity])


def at_rest_observation(
    settings: ObservationSettings, target: np.ndarray, dt: float, lift: LiftModel | None = None
) -> np.ndarray:
    """(d,) what a drone at rest at ``target`` (x, y, z, yaw), level, observes with its memory
    fresh: where a hover-pinned actor commands hover (``ppo.pin_hover``)."""
    x, y, z, yaw = (float(v) for v in target)
    state = np.array([[x, y, z, 0.0, 0.0, yaw, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    memory = PolicyMemory(settings, 1, dt, lift)
    return memory.observe(state, np.array([[x, y, z, yaw]]))[0].astype(np.float64)


def _clipped_error(states: np.ndarray, targets: np.ndarray, settings: ObservationSettings) -> np.ndarray:
    """p − p_T with its length saturated at ``clip_position`` (direction kept)."""
    error = states[:, POS] - targets[:, :3]
    if settings.clip_position is not None:
        length = np.linalg.norm(error, axis=1, keepdims=True)
        error = error * np.minimum(1.0, settings.clip_position / np.maximum(length, 1e-12))
    return error


def observe(states: np.ndarray, targets: np.ndarray, settings: ObservationSettings) -> np.ndarray:
    """(N, d) float32 observations of (N, 12) ``states`` for (N, 4) ``targets``: the state
    part, without the memory :class:`PolicyMemory` appends."""
    if settings.kind == "paper":
        return states.astype(np.float32)
    error = _clipped_error(states, targets, settings) * settings.position_scale
    yaw = states[:, EULER][:, 2]
    yaw_error = wrap_angle(yaw - targets[:, 3])
    roll_pitch = states[:, 3:5]
    if settings.kind == "relative":
        parts = [error, roll_pitch, yaw_error[:, None], states[:, VEL], states[:, OMEGA]]
    else:
        parts = [
            yaw_rotation(yaw, error),
            roll_pitch,
            np.sin(yaw_error)[:, None],
            np.cos(yaw_error)[:, None],
            yaw_rotation(yaw, states[:, VEL]),
            yaw_rotation(yaw, states[:, OMEGA]),
        ]
    return np.concatenate(parts, axis=1).astype(np.float32)
