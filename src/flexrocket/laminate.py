"""Orthotropic plies and symmetric laminates: classical laminate theory for the fin shells.

A ply is a transversely isotropic lamina in plane stress (E₁ along the fibres, E₂ across,
G₁₂, ν₁₂, ρ); its reduced stiffness (Jones, *Mechanics of Composite Materials*, 2nd ed.,
eq. (2.61)) is

    Q₁₁ = E₁/(1 − ν₁₂ν₂₁), Q₂₂ = E₂/(1 − ν₁₂ν₂₁), Q₁₂ = ν₁₂E₂/(1 − ν₁₂ν₂₁), Q₆₆ = G₁₂,

ν₂₁ = ν₁₂E₂/E₁, and turned by θ it is Q̄(θ) (Jones eq. (2.85)). A laminate of n equal plies
at angles θ_k through the thickness t has (Jones §4.2)

    A = Σ Q̄_k (z_k − z_{k−1}),  B = ½ Σ Q̄_k (z_k² − z_{k−1}²),  D = ⅓ Σ Q̄_k (z_k³ − z_{k−1}³).

Only symmetric layups are taken (B = 0): with the plies' thicknesses a fixed share of t, A is
then linear and D cubic in t, which keeps the shells' thickness split K(t) = t K₁ + t³ K₃ exact
(`fem.shell`). `Laminate.membrane` gives A/t and `Laminate.bending` 12 D/t³ — both equal to the
isotropic plane-stress matrix E/(1 − ν²)[[1, ν, 0], [ν, 1, 0], [0, 0, (1 − ν)/2]] for an
isotropic ply — in axes turned by φ from the laminate's 0° direction.

A laminate also answers the isotropic questions other parts ask (`E`, `nu`, `G`, `rho`):
E and ν are its in-plane engineering constants along 0° (from (A/t)⁻¹), G = 12 D₆₆/t³ the
shear modulus its twisting sees (the fin's torsion: the one TN 4197 and the strip models use;
for an isotropic plate it is E/2(1 + ν)). The transverse shear of the shells takes G₁₂ (a
ply's G₁₃ = G₁₂, the usual idealization of a unidirectional ply).

Library plies: unidirectional T300/5208 carbon/epoxy and Scotchply 1002 E-glass/epoxy (Tsai &
Hahn, *Introduction to Composite Materials*, 1980, Table 1.1; also Jones, Table 2-3), V_f
≈ 0.7 and 0.45.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError
from .units import parse_quantity


@dataclass(frozen=True)
class Ply:
    """An orthotropic ply: moduli ``E1``, ``E2``, ``G12`` [Pa], Poisson's ratio ``nu12``
    [1] (the strain across per strain along the fibres) and density ``rho`` [kg/m³]."""

    name: str
    E1: float
    E2: float
    G12: float
    nu12: float
    rho: float

    def __post_init__(self) -> None:
        where = f"ply {self.name!r}"
        for key in ("E1", "E2", "G12", "rho"):
            v = float(getattr(self, key))
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"{where}.{key}: expected a value > 0, got {v!r}")
            object.__setattr__(self, key, v)
        nu = float(self.nu12)
        if not (math.isfinite(nu) and 0 <= nu and nu * nu * self.E2 / self.E1 < 1):
            raise ConfigError(f"{where}.nu12: expected 0 ≤ ν12 < √(E1/E2), got {nu!r}")
        object.__setattr__(self, "nu12", nu)

    def reduced_stiffness(self) -> np.ndarray:
        """Q (3, 3) [Pa] in the ply's axes (module docstring), Voigt order (11, 22, 12).

        Returns
        -------
        ndarray
            The plane-stress reduced stiffness.
        """
        nu21 = self.nu12 * self.E2 / self.E1
        den = 1.0 - self.nu12 * nu21
        return np.array([[self.E1 / den, self.nu12 * self.E2 / den, 0.0],
                         [self.nu12 * self.E2 / den, self.E2 / den, 0.0],
                         [0.0, 0.0, self.G12]])


def rotated_stiffness(Q: np.ndarray, theta) -> np.ndarray:
    """Q̄(θ): the reduced stiffness of fibres at θ [rad] from the x axis (Jones eq. (2.85)).

    Parameters
    ----------
    Q : ndarray
        (3, 3) in the ply's axes.
    theta : float or array_like
        The fibres' angle(s) [rad], counter-clockwise about the normal.

    Returns
    -------
    ndarray
        (..., 3, 3) in the x–y axes.
    """
    th = np.asarray(theta, dtype=float)
    c, s = np.cos(th), np.sin(th)
    c2, s2 = c * c, s * s
    q11, q12, q22, q66 = Q[0, 0], Q[0, 1], Q[1, 1], Q[2, 2]
    out = np.zeros(th.shape + (3, 3))
    out[..., 0, 0] = q11 * c2 * c2 + 2 * (q12 + 2 * q66) * s2 * c2 + q22 * s2 * s2
    out[..., 0, 1] = out[..., 1, 0] = (q11 + q22 - 4 * q66) * s2 * c2 + q12 * (s2 * s2
                                                                              + c2 * c2)
    out[..., 1, 1] = q11 * s2 * s2 + 2 * (q12 + 2 * q66) * s2 * c2 + q22 * c2 * c2
    out[..., 0, 2] = out[..., 2, 0] = (q11 - q12 - 2 * q66) * s * c2 * c \
        + (q12 - q22 + 2 * q66) * s2 * s * c
    out[..., 1, 2] = out[..., 2, 1] = (q11 - q12 - 2 * q66) * s2 * s * c \
        + (q12 - q22 + 2 * q66) * s * c2 * c
    out[..., 2, 2] = (q11 + q22 - 2 * q12 - 2 * q66) * s2 * c2 + q66 * (s2 * s2 + c2 * c2)
    return out


@dataclass(frozen=True)
class Laminate:
    """A symmetric laminate of equal plies of ``ply`` at ``angles`` [deg] (first to last
    through the thickness, about the shell's normal from the laminate's 0° direction)."""

    name: str
    ply: Ply
    angles: tuple[float, ...]
    compressive_strength: float | None = None

    def __post_init__(self) -> None:
        angles = tuple(float(a) for a in self.angles)
        if not angles:
            raise ConfigError(f"laminate {self.name!r}: the layup has no plies")
        if any(not math.isfinite(a) for a in angles):
            raise ConfigError(f"laminate {self.name!r}: ply angles must be finite")
        if not np.allclose(angles, angles[::-1]):
            raise ConfigError(f"laminate {self.name!r}: the layup {list(angles)} is not "
                              "symmetric about its mid-plane (B ≠ 0: its membrane and bending "
                              "couple, which the shells' thickness split cannot carry); give "
                              "the full symmetric stack, e.g. [0, 90, 90, 0]")
        object.__setattr__(self, "angles", angles)

    def _stack(self, phi):
        """Ply interfaces ζ = z/t and Q̄ of each ply in axes turned by ``phi`` (one angle,
        or an array of them: Q̄ then (..., n_ply, 3, 3))."""
        n = len(self.angles)
        zeta = np.linspace(-0.5, 0.5, n + 1)  # ply interfaces over the thickness
        theta = np.radians(np.array(self.angles)) - np.asarray(phi, dtype=float)[..., None]
        return zeta, rotated_stiffness(self.ply.reduced_stiffness(), theta)

    def membrane(self, phi=0.0) -> np.ndarray:
        """A/t [Pa] (3, 3) in axes turned by ``phi`` [rad] from the 0° direction.

        Parameters
        ----------
        phi : float or array_like
            The axes' angle from the laminate's 0° direction [rad] (an array: one matrix
            each).

        Returns
        -------
        ndarray
            The membrane stiffness per unit thickness, (..., 3, 3).
        """
        zeta, qbar = self._stack(phi)
        return np.einsum("k,...kij->...ij", np.diff(zeta), qbar)

    def bending(self, phi=0.0) -> np.ndarray:
        """12 D/t³ [Pa] (3, 3) in axes turned by ``phi`` [rad] from the 0° direction.

        Parameters
        ----------
        phi : float or array_like
            The axes' angle from the laminate's 0° direction [rad] (an array: one matrix
            each).

        Returns
        -------
        ndarray
            The bending stiffness per t³/12, (..., 3, 3).
        """
        zeta, qbar = self._stack(phi)
        return 4.0 * np.einsum("k,...kij->...ij", np.diff(zeta**3), qbar)

    @property
    def rho(self) -> float:
        """Density [kg/m³] (the plies')."""
        return self.ply.rho

    @property
    def E(self) -> float:
        """In-plane Young's modulus along 0° [Pa]: 1/(A/t)⁻¹₁₁."""
        return float(1.0 / np.linalg.inv(self.membrane())[0, 0])

    @property
    def nu(self) -> float:
        """In-plane Poisson's ratio ν_xy [1]: −(A/t)⁻¹₁₂/(A/t)⁻¹₁₁."""
        a = np.linalg.inv(self.membrane())
        return float(-a[0, 1] / a[0, 0])

    @property
    def G(self) -> float:
        """The twisting shear modulus 12 D₆₆/t³ [Pa] (module docstring)."""
        return float(self.bending()[2, 2])

    @property
    def penalty_constants(self) -> tuple[float, float]:
        """(E, ν) that scale the shells' drilling penalty and its inertia (`fem.shell`): the
        0° modulus and ν_xy clipped to [0, 0.45] (a ±45 laminate's ν_xy can exceed ½, which
        no isotropic scale takes; the penalty only needs the order of magnitude).

        Returns
        -------
        tuple of float
            E [Pa], ν [1].
        """
        return self.E, min(max(self.nu, 0.0), 0.45)

    @property
    def transverse_shear_modulus(self) -> float:
        """G₁₃ = G₂₃ taken as the ply's G₁₂ [Pa] (module docstring)."""
        return self.ply.G12


PLIES: dict[str, Ply] = {
    # Tsai & Hahn (1980) Table 1.1: T300/5208, V_f = 0.70.
    "carbon-epoxy-ud": Ply("carbon-epoxy-ud", 181e9, 10.3e9, 7.17e9, 0.28, 1600.0),
    # Tsai & Hahn (1980) Table 1.1: Scotchply 1002 E-glass/epoxy, V_f = 0.45.
    "e-glass-epoxy-ud": Ply("e-glass-epoxy-ud", 38.6e9, 8.27e9, 4.14e9, 0.26, 1800.0),
}
PLY_KEYS = {"E1": "modulus", "E2": "modulus", "G12": "modulus", "nu12": "dimensionless",
            "rho": "density"}


def ply_from_config(value, field: str) -> Ply:
    """A ply from a library name (`PLIES`) or a table {E1, E2, G12, nu12, rho, name}.

    Parameters
    ----------
    value : str or dict
        The configuration value.
    field : str
        Its path, for messages.

    Returns
    -------
    Ply
        The ply, SI.
    """
    if isinstance(value, Ply):
        return value
    if isinstance(value, str):
        key = value.strip().lower()
        if key not in PLIES:
            raise ConfigError(f"{field}: unknown ply {value!r}; a layup needs an orthotropic "
                              f"ply: {', '.join(PLIES)} or a table {{E1, E2, G12, nu12, rho}}")
        return PLIES[key]
    if not isinstance(value, dict):
        raise ConfigError(f"{field}: expected a ply name or a table {{E1, E2, G12, nu12, "
                          f"rho}}, got {value!r}")
    unknown = [k for k in value if k not in (*PLY_KEYS, "name")]
    if unknown:
        raise ConfigError(f"{field}: unknown key {unknown[0]!r}; a ply takes "
                          f"{', '.join(PLY_KEYS)} and name")
    missing = [k for k in PLY_KEYS if k not in value]
    if missing:
        raise ConfigError(f"{field}: a ply needs {', '.join(missing)}")
    parsed = {k: parse_quantity(value[k], kind, f"{field}.{k}") for k, kind in PLY_KEYS.items()}
    return Ply(str(value.get("name", "custom-ply")), **parsed)


def parse_layup(value, field: str) -> tuple[float, ...]:
    """Ply angles [deg] from a list of numbers or strings (``"0"``, ``"+45"``, ``"-45"``,
    ``"90"``), first ply to last.

    Parameters
    ----------
    value : list
        The layup.
    field : str
        Its path, for messages.

    Returns
    -------
    tuple of float
        The angles [deg].
    """
    if not isinstance(value, (list, tuple)) or not value:
        raise ConfigError(f"{field}: expected a list of ply angles such as [\"0\", \"+45\", "
                          f"\"-45\", \"90\", \"90\", \"-45\", \"+45\", \"0\"], got {value!r}")
    out = []
    for i, a in enumerate(value):
        try:
            out.append(float(str(a).strip().replace("°", "").removesuffix("deg")))
        except ValueError:
            raise ConfigError(f"{field}[{i}]: expected an angle in degrees, got {a!r}") \
                from None
    return tuple(out)


__all__ = ["Laminate", "PLIES", "PLY_KEYS", "Ply", "parse_layup", "ply_from_config",
           "rotated_stiffness"]
