"""Tests of the parametric vehicle: shapes, mass properties, validation and TOML round trip."""

import copy
import datetime as dt
import functools
import math
import os
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import trapezoid

from flexrocket.casefile.vehicle import load_vehicle, vehicle_from_dict
from flexrocket.casefile.writer import save_vehicle, vehicle_to_dict
from flexrocket.errors import ConfigError
from flexrocket.geometry import (
    BoatTail,
    BodySection,
    FinSet,
    MeshSettings,
    NoseCone,
    PointMass,
    Segment,
    Vehicle,
    combine_mass_properties,
    fin_set_mass_properties,
    mass_breakdown,
    mass_properties,
    point_mass_properties,
    segment_mass_properties,
)
from flexrocket.materials import LIBRARY, Material, get_material, material_from_config

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
AL = LIBRARY["aluminium-6061-t6"]
R, L = 0.076, 0.55


def nose(shape, **kw):
    return NoseCone(shape, kw.pop("length", L), kw.pop("wall", 0.002), AL, R, **kw)


# ---------------------------------------------------------------------------------------------
# Nose shapes
# ---------------------------------------------------------------------------------------------
def test_conical_is_linear():
    s = np.linspace(0.0, L, 7)
    assert np.allclose(nose("conical").outer_radius(s), R * s / L, rtol=0, atol=1e-15)


def test_tangent_ogive_is_a_tangent_circular_arc():
    n = nose("tangent-ogive")
    rho = (R**2 + L**2) / (2 * R)
    s = np.linspace(0.0, L, 11)
    y = n.outer_radius(s)
    # every point on the circle of radius rho centred at (L, R - rho)
    assert np.allclose((s - L) ** 2 + (y - (R - rho)) ** 2, rho**2, rtol=1e-12)
    assert n.outer_radius(0.0) == pytest.approx(0.0, abs=1e-12)
    assert n.outer_radius(L) == pytest.approx(R)
    h = 1e-6  # tangent to the body at the base
    assert (n.outer_radius(L) - n.outer_radius(L - h)) / h == pytest.approx(0.0, abs=1e-4)


def test_von_karman_and_lv_haack():
    vk = nose("von-karman")
    assert vk.outer_radius(L) == pytest.approx(R, rel=1e-14)
    assert vk.outer_radius(0.0) == 0.0
    # θ = π/2 at mid-length: y = R/√π · sqrt(π/2 + C)
    assert vk.outer_radius(L / 2) == pytest.approx(R / math.sqrt(2), rel=1e-14)
    lv = nose("haack")
    assert lv.shape_parameter == pytest.approx(1 / 3)
    expected = R / math.sqrt(math.pi) * math.sqrt(math.pi / 2 + 1 / 3)
    assert lv.outer_radius(L / 2) == pytest.approx(expected, rel=1e-14)
    assert lv.outer_radius(L) == pytest.approx(R, rel=1e-14)
    # x = L/4: θ = arccos(1/2) = π/3
    th = math.pi / 3
    c = 0.2
    h = nose("haack", shape_parameter=c)
    expected = R / math.sqrt(math.pi) * math.sqrt(th - math.sin(2 * th) / 2 + c * math.sin(th) ** 3)
    assert h.outer_radius(L / 4) == pytest.approx(expected, rel=1e-13)


def test_elliptical_is_a_quarter_ellipse():
    s = np.linspace(0.0, L, 9)
    y = nose("elliptical").outer_radius(s)
    assert np.allclose(((L - s) / L) ** 2 + (y / R) ** 2, 1.0, rtol=1e-13)


@pytest.mark.parametrize("shape", ["conical", "tangent-ogive", "von-karman", "haack", "elliptical"])
def test_shapes_are_monotonic_vectorized_and_bounded(shape):
    n = nose(shape)
    s = np.linspace(0.0, L, 201).reshape(3, 67)
    y = n.outer_radius(s)
    assert y.shape == (3, 67)
    assert np.all(np.diff(y.ravel()) >= -1e-15)
    assert y.ravel()[-1] == pytest.approx(R)
    assert isinstance(n.outer_radius(0.1), float)
    with pytest.raises(ValueError, match="outside"):
        n.outer_radius(L * 1.01)


