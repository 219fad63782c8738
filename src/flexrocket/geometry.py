"""The parametric vehicle: nose cone, body sections, boat tail, fin sets and point masses.

Conventions (DESIGN): SI units. Stations ``s`` are measured from the nose tip aft (``s >= 0``).
Body frame B: origin at the nose tip, ``x`` forward along the axis (station ``s`` is at
``x = -s``), right-handed. Fin ``i`` (1-based) of a set of ``N`` sits at roll angle
``φ_i = φ_0 + 2π(i-1)/N`` from ``+y`` about ``x``; its span direction is
``e_r = (0, cos φ_i, sin φ_i)`` and its thickness direction ``e_t = (0, -sin φ_i, cos φ_i)``.

The module also reads and writes the vehicle as TOML (:func:`load_vehicle`,
:func:`save_vehicle`) and integrates the mass properties of the geometry independently of any
finite-element model (:func:`mass_properties`), as the reference the FE mass matrix is checked
against.
"""

from __future__ import annotations

import functools
import math
import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import integrate, optimize

from . import schema
from .configtable import did_you_mean
from .errors import ConfigError
from .laminate import Laminate
from .materials import Material
from .planform import PLANFORMS, Planform, free_form

__all__ = [
    "NOSE_SHAPES",
    "BoatTail",
    "BodySection",
    "FinSet",
    "MassProperties",
    "MeshSettings",
    "NoseCone",
    "PointMass",
    "Segment",
    "Vehicle",
    "FieldError",
    "combine_mass_properties",
    "fin_set_mass_properties",
    "mass_breakdown",
    "mass_properties",
    "point_mass_properties",
    "segment_mass_properties",
]

NOSE_SHAPES = ("conical", "tangent-ogive", "von-karman", "haack", "elliptical")
LV_HAACK_C = 1.0 / 3.0
"""Haack-series parameter of the LV-Haack (minimum drag for a given length and volume)."""

_SHAPE_ALIASES = {
    "conical": "conical",
    "cone": "conical",
    "tangentogive": "tangent-ogive",
    "ogive": "tangent-ogive",
    "vonkarman": "von-karman",
    "vonkármán": "von-karman",
    "ldhaack": "von-karman",
    "haack": "haack",
    "lvhaack": "haack",
    "elliptical": "elliptical",
    "ellipsoid": "elliptical",
    "ellipse": "elliptical",
}

# Relative tolerance on stations at segment ends (round-off of accumulated lengths).
_STATION_TOL = 1e-9


class FieldError(ConfigError):
    """A component's own check failed; the loader prefixes the field path of the component."""

    def __init__(self, owner: str, field_name: str, detail: str):
        self.field = field_name
        self.detail = detail
        super().__init__(f"{owner}.{field_name}: {detail}")


def _as_array(s: Any) -> tuple[np.ndarray, bool]:
    return np.asarray(s, dtype=float), np.ndim(s) == 0


def _ret(y: np.ndarray, scalar: bool) -> np.ndarray | float:
    return float(y) if scalar else y


def _clip_stations(arr: np.ndarray, s0: float, s1: float, what: str) -> np.ndarray:
    tol = _STATION_TOL * max(1.0, abs(s1))
    if arr.size and (np.min(arr) < s0 - tol or np.max(arr) > s1 + tol):
        bad = arr[(arr < s0 - tol) | (arr > s1 + tol)].ravel()[0]
        raise ValueError(f"station {bad!r} m is outside the {what} [{s0!r}, {s1!r}] m")
    return np.clip(arr, s0, s1)


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


def _floats(obj: Any, *names: str) -> None:
    owner = type(obj).__name__
    for name in names:
        value = getattr(obj, name)
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
            raise FieldError(owner, name, f"expected a number, got {value!r}")
        value = float(value)
        if not math.isfinite(value):
            raise FieldError(owner, name, f"expected a finite number, got {value!r}")
        _set(obj, name, value)


def _positive(obj: Any, name: str, unit: str = "m", allow_zero: bool = False) -> None:
    value = getattr(obj, name)
    if value < 0.0 or (value == 0.0 and not allow_zero):
        rel = ">= 0" if allow_zero else "> 0"
        raise FieldError(type(obj).__name__, name, f"expected {rel} {unit}, got {value!r} {unit}")


def _check_material(obj: Any, laminate: bool = False) -> None:
    kinds = (Material, Laminate) if laminate else (Material,)
    if not isinstance(obj.material, kinds):
        what = "a Material or a Laminate" if laminate else "a Material"
        raise FieldError(
            type(obj).__name__, "material", f"expected {what}, got {obj.material!r}"
        )


def _check_name(obj: Any) -> None:
    if not isinstance(obj.name, str) or not obj.name.strip():
        raise FieldError(
            type(obj).__name__, "name", f"expected a non-empty string, got {obj.name!r}"
        )


