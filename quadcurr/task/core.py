"""N episodes of the stabilization task over one simulator, stepped together.

This is the one place that turns a simulator into the paper's MDP (actions → RPMs, reward,
truncation, observation); the gymnasium ``Env`` and the SB3 ``VecEnv`` are thin wrappers.
It never resets by itself: the wrappers decide when (``VecEnv`` auto-resets).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

import numpy as np

from quadcurr.sim.base import OMEGA, POS, Simulator
from quadcurr.task.actions import actions_to_rpm
from quadcurr.task.domains import DomainMixture, InitDomain
from quadcurr.task.dynamics import DynamicsRanges
from quadcurr.task.observation import LiftModel, PolicyMemory, at_rest_observation
from quadcurr.task.observers import MotorCorrection
from quadcurr.task.reward import RewardTerms, compute_reward, exploration_height
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle


@dataclass
class StepResult:
    """What one step returns for all N drones (before any auto-reset)."""

    obs: np.ndarray
    reward: np.ndarray  # unscaled R
    terminated: np.ndarray
    truncated: np.ndarray
    terms: RewardTerms
    states: np.ndarray
    rpm: np.ndarray

    @property
    def done(self) -> np.ndarray:
        return self.terminated | self.truncated


class StabilizationTask:
    def __init__(
        self,
        sim: Simulator,
        vehicle: Vehicle,
        settings: TaskSettings,
        domain: InitDomain | DomainMixture,
        seed: int | None = None,
        dynamics: DynamicsRanges | None = None,
    ) -> None:
        """``dynamics``: the model mismatch each episode draws (and the observation noise);
        None or nominal draws nothing, so the task runs exactly as without it."""
        self.sim = sim
        self.set_start_distribution(domain, dynamics)
        self.n = sim.n
        self.vehicle = vehicle
        self.settings = settings
        self.rng = np.random.default_rng(seed)
        self.max_steps = int(round(settings.episode_s / sim.settings.dt))
        self.max_tilt = np.radians(settings.max_tilt_deg)
        self.targets = np.tile(np.asarray(settings.target.as_array()), (self.n, 1))
        self.steps = np.zeros(self.n, dtype=np.int64)
        self.start_distance = np.zeros(self.n)
        self.height_bound = np.zeros(self.n)
        self.prev_omega = np.zeros((self.n, 3))
        self.states = np.zeros((self.n, 12))
        self.lift = LiftModel(vehicle.gravity, vehicle.hover_rpm, vehicle.max_rpm, settings.action)
        self.memory = PolicyMemory(settings.observation, self.n, sim.settings.dt, self.lift)
        observers = settings.action.observers
        self.correction = None if observers is None else MotorCorrection(vehicle, observers, sim.settings.dt)
        if self.correction is not None:
            self.correction.reset(self.n)
        self.seen = np.zeros((self.n, 12))  # the states as the policy last saw them (for the correction)

    def set_start_distribution(self, domain: InitDomain | DomainMixture, dynamics: DynamicsRanges | None) -> None:
        """Where the next episodes start and which mismatch they draw (an automatic
        curriculum changes them during training); episodes under way go on as they are."""
        self.domain = domain
        self.dynamics = None if dynamics is None or dynamics.is_nominal else dynamics

    def set_out_of_bounds(self, mode: Literal["truncate", "terminate"]) -> None:
        """How leaving the exploration region ends the next steps' episodes (an automatic
        curriculum's growing phase may end them otherwise than its target task)."""
        self.settings = dataclasses.replace(self.settings, out_of_bounds=mode)

    @property
    def obs_dim(self) -> int:
        return self.settings.observation.dim

    def at_rest_observation(self) -> np.ndarray:
        """What a drone at rest at this task's target observes (where a pinned actor hovers)."""
        return at_rest_observation(self.settings.observation, self.settings.target.as_array(), self.sim.settings.dt, self.lift)

    def reset(
        self,
        indices: np.ndarray | None = None,
        states: np.ndarray | None = None,
        targets: np.ndarray | None = None,
    ) -> np.ndarray:
        """Start new episodes for drones ``indices`` (all when None); return their observations.

        ``states`` (k, 12) default to samples from the domain; ``targets`` (k, 4) to the
        configured target.
        """
        idx = np.arange(self.n) if indices is None else np.asarray(indices, dtype=np.int64)
        if states is None:
            states = self.domain.sample(self.rng, len(idx))
        if targets is not None:
            self.targets[idx] = targets
        else:
            self.targets[idx] = self.settings.target.as_array()
        if self.dynamics is not None and self.dynamics.perturbs_dynamics:
            self.sim.set_perturbation(self.dynamics.sample(self.rng, len(idx), self.sim.settings.physics_hz, self.vehicle), idx)
        self.sim.reset(states, idx)
        current = self.sim.states()[idx]
        self.states[idx] = current
        self.steps[idx] = 0
        tgt = self.targets[idx]
        self.start_distance[idx] = np.linalg.norm(current[:, POS] - tgt[:, :3], axis=1)
        self.height_bound[idx] = exploration_height(current[:, 2], tgt[:, 2], self.settings.reward)
        self.prev_omega[idx] = current[:, OMEGA]
        self.memory.reset(idx)
        seen = self._observed(current)
        if self.correction is not None:
            self.seen[idx] = seen
            self.correction.clear(idx)
        return self.memory.observe(seen, tgt, idx)

    def step(self, actions: np.ndarray) -> StepResult:
        rpm = actions_to_rpm(actions, self.vehicle.hover_rpm, self.vehicle.max_rpm, self.settings.action)
        if self.correction is not None:
            rpm = self.correction(self.seen, rpm)
        self.sim.step(rpm)
        states = self.sim.states()
        executed = np.clip(actions, -1.0, 1.0)
        terms = compute_reward(
            states,
            self.prev_omega,
            executed - self.memory.previous_action,
            self.targets,
            self.start_distance,
            self.height_bound,
            self.settings.reward,
        )
        self.steps += 1
        self.prev_omega = states[:, OMEGA].copy()
        self.states = states
        tilted = (np.abs(states[:, 3]) > self.max_tilt) | (np.abs(states[:, 4]) > self.max_tilt)
        ends = {"truncate": np.zeros(self.n, bool), "terminate": np.zeros(self.n, bool)}
        ends[self.settings.out_of_bounds] |= terms.away
        ends[self.settings.tilt_limit] |= tilted
        terminated = ends["terminate"]
        truncated = (ends["truncate"] | (self.steps >= self.max_steps)) & ~terminated
        self.memory.record(actions)
        seen = self._observed(states)
        targets = self.targets
        if self.correction is not None:
            self.seen = seen.copy()  # a copy: resets write into it
            self.correction.observe(seen)
            targets = self.correction.shift(targets)
        obs = self.memory.observe(seen, targets)
        return StepResult(obs, terms.total, terminated, truncated, terms, states, rpm)

    def _observed(self, states: np.ndarray) -> np.ndarray:
        """The states as the policy sees them (with the dynamics' observation noise); the
        reward and the episode's end always use the true ones."""
        if self.dynamics is None:
            return states
        return self.dynamics.noise.apply(states, self.rng)
