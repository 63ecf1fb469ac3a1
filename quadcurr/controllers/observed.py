"""Any controller with disturbance observers around it (:class:`MotorCorrection`): the nominal
policy, trained without them, then holds thrust, weight and unequal-motor offsets it never
saw; with ``horizontal_stiffness`` it is also given a target shifted against a constant
horizontal force. Motor lag and latency it does not address: a policy must be trained on them."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from quadcurr.controllers import Controller
from quadcurr.controllers.inputs import as_batch, batch_targets
from quadcurr.task.observers import MotorCorrection, ObserverSettings
from quadcurr.vehicle import Vehicle


class ObservedController:
    """``inner``'s RPMs, corrected by the observers' estimates."""

    def __init__(self, inner: Controller, vehicle: Vehicle, settings: ObserverSettings, dt: float) -> None:
        self.inner = inner
        self.name = f"{inner.name}_observed"
        self._correction = MotorCorrection(vehicle, settings, dt)

    def reset(self, n: int) -> None:
        self.inner.reset(n)
        self._correction.reset(n)

    def __call__(self, states: np.ndarray | Sequence[float], target: np.ndarray | Sequence[float]) -> np.ndarray:
        batch, single = as_batch(states, 12, "state")
        targets = batch_targets(target, len(batch))
        if self._correction.n != len(batch):
            self.reset(len(batch))
        self._correction.observe(batch)
        rpm = np.asarray(self.inner(batch, self._correction.shift(targets)), dtype=np.float64).reshape(-1, 4)
        rpm = self._correction(batch, rpm)
        return rpm[0] if single else rpm
