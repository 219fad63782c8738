"""Mass and CG of an OpenRocket design's components, by OpenRocket's own idealizations (shells
of revolution of the component's wall, flat fin plates, annular inner tubes and rings, point
masses; Niskanen, *OpenRocket technical documentation*, 2013, ch. 5), with the design's
overridden masses and CGs honoured.

The shapes of nose cones and transitions are OpenRocket's ``Transition.Shape`` radius laws
(conical, ogive with its parameter, ellipsoid, power, parabolic, Haack); walls are ``thickness``
thick, radially.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from ..planform import Planform
from .reader import FIN_KINDS, OrkComponent, OrkDesign, OrkError, is_auto


@dataclass(frozen=True)
class ComponentMass:
    """One component's own mass [kg] and CG [m from the nose tip], and a note when the design
    overrode either."""

    component: OrkComponent
    mass: float
    cg: float
    note: str = ""
    shape_mass: float = math.nan  # kg: the component's own mass from its shape, before overrides


def shape_radius(shape: str, x: np.ndarray, length: float, radius: float,
                 param: float) -> np.ndarray:
    """OpenRocket's radius law r(x) of a nose of ``length`` and base ``radius`` [m].

    Parameters
    ----------
    shape : str
        ``conical``, ``ogive``, ``ellipsoid``, ``power``, ``parabolic`` or ``haack``.
    x : ndarray
        Distances from the tip [m], within [0, ``length``].
    length : float
        The nose's (or the transition's) length [m].
    radius : float
        The radius at ``x = length`` [m].
    param : float
        The shape parameter: the ogive's (0 conical … 1 tangent), the power's exponent, the
        parabola's K, the Haack series' C; unused by conical and ellipsoid.

    Returns
    -------
    ndarray
        The outer radius r(x) [m], the shape of ``x``.

    Raises
    ------
    OrkError
        An unknown shape.
    """
    y = np.clip(x / length, 0.0, 1.0)
    if shape == "conical":
        return radius * y
    if shape == "ogive":
        if param < 1e-3:
            return radius * y
        R = math.sqrt((length**2 + radius**2) * (((2 - param) * length) ** 2
                      + (param * radius) ** 2) / (4 * (param * radius) ** 2))
        L = length / param
        y0 = math.sqrt(R * R - L * L)
        return np.sqrt(np.maximum(R * R - (L - x) ** 2, 0.0)) - y0
    if shape == "ellipsoid":
        return radius * np.sqrt(np.maximum(2 * y - y * y, 0.0))
    if shape == "power":
        return radius * y ** max(param, 1e-9)
    if shape == "parabolic":
        return radius * (2 * y - param * y * y) / (2 - param)
    if shape == "haack":
        th = np.arccos(1 - 2 * y)
        return radius * np.sqrt(np.maximum((th - np.sin(2 * th) / 2
                                            + param * np.sin(th) ** 3) / math.pi, 0.0))
    raise OrkError(f"unknown nose/transition shape {shape!r}")


def _shell(r_out: np.ndarray, x: np.ndarray, t: float) -> tuple[float, float]:
    """Volume [m³] and centroid (along x) of a wall of thickness t inside r_out(x)."""
    a = math.pi * (r_out**2 - np.maximum(r_out - t, 0.0) ** 2)
    v = float(np.trapezoid(a, x))
    return v, float(np.trapezoid(a * x, x) / v) if v > 0 else float(x.mean())


def _rho(c: OrkComponent, kind: str = "bulk") -> float:
    if c.material is None:
        raise OrkError(f"{c.kind} {c.name!r}: no <material>")
    if c.material.kind != kind:
        raise OrkError(f"{c.kind} {c.name!r}: a {c.material.kind} material where a {kind} one "
                       "is expected")
    return c.material.density


def _shoulders(c: OrkComponent, end: str, at: float, sign: float) -> tuple[float, float]:
    L = c.number(f"{end}shoulderlength", 0.0)
    if L <= 0:
        return 0.0, at
    r, t = c.number(f"{end}shoulderradius", 0.0), c.number(f"{end}shoulderthickness", 0.0)
    m = _rho(c) * math.pi * (r * r - max(r - t, 0.0) ** 2) * L
    return m, at + sign * L / 2


def _symmetric(c: OrkComponent, r0: float, r1: float, shape: str, param: float,
               flipped: bool = False) -> tuple[float, float]:
    L, t = c.length, c.thickness()
    if not L > 0:  # a zero-length transition (a step): no wall, no mass
        return 0.0, c.start
    x = np.linspace(0.0, L, 4001)
    if shape == "conical" or r0 == r1:
        r = r0 + (r1 - r0) * x / L
    else:  # the shape's law over the radius difference (OpenRocket's Transition)
        grow = r1 > r0
        law = shape_radius(shape, x if grow else L - x, L, abs(r1 - r0), param)
        r = min(r0, r1) + law
    if flipped:
        r = r[::-1]
    v, xc = _shell(r, x, t)
    m = _rho(c) * v
    ms = [(m, c.start + xc)]
    for end, at, sign in (("fore", c.start, -1.0), ("aft", c.end, 1.0)):
        ms.append(_shoulders(c, end, at, sign))
    mt = sum(mi for mi, _ in ms)
    return mt, sum(mi * xi for mi, xi in ms) / mt if mt > 0 else c.start + L / 2


def fin_planform(c: OrkComponent) -> tuple[float, float]:
    """Area [m²] of one fin and its centroid's distance aft of the root leading edge [m]:
    `planform.Planform`'s integrals for trapezoids and ellipses, Green's theorem on the outline
    of a free-form fin (any simple polygon, so that every design can be weighed).

    Parameters
    ----------
    c : reader.OrkComponent
        A fin set: ``trapezoidfinset`` (``rootchord``, ``height``, ``tipchord``,
        ``sweeplength``), ``ellipticalfinset`` or ``freeformfinset`` (its ``points``).

    Returns
    -------
    area : float
        One fin's planform area [m²].
    centroid : float
        Its centroid's distance aft of the root leading edge [m].

    Raises
    ------
    OrkError
        A missing or non-positive dimension, or free-form points enclosing no area.
    """
    if c.kind in ("trapezoidfinset", "ellipticalfinset"):
        cr, s = c.positive("rootchord"), c.positive("height")
        shape = (Planform("trapezoid", cr, s, c.number("tipchord"), c.number("sweeplength"))
                 if c.kind == "trapezoidfinset" else Planform("elliptical", cr, s))
        g = shape.integrals(0.0)
        return g.area, g.centroid_x
    p = c.values["points"]
    x, y = p[:, 0] - p[:, 0].min(), p[:, 1]
    xs, ys = np.roll(x, -1), np.roll(y, -1)
    cross = x * ys - xs * y
    a2 = cross.sum()
    if abs(a2) < 1e-15:
        raise OrkError(f"{c.kind} {c.name!r}: the fin points enclose no area")
    return abs(a2) / 2, float(((x + xs) * cross).sum() / (3 * a2))


def _sibling_tube_radius(c: OrkComponent, siblings: list[OrkComponent]) -> float:
    """A centering ring's automatic inner radius (OpenRocket's ``CenteringRing``): the largest
    outer radius of the inner tubes beside it that it overlaps along the axis, else 0."""
    r = 0.0
    for s in siblings:
        if s.kind == "innertube" and s.end >= c.start and s.start <= c.end:
            ro = s.values.get("outerradius")
            if isinstance(ro, float):
                r = max(r, ro)
    return r


def tube_fin_radii(c: OrkComponent, body_radius: float) -> tuple[float, float]:
    """(outer, inner) radius [m] of a tube-fin set's tubes; an automatic outer radius is
    OpenRocket's (``TubeFinSet.getOuterRadius``): the body's for one or two tubes, else the
    radius at which neighbours touch, R sin(π/n)/(1 − sin(π/n)).

    Parameters
    ----------
    c : reader.OrkComponent
        The ``tubefinset``: its ``radius``, ``thickness`` and fin count.
    body_radius : float
        The outer radius R of the body tube it is mounted on [m].

    Returns
    -------
    outer, inner : float
        The tubes' outer and inner radius [m] (inner 0 for a ``filled`` wall).
    """
    r = c.values.get("radius")
    if not isinstance(r, float) or is_auto(r):
        n = c.fin_count()
        s = math.sin(math.pi / n)
        r = body_radius if n < 3 else body_radius * s / (1.0 - s)
    return r, max(r - c.thickness(solid=r), 0.0)


# OpenRocket's FinSet.CrossSection: the volume of a profiled fin relative to a flat plate
RELATIVE_VOLUME = {"square": 1.0, "rounded": 0.99, "airfoil": 0.85}


def fillet_area(fillet_radius: float, body_radius: float) -> float:
    """Cross-section [m²] of the two concave fillets (one each side) of a fin root on a body
    of ``body_radius``, OpenRocket's ``FinSet.calculateFilletCrossSection``: the triangle of
    the body's centre, the fillet's centre and its tangent point on the fin, less the fillet's
    and the body's sectors in it.

    Parameters
    ----------
    fillet_radius : float
        The fillet's radius [m].
    body_radius : float
        The body's outer radius at the fin root [m].

    Returns
    -------
    float
        The cross-section of both fillets [m²], 0 when either radius is not > 0.
    """
    if not fillet_radius > 0 or not body_radius > 0:
        return 0.0
    hyp = fillet_radius + body_radius
    inner, outer = math.asin(fillet_radius / hyp), math.acos(fillet_radius / hyp)
    one = (math.tan(outer) * fillet_radius**2 / 2 - outer * fillet_radius**2 / 2
           - inner * body_radius**2 / 2)
    return 2.0 * max(one, 0.0)


def _fin_set(c: OrkComponent, body_radius: float) -> tuple[float, float]:
    """Mass and CG of a fin set as OpenRocket weighs it (``FinSet.calculateCM``): each fin's
    planform × thickness × its cross-section's relative volume, its tab, and its root fillets
    (their own material) along the root chord; the tab and fillets at mid root chord."""
    area, xc = fin_planform(c)
    n = c.fin_count()
    t = c.positive("thickness")
    rho = _rho(c)
    rel = RELATIVE_VOLUME.get(str(c.values.get("crosssection", "square")), 1.0)
    fins = n * rho * area * t * rel
    tab = n * rho * c.number("tabheight", 0.0) * c.number("tablength", 0.0) * t
    fillet = n * c.number("filletdensity", 0.0) * c.length * fillet_area(
        c.number("filletradius", 0.0), body_radius)
    m = fins + tab + fillet
    mid = c.start + c.length / 2
    return m, ((fins * (c.start + xc) + (tab + fillet) * mid) / m if m > 0 else c.start + xc)


def _own(c: OrkComponent, parent_inner: float, siblings: list[OrkComponent] = (),
         parent_outer: float = 0.0) -> tuple[float, float]:
    k = c.kind
    if k == "nosecone":
        if not c.length > 0:
            raise OrkError(f"{c.kind} {c.name!r}: <length> must be > 0, got {c.length!r}")
        r = c.positive("aftradius")
        shape = str(c.values.get("shape", "ogive"))
        x = np.linspace(0.0, c.length, 4001)
        rr = shape_radius(shape, x, c.length, r, c.number("shapeparameter", 1.0))
        if c.values.get("isflipped") == "true":
            rr = rr[::-1]
        v, xc = _shell(rr, x, c.thickness())
        m = _rho(c) * v
        ms, xs = _shoulders(c, "aft", c.end, 1.0)
        mt = m + ms  # 0 for a zero wall or a zero density: a part without mass
        return mt, (m * (c.start + xc) + ms * xs) / mt if mt > 0 else c.start + xc
    if k == "bodytube":
        r, t = c.positive("radius"), c.thickness()
        return _rho(c) * math.pi * (r * r - max(r - t, 0) ** 2) * c.length, c.start + c.length / 2
    if k == "transition":
        return _symmetric(c, c.positive("foreradius"), c.positive("aftradius"),
                          str(c.values.get("shape", "conical")), c.number("shapeparameter", 0.0))
    if k in FIN_KINDS:
        return _fin_set(c, parent_outer)
    if k in ("innertube", "tubecoupler", "centeringring", "bulkhead", "engineblock",
             "launchlug"):
        ro = c.values.get("outerradius", c.values.get("radius"))
        ro = parent_inner if not isinstance(ro, float) or is_auto(ro) else ro
        if k in ("launchlug", "innertube", "tubecoupler"):
            ri = ro - c.thickness(solid=ro)
        elif k == "bulkhead":
            ri = 0.0
        else:
            ri_v = c.values.get("innerradius")
            ri = (ri_v if isinstance(ri_v, float) and not is_auto(ri_v)
                  else _sibling_tube_radius(c, siblings))
        n = int(c.number("instancecount", 1.0)) if k == "launchlug" else 1
        sep = c.number("instanceseparation", 0.0) if k == "launchlug" else 0.0
        return n * _rho(c) * math.pi * (ro * ro - max(ri, 0.0) ** 2) * c.length, \
            c.start + c.length / 2 + 0.5 * sep * (n - 1)
    if k == "tubefinset":
        ro, ri = tube_fin_radii(c, parent_outer)
        n = c.fin_count()
        return n * _rho(c) * math.pi * (ro * ro - ri * ri) * c.length, c.start + c.length / 2
    if k == "masscomponent":
        return c.number("mass"), c.start + c.length / 2
    if k == "parachute":
        d = c.positive("diameter")
        return _rho(c, "surface") * math.pi * d * d / 4, c.start + c.length / 2
    if k == "streamer":
        return (_rho(c, "surface") * c.positive("striplength") * c.positive("stripwidth"),
                c.start + c.length / 2)
    if k == "shockcord":
        return _rho(c, "line") * c.positive("cordlength"), c.start + c.length / 2
    if k == "railbutton":
        # OpenRocket's button: base and flange discs of the outer diameter, the waist of the
        # inner diameter between them, the screw head a paraboloid cap
        od, di = c.number("outerdiameter", 0.0), c.number("innerdiameter", 0.0)
        h, bh = c.number("height", 0.0), c.number("baseheight", 0.0)
        fh, sh = c.number("flangeheight", 0.0), c.number("screwheight", 0.0)
        vol = (math.pi * (od / 2) ** 2 * (fh + bh) + math.pi * (di / 2) ** 2 * max(h - bh - fh, 0)
               + 2.0 / 3.0 * math.pi * (od / 2) ** 2 * sh)
        n = int(c.number("instancecount", 1.0))
        sep = c.number("instanceseparation", 0.0)
        return n * _rho(c) * vol, c.start + 0.5 * od + 0.5 * sep * (n - 1)
    return 0.0, c.start


def _centre(parts: list[ComponentMass], default: float) -> float:
    m = sum(p.mass for p in parts)
    return sum(p.mass * p.cg for p in parts) / m if m > 0 else default


def component_masses(design: OrkDesign) -> list[ComponentMass]:
    """Every component's own mass and CG, overrides applied as OpenRocket's
    ``MassCalculation.calculateStructure`` applies them: an overridden mass replaces the
    component's own (an assembly's, which has none, sits at its children's CG), and with
    "overrides subcomponents" the children weigh nothing; an overridden CG moves the
    component's own CG, and with "overrides subcomponents" the children's too. A stage appears
    in the list only when it overrides its mass or its CG.

    Parameters
    ----------
    design : reader.OrkDesign
        The design.

    Returns
    -------
    list of ComponentMass
        Each component's own mass [kg] and CG [m from the nose tip], depth first (a parent
        before its children), with its override note and its mass from its shape.

    Raises
    ------
    OrkError
        A component with a missing or bad dimension or material.
    """

    def visit(c: OrkComponent, inner: float, siblings: list[OrkComponent],
              outer: float = 0.0) -> list[ComponentMass]:
        r_in, r_out = inner, outer
        if c.kind == "bodytube":
            r_out = c.positive("radius")
            r_in = r_out - c.thickness(solid=r_out)
        elif c.kind == "innertube":
            ro = c.values.get("outerradius")
            ro = ro if isinstance(ro, float) else inner
            r_in = ro - c.thickness(solid=ro)
        below = [p for ch in c.children for p in visit(ch, r_in, c.children, r_out)]
        massive = c.kind != "stage"
        m, cg = _own(c, inner, siblings, outer) if massive else (0.0, _centre(below, c.start))
        m_shape = m
        note = ""
        if c.override_mass is not None:
            m, note = c.override_mass, f"mass overridden to {c.override_mass:g} kg"
            if c.override_subcomponents:
                below = [replace(p, mass=0.0) for p in below]
                note += " (with its subcomponents)"
        if c.override_cg is not None:
            cg = c.start + c.override_cg
            note = (note + "; " if note else "") + f"CG overridden to {cg:g} m"
            if c.override_subcomponents_cg:
                below = [replace(p, cg=cg) for p in below]
                note += " (with its subcomponents)"
        own = ([ComponentMass(c, float(m), float(cg), note, shape_mass=float(m_shape))]
               if massive or note else [])
        return own + below

    return [p for s in design.stages for p in visit(s, 0.0, [])]


def structure_mass(design: OrkDesign) -> tuple[float, float]:
    """Total mass [kg] and CG [m from the nose tip] of the design without motors.

    Parameters
    ----------
    design : reader.OrkDesign
        The design.

    Returns
    -------
    mass : float
        The sum of `component_masses` [kg].
    cg : float
        Their CG [m from the nose tip].

    Raises
    ------
    OrkError
        A component with a missing or bad dimension or material, or a structure that weighs
        nothing (every part of zero wall, zero density or zero mass: it has no CG).
    """
    parts = component_masses(design)
    m = sum(p.mass for p in parts)
    if not m > 0:
        raise OrkError(f"{design.path}: the structure weighs nothing (every component of zero "
                       "wall thickness, density or mass); give its parts a material density "
                       "and a wall, or a mass override")
    return m, sum(p.mass * p.cg for p in parts) / m


__all__ = ["ComponentMass", "RELATIVE_VOLUME", "component_masses", "fillet_area", "fin_planform",
           "shape_radius", "structure_mass", "tube_fin_radii"]
