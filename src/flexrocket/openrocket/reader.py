"""OpenRocket designs (``.ork``): a zip holding ``rocket.ork``, or the bare XML, file format
1.x as OpenRocket 15.03–24.12 write it (format 1.4 to 1.10; 24.12's fin count in
``<instancecount>`` and its multilevel wind included).

`read_ork` gives an `OrkDesign`: the stages' components, each with its absolute stations (m
from the nose tip), its dimensions [m], its material (bulk kg/m³, surface kg/m², line kg/m),
its overridden mass and CG where the design overrides them, its children; the motor
configurations; and the stored simulations (launch conditions, the summary OpenRocket
printed, the time series). Placement follows OpenRocket's rules: the body components of a
stage are stacked nose to tail; an inner component is placed on its parent by
``<position type="top|middle|bottom|absolute">`` (or the newer ``<axialoffset method=…>``);
a fin set's position is its root chord's.

Every fault names the component (its name and kind) and the element; component kinds
flexrocket does not model are kept as `OrkComponent` with ``supported = False`` and listed by
`OrkDesign.unsupported`, never dropped.
"""

from __future__ import annotations

import io
import math
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np

from ..errors import ConfigError
from .columns import canonical_names

BODY_KINDS = ("nosecone", "bodytube", "transition")
FIN_KINDS = ("trapezoidfinset", "ellipticalfinset", "freeformfinset")
INNER_KINDS = ("innertube", "centeringring", "bulkhead", "engineblock", "tubecoupler",
               "launchlug", "railbutton", "masscomponent", "parachute", "streamer",
               "shockcord", "tubefinset")
ASSEMBLY_KINDS = ("podset", "parallelstage", "boosterset", "pods")
SUPPORTED = (*BODY_KINDS, *FIN_KINDS, *INNER_KINDS, "stage")


class OrkError(ConfigError):
    """A malformed, truncated or unsupported ``.ork``: the message names the component and the
    element."""


@dataclass(frozen=True)
class Material:
    name: str
    kind: str  # bulk | surface | line
    density: float  # kg/m³, kg/m² or kg/m


@dataclass
class OrkComponent:
    """One component: ``kind`` (the XML tag), ``name``, ``start`` and ``length`` along the
    axis [m from the nose tip], its numbers (``values``: the XML's child elements as floats
    where numeric, else strings), ``material``, overrides, ``children``."""

    kind: str
    name: str
    start: float
    length: float
    values: dict
    material: Material | None
    override_mass: float | None = None
    override_cg: float | None = None  # m from the component's own start
    override_subcomponents: bool = False  # the mass override stands for the whole subtree
    override_subcomponents_cg: bool = False  # the CG override moves the whole subtree's CG
    children: list = field(default_factory=list)
    supported: bool = True

    @property
    def end(self) -> float:
        return self.start + self.length

    def number(self, key: str, default: float | None = None, *,
               positive: bool = False) -> float:
        """A numeric value (``auto 0.025`` reads as 0.025); ``default`` when absent. A value
        that is not finite, or with ``positive`` not > 0, is an error naming the component and
        the element.

        Parameters
        ----------
        key : str
            The XML element's tag (``length``, ``aftradius``, …).
        default : float, optional
            Returned when the element is absent (unchecked); None makes it required.
        positive : bool
            The value must be > 0.

        Returns
        -------
        float
            The value as written, in the file's units (lengths [m], masses [kg]; a
            component's angles, such as ``cant``, in degrees).

        Raises
        ------
        OrkError
            The element is missing (without a default), not numeric, not finite, or not > 0
            with ``positive``.
        """
        v = self.values.get(key)
        if v is None:
            if default is None:
                raise OrkError(f"{self.kind} {self.name!r}: missing <{key}>")
            return default
        if not isinstance(v, float):
            raise OrkError(f"{self.kind} {self.name!r}: <{key}> is not a number: {v!r}")
        if not math.isfinite(v) or (positive and not v > 0):
            want = "a finite number > 0" if positive else "a finite number"
            raise OrkError(f"{self.kind} {self.name!r}: <{key}> must be {want}, got {v!r}")
        return v

    def positive(self, key: str) -> float:
        """A dimension that must be > 0 (`number` with ``positive``).

        Parameters
        ----------
        key : str
            The XML element's tag; the element is required.

        Returns
        -------
        float
            The value (SI, as the file writes it).
        """
        return self.number(key, positive=True)

    def fin_count(self) -> int:
        """The number of fins (or tubes) of a fin set: ``<fincount>`` up to 23.09, the generic
        ``<instancecount>`` from 24.12 on (which no longer writes ``fincount``).

        Returns
        -------
        int
            The count, ≥ 1.

        Raises
        ------
        OrkError
            The count is missing, not > 0 or not a whole number.
        """
        key = "fincount" if "fincount" in self.values else "instancecount"
        n = self.number(key, positive=True)
        if n != int(n):
            raise OrkError(f"{self.kind} {self.name!r}: <{key}> must be a whole number, got {n!r}")
        return int(n)

    def thickness(self, *, solid: float = math.inf) -> float:
        """The wall ``<thickness>`` [m], ≥ 0 (OpenRocket accepts a zero wall: a part without
        mass); ``filled`` (a solid nose cone or transition) reads as ``solid``.

        Parameters
        ----------
        solid : float
            What ``filled`` reads as [m] (default infinite: a solid part's wall reaches the
            axis wherever its radius is).

        Returns
        -------
        float
            The wall thickness [m], or ``solid``.
        """
        if self.values.get("thickness") == "filled":
            return solid
        t = self.number("thickness")
        if t < 0:
            raise OrkError(f"{self.kind} {self.name!r}: <thickness> must be >= 0, got {t!r}")
        return t

    def walk(self) -> Iterator[OrkComponent]:
        """The component and its subtree, depth first (parents before their children).

        Yields
        ------
        OrkComponent
            This component, then each child's `walk` in order.
        """
        yield self
        for c in self.children:
            yield from c.walk()


