"""The vehicle tables of a case file (`[vehicle]`, `[nose]`, `[[body]]`, `[boattail]`,
`[fins]`, `[[point_mass]]`, `[mesh]`) read into a `geometry.Vehicle`, one parser per table
(`parse_nose`, `parse_body`, …: `flexrocket validate` runs each on its own), with errors that
name the file, the table and the key."""

from __future__ import annotations

import difflib
import os
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from .. import schema
from ..configtable import REQUIRED, ConfigTable, did_you_mean
from ..errors import ConfigError
from ..geometry import (
    FIN_MESHES,
    BoatTail,
    BodySection,
    FieldError,
    FinSet,
    MeshSettings,
    NoseCone,
    PointMass,
    Vehicle,
)
from ..materials import Material, material_from_config
from ..planform import PLANFORMS
from ..units import parse_quantity

VEHICLE_KEYS: dict[str, tuple[str, ...]] = {
    "vehicle": ("name",),
    "nose": ("shape", "length", "wall_thickness", "material", "base_radius", "shape_parameter"),
    "body": ("name", "length", "outer_diameter", "wall_thickness", "material", "aft_diameter",
             "allowable_axial"),
    "boattail": ("length", "aft_diameter", "wall_thickness", "material"),
    "fins": ("count", "root_chord", "tip_chord", "span", "sweep", "thickness", "position",
             "roll_offset", "material", "layup", "planform", "points"),
    "point_mass": ("name", "station", "mass", "inertia", "off_body"),
    "mesh": ("body_element_length", "fin_chordwise", "fin_spanwise", "fin_mesh"),
}  # fmt: skip
VEHICLE_TABLES = tuple(VEHICLE_KEYS)


def _show(value: Any) -> str:
    # control characters (a newline) are escaped: an error message stays on one line
    return f"'{value}'" if isinstance(value, str) and value.isprintable() else repr(value)


class VehicleTable(ConfigTable):
    """A vehicle table being read (`configtable.ConfigTable`), with materials."""

    def material(self, key: str = "material") -> Material:
        """A required material: a library name or a table (`materials.material_from_config`).

        Parameters
        ----------
        key : str
            The key.

        Returns
        -------
        materials.Material
            The material (E [Pa], ν, ρ [kg/m³], compressive strength [Pa] or None).
        """
        value = self._get(key, REQUIRED, "a material name such as 'aluminium-6061-t6' or a table")
        return material_from_config(value, f"{self.path}.{key}")


def _build(cls: Callable[..., Any], path: str, **kwargs: Any) -> Any:
    try:
        return cls(**kwargs)
    except FieldError as exc:
        raise ConfigError(f"{path}.{exc.field}: {exc.detail}") from None


def as_list(value: Any, key: str) -> list[tuple[str, Any]]:
    """``[key]`` (one table) or ``[[key]]`` (array of tables) → list of (path, table).

    Parameters
    ----------
    value : object
        The parsed TOML value: a table (dict) or an array of tables (list).
    key : str
        The table's name, for the paths and the error message.

    Returns
    -------
    list of tuple
        (path ``key[i]``, table) for each table, in order; a single table is ``key[0]``.

    Raises
    ------
    ConfigError
        ``value`` is neither a dict nor a list.
    """
    if isinstance(value, dict):
        return [(f"{key}[0]", value)]
    if isinstance(value, list):
        return [(f"{key}[{i}]", v) for i, v in enumerate(value)]
    raise ConfigError(f"{key}: expected a table or an array of tables, got {_show(value)}")


def parse_nose(value: Any, first_radius: float | None) -> NoseCone:
    """The ``[nose]`` table.

    Parameters
    ----------
    value : object
        The parsed ``[nose]`` table.
    first_radius : float or None
        The first body section's outer radius [m]: the nose's ``base_radius`` when the table
        gives none (None: the key is then required).

    Returns
    -------
    geometry.NoseCone
        The nose cone (SI).

    Raises
    ------
    ConfigError
        A bad or missing key, naming ``nose.<key>``.
    """
    t = VehicleTable(value, "nose", VEHICLE_KEYS["nose"])
    shape = t.string("shape")
    length = t.quantity("length", "length")
    wall = t.quantity("wall_thickness", "length")
    material = t.material()
    base = t.quantity("base_radius", "length", default=None)
    if base is None:
        if first_radius is None:
            raise ConfigError("nose: missing 'base_radius' and no [[body]] section to take it from")
        base = first_radius
    param = t.quantity("shape_parameter", "dimensionless", default=None)
    return _build(NoseCone, "nose", shape=shape, length=length, wall_thickness=wall,
                  material=material, base_radius=base, shape_parameter=param)  # fmt: skip


