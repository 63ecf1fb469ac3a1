"""``load_policy``: a policy file, a stage checkpoint or a training run directory → a controller.

- ``policy.npz`` — the exported policy (written beside every stage's ``final.zip``);
- an SB3 checkpoint ``.zip`` of a stage — converted with the settings in its run's
  ``config.yaml`` (the stage folder's parent);
- a stage folder — its ``policy.npz`` or ``final.zip``;
- a training run directory — the final policy its ``summary.json`` names;
- nothing — the policy shipped in the package.
"""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path
from typing import Any

from quadcurr.controllers.learned import LearnedPolicy, PolicyHeader, actor_layers
from quadcurr.errors import ConfigError, PolicyLoadError
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle

POLICY_FILE = "policy.npz"
SHIPPED_POLICY = Path(__file__).resolve().parent.parent / "pretrained" / POLICY_FILE


def header_for(task: TaskSettings, vehicle: Vehicle, activation: str, bounded_mean: bool) -> PolicyHeader:
    return PolicyHeader(
        observation=task.observation,
        action=task.action,
        activation=activation,
        bounded_mean=bounded_mean,
        hover_rpm=vehicle.hover_rpm,
        max_rpm=vehicle.max_rpm,
        default_target=task.target.as_array(),
    )


def policy_from_state_dict(state_dict: dict[str, Any], header: PolicyHeader) -> LearnedPolicy:
    weights, biases = actor_layers(state_dict)
    return LearnedPolicy(weights, biases, header)


def load_policy(path: str | Path | None = None) -> LearnedPolicy:
    """The controller stored at ``path`` (see the module docstring for what it may be)."""
    if path is None:
        if not SHIPPED_POLICY.exists():
            raise PolicyLoadError(f"no policy given and none shipped at {SHIPPED_POLICY}")
        return LearnedPolicy.load(SHIPPED_POLICY)
    path = Path(path)
    if not path.exists():
        raise PolicyLoadError(f"no policy at {path}")
    if path.is_dir():
        return load_policy(_policy_in_directory(path))
    if path.suffix == ".npz":
        return LearnedPolicy.load(path)
    if path.suffix == ".zip":
        return _from_checkpoint(path)
    raise PolicyLoadError(f"{path}: expected a policy .npz, a checkpoint .zip or a run directory")


def _policy_in_directory(directory: Path) -> Path:
    summary = directory / "summary.json"
    if summary.exists():
        try:
            final = Path(json.loads(summary.read_text())["policy"])
        except (ValueError, KeyError, TypeError) as exc:
            raise PolicyLoadError(f"{summary} is corrupt or names no final policy ({exc})") from None
        # The path is as training wrote it; a moved run directory still has the stage folder.
        for stage_dir in (final.parent, directory / final.parent.name):
            for candidate in (stage_dir / POLICY_FILE, stage_dir / final.name):
                if candidate.exists():
                    return candidate
        raise PolicyLoadError(f"{directory}: the final policy {final} named in summary.json is missing")
    for name in (POLICY_FILE, "final.zip"):
        if (directory / name).exists():
            return directory / name
    if (directory / "progress.json").exists():
        raise PolicyLoadError(f"{directory} is a training run that has not finished; pass one of its stage checkpoints")
    raise PolicyLoadError(f"{directory} holds no policy (no summary.json, {POLICY_FILE} or final.zip)")


def checkpoint_state_dict(path: Path) -> dict[str, Any]:
    """The policy network's tensors inside an SB3 checkpoint zip (no SB3 needed)."""
    import torch

    try:
        with zipfile.ZipFile(path) as archive:
            return torch.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu", weights_only=True)
    except (zipfile.BadZipFile, KeyError, RuntimeError, OSError) as exc:
        raise PolicyLoadError(f"{path} is not a readable Stable-Baselines3 checkpoint ({exc})") from None


def _from_checkpoint(path: Path) -> LearnedPolicy:
    """Convert an SB3 stage checkpoint, reading its stage's settings from the run's config."""
    from omegaconf import OmegaConf

    from quadcurr.training.curriculum import load_plan

    state_dict = checkpoint_state_dict(path)
    run_dir, stage_folder = path.parent.parent, path.parent.name
    config = run_dir / "config.yaml"
    if not config.exists():
        raise PolicyLoadError(f"{path}: no config.yaml in {run_dir} to say how the policy observes and acts")
    try:
        plan = load_plan(OmegaConf.load(config))
    except ConfigError as exc:
        raise PolicyLoadError(f"{config}: {exc}") from None
    folders = {f"{i + 1}_{stage.name}": stage for i, stage in enumerate(plan.stages)}
    if stage_folder not in folders:
        raise PolicyLoadError(f"{path}: folder {stage_folder} is not a stage of {config}")
    stage = folders[stage_folder]
    return policy_from_state_dict(state_dict, stage.policy_header(plan.vehicle))