# ---------------------------------------------------------------------------------------------
# Components
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class NoseCone:
    """Nose cone of revolution, tip at station 0, base (radius ``base_radius``) at ``length``.

    ``shape`` is one of :data:`NOSE_SHAPES`. ``shape_parameter`` is the Haack-series ``C`` for
    ``"haack"`` (default 1/3, LV-Haack; allowed ``0 <= C <= 2/3``, where the profile is
    monotonic); it must be left ``None`` for the other shapes (von Kármán is Haack ``C = 0``).
    The wall is measured radially: the material fills ``max(r_o(s) - t, 0) <= r <= r_o(s)``, so
    the tip region where ``r_o < t`` is solid.
    """

    shape: str
    length: float
    wall_thickness: float
    material: Material
    base_radius: float
    shape_parameter: float | None = None

    def __post_init__(self) -> None:
        owner = "NoseCone"
        key = re.sub(r"[\s\-_]+", "", str(self.shape).strip().lower())
        if key not in _SHAPE_ALIASES:
            raise FieldError(
                owner, "shape",
                f"unknown nose shape {self.shape!r}{did_you_mean(self.shape, NOSE_SHAPES)}; "
                f"expected one of {', '.join(NOSE_SHAPES)}",
            )  # fmt: skip
        shape = _SHAPE_ALIASES[key]
        _set(self, "shape", shape)
        _floats(self, "length", "wall_thickness", "base_radius")
        _positive(self, "length")
        _positive(self, "wall_thickness")
        _positive(self, "base_radius")
        _check_material(self)
        if self.wall_thickness >= self.base_radius:
            raise FieldError(
                owner, "wall_thickness",
                f"expected less than the base radius {self.base_radius!r} m, "
                f"got {self.wall_thickness!r} m",
            )  # fmt: skip
        if shape == "tangent-ogive" and self.length < self.base_radius:
            raise FieldError(
                owner, "length",
                f"a tangent ogive needs length >= base radius {self.base_radius!r} m, "
                f"got {self.length!r} m",
            )  # fmt: skip
        c = self.shape_parameter
        if shape == "haack":
            if c is None and key == "lvhaack":
                c = LV_HAACK_C
            c = LV_HAACK_C if c is None else c
            if isinstance(c, bool) or not isinstance(c, int | float) or not 0.0 <= c <= 2.0 / 3.0:
                raise FieldError(
                    owner, "shape_parameter",
                    f"expected a Haack parameter C in [0, 2/3] (1/3 is LV-Haack), got {c!r}",
                )  # fmt: skip
            _set(self, "shape_parameter", float(c))
        elif c is not None:
            raise FieldError(
                owner, "shape_parameter",
                f"only the 'haack' shape takes a shape parameter, got {c!r} for {shape!r}",
            )  # fmt: skip

    @property
    def haack_c(self) -> float | None:
        """Haack-series ``C`` (0 for von Kármán), ``None`` for the non-Haack shapes."""
        if self.shape == "von-karman":
            return 0.0
        return self.shape_parameter if self.shape == "haack" else None

    def outer_radius(self, s: Any) -> np.ndarray | float:
        """Outer radius [m] at stations ``0 <= s <= length`` (vectorized).

        Profiles with ``x = s`` the distance from the tip, ``L`` the length and ``R`` the base
        radius (OpenRocket technical documentation §3.1; G. A. Crowell, "The descriptive
        geometry of nose cones", 1996):

        * conical: ``y = R x / L``
        * tangent ogive: ``ρ = (R² + L²) / (2R)``, ``y = sqrt(ρ² - (L - x)²) + R - ρ``
        * elliptical: ``y = R sqrt(1 - (1 - x/L)²)``
        * Haack: ``θ = arccos(1 - 2x/L)``, ``y = R/√π · sqrt(θ - sin(2θ)/2 + C sin³θ)``

        Parameters
        ----------
        s : float or array_like
            Stations [m aft of the nose tip]; values beyond the ends by more than round-off
            raise `ValueError`.

        Returns
        -------
        float or ndarray
            The outer radius [m] (a float for a scalar ``s``, else an array of its shape),
            within ``[0, base_radius]``.
        """
        arr, scalar = _as_array(s)
        x = _clip_stations(arr, 0.0, self.length, "nose cone")
        L, R = self.length, self.base_radius
        if self.shape == "conical":
            y = R * x / L
        elif self.shape == "tangent-ogive":
            rho = (R * R + L * L) / (2.0 * R)
            y = np.sqrt(np.maximum(rho * rho - (L - x) ** 2, 0.0)) + R - rho
        elif self.shape == "elliptical":
            u = x / L
            y = R * np.sqrt(np.maximum(u * (2.0 - u), 0.0))
        else:
            c = self.haack_c
            assert c is not None
            theta = np.arccos(np.clip(1.0 - 2.0 * x / L, -1.0, 1.0))
            f = theta - np.sin(2.0 * theta) / 2.0 + c * np.sin(theta) ** 3
            y = R / math.sqrt(math.pi) * np.sqrt(np.maximum(f, 0.0))
        return _ret(np.clip(y, 0.0, R), scalar)


@dataclass(frozen=True)
class BodySection:
    """A body tube; with ``aft_diameter`` a conical transition (shoulder, boat tail or diameter
    change anywhere along the body) from ``outer_diameter`` at its fore end to ``aft_diameter``
    at its aft end."""

    name: str
    length: float
    outer_diameter: float
    wall_thickness: float
    material: Material
    aft_diameter: float | None = None
    allowable_axial: float | None = None  # N, compression: the section's design allowable

    def __post_init__(self) -> None:
        _check_name(self)
        _floats(self, "length", "outer_diameter", "wall_thickness")
        if self.allowable_axial is not None:
            _floats(self, "allowable_axial")
            _positive(self, "allowable_axial", unit="N")
        _positive(self, "length")
        _positive(self, "outer_diameter")
        _positive(self, "wall_thickness")
        if self.aft_diameter is not None:
            _floats(self, "aft_diameter")
            _positive(self, "aft_diameter")
        _check_material(self)
        if self.wall_thickness >= min(self.radius, self.aft_radius):
            raise FieldError(
                "BodySection", "wall_thickness",
                f"expected less than the outer radius {min(self.radius, self.aft_radius)!r} "
                f"m, got {self.wall_thickness!r} m",
            )  # fmt: skip

    @property
    def radius(self) -> float:
        """Outer radius [m] (at the fore end of a transition)."""
        return self.outer_diameter / 2.0

    @property
    def aft_radius(self) -> float:
        """Outer radius at the aft end [m] (the radius of a tube)."""
        return self.radius if self.aft_diameter is None else self.aft_diameter / 2.0

    @property
    def is_transition(self) -> bool:
        return self.aft_diameter is not None and self.aft_diameter != self.outer_diameter

    @property
    def inner_radius(self) -> float:
        return self.radius - self.wall_thickness


