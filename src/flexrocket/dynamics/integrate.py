"""Adaptive driver of the exponential integrator (`etd`): step-size control, events, output.

One call integrates one *segment* — a stretch of flight with one right-hand side (the rail, the
free flight) — from (t0, y0) to t_end or to its first terminal event:

* the step size is controlled on the error estimate of `etd.etd4_step` in the weighted RMS norm
  ‖err_i/(atol_i + rtol·max(|y_i|, |y1_i|))‖ (Hairer, Nørsett & Wanner, *Solving ODEs I*,
  §II.4), with the exponent 1/4, a safety factor 0.9 and growth limited to ×5 per step;
* known discontinuities (the thrust curve's corners, burnout, a gust's start) are
  ``breakpoints``: no step crosses one;
* the linear part L — the Jacobian of f with respect to the elastic coordinates — comes from
  the caller's ``linearize(t, y)`` at the start of every step (`dynamics.jacobian`; a stale L
  would cost step size, never accuracy: N = f − L y is exact for any L, but the fins'
  aerodynamic stiffness moves with the dynamic pressure too fast to keep one for long);
* events g(t, y) = 0 are found by their sign change over a step, located on the dense output
  (Brent's method) and then reached by a step of exactly that size;
* the state is sampled on the caller's output times from the dense output.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import brentq

from ..errors import RunError
from .etd import MAX_COND, LinearPart, dense_output, dense_rates, etd4_step


class IntegrationError(RunError):
    """The integration could not go on (step size underflow, a non-finite state)."""


@dataclass(frozen=True)
class Event:
    """g(t, y) = 0 crossed in ``direction`` (+1 rising, −1 falling, 0 either). ``terminal``
    ends the segment there."""

    name: str
    g: Callable[[float, np.ndarray], float]
    direction: int = 0
    terminal: bool = True


@dataclass
class Stats:
    """Work counters of a run."""

    n_rhs: int = 0
    n_loads: int = 0
    n_steps: int = 0
    n_rejected: int = 0
    n_jacobian: int = 0
    n_eig: int = 0
    n_fallback: int = 0

    def add(self, other: Stats) -> None:
        """Add ``other``'s counters to these, in place.

        Parameters
        ----------
        other : Stats
            The counters to add.
        """
        for k in ("n_rhs", "n_loads", "n_steps", "n_rejected", "n_jacobian", "n_eig",
                  "n_fallback"):
            setattr(self, k, getattr(self, k) + getattr(other, k))

    def as_dict(self) -> dict:
        """The counters by name.

        Returns
        -------
        dict of str to int
            ``n_rhs``, ``n_loads``, ``n_steps``, ``n_rejected``, ``n_jacobian``, ``n_eig``,
            ``n_fallback`` (a copy).
        """
        return dict(self.__dict__)


@dataclass
class SegmentResult:
    t: float
    y: np.ndarray
    f: np.ndarray
    event: str | None
    times: np.ndarray
    states: np.ndarray
    events: list = field(default_factory=list)
    step_times: list = field(default_factory=list)
    rates: np.ndarray | None = None  # ẏ at the samples from the dense output (NaN rows: none)


@dataclass(frozen=True)
class Settings:
    """Integrator settings: ``rtol``; ``atol`` (state-sized); step limits [s]; ``first_step``
    (None: from the error estimate's scale)."""

    rtol: float
    atol: np.ndarray
    max_step: float = np.inf
    min_step: float = 1e-9
    first_step: float | None = None


def elastic_jacobian(f, t: float, y: np.ndarray, f0: np.ndarray, e: slice,
                     scale: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(A, C): ∂f/∂y_e by forward differences, split into the elastic rows and the rest.

    Parameters
    ----------
    f : callable
        ``f(t, y) -> ẏ``; called 2n times.
    t : float
        Time [s].
    y : ndarray
        State, (size,).
    f0 : ndarray
        f(t, y), (size,).
    e : slice
        The elastic entries (q, q̇) of the state, 2n of them.
    scale : ndarray
        (2n,): typical magnitudes of the elastic entries (the difference step is
        √ε·max(|y_j|, scale_j)).

    Returns
    -------
    A : ndarray
        ∂ė/∂e, the elastic rows, (2n, 2n).
    C : ndarray
        ∂ṙ/∂e, the other rows in state order, (size − 2n, 2n).
    """
    m = e.stop - e.start
    cols = np.empty((y.size, m))
    sq = np.sqrt(np.finfo(float).eps)
    for j in range(m):
        k = e.start + j
        d = sq * max(abs(y[k]), scale[j])
        yy = y.copy()
        yy[k] += d
        cols[:, j] = (f(t, yy) - f0) / d
    A = cols[e]
    C = np.concatenate([cols[: e.start], cols[e.stop:]])
    return A, C


def linear_part(A: np.ndarray, C: np.ndarray, e: slice, label: str,
                fallback: Callable[[], tuple[np.ndarray, np.ndarray]] | None = None,
                stats: Stats | None = None) -> LinearPart:
    """`LinearPart` of (A, C), or of ``fallback()`` (the structure alone) when V would be
    ill-conditioned (module docstring of `etd`).

    Parameters
    ----------
    A : ndarray
        ∂ė/∂e, (2n, 2n).
    C : ndarray
        ∂ṙ/∂e of the other rows, (size − 2n, 2n).
    e : slice
        The elastic entries of the state.
    label : str
        What L holds (the fallback's is ``"structural"``).
    fallback : callable, optional
        ``fallback() -> (A, C)`` used when cond(V) > `etd.MAX_COND` or an eigenvalue is not
        finite; None: keep (A, C) whatever its conditioning.
    stats : Stats, optional
        Counts a fallback in ``n_fallback``.

    Returns
    -------
    etd.LinearPart
        L in modal form.
    """
    lin = LinearPart.from_blocks(A, C, e, label)
    if (lin.cond > MAX_COND or not np.all(np.isfinite(lin.lam))) and fallback is not None:
        if stats is not None:
            stats.n_fallback += 1
        A, C = fallback()
        lin = LinearPart.from_blocks(A, C, e, "structural")
    return lin


def difference_linearizer(f, e: slice, scale: np.ndarray, stats: Stats):
    """``linearize(t, y) -> (LinearPart, f(t, y))`` by differencing f itself (the reference
    path; 2n + 1 evaluations).

    Parameters
    ----------
    f : callable
        ``f(t, y) -> ẏ``.
    e : slice
        The elastic entries of the state.
    scale : ndarray
        (2n,) typical magnitudes of the elastic entries (`elastic_jacobian`).
    stats : Stats
        Counts the evaluations (``n_rhs``) and Jacobians (``n_jacobian``).

    Returns
    -------
    callable
        ``linearize(t, y)`` returning (`etd.LinearPart`, f(t, y)); L = 0 without elastic
        coordinates. No fallback to the structure alone.
    """
    m = e.stop - e.start

    def linearize(t, y):
        f0 = f(t, y)
        stats.n_rhs += 1
        if m == 0:
            return LinearPart.none(y.size, e), f0
        stats.n_jacobian += 1
        stats.n_rhs += m
        A, C = elastic_jacobian(f, t, y, f0, e, scale)
        return linear_part(A, C, e, "jacobian"), f0

    return linearize


class NumpyStepper:
    """The reference stepper: `etd.etd4_step` on a Python f, L from ``linearize``."""

    def __init__(self, f, linearize, stats: Stats):
        self.f, self._linearize, self.stats = f, linearize, stats

    def _fcount(self, t, y):
        self.stats.n_rhs += 1
        return self.f(t, y)

    def linearize(self, t, y, force: bool = False):
        """L and f at (t, y), by the ``linearize`` given.

        Parameters
        ----------
        t : float
            Time [s].
        y : ndarray
            State, (size,).
        force : bool
            Ask for a fresh L; ignored here (L is always computed afresh).

        Returns
        -------
        lin : etd.LinearPart
            L at (t, y).
        f0 : ndarray
            f(t, y), (size,).
        """
        return self._linearize(t, y)

    def step(self, t, y, h, f0, lin):
        """One `etd.etd4_step`.

        Parameters
        ----------
        t : float
            Time at the step's start [s].
        y : ndarray
            State there, (size,).
        h : float
            Step size [s].
        f0 : ndarray
            f(t, y), (size,).
        lin : etd.LinearPart
            L at the step's start.

        Returns
        -------
        y1 : ndarray
            State at t + h, (size,).
        err : ndarray
            Error estimate, (size,), zero in the elastic rows.
        dense : tuple
            The step's dense-output data.
        """
        y1, _, err, dense = etd4_step(self._fcount, t, y, h, f0, lin)
        return y1, err, dense

    def dense(self, lin, dense, times):
        """States inside a step (`etd.dense_output`).

        Parameters
        ----------
        lin : etd.LinearPart
            L of the step.
        dense : tuple
            The step's dense-output data (`step`).
        times : ndarray
            Times [s] within the step, (k,).

        Returns
        -------
        ndarray
            States, (k, size).
        """
        return dense_output(lin, dense, times, dense[2][1].size + lin.lam.size)

    def dense_rates(self, lin, dense, times):
        """States and their rates inside a step (`etd.dense_rates`).

        Parameters
        ----------
        lin : etd.LinearPart
            L of the step.
        dense : tuple
            The step's dense-output data (`step`).
        times : ndarray
            Times [s] within the step, (k,).

        Returns
        -------
        states : ndarray
            States, (k, size).
        rates : ndarray
            Their derivatives ẏ, (k, size).
        """
        return dense_rates(lin, dense, times, dense[2][1].size + lin.lam.size)


def first_step(y: np.ndarray, f0: np.ndarray, settings: Settings, elastic: slice) -> float:
    """Hairer's first step guess (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.4) on the
    rigid rows; the elastic rows are integrated exactly.

    Parameters
    ----------
    y : ndarray
        The start state, (size,).
    f0 : ndarray
        Its ẏ, (size,).
    settings : Settings
        Tolerances and the minimum step.
    elastic : slice
        The elastic entries of the state.

    Returns
    -------
    float
        h [s]: 0.01 d0/d1 of the scaled RMS norms of y and ẏ (1e-6 s when either is tiny),
        at least 100 × the minimum step.
    """
    rigid = np.ones(y.size, dtype=bool)
    rigid[elastic] = False
    sc = settings.atol[rigid] + settings.rtol * np.abs(y[rigid])
    d0 = np.sqrt(np.mean((y[rigid] / sc) ** 2))
    d1 = np.sqrt(np.mean((f0[rigid] / sc) ** 2))
    h = 0.01 * d0 / d1 if d0 > 1e-5 and d1 > 1e-5 else 1e-6
    return max(h, 100 * settings.min_step)


def integrate_segment(
    stepper,
    t0: float,
    y0: np.ndarray,
    t_end: float,
    settings: Settings,
    *,
    elastic: slice,
    events: Sequence[Event] = (),
    breakpoints: Sequence[float] = (),
    output_times: np.ndarray | None = None,
    h0: float | None = None,
    progress: Callable[[float], None] | None = None,
    stats: Stats | None = None,
    guard: Callable[[float, np.ndarray], str | None] | None = None,
    sampler: Callable[[float, np.ndarray], bool] | None = None,
) -> SegmentResult:
    """Integrate from t0 to t_end (module docstring) with ``stepper`` — `NumpyStepper` or the
    compiled `flight.KernelStepper`: ``linearize(t, y) -> (lin, f(t, y))``, ``step(t, y, h,
    f0, lin) -> (y1, err, dense)``, ``dense(lin, dense, times) -> states`` and
    ``dense_rates(lin, dense, times) -> (states, rates)`` (the samples' ẏ, kept in the
    result's ``rates``), each counting its evaluations in ``stats``. ``guard(t, y)``: a
    message when the run must stop (divergence), else None.

    Parameters
    ----------
    stepper : NumpyStepper or flight.KernelStepper
        The stepper (interface above).
    t0 : float
        Start time [s].
    y0 : ndarray
        Start state, (size,).
    t_end : float
        End time [s] (may be inf: then an event must end the segment).
    settings : Settings
        Tolerances and step limits.
    elastic : slice
        The elastic entries of the state (left out of the first-step guess).
    events : sequence of Event
        Events located over each step; a terminal one ends the segment.
    breakpoints : sequence of float
        Times [s] no step crosses (thrust curve corners, burnout, …).
    output_times : ndarray, optional
        Sample times [s]; those in (t0, t_end] are sampled, and t0 itself if listed. None:
        no samples but the terminal event's.
    h0 : float, optional
        First step size [s]; None: Hairer's guess from the rigid rows.
    progress : callable, optional
        ``progress(t)`` after every accepted step.
    stats : Stats, optional
        Work counters to add to; None: a new one.
    guard : callable, optional
        ``guard(t, y) -> str or None`` after every accepted step; a message ends the segment
        with the event ``"diverged"``.
    sampler : callable, optional
        ``sampler(t, y) -> bool`` after every accepted step that does not end the segment (a
        discrete controller's sample: its times belong in ``breakpoints``); True says it
        changed the right-hand side from t on (a held input), so f(t, y) is evaluated
        afresh — which the next step's linearization does anyway.

    Returns
    -------
    SegmentResult
        The end time and state, the name of the event that ended it (None at ``t_end``), the
        samples (``times``, ``states`` (k, size), ``rates`` (k, size), NaN rows where there
        is none), the events met as (name, t, message) and the accepted steps' times.

    Raises
    ------
    IntegrationError
        When the step size falls below ``settings.min_step``.
    """
    # Read whole (over 120 lines): the integrator's step loop: step, error control, events, output.
    stats = stats if stats is not None else Stats()
    n_state = y0.size
    rtol, atol = settings.rtol, settings.atol

    bps = np.array(sorted(b for b in breakpoints if t0 + 1e-12 < b < t_end - 1e-12) + [t_end])
    out_t = np.asarray([] if output_times is None else output_times, dtype=float)
    out_t = out_t[(out_t > t0) & (out_t <= t_end)]
    samples_t: list[float] = []
    samples_y: list[np.ndarray] = []
    samples_r: list[np.ndarray] = []  # ẏ at each sample: the dense output's, or NaN
    t, y = float(t0), np.array(y0, dtype=float)
    lin, f0 = stepper.linearize(t, y)
    if output_times is not None and np.any(np.isclose(output_times, t0, atol=1e-12)):
        samples_t.append(t0)
        samples_y.append(y0.copy())
        samples_r.append(np.array(f0, dtype=float))
    g_prev = [ev.g(t, y) for ev in events]
    h = first_step(y, f0, settings, elastic) if h0 is None else h0
    h = min(h, settings.max_step, bps[0] - t)
    rejected_in_row = 0
    out_k = 0
    record: list = []
    step_times = [t]
    while True:
        next_bp = bps[np.searchsorted(bps, t + 1e-12 * max(1.0, abs(t)))]
        h = min(h, settings.max_step, next_bp - t)
        if h < settings.min_step:
            raise IntegrationError(
                f"step size {h:.3g} s below the minimum {settings.min_step:g} s at t = {t:.6g} s")
        y1, err, dense = stepper.step(t, y, h, f0, lin)
        r = err / (atol + rtol * np.maximum(np.abs(y), np.abs(y1)))
        en = math.sqrt(float(r @ r) / n_state)  # the RMS norm of the scaled error
        if not math.isfinite(en) or not math.isfinite(float(y1.sum())):
            en = math.inf
        if en > 1.0:
            stats.n_rejected += 1
            rejected_in_row += 1
            h *= max(0.2, 0.9 * en ** -0.25) if math.isfinite(en) else 0.25
            if rejected_in_row == 2:  # perhaps L no longer fits: a fresh one
                lin, f0 = stepper.linearize(t, y, force=True)
            continue
        rejected_in_row = 0
        t1 = t + h
        # Events: sign changes over the step, the earliest located on the dense output.
        hit = None
        g_new = [ev.g(t1, y1) for ev in events]
        for i, ev in enumerate(events):
            ga, gb = g_prev[i], g_new[i]
            crossed = (ga < 0 <= gb and ev.direction >= 0) or (ga > 0 >= gb and ev.direction <= 0)
            if not crossed:
                continue
            if gb == 0.0:
                te = t1
            else:
                def gd(tt, ev=ev, lin=lin, dense=dense):
                    return ev.g(tt, stepper.dense(lin, dense, np.array([tt]))[0])
                te = brentq(gd, t, t1, xtol=1e-12 * max(1.0, abs(t1)), rtol=1e-15)
            if hit is None or te < hit[0]:
                hit = (te, i)
        if hit is not None and hit[0] < t1 - 1e-12 * max(1.0, abs(t1)):
            # Land on the event with a step of exactly that size.
            te, i = hit
            he = te - t
            if he > 0:
                y1, err, dense = stepper.step(t, y, he, f0, lin)
            else:
                y1 = y.copy()
            t1, h_taken = te, he
            g_new = [ev.g(t1, y1) for ev in events]
        else:
            h_taken = h
        # Output samples inside (t, t1].
        k_end = np.searchsorted(out_t, t1 + 1e-12 * max(1.0, abs(t1)), side="right")
        if k_end > out_k:
            ts = out_t[out_k:k_end]
            samples_t.extend(ts.tolist())
            ys_, rs_ = stepper.dense_rates(lin, dense, ts)
            samples_y.extend(ys_)
            samples_r.extend(rs_)
            out_k = k_end
        stats.n_steps += 1
        t, y = t1, y1
        step_times.append(t)
        if progress is not None:
            progress(t)
        if guard is not None:
            msg = guard(t, y)
            if msg is not None:
                record.append(("diverged", t, msg))
                return _result(t, y, None, "diverged", samples_t, samples_y, record, step_times,
                               samples_r)
        if hit is not None:
            te, i = hit
            ev = events[i]
            record.append((ev.name, t, None))
            if ev.terminal:
                if not samples_t or samples_t[-1] < t:
                    samples_t.append(t)
                    samples_y.append(y.copy())
                    samples_r.append(np.full(y.size, np.nan))
                return _result(t, y, None, ev.name, samples_t, samples_y, record, step_times,
                               samples_r)
        g_prev = g_new
        if t >= t_end - 1e-12 * max(1.0, abs(t_end)):
            return _result(t, y, None, None, samples_t, samples_y, record, step_times,
                           samples_r)
        if sampler is not None and sampler(t, y):
            g_prev = [ev.g(t, y) for ev in events]  # an event of f (lift-off) sees the input
        lin, f0 = stepper.linearize(t, y)
        en = max(en, 1e-8)
        factor = 0.9 * en ** -0.25
        h = h_taken * min(5.0, max(0.2, factor))


def _result(t, y, f0, event, ts, ys, record, step_times, rs) -> SegmentResult:
    states = np.array(ys) if ys else np.zeros((0, y.size))
    rates = np.array(rs) if rs else np.zeros((0, y.size))
    return SegmentResult(t=t, y=y, f=f0, event=event, times=np.array(ts), states=states,
                         events=record, step_times=step_times, rates=rates)


__all__ = ["Event", "IntegrationError", "NumpyStepper", "SegmentResult", "Settings", "Stats",
           "difference_linearizer", "elastic_jacobian", "first_step", "integrate_segment",
           "linear_part"]