def test_shape_aliases_and_errors():
    assert nose("Von Karman").shape == "von-karman"
    assert nose("ogive").shape == "tangent-ogive"
    assert nose("LV-Haack").shape_parameter == pytest.approx(1 / 3)
    with pytest.raises(ConfigError, match="unknown nose shape 'parabolic'"):
        nose("parabolic")
    with pytest.raises(ConfigError, match="shape_parameter"):
        nose("haack", shape_parameter=0.9)
    with pytest.raises(ConfigError, match="shape_parameter"):
        nose("conical", shape_parameter=0.5)
    with pytest.raises(ConfigError, match="tangent ogive"):
        nose("tangent-ogive", length=0.05)


# ---------------------------------------------------------------------------------------------
# Materials
# ---------------------------------------------------------------------------------------------
def test_material_library_and_aliases():
    for alias in ("aluminium-6061-t6", "al6061", "aluminum 6061-T6", "Aluminium_6061_T6"):
        assert get_material(alias) is AL
    assert AL.E == 68.9e9 and AL.nu == 0.33 and AL.rho == 2700.0
    assert AL.G == pytest.approx(68.9e9 / 2.66)
    for alias, key in [("G10", "g10-fr4"), ("fr-4", "g10-fr4"), ("4130", "steel-4130"),
                       ("CFRP", "carbon-epoxy-qi"), ("balsa", "balsa"),
                       ("birch plywood", "birch-plywood")]:  # fmt: skip
        assert get_material(alias) is LIBRARY[key]
    with pytest.raises(ConfigError) as exc:
        material_from_config("unobtanium", "fins[0].material")
    msg = str(exc.value)
    assert msg.startswith("fins[0].material: unknown material 'unobtanium'")
    assert all(name in msg for name in LIBRARY)


def test_material_table():
    m = material_from_config({"E": "70 GPa", "nu": 0.3, "rho": "2.8 g/cm^3", "name": "x"}, "f")
    assert m == Material("x", 70e9, 0.3, 2800.0)
    bad = [
        ({"E": "-1 GPa", "nu": 0.3, "rho": 1000}, "f.E"),
        ({"E": "70 GPa", "nu": 0.5, "rho": 1000}, "f.nu"),
        ({"E": "70 GPa", "nu": 0.3, "rho": 0}, "f.rho"),
        ({"E": "70 GPa", "nu": 0.3}, "missing required key 'rho'"),
        ({"E": "70 GPa", "nu": 0.3, "rho": 1000, "G": 1}, "unknown key 'G'"),
        ({"E": "70 kg", "nu": 0.3, "rho": 1000}, "f.E: expected a pressure"),
    ]
    for table, words in bad:
        with pytest.raises(ConfigError, match=words.replace(".", r"\.")):
            material_from_config(table, "f")


# ---------------------------------------------------------------------------------------------
# Mass properties against textbook formulas
# ---------------------------------------------------------------------------------------------
def _const(r, s):
    return np.full_like(np.asarray(s, dtype=float), r)


def _lin(s0, s1, r0, r1, s):
    return r0 + (r1 - r0) * (np.asarray(s, dtype=float) - s0) / (s1 - s0)


def test_thin_walled_tube():
    ro, t, length, s0 = 0.076, 0.002, 0.8, 1.2
    ri = ro - t
    seg = Segment("body", "tube", s0, s0 + length, t, AL, functools.partial(_const, ro))
    mp = segment_mass_properties(seg)
    m = AL.rho * math.pi * (ro**2 - ri**2) * length
    assert mp.mass == pytest.approx(m, rel=1e-12)
    assert mp.cg_station == pytest.approx(s0 + length / 2, rel=1e-12)
    i_ax = m * (ro**2 + ri**2) / 2
    i_tr = m * (3 * (ro**2 + ri**2) + length**2) / 12
    assert np.allclose(mp.inertia_cg, np.diag([i_ax, i_tr, i_tr]), rtol=1e-12, atol=0)