@dataclass(frozen=True)
class BoatTail:
    """Conical boat tail (or flare) from the last body section's diameter to ``aft_diameter``."""

    length: float
    aft_diameter: float
    wall_thickness: float
    material: Material

    def __post_init__(self) -> None:
        _floats(self, "length", "aft_diameter", "wall_thickness")
        _positive(self, "length")
        _positive(self, "aft_diameter")
        _positive(self, "wall_thickness")
        _check_material(self)
        if self.wall_thickness >= self.aft_diameter / 2.0:
            raise FieldError(
                "BoatTail", "wall_thickness",
                f"expected less than the aft radius {self.aft_diameter / 2.0!r} m, "
                f"got {self.wall_thickness!r} m",
            )  # fmt: skip


@dataclass(frozen=True)
class FinSet:
    """``count`` identical flat fins equally spaced in roll.

    ``position`` is the station of the root leading edge [m]; ``span`` the radial height from
    root to tip [m]; ``roll_offset`` the roll angle φ_0 of fin 1 from ``+y`` [rad].
    ``planform`` is ``trapezoid`` (``tip_chord``, and ``sweep``: the axial distance from the
    root leading edge aft to the tip leading edge [m]), ``elliptical`` (the half ellipse on the
    root chord) or ``free-form`` (``points``: (x aft of the root leading edge, y along the
    span) [m], the root on y = 0; ``root_chord`` and ``span`` then come from them). For the
    last two, ``tip_chord`` and ``sweep`` hold the equivalent trapezoid's (`planform`).
    """

    count: int
    root_chord: float
    tip_chord: float | None
    span: float
    sweep: float | None
    thickness: float
    position: float
    roll_offset: float
    material: Material | Laminate  # a symmetric laminate for composite fins (`laminate`)
    planform: str = schema.default_value("fins", "planform")  # the case file's, its one home
    points: tuple = ()

    def __post_init__(self) -> None:
        if isinstance(self.count, bool) or not isinstance(self.count, int | np.integer):
            raise FieldError("FinSet", "count", f"expected an integer >= 1, got {self.count!r}")
        _set(self, "count", int(self.count))
        if self.count < 1:
            raise FieldError("FinSet", "count", f"expected an integer >= 1, got {self.count!r}")
        if self.planform not in PLANFORMS:
            raise FieldError("FinSet", "planform", f"expected one of {PLANFORMS}"
                              f"{did_you_mean(str(self.planform), PLANFORMS)}, got "
                              f"{self.planform!r}")
        if self.planform == "free-form":
            try:
                shape = free_form(self.points)
            except ConfigError as exc:
                raise FieldError("FinSet", "points", str(exc)) from None
            _set(self, "points", shape.points)
            _set(self, "root_chord", shape.root_chord)
            _set(self, "span", shape.span)
        elif self.points:
            raise FieldError("FinSet", "points", "only a free-form planform takes points")
        if self.planform != "trapezoid":
            _floats(self, "root_chord", "span")
            _positive(self, "root_chord")
            _positive(self, "span")
            ct, sw = self.shape().equivalent_trapezoid()
            _set(self, "tip_chord", float(ct))
            _set(self, "sweep", float(sw))
        _floats(self, "root_chord", "tip_chord", "span", "sweep", "thickness", "position",
                "roll_offset")  # fmt: skip
        _positive(self, "root_chord")
        _positive(self, "tip_chord", allow_zero=True)
        _positive(self, "span")
        _positive(self, "thickness")
        _positive(self, "position", allow_zero=True)
        _check_material(self, laminate=True)

    def shape(self) -> Planform:
        """The exact planform (`planform.Planform`).

        Returns
        -------
        planform.Planform
            ``trapezoid``, ``elliptical`` or ``free-form`` with this set's root chord and span
            [m] (and tip chord and sweep, or points).
        """
        if self.planform == "free-form":
            return Planform("free-form", self.root_chord, self.span, points=self.points)
        if self.planform == "elliptical":
            return Planform("elliptical", self.root_chord, self.span)
        return Planform("trapezoid", self.root_chord, self.span, self.tip_chord, self.sweep)

    def roll_angles(self) -> np.ndarray:
        """Roll angle φ_i [rad] of each fin, shape ``(count,)``.

        Returns
        -------
        ndarray
            ``φ_0 + 2π i / count`` for i = 0 … count − 1 [rad], from +y about x.
        """
        return self.roll_offset + 2.0 * np.pi * np.arange(self.count) / self.count

    def span_directions(self) -> np.ndarray:
        """Unit span direction ``e_r = (0, cos φ, sin φ)`` of each fin, shape ``(count, 3)``.

        Returns
        -------
        ndarray
            One unit vector per fin (rows), in B.
        """
        phi = self.roll_angles()
        return np.stack([np.zeros_like(phi), np.cos(phi), np.sin(phi)], axis=1)

    def thickness_directions(self) -> np.ndarray:
        """Unit plate normal ``e_t = e_x × e_r = (0, -sin φ, cos φ)``, shape ``(count, 3)``.

        Returns
        -------
        ndarray
            One unit vector per fin (rows), in B.
        """
        phi = self.roll_angles()
        return np.stack([np.zeros_like(phi), -np.sin(phi), np.cos(phi)], axis=1)

    def planform_area(self) -> float:
        """Planform area of one fin [m²] (the exact planform's; the equivalent trapezoid has the
        same).

        Returns
        -------
        float
            ``(root_chord + tip_chord) · span / 2`` [m²], from the (equivalent) trapezoid's tip
            chord.
        """
        return 0.5 * (self.root_chord + self.tip_chord) * self.span

    def planform_outline(self, body_radius: float) -> np.ndarray:
        """The exact outline of one fin in (station, radial) coordinates, shape ``(k, 2)``.

        Parameters
        ----------
        body_radius : float
            The radius of the fin root [m].

        Returns
        -------
        ndarray
            Points (station [m aft of the nose tip], radius [m]): the leading edge root to
            tip, then the trailing edge tip to root (`planform.Planform.outline`).
        """
        o = self.shape().outline()
        return np.column_stack([self.position + o[:, 0], float(body_radius) + o[:, 1]])

    @property
    def sweep_angle(self) -> float:
        """Leading-edge sweep angle ``atan(sweep / span)`` [rad]."""
        return math.atan2(self.sweep, self.span)

    def planform_corners(self, body_radius: float) -> np.ndarray:
        """Corners of one fin in (station, radial) coordinates, shape ``(4, 2)``.

        Order: root leading edge, tip leading edge, tip trailing edge, root trailing edge, with
        the root at radius ``body_radius``.

        Parameters
        ----------
        body_radius : float
            The radius of the fin root [m].

        Returns
        -------
        ndarray
            The (equivalent) trapezoid's corners (station [m aft of the nose tip], radius [m]).
        """
        p, r = self.position, float(body_radius)
        return np.array(
            [
                [p, r],
                [p + self.sweep, r + self.span],
                [p + self.sweep + self.tip_chord, r + self.span],
                [p + self.root_chord, r],
            ]
        )


