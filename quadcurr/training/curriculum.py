"""A curriculum as Hydra composed it, validated into an ordered list of stages.

A stage is the paper's sub-task: its initialization domain, its task settings (the global
``task``, the curriculum's ``task`` on top, the stage's on top of that), its PPO settings
(``ppo`` merged the same way) and its stop criteria (the stage's own, with the chosen
``budget`` on top). Every key of the composed config is checked here, before anything is
written: an unknown one fails by name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from itertools import pairwise
from pathlib import Path
from typing import Any, Literal

from omegaconf import DictConfig, OmegaConf

from quadcurr.config import load_environment
from quadcurr.configtools import build, check, reject_unknown, to_plain
from quadcurr.controllers.checkpoint import OPTIMIZER_TENSORS, POLICY_TENSORS, read_metadata, read_tensors
from quadcurr.controllers.learned import PolicyHeader
from quadcurr.controllers.loading import header_for
from quadcurr.errors import ConfigError, PolicyLoadError
from quadcurr.evaluation.scenarios import Scenario, load_scenario, mismatch_dynamics
from quadcurr.sim.base import SimSettings
from quadcurr.task.domains import InitDomain
from quadcurr.task.dynamics import DynamicsRanges, load_dynamics
from quadcurr.task.settings import TaskSettings
from quadcurr.tracking import TrackingSettings
from quadcurr.training.autocurriculum import AutoCurriculum
from quadcurr.training.objective import ObjectiveSettings
from quadcurr.training.settings import DistillSettings, PPOSettings, RunSettings, StopSettings
from quadcurr.training.widening import added_columns, observed_columns
from quadcurr.vehicle import Vehicle

TRAIN_KEYS = {
    "vehicle",
    "sim",
    "task",
    "ppo",
    "dynamics",
    "curriculum",
    "budget",
    "evaluation",
    "seed",
    "resume",
    "init_from",
    "progress",
    "mlflow",
    "objective",
}
CURRICULUM_KEYS = {"name", "stages", "warmup", "ppo", "task"}
STAGE_KEYS = {"domain", "task", "ppo", "dynamics", "check_dynamics", "stop", "enabled", "autocurriculum", "distill"}


@dataclass(frozen=True)
class Stage:
    name: str
    domain: InitDomain
    task: TaskSettings
    ppo: PPOSettings
    stop: StopSettings
    dynamics: DynamicsRanges  # the model mismatch its episodes draw
    auto: AutoCurriculum | None = None  # grow the start distribution towards domain/dynamics by itself
    # Named perturbation sets the spec check flies instead of the training draws, its success
    # the worst of theirs: with a range wider than any policy covers, the training draws
    # cannot tell a better policy from a luckier one (docs/notes/robustness-2026-12-17.md, S0).
    check_dynamics: tuple[tuple[str, DynamicsRanges], ...] = ()
    distill: DistillSettings | None = None  # imitate the reference controller instead of PPO (training/distill.py)


@dataclass(frozen=True)
class Budget:
    """``budget``: the stop criteria put on top of every stage's own, and the checkpoint period."""

    stop: dict[str, Any] = field(default_factory=dict)  # validated per stage, as part of its stop
    checkpoint_every: int = 500_000

    def __post_init__(self) -> None:
        check(self.checkpoint_every > 0, "checkpoint_every", f"must be positive, got {self.checkpoint_every}")


@dataclass(frozen=True)
class EvaluationSettings:
    """``evaluation``: the scenario a finished curriculum's policy is flown through."""

    scenario: dict[str, Any]  # a scenario config (conf/scenario/), its trials included
    enabled: bool = True
    backend: Literal["pybullet", "vector"] = "pybullet"
    workers: int = 1

    def __post_init__(self) -> None:
        check(self.workers >= 1, "workers", f"must be a positive integer, got {self.workers}")


@dataclass(frozen=True)
class FinalEvaluation:
    """The evaluation a finished curriculum's policy gets, logged to its parent run."""

    scenario: Scenario
    sim: SimSettings  # the backend it flies on
    workers: int
    dynamics: DynamicsRanges | None  # scenario=mismatch's held-out ranges; else the model


@dataclass(frozen=True)
class TrainPlan:
    """Everything ``quadcurr train`` needs, validated before any training starts."""

    curriculum: str
    stages: tuple[Stage, ...]
    vehicle: Vehicle
    sim: SimSettings
    run: RunSettings
    evaluation: FinalEvaluation | None = None
    objective: ObjectiveSettings = field(default_factory=ObjectiveSettings)

    def policy_header(self, stage: Stage) -> PolicyHeader:
        """How ``stage``'s policy observes and acts, for the controller exported from it."""
        return header_for(stage.task, self.vehicle, stage.ppo.activation, stage.ppo.bounded_mean, self.sim.dt)


