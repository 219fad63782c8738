"""An OpenRocket design as a flexrocket case file: the vehicle's tables, the motor, the launch
and the drag of a stored simulation, and the list of what had to be approximated (written at
the top of the case file).

What the parametric vehicle holds exactly: nose cones (conical, tangent ogive, ellipsoid,
Haack), body tubes, conical transitions anywhere along the body (the last one aft a boat
tail), trapezoidal, elliptical and free-form fin sets. What is approximated, and said so:

- a transition of another profile than conical becomes the conical one;
- inner components (inner tubes, rings, bulkheads, mass components, recovery) become point
  masses at their CG, without their own inertia;
- the materials' elastic constants, which an ``.ork`` does not hold, come from their names
  (the density is the design's);
- the stored simulation's wind and turbulence are not applied.

Masses are checked, not assumed: the case's structure mass is made equal to OpenRocket's
component sum by a point mass at the difference's CG (said so when it is more than 0.5 %).
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..atomic import write_text_atomic
from ..casefile.vehicle import vehicle_from_dict
from ..casefile.writer import dumps_toml
from ..errors import ConfigError
from ..propulsion import read_thrust_curve
from .mass import component_masses, fin_planform, tube_fin_radii
from .reader import ASSEMBLY_KINDS, FIN_KINDS, OrkComponent, OrkDesign, OrkError, read_ork
from .recovery import recovery_devices
from .selection import select_flight
from .storedsim import descent_drift_direction, drag_table, motor_masses, thrust_curve

# Elastic constants by material name (an .ork gives the density only): E [Pa], ν.
ELASTIC_BY_NAME = (
    (("carbon",), 70e9, 0.3),
    (("fiberglass", "fibreglass", "g10", "fr4", "fr-4", "glass", "composite", "kompozit",
      "komposit", "compósito", "composito"), 20e9, 0.15),
    (("alumin",), 68.9e9, 0.33), (("steel",), 205e9, 0.29), (("titanium",), 114e9, 0.34),
    (("birch", "plywood"), 9e9, 0.3), (("balsa",), 3.0e9, 0.3), (("basswood",), 10e9, 0.3),
    (("phenolic",), 6e9, 0.3), (("cardboard", "paper", "kraft", "blue tube"), 3.0e9, 0.3),
    (("abs", "pla", "petg", "polystyrene", "plastic", "nylon", "polycarbonate"), 2.5e9, 0.35),
)
DEFAULT_ELASTIC = (3.0e9, 0.3)
CONVERTER_VERSION = "7"  # part of the on-the-fly conversion's cache key: bump on any change
# OpenRocket's ExternalComponent.Finish roughness heights [m]
FINISH_ROUGHNESS = {"rough": 500e-6, "unfinished": 150e-6, "normal": 60e-6, "smooth": 20e-6,
                    "finishpolished": 2e-6, "polished": 2e-6, "mirror": 0.0}
MIN_DENSITY = 10.0  # kg/m³
NOSE_SHAPES = {"conical": "conical", "ellipsoid": "elliptical", "haack": "haack"}


@dataclass
class Conversion:
    """The case as a TOML dict, its side files (name → text) and the approximation notes."""

    doc: dict
    files: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    recovery: list = field(default_factory=list)  # RecoveryDevice, for the recovery table
    flown: dict = field(default_factory=dict)  # configuration, motor, stored simulation


def _material(c: OrkComponent, notes: list) -> dict:
    if c.material is None or c.material.kind != "bulk":
        raise OrkError(f"{c.kind} {c.name!r}: needs a bulk material")
    name = c.material.name.lower()
    for keys, E, nu in ELASTIC_BY_NAME:
        if any(k in name for k in keys):
            note = (f"material {c.material.name!r}: its density is the design's; E = "
                    f"{E / 1e9:g} GPa, ν = {nu:g} taken from its name (an .ork has no elastic "
                    "constants)")
            break
    else:
        E, nu = DEFAULT_ELASTIC
        note = (f"material {c.material.name!r}: E and ν unknown, {E / 1e9:g} GPa and {nu:g} "
                "assumed")
    if note not in notes:
        notes.append(note)
    return {"E": float(E), "nu": float(nu), "rho": float(c.material.density)}


def _wall(c: OrkComponent, radius: float, notes: list) -> float:
    """The wall of a body component for the vehicle file, which needs a hollow shell: a filled
    (solid) part keeps 99.9 % of its radius as wall (its mass within 10⁻⁶), said so."""
    t = c.thickness(solid=radius)
    if t <= 0:
        raise OrkError(f"{c.kind} {c.name!r}: a wall of zero thickness; flexrocket's body is a "
                       "shell and needs a wall (give the part a thickness in OpenRocket)")
    if t >= radius:
        notes.append(f"{c.kind} {c.name!r}: solid (filled, or a wall as thick as its radius);"
                     " its wall is 99.9 % of its radius")
        return 0.999 * radius
    return t


def _nose(c: OrkComponent, notes: list) -> dict:
    shape = str(c.values.get("shape", "ogive"))
    p = c.number("shapeparameter", 1.0 if shape == "ogive" else 0.0)
    r = c.positive("aftradius")
    out = {"length": c.length, "wall_thickness": _wall(c, r, notes),
           "material": _material(c, notes), "base_radius": r}
    if shape == "ogive":
        out["shape"] = "tangent-ogive"
        if abs(p - 1.0) > 1e-9:
            notes.append(f"nose cone {c.name!r}: an ogive of parameter {p:g} is taken as the "
                         "tangent ogive")
    elif shape in NOSE_SHAPES:
        out["shape"] = NOSE_SHAPES[shape]
        if shape == "haack":
            out["shape_parameter"] = p
    else:
        out["shape"] = "tangent-ogive"
        notes.append(f"nose cone {c.name!r}: a {shape} nose (parameter {p:g}) is taken as the "
                     "tangent ogive of its length")
    return out


def _fin(c: OrkComponent, notes: list) -> dict:
    # an .ork writes its angles in degrees (OpenRocket's DocumentConfig: rotation, cant and
    # angleoffset are read × π/180); 22.02 on write the fins' roll as <angleoffset>
    roll = c.number("angleoffset", c.number("rotation", 0.0))
    out = {"count": c.fin_count(), "thickness": c.positive("thickness"),
           "position": c.start, "roll_offset": math.radians(roll),
           "material": _material(c, notes)}
    if c.kind == "trapezoidfinset":
        out.update(root_chord=c.length, tip_chord=c.number("tipchord"),
                   span=c.positive("height"), sweep=c.number("sweeplength"))
    elif c.kind == "ellipticalfinset":
        out.update(planform="elliptical", root_chord=c.length, span=c.positive("height"))
    else:
        out.update(planform="free-form", points=[[float(x), float(y)]
                                                 for x, y in c.values["points"]])
    cant = c.number("cant", 0.0)  # degrees
    if abs(cant) > 1e-12:
        notes.append(f"fin set {c.name!r}: its cant {cant:g}° is not modelled")
    return out


def _shape_mass(c: OrkComponent, p) -> float:
    """What the vehicle file's shape of ``c`` weighs at the design's density [kg]: a fin set
    is flat plates (OpenRocket's profile volume, tabs and fillets are not in the vehicle's
    fins); a body part its wall, as OpenRocket weighs it."""
    if c.kind in FIN_KINDS:
        area, _ = fin_planform(c)
        return c.fin_count() * c.material.density * area * c.positive("thickness")
    return p.shape_mass


def _matched_masses(shaped: list, parts: dict, masses: list, notes: list) -> None:
    """A body part or fin set keeps its shape and weighs what OpenRocket weighs it (its
    override, itself or from an assembly above it that overrides its subcomponents; a fin set's
    profile, tab and fillets): lighter than the vehicle's shape, its density is scaled down;
    heavier, the excess is a point mass at the part's CG (in both, the mass stays where the
    part is). A CG override's residual shift is left to the correction mass. A part weighing
    (nearly) nothing keeps ``MIN_DENSITY`` (a foam's): a massless stretch of beam would give
    the modal solution spurious modes."""
    for table, c in shaped:
        p = parts.get(id(c))
        shape = _shape_mass(c, p) if p is not None else 0.0
        if not shape > 0:
            continue
        scale = p.mass / shape
        if abs(scale - 1.0) < 1e-9:
            continue
        why = "its overridden mass" if c.override_mass is not None or p.mass == 0 else \
            "OpenRocket's mass for it"
        if scale > 1.0:
            masses.append({"name": f"{c.kind}-mass-{len(masses) + 1}", "station": p.cg,
                           "mass": p.mass - shape})
            notes.append(f"{c.kind} {c.name!r}: {why} {p.mass:g} kg is its shape's "
                         f"{shape:.4g} kg plus a point mass at {p.cg:.4f} m")
            continue
        mat = dict(table["material"])
        mat["rho"] = max(mat["rho"] * scale, MIN_DENSITY)
        table["material"] = mat
        notes.append(f"{c.kind} {c.name!r}: {why} {p.mass:g} kg kept by scaling its density "
                     f"to {mat['rho']:.4g} kg/m³"
                     + (" (the floor for a stiff part)" if mat["rho"] == MIN_DENSITY else ""))


def _body_radius(design: OrkDesign, station: float) -> float:
    """The airframe's outer radius [m] at ``station`` (its body tubes and transitions)."""
    for c in design.body:
        if c.start - 1e-12 <= station <= c.end + 1e-12 and c.kind != "nosecone":
            if c.kind == "bodytube":
                return c.positive("radius")
            r0, r1 = c.positive("foreradius"), c.positive("aftradius")
            return r0 + (r1 - r0) * (station - c.start) / max(c.length, 1e-12)
    return design.body[-1].number("radius", design.body[-1].number("aftradius", 0.0))


def protuberances(design: OrkDesign) -> list[dict]:
    """The ``[[aero.protuberance]]`` rows of the design's launch lugs, rail buttons and tube
    fins (their drag, and the tube fins' lift, in flexrocket's estimator; their mass is a
    point mass like any inner part's).

    Parameters
    ----------
    design : reader.OrkDesign
        The design.

    Returns
    -------
    list of dict
        One row per launch lug, rail button and tube-fin set (of positive size): ``kind``
        (``launch-lug``, ``rail-button``, ``tube-fins``), ``station`` [m from the nose tip],
        ``outer_diameter``, ``inner_diameter`` and ``length`` or ``height`` [m], ``count``.
    """
    out = []
    for c in design.components():
        n = int(c.number("instancecount", 1.0))
        if c.kind == "tubefinset" and c.length > 0:
            ro, ri = tube_fin_radii(c, _body_radius(design, c.start + c.length / 2))
            out.append({"kind": "tube-fins", "station": c.start, "outer_diameter": 2 * ro,
                        "inner_diameter": 2 * ri, "length": c.length,
                        "count": c.fin_count()})
        elif c.kind == "launchlug":
            ro = c.positive("radius")
            ri = max(ro - c.thickness(solid=ro), 0.0)
            if c.length > 0:
                out.append({"kind": "launch-lug", "station": c.start, "outer_diameter": 2 * ro,
                            "inner_diameter": 2 * ri, "length": c.length, "count": n})
        elif c.kind == "railbutton":
            od, di = c.number("outerdiameter", 0.0), c.number("innerdiameter", 0.0)
            h = c.number("height", 0.0)
            waist = max(h - c.number("flangeheight", 0.0) - c.number("baseheight", 0.0), 0.0)
            if od > 0 and h > 0 and di < od:
                out.append({"kind": "rail-button", "station": c.start + 0.5 * od,
                            "outer_diameter": od, "inner_diameter": di, "height": h,
                            "inner_height": waist, "count": n})
    return out


def _recovery_row(r, motor) -> dict | None:
    """The ``[[recovery]]`` row of an OpenRocket device: its event as flexrocket's trigger
    (OpenRocket's DeployEvent: apogee; altitude, on the way down; ejection, the motor's
    ejection charge, its delay after burnout; burnout; launch), its delay as the lag."""
    row = {"name": r.name, "kind": r.kind, "cd_s": r.drag_area, "lag": r.delay}
    if not r.drag_area > 0:
        return None
    if r.event == "apogee":
        row["trigger"] = "apogee"
    elif r.event == "altitude":
        row.update(trigger="altitude", altitude=r.altitude)
    elif r.event in ("ejection", "burnout", "launch"):
        delay = (motor.delay or 0.0) if r.event == "ejection" else 0.0
        row.update(trigger="time", after="liftoff" if r.event == "launch" else "burnout",
                   delay=delay)
    else:
        return None
    if r.event == "altitude" and not r.altitude > 0:
        return None
    return row


def refuse_unsupported(design: OrkDesign) -> None:
    """Raise, in one line naming the component, for what flexrocket cannot fly honestly: more
    than one stage, pods and parallel boosters.

    Parameters
    ----------
    design : reader.OrkDesign
        The design.

    Raises
    ------
    OrkError
        More than one stage, or a pod set, parallel stage or booster set.
    """
    if len(design.stages) > 1:
        names = ", ".join(repr(s.name) for s in design.stages)
        raise OrkError(f"{design.path}: {len(design.stages)} stages ({names}); flexrocket flies "
                       "a single stage (staging is not modelled)")
    for c in design.components():
        if c.kind in ASSEMBLY_KINDS:
            raise OrkError(f"{design.path}: {c.kind} {c.name!r}: pods and parallel boosters are "
                           "not modelled")


def _complete_motor(motor: dict, motor_file: str, sim, structure_mass: float, label: str,
                    notes: list) -> None:
    """Give ``motor`` the masses ``motor_file`` lacks (a CSV curve holds none) from the stored
    simulation, or refuse now rather than at ``fly``."""
    try:
        curve = read_thrust_curve(motor_file)
    except ConfigError as exc:
        raise OrkError(f"--motor: {exc}") from None
    if np.isfinite(curve.loaded_mass) and np.isfinite(curve.propellant_mass):
        return
    if sim is None:
        raise OrkError(f"--motor {motor_file}: the file gives no motor masses and the design "
                       f"stores no simulation of {label} to take them from: give an .eng "
                       "file (it holds them) or set loaded_mass and propellant_mass in [motor]")
    loaded, empty = motor_masses(sim, structure_mass)
    motor.update({"loaded_mass": loaded, "propellant_mass": loaded - empty})
    notes.append(f"motor masses ({loaded:g} kg loaded, {loaded - empty:g} kg propellant) from "
                 f"the stored simulation {sim.name!r}; the thrust from {motor_file}")


def design_to_case(design: OrkDesign, *, simulation: int | None = None,
                   config: str | None = None, motor_file: str | None = None) -> Conversion:
    """The case of ``design`` (module docstring), flown in motor configuration ``config`` (id
    or name; default: the design's default) with its stored simulation's thrust and drag
    (``simulation``: a stored simulation by index instead), unless ``motor_file`` (an
    ``.eng`` or CSV path) gives the thrust.

    Parameters
    ----------
    design : reader.OrkDesign
        The design.
    simulation : int, optional
        The stored simulation by index (`selection.select_flight`); None: the chosen
        configuration's.
    config : str, optional
        The motor configuration's id or name; None: the design's default.
    motor_file : str, optional
        A thrust curve file, written into ``[motor] file`` as given; None: the stored
        simulation's thrust and motor masses.

    Returns
    -------
    Conversion
        The case's TOML dict (SI), its side files (``thrust.csv``, ``drag.csv``,
        ``wind.csv``), the approximation notes, the recovery devices and what was flown.

    Raises
    ------
    OrkError
        An unsupported design (`refuse_unsupported`), a body or fin set flexrocket cannot
        model, no motor, or no thrust curve (no stored simulation and no ``motor_file``).
    """
    refuse_unsupported(design)
    notes: list[str] = []
    files: dict[str, str] = {}
    doc: dict = {"vehicle": {"name": design.name}}
    shaped = _body_tables(design, doc, notes)
    m_ork, length = _structure_tables(design, doc, shaped, notes)
    # motor, launch, drag from the stored simulation of the chosen configuration
    flight = select_flight(design, config=config, simulation=simulation)
    doc["motor"] = _motor_table(design, flight, motor_file, m_ork, length, files, notes)
    _estimator_keys(design, doc, notes)
    if flight.simulation is not None:
        _launch_tables(flight.simulation, doc, files, notes)
    recovery = _recovery_tables(design, flight.motor, doc, notes)
    conf, sim = flight.configuration, flight.simulation
    flown = {"configuration": conf.name if conf else "", "configuration_id":
             conf.config_id if conf else "", "motor": flight.motor.designation,
             "simulation": sim.name if sim else None}
    return Conversion(doc, files, notes, recovery, flown)


def _body_tables(design: OrkDesign, doc: dict, notes: list) -> list:
    """``[nose]``, ``[[body]]`` and ``[boattail]`` of the design's body components; returns the
    (table, component) pairs whose mass is their shape's."""
    body = design.body
    if not body or body[0].kind != "nosecone":
        raise OrkError(f"{design.path}: the first body component must be a nose cone")
    doc["nose"] = _nose(body[0], notes)
    shaped = [(doc["nose"], body[0])]
    sections, boattail = [], None
    for i, c in enumerate(body[1:], start=1):
        if not c.length > 0:
            notes.append(f"{c.kind} {c.name!r}: of zero length, left out (a step in radius "
                         "stays a step)")
            continue
        if c.kind == "bodytube":
            r = c.positive("radius")
            sections.append({"name": f"{c.name} {i}", "length": c.length,
                             "outer_diameter": 2 * r, "wall_thickness": _wall(c, r, notes),
                             "material": _material(c, notes)})
            shaped.append((sections[-1], c))
        elif c.kind == "transition":
            r0, r1 = c.positive("foreradius"), c.positive("aftradius")
            if i == len(body) - 1 and r1 < r0 and sections:
                boattail = {"length": c.length, "aft_diameter": 2 * r1,
                            "wall_thickness": _wall(c, r1, notes),
                            "material": _material(c, notes)}
                shaped.append((boattail, c))
                continue
            sections.append({"name": f"{c.name} {i}", "length": c.length,
                             "outer_diameter": 2 * r0, "aft_diameter": 2 * r1,
                             "wall_thickness": _wall(c, min(r0, r1), notes),
                             "material": _material(c, notes)})
            shaped.append((sections[-1], c))
            shape = str(c.values.get("shape", "conical"))
            if shape != "conical":
                notes.append(f"transition {c.name!r}: its {shape} profile is taken as conical")
        else:
            raise OrkError(f"{c.kind} {c.name!r}: a body component flexrocket does not model")
    if not sections:
        raise OrkError(f"{design.path}: the design has no body tube after its nose cone")
    doc["body"] = sections
    if boattail is not None:
        doc["boattail"] = boattail
    return shaped


def _structure_tables(design: OrkDesign, doc: dict, shaped: list, notes: list
                      ) -> tuple[float, float]:
    """``[[fins]]`` and ``[[point_mass]]``: the fin sets, the inner components as point masses,
    the parts brought to OpenRocket's masses, and a correction mass that keeps OpenRocket's
    total and CG; returns (OpenRocket's structure mass [kg], the vehicle's length [m])."""
    fins, masses = [], []
    ork_parts = component_masses(design)
    for cm in ork_parts:
        c = cm.component
        if c.kind in FIN_KINDS:
            overhang = c.end - design.length
            if overhang > 1e-6:
                raise OrkError(f"{c.kind} {c.name!r}: its root chord ends {overhang * 1e3:.1f} mm "
                               "aft of the airframe; flexrocket roots its fins on the body "
                               "(shorten the root or move the fins forward)")
            fins.append(_fin(c, notes))
            shaped.append((fins[-1], c))
        elif c.kind not in ("nosecone", "bodytube", "transition"):
            if cm.mass > 0:
                masses.append({"name": f"{c.kind}-{len(masses) + 1}", "station": cm.cg,
                               "mass": cm.mass})
                if cm.cg > design.length + 1e-9:
                    notes.append(f"{c.kind} {c.name!r}: its CG lies {cm.cg - design.length:.3f}"
                                 " m aft of the airframe, where OpenRocket places it; carried "
                                 "rigidly by the aft end")
        if cm.note:
            notes.append(f"{c.kind} {c.name!r}: {cm.note} (honoured)")
    _matched_masses(shaped, {id(p.component): p for p in ork_parts}, masses, notes)
    if masses:
        notes.append(f"{len(masses)} inner component(s) (mass components, tubes, rings, "
                     "recovery) are point masses at their CG, without their own inertia")
    if fins:
        doc["fins"] = fins
    for u in design.unsupported():
        notes.append(f"{u}: not modelled (listed, not dropped silently)")
    # the structure's mass: OpenRocket's component sum, kept by a correction point mass
    m_ork = sum(p.mass for p in ork_parts)
    s_ork = sum(p.mass * p.cg for p in ork_parts)
    for pm in masses:
        if pm["station"] > design.length + 1e-9:
            pm["off_body"] = True
    try:
        probe = vehicle_from_dict({**doc, "point_mass": masses} if masses else doc,
                                  source=str(design.path))
    except ConfigError as exc:
        raise OrkError(f"the design does not make a valid vehicle: {exc}") from None
    from ..geometry import mass_properties

    mp = mass_properties(probe)
    dm, ds = m_ork - mp.mass, s_ork - mp.mass * mp.cg_station
    if abs(dm) > 1e-6 * m_ork:
        station = min(max(ds / dm, 0.0), probe.length) if abs(dm) > 1e-12 else probe.length / 2
        if dm > 0:
            masses.append({"name": "ork-mass-correction", "station": station, "mass": dm})
            if abs(dm) > 5e-3 * m_ork:
                notes.append(f"a point mass of {dm * 1e3:.1f} g at {station:.3f} m brings the "
                             f"structure to OpenRocket's {m_ork:.4f} kg (the approximated "
                             "shapes above weigh less)")
        else:
            notes.append(f"the approximated shapes weigh {-dm * 1e3:.1f} g more than "
                         f"OpenRocket's components ({m_ork:.4f} kg)")
    if masses:
        doc["point_mass"] = masses
    return m_ork, probe.length


def _motor_table(design: OrkDesign, flight, motor_file: str | None, m_ork: float,
                 length: float, files: dict, notes: list) -> dict:
    """``[motor]``: the chosen configuration's motor, its curve and masses from the stored
    simulation (or ``motor_file``)."""
    mot, sim = flight.motor, flight.simulation
    motor = {"position": mot.aft_station, "length": mot.length, "diameter": mot.diameter}
    if mot.overhang > 0:
        notes.append(f"motor {mot.designation}: overhangs its mount by {mot.overhang * 1e3:.1f}"
                     f" mm (nozzle at {mot.aft_station:.4f} m, the airframe ends at "
                     f"{length:.4f} m); its masses where they are, thrust at the nozzle")
    if motor_file is not None:
        motor["file"] = motor_file
        _complete_motor(motor, motor_file, sim, m_ork, flight.label, notes)
    else:
        if sim is None:
            raise OrkError(f"{design.path}: the design names its motor ({mot.designation}, "
                           f"{flight.label}) but holds no curve and no stored simulation of "
                           "it: give --motor FILE.eng (or --config for a configuration with "
                           "a stored simulation)")
        t, f = thrust_curve(sim)
        loaded, empty = motor_masses(sim, m_ork)
        files["thrust.csv"] = _csv(["time_s", "thrust_n"], np.column_stack([t, f]))
        motor.update({"thrust": "thrust.csv", "loaded_mass": loaded,
                      "propellant_mass": loaded - empty})
        notes.append(f"motor {mot.manufacturer} {mot.designation} ({flight.label}): its "
                     f"thrust curve and masses are the stored simulation {sim.name!r}'s")
        if sim.status == "outdated":
            notes.append(f"the stored simulation {sim.name!r} is outdated (OpenRocket: the "
                         "design changed after it ran); its thrust, motor masses and drag are "
                         "used as stored")
    return motor


def _estimator_keys(design: OrkDesign, doc: dict, notes: list) -> None:
    """``[aero]`` keys for flexrocket's estimator: the finish's roughness, the protuberances,
    the fins' profile."""
    finishes = {str(c.values["finish"]) for c in design.components() if "finish" in c.values}
    if finishes:
        rough = max(FINISH_ROUGHNESS.get(f, FINISH_ROUGHNESS["normal"]) for f in finishes)
        doc.setdefault("aero", {})["roughness"] = rough
        notes.append(f"surface finish ({', '.join(sorted(finishes))}): the estimator's roughness "
                     f"{rough * 1e6:g} µm, OpenRocket's height for it (the roughest finish "
                     "for every surface)")
    bumps = protuberances(design)
    if bumps:
        doc.setdefault("aero", {})["protuberance"] = bumps
        notes.append(f"{len(bumps)} launch lug / rail button / tube-fin set(s): their drag in "
                     "the estimator (OpenRocket's TubeCalc, RailButtonCalc, TubeFinSetCalc), when "
                     "the stored drag is not used")
        if any(b["kind"] == "tube-fins" for b in bumps):
            notes.append("tube fins: their lift (OpenRocket's ring-wing C_Nα, its cp) is part of "
                         "the body's aerodynamic component; structurally they are point masses "
                         "on the body (no elastic tubes)")
    sections_of_fins = {str(c.values.get("crosssection", "square")) for c in design.components()
                        if c.kind in FIN_KINDS}
    if sections_of_fins:
        profile = sorted(sections_of_fins)[0]
        profile = profile if profile in ("square", "rounded", "airfoil") else "rounded"
        doc.setdefault("aero", {})["fin_profile"] = profile
        if len(sections_of_fins) > 1:
            kinds = ", ".join(sorted(sections_of_fins))
            notes.append(f"the fin sets' cross-sections differ ({kinds}); the estimator takes "
                         f"{profile!r} for all")


def _launch_tables(sim, doc: dict, files: dict, notes: list) -> None:
    """``[launch]``, the stored drag (``[aero] drag``) and ``[wind]`` of a stored
    simulation."""
    c = sim.conditions
    doc["launch"] = {"rail_length": float(c.get("launchrodlength") or 1.0),
                     "elevation": math.radians(90.0 - float(c.get("launchrodangle") or 0.0)),
                     "azimuth": math.radians(float(c.get("launchroddirection") or 90.0)),
                     "site_altitude": float(c.get("launchaltitude") or 0.0)}
    for key, tag in (("latitude", "launchlatitude"), ("longitude", "launchlongitude")):
        if isinstance(c.get(tag), float):
            doc["launch"][key] = float(c[tag])
    if doc["launch"]["elevation"] >= math.pi / 2:
        doc["launch"]["elevation"] = math.pi / 2
    # the tables reach past the fastest stored Mach (a Mach 5 design must not fly out of
    # them): at least the default 4, else 1.25 × the stored maximum
    flown = float(np.nanmax(sim.data["Mach number"]))
    top = max(4.0, math.ceil(1.25 * flown * 2.0) / 2.0)
    if top > 4.0:
        doc.setdefault("aero", {})["mach_max"] = top
    dt = drag_table(sim, mach_max=top)
    files["drag.csv"] = _csv(["mach", "ca_power_off", "ca_power_on"],
                             np.column_stack([dt.mach, dt.cd_power_off, dt.cd_power_on]))
    doc.setdefault("aero", {})["drag"] = "drag.csv"
    notes.append(f"drag: C_D over Mach from the stored simulation {sim.name!r} (power on "
                 "while the motor burns, off after), on OpenRocket's reference area; held "
                 f"flat beyond the Mach {float(np.nanmax(sim.data['Mach number'])):.3g} it "
                 "flew")
    if c.get("atmosphere") == "extendedisa":
        notes.append(f"atmosphere: the stored simulation's ISA through "
                     f"{c.get('basetemperature', float('nan')):g} K and "
                     f"{c.get('basepressure', float('nan')):g} Pa is not applied; the "
                     "standard atmosphere is flown (a warmer day is thinner air: a higher "
                     "apogee, a faster descent)")
    wind = float(c.get("windaverage") or 0.0)
    if c.get("windmodeltype") == "multilevel" and sim.wind_levels:
        lv = np.asarray(sim.wind_levels, dtype=float)
        height = lv[:, 0] - (doc["launch"]["site_altitude"]
                             if sim.wind_reference == "MSL" else 0.0)
        files["wind.csv"] = _csv(["height_m", "speed_mps", "direction_deg"],
                                 np.column_stack([height, lv[:, 1], np.degrees(lv[:, 2])]))
        doc["wind"] = {"profile": "table", "table": "wind.csv"}
        notes.append(f"wind: the stored simulation's {len(lv)} wind levels (heights above "
                     "the site), linear between them; their turbulence is not applied")
    elif wind > 0:
        # OpenRocket's direction is where the wind blows from [rad from north]. 15.03
        # stores none (it is a preference of the user who ran it): read it off the stored
        # flight's drift under its parachutes, else take the launch direction (15.03
        # launched into the wind by default)
        direction, whence = c.get("winddirection"), "as stored"
        if not isinstance(direction, float):
            direction = descent_drift_direction(sim, wind)
            whence = "from the stored flight's drift on its descent (the file stores no " \
                     "wind direction)"
            if direction is None:
                direction = doc["launch"]["azimuth"]
                whence = "the launch direction (the file stores no wind direction; " \
                         "15.03 launched into the wind)"
        doc["wind"] = {"profile": "constant", "speed": wind, "direction": float(direction)}
        notes.append(f"wind: the stored simulation's mean wind, {wind:g} m/s from "
                     f"{math.degrees(direction):.0f}° ({whence}), constant with height; "
                     f"its turbulence ({c.get('windturbulence')}) is not applied")


def _recovery_tables(design: OrkDesign, mot, doc: dict, notes: list) -> list:
    """``[[recovery]]`` of the design's parachutes and streamers; returns its devices."""
    recovery = recovery_devices(design)
    rows, seen = [], {}
    for r in recovery:
        row = _recovery_row(r, mot)
        if row is not None:  # names must differ in the case file
            seen[r.name] = seen.get(r.name, 0) + 1
            if seen[r.name] > 1:
                row["name"] = f"{r.name} #{seen[r.name]}"
        said = (f"recovery: {r.kind} {r.name!r}, C_D·S {r.drag_area:.4g} m² (C_D {r.cd:g}), "
                f"deploys at {r.event}" + (f" {r.altitude:g} m" if r.event == "altitude" else "")
                + (f" + {r.delay:g} s" if r.delay else ""))
        if row is None:
            why = "no drag area" if not r.drag_area > 0 else \
                f"OpenRocket's {r.event!r} event has no counterpart"
            notes.append(f"{said}: not flown ({why})")
        else:
            rows.append(row)
            notes.append(f"{said}; flown in the descent (a point mass on its devices)")
    if rows:
        doc["recovery"] = rows
    return recovery


def _csv(header: list[str], rows: np.ndarray) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([repr(float(x)) for x in r])
    return buf.getvalue()


def _path_from(directory: Path, file: str) -> str:
    """``file`` (absolute, or relative to the working directory) as a file in ``directory``
    names it (a case file's relative paths are read from its directory): relative to
    ``directory``, with ``/``; absolute as given, or when no relative path leads there
    (another drive)."""
    if Path(file).is_absolute():
        return file
    where = Path(file).resolve()
    try:
        return Path(os.path.relpath(where, directory.resolve())).as_posix()
    except ValueError:  # Windows: another drive
        return str(where)


def import_ork(path: str | Path, out: str | Path | None = None, *,
               motor_file: str | None = None, simulation: int | None = None,
               config: str | None = None) -> tuple[Path, Conversion]:
    """Convert ``path`` and write the case (default: ``<name>.toml`` beside the design) and its
    side files; returns the case path and the conversion.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.ork`` file.
    out : str or pathlib.Path, optional
        The case file to write; None: ``path`` with the suffix ``.toml``. The side files go
        beside it as ``<stem>_thrust.csv``, ``<stem>_drag.csv``, ``<stem>_wind.csv``.
    motor_file : str, optional
        A thrust curve file instead of the stored simulation's (`design_to_case`): absolute,
        or relative to the working directory; the case names it from its own directory.
    simulation : int, optional
        The stored simulation by index.
    config : str, optional
        The motor configuration's id or name.

    Returns
    -------
    case_path : pathlib.Path
        The case file written (its header lists the approximations).
    conversion : Conversion
        The conversion, its ``doc`` naming the side files as written.

    Raises
    ------
    OrkError
        The design cannot be read or converted.
    """
    design = read_ork(path)
    conv = design_to_case(design, simulation=simulation, config=config, motor_file=motor_file)
    target = Path(out) if out is not None else Path(path).with_suffix(".toml")
    stem = target.stem
    renamed = {}
    for name, text in conv.files.items():
        fname = f"{stem}_{name}"
        write_text_atomic(target.parent / fname, text)
        renamed[name] = fname
    if "motor" in conv.doc and conv.doc["motor"].get("thrust") in renamed:
        conv.doc["motor"]["thrust"] = renamed[conv.doc["motor"]["thrust"]]
    if "aero" in conv.doc and conv.doc["aero"].get("drag") in renamed:
        conv.doc["aero"]["drag"] = renamed[conv.doc["aero"]["drag"]]
    if "wind" in conv.doc and conv.doc["wind"].get("table") in renamed:
        conv.doc["wind"]["table"] = renamed[conv.doc["wind"]["table"]]
    if motor_file is not None:  # the case reads [motor] file from its own directory
        conv.doc["motor"]["file"] = _path_from(target.parent, motor_file)
    head = [f"# flexrocket case converted from {Path(path).name} ({design.creator}, file "
            f"format {design.version}) by flexrocket import-ork.", "# SI units throughout. "
            "What was approximated:"] + [f"#   - {n}" for n in conv.notes] + [""]
    write_text_atomic(target, "\n".join(head) + "\n" + dumps_toml(conv.doc))
    return target, conv


__all__ = ["CONVERTER_VERSION", "Conversion", "DEFAULT_ELASTIC", "ELASTIC_BY_NAME",
           "FINISH_ROUGHNESS", "MIN_DENSITY", "NOSE_SHAPES", "design_to_case", "import_ork",
           "protuberances", "refuse_unsupported"]
