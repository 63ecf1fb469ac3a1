"""The reference backend: each drone in its own PyBullet ``DIRECT`` physics server.

Mirrors how gym-pybullet-drones flies a Crazyflie in PyBullet: per-motor thrust along body z
at the motor positions and the yaw reaction torque, both in the link frame and re-applied
before every physics step (PyBullet clears external forces after each ``stepSimulation``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pybullet as p
from pybullet_utils.bullet_client import BulletClient

from quadcurr.sim.base import EULER, OMEGA, POS, VEL, SimSettings, check_states
from quadcurr.sim.perturbation import Perturbation, motor_step
from quadcurr.sim.rotations import euler_to_quat
from quadcurr.vehicle import Vehicle


def urdf_text(vehicle: Vehicle) -> str:
    """A one-link URDF: the CoM at the link origin, the collision box just above it.

    The box's bottom face is at the CoM height, so a drone placed at z = 0 rests on the ground
    plane instead of starting half inside it (contact would push it sideways).
    """
    ixx, iyy, izz = vehicle.inertia
    sx, sy, sz = vehicle.collision_box
    return f"""<?xml version="1.0"?>
<robot name="{vehicle.name}">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="{vehicle.mass!r}"/>
      <inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/>
    </inertial>
    <collision>
      <origin xyz="0 0 {sz / 2!r}" rpy="0 0 0"/>
      <geometry><box size="{sx!r} {sy!r} {sz!r}"/></geometry>
    </collision>
  </link>