@dataclass(frozen=True)
class MotorChoice:
    """The motor of a mount in the default configuration: designation, manufacturer, diameter
    and length [m], delay [s], and the mount's aft station and overhang [m]."""

    designation: str
    manufacturer: str
    diameter: float
    length: float
    delay: float | None
    mount: str
    aft_station: float  # nozzle exit, m from the nose tip
    config_id: str = ""
    cluster: str = "single"  # the mount's cluster configuration (OpenRocket's name)
    overhang: float = 0.0  # m aft of the mount's aft end


@dataclass(frozen=True)
class MotorConfiguration:
    """One of the design's motor configurations (``<motorconfiguration>``): its id, its name
    (may be empty: OpenRocket then names it after its motors) and whether it is the default."""

    config_id: str
    name: str
    default: bool


@dataclass(frozen=True)
class StoredSimulation:
    """A stored simulation: its name, launch ``conditions`` (as OpenRocket wrote them), the
    ``summary`` (flightdata attributes: maxaltitude, maxvelocity, timetoapogee, …), the time
    series ``data`` (column name → array) and the ``events`` (type → first time)."""

    name: str
    conditions: dict
    summary: dict
    data: dict
    events: dict
    config_id: str = ""
    # OpenRocket 24.12's multilevel wind: (altitude [m], speed [m/s], direction [rad, from])
    # rows, and whether the altitudes are above sea level ("MSL") or the site ("AGL")
    wind_levels: tuple = ()
    wind_reference: str = "MSL"
    status: str = ""  # OpenRocket's: uptodate, outdated (the design changed since), loaded, …

    @property
    def has_data(self) -> bool:
        """Whether it holds a flown time series (a simulation never run holds none)."""
        return "Time" in self.data and self.data["Time"].size > 1


@dataclass(frozen=True)
class OrkDesign:
    path: Path
    version: str
    creator: str
    name: str
    stages: tuple[OrkComponent, ...]
    motors: tuple[MotorChoice, ...]
    simulations: tuple[StoredSimulation, ...]
    reference_type: str
    configurations: tuple[MotorConfiguration, ...] = ()

    def components(self) -> Iterator[OrkComponent]:
        """Every component of every stage, depth first (`OrkComponent.walk`).

        Yields
        ------
        OrkComponent
            Each stage, then its components, the stages in order.
        """
        for s in self.stages:
            yield from s.walk()

    @property
    def body(self) -> list[OrkComponent]:
        """The body components nose to tail, over all stages."""
        return [c for s in self.stages for c in s.children if c.kind in BODY_KINDS]

    @property
    def length(self) -> float:
        b = self.body
        return b[-1].end if b else 0.0

    def unsupported(self) -> list[str]:
        """``kind 'name'`` of every component flexrocket does not model.

        Returns
        -------
        list of str
            One ``kind 'name'`` per unsupported component, in `components` order.
        """
        return [f"{c.kind} {c.name!r}" for c in self.components() if not c.supported]


