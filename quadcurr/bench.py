"""Throughput of both simulator backends (30 Hz env steps incl. reward and observation) and
of PPO training (env + learning) per preset against its ceiling (``training/ceiling.py``)."""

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
from quadcurr.training.ceiling import UpdateCeiling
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


class _RolloutTimer(BaseCallback):
    """When each rollout's collection (policy calls, simulator, buffer) started and ended; the
    rest of a ``learn`` is the update and its bookkeeping."""

    def __init__(self) -> None:
        super().__init__()
        self.started, self.collected = 0.0, 0.0

    def _on_rollout_start(self) -> None:
        self.started = time.perf_counter()

    def _on_rollout_end(self) -> None:
        self.collected = time.perf_counter()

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
) -> dict[str, float]:
    """The PPO loop on the vector env against its ceiling (``training/ceiling.py``), timed in
    turns: one rollout and update of the loop, then one plain-PyTorch update, ``rollouts``
    times, after an untimed first of each (torch warm-up, kernel compile). Alternating, both
    see the same load of a shared machine; the medians keep a burst of it from counting."""
    import torch

    torch.set_num_threads(ppo.torch_threads)
    env = QuadVecEnv(ppo.n_envs, vehicle, replace(sim, backend="vector"), task, domain, seed)
    model = new_ppo(env, ppo, seed)
    ceiling = UpdateCeiling(ppo, env.observation_space.shape[0], seed)
    model.learn(total_timesteps=ppo.rollout_size)
    timer = _RolloutTimer()
    loops, shares, updates = [], [], []
    for _ in range(rollouts):
        model.learn(total_timesteps=ppo.rollout_size, reset_num_timesteps=False, callback=timer)
        loop = time.perf_counter() - timer.started
        loops.append(loop)
        shares.append((timer.collected - timer.started) / loop)
        updates.append(ceiling.seconds())
    loop_rate = ppo.rollout_size / float(np.median(loops))
    ceiling_rate = ppo.rollout_size / float(np.median(updates))
    return {
        "samples_per_s": loop_rate,
        "update_ceiling_samples_per_s": ceiling_rate,  # the update alone, plain PyTorch, no simulator
        "fraction_of_ceiling": loop_rate / ceiling_rate,
        "collection_share": float(np.median(shares)),  # of the loop's time: rollouts (policy calls, simulator, buffer)
    }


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
