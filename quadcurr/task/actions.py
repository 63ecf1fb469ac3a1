"""From policy actions in [−1, 1]⁴ to motor RPMs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadcurr.configtools import check
from quadcurr.task.observers import ObserverSettings


@dataclass(frozen=True)
class ActionSettings:
    """``rpm = hover_rpm · (1 + scale · a)``; gym-pybullet-drones' RL map has scale 0.05 (±5 %)."""

    scale: float = 0.05
    # disturbance observers correcting the RPMs after this map (quadcurr/task/observers.py),
    # in training and in the deployed policy alike; None: off
    observers: ObserverSettings | None = None

    def __post_init__(self) -> None:
        check(0 < self.scale <= 1, "scale", f"must lie in (0, 1], got {self.scale}")


def actions_to_rpm(actions: np.ndarray, hover_rpm: float, max_rpm: float, settings: ActionSettings) -> np.ndarray:
    """(N, 4) actions, clipped to [−1, 1], as RPMs within [0, max_rpm]. Training and the
    deployed policy (which carries hover and max RPM in its header) both map through here."""
    a = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0)
    return np.clip(hover_rpm * (1.0 + settings.scale * a), 0.0, max_rpm)


def rpm_to_actions(rpm: np.ndarray, hover_rpm: float, settings: ActionSettings) -> np.ndarray:
    """The actions in [−1, 1] that :func:`actions_to_rpm` maps nearest to (N, 4) ``rpm``: what
    another controller's motor commands mean to a policy (a teacher's, in distillation)."""
    return np.clip((np.asarray(rpm, dtype=np.float64) / hover_rpm - 1.0) / settings.scale, -1.0, 1.0)
