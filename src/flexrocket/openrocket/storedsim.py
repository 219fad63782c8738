"""What a stored OpenRocket simulation gives a flexrocket case: the thrust curve it flew (an
``.ork`` names its motor but holds no curve; RocketSerializer takes it from the simulation's
``Thrust`` column the same way), the motor's loaded and burnt-out mass, the drag coefficient
over Mach (power on while the motor burns, power off after), the lift-off mass and CG, and the
launch conditions."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .reader import OrkError, StoredSimulation


def _column(sim: StoredSimulation, name: str) -> np.ndarray:
    if name not in sim.data:
        raise OrkError(f"simulation {sim.name!r}: no {name!r} column in its stored data "
                       f"(columns: {', '.join(list(sim.data)[:8])}, …)")
    return sim.data[name]


def thrust_curve(sim: StoredSimulation) -> tuple[np.ndarray, np.ndarray]:
    """(time [s], thrust [N]) while the motor burns, from 0 to burnout (thrust back to 0).

    Parameters
    ----------
    sim : reader.StoredSimulation
        The stored simulation (its columns under their English names).

    Returns
    -------
    time : ndarray
        Sample times [s] from 0 (prepended when the data starts later) to the sample after
        the last positive thrust (one step beyond it when that is the last sample).
    thrust : ndarray
        The thrust [N] at those times (NaN as 0), 0 at the first (if prepended) and last.

    Raises
    ------
    OrkError
        No ``Time`` or ``Thrust`` column, or fewer than two samples of positive thrust.
    """
    t, f = _column(sim, "Time"), _column(sim, "Thrust")
    on = np.nonzero(np.nan_to_num(f) > 0)[0]
    if on.size < 2:
        raise OrkError(f"simulation {sim.name!r}: its stored thrust is never positive")
    last = on[-1]
    tt, ff = t[: last + 1], np.nan_to_num(f[: last + 1])
    if tt[0] > 0:
        tt, ff = np.r_[0.0, tt], np.r_[0.0, ff]
    end = t[last + 1] if last + 1 < t.size else tt[-1] + (tt[-1] - tt[-2])
    return np.r_[tt, end], np.r_[ff, 0.0]


def motor_masses(sim: StoredSimulation, structure_mass: float) -> tuple[float, float]:
    """(loaded, burnt-out) motor mass [kg]: from the stored ``Motor mass`` (OpenRocket 22 on),
    else (15.03) from ``Propellant mass`` and the total ``Mass``: the propellant is the
    propellant column's first value, the loaded motor the first total less the design's
    ``structure_mass`` [kg] (its components without motor, as OpenRocket weighs them).

    Parameters
    ----------
    sim : reader.StoredSimulation
        The stored simulation (its columns under their English names).
    structure_mass : float
        The design's mass without the motor [kg] (used only without ``Motor mass``).

    Returns
    -------
    loaded : float
        The motor's loaded mass [kg].
    burnt_out : float
        Its burnt-out mass [kg] (the smallest stored motor mass, or loaded less propellant).

    Raises
    ------
    OrkError
        The columns are missing, hold no positive mass, or leave the motor no more than its
        propellant.
    """
    if "Motor mass" in sim.data:
        m = sim.data["Motor mass"]
        m = m[np.isfinite(m)]
        if m.size == 0 or m[0] <= 0:
            raise OrkError(f"simulation {sim.name!r}: no positive stored motor mass")
        return float(m[0]), float(m.min())
    if "Propellant mass" not in sim.data or "Mass" not in sim.data:
        raise OrkError(f"simulation {sim.name!r}: its stored data has neither 'Motor mass' nor "
                       "'Propellant mass' and 'Mass' (columns: "
                       f"{', '.join(list(sim.data)[:8])}, …); give --motor FILE.eng")
    prop = sim.data["Propellant mass"]
    total = sim.data["Mass"]
    ok = np.isfinite(prop) & np.isfinite(total)
    if not ok.any() or prop[ok][0] <= 0:
        raise OrkError(f"simulation {sim.name!r}: no positive stored propellant mass")
    loaded = float(total[ok][0]) - structure_mass
    propellant = float(prop[ok][0])
    if not loaded > propellant:
        raise OrkError(f"simulation {sim.name!r}: the stored lift-off mass "
                       f"{float(total[ok][0]):g} kg less the design's {structure_mass:g} kg "
                       f"leaves {loaded:g} kg for a motor holding {propellant:g} kg of "
                       "propellant (the design was changed after the simulation was run?)")
    return loaded, loaded - propellant


def liftoff_mass_cg(sim: StoredSimulation) -> tuple[float, float]:
    """The first data point's total mass [kg] and CG [m from the nose tip].

    Parameters
    ----------
    sim : reader.StoredSimulation
        The stored simulation (its columns under their English names).

    Returns
    -------
    mass : float
        The total mass at the first sample [kg].
    cg : float
        The CG station at the first sample [m from the nose tip].

    Raises
    ------
    OrkError
        No ``Mass`` or ``CG location`` column.
    """
    return float(_column(sim, "Mass")[0]), float(_column(sim, "CG location")[0])


@dataclass(frozen=True)
class DragTable:
    mach: np.ndarray
    cd_power_off: np.ndarray
    cd_power_on: np.ndarray


def drag_table(sim: StoredSimulation, n: int = 40, mach_max: float = 4.0) -> DragTable:
    """C_D over Mach on OpenRocket's reference area: power on from the samples with thrust,
    power off from the rest, each binned on ``n`` Mach cells over the flown range and held flat
    outside it, up to ``mach_max`` (the aerodynamic tables' range).

    Parameters
    ----------
    sim : reader.StoredSimulation
        The stored simulation (its columns under their English names).
    n : int
        Grid points over [0, 1.05 × the largest Mach flown].
    mach_max : float
        The grid is extended (7 more points) up to this Mach number when beyond it.

    Returns
    -------
    DragTable
        ``mach`` the grid, and the power-off and power-on C_D on it (the medians of each
        Mach cell, linear between, held flat outside the flown range; a phase with fewer
        than two samples takes all of them).

    Raises
    ------
    OrkError
        A missing column, or fewer than four finite drag samples.
    """
    mach, cd = _column(sim, "Mach number"), _column(sim, "Drag coefficient")
    thrust = np.nan_to_num(_column(sim, "Thrust"))
    ok = np.isfinite(mach) & np.isfinite(cd) & (mach > 1e-3)
    if ok.sum() < 4:
        raise OrkError(f"simulation {sim.name!r}: too few stored drag coefficients")
    top = float(mach[ok].max())
    grid = np.linspace(0.0, top * 1.05, n)
    if mach_max > grid[-1]:
        grid = np.r_[grid, np.linspace(grid[-1], mach_max, 8)[1:]]

    def binned(mask):
        m, c = mach[ok & mask], cd[ok & mask]
        if m.size < 2:
            m, c = mach[ok], cd[ok]
        idx = np.digitize(m, grid)
        centres, means = [], []
        for k in np.unique(idx):
            sel = idx == k
            centres.append(m[sel].mean())
            means.append(np.median(c[sel]))
        return np.interp(grid, centres, means)

    return DragTable(grid, binned(thrust <= 0), binned(thrust > 0))


def descent_drift_direction(sim: StoredSimulation, wind_speed: float) -> float | None:
    """Where the wind blew from [rad, clockwise from north], read off the stored flight: the
    direction of its drift over the second half of the descent (on its recovery devices, the
    vehicle moves with the air), reversed. None when the stored data has no ground track or
    no descent, or when the drift's speed is not the mean ``wind_speed`` [m/s] within 25 %
    (a ballistic descent, or a tumbling one, moves by its own momentum).

    Parameters
    ----------
    sim : reader.StoredSimulation
        The stored simulation (its columns under their English names).
    wind_speed : float
        The simulation's mean wind speed [m/s].

    Returns
    -------
    float or None
        The direction the wind blew from [rad, clockwise from north, in [0, 2π)], or None.
    """
    try:
        t, h = sim.data["Time"], sim.data["Altitude"]
        east, north = sim.data["Position East of launch"], sim.data["Position North of launch"]
    except KeyError:
        return None
    ok = np.isfinite(t) & np.isfinite(h) & np.isfinite(east) & np.isfinite(north)
    t, h, east, north = t[ok], h[ok], east[ok], north[ok]
    if t.size < 4:
        return None
    top = int(np.argmax(h))
    late = np.nonzero(t >= 0.5 * (t[top] + t[-1]))[0]
    if top >= t.size - 2 or late.size < 2:
        return None
    d_e, d_n = east[-1] - east[late[0]], north[-1] - north[late[0]]
    speed = np.hypot(d_e, d_n) / max(t[-1] - t[late[0]], 1e-9)
    if not (wind_speed > 0 and abs(speed / wind_speed - 1.0) <= 0.25):
        return None
    return float(np.arctan2(d_e, d_n) + np.pi) % (2 * np.pi)


__all__ = ["DragTable", "descent_drift_direction", "drag_table", "liftoff_mass_cg", "motor_masses",
           "thrust_curve"]
