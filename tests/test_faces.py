"""Every face says the same of a case (issue 24): `flexrocket model`, `flexrocket aero` and the
Python API agree on the mass, the CG and the coefficients flown, for a case whose motor adds
its masses and whose ``[aero] drag`` table replaces the estimator's axial force.

References: the parametric vehicle's analytic mass properties with the motor's masses added
(`geometry.mass_properties`, checked against closed forms in test_geometry), and the drag
table itself (the numbers the user gave).
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from flexrocket.case import load_case, load_model
from flexrocket.cli import main
from flexrocket.geometry import mass_properties

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"


@pytest.fixture(scope="module")
def motor_case(tmp_path_factory):
    """The example without its motor point masses (the motor adds its case and grain), with a
    drag table C_A(M) = 0.9 − 0.1 M (power off) that no estimator would give."""
    tmp = tmp_path_factory.mktemp("faces")
    text = EXAMPLE.read_text()
    for name in ("motor-case", "propellant"):  # drop these [[point_mass]] tables
        text = re.sub(r'\[\[point_mass\]\]\nname = "' + name + r'".*?\n\n', "", text,
                      flags=re.S)
    text = re.sub(r"point_masses = \[[^\]]*\][^\n]*\n", "", text)
    here = EXAMPLE.parent.as_posix()
    text = text.replace('file = "motors/', f'file = "{here}/motors/')
    text = text.replace('source = "estimator"', 'source = "estimator"\ndrag = "drag.csv"')
    mach = np.arange(0.0, 3.01, 0.1)
    rows = [f"{m:.3f},{0.9 - 0.1 * m:.6f},{0.7 - 0.1 * m:.6f}" for m in mach]
    (tmp / "drag.csv").write_text("mach,ca_power_off,ca_power_on\n" + "\n".join(rows) + "\n")
    path = tmp / "case.toml"
    path.write_text(text)
    return path


def _json(capsys, *argv):
    assert main([*map(str, argv), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_model_face_holds_the_motor_masses(motor_case, capsys):
    case = load_case(motor_case)
    added = case.spec.motor.added_point_masses()
    assert {p.name for p in added} == {"motor-case", "motor-propellant"}
    bare = mass_properties(case.spec.vehicle)
    full = mass_properties(case.vehicle)
    assert full.mass == pytest.approx(bare.mass + sum(p.mass for p in added), rel=1e-12)
    out = _json(capsys, "model", motor_case)
    api = case.model().mass_properties()
    assert load_model(motor_case).n_dof == case.model().n_dof
    # the FE model's mass and CG are the parametric vehicle's, motor included (the nose's
    # varying section is meshed by beam elements: 5e-7 here)
    assert out["mass_kg"] == api.mass
    assert out["mass_kg"] == pytest.approx(full.mass, rel=1e-5)
    assert out["cg_m"] == pytest.approx(full.cg_station, rel=1e-4)
    assert out["mass_kg"] > bare.mass + 10.0  # the case and grain are there


def test_aero_face_gives_the_drag_table_that_flies(motor_case, capsys):
    out = _json(capsys, "aero", motor_case, "--mach", "0.5,1.5")
    np.testing.assert_allclose(out["total"]["ca"], [0.85, 0.75], rtol=1e-9)  # the table's
    assert out["components"]["fin-1"]["ca"] == [0.0, 0.0]
    assert any("drag table" in n for n in out["notes"])
    case = load_case(motor_case)
    api = case.aero_summary([0.5, 1.5])
    assert api["total"]["ca"] == out["total"]["ca"]
    assert api["cg_m"] == pytest.approx(out["cg_m"]) and api["cg_m"] == pytest.approx(
        mass_properties(case.vehicle).cg_station)
    # what flies: the flight vehicle's components at α = 0 sum to the same C_A
    fv = case.flight_vehicle(rigid=True)
    cs = fv.components
    flown = sum(c.table("ca", np.array([0.5, 1.5])) * c.table.reference_area
                for c in cs.components) / cs.reference_area
    np.testing.assert_allclose(flown, out["total"]["ca"], rtol=1e-9)
    # power on: the table's second column
    on = case.aero_tables(power_on=True)
    np.testing.assert_allclose(on.total("ca", np.array([0.5])), [0.65], rtol=1e-9)
    # and the normal-force slope the estimator gives is the same on every face
    np.testing.assert_allclose(out["total"]["cn_alpha_per_rad"],
                               case.aero_set.total("cn_alpha", np.array([0.5, 1.5])), rtol=1e-12)


def test_library_errors_name_parameters_and_the_cli_its_options(capsys):
    from flexrocket.errors import ParameterError
    from flexrocket.stability.sweep import SweepSpec

    with pytest.raises(ParameterError, match=r"^thickness: ") as info:
        SweepSpec(thickness=np.array([2e-3, 1e-3]), mach=np.array([1.0]))
    assert "--" not in str(info.value)
    case = load_case(EXAMPLE)
    with pytest.raises(ParameterError, match=r"^clamp: "):
        case.modes(clamp="fins")
    assert main(["sweep", str(EXAMPLE), "--thickness", "2mm,1mm", "--mach", "1.0"]) == 2
    assert "--thickness: values must be > 0 and increase" in capsys.readouterr().err