@dataclass(frozen=True)
class PointMass:
    """Lumped mass on the axis at ``station``; ``inertia`` = (Ixx, Iyy, Izz) [kg·m²] about its
    own CG in B axes. ``off_body`` lets the station lie aft of the airframe (a motor that
    overhangs its mount, a part OpenRocket places beyond the tube): the mass is then carried
    rigidly by the body's nearest end node."""

    name: str
    station: float
    mass: float
    # the defaults are the case file's [[point_mass]] table's (`schema`, their one home)
    inertia: tuple[float, float, float] = schema.default_value("point_mass", "inertia")
    off_body: bool = schema.default_value("point_mass", "off_body")

    def __post_init__(self) -> None:
        _check_name(self)
        _floats(self, "station", "mass")
        _positive(self, "station", allow_zero=True)
        _positive(self, "mass", unit="kg")
        try:
            inertia = tuple(float(v) for v in self.inertia)
        except (TypeError, ValueError):
            inertia = ()
        if len(inertia) != 3 or not all(math.isfinite(v) and v >= 0.0 for v in inertia):
            raise FieldError(
                "PointMass", "inertia",
                f"expected three moments of inertia (Ixx, Iyy, Izz) >= 0 kg*m^2, "
                f"got {self.inertia!r}",
            )  # fmt: skip
        a, b, c = inertia
        slack = 1e-9 * max(inertia)
        if a > b + c + slack or b > a + c + slack or c > a + b + slack:
            raise FieldError(
                "PointMass", "inertia",
                f"principal moments must satisfy the triangle inequality (each <= sum of the "
                f"other two), got {inertia!r} kg*m^2",
            )  # fmt: skip
        _set(self, "inertia", inertia)


FIN_MESHES = ("auto", "structured", "unstructured")


