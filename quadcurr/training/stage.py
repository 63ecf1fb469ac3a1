"""One curriculum stage, top to bottom: attempts, PPO learning, spec checks, keep-best, the
stop rules, periodic checkpoints and the handoff of the stage's final policy.

PPO learns inside Stable-Baselines3's ``learn`` loop; a :class:`RolloutMonitor` reports each
finished rollout back here (:meth:`StageRun.after_rollout`), and everything that decides what
happens next lives in this module.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch

from quadcurr.controllers.checkpoint import POLICY_TENSORS, read_tensors
from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import policy_from_state_dict
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import PolicyLoadError
from quadcurr.evaluation.metrics import trial_metrics
from quadcurr.evaluation.rollout import draw_mismatch, fly
from quadcurr.runfiles import BEST, CHECKPOINT, FINAL, POLICY_FILE
from quadcurr.sim import make_simulator
from quadcurr.task.domains import DomainMixture, InitDomain
from quadcurr.task.dynamics import DynamicsRanges
from quadcurr.task.settings import TaskSettings
from quadcurr.training.autocurriculum import start_distribution, task_at, training_starts
from quadcurr.training.curriculum import Stage, TrainPlan
from quadcurr.training.interrupt import StopAtBoundary
from quadcurr.training.monitor import RolloutMonitor
from quadcurr.training.ppo import load_ppo, new_ppo, save_checkpoint
from quadcurr.training.progress import StageProgress
from quadcurr.training.resume_state import ResumeState, read_resume_state

EVAL_SEED = 12345  # the spec checks fly the same starts at every check
SPEC_CHECK_SECONDS = 8.0  # an automatic curriculum's checks when the stage has no spec rule (experiment=smoke)


def plateau_reached(history: list[tuple[int, float]], window: int, tolerance: float) -> bool:
    """ECR stable over the last ``window`` timesteps (the history must span the window)."""
    if not history or history[-1][0] - history[0][0] < window:
        return False
    recent = [ecr for t, ecr in history if t >= history[-1][0] - window]
    spread = max(recent) - min(recent)
    return spread <= tolerance * abs(float(np.mean(recent)))


def spec_success_rate(
    plan: TrainPlan, stage: Stage, policy: LearnedPolicy, at: tuple[InitDomain, DynamicsRanges, int] | None = None
) -> dict[str, float]:
    """Deterministic flights from the stage's domain, each with a perturbation from the
    stage's dynamics drawn uniformly (the same ones at every check), scored by the specification; ``at``:
    another (domain, dynamics, number of flights), for an automatic curriculum's checks and
    a stage's check sets."""
    rule = stage.stop.spec
    if at is None:
        assert rule is not None, "a stage without a spec rule has no spec check"
        at = (stage.domain, stage.dynamics.uniform, rule.trials)
    domain, dynamics, trials = at
    seconds = rule.seconds if rule is not None else SPEC_CHECK_SECONDS
    sim = make_simulator(plan.vehicle, plan.sim, trials)
    starts = domain.sample(np.random.default_rng(EVAL_SEED), trials)
    targets = np.tile(np.asarray(stage.task.target.as_array()), (trials, 1))
    mismatch = draw_mismatch(dynamics, trials, EVAL_SEED, plan.sim.physics_hz, plan.vehicle)
    flights = fly(sim, policy, starts, targets, int(round(seconds / plan.sim.dt)), mismatch=mismatch)
    sim.close()
    results = trial_metrics(flights.t, flights.states, flights.targets)
    return {
        "eval/success_rate": float(results["success"].mean()),
        "eval/pos_error_m_median": float(np.median(results["pos_error_m"])),
        "eval/yaw_error_deg_median": float(np.median(results["yaw_error_deg"])),
    }


def spec_check(plan: TrainPlan, stage: Stage, policy: LearnedPolicy) -> dict[str, float]:
    """The stage's spec check: on its training draws, or on each of its ``check_dynamics``
    sets (the same starts for each), scored by the worst set, with every set's success
    beside it (``eval/<set>/success_rate``, logged with the check)."""
    if not stage.check_dynamics:
        return spec_success_rate(plan, stage, policy)
    assert stage.stop.spec is not None
    results = {
        name: spec_success_rate(plan, stage, policy, (stage.domain, dynamics, stage.stop.spec.trials))
        for name, dynamics in stage.check_dynamics
    }
    worst = min(results.values(), key=lambda r: (r["eval/success_rate"], -r["eval/pos_error_m_median"]))
    return worst | {f"eval/{name}/success_rate": r["eval/success_rate"] for name, r in results.items()}


