"""What the evaluator flies: the paper's robustness protocol, an inspection mission, pushes.

Each scenario turns its trials and a seed into a :class:`FlightPlan`: start states, a target per
control step, optional velocity kicks, and the *segments* that are scored. A segment is one
flight's stretch with one target (a robust trial, an inspection waypoint, the time after a
push); every segment is scored by the same docs/specification.md §3 definitions, measured from its start.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Literal

import numpy as np

from quadcurr.configtools import build, check, to_plain
from quadcurr.errors import ConfigError
from quadcurr.evaluation.rollout import Mismatch
from quadcurr.task.domains import InitDomain, PositionRegion
from quadcurr.task.dynamics import DynamicsRanges
from quadcurr.task.settings import Target


@dataclass(frozen=True)
class Segment:
    group: str  # region, waypoint or push label
    trial: int  # index of the flight
    first: int  # control step where the segment starts
    last: int  # control step where it ends (inclusive)


@dataclass
class FlightPlan:
    starts: np.ndarray  # (N, 12)
    targets: np.ndarray  # (N, steps + 1, 4)
    steps: int
    segments: list[Segment]
    kicks: dict[int, np.ndarray] = field(default_factory=dict)  # step -> (N, 3) Δv
    mismatch: Mismatch | None = None  # per flight: model mismatch and observation noise

    def subset(self, trials: np.ndarray) -> FlightPlan:
        """The same plan for a subset of the flights (for parallel workers); segments dropped."""
        kicks = {k: v[trials] for k, v in self.kicks.items()}
        mismatch = None if self.mismatch is None else self.mismatch.subset(trials)
        return FlightPlan(self.starts[trials], self.targets[trials], self.steps, [], kicks, mismatch)


def split_evenly(total: int, groups: int) -> list[int]:
    """``total`` trials over ``groups`` groups, the first ones getting the remainder."""
    return [total // groups + (1 if i < total % groups else 0) for i in range(groups)]


def _steps(seconds: float, dt: float) -> int:
    return int(round(seconds / dt))


@dataclass(frozen=True)
class RobustScenario:
    """Paper §VI: starts in regions A, B, C with Ω3's attitude and velocities, 8 s each."""

    name: Literal["robust"] = "robust"
    group_key: ClassVar[str] = "regions"
    regions: dict[str, PositionRegion] = field(default_factory=dict)
    start: InitDomain = InitDomain()  # attitude and velocity ranges; its position is unused
    target: Target = Target()
    seconds: float = 8.0
    trials: int = 30  # in total, split evenly over the regions

    def __post_init__(self) -> None:
        check(len(self.regions) > 0, "regions", "needs at least one region")
        check(self.seconds > 1, "seconds", f"must exceed 1 s, got {self.seconds}")
        check(
            self.trials >= len(self.regions), "trials", f"needs at least one per region ({len(self.regions)}), got {self.trials}"
        )

    @property
    def duration_s(self) -> float:
        return self.seconds

    def plan(self, seed: int, dt: float, mass: float) -> FlightPlan:
        trials = self.trials
        rng = np.random.default_rng(seed)
        steps = _steps(self.seconds, dt)
        starts, segments = [], []
        for (label, region), count in zip(self.regions.items(), split_evenly(trials, len(self.regions))):
            starts.append(dataclasses.replace(self.start, position=region).sample(rng, count))
            first = len(segments)
            segments += [Segment(label, first + i, 0, steps) for i in range(count)]
        stacked = np.concatenate(starts)
        targets = np.tile(np.asarray(self.target.as_array()), (len(stacked), steps + 1, 1))
        return FlightPlan(stacked, targets, steps, segments)


@dataclass(frozen=True)
class Waypoint:
    position: tuple[float, float, float]
    yaw_deg: float
    hold_s: float
    label: str = ""


@dataclass(frozen=True)
class WallPass:
    """Poses along an arc parallel to a circular wall, each facing the wall."""

    center: tuple[float, float] = (0.0, 0.0)  # wall centre (x, y), m
    radius: float = 4.0  # wall radius, m
    standoff: float = 1.0  # distance from the wall, m
    altitude: float = 1.0
    from_deg: float = 90.0  # polar angle of the first pose about the centre
    to_deg: float = 270.0
    poses: int = 5
    hold_s: float = 6.0

    def __post_init__(self) -> None:
        check(0 < self.standoff < self.radius, "standoff", f"must lie in (0, radius), got {self.standoff}")
        check(self.poses >= 1, "poses", f"must be at least 1, got {self.poses}")

    def waypoints(self) -> list[Waypoint]:
        angles = np.linspace(self.from_deg, self.to_deg, self.poses)
        r = self.radius - self.standoff
        out = []
        for i, a in enumerate(angles):
            x = self.center[0] + r * math.cos(math.radians(a))
            y = self.center[1] + r * math.sin(math.radians(a))
            facing = (a + 180.0) % 360.0 - 180.0  # looking outward, at the wall
            out.append(Waypoint((x, y, self.altitude), facing, self.hold_s, f"wall{i + 1}"))
        return out


