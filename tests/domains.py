"""Start domains the tests fly from: the paper's Ω3 and the robust protocol's region A."""

from __future__ import annotations

from quadcurr.task.domains import InitDomain, PositionRegion

OMEGA3 = InitDomain(
    position=PositionRegion("cylinder", (0.0, 0.0, 1.0), radius=2.0, height=2.0),
    roll_deg=(-15, 15),
    pitch_deg=(-15, 15),
    yaw_deg=(-180, 180),
    linear_velocity=(-1, 1),
    angular_velocity=(-1, 1),
)
REGION_A = InitDomain(
    PositionRegion("cylinder", (0.0, 0.0, 1.0), 1.5, 0.0, 1.5), (-15, 15), (-15, 15), (-180, 180), (-1, 1), (-1, 1)
)
