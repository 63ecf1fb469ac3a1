"""Running a curriculum: stage after stage, each from the last one's checkpoint.

A run directory holds ``config.yaml`` (the resolved config), ``progress.json`` (what is
done; rewritten atomically at every checkpoint), one folder per stage with its checkpoints,
and at the end ``summary.json``. ``resume=<run dir>`` reads the first two and goes on from
the last checkpoint, in the same MLflow runs, without repeating finished stages.
"""

from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf

from quadcurr.controllers.loading import POLICY_FILE, checkpoint_state_dict, policy_from_state_dict
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.provenance import git_commit
from quadcurr.training.curriculum import Stage, TrainPlan, load_plan
from quadcurr.training.monitor import StageMonitor, StageProgress
from quadcurr.training.ppo import load_ppo, new_ppo
from quadcurr.training.tracking import Tracker

CONFIG_FILE, PROGRESS_FILE, SUMMARY_FILE = "config.yaml", "progress.json", "summary.json"
ECR_FIGURE, COMMIT_FILE = "ecr.png", "commit.txt"
CHECKPOINT, FINAL, BEST = "checkpoint.zip", "final.zip", "best.zip"


def write_atomic(path: Path, text: str) -> None:
    """Replace ``path`` in one step, so a kill never leaves half a file."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def save_model_atomic(model: Any, path: Path) -> None:
    tmp = path.with_name(f".{path.stem}.tmp.zip")
    model.save(tmp)
    os.replace(tmp, path)


@dataclasses.dataclass
class RunState:
    """``progress.json``: the MLflow parent run and each started stage's record."""

    parent_run_id: str | None
    stages: list[StageProgress]
    started_at: float

    def save(self, run_dir: Path) -> None:
        data = {
            "parent_run_id": self.parent_run_id,
            "started_at": self.started_at,
            "stages": [dataclasses.asdict(s) for s in self.stages],
        }
        write_atomic(run_dir / PROGRESS_FILE, json.dumps(data, indent=2))

    @classmethod
    def load(cls, run_dir: Path) -> RunState:
        data = json.loads((run_dir / PROGRESS_FILE).read_text())
        stages = []
        for s in data["stages"]:
            s["ecr_history"] = [tuple(p) for p in s["ecr_history"]]
            stages.append(StageProgress(**s))
        return cls(data["parent_run_id"], stages, data["started_at"])


