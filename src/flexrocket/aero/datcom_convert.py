"""A DATCOM case as flexrocket data: its coefficients as an `AeroTable` (`to_aero_table`)
and its geometry as a `geometry.Vehicle` (`vehicle_from_case`)."""

from __future__ import annotations

import math
import warnings

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..errors import ConfigError
from .datcom import DEG, LENGTH_TO_M, DatcomCase
from .table import AeroTable

# ---------------------------------------------------------------------------------------------
# conversion to AeroTable


_DYNAMIC_TO_TABLE = {"CNQ": "cnq", "CMQ": "cmq", "CNAD": "cn_alphadot", "CMAD": "cm_alphadot",
                     "CLLP": "clp"}


def _at_zero(values: np.ndarray, alpha_rad: np.ndarray, what: str, where: str) -> np.ndarray:
    """Value of each row at α = 0 (the α = 0 column, else PCHIP interpolation)."""
    hit = np.flatnonzero(np.isclose(alpha_rad, 0.0, atol=1e-12))
    if hit.size:
        return values[:, hit[0]]
    if not (alpha_rad[0] < 0.0 < alpha_rad[-1]):
        raise ConfigError(f"{where}: α = 0 is outside the α range "
                          f"[{np.degrees(alpha_rad[0]):g}°, {np.degrees(alpha_rad[-1]):g}°]: "
                          f"cannot evaluate {what} at α = 0")
    return PchipInterpolator(alpha_rad, values, axis=1)(0.0)


def _slope_at_zero(values: np.ndarray, alpha_rad: np.ndarray, what: str, where: str):
    if alpha_rad.size < 2 or not (alpha_rad[0] <= 0.0 <= alpha_rad[-1]):
        raise ConfigError(f"{where}: cannot take the slope of {what} at α = 0 from α = "
                          f"{list(np.degrees(alpha_rad))}°")
    if alpha_rad.size == 2:
        return (values[:, 1] - values[:, 0]) / (alpha_rad[1] - alpha_rad[0])
    return PchipInterpolator(alpha_rad, values, axis=1).derivative()(0.0)


