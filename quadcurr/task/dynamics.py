"""The ``dynamics`` group: ranges of model mismatch that training samples per episode and
evaluation per trial, and the noise on what a controller observes.

Every range is uniform; a single number in the config is a fixed value (``[v, v]``). Per
drone, the mass is one draw, the three inertias one draw each, every motor its own thrust
coefficient, the yaw torque coefficient one draw for the drone (the torque-to-thrust ratio
of its propellers) times each motor's thrust draw (a weaker propeller also drags less), the
motors one rise and one fall time constant, the latency one draw (rounded to physics steps),
the force one draw per world axis. ``spread`` shrinks every range towards the model (0: the
model, 1: the ranges as written), so a curriculum can widen them stage by stage.
``nominal_share`` of the drones fly the model itself (instant motors, no offsets, no force; the
observation noise still applies): a policy trained where lagging motors smooth its commands
otherwise loses the model it started from.
``conf/dynamics/nominal.yaml`` is no mismatch; ``conf/dynamics/crazyflie.yaml`` the spread of
a stock Crazyflie 2.x.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from quadcurr.configtools import build, check, to_plain
from quadcurr.errors import ConfigError
from quadcurr.sim.perturbation import Perturbation

RANGES = (
    "mass_scale",
    "inertia_scale",
    "thrust_scale",
    "torque_scale",
    "motor_tau_up_s",
    "motor_tau_down_s",
    "latency_s",
    "external_force_N",
)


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
    thrust_scale: tuple[float, float]  # each motor its own draw (kf)
    torque_scale: tuple[float, float]  # the drone's km/kf ratio; each motor's km also follows its kf
    motor_tau_up_s: tuple[float, float]  # first-order rise time constant; 0: instant
    motor_tau_down_s: tuple[float, float]
    latency_s: tuple[float, float]  # command → motors, rounded to physics steps
    external_force_N: tuple[float, float]  # each world axis its own draw
    observation_noise: ObservationNoise
    spread: float  # 0: the model, 1: the ranges as written; noise scales with it too
    nominal_share: float = 0.0  # of the drones drawn, those that fly the model's dynamics

    def __post_init__(self) -> None:
        check(0 <= self.spread <= 1, "spread", f"must lie in [0, 1], got {self.spread}")
        check(0 <= self.nominal_share < 1, "nominal_share", f"must lie in [0, 1), got {self.nominal_share}")
        for name in RANGES:
            lo, hi = getattr(self, name)
            check(lo <= hi, name, f"min must not exceed max, got [{lo}, {hi}]")
            if name.endswith("_scale"):
                check(lo > 0, name, f"a scale must be positive, got {lo}")
            elif name != "external_force_N":
                check(lo >= 0, name, f"must be non-negative, got {lo}")

    def effective(self, name: str) -> tuple[float, float]:
        """Range ``name`` after ``spread``: the model's value plus spread × the offset."""
        model = 1.0 if name.endswith("_scale") else 0.0
        lo, hi = getattr(self, name)
        return (model + self.spread * (lo - model), model + self.spread * (hi - model))

    @property
    def noise(self) -> ObservationNoise:
        """The observation noise after ``spread``."""
        n = self.observation_noise
        return ObservationNoise(*(self.spread * getattr(n, f.name) for f in fields(n)))

    @property
    def perturbs_dynamics(self) -> bool:
        """Whether any range differs from the model (scales 1, everything else 0)."""
        return any(self.effective(n) != ((1.0, 1.0) if n.endswith("_scale") else (0.0, 0.0)) for n in RANGES)

    @property
    def is_nominal(self) -> bool:
        """No mismatch and no noise: training and evaluation then run exactly as without it."""
        return not self.perturbs_dynamics and self.noise.is_zero

    def sample(self, rng: np.random.Generator, n: int, physics_hz: int) -> Perturbation:
        """``n`` drones' perturbations, drawn in a fixed order so a seed fixes them all."""

        def draw(name: str, shape: tuple[int, ...]) -> np.ndarray:
            lo, hi = self.effective(name)
            return rng.uniform(lo, hi, shape)

        thrust = draw("thrust_scale", (n, 4))
        drawn = Perturbation(
            mass_scale=draw("mass_scale", (n,)),
            inertia_scale=draw("inertia_scale", (n, 3)),
            thrust_scale=thrust,
            torque_scale=draw("torque_scale", (n, 1)) * thrust,
            motor_tau_up_s=draw("motor_tau_up_s", (n,)),
            motor_tau_down_s=draw("motor_tau_down_s", (n,)),
            latency_steps=np.rint(draw("latency_s", (n,)) * physics_hz).astype(np.int64),
            external_force_N=draw("external_force_N", (n, 3)),
        )
        if self.nominal_share == 0:  # no further draw: the streams stay as they were without it
            return drawn
        return drawn.where(rng.random(n) >= self.nominal_share, Perturbation.nominal(n))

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
