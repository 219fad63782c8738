"""Aerodynamic tables of a vehicle from one named source, and the ``flexrocket aero`` summary.

:func:`aero_tables` turns a source string into an :class:`AeroSet` — the body alone, one
single-panel table per fin set and the whole vehicle, as :class:`~flexrocket.aero.table.AeroTable`
objects; :func:`aero_summary` evaluates an :class:`AeroSet` over Mach into the plain-JSON object
of ``flexrocket aero --json`` (DESIGN §10: a contract — extend, never rename);
:func:`format_summary` prints it as a table.

Source strings
--------------
``"estimator"``
    the built-in semi-empirical estimator (:func:`flexrocket.aero.estimator.estimate`) on the
    vehicle's geometry, at the Mach numbers given (default :data:`DEFAULT_MACH`); moments about
    the vehicle's CG. Gives body, fins and total.
``"datcom:PATH"``
    a Missile DATCOM printed listing (``for006.dat``), read by
    :func:`flexrocket.aero.datcom.read_for006` (``"datcom:PATH@N"`` picks case ``N`` when the
    file holds several). The body-fin configuration with every fin set (``BODY-FIN SET 1``, or
    ``BODY + n FIN SETS`` — as many sets as the vehicle has) gives ``total``, with its
    (Mach, α) ``cn``, ``cm``, ``ca``. The ``BODY ALONE`` block, when the listing has its static
    coefficients, gives ``body`` (Mach-only, C_A at α = 0, so that
    :func:`flexrocket.vehicle.build_flight_vehicle` can use it). When both exist, each fin set's
    single-panel table is derived from the difference of the configurations with and without
    it (body for set 1, body-fin-1 for set 2, …):

    * C_Nα,panel = ΔC_Nα / Σ_i cos²φ_i, the sum over the set's fins (= N/2 for N ≥ 3, as in
      the estimator; the fins' roll angles come from the vehicle, or from DATCOM's ``PHIF`` /
      ``NPANEL`` when no vehicle is given). ΔC_Nα includes the interference DATCOM computes
      (the lift the panels carry over onto the body), so it is a panel "with body
      interference", like the estimator's.
    * cp from the moment balance, cp = Δ(C_Nα·cp)/ΔC_Nα, i.e. x_m − ΔC_mα/ΔC_Nα·l_ref.
    * C_A,panel = ΔC_A(α = 0)/N and, when both blocks have it, C_lp,panel = ΔC_lp/N.

    When the body-alone static block is missing (DATCOM prints only dynamic derivatives for
    the body alone in many runs, as in the shared fixture), only ``total`` is available:
    ``body`` is None, ``fins`` is empty, the summary has no components and the CLI prints the
    total alone; :attr:`AeroSet.notes` says so. Such a set cannot build a
    :class:`~flexrocket.vehicle.FlightVehicle` (that needs the components).
``"csv:PATH[,PATH…]"``
    coefficient tables in the layout of :mod:`flexrocket.aero.csv_table` (``write_csv_table``
    writes it), SI reference quantities in the ``#`` comments. Each file's role comes from its
    table name — the ``# name:`` comment, else the file stem — case-insensitively: ``total``
    (or ``vehicle``) is the whole vehicle, ``body`` the body alone, and ``fin…`` / ``fins…``
    (``fins[0]``, ``fin-1``, ``fin``) one fin panel, one table per fin set in the order given.
    A single file with any other name is the whole-vehicle table. Without a whole-vehicle
    table, ``total`` is built from the body and the fin panels on the body's Mach numbers:
    C_Nα = C_Nα,body + Σ_sets Σcos²φ·C_Nα,panel, cp by the moment balance, C_A = C_A,body +
    Σ_sets N·C_A,panel. Paths may not contain commas; relative paths are from the working
    directory. All tables must share S_ref and l_ref.

Errors are :class:`~flexrocket.errors.ConfigError` naming the source string.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ConfigError
from .table import AeroTable

__all__ = ["DEFAULT_MACH", "AeroSet", "aero_set_from_datcom", "aero_summary", "aero_tables",
           "format_summary"]

#: Mach numbers of the estimator when none are given: 0.1 to 3.0 in steps of 0.1.
DEFAULT_MACH = np.round(np.arange(1, 31) * 0.1, 10)

_TOTAL_NAMES = ("total", "vehicle")
_FIN_NAME = re.compile(r"^fins?(?:[\s\-_]*\[?\s*\d+\s*\]?)?$")


@dataclass(frozen=True)
class AeroSet:
    """Aerodynamic tables of one vehicle from one source.

    Attributes
    ----------
    body
        the body alone, or None when the source has no body-alone data.
    fins
        one table per fin set, for ONE panel (C_Nα per unit of the panel's own local angle,
        with body interference; cp a station [m from the nose tip]); empty when unavailable.
    total
        the whole vehicle (pitch plane).
    source
        the source string (``"estimator"``, ``"datcom:PATH"``, ``"csv:PATH,…"``).
    notes
        what the source does and does not give (e.g. no body-alone block in a DATCOM listing).
    """

    body: AeroTable | None
    fins: tuple[AeroTable, ...]
    total: AeroTable
    source: str
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "fins", tuple(self.fins))
        object.__setattr__(self, "notes", tuple(self.notes))


# ---------------------------------------------------------------------------------------------
# helpers


def _pitch_sum(roll_angles: np.ndarray) -> float:
    """Σ cos²φ over a set's fins: N/2 for N ≥ 3 equally spaced fins (exactly, whatever the
    roll offset), else the sum itself (as the estimator)."""
    n = int(np.size(roll_angles))
    if n >= 3:
        return n / 2.0
    return float(np.sum(np.cos(roll_angles) ** 2))


def _fin_sets(vehicle) -> list[tuple[int, float]]:
    """(fin count, Σ cos²φ) per fin set of ``vehicle``."""
    return [(fs.count, _pitch_sum(fs.roll_angles())) for fs in vehicle.fins]


def _at_zero_alpha(table: AeroTable, name: str, mach: np.ndarray) -> np.ndarray:
    """Coefficient ``name`` at ``mach`` (at α = 0 if it is tabulated over α)."""
    arr = table.coefficients[name]
    if arr.ndim == 2:
        return np.asarray(table(name, mach, np.zeros_like(mach)), dtype=float)
    return np.asarray(table(name, mach), dtype=float)


def _same_reference(tables: Sequence[AeroTable], where: str) -> None:
    a0, l0 = tables[0].reference_area, tables[0].reference_length
    for t in tables[1:]:
        if not (math.isclose(t.reference_area, a0, rel_tol=1e-9)
                and math.isclose(t.reference_length, l0, rel_tol=1e-9)):
            raise ConfigError(
                f"{where}: table {t.name!r} has S_ref = {t.reference_area:.6g} m^2, l_ref = "
                f"{t.reference_length:.6g} m; table {tables[0].name!r} has {a0:.6g} m^2, "
                f"{l0:.6g} m — all tables of one vehicle need the same reference quantities")


def _panel_from_difference(with_set: AeroTable, without: AeroTable, count: int, n_pitch: float,
                           index: int, where: str) -> AeroTable:
    """One panel of fin set ``index`` from the tables with and without that set (same Mach
    numbers, reference quantities and moment reference)."""
    m = with_set.mach
    if without.mach.shape != m.shape or not np.allclose(without.mach, m, rtol=0, atol=1e-9):
        raise ConfigError(f"{where}: {with_set.name!r} and {without.name!r} have different "
                          f"Mach numbers; cannot take their difference")
    cn1, cn0 = with_set("cn_alpha", m), without("cn_alpha", m)
    d_cn = cn1 - cn0
    if np.any(d_cn <= 1e-9 * np.abs(cn1)):
        k = int(np.argmax(d_cn <= 1e-9 * np.abs(cn1)))
        raise ConfigError(
            f"{where}: fin set {index + 1}: C_Nα({with_set.name}) − C_Nα({without.name}) = "
            f"{d_cn[k]:.4g} /rad at Mach {m[k]:g} is not positive; cannot place its cp")
    d_mom = cn1 * with_set("cp", m) - cn0 * without("cp", m)
    coefs = {"cn_alpha": d_cn / n_pitch, "cp": d_mom / d_cn}
    if with_set.has("ca") and without.has("ca"):
        coefs["ca"] = (_at_zero_alpha(with_set, "ca", m) - _at_zero_alpha(without, "ca", m)) / count
    if with_set.has("clp") and without.has("clp"):
        coefs["clp"] = (with_set("clp", m) - without("clp", m)) / count
    return AeroTable(
        name=f"fins[{index}]", mach=m, coefficients=coefs,
        reference_area=with_set.reference_area, reference_length=with_set.reference_length,
        moment_reference=with_set.moment_reference, out_of_range=with_set.out_of_range,
        source=f"{with_set.source} minus {without.name} (one panel of {count}, "
               f"Σcos²φ = {n_pitch:g})",
    )


# ---------------------------------------------------------------------------------------------
# sources


def _from_estimator(vehicle, mach, source: str, alpha=None,
                    fin_profile: str = "rounded", roughness: float | None = None,
                    protuberances: tuple = ()) -> AeroSet:
    from .estimator import estimate

    if vehicle is None:
        raise ConfigError(f"aero source {source!r}: the estimator needs the vehicle geometry")
    m = DEFAULT_MACH if mach is None else mach
    est = estimate(vehicle, m, alpha=alpha, fin_profile=fin_profile, roughness=roughness,
                   protuberances=protuberances)
    return AeroSet(body=est.body, fins=est.fins, total=est.total, source=source)


def _datcom_fin_sets(case, vehicle, n_sets: int, where: str) -> list[tuple[int, float]]:
    """(count, Σcos²φ) per fin set: from the vehicle, checked against DATCOM's NPANEL."""
    dat: list[tuple[int, float] | None] = []
    for k in range(n_sets):
        nl = case.inputs.get(f"FINSET{k + 1}", {})
        npanel = [v for v in nl.get("NPANEL", []) if isinstance(v, float)]
        phif = [v for v in nl.get("PHIF", []) if isinstance(v, float)]
        if npanel:
            n = int(round(npanel[0]))
            phi = np.radians(phif[:n]) if len(phif) >= n else (
                2.0 * np.pi * np.arange(n) / n)
            dat.append((n, _pitch_sum(phi)))
        else:
            dat.append(None)
    if vehicle is None:
        if any(d is None for d in dat):
            raise ConfigError(f"{where}: the listing does not echo NPANEL for every fin set; "
                              f"give the vehicle")
        return [d for d in dat if d is not None]
    sets = _fin_sets(vehicle)
    for k, (d, (count, _)) in enumerate(zip(dat, sets, strict=True)):
        if d is not None and d[0] != count:
            raise ConfigError(f"{where}: fin set {k + 1} has NPANEL = {d[0]} in the listing "
                              f"but {count} fins in the vehicle")
    return sets