def _text(path: Path) -> bytes:
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise OrkError(f"{path}: cannot read ({exc.strerror or exc})") from None
    if data[:2] == b"PK":
        try:
            with zipfile.ZipFile(io.BytesIO(data)) as z:
                names = z.namelist()
                inner = next((n for n in names if n.lower().endswith(".ork")), None)
                if inner is None:
                    raise OrkError(f"{path}: a zip without a rocket.ork inside (holds "
                                   f"{names[:5]})")
                return z.read(inner)
        except zipfile.BadZipFile as exc:
            raise OrkError(f"{path}: a damaged zip ({exc})") from None
    return data


class AutoValue(float):
    """An automatic dimension as OpenRocket 22 on write it (``auto 0.025``): the value it had
    when saved. OpenRocket recomputes every automatic dimension when it loads a design (its
    getters resolve them from the neighbours), and so does this reader; the written value
    serves only where nothing recomputes it."""


def is_auto(v) -> bool:
    """Whether an element's value is automatic (a bare ``auto``, or `AutoValue`).

    Parameters
    ----------
    v : object
        A value of `OrkComponent.values` (float, `AutoValue`, string or None).

    Returns
    -------
    bool
        True for the string ``"auto"`` or an `AutoValue`.
    """
    return v == "auto" and not isinstance(v, float) or isinstance(v, AutoValue)


def _value(text: str | None):
    """An element's text as a float where numeric; an automatic dimension as `AutoValue`
    (``auto 0.025``) or the string ``"auto"`` (15.03's bare ``auto``), for
    `_resolve_auto_radii`."""
    if text is None:
        return None
    t = text.strip()
    auto = t.startswith("auto")
    if auto:
        t = t[4:].strip()
        if not t:
            return "auto"
    try:
        v = float(t)
    except ValueError:
        return t
    return AutoValue(v) if auto else v


def _material(e: ET.Element | None, where: str) -> Material | None:
    if e is None:
        return None
    kind = e.attrib.get("type", "bulk")
    try:
        rho = float(e.attrib["density"])
    except (KeyError, ValueError):
        raise OrkError(f"{where}: <material> without a numeric density attribute") from None
    if not (math.isfinite(rho) and rho >= 0):
        raise OrkError(f"{where}: <material> density {rho!r} is not a density")
    if kind not in ("bulk", "surface", "line"):
        raise OrkError(f"{where}: <material type={kind!r}> is not bulk, surface or line")
    return Material((e.text or "").strip(), kind, rho)


def _position(e: ET.Element, where: str) -> tuple[str, float]:
    pos = e.find("axialoffset")
    method = pos.attrib.get("method") if pos is not None else None
    if pos is None:
        pos = e.find("position")
        method = pos.attrib.get("type") if pos is not None else None
    if pos is None:
        return "top", 0.0
    v = _value(pos.text)
    if not isinstance(v, float) or not math.isfinite(v):
        raise OrkError(f"{where}: <{pos.tag}> is not a number: {pos.text!r}")
    if method not in ("top", "middle", "bottom", "absolute", "after"):
        raise OrkError(f"{where}: <{pos.tag}> method {method!r} is not top, middle, bottom, "
                       "absolute or after")
    return method, v


def _place(method: str, offset: float, length: float, parent: OrkComponent,
           previous_end: float) -> float:
    """The start station [m from the nose tip] of a component placed by OpenRocket's
    ``AxialMethod``: on its parent (top, middle, bottom), after its previous sibling (after),
    or from the rocket's nose tip (absolute)."""
    if method == "top":
        return parent.start + offset
    if method == "middle":
        return parent.start + 0.5 * (parent.length - length) + offset
    if method == "bottom":
        return parent.end - length + offset
    if method == "after":
        return previous_end + offset
    return offset  # absolute


