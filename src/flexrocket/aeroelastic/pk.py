"""The p–k flutter solution over airspeed (Hassig 1971), with divergence.

Structure: M q̈ + C q̇ + K q = Q(ω) q in modal coordinates, Q the generalized aerodynamic forces
of harmonic motion at frequency ω (`unsteady`). The p–k method writes the aerodynamic matrix
as Q ≈ Q_R(ω) + (p/ω) Q_I(ω), which is exact for harmonic motion (p = iω) and for quasi-steady
theories (piston theory, where Q is linear in iω), and solves at each speed, for each branch,

    det(p² M + p (C − Q_I/ω) + K − Q_R) = 0

iterating ω = Im p to convergence. The branch is followed from speed to speed by the
eigenvector (modal assurance criterion), not by frequency order, so crossing branches stay
apart. Flutter is the lowest speed where a branch's decay rate Re p turns positive (refined by
Brent's method), or the sweep's first speed when a branch is unstable there already
(``FlutterPoint.below_first_speed``: the flutter lies at or below it); divergence is the
lowest speed where det(K − Q(0)) changes sign, the steady aeroelastic stiffness losing its
positive definiteness.

Damping figures: the decay rate σ = Re p [1/s], the damping ratio ζ = −Re p / |p| and the V–g
diagram's g = 2 Re p / Im p (the structural damping that would hold the branch neutral).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import ConfigError

Flow = Callable[[float, float], np.ndarray]  # (ω [rad/s], V [m/s]) -> Q (n × n complex)
# eigenvalues of M⁻¹K above −_EIG_RTOL × the largest are round-off of a zero (rigid) mode
_EIG_RTOL = 1e-8


@dataclass(frozen=True)
class ModalStructure:
    """Modal mass, stiffness and damping (n × n) [SI per unit modal coordinate], and names."""

    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    names: tuple[str, ...]

    def __post_init__(self) -> None:
        n = len(self.names)
        for f in ("mass", "stiffness", "damping"):
            a = np.asarray(getattr(self, f), dtype=float)
            if a.shape != (n, n) or not np.all(np.isfinite(a)):
                raise ConfigError(f"ModalStructure.{f}: expected a finite ({n} × {n}) matrix")
            object.__setattr__(self, f, a)

    @classmethod
    def from_modes(cls, omega: np.ndarray, names: Sequence[str], damping_ratio: float = 0.0):
        """Mass-normalized modes of circular frequencies ``omega`` [rad/s] with modal damping.

        Parameters
        ----------
        omega : ndarray
            Circular frequencies ω [rad/s] of the modes, shape ``(n,)``.
        names : sequence of str
            The modes' names, ``n`` of them.
        damping_ratio : float
            Modal damping ratio ζ of every mode.

        Returns
        -------
        ModalStructure
            M = I, K = diag ω², C = diag 2ζω.
        """
        w = np.asarray(omega, dtype=float)
        return cls(np.eye(w.size), np.diag(w**2), np.diag(2.0 * damping_ratio * w), tuple(names))

    @property
    def n(self) -> int:
        return len(self.names)

    def in_vacuo(self) -> np.ndarray:
        """Undamped natural circular frequencies [rad/s], ascending.

        Returns
        -------
        ndarray
            √(eigenvalues ω² of M⁻¹K) [rad/s], shape ``(n,)``; eigenvalues within round-off
            of 0 (rigid modes) give 0.

        Raises
        ------
        ConfigError
            An eigenvalue clearly negative (below −1e-8 × the largest |ω²|): the stiffness
            matrix is not positive semi-definite, a mode would have ω² < 0.
        """
        lam = np.sort(np.linalg.eigvals(np.linalg.solve(self.mass, self.stiffness)).real)
        floor = -_EIG_RTOL * float(np.max(np.abs(lam), initial=0.0))
        if lam.size and lam[0] < floor:
            raise ConfigError(f"ModalStructure.stiffness: not positive semi-definite: M⁻¹K has "
                              f"the eigenvalue ω² = {lam[0]:.6g} rad²/s² < 0 (modes "
                              f"{', '.join(self.names)})")
        return np.sqrt(np.maximum(lam, 0.0))


@dataclass(frozen=True)
class FlutterPoint:
    """The first flutter crossing: speed [m/s], dynamic pressure [Pa], frequency [Hz], Mach,
    the branch index, the two modes with the largest share of its motion, and that motion.
    ``below_first_speed``: the branch is already unstable at the sweep's first speed, so the
    flutter lies at or below it; ``speed`` (and the rest) is then that first speed's, an upper
    bound of the flutter speed."""

    speed: float
    dynamic_pressure: float
    frequency_hz: float
    mach: float
    branch: int
    modes: tuple[str, ...]
    shares: tuple[float, ...]
    vector: np.ndarray
    below_first_speed: bool = False


@dataclass(frozen=True)
class FlutterSweep:
    """V–g–f data: ``speeds`` (n_V,), ``eigenvalues`` p (n_V, n_b) of each tracked branch [1/s],
    their ``vectors`` (n_V, n_b, n), and the flutter and divergence found (None: none in the
    range; at or below the first speed: ``FlutterPoint.below_first_speed``,
    ``divergence_below_first_speed``)."""

    speeds: np.ndarray
    eigenvalues: np.ndarray
    vectors: np.ndarray
    density: float
    speed_of_sound: float
    flutter: FlutterPoint | None
    divergence_speed: float | None
    names: tuple[str, ...]
    # the steady aeroelastic stiffness already lost at the sweep's first speed: the divergence
    # lies at or below it, and ``divergence_speed`` (that first speed) is an upper bound
    divergence_below_first_speed: bool = False

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.eigenvalues.imag) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        p = self.eigenvalues
        return -p.real / np.maximum(np.abs(p), 1e-300)

    @property
    def g(self) -> np.ndarray:
        p = self.eigenvalues
        return 2.0 * p.real / np.maximum(np.abs(p.imag), 1e-300)


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|aᴴ b|² / (|a|²|b|²) for the columns of ``a`` against vector ``b``."""
    num = np.abs(np.conj(a).T @ b) ** 2
    return num / np.maximum(np.sum(np.abs(a) ** 2, axis=0) * np.vdot(b, b).real, 1e-300)


