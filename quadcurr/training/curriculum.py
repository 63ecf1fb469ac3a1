"""A curriculum as Hydra composed it, validated into an ordered list of stages.

A stage is the paper's sub-task: its initialization domain, its task settings (the global
``task`` with the stage's overrides), its PPO settings (the global ``ppo`` with overrides)
and its stop criteria (the stage's own, with the chosen ``budget`` on top).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from quadcurr.config import load_environment
from quadcurr.configtools import build, to_plain
from quadcurr.controllers.learned import PolicyHeader
from quadcurr.controllers.loading import header_for
from quadcurr.errors import ConfigError
from quadcurr.evaluation.scenarios import Scenario, load_scenario
from quadcurr.sim.base import SimSettings
from quadcurr.task.domains import InitDomain
from quadcurr.task.settings import TaskSettings
from quadcurr.training.settings import PPOSettings, RunSettings, StopSettings, TrackingSettings
from quadcurr.vehicle import Vehicle

STAGE_KEYS = {"domain", "task", "ppo", "stop", "enabled"}


@dataclass(frozen=True)
class Stage:
    name: str
    domain: InitDomain
    task: TaskSettings
    ppo: PPOSettings
    stop: StopSettings

    def policy_header(self, vehicle: Vehicle) -> PolicyHeader:
        """How this stage's policy observes and acts, for the controller exported from it."""
        return header_for(self.task, vehicle, self.ppo.activation, self.ppo.bounded_mean)


@dataclass(frozen=True)
class FinalEvaluation:
    """The evaluation a finished curriculum's policy gets, logged to its parent run."""

    scenario: Scenario
    sim: SimSettings  # the backend it flies on
    workers: int


@dataclass(frozen=True)
class TrainPlan:
    """Everything ``quadcurr train`` needs, validated before any training starts."""

    curriculum: str
    stages: tuple[Stage, ...]
    vehicle: Vehicle
    sim: SimSettings
    run: RunSettings
    evaluation: FinalEvaluation | None = None


def _merged(base: Any, override: Any) -> Any:
    """``override`` on top of ``base``, free of Hydra's struct flag (new keys are allowed
    here; :func:`build` rejects the unknown ones with their full key)."""
    plain = [OmegaConf.create(to_plain(c) or {}) for c in (base, override)]
    return OmegaConf.to_container(OmegaConf.merge(*plain), resolve=True)


def load_plan(cfg: DictConfig) -> TrainPlan:
    vehicle, sim, _ = load_environment(cfg)
    if sim.backend != "vector":
        raise ConfigError("sim.backend", "training runs on the vector backend (PyBullet is for evaluation)")
    curriculum = cfg.get("curriculum")
    if curriculum is None or not curriculum.get("name"):
        raise ConfigError("curriculum", "choose one, e.g. curriculum=three_stage")
    stages_cfg = curriculum.get("stages") or {}
    if len(stages_cfg) == 0:
        raise ConfigError("curriculum.stages", "a curriculum needs at least one stage")
    budget_stop = (cfg.get("budget") or {}).get("stop") or {}
    stages = []
    for name, stage_cfg in stages_cfg.items():
        key = f"curriculum.stages.{name}"
        if not isinstance(stage_cfg, DictConfig):
            raise ConfigError(key, f"expected a stage definition, got {stage_cfg!r}")
        unknown = sorted(set(stage_cfg) - STAGE_KEYS)
        if unknown:
            raise ConfigError(f"{key}.{unknown[0]}", f"unknown key (known: {', '.join(sorted(STAGE_KEYS))})")
        enabled = stage_cfg.get("enabled", True)
        if not isinstance(enabled, bool):
            raise ConfigError(f"{key}.enabled", f"expected true or false, got {enabled!r}")
        if not enabled:
            continue
        if stage_cfg.get("domain") is None:
            raise ConfigError(f"{key}.domain", "every stage needs an initialization domain")
        stages.append(
            Stage(
                name=str(name),
                domain=build(InitDomain, stage_cfg.domain, f"{key}.domain"),
                task=build(TaskSettings, _merged(cfg.get("task"), stage_cfg.get("task")), f"{key}.task"),
                ppo=build(PPOSettings, _merged(cfg.get("ppo"), stage_cfg.get("ppo")), f"{key}.ppo"),
                stop=build(StopSettings, _merged(stage_cfg.get("stop"), budget_stop), f"{key}.stop"),
            )
        )
    if not stages:
        raise ConfigError("curriculum.stages", "every stage is disabled")
    dims = {s.task.observation.dim for s in stages}
    if len(dims) > 1:
        raise ConfigError(f"curriculum.stages.{stages[-1].name}.task.observation", "all stages must observe the same")
    checkpoint_every = _int(cfg.get("budget") or {}, "checkpoint_every", "budget.checkpoint_every", 500_000)
    if checkpoint_every <= 0:
        raise ConfigError("budget.checkpoint_every", f"must be positive, got {checkpoint_every}")
    init_from = cfg.get("init_from")
    if init_from is not None and not Path(init_from).is_file():
        raise ConfigError("init_from", f"no checkpoint at {init_from}")
    run = RunSettings(
        init_from=None if init_from is None else str(init_from),
        seed=_int(cfg, "seed"),
        checkpoint_every=checkpoint_every,
        progress=bool(cfg.get("progress", True)),
        tracking=build(TrackingSettings, cfg.get("mlflow"), "mlflow"),
    )
    return TrainPlan(str(curriculum.name), tuple(stages), vehicle, sim, run, _final_evaluation(cfg, sim))


def _final_evaluation(cfg: Any, sim: SimSettings) -> FinalEvaluation | None:
    values = cfg.get("evaluation")
    if values is None or not values.get("enabled", True):
        return None
    trials = _int(values, "trials", "evaluation.trials", 30)
    workers = _int(values, "workers", "evaluation.workers", 1)
    if trials < 1 or workers < 1:
        raise ConfigError("evaluation", f"trials and workers must be positive, got {trials} and {workers}")
    scenario = load_scenario(values.get("scenario"), "evaluation.scenario", trials)
    backend = values.get("backend", "pybullet")
    eval_sim = build(SimSettings, {**dataclasses.asdict(sim), "backend": backend}, "evaluation")
    return FinalEvaluation(scenario, eval_sim, workers)


def _int(cfg: Any, name: str, key: str | None = None, default: int = 0) -> int:
    value = cfg.get(name, default)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(key or name, f"expected an integer, got {value!r}")
    return value
