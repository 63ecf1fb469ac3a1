"""The paper's Table II over seeds (mean ± 95 % CI) and the ECR curves of every curriculum."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from quadcurr.reports.collect import Collected

TOTAL = "total"


def mean_ci(values: pd.Series) -> tuple[float, float, int]:
    """Mean, half-width of the 95 % Student-t confidence interval, and n (NaNs dropped)."""
    v = values.dropna().to_numpy(dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan"), 0
    if len(v) == 1:
        return float(v[0]), float("nan"), 1
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v))
    return float(v.mean()), float(half), len(v)


def table(data: Collected) -> pd.DataFrame:
    """One row per curriculum and stage plus a ``total`` row per curriculum: samples,
    wall-clock, final ECR and (total rows) robust success rate, each as mean and CI."""
    rows = []
    for curriculum, stages in data.stages.groupby("curriculum", sort=True):
        runs = data.runs[data.runs["curriculum"] == curriculum]
        order = stages.sort_values("stage_index")["stage"].drop_duplicates()
        for stage in order:
            s = stages[stages["stage"] == stage]
            rows.append(_row(curriculum, stage, s["timesteps"], s["wall_clock_s"], s["final_ecr"], None))
        per_run = stages.groupby("run_id").agg(timesteps=("timesteps", "sum"), wall_clock_s=("wall_clock_s", "sum"))
        last = stages.sort_values("stage_index").groupby("run_id").tail(1).set_index("run_id")["final_ecr"]
        rows.append(_row(curriculum, TOTAL, per_run["timesteps"], per_run["wall_clock_s"], last, runs["robust_success_rate"]))
    return pd.DataFrame(rows)


def _row(curriculum: str, stage: str, samples: pd.Series, wall: pd.Series, ecr: pd.Series, success: pd.Series | None) -> dict:
    row: dict = {"curriculum": curriculum, "stage": stage}
    for name, values in (("samples", samples), ("wall_clock_s", wall), ("final_ecr", ecr), ("robust_success_rate", success)):
        mean, half, n = mean_ci(values) if values is not None else (float("nan"), float("nan"), 0)
        row[f"{name}_mean"], row[f"{name}_ci95"] = mean, half
        if name == "samples":
            row["seeds"] = n
    return row


def _pm(mean: float, half: float, fmt: str) -> str:
    if np.isnan(mean):
        return "–"
    return format(mean, fmt) if np.isnan(half) else f"{format(mean, fmt)} ± {format(half, fmt)}"


def markdown(t: pd.DataFrame) -> str:
    """Table II as Markdown: samples in millions, wall-clock in minutes."""
    lines = [
        "| curriculum | stage | seeds | samples [M] | wall-clock [min] | final ECR | robust success |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in t.itertuples():
        lines.append(
            f"| {r.curriculum} | {r.stage} | {r.seeds} | {_pm(r.samples_mean / 1e6, r.samples_ci95 / 1e6, '.2f')} "
            f"| {_pm(r.wall_clock_s_mean / 60, r.wall_clock_s_ci95 / 60, '.1f')} | {_pm(r.final_ecr_mean, r.final_ecr_ci95, '.0f')} "
            f"| {_pm(r.robust_success_rate_mean * 100, r.robust_success_rate_ci95 * 100, '.0f')}{'' if np.isnan(r.robust_success_rate_mean) else ' %'} |"
        )
    return "\n".join(lines) + "\n"


def ecr_figure(data: Collected, path: Path, points: int = 200) -> None:
    """Mean ECR vs cumulative samples per curriculum (band: 95 % CI over seeds), with the
    mean stage boundaries as dotted lines in the curriculum's colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 5))
    cmap = plt.get_cmap("tab10")
    for i, (curriculum, curves) in enumerate(data.ecr.groupby("curriculum", sort=True)):
        color = cmap(i % 10)
        grid = np.linspace(0, curves.groupby("run_id")["step"].max().min(), points)
        per_run = np.array([np.interp(grid, c["step"], c["ecr"]) for _, c in curves.sort_values("step").groupby("run_id")])
        mean = per_run.mean(axis=0)
        ax.plot(grid / 1e6, mean, color=color, label=f"{curriculum} (n={len(per_run)})")
        if len(per_run) > 1:
            half = stats.t.ppf(0.975, len(per_run) - 1) * per_run.std(axis=0, ddof=1) / np.sqrt(len(per_run))
            ax.fill_between(grid / 1e6, mean - half, mean + half, color=color, alpha=0.2)
        stages = data.stages[data.stages["curriculum"] == curriculum]
        for _, ends in stages.groupby("stage_index")["end_step"]:
            ax.axvline(ends.mean() / 1e6, color=color, ls=":", lw=1)
    ax.set(xlabel="samples [M]", ylabel="ECR (mean episode return)", title="ECR per curriculum; dotted: stage ends")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
