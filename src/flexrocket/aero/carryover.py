"""Supersonic lift carried over from a fin panel onto the body, K_B(W) (planar linear theory).

The method of Pitts, Nielsen & Kaattari (NACA Report 1307, 1957, §"Lift on body due to wing",
supersonic speeds; also Nielsen, *Missile Aerodynamics*, ch. 5) for the lift a panel at angle of
attack induces on the body: the body is replaced by a planar strip of width d = 2a at zero
incidence in the plane of the panels, and the panel's linearized supersonic flow spreads onto it
inside the Mach cones from the panel. The strip's lift is the carry-over; divided by the
isolated panel's lift it is K_B(W). Subsonically (and in slender-body theory with an afterbody)
the carry-over is larger and is not this module's business.

Each panel is represented by the supersonic source sheet of its upper surface,
w = −Vα on the panel (Ashley & Landahl, *Aerodynamics of Wings and Bodies*, §7-2):

    φ(x, y) = (Vα/π) ∬_S dξ dη / √((x − ξ)² − β²(y − η)²),

with S the panel within the forward Mach cone of (x, y), less — when that cone reaches the
panel's streamwise tip (a subsonic side edge) — the part of the panel between the tip and the
Mach line through the point T where the cone's edge meets the tip (Evvard, NACA Report 951,
1950: the tip's diaphragm cancels that area). The strip is a surface, so the root needs no
such correction. Wherever every other edge in the body's domain of dependence is supersonic
(supersonic leading edge; a trailing edge the strip points do not see past) and the other
panel's tip stays out of it (c_r − x_LE,tip < 2β(a + s) with the tip's cone reaching the root,
i.e. no second reflection), this is exact planar linear theory. It is an approximation with a
subsonic leading edge, with a trailing edge swept forward, whose wake the strip then sees (its
upwash is neglected), and for panels so short in span that both tips' cancelled areas reach
the body (very low aspect ratio near Mach 1, where the isolated panel's own slope is no
better than the C¹ bridge of `estimator.fin_cn_alpha` either).

The strip's lift up to station x is, per streamline, ρV Δφ(x):

    Λ(x) = (4 q α/V) ∫_{−a}^{a} φ(x, y) dy = (4 q α / π β) I(x),

    I(x) = ∬_panel, ξ<x J dξ dη,  X = x − ξ,  c± = β(η ± a),  d = 2β(η_tip − η),

    J = asin(min(c₊/X, 1)) − asin(min(c₋/X, 1)) − [X > c₋ + d] (asin(min(c₊, X − d)/X)
        − asin(c₋/X))

(the y-integral in closed form; η from the body axis, the panel from η = a to η_tip; the
bracket is Evvard's cancelled area, which reaches strip point y for X > β(2η_tip − η − y)).
The ξ-integral is closed form too: with G(X; c) = ∫₀^X asin(min(c/t, 1)) dt,

    G = πX/2 (X ≤ c),   G = X asin(c/X) + c arccosh(X/c) (X > c),

H(X; c) = ∫₀^X G dt for the first moment,

    H = πX²/4 (X ≤ c),  H = (X²/2) asin(c/X) − (c/2)√(X² − c²) + c X arccosh(X/c) (X > c),

and for the tip term ∫ asin(1 − d/t) dt = t asin(1 − d/t) − √(2dt − d²),
∫ t asin(1 − d/t) dt = (t²/2) asin(1 − d/t) − w^{3/2}/(12d) − (d/4)√w (w = 2dt − d²),
∫ t asin(c/t) dt = (t²/2) asin(c/t) + (c/2)√(t² − c²). Only the spanwise η-integral is
numerical: Gauss–Legendre on each piece between the kinks where a Mach cone through a strip
edge, or Evvard's line, meets a panel edge.

Checks (tests/test_carryover.py): an unswept panel on a body wide enough that the Mach cones
stay on it (β d ≥ c_r) has I = c_r²/(2β), Λ = 2qαc_r²/(πβ²) — the classical conical-flow
result (the undeflected side of a supersonic flap carries Cp_2D·arccos(βη/ξ)/π) — at 2c_r/3;
a vanishing body carries the wing's centreline loading, relieved by both tips as
Cp_2D·(1 − 2(1 − (2/π) asin √(β s/x))) behind their Mach cones; a swept, tapered panel against
direct quadrature.

Only the body alongside the panel's root chord is counted: behind the trailing edge the strip
sees the wake, which the source sheet cannot represent (it would treat the wake as a wall and
give the afterbody a spurious down-load). An afterbody's further carry-over is therefore left
out, which makes the result a lower bound there.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["Carryover", "supersonic_carryover"]

_NODES = 16  # Gauss–Legendre points on each spanwise piece between kinks


@dataclass(frozen=True)
class Carryover:
    """Body carry-over of ONE panel at the Mach numbers it was computed for.

    ``lift_slope``: the body strip's lift per unit dynamic pressure and per radian of the
    panel's angle, divided by the reference area — a C_Nα on that area, like the panel's own
    (C_Nα)_1, so K_B(W) = lift_slope / (C_Nα)_1. ``cp``: its centre of pressure [m] aft of the
    panel's root leading edge.
    """

    lift_slope: np.ndarray
    cp: np.ndarray


@functools.lru_cache(maxsize=8)
def _gauss(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(nodes)


def _gh(x: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """G(X; c) = ∫₀^X asin(min(c/t, 1)) dt and H(X; c) = ∫₀^X G dt (both zero for X ≤ 0)."""
    x = np.maximum(x, 0.0)
    sat = x <= c
    xs = np.where(sat, 1.0, x)
    asin = np.arcsin(np.where(sat, 1.0, c / xs))
    acosh = _c_arccosh(xs, c)
    root = np.sqrt(np.maximum(xs * xs - c * c, 0.0))
    g = np.where(sat, 0.5 * math.pi * x, xs * asin + acosh)
    h = np.where(sat, 0.25 * math.pi * x * x, 0.5 * xs * xs * asin - 0.5 * c * root + xs * acosh)
    return g, h


def _c_arccosh(t: np.ndarray, c: np.ndarray) -> np.ndarray:
    """c·arccosh(t/c) for t ≥ c ≥ 0 (0 for c = 0)."""
    pos = c > 0.0
    return np.where(pos, c * np.arccosh(np.maximum(t / np.where(pos, c, 1.0), 1.0)), 0.0)


def _asin_open(t: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """∫ asin(c/t) dt and ∫ t·asin(c/t) dt, for t ≥ c ≥ 0 (antiderivatives)."""
    t = np.maximum(t, c)
    a = np.arcsin(np.minimum(c / np.where(t > 0.0, t, 1.0), 1.0))
    root = np.sqrt(np.maximum(t * t - c * c, 0.0))
    return t * a + _c_arccosh(t, c), 0.5 * t * t * a + 0.5 * c * root


def _asin_tip(t: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """∫ asin(1 − d/t) dt and ∫ t·asin(1 − d/t) dt, for t ≥ d > 0 (antiderivatives)."""
    t = np.maximum(t, d)
    a = np.arcsin(np.clip(1.0 - d / np.where(t > 0.0, t, 1.0), -1.0, 1.0))
    w = np.maximum(2.0 * d * t - d * d, 0.0)
    sw = np.sqrt(w)
    return t * a - sw, 0.5 * t * t * a - w * sw / (12.0 * np.where(d > 0.0, d, 1.0)) - 0.25 * d * sw


def _evvard(x: np.ndarray, c_in: np.ndarray, c_out: np.ndarray,
            d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P(X) = ∫₀^X E dt and Q(X) = ∫₀^X P dt of the tip's cancelled part
    E(t) = [t > c₋ + d] (asin(min(c₊, t − d)/t) − asin(c₋/t)) (module docstring)."""
    t0, t1 = c_in + d, c_out + d
    x = np.maximum(x, 0.0)
    on = x > t0
    xa = np.clip(x, t0, t1)  # the asin(1 − d/t) part runs over [t0, min(X, t1)]
    k0, kq0 = _asin_tip(t0, d)
    k1, kq1 = _asin_tip(xa, d)
    o_in0, oq_in0 = _asin_open(t0, c_in)
    o_in, oq_in = _asin_open(x, c_in)
    o_out1, oq_out1 = _asin_open(t1, c_out)
    o_out, oq_out = _asin_open(np.maximum(x, t1), c_out)
    p = (k1 - k0) + (o_out - o_out1) - (o_in - o_in0)
    r = (kq1 - kq0) + (oq_out - oq_out1) - (oq_in - oq_in0)  # ∫₀^X t E dt
    return np.where(on, p, 0.0), np.where(on, x * p - r, 0.0)


