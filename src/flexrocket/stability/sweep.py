"""Sweeps of σ_d over fin thickness × Mach for the detailed and the planar model (the paper's
fig. 7; DESIGN §9, §11).

What does not change across the sweep is built once, in the main process: the thickness basis
of the detailed model (`stability.thickness`) and the sweep's context. A thickness row is one
task — the vehicle and its aerodynamics at that thickness (the estimator re-run: the fins'
thickness drag moves the trim), the detailed body from the basis, then every Mach: the
terminal-fall trim, the detailed model's linearization and eigen-solve, the planar model's. The
tasks go to any `parallel` executor; each finished point is appended to a log
(``points.jsonl``, one line written and flushed at a time), so ``resume`` continues after an
interruption with no recorded point computed again, and a torn last line (a killed write) is
simply ignored and recomputed. The neutral curve t_crit(M) is found by root finding on σ_d in
thickness (Brent, bracketed by the grid's sign changes; the thickest crossing: above it the
vehicle is stable), not read off the grid. σ_d of the basis is checked against fresh reductions
at a few points and the difference reported.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import ConfigError, ParameterError
from .analysis import MODELS
from .fincalibration import planar_plate
from .planar import PLANAR_FINS, planar_aero, planar_fin_kind, planar_model, planar_sigma
from .thickness import BASES

N_EIG = 12  # eigenvalues kept per point (largest real parts, non-neutral, upper half-plane)


@dataclass(frozen=True)
class SweepSpec:
    """The grid: ``thickness`` [m] and ``mach`` (increasing), the ``models``, the basis'
    sample thicknesses, and the planar model's fin DOF (``torsion`` or ``flap``). The trim is
    the terminal fall at each Mach, or with an ``altitude`` [m above sea level] steady flight
    there at the flight-path angle ``gamma`` [rad, default −90°: the fall's attitude]."""

    thickness: np.ndarray
    mach: np.ndarray
    models: tuple[str, ...] = MODELS
    samples: tuple[float, ...] | None = None
    planar_dof: str = "torsion"
    altitude: float | None = None
    gamma: float = -np.pi / 2
    basis: str = "union"  # the detailed body over thickness: `thickness.BASES`

    def __post_init__(self) -> None:
        t = np.asarray(self.thickness, dtype=float).ravel()
        m = np.asarray(self.mach, dtype=float).ravel()
        if t.size < 1 or np.any(t <= 0) or np.any(np.diff(t) <= 0):
            raise ParameterError("thickness", "values must be > 0 and increase")
        if m.size < 1 or np.any(m <= 0) or np.any(np.diff(m) <= 0):
            raise ParameterError("mach", "values must be > 0 and increase")
        for mod in self.models:
            if mod not in MODELS:
                raise ParameterError("models", f"expected detailed, planar or both, got {mod!r}")
        if self.basis not in BASES:
            raise ParameterError("basis", f"expected one of {', '.join(BASES)}, got "
                                 f"{self.basis!r}")
        if self.planar_dof not in PLANAR_FINS:
            raise ParameterError("planar_dof", f"expected one of {', '.join(PLANAR_FINS)}, "
                                 f"got {self.planar_dof!r}")
        object.__setattr__(self, "thickness", t)
        object.__setattr__(self, "mach", m)
        if self.samples is None:
            object.__setattr__(self, "samples", (float(t[0]), float(np.sqrt(t[0] * t[-1])),
                                                 float(t[-1])) if t.size > 1 else (float(t[0]),))


@dataclass(frozen=True)
class SweepContext:
    """Everything a worker needs (picklable, no FE model): the parametric vehicle, the aero
    source and its options, the key nodes, the thickness basis, the models; the vehicle's
    geometric mass and first moment without its fins (for the estimator's moment reference at
    any thickness), and the file sources' tables (which do not depend on the thickness)."""

    vehicle: object
    aero: object  # casefile.AeroSpec
    key_nodes: dict
    basis: object  # stability.thickness.ThicknessBasis
    models: tuple[str, ...]
    planar_dof: str = "torsion"
    altitude: float | None = None
    gamma: float = -np.pi / 2
    mass_no_fins: float = 0.0
    moment_no_fins: float = 0.0
    tables: object = None  # aero.summary.AeroSet for non-estimator sources
    fin_calibration: object = None  # stability.fincalibration.FinCalibration (calibrated fin)


def sweep_context(case, spec: SweepSpec) -> SweepContext:
    """What every task of the sweep shares, built once in the main process.

    Parameters
    ----------
    case : case.Case
        The loaded case (a meshed FE model with a fin-thickness split).
    spec : SweepSpec
        The grid and the models.

    Returns
    -------
    SweepContext
        The vehicle, aero options and key nodes, the thickness basis (`ThicknessBasis`
        over ``spec.samples``, only the first sample without the detailed model, or
        `FreshReductions`), the vehicle's mass [kg] and first moment (mass × station,
        [kg·m]) without its fins, the file sources' tables, and the FE fin of a calibrated
        planar fin.
    """
    from .thickness import FreshReductions, thickness_basis

    fe = case.fe_config or {}
    keys = dict(fe.get("key_nodes", {}))
    keys.update(case.spec.aero.key_nodes)
    if spec.basis == "fresh":
        basis = FreshReductions(case.model(), case.spec.flight.shapes,
                                damping=case.spec.flight.damping, samples=spec.samples)
    else:
        basis = thickness_basis(case.model(), spec.samples, case.spec.flight.shapes,
                                damping=case.spec.flight.damping) if "detailed" in spec.models \
            else thickness_basis(case.model(), spec.samples[:1], case.spec.flight.shapes,
                                 damping=case.spec.flight.damping)
    from ..geometry import fin_set_mass_properties, mass_properties

    v = case.vehicle
    mp = mass_properties(v)
    m_f = sum(fin_set_mass_properties(fs, v.fin_root_radius(k)).mass
              for k, fs in enumerate(v.fins))
    s_f = sum(fin_set_mass_properties(fs, v.fin_root_radius(k)).mass
              * fin_set_mass_properties(fs, v.fin_root_radius(k)).cg_station
              for k, fs in enumerate(v.fins))
    tables = None if case.spec.aero.source == "estimator" else case.aero_set
    calibration = None
    if "planar" in spec.models and planar_fin_kind(spec.planar_dof)[1]:
        from .fincalibration import fin_calibration

        calibration = fin_calibration(case.model(), v)
    return SweepContext(vehicle=v, aero=case.spec.aero, key_nodes=keys, basis=basis,
                        models=tuple(spec.models), planar_dof=spec.planar_dof,
                        altitude=spec.altitude, gamma=spec.gamma,
                        mass_no_fins=mp.mass - m_f,
                        moment_no_fins=mp.mass * mp.cg_station - s_f, tables=tables,
                        fin_calibration=calibration)


MACH_WINDOW = 0.02
"""Half-width of the Mach range a one-Mach evaluation (a t_crit root) resamples its
coefficients over (`aero.components.ComponentSet.mach_window`): the trim, the planar model's
Mach slope (±1e-3) and the Jacobian's speed steps stay well inside it."""


def _system_at(ctx: SweepContext, thickness: float, mach: float | None = None):
    """The unpowered `FlightSystem` of the detailed model at ``thickness`` and the vehicle;
    ``mach``: the system serves that Mach only (its coefficients resampled about it, the same
    loads there, `MACH_WINDOW`)."""
    from ..aero.estimator import flight_mach_grid
    from ..dynamics.environment import standard_atmosphere_table
    from ..dynamics.equations import FlightSystem
    from ..dynamics.massmodel import VariableMassBody
    from ..vehicle import build_flight_vehicle, with_drag, with_out_of_range

    v = ctx.vehicle
    vt = replace(v, fins=tuple(replace(fs, thickness=float(thickness)) for fs in v.fins))
    a = ctx.aero
    if ctx.tables is not None:
        aero = ctx.tables
    else:
        # The estimator about the geometric CG at this thickness (the fins' share recomputed:
        # the rest of the vehicle's mass properties do not change).
        from ..aero.estimator import estimate
        from ..geometry import fin_set_mass_properties

        parts = [fin_set_mass_properties(fs, vt.fin_root_radius(k))
                 for k, fs in enumerate(vt.fins)]
        m = ctx.mass_no_fins + sum(p.mass for p in parts)
        cg = (ctx.moment_no_fins + sum(p.mass * p.cg_station for p in parts)) / m
        aero = estimate(vt, flight_mach_grid(a.mach_max), moment_reference=cg,
                        fin_profile=a.fin_profile, roughness=a.roughness,
                        protuberances=a.protuberances)
    body = ctx.basis.body(thickness)
    window = None if mach is None else (mach - MACH_WINDOW, mach + MACH_WINDOW)
    fv = build_flight_vehicle(body, vt, aero.body, aero.fins, key_nodes=ctx.key_nodes,
                              root_nodes=a.fin_roots, mach_window=window)
    if a.drag is not None:
        fv = with_drag(fv, a.drag)
    if a.out_of_range != "error":
        fv = with_out_of_range(fv, a.out_of_range)
    sys = FlightSystem(vehicle=fv, mass=VariableMassBody(body, None),
                       atmosphere=standard_atmosphere_table())
    return sys, vt


def _mass_props(body) -> tuple[float, float, float]:
    """(mass, CG station, pitch inertia about the CG) of a body's rigid terms."""
    m = body.mass
    c = body.c / m
    J = body.J0 - m * (c @ c * np.eye(3) - np.outer(c, c))
    return m, -c[0], float(J[1, 1])


def _planar_note(planar_dof: str) -> str:
    dof, calibrated = planar_fin_kind(planar_dof)
    return (f"planar model: the fin's {dof} on its root spring, "
            + ("calibrated on the FE fin's root-clamped mode" if calibrated
               else "the strip formulas' (St-Venant torsion or the plate's bending)"))


def point(sys, vt, mach: float, models, sim=None, planar_dof: str = "torsion",
          altitude: float | None = None, gamma: float = -np.pi / 2,
          calibration=None) -> dict:
    """σ_d and the leading eigenvalues of each model at one Mach (the terminal-fall trim,
    or steady flight at ``altitude`` and ``gamma``); ``calibration``: the FE fin of a
    calibrated planar fin.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The unpowered system of the detailed model at the row's thickness.
    vt : geometry.Vehicle
        The vehicle at that thickness (the planar fin's plate).
    mach : float
        Mach number of the trim.
    models : sequence of str
        ``detailed`` and/or ``planar``.
    sim : dynamics.simulator.Simulator, optional
        The detailed model's simulator of ``sys`` (its right-hand side and compiled
        Jacobian), reused across a row; None: a new one.
    planar_dof : str
        The planar fin (`planar.PLANAR_FINS`).
    altitude : float, optional
        Altitude [m above sea level] of a steady flight; None: the terminal fall.
    gamma : float
        Flight-path angle [rad] of the steady flight.
    calibration : fincalibration.FinCalibration, optional
        The FE fin (calibrated planar fins only).

    Returns
    -------
    dict
        ``mach``, ``altitude_m`` and ``qbar_pa`` [Pa] of the trim, and per model
        ``sigma_d`` [1/s], ``kind`` of the leading mode and ``eigenvalues`` (up to `N_EIG`
        [real, imag, kind], largest real part first); without a trim, ``altitude_m`` None,
        ``error`` the message and empty model entries.
    """
    from ..dynamics.equations import FREE
    from ..dynamics.simulator import Simulator, SolverOptions
    from .linear import analyse
    from .trim import steady_trim, terminal_trim

    detailed = "detailed" in models
    if detailed:
        sim = sim or Simulator(sys, SolverOptions())
    f = sim.f(FREE) if detailed else None
    out: dict = {"mach": float(mach)}
    try:
        if altitude is None:
            trim = terminal_trim(sys, mach=mach, f_free=f, elastic=detailed)
        else:
            trim = steady_trim(sys, mach=mach, altitude=altitude, gamma=gamma, f_free=f,
                               elastic=detailed)
    except ConfigError as exc:
        out.update({"altitude_m": None, "error": str(exc)})
        for m in models:
            out[m] = {"sigma_d": None, "eigenvalues": [], "kind": None}
        return out
    out["altitude_m"] = trim.altitude
    out["qbar_pa"] = 0.5 * trim.density * trim.speed**2
    if "detailed" in models:
        lin = analyse(sys, trim, f, kernel=sim)
        modes = lin.modes()[:N_EIG]
        out["detailed"] = {"sigma_d": lin.sigma_d,
                           "kind": modes[0]["kind"] if modes else None,
                           "eigenvalues": [[m["real"], m["imag"], m["kind"]] for m in modes]}
    if "planar" in models:
        mass, cg, iyy = _mass_props(sys.mass.full)
        aero = planar_aero(sys.vehicle, cg, trim.mach)
        plate = planar_plate(vt, cg, planar_dof, calibration)
        pm = planar_model(trim, aero, plate, mass, iyy)
        from .planar import planar_modes

        modes = planar_modes(pm)
        rel = [m for m in modes if not m["neutral"]][:N_EIG]
        out["planar"] = {"sigma_d": planar_sigma(pm), "kind": rel[0]["kind"] if rel else None,
                         "eigenvalues": [[m["real"], m["imag"], m["kind"]] for m in rel]}
    return out


def row_task(args) -> list[dict]:
    """One thickness row: (ctx, i_thickness, thickness, [(j, mach) …]) → point dicts.

    Parameters
    ----------
    args : tuple
        (ctx `SweepContext`, row index i, thickness [m], list of (column index j, Mach)).

    Returns
    -------
    list of dict
        The `point` dict of each Mach, with ``i``, ``j`` and ``thickness_m`` added.
    """
    ctx, i, thickness, machs = args
    from ..dynamics.simulator import Simulator, SolverOptions

    sys, vt = _system_at(ctx, thickness)
    sim = Simulator(sys, SolverOptions())
    out = []
    for j, mach in machs:
        p = point(sys, vt, mach, ctx.models, sim, ctx.planar_dof, ctx.altitude, ctx.gamma,
                  ctx.fin_calibration)
        p.update({"i": int(i), "j": int(j), "thickness_m": float(thickness)})
        out.append(p)
    return out


def modes_at(ctx: SweepContext, model: str, thickness: float,
             mach: float) -> tuple[float, np.ndarray]:
    """σ_d [1/s] of ``model`` at one (thickness [m], Mach) (NaN where there is no trim) and
    its leading eigenvalues [1/s] (upper half-plane, non-neutral, largest real part first,
    `N_EIG` of them).

    Parameters
    ----------
    ctx : SweepContext
        The sweep's context (`sweep_context`).
    model : str
        ``detailed`` or ``planar``.
    thickness : float
        Fin thickness [m].
    mach : float
        Mach number (the system's coefficients resampled about it, `MACH_WINDOW`).

    Returns
    -------
    sigma_d : float
        σ_d [1/s], NaN without a trim.
    eigenvalues : ndarray
        Complex, up to `N_EIG`, [1/s].
    """
    sys, vt = _system_at(ctx, thickness, mach)
    p = point(sys, vt, mach, (model,), planar_dof=ctx.planar_dof, altitude=ctx.altitude,
              gamma=ctx.gamma, calibration=ctx.fin_calibration)
    s = p[model]["sigma_d"]
    lam = np.array([complex(re_, im_) for re_, im_, _ in p[model]["eigenvalues"]])
    return (float("nan") if s is None else float(s)), lam


def sigma_at(ctx: SweepContext, model: str, thickness: float, mach: float) -> float:
    """σ_d [1/s] of ``model`` at one (thickness [m], Mach) (NaN where there is no trim).

    Parameters
    ----------
    ctx : SweepContext
        The sweep's context (`sweep_context`).
    model : str
        ``detailed`` or ``planar``.
    thickness : float
        Fin thickness [m].
    mach : float
        Mach number.

    Returns
    -------
    float
        σ_d [1/s] (`modes_at`).
    """
    return modes_at(ctx, model, thickness, mach)[0]


def _nearest(lam: np.ndarray, ref: complex) -> complex | None:
    """The eigenvalue of ``lam`` that continues ``ref``: the nearest, when it is clearly
    nearer than the next distinct one (half the distance; a symmetric vehicle's repeated
    eigenvalues, equal to 1e-6, count once); None when the match is ambiguous."""
    if lam.size == 0:
        return None
    d = np.abs(lam - ref)
    order = np.argsort(d)
    best = lam[order[0]]
    scale = max(abs(best), 1e-12)
    rest = [d[k] for k in order[1:] if abs(lam[k] - best) > 1e-6 * scale]
    if rest and not d[order[0]] < 0.5 * rest[0]:
        return None
    return complex(best)


ROOT_XTOL, ROOT_RTOL = 1e-7, 1e-3  # t_crit's tolerance [m] and relative


def _root_task(args) -> float:
    """t_crit in one bracket: (ctx, model, mach, t_lo, t_hi[, σ_lo, σ_hi[, λ_lo, λ_hi]]) →
    the root of σ_d(t) = 0 by Brent's method (*Algorithms for Minimization without
    Derivatives*, 1973, ch. 4); the grid's values at the bracket's ends are not computed again.

    σ_d = max Re λ has a kink where the leading mode changes, which is usual at a crossing: a
    damped mode leads on the stable side, the one going unstable on the other, and Brent's
    interpolation, fed the stable side's flat σ_d, falls back to bisecting. So the function
    Brent sees is σ_d where it is > 0 and, on the stable side, the real part of the eigenvalue
    continuing the crossing mode (`_nearest` to the leading eigenvalue at the nearest unstable
    point found; ``λ_lo``, ``λ_hi``: the ends' leading eigenvalues, N_EIG, largest real part
    first). It has σ_d's sign everywhere (on the stable side every Re λ < 0), so the bracket
    and the result are σ_d's own; only the interpolation gains, and a match that is
    ambiguous leaves σ_d itself."""
    from scipy.optimize import brentq

    ctx, model, mach, lo, hi, *ends = args
    sig = dict(zip((lo, hi), ends[:2], strict=False))
    lam = {x: np.asarray(v) for x, v in zip((lo, hi), ends[2:4], strict=False)}

    def surrogate(x: float) -> float:
        if x not in sig or x not in lam:
            s_x, lam[x] = modes_at(ctx, model, x, mach)
            sig.setdefault(x, s_x)
        s_x = sig[x]
        if not s_x <= 0 or not lam[x].size:
            return s_x
        ups = [u for u in lam if sig.get(u, 0.0) > 0 and lam[u].size]
        if not ups:
            return s_x
        u = min(ups, key=lambda u: abs(u - x))
        match = _nearest(lam[x], complex(lam[u][0]))
        return match.real if match is not None and match.real < 0 else s_x

    for end in (lo, hi):
        if sig.get(end) == 0.0:
            return float(end)
    return float(brentq(surrogate, lo, hi, xtol=ROOT_XTOL, rtol=ROOT_RTOL))


def _time_task(args) -> dict:
    """The time-domain cross-check (`stability.timedomain`) of the detailed model at one
    (thickness, Mach): (ctx, thickness, mach) → its dict, with the thickness."""
    from ..dynamics.equations import FREE
    from ..dynamics.simulator import Simulator, SolverOptions
    from .timedomain import time_domain_check
    from .trim import steady_trim, terminal_trim

    ctx, thickness, mach = args
    sys, _ = _system_at(ctx, thickness)
    f = Simulator(sys, SolverOptions()).f(FREE)
    trim = terminal_trim(sys, mach=mach, f_free=f) if ctx.altitude is None else steady_trim(
        sys, mach=mach, altitude=ctx.altitude, gamma=ctx.gamma, f_free=f)
    return {"thickness_m": float(thickness), **time_domain_check(sys, trim)}


def crossings(thickness: np.ndarray, sigma: np.ndarray) -> list[tuple[float, float]]:
    """The grid intervals where σ_d changes sign (exact zeros as degenerate intervals)."""
    ok = np.isfinite(sigma)
    t, s = thickness[ok], sigma[ok]
    out = []
    for k in range(t.size - 1):
        if s[k] == 0.0:
            out.append((float(t[k]), float(t[k])))
        elif s[k] * s[k + 1] < 0:
            out.append((float(t[k]), float(t[k + 1])))
    if t.size and s[-1] == 0.0:
        out.append((float(t[-1]), float(t[-1])))
    return out


def neutral_thickness(ctx, model: str, thickness: np.ndarray, sigma: np.ndarray,
                      mach: float) -> tuple[float | None, list[float]]:
    """t_crit at ``mach`` (the thickest crossing of σ_d = 0 in thickness) and every crossing,
    by Brent's method inside each sign change of the grid's σ_d.

    Parameters
    ----------
    ctx : SweepContext
        The sweep's context (`sweep_context`).
    model : str
        ``detailed`` or ``planar``.
    thickness : ndarray
        The thickness grid [m], increasing, ``(k,)``.
    sigma : ndarray
        σ_d [1/s] on it at ``mach``, ``(k,)`` (NaN: no trim, skipped).
    mach : float
        Mach number.

    Returns
    -------
    t_crit : float or None
        The thickest root [m]; None without a sign change.
    roots : list of float
        Every root [m], thinnest first.
    """
    roots = [lo if lo == hi else _root_task((ctx, model, mach, lo, hi))
             for lo, hi in crossings(thickness, sigma)]
    return (max(roots) if roots else None), roots


@dataclass
class SweepResult:
    """The grids (model → σ_d (thickness × Mach)), t_crit per model over Mach, the points' logs
    and the checks of the basis against fresh reductions."""

    spec: SweepSpec
    sigma: dict
    kinds: dict
    altitude: np.ndarray
    qbar: np.ndarray
    eigen: dict
    t_crit: dict = field(default_factory=dict)
    crossings: dict = field(default_factory=dict)
    basis_check: list = field(default_factory=list)
    time_check: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    executor: str = "serial"
    n_computed: int = 0

    def as_dict(self) -> dict:
        """The result as plain data (the CLI's JSON).

        Returns
        -------
        dict
            ``thickness_m``, ``mach``, ``sigma_d`` (model → rows over thickness of σ_d [1/s]
            over Mach, None where missing), ``t_crit_m``, ``t_crit_ratio``, ``basis_check``,
            ``time_check``, ``altitude_m``, ``notes``, ``executor``, ``n_computed``.
        """
        def clean(a):
            return [[None if not np.isfinite(x) else float(x) for x in row] for row in a]

        return {"thickness_m": self.spec.thickness.tolist(), "mach": self.spec.mach.tolist(),
                "sigma_d": {m: clean(self.sigma[m]) for m in self.sigma},
                "t_crit_m": {m: self.t_crit.get(m, []) for m in self.sigma},
                "t_crit_ratio": self.ratio(), "basis_check": self.basis_check,
                "time_check": self.time_check,
                "altitude_m": clean(self.altitude), "notes": self.notes,
                "executor": self.executor, "n_computed": self.n_computed}

    def text(self) -> str:
        """The `flexrocket sweep` report: t_crit [mm] of each model over Mach and their ratio,
        then the time-domain and basis checks and the notes.

        Returns
        -------
        str
            The report, lines joined by newlines.
        """
        models = tuple(self.sigma)
        spec = self.spec
        lines = [f"sweep of {len(spec.thickness)} thicknesses × {len(spec.mach)} Mach numbers, "
                 f"models {', '.join(models)} ({self.n_computed} points computed, executor "
                 f"{self.executor})",
                 f"{'Mach':>6} " + " ".join(f"{'t_crit ' + m + ' [mm]':>22}" for m in models)
                 + ("   ratio" if len(models) == 2 else "")]
        ratio = self.ratio()
        for j, mach in enumerate(spec.mach):
            cells = []
            for m in models:
                v = self.t_crit[m][j]
                cells.append(f"{'—' if v is None else f'{v * 1e3:.4f}':>22}")
            r = ratio[j] if ratio else None
            lines.append(f"{mach:6.3f} " + " ".join(cells)
                         + (f"   {r:.3f}" if r is not None else ""))
        for c in self.time_check:
            lines.append(f"time-domain check at {c['thickness_m'] * 1e3:.3g} mm, Mach "
                         f"{c['mach']:.3g}: weathercock λ = {c['eigen'][0]:.4g} ± "
                         f"{c['eigen'][1]:.4g}i (eigenvalue), {c['fit'][0]:.4g} ± "
                         f"{c['fit'][1]:.4g}i (fitted to the side-slip response)")
        lines += [f"note: {note}" for note in self.notes]
        for c in self.basis_check:
            lines.append(f"basis check at {c['thickness_m'] * 1e3:.3g} mm, Mach "
                         f"{c['mach']:.3g}: σ_d {c['sigma_basis']:.5g} (basis, "
                         f"{c['n_basis']} shapes) against {c['sigma_fresh']:.5g} (fresh, "
                         f"{c['n_fresh']})")
        return "\n".join(lines)

    def ratio(self) -> list:
        """t_crit(detailed)/t_crit(planar) over Mach (None where either is missing).

        Returns
        -------
        list
            One float or None per Mach; empty unless both models were swept.
        """
        if not {"detailed", "planar"} <= set(self.t_crit):
            return []
        return [None if a is None or b is None else a / b
                for a, b in zip(self.t_crit["detailed"], self.t_crit["planar"], strict=True)]


def _read_log(path: Path, spec: SweepSpec) -> dict:
    """Finished points of a log: (i, j) → point dict; a torn last line is dropped; a log of
    another grid is an error."""
    done = {}
    with open(path, encoding="utf-8") as fh:
        lines = fh.read().split("\n")
    for k, line in enumerate(lines):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
        except json.JSONDecodeError:
            if k >= len(lines) - 2:  # the last write was cut short: recompute that point
                continue
            raise ConfigError(f"{path}, line {k + 1}: not a sweep record") from None
        if k == 0:
            if rec.get("grid") != _grid_key(spec):
                raise ParameterError("resume", f"{path} holds a sweep of another grid or model "
                                     "set: give the same thicknesses, Mach numbers, models "
                                     "and planar fin, or another output directory")
            continue
        done[(rec["i"], rec["j"])] = rec
    return done


def _drop_torn_tail(path: Path) -> None:
    """Cut a log back to its last complete line, so that appended records start on a line of
    their own (a killed write leaves a partial last line)."""
    data = path.read_bytes()
    if data and not data.endswith(b"\n"):
        os.truncate(path, data.rfind(b"\n") + 1)


def _grid_key(spec: SweepSpec) -> dict:
    return {"thickness": [round(float(x), 12) for x in spec.thickness],
            "mach": [round(float(x), 12) for x in spec.mach], "models": list(spec.models),
            "planar_dof": spec.planar_dof, "altitude": spec.altitude,
            "gamma": round(float(spec.gamma), 12),
            # a fresh sweep's log says so (the union's logs, from before, say nothing)
            **({"basis": spec.basis} if spec.basis != "union" else {})}


def _append(fd: int, rec: dict) -> None:
    data = (json.dumps(rec) + "\n").encode()
    os.write(fd, data)
    os.fsync(fd)


def run_sweep(case, spec: SweepSpec, *, executor=None, out_dir=None, resume: bool = False,
              progress: bool = False, check_basis: bool = True,
              time_check: int = 0) -> SweepResult:
    """The sweep (module docstring); ``time_check``: that many Mach numbers (spread over the
    grid's) at which the detailed model's weathercock eigenvalue is checked against a
    time-domain fit (`stability.timedomain`), at the thickest fin.

    Parameters
    ----------
    case : case.Case
        The loaded case (a meshed model).
    spec : SweepSpec
        The grid and the models.
    executor : optional
        A `parallel` executor (``map_unordered``); None: `parallel.SerialExecutor`.
    out_dir : str or os.PathLike, optional
        Folder of the point log ``points.jsonl`` and ``sweep.nc``; None: nothing written.
    resume : bool
        Continue the log in ``out_dir`` (same grid) instead of starting afresh.
    progress : bool
        Show progress bars (tqdm, on stderr).
    check_basis : bool
        Check the union basis' σ_d against fresh reductions (`check_against_fresh`;
        detailed model, union basis only).
    time_check : int
        Number of Mach numbers of the time-domain check (0: none; detailed model only).

    Returns
    -------
    SweepResult
        σ_d grids, t_crit [m] per model and Mach, the checks and the notes.

    Raises
    ------
    ParameterError
        ``resume`` with a log of another grid.
    ConfigError
        A corrupt log line (other than a torn last one).
    """
    from ..parallel import SerialExecutor

    executor = executor or SerialExecutor()
    ctx = sweep_context(case, spec)
    nt, nm = spec.thickness.size, spec.mach.size
    log = None
    done: dict = {}
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        log = out / "points.jsonl"
        if resume and log.exists():
            done = _read_log(log, spec)
            _drop_torn_tail(log)
        elif log.exists():
            log.unlink()
    tasks = []
    for i, t in enumerate(spec.thickness):
        todo = [(j, float(m)) for j, m in enumerate(spec.mach) if (i, j) not in done]
        if todo:
            tasks.append((ctx, i, float(t), todo))
    bar = None
    if progress:
        import sys

        from tqdm import tqdm

        bar = tqdm(total=nt * nm, initial=len(done), desc="sweep", unit="point",
                   file=sys.stderr)
    fd = None
    if log is not None:
        new = not log.exists() or log.stat().st_size == 0
        fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_APPEND, 0o644)
        if new:
            _append(fd, {"grid": _grid_key(spec)})
    computed = 0
    # The netCDF of the points so far is rewritten (atomically) every tenth of the rows, so an
    # interrupted sweep leaves a readable partial result beside its log.
    every = max(1, -(-len(tasks) // 10))
    try:
        for n_rows, (_, rows) in enumerate(executor.map_unordered(row_task, tasks), 1):
            for rec in rows:
                done[(rec["i"], rec["j"])] = rec
                computed += 1
                if fd is not None:
                    _append(fd, rec)
            if bar is not None:
                bar.update(len(rows))
            if out_dir is not None and n_rows % every == 0 and n_rows < len(tasks):
                partial = _assemble(spec, done)
                partial.notes = ["partial: the sweep was still running"]
                write_sweep(partial, Path(out_dir) / "sweep.nc")
    finally:
        if fd is not None:
            os.close(fd)
        if bar is not None:
            bar.close()
    res = _assemble(spec, done)
    res.executor, res.n_computed = getattr(executor, "name", "serial"), computed
    # t_crit: the thickest sign change of each Mach's column, refined by root finding (the
    # root tasks go to the same executor).
    tasks, where = [], []
    for m in spec.models:
        res.t_crit[m] = [None] * spec.mach.size
        res.crossings[m] = [[] for _ in spec.mach]
        for j, mach in enumerate(spec.mach):
            br = crossings(spec.thickness, res.sigma[m][:, j])
            res.crossings[m][j] = br
            if br:
                lo, hi = br[-1]
                if lo == hi:
                    res.t_crit[m][j] = lo
                else:
                    col = res.sigma[m][:, j]
                    i_lo = int(np.flatnonzero(spec.thickness == lo)[0])
                    i_hi = int(np.flatnonzero(spec.thickness == hi)[0])
                    ev = res.eigen[m][:, j]
                    tasks.append((ctx, m, float(mach), lo, hi, float(col[i_lo]),
                                  float(col[i_hi]), _finite(ev[i_lo]), _finite(ev[i_hi])))
                    where.append((m, j))
    if tasks:
        if bar is not None:
            bar = tqdm(total=len(tasks), desc="t_crit", unit="root", file=sys.stderr)
        for k, root in executor.map_unordered(_root_task, tasks):
            m, j = where[k]
            res.t_crit[m][j] = root
            if bar is not None:
                bar.update()
        if bar is not None:
            bar.close()
    if check_basis and "detailed" in spec.models and spec.basis == "union":
        res.basis_check = check_against_fresh(case, ctx, spec, t_crit=res.t_crit["detailed"])
    if time_check and "detailed" in spec.models:
        pick = np.unique(np.linspace(0, spec.mach.size - 1, int(time_check)).round().astype(int))
        items = [(ctx, float(spec.thickness[-1]), float(spec.mach[j])) for j in pick]
        done_t = dict(executor.map_unordered(_time_task, items))
        res.time_check = [done_t[k] for k in range(len(items))]
    trim_note = ("trim: terminal-velocity fall at each Mach (drag = weight), the atmosphere "
                 "frozen there") if spec.altitude is None else (
        f"trim: steady flight at {spec.altitude:g} m, γ = {np.degrees(spec.gamma):.4g}° "
        "(quasi-steady: the deceleration held frozen), the atmosphere frozen there")
    res.notes = [trim_note, "σ_d: max Re(λ) over the non-neutral modes",
                 "t_crit: the thickest crossing of σ_d = 0 (root finding in thickness)",
                 _planar_note(spec.planar_dof)]
    res.notes += _basis_disagreements(res.basis_check)
    failed = {}
    for (_, j), rec in sorted(done.items()):
        if rec.get("error"):
            failed.setdefault(j, rec["error"])
    res.notes += [f"no trim at Mach {spec.mach[j]:.4g} (its column is empty): {msg}"
                  for j, msg in sorted(failed.items())]
    if out_dir is not None:
        write_sweep(res, Path(out_dir) / "sweep.nc")
    return res


def _finite(lam: np.ndarray) -> np.ndarray:
    """A point's stored eigenvalues without the NaN padding."""
    return lam[np.isfinite(lam)]


def _assemble(spec: SweepSpec, done: dict) -> SweepResult:
    nt, nm = spec.thickness.size, spec.mach.size
    sigma = {m: np.full((nt, nm), np.nan) for m in spec.models}
    kinds = {m: np.full((nt, nm), "", dtype=object) for m in spec.models}
    eig = {m: np.full((nt, nm, N_EIG), np.nan + 0j) for m in spec.models}
    alt = np.full((nt, nm), np.nan)
    qbar = np.full((nt, nm), np.nan)
    for (i, j), rec in done.items():
        if rec.get("altitude_m") is not None:
            alt[i, j] = rec["altitude_m"]
            qbar[i, j] = rec.get("qbar_pa", np.nan)
        for m in spec.models:
            r = rec.get(m) or {}
            if r.get("sigma_d") is not None:
                sigma[m][i, j] = r["sigma_d"]
                kinds[m][i, j] = r.get("kind") or ""
                for k, (re_, im_, _) in enumerate(r.get("eigenvalues", [])[:N_EIG]):
                    eig[m][i, j, k] = complex(re_, im_)
    return SweepResult(spec=spec, sigma=sigma, kinds=kinds, altitude=alt, qbar=qbar, eigen=eig)


def _basis_disagreements(checks: list[dict]) -> list[str]:
    """A note for each check where the union basis and the fresh reduction disagree on the sign
    of σ_d."""
    out = []
    for c in checks:
        sb, sf = c["sigma_basis"], c["sigma_fresh"]
        if sb is not None and sf is not None and (sb > 0) != (sf > 0):
            out.append(f"the union basis and a fresh reduction disagree on stability at "
                       f"{c['thickness_m'] * 1e3:.4g} mm, Mach {c['mach']:.4g} (σ_d {sb:.4g} "
                       f"against {sf:.4g} 1/s): the basis is a richer model than the case's "
                       "shapes there; --basis fresh sweeps the case's own model")
    return out


def check_against_fresh(case, ctx, spec: SweepSpec, n: int = 3,
                        t_crit: list | None = None) -> list[dict]:
    """σ_d of the basis against a fresh reduction at ``n`` thicknesses (the middle Mach), and,
    given the detailed ``t_crit`` over Mach, on either side of the thickest one (where the
    union basis's extra freedom moves the boundary most, `thickness` module docstring)."""
    from ..dynamics.equations import FlightSystem
    from ..dynamics.massmodel import VariableMassBody
    from ..flexbody.reduce import reduce_model
    from ..vehicle import build_flight_vehicle

    mid = float(spec.mach[len(spec.mach) // 2])
    out = []
    idx = np.unique(np.linspace(0, spec.thickness.size - 1, n).round().astype(int))
    points = [(float(spec.thickness[k]), mid) for k in idx]
    found = [(t, float(m)) for t, m in zip(t_crit or [], spec.mach, strict=False) if t]
    if found:
        t_c, m_c = max(found)
        points += [(f * t_c, m_c) for f in (0.9, 1.1)]
    for t, mach in points:
        sys_b, vt = _system_at(ctx, t)
        pb = point(sys_b, vt, mach, ("detailed",))
        fresh = reduce_model(case.model().with_fin_thickness(t), case.spec.flight.shapes,
                             damping=case.spec.flight.damping)
        fv = build_flight_vehicle(fresh, vt, *_aero_of(sys_b, vt), key_nodes=ctx.key_nodes,
                                  root_nodes=ctx.aero.fin_roots)
        sys_f = FlightSystem(vehicle=fv, mass=VariableMassBody(fresh, None),
                             atmosphere=sys_b.atmosphere)
        pf = point(sys_f, vt, mach, ("detailed",))
        sb, sf = pb["detailed"]["sigma_d"], pf["detailed"]["sigma_d"]
        out.append({"thickness_m": t, "mach": mach, "sigma_basis": sb, "sigma_fresh": sf,
                    "n_basis": ctx.basis.n_q, "n_fresh": fresh.n_q})
    return out


def _aero_of(sys, vehicle):
    """The body table and one table per fin set of ``sys``'s components (the first fin of
    each set: a drag table gives every fin component its own copy, so identity will not do)."""
    comps = sys.vehicle.components.components
    body = next(c.table for c in comps if c.kind == "body")
    fin_comps = [c for c in comps if c.kind == "fin"]
    starts = np.cumsum([0] + [fs.count for fs in vehicle.fins])[:-1]
    return body, [fin_comps[int(k)].table for k in starts]


def write_sweep(res: SweepResult, path) -> None:
    """The sweep's netCDF (atomically): σ_d (model, thickness, mach), the leading eigenvalues,
    the dominant mode's kind, the trim altitude and dynamic pressure, t_crit (model, mach).

    Parameters
    ----------
    res : SweepResult
        The sweep (complete or partial).
    path : str or os.PathLike
        The file written (replaced atomically, `netcdf.write_netcdf`).
    """
    import xarray as xr

    from ..netcdf import write_netcdf

    sp = res.spec
    models = list(res.sigma)
    ds = xr.Dataset(
        {
            "sigma_d": (("model", "thickness", "mach"), np.stack([res.sigma[m] for m in models]),
                        {"units": "1/s", "description": "max Re(λ) over the non-neutral modes"}),
            "eig_real": (("model", "thickness", "mach", "k"),
                         np.stack([res.eigen[m].real for m in models]), {"units": "1/s"}),
            "eig_imag": (("model", "thickness", "mach", "k"),
                         np.stack([res.eigen[m].imag for m in models]), {"units": "rad/s"}),
            "dominant_kind": (("model", "thickness", "mach"),
                              np.stack([res.kinds[m].astype(str) for m in models])),
            "trim_altitude_m": (("thickness", "mach"), res.altitude, {"units": "m"}),
            "trim_dynamic_pressure_pa": (("thickness", "mach"), res.qbar, {"units": "Pa"}),
            "t_crit_m": (("model", "mach"),
                         np.array([[np.nan if v is None else v
                                    for v in (res.t_crit.get(m) or [None] * sp.mach.size)]
                                   for m in models], dtype=float),
                         {"units": "m", "description": "thickest σ_d = 0 crossing"}),
        },
        coords={"model": models, "thickness": ("thickness", sp.thickness, {"units": "m"}),
                "mach": sp.mach, "k": np.arange(N_EIG)},
        attrs={"title": "flexrocket stability sweep", "notes": "; ".join(res.notes),
               "basis_check": json.dumps(res.basis_check),
               "time_check": json.dumps(res.time_check), "executor": res.executor,
               "planar_dof": sp.planar_dof, "basis": sp.basis,
               "trim": "terminal" if sp.altitude is None else "steady",
               "trim_altitude_m": np.nan if sp.altitude is None else sp.altitude,
               "trim_gamma_deg": float(np.degrees(sp.gamma))},
    )
    write_netcdf(ds, path)


__all__ = ["MACH_WINDOW", "ROOT_RTOL", "ROOT_XTOL", "SweepResult", "SweepSpec", "modes_at",
           "neutral_thickness", "point", "row_task", "run_sweep", "sigma_at", "sweep_context",
           "write_sweep"]
