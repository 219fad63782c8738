"""The drop runs until the fall is quasi-steady and the gust's response has decayed, or says it
stopped before (issue 24); implausible dimensions are warned about.

Reference for "quasi-steady": the terminal velocity of the closed form drag = weight,
V_t = √(2 m g(h) / (ρ(h) S C_A(M))), at the fall's last state.
"""

from __future__ import annotations

import dataclasses
import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from flexrocket.aero.atmosphere import standard_atmosphere
from flexrocket.case import load_case
from flexrocket.cli import main
from flexrocket.dynamics.scenarios import drop_settling
from flexrocket.geometry import mass_properties, plausibility_warnings

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml"
G0, R_EARTH = 9.80665, 6_356_766.0


@pytest.fixture(scope="module")
def case():
    c = load_case(EXAMPLE)
    c.spec = dataclasses.replace(c.spec, drop=dataclasses.replace(c.spec.drop, duration=None,
                                                                   gust=None, altitude=10000.0))
    return c


def test_drop_runs_until_the_fall_is_terminal(case):
    # From 10 km without a gust: the first 30 s are still accelerating, so the drop is run
    # longer, until the airspeed has peaked (drag = weight) — at the terminal velocity.
    f = case.drop(rigid=True)
    s = f.summary["settling"]
    assert f.summary["settled"] and s["quasi_steady"] and s["gust_decayed"] is None
    assert f.summary["t_end_s"] > 30.0 and s["t_peak_s"] > 30.0
    ds = f.dataset.sel(time=s["t_peak_s"], method="nearest")
    h, mach, v = (float(ds[k].values) for k in ("altitude_m", "mach", "airspeed_mps"))
    atm = standard_atmosphere(h)
    aero = case.aero_set
    ca = float(aero.total("ca", np.array([mach]))[0])
    g = G0 * (R_EARTH / (R_EARTH + h)) ** 2
    v_t = np.sqrt(2 * mass_properties(case.vehicle).mass * g
                  / (float(atm.density) * aero.total.reference_area * ca))
    assert v == pytest.approx(v_t, rel=0.02)


def test_a_short_drop_says_it_stopped_before(case, capsys):
    f = case.drop(rigid=True, duration=5.0)
    assert f.summary["t_end_s"] == pytest.approx(5.0)
    assert not f.summary["settled"]
    assert "had not reached its terminal speed" in f.summary["settling"]["message"]
    assert main(["drop", str(EXAMPLE), "--rigid", "--duration", "4 s", "--altitude", "3000",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["t_end_s"] == pytest.approx(4.0) and out["settled"] is False
    assert main(["drop", str(EXAMPLE), "--duration=-1s"]) == 2
    assert "--duration" in capsys.readouterr().err


def test_gust_response_decay_is_judged_after_the_gust():
    t = np.linspace(0.0, 40.0, 401)
    v = np.full_like(t, 200.0)
    alpha = np.where((t > 20) & (t < 21), 3.0, 0.0) + 0.5 * np.exp(-(t - 21).clip(0))
    s = drop_settling(t, v, alpha, gust_start=20.0, gust_length=100.0)
    assert s.gust_end_s == pytest.approx(20.5) and s.gust_decayed and s.settled
    s = drop_settling(t[t <= 22], v[t <= 22], alpha[t <= 22], gust_start=20.0,
                      gust_length=100.0)
    assert s.gust_decayed is False and "not decayed" in s.message()


def test_implausible_dimensions_are_warned_about(tmp_path):
    text = EXAMPLE.read_text().replace('span = "0.15 m"', 'span = "13 m"')
    text = text.replace('material = "aluminium-6061-t6"\n\n[[point_mass]]',
                        'material = { E = "70 kPa", nu = 0.3, rho = "2.7 kg/m^3" }\n\n'
                        '[[point_mass]]', 1)
    text = text.replace('file = "motors/', f'file = "{EXAMPLE.parent.as_posix()}/motors/')
    path = tmp_path / "odd.toml"
    path.write_text(text)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        c = load_case(path)
    said = [str(w.message) for w in caught]
    assert any("fins[0].span: 13 m is 85.5 body diameters" in m for m in said), said
    assert any("fins[0].material: density 2.7 kg/m³" in m for m in said), said
    assert any("fins[0].material: Young's modulus" in m for m in said), said
    assert plausibility_warnings(load_case(EXAMPLE).spec.vehicle) == []
    assert c.spec.vehicle.fins[0].span == 13.0