def to_aero_table(case: DatcomCase, *, nose_station: float | None = None,
                  out_of_range: str = "error", alpha_axis: bool = True, missing: str = "error",
                  name: str | None = None) -> AeroTable:
    """Convert one DATCOM configuration to an SI :class:`AeroTable`.

    Parameters
    ----------
    case : DatcomCase
        From :func:`read_for006`, :func:`read_for042` or :func:`case_from_for004`.
    nose_station : float, optional
        Station of the nose tip in the DATCOM axes, in the file's length unit; None: the
        case's ``X0`` ($AXIBOD, 0 when not given).
    out_of_range : str
        The table's policy, ``"error"`` or ``"clamp"``.
    alpha_axis : bool
        Give ``cn``, ``cm``, ``ca`` over (Mach, α) (when the case has ≥ 2 α values); otherwise
        a Mach-only table with ``ca`` at α = 0.
    missing : str
        What to do with NaN (``*****``, ``NDM``…) among the values used: ``"error"``;
        ``"drop_alpha"``: drop the α columns where ``cn``/``cm``/``ca`` have a NaN (with a
        warning); ``"drop_coefficient"``: leave out every coefficient with a NaN.
    name : str, optional
        Table name; None: the configuration name.

    Returns
    -------
    AeroTable
        All per radian, lengths in m, stations from the nose tip: ``cn_alpha``, ``cm_alpha``
        (CNA, CMA at α = 0, or the slope of CN, CM when the listing has no derivative table),
        ``cp`` = (XCG − X0) − (CMα/CNα)·LREF, ``ca`` (α = 0 or 2-D), ``cn``, ``cm`` (2-D), and
        when present ``cnq``, ``cmq``, ``cn_alphadot``, ``cm_alphadot`` (CNQ, CMQ, CNAD, CMAD at
        α = 0) and ``clp`` (CLLP at α = 0, rescaled by (LATREF/LREF)² to the table's single
        reference length). Moments are about ``moment_reference`` = XCG − X0.

    Raises
    ------
    ConfigError
        No reference quantities or static coefficients, an unknown length unit, α = 0 outside
        the α range, or (``missing="error"``) a missing value among those used.
    """
    # Read whole (over 120 lines): the DATCOM case's columns mapped to the table's, one
    # coefficient after another.
    if missing not in ("error", "drop_alpha", "drop_coefficient"):
        raise ConfigError("to_aero_table: missing must be 'error', 'drop_alpha' or "
                          "'drop_coefficient'")
    where = f"{case.source or 'DATCOM'}: case {case.number} {case.configuration!r}"
    if case.reference is None:
        raise ConfigError(f"{where}: no reference area/length (give them to the reader)")
    if not case.static:
        raise ConfigError(f"{where}: no static coefficients (only "
                          f"{sorted(case.dynamic)}); pick a configuration with a 'STATIC "
                          f"AERODYNAMICS' block")
    length, deriv = case.units
    try:
        f = LENGTH_TO_M[length]
    except KeyError:
        raise ConfigError(f"{where}: unknown length unit {length!r}") from None
    per_rad = 1.0 if deriv == "RAD" else 1.0 / DEG
    ref = case.reference
    x0 = case.nose_station if nose_station is None else float(nose_station)
    alpha = np.radians(case.alpha_deg)
    st = case.static

    grid = {k: st[k] for k in ("CN", "CM", "CA") if k in st}
    keep = np.ones(alpha.size, dtype=bool)
    if missing == "drop_alpha" and grid:
        for arr in grid.values():
            keep &= np.all(np.isfinite(arr), axis=0)
        if not keep.any():
            raise ConfigError(f"{where}: every α column has a missing CN/CM/CA value")
    alpha_k = alpha[keep]

    coefs: dict[str, np.ndarray] = {}
    problems: list[str] = []

    def put(key: str, arr: np.ndarray, what: str) -> None:
        arr = np.asarray(arr, dtype=float)
        if np.all(np.isfinite(arr)):
            coefs[key] = arr
        elif missing == "drop_coefficient":
            return
        else:
            bad = np.argwhere(~np.isfinite(arr))[0]
            at = f"Mach {case.mach[bad[0]]:g}" + (
                f", α {np.degrees(alpha_k[bad[1]]):g}°" if arr.ndim == 2 else "")
            problems.append(f"{key} ({what}) is missing at {at}")

    def sub(arr: np.ndarray) -> np.ndarray:
        return arr[:, keep]

    # normal-force and moment slopes at α = 0
    slopes = {}
    for key, col, base in (("cn_alpha", "CNA", "CN"), ("cm_alpha", "CMA", "CM")):
        if col in st:
            slopes[key] = _at_zero(sub(st[col]), alpha_k, col, where) * per_rad
        elif base in st:
            slopes[key] = _slope_at_zero(sub(st[base]), alpha_k, base, where)
        else:
            raise ConfigError(f"{where}: neither {col} nor {base} is in the case")
        put(key, slopes[key], col if col in st else f"slope of {base}")
    xref = (ref.xcg - x0) * f
    lref = ref.lref * f
    if "cn_alpha" in coefs and "cm_alpha" in coefs:
        with np.errstate(divide="ignore", invalid="ignore"):
            cp = xref - coefs["cm_alpha"] / coefs["cn_alpha"] * lref
        put("cp", cp, "−CMα/CNα·LREF from the moment centre")
    two_d = alpha_axis and alpha_k.size >= 2
    if "CA" in st:
        put("ca", sub(st["CA"]) if two_d else _at_zero(sub(st["CA"]), alpha_k, "CA", where),
            "CA")
    if two_d:
        for key, col in (("cn", "CN"), ("cm", "CM")):
            if col in st:
                put(key, sub(st[col]), col)
    lat = (ref.latref / ref.lref) ** 2
    for col, key in _DYNAMIC_TO_TABLE.items():
        if col in case.dynamic:
            arr = np.asarray(case.dynamic[col], dtype=float)
            val = arr if arr.ndim == 1 else _at_zero(arr[:, keep], alpha_k, col, where)
            put(key, val * per_rad * (lat if col == "CLLP" else 1.0), col)
    if problems:
        raise ConfigError(f"{where}: " + "; ".join(problems)
                          + " (missing='drop_alpha' or 'drop_coefficient' to leave them out)")
    if missing == "drop_alpha" and not keep.all():
        warnings.warn(f"{where}: dropped α = {list(case.alpha_deg[~keep])}° (missing values)",
                      stacklevel=2)
    return AeroTable(
        name=name or case.configuration, mach=case.mach, coefficients=coefs,
        reference_area=ref.sref * f * f, reference_length=lref, moment_reference=xref,
        alpha=alpha_k if two_d else None, out_of_range=out_of_range,
        source=f"Missile DATCOM {case.source} case {case.number}"
               + (f" ({case.case_id})" if case.case_id else "") + f" {case.configuration}",
    )


_NOSE_SHAPES = {1: "tangent-ogive", 0: "conical"}  # DATCOM TNOSE: 0 = cone, 1 = ogive


