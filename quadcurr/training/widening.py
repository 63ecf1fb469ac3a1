"""A trained policy given more to observe: the memory parts a fine-tuning stage adds (an
integral, the previous action, a disturbance estimate) enter the actor's and the critic's
first layers as zero-weight columns, so the policy flies and values exactly as before and
training decides what the new inputs are worth. Removing or reordering parts is refused."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from quadcurr.controllers.learned import saved_observation
from quadcurr.errors import PolicyLoadError
from quadcurr.task.observation import ObservationSettings

FIRST_LAYERS = ("mlp_extractor.policy_net.0.weight", "mlp_extractor.value_net.0.weight")


def added_columns(saved: ObservationSettings, wanted: ObservationSettings) -> np.ndarray | None:
    """Where each of ``saved``'s inputs sits in ``wanted``'s observation; None when they are the
    same. A ``ValueError`` names what cannot be widened (another state kind, a part dropped)."""
    if saved.blocks == wanted.blocks:
        return None
    if saved.kind != wanted.kind:
        raise ValueError(f"it observes the {saved.kind} state, the stage the {wanted.kind} state")
    starts, offset = {}, 0
    for name, width in wanted.blocks:
        starts[name], offset = offset, offset + width
    dropped = [name for name, _ in saved.blocks if name not in starts]
    if dropped:
        raise ValueError(f"it observes {', '.join(dropped)}, which the stage does not")
    wanted_widths = dict(wanted.blocks)
    narrower = [name for name, width in saved.blocks if width > wanted_widths[name]]
    if narrower:  # a longer action history widens in at its old end; a shorter one would drop inputs
        raise ValueError(f"it observes more of {', '.join(narrower)} than the stage does")
    return np.concatenate([np.arange(starts[name], starts[name] + width) for name, width in saved.blocks])


def observed_columns(path: Path, policy_header: dict[str, Any], observation: ObservationSettings) -> np.ndarray | None:
    """:func:`added_columns` for the checkpoint at ``path`` (its ``policy_header``); a
    :class:`PolicyLoadError` when it cannot be widened to ``observation``."""
    try:
        saved = saved_observation(policy_header.get("observation"), f"{path}:observation")
        return added_columns(saved, observation)
    except ValueError as exc:  # ConfigError is one
        raise PolicyLoadError(f"{path} cannot be fine-tuned on this observation: {exc}") from None


def widen(
    policy_state: dict[str, Any], optimizer_state: dict[str, Any], parameter_names: list[str], columns: np.ndarray, width: int
) -> None:
    """Give the first layers and their Adam moments ``width`` inputs, the saved ones at
    ``columns`` and zeros elsewhere, in place. ``parameter_names``: the policy's parameters in
    the optimizer's order (``named_parameters``)."""
    import torch

    index = torch.as_tensor(columns)

    def wider(tensor: torch.Tensor) -> torch.Tensor:
        out = torch.zeros((tensor.shape[0], width), dtype=tensor.dtype)
        out[:, index] = tensor
        return out

    for name in FIRST_LAYERS:
        policy_state[name] = wider(policy_state[name])
        moments = optimizer_state["state"].get(parameter_names.index(name), {})
        for key in ("exp_avg", "exp_avg_sq"):
            if key in moments:
                moments[key] = wider(moments[key])
