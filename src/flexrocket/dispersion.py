"""The ``[dispersion]`` table: a distribution per dispersed input, and the seeded draws of each
run (`montecarlo` flies them; module docstring there for the inputs and what they change).

Run k draws from ``numpy.random.default_rng([seed, k])``, its own generator: the same runs
come out whatever executor runs them and in whatever order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import schema
from .configtable import ConfigTable
from .errors import ConfigError
from .units import parse_quantity

# name → quantity kind of its values, from the schema's [dispersion] table (their one home)
INPUTS = {name: schema.quantity_kind("dispersion", name) for name in schema.keys("dispersion")
          if name != "seed"}
DISTRIBUTIONS = {"normal": 2, "uniform": 2, "triangular": 3, "choice": None}


@dataclass(frozen=True)
class Distribution:
    """One input's distribution: ``kind`` and its parameters (SI)."""

    name: str
    kind: str
    params: tuple[float, ...]

    def draw(self, rng: np.random.Generator) -> float:
        """One value drawn from the distribution.

        Parameters
        ----------
        rng : numpy.random.Generator
            The run's generator (advanced by the draw).

        Returns
        -------
        float
            The value in SI units: normal (mean, sd), uniform on [low, high), triangular (low, mode,
            high), or one of the ``choice`` values with equal probability.
        """
        p = self.params
        if self.kind == "normal":
            return float(rng.normal(p[0], p[1]))
        if self.kind == "uniform":
            return float(rng.uniform(p[0], p[1]))
        if self.kind == "triangular":
            return float(rng.triangular(p[0], p[1], p[2]))
        return float(p[int(rng.integers(len(p)))])


def parse_dispersion(value) -> tuple[int, tuple[Distribution, ...]]:
    """The ``[dispersion]`` table: its ``seed`` and its distributions (module docstring).

    Parameters
    ----------
    value : dict
        The table as parsed from TOML: ``seed`` and input name → a one-key table
        ``{normal = [mean, sd]}``, ``{uniform = [low, high]}``, ``{triangular = [low, mode,
        high]}`` or ``{choice = [...]}``, each value a quantity of the input's kind (`INPUTS`).

    Returns
    -------
    seed : int
        The runs' seed (default the schema's, 0).
    dists : tuple of Distribution
        One per input given, in `INPUTS` order, parameters in SI units.

    Raises
    ------
    ConfigError
        For an unknown key, an unknown distribution, a wrong count of values or a value of the
        wrong kind, a negative sd, low ≥ high of a uniform, or a triangular's parameters not
        in order low ≤ mode ≤ high with low < high.
    """
    t = ConfigTable(value, "dispersion", ("seed", *INPUTS))
    seed = t.integer("seed", 0, default=schema.default_value("dispersion", "seed"))
    out = []
    for name, kind in INPUTS.items():
        if not t.has(name):
            continue
        spec = t.table(name) or {}
        where = f"dispersion.{name}"
        if len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
            raise ConfigError(f"{where}: expected one of {{normal = [mean, sd]}}, "
                              "{uniform = [low, high]}, {triangular = [low, mode, high]} or "
                              f"{{choice = [...]}}, got {spec!r}")
        dist, raw = next(iter(spec.items()))
        if not isinstance(raw, list) or not raw:
            raise ConfigError(f"{where}.{dist}: expected a list of values, got {raw!r}")
        need = DISTRIBUTIONS[dist]
        if need is not None and len(raw) != need:
            raise ConfigError(f"{where}.{dist}: expected {need} values, got {len(raw)}")
        vals = tuple(parse_quantity(v, kind, f"{where}.{dist}[{i}]") for i, v in enumerate(raw))
        if dist == "normal" and not vals[1] >= 0:
            raise ConfigError(f"{where}.normal: the standard deviation must be >= 0")
        if dist == "uniform" and not vals[0] < vals[1]:
            raise ConfigError(f"{where}.uniform: expected low < high, got {vals}")
        if dist == "triangular" and not (vals[0] <= vals[1] <= vals[2] and vals[0] < vals[2]):
            raise ConfigError(f"{where}.triangular: expected low <= mode <= high and "
                              f"low < high, got {vals}")
        out.append(Distribution(name, dist, vals))
    return seed, tuple(out)


def draw(dists: tuple[Distribution, ...], seed: int, index: int) -> dict[str, float]:
    """Run ``index``'s inputs (module docstring: its own generator).

    Parameters
    ----------
    dists : tuple of Distribution
        The distributions (`parse_dispersion`), drawn in this order.
    seed : int
        The runs' seed.
    index : int
        The run's number k; the generator is ``numpy.random.default_rng([seed, k])``.

    Returns
    -------
    dict of str to float
        Input name → drawn value [SI].
    """
    rng = np.random.default_rng([seed, index])
    return {d.name: d.draw(rng) for d in dists}


__all__ = ["DISTRIBUTIONS", "INPUTS", "Distribution", "draw", "parse_dispersion"]