def parse_body(path: str, value: Any, index: int) -> BodySection:
    """One ``[[body]]`` table.

    Parameters
    ----------
    path : str
        The table's path in error messages (``body[1]``).
    value : object
        The parsed table.
    index : int
        Its index: the default name is ``body<index>``.

    Returns
    -------
    geometry.BodySection
        The section (SI; ``allowable_axial`` [N] or None).

    Raises
    ------
    ConfigError
        A bad or missing key, naming ``<path>.<key>``.
    """
    t = VehicleTable(value, path, VEHICLE_KEYS["body"])
    return _build(
        BodySection, path,
        name=t.string("name", default=f"body{index}"),
        length=t.quantity("length", "length"),
        outer_diameter=t.quantity("outer_diameter", "length"),
        wall_thickness=t.quantity("wall_thickness", "length"),
        material=t.material(),
        aft_diameter=t.quantity("aft_diameter", "length", default=None),
        allowable_axial=t.quantity("allowable_axial", "force", default=None),
    )  # fmt: skip


def parse_boattail(value: Any) -> BoatTail:
    """The ``[boattail]`` table.

    Parameters
    ----------
    value : object
        The parsed table.

    Returns
    -------
    geometry.BoatTail
        The boat tail (SI).

    Raises
    ------
    ConfigError
        A bad or missing key, naming ``boattail.<key>``.
    """
    t = VehicleTable(value, "boattail", VEHICLE_KEYS["boattail"])
    return _build(
        BoatTail, "boattail",
        length=t.quantity("length", "length"),
        aft_diameter=t.quantity("aft_diameter", "length"),
        wall_thickness=t.quantity("wall_thickness", "length"),
        material=t.material(),
    )  # fmt: skip


def parse_fins(path: str, value: Any) -> FinSet:
    """One ``[[fins]]`` table (a fin set): trapezoid, free-form (``points``) or another
    planform of `planform.PLANFORMS`.

    Parameters
    ----------
    path : str
        The table's path in error messages (``fins[0]``).
    value : object
        The parsed table.

    Returns
    -------
    geometry.FinSet
        The fin set (SI: lengths [m], ``roll_offset`` [rad]).

    Raises
    ------
    ConfigError
        A bad or missing key, an unknown planform, or ``points`` on a planform other than
        free-form.
    """
    t = VehicleTable(value, path, VEHICLE_KEYS["fins"])
    kind = t.string("planform", default=schema.default_value("fins", "planform"))
    if kind not in PLANFORMS:
        raise ConfigError(f"{path}.planform: expected one of {', '.join(PLANFORMS)}"
                          f"{did_you_mean(kind, PLANFORMS)}, got {kind!r}")
    points: tuple = ()
    if kind == "free-form":
        raw = t._get("points", REQUIRED, "a list of [x, y] points [m]")
        try:
            points = tuple((parse_quantity(x, "length", f"{path}.points"),
                            parse_quantity(y, "length", f"{path}.points")) for x, y in raw)
        except (TypeError, ValueError):
            raise ConfigError(f"{path}.points: expected a list of [x, y] pairs (lengths), got "
                              f"{_show(raw)}") from None
    elif t.has("points"):
        raise ConfigError(f"{path}.points: only planform = 'free-form' takes points")
    trapezoid = kind == "trapezoid"
    derived = None if not trapezoid else REQUIRED
    return _build(
        FinSet, path,
        count=t.integer("count", 1),
        root_chord=t.quantity("root_chord", "length", default=None if kind == "free-form"
                              else REQUIRED) or 0.0,
        tip_chord=t.quantity("tip_chord", "length", default=derived),
        span=t.quantity("span", "length", default=None if kind == "free-form"
                        else REQUIRED) or 0.0,
        sweep=t.quantity("sweep", "length", default=derived),
        thickness=t.quantity("thickness", "length"),
        position=t.quantity("position", "length"),
        roll_offset=t.quantity("roll_offset", "angle",
                               default=schema.default_value("fins", "roll_offset")),
        material=_fin_material(t, path),
        planform=kind,
        points=points,
    )  # fmt: skip


