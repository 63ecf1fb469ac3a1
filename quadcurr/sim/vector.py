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
    mass: float,
    kf: float,
    km: float,
    gravity: float,
    damping: float,
    dt: float,
    substeps: int,
    ground: bool,
) -> None:
    n = pos.shape[0]
    ixx, iyy, izz = inertia[0], inertia[1], inertia[2]
    for i in range(n):
        # Rotor forces are constant over the control step: fold them into body-frame wrench.
        thrust = 0.0
        tau_x = 0.0
        tau_y = 0.0
        tau_z = 0.0
        for j in range(4):
            f = kf * rpm[i, j] * rpm[i, j]
            thrust += f
            tau_x += motor_xy[j, 1] * f
            tau_y -= motor_xy[j, 0] * f
            tau_z += motor_spin[j] * km * rpm[i, j] * rpm[i, j]
        px, py, pz = pos[i, 0], pos[i, 1], pos[i, 2]
        qx, qy, qz, qw = quat[i, 0], quat[i, 1], quat[i, 2], quat[i, 3]
        vx, vy, vz = vel[i, 0], vel[i, 1], vel[i, 2]
        wx, wy, wz = omega[i, 0], omega[i, 1], omega[i, 2]
        for _ in range(substeps):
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
            ax = thrust * r02 / mass - lin_damp * vx
            ay = thrust * r12 / mass - lin_damp * vy
            az = thrust * r22 / mass - gravity - lin_damp * vz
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
        self._inertia = np.asarray(vehicle.inertia, dtype=np.float64)

    def reset(self, states: np.ndarray, indices: np.ndarray | None = None) -> None:
        idx = slice(None) if indices is None else np.asarray(indices)
        states = check_states(states, self.n if indices is None else len(idx))
        self._pos[idx] = states[:, POS]
        self._quat[idx] = euler_to_quat(states[:, EULER])
        self._vel[idx] = states[:, VEL]
        self._omega[idx] = states[:, OMEGA]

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
            v.mass,
            v.kf,
            v.km,
            v.gravity,
            s.damping,
            1.0 / s.physics_hz,
            s.substeps,
            s.ground,
        )

    def states(self) -> np.ndarray:
        _states_kernel(self._pos, self._quat, self._vel, self._omega, self._out)
        return self._out.copy()

    def close(self) -> None:
        """Nothing to release: the drones are plain arrays."""