def test_solid_cone():
    # wall thicker than the radius everywhere: the solid of revolution
    rad, h, rho = 0.1, 0.5, 1000.0
    mat = Material("m", 1e9, 0.3, rho)
    seg = Segment("nose", "cone", 0.0, h, 1.0, mat, functools.partial(_lin, 0.0, h, 0.0, rad))
    mp = segment_mass_properties(seg)
    m = rho * math.pi * rad**2 * h / 3
    assert mp.mass == pytest.approx(m, rel=1e-12)
    assert mp.cg_station == pytest.approx(3 * h / 4, rel=1e-12)
    i_ax = 3 / 10 * m * rad**2
    i_tr = 3 / 20 * m * rad**2 + 3 / 80 * m * h**2
    assert np.allclose(mp.inertia_cg, np.diag([i_ax, i_tr, i_tr]), rtol=1e-11, atol=0)


def _cone_props(rho, rad, h, apex):
    """Solid cone, apex at station ``apex``, base aft: mass, first and second axial moments."""
    m = rho * math.pi * rad**2 * h / 3
    cg = apex + 3 * h / 4
    return m, cg, 3 / 10 * m * rad**2, 3 / 20 * m * rad**2 + 3 / 80 * m * h**2


def test_conical_nose_shell_plus_tube_vehicle():
    """Conical nose of radial wall t: outer cone minus the similar inner cone of scale 1 - t/R."""
    t_n, t_b, lb = 0.003, 0.002, 1.0
    v = Vehicle(
        "cone-tube", NoseCone("conical", L, t_n, AL, R), (BodySection("b", lb, 2 * R, t_b, AL),)
    )
    k = 1 - t_n / R
    mo, co, iao, ito = _cone_props(AL.rho, R, L, 0.0)
    mi, ci, iai, iti = _cone_props(AL.rho, k * R, k * L, L - k * L)
    m_nose = mo - mi
    cg_nose = (mo * co - mi * ci) / m_nose
    bd = mass_breakdown(v)
    assert bd["nose"].mass == pytest.approx(m_nose, rel=1e-10)
    assert bd["nose"].cg_station == pytest.approx(cg_nose, rel=1e-10)
    # transverse inertia about the nose CG: shift each cone then subtract
    it_nose = ito + mo * (co - cg_nose) ** 2 - iti - mi * (ci - cg_nose) ** 2
    assert bd["nose"].inertia_cg[0, 0] == pytest.approx(iao - iai, rel=1e-10)
    assert bd["nose"].inertia_cg[1, 1] == pytest.approx(it_nose, rel=1e-10)
    # composite with the tube by the parallel-axis theorem
    ri = R - t_b
    mt = AL.rho * math.pi * (R**2 - ri**2) * lb
    ct = L + lb / 2
    mp = mass_properties(v)
    m = m_nose + mt
    cg = (m_nose * cg_nose + mt * ct) / m
    ix = iao - iai + mt * (R**2 + ri**2) / 2
    iy = it_nose + m_nose * (cg_nose - cg) ** 2
    iy += mt * (3 * (R**2 + ri**2) + lb**2) / 12 + mt * (ct - cg) ** 2
    assert mp.mass == pytest.approx(m, rel=1e-10)
    assert mp.cg_station == pytest.approx(cg, rel=1e-10)
    assert np.allclose(mp.inertia_cg, np.diag([ix, iy, iy]), rtol=1e-10, atol=1e-14)


@pytest.mark.parametrize("shape", ["tangent-ogive", "von-karman", "haack", "elliptical"])
def test_nose_shell_matches_fine_quadrature(shape):
    n = nose(shape, wall=0.0025)
    s = np.linspace(0.0, L, 400_001)
    ro = n.outer_radius(s)
    ri = np.maximum(ro - 0.0025, 0.0)
    dm = AL.rho * np.pi * (ro**2 - ri**2)
    m_ref = trapezoid(dm, s)
    seg = Segment("nose", "nose", 0.0, L, 0.0025, AL, n.outer_radius)
    assert segment_mass_properties(seg).mass == pytest.approx(m_ref, rel=1e-6)


