"""A case's fin-flutter studies (used by `Case`, the CLI and the demo): every fin set at an
altitude, the margins along the ascent, and the flutter speed over fin thickness.

Functions take the case (duck-typed: ``model()``, ``vehicle``, ``with_fin_thickness``) so the
package's imports keep pointing down the data flow.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .analysis import (
    FinFlutter,
    FlightMargins,
    flutter_at_altitude,
    margins_along_flight,
    required_thickness,
)
from .finmodel import STRUCTURAL_DAMPING, FinFlutterModel, fin_flutter_model, tn4197_fin_model


@dataclass(frozen=True)
class FlutterOptions:
    """Modal analysis settings: root-clamped modes per fin, strips, structural damping ratio,
    the highest Mach of a speed sweep, the piston-theory form and the transonic model
    (`analysis` docstring)."""

    n_modes: int = 6
    n_strips: int = 24
    damping_ratio: float = STRUCTURAL_DAMPING
    max_mach: float = 6.0
    piston: str = "lighthill"
    transonic: str = "strip"

    def __post_init__(self) -> None:
        if self.n_modes < 2:
            raise ConfigError(f"flutter: --modes must be >= 2 (flap and torsion), got "
                              f"{self.n_modes}")
        if not 0.0 <= self.damping_ratio < 1.0:
            raise ConfigError(f"flutter: --damping must be in [0, 1), got {self.damping_ratio}")


def fin_models(case, options: FlutterOptions = FlutterOptions(), method: str = "both"
               ) -> list[FinFlutterModel]:
    """One flutter model per fin set (its first fin); for ``method="tn4197"`` the planforms
    and materials only (no FE modes, so any outline).

    Parameters
    ----------
    case : Case
        The case (``vehicle``, ``model()``, ``path``).
    options : FlutterOptions
        Modes, strips and damping of the modal models.
    method : str
        ``"tn4197"`` (no FE model needed), ``"modal"`` or ``"both"``.

    Returns
    -------
    list of finmodel.FinFlutterModel
        One per fin set, in order.

    Raises
    ------
    ConfigError
        If the vehicle has no fins.
    """
    vehicle = case.vehicle
    if not vehicle.fins:
        raise ConfigError(f"{case.path}: the vehicle has no fins")
    if method == "tn4197":
        return [tn4197_fin_model(vehicle, k) for k in range(len(vehicle.fins))]
    model = case.model()
    return [fin_flutter_model(model, vehicle, k, n_modes=options.n_modes,
                              n_strips=options.n_strips, damping_ratio=options.damping_ratio)
            for k in range(len(vehicle.fins))]


def flutter_of_case(case, altitude: float = 0.0, *, method: str = "both",
                    options: FlutterOptions = FlutterOptions()) -> list[FinFlutter]:
    """Every fin set at ``altitude`` [m].

    Parameters
    ----------
    case : Case
        The case.
    altitude : float
        Geometric altitude [m] (US 1976 atmosphere).
    method : str
        ``"tn4197"``, ``"modal"`` or ``"both"``.
    options : FlutterOptions
        The modal analysis settings.

    Returns
    -------
    list of analysis.FinFlutter
        One per fin set, in order.
    """
    return [flutter_at_altitude(fm, altitude, method=method, max_mach=options.max_mach,
                                piston=options.piston, transonic=options.transonic)
            for fm in fin_models(case, options, method)]


def flight_margins(case, flight, *, method: str = "both",
                   options: FlutterOptions = FlutterOptions(), progress: Callable | None = None
                   ) -> list[FlightMargins]:
    """V_f / V of every fin set along ``flight`` (a `results.flight.Flight`).

    Parameters
    ----------
    case : Case
        The case.
    flight : results.flight.Flight
        The flight; its dataset's ``time`` [s], ``altitude_m`` and ``airspeed_mps`` are used.
    method : str
        ``"tn4197"``, ``"modal"`` or ``"both"``.
    options : FlutterOptions
        The modal analysis settings.
    progress : callable, optional
        Called with no argument after each modal altitude of each fin set.

    Returns
    -------
    list of analysis.FlightMargins
        One per fin set, in order.
    """
    ds = flight.dataset
    t = np.asarray(ds["time"])
    h = np.asarray(ds["altitude_m"])
    v = np.asarray(ds["airspeed_mps"])
    return [margins_along_flight(fm, t, h, v, method=method, max_mach=options.max_mach,
                                 piston=options.piston, transonic=options.transonic,
                                 progress=progress)
            for fm in fin_models(case, options, method)]


def governing_minimum(margins: Sequence[FlightMargins]) -> dict | None:
    """The lowest margin over fin sets and methods, with its method and fin set.

    Parameters
    ----------
    margins : sequence of analysis.FlightMargins
        The fin sets' margins (`flight_margins`).

    Returns
    -------
    dict or None
        `FlightMargins.minimum`'s keys plus ``method`` and ``fin_set`` (1-based); None when no
        margin is finite.
    """
    best = None
    for fm in margins:
        for method in fm.margins:
            m = fm.minimum(method)
            if m["value"] is not None and (best is None or m["value"] < best["value"]):
                best = {**m, "method": method, "fin_set": fm.fin_set}
    return best


def minimum_text(best: dict) -> str:
    """The line that states `governing_minimum`'s margin: V_f/V, method, fin set, when.

    Parameters
    ----------
    best : dict
        `governing_minimum`'s result (not None).

    Returns
    -------
    str
        One line, e.g. ``minimum flutter margin V_f/V = 1.234 (modal, fin set 1) at t = …``.
    """
    return (f"minimum flutter margin V_f/V = {best['value']:.3f} ({best['method']}, fin set "
            f"{best['fin_set']}) at t = {best['time_s']:.2f} s, Mach {best['mach']:.3f}")


@dataclass(frozen=True)
class ThicknessStudy:
    """Flutter speed [m/s] of each fin set over fin ``thickness`` [m] at ``altitude`` [m]:
    ``modal`` and ``tn4197`` arrays (fin set × thickness; nan: no instability up to
    ``speed_checked`` [m/s]), the flight's maximum airspeed (None without a flight) and the
    thinnest fin that reaches it. ``modal`` is the lowest of flutter and divergence;
    ``instability`` says which (``"flutter"``, ``"divergence"``, ``""`` for none) and
    ``frequency_hz`` is that instability's frequency [Hz] (0 for divergence, nan for none)."""

    thickness: np.ndarray
    altitude: float
    modal: np.ndarray | None
    tn4197: np.ndarray
    frequency_hz: np.ndarray | None
    max_airspeed: float | None
    speed_checked: float | None = None
    instability: np.ndarray | None = None

    def required(self, method: str) -> list[float | None]:
        """Per fin set: the thinnest fin whose flutter speed reaches the flight's max airspeed.

        Parameters
        ----------
        method : str
            ``"modal"``; anything else means TN 4197.

        Returns
        -------
        list of float or None
            Per fin set the thickness [m] (`analysis.required_thickness`); all None without a
            flight's maximum airspeed or without the modal results.
        """
        arr = self.modal if method == "modal" else self.tn4197
        if self.max_airspeed is None or arr is None:
            return [None] * self.tn4197.shape[0]
        return [required_thickness(self.thickness, np.nan_to_num(row, nan=np.inf),
                                   self.max_airspeed) for row in arr]

    def text(self) -> str:
        """The flutter speed [m/s] of each fin set over thickness [mm], a row per method.

        Returns
        -------
        str
            A header row of thicknesses [mm], then a row of flutter speeds [m/s] per fin set and
            method, newline-joined.
        """
        lines = ["thickness [mm]  " + "  ".join(f"{1e3 * t:7.2f}" for t in self.thickness)]
        for k in range(self.tn4197.shape[0]):
            if self.modal is not None:
                lines.append(f"set {k + 1} modal     " + "  ".join(f"{v:7.1f}"
                                                                for v in self.modal[k]))
            lines.append(f"set {k + 1} TN 4197   " + "  ".join(f"{v:7.1f}"
                                                            for v in self.tn4197[k]))
        return "\n".join(lines)

    def as_dict(self) -> dict:
        """The JSON object of the study (SI; None for NaN).

        Returns
        -------
        dict
            ``thickness_m``, ``altitude_m``, ``modal_flutter_speed_mps`` and
            ``tn4197_flutter_speed_mps`` (fin set × thickness lists; modal None without it),
            ``modal_instability`` (the same lists: ``"flutter"`` or ``"divergence"``, the
            instability of each modal speed, None for none), ``max_airspeed_mps``,
            ``modal_speed_checked_mps`` and ``required_thickness_m`` (``{"modal": [...],
            "tn4197": [...]}``, per fin set).
        """
        def rows(a):
            return None if a is None else [[None if not np.isfinite(x) else float(x)
                                            for x in r] for r in a]
        kinds = None if self.instability is None else [[str(x) or None for x in r]
                                                       for r in self.instability]
        return {"thickness_m": self.thickness.tolist(), "altitude_m": self.altitude,
                "modal_flutter_speed_mps": rows(self.modal),
                "modal_instability": kinds,
                "tn4197_flutter_speed_mps": rows(self.tn4197),
                "max_airspeed_mps": self.max_airspeed,
                "modal_speed_checked_mps": self.speed_checked,
                "required_thickness_m": {"modal": self.required("modal"),
                                         "tn4197": self.required("tn4197")}}