</robot>
"""


@contextlib.contextmanager
def private_urdf(vehicle: Vehicle) -> Iterator[Path]:
    """The vehicle's URDF in a fresh directory only this process can read (``mkdtemp`` makes
    it 0700), removed again on exit: a file at a guessable shared path could be planted or
    swapped by another user of the machine. PyBullet reads it once, in ``loadURDF``."""
    with tempfile.TemporaryDirectory(prefix="quadcurr-") as folder:
        path = Path(folder) / f"{vehicle.name}.urdf"
        path.write_text(urdf_text(vehicle))
        yield path


@contextlib.contextmanager
def _stdout_silenced() -> Iterator[None]:
    """PyBullet's C code prints ``argv[0]=`` to stdout on connect; keep stdout for our JSON."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as devnull:
            os.dup2(devnull.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


_FIELDS = [f.name for f in dataclasses.fields(Perturbation)]


class PyBulletSimulator:
    """N Crazyflies, one PyBullet physics server each (so they cannot collide)."""

    def __init__(self, vehicle: Vehicle, settings: SimSettings, n: int) -> None:
        self.n = n
        self.vehicle = vehicle
        self.settings = settings
        self._clients: list[BulletClient] = []
        self._bodies: list[int] = []
        with private_urdf(vehicle) as urdf:
            for _ in range(n):
                with _stdout_silenced():
                    client = BulletClient(connection_mode=p.DIRECT)
                client.setGravity(0.0, 0.0, -vehicle.gravity)
                client.setTimeStep(1.0 / settings.physics_hz)
                if settings.ground:
                    plane = client.createCollisionShape(p.GEOM_PLANE)
                    client.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=plane)
                body = client.loadURDF(str(urdf), [0.0, 0.0, 1.0], flags=p.URDF_USE_INERTIA_FROM_FILE)
                client.changeDynamics(body, -1, linearDamping=settings.damping, angularDamping=settings.damping)
                self._clients.append(client)
                self._bodies.append(body)
        self._motor_positions = [[m.x, m.y, 0.0] for m in vehicle.motors]

        self._speed = np.full((n, 4), vehicle.hover_rpm)
        self._line = [np.zeros((0, 4)) for _ in range(n)]
        self._head = [0] * n
        self.set_perturbation(Perturbation.nominal(n, vehicle))

    def set_perturbation(self, perturbation: Perturbation, indices: np.ndarray | None = None) -> None:
        idx = np.arange(self.n) if indices is None else np.asarray(indices)
        if indices is None:
            self._perturbation = perturbation
        else:
            merged = {f: getattr(self._perturbation, f).copy() for f in _FIELDS}
            for f in _FIELDS:
                merged[f][idx] = getattr(perturbation, f)
            self._perturbation = Perturbation(**merged)
        mismatch, v = self._perturbation, self.vehicle  # (``p`` is pybullet here)
        self._thrust_scale = mismatch.thrust_scale
        self._torque_gain = v.torque_to_thrust * mismatch.torque_scale
        self._alpha_up, self._alpha_down = mismatch.motor_alphas(1.0 / self.settings.physics_hz)
        for i in idx:
            inertia = (np.asarray(v.inertia) * mismatch.inertia_scale[i]).tolist()
            mass = v.mass * mismatch.mass_scale[i]
            self._clients[i].changeDynamics(self._bodies[i], -1, mass=mass, localInertiaDiagonal=inertia)
            self._line[i] = np.full((int(mismatch.latency_steps[i]), 4), v.hover_rpm)
            self._head[i] = 0

    def reset(self, states: np.ndarray, indices: np.ndarray | None = None) -> None:
        idx = np.arange(self.n) if indices is None else np.asarray(indices)
        states = check_states(states, len(idx))
        quats = euler_to_quat(states[:, EULER])
        for k, i in enumerate(idx):
            client, body = self._clients[i], self._bodies[i]
            client.resetBasePositionAndOrientation(body, states[k, POS].tolist(), quats[k].tolist())
            client.resetBaseVelocity(body, states[k, VEL].tolist(), states[k, OMEGA].tolist())
            self._speed[i] = self.vehicle.hover_rpm
            self._line[i][:] = self.vehicle.hover_rpm
            self._head[i] = 0

    def push(self, delta_v: np.ndarray) -> None:
        delta_v = np.asarray(delta_v, dtype=np.float64).reshape(self.n, 3)
        for i, (client, body) in enumerate(zip(self._clients, self._bodies)):
            linear, angular = client.getBaseVelocity(body)
            client.resetBaseVelocity(body, (np.asarray(linear) + delta_v[i]).tolist(), angular)

    def step(self, rpm: np.ndarray) -> None:
        rpm = np.asarray(rpm, dtype=np.float64).reshape(self.n, 4)
        spin, force = self.vehicle.motor_spin, self._perturbation.external_force_N
        forced = np.any(force != 0.0, axis=1)
        for _ in range(self.settings.substeps):
            curve = self.vehicle.thrust.thrust(self._motor_speeds_after(rpm))
            thrust = self._thrust_scale * curve
            yaw_torque = (self._torque_gain * curve) @ spin
            for i, (client, body) in enumerate(zip(self._clients, self._bodies)):
                for position, f in zip(self._motor_positions, thrust[i]):
                    client.applyExternalForce(body, -1, [0.0, 0.0, f], position, p.LINK_FRAME)
                client.applyExternalTorque(body, -1, [0.0, 0.0, yaw_torque[i]], p.LINK_FRAME)
                if forced[i]:
                    centre, _ = client.getBasePositionAndOrientation(body)
                    client.applyExternalForce(body, -1, force[i].tolist(), centre, p.WORLD_FRAME)
                client.stepSimulation()

    def _motor_speeds_after(self, commands: np.ndarray) -> np.ndarray:
        """(N, 4) motor speeds for this physics step: each drone's command from its latency
        line, then one step of the motors' first-order response."""
        received = commands.copy()
        for i, line in enumerate(self._line):
            if len(line):
                received[i], line[self._head[i]] = line[self._head[i]].copy(), commands[i]
                self._head[i] = (self._head[i] + 1) % len(line)
        self._speed = motor_step(received, self._speed, self._alpha_up[:, None], self._alpha_down[:, None])
        return self._speed

    def states(self) -> np.ndarray:
        out = np.empty((self.n, 12))
        for i, (client, body) in enumerate(zip(self._clients, self._bodies)):
            position, quat = client.getBasePositionAndOrientation(body)
            linear, angular = client.getBaseVelocity(body)
            out[i, POS] = position
            out[i, EULER] = client.getEulerFromQuaternion(quat)
            out[i, VEL] = linear
            out[i, OMEGA] = angular
        return out

    def motor_speeds(self) -> np.ndarray:
        return self._speed.copy()

    def close(self) -> None:
        for client in self._clients:
            client.disconnect()
        self._clients.clear()
