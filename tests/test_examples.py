"""Every script in examples/ runs, and prints what the API gives for the same job (one number
each: the example ascent's apogee; the TVC plant's state count and first bending frequency)."""

from __future__ import annotations

import re
import runpy
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _run(script: str, tmp_path, monkeypatch, capsys) -> str:
    monkeypatch.chdir(tmp_path)  # what a script writes lands here
    runpy.run_path(str(EXAMPLES / script), run_name="__main__")
    return capsys.readouterr().out


def test_every_example_is_tested():
    assert sorted(p.name for p in EXAMPLES.glob("*.py")) == ["api_tour.py", "control_plant.py",
                                                             "tvc_control.py"]


def test_api_tour(tmp_path, monkeypatch, capsys):
    from flexrocket import load_case

    out = _run("api_tour.py", tmp_path, monkeypatch, capsys)
    apogee = float(re.search(r"apogee (\d+) m", out).group(1))
    ref = load_case(EXAMPLES / "sounding_rocket.toml").fly().summary["apogee_m"]
    assert apogee == pytest.approx(ref, abs=0.5)
    assert "TVC plant:" in out and "fin flutter at sea level" in out


def test_control_plant(tmp_path, monkeypatch, capsys):
    from flexrocket import load_case

    out = _run("control_plant.py", tmp_path, monkeypatch, capsys)
    n_states = int(re.search(r"(\d+) states", out).group(1))
    plant = load_case(EXAMPLES / "sounding_rocket.toml").plant(
        mach=0.6, altitude=2000.0, gamma=1.5707963267948966, powered=True, inputs=["tvc"],
        outputs=["gyro@station:1.2m", "accel@cg", "alpha"])
    assert n_states == len(plant.states)
    assert (tmp_path / "out" / "tvc_plant.mat").stat().st_size > 0


def test_the_readme_python_example(tmp_path, monkeypatch, capsys):
    # the README's first code block runs as written, from the repository root
    readme = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    code = re.search(r"```python\n(.*?)```", readme, re.S).group(1)
    monkeypatch.chdir(EXAMPLES.parent)
    exec(compile(code, "README.md", "exec"), {})
    out = capsys.readouterr().out
    apogee = float(re.search(r"^(\d+\.\d+) ", out, re.M).group(1))
    assert apogee > 1000.0 and "56.5" in out  # the apogee [m]; the first bending [Hz]


def test_tvc_control(tmp_path, monkeypatch, capsys):
    """A controller designed in python-control and flown: the flight's fitted elastic pole is
    the sampled-data loop's, within 2 % (frequency) and 5 % (growth rate)."""
    pytest.importorskip("control")
    out = _run("tvc_control.py", tmp_path, monkeypatch, capsys)
    pole = r"([+-][\d.]+) ± ([\d.]+)j"
    lin = [float(x) for x in re.search("least damped elastic pole " + pole, out).groups()]
    fit = [float(x) for x in re.search("fitted elastic pole " + pole, out).groups()]
    assert "(stable)" in out
    assert fit[1] == pytest.approx(lin[1], rel=0.02)
    assert fit[0] == pytest.approx(lin[0], rel=0.05)
