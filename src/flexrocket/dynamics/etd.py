"""Exponential time differencing for the flexible rocket: the elastic part exactly, the flight
by a fourth-order Runge–Kutta — so the step follows the flight, not the fastest elastic mode.

Write the flight state as y = (e, r) — e = (q, q̇) the elastic coordinates, r the rest — and
split the right-hand side as ẏ = L y + N(t, y), where L is the Jacobian of ẏ with respect to
e at the step's start (structural stiffness and damping through the mass matrix, and whatever
the aerodynamics, the thrust follower and the gyroscopic terms add to them), zero in the r
columns:

    L = [[A, 0], [C, 0]],   A = ∂ė/∂e (2n × 2n),   C = ∂ṙ/∂e.

N = f − L y is then slow: it holds the flight (gravity, thrust, aerodynamic forcing) and the
small nonlinear remainder. Its exponential is exact for any stiffness: with A = V Λ V⁻¹,

    φ_k(τL)(e, r) = (V φ_k(τΛ) V⁻¹ e,  r/k! + τ C V φ_{k+1}(τΛ) V⁻¹ e),
    φ₀(z) = e^z,  φ_{k+1}(z) = (φ_k(z) − 1/k!)/z,

elementwise on the eigenvalues (a Taylor series where |z| < 1). The step is Cox & Matthews'
ETDRK4 (J. Comput. Phys. 176, 2002, eq. 26–29): four evaluations of f, exact for the linear
elastic part, the classical RK4 for the rest (L → 0 gives its weights), and its quadrature is
that of the quadratic through N at the start, the middle and the end of the step. The error is
estimated by the same quadrature with N taken at the new point instead of at the fourth stage
(one evaluation, reused as the next step's first): h(4φ₃ − φ₂)(N(y₁) − N_c), an O(h⁴)
estimate of the O(h⁵) local error of the classical RK4 in the rigid-body rows, used for the
step size with the exponent 1/4.

The elastic rows need one more thing. Their response to the flight is quasi-static (the modes
are far faster than the flight), e ≈ −A⁻¹N(t): it reads the forcing at the step's end, which in
ETDRK4 comes from the fourth stage — a state only second-order accurate, whose error the
quasi-static gain passes straight into e (order reduction: Hochbruck & Ostermann, SIAM J. Numer.
Anal. 43, 2005). The step therefore takes its elastic part from the same quadrature with N at
the new point (the evaluation already made for the error estimate), i.e. forced by the accurate
rigid end state, and keeps the rigid part of RK4; the quadratic's middle value is likewise N at
the dense output's mid-step state (one more evaluation: five per step), for the elastic rows and
for the dense output. The error control then runs on the rigid-body rows (and the air path): the
elastic coordinates follow the forcing with its relative accuracy.

What it does to the elastic modes: nothing numerical — the linear modal motion is propagated
exactly whatever h is (no numerical damping, no period error); only what N carries (the
coupling through the q-dependent mass matrix, the part of the aerodynamic and thrust
stiffness that changes within a step) is integrated to fourth order, and the error control
sees it. The dense output integrates the same quadratic exactly over any part of the step.

Numerically the eigenvector matrix V must be well conditioned: near a coalescence (flutter
onset, where A is defective) cond(V) grows; above ``MAX_COND`` the caller drops the
non-structural part of L (N then carries it, and the error control shortens the step).
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

MAX_COND = 1e7
KMAX = 4  # φ₀ … φ₄ are needed (φ₃ of the step and one more for the coupled rows)
TAYLOR_TERMS = 22
INV_FACT = np.array([1.0 / factorial(j) for j in range(TAYLOR_TERMS + KMAX + 1)])


def phi_functions(z: np.ndarray, kmax: int = KMAX) -> np.ndarray:
    """φ₀(z) … φ_kmax(z) elementwise, shape (kmax + 1,) + z.shape (complex).

    Parameters
    ----------
    z : array_like
        Arguments (τλ, complex or real), any shape; |z| < 1 by a Taylor series.
    kmax : int
        Highest index k wanted, at most `KMAX` (the Taylor coefficients go that far).

    Returns
    -------
    ndarray
        Complex, (kmax + 1,) + z.shape: ``out[k]`` = φ_k(z).
    """
    z = np.asarray(z, dtype=complex)
    out = np.empty((kmax + 1,) + z.shape, dtype=complex)
    small = np.abs(z) < 1.0
    zs = np.where(small, z, 0.0)
    zl = np.where(small, 1.0, z)
    out[0] = np.exp(z)
    for k in range(1, kmax + 1):
        out[k] = (out[k - 1] - INV_FACT[k - 1]) / zl
    if np.any(small):
        # φ_k(z) = Σ_j z^j/(j+k)!, Horner from the highest term.
        for k in range(kmax + 1):
            acc = np.full(z.shape, INV_FACT[TAYLOR_TERMS + k], dtype=complex)
            for j in range(TAYLOR_TERMS - 1, -1, -1):
                acc = acc * zs + INV_FACT[j + k]
            out[k] = np.where(small, acc, out[k])
    return out


@dataclass(frozen=True)
class LinearPart:
    """L of the module docstring in modal form: eigenvalues ``lam`` (2n,), ``V``, ``Vi`` =
    V⁻¹ (2n × 2n), ``CV`` = C V (m × 2n) for the m non-elastic rows; ``e`` the slice of the
    elastic entries in the state, ``cond`` the condition number of V, ``label`` what L holds."""

    lam: np.ndarray
    V: np.ndarray
    Vi: np.ndarray
    CV: np.ndarray
    A: np.ndarray
    C: np.ndarray
    e: slice
    cond: float
    label: str = ""

    @classmethod
    def from_blocks(cls, A: np.ndarray, C: np.ndarray, e: slice, label: str = "") -> LinearPart:
        """L in modal form from its blocks, by an eigen-decomposition of ``A``.

        Parameters
        ----------
        A : ndarray
            ∂ė/∂e, (2n, 2n).
        C : ndarray
            ∂ṙ/∂e of the m non-elastic rows, (m, 2n).
        e : slice
            The elastic entries (q, q̇) in the state.
        label : str
            What L holds (for diagnostics).

        Returns
        -------
        LinearPart
            λ, V, V⁻¹, C V and cond(V) (2-norm) of ``A``.
        """
        lam, V = np.linalg.eig(A)
        V = V.astype(complex)
        Vi = np.linalg.inv(V)
        cond = float(np.linalg.norm(V, 2) * np.linalg.norm(Vi, 2))
        return cls(lam.astype(complex), V, Vi, C @ V, A, C, e, cond, label)

    @classmethod
    def none(cls, n_state: int, e: slice) -> LinearPart:
        """L = 0 (a rigid body, or no elastic coordinates): ETDRK4 is then RK4.

        Parameters
        ----------
        n_state : int
            Size of the state.
        e : slice
            The elastic entries in the state (may be empty).

        Returns
        -------
        LinearPart
            Zero eigenvalues, V = V⁻¹ = I, zero C; ``label`` ``"none"``.
        """
        m = e.stop - e.start
        z = np.zeros((m, m), dtype=complex)
        return cls(np.zeros(m, dtype=complex), np.eye(m, dtype=complex),
                   np.eye(m, dtype=complex), np.zeros((n_state - m, m), dtype=complex),
                   np.zeros((m, m)), np.zeros((n_state - m, m)), e, 1.0, "none") if m else \
            cls(np.zeros(0, dtype=complex), z, z, np.zeros((n_state, 0), dtype=complex),
                np.zeros((0, 0)), np.zeros((n_state, 0)), e, 1.0, "none")

    # ---------------------------------------------------------------- helpers
    def split(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(z = V⁻¹ e, r) of a state-sized vector.

        Parameters
        ----------
        x : ndarray
            A state-sized vector, (size,).

        Returns
        -------
        z : ndarray
            Modal coordinates V⁻¹ x_e of its elastic entries, complex (2n,).
        r : ndarray
            Its other entries in state order, (size − 2n,).
        """
        e = self.e
        r = np.concatenate([x[: e.start], x[e.stop:]])
        return self.Vi @ x[e], r

    def apply(self, x: np.ndarray) -> np.ndarray:
        """L x.

        Parameters
        ----------
        x : ndarray
            A state-sized vector, (size,).

        Returns
        -------
        ndarray
            L x, (size,): A x_e in the elastic rows, C x_e in the others.
        """
        out = np.zeros_like(x)
        xe = x[self.e]
        out[self.e] = self.A @ xe
        Cx = self.C @ xe
        out[: self.e.start] = Cx[: self.e.start]
        out[self.e.stop:] = Cx[self.e.start:]
        return out

    def combine(self, terms, size: int) -> np.ndarray:
        """Σ c φ_k(τL) x over ``terms`` = [(c, k, τ, phis_at_τ, (z, r)), …] → state vector.

        ``phis_at_τ``: `phi_functions` (τλ) computed once per τ.

        Parameters
        ----------
        terms : sequence of tuple
            (c, k, τ, phis, (z, r)): coefficient c, index k, time τ [s], `phi_functions`
            of τλ, and the vector x split by `split`.
        size : int
            Size of the state.

        Returns
        -------
        out : ndarray
            The sum, a real state vector (size,).
        ez : ndarray
            Σ c φ_k(τΛ) z: the modal coordinates of its elastic rows, complex (2n,).
        """
        ez = np.zeros(self.lam.shape, dtype=complex)
        rz = np.zeros(self.lam.shape, dtype=complex)
        r = None
        for c, k, tau, phis, (z, xr) in terms:
            ez = ez + c * phis[k] * z
            rz = rz + (c * tau) * phis[k + 1] * z
            term = (c * INV_FACT[k]) * xr
            r = term if r is None else r + term
        out = np.empty(size)
        e = self.e
        out[e] = (self.V @ ez).real
        rr = r + (self.CV @ rz).real
        out[: e.start] = rr[: e.start]
        out[e.stop:] = rr[e.start:]
        return out, ez


