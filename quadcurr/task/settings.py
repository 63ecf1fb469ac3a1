"""The task's settings: target, episode, truncation rules, and the three pieces above."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from quadcurr.configtools import check
from quadcurr.task.actions import ActionSettings
from quadcurr.task.observation import ObservationSettings
from quadcurr.task.reward_settings import RewardSettings


@dataclass(frozen=True)
class Target:
    position: tuple[float, float, float] = (0.0, 0.0, 1.0)
    yaw_deg: float = 0.0

    def as_array(self) -> tuple[float, float, float, float]:
        """(x, y, z, yaw in rad)."""
        return (*self.position, math.radians(self.yaw_deg))


@dataclass(frozen=True)
class TaskSettings:
    """One episode of position-and-yaw stabilization (paper §IV).

    ``out_of_bounds`` and ``tilt_limit`` say whether leaving the exploration region or tilting
    past ``max_tilt_deg`` ends the episode as a truncation (the learner bootstraps the value of
    the last state, as the paper's stack did) or as a termination (no future value).
    """

    target: Target = field(default_factory=Target)
    episode_s: float = 5.0
    max_tilt_deg: float = 15.0
    out_of_bounds: Literal["truncate", "terminate"] = "truncate"
    tilt_limit: Literal["truncate", "terminate"] = "truncate"
    reward_scale: float = 1.0  # what the learner gets is R · reward_scale; ECR stays unscaled
    action: ActionSettings = field(default_factory=ActionSettings)
    observation: ObservationSettings = field(default_factory=ObservationSettings)
    reward: RewardSettings = field(default_factory=RewardSettings)

    def __post_init__(self) -> None:
        check(self.episode_s > 0, "episode_s", f"must be positive, got {self.episode_s}")
        check(0 < self.max_tilt_deg < 90, "max_tilt_deg", f"must lie in (0, 90), got {self.max_tilt_deg}")
        check(self.reward_scale > 0, "reward_scale", f"must be positive, got {self.reward_scale}")