def test_flat_rectangular_plate():
    a, b, t, p = 0.3, 0.15, 0.003, 2.0
    fin = FinSet(1, a, a, b, 0.0, t, p, 0.0, AL)
    mp = fin_set_mass_properties(fin, 0.0)
    m = AL.rho * a * b * t
    assert mp.mass == pytest.approx(m, rel=1e-13)
    assert mp.cg_station == pytest.approx(p + a / 2, rel=1e-13)
    assert mp.cg_yz == pytest.approx((b / 2, 0.0), abs=1e-15)
    # plate: chord along x, span along y, thickness along z
    box = np.diag([m * (b**2 + t**2), m * (a**2 + t**2), m * (a**2 + b**2)]) / 12
    assert np.allclose(mp.inertia_cg, box, rtol=1e-12, atol=1e-15)
    # rolled by 90°: span along +z, thickness along -y
    mp90 = fin_set_mass_properties(FinSet(1, a, a, b, 0.0, t, p, math.pi / 2, AL), 0.0)
    box90 = np.diag([m * (b**2 + t**2), m * (a**2 + b**2), m * (a**2 + t**2)]) / 12
    assert np.allclose(mp90.inertia_cg, box90, rtol=1e-12, atol=1e-15)
    assert mp90.cg_yz == pytest.approx((0.0, b / 2), abs=1e-15)


def test_trapezoid_fin_centroid_and_symmetric_set():
    cr, ct, span, sweep, t, r0 = 0.3, 0.12, 0.15, 0.15, 0.003, 0.076
    fin = FinSet(4, cr, ct, span, sweep, t, 2.68, 0.0, AL)
    single = fin_set_mass_properties(FinSet(1, cr, ct, span, sweep, t, 2.68, 0.0, AL), r0)
    area = 0.5 * (cr + ct) * span
    assert fin.planform_area() == pytest.approx(area)
    assert single.mass == pytest.approx(AL.rho * t * area, rel=1e-13)
    # trapezoid centroid: radial distance from the root span (cr + 2 ct) / (3 (cr + ct))
    assert single.cg_yz[0] == pytest.approx(r0 + span * (cr + 2 * ct) / (3 * (cr + ct)))
    four = fin_set_mass_properties(fin, r0)
    assert four.mass == pytest.approx(4 * single.mass)
    assert four.cg_yz == pytest.approx((0.0, 0.0), abs=1e-15)
    inertia = four.inertia_cg
    assert inertia[1, 1] == pytest.approx(inertia[2, 2], rel=1e-12)
    assert np.allclose(inertia - np.diag(np.diag(inertia)), 0.0, atol=1e-15)
    # roll inertia of four plates against a fine grid integration
    n = 2000
    u = (np.arange(n) + 0.5) / n
    rr = r0 + span * u  # radial strip centres
    chord = cr + (ct - cr) * u
    ixx_ref = 4 * AL.rho * t * np.sum(chord * (rr**2 + t**2 / 12)) * span / n
    assert inertia[0, 0] == pytest.approx(ixx_ref, rel=1e-6)


def test_point_masses_and_combination():
    pm = PointMass("m", 1.0, 2.0, (0.1, 0.3, 0.3))
    mp = point_mass_properties(pm)
    assert mp.mass == 2.0 and mp.cg_station == 1.0
    both = combine_mass_properties([mp, point_mass_properties(PointMass("n", 3.0, 2.0))])
    assert both.mass == 4.0 and both.cg_station == pytest.approx(2.0)
    assert np.allclose(both.inertia_cg, np.diag([0.1, 0.3 + 4.0, 0.3 + 4.0]))


# ---------------------------------------------------------------------------------------------
# Vehicle geometry
# ---------------------------------------------------------------------------------------------
def small_vehicle(**kw):
    args = dict(
        name="v",
        nose=NoseCone("von-karman", 0.5, 0.002, AL, 0.05),
        body=(BodySection("a", 1.0, 0.1, 0.002, AL), BodySection("b", 0.5, 0.12, 0.002, AL)),
        boattail=BoatTail(0.2, 0.08, 0.002, AL),
        fins=(FinSet(3, 0.2, 0.1, 0.1, 0.05, 0.003, 1.7, 0.1, AL),),
        point_masses=(PointMass("m", 1.0, 2.0),),
    )
    args.update(kw)
    return Vehicle(**args)