def etd4_step(f, t: float, y: np.ndarray, h: float, f0: np.ndarray, lin: LinearPart):
    """One ETDRK4 step of size ``h`` from (t, y) with f(t, y) = ẏ and f0 = f(t, y).

    Five evaluations of ``f`` (module docstring).

    Parameters
    ----------
    f : callable
        ``f(t, y) -> ẏ``, the right-hand side (state-sized arrays).
    t : float
        Time at the step's start [s].
    y : ndarray
        State there, (size,).
    h : float
        Step size [s].
    f0 : ndarray
        f(t, y), (size,).
    lin : LinearPart
        L at the step's start.

    Returns
    -------
    y1 : ndarray
        The new state at t + h, (size,).
    f1 : ndarray
        f there, from N at the predictor point and the linear part (N varies slowly).
    err : ndarray
        The error estimate, state-sized, zero in the elastic rows.
    dense : tuple
        (t, h, s0, sN0, sb1, sb2): the data of `dense_output` and `dense_rates`.
    """
    size = y.size
    N0 = f0 - lin.apply(y)
    zy, ry = lin.split(y)
    s0 = (zy, ry)
    sN0 = lin.split(N0)
    ph2 = phi_functions(0.5 * h * lin.lam)
    ph1 = phi_functions(h * lin.lam)
    hh = 0.5 * h
    a, _ = lin.combine([(1.0, 0, hh, ph2, s0), (hh, 1, hh, ph2, sN0)], size)
    fa = f(t + hh, a)
    sNa = lin.split(fa - lin.apply(a))
    b, _ = lin.combine([(1.0, 0, hh, ph2, s0), (hh, 1, hh, ph2, sNa)], size)
    fb = f(t + hh, b)
    sNb = lin.split(fb - lin.apply(b))
    sa = lin.split(a)
    c_terms = [(1.0, 0, hh, ph2, sa), (2 * hh, 1, hh, ph2, sNb), (-hh, 1, hh, ph2, sN0)]
    c, _ = lin.combine(c_terms, size)
    fc = f(t + h, c)
    Nc = fc - lin.apply(c)
    sNc = lin.split(Nc)
    # Quadratic through N0, Nm = (Na + Nb)/2, N1 = Nc: b1 = −3N0 + 4Nm − N1, b2 = 2N0 − 4Nm + 2N1.
    sb1 = _lin3(-3.0, sN0, 2.0, sNa, 2.0, sNb, -1.0, sNc)
    sb2 = _lin3(2.0, sN0, -2.0, sNa, -2.0, sNb, 2.0, sNc)
    y1, _ = lin.combine([(1.0, 0, h, ph1, s0), (h, 1, h, ph1, sN0), (h, 2, h, ph1, sb1),
                         (2 * h, 3, h, ph1, sb2)], size)
    f1 = f(t + h, y1)
    N1 = f1 - lin.apply(y1)
    dN = lin.split(N1 - Nc)
    # The same quadrature with N at the new point: its difference estimates the error; its
    # elastic part, forced by N at the accurate rigid end state, replaces the predictor's.
    corr, _ = lin.combine([(4 * h, 3, h, ph1, dN), (-h, 2, h, ph1, dN)], size)
    e = lin.e
    err = corr.copy()
    err[e] = 0.0
    y1[e] += corr[e]
    sb1 = (sb1[0] - dN[0], sb1[1] - dN[1])
    sb2 = (sb2[0] + 2 * dN[0], sb2[1] + 2 * dN[1])
    # The middle of the quadratic likewise: N at the dense output's mid-step state (the
    # average of the RK stages is only second-order there), for the elastic rows of y1 and
    # for the dense output of every row.
    dense = (t, h, s0, sN0, sb1, sb2)
    ym = dense_output(lin, dense, np.array([t + hh]), size)[0]
    sNm = lin.split(f(t + hh, ym) - lin.apply(ym))
    sN1 = lin.split(N1)
    sb1 = _lin3(-3.0, sN0, 4.0, sNm, -1.0, sN1, 0.0, sN1)
    sb2 = _lin3(2.0, sN0, -4.0, sNm, 2.0, sN1, 0.0, sN1)
    y_el, _ = lin.combine([(1.0, 0, h, ph1, s0), (h, 1, h, ph1, sN0), (h, 2, h, ph1, sb1),
                           (2 * h, 3, h, ph1, sb2)], size)
    y1[e] = y_el[e]
    f1 = N1 + lin.apply(y1)  # N is slow: f at the corrected point from the linear part
    return y1, f1, err, (t, h, s0, sN0, sb1, sb2)


