"""The case file written back: a `geometry.Vehicle` as its tables (`vehicle_to_dict`), a TOML
writer for them (`dumps_toml`), and `save_vehicle` (the file replaced atomically)."""

from __future__ import annotations

import datetime as _dt
import math
import os
import re
import tempfile
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..geometry import FinSet, Vehicle
from ..laminate import PLIES, Laminate
from ..materials import LIBRARY, Material
from .vehicle import VEHICLE_TABLES, is_table_like


def _material_to_config(material: Material) -> str | dict[str, Any]:
    if LIBRARY.get(material.name) == material:
        return material.name
    out = {"name": material.name, "E": material.E, "nu": material.nu, "rho": material.rho}
    if material.compressive_strength is not None:
        out["compressive_strength"] = material.compressive_strength
    return out


def _fin_to_dict(f: FinSet) -> dict[str, Any]:
    out: dict[str, Any] = {"count": f.count}
    if f.planform == "free-form":
        out.update(planform="free-form", points=[list(p) for p in f.points])
    else:
        out.update(root_chord=f.root_chord, span=f.span)
        if f.planform == "trapezoid":
            out.update(tip_chord=f.tip_chord, sweep=f.sweep)
        else:
            out["planform"] = f.planform
    out.update(thickness=f.thickness, position=f.position, roll_offset=f.roll_offset)
    if isinstance(f.material, Laminate):  # a ply and its layup
        ply = f.material.ply
        out["material"] = ply.name if PLIES.get(ply.name) == ply else {
            "name": ply.name, "E1": ply.E1, "E2": ply.E2, "G12": ply.G12, "nu12": ply.nu12,
            "rho": ply.rho}
        out["layup"] = [float(a) for a in f.material.angles]
    else:
        out["material"] = _material_to_config(f.material)
    return out


def vehicle_to_dict(vehicle: Vehicle) -> dict[str, Any]:
    """The configuration dict of a vehicle, SI floats throughout;
    ``vehicle_from_dict(vehicle_to_dict(v)) == v``.

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle.

    Returns
    -------
    dict
        Its tables (``vehicle``, ``nose``, ``body``, ``boattail``, ``fins``, ``point_mass``,
        ``mesh``; keys left out where they equal the parser's defaults), then the vehicle's
        ``extra`` tables as they are; library materials by name, others as tables.
    """
    n = vehicle.nose
    nose: dict[str, Any] = {
        "shape": n.shape,
        "length": n.length,
        "wall_thickness": n.wall_thickness,
        "material": _material_to_config(n.material),
    }
    if n.base_radius != vehicle.body[0].radius:
        nose["base_radius"] = n.base_radius
    if n.shape_parameter is not None:
        nose["shape_parameter"] = n.shape_parameter
    out: dict[str, Any] = {"vehicle": {"name": vehicle.name}, "nose": nose}
    out["body"] = [
        {
            "name": s.name,
            "length": s.length,
            "outer_diameter": s.outer_diameter,
            "wall_thickness": s.wall_thickness,
            "material": _material_to_config(s.material),
            **({} if s.aft_diameter is None else {"aft_diameter": s.aft_diameter}),
            **({} if s.allowable_axial is None else {"allowable_axial": s.allowable_axial}),
        }
        for s in vehicle.body
    ]
    if vehicle.boattail is not None:
        bt = vehicle.boattail
        out["boattail"] = {
            "length": bt.length,
            "aft_diameter": bt.aft_diameter,
            "wall_thickness": bt.wall_thickness,
            "material": _material_to_config(bt.material),
        }
    fins = [_fin_to_dict(f) for f in vehicle.fins]
    if len(fins) == 1:
        out["fins"] = fins[0]
    elif fins:
        out["fins"] = fins
    if vehicle.point_masses:
        out["point_mass"] = [
            {"name": p.name, "station": p.station, "mass": p.mass, "inertia": list(p.inertia),
             **({"off_body": True} if p.off_body else {})}
            for p in vehicle.point_masses
        ]
    m = vehicle.mesh
    out["mesh"] = {
        "body_element_length": m.body_element_length,
        "fin_chordwise": m.fin_chordwise,
        "fin_spanwise": m.fin_spanwise,
    }
    if m.fin_mesh != "auto":
        out["mesh"]["fin_mesh"] = m.fin_mesh
    for key, value in vehicle.extra.items():
        out[key] = value
    return out


