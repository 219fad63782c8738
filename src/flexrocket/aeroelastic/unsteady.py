"""Generalized aerodynamic forces of harmonic motion on `LiftingStrips`.

For motion q(t) = q̂ e^{iωt} of the structural modes the generalized forces are Q(ω) q̂, an
(n × n) complex matrix; Q(0) is the steady (divergence) stiffness. Two theories:

**Strip theory with Theodorsen's function** (subsonic). Each strip is a rigid chord with plunge
h (down +) and pitch α (nose up +) at midchord (a = 0 in Theodorsen's notation). Per unit span,
with s = iω, k = ωb/V and C(k) = H₁⁽²⁾(k) / (H₁⁽²⁾(k) + i H₀⁽²⁾(k)) (Theodorsen 1935, NACA
Report 496; Hodges & Pierce 2011, eqs. 5.301–5.302 at a = 0):

    L = πρb²(ḧ + Vα̇) + 2πρVb·β·C(k)[ḣ + Vα + (b/2)α̇]                       (lift, up +)
    M = πρb²[−(Vb/2)α̇ − (b²/8)α̈] + πρVb²·β·C(k)[ḣ + Vα + (b/2)α̇]         (about midchord)

with β = 1/√(1 − M²) the Prandtl–Glauert factor on the circulatory part (1 at M = 0), and
the virtual work −L δh + M δα gives Q_ij = Σ_strips Δy (−h_i L_j + α_i M_j).

**Piston theory** (supersonic, quasi-steady). The net upward pressure on a surface of normal
displacement w is

    Δp = −(4q̄/β)(∂w/∂ξ + c_d/V ∂w/∂t),

with Lighthill's first-order piston theory β = M, c_d = 1 (Ashley & Zartarian 1956), or Van
Dyke's quasi-steady supersonic theory β = √(M² − 1), c_d = (M² − 2)/(M² − 1), which has
Ackeret's steady lift and tends to piston theory at high Mach, but whose damping term turns
negative below Mach √2. The default is the first-order piston theory the issue names
(Lighthill's), whose aerodynamic damping is positive at every Mach. Then
Q_ij = Σ_strips Δy Σ_gauss w_g φ_i Δp_j; ∂w/∂ξ is the mode's own chordwise slope, so chordwise
bending counts. The third-order term of piston theory (thickness effects) is not included.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import hankel2

from ..errors import ConfigError
from .strips import LiftingStrips

PISTON_FORMS = ("lighthill", "van-dyke")


def theodorsen(k) -> np.ndarray:
    """Theodorsen's function C(k) for reduced frequencies k ≥ 0 (C(0) = 1).

    Parameters
    ----------
    k : float or array_like
        Reduced frequency k = ωb/V ≥ 0.

    Returns
    -------
    ndarray
        C(k), complex, the shape of ``k``.
    """
    k = np.asarray(k, dtype=float)
    out = np.ones(k.shape, dtype=complex)
    pos = k > 0
    if np.any(pos):
        kk = k[pos]
        h1, h0 = hankel2(1, kk), hankel2(0, kk)
        out[pos] = h1 / (h1 + 1j * h0)
    return out


@dataclass(frozen=True)
class TheodorsenStrips:
    """Strip theory with Theodorsen's function on ``strips`` (module docstring)."""

    strips: LiftingStrips
    h: np.ndarray = field(init=False, repr=False)
    alpha: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        h, a = self.strips.rigid_chord()
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "alpha", a)

    def gaf(self, omega: float, speed: float, density: float, mach: float = 0.0) -> np.ndarray:
        """Q(ω), the generalized aerodynamic forces of harmonic motion per unit modal coordinate,
        at airspeed ``speed``.

        Parameters
        ----------
        omega : float
            Circular frequency ω [rad/s] (0: the steady forces).
        speed : float
            Airspeed V [m/s], > 0.
        density : float
            Air density ρ [kg/m³].
        mach : float
            Mach number < 1 of the Prandtl–Glauert factor.

        Returns
        -------
        ndarray
            Q, (n × n) complex: Q_ij the generalized force on mode i per unit amplitude of
            mode j (units from the strips' mode samples).

        Raises
        ------
        ConfigError
            If ``mach`` ≥ 1.
        """
        if mach >= 1.0:
            raise ConfigError(f"strip theory is subsonic; got Mach {mach:.3f}")
        b, dy, V, rho = self.strips.semichord, self.strips.width, speed, density
        beta = 1.0 / np.sqrt(1.0 - mach**2)
        s = 1j * omega
        C = beta * theodorsen(omega * b / V)
        pi_rho = np.pi * rho
        L_h = pi_rho * b**2 * s**2 + 2 * pi_rho * V * b * C * s
        L_a = pi_rho * b**2 * V * s + 2 * pi_rho * V * b * C * (V + 0.5 * b * s)
        M_h = pi_rho * V * b**2 * C * s
        M_a = (pi_rho * b**2 * (-0.5 * V * b * s - b**2 / 8.0 * s**2)
               + pi_rho * V * b**2 * C * (V + 0.5 * b * s))
        H, A = self.h, self.alpha
        return (H.T @ ((-dy * L_h)[:, None] * H) + H.T @ ((-dy * L_a)[:, None] * A)
                + A.T @ ((dy * M_h)[:, None] * H) + A.T @ ((dy * M_a)[:, None] * A))


