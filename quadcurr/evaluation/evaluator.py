"""``quadcurr evaluate``: fly a scenario with a controller, score it, write files and plots,
log them to MLflow.

Outputs in the run directory: ``metrics.json`` (overall and per group), ``trials.csv`` (one
row per scored segment: group, initial state, results), ``trajectories.npz`` (``t``,
``states``, ``rpms``, ``targets``) and the scenario's plots. Every number in ``metrics.json``
can be recomputed from ``trials.csv``, and every row of ``trials.csv`` from the trajectories.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from omegaconf import DictConfig

from quadcurr.atomicfiles import replacing, write_atomic
from quadcurr.config import resolve_vehicle
from quadcurr.configtools import build, reject_unknown, to_plain
from quadcurr.controllers import Controller
from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import load_policy
from quadcurr.controllers.pid import PIDController, PIDGains
from quadcurr.controllers.reference import ReferenceController, ReferenceWeights
from quadcurr.errors import ConfigError
from quadcurr.evaluation import plots
from quadcurr.evaluation.flights import fly_plan
from quadcurr.evaluation.mismatch import mismatch_figure, perturbation_bins, perturbation_columns
from quadcurr.evaluation.rollout import Flights, draw_mismatch
from quadcurr.evaluation.scenarios import Scenario, load_scenario, mismatch_dynamics
from quadcurr.evaluation.scoring import score_segments, summarize, summarize_groups
from quadcurr.export.compiled import exported_vehicle, load_exported
from quadcurr.renamed import alias_value, warn_renamed
from quadcurr.runfiles import SUMMARY_FILE
from quadcurr.sim.base import SimSettings
from quadcurr.task.dynamics import DynamicsRanges, load_dynamics
from quadcurr.task.observers import ObserverSettings
from quadcurr.tracking import Tracker, TrackingSettings
from quadcurr.vehicle import Vehicle

PLOTS = {
    "robust": [
        ("trajectories_3d.png", plots.trajectories_3d),
        ("states.png", plots.states_over_time),
        ("rpms.png", plots.rpms_over_time),
    ],
    "inspection": [
        ("inspection_3d.png", plots.inspection_3d),
        ("states.png", plots.states_over_time),
        ("rpms.png", plots.rpms_over_time),
    ],
    "disturbance": [("recovery.png", plots.recovery), ("states.png", plots.states_over_time), ("rpms.png", plots.rpms_over_time)],
}
PLOTS["mismatch"] = [("mismatch.png", mismatch_figure), *PLOTS["robust"]]


@dataclass(frozen=True)
class EvaluationRequest:
    """A validated ``quadcurr evaluate`` config."""

    scenario: Scenario
    controller: Controller
    policy_source: str | None  # what ``policy=`` named, or None for the shipped policy / PID
    vehicle: Vehicle
    sim: SimSettings
    seed: int
    workers: int
    progress: bool
    tracking: TrackingSettings
    dynamics: DynamicsRanges | None = None  # the perturbations the flights draw (None: the model)


EVALUATE_KEYS = {
    "dynamics",
    "vehicle",
    "sim",
    "scenario",
    "controller",
    "policy",
    "observers",
    "trials",
    "seed",
    "backend",
    "workers",
    "progress",
    "mlflow",
}


def load_request(cfg: DictConfig, check_rate: bool = True) -> EvaluationRequest:
    """Validate everything — scenario, controller, policy file, the policy's control rate
    (unless ``check_rate`` is off: the caller skips what does not fit) — before anything is flown."""
    reject_unknown(cfg, EVALUATE_KEYS, "")
    sim_values = to_plain(cfg.get("sim")) or {}
    sim_values["backend"] = alias_value(cfg, "backend", "sim.backend", sim_values.get("backend"))
    sim = build(SimSettings, sim_values, "sim")
    scenario_values = to_plain(cfg.get("scenario")) or {}
    trials = alias_value(cfg, "trials", "scenario.trials", scenario_values.get("trials"))
    if trials is not None:
        check_positive(trials, "scenario.trials")
    scenario = load_scenario(scenario_values, "scenario", trials)
    controller_cfg = to_plain(cfg.get("controller")) or {}
    kind = controller_cfg.pop("name", None)
    observers = to_plain(cfg.get("observers"))
    if kind == "ppo_observed":  # the old name of controller=ppo observers={...}
        warn_renamed("controller=ppo_observed", "controller=ppo observers={...} (the same settings; {} their defaults)")
        if observers is not None:
            raise ConfigError("observers", "controller=ppo_observed sets them already: give observers= with controller=ppo")
        kind, observers, controller_cfg = "ppo", controller_cfg, {}
    if observers is not None and kind != "ppo":
        raise ConfigError("observers", f"observers correct a learned policy's RPMs (controller=ppo), not controller={kind}")
    policy = cfg.get("policy")
    learned = load_policy(policy) if kind == "ppo" else None
    if learned is not None:
        vehicle = resolve_vehicle(cfg.get("vehicle"), learned.vehicle, has_policy=True)
        if check_rate and not learned.flies_at(sim.dt):
            raise ConfigError(
                "sim.control_hz", f"the policy was trained at {1 / learned.header.control_dt:g} Hz, not {sim.control_hz} Hz"
            )
    elif kind == "exported" and policy is not None:
        vehicle = resolve_vehicle(cfg.get("vehicle"), exported_vehicle(policy), has_policy=True)
    else:
        vehicle = resolve_vehicle(cfg.get("vehicle"), None, has_policy=False)
    if kind == "ppo":
        if controller_cfg:
            raise ConfigError(f"controller.{next(iter(controller_cfg))}", "the ppo controller takes no settings")
        controller: Controller = learned
        if observers is not None:
            settings = build(ObserverSettings, observers, "observers")
            if learned.header.action.observers is not None:
                raise ConfigError(
                    "observers", "this policy corrects its RPMs itself (trained with task.action.observers): drop observers="
                )
            controller = learned.with_correction(settings, vehicle, sim.dt)
    elif kind == "pid":
        if policy is not None:
            raise ConfigError("policy", "controller=pid flies no policy; drop policy= or use controller=ppo")
        controller = PIDController(vehicle, build(PIDGains, controller_cfg, "controller"), sim.dt)
    elif kind in ("reference", "lqr"):
        if policy is not None:
            raise ConfigError("policy", f"controller={kind} flies no policy; drop policy=")
        weights = build(ReferenceWeights, controller_cfg, "controller")
        controller = ReferenceController(vehicle, weights, sim, told_truth=kind == "reference")
    elif kind == "exported":
        if controller_cfg:
            raise ConfigError(f"controller.{next(iter(controller_cfg))}", "the exported controller takes no settings")
        if policy is None:
            raise ConfigError("policy", "controller=exported flies an export directory: policy=DIR from quadcurr export format=c")
        controller = load_exported(policy)
    else:
        raise ConfigError("controller", f"unknown controller {kind!r}; choose ppo, pid, reference, lqr or exported")
    workers = check_positive(cfg.get("workers", 1), "workers")
    seed = cfg.get("seed", 0)
    if not isinstance(seed, int):
        raise ConfigError("seed", f"must be an integer, got {seed!r}")
    dynamics = mismatch_dynamics(scenario, load_dynamics(cfg.get("dynamics"), "dynamics"))
    return EvaluationRequest(
        scenario,
        controller,
        None if policy is None else str(policy),
        vehicle,
        sim,
        seed,
        workers,
        bool(cfg.get("progress", True)),
        build(TrackingSettings, cfg.get("mlflow"), "mlflow"),
        dynamics,
    )


def check_positive(value: Any, key: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ConfigError(key, f"must be a positive integer, got {value!r}")
    return value


def _fly(request: EvaluationRequest) -> tuple[Flights, pd.DataFrame]:
    plan = request.scenario.plan(request.seed, request.sim.dt, request.vehicle.mass)
    if request.dynamics is not None:
        plan.mismatch = draw_mismatch(request.dynamics, len(plan.starts), request.seed, request.sim.physics_hz, request.vehicle)
    bar = None
    if request.progress:
        from tqdm import tqdm

        bar = tqdm(total=len(plan.starts), desc=f"{request.scenario.name} ({request.sim.backend})", unit="flight")
    try:
        flights = fly_plan(plan, request.controller, request.vehicle, request.sim, request.workers, bar.update if bar else None)
    finally:
        if bar is not None:
            bar.close()
    rows = score_segments(flights, plan.segments)
    if plan.mismatch is not None:
        rows = pd.concat([rows, perturbation_columns(plan.mismatch, rows["trial"], request.sim.physics_hz)], axis=1)
    return flights, rows


def _training_run_id(policy_source: str | None) -> str | None:
    """The MLflow parent run of the training that produced the policy, when there is one."""
    if policy_source is None:
        return None
    path = Path(policy_source)
    for folder in (path, path.parent, path.parent.parent):
        summary = folder / SUMMARY_FILE
        if summary.is_file():
            return json.loads(summary.read_text()).get("mlflow_run_id")
    return None


def evaluate(request: EvaluationRequest, out_dir: Path) -> dict[str, Any]:
    """Fly, score, write the files and plots, and log them as an MLflow run of their own."""
    metrics, files = write_evaluation(request, out_dir)
    _log(request, metrics, files)
    return metrics


def flat_metrics(metrics: dict[str, Any], group_key: str, prefix: str = "") -> dict[str, float]:
    """``metrics.json`` as MLflow metrics: ``overall/success_rate``, ``A/success_rate``, …"""
    values = {f"{prefix}overall/{k}": v for k, v in metrics["overall"].items() if v is not None}
    for group, summary in metrics[group_key].items():
        values |= {f"{prefix}{group}/{k}": v for k, v in summary.items() if v is not None}
    return values


def score_evaluation(request: EvaluationRequest) -> tuple[Flights, pd.DataFrame, dict[str, Any]]:
    """Fly and score ``request``: the flights, one row per scored segment, and metrics.json."""
    flights, rows = _fly(request)
    policy = request.policy_source
    if policy is None and isinstance(request.controller, LearnedPolicy):
        policy = "shipped"
    metrics = {
        "scenario": request.scenario.name,
        "controller": request.controller.name,
        "vehicle": request.vehicle.name,
        "backend": request.sim.backend,
        "policy": policy,
        "seed": request.seed,
        "dynamics": None if request.dynamics is None else dataclasses.asdict(request.dynamics),
        "overall": summarize(rows),
        request.scenario.group_key: summarize_groups(rows),
    }
    if request.dynamics is not None:
        metrics["perturbations"] = perturbation_bins(rows)
    return flights, rows, metrics


def write_evaluation(request: EvaluationRequest, out_dir: Path) -> tuple[dict[str, Any], list[Path]]:
    """Fly and score ``request``; write metrics.json, trials.csv, trajectories.npz and plots.
    Returns the metrics and the files worth logging (all but the trajectories)."""
    flights, rows, metrics = score_evaluation(request)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(out_dir / "metrics.json", json.dumps(metrics, indent=2))
    with replacing(out_dir / "trials.csv") as tmp:
        rows.to_csv(tmp, index=False)
    with replacing(out_dir / "trajectories.npz") as tmp:
        np.savez_compressed(tmp, t=flights.t, states=flights.states, rpms=flights.rpms, targets=flights.targets)
    logged = [out_dir / "metrics.json", out_dir / "trials.csv"]
    for name, draw in PLOTS[request.scenario.name]:
        draw(flights, rows, out_dir / name)
        logged.append(out_dir / name)
    return metrics, logged


def _log(request: EvaluationRequest, metrics: dict[str, Any], files: list[Path]) -> None:
    tracker = Tracker(request.tracking)
    tags = {
        "kind": "evaluation",
        "scenario": request.scenario.name,
        "controller": request.controller.name,
        "backend": request.sim.backend,
        "policy": str(metrics["policy"]),
    }
    train_run = _training_run_id(request.policy_source)
    if train_run:
        tags["train_run_id"] = train_run
    run = tracker.start(f"evaluate_{request.scenario.name}_{request.controller.name}", tags)
    tracker.params(run, {"trials": request.scenario.trials, "seed": request.seed})
    tracker.metrics(run, flat_metrics(metrics, request.scenario.group_key), 0)
    for path in files:
        tracker.artifact(run, path)
    tracker.finish(run)
