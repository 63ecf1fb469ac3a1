"""``load_policy``: a policy file, a stage checkpoint or a training run directory → a controller.

- ``policy.npz`` — the exported policy (written beside every stage's ``final.zip``);
- a stage checkpoint ``.zip`` — its actor tensors and the policy header stored in it
  (``controllers/checkpoint.py``; nothing in the file is executed);
- a stage folder — its ``policy.npz`` or ``final.zip``;
- a training run directory — the final policy its ``summary.json`` names;
- nothing or ``"crazyflie"`` — the real-Crazyflie policy shipped in the package
  (``make train``: ``experiment=crazyflie`` on ``cf21``, ``quadcurr/pretrained/crazyflie/``);
- ``"paper"`` — the paper's reproduction shipped beside it (``quadcurr train``'s default,
  ``three_stage`` on ``cf2x``, ``quadcurr/pretrained/paper/``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from quadcurr.controllers.checkpoint import PINNED_OBSERVATION, POLICY_TENSORS, read_metadata, read_tensors
from quadcurr.controllers.learned import LearnedPolicy, PolicyHeader, actor_layers, header_from
from quadcurr.errors import PolicyLoadError
from quadcurr.runfiles import FINAL, POLICY_FILE, PROGRESS_FILE, SUMMARY_FILE
from quadcurr.task.settings import TaskSettings
from quadcurr.vehicle import Vehicle

PRETRAINED = Path(__file__).resolve().parent.parent / "pretrained"
SHIPPED_BY_NAME = {name: PRETRAINED / name / POLICY_FILE for name in ("crazyflie", "paper")}  # what ships, by name
DEFAULT_POLICY = "crazyflie"  # what load_policy() gives


def header_for(task: TaskSettings, vehicle: Vehicle, activation: str, bounded_mean: bool, control_dt: float) -> PolicyHeader:
    return PolicyHeader(
        observation=task.observation,
        action=task.action,
        activation=activation,
        bounded_mean=bounded_mean,
        hover_rpm=vehicle.hover_rpm,
        max_rpm=vehicle.max_rpm,
        default_target=task.target.as_array(),
        control_dt=control_dt if task.observation.has_memory or task.action.observers is not None else None,
        gravity=vehicle.gravity if task.observation.disturbance_tau is not None else None,
        vehicle=vehicle,
    )


def policy_from_state_dict(state_dict: dict[str, Any], header: PolicyHeader) -> LearnedPolicy:
    """The deterministic actor of an SB3 policy's state dict; a hover-pinned one (its
    ``pinned_observation``) with the pin folded into the last bias."""
    weights, biases = actor_layers(state_dict)
    policy = LearnedPolicy(weights, biases, header)
    pinned = state_dict.get(PINNED_OBSERVATION)
    if pinned is None:
        return policy
    pinned = pinned.detach().cpu().numpy().reshape(-1)
    if pinned.shape != (header.observation.dim,):
        raise PolicyLoadError(f"its pinned observation has {pinned.size} values, the policy observes {header.observation.dim}")
    return policy.pinned_at(pinned)


def load_policy(path: str | Path | None = None) -> LearnedPolicy:
    """The controller stored at ``path`` (see the module docstring for what it may be)."""
    if path is None or (isinstance(path, str) and path in SHIPPED_BY_NAME and not Path(path).exists()):
        shipped = SHIPPED_BY_NAME[DEFAULT_POLICY if path is None else path]
        if not shipped.exists():
            raise PolicyLoadError(f"no policy shipped at {shipped}")
        return LearnedPolicy.load(shipped)
    path = Path(path)
    if not path.exists():
        raise PolicyLoadError(f"no policy at {path}")
    if path.is_dir():
        return load_policy(_policy_in_directory(path))
    if path.suffix == ".npz":
        return LearnedPolicy.load(path)
    if path.suffix == ".zip":
        header = header_from(read_metadata(path).policy_header, str(path))
        return policy_from_state_dict(read_tensors(path, POLICY_TENSORS), header)
    raise PolicyLoadError(f"{path}: expected a policy .npz, a checkpoint .zip or a run directory")


def _policy_in_directory(directory: Path) -> Path:
    summary = directory / SUMMARY_FILE
    if summary.exists():
        try:
            final = Path(json.loads(summary.read_text())["policy"])
        except (ValueError, KeyError, TypeError) as exc:
            raise PolicyLoadError(f"{summary} is corrupt or names no final policy ({exc})") from None
        stage_dir = directory / final.parent  # summary paths are relative to the run directory
        for candidate in (stage_dir / POLICY_FILE, stage_dir / final.name):
            if candidate.exists():
                return candidate
        raise PolicyLoadError(f"{directory}: the final policy {final} named in {SUMMARY_FILE} is missing")
    for name in (POLICY_FILE, FINAL):
        if (directory / name).exists():
            return directory / name
    if (directory / PROGRESS_FILE).exists():
        raise PolicyLoadError(f"{directory} is a training run that has not finished; pass one of its stage checkpoints")
    raise PolicyLoadError(f"{directory} holds no policy (no {SUMMARY_FILE}, {POLICY_FILE} or {FINAL})")
