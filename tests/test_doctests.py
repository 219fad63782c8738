"""The documented examples of the main entry points run as written (`doctest`), from the
repository root: `flexrocket` (`load_case`), `case` (`Case`), `fem.io` (`read_model`,
`write_model`), `flexbody.reduce` (`reduce_model`), `aero.estimator` (`estimate`) and
`casefile.vehicle` (`load_vehicle`)."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MODULES = ("flexrocket", "flexrocket.case", "flexrocket.fem.io", "flexrocket.flexbody.reduce",
           "flexrocket.aero.estimator", "flexrocket.casefile.vehicle")


@pytest.mark.parametrize("name", MODULES)
def test_the_examples_run(name, monkeypatch):
    monkeypatch.chdir(ROOT)
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
                             verbose=False)
    assert result.attempted >= 3, f"{name}: too few examples"
    assert result.failed == 0
