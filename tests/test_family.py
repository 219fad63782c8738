"""The paper-study family (`examples/family/`, issue #31): each case loads and builds, says what
it stands for, and the family does what it is for — the airframe's first free-free bending
falls with L/D from above the fins' flutter frequency to well below it, the fins the same."""

from __future__ import annotations

from pathlib import Path

import pytest

from flexrocket import load_case

FAMILY = Path(__file__).resolve().parents[1] / "examples" / "family"
CASES = sorted(FAMILY.glob("ld*.toml"), key=lambda p: int(p.stem[2:]))


def test_the_family_is_there():
    assert [p.stem for p in CASES] == ["ld10", "ld15", "ld25", "ld30", "ld40"]


def test_first_bending_falls_with_slenderness_past_the_fins():
    bending, flap = [], []
    for path in CASES:
        case = load_case(path)
        ld = int(path.stem[2:])
        assert case.vehicle.length == pytest.approx(ld * 0.152, rel=1e-4)  # 0.1 mm
        assert f"L/D = {ld}:" in path.read_text(encoding="utf-8").splitlines()[0]
        modes = case.modes(6)  # the short one's fins flap below its bending
        kinds = modes.kinds[modes.n_rigid:]
        f = modes.frequencies_hz[modes.n_rigid:]
        bending.append(float(f[[k.startswith("bending") for k in kinds].index(True)]))
        fins = case.modes(4, clamp="fin-roots")
        flap.append(float(fins.frequencies_hz[0]))
    assert bending == sorted(bending, reverse=True)
    # the same fins on every airframe: the same root-clamped flap (136 Hz at 3 mm)
    assert max(flap) / min(flap) - 1 < 1e-6
    # the fins' flutter near t_crit (1.2-1.6 mm) is at 83-106 Hz (docs/paper-study.md): the
    # stiffest airframe bends above it, the most slender at a sixth of it
    assert bending[0] > 120.0 and bending[-1] < 20.0


def test_the_union_basis_check_flags_where_it_is_not_the_cases_model():
    # on the short airframe at Mach 2.5 the sweep's union basis (17 shapes) finds the fins'
    # loss of static margin at 2.7 mm that the case's 11 shapes do not (docs/paper-study.md):
    # the check beside the thickest t_crit says so, and points to --basis fresh
    case = load_case(FAMILY / "ld10.toml")
    res = case.sweep("1mm:4mm:16", [2.5], models=("detailed",))
    assert res.t_crit["detailed"][0] > 2.5e-3
    flagged = [n for n in res.notes if "disagree on stability" in n]
    assert flagged and "--basis fresh" in flagged[0]
    fresh = case.sweep("1mm:4mm:16", [2.5], models=("detailed",), basis="fresh")
    assert fresh.t_crit["detailed"][0] < 2.5e-3  # the case's own model: 2.40 mm
    assert not [n for n in fresh.notes if "disagree" in n]