class _Solver:
    def __init__(self, structure: ModalStructure, flow: Flow, *, tol: float = 1e-7,
                 max_iter: int = 60):
        self.s, self.flow, self.tol, self.max_iter = structure, flow, tol, max_iter
        self.Minv = np.linalg.inv(structure.mass)
        self.w_ref = float(np.max(structure.in_vacuo()))
        n = structure.n
        self.top = np.hstack([np.zeros((n, n)), np.eye(n)])

    def system(self, omega: float, speed: float) -> np.ndarray:
        s, Minv = self.s, self.Minv
        w = max(omega, 1e-6 * self.w_ref)
        Q = self.flow(w, speed)
        QR, QI = Q.real, Q.imag / w
        return np.vstack([self.top, np.hstack([Minv @ (QR - s.stiffness),
                                               Minv @ (QI - s.damping)])])

    def branch(self, speed: float, omega: float, vec: np.ndarray | None,
               taken: Sequence[complex] = ()):
        """One branch at ``speed``: the p–k fixed point Im p = ω reached from the start
        frequency ``omega``, each iteration taking the root nearest the current ω (ties
        broken by the MAC with ``vec``); roots in ``taken`` (claimed by other branches at this
        speed) are skipped."""
        n = self.s.n
        p = x = None
        for _ in range(self.max_iter):
            lam, X = np.linalg.eig(self.system(omega, speed))
            free = np.ones(lam.size, dtype=bool)
            for t in taken:
                free &= np.abs(lam - t) > 1e-6 * max(abs(t), 1e-3 * self.w_ref)
            cand = np.nonzero(free & (lam.imag >= 0))[0]
            if cand.size == 0:
                cand = np.nonzero(free)[0] if free.any() else np.arange(lam.size)
            dist = np.abs(lam[cand].imag - omega) / max(omega, 1e-3 * self.w_ref)
            if vec is not None:
                dist = dist - 0.05 * _mac(X[:n, cand], vec)
            j = cand[np.argmin(dist)]
            p, x = lam[j], X[:n, j]
            new = abs(p.imag)
            if abs(new - omega) <= self.tol * max(omega, 1e-3 * self.w_ref):
                omega = new
                break
            omega = new
        return p, x / np.linalg.norm(x)


