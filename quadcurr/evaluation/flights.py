"""Flying a plan on a backend, in parallel worker processes where that pays (PyBullet)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from quadcurr.controllers import Controller
from quadcurr.evaluation.rollout import Flights, fly
from quadcurr.evaluation.scenarios import FlightPlan
from quadcurr.sim import SimSettings, make_simulator
from quadcurr.vehicle import Vehicle

TRIALS_PER_CHUNK = 5  # PyBullet flights per worker task: small enough for a live progress bar


def _fly_chunk(plan: FlightPlan, controller: Controller, vehicle: Vehicle, settings: SimSettings) -> Flights:
    sim = make_simulator(vehicle, settings, len(plan.starts))
    try:
        return fly(sim, controller, plan.starts, plan.targets, plan.steps, plan.kicks, plan.mismatch)
    finally:
        sim.close()


def fly_plan(
    plan: FlightPlan,
    controller: Controller,
    vehicle: Vehicle,
    settings: SimSettings,
    workers: int = 1,
    on_done: Callable[[int], None] | None = None,
) -> Flights:
    """All of ``plan``'s flights. The vector backend flies them as one batch; PyBullet in
    chunks spread over ``workers`` processes. ``on_done(k)`` reports k more finished flights."""
    n = len(plan.starts)
    if settings.backend == "vector" or n <= TRIALS_PER_CHUNK:
        chunks = [np.arange(n)]
    else:
        chunks = np.array_split(np.arange(n), int(np.ceil(n / TRIALS_PER_CHUNK)))
    if workers > 1 and len(chunks) > 1:
        from joblib import Parallel, delayed

        jobs = (delayed(_fly_chunk)(plan.subset(c), controller, vehicle, settings) for c in chunks)
        results = Parallel(n_jobs=workers, return_as="generator")(jobs)
    else:
        results = (_fly_chunk(plan.subset(c), controller, vehicle, settings) for c in chunks)
    parts = []
    for chunk, flights in zip(chunks, results):
        parts.append(flights)
        if on_done is not None:
            on_done(len(chunk))
    return Flights(
        parts[0].t,
        np.concatenate([f.states for f in parts]),
        np.concatenate([f.rpms for f in parts]),
        np.concatenate([f.targets for f in parts]),
    )
