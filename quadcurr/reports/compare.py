"""The paper's Table II over seeds (mean ± 95 % CI), the time to spec (median and its 95 %
bootstrap CI), the per-seed lines behind both and the ECR curves of every curriculum."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from quadcurr.reports.collect import Collected

TOTAL = "total"
SPEC_SUCCESS = 0.95  # a seed "meets the spec" when ≥ 95 % of its robust trials do


def mean_ci(values: pd.Series) -> tuple[float, float, int]:
    """Mean, half-width of the 95 % Student-t confidence interval, and n (NaNs dropped)."""
    v = values.dropna().to_numpy(dtype=float)
    if len(v) == 0:
        return float("nan"), float("nan"), 0
    if len(v) == 1:
        return float(v[0]), float("nan"), 1
    half = stats.t.ppf(0.975, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v))
    return float(v.mean()), float(half), len(v)


def median_ci(values: pd.Series, resamples: int = 10_000) -> tuple[float, float, float]:
    """Median and 95 % percentile-bootstrap interval (seeded: the same table every time). A
    missing value is a seed that never got there: it counts as infinitely late, so the median
    is finite only while most seeds got there."""
    v = values.astype(float).fillna(np.inf).to_numpy()
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan")
    medians = np.median(np.random.default_rng(0).choice(v, size=(resamples, len(v))), axis=1)
    low, high = np.quantile(medians, [0.025, 0.975], method="inverted_cdf")
    return float(np.median(v)), float(low), float(high)


def time_to_spec_table(data: Collected) -> pd.DataFrame:
    """Per curriculum: how many seeds' target domain met the spec check, and the median
    samples and wall-clock until it first did."""
    rows = []
    for curriculum, runs in data.runs.groupby("curriculum", sort=True):
        row = {"curriculum": curriculum, "seeds": len(runs), "seeds_reaching_spec": int(runs["samples_to_spec"].notna().sum())}
        for name in ("samples_to_spec", "wall_clock_to_spec_s"):
            row[f"{name}_median"], row[f"{name}_ci_low"], row[f"{name}_ci_high"] = median_ci(runs[name])
        rows.append(row)
    return pd.DataFrame(rows)


def run_totals(stages: pd.DataFrame) -> pd.DataFrame:
    """Each run's samples and wall-clock summed over its stages, indexed by ``run_id``."""
    return stages.groupby("run_id").agg(samples=("timesteps", "sum"), wall_clock_s=("wall_clock_s", "sum"))


def seed_table(data: Collected) -> pd.DataFrame:
    """One row per run (a curriculum's seed): its total samples and wall-clock, when its target
    domain first met the spec check (NaN: never), its robust success and the commit it trained
    at — the lines behind each mean, so one seed's luck, or a run from other code, is visible."""
    columns = ["run_id", "curriculum", "seed", "commit", "samples_to_spec", "wall_clock_to_spec_s", "robust_success_rate"]
    runs = data.runs[columns].join(run_totals(data.stages), on="run_id")
    return runs.sort_values(["curriculum", "seed"]).reset_index(drop=True)


def mixed_commits(seeds: pd.DataFrame) -> str | None:
    """A warning when the runs compared were trained at more than one commit (a table over
    them compares code as well as curricula); None when they share one."""
    commits = sorted(seeds["commit"].fillna("unknown").unique())
    return None if len(commits) <= 1 else f"the runs were trained at {len(commits)} commits: {', '.join(commits)}"