def _from_datcom(vehicle, spec: str, source: str) -> AeroSet:
    from .datcom import read_for006

    number = None
    path = Path(spec)
    at = re.fullmatch(r"(.+)@(\d+)", spec)
    if not path.exists() and at:
        path, number = Path(at.group(1)), int(at.group(2))
    if not path.is_file():
        raise ConfigError(f"aero source {source!r}: no such file {str(path)!r}")
    return aero_set_from_datcom(read_for006(path), vehicle, source=source, number=number)


def aero_set_from_datcom(output, vehicle=None, *, source: str | None = None,
                         number: int | None = None) -> AeroSet:
    """:class:`AeroSet` of one case of a read DATCOM output (:class:`~flexrocket.aero.datcom.
    DatcomOutput`), as ``aero_tables(vehicle, "datcom:PATH")`` builds it (see the module
    docstring: total from the body-fin configuration, body from the body-alone block, fin
    panels from their difference).

    Parameters
    ----------
    output : aero.datcom.DatcomOutput
        The read listing (`read_for006`).
    vehicle : geometry.Vehicle, optional
        The vehicle, for its fin sets (their number, fin counts and roll angles); None: from
        the listing's configurations and NPANEL/PHIF.
    source : str, optional
        The source string for messages and `AeroSet.source`; None: ``"datcom:<path>"``.
    number : int, optional
        The DATCOM case; None: the only one (an error when the output holds several).

    Returns
    -------
    AeroSet
        ``total`` (with its (Mach, α) ``cn``, ``cm``, ``ca``), ``body`` and one-panel ``fins``
        when the listing allows (else None and empty, said in ``notes``); SI.

    Raises
    ------
    ConfigError
        No such case, no static coefficients for the vehicle's configuration, more fin sets
        in the listing than in the vehicle, fin counts that disagree.
    """
    from .datcom_convert import to_aero_table

    path = output.path
    source = source or f"datcom:{path}"
    numbers = sorted({c.number for c in output.cases})
    if not numbers:
        raise ConfigError(f"aero source {source!r}: {path} holds no DATCOM case")
    if number is None:
        if len(numbers) > 1:
            raise ConfigError(f"aero source {source!r}: {path} holds cases {numbers}; pick one "
                              f"with 'datcom:{path}@N'")
        number = numbers[0]
    elif number not in numbers:
        raise ConfigError(f"aero source {source!r}: {path} has no case {number}; it has "
                          f"{numbers}")
    cases = {c.configuration: c for c in output.cases if c.number == number}
    static = {name for name, c in cases.items() if c.static}
    where = f"aero source {source!r} (case {number})"

    def config(k: int) -> str:
        return "body" if k == 0 else "body-fin-" + "-".join(str(i) for i in range(1, k + 1))

    if vehicle is not None:
        n_sets = len(vehicle.fins)
    else:
        have = [k for k in range(10) if config(k) in static]
        if not have:
            raise ConfigError(f"{where}: no body or body-fin configuration with static "
                              f"coefficients; the file has {sorted(cases)}")
        n_sets = max(have)
    total_name = config(n_sets)
    if total_name not in static:
        raise ConfigError(
            f"{where}: no static coefficients for configuration {total_name!r} (the vehicle has "
            f"{n_sets} fin set(s)); the file has "
            + ", ".join(f"{n} ({'static' if n in static else 'dynamic only'})"
                        for n in sorted(cases)))
    if config(n_sets + 1) in cases:
        raise ConfigError(f"{where}: the listing has configuration {config(n_sets + 1)!r}, "
                          f"more fin sets than the vehicle's {n_sets}")
    total = to_aero_table(cases[total_name], name="total")
    notes: list[str] = []
    body = None
    fins: tuple[AeroTable, ...] = ()
    if n_sets == 0:
        body = to_aero_table(cases["body"], alpha_axis=False)
        return AeroSet(body=body, fins=(), total=total, source=source)
    if "body" in static:
        body = to_aero_table(cases["body"], alpha_axis=False)
    elif "body" in cases:
        notes.append("the listing's BODY ALONE block has only dynamic derivatives (no static "
                     "coefficients): body and fin tables are not available, only the total")
    else:
        notes.append("the listing has no BODY ALONE block: body and fin tables are not "
                     "available, only the total")
    if body is not None:
        missing = [config(k) for k in range(1, n_sets) if config(k) not in static]
        if missing:
            notes.append(f"no static coefficients for {', '.join(missing)}: the fin sets "
                         f"cannot be separated; body and total only")
        else:
            sets = _datcom_fin_sets(cases[total_name], vehicle, n_sets, where)
            tabs = [body] + [to_aero_table(cases[config(k)], alpha_axis=False)
                             for k in range(1, n_sets)] + [total]
            fins = tuple(
                _panel_from_difference(tabs[k + 1], tabs[k], count, n_pitch, k, where)
                for k, (count, n_pitch) in enumerate(sets))
            fins, more = _datcom_deflection_ratios(fins, cases[total_name])
            notes += more
    return AeroSet(body=body, fins=fins, total=total, source=source, notes=tuple(notes))


