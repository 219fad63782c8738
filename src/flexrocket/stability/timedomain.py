"""The time-domain cross-check of an eigenvalue (the paper's own check, §4.2).

At a trim, the vehicle is flown in the atmosphere of the trim altitude held fixed (as the
linearization holds it) from a small side-slip disturbance; the poles of the side-slip angle's
response are fitted by the matrix pencil method (Hua & Sarkar, IEEE Trans. ASSP 38 (5), 1990:
the pencil of two shifted Hankel matrices of the samples, rank-truncated by SVD), after the
fastest (elastic) transients, and the oscillatory one is compared with the weathercock
eigenvalue of the linearization. `gust_response_check` is the paper's drop test at a point of
the stability diagram: a side gust, and the growth or decay of the least-damped elastic mode
fitted from the response, beside its eigenvalue.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..dynamics.environment import AtmosphereTable
from ..dynamics.tables import UniformTable


def matrix_pencil(t: np.ndarray, y: np.ndarray, order: int = 2) -> np.ndarray:
    """Continuous-time poles [1/s] of the ``order`` dominant damped exponentials in the
    uniformly sampled signal ``y(t)`` (module docstring); ``y`` (channels × samples) fits
    poles common to several signals, their Hankel matrices stacked (the multi-channel pencil,
    as in Sarkar & Pereira, IEEE Antennas Propag. Mag. 37 (1), 1995).

    Parameters
    ----------
    t : ndarray
        Sample times [s], uniform, ``(N,)``.
    y : ndarray
        The signal, ``(N,)``, or several sharing their poles, ``(channels, N)``.
    order : int
        Number of poles fitted (the SVD's rank truncation).

    Returns
    -------
    ndarray
        Complex ``(order,)``: the poles s = ln(z)/Δt [1/s], unordered.
    """
    t, y = np.asarray(t, dtype=float), np.atleast_2d(np.asarray(y, dtype=float))
    dt = t[1] - t[0]
    L = y.shape[1] // 3  # the pencil parameter: N/3 is near-optimal for noise (Hua & Sarkar §IV)
    Y = np.vstack([np.lib.stride_tricks.sliding_window_view(row, L + 1) for row in y])
    _, _, Vh = np.linalg.svd(Y, full_matrices=False)
    V = Vh[:order].T
    z = np.linalg.eigvals(np.linalg.pinv(V[:-1]) @ V[1:])
    return np.log(z.astype(complex)) / dt


def frozen_atmosphere(sys, trim):
    """``sys`` with the trim's density and speed of sound, and the gravity of its altitude,
    everywhere.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system.
    trim : Trim
        The trim: its density, speed of sound and altitude.

    Returns
    -------
    dynamics.equations.FlightSystem
        ``sys`` with a constant atmosphere table (−100 km to 900 km) and constant gravity.
    """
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
    (``eigen``, ``fit``: [real, imag] [1/s]) and their differences.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The detailed model's unpowered flight system.
    trim : Trim
        The trim point (its state is the start, disturbed).
    duration : float
        Simulated time [s].
    settle : float
        Initial time [s] left out of the fit.
    sideslip_deg : float
        The side-slip disturbance [deg]: v_y of B raised by V·β (small angle).
    rate : float
        Output sample rate [Hz].

    Returns
    -------
    dict
        ``mach``, ``altitude_m``, ``eigen`` and ``fit`` ([real, imag] [1/s]),
        ``real_difference`` (fit − eigen [1/s]) and ``imag_relative_difference``.

    Raises
    ------
    KeyError
        The linearization has no weathercock mode.
    """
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


def gust_response_check(sys, trim, *, gust_speed: float | None = None, growth: float = 12.0,
                        decay: float = 4.0, max_window: float = 1.5, order: int = 16) -> dict:
    """The paper's drop test at one point of the diagram, against the eigenvalue.

    The detailed ``sys`` at ``trim`` (the atmosphere frozen there) is met by a small 1-cosine
    side gust of ``gust_speed`` [m/s] (default 1 m/s, and e^−``growth`` of that for a growing
    mode, so that the response stays linear while it grows) that lasts half a period of the
    least-damped oscillatory elastic mode (so that it excites that mode), and is flown by the
    nonlinear simulator. The mode's growth or decay is read from the response as the paper reads a
    drop's: ``fit``, the pole nearest the eigenvalue among ``order`` fitted to all the
    elastic coordinates by the multi-channel matrix pencil (a modal filter, the response
    projected on the mode's left eigenvector, is not used: the fins' modes come in
    near-degenerate sets, whose eigenvectors are ill-conditioned). The window after the gust
    lasts at most ``max_window`` [s], and only until the mode has grown by e^``growth`` — long
    enough for the fastest of the fins' near-degenerate flap modes to outgrow the others: with
    e^4 the pencil reads a blend, 30-90 % of the fastest rate; with e^12, 1 % — or decayed by
    e^``decay`` (before the other modes' residue masks it), eight periods at least.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The detailed model's unpowered flight system.
    trim : Trim
        The trim point (the start state).
    gust_speed : float, optional
        Gust amplitude [m/s]; None: 1 m/s, or e^−``growth`` m/s for a growing mode.
    growth : float
        Growth (in e-folds) that ends the window of a growing mode.
    decay : float
        Decay (in e-folds) that ends the window of a decaying mode.
    max_window : float
        Longest window [s] after the gust (but never under eight periods of the mode).
    order : int
        Poles fitted by the pencil (at most a quarter of the samples).

    Returns
    -------
    dict
        The mode's ``kind``, ``eigen`` and ``fit`` ([real, imag] [1/s]), the eigenvalue
        ``nearest`` the fit ([real, |imag|]: the fins' flap modes come in near-degenerate
        sets, and the gust may excite a sibling of the least-damped one most), the trim's
        ``mach`` and ``altitude_m``, and ``window_s`` [s].

    Raises
    ------
    ValueError
        The linearization has no oscillatory elastic mode.
    """
    from ..dynamics.equations import FREE
    from ..dynamics.simulator import Segment, Simulator, SolverOptions
    from ..dynamics.wind import Gust, WindModel
    from .linear import analyse

    frozen = frozen_atmosphere(sys, trim)
    lin = analyse(frozen, trim, Simulator(frozen, SolverOptions()).f(FREE))
    oscillatory = [m for m in lin.modes() if m["imag"] > 1.0 and m["kind"] not in
                   ("weathercock", "path", "axial")]
    if not oscillatory:
        raise ValueError("no oscillatory elastic mode to check")
    mode = oscillatory[0]  # the least damped (modes() is sorted by the real part)
    lam = complex(mode["real"], mode["imag"])
    f = lam.imag / (2 * np.pi)
    if gust_speed is None:
        gust_speed = float(np.exp(-growth)) if lam.real > 0 else 1.0
    # across the fall (horizontal, the fall vertical), from the south-west: the gust excites
    # the modes of both lateral planes; it lasts half a period of the mode
    gust = Gust(amplitude=gust_speed, length=trim.speed / (2.0 * f), start_time=0.0,
                direction=(1.0, 1.0, 0.0))
    gusty = replace(frozen, wind=WindModel(gusts=(gust,)))
    start = 3.0 / (2.0 * f) + 0.02  # the gust passed, the fastest transients gone
    span = growth if lam.real > 0 else decay
    window = min(max_window, span / abs(lam.real)) if lam.real != 0 else max_window
    window = max(window, 8.0 / f)
    sim = Simulator(gusty, SolverOptions(output_rate=40.0 * f, rtol=1e-8, max_step=0.25 / f))
    run = sim.run(trim.y.copy(), 0.0, [Segment(FREE, (), t_end=start + window)])
    keep = run.times >= start
    q = run.states[keep][:, frozen.layout.q].T
    q = q / np.maximum(np.abs(q).max(axis=1, keepdims=True), 1e-300)
    poles = matrix_pencil(run.times[keep], q, order=min(order, q.shape[1] // 4))
    p = poles[np.argmin(np.abs(poles - lam))]
    # the eigenvalue the fitted pole is nearest: the fins' flap modes come in sets a few 1/s
    # apart at one frequency, and the gust excites some of the set more than others
    near = lin.eigenvalues[np.argmin(np.abs(lin.eigenvalues - p))]
    return {"mach": float(trim.mach), "altitude_m": float(trim.altitude), "kind": mode["kind"],
            "eigen": [lam.real, lam.imag], "fit": [float(p.real), float(p.imag)],
            "nearest": [float(near.real), float(abs(near.imag))], "window_s": float(window)}


__all__ = ["frozen_atmosphere", "gust_response_check", "matrix_pencil", "time_domain_check"]
