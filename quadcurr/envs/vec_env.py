"""The task for N drones on the vectorized simulator, as an SB3 ``VecEnv`` with auto-reset.

Episode statistics are kept here (not by ``VecMonitor``) because the learner's reward may be
scaled while the ECR the paper reports is the unscaled return; ``info["episode"]["r"]`` is
unscaled, so SB3's ``ep_rew_mean`` is the paper's ECR.

Truncated episodes are bootstrapped (reward += γ·V(terminal observation)). SB3 does that one
episode at a time, a value-network call each, which made it the cost of a whole PPO rollout
here (thousands of early truncations per rollout); with :meth:`QuadVecEnv.set_bootstrap`
this env does it for all of them in one call and hides the truncation flag from SB3.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from quadcurr.sim import SimSettings, make_simulator
from quadcurr.task.core import StabilizationTask
from quadcurr.task.domains import DomainMixture, InitDomain
from quadcurr.task.dynamics import DynamicsRanges
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle


class QuadVecEnv(VecEnv):
    render_mode = None

    def __init__(
        self,
        n_envs: int,
        vehicle: Vehicle,
        sim: SimSettings,
        task: TaskSettings,
        domain: InitDomain | DomainMixture,
        seed: int | None = None,
        dynamics: DynamicsRanges | None = None,
    ) -> None:
        self.task = StabilizationTask(make_simulator(vehicle, sim, n_envs), vehicle, task, domain, seed, dynamics)
        dim = self.task.obs_dim
        super().__init__(
            n_envs,
            gym.spaces.Box(-np.inf, np.inf, (dim,), np.float32),
            gym.spaces.Box(-1.0, 1.0, (4,), np.float32),
        )
        self._actions = np.zeros((n_envs, 4))
        self._returns = np.zeros(n_envs)
        self._lengths = np.zeros(n_envs, dtype=np.int64)
        self._start_time = time.time()
        self._value_fn: Callable[[np.ndarray], np.ndarray] | None = None
        self._gamma = 1.0

    def set_bootstrap(self, value_fn: Callable[[np.ndarray], np.ndarray], gamma: float) -> None:
        """Bootstrap truncated episodes here, batched: ``value_fn`` maps (k, dim) observations
        to (k,) values in the learner's (scaled) reward units."""
        self._value_fn, self._gamma = value_fn, gamma

    def reset(self) -> np.ndarray:
        if self._seeds[0] is not None:
            self.task.rng = np.random.default_rng(self._seeds[0])
        self._reset_seeds()
        self._reset_options()
        self._returns[:] = 0.0
        self._lengths[:] = 0
        return self.task.reset()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        result = self.task.step(self._actions)
        self._returns += result.reward
        self._lengths += 1
        done = result.done
        obs = result.obs
        infos: list[dict[str, Any]] = [{} for _ in range(self.num_envs)]
        ended = np.flatnonzero(done)
        reward = (result.reward * self.task.settings.reward_scale).astype(np.float32)
        bootstrap_here = self._value_fn is not None
        if bootstrap_here and result.truncated.any():
            cut = np.flatnonzero(result.truncated)
            reward[cut] += self._gamma * np.asarray(self._value_fn(obs[cut]), dtype=np.float32).reshape(-1)
        if ended.size:
            elapsed = round(time.time() - self._start_time, 6)
            fresh = self.task.reset(ended)
            # Per-episode values as Python scalars in one conversion each: early in training
            # thousands of episodes end per rollout, and this loop is part of every step.
            terminal = obs[ended]  # one copy of the ended rows; each info holds a view of its row
            truncated = result.truncated[ended].tolist()
            away = result.terms.away[ended].tolist()
            returns, lengths = self._returns[ended].tolist(), self._lengths[ended].tolist()
            for j, i in enumerate(ended.tolist()):
                infos[i] = {
                    "terminal_observation": terminal[j],
                    "TimeLimit.truncated": truncated[j] and not bootstrap_here,
                    "truncated": truncated[j],
                    "out_of_bounds": away[j],
                    "episode": {"r": returns[j], "l": lengths[j], "t": elapsed},
                }
            obs = obs.copy()
            obs[ended] = fresh
            self._returns[ended] = 0.0
            self._lengths[ended] = 0
        return obs, reward, done, infos

    def close(self) -> None:
        self.task.sim.close()

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: VecEnvIndices = None, **kwargs: Any) -> list[Any]:
        return [getattr(self, method_name)(*args, **kwargs)]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices: VecEnvIndices) -> Sequence[int]:
        if indices is None:
            return range(self.num_envs)
        if isinstance(indices, int):
            return [indices]
        return list(indices)