def _datcom_deflection_ratios(fins: tuple[AeroTable, ...], case) -> tuple[tuple, list[str]]:
    """Each panel table with ``deflection_ratio`` = (KK-W(B) + KK-B(W))/(K-W(B) + K-B(W)) from
    the case's printed interference factors (`aero.interference`); a set without them keeps
    the angle-of-attack factors for its deflection too, and a note says so."""
    from dataclasses import replace

    from .interference import deflection_ratio

    out, notes = [], []
    for k, t in enumerate(fins):
        f = case.interference.get(k + 1)
        if f is None:
            notes.append(f"fin set {k + 1}: the listing prints no carry-over interference "
                         "factors; its deflection carries the angle-of-attack factors")
            out.append(t)
            continue
        r = deflection_ratio(f["KK-W(B)"] + f["KK-B(W)"], f["K-W(B)"] + f["K-B(W)"])
        out.append(replace(t, coefficients={**t.coefficients, "deflection_ratio": r}))
    return tuple(out), notes


def _role(table: AeroTable) -> str:
    name = table.name.strip().lower()
    if name in _TOTAL_NAMES:
        return "total"
    if name == "body":
        return "body"
    if _FIN_NAME.match(name):
        return "fin"
    return "other"


def _from_csv(vehicle, spec: str, source: str) -> AeroSet:
    from .csv_table import read_csv_table

    paths = [Path(p.strip()) for p in spec.split(",") if p.strip()]
    if not paths:
        raise ConfigError(f"aero source {source!r}: give at least one CSV file")
    tables = []
    for p in paths:
        if not p.is_file():
            raise ConfigError(f"aero source {source!r}: no such file {str(p)!r}")
        tables.append(read_csv_table(p, extra="keep"))
    roles = [_role(t) for t in tables]
    where = f"aero source {source!r}"
    if len(tables) == 1 and roles[0] == "other":
        roles = ["total"]
    for p, t, r in zip(paths, tables, roles, strict=True):
        if r == "other":
            raise ConfigError(f"{where}: {p}: table name {t.name!r} is not 'total', 'body' or "
                              f"'fin…' (set it with a '# name:' comment or the file name)")
    for r in ("total", "body"):
        if roles.count(r) > 1:
            raise ConfigError(f"{where}: more than one {r!r} table")
    _same_reference(tables, where)
    total = next((t for t, r in zip(tables, roles, strict=True) if r == "total"), None)
    body = next((t for t, r in zip(tables, roles, strict=True) if r == "body"), None)
    fins = tuple(t for t, r in zip(tables, roles, strict=True) if r == "fin")
    notes: list[str] = []
    if fins and vehicle is not None and len(fins) != len(vehicle.fins):
        raise ConfigError(f"{where}: {len(fins)} fin table(s) for the vehicle's "
                          f"{len(vehicle.fins)} fin set(s); give one single-panel table per set")
    if total is None:
        if body is None:
            raise ConfigError(f"{where}: no whole-vehicle ('total') table and no 'body' table "
                              f"to build it from")
        if vehicle is None:
            raise ConfigError(f"{where}: building the total from body and fins needs the "
                              f"vehicle's fin counts")
        if vehicle.fins and not fins:
            raise ConfigError(f"{where}: no 'total' table, and no fin tables for the vehicle's "
                              f"{len(vehicle.fins)} fin set(s) to build it from")
        m = body.mach
        cn = body("cn_alpha", m).copy()
        mom = cn * body("cp", m)
        has_ca = body.has("ca") and all(f.has("ca") for f in fins)
        ca = _at_zero_alpha(body, "ca", m).copy() if has_ca else None
        for f, (count, n_pitch) in zip(fins, _fin_sets(vehicle), strict=True):
            cn_set = n_pitch * f("cn_alpha", m)
            cn += cn_set
            mom += cn_set * f("cp", m)
            if ca is not None:
                ca += count * _at_zero_alpha(f, "ca", m)
        coefs = {"cn_alpha": cn, "cp": mom / cn}
        if ca is not None:
            coefs["ca"] = ca
        total = AeroTable(
            name="total", mach=m, coefficients=coefs, reference_area=body.reference_area,
            reference_length=body.reference_length, moment_reference=body.moment_reference,
            out_of_range=body.out_of_range,
            source="sum of " + ", ".join(str(p) for p in paths))
        notes.append("total built from the body and fin tables (C_Nα, cp, C_A only)")
    elif body is None:
        notes.append("no body table: components are not available, only the total")
    return AeroSet(body=body, fins=fins, total=total, source=source, notes=tuple(notes))


