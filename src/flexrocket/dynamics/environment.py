"""The air and gravity along the flight: US Standard Atmosphere 1976 tabulated for fast lookup.

The right-hand side needs ρ and a at the current altitude thousands of times per flight. The
1976 model (`aero.atmosphere`) is tabulated once, ln ρ(z) and a(z) every ``STEP`` metres of
geometric altitude, and read back with a C¹ cubic Hermite interpolant
(tests/test_flight_environment.py: relative error below 1e-6 against the model itself).
Gravity falls with altitude as g₀(R₀/(R₀ + z))², the 1976 model's own law. Altitudes are
geometric, above mean sea level.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..aero.atmosphere import G0, R0, standard_atmosphere
from ..errors import ConfigError
from .tables import UniformTable

STEP = 10.0  # table step [m]
GAMMA_AIR = 1.4  # ratio of specific heats of the 1976 atmosphere
Z_MIN, Z_MAX = -5000.0, 200_000.0  # table range [m]


@dataclass(frozen=True)
class AtmosphereTable:
    """ln ρ [ln(kg/m³)] and a [m/s] over geometric altitude [m], and gravity's constants."""

    table: UniformTable
    g0: float = G0
    r0: float = R0

    @property
    def range(self) -> tuple[float, float]:
        return self.table.x0, self.table.x_end

    def check(self, altitude: float, where: str = "") -> None:
        """Raise when ``altitude`` lies outside the table.

        Parameters
        ----------
        altitude : float
            Geometric altitude [m above sea level].
        where : str
            Prefix of the error message (what asked), e.g. ``"drop: "``.

        Raises
        ------
        ConfigError
            When ``altitude`` is outside `range`.
        """
        lo, hi = self.range
        if not lo <= altitude <= hi:
            raise ConfigError(f"{where}altitude {altitude:.6g} m is outside the atmosphere "
                              f"table [{lo:g}, {hi:g}] m")

    def density(self, z) -> np.ndarray:
        """Air density ρ(z), interpolated.

        Parameters
        ----------
        z : float or array_like
            Geometric altitude [m above sea level]; outside the table the end value is held.

        Returns
        -------
        ndarray
            ρ [kg/m³], shape of ``z``.
        """
        return np.exp(self.table(z)[..., 0])

    def speed_of_sound(self, z) -> np.ndarray:
        """Speed of sound a(z), interpolated.

        Parameters
        ----------
        z : float or array_like
            Geometric altitude [m above sea level]; outside the table the end value is held.

        Returns
        -------
        ndarray
            a [m/s], shape of ``z``.
        """
        return self.table(z)[..., 1]

    def pressure(self, z) -> np.ndarray:
        """Static pressure p = ρ a²/γ (the ideal gas, p = ρ R T with a² = γ R T; γ = 1.4, the
        1976 atmosphere's ratio of specific heats).

        Parameters
        ----------
        z : float or array_like
            Geometric altitude [m above sea level]; outside the table the end value is held.

        Returns
        -------
        ndarray
            p [Pa], shape of ``z``.
        """
        row = self.table(z)
        return np.exp(row[..., 0]) * row[..., 1] ** 2 / GAMMA_AIR

    def gravity(self, z) -> np.ndarray:
        """Gravitational acceleration g₀(R₀/(R₀ + z))² (no table, no range limit).

        Parameters
        ----------
        z : float or array_like
            Geometric altitude [m above sea level].

        Returns
        -------
        ndarray
            g [m/s²], shape of ``z``.
        """
        z = np.asarray(z, dtype=float)
        return self.g0 * (self.r0 / (self.r0 + z)) ** 2

    def pack(self) -> np.ndarray:
        """[z0, dz, N, g0, r0] for the kernel (the value and slope arrays go beside it).

        Returns
        -------
        ndarray
            (5,): the table's first altitude [m], step [m], sample count, g₀ [m/s²] and
            R₀ [m].
        """
        par, _, _ = self.table.pack()
        return np.concatenate([par, [self.g0, self.r0]])


@lru_cache(maxsize=1)
def standard_atmosphere_table() -> AtmosphereTable:
    """The 1976 atmosphere from −5 km to 200 km (built once per process).

    Returns
    -------
    AtmosphereTable
        ln ρ and a every `STEP` metres of geometric altitude, with the 1976 model's g₀, R₀.
    """
    def fn(z):
        s = standard_atmosphere(z)
        return np.column_stack([np.log(s.density), s.speed_of_sound])

    return AtmosphereTable(UniformTable.from_function(fn, Z_MIN, Z_MAX, STEP))


__all__ = ["AtmosphereTable", "standard_atmosphere_table"]
