"""Rotations for the 6-D learner, in pure numpy: quaternions, rotation vectors, angular velocity.

Conventions (docs/formats.md): quaternions are **w, x, y, z**, unit, and ``quat_tool`` is the
tool's orientation in the world, ``R_world_tool`` (it maps tool-frame vectors to world vectors).
Angular velocities and torques are world vectors. This is the learner's one place for these
conversions (:mod:`scenes.frames` is the simulator's, which uses MuJoCo's own routines; a test
holds the two to the same answers).

The angular velocity of Eq. 1 for rotation is the backward difference of the orientation, in the
world frame::

    ω(i) = log(R(i) R(i-1)ᵀ) / τ_i        [rad/s], τ_i = t(i) - t(i-1)

``log`` the rotation vector (axis times angle, angle in [0, π]) of a rotation matrix.
"""

from __future__ import annotations

import numpy as np


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4) w, x, y, z -> rotation matrices (..., 3, 3). Normalised first."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    w, x, y, z = np.moveaxis(q, -1, 0)
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - w * z)
    R[..., 0, 2] = 2 * (x * z + w * y)
    R[..., 1, 0] = 2 * (x * y + w * z)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - w * x)
    R[..., 2, 0] = 2 * (x * z - w * y)
    R[..., 2, 1] = 2 * (y * z + w * x)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def matrix_to_quat(R: np.ndarray) -> np.ndarray:
    """A rotation matrix (3, 3) -> its unit quaternion (4,) w, x, y, z with w >= 0 (Shepperd's
    method: the largest of the four diagonal terms first)."""
    M = np.asarray(R, dtype=float)
    tr = float(np.trace(M))
    k = int(np.argmax([tr, M[0, 0], M[1, 1], M[2, 2]]))
    if k == 0:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = np.array([0.25 * s, (M[2, 1] - M[1, 2]) / s, (M[0, 2] - M[2, 0]) / s,
                      (M[1, 0] - M[0, 1]) / s])
    else:
        i = k - 1
        j, m = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(max(1.0 + M[i, i] - M[j, j] - M[m, m], 0.0))
        q = np.empty(4)
        q[1 + i] = 0.25 * s
        q[1 + j] = (M[j, i] + M[i, j]) / s
        q[1 + m] = (M[m, i] + M[i, m]) / s
        q[0] = (M[m, j] - M[j, m]) / s
    q /= np.linalg.norm(q)
    return q if q[0] >= 0 else -q


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton products a ⊗ b (..., 4) of quaternions w, x, y, z (the rotation b, then a)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """The inverse (..., 4) of unit quaternions w, x, y, z."""
    return np.asarray(q, dtype=float) * np.array([1.0, -1.0, -1.0, -1.0])


def quat_rotation_vector(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) [rad] (axis · angle, angle in [0, π]) of unit quaternions
    (..., 4) w, x, y, z (q and -q give the same)."""
    q = np.asarray(q, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    q = np.where(q[..., :1] < 0, -q, q)
    v = q[..., 1:]
    s = np.linalg.norm(v, axis=-1)
    angle = 2.0 * np.arctan2(s, q[..., 0])
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)
    return v * scale[..., None]


def rotation_vector(R: np.ndarray) -> np.ndarray:
    """The rotation vector (3,) [rad] (axis · angle, angle in [0, π]) of a matrix (3, 3)."""
    return quat_rotation_vector(matrix_to_quat(R))


def rotation_about(axis: np.ndarray, angle_rad: float) -> np.ndarray:
    """Rotation matrix (3, 3) by ``angle_rad`` about the unit ``axis`` (3,) (Rodrigues)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle_rad) * K + (1 - np.cos(angle_rad)) * K @ K


def angular_velocity(quat_wxyz: np.ndarray, t: np.ndarray) -> np.ndarray:
    """ω(i) = log(R(i) R(i-1)ᵀ) / τ_i for i = 1..n-1: (n-1, 3) [rad/s], world frame, from the
    tool's orientations ``quat_wxyz`` (n, 4) and times ``t`` (n,) [s]. (R(i) R(i-1)ᵀ, the step
    in world axes, is the quaternion q(i) ⊗ q(i-1)⁻¹.)"""
    q = np.asarray(quat_wxyz, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    step = quat_multiply(q[1:], quat_conjugate(q[:-1]))
    return quat_rotation_vector(step) / np.diff(np.asarray(t, dtype=float))[:, None]


def rotate_quaternions(R: np.ndarray, quat_wxyz: np.ndarray) -> np.ndarray:
    """The orientations ``quat_wxyz`` (n, 4) seen in a world turned by ``R`` (3, 3):
    R_world_tool -> R R_world_tool, as quaternions w, x, y, z (n, 4)."""
    return quat_multiply(matrix_to_quat(R), np.asarray(quat_wxyz, dtype=float))


__all__ = ["quat_to_matrix", "matrix_to_quat", "quat_multiply", "quat_conjugate",
           "quat_rotation_vector", "rotation_vector", "rotation_about", "angular_velocity",
           "rotate_quaternions"]
