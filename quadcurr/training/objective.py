"""What a training job returns to a sweeper: a number per run, and the median over a trial's seeds.

Hydra's Optuna sweeper tunes on the value the job returns. Tuning RL on one seed tunes to that
seed's luck — between seeds of one setting, samples-to-spec varies by a third or more
(docs/notes/results-2026-12-14.md) — so ``objective.seeds`` makes one job (one Optuna trial) train
the same config once per seed and return the median (``aggregate: median``) or the worst seed
(``aggregate: worst``: a default must hold on every seed, and the median lets a setting that
fails one seed in three win):

- ``samples_to_spec`` (minimize): cumulative samples at which the curriculum's target stage
  first met its spec check; a run that never met it counts as +inf, worse than any that did;
- ``final_success`` (maximize): the success rate of the run's final evaluation
  (``evaluation.scenario``), the view at a fixed training budget.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from quadcurr.configtools import check


@dataclass(frozen=True)
class ObjectiveSettings:
    metric: Literal["samples_to_spec", "final_success"] = "samples_to_spec"
    seeds: tuple[int, ...] | None = None  # None: the run's own seed only
    aggregate: Literal["median", "worst"] = "median"  # over the seeds

    def __post_init__(self) -> None:
        if self.seeds is not None:
            check(len(self.seeds) > 0, "seeds", "a trial needs at least one seed (or null: the run's own)")
            check(len(set(self.seeds)) == len(self.seeds), "seeds", f"must be distinct, got {list(self.seeds)}")


def run_value(summary: Mapping[str, Any], metric: str) -> float:
    """The objective of one finished training run, from its ``summary.json`` contents."""
    if metric == "samples_to_spec":
        reached = summary.get("time_to_spec")
        return math.inf if reached is None else float(reached["samples"])
    evaluation = summary.get("final_evaluation")
    if evaluation is None:
        raise ValueError("the run has no final evaluation (evaluation.enabled=false)")
    return float(evaluation["success_rate"])


def trial_value(values: Iterable[float], metric: str, aggregate: str) -> float:
    """The median over a trial's seeds (+inf if at least half of them never met the spec), or
    the worst of them: the most samples, or the lowest final success."""
    array = np.asarray(list(values), dtype=float)
    if aggregate == "median":
        return float(np.median(array))
    return float(array.max() if metric == "samples_to_spec" else array.min())


def never_whatever_the_rest(values: Iterable[float], seeds: int, aggregate: str) -> bool:
    """Whether the trial's value over ``seeds`` is +inf already, whatever the seeds not run yet
    give (a search need not train them): the worst is +inf once one seed never met the spec;
    the median — the middle value, for an even number the upper of the two middle ones — once
    half the seeds, rounded up, never did."""
    never = sum(math.isinf(v) and v > 0 for v in values)
    return never >= (1 if aggregate == "worst" else math.ceil(seeds / 2))


def as_json_number(value: float) -> float | None:
    """JSON has no infinity: a run that never met the spec is written as null."""
    return None if math.isinf(value) else value