class CurriculumRunner:
    def __init__(self, plan: TrainPlan, cfg: DictConfig, run_dir: Path, tags: dict[str, str]) -> None:
        self.plan, self.cfg, self.run_dir, self.tags = plan, cfg, run_dir, tags
        self.tracker = Tracker(plan.run.tracking)

    # public -----------------------------------------------------------------------------
    def run(self, state: RunState | None = None) -> dict[str, Any]:
        torch.set_num_threads(self.plan.stages[0].ppo.torch_threads)
        if state is None:
            state = self._start()
        else:
            self.tracker.reopen(state.parent_run_id)
        try:
            return self._run_stages(state)
        except KeyboardInterrupt:
            for record in state.stages:
                if record.stop_reason is None:
                    self.tracker.finish(record.run_id, "KILLED")
            self.tracker.finish(state.parent_run_id, "KILLED")
            print(f"\ninterrupted; continue with  quadcurr train resume={self.run_dir}", file=sys.stderr)
            raise SystemExit(130) from None

    # stages -----------------------------------------------------------------------------
    def _run_stages(self, state: RunState) -> dict[str, Any]:
        previous: Path | None = Path(self.plan.run.init_from) if self.plan.run.init_from else None
        for index, stage in enumerate(self.plan.stages):
            record = state.stages[index] if index < len(state.stages) else None
            stage_dir = self.run_dir / f"{index + 1}_{stage.name}"
            if record is not None and record.stop_reason is not None:
                previous = stage_dir / FINAL
                continue
            stage_dir.mkdir(parents=True, exist_ok=True)
            if record is None:
                # Count on from where the previous stage ended, even if it handed on an earlier
                # (best) checkpoint, so every metric's step keeps increasing.
                before = state.stages[index - 1] if index > 0 else None
                record = StageProgress(name=stage.name, start_timesteps=before.start_timesteps + before.timesteps if before else 0)
                record.run_id = self.tracker.start(
                    f"{index + 1}_{stage.name}", {**self.tags, "stage": stage.name, "stage_index": str(index)},
                    parent=state.parent_run_id,
                )  # fmt: skip
                self.tracker.params(record.run_id, {"stage": dataclasses.asdict(stage)})
                state.stages.append(record)
                state.save(self.run_dir)
            else:
                self.tracker.reopen(record.run_id)
            self._run_stage(index, stage, record, state, stage_dir, previous)
            previous = stage_dir / FINAL
        return self._finish(state, previous)

    def _start(self) -> RunState:
        self.run_dir.mkdir(parents=True, exist_ok=True)
        write_atomic(self.run_dir / CONFIG_FILE, OmegaConf.to_yaml(self.cfg, resolve=True))
        commit = git_commit()
        write_atomic(self.run_dir / COMMIT_FILE, commit + "\n")
        parent = self.tracker.start(f"{self.plan.curriculum}_seed{self.plan.run.seed}", self.tags | {"git_commit": commit})
        self.tracker.params(parent, OmegaConf.to_container(self.cfg, resolve=True))  # type: ignore[arg-type]
        self.tracker.artifact(parent, self.run_dir / CONFIG_FILE)
        state = RunState(parent, [], time.time())
        state.save(self.run_dir)
        return state

    def _run_stage(
        self, index: int, stage: Stage, record: StageProgress, state: RunState, stage_dir: Path, first_policy: Path | None,
    ) -> None:  # fmt: skip
        """Train the stage from ``first_policy`` (or its checkpoint), attempt after attempt
        while its spec check fails at the cap, then hand on its final policy."""
        while True:
            model, last_success = self._run_attempt(index, stage, record, state, stage_dir, first_policy)
            if not self._start_over(stage, record, state, stage_dir, model.num_timesteps, last_success):
                break
        record.stop_reason = record.stop_reason or "max_timesteps"
        if stage.stop.spec is not None and stage.stop.spec.keep_best:
            if (stage_dir / BEST).exists():
                os.replace(stage_dir / BEST, stage_dir / FINAL)
            elif not (stage_dir / FINAL).exists():  # (a finish interrupted after the move keeps it)
                save_model_atomic(model, stage_dir / FINAL)
        else:
            save_model_atomic(model, stage_dir / FINAL)
        final = policy_from_state_dict(checkpoint_state_dict(stage_dir / FINAL), stage.policy_header(self.plan.vehicle))
        final.save(stage_dir / POLICY_FILE)
        (stage_dir / CHECKPOINT).unlink(missing_ok=True)
        state.save(self.run_dir)
        self.tracker.metrics(
            record.run_id, {"final_ecr": float("nan") if record.final_ecr is None else record.final_ecr,
             "wall_clock_s": record.wall_clock_s},
            model.num_timesteps,
        )  # fmt: skip
        self.tracker.tag(record.run_id, "stop_reason", record.stop_reason)
        self.tracker.tag(record.run_id, "attempts", str(record.attempt))
        self.tracker.artifact(record.run_id, stage_dir / FINAL, "checkpoint")
        self.tracker.artifact(record.run_id, stage_dir / POLICY_FILE, "checkpoint")
        self.tracker.finish(record.run_id)

    def _run_attempt(
        self, index: int, stage: Stage, record: StageProgress, state: RunState, stage_dir: Path, first_policy: Path | None,
    ) -> tuple[Any, float | None]:  # fmt: skip
        """One attempt: from the attempt's checkpoint if there is one, else from ``first_policy``,
        until a stop rule or the cap. Returns the learner as it ended and, where it can matter,
        the spec success rate of that last policy."""
        started = time.perf_counter()
        # A distinct, reproducible stream per stage and attempt.
        seed = self.plan.run.seed * 1000 + index + 100 * (record.attempt - 1)
        env = QuadVecEnv(stage.ppo.n_envs, self.plan.vehicle, self.plan.sim, stage.task, stage.domain, seed)
        if (stage_dir / CHECKPOINT).exists():
            model = load_ppo(stage_dir / CHECKPOINT, env, stage.ppo, seed)
        else:
            model = new_ppo(env, stage.ppo, seed) if first_policy is None else load_ppo(first_policy, env, stage.ppo, seed)
            model.num_timesteps = record.start_timesteps + record.timesteps

        def save(name: str) -> None:
            """The learner and the progress that goes with it (its step count, best score)."""
            save_model_atomic(model, stage_dir / name)
            state.save(self.run_dir)

        def log_metrics(values: dict[str, float], step: int) -> None:
            self.tracker.metrics(record.run_id, values, step)

        monitor = StageMonitor(
            self.plan, stage, record, log_metrics, lambda: save(CHECKPOINT), lambda: save(BEST), env.task.max_steps, started,
        )  # fmt: skip
        remaining = stage.stop.max_timesteps - (record.timesteps - record.attempt_start)
        try:
            model.learn(total_timesteps=remaining, callback=monitor, reset_num_timesteps=False)
        except KeyboardInterrupt:
            save(CHECKPOINT)
            raise
        record.timesteps = model.num_timesteps - record.start_timesteps
        last_success = None
        spec = stage.stop.spec
        if spec is not None and (spec.keep_best or record.stop_reason is None):
            # The last policy competes for best, or decides a new attempt: PPO updated it
            # once more after the last check.
            result = monitor.evaluate_now()
            log_metrics(result, model.num_timesteps)
            last_success = result["eval/success_rate"]
        monitor.stop_clock()
        env.close()
        return model, last_success

    def _start_over(
        self, stage: Stage, record: StageProgress, state: RunState, stage_dir: Path, step: int, last_success: float | None,
    ) -> bool:  # fmt: skip
        """After an attempt that reached the cap: begin the next one if the spec check failed
        and attempts are left. The old checkpoint goes first, so a resume never mixes them."""
        spec = stage.stop.spec
        if record.stop_reason is not None or spec is None or last_success is None or record.attempt >= stage.stop.attempts:
            return False
        # with keep_best, the best score already counts the last policy
        score = record.best_score[0] if spec.keep_best and record.best_score is not None else last_success
        if score >= spec.success_rate:
            return False
        (stage_dir / CHECKPOINT).unlink(missing_ok=True)
        record.attempt += 1
        record.attempt_start = record.last_eval_at = record.last_checkpoint_at = record.timesteps
        state.save(self.run_dir)
        self.tracker.metrics(record.run_id, {"attempt": record.attempt}, step)
        print(
            f"stage {stage.name}: spec not met within {stage.stop.max_timesteps:,} steps; attempt "
            f"{record.attempt} of {stage.stop.attempts} starts over from the stage's first policy",
            file=sys.stderr,
        )
        return True

    def _finish(self, state: RunState, policy: Path | None) -> dict[str, Any]:
        stages = [
            {
                "name": s.name,
                "timesteps": s.timesteps,
                "wall_clock_s": s.wall_clock_s,
                "stop_reason": s.stop_reason,
                "final_ecr": s.final_ecr,
                "attempts": s.attempt,
            }
            for s in state.stages
        ]
        summary = {
            "curriculum": self.plan.curriculum,
            "seed": self.plan.run.seed,
            "stages": stages,
            "total_timesteps": sum(s["timesteps"] for s in stages),
            "total_wall_clock_s": sum(s["wall_clock_s"] for s in stages),
            "mlflow_run_id": state.parent_run_id,
            "policy": str(policy) if policy else None,
        }
        write_atomic(self.run_dir / SUMMARY_FILE, json.dumps(summary, indent=2))
        parent = state.parent_run_id
        self.tracker.metrics(
            parent, {"total_timesteps": summary["total_timesteps"], "total_wall_clock_s": summary["total_wall_clock_s"]},
            summary["total_timesteps"],
        )  # fmt: skip
        self.tracker.metrics(parent, _stage_metrics(state), summary["total_timesteps"])
        self.tracker.artifact(parent, self.run_dir / SUMMARY_FILE)
        write_ecr_figure(self.plan.curriculum, state, self.run_dir / ECR_FIGURE)
        self.tracker.artifact(parent, self.run_dir / ECR_FIGURE)
        if self.plan.evaluation is not None and policy is not None:
            self._evaluate_final(policy, parent, summary["total_timesteps"])
        self.tracker.finish(parent)
        return summary

    def _evaluate_final(self, policy: Path, parent: str | None, step: int) -> None:
        """Fly the final policy through the configured scenario; log it to the parent run."""
        from quadcurr.controllers.loading import load_policy
        from quadcurr.evaluation.evaluator import EvaluationRequest, flat_metrics, write_evaluation

        final = self.plan.evaluation
        assert final is not None
        request = EvaluationRequest(
            final.scenario, load_policy(policy), str(policy), self.plan.vehicle, final.sim, self.plan.run.seed,
            final.workers, self.plan.run.progress, self.plan.run.tracking,
        )  # fmt: skip
        metrics, files = write_evaluation(request, self.run_dir / "evaluation")
        name = final.scenario.name
        self.tracker.metrics(parent, flat_metrics(metrics, final.scenario.group_key, f"{name}/"), step)
        for path in files:
            self.tracker.artifact(parent, path, "evaluation")
        overall = metrics["overall"]
        print(f"{name} evaluation ({final.sim.backend}): {overall['success_rate']:.1%} of {overall['trials']} met the spec")


