"""Command-line contract (DESIGN §10): `--json` keys, readable tables, errors as messages."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flexrocket.cli import main

EXAMPLE = str(Path(__file__).resolve().parents[1] / "examples" / "sounding_rocket.toml")


def run_json(capsys, *argv):
    assert main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_model_json_keys(capsys):
    out = run_json(capsys, "model", EXAMPLE)
    assert {"mass_kg", "cg_m", "inertia_cg_kgm2", "n_nodes", "n_dof", "groups"} <= set(out)
    assert 40 < out["mass_kg"] < 50 and 1.5 < out["cg_m"] < 2.5
    assert np.asarray(out["inertia_cg_kgm2"]).shape == (3, 3)
    assert out["groups"]["fin-1"] > 0


def test_modes_json_and_fin_root_clamp(capsys):
    out = run_json(capsys, "modes", EXAMPLE, "-n", "4")
    modes = out["modes"]
    assert [m["kind"] for m in modes[:6]] == ["rigid"] * 6
    assert {"index", "frequency_hz", "kind", "fin"} <= set(modes[0])
    out = run_json(capsys, "modes", EXAMPLE, "--clamp", "fin-roots", "-n", "8")
    kinds = [(m["kind"], m["fin"]) for m in out["modes"]]
    assert kinds[:4] == [("fin-flap", i) for i in (1, 2, 3, 4)]
    assert kinds[4:8] == [("fin-torsion", i) for i in (1, 2, 3, 4)]


def test_modes_reduce_json(capsys, tmp_path):
    body_file = tmp_path / "body.npz"
    out = run_json(capsys, "modes", EXAMPLE, "-n", "2", "--reduce",
                   "free-free:bending-y,bending-z+fin-root-clamped:flap",
                   "--save-body", str(body_file), "--plot", str(tmp_path / "shapes.png"))
    assert {"reduced_frequencies_hz", "P_norm", "H0_norm", "inertia_method"} <= set(out)
    assert len(out["shapes"]) == 6
    assert out["inertia_method"] == "consistent-nodal-cross"
    assert out["reduced_frequencies_hz"][0] == pytest.approx(out["full_frequencies_hz"][0],
                                                             rel=1e-6)
    assert body_file.exists() and (tmp_path / "shapes.png").stat().st_size > 10_000


def test_readable_tables(capsys):
    assert main(["modes", EXAMPLE, "-n", "2"]) == 0
    text = capsys.readouterr().out
    assert "bending-y" in text and "f [Hz]" in text


def test_errors_are_messages_not_tracebacks(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(EXAMPLE).read_text().replace('thickness = "3 mm"',
                                                     'thickness = "3 kg"'))
    assert main(["model", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "fins" in err and "length" in err
    assert main(["model", str(tmp_path / "missing.toml")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert main(["modes", EXAMPLE, "--reduce", "free-free:warp-drive"]) == 2
    assert "warp-drive" in capsys.readouterr().err


def test_aero_json_keys_and_plot(capsys, tmp_path):
    plot = tmp_path / "aero.png"
    out = run_json(capsys, "aero", EXAMPLE, "--mach", "0.3,0.9,1.5,2.5", "--plot", str(plot))
    assert out["mach"] == [0.3, 0.9, 1.5, 2.5]
    assert set(out["components"]) == {"body", "fin-1", "fin-2", "fin-3", "fin-4"}
    for entry in (*out["components"].values(), out["total"]):
        assert {"cn_alpha_per_rad", "cp_m", "ca"} <= set(entry)
    assert len(out["static_margin_cal"]) == 4 and min(out["static_margin_cal"]) > 0
    # Barrowman/OpenRocket at Mach 0.3 (RocketPy agrees, tests/test_estimator.py): ≈ 11.3 /rad.
    assert out["total"]["cn_alpha_per_rad"][0] == pytest.approx(11.29, rel=1e-2)
    assert plot.stat().st_size > 10_000
    assert main(["aero", EXAMPLE, "--mach", "0.3,fast"]) == 2
    assert "--mach" in capsys.readouterr().err
    assert main(["aero", EXAMPLE, "--source", "wind-tunnel:x.csv"]) == 2
    assert "wind-tunnel" in capsys.readouterr().err


def test_text_reports_come_from_the_result_objects(capsys):
    # the CLI prints what the results say of themselves (FEModel.text, FlexibleBody.text, …):
    # the same numbers as the --json keys
    out = run_json(capsys, "model", EXAMPLE)
    assert main(["model", EXAMPLE]) == 0
    text = capsys.readouterr().out
    assert f"mass       {out['mass_kg']:.4f} kg" in text
    assert f"DOF        {out['n_dof']}" in text
    spec = "free-free:bending-y,bending-z+fin-root-clamped:flap"
    out = run_json(capsys, "modes", EXAMPLE, "-n", "2", "--reduce", spec)
    assert main(["modes", EXAMPLE, "-n", "2", "--reduce", spec]) == 0
    text = capsys.readouterr().out
    assert f"reduced model: {len(out['shapes'])} shapes" in text
    assert f"{out['reduced_frequencies_hz'][0]:14.4f}" in text
    assert f"‖P‖ = {out['P_norm']:.4g}" in text
    assert main(["validate", EXAMPLE]) == 0
    assert "valid (every table parsed" in capsys.readouterr().out


def test_one_point_commands_take_one_thickness(capsys):
    # stability and linearize read --thickness in sweep's range grammar, holding one value
    assert main(["stability", EXAMPLE, "--mach", "1.5", "--thickness", "1mm:2mm:3"]) == 2
    err = capsys.readouterr().err
    assert "one thickness" in err and "got 3" in err
    assert main(["linearize", EXAMPLE, "--mach", "1.5", "--thickness", "1mm,2mm"]) == 2
    assert "one thickness" in capsys.readouterr().err