@dataclass(frozen=True)
class InspectionScenario:
    """A mission of inspection view poses, flown once: column poses, then a wall pass."""

    name: Literal["inspection"] = "inspection"
    group_key: ClassVar[str] = "waypoints"
    start: Target = Target()  # the drone starts hovering here, at rest
    waypoints: tuple[Waypoint, ...] = ()
    wall: WallPass | None = None
    trials: int = 1

    def __post_init__(self) -> None:
        check(len(self.all_waypoints()) > 0, "waypoints", "needs at least one waypoint")
        check(self.trials == 1, "trials", f"the inspection mission is flown once, got trials={self.trials}")
        for i, w in enumerate(self.all_waypoints()):
            check(w.hold_s > 1, f"waypoints[{i}].hold_s", f"must exceed 1 s, got {w.hold_s}")

    @property
    def duration_s(self) -> float:
        return sum(w.hold_s for w in self.all_waypoints())

    def all_waypoints(self) -> list[Waypoint]:
        named = [dataclasses.replace(w, label=w.label or f"wp{i + 1}") for i, w in enumerate(self.waypoints)]
        return named + (self.wall.waypoints() if self.wall else [])

    def plan(self, seed: int, dt: float, mass: float) -> FlightPlan:
        waypoints = self.all_waypoints()
        bounds = np.cumsum([0] + [_steps(w.hold_s, dt) for w in waypoints])
        steps = int(bounds[-1])
        targets = np.empty((1, steps + 1, 4))
        segments = []
        for i, (w, first, end) in enumerate(zip(waypoints, bounds[:-1], bounds[1:])):
            last = end if i == len(waypoints) - 1 else end - 1  # the next pose takes over at ``end``
            targets[0, first : last + 1] = (*w.position, math.radians(w.yaw_deg))
            segments.append(Segment(w.label, 0, int(first), int(last)))
        start = np.zeros((1, 12))
        start[0, :3], start[0, 5] = self.start.position, math.radians(self.start.yaw_deg)
        return FlightPlan(start, targets, steps, segments)


@dataclass(frozen=True)
class DisturbanceScenario:
    """Hovering at the target, each drone gets one push; scored from the push on."""

    name: Literal["disturbance"] = "disturbance"
    group_key: ClassVar[str] = "impulses"
    target: Target = Target()
    impulses_Ns: tuple[float, ...] = (0.005, 0.01, 0.02)  # one group per size
    direction: tuple[float, float, float] | None = None  # None: uniform on the sphere
    push_at_s: float = 1.0
    seconds: float = 8.0  # in total; scored for seconds − push_at_s
    trials: int = 30

    def __post_init__(self) -> None:
        check(len(self.impulses_Ns) > 0 and all(j > 0 for j in self.impulses_Ns), "impulses_Ns", "needs positive impulses")
        check(0 <= self.push_at_s < self.seconds - 1, "push_at_s", "must leave more than 1 s after the push")
        check(self.direction is None or np.linalg.norm(self.direction) > 0, "direction", "must be non-zero or null")
        check(self.trials >= len(self.impulses_Ns), "trials", "needs at least one per impulse size")

    @property
    def duration_s(self) -> float:
        return self.seconds

    def plan(self, seed: int, dt: float, mass: float) -> FlightPlan:
        trials = self.trials
        rng = np.random.default_rng(seed)
        steps, push = _steps(self.seconds, dt), _steps(self.push_at_s, dt)
        counts = split_evenly(trials, len(self.impulses_Ns))
        sizes = np.repeat(self.impulses_Ns, counts)
        if self.direction is None:
            directions = rng.normal(size=(trials, 3))
        else:
            directions = np.tile(np.asarray(self.direction, dtype=np.float64), (trials, 1))
        directions /= np.linalg.norm(directions, axis=1, keepdims=True)
        starts = np.zeros((trials, 12))
        target = np.asarray(self.target.as_array())
        starts[:, :3], starts[:, 5] = target[:3], target[3]
        labels = np.repeat([f"{j:g}Ns" for j in self.impulses_Ns], counts)
        segments = [Segment(str(label), i, push, steps) for i, label in enumerate(labels)]
        kicks = {push: directions * (sizes / mass)[:, None]}
        return FlightPlan(starts, np.tile(target, (trials, steps + 1, 1)), steps, segments, kicks)


@dataclass(frozen=True)
class MismatchScenario(RobustScenario):
    """The robust protocol flown by vehicles that differ from the model: every trial its own
    perturbation, drawn from ``held_out`` with the evaluation's seed (none of the draws the
    training saw)."""

    name: Literal["mismatch"] = "mismatch"  # type: ignore[assignment]
    held_out: DynamicsRanges | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        check(self.held_out is not None, "held_out", "needs the ranges to draw from, e.g. /dynamics@held_out: crazyflie")


SCENARIOS = {
    "robust": RobustScenario,
    "inspection": InspectionScenario,
    "disturbance": DisturbanceScenario,
    "mismatch": MismatchScenario,
}
Scenario = RobustScenario | InspectionScenario | DisturbanceScenario | MismatchScenario


def load_scenario(values: Any, key: str, trials: int | None = None) -> Scenario:
    """The scenario a config names (``values.name``), with ``trials`` overriding its own."""
    plain = dict(to_plain(values) or {})
    name = plain.get("name")
    if name not in SCENARIOS:
        raise ConfigError(key, f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}")
    if trials is not None:
        plain["trials"] = trials
    return build(SCENARIOS[name], plain, key)


def mismatch_dynamics(scenario: Scenario, dynamics: DynamicsRanges | None) -> DynamicsRanges | None:
    """What the flights draw: ``scenario=mismatch``'s held-out ranges, else ``dynamics``
    (nominal or None: the model). A latency as long as a flight is refused."""
    if isinstance(scenario, MismatchScenario):
        if dynamics is not None and not dynamics.is_nominal:
            raise ConfigError(
                "dynamics", "scenario=mismatch draws every trial from its own held_out ranges; leave dynamics nominal"
            )
        assert scenario.held_out is not None
        dynamics, key = scenario.held_out, "scenario.held_out"
    else:
        key = "dynamics"
    if dynamics is None or dynamics.is_nominal:
        return None
    dynamics.check_latency(scenario.duration_s, key)
    return dynamics