class StageJob:
    """What every kind of stage runs with: ``stage`` (index ``index`` of ``plan``) in
    ``stage_dir`` from ``first_policy`` (None: from scratch), continuing ``record`` where a
    resumed run left it. ``log_metrics(values, step)`` and ``save_progress()`` are the
    runner's: where metrics go and how the run's progress file is written. ``run()`` leaves
    ``final.zip`` and ``policy.npz`` in ``stage_dir``."""

    def __init__(
        self,
        plan: TrainPlan,
        index: int,
        record: StageProgress,
        stage_dir: Path,
        first_policy: Path | None,
        log_metrics: Callable[[dict[str, float], int], None],
        save_progress: Callable[[], None],
    ) -> None:
        self.plan, self.index, self.stage = plan, index, plan.stages[index]
        self.record, self.stage_dir, self.first_policy = record, stage_dir, first_policy
        self.log_metrics, self.save_progress = log_metrics, save_progress

    def run(self) -> None:
        raise NotImplementedError

    @property
    def _keep_best(self) -> bool:
        return self.stage.stop.spec is not None and self.stage.stop.spec.keep_best

    def _hand_on(self, save_final: Callable[[], None]) -> None:
        """Leave the stage's final policy (``final.zip`` and ``policy.npz``): with keep-best
        the best checked one (the last where none was saved), else the last, which
        ``save_final`` writes; then the progress file, and only then the checkpoint goes."""
        final = self.stage_dir / FINAL
        if self._keep_best:
            if (self.stage_dir / BEST).exists():
                os.replace(self.stage_dir / BEST, final)
            elif not final.exists():  # (a finish interrupted after the move keeps it)
                save_final()
        else:
            save_final()
        policy = policy_from_state_dict(read_tensors(final, POLICY_TENSORS), self.plan.policy_header(self.stage))
        policy.save(self.stage_dir / POLICY_FILE)
        self.save_progress()
        (self.stage_dir / CHECKPOINT).unlink(missing_ok=True)


