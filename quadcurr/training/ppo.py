"""Building and re-loading Stable-Baselines3 PPO from :class:`PPOSettings`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.training.policy import BoundedMeanPolicy
from quadcurr.training.settings import PPOSettings

ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}


def _hyperparameters(s: PPOSettings) -> dict[str, Any]:
    return {
        "n_steps": s.n_steps,
        "batch_size": s.batch_size,
        "n_epochs": s.n_epochs,
        "learning_rate": s.learning_rate,
        "gamma": s.gamma,
        "gae_lambda": s.gae_lambda,
        "clip_range": s.clip_range,
        "ent_coef": s.ent_coef,
        "vf_coef": s.vf_coef,
        "max_grad_norm": s.max_grad_norm,
        "target_kl": s.target_kl,
    }


def new_ppo(env: VecEnv, s: PPOSettings, seed: int) -> PPO:
    """A PPO learner from scratch: separate actor and critic MLPs (paper Table I)."""
    policy_kwargs = {
        "net_arch": {"pi": list(s.actor), "vf": list(s.critic)},
        "activation_fn": ACTIVATIONS[s.activation],
        "log_std_init": s.log_std_init,
    }
    policy = BoundedMeanPolicy if s.bounded_mean else "MlpPolicy"
    model = PPO(policy, env, policy_kwargs=policy_kwargs, seed=seed, device="cpu", verbose=0, **_hyperparameters(s))
    return _bootstrap_in_env(model)


def load_ppo(path: Path, env: VecEnv, s: PPOSettings, seed: int) -> PPO:
    """The learner saved at ``path`` — weights, optimizer state, step count — on a new env,
    with this stage's PPO hyperparameters."""
    model = PPO.load(path, env=env, device="cpu", custom_objects=_hyperparameters(s))
    model.set_random_seed(seed)
    return _bootstrap_in_env(model)


def _bootstrap_in_env(model: PPO) -> PPO:
    """Let a :class:`QuadVecEnv` bootstrap truncated episodes with the critic, batched."""
    env = model.get_env()
    if isinstance(env, QuadVecEnv):

        def values(obs: np.ndarray) -> np.ndarray:
            with torch.no_grad():
                tensor = torch.as_tensor(obs, device=model.device)
                return model.policy.predict_values(tensor).cpu().numpy().reshape(-1)

        env.set_bootstrap(values, model.gamma)
    return model
