"""CSV coefficient tables: wide and long layouts, aliases, units, errors, round trips.

The round trip through a DATCOM table uses the for006 fixture
(``tests/data/SOURCES.md``, section datcom/).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexrocket.aero.csv_table import read_csv_table, write_csv_table
from flexrocket.aero.datcom import read_for006
from flexrocket.aero.datcom_convert import to_aero_table
from flexrocket.aero.table import AeroTable
from flexrocket.errors import ConfigError

REF = {"reference_area": 0.0182, "reference_length": 0.152}


def _csv(tmp_path, text: str, name: str = "table.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_wide_table_with_aliases_and_units(tmp_path):
    p = _csv(tmp_path, """# a user table
# made by hand

Mach, CNa, Cma [1/deg], Cd0, Xcp [mm], Cmq, CNAD, Cl_p
0.5, 2.10, -0.10, 0.40, 950, -20.0, 1.0, -3.0
0.9, 2.30, -0.12, 0.45, 960, -22.0, 1.1, -3.2
1.2, 2.60, -0.15, 0.60, 975, -25.0, 1.2, -3.5
""")
    t = read_csv_table(p, name="body", moment_reference=0.8, **REF)
    assert isinstance(t, AeroTable) and t.alpha is None and t.name == "body"
    assert t.reference_area == 0.0182 and t.moment_reference == 0.8
    np.testing.assert_array_equal(t.mach, [0.5, 0.9, 1.2])
    assert sorted(t.coefficients) == ["ca", "clp", "cm_alpha", "cmq", "cn_alpha", "cn_alphadot",
                                      "cp"]
    np.testing.assert_allclose(t.coefficients["cn_alpha"], [2.10, 2.30, 2.60])
    np.testing.assert_allclose(t.coefficients["cm_alpha"], np.array([-0.10, -0.12, -0.15])
                               * 180 / math.pi, rtol=1e-14)               # per deg → per rad
    np.testing.assert_allclose(t.coefficients["cp"], [0.950, 0.960, 0.975], rtol=1e-14)  # mm
    np.testing.assert_allclose(t.coefficients["ca"], [0.40, 0.45, 0.60])
    assert t("cn_alpha", 0.9) == pytest.approx(2.30)
    assert "table.csv" in t.source


@pytest.mark.parametrize("header, canon", [
    ("CNa", "cn_alpha"), ("CN_alpha", "cn_alpha"), ("cnalpha", "cn_alpha"),
    ("Cma", "cm_alpha"), ("CM_alpha", "cm_alpha"), ("CA", "ca"), ("Cd0", "ca"), ("CD_0", "ca"),
    ("Xcp", "cp"), ("X_cp", "cp"), ("CNQ", "cnq"), ("cm_alphadot", "cm_alphadot"),
    ("CMAD", "cm_alphadot"), ("CLLP", "clp"), ("ca_on", "ca_on"), ("CA_power_on", "ca_on"),
])
def test_column_aliases(tmp_path, header, canon):
    t = read_csv_table(_csv(tmp_path, f"mach,{header}\n0.5,1.5\n2.0,2.5\n"), name="x", **REF)
    assert list(t.coefficients) == [canon]


def test_long_table_is_two_dimensional(tmp_path):
    rows = ["mach,alpha_deg,cn,cm,ca,cn_alpha"]
    for m in (0.5, 1.5, 2.5):
        for a in (0.0, 4.0, 8.0, 12.0):
            rows.append(f"{m},{a},{2 * math.radians(a) * m},{-0.5 * m * a},0.3,{2 * m}")
    rows.insert(3, "# a comment in the middle")
    t = read_csv_table(_csv(tmp_path, "\n".join(rows) + "\n"), name="x", **REF)
    np.testing.assert_allclose(t.alpha, np.radians([0, 4, 8, 12]), rtol=1e-15)
    assert t.coefficients["cn"].shape == (3, 4) and t.coefficients["cm"].shape == (3, 4)
    # constant in α: stored 1-D (still callable with an α)
    assert t.coefficients["ca"].shape == (3,) and t.coefficients["cn_alpha"].shape == (3,)
    assert t("ca", 1.0, 0.1) == pytest.approx(0.3)
    assert t("cn", 1.5, math.radians(4)) == pytest.approx(3 * math.radians(4))
    assert t("cm", 1.0, math.radians(6)) == pytest.approx(-0.5 * 1.0 * 6)   # bilinear: exact


def test_long_table_any_row_order_and_units_row(tmp_path):
    p = _csv(tmp_path, """mach;alpha;CN;xcp