def _component(e: ET.Element, start: float, parent: OrkComponent | None,
               previous_end: float) -> OrkComponent:
    kind = e.tag
    name = (e.findtext("name") or kind).strip()
    where = f"{kind} {name!r}"
    values = {c.tag: _value(c.text) for c in e if len(c) == 0 and c.tag not in ("name", "id")}
    length = values.get("length")
    if kind in FIN_KINDS:
        length = values.get("rootchord")
        if kind == "freeformfinset":
            pts = _fin_points(e, where)
            values["points"] = pts
            length = float(pts[:, 0].max() - pts[:, 0].min())
    if kind in ("railbutton",):
        length = values.get("outerdiameter", 0.0)
    if kind in ("parachute", "streamer", "shockcord", "masscomponent"):
        length = values.get("packedlength", values.get("length", 0.0))
    if not isinstance(length, float):
        length = 0.0 if kind in ("stage",) or length is None else length
    if not isinstance(length, float) or not (math.isfinite(length) and length >= 0):
        raise OrkError(f"{where}: <length> (or its root chord) is not a length: {length!r}")
    if parent is not None:
        method, off = _position(e, where)
        if kind in BODY_KINDS and parent.kind == "stage":
            # stacked nose to tail: OpenRocket 22 on writes "after" with an offset (a gap or
            # an overlap); absolute is from the nose tip
            if method not in ("after", "top", "absolute"):
                raise OrkError(f"{where}: a body component placed {method!r} on its stage; "
                               "expected after (stacked) or absolute")
            start = off if method == "absolute" else start + off
        else:
            start = _place(method, off, length, parent, previous_end)
    comp = OrkComponent(kind=kind, name=name, start=float(start), length=float(length),
                        values=values, material=_material(e.find("material"), where),
                        supported=kind in SUPPORTED)
    fillet = _material(e.find("filletmaterial"), f"{where} (fillet)")
    if fillet is not None:
        values["filletdensity"] = fillet.density
    _overrides(e, comp, where)
    return comp


def _overrides(e: ET.Element, comp: OrkComponent, where: str) -> None:
    """The mass and CG overrides of ``comp``; 15.03's one ``overridesubcomponents`` flag
    stands for both of 22.02's (``…mass`` and ``…cg``), as OpenRocket reads it."""
    om = e.find("overridemass")
    if om is not None:
        comp.override_mass = _checked(om.text, where, "overridemass")
    oc = e.find("overridecg")
    if oc is not None:
        comp.override_cg = _checked(oc.text, where, "overridecg")

    def flag(tag: str) -> bool | None:
        v = e.findtext(tag)
        return None if v is None else v.strip() == "true"

    legacy = flag("overridesubcomponents")
    mass, cg = flag("overridesubcomponentsmass"), flag("overridesubcomponentscg")
    comp.override_subcomponents = bool(mass if mass is not None else legacy)
    comp.override_subcomponents_cg = bool(cg if cg is not None else legacy)


def _checked(text, where, tag) -> float:
    v = _value(text)
    if not isinstance(v, float) or not math.isfinite(v):
        raise OrkError(f"{where}: <{tag}> is not a number: {text!r}")
    return v


def _fin_points(e: ET.Element, where: str) -> np.ndarray:
    fp = e.find("finpoints")
    if fp is None:
        raise OrkError(f"{where}: a free-form fin set without <finpoints>")
    pts = []
    for p in fp.findall("point"):
        try:
            pts.append((float(p.attrib["x"]), float(p.attrib["y"])))
        except (KeyError, ValueError):
            raise OrkError(f"{where}: <finpoints> <point> needs numeric x and y") from None
    if len(pts) < 3:
        raise OrkError(f"{where}: <finpoints> needs at least 3 points, got {len(pts)}")
    return np.asarray(pts)


def _children(e: ET.Element, parent: OrkComponent, motors: list) -> None:
    sub = e.find("subcomponents")
    cursor = parent.start
    previous_end = parent.start
    for c in (sub if sub is not None else []):
        comp = _component(c, cursor, parent, previous_end)
        if c.tag in BODY_KINDS and parent.kind == "stage":
            cursor = comp.end
        previous_end = comp.end
        parent.children.append(comp)
        mm = c.find("motormount")
        if mm is not None:
            motors.extend(_motors(mm, comp, (c.findtext("clusterconfiguration") or "single")
                                  .strip()))
        _children(c, comp, motors)
    if parent.kind == "stage":
        parent.length = cursor - parent.start


DEFAULT_RADIUS = 0.025  # m: OpenRocket's SymmetricComponent.DEFAULT_RADIUS


def _fore_key(c: OrkComponent) -> str | None:
    return {"bodytube": "radius", "transition": "foreradius"}.get(c.kind)


def _aft_key(c: OrkComponent) -> str:
    return "radius" if c.kind == "bodytube" else "aftradius"


