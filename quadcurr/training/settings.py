"""Settings of PPO, of a distillation stage and of a stage's stop criteria."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Literal

from quadcurr.configtools import check, check_positive_or_null
from quadcurr.tracking import TrackingSettings

# network settings added after the checkpoint format, with what a checkpoint without them did
NETWORK_SETTINGS_ADDED_LATER = {"pin_hover": False}


@dataclass(frozen=True)
class PPOSettings:
    """Stable-Baselines3 PPO and its MlpPolicy (the paper's Table I in ``conf/ppo/paper.yaml``)."""

    n_envs: int = 256
    n_steps: int = 64
    batch_size: int = 8192
    n_epochs: int = 10
    learning_rate: float = 3e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.0
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    target_kl: float | None = None  # stop an update's epochs once the approximate KL exceeds 1.5× this
    actor: tuple[int, ...] = (64, 64)
    critic: tuple[int, ...] = (64, 64)
    activation: Literal["tanh", "relu"] = "tanh"
    # The initial exploration noise of a learner built from scratch; a stage that starts from a
    # checkpoint goes on with the noise the checkpoint learned.
    log_std_init: float = 0.0
    # tanh on the Gaussian mean: SB3's unbounded mean drifts past the [-1, 1] clip and freezes
    # learning (training/policy.py); false gives SB3's stock MlpPolicy.
    bounded_mean: bool = True
    # The actor's mean at rest at the target (memory fresh) is exactly hover: its pre-tanh output
    # there is subtracted everywhere (training/policy.py), so training cannot drift the hover point.
    pin_hover: bool = False
    torch_threads: int = 1

    def __post_init__(self) -> None:
        for name in ("n_envs", "n_steps", "batch_size", "n_epochs", "torch_threads"):
            check(getattr(self, name) >= 1, name, f"must be at least 1, got {getattr(self, name)}")
        check_positive_or_null(self.target_kl, "target_kl")
        check(self.learning_rate > 0, "learning_rate", f"must be positive, got {self.learning_rate}")
        check(0 < self.gamma <= 1, "gamma", f"must lie in (0, 1], got {self.gamma}")
        check(0 <= self.gae_lambda <= 1, "gae_lambda", f"must lie in [0, 1], got {self.gae_lambda}")
        check(
            self.bounded_mean or not self.pin_hover, "pin_hover", "needs bounded_mean: true (the pinned actor squashes its mean)"
        )
        check(
            self.batch_size <= self.n_envs * self.n_steps,
            "batch_size",
            f"{self.batch_size} exceeds the rollout of n_envs·n_steps = {self.n_envs * self.n_steps}",
        )

    @property
    def rollout_size(self) -> int:
        return self.n_envs * self.n_steps

    @property
    def network(self) -> dict[str, object]:
        """What fixes the learner's networks: a checkpoint only loads into the same."""
        return {
            "actor": list(self.actor),
            "critic": list(self.critic),
            "activation": self.activation,
            "bounded_mean": self.bounded_mean,
            "pin_hover": self.pin_hover,
        }

    def network_differences(self, saved: Mapping[str, object]) -> list[str]:
        """``key: saved …, config …`` for each network setting where ``saved`` differs (a
        checkpoint from before a setting existed has that setting's old behaviour)."""
        saved = dict(NETWORK_SETTINGS_ADDED_LATER) | dict(saved)
        return [
            f"{key}: checkpoint {saved.get(key)!r}, config {value!r}"
            for key, value in self.network.items()
            if saved.get(key) != value
        ]


@dataclass(frozen=True)
class DistillSettings:
    """``stage.distill``: the stage imitates the reference controller (told each drone's
    dynamics) by DAgger instead of learning by PPO (``training/distill.py``)."""

    iterations: int = 12
    flights: int = 300  # per iteration: starts from the stage's domain, drones from its dynamics
    seconds: float = 8.0  # each flight (the robust protocol's length: approach and hold)
    # per iteration, the last repeating: the share of steps the teacher flies; the student the rest
    teacher_share: tuple[float, ...] = (1.0, 0.5, 0.25, 0.0)
    epochs: int = 30  # over everything recorded so far, after each iteration
    learning_rate: float = 1e-3
    batch_size: int = 4096

    def __post_init__(self) -> None:
        for name in ("iterations", "flights", "epochs", "batch_size"):
            value = getattr(self, name)
            check(isinstance(value, int) and value >= 1, name, f"must be a positive integer, got {value!r}")
        check(self.seconds > 0, "seconds", f"must be positive, got {self.seconds}")
        check(self.learning_rate > 0, "learning_rate", f"must be positive, got {self.learning_rate}")
        check(len(self.teacher_share) > 0, "teacher_share", "needs at least one share")
        check(
            all(0 <= v <= 1 for v in self.teacher_share), "teacher_share", f"shares lie in [0, 1], got {list(self.teacher_share)}"
        )

    def share(self, iteration: int) -> float:
        """The teacher's share of the steps in ``iteration`` (from 0)."""
        return self.teacher_share[min(iteration, len(self.teacher_share) - 1)]


@dataclass(frozen=True)
class PlateauRule:
    """ECR counts as stable when, over the last ``window`` timesteps, its per-rollout values
    stay within ``tolerance`` · |their mean| of each other (the paper: ≥ 1M steps)."""

    window: int = 1_000_000
    tolerance: float = 0.05

    def __post_init__(self) -> None:
        check(self.window > 0, "window", f"must be positive, got {self.window}")
        check(self.tolerance >= 0, "tolerance", f"must be non-negative, got {self.tolerance}")


@dataclass(frozen=True)
class SpecRule:
    """Periodic deterministic flights from the stage's domain, scored by the spec: stop once
    ``success_rate`` of them meet it. No defaults: the values in effect are the budget's
    (``conf/budget/*.yaml``), and a stage that sets a rule of its own sets all of it."""

    every: int  # timesteps between evaluations
    trials: int
    seconds: float
    success_rate: float
    # Hand on the policy that scored best in these evaluations (the last one included), not
    # simply the last: more training can lower the success rate while the ECR still rises.
    keep_best: bool

    def __post_init__(self) -> None:
        check(self.every > 0, "every", f"must be positive, got {self.every}")
        check(self.trials > 0, "trials", f"must be positive, got {self.trials}")
        check(self.seconds > 1, "seconds", f"must exceed 1 s, got {self.seconds}")
        check(0 < self.success_rate <= 1, "success_rate", f"must lie in (0, 1], got {self.success_rate}")


@dataclass(frozen=True)
class StopSettings:
    """When a stage ends: a timestep cap always; an ECR plateau and a spec check optionally.

    ``attempts``: a stage whose spec check still fails when it reaches ``max_timesteps``
    starts over from the policy it began with, on a fresh seed, until it has made this many
    attempts (each with the full cap; every sample counts). Without a spec check nothing
    can fail, so there is one attempt.
    """

    max_timesteps: int = 1_000_000
    min_timesteps: int = 0
    plateau: PlateauRule | None = None
    spec: SpecRule | None = None
    attempts: int = 1

    def __post_init__(self) -> None:
        check(self.max_timesteps > 0, "max_timesteps", f"must be positive, got {self.max_timesteps}")
        check(self.attempts >= 1, "attempts", f"must be at least 1, got {self.attempts}")
        check(
            0 <= self.min_timesteps <= self.max_timesteps,
            "min_timesteps",
            f"must lie in [0, max_timesteps = {self.max_timesteps}], got {self.min_timesteps}",
        )


@dataclass(frozen=True)
class RunSettings:
    """What the whole run shares: its seed, checkpoint period, progress bars, MLflow."""

    seed: int = 0
    checkpoint_every: int = 500_000
    progress: bool = True
    tracking: TrackingSettings = field(default_factory=TrackingSettings)
    init_from: str | None = None  # a stage checkpoint (.zip) the first stage starts from (fine-tuning)
