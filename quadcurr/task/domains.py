"""Initialization domains: where, how tilted and how fast an episode starts (paper Ω1–Ω3).

Positions are uniform in a region (a point, a cylinder, or an annulus, each vertical and
centred on ``center``); every other state component is uniform per axis in its range.
The same classes express the evaluation regions A, B and C.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Literal

import numpy as np

from quadcurr.configtools import check

DOMAIN_PARTS = ("position", "attitude", "yaw", "velocity")  # what an automatic curriculum can grow


def _check_range(bounds: tuple[float, float], field: str) -> None:
    check(bounds[0] <= bounds[1], field, f"min must not exceed max, got [{bounds[0]}, {bounds[1]}]")


@dataclass(frozen=True)
class PositionRegion:
    """Start positions: ``point`` is ``center`` itself; the solids span center.z ± height/2."""

    shape: Literal["point", "cylinder", "annulus"] = "point"
    center: tuple[float, float, float] = (0.0, 0.0, 1.0)
    radius: float = 0.0
    inner_radius: float = 0.0
    height: float = 0.0

    def __post_init__(self) -> None:
        check(self.radius >= 0, "radius", f"must be non-negative, got {self.radius}")
        check(self.height >= 0, "height", f"must be non-negative, got {self.height}")
        check(self.inner_radius >= 0, "inner_radius", f"must be non-negative, got {self.inner_radius}")
        if self.shape == "annulus":
            check(
                self.inner_radius < self.radius,
                "inner_radius",
                f"must be below radius ({self.radius}), got {self.inner_radius}",
            )
        if self.shape == "cylinder":
            check(self.inner_radius == 0, "inner_radius", "only an annulus has an inner radius")
        if self.shape == "point":
            check(
                self.radius == 0 and self.height == 0 and self.inner_radius == 0,
                "shape",
                "a point has no radius or height; use shape: cylinder",
            )

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, 3) positions, uniform in area (radius ~ sqrt of a uniform in r²)."""
        center = np.asarray(self.center, dtype=np.float64)
        if self.shape == "point":
            return np.repeat(center[None], n, axis=0)
        r = np.sqrt(rng.uniform(self.inner_radius**2, self.radius**2, n))
        phi = rng.uniform(-np.pi, np.pi, n)
        z = rng.uniform(-0.5 * self.height, 0.5 * self.height, n)
        return center + np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)

    def scaled(self, fraction: float) -> PositionRegion:
        """The region shrunk towards its centre: radii and height × ``fraction`` (a point at 0)."""
        if self.shape == "point" or fraction == 1.0:
            return self
        if fraction == 0.0:
            return PositionRegion("point", self.center)
        return replace(
            self, radius=self.radius * fraction, inner_radius=self.inner_radius * fraction, height=self.height * fraction
        )

    def contains(self, positions: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """Whether each (k, 3) position lies in the region."""
        offset = np.asarray(positions) - np.asarray(self.center)
        if self.shape == "point":
            return np.all(np.abs(offset) <= tol, axis=1)
        r = np.hypot(offset[:, 0], offset[:, 1])
        return (r >= self.inner_radius - tol) & (r <= self.radius + tol) & (np.abs(offset[:, 2]) <= 0.5 * self.height + tol)


@dataclass(frozen=True)
class InitDomain:
    """A distribution of 12-dim start states (angles in degrees in config, radians out)."""

    position: PositionRegion = PositionRegion()
    roll_deg: tuple[float, float] = (0.0, 0.0)
    pitch_deg: tuple[float, float] = (0.0, 0.0)
    yaw_deg: tuple[float, float] = (0.0, 0.0)
    linear_velocity: tuple[float, float] = (0.0, 0.0)
    angular_velocity: tuple[float, float] = (0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("roll_deg", "pitch_deg", "yaw_deg", "linear_velocity", "angular_velocity"):
            _check_range(getattr(self, name), name)
        for name in ("roll_deg", "pitch_deg"):
            lo, hi = getattr(self, name)
            check(lo > -90 and hi < 90, name, f"must lie within (-90, 90) degrees, got [{lo}, {hi}]")

    def scaled(self, fraction: float, parts: tuple[str, ...] = DOMAIN_PARTS) -> InitDomain:
        """The domain shrunk towards rest at its centre by ``fraction`` in [0, 1]: the ranges of
        ``parts`` (and the position region) × ``fraction``, the others as they are (0 and every
        part: all starts at the centre, level, at rest)."""

        def shrink(bounds: tuple[float, float], part: str) -> tuple[float, float]:
            return (bounds[0] * fraction, bounds[1] * fraction) if part in parts else bounds

        return InitDomain(
            self.position.scaled(fraction) if "position" in parts else self.position,
            shrink(self.roll_deg, "attitude"),
            shrink(self.pitch_deg, "attitude"),
            shrink(self.yaw_deg, "yaw"),
            shrink(self.linear_velocity, "velocity"),
            shrink(self.angular_velocity, "velocity"),
        )

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, 12) start states: position, roll/pitch/yaw, linear and angular velocity."""
        states = np.empty((n, 12))
        states[:, 0:3] = self.position.sample(rng, n)
        for col, (lo, hi) in zip((3, 4, 5), (self.roll_deg, self.pitch_deg, self.yaw_deg)):
            states[:, col] = np.radians(rng.uniform(lo, hi, n))
        states[:, 6:9] = rng.uniform(*self.linear_velocity, (n, 3))
        states[:, 9:12] = rng.uniform(*self.angular_velocity, (n, 3))
        return states


@dataclass(frozen=True)
class DomainMixture:
    """Starts from ``base``, except a share ``target_share`` drawn from ``target``: an automatic
    curriculum's growing domain with some of the far starts it is growing towards mixed in."""

    base: InitDomain
    target: InitDomain
    target_share: float

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """(n, 12) start states, each from ``target`` with probability ``target_share``."""
        states = self.base.sample(rng, n)
        far = rng.uniform(size=n) < self.target_share
        states[far] = self.target.sample(rng, int(far.sum()))
        return states
