"""The small vector and rotation helpers, one home for every layer: cross products (numpy's
`cross` costs tens of µs on tiny arrays), the cross-product matrix, and unit quaternions
(scalar first, w x y z; a quaternion Q rotates B components to I, C(Q) v_B = v_I)."""

from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (length 3), broadcasting the leading axes.

    Parameters
    ----------
    a, b : array_like
        Vectors (…, 3); their leading axes broadcast against each other.

    Returns
    -------
    ndarray
        a × b (…, 3), float, in the components (frame) of the inputs.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def quat_matrices(Q: np.ndarray) -> np.ndarray:
    """The rotation matrices (k, 3, 3), B to I, of unit quaternions ``Q`` (k, 4), scalar
    first (`flexbody.motion.quat_to_matrix`, vectorized).

    Parameters
    ----------
    Q : ndarray
        Unit quaternions (k, 4), w x y z, one per row (not normalized here).

    Returns
    -------
    ndarray
        C(Q) (k, 3, 3) for each row, with C v_B = v_I.
    """
    w, x, y, z = Q[:, 0], Q[:, 1], Q[:, 2], Q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for two 3-vectors (no broadcasting: the cheapest form for one pair).

    Parameters
    ----------
    a, b : ndarray
        Vectors of length 3.

    Returns
    -------
    ndarray
        a × b (3,), in the components of the inputs.
    """
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def skew(v: np.ndarray) -> np.ndarray:
    """[v]ˣ (…, 3, 3), with [v]ˣ w = v × w, over the last axis of ``v`` (…, 3).

    Parameters
    ----------
    v : array_like
        Vectors (…, 3).

    Returns
    -------
    ndarray
        The skew-symmetric cross-product matrices (…, 3, 3), float.
    """
    v = np.asarray(v, dtype=float)
    out = np.zeros(v.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def quat_to_matrix(qt: np.ndarray) -> np.ndarray:
    """C(Q): rotation matrix taking B components to I, for a unit quaternion (w, x, y, z).

    Parameters
    ----------
    qt : ndarray
        Unit quaternion (4,), scalar first (not normalized here).

    Returns
    -------
    ndarray
        C(Q) (3, 3), with C v_B = v_I.
    """
    w, x, y, z = qt
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def quat_rate(qt: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """Q̇ = ½ Q ⊗ (0, ω) for ω in body components [rad/s].

    Parameters
    ----------
    qt : ndarray
        Attitude quaternion Q (4,), w x y z, B to I.
    omega : ndarray
        Angular velocity ω = (p, q, r) of B relative to I, in B components [rad/s].

    Returns
    -------
    ndarray
        Q̇ (4,), w x y z [1/s].
    """
    w, x, y, z = qt
    p, q, r = omega
    return 0.5 * np.array([
        -x * p - y * q - z * r,
        w * p + y * r - z * q,
        w * q + z * p - x * r,
        w * r + x * q - y * p,
    ])


def matrix_to_quat(C: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w ≥ 0, of a rotation matrix (Shepperd's method).

    Parameters
    ----------
    C : ndarray
        Rotation matrix (3, 3), e.g. B to I as from `quat_to_matrix`.

    Returns
    -------
    ndarray
        Unit quaternion (4,), scalar first and non-negative, with C(Q) = ``C``.
    """
    tr = np.trace(C)
    k = int(np.argmax([tr, C[0, 0], C[1, 1], C[2, 2]]))
    if k == 0:
        w = 0.5 * np.sqrt(1 + tr)
        q = [w, (C[2, 1] - C[1, 2]) / (4 * w), (C[0, 2] - C[2, 0]) / (4 * w),
             (C[1, 0] - C[0, 1]) / (4 * w)]
    elif k == 1:
        x = 0.5 * np.sqrt(1 + 2 * C[0, 0] - tr)
        q = [(C[2, 1] - C[1, 2]) / (4 * x), x, (C[0, 1] + C[1, 0]) / (4 * x),
             (C[0, 2] + C[2, 0]) / (4 * x)]
    elif k == 2:
        y = 0.5 * np.sqrt(1 + 2 * C[1, 1] - tr)
        q = [(C[0, 2] - C[2, 0]) / (4 * y), (C[0, 1] + C[1, 0]) / (4 * y), y,
             (C[1, 2] + C[2, 1]) / (4 * y)]
    else:
        z = 0.5 * np.sqrt(1 + 2 * C[2, 2] - tr)
        q = [(C[1, 0] - C[0, 1]) / (4 * z), (C[0, 2] + C[2, 0]) / (4 * z),
             (C[1, 2] + C[2, 1]) / (4 * z), z]
    q = np.asarray(q)
    return q / np.linalg.norm(q) * (1 if q[0] >= 0 else -1)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The Hamilton product a ⊗ b (the rotation b, then a).

    Parameters
    ----------
    a, b : ndarray
        Quaternions (4,), w x y z.

    Returns
    -------
    ndarray
        a ⊗ b (4,), w x y z.
    """
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


def quat_exp(theta: np.ndarray) -> np.ndarray:
    """The unit quaternion of the rotation vector ``theta`` [rad] (axis × angle).

    Parameters
    ----------
    theta : ndarray
        Rotation vector (3,) [rad]; below 1e-300 rad the first-order (1, θ/2) is returned.

    Returns
    -------
    ndarray
        Unit quaternion (4,), w x y z: (cos ½|θ|, sin ½|θ| θ/|θ|).
    """
    ang = np.linalg.norm(theta)
    if ang < 1e-300:
        return np.array([1.0, *(0.5 * theta)])
    return np.concatenate([[np.cos(ang / 2)], np.sin(ang / 2) * theta / ang])


def quat_log(Q: np.ndarray) -> np.ndarray:
    """The rotation vector [rad] of a unit quaternion (`quat_exp`'s inverse).

    Parameters
    ----------
    Q : ndarray
        Unit quaternion (4,), w x y z.

    Returns
    -------
    ndarray
        Rotation vector (3,) [rad], axis × angle; angle 2 atan2(|v|, w) in [0, 2π] (≤ π when w ≥ 0).
    """
    w, v = Q[0], Q[1:]
    s = np.linalg.norm(v)
    if s < 1e-300:
        return 2.0 * v
    return 2.0 * np.arctan2(s, w) * v / s


__all__ = ["cross", "cross3", "matrix_to_quat", "quat_exp", "quat_log", "quat_matrices",
           "quat_multiply", "quat_rate", "quat_to_matrix", "skew"]