def seed_markdown(t: pd.DataFrame) -> str:
    """The per-seed lines as Markdown: samples in millions, wall-clock in minutes."""
    lines = [
        "| curriculum | seed | samples [M] | wall-clock [min] | samples to spec [M] | robust success | commit |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in t.itertuples():
        to_spec = "never" if pd.isna(r.samples_to_spec) else f"{r.samples_to_spec / 1e6:.2f}"
        success = "–" if pd.isna(r.robust_success_rate) else f"{r.robust_success_rate * 100:.0f} %"
        commit = "–" if pd.isna(r.commit) else str(r.commit)[:7] + ("-dirty" if str(r.commit).endswith("-dirty") else "")
        lines.append(
            f"| {r.curriculum} | {r.seed} | {r.samples / 1e6:.2f} | {r.wall_clock_s / 60:.1f} | {to_spec} | {success} | {commit} |"
        )
    return "\n".join(lines) + "\n"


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
        per_run = run_totals(stages)
        last = stages.sort_values("stage_index").groupby("run_id").tail(1).set_index("run_id")["final_ecr"]
        total = _row(curriculum, TOTAL, per_run["samples"], per_run["wall_clock_s"], last, runs["robust_success_rate"])
        total["seeds_meeting_spec"] = int((runs["robust_success_rate"] >= SPEC_SUCCESS).sum())
        rows.append(total)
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
        "| curriculum | stage | seeds | samples [M] | wall-clock [min] | final ECR | robust success | seeds ≥ 95 % |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in t.itertuples():
        lines.append(
            f"| {r.curriculum} | {r.stage} | {r.seeds} | {_pm(r.samples_mean / 1e6, r.samples_ci95 / 1e6, '.2f')} "
            f"| {_pm(r.wall_clock_s_mean / 60, r.wall_clock_s_ci95 / 60, '.1f')} | {_pm(r.final_ecr_mean, r.final_ecr_ci95, '.0f')} "
            f"| {_pm(r.robust_success_rate_mean * 100, r.robust_success_rate_ci95 * 100, '.0f')}{'' if np.isnan(r.robust_success_rate_mean) else ' %'} "
            f"| {'' if r.stage != TOTAL else f'{int(r.seeds_meeting_spec)} / {r.seeds}'} |"
        )
    return "\n".join(lines) + "\n"


def _median(median: float, low: float, high: float, scale: float, fmt: str) -> str:
    def show(v: float) -> str:
        return "never" if np.isinf(v) else format(v / scale, fmt)

    return "–" if np.isnan(median) else f"{show(median)} ({show(low)} – {show(high)})"


def time_to_spec_markdown(t: pd.DataFrame) -> str:
    """Samples (millions) and wall-clock (minutes) until the target domain met the spec check."""
    lines = [
        "| curriculum | seeds meeting the spec check | samples to spec [M], median (95 % CI) | wall-clock to spec [min], median (95 % CI) |",
        "|---|---|---|---|",
    ]
    for r in t.itertuples():
        samples = _median(r.samples_to_spec_median, r.samples_to_spec_ci_low, r.samples_to_spec_ci_high, 1e6, ".2f")
        wall = _median(r.wall_clock_to_spec_s_median, r.wall_clock_to_spec_s_ci_low, r.wall_clock_to_spec_s_ci_high, 60, ".1f")
        lines.append(f"| {r.curriculum} | {r.seeds_reaching_spec} / {r.seeds} | {samples} | {wall} |")
    return "\n".join(lines) + "\n"


def ecr_figure(data: Collected, path: Path, points: int = 200) -> None:
    """ECR against cumulative samples: every run thin, the mean over seeds bold (band: 95 % CI)
    where all seeds have data, each run's stage ends as dotted lines, one colour a curriculum."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 5))
    cmap = plt.get_cmap("tab10")
    for i, (curriculum, curves) in enumerate(data.ecr.groupby("curriculum", sort=True)):
        color = cmap(i % 10)
        runs = [c.sort_values("step") for _, c in curves.groupby("run_id")]
        for run in runs:
            ax.plot(run["step"] / 1e6, run["ecr"], color=color, lw=0.6, alpha=0.35)
        grid = np.linspace(0, min(r["step"].max() for r in runs), points)
        per_run = np.array([np.interp(grid, r["step"], r["ecr"]) for r in runs])
        mean = per_run.mean(axis=0)
        ax.plot(grid / 1e6, mean, color=color, lw=1.8, label=f"{curriculum} (n={len(runs)})")
        if len(runs) > 1:
            half = stats.t.ppf(0.975, len(runs) - 1) * per_run.std(axis=0, ddof=1) / np.sqrt(len(runs))
            ax.fill_between(grid / 1e6, mean - half, mean + half, color=color, alpha=0.15)
        ends = data.stages.loc[data.stages["curriculum"] == curriculum, "end_step"].dropna()
        for end in ends:
            ax.axvline(end / 1e6, color=color, ls=":", lw=0.8, alpha=0.5)
    ax.set(xlabel="samples [M]", ylabel="ECR (mean episode return)", title="ECR per curriculum; dotted: each run's stage ends")
    ax.legend(loc="upper left")
    if not data.difficulty.empty:  # automatic curricula: their difficulty on a second axis
        twin = ax.twinx()
        curricula = sorted(data.ecr["curriculum"].unique())
        for (curriculum, _), run in data.difficulty.groupby(["curriculum", "run_id"]):
            color = cmap(curricula.index(curriculum) % 10) if curriculum in curricula else "k"
            run = run.sort_values("step")
            twin.step(run["step"] / 1e6, run["difficulty"], where="post", color=color, ls="--", lw=1.0, alpha=0.8)
        twin.set(ylabel="difficulty (dashed)", ylim=(-0.02, 1.05))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
