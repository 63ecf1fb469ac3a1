"""The task for one drone as a gymnasium environment, on either backend."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from quadcurr.sim import SimSettings, make_simulator
from quadcurr.task.core import StabilizationTask, StepResult
from quadcurr.task.domains import InitDomain
from quadcurr.task.dynamics import DynamicsRanges
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle, load_vehicle


def step_info(result: StepResult, i: int) -> dict[str, Any]:
    """Per-drone diagnostics of one step: the reward terms and why an episode ended."""
    terms = result.terms
    return {
        "state": result.states[i].copy(),
        "rpm": result.rpm[i].copy(),
        "target_error": float(terms.target_error[i]),
        "exploration": float(terms.exploration[i]),
        "stability": float(terms.stability[i]),
        "angular_rate": float(terms.angular_rate[i]),
        "action_rate": float(terms.action_rate[i]),
        "out_of_bounds": bool(terms.away[i]),
    }


class QuadStabilizationEnv(gym.Env):
    """One Crazyflie, the paper's reward (unscaled), 5 s episodes.

    ``reset(options={"state": s12, "target": (x, y, z, yaw)})`` starts from a given state
    and/or target; otherwise the state is drawn from the initialization domain.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        vehicle: Vehicle | None = None,
        sim: SimSettings | None = None,
        task: TaskSettings | None = None,
        domain: InitDomain | None = None,
        dynamics: DynamicsRanges | None = None,
    ) -> None:
        self.vehicle = vehicle or load_vehicle()
        self.task = StabilizationTask(
            make_simulator(self.vehicle, sim or SimSettings(), 1),
            self.vehicle,
            task or TaskSettings(),
            domain or InitDomain(),
            dynamics=dynamics,
        )
        dim = self.task.obs_dim
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self.task.rng = np.random.default_rng(seed)
        options = options or {}
        state = options.get("state")
        target = options.get("target")
        obs = self.task.reset(
            states=None if state is None else np.asarray(state, dtype=np.float64).reshape(1, 12),
            targets=None if target is None else np.asarray(target, dtype=np.float64).reshape(1, 4),
        )
        return obs[0], {"state": self.task.states[0].copy()}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        result = self.task.step(np.asarray(action).reshape(1, 4))
        return (
            result.obs[0],
            float(result.reward[0]),
            bool(result.terminated[0]),
            bool(result.truncated[0]),
            step_info(result, 0),
        )

    def close(self) -> None:
        self.task.sim.close()
