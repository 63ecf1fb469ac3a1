"""Reading a quadcurr learner checkpoint without running any code stored in it.

A checkpoint is a Stable-Baselines3 zip (``model.save``; SB3 can still load it) with one more
member, ``quadcurr.json``: the step count, the network settings the learner was built with and
the header of the policy it exports. SB3's own ``data`` member holds pickled objects, and
``PPO.load`` unpickles them, so a checkpoint from elsewhere could run code. quadcurr never
reads ``data``: it takes the JSON and the tensors (``torch.load(weights_only=True)``), and
builds the learner from the config.
"""

from __future__ import annotations

import io
import json
import pickle
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from quadcurr.errors import PolicyLoadError

METADATA = "quadcurr.json"
FORMAT_VERSION = 1
POLICY_TENSORS, OPTIMIZER_TENSORS = "policy.pth", "policy.optimizer.pth"
PINNED_OBSERVATION = "pinned_observation"  # in POLICY_TENSORS of a hover-pinned actor: where it hovers


@dataclass(frozen=True)
class CheckpointMetadata:
    num_timesteps: int
    network: dict[str, Any]  # actor, critic, activation, bounded_mean, pin_hover
    policy_header: dict[str, Any]  # as :class:`PolicyHeader` serialises


def read_metadata(path: Path) -> CheckpointMetadata:
    """The checkpoint's ``quadcurr.json``; a :class:`PolicyLoadError` when it is missing or wrong."""
    try:
        with zipfile.ZipFile(path) as archive:
            values = json.loads(archive.read(METADATA))
        if values.get("format") != FORMAT_VERSION:
            raise ValueError(f"unknown checkpoint format {values.get('format')!r}")
        steps = values["num_timesteps"]
        if isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
            raise ValueError(f"num_timesteps must be a non-negative integer, got {steps!r}")
        if not isinstance(values["network"], dict) or not isinstance(values["policy_header"], dict):
            raise ValueError("network and policy_header must be mappings")
        return CheckpointMetadata(steps, values["network"], values["policy_header"])
    except (OSError, zipfile.BadZipFile, KeyError, ValueError, TypeError, AttributeError) as exc:
        raise PolicyLoadError(f"{path} is not a quadcurr checkpoint ({_reason(exc)})") from None


def read_tensors(path: Path, member: str) -> dict[str, Any]:
    """A state dict stored in the checkpoint, loaded as tensors only (no pickled objects)."""
    import torch

    try:
        with zipfile.ZipFile(path) as archive:
            data = archive.read(member)
        return torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except (OSError, zipfile.BadZipFile, KeyError, RuntimeError, ValueError, pickle.UnpicklingError) as exc:
        raise PolicyLoadError(f"{path}: {member} is not a plain tensor file ({_reason(exc)})") from None


def _reason(exc: BaseException) -> str:
    """The first line of an exception's message: torch's refusals run to a page."""
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__
