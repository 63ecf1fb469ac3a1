"""During a critic warm-up only the value function learns; afterwards the actor does too."""

from __future__ import annotations

import torch

from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.sim import SimSettings
from quadcurr.task.domains import InitDomain, PositionRegion
from quadcurr.task.settings import TaskSettings
from quadcurr.training.critic_warmup import ACTOR_PREFIXES, CriticWarmup
from quadcurr.training.ppo import new_ppo
from quadcurr.training.settings import PPOSettings


def snapshot(model) -> tuple[dict, dict]:  # type: ignore[no-untyped-def]
    params = {n: p.detach().clone() for n, p in model.policy.named_parameters()}
    actor = {n: p for n, p in params.items() if n.startswith(ACTOR_PREFIXES)}
    critic = {n: p for n, p in params.items() if n.startswith(("mlp_extractor.value_net.", "value_net."))}
    return actor, critic


def changed(before: dict, after: dict) -> bool:
    return any(not torch.equal(before[n], after[n]) for n in before)


def test_actor_is_held_during_the_warmup_and_learns_after(vehicle) -> None:
    domain = InitDomain(PositionRegion("cylinder", (0.0, 0.0, 1.0), 0.5, 0.0, 0.5))
    env = QuadVecEnv(16, vehicle, SimSettings(), TaskSettings(reward_scale=0.01), domain, seed=0)
    model = new_ppo(env, PPOSettings(n_envs=16, n_steps=32, batch_size=256, n_epochs=2), seed=0)
    actor0, critic0 = snapshot(model)
    rollout = 16 * 32
    model.learn(3 * rollout, callback=CriticWarmup(10 * rollout, already_done=0))
    actor1, critic1 = snapshot(model)
    assert not changed(actor0, actor1), "the actor moved during the warm-up"
    assert changed(critic0, critic1), "the critic must learn during the warm-up"
    assert actor0 and critic0

    model.learn(3 * rollout, callback=CriticWarmup(rollout, already_done=rollout), reset_num_timesteps=False)
    actor2, _ = snapshot(model)
    assert changed(actor1, actor2), "after the warm-up the actor learns again"
