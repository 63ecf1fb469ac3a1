"""The paper's reward R = 25 − 20·Te − 100·E + 20·S − 18·we, term by term, batched.

One term is ours, off by default: ``action_rate_weight`` · Σ(a_t − a_{t−1})², the change of the
executed action over the step. A policy trained where lagging motors smooth its commands may
learn to chatter them, which instant motors turn into a limit cycle; the term makes chatter
cost (measured at weight 5: no corner gained, docs/robustness-2026-12-17.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from quadcurr.configtools import check
from quadcurr.sim.base import EULER, OMEGA, POS
from quadcurr.sim.rotations import wrap_angle


@dataclass(frozen=True)
class RewardSettings:
    """Weights and tolerances of the reward (paper §IV; δH, Δp, Δa from the authors' code)."""

    constant: float = 25.0
    target_weight: float = 20.0
    exploration_weight: float = 100.0
    stability_weight: float = 20.0
    angular_rate_weight: float = 18.0
    yaw_weight: float = 1.0  # Te = ‖Δp‖ + yaw_weight·|Δψ|; the paper uses 1
    exploration_away: float = 1.0
    exploration_inside: float = -0.2
    stability_bonus: float = 2.0
    delta_r: float = 0.025  # m, δR: exploration radius beyond the start distance
    delta_h: float = 0.025  # m, δH: exploration height beyond the height bound
    # The height bound δH is added to: "target" is the paper's T_z (every start above
    # T_z + δH is "away" at once); "start" is max(T_z, start z), so the region holds the start.
    height_bound: Literal["start", "target"] = "start"
    delta_p: float = 0.025  # m, Δp: stability sphere radius
    delta_a: float = 0.001  # rad², Δa: stability bound on roll² + pitch²
    # "delta" is the paper's Σ(ω_{t−1} − ω_t)²; "norm" the authors' code's ‖ω_t‖².
    angular_rate_term: Literal["delta", "norm"] = "delta"
    action_rate_weight: float = 0.0  # ours, not the paper's: − weight · Σ(a_t − a_{t−1})²

    def __post_init__(self) -> None:
        for name in ("delta_r", "delta_h", "delta_p", "delta_a", "yaw_weight", "action_rate_weight"):
            check(getattr(self, name) >= 0, name, f"must be non-negative, got {getattr(self, name)}")


@dataclass
class RewardTerms:
    """Each term per drone (arrays of shape (N,)), kept for logging and tests."""

    target_error: np.ndarray  # Te
    exploration: np.ndarray  # E
    stability: np.ndarray  # S
    angular_rate: np.ndarray  # we
    action_rate: np.ndarray  # Σ(a_t − a_{t−1})²
    away: np.ndarray  # bool: outside the exploration region
    total: np.ndarray  # R


def exploration_height(start_z: np.ndarray, target_z: np.ndarray, settings: RewardSettings) -> np.ndarray:
    """Height the current z is compared with (before δH), per episode."""
    if settings.height_bound == "start":
        return np.maximum(start_z, target_z)
    return np.asarray(target_z, dtype=np.float64)


def compute_reward(
    states: np.ndarray,
    prev_omega: np.ndarray,
    action_change: np.ndarray,
    targets: np.ndarray,
    start_distance: np.ndarray,
    height_bound: np.ndarray,
    settings: RewardSettings,
) -> RewardTerms:
    """Reward of (N, 12) ``states`` against (N, 4) ``targets`` (x, y, z, yaw in rad).

    ``start_distance`` is d(i, T) of each episode and ``height_bound`` its
    :func:`exploration_height`; ``prev_omega`` the (N, 3) angular velocity one step before;
    ``action_change`` the (N, 4) executed action minus the one before.
    """
    distance = np.linalg.norm(states[:, POS] - targets[:, :3], axis=1)
    yaw_error = np.abs(wrap_angle(states[:, EULER][:, 2] - targets[:, 3]))
    target_error = distance + settings.yaw_weight * yaw_error
    away = (distance > start_distance + settings.delta_r) | (states[:, 2] > height_bound + settings.delta_h)
    exploration = np.where(away, settings.exploration_away, settings.exploration_inside)
    tilt2 = states[:, 3] ** 2 + states[:, 4] ** 2
    stable = (distance < settings.delta_p) & (tilt2 < settings.delta_a)
    stability = np.where(stable, settings.stability_bonus, -tilt2)
    omega = states[:, OMEGA]
    if settings.angular_rate_term == "delta":
        angular_rate = np.sum((prev_omega - omega) ** 2, axis=1)
    else:
        angular_rate = np.sum(omega**2, axis=1)
    action_rate = np.sum(action_change**2, axis=1)
    total = (
        settings.constant
        - settings.target_weight * target_error
        - settings.exploration_weight * exploration
        + settings.stability_weight * stability
        - settings.angular_rate_weight * angular_rate
    )
    if settings.action_rate_weight > 0:  # else R is the paper's to the bit
        total = total - settings.action_rate_weight * action_rate
    return RewardTerms(target_error, exploration, stability, angular_rate, action_rate, away, total)
