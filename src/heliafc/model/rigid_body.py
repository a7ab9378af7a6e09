"""Rigid-body kinematics: quaternions, rotation matrices, Euler angles (Eq. 1, 15).

Conventions: NED inertial frame, body x nose / y right / z down, the unit
quaternion q = [q0, q1, q2, q3] maps body to inertial coordinates
(v_NED = R(q) v_body), Euler angles ZYX (psi, theta, phi).
"""

from __future__ import annotations

import numpy as np

from heliafc import _trig
from heliafc._jit import jit, jit_inline

__all__ = [
    "euler_angles",
    "euler_from_rot",
    "euler_to_quat",
    "quat_to_rot",
    "rot_entries",
    "rot_from_quat",
    "rot_tuple",
]

F9 = tuple[float, float, float, float, float, float, float, float, float]


@jit
def rot_entries(q0: float, q1: float, q2: float, q3: float) -> F9:
    """Eq. (1): the rotation matrix R (body -> NED) of the unit quaternion
    (q0, q1, q2, q3), row by row."""
    return (
        1.0 - 2.0 * (q2 * q2 + q3 * q3),
        2.0 * (q1 * q2 - q0 * q3),
        2.0 * (q1 * q3 + q0 * q2),
        2.0 * (q1 * q2 + q0 * q3),
        1.0 - 2.0 * (q1 * q1 + q3 * q3),
        2.0 * (q2 * q3 - q0 * q1),
        2.0 * (q1 * q3 - q0 * q2),
        2.0 * (q2 * q3 + q0 * q1),
        1.0 - 2.0 * (q1 * q1 + q2 * q2),
    )


@jit
def rot_from_quat(q0: float, q1: float, q2: float, q3: float, R: np.ndarray) -> None:
    """Rotation matrix R (body -> NED) of the unit quaternion (q0, q1, q2, q3), into ``R``."""
    Rt = rot_entries(q0, q1, q2, q3)
    for i in range(3):
        for j in range(3):
            R[i, j] = Rt[3 * i + j]


@jit_inline
def rot_tuple(R: np.ndarray) -> F9:
    """The entries of the rotation matrix ``R``, row by row (the form the scalar control
    functions take)."""
    return R[0, 0], R[0, 1], R[0, 2], R[1, 0], R[1, 1], R[1, 2], R[2, 0], R[2, 1], R[2, 2]


@jit
def quat_to_rot(q: np.ndarray, R: np.ndarray) -> None:
    """Rotation matrix R (body -> NED) of the unit quaternion ``q``, written into ``R``."""
    rot_from_quat(q[0], q[1], q[2], q[3], R)


@jit
def euler_angles(
    r00: float, r10: float, r20: float, r21: float, r22: float
) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi), rad, of the rotation matrix with these entries."""
    s = min(1.0, max(-1.0, -r20))
    return _trig.atan2(r21, r22), _trig.asin(s), _trig.atan2(r10, r00)


@jit
def euler_from_rot(R: np.ndarray) -> tuple[float, float, float]:
    """ZYX Euler angles (phi, theta, psi), rad, of a rotation matrix (:func:`euler_angles`)."""
    return euler_angles(R[0, 0], R[1, 0], R[2, 0], R[2, 1], R[2, 2])


@jit
def euler_to_quat(phi: float, theta: float, psi: float, q: np.ndarray) -> None:
    """Unit quaternion of ZYX Euler angles, written into ``q``."""
    cr, sr = _trig.cos(0.5 * phi), _trig.sin(0.5 * phi)
    cp, sp = _trig.cos(0.5 * theta), _trig.sin(0.5 * theta)
    cy, sy = _trig.cos(0.5 * psi), _trig.sin(0.5 * psi)
    q[0] = cr * cp * cy + sr * sp * sy
    q[1] = sr * cp * cy - cr * sp * sy
    q[2] = cr * sp * cy + sr * cp * sy
    q[3] = cr * cp * sy - sr * sp * cy