@dataclass(frozen=True)
class MeshSettings:
    """Finite-element mesh density: body element length [m] and fin elements per fin, and the
    fin mesher: ``"structured"`` (a chord × span grid; every span station one chord piece),
    ``"unstructured"`` (any outline: about chordwise × spanwise quadrilaterals from a
    triangulation) or ``"auto"`` (structured where it can be)."""

    # the defaults are the case file's [mesh] table's (`schema`, their one home)
    body_element_length: float = schema.default_value("mesh", "body_element_length")
    fin_chordwise: int = schema.default_value("mesh", "fin_chordwise")
    fin_spanwise: int = schema.default_value("mesh", "fin_spanwise")
    fin_mesh: str = schema.default_value("mesh", "fin_mesh")

    def __post_init__(self) -> None:
        _floats(self, "body_element_length")
        _positive(self, "body_element_length")
        if self.fin_mesh not in FIN_MESHES:
            raise FieldError("MeshSettings", "fin_mesh",
                              f"expected one of {FIN_MESHES}, got {self.fin_mesh!r}")
        for name in ("fin_chordwise", "fin_spanwise"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
                raise FieldError("MeshSettings", name, f"expected an integer >= 1, got {value!r}")
            _set(self, name, int(value))


def _constant_radius(radius: float, s: Any) -> np.ndarray | float:
    arr, scalar = _as_array(s)
    return _ret(np.full_like(arr, radius), scalar)


def _linear_radius(s0: float, s1: float, r0: float, r1: float, s: Any) -> np.ndarray | float:
    arr, scalar = _as_array(s)
    return _ret(r0 + (r1 - r0) * (arr - s0) / (s1 - s0), scalar)


@dataclass(frozen=True)
class Segment:
    """One axisymmetric shell piece of the body between stations ``s0`` and ``s1``.

    ``kind`` is ``"nose"``, ``"body"`` or ``"boattail"``; ``radius_fn(s)`` gives the outer radius
    at absolute stations ``s`` (vectorized). The wall fills ``max(r_o - t, 0) <= r <= r_o``.
    """

    kind: str
    name: str
    s0: float
    s1: float
    wall_thickness: float
    material: Material
    radius_fn: Callable[[Any], Any]

    @property
    def length(self) -> float:
        return self.s1 - self.s0

    def outer_radius(self, s: Any) -> np.ndarray | float:
        """Outer radius [m] at stations ``s0 <= s <= s1`` (vectorized).

        Parameters
        ----------
        s : float or array_like
            Absolute stations [m aft of the nose tip]; values beyond the segment's ends by more
            than round-off raise `ValueError`.

        Returns
        -------
        float or ndarray
            The outer radius [m], a float for a scalar ``s``.
        """
        arr, scalar = _as_array(s)
        arr = _clip_stations(arr, self.s0, self.s1, f"{self.kind} segment {self.name!r}")
        return _ret(np.asarray(self.radius_fn(arr), dtype=float), scalar)

    def inner_radius(self, s: Any) -> np.ndarray | float:
        """Inner radius ``max(r_o - t, 0)`` [m] (vectorized).

        Parameters
        ----------
        s : float or array_like
            Absolute stations [m aft of the nose tip], within ``[s0, s1]``.

        Returns
        -------
        float or ndarray
            The inner radius [m] (0 where the wall is solid), a float for a scalar ``s``.
        """
        arr, scalar = _as_array(s)
        ro = np.asarray(self.outer_radius(arr), dtype=float)
        return _ret(np.maximum(ro - self.wall_thickness, 0.0), scalar)


@dataclass(frozen=True)
class Vehicle:
    """The whole parametric vehicle. ``extra`` holds configuration tables owned by other parts of
    flexrocket (``[fe_model]``, ``[aero]``, ``[flight]``, ...), passed through untouched."""

    name: str
    nose: NoseCone
    body: tuple[BodySection, ...]
    boattail: BoatTail | None = None
    fins: tuple[FinSet, ...] = ()
    point_masses: tuple[PointMass, ...] = ()
    mesh: MeshSettings = field(default_factory=MeshSettings)
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.strip():
            raise ConfigError(f"vehicle.name: expected a non-empty string, got {self.name!r}")
        _set(self, "body", tuple(self.body))
        _set(self, "fins", tuple(self.fins))
        _set(self, "point_masses", tuple(self.point_masses))
        if not isinstance(self.nose, NoseCone):
            raise ConfigError(f"nose: expected a NoseCone, got {self.nose!r}")
        if not self.body:
            raise ConfigError("body: at least one [[body]] section is required")
        for i, sec in enumerate(self.body):
            if not isinstance(sec, BodySection):
                raise ConfigError(f"body[{i}]: expected a BodySection, got {sec!r}")
        if self.boattail is not None:
            if not isinstance(self.boattail, BoatTail):
                raise ConfigError(f"boattail: expected a BoatTail, got {self.boattail!r}")
            r_fore = self.body[-1].aft_radius
            if self.boattail.wall_thickness >= r_fore:
                raise ConfigError(
                    f"boattail.wall_thickness: expected less than the fore radius {r_fore!r} m "
                    f"(last body section), got {self.boattail.wall_thickness!r} m"
                )
        if not isinstance(self.mesh, MeshSettings):
            raise ConfigError(f"mesh: expected MeshSettings, got {self.mesh!r}")
        if not isinstance(self.extra, dict):
            raise ConfigError(f"extra: expected a dict of tables, got {self.extra!r}")
        length = self.length
        tol = _STATION_TOL * length
        for k, fin in enumerate(self.fins):
            if not isinstance(fin, FinSet):
                raise ConfigError(f"fins[{k}]: expected a FinSet, got {fin!r}")
            if fin.position + fin.root_chord > length + tol:
                raise ConfigError(
                    f"fins[{k}].position: the fin root chord [{fin.position!r}, "
                    f"{fin.position + fin.root_chord!r}] m must lie on the body, stations "
                    f"[0, {length!r}] m (position + root_chord <= vehicle length)"
                )
        for k, pm in enumerate(self.point_masses):
            if not isinstance(pm, PointMass):
                raise ConfigError(f"point_mass[{k}]: expected a PointMass, got {pm!r}")
            if pm.station > length + tol and not pm.off_body:
                raise ConfigError(
                    f"point_mass[{k}].station: expected a station within the body [0, {length!r}]"
                    f" m, got {pm.station!r} m (set off_body = true for a mass that lies aft of "
                    "the airframe)"
                )

    # -- geometry ---------------------------------------------------------------------------
    def _boundaries(self) -> list[float]:
        b = [0.0, self.nose.length]
        for sec in self.body:
            b.append(b[-1] + sec.length)
        if self.boattail is not None:
            b.append(b[-1] + self.boattail.length)
        return b

    @property
    def length(self) -> float:
        """Overall length from the nose tip to the aft end [m]."""
        return self._boundaries()[-1]

    @property
    def reference_diameter(self) -> float:
        """Largest body-section outer diameter [m]."""
        return max(sec.outer_diameter for sec in self.body)

    @property
    def reference_area(self) -> float:
        """``π d_ref² / 4`` [m²]."""
        return math.pi * self.reference_diameter**2 / 4.0

    def segments(self) -> tuple[Segment, ...]:
        """The axisymmetric shell, nose to tail: nose, each body section, boat tail.

        Returns
        -------
        tuple of Segment
            Kinds ``nose``, ``body`` (a tube) or ``transition`` (a conical section), and
            ``boattail``, on consecutive stations [m].
        """
        b = self._boundaries()
        segs = [
            Segment("nose", "nose", b[0], b[1], self.nose.wall_thickness, self.nose.material,
                    self.nose.outer_radius)
        ]  # fmt: skip
        for i, sec in enumerate(self.body):
            s0, s1 = b[i + 1], b[i + 2]
            if sec.is_transition:
                fn = functools.partial(_linear_radius, s0, s1, sec.radius, sec.aft_radius)
                kind = "transition"
            else:
                fn, kind = functools.partial(_constant_radius, sec.radius), "body"
            segs.append(Segment(kind, sec.name, s0, s1, sec.wall_thickness, sec.material, fn))
        if self.boattail is not None:
            bt = self.boattail
            s0, s1 = b[-2], b[-1]
            fn = functools.partial(_linear_radius, s0, s1, self.body[-1].aft_radius,
                                   bt.aft_diameter / 2.0)  # fmt: skip
            segs.append(Segment("boattail", "boattail", s0, s1, bt.wall_thickness, bt.material, fn))
        return tuple(segs)

    def outer_radius(self, s: Any) -> np.ndarray | float:
        """Outer radius of the body of revolution [m] at stations ``0 <= s <= length``
        (vectorized). At a diameter step between segments the aft segment's radius is used.

        Parameters
        ----------
        s : float or array_like
            Stations [m aft of the nose tip]; values beyond the ends by more than round-off
            raise `ValueError`.

        Returns
        -------
        float or ndarray
            The outer radius [m], a float for a scalar ``s``.
        """
        arr, scalar = _as_array(s)
        arr = _clip_stations(arr, 0.0, self.length, "vehicle")
        segs = self.segments()
        idx = np.searchsorted([seg.s1 for seg in segs[:-1]], arr, side="right")
        out = np.empty_like(arr)
        for i, seg in enumerate(segs):
            mask = idx == i
            if np.any(mask):
                out[mask] = seg.outer_radius(arr[mask])
        return _ret(out, scalar)

    def body_radius_at(self, station: float) -> float:
        """Outer radius [m] at one station (scalar form of :meth:`outer_radius`).

        Parameters
        ----------
        station : float
            The station [m aft of the nose tip].

        Returns
        -------
        float
            The outer radius [m].
        """
        return float(self.outer_radius(float(station)))

    def fin_root_radius(self, index: int) -> float:
        """Radius [m] at which the root of fin set ``index`` is placed: the body radius at the
        root mid-chord station.

        Parameters
        ----------
        index : int
            The fin set's index in ``fins`` (from 0).

        Returns
        -------
        float
            The root radius [m].
        """
        fin = self.fins[index]
        return self.body_radius_at(fin.position + 0.5 * fin.root_chord)

    def fin_planform(self, index: int) -> np.ndarray:
        """(station, radial) corners of one fin of set ``index``, shape ``(4, 2)``.

        Parameters
        ----------
        index : int
            The fin set's index in ``fins`` (from 0).

        Returns
        -------
        ndarray
            `FinSet.planform_corners` at the set's root radius: (station [m aft of the nose
            tip], radius [m]).
        """
        return self.fins[index].planform_corners(self.fin_root_radius(index))

    def fin_corners_b(self, index: int) -> np.ndarray:
        """Mid-plane corners of every fin of set ``index`` in B, shape ``(count, 4, 3)``, in the
        order of :meth:`FinSet.planform_corners`.

        Parameters
        ----------
        index : int
            The fin set's index in ``fins`` (from 0).

        Returns
        -------
        ndarray
            Positions [m] in B (x = −station), one (4, 3) block per fin of the set.
        """
        fin = self.fins[index]
        sr = self.fin_planform(index)
        er = fin.span_directions()
        x = -sr[None, :, 0, None] * np.array([1.0, 0.0, 0.0])
        return x + sr[None, :, 1, None] * er[:, None, :]


# ---------------------------------------------------------------------------------------------
# Mass properties
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class MassProperties:
    """Mass [kg], CG station [m], inertia tensor about the CG in B axes [kg·m²] (3×3), and the
    lateral CG offset ``(y, z)`` [m] (zero for an axisymmetric layout)."""

    mass: float
    cg_station: float
    inertia_cg: np.ndarray
    cg_yz: tuple[float, float] = (0.0, 0.0)

    @property
    def cg_b(self) -> np.ndarray:
        """CG position in B: ``(-cg_station, y, z)``."""
        return np.array([-self.cg_station, self.cg_yz[0], self.cg_yz[1]])


def _shift_term(mass: float, d: np.ndarray) -> np.ndarray:
    """Parallel-axis term ``m (|d|² I - d dᵀ)``."""
    return mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))


