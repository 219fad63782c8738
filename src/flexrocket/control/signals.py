"""The inputs and outputs of a control-design plant, from their text specs.

A spec names one signal group; each group expands to one or more scalar signals:

inputs
    ``tvc`` — the thrust vector's gimbal angles ``tvc_pitch``, ``tvc_yaw`` [rad] at the nozzle
    key node, about B's y and z; ``wind`` — the wind's components ``wind_x``, ``wind_y``,
    ``wind_z`` [m/s] in the trim's body axes; ``force@LOC`` and ``moment@LOC`` — a force [N] or
    moment [N·m] (x, y, z in B) at a node; ``fin:K`` — the deflection [rad] of fin K (a
    rotation about its outward span direction, right-handed, through its key node: the
    hinge line), ``fins`` every fin; ``airbrake`` — a drag coefficient increment ΔC_D [1] on
    the reference area, along the body axis (air brakes: their deployed drag).
outputs
    ``gyro@LOC`` — angular velocity [rad/s] (x, y, z) of the structure at a node, in the
    node's deformed frame: the rigid ω plus the elastic rotation rate there;
    ``accel@LOC`` — the specific force [m/s²] an accelerometer there measures, in the node's
    frame; ``alpha``, ``beta`` [rad] of the CG's air-relative velocity; ``attitude`` — the
    rotation vector θ [rad] from the trim attitude; ``fin_tip`` — each fin's tip deflection
    along its normal [m]; ``state:LABEL`` — any state of the plant (its label);
    ``baro@LOC`` — the static pressure [Pa] at a node; ``gnss`` — the CG's position above the
    site and velocity in I (``gnss_x`` … ``gnss_vz``, [m], [m/s]). `control.readout` says what
    each located sensor reads.

A location LOC is ``node:ID``, ``station:VALUE`` (the body node nearest that station, e.g.
``station:1.2m``), ``cg`` (the body node nearest the CG) or ``nozzle`` (the nozzle key node).
In a case file, ``[sensors]`` and ``[actuators]`` map names to specs (``nose_gyro =
"gyro@station:0.3m"``); the name then prefixes its signals (``nose_gyro_y``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..configtable import did_you_mean
from ..errors import ConfigError
from ..units import parse_quantity

INPUT_KINDS = ("tvc", "wind", "force", "moment", "fin", "fins", "airbrake")
OUTPUT_KINDS = ("gyro", "accel", "alpha", "beta", "attitude", "fin_tip", "state", "baro",
                "gnss")
LOCATED = ("force", "moment", "gyro", "accel", "baro")
AXES = "xyz"


@dataclass(frozen=True)
class Signal:
    """One scalar input or output: its ``name``, ``kind`` (the spec's), ``unit``, the node
    (``node``; −1 for none), the component index ``index`` (axis 0–2, fin number − 1, state
    index), and the ``spec`` it came from."""

    name: str
    kind: str
    unit: str
    node: int = -1
    index: int = 0
    spec: str = ""


def _body_rows(body) -> np.ndarray:
    return body.node_index(body.groups.get("body", body.node_ids))


def resolve_location(loc: str, body, *, nozzle: int | None, cg_station: float,
                     where: str) -> int:
    """The node id of a location (module docstring) on ``body``.

    Parameters
    ----------
    loc : str
        ``node:ID``, ``station:VALUE`` (a length, SI without a unit), ``cg`` or ``nozzle``.
    body : flexbody.body.FlexibleBody
        The reduced body whose nodes are searched (its ``body`` group, else every node).
    nozzle : int or None
        The nozzle key node's id (None: no motor, and ``nozzle`` is an error).
    cg_station : float
        The CG's station [m aft of the nose tip], for ``cg``.
    where : str
        The spec's place, for error messages.

    Returns
    -------
    int
        The node id: the given one, the nozzle's, or the body node nearest the station's (or
        the CG's) point on the axis.
    """
    check_location(loc, where)
    loc = loc.strip()
    if loc == "cg":
        return _nearest_body_node(body, cg_station)
    if loc == "nozzle":
        if nozzle is None:
            raise ConfigError(f"{where}: 'nozzle' needs a motor (the case has no [motor])")
        return int(nozzle)
    kind, _, value = loc.partition(":")
    if kind == "node":
        node = int(value)
        try:
            body.node_index([node])
        except KeyError:
            raise ConfigError(f"{where}: node {node} is not in the flexible body (its node ids "
                              f"run {int(body.node_ids.min())}–{int(body.node_ids.max())})") \
                from None
        return node
    return _nearest_body_node(body, parse_quantity(value, "length", where))


def _nearest_body_node(body, station: float) -> int:
    rows = _body_rows(body)
    x = body.coords[rows]
    d = np.hypot(x[:, 0] + station, np.hypot(x[:, 1], x[:, 2]))  # stations aft: x = −station
    return int(body.node_ids[rows[int(np.argmin(d))]])


def check_location(loc: str, where: str) -> None:
    """Check a location's syntax (no body needed: the case file's check).

    Parameters
    ----------
    loc : str
        The location (module docstring).
    where : str
        Its place, for error messages.

    Raises
    ------
    ConfigError
        For a malformed location.
    """
    loc = loc.strip()
    if loc in ("cg", "nozzle"):
        return
    kind, _, value = loc.partition(":")
    if kind == "node":
        try:
            int(value)
        except ValueError:
            raise ConfigError(f"{where}: expected node:ID with an integer id, got {loc!r}") \
                from None
        return
    if kind == "station":
        parse_quantity(value, "length", where)
        return
    raise ConfigError(f"{where}: expected a location node:ID, station:VALUE, cg or nozzle, got "
                      f"{loc!r}")


def check_spec(spec, where: str, kinds: tuple[str, ...]) -> str:
    """One signal spec checked without a body (the case file's check): a string of a known
    kind (``kinds``: `INPUT_KINDS` or `OUTPUT_KINDS`), a location where the kind needs one,
    well formed; returned as given.

    Parameters
    ----------
    spec : object
        The spec, e.g. ``gyro@station:1.2m`` (anything but a string is an error).
    where : str
        Its place, for error messages.
    kinds : tuple of str
        The kinds allowed.

    Returns
    -------
    str
        ``spec`` unchanged.
    """
    if not isinstance(spec, str):
        raise ConfigError(f"{where}: expected a signal spec such as 'gyro@station:1.2m', got "
                          f"{spec!r}")
    head, loc = _split(spec, where, kinds)
    if loc is not None:
        check_location(loc, where)
    if head.startswith("fin:"):
        _fin_number(head, 10**9, where)
    return spec


def _split(spec: str, where: str, kinds: tuple[str, ...]) -> tuple[str, str | None]:
    spec = spec.strip()
    head, at, loc = spec.partition("@")
    head = head.strip()
    base = head.split(":", 1)[0]
    if base not in kinds:
        raise ConfigError(f"{where}: unknown signal {head!r}{did_you_mean(base, kinds)}; "
                          f"expected one of {', '.join(kinds)}")
    if base in LOCATED and not at:
        raise ConfigError(f"{where}: {base!r} needs a location, e.g. {base}@station:1.2m or "
                          f"{base}@node:ID")
    if base not in LOCATED and at:
        raise ConfigError(f"{where}: {base!r} takes no location, got {spec!r}")
    return head, (loc if at else None)


def parse_inputs(specs, body, *, n_fins: int, nozzle: int | None, cg_station: float,
                 where: str = "inputs") -> tuple[Signal, ...]:
    """The scalar inputs of ``specs``: a list of spec strings, or a dict name → spec (the
    case's ``[actuators]``).

    Parameters
    ----------
    specs : str, sequence of str or dict of str to str
        The specs (a string: comma-separated); a dict's names label the signals.
    body : flexbody.body.FlexibleBody
        The reduced body, for the locations.
    n_fins : int
        The vehicle's number of fins (all sets), for ``fin:K`` and ``fins``.
    nozzle : int or None
        The nozzle key node's id (None: no motor; ``tvc`` and ``@nozzle`` are then errors).
    cg_station : float
        The CG's station [m aft of the nose tip].
    where : str
        The specs' place, for error messages.

    Returns
    -------
    tuple of Signal
        The scalar inputs in the specs' order, names unique.
    """
    out: list[Signal] = []
    for label, spec, w in _entries(specs, where):
        head, loc = _split(spec, w, INPUT_KINDS)
        base = head.split(":", 1)[0]
        tag = f"@{loc.strip()}" if loc else ""
        prefix = label or base
        if base == "tvc":
            if nozzle is None:
                raise ConfigError(f"{w}: 'tvc' needs thrust: the case has no [motor]")
            out += [Signal(f"{prefix}_{a}", "tvc", "rad", int(nozzle), i, spec)
                    for i, a in enumerate(("pitch", "yaw"))]
        elif base == "wind":
            out += [Signal(f"{prefix}_{a}", "wind", "m/s", -1, i, spec)
                    for i, a in enumerate(AXES)]
        elif base == "airbrake":
            out.append(Signal(prefix, "airbrake", "1", -1, 0, spec))
        elif base in ("force", "moment"):
            node = resolve_location(loc, body, nozzle=nozzle, cg_station=cg_station, where=w)
            out += _three_axes(base, "N" if base == "force" else "N*m", node, label, tag, spec)
        else:
            if not n_fins:
                raise ConfigError(f"{w}: the vehicle has no fins")
            fins = range(n_fins) if base == "fins" else [_fin_number(head, n_fins, w) - 1]
            for k in fins:
                name = f"{label}" if label and base == "fin" else \
                    f"{label + '_' if label else ''}fin{k + 1}_deflection"
                out.append(Signal(name, "fin", "rad", -1, k, spec))
    return _unique(out, where)


def parse_outputs(specs, body, *, n_fins: int, nozzle: int | None, cg_station: float,
                  state_labels: tuple[str, ...], where: str = "outputs") -> tuple[Signal, ...]:
    """The scalar outputs of ``specs`` (list, or dict name → spec: the case's ``[sensors]``).

    Parameters
    ----------
    specs : str, sequence of str or dict of str to str
        The specs (a string: comma-separated); a dict's names label the signals.
    body : flexbody.body.FlexibleBody
        The reduced body, for the locations.
    n_fins : int
        The vehicle's number of fins (all sets), for ``fin_tip``.
    nozzle : int or None
        The nozzle key node's id (None: no motor).
    cg_station : float
        The CG's station [m aft of the nose tip].
    state_labels : tuple of str
        The plant's state labels, for ``state:LABEL``.
    where : str
        The specs' place, for error messages.

    Returns
    -------
    tuple of Signal
        The scalar outputs in the specs' order, names unique.
    """
    out: list[Signal] = []
    for label, spec, w in _entries(specs, where):
        head, loc = _split(spec, w, OUTPUT_KINDS)
        base = head.split(":", 1)[0]
        tag = f"@{loc.strip()}" if loc else ""
        if base in ("gyro", "accel"):
            node = resolve_location(loc, body, nozzle=nozzle, cg_station=cg_station, where=w)
            out += _three_axes(base, "rad/s" if base == "gyro" else "m/s^2", node, label, tag,
                               spec)
        elif base == "baro":
            node = resolve_location(loc, body, nozzle=nozzle, cg_station=cg_station, where=w)
            out.append(Signal(label or f"baro{tag}", "baro", "Pa", node, 0, spec))
        elif base == "gnss":
            out += [Signal(f"{label or 'gnss'}_{a}", "gnss", "m" if i < 3 else "m/s", -1, i,
                           spec) for i, a in enumerate(("x", "y", "z", "vx", "vy", "vz"))]
        elif base in ("alpha", "beta"):
            out.append(Signal(label or base, base, "rad", -1, 0, spec))
        elif base == "attitude":
            out += [Signal(f"{label or 'theta'}_{a}", "attitude", "rad", -1, i, spec)
                    for i, a in enumerate(AXES)]
        elif base == "fin_tip":
            if not n_fins:
                raise ConfigError(f"{w}: the vehicle has no fins")
            out += [Signal(f"{label + '_' if label else ''}fin{k + 1}_tip", "fin_tip", "m", -1,
                           k, spec) for k in range(n_fins)]
        else:
            name = head.split(":", 1)[1].strip() if ":" in head else ""
            if name not in state_labels:
                raise ConfigError(f"{w}: unknown state {name!r}{did_you_mean(name, state_labels)}"
                                  f"; the states are: {', '.join(state_labels)}")
            i = state_labels.index(name)
            out.append(Signal(label or name, "state", _state_unit(name), -1, i, spec))
    return _unique(out, where)


def _three_axes(kind: str, unit: str, node: int, label: str, tag: str,
                spec: str) -> list[Signal]:
    """x, y, z signals of a located kind: ``label_x`` for a named one, ``kind_x@LOC``
    otherwise."""
    return [Signal(f"{label or kind}_{a}{'' if label else tag}", kind, unit, node, i, spec)
            for i, a in enumerate(AXES)]


def _state_unit(label: str) -> str:
    if label.startswith(("theta", "omega")):
        return "rad" if label.startswith("theta") else "rad/s"
    if label.startswith("v_"):
        return "m/s"
    return "1" if label.startswith("q[") else "1/s"


def _fin_number(head: str, n_fins: int, where: str) -> int:
    _, _, k = head.partition(":")
    try:
        num = int(k)
    except ValueError:
        raise ConfigError(f"{where}: expected fin:K with a fin number, got {head!r}") from None
    if not 1 <= num <= n_fins:
        raise ConfigError(f"{where}: fin {num} does not exist (the vehicle has fins 1–{n_fins})")
    return num


def _entries(specs, where: str):
    """(label, spec, where) of each entry: a list or comma-separated string of specs, or a
    dict name → spec."""
    if isinstance(specs, str):
        specs = [s for s in specs.split(",") if s.strip()]
    if isinstance(specs, dict):
        for name, spec in specs.items():
            if not isinstance(spec, str):
                raise ConfigError(f"{where}.{name}: expected a signal spec such as "
                                  f"'gyro@station:1.2m', got {spec!r}")
            yield str(name), spec, f"{where}.{name}"
        return
    for spec in specs:
        if not isinstance(spec, str):
            raise ConfigError(f"{where}: expected signal specs (strings), got {spec!r}")
        yield "", spec, where
    if not specs:
        raise ConfigError(f"{where}: no signals given")


def _unique(sigs: list[Signal], where: str) -> tuple[Signal, ...]:
    seen: set[str] = set()
    for s in sigs:
        if s.name in seen:
            raise ConfigError(f"{where}: the signal {s.name!r} is given twice")
        seen.add(s.name)
    return tuple(sigs)


__all__ = ["INPUT_KINDS", "OUTPUT_KINDS", "Signal", "check_location", "check_spec",
           "parse_inputs", "parse_outputs", "resolve_location"]
