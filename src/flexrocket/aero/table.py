"""`AeroTable`: aerodynamic coefficients of one component over Mach (and α where nonlinear).

Every coefficient source (Missile DATCOM output, the built-in semi-empirical estimator, CSV
tables) produces `AeroTable` objects, so the rest of the package never knows where the numbers
came from.

Coefficient names (all dimensionless, derivatives per radian; rates made dimensionless with
the reference length ``l_ref`` and twice the speed, q̂ = q·l_ref/(2V), as DATCOM does):

=============  ==============================================================================
``cn_alpha``   normal-force slope C_Nα [1/rad]
``cp``         centre of pressure [m, station from the nose tip] (a length, not a coefficient)
``cp_span``    fin panels: spanwise distance of the cp from the fin root [m]
``ca``         axial force C_A, power off (``ca_on``: power on)
``cm_alpha``   pitching-moment slope about ``moment_reference`` [1/rad]
``cn``, ``cm``, ``ca`` over (Mach, α) when the table has an α axis
``cnq``, ``cmq``  pitch-damping derivatives; ``cn_alphadot``, ``cm_alphadot``
``clp``        roll-damping derivative (per p̂ = p·l_ref/(2V))
``deflection_ratio``  fin panels: (k_W(B) + k_B(W))/(K_W(B) + K_B(W)), the share of C_Nα that
               the panel's own deflection relative to the body carries (`aero.interference`;
               1 when absent)
=============  ==============================================================================

Interpolation is PCHIP (C¹, no overshoot) in Mach and, on a 2-D table, in α as well; leaving
the table's range raises, or clamps with a warning when ``out_of_range="clamp"``.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator, RegularGridInterpolator

from ..errors import ConfigError


class OutOfRangeError(ConfigError):
    """A Mach number or angle of attack outside the table, with ``out_of_range="error"``."""


@dataclass(frozen=True)
class AeroTable:
    """Coefficients of one aerodynamic component.

    Attributes
    ----------
    name
        component name (``body``, ``fin``, ``total``, …).
    mach
        (n_mach,) strictly increasing Mach numbers.
    coefficients
        name → (n_mach,) array, or (n_mach, n_alpha) on the ``alpha`` axis.
    reference_area, reference_length
        S_ref [m²] and l_ref [m] that make the coefficients dimensionless.
    moment_reference
        station [m from the nose tip] about which moments are given.
    alpha
        (n_alpha,) angles of attack [rad], strictly increasing, or None.
    out_of_range
        ``"error"`` or ``"clamp"`` (clamp to the end value, with a warning).
    source
        where the numbers came from (file, estimator, …).
    """

    name: str
    mach: np.ndarray
    coefficients: Mapping[str, np.ndarray]
    reference_area: float
    reference_length: float
    moment_reference: float = 0.0
    alpha: np.ndarray | None = None
    out_of_range: str = "error"
    source: str = ""
    _interp: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        mach = np.asarray(self.mach, dtype=float).ravel()
        object.__setattr__(self, "mach", mach)
        where = f"aero table {self.name!r} ({self.source or 'no source'})"
        if mach.size < 1 or not np.all(np.isfinite(mach)) or np.any(np.diff(mach) <= 0):
            raise ConfigError(f"{where}: Mach numbers must be finite and strictly increasing")
        alpha = None
        if self.alpha is not None:
            alpha = np.asarray(self.alpha, dtype=float).ravel()
            if alpha.size < 2 or np.any(np.diff(alpha) <= 0):
                raise ConfigError(f"{where}: α values must be strictly increasing")
        object.__setattr__(self, "alpha", alpha)
        if self.out_of_range not in ("error", "clamp"):
            raise ConfigError(f"{where}: out_of_range must be 'error' or 'clamp'")
        if not (self.reference_area > 0 and self.reference_length > 0):
            raise ConfigError(f"{where}: reference area and length must be > 0")
        coefs = {}
        for key, val in dict(self.coefficients).items():
            arr = np.asarray(val, dtype=float)
            ok = arr.shape == mach.shape or (alpha is not None and arr.shape == (mach.size,
                                                                                   alpha.size))
            if not ok:
                raise ConfigError(
                    f"{where}: coefficient {key!r} has shape {arr.shape}, expected "
                    f"({mach.size},)" + ("" if alpha is None else f" or ({mach.size}, "
                                                                    f"{alpha.size})")
                )
            if not np.all(np.isfinite(arr)):
                raise ConfigError(f"{where}: coefficient {key!r} has missing (NaN) values")
            coefs[key] = arr
        object.__setattr__(self, "coefficients", coefs)

    def has(self, name: str) -> bool:
        """Whether the table has coefficient ``name``.

        Parameters
        ----------
        name : str
            Coefficient name (``"cn_alpha"``, ``"cmq"``, …; exact spelling).

        Returns
        -------
        bool
            True if ``name`` is in `coefficients`.
        """
        return name in self.coefficients

    def _check(self, x: np.ndarray, grid: np.ndarray, what: str) -> np.ndarray:
        lo, hi = grid[0], grid[-1]
        bad = (x < lo - 1e-12) | (x > hi + 1e-12)
        if np.any(bad):
            worst = x[bad].flat[0]
            msg = (f"aero table {self.name!r}: {what} = {worst:.4g} is outside the table's "
                   f"range [{lo:.4g}, {hi:.4g}] ({self.source or 'no source'})")
            if self.out_of_range == "error":
                raise OutOfRangeError(msg)
            warnings.warn(msg + "; clamped to the end value", stacklevel=3)
        return np.clip(x, lo, hi)

    def sample(self, names, mach) -> np.ndarray:
        """Several Mach-only coefficients at once, from one PCHIP interpolant over all of them.

        PCHIP acts on each column alone, so this equals ``[self(n, mach) for n in names]``;
        the interpolant is built once per table (a sweep builds many tables, each sampled
        onto the kernels' Mach grid once).

        Parameters
        ----------
        names : sequence of str
            Coefficients over Mach only (not on the α axis).
        mach : array_like
            Mach numbers, any shape; outside the table: the ``out_of_range`` policy.

        Returns
        -------
        ndarray
            ``(len(names),) + mach.shape``.

        Raises
        ------
        KeyError
            A name the table does not have.
        ValueError
            A name whose coefficient depends on α.
        """
        columns = self._interp.get("__mach_only__")
        if columns is None:
            keys = [k for k, v in self.coefficients.items() if v.ndim == 1]
            values = np.stack([self.coefficients[k] for k in keys], axis=-1) if keys else None
            f = (PchipInterpolator(self.mach, values, axis=0, extrapolate=False)
                 if keys and self.mach.size > 1 else None)
            columns = ({k: i for i, k in enumerate(keys)}, f, values)
            self._interp["__mach_only__"] = columns
        index, f, values = columns
        for name in names:
            if name not in self.coefficients:
                raise KeyError(f"aero table {self.name!r} has no coefficient {name!r}; it "
                               f"has {sorted(self.coefficients)}")
            if name not in index:
                raise ValueError(f"coefficient {name!r} depends on α: give alpha")
        m = self._check(np.asarray(mach, dtype=float), self.mach, "Mach")
        cols = [index[n] for n in names]
        if f is None:  # one Mach number: the values hold
            return np.stack([np.full(m.shape, values[0, c]) for c in cols]) if cols \
                else np.empty((0,) + m.shape)
        return np.moveaxis(f(m)[..., cols], -1, 0)

    def __call__(self, name: str, mach, alpha=None) -> np.ndarray:
        """Coefficient ``name`` at ``mach`` (and ``alpha`` [rad] on 2-D entries), vectorized."""
        if name not in self.coefficients:
            raise KeyError(
                f"aero table {self.name!r} has no coefficient {name!r}; it has "
                f"{sorted(self.coefficients)}"
            )
        arr = self.coefficients[name]
        if arr.ndim == 1:
            return self.sample((name,), mach)[0]
        m = self._check(np.asarray(mach, dtype=float), self.mach, "Mach")
        if alpha is None:
            raise ValueError(f"coefficient {name!r} depends on α: give alpha")
        a = self._check(np.asarray(alpha, dtype=float), self.alpha, "α [rad]")
        f = self._interp.get(name)
        if f is None:
            method = "pchip" if min(self.mach.size, self.alpha.size) >= 4 else "linear"
            f = RegularGridInterpolator((self.mach, self.alpha), arr, method=method)
            self._interp[name] = f
        m, a = np.broadcast_arrays(m, a)
        return f(np.stack([m.ravel(), a.ravel()], axis=-1)).reshape(m.shape)


__all__ = ["AeroTable", "OutOfRangeError"]
