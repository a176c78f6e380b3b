"""Frame and quaternion conventions: the one place where orders are converted.

Comply stores quaternions as **w, x, y, z** (MuJoCo's and viser's order). SciPy's
``Rotation.from_quat`` and rerun use x, y, z, w; pinocchio stores x, y, z, w. Rotation matrices
``R_world_body`` (3, 3) map body-frame vectors to the world frame.
"""

from __future__ import annotations

import mujoco
import numpy as np


def mat_to_quat_wxyz(R) -> np.ndarray:
    """Rotation matrix (3, 3) -> unit quaternion (4,) w, x, y, z."""
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, dtype=float).reshape(9))
    return q


def quat_wxyz_to_mat(q) -> np.ndarray:
    """Unit quaternion (4,) w, x, y, z -> rotation matrix (3, 3)."""
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, dtype=float))
    return R.reshape(3, 3)


def wxyz_to_xyzw(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return q[..., [1, 2, 3, 0]]


def xyzw_to_wxyz(q) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return q[..., [3, 0, 1, 2]]


def orientation_error(R_desired, R) -> np.ndarray:
    """Rotation vector (3,) [rad], world frame, that turns ``R`` into ``R_desired``."""
    dR = np.asarray(R_desired) @ np.asarray(R).T
    q = mat_to_quat_wxyz(dR)
    if q[0] < 0:
        q = -q
    v = np.empty(3)
    mujoco.mju_quat2Vel(v, q, 1.0)
    return v


#: The tool points straight down: flange z -> world -z, flange y -> world y (the home posture's).
R_TOOL_DOWN = np.array([[-1.0, 0, 0], [0, 1.0, 0], [0, 0, -1.0]])
