"""``quadcurr compare``: Table II over seeds from real training runs in MLflow."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from quadcurr.reports.collect import Collected
from quadcurr.reports.compare import (
    mean_ci,
    median_ci,
    mixed_commits,
    seed_markdown,
    seed_table,
    time_to_spec_markdown,
    time_to_spec_table,
)
from quadcurr.training import stage as stage_module
from quadcurr.training.runner import train


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "quadcurr.cli", *args], capture_output=True, text=True, timeout=300)


def test_mean_ci_is_the_student_t_interval() -> None:
    mean, half, n = mean_ci(pd.Series([1.0, 2.0, 3.0, None]))
    assert (mean, n) == (2.0, 3)
    assert half == pytest.approx(4.302653 * 1.0 / 3**0.5, rel=1e-6)  # t(0.975, 2) · s / √n
    assert mean_ci(pd.Series([5.0]))[0] == 5.0


def test_median_ci_counts_a_seed_that_never_met_the_spec_as_late() -> None:
    median, low, high = median_ci(pd.Series([3.0, 1.0, 2.0]))
    assert median == 2.0 and 1.0 <= low <= median <= high <= 3.0
    assert median_ci(pd.Series([3.0, 1.0, 2.0])) == (median, low, high)  # seeded
    assert median_ci(pd.Series([1.0, 2.0, 3.0, None]))[0] == 2.5  # [1, 2, 3, ∞]
    assert median_ci(pd.Series([1.0, None, None]))[0] == float("inf")  # most seeds never got there


def test_time_to_spec_table_takes_medians_over_seeds() -> None:
    runs = pd.DataFrame(
        {
            "curriculum": ["a", "a", "a", "b"],
            "samples_to_spec": [3e6, 1e6, None, 2e6],
            "wall_clock_to_spec_s": [180.0, 60.0, None, 120.0],
        }
    )
    t = time_to_spec_table(Collected(pd.DataFrame(), runs, pd.DataFrame())).set_index("curriculum")
    assert (t.loc["a", "seeds"], t.loc["a", "seeds_reaching_spec"]) == (3, 2)
    assert t.loc["a", "samples_to_spec_median"] == 3e6 and t.loc["b", "wall_clock_to_spec_s_median"] == 120.0
    assert "| a | 2 / 3 | 3.00 (1.00 – never) | 3.0 (1.0 – never) |" in time_to_spec_markdown(t.reset_index())


def test_seed_table_sums_each_runs_stages_and_shows_a_seed_that_never_met_the_spec() -> None:
    stages = pd.DataFrame(
        {
            "run_id": ["r1", "r1", "r2", "r3"],
            "timesteps": [1e6, 2e6, 4e6, 5e5],
            "wall_clock_s": [60.0, 120.0, 300.0, 30.0],
        }
    )
    runs = pd.DataFrame(
        {
            "run_id": ["r2", "r1", "r3"],
            "curriculum": ["b", "b", "a"],
            "seed": [1, 0, 0],
            "commit": ["778f100cf73838aae21bf9b7c356d760a76215e0", "778f100cf73838aae21bf9b7c356d760a76215e0-dirty", None],
            "samples_to_spec": [None, 2.5e6, 4e5],
            "wall_clock_to_spec_s": [None, 150.0, 24.0],
            "robust_success_rate": [0.5, 29 / 30, None],
        }
    )
    t = seed_table(Collected(stages, runs, pd.DataFrame()))
    assert list(zip(t["curriculum"], t["seed"])) == [("a", 0), ("b", 0), ("b", 1)]
    assert list(t["samples"]) == [5e5, 3e6, 4e6] and list(t["wall_clock_s"]) == [30.0, 180.0, 300.0]
    text = seed_markdown(t)
    assert "| b | 0 | 3.00 | 3.0 | 2.50 | 97 % | 778f100-dirty |" in text
    assert "| b | 1 | 4.00 | 5.0 | never | 50 % | 778f100 |" in text
    assert "| a | 0 | 0.50 | 0.5 | 0.40 | – | – |" in text
    assert mixed_commits(t) == (
        "the runs were trained at 3 commits: 778f100cf73838aae21bf9b7c356d760a76215e0, "
        "778f100cf73838aae21bf9b7c356d760a76215e0-dirty, unknown"
    )
    assert mixed_commits(t[t["curriculum"] == "b"].assign(commit="abc")) is None


def test_compare_tabulates_seeds_of_each_curriculum(tmp_path: Path) -> None:
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    for seed in (0, 1):
        result = cli(
            "train",
            "experiment=smoke",
            "progress=false",
            f"seed={seed}",
            f"mlflow.tracking_uri={uri}",
            f"hydra.run.dir={tmp_path}/run{seed}",
        )
        assert result.returncode == 0, result.stderr
    result = cli("compare", f"mlflow.tracking_uri={uri}", f"hydra.run.dir={tmp_path}/cmp")
    assert result.returncode == 0, result.stderr
    table = pd.read_csv(tmp_path / "cmp" / "table.csv")
    assert list(table["stage"]) == ["warmup", "omega1", "omega2", "omega3", "total"]
    total = table[table["stage"] == "total"].iloc[0]
    assert total["seeds"] == 2 and total["samples_mean"] == pytest.approx(4 * 4096, rel=0.5)
    assert 0.0 <= total["robust_success_rate_mean"] <= 1.0
    assert "| three_stage | total | 2 |" in (tmp_path / "cmp" / "table.md").read_text()
    assert "| three_stage | 0 / 2 | never (never – never) |" in (tmp_path / "cmp" / "table.md").read_text()  # no spec check
    successes = [
        json.loads((tmp_path / f"run{seed}" / "evaluation" / "metrics.json").read_text())["overall"]["success_rate"]
        for seed in (0, 1)
    ]
    assert total["robust_success_rate_mean"] == pytest.approx(sum(successes) / 2)
    assert total["seeds_meeting_spec"] == sum(s >= 0.95 for s in successes)
    seeds = pd.read_csv(tmp_path / "cmp" / "seeds.csv")
    assert list(seeds["seed"]) == [0, 1] and list(seeds["robust_success_rate"]) == pytest.approx(successes)
    assert seeds["commit"].nunique() == 1 and seeds["commit"][0] == (tmp_path / "run0" / "commit.txt").read_text().strip()
    assert "were trained at" not in result.stderr
    assert seeds["samples"].sum() == pytest.approx(2 * total["samples_mean"])
    assert "| three_stage | 1 |" in (tmp_path / "cmp" / "table.md").read_text()
    assert (tmp_path / "cmp" / "ecr.png").stat().st_size > 10_000

    nothing = cli("compare", f"mlflow.tracking_uri={uri}", "sweep=no-such-sweep", f"hydra.run.dir={tmp_path}/none")
    assert nothing.returncode == 1 and "nothing to compare" in nothing.stderr
    bad = cli("compare", f"mlflow.tracking_uri={uri}", "filter=\"tags.seed IN ('0', '1')\"", f"hydra.run.dir={tmp_path}/bad")
    assert bad.returncode != 0 and "compare.filter" in bad.stderr and "Traceback" not in bad.stderr


def test_compare_counts_a_stage_that_met_its_check_at_its_first_look(composer, tmp_path: Path, monkeypatch) -> None:
    """A stage whose starting policy already meets the spec stops at its first look, one
    vector step in; it must still log its samples (or compare averages that stage over fewer
    seeds), and a run in which no stage ran a rollout has no ECR to draw but still finishes."""
    uri = f"sqlite:///{tmp_path}/mlflow.db"
    every_check_met = {"eval/success_rate": 1.0, "eval/pos_error_m_median": 0.0}
    monkeypatch.setattr(stage_module, "spec_check", lambda plan, stage, policy: every_check_met)
    overrides = [
        "experiment=smoke",
        "progress=false",
        "evaluation.enabled=false",
        "budget.stop.spec={every: 2048, trials: 8, seconds: 2.0, success_rate: 0.98, keep_best: true}",
        f"mlflow.tracking_uri={uri}",
    ]
    summary = train(composer("train", overrides), tmp_path / "run", {"curriculum": "three_stage", "seed": "0"})
    n_envs = 32  # experiment=smoke's
    assert [(s["timesteps"], s["stop_reason"]) for s in summary["stages"]] == [(n_envs, "spec_reached")] * 4
    assert cli("compare", f"mlflow.tracking_uri={uri}", f"hydra.run.dir={tmp_path}/cmp").returncode == 0
    table = pd.read_csv(tmp_path / "cmp" / "table.csv").set_index("stage")
    for stage in ("warmup", "omega1", "omega2", "omega3"):
        assert table.loc[stage, "seeds"] == 1 and table.loc[stage, "samples_mean"] == n_envs, stage
    assert table.loc["total", "samples_mean"] == 4 * n_envs
