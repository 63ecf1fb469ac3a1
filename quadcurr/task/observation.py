"""What the policy sees: the paper's raw state, or the task relative to the target.

- ``paper``: the 12-dim state as is (the target is implicit, fixed at training time).
- ``relative``: position error p − p_T, roll, pitch, wrapped yaw error, velocities (12-dim):
  any target pose looks like the training target.
- ``heading``: ``relative`` with the position error and both velocities rotated into the
  drone's heading (yaw) frame and the yaw error as sin/cos (13-dim), so that the position loop
  learned at one heading holds at every other.

``clip_position`` saturates the length of the observed position error (direction kept), so
far starts look like the nearby ones the early stages trained on. ``position_scale``
multiplies the (clipped) error the network sees: an input scaling (1: metres, where the
spec's last centimetres are inputs of 0.01).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from quadcurr.configtools import check
from quadcurr.sim.base import EULER, OMEGA, POS, VEL
from quadcurr.sim.rotations import wrap_angle, yaw_rotation

OBS_DIMS = {"paper": 12, "relative": 12, "heading": 13}


@dataclass(frozen=True)
class ObservationSettings:
    kind: Literal["paper", "relative", "heading"] = "paper"
    clip_position: float | None = None  # m; None: no saturation
    position_scale: float = 1.0  # observed error = scale · error (relative and heading kinds)

    def __post_init__(self) -> None:
        check(self.position_scale > 0, "position_scale", f"must be positive, got {self.position_scale}")
        check(
            self.clip_position is None or self.clip_position > 0,
            "clip_position",
            f"must be positive or null, got {self.clip_position}",
        )

    @property
    def dim(self) -> int:
        return OBS_DIMS[self.kind]


def observe(states: np.ndarray, targets: np.ndarray, settings: ObservationSettings) -> np.ndarray:
    """(N, dim) float32 observations of (N, 12) ``states`` for (N, 4) ``targets``."""
    if settings.kind == "paper":
        return states.astype(np.float32)
    error = states[:, POS] - targets[:, :3]
    if settings.clip_position is not None:
        length = np.linalg.norm(error, axis=1, keepdims=True)
        error = error * np.minimum(1.0, settings.clip_position / np.maximum(length, 1e-12))
    error = error * settings.position_scale
    yaw = states[:, EULER][:, 2]
    yaw_error = wrap_angle(yaw - targets[:, 3])
    roll_pitch = states[:, 3:5]
    if settings.kind == "relative":
        parts = [error, roll_pitch, yaw_error[:, None], states[:, VEL], states[:, OMEGA]]
    else:
        parts = [
            yaw_rotation(yaw, error),
            roll_pitch,
            np.sin(yaw_error)[:, None],
            np.cos(yaw_error)[:, None],
            yaw_rotation(yaw, states[:, VEL]),
            yaw_rotation(yaw, states[:, OMEGA]),
        ]
    return np.concatenate(parts, axis=1).astype(np.float32)
