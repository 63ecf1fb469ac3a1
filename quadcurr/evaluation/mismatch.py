"""Scoring under model mismatch: each trial's perturbation as columns of ``trials.csv``, the
success rate and steady-state error per bin of each perturbation in ``metrics.json``, and
the figure of both against every perturbation."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from quadcurr.evaluation.rollout import Flights, Mismatch

# What trials.csv records of each flight's perturbation; the binned ones are drawn.
BINNED = {
    "mass_scale": "mass × model",
    "thrust_scale_mean": "thrust coefficient × model (mean of motors)",
    "torque_scale_mean": "torque coefficient × model (mean of motors)",
    "inertia_scale_mean": "inertia × model (mean of axes)",
    "motor_tau_up_ms": "motor rise time constant [ms]",
    "motor_tau_down_ms": "motor fall time constant [ms]",
    "latency_ms": "latency [ms]",
    "force_mN": "external force [mN]",
}
BINS = 4


def perturbation_columns(mismatch: Mismatch, trials: pd.Series, physics_hz: int) -> pd.DataFrame:
    """One row per scored segment (flight index ``trials``) with its flight's perturbation."""
    p = mismatch.perturbation
    per_flight = pd.DataFrame(
        {
            "mass_scale": p.mass_scale,
            "thrust_scale_mean": p.thrust_scale.mean(axis=1),
            "thrust_scale_min": p.thrust_scale.min(axis=1),
            "thrust_scale_max": p.thrust_scale.max(axis=1),
            "torque_scale_mean": p.torque_scale.mean(axis=1),
            "inertia_scale_mean": p.inertia_scale.mean(axis=1),
            "motor_tau_up_ms": 1000 * p.motor_tau_up_s,
            "motor_tau_down_ms": 1000 * p.motor_tau_down_s,
            "latency_ms": 1000 * p.latency_steps / physics_hz,
            "force_mN": 1000 * np.linalg.norm(p.external_force_N, axis=1),
            "force_z_mN": 1000 * p.external_force_N[:, 2],
        }
    )
    return per_flight.iloc[trials.to_numpy()].reset_index(drop=True)


def perturbation_bins(rows: pd.DataFrame) -> dict[str, list[dict[str, Any]]]:
    """Per perturbation, ``BINS`` equal-width bins over the values flown: trials, success
    rate and mean steady-state position error in each."""
    out: dict[str, list[dict[str, Any]]] = {}
    for name in BINNED:
        values = rows[name].to_numpy()
        lo, hi = float(values.min()), float(values.max())
        edges = np.linspace(lo, hi, BINS + 1) if hi > lo else np.array([lo, hi])
        which = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, len(edges) - 2)
        out[name] = [
            {
                "from": float(edges[b]),
                "to": float(edges[b + 1]),
                "trials": int((which == b).sum()),
                "success_rate": float(rows["success"][which == b].mean()) if (which == b).any() else None,
                "pos_error_m_mean": float(rows["pos_error_m"][which == b].mean()) if (which == b).any() else None,
            }
            for b in range(len(edges) - 1)
        ]
    return out


def mismatch_figure(flights: Flights, rows: pd.DataFrame, path: Path) -> None:
    """Success rate (bars) and mean steady-state position error (line) per bin of every
    perturbation."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bins = perturbation_bins(rows)
    fig, axes = plt.subplots(2, 4, figsize=(16, 7), constrained_layout=True)
    for ax, (name, label) in zip(axes.flat, BINNED.items()):
        centres = [(b["from"] + b["to"]) / 2 for b in bins[name]]
        width = (bins[name][0]["to"] - bins[name][0]["from"]) * 0.8 or 1.0
        success = [np.nan if b["success_rate"] is None else 100 * b["success_rate"] for b in bins[name]]
        error = [np.nan if b["pos_error_m_mean"] is None else 1000 * b["pos_error_m_mean"] for b in bins[name]]
        ax.bar(centres, success, width=width, color="tab:green", alpha=0.6)
        ax.set_ylim(0, 105)
        ax.set_xlabel(label)
        ax.set_ylabel("meet the spec [%]")
        twin = ax.twinx()
        twin.plot(centres, error, "o-", color="tab:red")
        twin.set_ylabel("steady-state error [mm]", color="tab:red")
        twin.set_ylim(bottom=0)
    fig.suptitle(f"{len(rows)} trials, each with its own perturbation")
    fig.savefig(path, dpi=110)
    plt.close(fig)
