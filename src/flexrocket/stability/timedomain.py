"""The time-domain cross-check of an eigenvalue (the paper's own check, §4.2).

At a trim, the vehicle is flown in the atmosphere of the trim altitude held fixed (as the
linearization holds it) from a small side-slip disturbance; the poles of the side-slip angle's
response are fitted by the matrix pencil method (Hua & Sarkar, IEEE Trans. ASSP 38 (5), 1990:
the pencil of two shifted Hankel matrices of the samples, rank-truncated by SVD), after the
fastest (elastic) transients, and the oscillatory one is compared with the weathercock
eigenvalue of the linearization.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics.environment import AtmosphereTable
from ..dynamics.tables import UniformTable


def matrix_pencil(t: np.ndarray, y: np.ndarray, order: int = 2) -> np.ndarray:
    """Continuous-time poles [1/s] of the ``order`` dominant damped exponentials in the
    uniformly sampled signal ``y(t)`` (module docstring)."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    dt = t[1] - t[0]
    L = y.size // 3  # the pencil parameter: N/3 is near-optimal for noise (Hua & Sarkar §IV)
    Y = np.lib.stride_tricks.sliding_window_view(y, L + 1)
    _, _, Vh = np.linalg.svd(Y, full_matrices=False)
    V = Vh[:order].T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    return np.log(z.astype(complex)) / dt


def frozen_atmosphere(sys, trim):
    """``sys`` with the trim's density and speed of sound, and the gravity of its altitude,
    everywhere."""
    rho, a = float(trim.density), float(trim.speed_of_sound)
    g = float(sys.atmosphere.gravity(trim.altitude))
    vals = np.array([[np.log(rho), a], [np.log(rho), a]])
    table = UniformTable(-1e5, 1e6, vals, np.zeros_like(vals))
    return replace(sys, atmosphere=AtmosphereTable(table, g0=g, r0=1e30))


def time_domain_check(sys, trim, *, duration: float = 6.0, settle: float = 0.5,
                      sideslip_deg: float = 0.5, rate: float = 400.0) -> dict:
    """The weathercock eigenvalue at ``trim`` of the detailed ``sys`` against the pole fitted
    from its side-slip response over ``duration`` [s] (the first ``settle`` seconds left
    out) after a ``sideslip_deg`` disturbance, sampled at ``rate`` [Hz]: a dict of both
    (``eigen``, ``fit``: [real, imag] [1/s]) and their differences."""
    from ..dynamics.equations import FREE
    from ..dynamics.simulator import Segment, Simulator, SolverOptions
    from .linear import analyse

    frozen = frozen_atmosphere(sys, trim)
    sim = Simulator(frozen, SolverOptions(output_rate=rate, rtol=1e-8))
    wc = analyse(frozen, trim, sim.f(FREE), kernel=sim).mode("weathercock")
    lay = frozen.layout
    y0 = trim.y.copy()
    y0[lay.v][1] += trim.speed * np.radians(sideslip_deg)
    run = sim.run(y0, 0.0, [Segment(FREE, (), t_end=duration)])
    v = run.states[:, lay.v]
    beta = np.arctan2(v[:, 1], v[:, 0])
    keep = run.times > settle
    poles = matrix_pencil(run.times[keep], beta[keep], order=2)
    p = poles[np.argmax(poles.imag)]
    return {"mach": float(trim.mach), "altitude_m": float(trim.altitude),
            "eigen": [wc["real"], wc["imag"]], "fit": [float(p.real), float(p.imag)],
            "real_difference": float(p.real - wc["real"]),
            "imag_relative_difference": float((p.imag - wc["imag"]) / wc["imag"])}


__all__ = ["frozen_atmosphere", "matrix_pencil", "time_domain_check"]
