"""``ppo.pin_hover``: the actor commands exactly hover at rest at the target, in training
(whatever the weights) and in the deployed policy, where the pin is folded into the last bias."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch
from smoke_configs import one_stage_smoke

from quadcurr import load_policy
from quadcurr.controllers.checkpoint import METADATA
from quadcurr.controllers.loading import policy_from_state_dict
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import ConfigError
from quadcurr.training.curriculum import TrainPlan, load_plan
from quadcurr.training.ppo import CheckpointMismatch, load_ppo, new_ppo
from quadcurr.training.runner import train


def learner(plan: TrainPlan, seed: int = 0):  # type: ignore[no-untyped-def]
    stage = plan.stages[0]
    env = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, seed)
    return new_ppo(env, stage.ppo, seed), env.task.at_rest_observation()


def mean_action(model, obs: np.ndarray) -> np.ndarray:  # type: ignore[no-untyped-def]
    with torch.no_grad():
        return model.policy.get_distribution(torch.as_tensor(obs, dtype=torch.float32)).distribution.mean.numpy()


@pytest.fixture(scope="module")
def pinned_run(tmp_path_factory) -> Path:
    """A finished (tiny) pinned training run, shared by the tests that only read it."""
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    run = tmp_path_factory.mktemp("pinned") / "run"
    with initialize_config_module(config_module="quadcurr.conf", version_base="1.3"):
        train(one_stage_smoke(hydra_compose, "ppo.pin_hover=true"), run)
    return run


def test_the_observation_at_rest_is_the_target_seen_from_the_target(composer) -> None:
    _, at_rest = learner(load_plan(one_stage_smoke(composer)))
    np.testing.assert_array_equal(at_rest, [0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0])  # heading: cos(yaw error) = 1


def test_a_pinned_actor_commands_hover_at_rest_before_and_after_training(composer) -> None:
    model, at_rest = learner(load_plan(one_stage_smoke(composer, "ppo.pin_hover=true")))
    assert np.all(mean_action(model, at_rest[None]) == 0.0)
    model.learn(total_timesteps=2 * model.n_steps * model.n_envs)
    assert np.all(mean_action(model, at_rest[None]) == 0.0)
    elsewhere = np.random.default_rng(0).normal(size=(8, len(at_rest))).astype(np.float32)
    assert np.all(np.abs(mean_action(model, elsewhere)) > 0)  # only there: the actor is not a constant
    unpinned, _ = learner(load_plan(one_stage_smoke(composer, "ppo.pin_hover=false")))
    assert np.all(mean_action(unpinned, at_rest[None]) != 0.0)  # what the pin removes


def test_the_deployed_policy_is_the_pinned_actor(composer) -> None:
    plan = load_plan(one_stage_smoke(composer, "ppo.pin_hover=true"))
    model, at_rest = learner(plan)
    model.learn(total_timesteps=2 * model.n_steps * model.n_envs)
    policy = policy_from_state_dict(model.policy.state_dict(), plan.policy_header(plan.stages[0]))
    obs = np.vstack([at_rest, np.random.default_rng(1).normal(scale=0.3, size=(256, len(at_rest)))]).astype(np.float32)
    np.testing.assert_allclose(policy.actions(obs), mean_action(model, obs), atol=2e-6)
    assert np.abs(policy.actions(at_rest[None])).max() < 1e-12
    hover = policy(np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]))  # at the target, at rest
    np.testing.assert_allclose(hover, plan.vehicle.hover_rpm, rtol=1e-12)


def test_a_pinned_run_ships_a_policy_that_hovers_at_its_target(pinned_run: Path) -> None:
    for policy in (load_policy(pinned_run), load_policy(pinned_run / "1_omega3" / "final.zip")):
        np.testing.assert_allclose(policy(np.array([0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0, 0, 0])), policy.header.hover_rpm, rtol=1e-12)
        assert np.abs(policy(np.array([0, 0, 1.2, 0, 0, 0, 0, 0, 0, 0, 0, 0])) - policy.header.hover_rpm).max() > 1.0


def test_pinned_and_unpinned_checkpoints_do_not_mix(pinned_run: Path, composer, tmp_path: Path) -> None:
    pinned = pinned_run / "1_omega3" / "final.zip"
    with pytest.raises(ConfigError) as info:
        load_plan(one_stage_smoke(composer, f"init_from={pinned}", "ppo.pin_hover=false"))
    assert info.value.key == "init_from" and "pin_hover: checkpoint True, config False" in str(info.value)
    # a checkpoint from before the setting existed is an unpinned one
    with zipfile.ZipFile(pinned) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    metadata = json.loads(members[METADATA])
    del metadata["network"]["pin_hover"]
    members[METADATA] = json.dumps(metadata).encode()
    old = tmp_path / "old.zip"
    with zipfile.ZipFile(old, "w") as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    plan = load_plan(one_stage_smoke(composer, "ppo.pin_hover=true"))
    stage = plan.stages[0]
    env = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, 0)
    with pytest.raises(CheckpointMismatch, match="pin_hover: checkpoint False, config True"):
        load_ppo(old, env, stage.ppo, 0, stage.task.observation)


def test_a_pinned_policy_given_memory_still_hovers_at_rest(pinned_run: Path, composer) -> None:
    """Fine-tuning widens the observation (here by the previous action, zero at rest): the pin
    moves to the wider observation at rest, and the policy acts as before."""
    plan = load_plan(one_stage_smoke(composer, "ppo.pin_hover=true", "task.observation.action_history=1"))
    stage = plan.stages[0]
    env = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, 0)
    at_rest = env.task.at_rest_observation()
    assert len(at_rest) == 17 and not at_rest[13:].any()
    widened = load_ppo(pinned_run / "1_omega3" / "final.zip", env, stage.ppo, 0, stage.task.observation)
    assert np.all(mean_action(widened, at_rest[None]) == 0.0)
    narrow = load_policy(pinned_run)
    obs = np.random.default_rng(2).normal(scale=0.3, size=(64, 13))
    wide = np.hstack([obs, np.zeros((64, 4))]).astype(np.float32)
    np.testing.assert_allclose(mean_action(widened, wide), narrow.actions(obs.astype(np.float32)), atol=2e-6)


def test_pinning_needs_the_bounded_mean(composer) -> None:
    with pytest.raises(ConfigError) as info:
        load_plan(one_stage_smoke(composer, "ppo.pin_hover=true", "ppo.bounded_mean=false"))
    assert "pin_hover" in info.value.key
