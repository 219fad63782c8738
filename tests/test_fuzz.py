"""Bad input, fuzzed (hypothesis): truncated, malformed, wrong-unit, out-of-range, NaN and huge
inputs to every FE reader (their fast paths and careful parsers), the thrust-curve and DATCOM
readers, and the case loader. Each must load, or fail with a `FlexrocketError` — one line that
names the file (readers) or the key (case file) — never an exception from inside NumPy, and
never a silently wrong value where a check can see it (a negative length, a NaN)."""

from __future__ import annotations

import math
import os
import re
import tomllib
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from flexrocket.casefile.flight import case_spec  # noqa: E402
from flexrocket.casefile.vehicle import load_vehicle, vehicle_from_dict  # noqa: E402
from flexrocket.errors import FlexrocketError  # noqa: E402
from flexrocket.fem.io import read_model, write_model  # noqa: E402
from flexrocket.fem.mesher import mesh_vehicle  # noqa: E402
from flexrocket.geometry import MeshSettings  # noqa: E402
from test_geometry import with_key  # noqa: E402
from test_io_fast_paths import fast_paths_off  # noqa: E402

EXAMPLE = Path("examples/sounding_rocket.toml")
DATA = Path(__file__).parent / "data"
# FLEXROCKET_FUZZ_EXAMPLES=500 for a longer run; the suite's default keeps it to seconds
FUZZ = settings(max_examples=int(os.environ.get("FLEXROCKET_FUZZ_EXAMPLES", "25")),
                deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
BAD_TOKENS = ["nan", "NaN", "inf", "-inf", "1e999", "-", "1.5D+03", "abc", "", "0x10", "1,5",
              "9" * 40, "-0", "1e-400", "+", "e5",
              # numbers a C parser reads short without a word (fast_matrix_market: 1.5)
              "1.5.3", "1.5-03", "1e5e3", "5-3", "1e-5.3", "+-2"]


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    """A small meshed model in every writable format: suffix → its files."""
    veh = load_vehicle(EXAMPLE)
    veh = replace(veh, mesh=MeshSettings(body_element_length=0.3, fin_chordwise=2,
                                         fin_spanwise=2))
    model = mesh_vehicle(veh)
    out = {}
    for suffix in (".mtx", ".matrix", ".pch", ".op4", ".inp"):
        d = tmp_path_factory.mktemp(suffix.strip("."))
        out[suffix] = [p.read_bytes() for p in write_model(model, d / f"m{suffix}")], \
            [p.name for p in write_model(model, d / f"m{suffix}")]
    return out


def _mutate(data: bytes, kind: str, where: float, token: str) -> bytes:
    text = data.decode("latin-1")
    if kind == "truncate":
        return data[: int(where * len(data))]
    lines = text.splitlines(keepends=True)
    i = min(int(where * len(lines)), len(lines) - 1)
    if kind == "drop-line":
        del lines[i]
    elif kind == "dup-line":
        lines.insert(i, lines[i])
    elif kind == "token":
        nums = list(re.finditer(r"[-+]?\d[\d.eEdD+-]*", text))
        if not nums:
            return data
        m = nums[min(int(where * len(nums)), len(nums) - 1)]
        return (text[: m.start()] + token + text[m.end():]).encode("latin-1")
    return "".join(lines).encode("latin-1")


MUTATION = st.tuples(st.sampled_from(["truncate", "drop-line", "dup-line", "token"]),
                     st.floats(0.0, 0.999), st.sampled_from(BAD_TOKENS), st.integers(0, 9))


def _assert_clean_failure(exc: BaseException, names: list[str]) -> None:
    assert isinstance(exc, FlexrocketError), f"{type(exc).__name__}: {exc}"
    msg = str(exc)
    assert msg and "\n" not in msg.strip(), msg
    assert any(n in msg for n in names) or "model" in msg.lower(), msg


@pytest.mark.parametrize("suffix", [".mtx", ".matrix", ".pch", ".op4", ".inp"])
def test_fe_readers_fail_cleanly(written, tmp_path, suffix):
    blobs, names = written[suffix]

    @FUZZ
    @given(MUTATION)
    def check(mutation):
        kind, where, token, which = mutation
        k = which % len(blobs)
        paths = []
        for j, (b, n) in enumerate(zip(blobs, names, strict=True)):
            p = tmp_path / n
            p.write_bytes(_mutate(b, kind, where, token) if j == k else b)
            paths.append(p)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                model = read_model(paths)
        except Exception as exc:  # noqa: BLE001 — what kind of exception is the test
            _assert_clean_failure(exc, names)
            return
        # a model that loads holds finite numbers only, and is the model the careful parsers
        # read: no fast path takes a file they would read otherwise
        assert np.all(np.isfinite(model.K.data)) and np.all(np.isfinite(model.M.data))
        assert np.all(np.isfinite(model.coords))
        with pytest.MonkeyPatch.context() as mp, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fast_paths_off(mp)
            careful = read_model(paths)
        assert np.array_equal(careful.dofs, model.dofs)
        assert (careful.K != model.K).nnz == 0 and (careful.M != model.M).nnz == 0

    check()


@pytest.mark.parametrize("name", ["motors/AeroTech_K828FJ.eng", "motors/Cesaroni_M1670.eng"])
def test_thrust_curves_fail_cleanly(tmp_path, name):
    from flexrocket.propulsion import read_thrust_curve

    data = (DATA / name).read_bytes()

    @FUZZ
    @given(MUTATION)
    def check(mutation):
        kind, where, token, _ = mutation
        p = tmp_path / Path(name).name
        p.write_bytes(_mutate(data, kind, where, token))
        try:
            curve = read_thrust_curve(p)
        except Exception as exc:  # noqa: BLE001
            _assert_clean_failure(exc, [p.name])
            return
        assert np.all(np.isfinite(curve.thrust)) and np.all(curve.thrust >= 0)
        assert np.all(np.diff(curve.time) > 0)

    check()


def test_datcom_reader_fails_cleanly(tmp_path):
    from flexrocket.aero.datcom import read_for006

    data = (DATA / "datcom" / "benchmarkDataForMissileDatcomData.dat").read_bytes()

    @FUZZ
    @given(MUTATION)
    def check(mutation):
        kind, where, token, _ = mutation
        p = tmp_path / "for006.dat"
        p.write_bytes(_mutate(data, kind, where, token))
        try:
            read_for006(p)
        except Exception as exc:  # noqa: BLE001
            _assert_clean_failure(exc, [p.name])

    check()


# ------------------------------------------------------------------ the case file

def _paths(doc, prefix=()):
    for k, v in doc.items():
        if isinstance(v, dict):
            yield from _paths(v, (*prefix, k))
        elif isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                yield from _paths(x, (*prefix, k, i))
        else:
            yield (*prefix, k)


DOC = tomllib.loads(EXAMPLE.read_text(encoding="utf-8"))
# the newer keys too: a transition section, a free-form fin set, the aerodynamics' options
DOC["body"][1]["aft_diameter"] = "0.12 m"
DOC["body"].insert(2, {"name": "flare", "length": "0.1 m", "outer_diameter": "0.12 m",
                       "aft_diameter": "0.152 m", "wall_thickness": "2 mm",
                       "material": "aluminium-6061-t6"})
DOC["body"][1]["length"] = "0.35 m"  # the same overall length
DOC["fins"] = [DOC["fins"], {"count": 3, "planform": "free-form",
                             "points": [[0, 0], [0.05, 0.08], [0.12, 0.08], [0.2, 0]],
                             "thickness": "2 mm", "position": "2.3 m",
                             "material": "g10-fr4"}]
DOC["aero"]["fin_profile"] = "square"
DOC["aero"]["roughness"] = "60 um"
KEYS = sorted(_paths(DOC), key=str)
VALUES = st.one_of(
    st.sampled_from([math.nan, math.inf, -1.0, 0.0, 1e300, -1e300, "", "3 kg", "-2 m", "nan m",
                     "1e999 m", "abc", True, [], [1, 2], {"x": 1}, "0.30 furlong"]),
    st.integers(-10**12, 10**12), st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12))


