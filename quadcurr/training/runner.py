"""Running a curriculum: stage after stage, each from the last one's final policy.

A run directory (its file names: ``quadcurr/runfiles.py``) holds ``config.yaml`` (the
resolved config), ``commit.txt``, ``progress.json`` (what is done; rewritten atomically at
every checkpoint), one folder per stage with its checkpoints, and at the end ``summary.json``.
``resume=<run dir>`` reads the first and the third and goes on from the last checkpoint, in
the same MLflow runs, without repeating finished stages. How one stage runs is
``training/stage.py``.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from quadcurr.atomicfiles import write_atomic
from quadcurr.errors import ConfigError
from quadcurr.provenance import git_commit
from quadcurr.runfiles import (
    COMMIT_FILE,
    CONFIG_FILE,
    ECR_FIGURE,
    EVALUATION_DIR,
    FINAL,
    POLICY_FILE,
    PROGRESS_FILE,
    SUMMARY_FILE,
    relative_to_run,
    stage_folder,
)
from quadcurr.tracking import Tracker, error_tag
from quadcurr.training.curriculum import TrainPlan, load_plan
from quadcurr.training.distill import DistillRun
from quadcurr.training.progress import RunState, StageProgress
from quadcurr.training.stage import StageRun


class CurriculumRunner:
    def __init__(self, plan: TrainPlan, cfg: DictConfig, run_dir: Path, tags: dict[str, str]) -> None:
        self.plan, self.cfg, self.run_dir, self.tags = plan, cfg, run_dir, tags
        self.tracker = Tracker(plan.run.tracking)

    def run(self, state: RunState | None = None) -> dict[str, Any]:
        if state is None:
            state = self._start()
        else:
            self.tracker.reopen(state.parent_run_id)
        try:
            return self._run_stages(state)
        except KeyboardInterrupt:
            self._close_unfinished(state, "KILLED")
            print(f"\ninterrupted; continue with  quadcurr train resume={self.run_dir}", file=sys.stderr)
            raise SystemExit(130) from None
        except Exception as exc:
            # a job that fails (on a cluster node, say) shows as failed in MLflow, with its
            # error, not as running forever
            self.tracker.tag(state.parent_run_id, "error", error_tag(exc))
            self._close_unfinished(state, "FAILED")
            raise

    def _close_unfinished(self, state: RunState, status: str) -> None:
        for record in state.stages:
            if record.stop_reason is None:
                self.tracker.finish(record.run_id, status)
        self.tracker.finish(state.parent_run_id, status)

    def _start(self) -> RunState:
        self.run_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(self.run_dir / CONFIG_FILE, resolved_config(self.cfg))
        commit = git_commit()
        write_atomic(self.run_dir / COMMIT_FILE, commit + "\n")
        parent = self.tracker.start(f"{self.plan.curriculum}_seed{self.plan.run.seed}", self.tags | {"git_commit": commit})
        self.tracker.params(parent, OmegaConf.to_container(self.cfg, resolve=True))  # type: ignore[arg-type]
        self.tracker.artifact(parent, self.run_dir / CONFIG_FILE)
        state = RunState(parent, [], time.time())
        state.save(self.run_dir)
        return state

    def _run_stages(self, state: RunState) -> dict[str, Any]:
        previous: Path | None = Path(self.plan.run.init_from) if self.plan.run.init_from else None
        for index, stage in enumerate(self.plan.stages):
            record = state.stages[index] if index < len(state.stages) else None
            folder = stage_folder(index, stage.name)
            stage_dir = self.run_dir / folder
            if record is not None and record.stop_reason is not None:
                previous = stage_dir / FINAL
                continue
            stage_dir.mkdir(parents=True, exist_ok=True)
            if record is None:
                # Count on from where the previous stage ended, even if it handed on an earlier
                # (best) checkpoint, so every metric's step keeps increasing.
                record = StageProgress(name=stage.name, start_timesteps=state.stages[-1].end_timesteps if state.stages else 0)
                tags = {**self.tags, "stage": stage.name, "stage_index": str(index)}
                record.run_id = self.tracker.start(folder, tags, parent=state.parent_run_id)
                self.tracker.params(record.run_id, {"stage": dataclasses.asdict(stage)})
                state.stages.append(record)
                state.save(self.run_dir)
            else:
                self.tracker.reopen(record.run_id)

            def log_metrics(values: dict[str, float], step: int, run_id: str | None = record.run_id) -> None:
                self.tracker.metrics(run_id, values, step)

            kind = StageRun if stage.distill is None else DistillRun
            kind(self.plan, index, record, stage_dir, previous, log_metrics, lambda: state.save(self.run_dir)).run()
            self._log_stage_end(record, stage_dir)
            previous = stage_dir / FINAL
        return self._finish(state, previous)

    def _log_stage_end(self, record: StageProgress, stage_dir: Path) -> None:
        # the stage's totals go to the parent run when the curriculum ends (_stage_metrics): here
        # they would be a second value at the last rollout's step
        final_ecr = float("nan") if record.final_ecr is None else record.final_ecr
        self.tracker.metrics(record.run_id, {"final_ecr": final_ecr}, record.end_timesteps)
        self.tracker.tag(record.run_id, "stop_reason", str(record.stop_reason))
        self.tracker.tag(record.run_id, "attempts", str(record.attempt))
        self.tracker.artifact(record.run_id, stage_dir / FINAL, "checkpoint")
        self.tracker.artifact(record.run_id, stage_dir / POLICY_FILE, "checkpoint")
        self.tracker.finish(record.run_id)

    def _finish(self, state: RunState, policy: Path | None) -> dict[str, Any]:
        stages = [
            {
                "name": s.name,
                "timesteps": s.timesteps,
                "wall_clock_s": s.wall_clock_s,
                "stop_reason": s.stop_reason,
                "final_ecr": s.final_ecr,
                "attempts": s.attempt,
                "spec_met_at_timesteps": None if s.spec_met_at is None else s.spec_met_at[0],
            }
            | ({} if s.difficulty is None else {"difficulty": s.difficulty, "difficulty_history": s.difficulty_history})
            for s in state.stages
        ]
        summary = {
            "curriculum": self.plan.curriculum,
            "seed": self.plan.run.seed,
            "stages": stages,
            "total_timesteps": sum(s["timesteps"] for s in stages),
            "total_wall_clock_s": sum(s["wall_clock_s"] for s in stages),
            "time_to_spec": time_to_spec(state),
            "mlflow_run_id": state.parent_run_id,
            # relative to the run directory, so a copied or moved run still names its policy
            "policy": relative_to_run(policy, self.run_dir) if policy else None,
        }
        parent, step = state.parent_run_id, summary["total_timesteps"]
        totals = {"total_timesteps": summary["total_timesteps"], "total_wall_clock_s": summary["total_wall_clock_s"]}
        if summary["time_to_spec"] is not None:
            reached = summary["time_to_spec"]
            totals |= {"samples_to_spec": reached["samples"], "wall_clock_to_spec_s": reached["wall_clock_s"]}
        self.tracker.metrics(parent, totals | _stage_metrics(state), step)
        if write_ecr_figure(self.plan.curriculum, state, self.run_dir / ECR_FIGURE):
            self.tracker.artifact(parent, self.run_dir / ECR_FIGURE)
        if self.plan.evaluation is not None and policy is not None:
            summary["final_evaluation"] = self._evaluate_final(policy, parent, step)
        write_atomic(self.run_dir / SUMMARY_FILE, json.dumps(summary, indent=2))  # the run is done
        self.tracker.artifact(parent, self.run_dir / SUMMARY_FILE)
        self.tracker.finish(parent)
        return json.loads(json.dumps(summary))  # as summary.json holds it (its tuples as lists)

    def _evaluate_final(self, policy: Path, parent: str | None, step: int) -> dict[str, Any]:
        """Fly the final policy through the configured scenario; log it to the parent run."""
        from quadcurr.controllers.loading import load_policy
        from quadcurr.evaluation.evaluator import EvaluationRequest, flat_metrics, write_evaluation

        final = self.plan.evaluation
        assert final is not None
        request = EvaluationRequest(
            final.scenario,
            load_policy(policy),
            str(policy),
            self.plan.vehicle,
            final.sim,
            self.plan.run.seed,
            final.workers,
            self.plan.run.progress,
            self.plan.run.tracking,
            final.dynamics,
        )
        metrics, files = write_evaluation(request, self.run_dir / EVALUATION_DIR)
        name = final.scenario.name
        self.tracker.metrics(parent, flat_metrics(metrics, final.scenario.group_key, f"{name}/"), step)
        for path in files:
            self.tracker.artifact(parent, path, EVALUATION_DIR)
        overall = metrics["overall"]
        print(f"{name} evaluation ({final.sim.backend}): {overall['success_rate']:.1%} of {overall['trials']} met the spec")
        return {
            "scenario": name,
            "backend": final.sim.backend,
            "trials": overall["trials"],
            "success_rate": overall["success_rate"],
        }


def time_to_spec(state: RunState) -> dict[str, float] | None:
    """Cumulative samples and wall-clock (every stage before it included) at which the last
    stage — the curriculum's target domain — first met its spec check; None if it never did."""
    last = state.stages[-1]
    if last.spec_met_at is None:
        return None
    before = sum(s.wall_clock_s for s in state.stages[:-1])
    return {"samples": last.start_timesteps + last.spec_met_at[0], "wall_clock_s": before + last.spec_met_at[1]}


