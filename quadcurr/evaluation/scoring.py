"""Scoring flights segment by segment, and summarising the scores per group and overall."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from quadcurr.evaluation.metrics import Spec, trial_metrics
from quadcurr.evaluation.rollout import Flights
from quadcurr.evaluation.scenarios import Segment

STATE_COLUMNS = ["x", "y", "z", "roll", "pitch", "yaw", "vx", "vy", "vz", "wx", "wy", "wz"]
INITIAL_COLUMNS = [f"{name}0" for name in STATE_COLUMNS]  # SI: m, rad, m/s, rad/s
RESULT_COLUMNS = ["settling_time_s", "pos_error_m", "yaw_error_deg", "max_tilt_deg", "success"]


def score_segments(flights: Flights, segments: list[Segment], spec: Spec = Spec()) -> pd.DataFrame:
    """One row per segment: its group, flight, state at its start, and the docs/specification.md §3 results
    with times measured from the segment's start."""
    rows = []
    for seg in segments:
        span = slice(seg.first, seg.last + 1)
        t = flights.t[span] - flights.t[seg.first]
        result = trial_metrics(
            t, flights.states[seg.trial : seg.trial + 1, span], flights.targets[seg.trial : seg.trial + 1, span], spec
        )
        row: dict[str, Any] = {"group": seg.group, "trial": seg.trial, "start_s": float(flights.t[seg.first])}
        row |= dict(zip(INITIAL_COLUMNS, flights.states[seg.trial, seg.first].tolist()))
        row |= {name: result[name][0].item() for name in RESULT_COLUMNS}
        rows.append(row)
    return pd.DataFrame(rows)


def summarize(rows: pd.DataFrame) -> dict[str, Any]:
    """Success rate and error statistics of ``rows``. Settling-time statistics cover the
    segments that settled (``settled_rate`` says how many); the others never did (∞)."""
    settled = rows["settling_time_s"][np.isfinite(rows["settling_time_s"])]

    def stat(values: pd.Series, how: str) -> float | None:
        return float(getattr(values, how)()) if len(values) else None

    return {
        "trials": len(rows),
        "success_rate": float(rows["success"].mean()),
        "settled_rate": float(len(settled) / len(rows)),
        "settling_time_s_mean": stat(settled, "mean"),
        "settling_time_s_max": stat(settled, "max"),
        "pos_error_m_mean": float(rows["pos_error_m"].mean()),
        "pos_error_m_max": float(rows["pos_error_m"].max()),
        "yaw_error_deg_mean": float(rows["yaw_error_deg"].mean()),
        "yaw_error_deg_max": float(rows["yaw_error_deg"].max()),
        "max_tilt_deg": float(rows["max_tilt_deg"].max()),
    }


def summarize_groups(rows: pd.DataFrame) -> dict[str, dict[str, Any]]:
    """:func:`summarize` per group, in the order the groups first appear."""
    return {str(g): summarize(rows[rows["group"] == g]) for g in dict.fromkeys(rows["group"])}