def combine_mass_properties(parts: Iterable[MassProperties]) -> MassProperties:
    """Sum of rigid parts: total mass, combined CG and inertia about the combined CG.

    Parameters
    ----------
    parts : iterable of MassProperties
        The parts (each about its own CG, B axes).

    Returns
    -------
    MassProperties
        Mass [kg], CG station [m] and lateral offset (y, z) [m], inertia about the combined CG
        [kg·m²] (parallel-axis shifts, symmetrized).

    Raises
    ------
    ValueError
        When the total mass is not positive.
    """
    parts = list(parts)
    mass = sum(p.mass for p in parts)
    if mass <= 0.0:
        raise ValueError("combined mass must be positive")
    cg = sum(p.mass * p.cg_b for p in parts) / mass
    inertia = np.zeros((3, 3))
    for p in parts:
        inertia += p.inertia_cg + _shift_term(p.mass, p.cg_b - cg)
    inertia = 0.5 * (inertia + inertia.T)
    return MassProperties(float(mass), float(-cg[0]), inertia, (float(cg[1]), float(cg[2])))


def segment_mass_properties(segment: Segment) -> MassProperties:
    """Mass properties of a shell of revolution: the solid of revolution between
    ``r_i = max(r_o(s) - t, 0)`` and ``r_o(s)`` over ``[s0, s1]``, by adaptive quadrature.

    With ``u = s - s_mid`` (per unit length): ``dm = ρπ(r_o² - r_i²)``,
    ``dI_xx = ρπ(r_o⁴ - r_i⁴)/2``, and the transverse inertia of the slice about its own
    diameter ``ρπ(r_o⁴ - r_i⁴)/4``.

    Parameters
    ----------
    segment : Segment
        The shell piece (its radius function, wall thickness [m] and material density).

    Returns
    -------
    MassProperties
        Mass [kg], CG station [m], the diagonal inertia (I_xx, I_t, I_t) about the CG
        [kg·m²]; no lateral offset.
    """
    s0, s1, t = segment.s0, segment.s1, segment.wall_thickness
    rho = segment.material.rho
    sm = 0.5 * (s0 + s1)
    fn = segment.radius_fn

    def integrand(s: float) -> np.ndarray:
        ro = float(fn(s))
        ri = max(ro - t, 0.0)
        a2 = ro * ro - ri * ri
        a4 = ro**4 - ri**4
        u = s - sm
        return np.array([a2, u * a2, u * u * a2, a4])

    # Split where the inner radius reaches zero (kink of max(r_o - t, 0)), e.g. near the nose tip.
    pieces = [s0, s1]
    g0, g1 = float(fn(s0)) - t, float(fn(s1)) - t
    if g0 * g1 < 0.0:
        s_star = optimize.brentq(lambda s: float(fn(s)) - t, s0, s1, xtol=1e-15, rtol=1e-15)
        pieces = [s0, s_star, s1]
    total = np.zeros(4)
    for a, b in zip(pieces[:-1], pieces[1:], strict=True):
        if b > a:
            val, _err = integrate.quad_vec(integrand, a, b, epsabs=0.0, epsrel=1e-12, limit=400)
            total += val
    a2, ua2, uua2, a4 = total * rho * math.pi
    mass = a2
    if mass <= 0.0:
        raise ValueError(f"segment {segment.name!r} has no mass")
    u_cg = ua2 / mass
    i_axial = 0.5 * a4
    i_trans = 0.25 * a4 + uua2 - mass * u_cg * u_cg
    return MassProperties(float(mass), float(sm + u_cg), np.diag([i_axial, i_trans, i_trans]))


