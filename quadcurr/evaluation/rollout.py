"""Closed-loop flights of fixed duration: a controller drives a simulator, nothing ends early."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from quadcurr.controllers import Controller
from quadcurr.sim.base import Simulator


@dataclass
class Flights:
    t: np.ndarray  # (T,)
    states: np.ndarray  # (N, T, 12)
    rpms: np.ndarray  # (N, T, 4); the RPM applied from t[k] to t[k + 1], the last repeated
    targets: np.ndarray  # (N, T, 4): x, y, z, yaw (rad) in force at t[k]


def fly(
    sim: Simulator,
    controller: Controller,
    starts: np.ndarray,
    targets: np.ndarray,
    steps: int,
    kicks: Mapping[int, np.ndarray] | None = None,
) -> Flights:
    """Fly ``sim``'s N drones from (N, 12) ``starts`` for ``steps`` control steps.

    ``targets`` is (N, 4) for a fixed target or (N, steps + 1, 4) for one per step.
    ``kicks`` maps a step index to (N, 3) velocity changes applied before that step: an
    impulse J gives Δv = J / m.
    """
    n = len(starts)
    targets = np.asarray(targets, dtype=np.float64)
    if targets.ndim == 2:
        targets = np.broadcast_to(targets[:, None, :], (n, steps + 1, 4))
    states = np.empty((n, steps + 1, 12))
    rpms = np.empty((n, steps + 1, 4))
    sim.reset(np.asarray(starts, dtype=np.float64))
    controller.reset(n)
    states[:, 0] = sim.states()
    for k in range(steps):
        if kicks and k in kicks:
            sim.push(kicks[k])
            states[:, k] = sim.states()
        rpms[:, k] = controller(states[:, k], targets[:, k])
        sim.step(rpms[:, k])
        states[:, k + 1] = sim.states()
    rpms[:, -1] = rpms[:, -2] if steps else 0.0
    t = np.arange(steps + 1) * sim.settings.dt
    return Flights(t, states, rpms, np.array(targets))
