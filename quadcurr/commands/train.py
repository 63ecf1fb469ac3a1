"""``quadcurr train curriculum=<name> [overrides]`` (``-m`` sweeps; ``resume=<run dir>``).

The job returns its objective (``objective.metric``, see quadcurr/training/objective.py), the
value Hydra's Optuna sweeper tunes on; with ``objective.seeds`` one job trains the config once
per seed, each seed a run of its own in ``seed<k>/``, and returns the median.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from quadcurr.commands.common import CONFIG_PATH, in_sweep, run_reporting_errors
from quadcurr.errors import ConfigError
from quadcurr.runfiles import PROGRESS_FILE

OBJECTIVE_FILE = "objective.json"


def _train(cfg: DictConfig) -> float:
    hydra_cfg = HydraConfig.get()
    out = Path(hydra_cfg.runtime.output_dir)
    tags = {"curriculum": str(cfg.curriculum.name), "seed": str(cfg.seed)}
    sweep = in_sweep()
    if sweep:
        tags |= {"sweep": Path(hydra_cfg.sweep.dir).name, "trial": str(hydra_cfg.job.num)}
    try:
        return _train_objective(cfg, out, tags)
    except Exception as exc:
        if sweep and not any(out.rglob(PROGRESS_FILE)):
            _record_failed_job(cfg, tags, exc)
        raise


def _train_objective(cfg: DictConfig, out: Path, tags: dict[str, str]) -> float:
    from quadcurr.training.curriculum import load_plan
    from quadcurr.training.objective import as_json_number, never_whatever_the_rest, run_value, trial_value
    from quadcurr.training.runner import train

    objective = load_plan(cfg).objective  # the whole config is checked before any seed trains
    if objective.seeds is None:
        summary = train(cfg, out, tags)
        print(
            f"done: {summary['total_timesteps']} timesteps in {summary['total_wall_clock_s']:.0f} s; policy {summary['policy']}"
        )
        return run_value(summary, objective.metric)
    if cfg.get("resume"):
        raise ConfigError("resume", "a trial of several seeds resumes one seed at a time: resume=<trial dir>/seed<k>")
    values: dict[int, float] = {}
    for seed in objective.seeds:
        cfg.seed = seed
        summary = train(cfg, out / f"seed{seed}", tags | {"seed": str(seed)})
        values[seed] = run_value(summary, objective.metric)
        print(f"seed {seed}: {objective.metric} {values[seed]}")
        if never_whatever_the_rest(values.values(), len(objective.seeds), objective.aggregate):
            print(f"the {objective.aggregate} is +inf whatever the rest give: seeds {objective.seeds[len(values) :]} skipped")
            break
    skipped = [math.inf] * (len(objective.seeds) - len(values))
    value = trial_value(list(values.values()) + skipped, objective.metric, objective.aggregate)
    record = {
        "metric": objective.metric,
        "aggregate": objective.aggregate,
        "value": as_json_number(value),
        "seeds": {str(s): as_json_number(v) for s, v in values.items()},
        "skipped": list(objective.seeds[len(values) :]),  # counted as never: the value was decided
    }
    (out / OBJECTIVE_FILE).write_text(json.dumps(record, indent=2))
    print(f"done: {objective.metric} {objective.aggregate} {value} over seeds {list(objective.seeds)}")
    return value


def _record_failed_job(cfg: DictConfig, tags: dict[str, str], exc: Exception) -> None:
    """A sweep job that failed before its runs existed (a bad override, say) still shows in
    MLflow, as a failed run with the error, so no job of a sweep is lost."""
    from quadcurr.configtools import build
    from quadcurr.tracking import Tracker, TrackingSettings, error_tag

    try:
        tracker = Tracker(build(TrackingSettings, cfg.get("mlflow"), "mlflow"))
    except ConfigError:
        return
    run = tracker.start(f"{tags['curriculum']}_seed{tags['seed']}_failed", tags | {"error": error_tag(exc)})
    tracker.finish(run, "FAILED")


@hydra.main(version_base="1.3", config_path=CONFIG_PATH, config_name="train")
def main(cfg: DictConfig) -> float:
    return run_reporting_errors(_train, cfg)
