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
        """Total mass [kg] with ``fraction`` (scalar or array) of the propellant left."""
        return self.full.mass - (1.0 - np.asarray(fraction, dtype=float)) * self.propellant_mass

    def at(self, fraction: float) -> FlexibleBody:
        """The body with ``fraction`` ∈ [0, 1] of its propellant left."""
        if self.propellant is None or fraction == 1.0:
            return self.full
        burnt = 1.0 - float(fraction)
        p = self.propellant
        kw = {k: getattr(self.full, k) - burnt * getattr(p, k) for k in MASS_FIELDS}
        return self.full.with_inertia(mass=self.full.mass - burnt * p.mass, **kw)

    def first_moment(self, fraction, q) -> np.ndarray:
        """c_total = c + P q [kg·m] (…, 3) with ``fraction`` (…) of the propellant left."""
        burnt = 1.0 - np.asarray(fraction, dtype=float)
        c = self.full.c + np.asarray(q, dtype=float) @ self.full.P.T
        if self.propellant is not None:
            cp = self.propellant.c + np.asarray(q, dtype=float) @ self.propellant.P.T
            c = c - burnt[..., None] * cp
        return c

    def cg(self, fraction, q) -> np.ndarray:
        """Position of the deformed body's CG in B [m] (…, 3)."""
        return self.first_moment(fraction, q) / np.asarray(self.mass(fraction))[..., None]

    def first_moment_rate(self, fraction, qdot) -> np.ndarray:
        """P q̇ [kg·m/s] (…, 3): the CG's elastic motion relative to B, times the mass."""
        burnt = 1.0 - np.asarray(fraction, dtype=float)
        r = np.asarray(qdot, dtype=float) @ self.full.P.T
        if self.propellant is not None:
            r = r - burnt[..., None] * (np.asarray(qdot, dtype=float) @ self.propellant.P.T)
        return r

    def dry(self) -> FlexibleBody:
        """The body at burnout."""
        return self.at(0.0)

    def arrays(self) -> tuple[np.ndarray, ...]:
        """(full, propellant) inertia arrays for the kernel: each a tuple in MASS_FIELDS order
        after the scalar mass; the propellant's zero when there is none."""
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
