"""`flexrocket validate CASE`: every table of a case file checked, every problem reported at
once (the loader itself stops at the first).

Each table, and each element of an array of tables, is parsed on its own by the same
functions the loader uses, so a problem is reported with the same key path and did-you-mean;
one problem is reported per table element (a table with two bad keys shows the first).
After the tables, the whole vehicle is assembled (cross-checks: fins on the body, point masses
inside it), the FE model is built or read (``[fe_model]``), and the flight tables that need a
vehicle are parsed against it.
"""

from __future__ import annotations

import logging
import tomllib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .casefile import flight as casefile
from .casefile import vehicle as vehicle_tables
from .errors import FlexrocketError

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class Problem:
    """One problem: the key path (``fins[0]``, ``[motor]``, …) and the loader's message."""

    where: str
    message: str

    def as_dict(self) -> dict:
        """The problem as a JSON-ready dict.

        Returns
        -------
        dict
            ``{"where": key path, "message": the loader's message}`` (both str).
        """
        return {"where": self.where, "message": self.message}

    def __str__(self) -> str:
        """The message, prefixed by ``where`` unless it already starts with that key path."""
        head = self.message.split(":", 1)[0].strip("[]")
        bare = self.where.strip("[]")
        return self.message if head.startswith(bare) else f"{self.where}: {self.message}"


def report_text(path: str | Path, problems: list[Problem], warnings: list[str] = ()) -> str:
    """The `flexrocket validate` report of the case file at ``path``: its warnings, then
    every problem, or that it is valid.

    Parameters
    ----------
    path : str or pathlib.Path
        The case file, as named in the report.
    problems : list of Problem
        The problems found (`check_case`); empty for a valid file.
    warnings : list of str
        Notes shown first, one ``warning:`` line each.

    Returns
    -------
    str
        The report lines joined by newlines (no trailing newline).
    """
    lines = [f"warning: {note}" for note in warnings]
    if problems:
        lines.append(f"{path}: {len(problems)} problem{'s' * (len(problems) > 1)}")
        lines += [f"  {p}" for p in problems]
    else:
        lines.append(f"{path}: valid (every table parsed, the FE model built)")
    return "\n".join(lines)


def _strip(msg: str, path: Path) -> str:
    prefix = f"{path}: "
    return msg[len(prefix):] if msg.startswith(prefix) else msg


def _check(problems: list[Problem], where: str, fn: Callable, *args):
    """``fn(*args)``, its ConfigError/ModelError recorded under ``where``; None on failure."""
    try:
        return fn(*args)
    except FlexrocketError as exc:
        problems.append(Problem(where, str(exc)))
        log.info("%s: %s", where, exc)
        return None


