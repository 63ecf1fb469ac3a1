"""Closed-loop flights of fixed duration: a controller drives a simulator, nothing ends early."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from quadcurr.controllers import Controller, KnowsDynamics
from quadcurr.sim.base import Simulator
from quadcurr.sim.perturbation import Perturbation
from quadcurr.task.dynamics import DynamicsRanges, ObservationNoise
from quadcurr.vehicle import Vehicle


@dataclass(frozen=True)
class Mismatch:
    """Per flight: its perturbation, and the noise on what its controller observes, drawn
    from each flight's own seed (so a flight's noise does not depend on how flights are
    batched)."""

    perturbation: Perturbation
    noise: ObservationNoise
    noise_seeds: np.ndarray  # (N,) one per flight

    def subset(self, flights: np.ndarray) -> Mismatch:
        return Mismatch(self.perturbation.subset(flights), self.noise, self.noise_seeds[flights])

    def observation_noise(self, samples: int) -> np.ndarray | None:
        """(N, samples, 12) noise to add to the states, or None without noise."""
        if self.noise.is_zero:
            return None
        return np.stack([self.noise.draw(np.random.default_rng(int(s)), (samples, 12)) for s in self.noise_seeds])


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
    mismatch: Mismatch | None = None,
) -> Flights:
    """Fly ``sim``'s N drones from (N, 12) ``starts`` for ``steps`` control steps.

    ``targets`` is (N, 4) for a fixed target or (N, steps + 1, 4) for one per step.
    ``kicks`` maps a step index to (N, 3) velocity changes applied before that step: an
    impulse J gives Δv = J / m. ``mismatch``: how each drone differs from the model and the
    noise on what the controller sees (the recorded states are the true ones); a controller that
    :class:`KnowsDynamics` is told the perturbation, the noise it must still live with.
    """
    n = len(starts)
    targets = np.asarray(targets, dtype=np.float64)
    if targets.ndim == 2:
        targets = np.broadcast_to(targets[:, None, :], (n, steps + 1, 4))
    states = np.empty((n, steps + 1, 12))
    rpms = np.empty((n, steps + 1, 4))
    if mismatch is not None:
        sim.set_perturbation(mismatch.perturbation)
    sim.reset(np.asarray(starts, dtype=np.float64))
    if isinstance(controller, KnowsDynamics):
        controller.know(None if mismatch is None else mismatch.perturbation)
    controller.reset(n)
    noise = None if mismatch is None else mismatch.observation_noise(steps + 1)
    states[:, 0] = sim.states()
    for k in range(steps):
        if kicks and k in kicks:
            sim.push(kicks[k])
            states[:, k] = sim.states()
        seen = states[:, k] if noise is None else states[:, k] + noise[:, k]
        rpms[:, k] = controller(seen, targets[:, k])
        sim.step(rpms[:, k])
        states[:, k + 1] = sim.states()
    rpms[:, -1] = rpms[:, -2] if steps else 0.0
    t = np.arange(steps + 1) * sim.settings.dt
    return Flights(t, states, rpms, np.array(targets))


def draw_mismatch(dynamics: DynamicsRanges, flights: int, seed: int, physics_hz: int, vehicle: Vehicle) -> Mismatch | None:
    """``flights`` draws from ``dynamics`` around ``vehicle``, reproducible from ``seed`` (and independent of
    the start states drawn from it); None when nothing is perturbed."""
    if dynamics.is_nominal:
        return None
    rng = np.random.default_rng([seed, 1])
    return Mismatch(dynamics.sample(rng, flights, physics_hz, vehicle), dynamics.noise, rng.integers(0, 2**63, flights))