def _resolve_auto_radii(body: list[OrkComponent]) -> None:
    """Give every automatic radius of the body the value OpenRocket resolves on loading
    (``BodyTube.getAutoOuterRadius``, ``Transition.getAutoForeRadius`` and
    ``getAutoAftRadius``): a body tube takes the aft radius of the nearest component ahead
    that states one, looking through automatic body tubes, else the fore radius of the
    nearest one behind, else 25 mm; a transition's (or nose cone's) automatic fore radius comes
    from ahead, its aft radius from behind."""

    def stated(v) -> bool:
        return isinstance(v, float) and not isinstance(v, AutoValue)

    def ahead(i: int) -> float | None:
        for c in reversed(body[:i]):
            v = c.values.get(_aft_key(c))
            if stated(v):
                return v
            if c.kind != "bodytube":  # a transition whose aft radius is automatic itself
                return None
        return None

    def behind(i: int) -> float | None:
        for c in body[i + 1:]:
            key = _fore_key(c)
            v = c.values.get(key) if key else None
            if stated(v):
                return v
            if c.kind != "bodytube":
                return None
        return None

    resolved = []
    for i, c in enumerate(body):
        if c.kind == "bodytube" and is_auto(c.values.get("radius")):
            r = ahead(i)
            resolved.append((c, "radius", r if r is not None else behind(i)))
        for key, look in (("foreradius", ahead), ("aftradius", behind)):
            if c.kind in ("transition", "nosecone") and is_auto(c.values.get(key)):
                resolved.append((c, key, look(i)))
    for c, key, r in resolved:
        c.values[key] = r if r is not None and r > 0 else DEFAULT_RADIUS


def _configurations(rocket: ET.Element) -> tuple[MotorConfiguration, ...]:
    out = []
    for mc in rocket.findall("motorconfiguration"):
        cid = mc.attrib.get("configid", "")
        name = (mc.findtext("name") or mc.attrib.get("name") or "").strip()
        out.append(MotorConfiguration(cid, name, mc.attrib.get("default") == "true"))
    return tuple(out)


def _motors(mm: ET.Element, mount: OrkComponent, cluster: str) -> list[MotorChoice]:
    out = []
    overhang = _value(mm.findtext("overhang")) or 0.0
    if not isinstance(overhang, float) or not math.isfinite(overhang):
        raise OrkError(f"motor mount of {mount.kind} {mount.name!r}: <overhang> is not a "
                       f"number: {mm.findtext('overhang')!r}")
    for m in mm.findall("motor"):
        where = f"motor of {mount.kind} {mount.name!r}"
        try:
            dia, length = float(m.findtext("diameter")), float(m.findtext("length"))
        except (TypeError, ValueError):
            raise OrkError(f"{where}: <diameter> and <length> must be numbers") from None
        if not (math.isfinite(dia) and dia > 0 and math.isfinite(length) and length > 0):
            raise OrkError(f"{where}: <diameter> and <length> must be > 0, got {dia!r}, "
                           f"{length!r}")
        delay = _value(m.findtext("delay"))
        out.append(MotorChoice(
            designation=(m.findtext("designation") or "").strip(),
            manufacturer=(m.findtext("manufacturer") or "").strip(), diameter=dia,
            length=length, delay=delay if isinstance(delay, float) else None,
            mount=f"{mount.kind} {mount.name!r}", aft_station=mount.end + float(overhang),
            config_id=m.attrib.get("configid", ""), cluster=cluster or "single",
            overhang=float(overhang)))
    return out