def check_case(path: str | Path) -> list[Problem]:
    """Every problem of the case file at ``path`` (an empty list: it loads and builds).

    An OpenRocket ``.ork`` design is checked through the case made from it. The motor, aero and
    FE-model tables are checked only when the vehicle assembles without a problem, and the whole
    case and its FE model only when no table has one.

    Parameters
    ----------
    path : str or pathlib.Path
        The case's TOML file (or an ``.ork`` design).

    Returns
    -------
    list of Problem
        One per table (or array element) at fault, in check order, messages without the file's
        ``PATH:`` prefix; a single problem when the file cannot be read or is not valid TOML.
    """
    path = Path(path)
    if path.suffix.lower() == ".ork":  # an OpenRocket design: check the case made from it
        from .case import case_file

        try:
            path = case_file(path)
        except FlexrocketError as exc:
            return [Problem(str(path), str(exc))]
    try:
        doc = tomllib.loads(path.read_bytes().decode("utf-8-sig"))  # a BOM is accepted
    except OSError as exc:
        return [Problem(str(path), f"cannot read the case file ({exc.strerror or exc})")]
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        return [Problem(str(path), f"invalid TOML: {exc}")]
    problems: list[Problem] = []
    owned = vehicle_tables.VEHICLE_TABLES
    extra = {}
    for key, value in doc.items():
        if key in owned:
            continue
        problem = casefile.unknown_table(key)
        if problem:
            problems.append(Problem(f"[{key}]", problem))
        else:
            extra[key] = value
    # --- the vehicle's tables, each on its own
    for required in ("vehicle", "nose", "body"):
        if required not in doc:
            what = "[[body]]" if required == "body" else f"[{required}]"
            problems.append(Problem(what, f"missing required table {what}"))
    if "vehicle" in doc:
        _check(problems, "[vehicle]", lambda v: vehicle_tables.VehicleTable(
            v, "vehicle", vehicle_tables.VEHICLE_KEYS["vehicle"]).string("name"), doc["vehicle"])
    body = []
    if "body" in doc:
        items = _check(problems, "[[body]]", vehicle_tables.as_list, doc["body"], "body") or []
        for i, (where, v) in enumerate(items):
            sec = _check(problems, where, vehicle_tables.parse_body, where, v, i)
            body.append(sec)
    # a nose without base_radius takes the first section's; when that section is itself at
    # fault, check the nose's own keys against a stand-in radius rather than report it twice
    first_radius = (body[0].radius if body[0] is not None else 1.0) if body else None
    if "nose" in doc:
        _check(problems, "[nose]", vehicle_tables.parse_nose, doc["nose"], first_radius)
    if "boattail" in doc:
        _check(problems, "[boattail]", vehicle_tables.parse_boattail, doc["boattail"])
    for key, parse in (("fins", vehicle_tables.parse_fins), ("point_mass", None)):
        if key not in doc:
            continue
        items = _check(problems, f"[[{key}]]", vehicle_tables.as_list, doc[key], key) or []
        for i, (where, v) in enumerate(items):
            if parse is None:
                _check(problems, where, vehicle_tables.parse_point_mass, where, v, i)
            else:
                _check(problems, where, parse, where, v)
    if "mesh" in doc:
        _check(problems, "[mesh]", vehicle_tables.parse_mesh, doc["mesh"])
    vehicle = None
    if not problems:
        vehicle = _check(problems, "vehicle", vehicle_tables.vehicle_from_dict, doc, str(path))
    # --- the case's tables: those that need no vehicle first
    base = path.parent
    launch = _check(problems, "[launch]", casefile.parse_launch, extra.get("launch", {}))
    for key, fn in (("drop", casefile.parse_drop), ("flight", casefile.parse_flight),
                    ("sweep", casefile.parse_sweep)):
        if key in extra:
            _check(problems, f"[{key}]", fn, extra[key])
    if "wind" in extra:
        _check(problems, "[wind]", casefile.parse_wind, extra["wind"], base,
               launch or casefile.parse_launch({}))
    for key, parse in (("sensors", casefile.parse_sensors),
                       ("actuators", casefile.parse_actuators),
                       ("control", casefile.parse_control)):
        if key in extra:
            _check(problems, f"[{key}]", parse, extra[key])
    if "recovery" in extra:
        _check(problems, "[[recovery]]", casefile.parse_recovery, extra["recovery"])
    if "dispersion" in extra:
        from .dispersion import parse_dispersion

        _check(problems, "[dispersion]", parse_dispersion, extra["dispersion"])
    if "loads" in extra:
        _check(problems, "[loads]", casefile.parse_loads, extra["loads"])
    if "weather" in extra:
        _check(problems, "[weather]", casefile.parse_weather, extra["weather"], base)
    if vehicle is None:
        skipped = [f"[{k}]" for k in ("motor", "aero", "fe_model") if k in extra]
        if skipped:
            log.info("not checked without a valid vehicle: %s", ", ".join(skipped))
        return [Problem(p.where, _strip(p.message, path)) for p in problems]
    if "motor" in extra:
        _check(problems, "[motor]", casefile.parse_motor, extra["motor"], vehicle, base)
    _check(problems, "[aero]", casefile.parse_aero, extra.get("aero", {}), vehicle, base)
    if not problems:  # the whole case, then its FE model (meshed, or read from its files)
        from .case import Case

        case = _check(problems, "case", Case.load, path)
        if case is not None:
            model = _check(problems, "[fe_model]" if "fe_model" in extra else "mesh",
                           lambda: case.model())
            if model is not None:
                log.info("FE model: %d nodes, %d DOF", model.n_nodes, model.n_dof)
    return [Problem(p.where, _strip(p.message, path)) for p in problems]


__all__ = ["Problem", "check_case", "report_text"]
