"""The reward's weights and tolerances, apart from the numba kernel that computes it: a deployed
policy reads its task's settings without compiling a simulator's reward."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from quadcurr.configtools import check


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
