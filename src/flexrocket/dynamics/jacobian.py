"""The linear part L of the exponential integrator (`etd`): ∂ẏ/∂(q, q̇) at the step's start.

Compiled path: the generalized loads b = [F; G; f] − Q − [0; 0; K q + D q̇] are differenced
with respect to the elastic coordinates (`kernel.load_jacobian`) and mapped through the mass
matrix of the phase — free flight 𝕄⁻¹, the rail the (x, q) rows, the launcher the q rows — into
the rows of ẏ:

    ∂v̇/∂e = ∂a/∂e,  ∂ω̇/∂e = ∂ω̇/∂e,  ∂q̇/∂e = [0, I],  ∂q̈/∂e,

dropping the derivative of 𝕄⁻¹ with q (it stays in N, where it is small). The aerodynamic
stiffness and damping of the fins change with the dynamic pressure by a sizeable fraction of the
structure's (a third of the fin-torsion stiffness at the example's max-q), and L must follow
them closely for N to stay slow: it is rebuilt at every step, which costs 2n + 1 evaluations of
the loads (no solves). The reference path differences the numpy right-hand side itself.
"""

from __future__ import annotations

import numpy as np

from .equations import FREE, HOLD, RAIL, StateLayout


def rows_from_loads(layout: StateLayout, phase: int, Mm: np.ndarray,
                    jb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, C) of `etd.LinearPart` from 𝕄 and ∂b/∂e (6+n × 2n) in ``phase``.

    Parameters
    ----------
    layout : equations.StateLayout
        The state's layout (n elastic coordinates).
    phase : int
        FREE, RAIL or HOLD (`equations`): which rows of 𝕄 are solved with.
    Mm : ndarray
        Generalized mass matrix 𝕄, (6 + n, 6 + n).
    jb : ndarray
        ∂b/∂e, (6 + n, 2n), with respect to e = (q, q̇).

    Returns
    -------
    A : ndarray
        ∂ė/∂e, (2n, 2n): [0, I] over ∂q̈/∂e.
    C : ndarray
        ∂ṙ/∂e of the non-elastic rows in state order, (size − 2n, 2n): the v̇ and ω̇ rows
        in free flight, v̇_x on the rail, zero on the launcher.

    Raises
    ------
    ValueError
        For an unknown ``phase``.
    """
    n = layout.n
    m = 2 * n
    A = np.zeros((m, m))
    A[:n, n:] = np.eye(n)
    C = np.zeros((layout.size - m, m))
    if phase == FREE:
        dacc = np.linalg.solve(Mm, jb)
        A[n:] = dacc[6:]
        C[7:10] = dacc[0:3]
        C[10:13] = dacc[3:6]
    elif phase == RAIL:
        idx = np.r_[0, 6:6 + n]
        dacc = np.linalg.solve(Mm[np.ix_(idx, idx)], jb[idx])
        A[n:] = dacc[1:]
        C[7] = dacc[0]
    elif phase == HOLD:
        A[n:] = np.linalg.solve(Mm[6:, 6:], jb[6:])
    else:
        raise ValueError(f"unknown phase {phase!r}")
    return A, C


def structural_loads_jacobian(Kq: np.ndarray, Dq: np.ndarray) -> np.ndarray:
    """∂b/∂e of the structure alone: [0; 0; −K_q, −D_q] — the fallback L.

    Parameters
    ----------
    Kq : ndarray
        Reduced stiffness K_q, (n, n).
    Dq : ndarray
        Reduced damping D_q, (n, n).

    Returns
    -------
    ndarray
        (6 + n, 2n): zero in the six rigid rows.
    """
    n = Kq.shape[0]
    jb = np.zeros((6 + n, 2 * n))
    jb[6:, :n] = -Kq
    jb[6:, n:] = -Dq
    return jb


__all__ = ["rows_from_loads", "structural_loads_jacobian"]