def thickness_study(case, thickness: Sequence[float], *, altitude: float = 0.0,
                    method: str = "both", max_airspeed: float | None = None,
                    options: FlutterOptions = FlutterOptions(),
                    progress: Callable | None = None) -> ThicknessStudy:
    """The flutter speed over fin ``thickness`` [m] (every fin set at that thickness), from
    the FE model's thickness split (no re-mesh).

    Parameters
    ----------
    case : Case
        The case (``with_fin_thickness``, ``vehicle``, ``model()``).
    thickness : sequence of float
        Fin thicknesses [m].
    altitude : float
        Geometric altitude [m] (US 1976 atmosphere).
    method : str
        ``"tn4197"``, ``"modal"`` or ``"both"``.
    max_airspeed : float, optional
        The flight's maximum airspeed [m/s], for the required thickness; None: not known.
    options : FlutterOptions
        The modal analysis settings.
    progress : callable, optional
        Called with no argument after each thickness.

    Returns
    -------
    ThicknessStudy
        Flutter speeds [m/s] per fin set and thickness (modal: the lowest of flutter and
        divergence, NaN for none), which instability each modal speed is and its frequency
        [Hz] (0 for divergence).
    """
    t = np.asarray(thickness, dtype=float)
    n_sets = len(case.vehicle.fins)
    modal = None if method == "tn4197" else np.full((n_sets, t.size), np.nan)
    freq = None if modal is None else np.full((n_sets, t.size), np.nan)
    kind = None if modal is None else np.full((n_sets, t.size), "", dtype=object)
    tn = np.full((n_sets, t.size), np.nan)
    checked = None
    for j, tj in enumerate(t):
        for k, r in enumerate(flutter_of_case(case.with_fin_thickness(float(tj)), altitude,
                                              method=method, options=options)):
            tn[k, j] = r.tn4197_speed
            if modal is not None:
                vs, f_hz = r.modal_speed, r.modal_frequency_hz
                modal[k, j] = np.nan if vs is None else vs
                freq[k, j] = np.nan if f_hz is None else f_hz  # the instability at vs
                kind[k, j] = r.modal_instability or ""
                checked = float(r.sweep.speeds[-1])
        if progress is not None:
            progress()
    return ThicknessStudy(t, float(altitude), modal, tn, freq, max_airspeed, checked, kind)


__all__ = ["FlutterOptions", "ThicknessStudy", "fin_models", "flight_margins", "flutter_of_case",
           "governing_minimum", "minimum_text", "thickness_study"]
