"""Training runs as tables: one row per (run, stage), and each stage's ECR curve.

A training run is an MLflow parent run tagged ``curriculum`` and ``seed`` (and ``sweep``,
``trial`` in a sweep) with one child run
per stage (``stage``, ``stage_index``); evaluation runs (tag ``kind=evaluation``) are skipped.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import pandas as pd
from mlflow.exceptions import MlflowException

from quadcurr.errors import ConfigError


@dataclass(frozen=True)
class RunFilter:
    experiment: str = "quadcurr"
    sweep: str | None = None  # the ``sweep`` tag a multirun gives its jobs
    curricula: tuple[str, ...] = ()  # empty: all
    filter: str | None = None  # any extra MLflow search filter, e.g. "tags.seed = '1'"
    finished_only: bool = True
    # the rows of the tables: one per curriculum, or one per sweep trial (an Optuna search's
    # settings, each over its seeds), labelled "<curriculum> trial <k>"
    group_by: Literal["curriculum", "trial"] = "curriculum"


@dataclass
class Collected:
    stages: pd.DataFrame  # run_id, curriculum, seed, stage_index, stage, timesteps, wall_clock_s, final_ecr, end_step
    runs: pd.DataFrame  # run_id, curriculum, seed, sweep, robust_success_rate, samples_to_spec, wall_clock_to_spec_s
    ecr: pd.DataFrame  # run_id, curriculum, seed, stage, step (cumulative samples), ecr
    # run_id, curriculum, seed, step, difficulty (automatic curricula only)
    difficulty: pd.DataFrame = field(default_factory=pd.DataFrame)


def _search_filter(f: RunFilter) -> str:
    parts = ["tags.curriculum != ''"]
    if f.sweep:
        parts.append(f"tags.sweep = '{f.sweep}'")
    if f.finished_only:
        parts.append("attributes.status = 'FINISHED'")
    if f.filter:
        parts.append(f.filter)
    return " and ".join(parts)


def collect(client, f: RunFilter) -> Collected:  # type: ignore[no-untyped-def]
    """Everything ``compare`` needs from the runs ``f`` selects (empty frames when none)."""
    experiment = client.get_experiment_by_name(f.experiment)
    empty = Collected(pd.DataFrame(), pd.DataFrame(), pd.DataFrame())
    if experiment is None:
        return empty
    try:
        found = client.search_runs([experiment.experiment_id], _search_filter(f), max_results=5000)
    except MlflowException as exc:
        if not f.filter:
            raise
        reason = str(exc).splitlines()[0]
        raise ConfigError("compare.filter", f"MLflow cannot search with {f.filter!r}: {reason}") from None
    parents = [
        r
        for r in found
        if "mlflow.parentRunId" not in r.data.tags
        and r.data.tags.get("kind") != "evaluation"
        and (not f.curricula or r.data.tags.get("curriculum") in f.curricula)
    ]
    if not parents:
        return empty
    children = client.search_runs([experiment.experiment_id], "tags.stage != ''", max_results=50000)
    by_parent: dict[str, list] = {}
    for child in children:
        by_parent.setdefault(child.data.tags.get("mlflow.parentRunId", ""), []).append(child)
    stage_rows, run_rows, ecr_rows, difficulty_rows = [], [], [], []
    for parent in parents:
        tags = parent.data.tags
        label = tags["curriculum"] if f.group_by == "curriculum" else f"{tags['curriculum']} trial {tags.get('trial', '?')}"
        base = {"run_id": parent.info.run_id, "curriculum": label, "seed": int(tags.get("seed", -1))}
        run_rows.append(
            base
            | {
                "sweep": tags.get("sweep"),
                "commit": tags.get("git_commit"),
                "robust_success_rate": parent.data.metrics.get("robust/overall/success_rate"),
                "samples_to_spec": parent.data.metrics.get("samples_to_spec"),  # absent: never met
                "wall_clock_to_spec_s": parent.data.metrics.get("wall_clock_to_spec_s"),
            }
        )
        for child in sorted(by_parent.get(parent.info.run_id, []), key=lambda r: int(r.data.tags["stage_index"])):
            m, stage = child.data.metrics, child.data.tags["stage"]
            totals = parent.data.metrics  # a finished curriculum's stage totals; an unfinished one: the last rollout's
            history = client.get_metric_history(child.info.run_id, "ecr")
            stage_rows.append(
                base
                | {
                    "stage_index": int(child.data.tags["stage_index"]),
                    "stage": stage,
                    "timesteps": totals.get(f"{stage}/timesteps", m.get("stage_timesteps")),
                    "wall_clock_s": totals.get(f"{stage}/wall_clock_s", m.get("wall_clock_s")),
                    "final_ecr": m.get("final_ecr"),
                    "end_step": max((h.step for h in history), default=None),
                }
            )
            ecr_rows += [base | {"stage": stage, "step": h.step, "ecr": h.value} for h in history]
            if "difficulty" in m:
                difficulty_rows += [
                    base | {"step": h.step, "difficulty": h.value}
                    for h in client.get_metric_history(child.info.run_id, "difficulty")
                ]
    return Collected(pd.DataFrame(stage_rows), pd.DataFrame(run_rows), pd.DataFrame(ecr_rows), pd.DataFrame(difficulty_rows))
