"""The allowable equivalent axial load of each body section (issue #29): the case's
``[[body]] allowable_axial`` where it gives one, else from the section's material and wall.

For a thin cylindrical shell of middle-surface radius R and wall t under the equivalent axial
load P_eq (`loads.flight`: axial compression plus bending as its peak line load × 2πR), the
allowable is the wall area A = 2πRt times the lower of

* the material's compressive strength (``compressive_strength``: the compressive yield of a
  metal, the compressive failure stress of a laminate), and
* the axial buckling stress of NASA SP-8007 (1968), "Buckling of Thin-Walled Circular
  Cylinders": σ_cr = γ E t / (R √(3 (1 − ν²))), with the classical value (Lorenz–Timoshenko)
  reduced by the empirical knockdown factor γ = 1 − 0.901 (1 − e^−φ), φ = √(R/t) / 16, that
  bounds the tests from below (SP-8007 eq. 2, valid for R/t < 1500; the same γ is used for
  the bending part, a conservative choice — SP-8007 gives 0.731 in place of 0.901 for pure
  bending).

Transitions, the nose and the boat tail take only a given ``allowable_axial`` (conical
shells need SP-8019's cone factors); a section whose material has no strength takes none (the
laminates of the library have none: their strength depends on the layup).
"""

from __future__ import annotations

import math

import numpy as np

#: SP-8007's knockdown applies up to this radius-to-thickness ratio
MAX_RADIUS_TO_THICKNESS = 1500.0


def knockdown_factor(radius: float, thickness: float) -> float:
    """SP-8007's γ = 1 − 0.901 (1 − e^−φ), φ = √(R/t)/16 (module docstring).

    Parameters
    ----------
    radius : float
        Middle-surface radius R of the cylinder [m].
    thickness : float
        Wall thickness t [m] (same unit as ``radius``: only R/t matters).

    Returns
    -------
    float
        The knockdown factor γ (dimensionless, in (0.099, 1]).
    """
    phi = math.sqrt(radius / thickness) / 16.0
    return 1.0 - 0.901 * (1.0 - math.exp(-phi))


def axial_buckling_stress(E: float, nu: float, radius: float, thickness: float) -> float:
    """γ E t / (R √(3 (1 − ν²))) [Pa] for a cylinder of middle-surface ``radius`` and wall
    ``thickness`` [m] (module docstring).

    Parameters
    ----------
    E : float
        Young's modulus of the wall [Pa].
    nu : float
        Poisson's ratio ν of the wall.
    radius : float
        Middle-surface radius R [m].
    thickness : float
        Wall thickness t [m].

    Returns
    -------
    float
        The knocked-down axial buckling stress σ_cr [Pa] (`knockdown_factor` × classical).
    """
    classical = E * thickness / (radius * math.sqrt(3.0 * (1.0 - nu * nu)))
    return knockdown_factor(radius, thickness) * classical


def section_allowable(section) -> tuple[float | None, str]:
    """(allowable [N], how: ``given``, ``strength`` or ``buckling``) of a `geometry.BodySection`
    (None, ``none`` without one: module docstring).

    Parameters
    ----------
    section : geometry.BodySection
        The body section: its ``allowable_axial`` if given, else its material's
        ``compressive_strength``, ``E``, ``nu`` and its outer radius and wall.

    Returns
    -------
    allowable : float or None
        The allowable equivalent axial load [N], compression; None for a transition or a
        material without a strength (unless given), or R/t above `MAX_RADIUS_TO_THICKNESS`.
    mode : str
        ``given``, ``strength`` (the wall area × compressive strength governs),
        ``buckling`` (the wall area × SP-8007 buckling stress governs) or ``none``.
    """
    if section.allowable_axial is not None:
        return float(section.allowable_axial), "given"
    mat = section.material
    strength = getattr(mat, "compressive_strength", None)
    if section.is_transition or strength is None:
        return None, "none"
    t = float(section.wall_thickness)
    r = float(section.radius) - 0.5 * t  # the middle surface
    area = 2.0 * math.pi * r * t  # = π (R_o² − R_i²)
    if r / t > MAX_RADIUS_TO_THICKNESS:
        return None, "none"
    buckling = axial_buckling_stress(mat.E, mat.nu, r, t)
    if buckling < strength:
        return buckling * area, "buckling"
    return strength * area, "strength"


def section_allowables(vehicle, stations: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
    """The allowable [N] at each station (NaN where none: the nose, the boat tail, sections
    without one) and how each was found (`section_allowable`).

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The geometry: its body sections and segments.
    stations : array_like
        Stations (k,) [m aft of the nose tip]; a station on a joint between two sections
        takes the aft one's allowable where it has one.

    Returns
    -------
    allowable : ndarray
        (k,) the allowable equivalent axial load at each station [N], NaN where none.
    modes : tuple of str
        (k,) how each was found: ``given``, ``strength``, ``buckling`` or ``none``.
    """
    by_name = {b.name: b for b in vehicle.body}
    stations = np.atleast_1d(np.asarray(stations, dtype=float))
    out = np.full(stations.size, np.nan)
    how = ["none"] * stations.size
    for seg in vehicle.segments():
        sec = by_name.get(seg.name) if seg.kind in ("body", "transition") else None
        if sec is None:
            continue
        value, mode = section_allowable(sec)
        if value is None:
            continue
        for i in np.flatnonzero((stations >= seg.s0) & (stations <= seg.s1)):
            out[i], how[i] = value, mode
    return out, tuple(how)


__all__ = ["MAX_RADIUS_TO_THICKNESS", "axial_buckling_stress", "knockdown_factor",
           "section_allowable", "section_allowables"]
