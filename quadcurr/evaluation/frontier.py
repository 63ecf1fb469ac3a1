"""The feasibility frontier: how often each controller meets the spec as the vehicles it flies
spread from the model through the realistic set to the stress set, at each control rate.

A controller that is told each drone's true dynamics (``reference``) marks what is physically
possible at the spec and the rate; a learned or PID controller below it is the limit, not the
physics. Every point is one ``quadcurr evaluate scenario=mismatch`` with its held-out set.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import pandas as pd
from omegaconf import DictConfig, OmegaConf

from quadcurr.configtools import to_plain
from quadcurr.controllers.learned import LearnedPolicy
from quadcurr.errors import ConfigError
from quadcurr.evaluation.evaluator import EvaluationRequest, load_request, score_evaluation

FRONTIER_KEYS = ("sets", "controllers", "spreads", "control_hz")
POLICY_CONTROLLERS = ("ppo", "ppo_observed", "exported")  # ppo_observed: the old name of ppo with observers=


@dataclass(frozen=True)
class Point:
    """One evaluation on the frontier: a set of vehicles at a spread, a controller, a rate."""

    set_name: str
    spread: float
    controller: str
    control_hz: int
    position: float  # where it sits on the figure's axis


def frontier_points(cfg: DictConfig) -> list[Point]:
    """The first set at every spread, each further set at its own full spread, for every
    controller at every rate; checked before anything is flown."""
    sets, controllers = list(cfg.sets), list(cfg.controllers)
    spreads, rates = [float(s) for s in cfg.spreads], [int(r) for r in cfg.control_hz]
    if not sets or not controllers or not spreads or not rates:
        raise ConfigError("sets", "the frontier needs at least one set, controller, spread and control rate")
    if any(not 0.0 <= s <= 1.0 for s in spreads) or spreads != sorted(spreads):
        raise ConfigError("spreads", f"must rise within [0, 1], got {spreads}")
    axis = [(sets[0], s, s) for s in spreads] + [(name, 1.0, spreads[-1] + 0.25 * (k + 1)) for k, name in enumerate(sets[1:])]
    return [Point(name, s, c, hz, x) for c in controllers for hz in rates for name, s, x in axis]


def point_config(cfg: DictConfig, point: Point) -> DictConfig:
    """The ``quadcurr evaluate`` config of ``point``."""
    plain = {k: v for k, v in to_plain(cfg).items() if k not in FRONTIER_KEYS}
    plain["controller"] = to_plain(cfg.controllers[point.controller])
    if plain["controller"].get("name") not in POLICY_CONTROLLERS:
        plain["policy"] = plain["observers"] = None  # ``policy=`` and ``observers=`` are the learned controller's
    plain["sim"] = {**plain.get("sim", {}), "control_hz": point.control_hz}
    plain["scenario"] = {**plain["scenario"], "held_out": {**to_plain(cfg.sets[point.set_name]), "spread": point.spread}}
    return OmegaConf.create(copy.deepcopy(plain))


def requests(cfg: DictConfig) -> Iterator[tuple[Point, EvaluationRequest]]:
    """Every point's validated request; a learned policy flies only at the rate it was trained at."""
    for point in frontier_points(cfg):
        request = load_request(point_config(cfg, point), check_rate=False)
        controller = request.controller
        if isinstance(controller, LearnedPolicy) and not controller.flies_at(request.sim.dt):
            continue
        yield point, request


def measure(cfg: DictConfig, report: Callable[[str], None] = print) -> pd.DataFrame:
    """Fly every point; one row each with its success rate."""
    rows = []
    planned = list(requests(cfg))  # every config checked before the first flight
    for k, (point, request) in enumerate(planned, 1):
        _, trials, metrics = score_evaluation(request)
        rate = metrics["overall"]["success_rate"]
        rows.append({**vars(point), "trials": len(trials), "success_rate": rate})
        report(
            f"[{k}/{len(planned)}] {point.controller} at {point.control_hz} Hz, {point.set_name} ×{point.spread:g}: {rate:.1%}"
        )
    return pd.DataFrame(rows)


def frontier_figure(table: pd.DataFrame, path: Path) -> None:
    """Success against spread, a line per controller and rate."""
    fig, ax = plt.subplots(figsize=(9.5, 4.5))
    styles = {rate: style for rate, style in zip(sorted(table["control_hz"].unique()), ["-", "--", ":", "-."] * 4)}
    colors = {name: plt.get_cmap("tab10")(i) for i, name in enumerate(dict.fromkeys(table["controller"]))}
    for (controller, rate), line in table.groupby(["controller", "control_hz"], sort=False):
        line = line.sort_values("position")
        ax.plot(
            line["position"],
            100 * line["success_rate"],
            styles[rate],
            marker="o",
            color=colors[controller],
            label=f"{controller}, {rate} Hz",
        )
    ticks = table.drop_duplicates("position").sort_values("position")
    first = ticks["set_name"].iloc[0]
    ax.set_xticks(ticks["position"], [f"{s:g}" if n == first else n for n, s in zip(ticks["set_name"], ticks["spread"])])
    ax.set_xlabel(f"spread of the {first} set (0: the model), then the wider sets")
    ax.set_ylabel("met the spec (%)")
    ax.set_ylim(0, 102)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
