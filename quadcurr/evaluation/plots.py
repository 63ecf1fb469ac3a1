"""The paper's evaluation figures: 3D trajectories, the 12 states and the 4 RPMs over time."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from quadcurr.evaluation.rollout import Flights
from quadcurr.evaluation.scoring import STATE_COLUMNS
from quadcurr.sim.rotations import euler_to_matrix

UNITS = ["m"] * 3 + ["deg"] * 3 + ["m/s"] * 3 + ["rad/s"] * 3


def _group_colors(groups: list[str]) -> dict[str, tuple]:
    cmap = plt.get_cmap("tab10")
    return {g: cmap(i % 10) for i, g in enumerate(dict.fromkeys(groups))}


def _flight_groups(rows: pd.DataFrame, n: int) -> list[str]:
    first = rows.drop_duplicates("trial").set_index("trial")["group"]
    return [str(first.get(i, "")) for i in range(n)]


def trajectories_3d(flights: Flights, rows: pd.DataFrame, path: Path) -> None:
    """Each flight coloured by its group; at its start the body x (red) and z (blue) axes show
    the attitude and a black arrow the initial velocity (length ∝ speed); failures dashed."""
    groups = _flight_groups(rows, len(flights.states))
    colors = _group_colors(groups)
    failed = set(rows.loc[~rows["success"].astype(bool), "trial"])
    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    for i, s in enumerate(flights.states):
        ax.plot(s[:, 0], s[:, 1], s[:, 2], color=colors[groups[i]], lw=0.9, ls="--" if i in failed else "-")
        p0, axes = s[0, :3], euler_to_matrix(s[0, 3:6]) * 0.15
        ax.quiver(*p0, *axes[:, 0], color="red", lw=0.8)
        ax.quiver(*p0, *axes[:, 2], color="blue", lw=0.8)
        ax.quiver(*p0, *(0.3 * s[0, 6:9]), color="black", lw=0.8)
    targets = np.unique(flights.targets[:, :, :3].reshape(-1, 3), axis=0)
    ax.scatter(targets[:, 0], targets[:, 1], targets[:, 2], color="gold", edgecolor="k", s=60, marker="*", zorder=5)
    for g, c in colors.items():
        ax.plot([], [], color=c, label=g)
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _time_panels(
    flights: Flights,
    rows: pd.DataFrame,
    series: np.ndarray,
    labels: list[str],
    shape: tuple[int, int],
    refs: dict[int, np.ndarray],
    path: Path,
) -> None:
    """One panel per ``series[..., k]`` ((N, T, K)), every flight in its group's colour; up to
    20 reference curves per panel (``refs[k]``, (N, T)) dashed."""
    groups = _flight_groups(rows, len(series))
    colors = _group_colors(groups)
    fig, axes = plt.subplots(*shape, figsize=(4 * shape[1] + 1, 2 * shape[0] + 1), sharex=True, squeeze=False)
    for k, ax in enumerate(axes.flat):
        for i, values in enumerate(series[:, :, k]):
            ax.plot(flights.t, values, color=colors[groups[i]], lw=0.6, alpha=0.8)
        for ref in refs.get(k, np.empty((0, len(flights.t))))[:20]:
            ax.plot(flights.t, ref, color="k", ls="--", lw=0.6)
        ax.set_ylabel(labels[k])
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def states_over_time(flights: Flights, rows: pd.DataFrame, path: Path) -> None:
    """The 12 states of every flight over time (angles in degrees); the targets dashed."""
    scale = np.ones(12)
    scale[3:6] = np.degrees(1.0)
    refs = {k: flights.targets[:, :, k] for k in range(3)} | {5: np.degrees(flights.targets[:, :, 3])}
    labels = [f"{name} [{unit}]" for name, unit in zip(STATE_COLUMNS, UNITS)]
    _time_panels(flights, rows, flights.states * scale, labels, (4, 3), refs, path)


def rpms_over_time(flights: Flights, rows: pd.DataFrame, path: Path) -> None:
    _time_panels(flights, rows, flights.rpms, [f"motor {m} [RPM]" for m in range(4)], (4, 1), {}, path)


def inspection_3d(flights: Flights, rows: pd.DataFrame, path: Path) -> None:
    """The mission path with the heading (yaw) drawn every second, and each waypoint's pose."""
    s, dt = flights.states[0], flights.t[1] - flights.t[0]
    fig = plt.figure(figsize=(9, 7))
    ax = fig.add_subplot(projection="3d")
    ax.plot(s[:, 0], s[:, 1], s[:, 2], color="tab:blue", lw=1.0, label="flight")
    every = max(1, int(round(1.0 / dt)))
    for k in range(0, len(s), every):
        ax.quiver(*s[k, :3], 0.25 * np.cos(s[k, 5]), 0.25 * np.sin(s[k, 5]), 0, color="tab:blue", lw=0.7)
    for _, row in rows.iterrows():
        target = flights.targets[0, int(round(row["start_s"] / dt))]
        ok = bool(row["success"])
        ax.scatter(*target[:3], color="green" if ok else "red", s=40)
        ax.quiver(*target[:3], 0.4 * np.cos(target[3]), 0.4 * np.sin(target[3]), 0, color="green" if ok else "red", lw=1.5)
        ax.text(*target[:3], f" {row['group']}", fontsize=7)
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="inspection: heading every 1 s; waypoints green = met the spec")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def recovery(flights: Flights, rows: pd.DataFrame, path: Path) -> None:
    """Position error after each push, per impulse size."""
    groups = _flight_groups(rows, len(flights.states))
    colors = _group_colors(groups)
    error = np.linalg.norm(flights.states[:, :, :3] - flights.targets[:, :, :3], axis=2)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, e in enumerate(error):
        ax.plot(flights.t, e * 100, color=colors[groups[i]], lw=0.7)
    for g, c in colors.items():
        ax.plot([], [], color=c, label=g)
    ax.axhline(2.5, color="k", ls="--", lw=0.8)
    ax.set(xlabel="t [s]", ylabel="position error [cm]", yscale="log")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