def test_segments_and_radius():
    v = small_vehicle()
    segs = v.segments()
    assert [s.kind for s in segs] == ["nose", "body", "body", "boattail"]
    assert [s.name for s in segs] == ["nose", "a", "b", "boattail"]
    assert [(s.s0, s.s1) for s in segs] == [(0, 0.5), (0.5, 1.5), (1.5, 2.0), (2.0, 2.2)]
    assert v.length == pytest.approx(2.2)
    assert v.reference_diameter == 0.12
    r = v.outer_radius(np.array([0.0, 0.5, 1.0, 1.5, 2.0, 2.1, 2.2]))
    # steps take the aft segment's radius; the boat tail is linear from 0.06 to 0.04
    assert np.allclose(r, [0.0, 0.05, 0.05, 0.06, 0.06, 0.05, 0.04])
    assert v.body_radius_at(0.25) == pytest.approx(float(v.nose.outer_radius(0.25)))
    assert segs[3].inner_radius(2.2) == pytest.approx(0.038)
    with pytest.raises(ValueError):
        v.outer_radius(2.3)


def test_fin_roll_angles_and_corners():
    fin = FinSet(3, 0.2, 0.1, 0.1, 0.05, 0.003, 1.7, 0.1, AL)
    assert np.allclose(fin.roll_angles(), 0.1 + 2 * np.pi * np.arange(3) / 3)
    four = FinSet(4, 0.2, 0.1, 0.1, 0.05, 0.003, 1.7, 0.0, AL)
    assert np.allclose(four.span_directions(), [[0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, -1]],
                       atol=1e-15)  # fmt: skip
    assert np.allclose(np.cross([1, 0, 0], four.span_directions()), four.thickness_directions())
    corners = fin.planform_corners(0.06)
    assert np.allclose(corners, [[1.7, 0.06], [1.75, 0.16], [1.85, 0.16], [1.9, 0.06]])
    v = small_vehicle()
    assert v.fin_root_radius(0) == pytest.approx(0.06)
    xyz = v.fin_corners_b(0)
    assert xyz.shape == (3, 4, 3)
    assert np.allclose(xyz[:, :, 0], -corners[:, 0])
    assert np.allclose(np.hypot(xyz[..., 1], xyz[..., 2]), corners[:, 1])


def test_vehicle_mass_is_sum_of_parts():
    v = small_vehicle()
    parts = mass_breakdown(v)
    assert set(parts) == {"nose", "body:a", "body:b", "boattail", "fins[0]", "point_mass:m"}
    mp = mass_properties(v)
    assert mp.mass == pytest.approx(sum(p.mass for p in parts.values()))
    assert np.allclose(mp.inertia_cg, mp.inertia_cg.T)
    assert np.all(np.linalg.eigvalsh(mp.inertia_cg) > 0)


# ---------------------------------------------------------------------------------------------
# The example and the TOML round trip
# ---------------------------------------------------------------------------------------------
def test_example_vehicle():
    v = load_vehicle(EXAMPLE)
    assert v.length == pytest.approx(3.0, rel=0.05)
    assert v.reference_diameter == pytest.approx(0.15, rel=0.05)
    assert v.nose.base_radius == v.body[0].radius
    mp = mass_properties(v)
    assert mp.mass == pytest.approx(45.0, rel=0.15)
    assert 0.4 * v.length < mp.cg_station < 0.8 * v.length
    assert len(v.fins) == 1 and v.fins[0].count == 4
    assert v.fins[0].thickness == pytest.approx(0.003)
    assert v.fins[0].span ** 2 / v.fins[0].planform_area() < 1.5  # low aspect ratio
    # mesh defaults give a model of > 2000 DOF (6 per node)
    body_nodes = round(v.length / v.mesh.body_element_length) + 1
    fin_nodes = (v.mesh.fin_chordwise + 1) * (v.mesh.fin_spanwise + 1) * v.fins[0].count
    assert 6 * (body_nodes + fin_nodes) > 2000


def test_example_round_trip(tmp_path):
    v = load_vehicle(EXAMPLE)
    out = tmp_path / "copy.toml"
    save_vehicle(v, out)
    assert load_vehicle(out) == v
    save_vehicle(v, out)  # overwrite in place
    assert load_vehicle(out) == v
    assert [p.name for p in tmp_path.iterdir()] == ["copy.toml"]  # no temporary left behind