def _lin3(c0, s0, c1, s1, c2, s2, c3, s3):
    return (c0 * s0[0] + c1 * s1[0] + c2 * s2[0] + c3 * s3[0],
            c0 * s0[1] + c1 * s1[1] + c2 * s2[1] + c3 * s3[1])


def _dense_point(lin: LinearPart, dense, t: float, size: int):
    """(x, z, θ) at time ``t`` inside a step: the state, its elastic rows' modal coordinates
    and the step fraction."""
    t0, h, s0, sN0, sb1, sb2 = dense
    tau = float(t - t0)
    th = tau / h
    ph = phi_functions(tau * lin.lam)
    x, ez = lin.combine([(1.0, 0, tau, ph, s0), (tau, 1, tau, ph, sN0),
                         (tau * th, 2, tau, ph, sb1), (2 * tau * th * th, 3, tau, ph, sb2)], size)
    return x, ez, th


def dense_output(lin: LinearPart, dense, times: np.ndarray, size: int) -> np.ndarray:
    """States (len(times), size) inside a step from its `etd4_step` data: the exact
    integral of the step's quadratic N (module docstring) from its start to each time.

    Parameters
    ----------
    lin : LinearPart
        L of the step.
    dense : tuple
        The step's dense-output data from `etd4_step`.
    times : ndarray
        Times [s] within the step [t, t + h], (k,).
    size : int
        Size of the state.

    Returns
    -------
    ndarray
        The states, (k, size).
    """
    return np.array([_dense_point(lin, dense, t, size)[0] for t in times]).reshape(-1, size)


