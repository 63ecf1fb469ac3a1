"""How fast the PPO loop could be at most: SB3's update (the same networks, rollout size,
minibatches, epochs, clipped loss, Adam and gradient clipping) in plain PyTorch on random data,
with no simulator, no rollout collection and no SB3 bookkeeping. ``quadcurr bench`` reports
the real loop's samples/s as a fraction of this."""

from __future__ import annotations

import time

import torch
from stable_baselines3.common.torch_layers import create_mlp
from torch import nn

from quadcurr.training.settings import PPOSettings

ACTIONS = 4


def ppo_update_ceiling(ppo: PPOSettings, obs_dim: int, updates: int, seed: int) -> float:
    """Samples/s of ``updates`` PPO updates, each over one rollout's worth of samples, after
    an untimed first one."""
    torch.manual_seed(seed)
    torch.set_num_threads(ppo.torch_threads)
    activation = {"tanh": nn.Tanh, "relu": nn.ReLU}[ppo.activation]
    # SB3's layer builder, the networks its MlpPolicy has; everything after is plain PyTorch
    actor = nn.Sequential(*create_mlp(obs_dim, ACTIONS, list(ppo.actor), activation, squash_output=ppo.bounded_mean))
    critic = nn.Sequential(*create_mlp(obs_dim, 1, list(ppo.critic), activation))
    log_std = nn.Parameter(torch.full((ACTIONS,), ppo.log_std_init))
    parameters = [*actor.parameters(), *critic.parameters(), log_std]
    optimizer = torch.optim.Adam(parameters, lr=ppo.learning_rate, eps=1e-5)  # SB3's eps
    n = ppo.rollout_size
    obs, actions = torch.randn(n, obs_dim), torch.randn(n, ACTIONS)
    old_log_prob, advantages, returns = torch.randn(n), torch.randn(n), torch.randn(n)

    def update() -> None:
        for _ in range(ppo.n_epochs):
            for batch in torch.randperm(n).split(ppo.batch_size):
                dist = torch.distributions.Normal(actor(obs[batch]), log_std.exp())
                log_prob = dist.log_prob(actions[batch]).sum(dim=1)
                adv = advantages[batch]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                ratio = torch.exp(log_prob - old_log_prob[batch])
                clipped = torch.clamp(ratio, 1 - ppo.clip_range, 1 + ppo.clip_range)
                policy_loss = -torch.min(adv * ratio, adv * clipped).mean()
                value_loss = nn.functional.mse_loss(returns[batch], critic(obs[batch]).flatten())
                entropy = dist.entropy().sum(dim=1).mean()
                loss = policy_loss - ppo.ent_coef * entropy + ppo.vf_coef * value_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(parameters, ppo.max_grad_norm)
                optimizer.step()

    update()  # warm-up: allocations, thread pool
    start = time.perf_counter()
    for _ in range(updates):
        update()
    return updates * n / (time.perf_counter() - start)