def test_round_trip_of_everything(tmp_path):
    steel = LIBRARY["steel-4130"]
    custom = Material('my laminate "x"', 21.3e9, 0.15, 1900.123456789)
    v = small_vehicle(
        nose=NoseCone("haack", 0.5, 0.002, custom, 0.055, shape_parameter=0.1),
        fins=(
            FinSet(3, 0.2, 0.0, 0.1, 0.21, 0.003, 1.7, 0.1, steel),
            FinSet(4, 0.1, 0.05, 0.05, 0.0, 0.002, 0.6, math.pi / 4, custom),
        ),  # fmt: skip
        point_masses=(PointMass("m", 1.0, 2.0, (0.1, 0.2, 0.3)), PointMass("n", 0.0, 1e-3)),
        mesh=MeshSettings(0.011, 3, 2),
        extra={
            "aero": {"mach": [0.3, 0.8, 1.2], "method": "barrowman", "deep": {"x": 1}},
            "flight": {"launch": dt.datetime(2024, 5, 1, 12, 30), "events": [{"t": 1.5}, {}]},
            "fe_model": {"empty": {}, "flags": [True, False], "mixed": [1, "a", {"k": 2}]},
        },
    )
    assert vehicle_from_dict(vehicle_to_dict(v)) == v
    path = tmp_path / "v.toml"
    save_vehicle(v, path)
    assert load_vehicle(path) == v


def test_extra_tables_pass_through():
    d = vehicle_to_dict(load_vehicle(EXAMPLE))
    d["fe_model"] = {"shell_elements": "mitc4"}
    d["aero"] = {"cd0": 0.4}
    v = vehicle_from_dict(d)
    assert v.extra["fe_model"] == {"shell_elements": "mitc4"} and v.extra["aero"] == {"cd0": 0.4}
    # The example's flight tables pass through untouched as well.
    assert {"motor", "launch", "drop", "flight"} <= set(v.extra)
    assert v.extra["launch"]["rail_length"] == "6 m"


def test_accepts_array_of_fin_sets_and_single_tables():
    d = vehicle_to_dict(load_vehicle(EXAMPLE))
    fin = d["fins"]
    d["fins"] = [fin, dict(fin, position=1.0, count=3)]
    v = vehicle_from_dict(d)
    assert [f.count for f in v.fins] == [4, 3]
    d["body"] = d["body"][0]  # a single [body] table
    d["point_mass"] = d["point_mass"][0]
    d["fins"] = [dict(fin, position=0.6)]
    v = vehicle_from_dict(d)
    assert len(v.body) == 1 and len(v.point_masses) == 1 and len(v.fins) == 1


# ---------------------------------------------------------------------------------------------
# Validation errors name the field
# ---------------------------------------------------------------------------------------------
def _example_dict():
    import tomllib

    with open(EXAMPLE, "rb") as fh:
        return tomllib.load(fh)


def with_key(doc, path, value, delete=KeyError):
    """A deep copy of ``doc`` with the key at ``path`` set to ``value``, or removed when
    ``value is delete``."""
    d = copy.deepcopy(doc)
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


def _mutate(path, value):
    return with_key(_example_dict(), path, value)


