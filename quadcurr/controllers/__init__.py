"""Controllers that fly the Crazyflie from raw states: a learned policy and a PID baseline.

Both map (N, 12) SI states and (N, 4) targets (x, y, z, yaw in rad) to (N, 4) motor RPMs,
so the evaluator, a user's own simulator or a real vehicle drive them the same way.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from quadcurr.sim.perturbation import Perturbation


class Controller(Protocol):
    name: str

    def reset(self, n: int) -> None:
        """Forget any internal state (integrators) and prepare for ``n`` drones."""

    def __call__(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """(N, 4) RPMs for (N, 12) ``states`` and (N, 4) ``targets``."""


@runtime_checkable
class KnowsDynamics(Protocol):
    """A controller told each drone's true dynamics before a flight (the reference controller)."""

    def know(self, truth: Perturbation | None) -> None:
        """``truth``: how each drone differs from the model; None: not at all."""