# -- a small TOML writer ----------------------------------------------------------------------
_UNIT_COMMENTS = {
    "length": "m", "wall_thickness": "m", "outer_diameter": "m", "base_radius": "m",
    "aft_diameter": "m", "root_chord": "m", "tip_chord": "m", "span": "m", "sweep": "m",
    "thickness": "m", "position": "m (station of the root leading edge)", "station": "m",
    "roll_offset": "rad", "mass": "kg", "inertia": "kg*m^2: Ixx, Iyy, Izz about own CG",
    "E": "Pa", "rho": "kg/m^3", "body_element_length": "m",
}  # fmt: skip
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")
_ESCAPES = {'"': '\\"', "\\": "\\\\", "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f",
            "\r": "\\r"}  # fmt: skip


def _toml_string(s: str) -> str:
    out = []
    for ch in s:
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ord(ch) < 0x20 or ord(ch) == 0x7F:
            out.append(f"\\u{ord(ch):04x}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def _toml_key(key: str) -> str:
    return key if _BARE_KEY.match(key) else _toml_string(key)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        v = float(value)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(value, str):
        return _toml_string(value)
    if isinstance(value, _dt.datetime | _dt.date | _dt.time):
        return value.isoformat()
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        items = ", ".join(f"{_toml_key(str(k))} = {_toml_value(v)}" for k, v in value.items())
        return "{ " + items + " }" if items else "{}"
    raise TypeError(f"cannot write {type(value).__name__} value {value!r} as TOML")


def _toml_table(table: Mapping[str, Any], prefix: list[str], comments: bool, out: list[str]):
    for key, value in table.items():
        if isinstance(value, dict) or is_table_like(value) and isinstance(value, list):
            continue
        line = f"{_toml_key(key)} = {_toml_value(value)}"
        if comments and key in _UNIT_COMMENTS:
            line = f"{line}  # {_UNIT_COMMENTS[key]}"
        out.append(line)
    for key, value in table.items():
        path = ".".join(_toml_key(k) for k in [*prefix, key])
        if isinstance(value, dict):
            out.extend(["", f"[{path}]"])
            _toml_table(value, [*prefix, key], comments, out)
        elif isinstance(value, list) and is_table_like(value):
            for item in value:
                out.extend(["", f"[[{path}]]"])
                _toml_table(item, [*prefix, key], comments, out)


def dumps_toml(doc: Mapping[str, Any], comment_keys: Iterable[str] = ()) -> str:
    """Serialize a dict as TOML. Tables listed in ``comment_keys`` get unit comments.

    Parameters
    ----------
    doc : mapping
        The document: top-level scalars first, then tables (dicts) and arrays of tables
        (lists of dicts), nested as deep as needed.
    comment_keys : iterable of str
        The top-level tables whose known keys get a unit comment (``# m``, ``# kg``, …).

    Returns
    -------
    str
        The TOML text, ending with a newline.

    Raises
    ------
    TypeError
        A value TOML cannot hold (not a bool, number, string, date/time, list or dict).
    """
    commented = set(comment_keys)
    out: list[str] = []
    scalars = {k: v for k, v in doc.items() if not is_table_like(v)}
    _toml_table(scalars, [], False, out)
    for key, value in doc.items():
        if key in scalars:
            continue
        _toml_table({key: value}, [], key in commented, out)
    return "\n".join(out).lstrip("\n") + "\n"


def save_vehicle(vehicle: Vehicle, path: str | os.PathLike[str]) -> None:
    """Write the vehicle as TOML (SI floats written with ``repr``, so a load of the file equals
    ``vehicle``). The file is replaced atomically (temporary file + ``os.replace``).

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle (`vehicle_to_dict`), its ``extra`` tables included.
    path : str or os.PathLike
        The file written; an existing file keeps its permissions.
    """
    path = Path(path)
    header = (
        f"# flexrocket vehicle {vehicle.name!r}, written by "
        "flexrocket.casefile.writer.save_vehicle.\n"
        '# SI units throughout (m, kg, s, rad, Pa); unit strings such as "3 mm" are also '
        "accepted.\n"
        "# Stations are measured from the nose tip aft.\n\n"
    )
    text = header + dumps_toml(vehicle_to_dict(vehicle), VEHICLE_TABLES)
    directory = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="\n") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        try:
            mode = os.stat(path).st_mode & 0o777
        except FileNotFoundError:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


__all__ = ["dumps_toml", "save_vehicle", "vehicle_to_dict"]