@dataclass(frozen=True)
class PistonStrips:
    """Piston theory on ``strips`` (module docstring); ``form`` ``"lighthill"`` (first
    order, the default) or ``"van-dyke"``."""

    strips: LiftingStrips
    form: str = "lighthill"
    A_slope: np.ndarray = field(init=False, repr=False)
    A_disp: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.form not in PISTON_FORMS:
            raise ConfigError(f"piston theory form: expected one of {PISTON_FORMS}, "
                              f"got {self.form!r}")
        st = self.strips
        wq = st.width[:, None] * st.weight  # (n_s, n_g) area weights
        object.__setattr__(self, "A_slope", np.einsum("sg,sgi,sgj->ij", wq, st.w, st.w_xi))
        object.__setattr__(self, "A_disp", np.einsum("sg,sgi,sgj->ij", wq, st.w, st.w))

    def coefficients(self, mach: float) -> tuple[float, float]:
        """(β, c_d) of the chosen form at ``mach``.

        Parameters
        ----------
        mach : float
            Mach number: > 0 for Lighthill's form, > 1 for Van Dyke's.

        Returns
        -------
        beta : float
            β: M (Lighthill) or √(M² − 1) (Van Dyke).
        c_d : float
            The damping-term factor: 1 (Lighthill) or (M² − 2)/(M² − 1) (Van Dyke).

        Raises
        ------
        ConfigError
            A Mach number outside the form's range.
        """
        if self.form == "lighthill":
            if mach <= 0:
                raise ConfigError(f"piston theory needs Mach > 0, got {mach}")
            return mach, 1.0
        if mach <= 1.0:
            raise ConfigError(f"Van Dyke's supersonic theory needs Mach > 1, got {mach:.3f}")
        m2 = mach * mach
        return np.sqrt(m2 - 1.0), (m2 - 2.0) / (m2 - 1.0)

    def gaf(self, omega: float, speed: float, density: float, mach: float) -> np.ndarray:
        """Q(ω), (n × n) complex (module docstring).

        Parameters
        ----------
        omega : float
            Circular frequency ω [rad/s] (0: the steady forces).
        speed : float
            Airspeed V [m/s], > 0.
        density : float
            Air density ρ [kg/m³].
        mach : float
            Mach number (`coefficients`).

        Returns
        -------
        ndarray
            Q, (n × n) complex: Q_ij the generalized force on mode i per unit amplitude of
            mode j (units from the strips' mode samples).
        """
        beta, cd = self.coefficients(mach)
        q = 0.5 * density * speed**2
        return -(4.0 * q / beta) * (self.A_slope + (1j * omega * cd / speed) * self.A_disp)


__all__ = ["PISTON_FORMS", "PistonStrips", "TheodorsenStrips", "theodorsen"]