def pk_sweep(structure: ModalStructure, flow: Flow, speeds: Sequence[float], *,
             density: float, speed_of_sound: float = np.inf, steady: Callable | None = None,
             tol: float = 1e-7) -> FlutterSweep:
    """p–k solution of every branch at ``speeds`` [m/s] (ascending, > 0), the flutter point
    (refined) and the divergence speed. ``flow(ω, V)`` gives Q; ``steady(V)`` the steady
    aerodynamic stiffness (default: the real part of Q at ω → 0).

    Parameters
    ----------
    structure : ModalStructure
        Modal mass, stiffness and damping.
    flow : callable
        ``flow(ω [rad/s], V [m/s])`` → Q, (n × n) complex generalized aerodynamic forces of
        harmonic motion (e.g. `analysis.MatchedFlow`).
    speeds : sequence of float
        Airspeeds [m/s], at least two, ascending, > 0.
    density : float
        Air density [kg/m³], for the flutter point's dynamic pressure.
    speed_of_sound : float
        a [m/s], for the flutter point's Mach number (inf: Mach 0).
    steady : callable, optional
        ``steady(V)`` → the (n × n) real steady aerodynamic stiffness for the divergence test;
        None: ``flow(0, V).real``.
    tol : float
        Relative convergence tolerance on ω of each p–k iteration.

    Returns
    -------
    FlutterSweep
        The eigenvalues p [1/s] and vectors of every branch at each speed, the refined first
        flutter point (None if none) and the divergence speed [m/s] (None if none).

    Raises
    ------
    ConfigError
        Fewer than two speeds, or speeds not ascending and > 0.
    """
    V = np.asarray(speeds, dtype=float)
    if V.ndim != 1 or V.size < 2 or np.any(V <= 0) or np.any(np.diff(V) <= 0):
        raise ConfigError("flutter speeds: expected at least two ascending speeds > 0 m/s")
    sol = _Solver(structure, flow, tol=tol)
    n = structure.n
    w0 = structure.in_vacuo()
    lam = np.zeros((V.size, n), dtype=complex)
    vecs = np.zeros((V.size, n, n), dtype=complex)
    omega = w0.copy()
    prev: list = [None] * n
    for i, v in enumerate(V):
        res = [sol.branch(v, float(omega[r]), prev[r]) for r in range(n)]
        # two branches on one root: the one whose previous vector matches it better keeps it,
        # the other looks again among the roots not yet claimed
        order = np.argsort([-(_mac(x[:, None], prev[r])[0] if prev[r] is not None else 0.0)
                            for r, (_, x) in enumerate(res)])
        taken: list[complex] = []
        for r in order:
            p, x = res[r]
            if any(abs(p - t) <= 1e-6 * max(abs(t), 1e-3 * sol.w_ref) for t in taken):
                p, x = sol.branch(v, float(omega[r]), prev[r], taken)
            lam[i, r], vecs[i, r] = p, x
            taken.append(p)
        for r in range(n):
            omega[r], prev[r] = abs(lam[i, r].imag), vecs[i, r]
    flutter = _first_flutter(sol, V, lam, vecs, density, speed_of_sound)
    div, below = _divergence(structure, flow if steady is None else None, steady, V)
    return FlutterSweep(V, lam, vecs, density, speed_of_sound, flutter, div, structure.names,
                        below)


def _first_flutter(sol: _Solver, V, lam, vecs, rho, a) -> FlutterPoint | None:
    """The lowest speed where a branch's decay rate Re p turns positive (refined by Brent's
    method), or the first speed for a branch already unstable there (``below_first_speed``;
    the most unstable such branch); None when every branch stays stable."""
    growth = lam.real
    start = np.nonzero(growth[0] > 0)[0]
    if start.size:
        r = int(start[np.argmax(growth[0, start])])
        vf, p, x, below = float(V[0]), lam[0, r], vecs[0, r], True
    else:
        best = None
        for r in range(lam.shape[1]):
            up = np.nonzero((growth[:-1, r] <= 0) & (growth[1:, r] > 0))[0]
            if up.size == 0:
                continue
            i = int(up[0])
            if best is None or V[i] < V[best[0]]:
                best = (i, r)
        if best is None:
            return None
        i, r = best
        w_start, x_start = abs(lam[i, r].imag), vecs[i, r]

        def rate(v):
            return sol.branch(v, w_start, x_start)[0].real

        lo, hi = V[i], V[i + 1]
        if rate(lo) > 0 or rate(hi) <= 0:  # the branch jumped: keep the grid's crossing
            vf = lo - growth[i, r] * (hi - lo) / (growth[i + 1, r] - growth[i, r])
        else:
            vf = brentq(rate, lo, hi, xtol=1e-9 * hi, rtol=1e-12)
        p, x = sol.branch(vf, w_start, x_start)
        below = False
    share = np.abs(x) ** 2 / np.sum(np.abs(x) ** 2)
    order = np.argsort(share)[::-1][:2]
    names = sol.s.names
    return FlutterPoint(
        speed=float(vf), dynamic_pressure=0.5 * rho * vf**2,
        frequency_hz=abs(p.imag) / (2 * np.pi), mach=float(vf / a), branch=r,
        modes=tuple(names[k] for k in order), shares=tuple(float(share[k]) for k in order),
        vector=x, below_first_speed=below)


def _divergence(structure: ModalStructure, flow, steady, V) -> tuple[float | None, bool]:
    """The lowest speed where det(K − Q(0)) changes sign (Brent), or the first speed when the
    steady aeroelastic stiffness is lost there already (then True); (None, False) without."""
    K = structure.stiffness

    def q0(v):
        return flow(0.0, v).real if steady is None else steady(v)

    def margin(v):
        # sign of det(K − Q0) relative to det K, through a well-scaled log-free product
        eig = np.linalg.eigvals(np.linalg.solve(K, K - q0(v)))
        return float(np.prod(np.sign(eig.real)) * np.min(np.abs(eig)))

    m = np.array([margin(v) for v in V])
    if m.size and m[0] <= 0:
        return float(V[0]), True
    down = np.nonzero((m[:-1] > 0) & (m[1:] <= 0))[0]
    if down.size == 0:
        return None, False
    i = int(down[0])
    return float(brentq(margin, V[i], V[i + 1], xtol=1e-9 * V[i + 1])), False


__all__ = ["FlutterPoint", "FlutterSweep", "ModalStructure", "pk_sweep"]
