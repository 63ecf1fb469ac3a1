"""Throughput of both simulator backends (30 Hz env steps incl. reward and observation) and
of PPO training (env + learning) per preset; its ceiling is ``training/ceiling.py``."""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from quadcurr.envs.gym_env import QuadStabilizationEnv
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.sim import SimSettings
from quadcurr.task.domains import InitDomain
from quadcurr.task.settings import TaskSettings
from quadcurr.training.ppo import new_ppo
from quadcurr.training.settings import PPOSettings
from quadcurr.vehicle import Vehicle


def pybullet_rate(
    vehicle: Vehicle, sim: SimSettings, task: TaskSettings, domain: InitDomain, min_seconds: float, seed: int
) -> float:
    """Env steps/s of one PyBullet drone under random actions, resetting episodes as they end."""
    env = QuadStabilizationEnv(vehicle, replace(sim, backend="pybullet"), task, domain)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    actions = rng.uniform(-1, 1, (4096, 4)).astype(np.float32)
    steps, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < min_seconds or steps < 100:
        _, _, terminated, truncated, _ = env.step(actions[steps % len(actions)])
        if terminated or truncated:
            env.reset()
        steps += 1
    env.close()
    return steps / elapsed


def vector_rate(
    vehicle: Vehicle,
    sim: SimSettings,
    task: TaskSettings,
    domain: InitDomain,
    n_envs: int,
    min_seconds: float,
    seed: int,
) -> float:
    """Env steps/s (summed over drones) of the training ``VecEnv`` under random actions."""
    env = QuadVecEnv(n_envs, vehicle, replace(sim, backend="vector"), task, domain, seed)
    rng = np.random.default_rng(seed)
    env.reset()
    actions = rng.uniform(-1, 1, (16, n_envs, 4)).astype(np.float32)
    env.step(actions[0])  # compile / warm caches outside the timing
    calls, start = 0, time.perf_counter()
    while (elapsed := time.perf_counter() - start) < min_seconds or calls < 5:
        env.step(actions[calls % len(actions)])
        calls += 1
    return calls * n_envs / elapsed


class _CollectionTimer(BaseCallback):
    """Time SB3 spends collecting rollouts (policy calls, simulator, buffer); the rest of a
    ``learn`` is the update and its bookkeeping."""

    def __init__(self) -> None:
        super().__init__()
        self.seconds, self._started = 0.0, 0.0

    def _on_rollout_start(self) -> None:
        self._started = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.seconds += time.perf_counter() - self._started

    def _on_step(self) -> bool:
        return True


def ppo_rate(
    vehicle: Vehicle,
    sim: SimSettings,
    task: TaskSettings,
    domain: InitDomain,
    ppo: PPOSettings,
    rollouts: int,
    seed: int,
) -> tuple[float, float]:
    """Samples/s of PPO learning on the vector env, and the share of its time spent
    collecting rollouts: ``rollouts`` rollouts and updates, timed after a first untimed one
    (torch warm-up, kernel compile)."""
    import torch

    torch.set_num_threads(ppo.torch_threads)
    env = QuadVecEnv(ppo.n_envs, vehicle, replace(sim, backend="vector"), task, domain, seed)
    model = new_ppo(env, ppo, seed)
    model.learn(total_timesteps=ppo.rollout_size)
    timer = _CollectionTimer()
    start = time.perf_counter()
    model.learn(total_timesteps=rollouts * ppo.rollout_size, reset_num_timesteps=False, callback=timer)
    elapsed = time.perf_counter() - start
    return rollouts * ppo.rollout_size / elapsed, timer.seconds / elapsed


def machine() -> dict[str, str | int | None]:
    """What the numbers were measured on: they are ratios within one run, but the ratio of the
    loop to its ceiling depends on the CPU (e.g. how fast its tanh is vectorized)."""
    import platform

    import torch

    model = None
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.exists():
        model = next(
            (line.split(":", 1)[1].strip() for line in cpuinfo.read_text().splitlines() if line.startswith("model name")), None
        )
    return {
        "cpu": model or platform.processor() or None,
        "cores": os.cpu_count(),
        "torch": torch.__version__,
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
    }
