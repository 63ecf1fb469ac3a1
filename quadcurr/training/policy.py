"""SB3's MlpPolicy with the Gaussian mean squashed by tanh into the action range.

With an unbounded mean, PPO here pushes the mean of every motor far past the env's [−1, 1]
clip (to about ±3 within 1 M samples), after which the executed action no longer depends on
the sample and learning freezes. A tanh on the mean keeps it inside; exploration noise still
adds on top.
"""

from __future__ import annotations

from stable_baselines3.common.policies import ActorCriticPolicy
from torch import nn


class BoundedMeanPolicy(ActorCriticPolicy):
    def _build(self, lr_schedule) -> None:  # type: ignore[no-untyped-def]
        super()._build(lr_schedule)
        # Tanh has no parameters, so the optimizer _build made still holds every one of them.
        self.action_net = nn.Sequential(self.action_net, nn.Tanh())
