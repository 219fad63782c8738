"""Variable mass on the flexible body: the loaded body less the part of the propellant burnt.

Every inertia term of the reduced body (m, c, J₀, P, H₀, M_q, J1, J2, H1; `flexbody.inertia`)
is linear in the FE mass matrix. The propellant's own terms are computed once, with the loaded
vehicle's shapes, from the propellant's mass matrix alone; during the burn the body is

    body(f) = body(1) − (1 − f)·propellant,   f = m_p(t)/m_p0 ∈ [0, 1],

with K_q and D_q unchanged. The shapes stay those of the loaded vehicle — there is no
re-reduction during flight — so the elastic frequencies of the reduced body rise as the mass
falls, by the Rayleigh quotient of the loaded shapes (exact at ignition, an upper bound later).
The propellant's inertia falls with its mass (fixed geometry, falling density).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..flexbody.body import FlexibleBody
from ..flexbody.inertia import InertiaTerms

MASS_FIELDS = ("c", "J0", "P", "H0", "Mq", "J1", "J2", "H1")


@dataclass(frozen=True)
class VariableMassBody:
    """A loaded `FlexibleBody` and the reduced inertia of its propellant at ignition (None for
    a body of constant mass)."""

    full: FlexibleBody
    propellant: InertiaTerms | None = None

    @property
    def propellant_mass(self) -> float:
        return 0.0 if self.propellant is None else float(self.propellant.mass)

    def mass(self, fraction):
        """Total mass [kg] with ``fraction`` (scalar or array) of the propellant left.

        Parameters
        ----------
        fraction : float or array_like
            Share f ∈ [0, 1] of the propellant left.

        Returns
        -------
        float or ndarray
            m(1) − (1 − f)·m_p [kg], shape of ``fraction``.
        """
        return self.full.mass - (1.0 - np.asarray(fraction, dtype=float)) * self.propellant_mass

    def at(self, fraction: float) -> FlexibleBody:
        """The body with ``fraction`` ∈ [0, 1] of its propellant left.

        Parameters
        ----------
        fraction : float
            Share f of the propellant left.

        Returns
        -------
        flexbody.body.FlexibleBody
            body(1) − (1 − f)·propellant in every inertia term (K_q, D_q and the shapes
            unchanged); the loaded body itself for f = 1 or without a propellant.
        """
        if self.propellant is None or fraction == 1.0:
            return self.full
        burnt = 1.0 - float(fraction)
        p = self.propellant
        kw = {k: getattr(self.full, k) - burnt * getattr(p, k) for k in MASS_FIELDS}
        return self.full.with_inertia(mass=self.full.mass - burnt * p.mass, **kw)

    def first_moment(self, fraction, q) -> np.ndarray:
        """c_total = c + P q [kg·m] (…, 3) with ``fraction`` (…) of the propellant left.

        Parameters
        ----------
        fraction : float or array_like
            Share of the propellant left, shape (…).
        q : array_like
            Elastic coordinates, (…, n).

        Returns
        -------
        ndarray
            First moment of mass about the B origin (nose tip) [kg·m], B axes, (…, 3).
        """
        burnt = 1.0 - np.asarray(fraction, dtype=float)
        c = self.full.c + np.asarray(q, dtype=float) @ self.full.P.T
        if self.propellant is not None:
            cp = self.propellant.c + np.asarray(q, dtype=float) @ self.propellant.P.T
            c = c - burnt[..., None] * cp
        return c

    def cg(self, fraction, q) -> np.ndarray:
        """Position of the deformed body's CG in B [m] (…, 3).

        Parameters
        ----------
        fraction : float or array_like
            Share of the propellant left, shape (…).
        q : array_like
            Elastic coordinates, (…, n).

        Returns
        -------
        ndarray
            c_total/m [m] from the B origin (nose tip), B axes, (…, 3).
        """
        return self.first_moment(fraction, q) / np.asarray(self.mass(fraction))[..., None]

    def first_moment_rate(self, fraction, qdot) -> np.ndarray:
        """P q̇ [kg·m/s] (…, 3): the CG's elastic motion relative to B, times the mass.

        Parameters
        ----------
        fraction : float or array_like
            Share of the propellant left, shape (…).
        qdot : array_like
            Elastic rates q̇, (…, n).

        Returns
        -------
        ndarray
            P(f) q̇ [kg·m/s], B axes, (…, 3).
        """
        burnt = 1.0 - np.asarray(fraction, dtype=float)
        r = np.asarray(qdot, dtype=float) @ self.full.P.T
        if self.propellant is not None:
            r = r - burnt[..., None] * (np.asarray(qdot, dtype=float) @ self.propellant.P.T)
        return r

    def dry(self) -> FlexibleBody:
        """The body at burnout.

        Returns
        -------
        flexbody.body.FlexibleBody
            `at` (0): the loaded body less all its propellant.
        """
        return self.at(0.0)

    def arrays(self) -> tuple[np.ndarray, ...]:
        """(full, propellant) inertia arrays for the kernel: each a tuple in MASS_FIELDS order
        after the scalar mass; the propellant's zero when there is none.

        Returns
        -------
        full : tuple of ndarray
            The loaded body's (m (1,), c, J0, P, H0, Mq, J1, J2, H1), contiguous float64.
        prop : tuple of ndarray
            The propellant's, alike (zeros of the same shapes without a propellant).
        """
        full = (np.array([self.full.mass]),) + tuple(
            np.ascontiguousarray(getattr(self.full, k), dtype=float) for k in MASS_FIELDS)
        if self.propellant is None:
            prop = tuple(np.zeros_like(a) for a in full)
        else:
            prop = (np.array([self.propellant.mass]),) + tuple(
                np.ascontiguousarray(getattr(self.propellant, k), dtype=float)
                for k in MASS_FIELDS)
        return full, prop


__all__ = ["MASS_FIELDS", "VariableMassBody"]