-;rad;-;in
2.0;0.1;0.2;40
1.0;0.0;0.0;41
2.0;0.0;0.0;42
1.0;0.1;0.1;43
""")
    t = read_csv_table(p, name="x", **REF)
    np.testing.assert_array_equal(t.mach, [1.0, 2.0])
    np.testing.assert_array_equal(t.alpha, [0.0, 0.1])
    np.testing.assert_array_equal(t.coefficients["cn"], [[0.0, 0.1], [0.0, 0.2]])
    np.testing.assert_allclose(t.coefficients["cp"], np.array([[41, 43], [42, 40]]) * 0.0254)


def test_units_argument_whitespace_and_reference_strings(tmp_path):
    p = _csv(tmp_path, "mach alpha cn\n1.0 0 0\n1.0 10 0.5\n3.0 0 0\n3.0 10 0.4\n")
    t = read_csv_table(p, name="x", reference_area="182 cm^2", reference_length="15.2 cm",
                       moment_reference="1200 mm", units={"alpha": "deg"})
    np.testing.assert_allclose(t.alpha, [0.0, math.radians(10)])
    assert t.reference_area == pytest.approx(0.0182)
    assert t.reference_length == pytest.approx(0.152)
    assert t.moment_reference == pytest.approx(1.2)


def test_single_alpha_gives_mach_only_table(tmp_path):
    t = read_csv_table(_csv(tmp_path, "mach,alpha_deg,cn_alpha\n1,0,2\n2,0,3\n"), name="x",
                       **REF)
    assert t.alpha is None
    np.testing.assert_array_equal(t.coefficients["cn_alpha"], [2, 3])


@pytest.mark.parametrize("text, match", [
    ("cn_alpha,cp\n2,1\n", r"line 1: no 'mach' column"),
    ("mach,cn_alpha\n0.5,2\n0.9,abc\n", r"line 3, column 2 \('cn_alpha'\): not a number: 'abc'"),
    ("mach,cn_alpha\n0.5,2\n0.9,\n", r"line 3, column 2 .*not a number: ''"),
    ("mach,cn_alpha\n0.5,2\n0.9,nan\n", r"line 3, column 2 .*not a finite number"),
    ("mach,cn_alpha\n0.5,2\n0.9,2,3\n", r"line 3: 3 cells, the header has 2"),
    ("mach,cn_alpha\n0.9,2\n0.5,2\n", r"line 3, column 1 \('mach'\): Mach 0.5 does not increase"),
    ("mach,cn_alpha\n0.5,2\n0.5,2\n", r"line 3, column 1 .*Mach 0.5 does not increase"),
    ("mach,alpha_deg,cn\n1,0,0\n1,5,1\n2,0,0\n", r"column 2 \('alpha_deg'\): ragged grid: "
                                                  r"Mach 2 \(lines 4–4\) has no row for α = 5°"),
    ("mach,alpha_deg,cn\n1,0,0\n1,5,1\n1,5,1\n", r"line 4: Mach 1, α 5° already on line 3"),
    ("mach,alpha,cn\n1,0,0\n1,5,1\n", r"line 1, column 2 \('alpha'\): give the unit of α"),
    ("mach,cl\n1,0\n", r"line 1, column 2 \('cl'\): unknown column"),
    ("mach,cp [deg]\n1,0\n", r"unit 'deg' does not fit 'cp'"),
    ("mach,cn_alpha [furlong]\n1,0\n", r"bad unit 'furlong'"),
    ("mach,cn,cn\n1,0,0\n", r"column 'cn' appears twice"),
    ("# only comments\n", r"no header line"),
    ("mach,cn_alpha\n", r"no data rows"),
])
def test_bad_input_names_file_line_and_column(tmp_path, text, match):
    p = _csv(tmp_path, text)
    with pytest.raises(ConfigError, match=match) as err:
        read_csv_table(p, name="x", **REF)
    assert str(p) in str(err.value) or "no header" in str(err.value)


def test_extra_columns(tmp_path):
    p = _csv(tmp_path, "mach,cn_alpha,Reynolds\n1,2,1e6\n2,3,2e6\n")
    assert list(read_csv_table(p, name="x", extra="ignore", **REF).coefficients) == ["cn_alpha"]
    kept = read_csv_table(p, name="x", extra="keep", **REF)
    np.testing.assert_array_equal(kept.coefficients["reynolds"], [1e6, 2e6])


def test_missing_reference_is_an_error(tmp_path):
    with pytest.raises(ConfigError, match="give reference_area"):
        read_csv_table(_csv(tmp_path, "mach,cn_alpha\n1,2\n"), name="x")


def _assert_same(a: AeroTable, b: AeroTable) -> None:
    np.testing.assert_array_equal(a.mach, b.mach)
    if a.alpha is None:
        assert b.alpha is None
    else:
        np.testing.assert_allclose(a.alpha, b.alpha, rtol=1e-15, atol=1e-17)
    assert sorted(a.coefficients) == sorted(b.coefficients)
    for k in a.coefficients:
        np.testing.assert_array_equal(a.coefficients[k], b.coefficients[k])
    assert (a.reference_area, a.reference_length, a.moment_reference) == (
        b.reference_area, b.reference_length, b.moment_reference)
    assert a.name == b.name


@pytest.mark.parametrize("alpha_axis", [True, False])
def test_round_trip_of_a_datcom_table(tmp_path, fixtures, alpha_axis):
    case = read_for006(fixtures / "datcom" / "benchmarkDataForMissileDatcomData.dat").case(
        "body-fin-1")
    table = to_aero_table(case, alpha_axis=alpha_axis)
    p = tmp_path / "out" / "datcom.csv"
    write_csv_table(table, p)
    back = read_csv_table(p)                    # name and references from the '#' comments
    _assert_same(table, back)
    assert "Missile DATCOM" in back.source
    for m, a in ((2.5, 0.1), (3.9, 0.3)):
        assert back("cn_alpha", m) == pytest.approx(table("cn_alpha", m), rel=1e-14)
        if alpha_axis:
            assert back("cn", m, a) == pytest.approx(table("cn", m, a), rel=1e-12)
    # writing again replaces the file atomically (no temporary left behind)
    write_csv_table(back, p)
    assert [f.name for f in p.parent.iterdir()] == ["datcom.csv"]
    _assert_same(table, read_csv_table(p))


def test_bad_unit_in_units_row_names_that_row(tmp_path):
    p = _csv(tmp_path, "mach,alpha,cp\n-,deg,deg\n1,0,1\n1,5,1\n")
    with pytest.raises(ConfigError, match=r"line 2 \(units row\), column 3 .*does not fit 'cp'"):
        read_csv_table(p, name="x", **REF)
