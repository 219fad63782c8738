"""Missile DATCOM readers against the test data (``tests/data``).

References: ``tests/data/SOURCES.md`` section "datcom/" (the for006 longitudinal table,
CL/CD, CNA/CMA at Mach 2, the for004 layout and values) and
``tests/data/acceptance/SOURCES.md`` (Tudat's benchmark_0..4 decoding of the for004 file
and the synthetic testFileMissileDatcomReader.dat). Values not listed there (dynamic
derivatives, X-C.P.) are quoted from the for006 listing itself, page given.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from flexrocket.aero.datcom import DatcomCase, read_for006
from flexrocket.aero.datcom_convert import to_aero_table
from flexrocket.aero.datcom_files import case_from_for004, read_for004, read_for042
from flexrocket.aero.table import OutOfRangeError
from flexrocket.errors import ConfigError

FT = 0.3048
MACH = [2.0, 3.0, 3.5, 4.0]
ALPHA = [0.0, 5.0, 10.0, 15.0, 20.0]

# SOURCES.md, datcom/: for006 "STATIC AERODYNAMICS FOR BODY-FIN SET 1", longitudinal table
CN = [[0, 1.065, 2.406, 4.238, 6.429], [0, 0.846, 2.150, 3.854, 5.499],
      [0, 0.794, 2.104, 3.595, 5.190], [0, 0.755, 2.020, 3.398, 4.953]]
CM = [[0, -3.555, -6.706, -9.148, -11.662], [0, -1.666, -3.214, -4.816, -6.629],
      [0, -1.228, -2.454, -3.757, -5.321], [0, -0.926, -1.931, -3.043, -4.455]]
CA = [[0.525, 0.521, 0.511, 0.494, 0.471], [0.408, 0.408, 0.408, 0.407, 0.405],
      [0.370, 0.370, 0.372, 0.375, 0.378], [0.339, 0.340, 0.343, 0.349, 0.356]]
CL_M2 = [0, 1.015, 2.281, 3.966, 5.880]
CD_M2 = [0.525, 0.612, 0.921, 1.574, 2.642]
CNA_M2 = [10.6321, 13.7752, 18.1397, 23.0251, 27.1929]
CMA_M2 = [-43.1029, -38.3813, -31.9208, -28.3945, -29.2297]
# SOURCES.md: for004 CN(alpha = 5 deg) at each Mach
CN5_FOR004 = [1.064968, 0.845874, 0.793951, 0.754583]

# Tudat benchmark_* columns (acceptance/SOURCES.md: 33 columns; order of Tudat's
# MissileDatcomData enums): alpha [rad], Mach, 11 static (derivatives per rad), 20 dynamic
BENCH_STATIC = ["CN", "CM", "CA", "CY", "CLN", "CLL", "CNA", "CMA", "CYB", "CLNB", "CLLB"]
BENCH_DYNAMIC = ["CNQ", "CMQ", "CAQ", "CYQ", "CLNQ", "CLLQ", "CNR", "CMR", "CAR", "CYR", "CLNR",
                 "CLLR", "CNP", "CMP", "CAP", "CYP", "CLNP", "CLLP", "CNAD", "CMAD"]


@pytest.fixture(scope="module")
def for006(fixtures):
    return fixtures / "datcom" / "benchmarkDataForMissileDatcomData.dat"


@pytest.fixture(scope="module")
def for004(fixtures):
    return fixtures / "datcom" / "inputForBenchMarkMissileDatcomData.dat"


@pytest.fixture(scope="module")
def listing(for006):
    return read_for006(for006)


@pytest.fixture(scope="module")
def bodyfin(listing) -> DatcomCase:
    return listing.case("body-fin-1")


def _lines(path) -> list[str]:
    return path.read_text().splitlines()


def _write(tmp_path, lines, name="for006.dat"):
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n")
    return p


# ------------------------------------------------------------------------------ for006 listing


def test_for006_configurations_units_reference(listing, bodyfin):
    assert listing.configurations == ["body-fin-1", "body"]
    assert bodyfin.number == 1 and bodyfin.case_id == "body-tail configuration"
    assert bodyfin.units == ("FT", "RAD")                          # DIM FT, DERIV RAD
    ref = bodyfin.reference                                       # $REFQ echo
    assert (ref.sref, ref.lref, ref.latref, ref.xcg) == (0.1963, 0.5, 0.5, 4.0)
    np.testing.assert_array_equal(bodyfin.mach, MACH)
    np.testing.assert_array_equal(bodyfin.alpha_deg, ALPHA)
    assert bodyfin.nose_station == 0.0
    nl = bodyfin.inputs
    assert nl["FLTCON"]["REN"] == [0.7e6] * 4 and nl["FLTCON"]["BETA"] == [0.0]
    assert nl["AXIBOD"]["LNOSE"] == [1.5] and nl["AXIBOD"]["LCENTR"] == [6.5]
    assert nl["FINSET1"]["PHIF"] == [0.0, 90.0, 180.0, 270.0]
    assert nl["FINSET1"]["CHORD"] == [0.6667, 0.333]


def test_for006_body_fin_longitudinal_table(bodyfin):
    st = bodyfin.static
    np.testing.assert_allclose(st["CN"], CN, atol=1e-12)
    np.testing.assert_allclose(st["CM"], CM, atol=1e-12)
    np.testing.assert_allclose(st["CA"], CA, atol=1e-12)
    np.testing.assert_allclose(st["CL"][0], CL_M2, atol=1e-12)
    np.testing.assert_allclose(st["CD"][0], CD_M2, atol=1e-12)
    np.testing.assert_allclose(st["CNA"][0], CNA_M2, atol=1e-12)
    np.testing.assert_allclose(st["CMA"][0], CMA_M2, atol=1e-12)
    # lateral columns present (zero for this symmetric case); listing page 14: CYB, CLNB at α=0
    assert np.all(np.abs(st["CY"]) < 1e-12)
    assert st["CYB"][0, 0] == -10.7431 and st["CLNB"][0, 0] == 41.0840
    # listing page 55, Mach 4: X-C.P. column
    np.testing.assert_allclose(st["XCP"][3], [-1.767, -1.227, -0.956, -0.895, -0.899])


def test_for006_xcp_is_cm_over_cn(bodyfin):
    """The listing's X-C.P. (ref. lengths from the moment centre, negative aft) is CM/CN, and
    CMA/CNA at α = 0 — the sign convention to_aero_table relies on."""
    st = bodyfin.static
    cn, cm, xcp = st["CN"][:, 1:], st["CM"][:, 1:], st["XCP"][:, 1:]
    tol = 5e-4 * (1 / np.abs(cn) + np.abs(cm) / cn**2) + 5e-4      # 3-decimal rounding
    assert np.all(np.abs(xcp - cm / cn) <= tol)
    np.testing.assert_allclose(st["XCP"][:, 0], st["CMA"][:, 0] / st["CNA"][:, 0], atol=6e-4)


def test_for006_dynamic_derivatives(listing, bodyfin):
    dyn = bodyfin.dynamic
    assert sorted(dyn) == ["CAQ", "CLLP", "CLLR", "CLNP", "CLNR", "CMAD", "CMQ", "CNAD", "CNQ",
                           "CYP", "CYR"]
    # listing pages 17-18 (Mach 2) and 59-60 (Mach 4), body + 1 fin set
    np.testing.assert_allclose(dyn["CNQ"][0], [133.392, 121.825, 107.505, 95.554, 84.879])
    np.testing.assert_allclose(dyn["CMQ"][0], [-979.295, -893.120, -786.427, -697.388, -617.845])
    np.testing.assert_allclose(dyn["CNAD"][0], [48.162] * 5)
    np.testing.assert_allclose(dyn["CMAD"][0], [-106.948] * 5)
    np.testing.assert_allclose(dyn["CLLP"][0], [-18.655, -18.985, -18.674, -18.009, -17.206])
    np.testing.assert_allclose(dyn["CLLP"][3], [-9.144, -9.528, -10.358, -11.114, -11.730])
    np.testing.assert_allclose(dyn["CYR"][3], [89.037, 85.963, 81.971, 78.847, 77.151])
    # body alone: only dynamic derivatives (its static data is PART partial output only)
    body = listing.case("body")
    assert body.static == {}
    np.testing.assert_allclose(body.dynamic["CNQ"][[0, 3]], [[19.253] * 5, [15.813] * 5])
    np.testing.assert_allclose(body.dynamic["CNAD"][[0, 3]], [[37.496] * 5, [33.767] * 5])
    np.testing.assert_allclose(body.dynamic["CMQ"][[0, 3]], [[-128.575] * 5, [-103.593] * 5])
    np.testing.assert_allclose(body.dynamic["CLNR"][0], [-152.927] * 5)
    with pytest.raises(ConfigError, match="no static coefficients"):
        to_aero_table(body)


# ------------------------------------------------------------------------------ to_aero_table


def test_to_aero_table_si_and_derivatives(bodyfin):
    t = to_aero_table(bodyfin)
    assert t.name == "body-fin-1" and "case 1" in t.source
    assert t.reference_area == pytest.approx(0.1963 * FT**2, rel=1e-12)   # 0.018236866752 m²
    assert t.reference_length == pytest.approx(0.5 * FT, rel=1e-12)       # 0.1524 m
    assert t.moment_reference == pytest.approx(4.0 * FT, rel=1e-12)       # 1.2192 m
    np.testing.assert_allclose(t.alpha, np.radians(ALPHA), rtol=1e-15)
    assert t.coefficients["cn_alpha"][0] == pytest.approx(10.6321)        # DERIV RAD: as printed
    assert t.coefficients["cm_alpha"][0] == pytest.approx(-43.1029)
    np.testing.assert_allclose(t.coefficients["cn"], CN)
    np.testing.assert_allclose(t.coefficients["ca"], CA)
    np.testing.assert_allclose(t("cn", 2.0, math.radians(5.0)), 1.065, rtol=1e-12)
    np.testing.assert_allclose(t("ca", 3.5, 0.0), 0.370, rtol=1e-12)
    for key, val in (("cnq", 133.392), ("cmq", -979.295), ("cn_alphadot", 48.162),
                     ("cm_alphadot", -106.948), ("clp", -18.655)):
        assert t.coefficients[key].shape == (4,)
        assert t.coefficients[key][0] == pytest.approx(val)


def test_to_aero_table_cp_convention(bodyfin):
    """cp [m from the nose tip] = XCG − (CMα/CNα)·LREF, i.e. XCG − XCP·LREF with the printed
    X-C.P. at α = 0 (−4.054 at Mach 2 → 4 + 2.027 = 6.027 ft)."""
    t = to_aero_table(bodyfin)
    cp = t.coefficients["cp"]
    st = bodyfin.static
    expected = (4.0 - st["CMA"][:, 0] / st["CNA"][:, 0] * 0.5) * FT
    np.testing.assert_allclose(cp, expected, rtol=1e-12)
    np.testing.assert_allclose(cp, (4.0 - st["XCP"][:, 0] * 0.5) * FT, atol=5e-4 * 0.5 * FT)
    assert cp[0] == pytest.approx(6.027 * FT, abs=1e-3 * FT)
    assert np.all(cp > t.moment_reference)          # statically stable: cp aft of the cg
    assert np.all(cp < 8.0 * FT)                    # inside the 8 ft body
    # a nose tip at station 1 ft moves every station 1 ft forward
    t1 = to_aero_table(bodyfin, nose_station=1.0)
    assert t1.moment_reference == pytest.approx(3.0 * FT)
    np.testing.assert_allclose(t1.coefficients["cp"], cp - FT, rtol=1e-12)


def test_to_aero_table_interpolation_and_range(bodyfin):
    t = to_aero_table(bodyfin)
    cna = t.coefficients["cn_alpha"]
    np.testing.assert_allclose(t("cn_alpha", MACH), cna, rtol=1e-14)
    mid = t("cn_alpha", 2.5)
    assert min(cna[:2]) < mid < max(cna[:2])        # PCHIP: no overshoot
    v = t("cn", 3.25, math.radians(7.5))
    assert min(CN[1][1], CN[2][2]) < v < max(CN[1][2], CN[2][2])
    with pytest.raises(OutOfRangeError):
        t("cn_alpha", 1.5)
    clamped = to_aero_table(bodyfin, out_of_range="clamp")
    with pytest.warns(UserWarning, match="clamped"):
        assert clamped("cn_alpha", 5.0) == pytest.approx(cna[-1])
    flat = to_aero_table(bodyfin, alpha_axis=False)
    assert flat.alpha is None and "cn" not in flat.coefficients
    np.testing.assert_allclose(flat.coefficients["ca"], [0.525, 0.408, 0.370, 0.339])


def test_to_aero_table_degree_and_inch_units(bodyfin):
    d = math.pi / 180
    deg = dataclasses.replace(
        bodyfin, units=("IN", "DEG"),
        static={k: (v * d if k in ("CNA", "CMA", "CYB", "CLNB", "CLLB") else v)
                for k, v in bodyfin.static.items()},
        dynamic={k: v * d for k, v in bodyfin.dynamic.items()})
    t, r = to_aero_table(deg), to_aero_table(bodyfin)
    assert t.reference_length == pytest.approx(0.5 * 0.0254)
    assert t.reference_area == pytest.approx(0.1963 * 0.0254**2)
    for key in ("cn_alpha", "cm_alpha", "cnq", "cmq", "cn_alphadot", "cm_alphadot", "clp"):
        np.testing.assert_allclose(t.coefficients[key], r.coefficients[key], rtol=1e-13)


def test_to_aero_table_slope_without_derivative_table(bodyfin):
    st = {k: v for k, v in bodyfin.static.items() if k not in ("CNA", "CMA")}
    t = to_aero_table(dataclasses.replace(bodyfin, static=st))
    ref = bodyfin.static["CNA"][:, 0]
    np.testing.assert_allclose(t.coefficients["cn_alpha"], ref, rtol=0.05)


def test_to_aero_table_missing_values(bodyfin):
    cn = bodyfin.static["CN"].copy()
    cn[1, 4] = np.nan
    case = dataclasses.replace(bodyfin, static={**bodyfin.static, "CN": cn})
    with pytest.raises(ConfigError, match=r"cn .*Mach 3, α 20"):
        to_aero_table(case)
    with pytest.warns(UserWarning, match="dropped"):
        t = to_aero_table(case, missing="drop_alpha")
    np.testing.assert_allclose(np.degrees(t.alpha), ALPHA[:4])
    t = to_aero_table(case, missing="drop_coefficient")
    assert "cn" not in t.coefficients and "cm" in t.coefficients


def test_for006_markers_and_blanks_are_nan(tmp_path, for006):
    lines = _lines(for006)
    assert lines[458].split()[:4] == ["5.00", "1.065", "-3.555", "0.521"]       # page 13
    lines[458] = lines[458].replace("    0.521", "         ")                     # blank CA
    lines[459] = lines[459].replace("   -6.706", "    *****")                     # CM
    lines[460] = lines[460].replace("    4.238", "      NDM")                     # CN
    case = read_for006(_write(tmp_path, lines)).case("body-fin-1")
    assert math.isnan(case.static["CA"][0, 1]) and math.isnan(case.static["CM"][0, 2])
    assert math.isnan(case.static["CN"][0, 3])
    assert case.static["CY"][0, 1] == 0.0 and case.static["CN"][0, 1] == 1.065
    with pytest.raises(ConfigError, match="missing"):
        to_aero_table(case)
    with pytest.warns(UserWarning):
        t = to_aero_table(case, missing="drop_alpha")
    np.testing.assert_allclose(np.degrees(t.alpha), [0.0, 20.0])


# ------------------------------------------------------------------------------ damaged listings


@pytest.mark.parametrize("cut", [1455, 1460, 1480, 1300, 900])
def test_truncated_for006_raises_with_page_and_line(tmp_path, for006, cut):
    lines = _lines(for006)[:cut]
    with pytest.raises(ConfigError, match=r"page \d+, line \d+"):
        read_for006(_write(tmp_path, lines))
    # the structural checks catch it even if the end-of-job line survives
    with pytest.raises(ConfigError, match=r"(page \d+, )?line \d+") as err:
        read_for006(_write(tmp_path, [*lines, "    *** END OF JOB ***"]))
    assert "truncated" in str(err.value) or "no rows" in str(err.value)


def test_truncated_mid_table_names_the_table(tmp_path, for006):
    lines = _lines(for006)
    # Mach 4 static table, page 55: keep rows α = 0, 5, 10 only
    k = next(i for i, s in enumerate(lines) if "PAGE  55" in s)
    head = next(i for i in range(k, k + 20) if lines[i].split()[:2] == ["ALPHA", "CN"])
    cut = [*lines[:head + 5], "    *** END OF JOB ***"]
    with pytest.raises(ConfigError, match=rf"page 55, line {head + 5}: .*Mach 4: column CN has "
                                          rf"no row for α = 15°"):
        read_for006(_write(tmp_path, cut))


def test_listing_without_blocks(tmp_path, for006):
    with pytest.raises(ConfigError, match="no 'STATIC AERODYNAMICS"):
        read_for006(_write(tmp_path, [*_lines(for006)[:100], " *** END OF JOB ***"]))


def test_unreadable_row_names_page_and_line(tmp_path, for006):
    lines = _lines(for006)
    lines[458] = lines[458].replace("1.065", "1.0x5")
    with pytest.raises(ConfigError, match=r"page 13, line 459: cannot read table row"):
        read_for006(_write(tmp_path, lines))


@pytest.mark.parametrize("title, name", [
    ("BODY ALONE", "body"), ("BODY-FIN SET 1", "body-fin-1"),
    ("BODY-FIN SET 1 AND 2", "body-fin-1-2"), ("BODY + 1 FIN SET", "body-fin-1"),
    ("BODY + 2 FIN SETS", "body-fin-1-2"), ("FIN SET 2", "fin-2"),
])
def test_configuration_names(title, name):
    from flexrocket.aero.datcom import _config_name

    assert _config_name(title) == name


def test_require_end(tmp_path, for006):
    lines = _lines(for006)
    short = [*lines[:-1], ""]                       # the listing is complete but for the end line
    with pytest.raises(ConfigError, match="END OF JOB"):
        read_for006(_write(tmp_path, short))
    assert read_for006(_write(tmp_path, short), require_end=False).configurations == [
        "body-fin-1", "body"]


def test_not_a_listing(tmp_path):
    with pytest.raises(ConfigError, match="not a Missile DATCOM"):
        read_for006(_write(tmp_path, ["hello", "world"]))


def test_page_break_inside_a_table(tmp_path, for006, bodyfin):
    """A table continued on a new page, with or without a repeated header and flight
    conditions, reads as one table."""
    lines = _lines(for006)
    k = 460                                                          # after the α = 10 row
    assert "PAGE  13" in lines[444] and "BODY-FIN SET 1" in lines[446]
    assert lines[455].split()[:2] == ["ALPHA", "CN"] and lines[459].split()[0] == "10.00"
    banner = [lines[443], lines[444].replace("PAGE  13", "PAGE  99"), lines[445], lines[446], ""]
    bare = lines[:k] + banner + lines[k:]                            # rows only on the new page
    case = read_for006(_write(tmp_path, bare, "bare.dat")).case("body-fin-1")
    np.testing.assert_array_equal(case.static["CN"], bodyfin.static["CN"])
    np.testing.assert_array_equal(case.static["XCP"], bodyfin.static["XCP"])
    repeated = lines[:k] + banner + lines[447:457] + lines[k:]       # conditions + header again
    case = read_for006(_write(tmp_path, repeated, "rep.dat")).case("body-fin-1")
    np.testing.assert_array_equal(case.static["CM"], bodyfin.static["CM"])


def test_several_cases(tmp_path, for006):
    lines = _lines(for006)
    body = lines[77:-1]                                              # case 1 pages, no end line
    second = [s.replace("CASE   1", "CASE   2").replace("XCG=4.0", "XCG=4.5")
              .replace("body-tail configuration", "second case") for s in body]
    out = read_for006(_write(tmp_path, [*lines[:-1], *second, lines[-1]]))
    with pytest.raises(ConfigError, match="give number="):
        out.case("body-fin-1")
    c1, c2 = out.case("body-fin-1", 1), out.case("body-fin-1", number=2)
    assert c2.case_id == "second case" and c2.reference.xcg == 4.5 and c1.reference.xcg == 4.0
    np.testing.assert_array_equal(c1.static["CN"], c2.static["CN"])
    with pytest.raises(ConfigError, match="no configuration"):
        out.case("body-fin-2")


# ------------------------------------------------------------------------------ for004


def test_for004_layout_and_values(for004):
    d = read_for004(for004)
    assert len(d["blocks"]) == 4 and d["nalpha"] == 5 and d["nmach"] == 4
    assert {k: v.size for k, v in d["blocks"][0].items()} == {"FLC": 144, "SB1": 220, "DB1": 400}
    np.testing.assert_array_equal(d["mach"], MACH)
    np.testing.assert_array_equal(d["alpha_deg"], ALPHA)
    np.testing.assert_array_equal(d["reynolds"], [7e5] * 4)
    st = d["static"]
    np.testing.assert_array_equal(st["CN"][:, 1], CN5_FOR004)                # SOURCES.md
    assert st["CM"][0, 1] == -3.555418 and st["CA"][0, 0] == 0.524831
    # SB1 derivatives are per degree: 0.185566/deg = 10.6321/rad
    assert d["blocks"][0]["SB1"][120] == 0.185566
    assert st["CNA"][0, 0] == pytest.approx(10.6321, abs=5e-5)


def test_for004_matches_for006(for004, bodyfin):
    d = read_for004(for004)
    for name in ("CN", "CM", "CA", "CY", "CLN", "CLL"):                      # 3 decimals
        np.testing.assert_allclose(d["static"][name], bodyfin.static[name], atol=5e-4 + 1e-9)
    for name in ("CNA", "CMA", "CYB", "CLNB", "CLLB"):                       # 4 decimals
        np.testing.assert_allclose(d["static"][name], bodyfin.static[name], atol=1e-4)
    for name, arr in bodyfin.dynamic.items():                                # 3 decimals
        np.testing.assert_allclose(d["dynamic"][name], arr, atol=5e-4 + 1e-9)
    # the same AeroTable through either route (for004 gives 6 digits)
    c4 = case_from_for004(d, sref=0.1963, lref=0.5, xcg=4.0, length_unit="ft",
                          configuration="body-fin-1")
    t4, t6 = to_aero_table(c4), to_aero_table(bodyfin)
    assert t4.reference_area == t6.reference_area
    for key in t6.coefficients:
        np.testing.assert_allclose(t4.coefficients[key], t6.coefficients[key], rtol=1e-3,
                                   atol=5e-4)


@pytest.mark.parametrize("ia", range(5))
def test_for004_matches_tudat_benchmark(fixtures, for004, ia):
    bench = np.loadtxt(fixtures / "acceptance" / "datcom" / f"benchmark_{ia}")
    assert bench.shape == (4, 33)
    d = read_for004(for004)
    mine = np.column_stack(
        [np.full(4, math.radians(d["alpha_deg"][ia])), d["mach"]]
        + [d["static"][n][:, ia] for n in BENCH_STATIC]
        + [d["dynamic"][n][:, ia] for n in BENCH_DYNAMIC])
    np.testing.assert_allclose(mine, bench, rtol=1e-8, atol=1e-12)


def test_for004_synthetic_reader_file(fixtures):
    path = fixtures / "acceptance" / "datcom" / "testFileMissileDatcomReader.dat"
    d = read_for004(path, decode=False)
    assert len(d["blocks"]) == 2
    for rep in d["blocks"]:
        np.testing.assert_array_equal(rep["FLC"], np.arange(1, 145))
        np.testing.assert_array_equal(rep["SB1"], np.arange(1, 221))
        np.testing.assert_array_equal(rep["DB1"], np.arange(1, 401))
    with pytest.raises(ConfigError, match="NMACH = 24"):
        read_for004(path)                                     # 1..n is not a physical case


def test_for004_truncated(tmp_path, for004):
    lines = _lines(for004)[:-3]
    with pytest.raises(ConfigError, match=r"line 346: block DB1 declares 400 values, 376"):
        read_for004(_write(tmp_path, lines, "for004.dat"))


# ------------------------------------------------------------------------------ for042.csv


def _for042_text(case: DatcomCase, *, rad_flag: bool = True, case_no: str = "1") -> str:
    """A for042.csv-style file: SIZES line, quoted upper-case headers in a shuffled order,
    trailing commas."""
    ref = case.reference
    cols = ["CASE", "MACH", "SREF", "XCG", "LREF", "LATREF", "ALPHA"]
    if rad_flag:
        cols.append("RAD?")
    names = sorted(case.static) + sorted(case.dynamic)
    rng = np.random.default_rng(1)
    names = [names[i] for i in rng.permutation(len(names))]
    cols += names
    out = [f"SIZES,'NALPHA',{case.alpha_deg.size},'NMACH',{case.mach.size},",
           ",".join(f"'{'X-C.P.' if c == 'XCP' else c}'" for c in cols) + ","]
    for im, m in enumerate(case.mach):
        for ia, a in enumerate(case.alpha_deg):
            row = {"CASE": case_no, "MACH": repr(float(m)), "SREF": repr(ref.sref),
                   "XCG": repr(ref.xcg), "LREF": repr(ref.lref), "LATREF": repr(ref.latref),
                   "ALPHA": repr(float(a)), "RAD?": "T"}
            for n in names:
                row[n] = repr(float(case.coefficient(n)[im, ia]))
            out.append(",".join(row[c] for c in cols) + ",")
    return "\n".join(out) + "\n"


def test_for042_round_trip(tmp_path, bodyfin):
    p = tmp_path / "for042.csv"
    p.write_text(_for042_text(bodyfin))
    got = read_for042(p, configuration="body-fin-1").case("body-fin-1")
    assert got.units == ("FT", "RAD") and got.reference == bodyfin.reference
    np.testing.assert_array_equal(got.mach, bodyfin.mach)
    np.testing.assert_array_equal(got.alpha_deg, bodyfin.alpha_deg)
    assert sorted(got.static) == sorted(bodyfin.static)
    assert sorted(got.dynamic) == sorted(bodyfin.dynamic)
    for name in [*bodyfin.static, *bodyfin.dynamic]:
        np.testing.assert_array_equal(got.coefficient(name), bodyfin.coefficient(name))
    t, r = to_aero_table(got), to_aero_table(bodyfin)
    for key in r.coefficients:
        np.testing.assert_array_equal(t.coefficients[key], r.coefficients[key])
    # lower-case, unquoted headers; no RAD? column (then deriv_unit decides)
    low = _for042_text(bodyfin, rad_flag=False).lower().replace("'", "")
    p.write_text(low.replace("sizes", "SIZES"))
    got = read_for042(p, deriv_unit="RAD").cases[0]
    assert got.configuration == "total" and got.units == ("FT", "RAD")
    np.testing.assert_array_equal(got.static["XCP"], bodyfin.static["XCP"])


def test_for042_several_cases_and_errors(tmp_path, bodyfin):
    one, two = _for042_text(bodyfin), _for042_text(bodyfin, case_no="2")
    p = tmp_path / "for042.csv"
    p.write_text(one + two)
    out = read_for042(p)
    assert [c.number for c in out.cases] == [1, 2]
    assert out.case("total", 2).units == ("FT", "RAD")
    lines = one.splitlines()
    p.write_text("\n".join(lines[:-1]) + "\n")                      # last (Mach 4, α 20) row gone
    with pytest.raises(ConfigError, match=r"no row for Mach 4, α 20"):
        read_for042(p)
    bad = lines[:5] + [lines[5].replace(lines[5].split(",")[-2], "abc")] + lines[6:]
    p.write_text("\n".join(bad) + "\n")
    with pytest.raises(ConfigError, match=r"line 6, column \S+: not a number: 'abc'"):
        read_for042(p)


def test_vehicle_from_case_reads_the_echoed_geometry(fixtures, tmp_path):
    # The fixture's input echo (SOURCES.md): ogive nose L = 1.5 ft, D = 0.5 ft; centre body
    # 6.5 ft; 4 panels, chords 0.6667/0.333 ft, exposed span 0.5 ft, XLE 7.33 ft.
    import dataclasses

    from flexrocket.aero.datcom_convert import vehicle_from_case
    from flexrocket.errors import ConfigError

    case = read_for006(fixtures / "datcom" / "benchmarkDataForMissileDatcomData.dat").case(
        "body-fin-1")
    v = vehicle_from_case(case)
    ft = 0.3048
    assert v.nose.shape == "tangent-ogive" and v.nose.length == pytest.approx(1.5 * ft)
    assert v.length == pytest.approx(8.0 * ft)
    fin = v.fins[0]
    assert fin.count == 4 and fin.span == pytest.approx(0.5 * ft)
    assert (fin.root_chord, fin.tip_chord) == pytest.approx((0.6667 * ft, 0.333 * ft))
    assert fin.position == pytest.approx(7.33 * ft)
    # the nose tip at X0 = 1 ft ($AXIBOD): XLE, like XCG, is a station in the DATCOM axes
    # (flexrocket.aero.datcom, "Conventions"), so the fin's root leading edge is XLE − X0 =
    # 6.33 ft from the nose tip, and stays XLE − XCG = 3.33 ft aft of the table's moment centre
    text = (fixtures / "datcom" / "benchmarkDataForMissileDatcomData.dat").read_text()
    shifted = tmp_path / "x0.dat"
    shifted.write_text(text.replace("LNOSE=1.5,DNOSE=0.5,$", "LNOSE=1.5,DNOSE=0.5,X0=1.0,$"))
    case1 = read_for006(shifted).case("body-fin-1")
    assert case1.nose_station == 1.0
    v1 = vehicle_from_case(case1)
    assert v1.fins[0].position == pytest.approx((7.33 - 1.0) * ft, rel=1e-12)
    assert v1.length == pytest.approx(8.0 * ft)
    assert v1.fins[0].position - to_aero_table(case1).moment_reference == \
        pytest.approx((7.33 - 4.0) * ft, rel=1e-12)
    bad = dict(case.inputs)
    bad["AXIBOD"] = {**bad["AXIBOD"], "LAFT": [1.0]}
    with pytest.raises(ConfigError, match="LAFT: afterbodies are not supported"):
        vehicle_from_case(dataclasses.replace(case, inputs=bad))
