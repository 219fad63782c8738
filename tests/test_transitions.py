"""Conical transitions anywhere along the body (`[[body]] aft_diameter`): the geometry's mass
against the closed form of a conical wall, the mesher's rigid body against the geometry, and
the estimator's transition lift against Barrowman's closed form (Barrowman 1967, §3.2: a
conical transition carries C_Nα = 2(A_aft − A_fore)/A_ref at x̄ = L/3 (1 + (1 − d_f/d_a) /
(1 − (d_f/d_a)²)) aft of its fore end)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flexrocket.aero.estimator import estimate
from flexrocket.casefile.vehicle import load_vehicle, vehicle_from_dict
from flexrocket.casefile.writer import vehicle_to_dict
from flexrocket.errors import ConfigError
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.geometry import BodySection, mass_breakdown, mass_properties
from test_estimator import SEA_LEVEL as SEA


@pytest.fixture(scope="module")
def vehicles():
    v = load_vehicle("examples/sounding_rocket.toml")
    mat = v.body[0].material
    fore, aft = v.body[0], v.body[1]
    # payload 0.152 m, then a 0.30 m shoulder down to 0.10 m, then a 0.10 m tube, then the
    # rest: a transition and the same with a plain diameter step at the shoulder's aft end
    shoulder = BodySection("shoulder", 0.30, 0.152, 0.002, mat, aft_diameter=0.10)
    narrow = BodySection("narrow", aft.length - 0.30, 0.10, 0.002, mat)
    flare = BodySection("flare", 0.2, 0.10, 0.002, mat, aft_diameter=0.152)
    body = (fore, shoulder, narrow, flare, *v.body[2:])
    with_tr = dataclasses.replace(v, body=body)
    stepped = dataclasses.replace(v, body=(
        fore, BodySection("shoulder", 0.30, 0.152, 0.002, mat),
        BodySection("narrow", aft.length - 0.30, 0.10, 0.002, mat),
        BodySection("flare", 0.2, 0.10, 0.002, mat), *v.body[2:]))
    return with_tr, stepped


def test_transition_wall_mass_is_the_closed_form(vehicles):
    v, _ = vehicles
    sec = v.body[1]
    r0, r1, t, L = sec.radius, sec.aft_radius, sec.wall_thickness, sec.length
    # wall of radial thickness t inside r(x) linear: ∫π(2rt − t²)dx = π t L (r0 + r1 − t)
    exact = sec.material.rho * math.pi * t * L * (r0 + r1 - t)
    got = mass_breakdown(v)["body:shoulder"].mass
    assert got == pytest.approx(exact, rel=1e-9)


def test_meshed_transition_weighs_what_the_geometry_weighs(vehicles):
    v, _ = vehicles
    mp_fe = mesh_vehicle(v).mass_properties()
    mp_geo = mass_properties(v)
    assert mp_fe.mass == pytest.approx(mp_geo.mass, rel=1e-6)
    assert mp_fe.cg_station == pytest.approx(mp_geo.cg_station, rel=1e-4)


def test_transition_lift_is_barrowmans(vehicles):
    v, stepped = vehicles
    e_t = estimate(v, [0.3], moment_reference=0.0, **SEA)
    e_s = estimate(stepped, [0.3], moment_reference=0.0, **SEA)
    a_ref = v.reference_area
    b = v._boundaries()

    def piece(s0, d_f, d_a, L):
        cna = 2 * math.pi * (d_a**2 - d_f**2) / 4 / a_ref
        k = d_f / d_a
        return cna, s0 + L / 3 * (1 + (1 - k) / (1 - k * k))

    # with transitions: the shoulder and the flare as Barrowman's conical pieces; stepped: the
    # same area changes as steps at the shoulder's aft end and the flare's aft end
    c1, x1 = piece(b[2], 0.152, 0.10, 0.30)
    c2, x2 = piece(b[4], 0.10, 0.152, 0.2)
    cna_t = float(e_t.body("cn_alpha", 0.3))
    cna_s = float(e_s.body("cn_alpha", 0.3))
    assert cna_t == pytest.approx(cna_s, rel=1e-12)  # the same area changes
    mom_t = cna_t * float(e_t.body("cp", 0.3))
    mom_s = cna_s * float(e_s.body("cp", 0.3))
    assert mom_t - mom_s == pytest.approx(c1 * (x1 - b[3]) + c2 * (x2 - b[5]), rel=1e-9)


def test_transitions_round_trip_and_bad_input(vehicles):
    v, _ = vehicles
    assert vehicle_from_dict(vehicle_to_dict(v)) == v
    mat = v.body[0].material
    with pytest.raises(ConfigError, match="wall_thickness"):
        BodySection("x", 0.1, 0.1, 0.02, mat, aft_diameter=0.03)
    with pytest.raises(ConfigError, match="aft_diameter"):
        BodySection("x", 0.1, 0.1, 0.002, mat, aft_diameter=-0.1)
    assert np.isclose(v.outer_radius(v._boundaries()[2] + 0.15), (0.076 + 0.05) / 2)