def _simulation(s: ET.Element, where: str) -> StoredSimulation:
    name = (s.findtext("name") or "simulation").strip()
    conditions = s.find("conditions")  # an element's truth value is its having children
    cond = ({c.tag: _value(c.text) for c in conditions if len(c) == 0}
            if conditions is not None else {})
    fd = s.find("flightdata")
    summary = {k: _value(v) for k, v in (fd.attrib.items() if fd is not None else [])}
    data, events = {}, {}
    br = fd.find("databranch") if fd is not None else None
    if br is not None:
        types = br.attrib.get("types", "").split(",")
        rows = []
        for k, dp in enumerate(br.findall("datapoint")):
            fields = (dp.text or "").split(",")
            if len(fields) != len(types):
                raise OrkError(f"{where} {name!r}: data point {k + 1} has {len(fields)} values "
                               f"for {len(types)} columns (a truncated file?)")
            try:
                rows.append([float(f) if f.strip() not in ("NaN", "") else math.nan
                             for f in fields])
            except ValueError:
                raise OrkError(f"{where} {name!r}: data point {k + 1} is not numeric") from None
        a = np.asarray(rows, dtype=float).reshape(-1, len(types))
        data = canonical_names({t: a[:, i] for i, t in enumerate(types)})
        for ev in br.findall("event"):
            t = _value(ev.attrib.get("time"))
            events.setdefault(ev.attrib.get("type", "?"), t)
    config = (s.findtext("conditions/configid") or "").strip()
    atm = s.find("conditions/atmosphere")
    if atm is not None:  # OpenRocket's ISA, or its ISA through a given site temperature/pressure
        cond["atmosphere"] = atm.attrib.get("model", "isa")
        for tag in ("basetemperature", "basepressure"):
            v = _value(atm.findtext(tag))
            if isinstance(v, float):
                cond[tag] = v
    levels, reference = [], "MSL"
    for w in s.findall("conditions/wind"):
        if w.attrib.get("model") != "multilevel":
            continue
        reference = w.attrib.get("altituderef", "MSL").upper()
        for lv in w.findall("windlevel"):
            try:
                levels.append(tuple(float(lv.attrib[k])
                                    for k in ("altitude", "speed", "direction")))
            except (KeyError, ValueError):
                raise OrkError(f"{where} {name!r}: a <windlevel> needs numeric altitude, speed "
                               "and direction") from None
    return StoredSimulation(name, cond, summary, data, events, config, tuple(sorted(levels)),
                            reference, s.attrib.get("status", ""))


def read_ork(path: str | Path) -> OrkDesign:
    """Read an OpenRocket design (module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.ork`` file: a zip holding the XML, or the bare XML.

    Returns
    -------
    OrkDesign
        The stages' components (stations [m from the nose tip], automatic body radii
        resolved), the motors, the motor configurations and the stored simulations.

    Raises
    ------
    OrkError
        An unreadable file, malformed XML, a format other than 1.x, no body components, or
        a bad component or simulation (named).
    """
    path = Path(path)
    raw = _text(path)
    try:
        root = ET.fromstring(raw)
    except ET.ParseError as exc:
        raise OrkError(f"{path}: not well-formed XML ({exc}; a truncated file?)") from None
    if root.tag != "openrocket":
        raise OrkError(f"{path}: root element <{root.tag}>, expected <openrocket>")
    version = root.attrib.get("version", "?")
    if not version.startswith("1."):
        raise OrkError(f"{path}: OpenRocket file format {version}, expected 1.x")
    rocket = root.find("rocket")
    if rocket is None:
        raise OrkError(f"{path}: no <rocket> element")
    stages, motors = [], []
    cursor = 0.0
    sub = rocket.find("subcomponents")
    for st in (sub if sub is not None else []):
        if st.tag != "stage":
            raise OrkError(f"{path}: <{st.tag}> directly under the rocket, expected <stage>")
        stage = OrkComponent("stage", (st.findtext("name") or "stage").strip(), cursor, 0.0,
                             {}, None)
        _overrides(st, stage, f"stage {stage.name!r}")
        _children(st, stage, motors)
        cursor = stage.end
        stages.append(stage)
    if not stages or not any(c.kind in BODY_KINDS for s in stages for c in s.children):
        raise OrkError(f"{path}: the design has no body components (nose cone, body tubes)")
    _resolve_auto_radii([c for s in stages for c in s.children if c.kind in BODY_KINDS])
    sims = tuple(_simulation(s, f"{path}: simulation")
                 for s in root.findall("simulations/simulation"))
    return OrkDesign(path=path, version=version, creator=root.attrib.get("creator", ""),
                     name=(rocket.findtext("name") or path.stem).strip(), stages=tuple(stages),
                     motors=tuple(motors), simulations=sims,
                     reference_type=(rocket.findtext("referencetype") or "maximum").strip(),
                     configurations=_configurations(rocket))


__all__ = ["ASSEMBLY_KINDS", "AutoValue", "BODY_KINDS", "DEFAULT_RADIUS", "FIN_KINDS",
           "INNER_KINDS", "Material", "MotorChoice", "MotorConfiguration", "OrkComponent",
           "OrkDesign", "OrkError", "SUPPORTED", "StoredSimulation", "is_auto", "read_ork"]