def vehicle_from_case(case: DatcomCase, *, material=None, wall_thickness: float = 0.003,
                      name: str | None = None):
    """The parametric `Vehicle` (SI) of a DATCOM case, from its echoed ``$AXIBOD`` and
    ``$FINSET1`` namelists: a conical (TNOSE = 0) or tangent-ogive (TNOSE = 1) nose of LNOSE ×
    DNOSE, one centre body LCENTR × DCENTR, and one fin set of NPANEL trapezoidal panels (root and
    tip CHORD, exposed span from SSPAN, leading-edge SWEEP, root leading edge XLE, thickness
    2·ZUPPER × the mean aerodynamic chord, roll PHIF of the first panel). XLE is a station in
    the DATCOM axes, as XCG and the nose tip X0 (`datcom` conventions); the fin's position is
    XLE − X0 from the nose tip, as `to_aero_table` takes XCG − X0.

    The structure (``material`` and ``wall_thickness``) is not in a DATCOM input; give it when
    the vehicle is meshed. Other body forms (afterbodies, boat tails, several fin sets,
    non-trapezoidal panels) raise a ConfigError naming the input.

    Parameters
    ----------
    case : DatcomCase
        A case read with its input echo (``case.inputs``).
    material : materials.Material, optional
        Material of the nose, body and fins; None: aluminium 6061-T6.
    wall_thickness : float
        Wall thickness of the nose and body [m].
    name : str, optional
        Vehicle name; None: ``"datcom-<configuration>"``.

    Returns
    -------
    geometry.Vehicle
        The nose, one body section and one fin set, lengths converted to m and angles to rad
        (fin thickness 2 % of the mean aerodynamic chord when ZUPPER is not given).

    Raises
    ------
    ConfigError
        Missing namelists or variables, or an unsupported body form.
    """

    from ..geometry import BodySection, FinSet, NoseCone, Vehicle
    from ..materials import LIBRARY

    where = f"{case.source or 'DATCOM case'} ({case.configuration})"
    mat = material if material is not None else LIBRARY["aluminium-6061-t6"]
    ax = case.inputs.get("AXIBOD")
    fs = case.inputs.get("FINSET1")
    if not ax or not fs:
        raise ConfigError(f"{where}: the case echoes no $AXIBOD and $FINSET1 namelists")
    if ax.get("LAFT") and any(float(v) > 0 for v in ax["LAFT"]):
        raise ConfigError(f"{where}: $AXIBOD LAFT: afterbodies are not supported here")
    if any(k.startswith("FINSET") and k != "FINSET1" for k in case.inputs):
        raise ConfigError(f"{where}: several fin sets are not supported here")
    f = LENGTH_TO_M[case.units[0]]

    def one(nl, key, nl_name):
        vals = nl.get(key)
        if not vals:
            raise ConfigError(f"{where}: ${nl_name} {key} is missing")
        return float(vals[0])

    tnose = int(one(ax, "TNOSE", "AXIBOD")) if ax.get("TNOSE") else 1
    if tnose not in _NOSE_SHAPES:
        raise ConfigError(f"{where}: $AXIBOD TNOSE = {tnose}: only 0 (cone) and 1 (ogive)")
    r = one(ax, "DNOSE", "AXIBOD") / 2 * f
    nose = NoseCone(_NOSE_SHAPES[tnose], one(ax, "LNOSE", "AXIBOD") * f, wall_thickness, mat, r)
    body = (BodySection("centre", one(ax, "LCENTR", "AXIBOD") * f,
                        one(ax, "DCENTR", "AXIBOD") * f, wall_thickness, mat),)
    chord = fs.get("CHORD") or []
    sspan = fs.get("SSPAN") or []
    if len(chord) != 2 or len(sspan) != 2:
        raise ConfigError(f"{where}: $FINSET1 must give two CHORD and two SSPAN values "
                          "(a trapezoidal panel)")
    cr, ct = (float(x) * f for x in chord)
    span = (float(sspan[1]) - float(sspan[0])) * f
    sweep = span * math.tan(math.radians(one(fs, "SWEEP", "FINSET1"))) if fs.get("SWEEP") else 0.0
    mac = 2.0 / 3.0 * (cr * cr + cr * ct + ct * ct) / (cr + ct)
    t_over_c = 2.0 * float(fs["ZUPPER"][0]) if fs.get("ZUPPER") else 0.02
    roll = math.radians(float(fs["PHIF"][0])) if fs.get("PHIF") else 0.0
    x_le = (one(fs, "XLE", "FINSET1") - case.nose_station) * f  # from the nose tip
    fin = FinSet(int(one(fs, "NPANEL", "FINSET1")), cr, ct, span, sweep, t_over_c * mac,
                 x_le, roll, mat)
    return Vehicle(name or f"datcom-{case.configuration}", nose, body, fins=(fin,))


__all__ = ["to_aero_table", "vehicle_from_case"]