def _stage_metrics(state: RunState) -> dict[str, float]:
    """Each stage's totals on the parent run, so one run's page shows the whole curriculum."""
    values: dict[str, float] = {}
    for s in state.stages:
        values |= {f"{s.name}/timesteps": s.timesteps, f"{s.name}/wall_clock_s": s.wall_clock_s, f"{s.name}/attempts": s.attempt}
        if s.final_ecr is not None:
            values[f"{s.name}/final_ecr"] = s.final_ecr
    return values


def write_ecr_figure(curriculum: str, state: RunState, path: Path) -> bool:
    """The run's ECR against cumulative samples, stage ends marked (as ``compare`` draws it);
    False, and no figure, when no stage ran a rollout (each met its check at its first look)."""
    import pandas as pd

    from quadcurr.reports.collect import Collected
    from quadcurr.reports.compare import ecr_figure

    base = {"run_id": state.parent_run_id or "run", "curriculum": curriculum}
    stages = pd.DataFrame(
        [base | {"stage_index": i, "stage": s.name, "end_step": s.end_timesteps} for i, s in enumerate(state.stages)]
    )
    ecr = pd.DataFrame(
        [base | {"stage": s.name, "step": s.start_timesteps + t, "ecr": e} for s in state.stages for t, e in s.ecr_history]
    )
    difficulty = pd.DataFrame(
        [base | {"step": s.start_timesteps + t, "difficulty": d} for s in state.stages for t, d, _ in s.difficulty_history]
    )
    if ecr.empty:
        return False
    ecr_figure(Collected(stages, pd.DataFrame(), ecr, difficulty), path)
    return True


