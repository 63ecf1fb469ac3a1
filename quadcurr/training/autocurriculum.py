"""An automatic curriculum: one stage whose start distribution grows by itself from hover at
the target to the target domain, driven by measured success on the spec.

A difficulty d ∈ [0, 1] scales the stage's (target) domain towards rest at its centre —
position region, attitude and velocity ranges × d (:meth:`InitDomain.scaled`) — and the spread
of its model mismatch × d; ``phases`` can grow the parts one group after the other (say
positions and yaws first, attitudes and velocities second, the order of Ω2 → Ω3), and a part
in no group starts at the target's full range (no groups at all: the spread of the mismatch
grows alone, every start from the whole domain). Every ``every`` samples the policy flies ``trials`` deterministic
starts from the *current* domain and is scored by the spec: at or above ``raise_at`` of them
meeting it, d rises by ``step``; below ``lower_at`` (a collapse) it falls back by ``step``.
At d = 1 the stage's own spec check (the budget's 1024 flights) takes over, as for any stage:
it stops the stage when met, and a collapse there lowers d again. Nothing else is hand-set:
no intermediate domains, no per-stage caps. ``growing_out_of_bounds`` can end episodes that
leave the exploration region differently while d < 1 than the target's task does at d = 1.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Literal

from quadcurr.configtools import check
from quadcurr.task.domains import DOMAIN_PARTS, DomainMixture, InitDomain
from quadcurr.task.dynamics import DynamicsRanges
from quadcurr.task.settings import TaskSettings


@dataclass(frozen=True)
class AutoCurriculum:
    start: float = 0.0  # the difficulty training begins at (0: every start at the target, at rest)
    step: float = 0.1
    raise_at: float = 0.9  # success on the current domain that raises the difficulty
    lower_at: float = 0.5  # below this it falls back
    every: int = 100_000  # samples between checks below full difficulty
    trials: int = 256  # flights per check below full difficulty
    # the parts of the domain the difficulty grows, one group after the other: with K groups,
    # group k grows over d in [k/K, (k+1)/K]; a part in no group starts at full range; none:
    # only the mismatch spread grows
    phases: tuple[tuple[str, ...], ...] = (DOMAIN_PARTS,)
    # the share of training starts drawn from the full target domain whatever d is (far starts
    # seen early); the checks still fly the current domain alone
    target_share: float = 0.0
    # how leaving the exploration region ends an episode while d < 1 (None: as the stage's
    # task says, at every d); at d = 1 the stage's task decides
    growing_out_of_bounds: Literal["truncate", "terminate"] | None = None

    def __post_init__(self) -> None:
        check(0 <= self.start <= 1, "start", f"must lie in [0, 1], got {self.start}")
        check(0 < self.step <= 1, "step", f"must lie in (0, 1], got {self.step}")
        check(0 < self.raise_at <= 1, "raise_at", f"must lie in (0, 1], got {self.raise_at}")
        check(0 <= self.lower_at < self.raise_at, "lower_at", f"must lie in [0, raise_at = {self.raise_at}), got {self.lower_at}")
        check(self.every > 0, "every", f"must be positive, got {self.every}")
        check(self.trials > 0, "trials", f"must be positive, got {self.trials}")
        check(0 <= self.target_share < 1, "target_share", f"must lie in [0, 1), got {self.target_share}")
        named = [part for phase in self.phases for part in phase]
        check(
            all(self.phases) and set(named) <= set(DOMAIN_PARTS) and len(set(named)) == len(named),
            "phases",
            f"must be groups naming each of {', '.join(DOMAIN_PARTS)} at most once, got {[list(p) for p in self.phases]}",
        )

    def next_difficulty(self, difficulty: float, success: float) -> float:
        """The difficulty after a check at ``difficulty`` that met the spec in ``success``."""
        if success >= self.raise_at:
            return min(1.0, round(difficulty + self.step, 9))
        if success < self.lower_at:
            return max(0.0, round(difficulty - self.step, 9))
        return difficulty


def start_distribution(
    auto: AutoCurriculum, domain: InitDomain, dynamics: DynamicsRanges, difficulty: float
) -> tuple[InitDomain, DynamicsRanges]:
    """The target ``domain`` and ``dynamics`` at ``difficulty`` (the mismatch spread grows
    over the whole range)."""
    count = len(auto.phases)
    for k, parts in enumerate(auto.phases):
        domain = domain.scaled(min(1.0, max(0.0, difficulty * count - k)), parts)
    return domain, dataclasses.replace(dynamics, spread=dynamics.spread * difficulty)


def training_starts(auto: AutoCurriculum, target: InitDomain, current: InitDomain) -> InitDomain | DomainMixture:
    """Where training episodes start at the ``current`` (scaled) domain: it, with
    ``target_share`` of the starts from the ``target`` domain mixed in."""
    if auto.target_share == 0 or current == target:
        return current
    return DomainMixture(current, target, auto.target_share)


def task_at(auto: AutoCurriculum, task: TaskSettings, difficulty: float) -> TaskSettings:
    """The target's ``task`` as training runs it at ``difficulty``."""
    if difficulty >= 1 or auto.growing_out_of_bounds is None:
        return task
    return dataclasses.replace(task, out_of_bounds=auto.growing_out_of_bounds)