class StageRun(StageJob):
    """A PPO stage: attempts, learning, spec checks, keep-best and its stop rules."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.model: Any = None
        self.env: QuadVecEnv | None = None
        self.resumed_at: int | None = None  # the attempt's samples at a resume from its checkpoint
        self._monitor: RolloutMonitor | None = None
        self._checkpoint_due = False  # a rollout asked for a checkpoint at the next boundary
        self._interrupt = StopAtBoundary()
        self._checked_at: int | None = None  # the step of the last spec check a rollout logged
        self._clock = 0.0

    # the stage ------------------------------------------------------------------------------
    def run(self) -> None:
        """Attempt after attempt while the spec check fails at the cap, then hand on the
        stage's final policy (``final.zip`` and ``policy.npz``)."""
        record = self.record
        while True:
            last_success = self._attempt()
            if not self._start_over(last_success):
                break
        record.stop_reason = record.stop_reason or "max_timesteps"
        self._hand_on(lambda: self._save(FINAL))

    @property
    def _attempt_timesteps(self) -> int:
        return self.record.timesteps - self.record.attempt_start

    # one attempt ----------------------------------------------------------------------------
    def _attempt(self) -> float | None:
        """Learn from the attempt's checkpoint if there is one, else from the stage's first
        policy, until a stop rule or the cap. Returns, where it can matter, the spec success
        rate of the policy the attempt ended with."""
        stage, record = self.stage, self.record
        self._clock = time.perf_counter()  # the stage's wall-clock includes building and loading
        torch.set_num_threads(stage.ppo.torch_threads)
        # A distinct, reproducible stream per stage and attempt.
        seed = self.plan.run.seed * 1000 + self.index + 100 * (record.attempt - 1)
        if stage.auto is not None and record.difficulty is None:  # a fresh auto stage: at the rule's start
            record.difficulty = stage.auto.start
            record.difficulty_history.append((record.timesteps, stage.auto.start, None))
        resume = self._resume_state()
        if resume is not None:  # the record as it stood at the checkpoint (progress.json may be a save behind)
            record.take(StageProgress.from_dict(resume.record))
        domain, dynamics = self._training_starts()
        env = QuadVecEnv(stage.ppo.n_envs, self.plan.vehicle, self.plan.sim, self._training_task(), domain, seed, dynamics)
        self.env = env
        if resume is not None:  # resuming this attempt where its checkpoint stands
            self.model = load_ppo(self.stage_dir / CHECKPOINT, env, stage.ppo, seed, stage.task.observation)
            resume.apply(self.model, env)
            self.resumed_at = self._attempt_timesteps
            attempt = f", attempt {record.attempt}" if record.attempt > 1 else ""
            print(
                f"resuming stage {stage.name}{attempt} at {self._attempt_timesteps} of its {stage.stop.max_timesteps} samples "
                f"({self.model.num_timesteps} in the run)",
                file=sys.stderr,
            )
        else:
            first = self.first_policy
            if first is None:
                self.model = new_ppo(env, stage.ppo, seed)
            else:
                self.model = load_ppo(first, env, stage.ppo, seed, stage.task.observation)
            self.model.num_timesteps = record.end_timesteps
        self._monitor = RolloutMonitor(
            self._at_start,
            self._before_rollout,
            self.after_rollout,
            env.task.max_steps,
            self._progress_bar_label(),
            None if resume is None else resume.update_metrics,
        )
        remaining = stage.stop.max_timesteps - self._attempt_timesteps
        with self._interrupt:
            self.model.learn(total_timesteps=remaining, callback=self._monitor, reset_num_timesteps=False)
        if self._interrupt.requested:  # after the last rollout boundary: the last checkpoint stands
            raise KeyboardInterrupt
        record.timesteps = self.model.num_timesteps - record.start_timesteps
        last_success = None
        spec = stage.stop.spec
        if spec is not None and (spec.keep_best or record.stop_reason is None):
            # The last policy competes for best, or decides a new attempt: PPO updated it
            # once more after the last check.
            last_success = self._logged(self._spec_check())
        self._count_time()
        env.close()
        return last_success

    def _at_start(self) -> bool:
        """Before the first rollout of an attempt; False stops it at once. With keep-best the
        policy handed on competes for best too; if it meets the spec already, the stage has
        nothing left to learn."""
        spec = self.stage.stop.spec
        if spec is not None and spec.keep_best and self.record.best_score is None:
            success = self._logged(self._spec_check())
            if self.record.timesteps >= self.stage.stop.min_timesteps and success >= spec.success_rate:
                self.record.stop_reason = "spec_reached"
        return self.record.stop_reason is None

    def _resume_state(self) -> ResumeState | None:
        """The state of this attempt's checkpoint, if it has one; a checkpoint of an earlier
        attempt (a kill while a new one began) is removed."""
        path = self.stage_dir / CHECKPOINT
        if not path.exists():
            return None
        resume = read_resume_state(path)
        if resume is None:
            raise PolicyLoadError(
                f"{path} holds the learner but not the run's state (an older quadcurr wrote it): it cannot be resumed"
            )
        if resume.record.get("attempt") != self.record.attempt:
            path.unlink()
            return None
        return resume

    def _before_rollout(self) -> None:
        """At a rollout boundary: the checkpoint that a rollout or a Ctrl-C asked for."""
        if self._checkpoint_due or self._interrupt.requested:
            self._checkpoint_due = False
            self._save(CHECKPOINT, resumable=True)
        if self._interrupt.requested:
            raise KeyboardInterrupt

    def after_rollout(self, metrics: dict[str, float]) -> bool:
        """After each rollout (before PPO updates on it): book-keeping, the stop rules, the
        periodic checkpoint (written at the next rollout boundary). Returns whether to go on."""
        stop, record = self.stage.stop, self.record
        previous = record.timesteps
        record.timesteps = self.model.num_timesteps - record.start_timesteps
        elapsed = self._count_time()
        metrics |= {
            "stage_timesteps": record.timesteps,
            "wall_clock_s": record.wall_clock_s,
            "samples_per_s": (record.timesteps - previous) / max(elapsed, 1e-9),
        }
        if "ecr" in metrics:
            record.ecr_history.append((record.timesteps, metrics["ecr"]))
        success = None
        auto = self.stage.auto
        if auto is not None and self._difficulty < 1 and record.timesteps - record.last_difficulty_check_at >= auto.every:
            record.last_difficulty_check_at = record.timesteps
            metrics |= self._difficulty_check()
        elif stop.spec is not None and self._difficulty == 1 and record.timesteps - record.last_eval_at >= stop.spec.every:
            record.last_eval_at = record.timesteps
            result = self._spec_check()
            success = result["eval/success_rate"]
            metrics |= result  # logged with this rollout's metrics
            self._checked_at = self.model.num_timesteps
            if auto is not None:
                metrics |= self._move_difficulty(success)
        if record.timesteps >= stop.min_timesteps and record.stop_reason is None:
            if stop.plateau is not None and plateau_reached(record.ecr_history, stop.plateau.window, stop.plateau.tolerance):
                record.stop_reason = "ecr_plateau"
            elif stop.spec is not None and success is not None and success >= stop.spec.success_rate:
                record.stop_reason = "spec_reached"
        self.log_metrics(metrics, self.model.num_timesteps)
        if record.timesteps - record.last_checkpoint_at >= self.plan.run.checkpoint_every:
            record.last_checkpoint_at = record.timesteps
            self._checkpoint_due = True
        return record.stop_reason is None

    # the automatic curriculum ---------------------------------------------------------------
    @property
    def _difficulty(self) -> float:
        """1 for a stage without an automatic curriculum: its domain is the target."""
        return 1.0 if self.record.difficulty is None else self.record.difficulty

    def _start_distribution(self) -> tuple[InitDomain, DynamicsRanges]:
        stage, auto = self.stage, self.stage.auto
        if auto is None:
            return stage.domain, stage.dynamics
        return start_distribution(auto, stage.domain, stage.dynamics, self._difficulty)

    def _training_starts(self) -> tuple[InitDomain | DomainMixture, DynamicsRanges]:
        """The current domain with the rule's share of target starts mixed in (for training;
        the checks fly the current domain alone)."""
        domain, dynamics = self._start_distribution()
        if self.stage.auto is None:
            return domain, dynamics
        return training_starts(self.stage.auto, self.stage.domain, domain), dynamics

    def _training_task(self) -> TaskSettings:
        """The stage's task as training runs it at the current difficulty."""
        if self.stage.auto is None:
            return self.stage.task
        return task_at(self.stage.auto, self.stage.task, self._difficulty)

    def _difficulty_check(self) -> dict[str, float]:
        """Fly the current policy from the current (scaled) domain and dynamics, drawn
        uniformly; move the difficulty."""
        auto = self.stage.auto
        assert auto is not None
        domain, dynamics = self._start_distribution()
        policy = policy_from_state_dict(self.model.policy.state_dict(), self.plan.policy_header(self.stage))
        result = spec_success_rate(self.plan, self.stage, policy, (domain, dynamics.uniform, auto.trials))
        errors = {  # what a failed check missed by: all flights off by a bias, or a few far ones
            "difficulty/check_pos_error_m_median": result["eval/pos_error_m_median"],
            "difficulty/check_yaw_error_deg_median": result["eval/yaw_error_deg_median"],
        }
        return self._move_difficulty(result["eval/success_rate"]) | errors

    def _move_difficulty(self, success: float) -> dict[str, float]:
        """Apply the rule to a check's ``success``; a change applies to the next episodes, is
        recorded with the success that caused it, and is saved with a checkpoint at the next
        rollout boundary. Returns the metrics to log."""
        auto, record = self.stage.auto, self.record
        assert auto is not None and self.env is not None
        before = self._difficulty
        after = auto.next_difficulty(before, success)
        if after != before:
            record.difficulty = after
            record.difficulty_history.append((record.timesteps, after, success))
            self.env.task.set_start_distribution(*self._training_starts())
            self.env.task.set_out_of_bounds(self._training_task().out_of_bounds)
            record.last_checkpoint_at = record.timesteps
            self._checkpoint_due = True
            print(
                f"stage {self.stage.name}: difficulty {before:.2f} -> {after:.2f} ({success:.1%} met the spec)", file=sys.stderr
            )
        return {"difficulty": after, "difficulty/check_success": success}

    def _spec_check(self) -> dict[str, float]:
        """Score the current policy on the stage's spec check; with keep-best, a new best is
        saved as ``best.zip``."""
        policy = policy_from_state_dict(self.model.policy.state_dict(), self.plan.policy_header(self.stage))
        result = spec_check(self.plan, self.stage, policy)
        record = self.record
        if record.spec_met_at is None and result["eval/success_rate"] >= self.stage.stop.spec.success_rate:
            record.spec_met_at = (record.timesteps, record.wall_clock_s + time.perf_counter() - self._clock)
        score = (result["eval/success_rate"], -result["eval/pos_error_m_median"])
        if self._keep_best and (self.record.best_score is None or score > self.record.best_score):
            self.record.best_score, self.record.best_at = score, self.record.timesteps
            self._save(BEST)
        return result

    def _logged(self, result: dict[str, float]) -> float:
        """Log a spec check on its own; its success rate. Where the last rollout logged a
        check at this step already (an attempt that ends at its cap), the metrics keep that
        one value per step."""
        if self._checked_at != self.model.num_timesteps:
            self.log_metrics(result, self.model.num_timesteps)
        return result["eval/success_rate"]

    def _start_over(self, last_success: float | None) -> bool:
        """After an attempt that reached the cap: begin the next one if the spec check failed
        and attempts are left. The new attempt is recorded before the old checkpoint goes (a
        resume discards a checkpoint of another attempt), so a kill between them loses neither."""
        stage, record = self.stage, self.record
        spec = stage.stop.spec
        if record.stop_reason is not None or spec is None or last_success is None or record.attempt >= stage.stop.attempts:
            return False
        # with keep_best, the best score already counts the last policy
        score = record.best_score[0] if spec.keep_best and record.best_score is not None else last_success
        if score >= spec.success_rate:
            return False
        record.attempt += 1
        record.attempt_start = record.last_eval_at = record.last_checkpoint_at = record.timesteps
        self.save_progress()
        (self.stage_dir / CHECKPOINT).unlink(missing_ok=True)
        self.log_metrics({"attempt": record.attempt}, self.model.num_timesteps)
        print(
            f"stage {stage.name}: spec not met within {stage.stop.max_timesteps:,} steps; attempt "
            f"{record.attempt} of {stage.stop.attempts} starts over from the stage's first policy",
            file=sys.stderr,
        )
        return True

    # helpers --------------------------------------------------------------------------------
    def _save(self, name: str, resumable: bool = False) -> None:
        """The learner; ``resumable``: with the rest of the run's state, for the attempt to
        go on from exactly here, and the progress file after it. A best policy leaves the
        progress file alone: it is written only where a resume can start (an attempt's
        start, a checkpoint, the stage's end)."""
        resume = None
        if resumable:
            assert self._monitor is not None and self.env is not None
            resume = ResumeState.take(self.model, self.env, self._monitor.update_metrics(), dataclasses.asdict(self.record))
        save_checkpoint(self.model, self.stage_dir / name, self.stage.ppo, self.plan.policy_header(self.stage), resume)
        if resumable:
            self.save_progress()

    def _count_time(self) -> float:
        """Add the time since the last call to the stage's wall-clock; return it."""
        now = time.perf_counter()
        elapsed, self._clock = now - self._clock, now
        self.record.wall_clock_s += elapsed
        return elapsed

    def _progress_bar_label(self) -> tuple[str, int, int] | None:
        """(label, total, done) for the attempt's progress bar, or None without one."""
        if not self.plan.run.progress:
            return None
        record, stop = self.record, self.stage.stop
        attempt = f" (attempt {record.attempt}/{stop.attempts})" if record.attempt > 1 else ""
        resumed = f", resumed at {self.resumed_at}" if self.resumed_at is not None else ""
        return f"stage {self.stage.name}{attempt}{resumed}", stop.max_timesteps, self._attempt_timesteps