@pytest.mark.parametrize(
    ("path", "value", "words"),
    [
        (("fins", "thickness"), "-3 mm", ["fins[0].thickness", "> 0 m", "-0.003"]),
        (("fins", "span"), "3 kg", ["fins[0].span", "expected a length such as '3 mm'", "'3 kg'"]),
        (("fins", "position"), "2.9 m", ["fins[0].position", "must lie on the body", "3.0"]),
        (("fins", "count"), 0, ["fins[0].count", "integer >= 1"]),
        (("fins", "tip_chord"), "-1 cm", ["fins[0].tip_chord", ">= 0 m"]),
        (("fins", "material"), "unobtanium", ["fins[0].material", "unknown material", "balsa"]),
        (("fins", "spam"), 1, ["fins[0]", "unknown key 'spam'", "allowed keys", "root_chord"]),
        (("body", 1, "wall_thickness"), "80 mm", ["body[1].wall_thickness", "0.076 m"]),
        (("body", 1, "lenght"), "1 m", ["body[1]", "unknown key 'lenght'", "'length'"]),
        (("body", 2, "outer_diameter"), KeyError, ["body[2]", "missing required key", "a length"]),
        (("body", 0, "length"), "0 m", ["body[0].length", "> 0 m"]),
        (("nose", "length"), KeyError, ["nose", "missing required key 'length'"]),
        (("nose", "wall_thickness"), "0.1 m", ["nose.wall_thickness", "base radius"]),
        (("nose", "shape"), "pointy", ["nose.shape", "von-karman"]),
        (("point_mass", 3, "station"), "3.5 m", ["point_mass[3].station", "within the body"]),
        (("point_mass", 0, "mass"), "-1 kg", ["point_mass[0].mass", "> 0 kg"]),
        (("point_mass", 0, "inertia"), [1, 2], ["point_mass[0].inertia", "[Ixx, Iyy, Izz]"]),
        (("point_mass", 0, "inertia"), ["1 m", 0, 0], ["point_mass[0].inertia[0]", "inertia"]),
        (("point_mass", 0, "inertia"), [1, 0, 0], ["point_mass[0].inertia", "triangle"]),
        (("mesh", "fin_spanwise"), 0, ["mesh.fin_spanwise", "integer >= 1"]),
        (("mesh", "body_element_length"), "-3 cm", ["mesh.body_element_length", "> 0 m"]),
        (("vehicle", "name"), 3, ["vehicle.name", "string"]),
        (("vehicle",), KeyError, ["missing required table [vehicle]"]),
        (("body",), [], ["body", "at least one"]),
        (
            ("boattail",),
            {"length": "0.1 m", "aft_diameter": "0.1 m", "wall_thickness": "1 mm"},
            ["boattail", "missing required key 'material'"],
        ),  # fmt: skip
        (("fin",), {"count": 4}, ["unknown top-level table 'fin'", "'fins'"]),
        (("title",), "x", ["top-level key 'title'", "only tables"]),
    ],
)
def test_validation_errors(path, value, words):
    d = _mutate(path, value)
    with pytest.raises(ConfigError) as exc:
        vehicle_from_dict(d, source="rocket.toml")
    msg = str(exc.value)
    assert msg.startswith("rocket.toml: ")
    for word in words:
        assert word in msg, msg


def test_direct_construction_errors_name_the_field():
    with pytest.raises(ConfigError, match=r"BodySection\.wall_thickness"):
        BodySection("a", 1.0, 0.1, 0.06, AL)
    with pytest.raises(ConfigError, match=r"FinSet\.span"):
        FinSet(4, 0.2, 0.1, -0.1, 0.0, 0.003, 1.0, 0.0, AL)
    with pytest.raises(ConfigError, match=r"FinSet\.count"):
        FinSet(0, 0.2, 0.1, 0.1, 0.0, 0.003, 1.0, 0.0, AL)
    with pytest.raises(ConfigError, match=r"fins\[0\]\.position"):
        small_vehicle(fins=(FinSet(4, 0.3, 0.1, 0.1, 0.0, 0.003, 2.0, 0.0, AL),))
    with pytest.raises(ConfigError, match=r"boattail\.wall_thickness"):
        small_vehicle(
            body=(BodySection("a", 1.0, 0.1, 0.002, AL),),
            boattail=BoatTail(0.2, 0.2, 0.06, AL),
            fins=(),
        )


def test_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[vehicle]\nname = "x"\n[nose\nshape = "conical"\n', encoding="utf-8")
    with pytest.raises(ConfigError) as exc:
        load_vehicle(bad)
    msg = str(exc.value)
    assert str(bad) in msg and "line 3" in msg
    with pytest.raises(ConfigError, match="cannot read"):
        load_vehicle(tmp_path / "missing.toml")
    text = EXAMPLE.read_text(encoding="utf-8").replace('thickness = "3 mm"', 'thickness = "3 kg"')
    wrong = tmp_path / "wrong.toml"
    wrong.write_text(text, encoding="utf-8")
    with pytest.raises(ConfigError) as exc:
        load_vehicle(wrong)
    assert str(exc.value).startswith(f"{wrong}: fins[0].thickness: expected a length")


def test_save_is_atomic_on_failure(tmp_path, monkeypatch):
    v = load_vehicle(EXAMPLE)
    out = tmp_path / "v.toml"
    save_vehicle(v, out)
    before = out.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError, match="disk full"):
        save_vehicle(small_vehicle(), out)
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["v.toml"]
