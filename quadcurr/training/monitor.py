"""What happens during a stage, at every rollout: ECR bookkeeping, metrics, stop criteria,
periodic checkpoints and the progress bar — one SB3 callback."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import policy_from_state_dict
from quadcurr.evaluation.metrics import trial_metrics
from quadcurr.evaluation.rollout import fly
from quadcurr.sim import make_simulator
from quadcurr.training.curriculum import Stage, TrainPlan

EVAL_SEED = 12345
UPDATE_METRICS = ("train/approx_kl", "train/clip_fraction", "train/value_loss", "train/policy_gradient_loss",
                  "train/entropy_loss", "train/std", "train/explained_variance")  # fmt: skip


@dataclass
class StageProgress:
    """A stage's running record; saved with each checkpoint so a resume continues it."""

    name: str
    start_timesteps: int = 0  # the model's cumulative timesteps when the stage began
    timesteps: int = 0  # over all attempts
    wall_clock_s: float = 0.0
    attempt: int = 1
    attempt_start: int = 0  # stage timesteps when the current attempt began
    ecr_history: list[tuple[int, float]] = field(default_factory=list)  # (stage timesteps, ECR)
    last_checkpoint_at: int = 0
    last_eval_at: int = 0
    best_score: tuple[float, float] | None = None  # (success rate, −median position error)
    best_at: int | None = None
    stop_reason: str | None = None
    run_id: str | None = None

    @property
    def final_ecr(self) -> float | None:
        return self.ecr_history[-1][1] if self.ecr_history else None


def plateau_reached(history: list[tuple[int, float]], window: int, tolerance: float) -> bool:
    """ECR stable over the last ``window`` timesteps (the history must span the window)."""
    if not history or history[-1][0] - history[0][0] < window:
        return False
    recent = [ecr for t, ecr in history if t >= history[-1][0] - window]
    spread = max(recent) - min(recent)
    return spread <= tolerance * abs(float(np.mean(recent)))


def spec_success_rate(plan: TrainPlan, stage: Stage, policy: LearnedPolicy) -> dict[str, float]:
    """Deterministic flights from the stage's domain, scored by the specification."""
    rule = stage.stop.spec
    assert rule is not None
    sim = make_simulator(plan.vehicle, plan.sim, rule.trials)
    starts = stage.domain.sample(np.random.default_rng(EVAL_SEED), rule.trials)
    targets = np.tile(np.asarray(stage.task.target.as_array()), (rule.trials, 1))
    flights = fly(sim, policy, starts, targets, int(round(rule.seconds / plan.sim.dt)))
    sim.close()
    results = trial_metrics(flights.t, flights.states, flights.targets)
    return {
        "eval/success_rate": float(results["success"].mean()),
        "eval/pos_error_m_median": float(np.median(results["pos_error_m"])),
        "eval/yaw_error_deg_median": float(np.median(results["yaw_error_deg"])),
    }


def current_policy(model: Any, plan: TrainPlan, stage: Stage) -> LearnedPolicy:
    """The learner's deterministic policy right now, as the controller users deploy."""
    return policy_from_state_dict(model.policy.state_dict(), stage.policy_header(plan.vehicle))