def _merged(base: Any, *overrides: Any) -> Any:
    """Each of ``overrides`` on top of ``base`` in turn, free of Hydra's struct flag (new keys
    are allowed here; :func:`build` rejects the unknown ones with their full key)."""
    plain = [OmegaConf.create(to_plain(c) or {}) for c in (base, *overrides)]
    return OmegaConf.to_container(OmegaConf.merge(*plain), resolve=True)


def load_plan(cfg: DictConfig) -> TrainPlan:
    reject_unknown(cfg, TRAIN_KEYS, "")
    vehicle, sim, _ = load_environment(cfg)
    if sim.backend != "vector":
        raise ConfigError("sim.backend", "training runs on the vector backend (PyBullet is for evaluation)")
    curriculum = cfg.get("curriculum")
    if curriculum is None or not curriculum.get("name"):
        raise ConfigError("curriculum", "choose one, e.g. curriculum=three_stage")
    reject_unknown(curriculum, CURRICULUM_KEYS, "curriculum")
    budget = build(Budget, cfg.get("budget"), "budget")
    stages = _load_stages(cfg, curriculum, budget)
    init_from = cfg.get("init_from")
    if init_from is not None:
        _check_init_from(Path(init_from), stages[0])
    run = RunSettings(
        init_from=None if init_from is None else str(init_from),
        seed=_seed(cfg.get("seed", 0)),
        checkpoint_every=budget.checkpoint_every,
        progress=bool(cfg.get("progress", True)),
        tracking=build(TrackingSettings, cfg.get("mlflow"), "mlflow"),
    )
    evaluation = _final_evaluation(cfg, sim)
    objective = build(ObjectiveSettings, cfg.get("objective"), "objective")
    if objective.metric == "final_success" and evaluation is None:
        raise ConfigError("objective.metric", "final_success needs the final evaluation (evaluation.enabled=true)")
    return TrainPlan(str(curriculum.name), stages, vehicle, sim, run, evaluation, objective)


def _load_stages(cfg: DictConfig, curriculum: DictConfig, budget: Budget) -> tuple[Stage, ...]:
    """The enabled stages, each with the global ``task`` and ``ppo``, the curriculum's on top
    (settings every stage of it shares) and the stage's own on top of those."""
    stages_cfg = curriculum.get("stages") or {}
    if len(stages_cfg) == 0:
        raise ConfigError("curriculum.stages", "a curriculum needs at least one stage")
    stages = []
    for name, stage_cfg in stages_cfg.items():
        key = f"curriculum.stages.{name}"
        if not isinstance(stage_cfg, DictConfig):
            raise ConfigError(key, f"expected a stage definition, got {stage_cfg!r}")
        reject_unknown(stage_cfg, STAGE_KEYS, key)
        enabled = stage_cfg.get("enabled", True)
        if not isinstance(enabled, bool):
            raise ConfigError(f"{key}.enabled", f"expected true or false, got {enabled!r}")
        if not enabled:
            continue
        if stage_cfg.get("domain") is None:
            raise ConfigError(f"{key}.domain", "every stage needs an initialization domain")
        task = build(TaskSettings, _merged(cfg.get("task"), curriculum.get("task"), stage_cfg.get("task")), f"{key}.task")
        stages.append(
            Stage(
                name=str(name),
                domain=build(InitDomain, stage_cfg.domain, f"{key}.domain"),
                task=task,
                ppo=build(PPOSettings, _merged(cfg.get("ppo"), curriculum.get("ppo"), stage_cfg.get("ppo")), f"{key}.ppo"),
                stop=build(StopSettings, _merged(stage_cfg.get("stop"), budget.stop), f"{key}.stop"),
                dynamics=_stage_dynamics(cfg, stage_cfg, key, task.episode_s),
                auto=_autocurriculum(stage_cfg, key),
                check_dynamics=_check_dynamics(stage_cfg, key, task.episode_s),
                distill=None if stage_cfg.get("distill") is None else build(DistillSettings, stage_cfg.distill, f"{key}.distill"),
            )
        )
        if stages[-1].distill is not None and stages[-1].auto is not None:
            raise ConfigError(
                f"{key}.distill", "a distillation stage flies its whole domain and dynamics: drop its autocurriculum"
            )
        if stages[-1].check_dynamics and stages[-1].stop.spec is None:
            raise ConfigError(
                f"{key}.check_dynamics", "the sets are flown by the spec check, and this stage has none (stop.spec)"
            )
        if stages[-1].auto is not None and stages[-1].stop.attempts != 1:
            raise ConfigError(f"{key}.stop.attempts", "a stage with an automatic curriculum makes one attempt")
    if not stages:
        raise ConfigError("curriculum.stages", "every stage is disabled")
    first = stages[0]
    for before, stage in pairwise(stages):
        try:  # a stage may add memory to what the one before observes (its inputs are widened into)
            added_columns(before.task.observation, stage.task.observation)
        except ValueError as exc:
            raise ConfigError(
                f"curriculum.stages.{stage.name}.task.observation", f"cannot go on from stage {before.name}'s policy: {exc}"
            ) from None
        for setting, value in stage.ppo.network.items():
            if value != first.ppo.network[setting]:
                raise ConfigError(
                    f"curriculum.stages.{stage.name}.ppo.{setting}",
                    f"{value!r} differs from stage {first.name}'s {first.ppo.network[setting]!r}: every stage goes on with the networks of the one before",
                )
    return tuple(stages)


