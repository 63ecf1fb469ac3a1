"""The training backend: N Crazyflies integrated together by one numba kernel.

It reproduces PyBullet's rigid-body step for a free base (semi-implicit Euler: velocities from
the forces, then positions from the new velocities, orientation by the exponential map of the
world angular velocity), including the gyroscopic term and PyBullet's default damping
``dt·k·(1+|v|)·v``. The ground is a plane the centre of mass cannot cross; a drone touching it
loses its downward and sliding velocity and its spin (PyBullet would let it bounce).
"""

from __future__ import annotations

import numba
import numpy as np

from quadcurr.sim.base import EULER, OMEGA, POS, VEL, SimSettings, check_states
from quadcurr.sim.perturbation import Perturbation
from quadcurr.sim.rotations import euler_to_quat
from quadcurr.vehicle import Vehicle


@numba.njit(cache=True, fastmath=False)
def _step_kernel(
    pos: np.ndarray,
    quat: np.ndarray,
    vel: np.ndarray,
    omega: np.ndarray,
    rpm: np.ndarray,
    motor_xy: np.ndarray,
    motor_spin: np.ndarray,
    inertia: np.ndarray,
    mass: np.ndarray,
    thrust_scale: np.ndarray,
    torque_gain: np.ndarray,
    curve: np.ndarray,
    force: np.ndarray,
    alpha_up: np.ndarray,
    alpha_down: np.ndarray,
    motor: np.ndarray,
    latency: np.ndarray,
    line: np.ndarray,
    head: np.ndarray,
    gravity: float,
    damping: float,
    dt: float,
    substeps: int,
    ground: bool,
) -> None:
    """Advance every drone by one control step of ``substeps`` physics steps. A motor's thrust
    is ``thrust_scale`` times the vehicle's ``curve`` (quadratic, linear, constant coefficients
    in RPM, never below 0), its yaw torque ``torque_gain`` (the torque-to-thrust ratio times its
    torque scale) times the curve's thrust. Per drone:
    ``mass`` (N,), ``inertia`` (N, 3), ``thrust_scale``/``torque_gain`` (N, 4), ``force`` (N, 3) world frame,
    motor lag ``alpha_up``/``alpha_down`` (N,) and ``motor`` (N, 4) the motors' RPM, and a
    latency line ``line`` (N, L, 4) of ``latency`` (N,) commands with its ``head`` (N,)."""
    n = pos.shape[0]
    for i in range(n):
        ixx, iyy, izz = inertia[i, 0], inertia[i, 1], inertia[i, 2]
        m = mass[i]
        lag = latency[i]
        px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
        qx, qy, qz, qw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        vx, vy, vz = vel[i, 0], vel[i, 1], vel[i, 2]
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        for _ in range(substeps):
            # What the motors receive now (the command of ``lag`` physics steps ago), and the
            # speed they reach within this step; the wrench of that speed acts for the step.
            thrust = 0.0
            tau_x = 0.0
            tau_y = 0.0
            tau_z = 0.0
            for j in range(4):
                command = rpm[i, j]
                if lag > 0:
                    queued = line[i, head[i], j]
                    line[i, head[i], j] = command
                    command = queued
                alpha = alpha_up[i] if command > motor[i, j] else alpha_down[i]
                if alpha >= 1.0:
                    motor[i, j] = command
                else:
                    motor[i, j] += alpha * (command - motor[i, j])
                w = motor[i, j]
                curve_f = max(curve[0] * w * w + curve[1] * w + curve[2], 0.0)
                f = thrust_scale[i, j] * curve_f
                thrust += f
                tau_x += motor_xy[j, 1] * f
                tau_y -= motor_xy[j, 0] * f
                tau_z += motor_spin[j] * torque_gain[i, j] * curve_f
            if lag > 0:
                head[i] = (head[i] + 1) % lag
            # Rotation matrix body -> world.
            r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
            r01 = 2.0 * (qx * qy - qz * qw)
            r02 = 2.0 * (qx * qz + qy * qw)
            r10 = 2.0 * (qx * qy + qz * qw)
            r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
            r12 = 2.0 * (qy * qz - qx * qw)
            r20 = 2.0 * (qx * qz - qy * qw)
            r21 = 2.0 * (qy * qz + qx * qw)
            r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
            # Linear: thrust along body z, gravity, damping.
            speed = np.sqrt(vx * vx + vy * vy + vz * vz)
            lin_damp = damping * (1.0 + speed)
            ax = thrust * r02 / m - lin_damp * vx + force[i, 0] / m
            ay = thrust * r12 / m - lin_damp * vy + force[i, 1] / m
            az = thrust * r22 / m - gravity - lin_damp * vz + force[i, 2] / m
            # Angular, in the body frame: Euler's equations plus damping.
            bx = r00 * wx + r10 * wy + r20 * wz
            by = r01 * wx + r11 * wy + r21 * wz
            bz = r02 * wx + r12 * wy + r22 * wz
            rate = np.sqrt(bx * bx + by * by + bz * bz)
            ang_damp = damping * (1.0 + rate)
            dbx = (tau_x - (by * izz * bz - bz * iyy * by)) / ixx - ang_damp * bx
            dby = (tau_y - (bz * ixx * bx - bx * izz * bz)) / iyy - ang_damp * by
            dbz = (tau_z - (bx * iyy * by - by * ixx * bx)) / izz - ang_damp * bz
            wx += dt * (r00 * dbx + r01 * dby + r02 * dbz)
            wy += dt * (r10 * dbx + r11 * dby + r12 * dbz)
            wz += dt * (r20 * dbx + r21 * dby + r22 * dbz)
            vx += dt * ax
            vy += dt * ay
            vz += dt * az
            px += dt * vx
            py += dt * vy
            pz += dt * vz
            if ground and pz < 0.0:
                pz = 0.0
                vx = 0.0
                vy = 0.0
                vz = max(vz, 0.0)
                wx = 0.0
                wy = 0.0
                wz = 0.0
            # Orientation: q <- exp(omega dt) * q (world-frame angular velocity), renormalised.
            w_norm = np.sqrt(wx * wx + wy * wy + wz * wz)
            half = 0.5 * w_norm * dt
            if w_norm > 1e-12:
                s = np.sin(half) / w_norm
            else:
                s = 0.5 * dt
            ex, ey, ez, ew = wx * s, wy * s, wz * s, np.cos(half)
            nx = ew * qx + ex * qw + ey * qz - ez * qy
            ny = ew * qy - ex * qz + ey * qw + ez * qx
            nz = ew * qz + ex * qy - ey * qx + ez * qw
            nw = ew * qw - ex * qx - ey * qy - ez * qz
            norm = np.sqrt(nx * nx + ny * ny + nz * nz + nw * nw)
            qx, qy, qz, qw = nx / norm, ny / norm, nz / norm, nw / norm
        pos[i, 0], pos[i, 1], pos[i, 2] = px, py, pz
        quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3] = qx, qy, qz, qw
        vel[i, 0], vel[i, 1], vel[i, 2] = vx, vy, vz
        omega[i, 0], omega[i, 1], omega[i, 2] = wx, wy, wz


