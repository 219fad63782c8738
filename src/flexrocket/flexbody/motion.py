"""Equations of motion of a free-flying `FlexibleBody` as a first-order system.

State y = [R (3), Q (4), v_B (3), ω_B (3), q (n), q̇ (n)]: R the B origin in the inertial frame
I [m], Q the unit quaternion (scalar first) rotating B components into I, v_B and ω_B the
velocity of the B origin and the angular velocity in B components.

    Ṙ = C(Q) v_B,   Q̇ = ½ Q ⊗ (0, ω_B),
    𝕄(q) [a_B; ω̇_B; q̈] = [F; G; f] − Q(ω, q, q̇) − [0; 0; f_el],   v̇_B = a_B − ω_B × v_B.

External loads come from a callable ``loads(t, y) -> (F_B, G_B, f)``; none means force-free.
The flight dynamics (DESIGN §8) build on this right-hand side.
"""

from __future__ import annotations

import os
from collections.abc import Callable

import numpy as np

from ..errors import ParameterError
from ..vecmath import cross3, quat_rate, quat_to_matrix
from .body import FlexibleBody


def state_slices(n_q: int) -> dict[str, slice]:
    """Where each part of the state vector sits.

    Parameters
    ----------
    n_q : int
        Number of elastic coordinates.

    Returns
    -------
    dict of str to slice
        ``R``, ``Q``, ``v``, ``omega``, ``q`` and ``qdot`` → their slices of the
        (13 + 2 n_q,) state.
    """
    return {"R": slice(0, 3), "Q": slice(3, 7), "v": slice(7, 10), "omega": slice(10, 13),
            "q": slice(13, 13 + n_q), "qdot": slice(13 + n_q, 13 + 2 * n_q)}


def initial_state(body: FlexibleBody, *, R=(0, 0, 0), Q=(1, 0, 0, 0), v=(0, 0, 0),
                  omega=(0, 0, 0), q=None, qdot=None) -> np.ndarray:
    """Assemble a state vector (defaults: at rest, undeformed, B aligned with I).

    Parameters
    ----------
    body : FlexibleBody
        The body (for its number of elastic coordinates n).
    R : array_like
        (3,) position of the B origin in I [m].
    Q : array_like
        (4,) attitude quaternion, scalar first, B → I (normalized here).
    v : array_like
        (3,) velocity of the B origin v_B [m/s], B components.
    omega : array_like
        (3,) angular velocity ω_B [rad/s], B components.
    q, qdot : array_like, optional
        (n,) elastic coordinates and their rates; None for zeros.

    Returns
    -------
    ndarray
        (13 + 2n,) state y (module docstring, `state_slices`).
    """
    n = body.n_q
    qt = np.asarray(Q, dtype=float)
    return np.concatenate([
        np.asarray(R, float), qt / np.linalg.norm(qt), np.asarray(v, float),
        np.asarray(omega, float), np.zeros(n) if q is None else np.asarray(q, float),
        np.zeros(n) if qdot is None else np.asarray(qdot, float),
    ])


