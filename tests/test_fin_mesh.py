"""The unstructured fin mesher (`fem.fin_mesh`) and notched or forked free-form fins.

References: Leissa (1973, J. Sound Vib. 31(3), 257–293) for the square cantilever (C-F-F-F)
plate, λ = ωa²√(ρt/D) = 3.4917, 8.5246 (ν = 0.3); a fin of two square prongs on a thin root
strip is two such plates, nearly uncoupled; the shoelace and Green's-theorem integrals of the
outline polygon for the meshed area and the planform's area and centroid.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from flexrocket.casefile.vehicle import load_vehicle
from flexrocket.errors import ConfigError
from flexrocket.fem.fin_mesh import element_size, unstructured_planform_mesh
from flexrocket.fem.mesher import mesh_vehicle
from flexrocket.fem.modal import fin_root_clamped_modes
from flexrocket.planform import free_form

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
A = 0.16  # the square plate's side [m]
LEISSA = (3.4917, 8.5246)


def _prongs(a=A, gap=0.03, strip=0.016):
    """Two a × a prongs on a root strip of height ``strip``, ``gap`` apart: a span line above
    the strip crosses the outline four times."""
    return ((0, 0), (2 * a + gap, 0), (2 * a + gap, a), (a + gap, a), (a + gap, strip),
            (a, strip), (a, a), (0, a))


OUTLINES = {
    "prongs": _prongs(),
    "forked tip": ((0, 0), (0.30, 0), (0.31, 0.15), (0.25, 0.15), (0.22, 0.07), (0.19, 0.15),
                   (0.13, 0.15)),
    "clipped delta": ((0, 0), (0.3, 0), (0.25, 0.15), (0.1, 0.15)),
    "hook": ((0, 0), (0.2, 0), (0.2, 0.1), (0.3, 0.14), (0.32, 0.08), (0.36, 0.16),
             (0.12, 0.18), (0.05, 0.1)),
}


@pytest.fixture(scope="module")
def vehicle():
    return load_vehicle(EXAMPLE)


def _shoelace(p):
    p = np.asarray(p, float)
    return 0.5 * float(np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]))


@pytest.mark.parametrize("name", list(OUTLINES))
def test_unstructured_mesh_covers_the_outline_with_convex_conforming_quads(name):
    outline = np.asarray(OUTLINES[name], float)
    area = _shoelace(outline)
    m = unstructured_planform_mesh(outline, element_size(area, 300))
    assert m.area == pytest.approx(area, rel=1e-12)  # exactly the outline, no gaps
    q = m.xy[m.quads]
    e1 = np.roll(q, -1, axis=1) - q
    e2 = np.roll(q, -2, axis=1) - np.roll(q, -1, axis=1)
    turn = e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]
    assert np.all(turn > 0)  # every corner turns left: convex, counter-clockwise
    # conforming: every edge is shared by two quads, or lies on the outline; the outline
    # edges add up to the perimeter
    edges = np.sort(np.stack([m.quads, np.roll(m.quads, -1, axis=1)], -1).reshape(-1, 2), 1)
    uniq, count = np.unique(edges, axis=0, return_counts=True)
    assert set(count.tolist()) <= {1, 2}
    outer = uniq[count == 1]
    perimeter = np.sum(np.linalg.norm(np.roll(outline, -1, 0) - outline, axis=1))
    assert np.sum(np.linalg.norm(m.xy[outer[:, 1]] - m.xy[outer[:, 0]], axis=1)) == \
        pytest.approx(perimeter, rel=1e-12)
    # the root: the nodes on y = 0 cover the root edge from end to end
    root = m.xy[m.root]
    on_root = outline[outline[:, 1] == 0, 0]
    assert np.all(root[:, 1] == 0)
    assert root[0, 0] == pytest.approx(on_root.min()) and root[-1, 0] == \
        pytest.approx(on_root.max())
    assert 200 < len(m.quads) < 450  # about the 300 asked for


def test_notched_planform_integrals_are_the_polygons():
    # Green's theorem on the outline: area and centroid; chord(η) sums the two prongs' chords
    p = np.asarray(_prongs(), float)
    shape = free_form(p)
    assert not shape.single_chord
    g = shape.integrals(0.0)
    x, y = p[:, 0], p[:, 1]
    xs, ys = np.roll(x, -1), np.roll(y, -1)
    cross = x * ys - xs * y
    assert g.area == pytest.approx(cross.sum() / 2, rel=1e-12)
    assert g.centroid_x == pytest.approx(((x + xs) * cross).sum() / (3 * cross.sum()),
                                         rel=1e-12)
    assert shape.chord(0.5) == pytest.approx(2 * A)
    assert shape.chord(0.05) == pytest.approx(2 * A + 0.03)


def _lam(vehicle, fin, n, kind):
    mat = fin.material
    mesh = dataclasses.replace(vehicle.mesh, fin_chordwise=n, fin_spanwise=n, fin_mesh=kind)
    model = mesh_vehicle(dataclasses.replace(vehicle, fins=(fin,), mesh=mesh))
    res = fin_root_clamped_modes(model, 3)["fin-1"]
    D = mat.E * fin.thickness**3 / (12 * (1 - mat.nu**2))
    return 2 * np.pi * res.frequencies_hz * A**2 * np.sqrt(mat.rho * fin.thickness / D)


def test_unstructured_square_fin_is_leissas_cantilever_plate(vehicle, validation):
    # The square C-F-F-F plate meshed unstructured: λ₁, λ₂ converge (the changes shrink) to
    # within 1 % of Leissa's and to the structured grid's.
    mat = dataclasses.replace(vehicle.fins[0].material, nu=0.3)  # Leissa's ν
    fin = dataclasses.replace(vehicle.fins[0], root_chord=A, tip_chord=A, span=A, sweep=0.0,
                              position=2.8, material=mat, count=1)
    lam = np.array([_lam(vehicle, fin, n, "unstructured")[:2] for n in (8, 16, 24)])
    err = lam / LEISSA - 1
    assert np.all(np.abs(err[-1]) < 0.01)
    steps = np.abs(np.diff(lam, axis=0))
    assert np.all(steps[1] < steps[0])
    grid = _lam(vehicle, fin, 24, "structured")[:2]
    assert np.all(np.abs(lam[-1] / grid - 1) < 5e-3)
    for k in range(2):
        validation(f"unstructured fin mesh, square C-F-F-F plate, λ{k + 1}",
                   f"Leissa 1973 {LEISSA[k]}", err[-1, k], "1 %")


def test_forked_fin_is_two_square_cantilevers(vehicle, validation):
    # Two square prongs on a root strip a tenth of their side high, all clamped along the
    # root: two nearly uncoupled C-F-F-F plates, so the first two modes (prongs in and out of
    # phase) are at Leissa's λ₁ and the third at λ₂.
    mat = dataclasses.replace(vehicle.fins[0].material, nu=0.3)
    fin = dataclasses.replace(vehicle.fins[0], planform="free-form", points=_prongs(),
                              root_chord=None, span=None, tip_chord=None, sweep=None,
                              position=2.62, material=mat, count=1)
    assert not fin.shape().single_chord
    lam = _lam(vehicle, fin, 24, "auto")  # auto: unstructured, as the outline needs
    assert lam[:2] == pytest.approx([LEISSA[0]] * 2, rel=0.01)
    assert lam[2] == pytest.approx(LEISSA[1], rel=0.02)
    validation("forked fin (two square prongs), λ₁", f"Leissa 1973 {LEISSA[0]}",
               lam[0] / LEISSA[0] - 1, "1 %")
    validation("forked fin (two square prongs), λ₃", f"Leissa 1973 {LEISSA[1]}",
               lam[2] / LEISSA[1] - 1, "2 %")
    with pytest.raises(ConfigError, match="structured fin mesh needs every span station"):
        mesh_vehicle(dataclasses.replace(vehicle, fins=(fin,), mesh=dataclasses.replace(
            vehicle.mesh, fin_mesh="structured")))


def test_forked_fin_vehicle_flies_its_modal_flutter_is_refused(vehicle):
    # the whole vehicle with four forked fins: the model builds (rigid-body residual and
    # mass checks inside FEModel), the TN 4197-only flutter model needs no strips, the modal
    # one says why it cannot lay strips
    from flexrocket.aeroelastic.finmodel import fin_flutter_model, tn4197_fin_model

    fin = dataclasses.replace(vehicle.fins[0], planform="free-form",
                              points=OUTLINES["forked tip"], root_chord=None, span=None,
                              tip_chord=None, sweep=None)
    v = dataclasses.replace(vehicle, fins=(fin,))
    model = mesh_vehicle(v)
    assert model.element_kinds["rigid-link"] == 4 * len(model.metadata["fins"][0].root_ids)
    assert tn4197_fin_model(v, 0).planform.root_chord == pytest.approx(0.30)
    with pytest.raises(ConfigError, match="several chord pieces"):
        fin_flutter_model(model, v, 0)