@numba.njit(cache=True)
def _states_kernel(pos: np.ndarray, quat: np.ndarray, vel: np.ndarray, omega: np.ndarray, out: np.ndarray) -> None:
    for i in range(pos.shape[0]):
        qx, qy, qz, qw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        out[i, 0], out[i, 1], out[i, 2] = pos[i, 0], pos[i, 1], pos[i, 2]
        out[i, 3] = np.arctan2(2.0 * (qw * qx + qy * qz), 1.0 - 2.0 * (qx * qx + qy * qy))
        out[i, 4] = np.arcsin(min(1.0, max(-1.0, 2.0 * (qw * qy - qz * qx))))
        out[i, 5] = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        out[i, 6], out[i, 7], out[i, 8] = vel[i, 0], vel[i, 1], vel[i, 2]
        out[i, 9], out[i, 10], out[i, 11] = omega[i, 0], omega[i, 1], omega[i, 2]


class VectorSimulator:
    """N drones as arrays; one kernel call advances all of them by one control step."""

    def __init__(self, vehicle: Vehicle, settings: SimSettings, n: int) -> None:
        self.n = n
        self.vehicle = vehicle
        self.settings = settings
        self._pos = np.zeros((n, 3))
        self._pos[:, 2] = 1.0
        self._quat = np.zeros((n, 4))
        self._quat[:, 3] = 1.0
        self._vel = np.zeros((n, 3))
        self._omega = np.zeros((n, 3))
        self._out = np.empty((n, 12))
        self._motor_xy = vehicle.motor_xy
        self._motor_spin = vehicle.motor_spin
        self._curve = np.array([vehicle.thrust.quadratic, vehicle.thrust.linear, vehicle.thrust.constant])
        self._speed = np.full((n, 4), vehicle.hover_rpm)
        self._line = np.zeros((n, 0, 4))
        self._head = np.zeros(n, dtype=np.int64)
        self.set_perturbation(Perturbation.nominal(n, vehicle))

    def set_perturbation(self, perturbation: Perturbation, indices: np.ndarray | None = None) -> None:
        idx = slice(None) if indices is None else np.asarray(indices)
        if indices is None:
            n = self.n
            self._mass, self._inertia = np.empty(n), np.empty((n, 3))
            self._thrust_scale, self._torque_gain = np.empty((n, 4)), np.empty((n, 4))
            self._force = np.empty((n, 3))
            self._alpha_up, self._alpha_down = np.empty(n), np.empty(n)
            self._latency = np.zeros(n, dtype=np.int64)
        p, v = perturbation, self.vehicle
        self._mass[idx] = v.mass * p.mass_scale
        self._inertia[idx] = np.asarray(v.inertia) * p.inertia_scale
        self._thrust_scale[idx] = p.thrust_scale
        self._torque_gain[idx] = v.torque_to_thrust * p.torque_scale
        self._force[idx] = p.external_force_N
        self._alpha_up[idx], self._alpha_down[idx] = p.motor_alphas(1.0 / self.settings.physics_hz)
        self._latency[idx] = p.latency_steps
        longest = int(self._latency.max(initial=0))
        if longest > self._line.shape[1]:
            grown = np.full((self.n, longest, 4), self.vehicle.hover_rpm)
            grown[:, : self._line.shape[1]] = self._line
            self._line = grown

    def reset(self, states: np.ndarray, indices: np.ndarray | None = None) -> None:
        idx = slice(None) if indices is None else np.asarray(indices)
        states = check_states(states, self.n if indices is None else len(idx))
        self._pos[idx] = states[:, POS]
        self._quat[idx] = euler_to_quat(states[:, EULER])
        self._vel[idx] = states[:, VEL]
        self._omega[idx] = states[:, OMEGA]
        self._speed[idx] = self.vehicle.hover_rpm
        self._line[idx] = self.vehicle.hover_rpm
        self._head[idx] = 0

    def push(self, delta_v: np.ndarray) -> None:
        self._vel += np.asarray(delta_v, dtype=np.float64).reshape(self.n, 3)

    def step(self, rpm: np.ndarray) -> None:
        rpm = np.ascontiguousarray(rpm, dtype=np.float64).reshape(self.n, 4)
        v, s = self.vehicle, self.settings
        _step_kernel(
            self._pos,
            self._quat,
            self._vel,
            self._omega,
            rpm,
            self._motor_xy,
            self._motor_spin,
            self._inertia,
            self._mass,
            self._thrust_scale,
            self._torque_gain,
            self._curve,
            self._force,
            self._alpha_up,
            self._alpha_down,
            self._speed,
            self._latency,
            self._line,
            self._head,
            v.gravity,
            s.damping,
            1.0 / s.physics_hz,
            s.substeps,
            s.ground,
        )

    def states(self) -> np.ndarray:
        _states_kernel(self._pos, self._quat, self._vel, self._omega, self._out)
        return self._out.copy()

    def motor_speeds(self) -> np.ndarray:
        """(N, 4) the RPM the motors turn at now (the command, without lag or latency)."""
        return self._speed.copy()

    def close(self) -> None:
        """Nothing to release: the drones are plain arrays."""