def make_rhs(body: FlexibleBody, loads: Callable | None = None, *,
             geometric: bool = False,
             compiled: bool | None = None) -> Callable[[float, np.ndarray], np.ndarray]:
    """Right-hand side f(t, y) for `scipy.integrate.solve_ivp`.

    ``geometric``: include the stress stiffening K_G(ω) of the current spin (needs the body's
    ``Kg_spin``). The inertia, the structure and the state's kinematics run compiled
    (`flexbody.compiled.free_rhs`, the same equations) where numba is on; ``loads`` is
    called from Python either way.

    Parameters
    ----------
    body : FlexibleBody
        The reduced body.
    loads : callable, optional
        ``loads(t, y) -> (F_B, G_B, f)``: external force [N] and moment about the B origin
        [N·m] in B components, and the (n,) generalized elastic forces; None for force-free.
    geometric : bool
        Include K_G(ω) q in the elastic forces (a body without ``Kg_spin`` adds zero).
    compiled : bool, optional
        The compiled path (True), the numpy one (False); None: compiled when numba is on
        (``FLEXROCKET_NO_JIT`` unset) and the body has no geometric stiffness asked for.

    Returns
    -------
    callable
        ``rhs(t, y) -> ẏ``, both (13 + 2n,) arrays; t [s]. The quaternion rate carries a
        term that pulls |Q| back to 1.
    """
    from .. import jit

    use_kernel = (jit.HAVE_NUMBA and not jit.jit_disabled(os.environ) and not geometric) \
        if compiled is None else bool(compiled)
    if use_kernel:
        if geometric:
            raise ParameterError("compiled", "the compiled path has no geometric stiffness")
        return _compiled_rhs(body, loads)
    at = state_slices(body.n_q)
    sR, sQ, sv, sw, sq, sqd = (at[k] for k in ("R", "Q", "v", "omega", "q", "qdot"))

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        qt = y[sQ]
        v, w = y[sv], y[sw]
        q, qd = y[sq], y[sqd]
        rhs_vec = -body.quadratic_velocity(w, q, qd)
        rhs_vec[6:] -= body.elastic_force(q, qd, omega=w if geometric else None)
        if loads is not None:
            F, G, f = loads(t, y)
            rhs_vec[:3] += F
            rhs_vec[3:6] += G
            rhs_vec[6:] += f
        acc = np.linalg.solve(body.generalized_mass(q), rhs_vec)
        out = np.empty_like(y)
        out[sR] = quat_to_matrix(qt) @ v
        out[sQ] = quat_rate(qt, w) + (1.0 - qt @ qt) * qt  # keeps |Q| = 1 (drift term)
        out[sv] = acc[:3] - cross3(w, v)
        out[sw] = acc[3:6]
        out[sq] = qd
        out[sqd] = acc[6:]
        return out

    return rhs


def _compiled_rhs(body: FlexibleBody, loads: Callable | None):
    """`make_rhs` on `flexbody.compiled.free_rhs_flat`: the body packed once, in one buffer."""
    from ..jit import prepare_kernel_cache
    from . import compiled

    prepare_kernel_cache()
    buf = compiled.pack_flat(body)
    n = body.n_q
    zero = np.zeros(6 + n)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        ext = zero
        if loads is not None:
            F, G, f = loads(t, y)
            ext = np.concatenate([np.asarray(F, float), np.asarray(G, float),
                                  np.asarray(f, float)])
        out = np.empty(13 + 2 * n)
        compiled.free_rhs_flat(np.ascontiguousarray(y, dtype=float), buf, n, ext, out)
        return out

    return rhs


def invariants(body: FlexibleBody, y: np.ndarray) -> dict[str, np.ndarray | float]:
    """Inertial linear momentum, angular momentum about the I origin, and total energy.

    Parameters
    ----------
    body : FlexibleBody
        The body.
    y : ndarray
        (13 + 2n,) state (`state_slices`).

    Returns
    -------
    dict
        ``linear_momentum`` (3,) [kg·m/s] and ``angular_momentum`` (3,) [kg·m²/s] in I
        components, and ``energy`` [J], kinetic plus ½ qᵀK_q q (conserved when force-free).
    """
    at = state_slices(body.n_q)
    C = quat_to_matrix(y[at["Q"]])
    v, w, q, qd = (y[at[k]] for k in ("v", "omega", "q", "qdot"))
    p, h = body.momentum(v, w, q, qd)
    p_i = C @ p
    return {
        "linear_momentum": p_i,
        "angular_momentum": np.cross(y[at["R"]], p_i) + C @ h,
        "energy": body.kinetic_energy(v, w, q, qd) + body.strain_energy(q),
    }


__all__ = ["initial_state", "invariants", "make_rhs", "state_slices"]
