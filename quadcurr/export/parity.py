"""Is the export the same controller? Random flights of states and targets through both.

The inputs cover what a flight can show a controller and its edges: position errors from
millimetres (inside the integral zone) to metres (saturated), yaws beyond ±π and targets
across the ±π seam (wrap-around), attitudes and rates up to what a tumbling drone has, and
actions driven into their limits. Memory is exercised by flying every drone several steps,
most of them towards the target of the step before (the integral gathers), some to a new one
(a waypoint: it clears).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from quadcurr.controllers.learned import LearnedPolicy

KEEP_TARGET = 0.75  # the chance a drone flies on to the target of its last step
RPM_FLOOR = 0.1  # of hover RPM: the smallest command whose error is taken relative to itself
Step = Callable[[np.ndarray, np.ndarray], np.ndarray]  # (N, 12) states, (N, 4) targets → (N, 4) RPMs


def random_inputs(rng: np.random.Generator, n: int, last_targets: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(n, 12) states and (n, 4) targets; a third each near, mid-range and far from the target.
    With ``last_targets`` (the step before's) each drone keeps its own with ``KEEP_TARGET``."""
    targets = np.column_stack([rng.uniform(-2, 2, (n, 3)), rng.uniform(-np.pi, np.pi, n)])
    if last_targets is not None:
        kept = rng.random(n) < KEEP_TARGET
        targets[kept] = last_targets[kept]
    distance = rng.choice([0.005, 0.1, 3.0], size=(n, 1))
    states = np.column_stack(
        [
            targets[:, :3] + distance * rng.uniform(-1, 1, (n, 3)),
            rng.uniform(-1.2, 1.2, (n, 2)),
            targets[:, 3] + rng.uniform(-2 * np.pi, 2 * np.pi, n),  # yaw errors past ±π
            rng.uniform(-3, 3, (n, 3)),
            rng.uniform(-10, 10, (n, 3)),
        ]
    )
    return states, targets


def random_flight(rng: np.random.Generator, steps: int) -> tuple[np.ndarray, np.ndarray]:
    """(steps, 12) states and (steps, 4) targets of one drone's random flight."""
    states, targets = random_inputs(rng, 1)
    flight = [(states, targets)]
    for _ in range(steps - 1):
        flight.append(random_inputs(rng, 1, flight[-1][1]))
    return np.concatenate([s for s, _ in flight]), np.concatenate([t for _, t in flight])


def relative_rpm_error(got: np.ndarray, expected: np.ndarray, hover_rpm: float) -> float:
    """The largest |got − expected| / expected over RPMs; commands below a tenth of hover (only a
    motor correction gives them) are measured against a tenth of hover: there float32's square
    root of a near-zero thrust is ill-conditioned, and the thrust is under 1 % of hover's."""
    return float(np.max(np.abs(got - expected) / np.maximum(np.abs(expected), RPM_FLOOR * hover_rpm)))


def max_relative_error(
    policy: LearnedPolicy, exported: Step, reset: Callable[[int], None], n: int, steps: int, seed: int
) -> float:
    """:func:`relative_rpm_error` of the export against the policy over ``n`` drones flown
    ``steps`` random steps each, both reset first (float64 NumPy policy as the reference)."""
    rng = np.random.default_rng(seed)
    policy.reset(n)
    reset(n)
    worst, targets = 0.0, None
    for _ in range(steps):
        states, targets = random_inputs(rng, n, targets)
        expected = policy(states, targets)
        got = exported(states, targets)
        worst = max(worst, relative_rpm_error(got, expected, policy.header.hover_rpm))
    return worst