def _polygon_moments(pts: np.ndarray) -> tuple[float, float, float, float, float, float]:
    """Area, centroid (a, b) and central second moments ∫a², ∫b², ∫ab of a simple polygon
    with vertices ``pts`` (n, 2) in (a, b) coordinates (Green's theorem closed forms)."""
    origin = pts[0]
    p = pts - origin
    a, b = p[:, 0], p[:, 1]
    an, bn = np.roll(a, -1), np.roll(b, -1)
    cross = a * bn - an * b
    area = 0.5 * cross.sum()
    sa = ((a + an) * cross).sum() / 6.0
    sb = ((b + bn) * cross).sum() / 6.0
    saa = ((a * a + a * an + an * an) * cross).sum() / 12.0
    sbb = ((b * b + b * bn + bn * bn) * cross).sum() / 12.0
    sab = ((a * bn + 2.0 * a * b + 2.0 * an * bn + an * b) * cross).sum() / 24.0
    if area < 0.0:
        area, sa, sb, saa, sbb, sab = -area, -sa, -sb, -saa, -sbb, -sab
    ac, bc = sa / area, sb / area
    caa = saa - area * ac * ac
    cbb = sbb - area * bc * bc
    cab = sab - area * ac * bc
    return area, ac + origin[0], bc + origin[1], caa, cbb, cab


def fin_set_mass_properties(fins: FinSet, root_radius: float) -> MassProperties:
    """Mass properties of a fin set: flat plates of thickness ``t`` whose mid-plane is the
    planform (its exact outline, `FinSet.planform_outline`) with its root at ``root_radius``,
    using the closed-form polygon area moments plus the ``t²/12`` through-thickness term.

    Parameters
    ----------
    fins : FinSet
        The fin set (its planform, thickness [m], count, roll angles and material).
    root_radius : float
        The radius of the fin roots [m].

    Returns
    -------
    MassProperties
        Of all ``count`` fins together: mass [kg], CG station [m] and lateral offset [m]
        (zero for a symmetric set of two or more), inertia about that CG in B [kg·m²].
    """
    corners = fins.planform_outline(root_radius)
    area, sc, rc, css, crr, csr = _polygon_moments(corners)
    t, rho = fins.thickness, fins.material.rho
    m = rho * t * area
    # Central second-moment matrix ∫ q qᵀ dm in the fin frame (e_x, e_r, e_t), q = (-Δs, Δr, w).
    second = rho * t * np.array([[css, -csr, 0.0], [-csr, crr, 0.0], [0.0, 0.0, area * t * t / 12]])
    ex = np.array([1.0, 0.0, 0.0])
    parts = []
    for er, et in zip(fins.span_directions(), fins.thickness_directions(), strict=True):
        q = np.column_stack([ex, er, et])
        p = q @ second @ q.T
        inertia = np.trace(p) * np.eye(3) - p
        cg = -sc * ex + rc * er
        parts.append(MassProperties(m, sc, inertia, (float(cg[1]), float(cg[2]))))
    return combine_mass_properties(parts)