_DELETE = object()


def _run_and_read_back(spec) -> None:
    """A loaded case's short rigid drop, written and read back (every variable, every
    installed netCDF engine): what the fuzzed case runs, a user can open."""
    import importlib.util
    import tempfile

    import xarray as xr

    from flexrocket.case import Case
    from flexrocket.netcdf import read_netcdf

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        flight = Case(spec).drop(rigid=True, duration=0.5)
    engines = ["scipy"] + (["netcdf4"] if importlib.util.find_spec("netCDF4") else [])
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "drop.nc"
        flight.to_netcdf(path)
        for engine in engines:
            back = read_netcdf(path, engine=engine)
            assert set(back.variables) == set(flight.dataset.variables)
            for name in ("time", "altitude_m", "q"):
                xr.testing.assert_equal(back[name], flight.dataset[name])


@FUZZ
@given(st.sampled_from(KEYS), st.one_of(VALUES, st.just(_DELETE)))
def test_case_loader_fails_cleanly(path, value):
    doc = with_key(DOC, path, value, _DELETE)
    try:
        vehicle = vehicle_from_dict(doc, source="case.toml")
        spec = case_spec(EXAMPLE, vehicle)
        _run_and_read_back(spec)
    except Exception as exc:  # noqa: BLE001
        assert isinstance(exc, FlexrocketError), f"{path}={value!r}: {type(exc).__name__}: {exc}"
        msg = str(exc)
        assert msg and "\n" not in msg.strip()
        return
    # loaded: a dimension that was made negative or non-finite must not have got through
    key = path[-1]
    if key in ("length", "outer_diameter", "wall_thickness", "root_chord", "span",
               "thickness", "mass") and isinstance(value, float | int) and not isinstance(
            value, bool):
        assert math.isfinite(value) and value > 0, f"{path} = {value!r} was accepted"


def test_openrocket_reader_and_converter_fail_cleanly(tmp_path):
    from flexrocket.openrocket.convert import design_to_case
    from flexrocket.openrocket.reader import read_ork

    data = (DATA / "openrocket" / "rocket_with_elliptical_fins.ork").read_bytes()
    # the design part only (the stored time series is 90 % of the file): mutations land in
    # the components, and the data points are fuzzed by the truncations
    head = data[: data.index(b"<simulations>")] + b"</openrocket>\n"

    @FUZZ
    @given(MUTATION, st.booleans())
    def check(mutation, design_only):
        kind, where, token, _ = mutation
        src = head if design_only else data
        p = tmp_path / "rocket.ork"
        p.write_bytes(_mutate(src, kind, where, token))
        try:
            design_to_case(read_ork(p))
        except Exception as exc:  # noqa: BLE001
            _assert_clean_failure(exc, [p.name, "ellipticalfinset", "nosecone", "bodytube",
                                        "transition", "masscomponent", "simulation", "motor",
                                        "stage", "fin set", "material"])

    check()