def _autocurriculum(stage_cfg: DictConfig, key: str) -> AutoCurriculum | None:
    values = stage_cfg.get("autocurriculum")
    return None if values is None else build(AutoCurriculum, values, f"{key}.autocurriculum")


def _check_dynamics(stage_cfg: DictConfig, key: str, episode_s: float) -> tuple[tuple[str, DynamicsRanges], ...]:
    """The stage's named check sets, each a whole ``dynamics`` config (e.g. composed from
    ``conf/dynamics/``), in the order written."""
    values = stage_cfg.get("check_dynamics")
    if values is None:
        return ()
    if not isinstance(values, DictConfig) or len(values) == 0:
        raise ConfigError(
            f"{key}.check_dynamics", f"expected named dynamics sets, e.g. {{model: ..., slow_motors: ...}}, got {values!r}"
        )
    sets = []
    for name, set_cfg in values.items():
        sets.append((str(name), _fitting_dynamics(set_cfg, f"{key}.check_dynamics.{name}", episode_s)))
    return tuple(sets)


def _stage_dynamics(cfg: DictConfig, stage_cfg: DictConfig, key: str, episode_s: float) -> DynamicsRanges:
    """The global ``dynamics`` with the stage's own on top; its latency must fit an episode."""
    source = f"{key}.dynamics" if stage_cfg.get("dynamics") is not None else "dynamics"
    return _fitting_dynamics(_merged(cfg.get("dynamics"), stage_cfg.get("dynamics")), source, episode_s)


def _fitting_dynamics(values: Any, source: str, episode_s: float) -> DynamicsRanges:
    """``values`` validated as a ``dynamics`` config whose latency fits an episode."""
    dynamics = load_dynamics(values, source)
    dynamics.check_latency(episode_s, source)
    return dynamics


def _check_init_from(path: Path, first: Stage) -> None:
    """The checkpoint to fine-tune must exist, hold only plain tensors and JSON, have the
    first stage's networks and observe no more than it (more memory is widened into)."""
    if not path.is_file():
        raise ConfigError("init_from", f"no checkpoint at {path}")
    try:
        metadata = read_metadata(path)
        for member in (POLICY_TENSORS, OPTIMIZER_TENSORS):
            read_tensors(path, member)
        observed_columns(path, metadata.policy_header, first.task.observation)
    except PolicyLoadError as exc:
        raise ConfigError("init_from", str(exc)) from None
    differ = first.ppo.network_differences(metadata.network)
    if differ:
        raise ConfigError(
            "init_from",
            f"{path} has other networks than stage {first.name}'s ppo settings ({'; '.join(differ)}); set ppo.* to match",
        )


def _final_evaluation(cfg: Any, sim: SimSettings) -> FinalEvaluation | None:
    values = cfg.get("evaluation")
    if values is None:
        return None
    settings = build(EvaluationSettings, values, "evaluation")
    if not settings.enabled:
        return None
    scenario = load_scenario(settings.scenario, "evaluation.scenario")
    eval_sim = build(SimSettings, {**dataclasses.asdict(sim), "backend": settings.backend}, "evaluation")
    return FinalEvaluation(scenario, eval_sim, settings.workers, mismatch_dynamics(scenario, None))


def _seed(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError("seed", f"expected an integer, got {value!r}")
    return value