def point_mass_properties(pm: PointMass) -> MassProperties:
    """Mass properties of a point mass on the axis with its own principal inertia.

    Parameters
    ----------
    pm : PointMass
        The point mass.

    Returns
    -------
    MassProperties
        Its mass [kg], station [m] and ``diag(Ixx, Iyy, Izz)`` [kg·m²].
    """
    return MassProperties(pm.mass, pm.station, np.diag(np.asarray(pm.inertia, dtype=float)))


# Ranges outside which a value belongs to no rocket (plausibility_warnings).
MAX_FIN_SPAN_CALIBRES = 5.0
"""A fin span over this many body diameters is out of any rocket's range."""
DENSITY_RANGE = (5.0, 23_000.0)
"""kg/m³: from aerogels and foams to osmium."""
MODULUS_RANGE = (1e5, 1.2e12)
"""Pa: from soft foams to diamond."""
SLENDERNESS_RANGE = (3.0, 60.0)
"""Length over diameter of rockets, from stubby to very slender."""


def plausibility_warnings(vehicle: Vehicle) -> list[str]:
    """Values that are valid but outside any rocket's range, each naming its field: a fin
    span over `MAX_FIN_SPAN_CALIBRES` body diameters, a material's density or modulus of no
    known material (`DENSITY_RANGE`, `MODULUS_RANGE`), a length/diameter outside
    `SLENDERNESS_RANGE`. Warnings, not errors: a study may mean them."""
    out = []
    d = vehicle.reference_diameter
    for k, fs in enumerate(vehicle.fins):
        if fs.span > MAX_FIN_SPAN_CALIBRES * d:
            out.append(f"fins[{k}].span: {fs.span:g} m is {fs.span / d:.3g} body diameters "
                       f"({d:g} m); rocket fins span at most about {MAX_FIN_SPAN_CALIBRES:g}")
    parts = [("nose", vehicle.nose)] + [(f"body[{i}]", b) for i, b in enumerate(vehicle.body)]
    parts += [(f"fins[{k}]", f) for k, f in enumerate(vehicle.fins)]
    if vehicle.boattail is not None:
        parts.append(("boattail", vehicle.boattail))
    for where, part in parts:
        mat = getattr(part, "material", None)
        if mat is None:
            continue
        lo, hi = DENSITY_RANGE
        if not lo <= mat.rho <= hi:
            out.append(f"{where}.material: density {mat.rho:g} kg/m³ is that of no known "
                       f"material ({lo:g} to {hi:g} kg/m³); a unit slip (g/cm³)?")
        lo, hi = MODULUS_RANGE
        if not lo <= mat.E <= hi:
            out.append(f"{where}.material: Young's modulus {mat.E:g} Pa is that of no known "
                       f"material ({lo:g} to {hi:g} Pa); a unit slip (GPa, MPa)?")
    lo, hi = SLENDERNESS_RANGE
    if not lo <= vehicle.length / d <= hi:
        out.append(f"vehicle: length/diameter {vehicle.length / d:.3g} is outside rockets' "
                   f"{lo:g} to {hi:g}")
    return out


def mass_breakdown(vehicle: Vehicle) -> dict[str, MassProperties]:
    """Mass properties of each part: ``"nose"``, ``"body:<name>"``, ``"boattail"``,
    ``"fins[k]"``, ``"point_mass:<name>"`` (repeated names get a ``#n`` suffix).

    Parameters
    ----------
    vehicle : Vehicle
        The parametric vehicle.

    Returns
    -------
    dict of str to MassProperties
        Each part about its own CG, nose to tail, then the fin sets and the point masses.
    """
    out: dict[str, MassProperties] = {}

    def put(key: str, mp: MassProperties) -> None:
        k, n = key, 1
        while k in out:
            n += 1
            k = f"{key}#{n}"
        out[k] = mp

    for seg in vehicle.segments():
        put(f"body:{seg.name}" if seg.kind in ("body", "transition") else seg.kind,
            segment_mass_properties(seg))
    for k, fin in enumerate(vehicle.fins):
        put(f"fins[{k}]", fin_set_mass_properties(fin, vehicle.fin_root_radius(k)))
    for pm in vehicle.point_masses:
        put(f"point_mass:{pm.name}", point_mass_properties(pm))
    return out


def mass_properties(vehicle: Vehicle) -> MassProperties:
    """Mass, CG station and inertia tensor about the CG (B axes) of the whole vehicle, from an
    independent integration of the geometry (shells of revolution, flat-plate fins, point
    masses).

    Parameters
    ----------
    vehicle : Vehicle
        The parametric vehicle.

    Returns
    -------
    MassProperties
        Mass [kg], CG station [m aft of the nose tip] and lateral offset [m], inertia tensor
        about the CG [kg·m²] (3 × 3).
    """
    return combine_mass_properties(mass_breakdown(vehicle).values())