def _fin_material(t, path: str):
    """The fins' material: isotropic, or with ``layup`` a symmetric laminate of the ply
    ``material`` names (`laminate`)."""
    if not t.has("layup"):
        return t.material()
    from ..laminate import Laminate, parse_layup, ply_from_config

    raw = t.d.get("material")
    if raw is None:
        raise ConfigError(f"{path}.material: a layup needs its ply: a name "
                          "(carbon-epoxy-ud, e-glass-epoxy-ud) or a table {E1, E2, G12, nu12, "
                          "rho}")
    ply = ply_from_config(raw, f"{path}.material")
    angles = parse_layup(t.d["layup"], f"{path}.layup")
    try:
        return Laminate(f"{ply.name} {list(angles)}", ply, angles)
    except ConfigError as exc:
        raise ConfigError(f"{path}.layup: {exc}") from None


def parse_point_mass(path: str, value: Any, index: int) -> PointMass:
    """One ``[[point_mass]]`` table.

    Parameters
    ----------
    path : str
        The table's path in error messages (``point_mass[0]``).
    value : object
        The parsed table.
    index : int
        Its index: the default name is ``mass<index>``.

    Returns
    -------
    geometry.PointMass
        The point mass (station [m], mass [kg], inertia (Ixx, Iyy, Izz) [kg·m²]).

    Raises
    ------
    ConfigError
        A bad or missing key, or an ``inertia`` that is not three values.
    """
    t = VehicleTable(value, path, VEHICLE_KEYS["point_mass"])
    name = t.string("name", default=f"mass{index}")
    station = t.quantity("station", "length")
    mass = t.quantity("mass", "mass")
    raw = t._get("inertia", list(schema.default_value("point_mass", "inertia")), "")
    if not isinstance(raw, list) or len(raw) != 3:
        raise ConfigError(
            f"{path}.inertia: expected [Ixx, Iyy, Izz] such as "
            f"['0.01 kg*m^2', '0.3 kg*m^2', '0.3 kg*m^2'], got {_show(raw)}"
        )
    inertia = tuple(parse_quantity(v, "inertia", f"{path}.inertia[{i}]") for i, v in enumerate(raw))
    return _build(PointMass, path, name=name, station=station, mass=mass, inertia=inertia,
                  off_body=t.boolean("off_body",
                                     default=schema.default_value("point_mass", "off_body")))


def parse_mesh(value: Any) -> MeshSettings:
    """The ``[mesh]`` table, the schema's defaults for the keys it leaves out.

    Parameters
    ----------
    value : object
        The parsed table (``{}`` for all defaults).

    Returns
    -------
    geometry.MeshSettings
        Body element length [m], fin divisions and fin mesh kind.

    Raises
    ------
    ConfigError
        A bad key, naming ``mesh.<key>``.
    """
    t = VehicleTable(value, "mesh", VEHICLE_KEYS["mesh"])
    d = schema.defaults("mesh")
    return _build(
        MeshSettings, "mesh",
        body_element_length=t.quantity("body_element_length", "length",
                                       default=d["body_element_length"]),
        fin_chordwise=t.integer("fin_chordwise", 1, default=d["fin_chordwise"]),
        fin_spanwise=t.integer("fin_spanwise", 1, default=d["fin_spanwise"]),
        fin_mesh=t.string("fin_mesh", d["fin_mesh"], FIN_MESHES),
    )  # fmt: skip


def is_table_like(value: Any) -> bool:
    """Whether a top-level TOML value is a table or a non-empty array of tables.

    Parameters
    ----------
    value : object
        The parsed value.

    Returns
    -------
    bool
        True for a dict or a non-empty list of dicts.
    """
    return isinstance(value, dict) or (
        isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)
    )