def aero_tables(vehicle, source: str = "estimator", mach=None, alpha=None, *,
                fin_profile: str = "rounded", roughness: float | None = None,
                protuberances: tuple = ()) -> AeroSet:
    """Aerodynamic tables of ``vehicle`` from ``source`` (see the module docstring for the
    source strings and what each gives).

    Parameters
    ----------
    vehicle : geometry.Vehicle or None
        The :class:`~flexrocket.geometry.Vehicle`; may be None for ``datcom:`` (fin counts then
        come from the listing's NPANEL/PHIF) and for ``csv:`` with a whole-vehicle table.
    source : str
        ``"estimator"``, ``"datcom:PATH"`` (``"datcom:PATH@N"``: case N) or
        ``"csv:PATH[,PATH…]"``.
    mach : array_like, optional
        The estimator's Mach numbers (strictly increasing; None: :data:`DEFAULT_MACH`). For
        the file sources the tables keep the file's Mach numbers; ``mach`` is only checked to
        lie within them.
    alpha : array_like, optional
        Estimator only: strictly increasing angles of attack [rad] for C_N, C_m over (Mach, α)
        of the body and the total (the body component then uses them at large α). The file
        sources keep their own α axis; giving ``alpha`` with them is an error.
    fin_profile : str
        Estimator only (ignored by the file sources): the fins' edge profile, ``"rounded"``,
        ``"square"``, ``"airfoil"`` or ``"wedge"``.
    roughness : float, optional
        Estimator only: surface roughness height [m] for the skin friction; None: smooth.
    protuberances : tuple of protuberance.Protuberance
        Estimator only: launch lugs, rail buttons and tube fins added to the body.

    Returns
    -------
    AeroSet
        The body, one-panel fin and whole-vehicle tables the source gives, and notes on what
        it does not.

    Raises
    ------
    ConfigError
        naming the source: unknown kind, missing file, unreadable table, a DATCOM listing
        without the vehicle's configuration, fin counts that disagree, Mach out of range.
    """
    if not isinstance(source, str) or not source.strip():
        raise ConfigError(f"aero source: expected a string such as 'estimator', 'datcom:PATH' "
                          f"or 'csv:PATH', got {source!r}")
    src = source.strip()
    kind, sep, rest = src.partition(":")
    kind = kind.strip().lower()
    rest = rest.strip()
    try:
        if kind == "estimator" and not rest:
            return _from_estimator(vehicle, mach, src, alpha, fin_profile, roughness,
                                   protuberances)
        if alpha is not None:
            raise ConfigError(f"aero source {src!r}: alpha applies to the estimator only; the "
                              "file's tables keep their own α axis")
        if kind in ("datcom", "csv"):
            if not rest:
                raise ConfigError(f"aero source {src!r}: give a file, '{kind}:PATH'")
            aero = (_from_datcom if kind == "datcom" else _from_csv)(vehicle, rest, src)
            if mach is not None:
                m = np.atleast_1d(np.asarray(mach, dtype=float))
                aero.total("cn_alpha", m)  # raises OutOfRangeError outside the table
            return aero
    except ConfigError as exc:
        msg = str(exc)
        if src in msg:
            raise
        try:
            wrapped = type(exc)(f"aero source {src!r}: {msg}")
        except TypeError:  # a subclass with another constructor
            wrapped = ConfigError(f"aero source {src!r}: {msg}")
        raise wrapped from None
    raise ConfigError(f"aero source {src!r}: unknown kind {kind!r}" + (
        " (the estimator takes no argument)" if kind == "estimator" else "")
        + "; expected 'estimator', 'datcom:PATH' (a for006 listing) or 'csv:PATH[,PATH…]'")


