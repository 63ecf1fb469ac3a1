"""Checking what users hand a controller, so a bad state fails here and not deep in numpy."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from quadcurr.errors import ControllerInputError


def as_batch(values: np.ndarray | Sequence[float], width: int, name: str) -> tuple[np.ndarray, bool]:
    """``values`` as a (N, width) float array, and whether it was a single row."""
    array = np.asarray(values, dtype=np.float64)
    single = array.ndim == 1
    batch = array[None] if single else array
    if batch.ndim != 2 or batch.shape[1] != width:
        raise ControllerInputError(f"{name} must have shape ({width},) or (N, {width}), got {array.shape}")
    if not np.all(np.isfinite(batch)):
        raise ControllerInputError(f"{name} contains NaN or infinite values: {array.tolist()}")
    return batch, single


def batch_targets(targets: np.ndarray | Sequence[float], n: int) -> np.ndarray:
    """(N, 4) targets from one (4,) target or N of them."""
    batch, single = as_batch(targets, 4, "target (x, y, z, yaw)")
    if single or len(batch) == 1:
        return np.repeat(batch, n, axis=0)
    if len(batch) != n:
        raise ControllerInputError(f"got {len(batch)} targets for {n} states")
    return batch