def _vehicle_from_dict(d: Any) -> Vehicle:
    if not isinstance(d, dict):
        raise ConfigError(f"expected a table of tables at the top level, got {_show(d)}")
    extra: dict[str, Any] = {}
    for key, value in d.items():
        if key in VEHICLE_TABLES:
            continue
        close = difflib.get_close_matches(str(key), VEHICLE_TABLES, n=1, cutoff=0.8)
        if close:
            raise ConfigError(
                f"unknown top-level table {key!r} (did you mean {close[0]!r}?); the vehicle "
                f"tables are: {', '.join(VEHICLE_TABLES)}"
            )
        if not is_table_like(value):
            raise ConfigError(
                f"unknown top-level key {key!r}: only tables may appear at the top level "
                f"(the vehicle tables are: {', '.join(VEHICLE_TABLES)})"
            )
        extra[key] = value
    for required in ("vehicle", "nose", "body"):
        if required not in d:
            what = "[[body]]" if required == "body" else f"[{required}]"
            raise ConfigError(f"missing required table {what}")
    name = VehicleTable(d["vehicle"], "vehicle", VEHICLE_KEYS["vehicle"]).string("name")
    body = tuple(parse_body(path, v, i) for i, (path, v) in enumerate(as_list(d["body"], "body")))
    if not body:
        raise ConfigError("body: at least one [[body]] section is required")
    nose = parse_nose(d["nose"], body[0].radius)
    boattail = parse_boattail(d["boattail"]) if "boattail" in d else None
    fins = tuple(parse_fins(p, v) for p, v in as_list(d.get("fins", []), "fins"))
    masses = tuple(
        parse_point_mass(p, v, i)
        for i, (p, v) in enumerate(as_list(d.get("point_mass", []), "point_mass"))
    )
    mesh = parse_mesh(d.get("mesh", {}))
    return Vehicle(name, nose, body, boattail, fins, masses, mesh, extra)


def vehicle_from_dict(d: Mapping[str, Any], source: str = "<dict>") -> Vehicle:
    """Build a :class:`Vehicle` from a configuration dict (the parsed TOML document).

    Every error is a :class:`ConfigError` whose message starts with ``source`` and names the
    field path (``body[1].wall_thickness``, ``fins[0].span``, ...).

    Parameters
    ----------
    d : mapping
        The parsed TOML document: ``[vehicle]``, ``[nose]`` and ``[[body]]`` required,
        ``[boattail]``, ``[[fins]]``, ``[[point_mass]]``, ``[mesh]`` optional; other top-level
        tables are kept in the vehicle's ``extra``.
    source : str
        The prefix of error messages (the file name).

    Returns
    -------
    geometry.Vehicle
        The parametric vehicle (SI, stations from the nose tip).

    Raises
    ------
    ConfigError
        A missing or bad table or key, an unknown top-level key or a misspelt vehicle table.
    """
    try:
        return _vehicle_from_dict(dict(d) if isinstance(d, Mapping) else d)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def load_vehicle(path: str | os.PathLike[str]) -> Vehicle:
    """Read a vehicle file: the vehicle tables of a case file.

    Parameters
    ----------
    path : path
        A TOML file with ``[vehicle]``, ``[nose]``, ``[[body]]``, ``[[fins]]``, … (see
        ``examples/sounding_rocket.toml`` and ``docs/case-file.md``).

    Returns
    -------
    geometry.Vehicle
        The parametric vehicle (SI, stations from the nose tip) with its mass properties.

    Raises
    ------
    ConfigError
        Naming the file, the table and the key of a bad input.

    Examples
    --------
    >>> from flexrocket import load_vehicle
    >>> vehicle = load_vehicle("examples/sounding_rocket.toml")
    >>> vehicle.name, len(vehicle.fins)
    ('flexrocket-demo-sounding-rocket', 1)
    """
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_bytes().decode("utf-8-sig"))  # a BOM is accepted
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the vehicle file ({exc.strerror or exc})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: {exc}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: invalid TOML: not UTF-8 ({exc})") from None
    return vehicle_from_dict(doc, source=str(path))


__all__ = ["VEHICLE_KEYS", "VEHICLE_TABLES", "VehicleTable", "as_list", "is_table_like",
           "load_vehicle", "parse_boattail", "parse_body", "parse_fins", "parse_mesh", "parse_nose",
           "parse_point_mass", "vehicle_from_dict"]
