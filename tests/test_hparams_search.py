"""Hyperparameter search with Hydra's Optuna sweeper: several seeds per trial, the median as the
objective, the study recorded beside the MLflow runs and resumable."""

from __future__ import annotations

import functools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import optuna
import pandas as pd
import pytest
import yaml
from sweep_runs import parent_runs, smoke_sweep

from quadcurr.study import RecordedStudyStorage, read_trials
from quadcurr.training.objective import run_value, trial_value

median_samples = functools.partial(trial_value, metric="samples_to_spec", aggregate="median")
SEARCH_SPACE = {"ppo.n_epochs", "ppo.learning_rate", "ppo.ent_coef", "ppo.clip_range"}


def search(tmp_path: Path, n_trials: int) -> subprocess.CompletedProcess:
    return smoke_sweep(
        tmp_path,
        "hparams_search=ppo_fast_at_budget",
        "curriculum=one_stage",  # one stage a seed: the search, not the curriculum, is under test
        "ppo.batch_size=1024",  # fixed: the smoke budget's rollout holds 2048 samples
        f"hydra.sweeper.n_trials={n_trials}",
        f"hydra.sweeper.storage.path={tmp_path}/study.json",
    )


def test_a_smoke_search_trains_every_trial_on_three_seeds_and_records_the_study(tmp_path: Path) -> None:
    result = search(tmp_path, n_trials=2)
    assert result.returncode == 0, result.stderr[-3000:]
    trials = read_trials(str(tmp_path / "study.json"))  # a path as text, as the README reads it
    assert [t["number"] for t in trials] == [0, 1]
    assert {t["state"] for t in trials} == {"COMPLETE"}
    assert all(set(t["params"]) == SEARCH_SPACE for t in trials)
    assert len({t["params"]["ppo.learning_rate"] for t in trials}) == 2  # the sampler proposed, not one fixed setting

    parents = parent_runs(tmp_path)
    assert sorted((r.data.tags["trial"], r.data.tags["seed"]) for r in parents) == [
        (str(t), str(s)) for t in range(2) for s in range(3)
    ]
    assert {r.data.tags["sweep"] for r in parents} == {"sweep"}
    for trial in trials:
        record = json.loads((tmp_path / "sweep" / f"trial{trial['number']}" / "objective.json").read_text())
        runs = {r.data.tags["seed"]: r for r in parents if r.data.tags["trial"] == str(trial["number"])}
        # every seed trained with the trial's parameters, and its value is the run's own result
        for seed, run in runs.items():
            assert float(run.data.params["ppo.learning_rate"]) == pytest.approx(trial["params"]["ppo.learning_rate"])
            summary = json.loads((tmp_path / "sweep" / f"trial{trial['number']}" / f"seed{seed}" / "summary.json").read_text())
            assert record["seeds"][seed] == run_value(summary, "final_success") == run.data.metrics["robust/overall/success_rate"]
        assert record["value"] == trial["value"] == float(np.median(list(record["seeds"].values())))
    best = yaml.safe_load((tmp_path / "sweep" / "optimization_results.yaml").read_text())
    assert best["best_value"] == max(t["value"] for t in trials)

    # quadcurr compare tabulates the search a row per trial, each over its three seeds
    compared = subprocess.run(
        [
            sys.executable,
            "-m",
            "quadcurr.cli",
            "compare",
            "sweep=sweep",
            "group_by=trial",
            f"mlflow.tracking_uri=sqlite:///{tmp_path}/mlflow.db",
            f"hydra.run.dir={tmp_path}/compare",
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert compared.returncode == 0, compared.stderr[-3000:]
    per_trial = pd.read_csv(tmp_path / "compare" / "time_to_spec.csv")
    assert per_trial["curriculum"].tolist() == ["one_stage trial 0", "one_stage trial 1"]
    assert per_trial["seeds"].tolist() == [3, 3]

    # the same command again goes on with the recorded study
    result = search(tmp_path, n_trials=1)
    assert result.returncode == 0, result.stderr[-3000:]
    again = read_trials(tmp_path / "study.json")
    assert [t["number"] for t in again] == [0, 1, 2]
    assert again[:2] == trials


def toy_objective(trial: optuna.Trial) -> float:
    x = trial.suggest_float("lr", 1e-4, 1e-2, log=True)
    return math.inf if trial.suggest_categorical("n", [3, 5]) == 5 else x


def test_the_recorded_study_comes_back_with_its_values_and_distributions(tmp_path: Path) -> None:
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    path = tmp_path / "study.json"
    first = optuna.create_study(
        study_name="s", storage=RecordedStudyStorage(str(path)), sampler=optuna.samplers.RandomSampler(seed=0)
    )
    first.optimize(toy_objective, n_trials=8)
    assert any(math.isinf(t.value) for t in first.trials)  # +inf survives JSON ("inf")
    second = optuna.create_study(
        study_name="s", storage=RecordedStudyStorage(str(path)), sampler=optuna.samplers.RandomSampler(seed=1)
    )
    assert [(t.params, t.value, t.distributions) for t in second.trials] == [
        (t.params, t.value, t.distributions) for t in first.trials
    ]
    assert second.best_trial.params == first.best_trial.params
    other = optuna.create_study(study_name="other", storage=RecordedStudyStorage(str(path)))
    assert other.trials == []  # a study of another name starts empty
    with pytest.raises(ValueError, match="name one"):
        read_trials(path)  # the file now holds two studies


def test_a_trial_still_running_when_its_sweep_stopped_is_not_brought_back(tmp_path: Path) -> None:
    path = tmp_path / "study.json"
    study = optuna.create_study(study_name="s", storage=RecordedStudyStorage(str(path)))
    study.optimize(toy_objective, n_trials=2)
    study.ask()  # asked, never told: the sweep was killed during this trial
    assert [t["state"] for t in read_trials(path)] == ["COMPLETE", "COMPLETE", "RUNNING"]
    resumed = optuna.create_study(study_name="s", storage=RecordedStudyStorage(str(path)))
    assert len(resumed.trials) == 2


def test_the_objective_over_seeds_is_the_median_and_never_is_worst() -> None:
    never = {"time_to_spec": None}
    assert run_value(never, "samples_to_spec") == math.inf
    assert run_value({"time_to_spec": {"samples": 5e6, "wall_clock_s": 100.0}}, "samples_to_spec") == 5e6
    assert median_samples([4e6, math.inf, 6e6]) == 6e6  # one seed's failure does not decide the trial
    assert median_samples([4e6, math.inf, math.inf]) == math.inf  # most failing does
    with pytest.raises(ValueError, match="no final evaluation"):
        run_value({"time_to_spec": None}, "final_success")


def test_the_worst_seed_is_the_most_samples_or_the_lowest_success() -> None:
    assert trial_value([4e6, 7e6, 6e6], "samples_to_spec", "worst") == 7e6
    assert trial_value([4e6, math.inf, 6e6], "samples_to_spec", "worst") == math.inf  # one failure decides it
    assert trial_value([0.97, 0.91, 0.99], "final_success", "worst") == 0.91


def test_a_trial_stops_training_seeds_once_its_value_is_never() -> None:
    from quadcurr.training.objective import never_whatever_the_rest as decided

    assert not decided([math.inf], 3, "median")
    assert decided([math.inf, math.inf], 3, "median")
    assert median_samples([math.inf, math.inf, math.inf]) == math.inf  # what the skipped seed is counted as
    assert decided([math.inf, math.inf], 4, "median")  # (b + inf) / 2 for any b
    assert median_samples([1e6, 2e6, math.inf, math.inf]) == math.inf
    assert not decided([math.inf, 5e6], 4, "median")
    assert not decided([0.0, 0.0], 3, "median")  # final_success never counts as never
    assert decided([3e6, math.inf], 5, "worst") and not decided([3e6, 4e6], 5, "worst")
    assert not decided([0.0], 3, "worst")


def test_a_setting_that_fails_validation_is_a_failed_trial_and_the_search_goes_on(tmp_path: Path) -> None:
    """The search space holds batches of 4096–16384 and this rollout 4096 samples: a trial that
    draws a larger batch is refused before it trains, recorded as FAIL (and a FAILED MLflow run
    naming the key), and the search runs its other trials and exits 0."""
    result = smoke_sweep(
        tmp_path,
        "hparams_search=ppo_fast_at_budget",
        "curriculum=one_stage",
        "objective.seeds=[0]",
        "ppo.n_envs=64",
        "ppo.n_steps=64",
        "hydra.sweeper.n_trials=4",
        f"hydra.sweeper.storage.path={tmp_path}/study.json",
    )
    assert result.returncode == 0, result.stderr[-3000:]
    trials = read_trials(tmp_path / "study.json")
    assert len(trials) == 4
    states = {t["state"] for t in trials}
    assert states == {"FAIL", "COMPLETE"}, trials
    assert all((t["state"] == "FAIL") == (t["params"]["ppo.batch_size"] > 4096) for t in trials)
    failed = [r for r in parent_runs(tmp_path) if r.info.status == "FAILED"]
    assert len(failed) == sum(t["state"] == "FAIL" for t in trials)
    assert all("batch_size" in r.data.tags["error"] for r in failed)
