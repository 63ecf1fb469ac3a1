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


class UpdateCeiling:
    """One PPO update over one rollout's worth of random samples, in plain PyTorch: built
    once, then timed as often as asked (``quadcurr bench`` alternates it with the real loop,
    so both see the same load on a shared machine)."""

    def __init__(self, ppo: PPOSettings, obs_dim: int, seed: int) -> None:
        torch.manual_seed(seed)
        torch.set_num_threads(ppo.torch_threads)
        self.ppo = ppo
        activation = {"tanh": nn.Tanh, "relu": nn.ReLU}[ppo.activation]
        # SB3's layer builder, the networks its MlpPolicy has; everything after is plain PyTorch
        self.actor = nn.Sequential(*create_mlp(obs_dim, ACTIONS, list(ppo.actor), activation, squash_output=ppo.bounded_mean))
        self.critic = nn.Sequential(*create_mlp(obs_dim, 1, list(ppo.critic), activation))
        self.log_std = nn.Parameter(torch.full((ACTIONS,), ppo.log_std_init))
        self.parameters = [*self.actor.parameters(), *self.critic.parameters(), self.log_std]
        self.optimizer = torch.optim.Adam(self.parameters, lr=ppo.learning_rate, eps=1e-5)  # SB3's eps
        # the hover pin's second actor pass, on what the drone observes at rest (training/policy.py)
        self.pinned = torch.randn(1, obs_dim) if ppo.pin_hover else None
        self.pre_squash = self.actor[:-1]  # z: create_mlp with squash_output ends in its Tanh (shares the layers)
        n = ppo.rollout_size
        self.obs, self.actions = torch.randn(n, obs_dim), torch.randn(n, ACTIONS)
        self.old_log_prob, self.advantages, self.returns = torch.randn(n), torch.randn(n), torch.randn(n)
        self.update()  # warm-up: allocations, thread pool

    def update(self) -> None:
        ppo = self.ppo
        for _ in range(ppo.n_epochs):
            for batch in torch.randperm(ppo.rollout_size).split(ppo.batch_size):
                obs = self.obs[batch]  # gathered once for both networks, as SB3's buffer does
                # no argument checks, as the loop (training/ppo.py)
                dist = torch.distributions.Normal(self._mean(obs), self.log_std.exp(), validate_args=False)
                log_prob = dist.log_prob(self.actions[batch]).sum(dim=1)
                adv = self.advantages[batch]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                ratio = torch.exp(log_prob - self.old_log_prob[batch])
                clipped = torch.clamp(ratio, 1 - ppo.clip_range, 1 + ppo.clip_range)
                policy_loss = -torch.min(adv * ratio, adv * clipped).mean()
                value_loss = nn.functional.mse_loss(self.returns[batch], self.critic(obs).flatten())
                entropy = dist.entropy().sum(dim=1).mean()
                loss = policy_loss - ppo.ent_coef * entropy + ppo.vf_coef * value_loss
                self.optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(self.parameters, ppo.max_grad_norm)
                self.optimizer.step()

    def _mean(self, obs: torch.Tensor) -> torch.Tensor:
        """The actor's mean: tanh(z(o)), or pinned tanh(z(o) − z(o*)), z before the squash."""
        if self.pinned is None:
            return self.actor(obs)
        return torch.tanh(self.pre_squash(obs) - self.pre_squash(self.pinned))

    def seconds(self) -> float:
        """Wall-clock of one update."""
        start = time.perf_counter()
        self.update()
        return time.perf_counter() - start