def _stage_metrics(state: RunState) -> dict[str, float]:
    """Each stage's totals on the parent run, so one run's page shows the whole curriculum."""
    values: dict[str, float] = {}
    for s in state.stages:
        values |= {f"{s.name}/timesteps": s.timesteps, f"{s.name}/wall_clock_s": s.wall_clock_s, f"{s.name}/attempts": s.attempt}
        if s.final_ecr is not None:
            values[f"{s.name}/final_ecr"] = s.final_ecr
    return values


def write_ecr_figure(curriculum: str, state: RunState, path: Path) -> None:
    """The run's ECR against cumulative samples, stage ends marked (as ``compare`` draws it)."""
    import pandas as pd

    from quadcurr.reports.collect import Collected
    from quadcurr.reports.compare import ecr_figure

    base = {"run_id": state.parent_run_id or "run", "curriculum": curriculum}
    stages = pd.DataFrame([base | {"stage_index": i, "stage": s.name, "end_step": s.start_timesteps + s.timesteps}
                           for i, s in enumerate(state.stages)])  # fmt: skip
    ecr = pd.DataFrame([base | {"stage": s.name, "step": s.start_timesteps + t, "ecr": e}
                        for s in state.stages for t, e in s.ecr_history])  # fmt: skip
    if not ecr.empty:
        ecr_figure(Collected(stages, pd.DataFrame(), ecr), path)


def train(cfg: DictConfig, run_dir: Path, tags: dict[str, str] | None = None) -> dict[str, Any]:
    """Validate ``cfg`` and run its curriculum in ``run_dir``, or resume ``cfg.resume``."""
    if cfg.get("resume"):
        run_dir = Path(cfg.resume)
        if not (run_dir / PROGRESS_FILE).exists():
            from quadcurr.errors import ConfigError

            raise ConfigError("resume", f"{run_dir} is not a quadcurr train run (no {PROGRESS_FILE})")
        print(f"resuming {run_dir} with the config it was started with", file=sys.stderr)
        saved = OmegaConf.load(run_dir / CONFIG_FILE)
        assert isinstance(saved, DictConfig)
        plan = load_plan(saved)
        state = RunState.load(run_dir)
        return CurriculumRunner(plan, saved, run_dir, tags or {}).run(state)
    plan = load_plan(cfg)
    return CurriculumRunner(plan, cfg, run_dir, tags or {}).run()
