"""The case file's flight tables: defaults, and every wrong key, unit or value named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flexrocket.casefile import load_case_spec
from flexrocket.errors import ConfigError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
BASE = EXAMPLE.read_text().split("# ---- Flight")[0]
ENG = (EXAMPLE.parent / "motors" / "flexrocket-demo-N9500.eng").as_posix()
MOTOR = f'[motor]\nfile = "{ENG}"\n'


def write(tmp_path, extra: str) -> Path:
    p = tmp_path / "case.toml"
    p.write_text(BASE + "\n" + extra)
    return p


def test_the_example_case():
    spec = load_case_spec(EXAMPLE)
    m = spec.motor
    assert m.curve.designation == "N9500-FR"
    assert m.point_masses == ("motor-case", "propellant")
    assert m.propellant_mass == 17.0 and m.propellant_station == pytest.approx(2.32)
    assert m.position == pytest.approx(3.0)
    assert spec.launch.rail_length == 6.0 and spec.launch.guides == (1.2, 2.1)
    assert spec.launch.elevation == pytest.approx(np.radians(84))
    assert spec.drop.gust.amplitude == 10.0 and spec.drop.gust.start_time == 35.0
    assert np.allclose(spec.drop.gust.direction, [1, 0, 0], atol=1e-12)  # from the west
    assert spec.flight.rtol == 1e-6


def test_defaults_without_flight_tables(tmp_path):
    spec = load_case_spec(write(tmp_path, ""))
    assert spec.motor is None and spec.wind.is_calm
    assert spec.launch.rail_length == 6.0 and spec.launch.guides is None
    assert spec.drop.altitude == 3000.0 and spec.flight.output_rate == 200.0


def test_a_motor_that_adds_its_masses(tmp_path):
    spec = load_case_spec(write(tmp_path, MOTOR + 'position = "3.0 m"\n'))
    m = spec.motor
    assert m.propellant_mass == 17.0 and m.case_mass == pytest.approx(8.0)
    assert m.propellant_station == pytest.approx(3.0 - 0.6)  # the middle of the 1.2 m motor
    assert [p.name for p in m.added_point_masses()] == ["motor-case", "motor-propellant"]
    r, L = 0.07, 1.2
    assert m.propellant_inertia[1] == pytest.approx(17 * (3 * r * r + L * L) / 12)


@pytest.mark.parametrize("extra, match", [
    ("[moter]\nfile = 'x'\n", r"unknown table \[moter\] \(did you mean 'motor'\?\)"),
    (MOTOR + "positon = '3 m'\n", r"motor: unknown key 'positon' \(did you mean 'position'\?\)"),
    (MOTOR + "position = '3 kg'\n", r"motor.position: expected a length"),
    (MOTOR + "position = '9 m'\n", r"motor.position: the nozzle station 9 m is outside"),
    ("[motor]\nfile = 'nope.eng'\n", r"motor.file: no such file"),
    (MOTOR + "point_masses = ['case', 'propellant']\n", r"no point mass 'case'"),
    (MOTOR + "point_masses = ['propellant']\n", r"expected the names of two"),
    (MOTOR + "point_masses = ['motor-case', 'propellant']\npropellant_mass = '3 kg'\n",
     r"motor.propellant_mass: the point mass 'propellant' already gives it"),
    ("[launch]\nelevation = '120 deg'\n", r"launch.elevation: must be in"),
    ("[launch]\nguides = ['1 m']\n", r"launch.guides: expected 2 values"),
    # a latitude is in [-90, 90] deg; a longitude east or west, or on a 0-360 deg grid
    ("[launch]\nlatitude = 95\n", r"launch.latitude: expected a latitude in \[-90, 90\] deg"),
    ("[launch]\nlongitude = 400\n",
     r"launch.longitude: expected a longitude in \[-360, 360\] deg"),
    ("[wind]\nprofile = 'powerlaw'\nspeed = '3 m/s'\n", r"did you mean 'power-law'"),
    ("[wind]\nspeed = '3 m'\n", r"wind.speed: expected a velocity"),
    ("[[wind.gust]]\nspeed = '3 m/s'\nlength = '10 m'\n",
     r"wind.gust\[0\]: missing required key 'time'"),
    ("[wind.turbulence]\nintensity = ['1 m/s', '2 m/s']\n", r"one value or three"),
    ("[drop]\naltitude = '-5 m'\n", r"drop: altitude and duration must be > 0"),
    ("[flight]\nrtol = 2\n", r"flight.rtol: expected a tolerance"),
    ("[flight]\nto_ground = 'yes'\n", r"flight.to_ground: expected true or false"),
    ("[aero]\nout_of_range = 'wrap'\n", r"aero.out_of_range: expected one of error, clamp"),
    ("[aero]\nfin_roots = 1\n", r"aero.fin_roots: expected true or false"),
    ("[sweep]\nthickness = 3\n", r"sweep.thickness: expected START:STOP:COUNT"),
    ("[sweep]\nplanar_fin = 'bend'\n", r"sweep.planar_fin: expected one of torsion, flap"),
    ("[sweep]\nmachs = '1:2:3'\n", r"did you mean 'mach'"),
])
def test_bad_case_files_name_the_key(tmp_path, extra, match):
    p = write(tmp_path, extra)
    with pytest.raises(ConfigError, match=match) as exc:
        load_case_spec(p)
    assert str(p) in str(exc.value)


def test_drag_table(tmp_path):
    (tmp_path / "drag.csv").write_text("mach,ca_power_off,ca_power_on\n0,0.5,0.4\n2,0.6,0.5\n")
    spec = load_case_spec(write(tmp_path, "[aero]\ndrag = 'drag.csv'\n"))
    assert spec.aero.drag("ca", 1.0) == pytest.approx(0.55)
    assert spec.aero.drag("ca_on", 1.0) == pytest.approx(0.45)
    (tmp_path / "bad.csv").write_text("mach,cd\n0,x\n")
    with pytest.raises(ConfigError, match="bad.csv"):
        load_case_spec(write(tmp_path, "[aero]\ndrag = 'bad.csv'\n"))


def test_sweep_defaults(tmp_path, capsys):
    """[sweep] gives `flexrocket sweep` its grid; the command line overrides it, and a bad
    range names the case file's key."""
    from flexrocket.cli import main

    spec = load_case_spec(write(tmp_path, "[sweep]\nthickness = ['1 mm', '2.4 mm']\n"
                                     "mach = '1.5:2.5:2'\nmodel = 'planar'\n"))
    assert spec.sweep.thickness == "1 mm,2.4 mm" and spec.sweep.model == "planar"
    assert spec.sweep.planar_fin == "torsion" and spec.sweep.executor == "serial"
    p = write(tmp_path, "[sweep]\nmach = '1.5:2.5'\n")
    assert main(["sweep", str(p), "--json"]) == 2
    assert "sweep.mach: expected START:STOP:COUNT" in capsys.readouterr().err
