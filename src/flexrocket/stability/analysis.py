"""One stability point of a case: trim, then the detailed or the planar model's eigen-analysis,
as a plain result (the CLI's and the sweep's unit of work)."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..dynamics.equations import FREE
from ..errors import ParameterError
from .linear import analyse
from .planar import planar_aero, planar_fin_kind, planar_model, planar_modes
from .trim import Trim, steady_trim, terminal_trim

MODELS = ("detailed", "planar")


@dataclass(frozen=True)
class StabilityResult:
    """A trim and its modes (DESIGN §10 keys in `as_dict`): ``model``, ``trim``, ``modes``
    (dicts: real, imag, frequency_hz, damping_ratio, kind, neutral), ``sigma_d``, ``notes``."""

    model: str
    trim: Trim
    modes: list
    sigma_d: float
    thickness: float
    notes: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The result as plain data (the CLI's JSON).

        Returns
        -------
        dict
            ``model``, ``thickness_m`` [m], ``trim`` (`Trim.as_dict`), ``eigenvalues`` (the
            non-neutral modes: ``real`` [1/s], ``imag`` [rad/s], ``frequency_hz``,
            ``damping_ratio``, ``kind``), ``sigma_d`` [1/s], ``notes``, and the ``extra`` keys.
        """
        t = self.trim
        return {"model": self.model, "thickness_m": self.thickness,
                "trim": t.as_dict(),
                "eigenvalues": [{k: m[k] for k in ("real", "imag", "frequency_hz",
                                                    "damping_ratio", "kind")}
                                for m in self.modes if not m["neutral"]],
                "sigma_d": self.sigma_d, "notes": list(self.notes), **self.extra}

    def text(self) -> str:
        """The trim, σ_d and the eigenvalues as lines of text (``flexrocket stability``).

        Returns
        -------
        str
            The report, lines joined by newlines (no trailing newline).
        """
        out = self.as_dict()
        t = out["trim"]
        what = ("terminal fall" if t["kind"] == "terminal"
                else f"steady flight at γ = {t['gamma_deg']:.3g}°")
        lines = [f"{out['model']} model, fin thickness {out['thickness_m'] * 1e3:.3g} mm",
                 f"trim: {what} at Mach {t['mach']:.4f}, {t['altitude_m'] / 1e3:.3f} km, "
                 f"{t['speed_mps']:.2f} m/s, q = {t['dynamic_pressure_pa'] / 1e3:.2f} kPa",
                 f"σ_d = {out['sigma_d']:.5g} 1/s "
                 f"({'unstable' if out['sigma_d'] > 0 else 'stable'})",
                 f"{'Re λ [1/s]':>12} {'f [Hz]':>10} {'ζ':>8}  kind"]
        lines += [f"{e['real']:12.5g} {e['frequency_hz']:10.4g} {e['damping_ratio']:8.4f}  "
                  f"{e['kind']}" for e in out["eigenvalues"]]
        lines += [f"note: {note}" for note in out["notes"]]
        return "\n".join(lines)


def stability_at(case, *, mach: float | None = None, altitude: float | None = None,
                 model: str = "detailed", rigid: bool = False,
                 planar_dof: str = "torsion", gamma: float | None = None) -> StabilityResult:
    """(module docstring) the terminal-fall trim at ``mach`` or ``altitude`` — or, given
    both, steady flight there at the flight-path angle ``gamma`` [rad, default −90°: nose
    down]; ``planar_dof``: the planar model's fin twisting (``torsion``) or flapping
    (``flap``) on the strip formulas' spring, or on the FE fin's own (``calibrated``,
    ``calibrated-torsion``, ``calibrated-flap``: `fincalibration`).

    Parameters
    ----------
    case : case.Case
        The loaded case.
    mach : float, optional
        Mach number of the terminal fall (its altitude found), or of the steady flight.
    altitude : float, optional
        Altitude [m above sea level] of the terminal fall (its speed found), or of the
        steady flight.
    model : str
        ``detailed`` (the reduced flexible body) or ``planar`` (the low-detail model).
    rigid : bool
        The detailed model on the rigid body (the planar model's trim is always rigid).
    planar_dof : str
        The planar fin (`planar.PLANAR_FINS`).
    gamma : float, optional
        Flight-path angle [rad] of the steady flight; needs both ``mach`` and ``altitude``.

    Returns
    -------
    StabilityResult
        The trim, the modes (neutral ones included and flagged), σ_d [1/s] and notes; for
        the planar model also the fin's root spring [N·m/rad] and the fin's centre of
        pressure ahead of its elastic axis [m] in ``extra``.

    Raises
    ------
    ParameterError
        An unknown ``model`` (or planar ``planar_dof``), or ``gamma`` without both ``mach``
        and ``altitude``.
    """
    from ..dynamics.simulator import Simulator, SolverOptions

    if model not in MODELS:
        raise ParameterError("model", f"expected one of {', '.join(MODELS)}, got {model!r}")
    sys = case.drop_system(rigid=rigid or model == "planar")
    f = Simulator(sys, SolverOptions()).f(FREE)
    if mach is not None and altitude is not None:
        trim = steady_trim(sys, mach=mach, altitude=altitude,
                           gamma=-np.pi / 2 if gamma is None else gamma, f_free=f)
        if model == "planar":
            trim = replace(trim, notes=trim.notes + (
                "planar model: gravity's turning of the path is left out",))
    elif gamma is not None:
        raise ParameterError("gamma", "needs both mach and altitude (steady flight)")
    else:
        trim = terminal_trim(sys, mach=mach, altitude=altitude, f_free=f)
    thickness = float(case.vehicle.fins[0].thickness) if case.vehicle.fins else float("nan")
    if model == "detailed":
        lin = analyse(sys, trim, f)
        return StabilityResult(model="detailed" + (" (rigid)" if rigid else ""), trim=trim,
                               modes=lin.modes(include_neutral=True), sigma_d=lin.sigma_d,
                               thickness=thickness, notes=lin.notes)
    mp = case.model().mass_properties()
    aero = planar_aero(sys.vehicle, mp.cg_station, trim.mach)
    dof, calibrated = planar_fin_kind(planar_dof)
    calibration = None
    if calibrated:
        from .fincalibration import fin_calibration

        calibration = fin_calibration(case.model(), case.vehicle)
    from .fincalibration import planar_plate

    plate = planar_plate(case.vehicle, mp.cg_station, planar_dof, calibration)
    pm = planar_model(trim, aero, plate, mp.mass, float(mp.inertia_cg[1, 1]))
    modes = planar_modes(pm)
    rel = [m["real"] for m in modes if not m["neutral"]]
    return StabilityResult(model="planar", trim=trim, modes=modes, sigma_d=float(max(rel)),
                           thickness=thickness,
                           notes=(f"planar low-detail model: rigid body, the pitch-plane fins "
                                  f"rigid plates on a root {dof} spring"
                                  + (" (calibrated on the FE fin's root-clamped "
                                     f"{dof} mode)" if calibrated else ""),) + trim.notes,
                           extra={f"fin_{dof}_spring_nm_per_rad": plate.spring,
                                  "elastic_axis_offset_m": aero.xi_fin - plate.xi_ea})


def sigma_of(result: StabilityResult) -> float:
    return float(result.sigma_d) if np.isfinite(result.sigma_d) else float("nan")


__all__ = ["MODELS", "StabilityResult", "stability_at"]
