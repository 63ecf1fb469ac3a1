"""A stage that learns by imitation instead of PPO: DAgger from the reference controller.

The reference controller (``controllers/reference.py``) is told each drone's true dynamics and
meets the spec on about 99 % of the realistic spread, which no policy PPO trained here does
(docs/notes/distillation-2026-12-25.md). A distillation stage flies the stage's domain on
drones drawn from the stage's dynamics, each step with the teacher's or the student's action
(the teacher's with probability ``teacher_share``, per iteration), records what the student
observed beside the action that would have given the teacher's motor commands, and fits the
student's actor to everything recorded so far (Ross et al., DAgger, 2011). The student sees
only what it sees when deployed; what it must learn is to act as if it knew the drone.

The learner stays a Stable-Baselines3 PPO model (its actor is what is fitted), so the
stage's checkpoints, its hand-off, a later PPO stage and every tool that reads a stage work
as after a PPO stage. A checkpoint after each iteration (the learner, with the data and the
record in its zip) lets a killed run go on from the next one, as if never killed.
"""

from __future__ import annotations

import dataclasses
import io
import json
import sys
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.controllers.loading import policy_from_state_dict
from quadcurr.controllers.reference import ReferenceController, ReferenceWeights
from quadcurr.envs.vec_env import QuadVecEnv
from quadcurr.errors import PolicyLoadError
from quadcurr.evaluation.metrics import trial_metrics
from quadcurr.evaluation.rollout import draw_mismatch, fly
from quadcurr.runfiles import BEST, CHECKPOINT, FINAL
from quadcurr.sim import make_simulator
from quadcurr.sim.perturbation import Perturbation
from quadcurr.training.ppo import load_ppo, new_ppo, save_checkpoint
from quadcurr.training.progress import StageProgress
from quadcurr.training.settings import DistillSettings
from quadcurr.training.stage import StageJob, spec_check

DATA_ARRAYS, DATA_VALUES = "distill_data.npz", "distill_state.json"  # in a checkpoint's zip


class TeacherAndStudent:
    """A controller for :func:`fly`: each step and drone, the teacher's or the student's
    action (the teacher's with probability ``teacher_share``), recording the student's
    observation and the action that gives the teacher's RPMs."""

    name = "distill"

    def __init__(self, student: LearnedPolicy, teacher: ReferenceController, teacher_share: float, seed: int) -> None:
        self.student, self.teacher, self.teacher_share = student, teacher, teacher_share
        self.rng = np.random.default_rng(seed)
        self.observations: list[np.ndarray] = []
        self.labels: list[np.ndarray] = []

    def know(self, truth: Perturbation | None) -> None:
        self.teacher.know(truth)

    def reset(self, n: int) -> None:
        self.student.reset(n)
        self.teacher.reset(n)

    def __call__(self, states: np.ndarray, targets: np.ndarray) -> np.ndarray:
        obs = self.student.observe(states, targets)
        label = self.student.actions_for(self.teacher.advise(states, targets))
        self.observations.append(obs.astype(np.float32))
        self.labels.append(label.astype(np.float32))
        teacher_flies = self.rng.random(len(states)) < self.teacher_share
        actions = np.where(teacher_flies[:, None], label, self.student.actions(obs))
        rpm = self.student.command(states, actions)
        self.teacher.follow(rpm)
        return rpm


def fit_actor(policy: torch.nn.Module, observations: np.ndarray, labels: np.ndarray, s: DistillSettings, seed: int) -> float:
    """Fit the actor's mean action to ``labels`` (mean squared error, Adam); the critic and
    the exploration noise are left as they are. Returns the last epoch's error."""
    actor = [*policy.mlp_extractor.policy_net.parameters(), *policy.action_net.parameters()]
    optimizer = torch.optim.Adam(actor, lr=s.learning_rate)
    generator = torch.Generator().manual_seed(seed)
    x, y = torch.as_tensor(observations), torch.as_tensor(labels)
    loss_sum = 0.0
    for _ in range(s.epochs):
        loss_sum = 0.0
        for batch in torch.randperm(len(x), generator=generator).split(s.batch_size):
            mean = policy.get_distribution(x[batch]).distribution.mean
            loss = torch.mean((mean - y[batch]) ** 2)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            loss_sum += loss.item() * len(batch)
    return loss_sum / len(x)


