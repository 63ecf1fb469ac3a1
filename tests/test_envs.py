"""The task as environments: truncation rules, auto-reset, seeding, API conformance."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from domains import OMEGA3
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

from quadcurr.envs.gym_env import QuadStabilizationEnv
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.sim import SimSettings
from quadcurr.task.observation import ObservationSettings
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import load_vehicle

AT_TARGET = np.array([0.0, 0.0, 1.0] + [0.0] * 9)


def make_env(backend: str = "vector", **task_overrides) -> QuadStabilizationEnv:
    task = dataclasses.replace(TaskSettings(), **task_overrides)
    return QuadStabilizationEnv(load_vehicle(), SimSettings(backend=backend), task, OMEGA3)


def with_state(**changes: float) -> np.ndarray:
    s = AT_TARGET.copy()
    names = ["x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz"]
    for name, value in changes.items():
        s[names.index(name)] = value
    return s


def test_hover_at_target_runs_the_full_episode_then_truncates(backend: str) -> None:
    env = make_env(backend)
    env.reset(options={"state": AT_TARGET})
    for step in range(1, 151):
        _, reward, terminated, truncated, _ = env.step(np.zeros(4))
        assert not terminated
        assert truncated == (step == 150), step
        assert reward == pytest.approx(25 + 20 - 20 * 2 * 0 + 40, abs=1e-3)  # S = 2, E = −0.2
    env.close()


def test_action_rate_is_measured_against_the_last_executed_action() -> None:
    """Clipped as executed, and from zero (hover) after every reset."""
    reward = dataclasses.replace(TaskSettings().reward, action_rate_weight=10.0)
    penalised, paper = make_env(reward=reward), make_env()
    actions = [np.array([2.0, 0.0, 0.0, 0.0]), np.array([0.5, 0.0, 0.0, 0.0]), np.array([0.5, 0.0, 0.0, 0.0])]
    for episode in range(2):
        penalised.reset(options={"state": AT_TARGET})
        paper.reset(options={"state": AT_TARGET})
        costs = [paper.step(a)[1] - penalised.step(a)[1] for a in actions]
        assert costs == pytest.approx([10.0 * 1.0, 10.0 * 0.25, 0.0]), episode
    penalised.close()
    paper.close()


def test_tilt_beyond_15_degrees_truncates(backend: str) -> None:
    env = make_env(backend)
    env.reset(options={"state": with_state(roll=np.radians(16))})
    _, _, terminated, truncated, _ = env.step(np.zeros(4))
    assert truncated and not terminated
    env.reset(options={"state": with_state(pitch=np.radians(14))})
    _, _, terminated, truncated, _ = env.step(np.zeros(4))
    assert not truncated and not terminated
    env.close()


def test_leaving_the_exploration_region_truncates_or_terminates() -> None:
    moving = with_state(vx=3.0)  # start distance 0; one step later ~0.1 m > δR
    env = make_env()
    env.reset(options={"state": moving})
    _, _reward, terminated, truncated, info = env.step(np.zeros(4))
    assert truncated and not terminated and info["out_of_bounds"]
    assert info["exploration"] == 1.0
    env = make_env(out_of_bounds="terminate")
    env.reset(options={"state": moving})
    _, _, terminated, truncated, _ = env.step(np.zeros(4))
    assert terminated and not truncated


def test_target_option_moves_the_goal() -> None:
    env = make_env(observation=ObservationSettings(kind="relative"))
    obs, _ = env.reset(options={"state": AT_TARGET, "target": [1.0, 0.0, 1.0, np.pi / 2]})
    np.testing.assert_allclose(obs[:3], [-1.0, 0.0, 0.0], atol=1e-6)
    assert obs[5] == pytest.approx(-np.pi / 2)


def test_heading_observation_is_the_same_for_a_rotated_world() -> None:
    """Facing the target error the same way gives the same observation at any heading."""
    env = make_env(observation=ObservationSettings(kind="heading"))
    a, _ = env.reset(options={"state": with_state(x=-0.5, yaw=0.0, vx=0.2)})
    b, _ = env.reset(options={"state": with_state(y=-0.5, yaw=np.pi / 2, vy=0.2), "target": [0, 0, 1, np.pi / 2]})
    np.testing.assert_allclose(a, b, atol=1e-6)
    assert a.shape == (13,)


def test_position_error_saturation_keeps_the_direction() -> None:
    env = make_env(observation=ObservationSettings(kind="relative", clip_position=0.3))
    obs, _ = env.reset(options={"state": with_state(x=1.2, y=-1.6)})
    np.testing.assert_allclose(obs[:3], [0.18, -0.24, 0.0], atol=1e-6)


def test_position_scale_multiplies_the_clipped_error_only() -> None:
    env = make_env(observation=ObservationSettings(kind="relative", clip_position=0.3, position_scale=10.0))
    obs, _ = env.reset(options={"state": with_state(x=1.2, y=-1.6, vx=0.2)})
    np.testing.assert_allclose(obs[:3], [1.8, -2.4, 0.0], atol=1e-5)
    assert obs[6] == pytest.approx(0.2)  # velocities as they are
    near, _ = env.reset(options={"state": with_state(x=0.01, y=0.0, z=1.0)})
    assert near[0] == pytest.approx(0.1)


def test_gymnasium_and_sb3_env_checkers_pass(backend: str) -> None:
    env = make_env(backend)
    check_env(env, skip_render_check=True)
    sb3_check_env(make_env(backend), warn=True)


def test_same_seed_same_trajectory() -> None:
    def rollout() -> np.ndarray:
        env = make_env()
        obs, _ = env.reset(seed=7)
        rng = np.random.default_rng(0)
        out = [obs]
        for _ in range(100):
            obs, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 4))
            out.append(obs)
            if term or trunc:
                obs, _ = env.reset()
        return np.array(out)

    np.testing.assert_array_equal(rollout(), rollout())


def test_vec_env_auto_resets_and_reports_unscaled_episode_return() -> None:
    task = dataclasses.replace(TaskSettings(), reward_scale=0.01)
    env = QuadVecEnv(64, load_vehicle(), SimSettings(), task, OMEGA3, seed=0)
    env.seed(3)
    obs = env.reset()
    returns = np.zeros(64)
    finished = 0
    rng = np.random.default_rng(0)
    for _ in range(200):
        obs, reward, done, infos = env.step(rng.uniform(-1, 1, (64, 4)).astype(np.float32))
        returns += reward / 0.01
        for i in np.flatnonzero(done):
            info = infos[i]
            assert info["episode"]["r"] == pytest.approx(returns[i], rel=1e-4, abs=1e-2)
            assert info["terminal_observation"].shape == (12,)
            assert "TimeLimit.truncated" in info
            assert not np.array_equal(info["terminal_observation"], obs[i])
            returns[i] = 0.0
            finished += 1
    assert finished > 64
    assert env.task.steps.max() <= 150


def test_vec_env_seed_makes_resets_reproducible() -> None:
    def first_obs(seed: int) -> np.ndarray:
        env = QuadVecEnv(8, load_vehicle(), SimSettings(), TaskSettings(), OMEGA3)
        env.seed(seed)
        return env.reset()

    np.testing.assert_array_equal(first_obs(1), first_obs(1))
    assert not np.array_equal(first_obs(1), first_obs(2))


def test_vec_env_bootstraps_truncations_in_one_batch() -> None:
    """With a value function attached, truncated steps earn γ·V(terminal obs) here, once."""

    def run(bootstrap: bool) -> tuple[np.ndarray, np.ndarray, list]:
        env = QuadVecEnv(32, load_vehicle(), SimSettings(), TaskSettings(), OMEGA3, seed=0)
        if bootstrap:
            env.set_bootstrap(lambda obs: np.full(len(obs), 10.0), gamma=0.5)
        env.reset()
        rng = np.random.default_rng(0)
        for _ in range(40):
            _, reward, done, infos = env.step(rng.uniform(-1, 1, (32, 4)).astype(np.float32))
            if done.any():
                return reward, done, infos
        raise AssertionError("no episode ended")

    plain_reward, done, plain_infos = run(False)
    reward, _, infos = run(True)
    for i in np.flatnonzero(done):
        assert infos[i]["truncated"] and not infos[i]["TimeLimit.truncated"]
        assert plain_infos[i]["TimeLimit.truncated"]
        assert reward[i] == pytest.approx(plain_reward[i] + 5.0)
    np.testing.assert_array_equal(reward[~done], plain_reward[~done])
