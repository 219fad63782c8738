"""`make demo` end to end on the example vehicle: every result file, and the report page with
every figure in it (the demo is the README's first command)."""

from __future__ import annotations

import json

import pytest
import xarray as xr

from flexrocket.demo import run_demo
from flexrocket.netcdf import read_netcdf

FILES = ("model.npz", "body.npz", "modes.nc", "frequencies.csv", "flight.nc",
         "flight_rigid.nc", "drop.nc", "sweep.nc", "tvc_plant.mat", "controlled_burn.nc",
         "flutter.nc",
         "montecarlo.nc", "loads.nc", "report.md", "report.html")
FIGURES = ("modes_free_free.png", "modes_fin_root.png", "aero.png", "flight.png", "drop.png",
           "stability_diagram.png", "bode.png", "csi.png", "controlled_burn.png",
           "flutter_vg_set1.png", "flutter_margins.png",
           "flutter_thickness.png", "loads.png", "montecarlo.png")


def test_demo_writes_every_result(tmp_path):
    out = run_demo("examples/sounding_rocket.toml", tmp_path)
    for name in FILES + FIGURES:
        assert (tmp_path / name).stat().st_size > 0, name
    assert not list(tmp_path.glob(".*"))  # no temporary file of the atomic writes is left
    page = (tmp_path / "report.html").read_text(encoding="utf-8")
    assert page.count("data:image/png;base64,") == len(FIGURES)
    assert "More figures" not in page  # each figure sits in the section that names it
    pytest.importorskip("meshio")
    for name in ("vtk/modes.vtu", "vtk/flight.pvd", "vtk/drop.pvd", "vtk/flight_0199.vtu"):
        assert (tmp_path / name).stat().st_size > 0, name
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "vtk/flight.pvd" in report
    assert ("reached its terminal speed" in report) == out["drop"]["settled"]
    # the dispersion section: the example's [dispersion] flown DEMO_RUNS times to landing
    assert "## Structural loads" in report and out["loads"]["critical"]["value"] > 0
    mc = out["montecarlo"]
    assert (mc["n_runs"], mc["n_failed"]) == (40, 0)
    assert "## Monte Carlo dispersion" in report and "1 σ:" in report
    assert 0 < mc["min_flutter_margin"]["p01"] <= mc["min_flutter_margin"]["p99"]
    assert mc["descent_rate_mps"]["mean"] > 0
    csi = out["control"]["csi"]["configs"]  # the CSI demonstration, and the controlled burn
    assert not csi["flexible"]["stable"] and csi["rigid"]["stable"] and csi["notch"]["stable"]
    assert "### Control–structure interaction" in report
    assert out["control"]["controlled_burn"]["samples"] > 1000
    fl = out["flutter"]["fin_sets"][0]
    assert fl["tn4197"]["flutter_speed_mps"] > 0
    json.dumps(out)  # the demo's summary is plain JSON
    with xr.open_dataset(tmp_path / "flutter.nc") as ds:
        assert "margin_tn4197_set1" in ds and "modal_flutter_speed_mps" in ds
    opened = open_every_output(tmp_path)
    assert {"flight_rigid.nc", "flight.nc", "drop.nc", "modes.nc", "sweep.nc", "flutter.nc",
            "montecarlo.nc", "loads.nc", "tvc_plant.mat", "model.npz", "body.npz"} <= opened
    # the rigid flight has no shapes: its q and qdot come back empty, with their dimensions
    rigid = read_netcdf(tmp_path / "flight_rigid.nc")
    assert rigid.sizes["shape"] == 0 and rigid["q"].dims == ("time", "shape")


def _engines() -> list[str]:
    """xarray's netCDF-3 engines installed here (scipy always; netcdf4 where installed)."""
    import importlib.util

    return ["scipy"] + (["netcdf4"] if importlib.util.find_spec("netCDF4") else [])


def open_every_output(root) -> set[str]:
    """Open every file under ``root`` with the reader its kind needs (xarray with each
    installed netCDF engine, SciPy's loadmat, NumPy, meshio, the csv module, matplotlib, a
    parser for XML and the text files), checking that something was read; the names read."""
    import csv
    import xml.etree.ElementTree as ET

    import matplotlib.image
    import numpy as np
    from scipy.io import loadmat

    done = set()
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        kind = path.suffix.lower()
        if kind == ".nc":
            for engine in _engines():
                with xr.open_dataset(path, engine=engine) as ds:
                    ds.load()
                    assert ds.sizes, (path, engine)
        elif kind == ".mat":
            assert loadmat(path)
        elif kind == ".npz":
            with np.load(path, allow_pickle=False) as z:
                assert z.files and all(z[k] is not None for k in z.files)
        elif kind in (".vtu",):
            meshio = pytest.importorskip("meshio")
            assert meshio.read(path).points.size
        elif kind in (".pvd",):
            assert ET.parse(path).getroot().find(".//DataSet") is not None
        elif kind == ".csv":
            with open(path, newline="", encoding="utf-8") as fh:
                assert len(list(csv.reader(fh))) > 1
        elif kind == ".png":
            assert matplotlib.image.imread(path).size
        elif kind in (".md", ".html", ".json", ".jsonl", ".txt"):
            assert path.read_text(encoding="utf-8")
        else:
            raise AssertionError(f"{path}: no reader for this kind of output")
        done.add(str(path.relative_to(root)))
    return done
