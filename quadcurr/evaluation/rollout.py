"""Closed-loop flights of fixed duration (episode ends are ignored: evaluation flies on)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from quadcurr.task.core import StabilizationTask

# observations (N, dim) -> actions (N, 4)
ActionFn = Callable[[np.ndarray], np.ndarray]


@dataclass
class Flights:
    t: np.ndarray  # (T,)
    states: np.ndarray  # (N, T, 12)
    rpms: np.ndarray  # (N, T, 4); the RPM applied from t[k] to t[k + 1], the last repeated
    targets: np.ndarray  # (N, 4)


def fly(task: StabilizationTask, act: ActionFn, starts: np.ndarray, seconds: float,
        targets: np.ndarray | None = None) -> Flights:  # fmt: skip
    """Fly ``task``'s drones from (N, 12) ``starts`` for ``seconds`` under ``act``."""
    steps = int(round(seconds / task.sim.settings.dt))
    obs = task.reset(states=starts, targets=targets)
    states = np.empty((task.n, steps + 1, 12))
    rpms = np.empty((task.n, steps + 1, 4))
    states[:, 0] = task.states
    for k in range(steps):
        result = task.step(act(obs))
        obs = result.obs
        rpms[:, k] = result.rpm
        states[:, k + 1] = result.states
    rpms[:, -1] = rpms[:, -2] if steps else 0.0
    t = np.arange(steps + 1) * task.sim.settings.dt
    return Flights(t, states, rpms, task.targets.copy())