def dense_rates(lin: LinearPart, dense, times: np.ndarray, size: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """(states, rates) (len(times), size) inside a step: the states of `dense_output` and
    their time derivatives. The dense output solves ẏ = L y + N(θ) exactly, with the step's
    quadratic N(θ) = N0 + θ b1 + θ² b2 (θ = τ/h), so ẏ = L y + N(θ) there: in modal form
    the elastic rows Re(V (λ ⊙ z + z_N(θ))), the others Re(CV z) + r_N(θ). It differs from
    f(t, y) by the quadratic's interpolation error of N, O(h³) over the step.

    Parameters
    ----------
    lin : LinearPart
        L of the step.
    dense : tuple
        The step's dense-output data from `etd4_step`.
    times : ndarray
        Times [s] within the step, (k,).
    size : int
        Size of the state.

    Returns
    -------
    states : ndarray
        The states, (k, size), as `dense_output`.
    rates : ndarray
        Their time derivatives ẏ, (k, size).
    """
    _t0, _h, _s0, sN0, sb1, sb2 = dense
    states = np.empty((len(times), size))
    rates = np.empty_like(states)
    e = lin.e
    for i, t in enumerate(times):
        states[i], ez, th = _dense_point(lin, dense, t, size)
        zN = sN0[0] + th * sb1[0] + th * th * sb2[0]
        rN = sN0[1] + th * sb1[1] + th * th * sb2[1]
        rates[i, e] = (lin.V @ (lin.lam * ez + zN)).real
        rr = rN + (lin.CV @ ez).real
        rates[i, : e.start] = rr[: e.start]
        rates[i, e.stop:] = rr[e.start:]
    return states, rates


__all__ = ["MAX_COND", "LinearPart", "dense_output", "dense_rates", "etd4_step",
           "phi_functions"]