# ---------------------------------------------------------------------------------------------
# summary


def _floats(values) -> list:
    """Plain floats (None for a missing value) for JSON."""
    return [float(v) if np.isfinite(v) else None for v in np.asarray(values, dtype=float).ravel()]


def _entry(table: AeroTable, mach: np.ndarray) -> dict[str, list]:
    ca = _floats(_at_zero_alpha(table, "ca", mach)) if table.has("ca") else [None] * mach.size
    return {"cn_alpha_per_rad": _floats(table("cn_alpha", mach)),
            "cp_m": _floats(table("cp", mach)), "ca": ca}


def aero_summary(vehicle, aero: AeroSet, mach=None, *, cg_station: float | None = None) -> dict:
    """The ``flexrocket aero --json`` object (DESIGN §10; SI, plain floats and lists).

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle: its CG (:func:`flexrocket.geometry.mass_properties`), reference diameter
        and fin counts.
    aero : AeroSet
        The tables to report (`aero_tables`).
    mach : array_like, optional
        Mach numbers to report; None: the total table's own.
    cg_station : float, optional
        Overrides the CG station [m from the nose tip] (e.g. DATCOM's XCG, or a burnout CG).

    Returns
    -------
    dict
        Keys: ``mach`` (list); ``components``: name → {``cn_alpha_per_rad``, ``cp_m`` (station
        from the nose tip), ``ca``}, lists over Mach, with ``body`` and ``fin-1``, ``fin-2``, … —
        one entry per fin, numbered across the fin sets as
        :func:`~flexrocket.vehicle.build_flight_vehicle` names them, each with its set's
        single-panel values (identical within a set); empty when the source has no components;
        ``total``: {``cn_alpha_per_rad``, ``cp_m``, ``ca``} (C_A at α = 0, power off);
        ``static_margin_cal``: (cp − cg)/d_ref over Mach, positive stable;
        ``reference_area_m2``, ``reference_length_m`` (of the tables), ``reference_diameter_m``
        (the calibre d_ref: the vehicle's reference diameter), ``cg_m``, ``source``, ``vehicle``
        (name), ``notes`` (list of strings). A coefficient the tables lack (e.g. no C_A in a
        CSV) is a list of nulls.

    Raises
    ------
    ConfigError
        No vehicle, or fin tables that do not match its fin sets.
    """
    from ..geometry import mass_properties

    m = aero.total.mach if mach is None else np.atleast_1d(np.asarray(mach, dtype=float)).ravel()
    where = f"aero summary ({aero.source})"
    if vehicle is None:
        raise ConfigError(f"{where}: needs the vehicle (CG, reference diameter, fin counts)")
    if aero.fins and len(aero.fins) != len(vehicle.fins):
        raise ConfigError(f"{where}: {len(aero.fins)} fin table(s) for the vehicle's "
                          f"{len(vehicle.fins)} fin set(s)")
    cg = float(mass_properties(vehicle).cg_station) if cg_station is None else float(cg_station)
    d_ref = float(vehicle.reference_diameter)
    components: dict[str, dict[str, list]] = {}
    if aero.body is not None:
        components["body"] = _entry(aero.body, m)
    n = 0
    for fs, table in zip(vehicle.fins, aero.fins, strict=False):
        entry = _entry(table, m)
        for _ in range(fs.count):
            n += 1
            components[f"fin-{n}"] = {k: list(v) for k, v in entry.items()}
    total = _entry(aero.total, m)
    cp = np.asarray(aero.total("cp", m), dtype=float)
    return {
        "mach": _floats(m),
        "components": components,
        "total": total,
        "static_margin_cal": _floats((cp - cg) / d_ref),
        "reference_area_m2": float(aero.total.reference_area),
        "reference_length_m": float(aero.total.reference_length),
        "reference_diameter_m": d_ref,
        "cg_m": cg,
        "source": aero.source,
        "vehicle": str(vehicle.name),
        "notes": list(aero.notes),
    }


