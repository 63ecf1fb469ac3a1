"""Hold the actor still while the critic learns a new stage's values.

A policy handed on to the next stage arrives with a critic fitted to the previous stage's
states. Its first advantages on the new domain are noise, and PPO acting on them wrecked
good policies within the first 250k steps (measured: Ω2 spec success 0.71 → 0.0). For the
first ``timesteps`` of such a stage, the actor's parameters (and its noise) are restored after
every update, so only the value function moves.
"""

from __future__ import annotations

import torch
from stable_baselines3.common.callbacks import BaseCallback

ACTOR_PREFIXES = ("mlp_extractor.policy_net.", "action_net.", "log_std")


class CriticWarmup(BaseCallback):
    def __init__(self, timesteps: int, already_done: int) -> None:
        super().__init__()
        self.timesteps, self.done = timesteps, already_done
        self._actor: dict[str, torch.Tensor] = {}

    def _actor_parameters(self) -> dict[str, torch.nn.Parameter]:
        return {n: p for n, p in self.model.policy.named_parameters() if n.startswith(ACTOR_PREFIXES)}

    def _on_training_start(self) -> None:
        self._actor = {n: p.detach().clone() for n, p in self._actor_parameters().items()}

    def _on_rollout_start(self) -> None:
        """Called after each update (and before the first rollout): undo the actor's change."""
        self._restore()

    def _on_training_end(self) -> None:
        """``learn`` ends with an update; undo it too if the warm-up is not over."""
        self._restore()

    def _restore(self) -> None:
        if self.done < self.timesteps:
            with torch.no_grad():
                for name, param in self._actor_parameters().items():
                    param.copy_(self._actor[name])

    def _on_step(self) -> bool:
        self.done += self.training_env.num_envs
        return True
