"""``ppo.critic_observes_dynamics``: an asymmetric actor-critic. The critic is told each
drone's dynamics, the actor sees what a deployed policy sees, and what ships is a plain actor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from smoke_configs import one_stage_smoke

from quadcurr import load_policy
from quadcurr.controllers.loading import policy_from_state_dict
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import ConfigError
from quadcurr.sim.perturbation import N_FEATURES, Perturbation
from quadcurr.training.curriculum import TrainPlan, load_plan
from quadcurr.training.ppo import load_ppo, new_ppo
from quadcurr.training.runner import train
from quadcurr.vehicle import load_vehicle

INFORMED = ("ppo.critic_observes_dynamics=true", "dynamics=realistic", "vehicle=cf21")


def test_features_are_each_difference_from_the_model_in_its_unit() -> None:
    cf21 = load_vehicle("cf21")
    p = Perturbation(
        mass_scale=np.array([1.05]),
        inertia_scale=np.array([[0.7, 1.0, 1.3]]),
        thrust_scale=np.array([[0.9, 1.0, 1.05, 1.1]]),
        torque_scale=np.array([[0.9 * 0.7, 0.7, 1.05 * 0.7, 1.1 * 0.7]]),  # the drone's km/kf ratio 0.7
        motor_tau_up_s=np.array([cf21.motor_tau_up_s + 0.1]),
        motor_tau_down_s=np.array([cf21.motor_tau_down_s + 0.3]),
        latency_steps=np.array([6]),  # at 240 Hz: 25 ms
        external_force_N=np.array([[0.01, -0.005, 0.0]]),
    )
    expected = [0.5, -1, 0, 1, -1, 0, 0.5, 1, -1, 0.5, 1.5, 1.25, 1, -0.5, 0]
    np.testing.assert_allclose(p.features(cf21, 240), [expected], atol=1e-12)
    np.testing.assert_array_equal(Perturbation.nominal(3, cf21).features(cf21, 240), np.zeros((3, N_FEATURES)))


def informed_env(plan: TrainPlan, seed: int = 0) -> QuadVecEnv:
    stage = plan.stages[0]
    return QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, seed, stage.dynamics, True)


def test_each_observation_ends_in_its_drones_dynamics_and_a_new_episode_in_its_new_ones(composer) -> None:
    plan = load_plan(one_stage_smoke(composer, *INFORMED))
    env = informed_env(plan)
    width = env.task.obs_dim
    assert env.observation_space.shape == (width + N_FEATURES,)
    obs = env.reset()
    told = obs[:, width:]
    np.testing.assert_allclose(told, env.task.dynamics_features, atol=1e-6)
    assert np.unique(told[:, 0]).size == len(told)  # every drone its own mass
    before = told.copy()
    for _ in range(200):  # full thrust on two motors: every drone tilts past the limit soon
        obs, _, done, infos = env.step(np.tile([1.0, -1.0, 1.0, -1.0], (env.num_envs, 1)))
        if done.any():
            break
    ended = np.flatnonzero(done)
    assert ended.size
    for i in ended:
        np.testing.assert_allclose(infos[i]["terminal_observation"][width:], before[i], atol=1e-6)
        assert not np.allclose(obs[i, width:], before[i])
        np.testing.assert_allclose(obs[i, width:], env.task.dynamics_features[i], atol=1e-6)
    going_on = np.setdiff1d(np.arange(env.num_envs), ended)
    np.testing.assert_allclose(obs[going_on, width:], before[going_on], atol=1e-6)


def test_the_actor_sees_only_what_a_deployed_policy_sees_and_the_critic_also_the_dynamics(composer) -> None:
    plan = load_plan(one_stage_smoke(composer, *INFORMED, "ppo.pin_hover=true"))
    env = informed_env(plan)
    model = new_ppo(env, plan.stages[0].ppo, 0)
    width = env.task.obs_dim
    assert model.policy.state_dict()["mlp_extractor.policy_net.0.weight"].shape[1] == width
    assert model.policy.state_dict()["mlp_extractor.value_net.0.weight"].shape[1] == width + N_FEATURES
    obs = env.reset()
    other = obs.copy()
    other[:, width:] = np.random.default_rng(1).normal(size=(len(obs), N_FEATURES))
    with torch.no_grad():  # from scratch it values every drone as if it were not told
        np.testing.assert_array_equal(*(model.policy.predict_values(torch.as_tensor(o)).numpy() for o in (obs, other)))
    model.learn(total_timesteps=2 * model.n_steps * model.n_envs)  # weights away from their start
    obs = env.reset()
    other = obs.copy()
    other[:, width:] = np.random.default_rng(1).normal(size=(len(obs), N_FEATURES))
    actions, _ = model.predict(obs, deterministic=True)
    np.testing.assert_array_equal(model.predict(other, deterministic=True)[0], actions)
    with torch.no_grad():
        values = [model.policy.predict_values(torch.as_tensor(o)).numpy() for o in (obs, other)]
    assert np.all(values[0] != values[1])
    deployed = policy_from_state_dict(model.policy.state_dict(), plan.policy_header(plan.stages[0]))
    np.testing.assert_allclose(deployed.actions(obs[:, :width]), np.clip(actions, -1, 1), atol=2e-6)


@pytest.fixture(scope="module")
def informed_run(tmp_path_factory) -> Path:
    from hydra import compose as hydra_compose
    from hydra import initialize_config_module

    run = tmp_path_factory.mktemp("informed") / "run"
    with initialize_config_module(config_module="quadcurr.conf", version_base="1.3"):
        train(one_stage_smoke(hydra_compose, *INFORMED), run)
    return run


def test_an_informed_run_ships_a_plain_policy_and_fine_tunes_with_more_memory(informed_run: Path, composer) -> None:
    """Trained with an informed critic, the policy observes what any cf21 policy observes; a
    fine-tuning stage that observes more widens both first layers and keeps the told inputs last."""
    policy = load_policy(informed_run)
    plan = load_plan(one_stage_smoke(composer, *INFORMED))
    assert policy.header.observation == plan.stages[0].task.observation
    final_zip = informed_run / "1_omega3" / "final.zip"
    wider_plan = load_plan(one_stage_smoke(composer, *INFORMED, f"init_from={final_zip}", "task.observation.action_history=1"))
    stage = wider_plan.stages[0]
    env = informed_env(wider_plan)
    widened = load_ppo(final_zip, env, stage.ppo, 0, stage.task.observation)
    original = load_ppo(final_zip, informed_env(plan), plan.stages[0].ppo, 0, plan.stages[0].task.observation)
    obs = env.reset()
    width, narrow = stage.task.observation.dim, plan.stages[0].task.observation.dim
    as_before = np.hstack([obs[:, :narrow], obs[:, width:]])  # the same drones without the new input
    np.testing.assert_allclose(
        widened.predict(obs, deterministic=True)[0], original.predict(as_before, deterministic=True)[0], atol=1e-6
    )
    with torch.no_grad():
        values = [m.policy.predict_values(torch.as_tensor(o)).numpy() for m, o in ((widened, obs), (original, as_before))]
    np.testing.assert_allclose(*values, rtol=1e-6, atol=1e-6)


def test_an_informed_critic_is_refused_where_it_cannot_be_built(informed_run: Path, composer) -> None:
    with pytest.raises(ConfigError) as info:
        load_plan(one_stage_smoke(composer, *INFORMED, "ppo.bounded_mean=false", "ppo.pin_hover=false"))
    assert info.value.key.endswith("ppo.critic_observes_dynamics")
    with pytest.raises(ConfigError, match="critic_observes_dynamics: checkpoint True, config False"):
        load_plan(one_stage_smoke(composer, f"init_from={informed_run / '1_omega3' / 'final.zip'}", "vehicle=cf21"))
    plan = load_plan(one_stage_smoke(composer, *INFORMED))
    stage = plan.stages[0]
    untold = QuadVecEnv(stage.ppo.n_envs, plan.vehicle, plan.sim, stage.task, stage.domain, 0, stage.dynamics)
    with pytest.raises(ValueError, match="needs an env built with critic_observes_dynamics"):
        new_ppo(untold, stage.ppo, 0)
