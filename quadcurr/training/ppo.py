"""Building Stable-Baselines3 PPO from :class:`PPOSettings`, and saving and re-loading it
safely: a learner is always built from the config, and a checkpoint only gives it tensors
and plain JSON (see ``controllers/checkpoint.py``)."""

from __future__ import annotations

import dataclasses
import json
import zipfile
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import VecEnv
from torch import nn

from quadcurr.atomicfiles import replacing
from quadcurr.controllers.checkpoint import (
    FORMAT_VERSION,
    METADATA,
    OPTIMIZER_TENSORS,
    PINNED_OBSERVATION,
    POLICY_TENSORS,
    read_metadata,
    read_tensors,
)
from quadcurr.controllers.learned import PolicyHeader
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import PolicyLoadError
from quadcurr.task.observation import ObservationSettings
from quadcurr.training.policy import BoundedMeanPolicy
from quadcurr.training.settings import PPOSettings
from quadcurr.training.widening import observed_columns, widen

ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}


class ArchiveState(Protocol):
    """What a checkpoint holds besides the learner to resume from: it writes itself into the
    checkpoint's zip (:class:`ResumeState` for a PPO stage)."""

    def write(self, archive: zipfile.ZipFile) -> None: ...


class CheckpointMismatch(PolicyLoadError):
    """A checkpoint's networks (or observation) differ from the ones the config asks for."""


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
    """A PPO learner from scratch: separate actor and critic MLPs (paper Table I). With
    ``s.pin_hover`` its actor commands hover where a drone at rest at the env's target is.

    It turns off PyTorch's argument checks of distributions for the process: they re-check
    every Gaussian's mean and scale, and every action's log-probability, at each policy
    call and minibatch, about a tenth of ``ppo=tuned``'s loop (docs/notes/ppo-loop-2026-12-18.md),
    while the policy's means and scales are finite by construction; the numbers are unchanged."""
    torch.distributions.Distribution.set_default_validate_args(False)
    policy_kwargs: dict[str, Any] = {
        "net_arch": {"pi": list(s.actor), "vf": list(s.critic)},
        "activation_fn": ACTIVATIONS[s.activation],
        "log_std_init": s.log_std_init,
    }
    if s.pin_hover:
        if not isinstance(env, QuadVecEnv):
            raise TypeError("a hover-pinned actor learns on a QuadVecEnv, which knows the target it hovers at")
        policy_kwargs["pinned_observation"] = [float(v) for v in env.task.at_rest_observation()]
    policy = BoundedMeanPolicy if s.bounded_mean else "MlpPolicy"
    model = PPO(policy, env, policy_kwargs=policy_kwargs, seed=seed, device="cpu", verbose=0, **_hyperparameters(s))
    return _bootstrap_in_env(model)


def load_ppo(path: Path, env: VecEnv, s: PPOSettings, seed: int, observation: ObservationSettings) -> PPO:
    """The learner saved at ``path`` — weights, optimizer state, step count — rebuilt from
    this stage's settings ``s`` on a new env; nothing stored in the file is executed. A
    checkpoint whose networks are not the ones ``s`` builds is refused, naming each setting
    that differs; one that observes less memory than ``observation`` is widened
    (:mod:`quadcurr.training.widening`)."""
    metadata = read_metadata(path)
    differ = s.network_differences(metadata.network)
    if differ:
        raise CheckpointMismatch(f"{path} was trained with other networks than these ppo settings ({'; '.join(differ)})")
    try:
        columns = observed_columns(path, metadata.policy_header, observation)
    except PolicyLoadError as exc:
        raise CheckpointMismatch(str(exc)) from None
    model = new_ppo(env, s, seed)
    try:
        policy_state, optimizer_state = read_tensors(path, POLICY_TENSORS), read_tensors(path, OPTIMIZER_TENSORS)
        if columns is not None:
            names = [name for name, _ in model.policy.named_parameters()]
            widen(policy_state, optimizer_state, names, columns, observation.dim)
        if PINNED_OBSERVATION in policy_state:  # o* as this stage observes it (a widened one too)
            policy_state[PINNED_OBSERVATION] = model.policy.pinned_observation.clone()
        model.policy.load_state_dict(policy_state)
        model.policy.optimizer.load_state_dict(optimizer_state)
    except (RuntimeError, ValueError, KeyError) as exc:
        raise CheckpointMismatch(f"{path} does not fit this stage's networks ({str(exc).splitlines()[0]})") from None
    model.num_timesteps = metadata.num_timesteps
    model.set_random_seed(seed)  # the stream a fresh learner of this seed would start from
    return model


def save_checkpoint(model: PPO, path: Path, s: PPOSettings, header: PolicyHeader, resume: ArchiveState | None = None) -> None:
    """``model`` as an SB3 zip plus ``quadcurr.json`` (step count, networks, policy header)
    and, for a checkpoint to resume from, the rest of the run's state (``resume``),
    replacing ``path`` in one step so a kill never leaves half a file."""
    metadata = {
        "format": FORMAT_VERSION,
        "num_timesteps": int(model.num_timesteps),
        "network": s.network,
        "policy_header": dataclasses.asdict(header),
    }
    with replacing(path) as tmp:
        model.save(tmp)
        with zipfile.ZipFile(tmp, "a") as archive:
            archive.writestr(METADATA, json.dumps(metadata, indent=2))
            if resume is not None:
                resume.write(archive)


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