def resolved_config(cfg: DictConfig) -> str:
    """A run's ``config.yaml``: what it is started with, and what tells a run of the same config."""
    return OmegaConf.to_yaml(cfg, resolve=True)


def train(cfg: DictConfig, run_dir: Path, tags: dict[str, str] | None = None) -> dict[str, Any]:
    """Validate ``cfg`` and run its curriculum in ``run_dir``, or resume ``cfg.resume``.

    A ``run_dir`` that holds a run of this very config already is continued (a SLURM job
    requeued after its time limit or a preemption starts again in its own directory), or,
    if that run finished, answered with its summary."""
    if cfg.get("resume"):
        run_dir = Path(cfg.resume)
        if not (run_dir / PROGRESS_FILE).exists():
            raise ConfigError("resume", f"{run_dir} is not a quadcurr train run (no {PROGRESS_FILE})")
        print(f"resuming {run_dir} with the config it was started with", file=sys.stderr)
        return _resume(run_dir, tags)
    plan = load_plan(cfg)
    if (run_dir / PROGRESS_FILE).exists():
        if (run_dir / CONFIG_FILE).read_text() != resolved_config(cfg):
            raise ConfigError("hydra.run.dir", f"{run_dir} holds a run of another config: train elsewhere, or resume={run_dir}")
        if (run_dir / SUMMARY_FILE).exists():
            print(f"{run_dir} holds this run, finished", file=sys.stderr)
            return json.loads((run_dir / SUMMARY_FILE).read_text())
        print(f"continuing the unfinished run of this config in {run_dir}", file=sys.stderr)
        return _resume(run_dir, tags)
    return CurriculumRunner(plan, cfg, run_dir, tags or {}).run()


def _resume(run_dir: Path, tags: dict[str, str] | None) -> dict[str, Any]:
    """Go on with the run in ``run_dir`` with the config it was started with."""
    saved = OmegaConf.load(run_dir / CONFIG_FILE)
    assert isinstance(saved, DictConfig)
    return CurriculumRunner(load_plan(saved), saved, run_dir, tags or {}).run(RunState.load(run_dir))
