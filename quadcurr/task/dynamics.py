"""The ``dynamics`` group: ranges of model mismatch that training samples per episode and
evaluation per trial, and the noise on what a controller observes.

Every range is uniform; a single number in the config is a fixed value (``[v, v]``). Per
drone, the mass is one draw, the three inertias one draw each, every motor its own thrust
factor (times one common factor for the drone, a battery's), the yaw torque coefficient one draw for the drone (the torque-to-thrust ratio
of its propellers) times each motor's thrust draw (a weaker propeller also drags less), the
motors one rise and one fall time constant, the latency one draw (rounded to physics steps),
the force one draw per world axis. ``spread`` shrinks every range towards the model (0: the
model, 1: the ranges as written), so a curriculum can widen them stage by stage.
``nominal_share`` of the drones fly the model itself (instant motors, no offsets, no force; the
observation noise still applies): a policy trained where lagging motors smooth its commands
otherwise loses the model it started from. ``vertex_share`` of the other drones take every
draw at the nearer end of its range instead (each end as likely): the box's vertices, where the ends
that are hard together (a long latency with slow motors) meet, which uniform draws rarely reach.
``conf/dynamics/nominal.yaml`` is no mismatch; ``conf/dynamics/realistic.yaml`` the spread of
stock Crazyflie 2.1s as published identifications disagree about them, ``conf/dynamics/stress.yaml``
a wider set of training-randomization extremes.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from quadcurr.configtools import build, check, to_plain
from quadcurr.errors import ConfigError
from quadcurr.sim.perturbation import Perturbation
from quadcurr.vehicle import Vehicle

MOTOR_RANGES = ("motor_tau_up_s", "motor_tau_down_s")  # absolute; None: the vehicle's own
# The order a drone's values are drawn in (a seed's streams depend on it), each with its width
# per drone (None: one value); the yaw coefficient's draw is the drone's, times each motor's thrust.
DRAW_ORDER: dict[str, int | None] = {
    "thrust_scale": 4,
    "common_thrust_scale": 1,
    "mass_scale": None,
    "inertia_scale": 3,
    "torque_scale": 1,
    "motor_tau_up_s": None,
    "motor_tau_down_s": None,
    "latency_s": None,
    "external_force_N": 3,
}
RANGES = tuple(DRAW_ORDER)


@dataclass(frozen=True)
class ObservationNoise:
    """Standard deviations of zero-mean Gaussian noise on the observed state, every step."""

    position_m: float
    attitude_rad: float
    velocity_mps: float
    rates_radps: float

    def __post_init__(self) -> None:
        for f in fields(self):
            check(getattr(self, f.name) >= 0, f.name, f"must be non-negative, got {getattr(self, f.name)}")

    @property
    def std(self) -> np.ndarray:
        """(12,) per state component."""
        return np.repeat([self.position_m, self.attitude_rad, self.velocity_mps, self.rates_radps], 3)

    @property
    def is_zero(self) -> bool:
        return not np.any(self.std)

    def draw(self, rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
        """Noise for states of ``shape`` (..., 12)."""
        return rng.standard_normal(shape) * self.std

    def apply(self, states: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """``states`` as a controller sees them; unchanged (and no draw) without noise."""
        if self.is_zero:
            return states
        return states + self.draw(rng, states.shape)


@dataclass(frozen=True)
class DynamicsRanges:
    name: str
    mass_scale: tuple[float, float]
    inertia_scale: tuple[float, float]  # each principal axis its own draw
    thrust_scale: tuple[float, float]  # each motor its own draw (the thrust curve's factor)
    torque_scale: tuple[float, float]  # the drone's km/kf ratio; each motor's km also follows its kf
    motor_tau_up_s: tuple[float, float] | None  # first-order rise time constant; 0: instant; None: the vehicle's
    motor_tau_down_s: tuple[float, float] | None
    latency_s: tuple[float, float]  # command → motors, rounded to physics steps
    external_force_N: tuple[float, float]  # each world axis its own draw
    observation_noise: ObservationNoise
    spread: float  # 0: the model, 1: the ranges as written; noise scales with it too
    nominal_share: float = 0.0  # of the drones drawn, those that fly the model's dynamics
    # one draw per drone multiplying all four motors' thrust (a battery after the firmware's
    # voltage compensation), on top of each motor's own
    common_thrust_scale: tuple[float, float] = (1.0, 1.0)
    vertex_share: float = 0.0  # of the drones not flying the model, those with every value at an end of its range

    def __post_init__(self) -> None:
        check(0 <= self.spread <= 1, "spread", f"must lie in [0, 1], got {self.spread}")
        check(0 <= self.nominal_share < 1, "nominal_share", f"must lie in [0, 1), got {self.nominal_share}")
        check(0 <= self.vertex_share <= 1, "vertex_share", f"must lie in [0, 1], got {self.vertex_share}")
        for name in RANGES:
            if getattr(self, name) is None:
                continue
            lo, hi = getattr(self, name)
            check(lo <= hi, name, f"min must not exceed max, got [{lo}, {hi}]")
            if name.endswith("_scale"):
                check(lo > 0, name, f"a scale must be positive, got {lo}")
            elif name != "external_force_N":
                check(lo >= 0, name, f"must be non-negative, got {lo}")

    def effective(self, name: str, model: float | None = None) -> tuple[float, float]:
        """Range ``name`` after ``spread``: the model's value plus spread × the offset. The model
        is 1 for a scale, 0 for an offset, and ``model`` (the vehicle's) for a motor time
        constant, which stays that value when its range is None."""
        if model is None:
            model = 1.0 if name.endswith("_scale") else 0.0
        if getattr(self, name) is None:
            return (model, model)
        lo, hi = getattr(self, name)
        return (model + self.spread * (lo - model), model + self.spread * (hi - model))

    @property
    def uniform(self) -> DynamicsRanges:
        """These ranges drawn uniformly, without the vertex share: what a check on a stage's
        training draws flies, so that weighting training towards the vertices does not slow
        or flatter the stage's curriculum."""
        return replace(self, vertex_share=0.0)

    @property
    def noise(self) -> ObservationNoise:
        """The observation noise after ``spread``."""
        n = self.observation_noise
        return ObservationNoise(*(self.spread * getattr(n, f.name) for f in fields(n)))

    @property
    def perturbs_dynamics(self) -> bool:
        """Whether any range differs from the model (scales 1, offsets 0, motor time constants
        the vehicle's: None)."""
        if self.spread > 0 and any(getattr(self, n) is not None for n in MOTOR_RANGES):
            return True
        return any(
            self.effective(n) != ((1.0, 1.0) if n.endswith("_scale") else (0.0, 0.0)) for n in RANGES if n not in MOTOR_RANGES
        )

    @property
    def is_nominal(self) -> bool:
        """No mismatch and no noise: training and evaluation then run exactly as without it."""
        return not self.perturbs_dynamics and self.noise.is_zero

    def sample(self, rng: np.random.Generator, n: int, physics_hz: int, vehicle: Vehicle) -> Perturbation:
        """``n`` drones' perturbations of ``vehicle``, drawn in a fixed order so a seed fixes them
        all (a motor time constant left to the vehicle draws nothing); the shares draw after
        the values, and only when set, so every other drone keeps the draws it had without them."""
        bounds = {name: self.effective(name, getattr(vehicle, name) if name in MOTOR_RANGES else None) for name in RANGES}
        # no draw for a time constant left to the vehicle or a common factor of 1: older streams stay as they were
        fixed = {name for name in MOTOR_RANGES if getattr(self, name) is None}
        if bounds["common_thrust_scale"] == (1.0, 1.0):
            fixed.add("common_thrust_scale")
        drawn = {}
        for name, width in DRAW_ORDER.items():
            shape = (n,) if width is None else (n, width)
            drawn[name] = np.full(shape, bounds[name][0]) if name in fixed else rng.uniform(*bounds[name], shape)
        if self.vertex_share > 0:
            at_vertex = rng.random(n) < self.vertex_share
            for name, values in drawn.items():
                lo, hi = bounds[name]
                ends = np.where(values < (lo + hi) / 2, lo, hi)
                drawn[name] = np.where(at_vertex.reshape((-1,) + (1,) * (values.ndim - 1)), ends, values)
        thrust = drawn["thrust_scale"] * drawn["common_thrust_scale"]
        perturbation = Perturbation(
            mass_scale=drawn["mass_scale"],
            inertia_scale=drawn["inertia_scale"],
            thrust_scale=thrust,
            torque_scale=drawn["torque_scale"] * thrust,
            motor_tau_up_s=drawn["motor_tau_up_s"],
            motor_tau_down_s=drawn["motor_tau_down_s"],
            latency_steps=np.rint(drawn["latency_s"] * physics_hz).astype(np.int64),
            external_force_N=drawn["external_force_N"],
        )
        if self.nominal_share == 0:
            return perturbation
        return perturbation.where(rng.random(n) >= self.nominal_share, Perturbation.nominal(n, vehicle))

    def check_latency(self, episode_s: float, key: str) -> None:
        """Refuse a latency as long as the episode (or trial) it acts in."""
        if self.effective("latency_s")[1] >= episode_s:
            raise ConfigError(f"{key}.latency_s", f"{self.latency_s[1]} s is not shorter than the {episode_s} s episode")


def load_dynamics(values: Any, key: str) -> DynamicsRanges:
    """``values`` (a ``dynamics`` config) validated; a single number stands for a fixed value."""
    plain = dict(to_plain(values) or {})
    for name in RANGES:
        if isinstance(plain.get(name), (int, float)) and not isinstance(plain.get(name), bool):
            plain[name] = [plain[name], plain[name]]
    return build(DynamicsRanges, plain, key)
