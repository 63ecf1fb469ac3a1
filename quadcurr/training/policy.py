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

Asymmetric (``actor_inputs``): the actor sees the observation's first ``actor_inputs``
columns, what a deployed policy observes; the critic all of them, with what the env appends
for it alone (``envs/vec_env.py``: each drone's dynamics). Only the critic's first layer is
wider, so the actor's parameters, and what ships, are those of a plain policy.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.distributions import DiagGaussianDistribution, Distribution
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, FlattenExtractor, MlpExtractor
from torch import nn

from quadcurr.controllers.checkpoint import PINNED_OBSERVATION


class ActorInputs(BaseFeaturesExtractor):
    """The first ``columns`` of an observation: what the actor of an asymmetric policy sees."""

    def __init__(self, observation_space: gym.spaces.Box, columns: int) -> None:
        super().__init__(observation_space, columns)
        self.columns = columns

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return observations[:, : self.columns]


class BoundedMeanPolicy(ActorCriticPolicy):
    def __init__(
        self,
        *args: Any,
        pinned_observation: Sequence[float] | None = None,
        actor_inputs: int | None = None,
        **kwargs: Any,
    ) -> None:
        if actor_inputs is not None:
            kwargs |= {
                "features_extractor_class": ActorInputs,
                "features_extractor_kwargs": {"columns": actor_inputs},
                "share_features_extractor": False,
            }
        super().__init__(*args, **kwargs)
        self.pinned = pinned_observation is not None
        if self.pinned:
            self.register_buffer(PINNED_OBSERVATION, torch.as_tensor([pinned_observation], dtype=torch.float32))

    def _build_mlp_extractor(self) -> None:
        super()._build_mlp_extractor()
        if self.share_features_extractor:
            return
        # The critic takes the whole observation: its own extractor and a first layer that wide.
        self.vf_features_extractor = FlattenExtractor(self.observation_space)
        critic = MlpExtractor(self.vf_features_extractor.features_dim, self.net_arch, self.activation_fn, self.device)
        self.mlp_extractor.value_net = critic.value_net

    def _build(self, lr_schedule) -> None:  # type: ignore[no-untyped-def]
        super()._build(lr_schedule)
        # Tanh has no parameters, so the optimizer _build made still holds every one of them.
        self.action_net = nn.Sequential(self.action_net, nn.Tanh())
        if not self.share_features_extractor:
            # What only the critic is told starts with zero weights: on the model every drone
            # tells the same, so those weights would keep their random start until a stage
            # spreads the dynamics and then swing every value (and every bootstrapped
            # truncation) at once; from zero the critic learns what they are worth.
            with torch.no_grad():
                self.mlp_extractor.value_net[0].weight[:, self.pi_features_extractor.features_dim :] = 0.0

    def _get_action_dist_from_latent(self, latent_pi: torch.Tensor) -> Distribution:
        if not self.pinned:
            return super()._get_action_dist_from_latent(latent_pi)
        assert isinstance(self.action_dist, DiagGaussianDistribution)
        linear = self.action_net[0]
        pinned_latent = self.mlp_extractor.forward_actor(self.pi_features_extractor(self.pinned_observation))
        mean = torch.tanh(linear(latent_pi) - linear(pinned_latent))
        return self.action_dist.proba_distribution(mean, self.log_std)
