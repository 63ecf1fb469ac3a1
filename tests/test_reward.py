"""Reward terms against values computed by hand (paper eq. 1–5)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from quadcurr.task.reward import RewardSettings, compute_reward, exploration_height

TARGET = np.array([[0.0, 0.0, 1.0, 0.0]])
STILL = np.zeros((1, 4))  # no change of action over the step


def state(pos, euler=(0, 0, 0), vel=(0, 0, 0), omega=(0, 0, 0)) -> np.ndarray:
    return np.array([[*pos, *euler, *vel, *omega]], dtype=np.float64)


def test_far_above_the_target_under_the_papers_height_rule() -> None:
    # d = ‖(0.3, 0, 0.4)‖ = 0.5, |Δψ| = 0.1 → Te = 0.6
    # z = 1.4 > T_z + δH = 1.025 → E = 1
    # φ² + θ² = 0.0025 + 0.0004 = 0.0029, d ≥ Δp → S = −0.0029
    # Δω = (0.1, 0.2, −0.2) → we = 0.01 + 0.04 + 0.04 = 0.09
    # R = 25 − 12 − 100 − 0.058 − 1.62 = −88.678
    s = state((0.3, 0.0, 1.4), euler=(0.05, -0.02, 0.1), omega=(0.1, 0.2, -0.1))
    settings = RewardSettings(height_bound="target")
    bound = exploration_height(np.array([1.5]), TARGET[:, 2], settings)
    terms = compute_reward(s, np.array([[0.0, 0.0, 0.1]]), STILL, TARGET, np.array([1.0]), bound, settings)
    assert terms.target_error[0] == pytest.approx(0.6)
    assert terms.exploration[0] == 1.0 and terms.away[0]
    assert terms.stability[0] == pytest.approx(-0.0029)
    assert terms.angular_rate[0] == pytest.approx(0.09)
    assert terms.total[0] == pytest.approx(-88.678)


def test_same_state_inside_when_the_height_bound_follows_the_start() -> None:
    # start z = 1.5 → bound max(1.5, 1) + δH = 1.525 > 1.4; d = 0.5 < 1.025 → E = −0.2
    # R = 25 − 12 + 20 − 0.058 − 1.62 = 31.322
    s = state((0.3, 0.0, 1.4), euler=(0.05, -0.02, 0.1), omega=(0.1, 0.2, -0.1))
    settings = RewardSettings(height_bound="start")
    bound = exploration_height(np.array([1.5]), TARGET[:, 2], settings)
    terms = compute_reward(s, np.array([[0.0, 0.0, 0.1]]), STILL, TARGET, np.array([1.0]), bound, settings)
    assert terms.exploration[0] == pytest.approx(-0.2) and not terms.away[0]
    assert terms.total[0] == pytest.approx(31.322)


def test_stable_at_target_with_wrapped_yaw() -> None:
    # ψ = 3.1, ψ_T = −3.1: wrapped |Δψ| = 2π − 6.2; d = 0.01 < Δp, φ² + θ² = 0.0005 < Δa → S = 2
    # R = 25 − 20(0.01 + 2π − 6.2) + 20 + 40
    s = state((0.01, 0.0, 1.0), euler=(0.02, 0.01, 3.1))
    target = np.array([[0.0, 0.0, 1.0, -3.1]])
    terms = compute_reward(s, np.zeros((1, 3)), STILL, target, np.array([1.0]), np.array([1.0]), RewardSettings())
    yaw_error = 2 * math.pi - 6.2
    assert terms.target_error[0] == pytest.approx(0.01 + yaw_error)
    assert terms.stability[0] == 2.0
    assert terms.total[0] == pytest.approx(25 - 20 * (0.01 + yaw_error) + 20 + 40)


def test_radius_rule_uses_start_distance_plus_delta_r() -> None:
    settings = RewardSettings()
    inside = state((1.02, 0.0, 1.0))
    outside = state((1.03, 0.0, 1.0))
    both = np.concatenate([inside, outside])
    terms = compute_reward(
        both, np.zeros((2, 3)), np.zeros((2, 4)), np.repeat(TARGET, 2, 0), np.array([1.0, 1.0]), np.array([1.0, 1.0]), settings
    )
    assert terms.away.tolist() == [False, True]


def test_tilt_outside_delta_a_is_not_stable() -> None:
    s = state((0.0, 0.0, 1.0), euler=(0.03, 0.02, 0.0))  # 0.0013 > Δa
    terms = compute_reward(s, np.zeros((1, 3)), STILL, TARGET, np.array([0.0]), np.array([1.0]), RewardSettings())
    assert terms.stability[0] == pytest.approx(-0.0013)


def test_angular_rate_term_variants() -> None:
    s = state((0.0, 0.0, 1.0), omega=(0.1, 0.2, -0.1))
    prev = np.array([[0.1, 0.2, -0.1]])
    delta = compute_reward(s, prev, STILL, TARGET, np.array([0.0]), np.array([1.0]), RewardSettings())
    assert delta.angular_rate[0] == 0.0
    norm_settings = dataclasses.replace(RewardSettings(), angular_rate_term="norm")
    norm = compute_reward(s, prev, STILL, TARGET, np.array([0.0]), np.array([1.0]), norm_settings)
    assert norm.angular_rate[0] == pytest.approx(0.06)


def test_yaw_weight_scales_only_the_yaw_part() -> None:
    s = state((0.3, 0.4, 1.0), euler=(0, 0, 0.2))
    settings = dataclasses.replace(RewardSettings(), yaw_weight=3.0)
    terms = compute_reward(s, np.zeros((1, 3)), STILL, TARGET, np.array([1.0]), np.array([1.0]), settings)
    assert terms.target_error[0] == pytest.approx(0.5 + 0.6)


def test_action_rate_term_costs_the_change_of_the_executed_action() -> None:
    # Δa = (0.5, −0.5, 0, 0.1) → Σ Δa² = 0.25 + 0.25 + 0 + 0.01 = 0.51; weight 4 → R lower by 2.04
    s = state((0.0, 0.0, 1.0))
    change = np.array([[0.5, -0.5, 0.0, 0.1]])
    args = (np.zeros((1, 3)), change, TARGET, np.array([0.0]), np.array([1.0]))
    paper = compute_reward(s, *args, RewardSettings())
    weighted = compute_reward(s, *args, dataclasses.replace(RewardSettings(), action_rate_weight=4.0))
    assert weighted.action_rate[0] == pytest.approx(0.51)
    assert paper.total[0] == pytest.approx(25 - 20 * 0 + 20 * 2 + 20)  # the paper's R ignores the change
    assert weighted.total[0] == pytest.approx(paper.total[0] - 2.04)