def supersonic_carryover(
    *,
    span: float,
    root_chord: float,
    tip_chord: float,
    sweep: float,
    body_radius: float,
    body_length_aft: float,
    mach: Any,
    reference_area: float,
    nodes: int = _NODES,
) -> Carryover:
    """Lift carried onto the body by ONE trapezoidal panel at supersonic Mach numbers.

    See the module docstring for the method.

    Parameters
    ----------
    span : float
        Exposed semi-span of the panel from the root [m].
    root_chord, tip_chord : float
        Root and tip chords [m].
    sweep : float
        Axial distance from the root leading edge to the tip leading edge [m].
    body_radius : float
        Body radius a [m].
    body_length_aft : float
        The body's length from the panel's root leading edge to its aft end [m]; only the body
        alongside the root chord is counted (less when the fin overhangs the base).
    mach : float or array_like
        Mach number(s), every one > 1.
    reference_area : float
        Reference area of the returned slope [m²].
    nodes : int
        Gauss–Legendre points on each spanwise piece between kinks.

    Returns
    -------
    Carryover
        ``lift_slope`` [1/rad] on ``reference_area`` and ``cp`` [m] aft of the root leading edge
        (0 where the carried lift is not positive), arrays of shape ``(n_mach,)``.

    Raises
    ------
    ValueError
        If any Mach number is ≤ 1.
    """
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    if np.any(m <= 1.0):
        raise ValueError("supersonic_carryover: every Mach number must exceed 1")
    a = float(body_radius)
    x_end = min(float(body_length_aft), float(root_chord))  # the body alongside the root
    beta = np.sqrt(m * m - 1.0)[:, None]  # (n_mach, 1)
    # The integrand has kinks where a Mach cone through a strip edge, or Evvard's line, meets
    # a panel edge (c = X, c + d = X) and where X changes sign; Gauss–Legendre on each piece
    # between them. Panel edges x_e(u) = e0 + e1·u/span (u = η − a): leading (0, sweep),
    # trailing (c_r, sweep + c_t − c_r); d = 2β(span − u).
    cuts = [np.zeros_like(beta), np.full_like(beta, span)]
    for e0, e1 in ((0.0, sweep), (root_chord, sweep + tip_chord - root_chord)):
        x0 = x_end - e0
        for offset in (2.0 * a, 0.0):  # β(u + 2a) = X (far strip edge), βu = X (junction)
            cuts.append((x0 - beta * offset) / (beta + e1 / span))
            # β(u + offset) + 2β(span − u) = X: Evvard's line through the strip edges
            den = beta - e1 / span
            cuts.append((2.0 * beta * span + beta * offset - x0)
                        / np.where(den != 0.0, den, np.inf))
        if e1 != 0.0:
            cuts.append(np.full_like(beta, x0 * span / e1))
    cuts = np.sort(np.clip(np.nan_to_num(np.concatenate(cuts, axis=1)), 0.0, span), axis=1)
    lo, hi = cuts[:, :-1, None], cuts[:, 1:, None]  # (n_mach, pieces, 1)
    t, wt = _gauss(int(nodes))
    u = (lo + 0.5 * (hi - lo) * (t + 1.0)).reshape(m.size, -1)  # (n_mach, pieces·nodes)
    w = (0.5 * (hi - lo) * wt).reshape(m.size, -1)
    eta = a + u
    frac = u / span
    x_le = sweep * frac
    x_te = x_le + root_chord + (tip_chord - root_chord) * frac
    c_out = beta * (eta + a)  # far edge of the strip, β·(η + a)
    c_in = beta * (eta - a)   # near edge (the junction), β·(η − a)
    d_tip = 2.0 * beta * (span - u)  # Evvard: 2β(η_tip − η)

    # I(x_end) from G and its first moment ∫ I dx from H, at both panel edges
    g_sum = np.zeros_like(u)
    h_sum = np.zeros_like(u)
    for edge, sign in ((x_end - x_le, 1.0), (x_end - x_te, -1.0)):
        g_out, h_out = _gh(edge, c_out)
        g_in, h_in = _gh(edge, c_in)
        p_tip, q_tip = _evvard(edge, c_in, c_out, d_tip)
        g_sum += sign * (g_out - g_in - p_tip)
        h_sum += sign * (h_out - h_in - q_tip)
    integral = (g_sum * w).sum(axis=1)
    first = (h_sum * w).sum(axis=1)
    b = beta[:, 0]
    lift = 4.0 * integral / (math.pi * b * reference_area)
    safe = np.where(integral > 0.0, integral, 1.0)
    cp = np.where(integral > 0.0, x_end - first / safe, 0.0)
    return Carryover(lift_slope=lift, cp=cp)
