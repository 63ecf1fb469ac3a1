"""SB3's MlpPolicy with the Gaussian mean squashed by tanh into the action range, optionally
pinned to hover at the target.

With an unbounded mean, PPO here pushes the mean of every motor far past the env's [−1, 1]
clip (to about ±3 within 1 M samples), after which the executed action no longer depends on
the sample and learning freezes. A tanh on the mean keeps it inside; exploration noise still
adds on top.

Pinned (``ppo.pin_hover``): the mean is tanh(z(o) − z(o*)), z the actor's last linear layer
and o* what the drone observes at rest at its target, so the actor commands exactly hover
there, whatever training does to the weights. Without it the hover point is wherever the
network's outputs happen to balance the weight, and it drifts by centimetres while training
spends its samples on far starts (docs/notes/auto-curriculum-2026-12-17.md). For a deployed actor
the pin folds into the last bias (``controllers/loading.py``): b − z(o*).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from stable_baselines3.common.distributions import DiagGaussianDistribution, Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn

from quadcurr.controllers.checkpoint import PINNED_OBSERVATION


class BoundedMeanPolicy(ActorCriticPolicy):
    def __init__(self, *args: Any, pinned_observation: Sequence[float] | None = None, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.pinned = pinned_observation is not None
        if self.pinned:
            self.register_buffer(PINNED_OBSERVATION, torch.as_tensor([pinned_observation], dtype=torch.float32))

    def _build(self, lr_schedule) -> None:  # type: ignore[no-untyped-def]
        super()._build(lr_schedule)
        # Tanh has no parameters, so the optimizer _build made still holds every one of them.
        self.action_net = nn.Sequential(self.action_net, nn.Tanh())

    def _get_action_dist_from_latent(self, latent_pi: torch.Tensor) -> Distribution:
        if not self.pinned:
            return super()._get_action_dist_from_latent(latent_pi)
        assert isinstance(self.action_dist, DiagGaussianDistribution)
        linear = self.action_net[0]
        pinned_latent = self.mlp_extractor.forward_actor(self.pi_features_extractor(self.pinned_observation))
        mean = torch.tanh(linear(latent_pi) - linear(pinned_latent))
        return self.action_dist.proba_distribution(mean, self.log_std)
