"""Vectorized rotation helpers in PyBullet's conventions.

Quaternions are (x, y, z, w) like PyBullet; Euler angles are roll x, pitch y, yaw z with
R = Rz(yaw)·Ry(pitch)·Rx(roll), matching ``getEulerFromQuaternion``.
"""

from __future__ import annotations

import numpy as np


def euler_to_quat(euler: np.ndarray) -> np.ndarray:
    """(..., 3) roll, pitch, yaw -> (..., 4) quaternion (x, y, z, w)."""
    half = 0.5 * np.asarray(euler, dtype=np.float64)
    cr, cp, cy = np.cos(half[..., 0]), np.cos(half[..., 1]), np.cos(half[..., 2])
    sr, sp, sy = np.sin(half[..., 0]), np.sin(half[..., 1]), np.sin(half[..., 2])
    return np.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        axis=-1,
    )


def quat_to_euler(quat: np.ndarray) -> np.ndarray:
    """(..., 4) quaternion (x, y, z, w) -> (..., 3) roll, pitch, yaw."""
    x, y, z, w = (np.asarray(quat, dtype=np.float64)[..., i] for i in range(4))
    roll = np.arctan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return np.stack([roll, pitch, yaw], axis=-1)


def yaw_rotation(yaw: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """Rotate (..., 3) world vectors into the frame turned by ``yaw`` about z (heading frame)."""
    c, s = np.cos(yaw), np.sin(yaw)
    x, y = vectors[..., 0], vectors[..., 1]
    return np.stack([c * x + s * y, -s * x + c * y, vectors[..., 2]], axis=-1)


def euler_rates(euler: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """(..., 3) roll, pitch, yaw rates of a drone at attitude ``euler`` turning at the
    world-frame angular velocity ``omega`` (inverting ω = φ̇·Rz·Ry·x̂ + θ̇·Rz·ŷ + ψ̇·ẑ;
    singular at pitch ±π/2, which no flight here reaches)."""
    e, w = np.asarray(euler, dtype=np.float64), np.asarray(omega, dtype=np.float64)
    cy, sy = np.cos(e[..., 2]), np.sin(e[..., 2])
    roll_rate = (cy * w[..., 0] + sy * w[..., 1]) / np.cos(e[..., 1])
    pitch_rate = cy * w[..., 1] - sy * w[..., 0]
    yaw_rate = w[..., 2] + roll_rate * np.sin(e[..., 1])
    return np.stack([roll_rate, pitch_rate, yaw_rate], axis=-1)


def wrap_angle(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return (np.asarray(angle) + np.pi) % (2.0 * np.pi) - np.pi


def euler_to_matrix(euler: np.ndarray) -> np.ndarray:
    """(..., 3) roll, pitch, yaw -> (..., 3, 3) body-to-world rotation Rz·Ry·Rx."""
    e = np.asarray(euler, dtype=np.float64)
    cr, cp, cy = np.cos(e[..., 0]), np.cos(e[..., 1]), np.cos(e[..., 2])
    sr, sp, sy = np.sin(e[..., 0]), np.sin(e[..., 1]), np.sin(e[..., 2])
    rows = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=-2)