def _fmt(v, spec: str) -> str:
    return "—" if v is None else format(v, spec)


def format_summary(summary: Mapping[str, Any]) -> str:
    """A readable table of :func:`aero_summary`'s object: the whole vehicle (C_Nα, cp, C_A,
    static margin) per Mach, then each component; fins of one set with identical values are
    listed once (``fin-1…fin-4, each``).

    Parameters
    ----------
    summary : mapping
        The object of :func:`aero_summary` (or its JSON read back).

    Returns
    -------
    str
        The table, lines joined by newlines (no final newline).
    """
    mach = summary["mach"]
    lines = [
        f"aerodynamics of {summary.get('vehicle', 'the vehicle')} from {summary['source']}",
        f"S_ref = {summary['reference_area_m2']:.6g} m², l_ref = "
        f"{summary['reference_length_m']:.6g} m, calibre d_ref = "
        f"{summary.get('reference_diameter_m', summary['reference_length_m']):.6g} m, "
        f"CG at {summary['cg_m']:.4f} m from the nose tip",
        "",
        "whole vehicle",
        f"{'Mach':>7}  {'C_Nα [1/rad]':>12}  {'cp [m]':>8}  {'C_A':>7}  {'margin [cal]':>12}",
    ]
    t = summary["total"]
    for i, mm in enumerate(mach):
        lines.append(f"{mm:7.3f}  {_fmt(t['cn_alpha_per_rad'][i], '12.4f')}  "
                     f"{_fmt(t['cp_m'][i], '8.4f')}  {_fmt(t['ca'][i], '7.4f')}  "
                     f"{_fmt(summary['static_margin_cal'][i], '12.3f')}")
    # group identical consecutive fins
    groups: list[tuple[list[str], dict]] = []
    for name, entry in summary["components"].items():
        if (groups and name.startswith("fin-") and groups[-1][0][0].startswith("fin-")
                and groups[-1][1] == entry):
            groups[-1][0].append(name)
        else:
            groups.append(([name], entry))
    for names, entry in groups:
        label = names[0] if len(names) == 1 else f"{names[0]}…{names[-1]}, each"
        if names[0].startswith("fin-"):
            label += " (one panel, with body interference)"
        lines += ["", label,
                  f"{'Mach':>7}  {'C_Nα [1/rad]':>12}  {'cp [m]':>8}  {'C_A':>7}"]
        for i, mm in enumerate(mach):
            lines.append(f"{mm:7.3f}  {_fmt(entry['cn_alpha_per_rad'][i], '12.4f')}  "
                         f"{_fmt(entry['cp_m'][i], '8.4f')}  {_fmt(entry['ca'][i], '7.4f')}")
    if not summary["components"]:
        lines += ["", "no component tables from this source (whole vehicle only)"]
    for note in summary.get("notes", []):
        lines.append(f"note: {note}")
    return "\n".join(lines)
