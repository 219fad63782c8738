"""Elliptical and free-form fins (`planform`, `geometry.FinSet(planform=…)`): the elliptical
planform's integrals and Barrowman fin lift against their closed forms, the free-form fin
reducing to the trapezoid it is given, the meshed elliptical fin converging, and bad input."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flexrocket.aero.estimator import estimate, fin_geometry
from flexrocket.casefile.vehicle import load_vehicle, vehicle_from_dict
from flexrocket.casefile.writer import vehicle_to_dict
from flexrocket.errors import ConfigError
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import fin_root_clamped_modes
from flexrocket.geometry import FinSet, mass_breakdown
from flexrocket.planform import Planform
from plate_reference import argyris_root_clamped_hz
from test_estimator import SEA_LEVEL as SEA


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle("examples/sounding_rocket.toml")


def _with(vehicle, **kw):
    return dataclasses.replace(vehicle, fins=(dataclasses.replace(vehicle.fins[0], **kw),))


def test_elliptical_integrals_are_the_closed_forms():
    # the half ellipse on the root chord: c = c_r √(1 − η²), x_LE = (c_r/2)(1 − √(1 − η²));
    # closed forms (planform docstring) against a direct quadrature of those two functions
    cr, s, r = 0.3, 0.15, 0.076
    p = Planform("elliptical", cr, s)
    g = p.integrals(r)
    th = np.linspace(0.0, math.pi / 2, 200001)  # η = sin θ: smooth at the tip
    eta, deta = np.sin(th), np.cos(th)
    c, le, y = p.chord(eta), p.leading_edge(eta), eta * s
    w = deta * s
    area = np.trapezoid(c * w, th)
    assert g.area == pytest.approx(area, rel=1e-9)
    assert g.area == pytest.approx(math.pi * cr * s / 4, rel=1e-15)
    assert g.mac == pytest.approx(np.trapezoid(c * c * w, th) / area, rel=1e-9)
    assert g.mac_lead == pytest.approx(np.trapezoid(le * c * w, th) / area, rel=1e-9)
    assert g.mac_span == pytest.approx(np.trapezoid(y * c * w, th) / area, rel=1e-9)
    assert g.roll == pytest.approx(np.trapezoid(c * (r + y) ** 2 * w, th), rel=1e-9)
    # the same shape as a fine free-form polygon converges to the ellipse (O(1/n²))
    errs = []
    for n in (50, 200, 800):
        o = p.outline(n)
        ff = Planform("free-form", cr, s, points=tuple(map(tuple, o)))
        errs.append(abs(ff.integrals(r).mac / g.mac - 1))
    assert errs[2] < errs[1] < errs[0] and errs[2] < 1e-4


def test_elliptical_fin_lift_and_cp_are_barrowmans(vehicle):
    # TD eq. 3.40 with the elliptical planform's area π c_r s/4 and mid-chord sweep 0, the
    # interference 1 + r/(s + r) (TD eq. 3.56); cp at the MAC quarter chord (M < 0.5):
    # x = c_r/2 − 4c_r/(3π) + (1/4)(8 c_r/(3π)) = c_r/2 − 2c_r/(3π) aft of the root LE
    v = _with(vehicle, planform="elliptical", tip_chord=None, sweep=None)
    fin = v.fins[0]
    cr, s, r = fin.root_chord, fin.span, v.fin_root_radius(0)
    e = estimate(v, [0.3], moment_reference=2.0, **SEA)
    a_ref = v.reference_area
    beta = math.sqrt(1 - 0.3**2)
    k = s * s / (math.pi * cr * s / 4)
    cna1 = 2 * math.pi * s * s / a_ref / (1 + math.sqrt(1 + (beta * k) ** 2))
    assert float(e.fins[0]("cn_alpha", 0.3)) == pytest.approx(cna1 * (1 + r / (s + r)),
                                                              rel=1e-9)
    assert float(e.fins[0]("cp", 0.3)) - fin.position == pytest.approx(
        cr / 2 - 2 * cr / (3 * math.pi), rel=1e-9)
    g = fin_geometry(fin, r)
    assert g.cos_gamma_c == 1.0 and g.area == pytest.approx(math.pi * cr * s / 4, rel=1e-15)


def test_free_form_given_a_trapezoid_is_that_trapezoid(vehicle):
    fin = vehicle.fins[0]
    corners = [(0.0, 0.0), (fin.sweep, fin.span), (fin.sweep + fin.tip_chord, fin.span),
               (fin.root_chord, 0.0)]
    v_ff = _with(vehicle, planform="free-form", points=tuple(corners), tip_chord=None,
                 sweep=None)
    ff = v_ff.fins[0]
    assert (ff.root_chord, ff.span) == (fin.root_chord, fin.span)
    assert ff.tip_chord == pytest.approx(fin.tip_chord, rel=1e-12)
    assert ff.sweep == pytest.approx(fin.sweep, rel=1e-12)
    g_t, g_f = fin_geometry(fin, 0.076), fin_geometry(ff, 0.076)
    for name in ("area", "mac_length", "mac_lead", "mac_span", "roll_integral", "cos_gamma_c",
                 "cos_gamma_le"):
        assert getattr(g_f, name) == pytest.approx(getattr(g_t, name), rel=1e-12), name
    e_t = estimate(vehicle, [0.3, 1.5, 2.5], moment_reference=2.0, **SEA)
    e_f = estimate(v_ff, [0.3, 1.5, 2.5], moment_reference=2.0, **SEA)
    for name in ("cn_alpha", "cp", "ca"):
        np.testing.assert_allclose(e_f.total(name, [0.3, 1.5, 2.5]),
                                   e_t.total(name, [0.3, 1.5, 2.5]), rtol=1e-12)
    m_t, m_f = mesh_vehicle(vehicle), mesh_vehicle(v_ff)
    np.testing.assert_allclose(m_f.coords, m_t.coords, atol=1e-14)
    assert abs(m_f.K - m_t.K).max() <= 1e-9 * abs(m_t.K).max()
    mb_t, mb_f = mass_breakdown(vehicle)["fins[0]"], mass_breakdown(v_ff)["fins[0]"]
    assert mb_f.mass == pytest.approx(mb_t.mass, rel=1e-12)


def test_meshed_elliptical_fin_converges(vehicle):
    v = _with(vehicle, planform="elliptical", tip_chord=None, sweep=None)
    exact = mass_breakdown(v)["fins[0]"].mass  # ρ t π c_r s/4 × 4 (polygon of 2000 points)
    assert exact == pytest.approx(4 * v.fins[0].material.rho * v.fins[0].thickness * math.pi
                                  * 0.3 * 0.15 / 4, rel=1e-5)
    errs, f1 = [], []
    for nc, ns in ((6, 4), (10, 8), (16, 16)):
        vm = dataclasses.replace(v, mesh=dataclasses.replace(v.mesh, fin_chordwise=nc,
                                                             fin_spanwise=ns))
        m = mesh_vehicle(vm)
        fins = m.mass_properties().mass - mesh_vehicle(dataclasses.replace(vm, fins=())) \
            .mass_properties().mass
        errs.append(abs(fins / exact - 1))
        f1.append(fin_root_clamped_modes(m, 1)["fin-1"].frequencies_hz[0])
    assert errs[2] < errs[1] < errs[0] and errs[2] < 0.01
    assert abs(f1[2] - f1[1]) < abs(f1[1] - f1[0])


def test_planforms_round_trip_and_bad_input(vehicle):
    for kw in (dict(planform="elliptical", tip_chord=None, sweep=None),
               dict(planform="free-form", tip_chord=None, sweep=None,
                    points=((0.0, 0.0), (0.1, 0.15), (0.25, 0.12), (0.3, 0.0)))):
        v = _with(vehicle, **kw)
        assert vehicle_from_dict(vehicle_to_dict(v)) == v
    mat = vehicle.fins[0].material
    with pytest.raises(ConfigError, match="did you mean 'elliptical'"):
        FinSet(4, 0.3, None, 0.15, None, 0.003, 2.6, 0.0, mat, planform="eliptical")
    # a notched outline (a span line crosses it four times) is taken; one that crosses
    # itself is not, and the message names the edges
    notched = FinSet(4, 0.0, None, 0.0, None, 0.003, 2.6, 0.0, mat, planform="free-form",
                     points=((0, 0), (0.1, 0.2), (0.15, 0.05), (0.2, 0.2), (0.3, 0)))
    assert not notched.shape().single_chord
    with pytest.raises(ConfigError, match=r"crosses itself \(edge 1, from point 1, meets "
                                          r"edge 3\)"):
        FinSet(4, 0.0, None, 0.0, None, 0.003, 2.6, 0.0, mat, planform="free-form",
               points=((0, 0), (0.3, 0.2), (0.3, 0), (0, 0.2)))
    with pytest.raises(ConfigError, match="mesh.fin_mesh: expected one of"):
        vehicle_from_dict(dict(vehicle_to_dict(vehicle), mesh={"fin_mesh": "paved"}))
    with pytest.raises(ConfigError, match="only a free-form"):
        FinSet(4, 0.3, 0.1, 0.15, 0.1, 0.003, 2.6, 0.0, mat, points=((0, 0), (1, 1), (2, 0)))


def _ritz_half_ellipse(c, s, E, nu, rho, h, deg):
    """Rayleigh–Ritz for the Kirchhoff plate over the half ellipse on the chord c (span s),
    clamped along the root y = 0: trial functions ξ^m η^n, n ≥ 2 (w = w_y = 0 at the root),
    m + n ≤ deg + 2, ξ = (x − c/2)/(c/2), η = y/s; Gauss quadrature on x = c/2 (1 + r cos θ),
    y = s r sin θ. An upper bound that falls as the degree rises (Leissa 1969, ch. 1)."""
    import scipy.linalg as sla
    from numpy.polynomial.legendre import leggauss

    D = E * h**3 / (12 * (1 - nu**2))
    xr, wr = leggauss(40)
    xt, wt = leggauss(80)
    r, t = 0.5 * (xr + 1), 0.5 * np.pi * (xt + 1)
    R, T = np.meshgrid(r, t, indexing="ij")
    W = (np.outer(0.5 * wr, 0.5 * np.pi * wt) * (c / 2) * s * R).ravel()
    xi, eta = (R * np.cos(T)).ravel(), (R * np.sin(T)).ravel()
    terms = [(m, n) for m in range(deg + 1) for n in range(2, deg + 3) if m + n <= deg + 2]
    a = c / 2

    def d(m, n, dx, dy):
        cm = math.prod(range(m - dx + 1, m + 1)) if dx <= m else 0
        cn = math.prod(range(n - dy + 1, n + 1)) if dy <= n else 0
        if cm == 0 or cn == 0:
            return np.zeros_like(xi)
        return cm * cn * xi ** (m - dx) * eta ** (n - dy) / (a**dx * s**dy)

    P = np.array([d(m, n, 0, 0) for m, n in terms])
    Pxx = np.array([d(m, n, 2, 0) for m, n in terms])
    Pyy = np.array([d(m, n, 0, 2) for m, n in terms])
    Pxy = np.array([d(m, n, 1, 1) for m, n in terms])
    K = D * ((Pxx * W) @ Pxx.T + (Pyy * W) @ Pyy.T + nu * ((Pxx * W) @ Pyy.T + (Pyy * W) @ Pxx.T)
             + 2 * (1 - nu) * (Pxy * W) @ Pxy.T)
    M = rho * h * (P * W) @ P.T
    return np.sqrt(sla.eigh(K, M, eigvals_only=True)[:3]) / (2 * np.pi)

def _argyris_half_ellipse(c, s, E, nu, rho, h, n_ring):
    """First three frequencies [Hz] of the Kirchhoff plate over the half ellipse on the chord c
    (span s), clamped along the root y = 0, by scikit-fem's Argyris triangles on a polar
    triangulation of the half disk mapped onto the ellipse (`plate_reference`)."""
    from scipy.spatial import Delaunay
    from skfem import MeshTri

    pts = [(0.0, 0.0)]
    for k in range(1, n_ring + 1):
        r = k / n_ring
        th = np.linspace(0.0, np.pi, max(2, round(1.2 * np.pi * r * n_ring)) + 1)
        pts += list(zip(r * np.cos(th), r * np.sin(th), strict=True))
    p = np.array(pts)
    xy = np.column_stack([0.5 * c * (1 - p[:, 0]), s * p[:, 1]])
    mesh = MeshTri(np.ascontiguousarray(xy.T), np.ascontiguousarray(Delaunay(p).simplices.T))
    return argyris_root_clamped_hz(mesh, E, nu, rho, h, 3)


def test_elliptical_fin_clamped_at_its_root_against_two_plate_solutions(vehicle, validation):
    # No published value of this plate was found. References: another package side by side,
    # scikit-fem's Argyris Kirchhoff plate of the same half ellipse (converged to 3e-4
    # between 16 and 24 rings), and the Rayleigh–Ritz solution above (converged to 5e-4
    # between degrees 8 and 10, from above), the two within 0.3 %. The meshed fin converges
    # to them, structured and unstructured, within 1 % at 24 × 24 (the shells are Mindlin
    # plates: the thickness adds a little flexibility).
    pytest.importorskip("skfem")
    v = _with(vehicle, planform="elliptical", tip_chord=None, sweep=None)
    fin = v.fins[0]
    mat = fin.material
    args = (fin.root_chord, fin.span, mat.E, mat.nu, mat.rho, fin.thickness)
    r8, r10 = _ritz_half_ellipse(*args, 8), _ritz_half_ellipse(*args, 10)
    np.testing.assert_allclose(r8, r10, rtol=5e-4)
    assert np.all(r10 <= r8)  # Ritz converges from above
    a16, a24 = _argyris_half_ellipse(*args, 16), _argyris_half_ellipse(*args, 24)
    np.testing.assert_allclose(a16, a24, rtol=3e-4)
    np.testing.assert_allclose(r10, a24, rtol=3e-3)
    validation("half-elliptical C-F plate, Rayleigh–Ritz degree 10, mode 1",
               "scikit-fem Argyris Kirchhoff plate", r10[0] / a24[0] - 1, "0.3 %")
    for kind in ("structured", "unstructured"):
        err = []
        for n in (10, 16, 24):
            mesh = dataclasses.replace(v.mesh, fin_chordwise=n, fin_spanwise=n, fin_mesh=kind)
            f = fin_root_clamped_modes(mesh_vehicle(dataclasses.replace(v, mesh=mesh)), 3)
            err.append(f["fin-1"].frequencies_hz / a24 - 1)
        err = np.array(err)
        assert np.all(np.abs(err[-1]) < 0.01)
        assert np.all(np.abs(err[2]) < np.abs(err[0]))  # converging to the plate
        for k in range(3):
            validation(f"elliptical fin, {kind} mesh 24 × 24, root clamped, mode {k + 1}",
                       "scikit-fem Argyris Kirchhoff plate", err[-1, k], "1 %")
