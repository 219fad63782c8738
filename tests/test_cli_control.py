"""`flexrocket fly --controller` and the case file's control tables: the summary's
``control`` keys, the dataset's ``control_time`` variables, a controller from a Python file,
and bad tables named by key."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexrocket.cli import main
from flexrocket.errors import ConfigError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
CONTROL = '''
[sensors.rate_gyro]
signal = "gyro@station:2.6m"
noise_density = 1e-4
rate = "400 Hz"

[sensors.nav]
signal = "gnss"
rate = "10 Hz"

[actuators.gimbal]
signal = "tvc"
frequency = "25 Hz"
limit = "5 deg"
rate_limit = "300 deg/s"

[control]
controller = "pid"
rate = "400 Hz"
seed = 3
until = "3.5 s"

[[control.loop]]
measurement = "rate_gyro_y"
command = "gimbal_pitch"
kp = -0.1
ki = -0.5
notch = "56.6 Hz"

[[control.loop]]
measurement = "rate_gyro_z"
command = "gimbal_yaw"
kp = -0.1
ki = -0.5
notch = "56.6 Hz"
'''
LAW = '''
def make(case):
    """A controller file: the law returned by the factory, run at [control] rate."""
    def law(t, readings):
        return {"gimbal_pitch": -0.05 * readings["rate_gyro_y"],
                "gimbal_yaw": -0.05 * readings["rate_gyro_z"]}
    return law
'''


@pytest.fixture(scope="module")
def case_file(tmp_path_factory):
    from rocketpy_spec import without_recovery

    d = tmp_path_factory.mktemp("control")
    text = without_recovery(EXAMPLE.read_text())
    here = EXAMPLE.parent.as_posix()
    text = text.replace('file = "motors/', f'file = "{here}/motors/')
    text = text.replace("[flight]", "[flight]\nmax_time = \"4 s\"", 1)
    path = d / "tvc.toml"
    path.write_text(text + CONTROL)
    (d / "laws.py").write_text(LAW)
    return path


def _json(capsys, *argv) -> dict:
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_fly_with_the_case_controller_writes_its_record(case_file, capsys, tmp_path):
    out = _json(capsys, "fly", str(case_file), "--out", str(tmp_path))
    ctl = out["control"]
    assert ctl["controller"] == "pid" and ctl["rate_hz"] == 400.0
    assert ctl["samples"] == 3.5 * 400 + 2  # to one sample after until = 3.5 s, t = 0 included
    assert set(ctl["max_command"]) == {"gimbal_pitch", "gimbal_yaw"}
    assert 0 < ctl["max_position"]["gimbal_pitch"] <= np.radians(5.0) + 1e-12
    assert set(ctl["elastic_rms"]) == {"rate_gyro_x", "rate_gyro_y", "rate_gyro_z"}
    from flexrocket.netcdf import read_netcdf

    ds = read_netcdf(tmp_path / "flight.nc")
    for name in ("reading_rate_gyro_y", "reading_nav_z", "command_gimbal_pitch",
                 "actuator_gimbal_pitch", "saturated_gimbal_pitch", "elastic_rate_gyro_y"):
        assert ds[name].dims == ("control_time",), name
    assert ds["reading_nav_vz"].attrs["units"] == "m/s"
    assert ds.attrs["controller"] == "pid"
    # the GNSS at 10 Hz holds its reading between its samples
    nav = ds["reading_nav_z"].values
    assert np.unique(nav[~np.isnan(nav)]).size <= 4.0 * 10 + 2
    assert (tmp_path / "flight_control.png").stat().st_size > 10_000
    assert "key_node_force_n" in ds  # TVC alone leaves the aerodynamics as they are


def test_controller_none_and_a_file_controller(case_file, capsys):
    plain = _json(capsys, "fly", str(case_file), "--controller", "none", "--rigid")
    assert "control" not in plain
    filed = _json(capsys, "fly", str(case_file), "--controller", "laws.py:make", "--rigid")
    assert filed["control"]["controller"] == "laws.py:make"
    assert filed["control"]["max_command"]["gimbal_pitch"] > 0


def test_text_output_names_the_controller(case_file, capsys):
    assert main(["fly", str(case_file), "--rigid"]) == 0
    assert "control            pid at 400 Hz" in capsys.readouterr().out


def test_loads_of_a_controlled_flight_are_refused_clearly(case_file, capsys):
    assert main(["fly", str(case_file), "--rigid", "--loads"]) == 2
    assert "controlled flight" in capsys.readouterr().err


@pytest.mark.parametrize("table, match", [
    ({"sensors": {"g": {"signal": "gyro@cg", "noise": 1}}}, r"sensors.g: unknown key 'noise'"),
    ({"sensors": {"g": {"signal": "gyro"}}}, r"sensors.g.signal: 'gyro' needs a location"),
    ({"actuators": {"a": {"signal": "tvc", "limit": "-1 deg"}}}, r"actuators.a.limit"),
    ({"actuators": {"a": {"signal": "tvc", "frequency": "0 Hz"}}}, r"actuators.a.frequency"),
    ({"control": {"controller": "pid"}}, r"\[\[control.loop\]\]"),
    ({"control": {"controller": "lqr"}}, r"control.controller: expected pid, apogee"),
    ({"control": {"rate": "-3 Hz"}}, r"control.rate"),
    ({"control": {"loop": [{"command": "x"}]}}, r"control.loop\[0\]: .*measurement"),
    ({"control": {"controller": "apogee"}}, r"\[control.apogee\]"),
])
def test_bad_control_tables_are_named(table, match):
    from flexrocket.casefile import parse_actuators, parse_control, parse_sensors

    parse = {"sensors": parse_sensors, "actuators": parse_actuators,
             "control": parse_control}
    (key, value), = table.items()
    with pytest.raises(ConfigError, match=match):
        parse[key](value)


def test_validate_reports_a_bad_control_table(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(EXAMPLE.read_text().replace('file = "motors/',
                                                f'file = "{EXAMPLE.parent.as_posix()}/motors/')
                    + '\n[control]\ncontroller = "pid"\n')
    assert main(["validate", str(path)]) != 0
    assert "[[control.loop]]" in capsys.readouterr().out
