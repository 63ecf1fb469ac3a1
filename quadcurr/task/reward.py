"""The paper's reward R = 25 − 20·Te − 100·E + 20·S − 18·we, term by term, batched.

One term is ours, off by default: ``action_rate_weight`` · Σ(a_t − a_{t−1})², the change of the
executed action over the step. A policy trained where lagging motors smooth its commands may
learn to chatter them, which instant motors turn into a limit cycle; the term makes chatter
cost (measured at weight 5: no corner gained, docs/notes/robustness-2026-12-17.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from quadcurr.task.reward_settings import RewardSettings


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
    n = len(states)
    terms = RewardTerms(*(np.empty(n) for _ in range(5)), np.empty(n, dtype=bool), np.empty(n))
    s = settings
    _reward_kernel(
        states, prev_omega, action_change, targets, start_distance, height_bound,
        s.constant, s.target_weight, s.exploration_weight, s.stability_weight, s.angular_rate_weight,
        s.yaw_weight, s.exploration_away, s.exploration_inside, s.stability_bonus,
        s.delta_r, s.delta_h, s.delta_p, s.delta_a, s.angular_rate_term == "delta", s.action_rate_weight,
        terms.target_error, terms.exploration, terms.stability, terms.angular_rate, terms.action_rate, terms.away, terms.total,
    )  # fmt: skip
    return terms


@numba.njit(cache=True, fastmath=False)
def _reward_kernel(
    states: np.ndarray,
    prev_omega: np.ndarray,
    action_change: np.ndarray,
    targets: np.ndarray,
    start_distance: np.ndarray,
    height_bound: np.ndarray,
    constant: float,
    w_target: float,
    w_exploration: float,
    w_stability: float,
    w_rate: float,
    yaw_weight: float,
    e_away: float,
    e_inside: float,
    bonus: float,
    delta_r: float,
    delta_h: float,
    delta_p: float,
    delta_a: float,
    rate_of_change: bool,
    w_action: float,
    target_error: np.ndarray,
    exploration: np.ndarray,
    stability: np.ndarray,
    angular_rate: np.ndarray,
    action_rate: np.ndarray,
    away: np.ndarray,
    total: np.ndarray,
) -> None:
    """One pass per drone over the state columns of ``sim/base.py`` (position 0–2, roll, pitch,
    yaw 3–5, ω 9–11), in float64 and in the order the whole-array numpy version took, so R
    keeps its bits; at 256 drones ~13 µs a step against numpy's ~50 (about 30 temporaries)."""
    for i in range(states.shape[0]):
        dx, dy, dz = states[i, 0] - targets[i, 0], states[i, 1] - targets[i, 1], states[i, 2] - targets[i, 2]
        distance = math.sqrt(dx * dx + dy * dy + dz * dz)
        yaw_error = abs((states[i, 5] - targets[i, 3] + math.pi) % (2.0 * math.pi) - math.pi)  # wrap_angle
        target_error[i] = distance + yaw_weight * yaw_error
        away[i] = distance > start_distance[i] + delta_r or states[i, 2] > height_bound[i] + delta_h
        exploration[i] = e_away if away[i] else e_inside
        tilt2 = states[i, 3] ** 2 + states[i, 4] ** 2
        stability[i] = bonus if distance < delta_p and tilt2 < delta_a else -tilt2
        if rate_of_change:  # the paper's Σ(ω_{t−1} − ω_t)²
            r0, r1, r2 = prev_omega[i, 0] - states[i, 9], prev_omega[i, 1] - states[i, 10], prev_omega[i, 2] - states[i, 11]
        else:  # the authors' code's ‖ω_t‖²
            r0, r1, r2 = states[i, 9], states[i, 10], states[i, 11]
        angular_rate[i] = r0**2 + r1**2 + r2**2
        c = action_change[i]
        action_rate[i] = c[0] ** 2 + c[1] ** 2 + c[2] ** 2 + c[3] ** 2
        total[i] = (
            constant
            - w_target * target_error[i]
            - w_exploration * exploration[i]
            + w_stability * stability[i]
            - w_rate * angular_rate[i]
        )
        if w_action > 0:  # else R is the paper's to the bit
            total[i] = total[i] - w_action * action_rate[i]
