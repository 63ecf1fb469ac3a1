"""The specification's definitions (docs/specification.md §3), so every number in quadcurr means the same.

Position error ‖p − p_T‖; yaw error |wrap(ψ − ψ_T)|; settling time = the first time after
which both errors stay inside their tolerances until the end (∞ if never); steady-state
errors = means over the last second; a trial meets the spec when it settles in under 5 s and
|roll|, |pitch| stay within 15° after the first second.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quadcurr.configtools import check
from quadcurr.sim.rotations import wrap_angle


@dataclass(frozen=True)
class Spec:
    settling_s: float = 5.0
    position_m: float = 0.025
    yaw_deg: float = 2.0
    tilt_deg: float = 15.0
    tilt_after_s: float = 1.0
    steady_window_s: float = 1.0

    def __post_init__(self) -> None:
        for name in ("settling_s", "position_m", "yaw_deg", "tilt_deg", "steady_window_s"):
            check(getattr(self, name) > 0, name, f"must be positive, got {getattr(self, name)}")


def trial_metrics(t: np.ndarray, states: np.ndarray, targets: np.ndarray, spec: Spec = Spec()) -> dict[str, np.ndarray]:
    """Per-trial results for (N, T, 12) ``states`` sampled at times (T,) ``t``.

    ``targets`` is (N, 4) or (N, T, 4) (x, y, z, yaw rad), constant or per time step.
    """
    targets = np.asarray(targets, dtype=np.float64)
    if targets.ndim == 2:
        targets = np.broadcast_to(targets[:, None, :], (*states.shape[:2], 4))
    pos_err = np.linalg.norm(states[..., 0:3] - targets[..., 0:3], axis=-1)
    yaw_err = np.degrees(np.abs(wrap_angle(states[..., 5] - targets[..., 3])))
    inside = (pos_err < spec.position_m) & (yaw_err < spec.yaw_deg)
    n_steps = inside.shape[1]
    trailing = np.argmin(inside[:, ::-1], axis=1)  # length of the final all-inside run ...
    trailing[inside.all(axis=1)] = n_steps  # ... argmin gives 0 when every step is inside
    settled = trailing > 0
    settling = np.full(len(states), np.inf)
    settling[settled] = t[n_steps - trailing[settled]]
    steady = t >= t[-1] - spec.steady_window_s + 1e-9
    tilt = np.degrees(np.maximum(np.abs(states[..., 3]), np.abs(states[..., 4])))
    max_tilt = tilt[:, t >= spec.tilt_after_s].max(axis=1)
    return {
        "settling_time_s": settling,
        "pos_error_m": pos_err[:, steady].mean(axis=1),
        "yaw_error_deg": yaw_err[:, steady].mean(axis=1),
        "max_tilt_deg": max_tilt,
        "success": (settling < spec.settling_s) & (max_tilt <= spec.tilt_deg),
    }