@dataclass
class Recorded:
    """What the iterations so far recorded, how many there were, and the stage's record as
    it stood after the last of them: a checkpoint's resume state, stored in its zip."""

    observations: np.ndarray
    labels: np.ndarray
    iterations: int
    record: dict[str, Any]

    def write(self, archive: zipfile.ZipFile) -> None:
        buffer = io.BytesIO()
        np.savez(buffer, observations=self.observations, labels=self.labels)
        archive.writestr(DATA_ARRAYS, buffer.getvalue())
        archive.writestr(DATA_VALUES, json.dumps({"iterations": self.iterations, "record": self.record}))

    @classmethod
    def read(cls, path: Path) -> Recorded:
        try:
            with zipfile.ZipFile(path) as archive:
                with np.load(io.BytesIO(archive.read(DATA_ARRAYS)), allow_pickle=False) as data:
                    observations, labels = data["observations"], data["labels"]
                values = json.loads(archive.read(DATA_VALUES))
        except (OSError, zipfile.BadZipFile, ValueError, KeyError) as exc:
            raise PolicyLoadError(f"{path}: not a distillation checkpoint ({exc})") from None
        return cls(observations, labels, int(values["iterations"]), values["record"])


class DistillRun(StageJob):
    """A distillation stage, run as the runner runs a PPO stage (:class:`StageJob`)."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        assert self.stage.distill is not None
        self.settings: DistillSettings = self.stage.distill
        self.steps = int(round(self.settings.seconds / self.plan.sim.dt))

    def run(self) -> None:
        stage, record, s = self.stage, self.record, self.settings
        clock = time.perf_counter()
        torch.set_num_threads(stage.ppo.torch_threads)
        seed = self.plan.run.seed * 1000 + self.index
        env = QuadVecEnv(stage.ppo.n_envs, self.plan.vehicle, self.plan.sim, stage.task, stage.domain, seed, stage.dynamics)
        recorded = self._resumed()
        if recorded is not None:
            record.take(StageProgress.from_dict(recorded.record))
            model = load_ppo(self.stage_dir / CHECKPOINT, env, stage.ppo, seed, stage.task.observation)
            print(f"resuming stage {stage.name} after iteration {recorded.iterations} of {s.iterations}", file=sys.stderr)
        elif self.first_policy is not None:
            model = load_ppo(self.first_policy, env, stage.ppo, seed, stage.task.observation)
        else:
            model = new_ppo(env, stage.ppo, seed)
        model.num_timesteps = record.start_timesteps + record.timesteps
        done = 0 if recorded is None else recorded.iterations
        for iteration in range(done, s.iterations):
            flown, observations, labels = self._fly(model, iteration, seed)
            recorded = self._gathered(recorded, observations, labels)
            error = fit_actor(model.policy, recorded.observations, recorded.labels, s, seed * 1000 + iteration)
            record.timesteps += len(labels)
            model.num_timesteps = record.start_timesteps + record.timesteps
            metrics = {
                "distill/iteration": iteration + 1,
                "distill/teacher_share": s.share(iteration),
                "distill/flown_success_rate": flown,
                "distill/actor_mse": error,
                "stage_timesteps": record.timesteps,
            }
            metrics |= self._check(model)
            record.wall_clock_s += time.perf_counter() - clock
            clock = time.perf_counter()
            metrics["wall_clock_s"] = record.wall_clock_s
            self.log_metrics(metrics, model.num_timesteps)
            if self.plan.run.progress:
                checked = metrics.get("eval/success_rate")
                spec = "" if checked is None else f", spec check {checked:.1%}"
                print(
                    f"stage {stage.name}: iteration {iteration + 1}/{s.iterations}, teacher share {s.share(iteration):g}, "
                    f"flown {flown:.1%}, actor error {error:.4f}{spec}",
                    file=sys.stderr,
                )
            self._checkpoint(model, recorded)
            if record.stop_reason is not None:
                break
        record.stop_reason = record.stop_reason or "iterations"
        self._hand_on(lambda: self._save(model, FINAL))
        env.close()

    def _resumed(self) -> Recorded | None:
        checkpoint = self.stage_dir / CHECKPOINT
        return Recorded.read(checkpoint) if checkpoint.exists() else None

    def _fly(self, model: torch.nn.Module, iteration: int, seed: int) -> tuple[float, np.ndarray, np.ndarray]:
        """One iteration's flights: their success rate and what they recorded."""
        s, stage, plan = self.settings, self.stage, self.plan
        flight_seed = seed * 1000 + iteration
        student = policy_from_state_dict(model.policy.state_dict(), plan.policy_header(stage))
        teacher = ReferenceController(plan.vehicle, ReferenceWeights(), plan.sim)
        flyer = TeacherAndStudent(student, teacher, s.share(iteration), flight_seed)
        starts = stage.domain.sample(np.random.default_rng(flight_seed), s.flights)
        targets = np.tile(np.asarray(stage.task.target.as_array()), (s.flights, 1))
        mismatch = draw_mismatch(stage.dynamics, s.flights, flight_seed, plan.sim.physics_hz, plan.vehicle)
        sim = make_simulator(plan.vehicle, plan.sim, s.flights)
        try:
            flights = fly(sim, flyer, starts, targets, self.steps, mismatch=mismatch)
        finally:
            sim.close()
        success = float(trial_metrics(flights.t, flights.states, flights.targets)["success"].mean())
        return success, np.concatenate(flyer.observations), np.concatenate(flyer.labels)

    @staticmethod
    def _gathered(recorded: Recorded | None, observations: np.ndarray, labels: np.ndarray) -> Recorded:
        """Everything recorded so far with one more iteration's (the record is filled in
        when it is saved)."""
        if recorded is None:
            return Recorded(observations, labels, 1, {})
        both = np.concatenate([recorded.observations, observations]), np.concatenate([recorded.labels, labels])
        return Recorded(*both, recorded.iterations + 1, {})

    def _check(self, model: torch.nn.Module) -> dict[str, float]:
        """The stage's spec check, if it has one; a new best is kept (``best.zip``) and a
        check that meets the spec stops the stage."""
        spec, record = self.stage.stop.spec, self.record
        if spec is None:
            return {}
        policy = policy_from_state_dict(model.policy.state_dict(), self.plan.policy_header(self.stage))
        result = spec_check(self.plan, self.stage, policy)
        score = (result["eval/success_rate"], -result["eval/pos_error_m_median"])
        if self._keep_best and (record.best_score is None or score > record.best_score):
            record.best_score, record.best_at = score, record.timesteps
            self._save(model, BEST)
        if result["eval/success_rate"] >= spec.success_rate and record.timesteps >= self.stage.stop.min_timesteps:
            record.spec_met_at = record.spec_met_at or (record.timesteps, record.wall_clock_s)
            record.stop_reason = "spec_reached"
        return result

    def _checkpoint(self, model: torch.nn.Module, recorded: Recorded) -> None:
        """The learner, the data and the record after an iteration, in one file, then the
        progress file: a resume goes on from the next iteration."""
        recorded.record = dataclasses.asdict(self.record)
        self._save(model, CHECKPOINT, recorded)
        self.save_progress()

    def _save(self, model: torch.nn.Module, name: str, recorded: Recorded | None = None) -> None:
        save_checkpoint(model, self.stage_dir / name, self.stage.ppo, self.plan.policy_header(self.stage), recorded)