class StageMonitor(BaseCallback):
    def __init__(
        self,
        plan: TrainPlan,
        stage: Stage,
        progress: StageProgress,
        log_metrics: Callable[[dict[str, float], int], None],
        save_checkpoint: Callable[[], None],
        save_best: Callable[[], None],
        max_episode_steps: int,
        started: float,
    ) -> None:
        """``started``: ``time.perf_counter()`` when the stage's setup began, so its wall-clock
        includes building the envs and loading the model."""
        super().__init__()
        self.plan, self.stage, self.record = plan, stage, progress
        self.log_metrics, self.save_checkpoint, self.save_best = log_metrics, save_checkpoint, save_best
        self.max_episode_steps = max_episode_steps
        self._returns: list[float] = []
        self._lengths: list[int] = []
        self._stop = False
        self._clock = started
        self._bar = None

    # SB3 hooks -----------------------------------------------------------------------------
    def _on_training_start(self) -> None:
        spec = self.stage.stop.spec
        if spec is not None and spec.keep_best and self.record.best_score is None:
            # The policy handed on competes for best too; if it meets this stage's spec
            # already, the stage has nothing left to learn.
            result = self.evaluate_now()
            self.log_metrics(result, self.model.num_timesteps)
            if self.record.timesteps >= self.stage.stop.min_timesteps and result["eval/success_rate"] >= spec.success_rate:
                self._finish("spec_reached")
        if self.plan.run.progress:
            from tqdm import tqdm

            attempt = f" (attempt {self.record.attempt}/{self.stage.stop.attempts})" if self.record.attempt > 1 else ""
            self._bar = tqdm(
                total=self.stage.stop.max_timesteps, initial=self._attempt_timesteps,
                desc=f"stage {self.stage.name}{attempt}", unit="step", unit_scale=True, dynamic_ncols=True,
            )  # fmt: skip

    def _on_step(self) -> bool:
        for info in self.locals["infos"]:
            episode = info.get("episode")
            if episode is not None:
                self._returns.append(episode["r"])
                self._lengths.append(episode["l"])
        return not self._stop

    def _on_rollout_end(self) -> None:
        now = time.perf_counter()
        previous = self.record.timesteps
        self.record.timesteps = self.model.num_timesteps - self.record.start_timesteps
        self.record.wall_clock_s += now - self._clock
        elapsed, self._clock = now - self._clock, now
        metrics: dict[str, float] = {
            "stage_timesteps": self.record.timesteps,
            "wall_clock_s": self.record.wall_clock_s,
            "samples_per_s": (self.record.timesteps - previous) / max(elapsed, 1e-9),
        }
        if self._returns:
            ecr = float(np.mean(self._returns))
            self.record.ecr_history.append((self.record.timesteps, ecr))
            lengths = np.asarray(self._lengths)
            metrics |= {
                "ecr": ecr,
                "episode_length": float(lengths.mean()),
                "truncation_rate": float(np.mean(lengths < self.max_episode_steps)),
            }
            self._returns, self._lengths = [], []
        metrics |= self._last_update()
        self._check_stop(metrics)
        self.log_metrics(metrics, self.model.num_timesteps)
        if self.record.timesteps - self.record.last_checkpoint_at >= self.plan.run.checkpoint_every:
            self.record.last_checkpoint_at = self.record.timesteps
            self.save_checkpoint()
        if self._bar is not None:
            self._bar.update(self._attempt_timesteps - self._bar.n)
            self._bar.set_postfix(ecr=f"{metrics.get('ecr', float('nan')):.0f}", refresh=False)

    def _last_update(self) -> dict[str, float]:
        """SB3's statistics of the latest PPO update (KL, clip fraction, losses, noise std):
        they are recorded after its log dump, so at rollout end they are the previous update's."""
        values = self.model.logger.name_to_value
        return {key: float(values[key]) for key in UPDATE_METRICS if key in values}

    @property
    def _attempt_timesteps(self) -> int:
        return self.record.timesteps - self.record.attempt_start

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._bar.close()

    def stop_clock(self) -> None:
        """Count the time since the last rollout (final evaluation, saving) into the stage."""
        now = time.perf_counter()
        self.record.wall_clock_s += now - self._clock
        self._clock = now

    # stop criteria ---------------------------------------------------------------------------
    def _check_stop(self, metrics: dict[str, float]) -> None:
        stop, record = self.stage.stop, self.record
        success = None
        if stop.spec is not None and record.timesteps - record.last_eval_at >= stop.spec.every:
            record.last_eval_at = record.timesteps
            result = self.evaluate_now()
            metrics |= result
            success = result["eval/success_rate"]
        if record.timesteps < stop.min_timesteps:
            return
        if stop.plateau is not None and plateau_reached(record.ecr_history, stop.plateau.window, stop.plateau.tolerance):
            self._finish("ecr_plateau")
        if stop.spec is not None and success is not None and success >= stop.spec.success_rate:
            self._finish("spec_reached")

    def evaluate_now(self) -> dict[str, float]:
        """The spec evaluation of the current policy; with ``keep_best``, a new best is saved."""
        rule = self.stage.stop.spec
        assert rule is not None
        result = spec_success_rate(self.plan, self.stage, current_policy(self.model, self.plan, self.stage))
        score = (result["eval/success_rate"], -result["eval/pos_error_m_median"])
        if rule.keep_best and (self.record.best_score is None or score > tuple(self.record.best_score)):
            self.record.best_score, self.record.best_at = score, self.record.timesteps
            self.save_best()
        return result

    def _finish(self, reason: str) -> None:
        if not self._stop:
            self._stop, self.record.stop_reason = True, reason
