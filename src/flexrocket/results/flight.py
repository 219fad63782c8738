"""A flight's results: the xarray `Dataset` over time, its summary (DESIGN §10 keys) and the
netCDF file.

Everything is derived from the sampled states of a `dynamics.simulator.FlightRun` by the numpy
reference path, vectorized over the samples: the CG's position and velocity, the air at the
CG (the tabulated 1976 atmosphere), the wind, the angles of attack, the aerodynamic loads on
each key node, thrust and mass, and the structure's read-outs (`vehicle.structural_probes`).

Angles: α = atan2(w, u) and β = asin(v/|V|) of the CG's air-relative velocity in B (B's x
forward, z "down" in the pitch plane for fin 1 along +y); the total angle of attack between that
velocity and the axis. Elevation, heading and roll describe B in I (x east, y north, z up):
the axis' elevation above the horizontal and heading from north, and the roll of B's y axis
from the horizontal.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..dynamics.equations import PHASES
from ..netcdf import write_netcdf
from ..vecmath import cross, quat_matrices
from ..vehicle import structural_probes


@dataclass(frozen=True)
class Flight:
    """A flight's results: ``dataset`` (xarray), ``summary`` (dict of DESIGN §10 keys),
    ``run`` (the raw `FlightRun`)."""

    dataset: object
    summary: dict
    run: object
    descent: object = None  # dynamics.recovery.Descent, when the case has [[recovery]] devices
    control: object = None  # control.closedloop.ControlRecord of a controlled flight

    def with_control(self, record, name: str) -> Flight:
        """This flight with a controller's ``record`` (`control.closedloop.ControlRecord`):
        its samples join the dataset over ``control_time`` (``reading_*``, ``command_*``,
        ``actuator_*``, ``saturated_*``, ``elastic_*``, with their units), its
        ``summary()`` the summary as ``control``.

        Parameters
        ----------
        record : control.closedloop.ControlRecord
            The loop's record.
        name : str
            The controller's name (the dataset's ``controller`` attribute).

        Returns
        -------
        Flight
            A copy with the record, the dataset and the summary extended.
        """
        import xarray as xr

        arrays = record.arrays()
        t = arrays.pop("time")
        data = {k: ("control_time", v, {"units": record.units.get(k, "1")})
                for k, v in arrays.items()}
        extra = xr.Dataset(data, coords={"control_time": ("control_time", t, {"units": "s"})})
        ds = xr.merge([self.dataset, extra], combine_attrs="override")
        ds.attrs["controller"] = name
        summary = {**self.summary, "control": {"controller": name, **record.summary()}}
        return replace(self, dataset=ds, summary=summary, control=record)

    def to_netcdf(self, path) -> None:
        """Write the dataset to a netCDF file (`netcdf.write_netcdf`).

        Parameters
        ----------
        path : str or path
            The file written.
        """
        write_netcdf(self.dataset, path)

    def text(self, what: str = "flight") -> str:
        """The summary as a few lines of text (what ``flexrocket fly`` and ``drop`` print).

        Parameters
        ----------
        what : str
            The run's name in the first line (``flight``, ``ascent``, ``drop``, …).

        Returns
        -------
        str
            `summary_text` of the summary.
        """
        return summary_text(self.summary, what)

    def with_loads(self, loads) -> Flight:
        """This flight with its dataset gaining the structural ``loads`` (a
        `loads.flight.FlightLoads` of it) as ``loads_<name>`` over (time, station),
        ``loads_fin_root_<name>`` over (time, fin_root) and ``loads_allowable_axial_n`` over
        station: NaN at samples the loads do not cover (the descent under a parachute).

        Parameters
        ----------
        loads : loads.flight.FlightLoads
            The loads computed from this flight.

        Returns
        -------
        Flight
            A copy whose dataset has the loads merged in (their ``fin`` and ``component``
            dimensions renamed ``fin_root`` and ``resultant``); summary and run unchanged.
        """
        from dataclasses import replace

        lds = loads.to_dataset()
        keep = [v for v in lds.data_vars if v != "phase"]
        lds = lds[keep].rename({v: f"loads_{v}" for v in keep} |
                               {"fin": "fin_root", "component": "resultant"})
        ds = self.dataset
        lds = lds.reindex(time=ds["time"].values, method="nearest", tolerance=1e-9)
        return replace(self, dataset=ds.merge(lds, compat="override", join="left"))


def flight_result(run, vehicle, *, kind: str, rigid: bool, site_altitude: float = 0.0,
                  loads: bool = True) -> Flight:
    """The `Flight` of a run (module docstring); without ``loads`` the dataset has no
    key-node loads (``key_node_force_n``, ``key_node_moment_nm``: a third of the cost, which
    the summary does not need — the Monte Carlo's runs).

    Parameters
    ----------
    run : dynamics.simulator.FlightRun
        The integrated run (its system, sampled states, phases and events).
    vehicle : geometry.Vehicle
        The parametric vehicle flown, for its name and the structural probes.
    kind : str
        The run's kind for the attributes and title (``ascent``, ``drop``).
    rigid : bool
        Whether the run is of the rigid body (recorded in the attributes).
    site_altitude : float
        The launch site's altitude [m above sea level].
    loads : bool
        Include the key-node aerodynamic loads.

    Returns
    -------
    Flight
        The dataset over ``time`` (CG position and velocity in I [m, m/s], altitude, air data,
        α, β [deg], attitude, thrust [N], mass [kg], q, fin-tip deflections [m], …), its
        `flight_summary`, and ``run``.
    """
    # Read whole (over 120 lines): the dataset's variables in the order the dataset lists them.
    import xarray as xr

    sys = run.system
    lay = sys.layout
    n = lay.n
    T, Y = run.times, run.states
    R, Qt, v, w, q, qd, s = lay.split(Y)
    Qn = Qt / np.linalg.norm(Qt, axis=1, keepdims=True)
    C = quat_matrices(Qn)  # (k, 3, 3)
    motor = sys.motor
    frac = np.ones(T.size) if motor is None or sys.mass.propellant is None else \
        motor.propellant_fraction(T)
    mass = sys.mass.mass(frac)
    cg_b = sys.mass.cg(frac, q)
    cg_rate_b = sys.mass.first_moment_rate(frac, qd) / mass[:, None]
    r_cg = R + np.einsum("kij,kj->ki", C, cg_b)
    v_cg = np.einsum("kij,kj->ki", C, v + cross(w, cg_b) + cg_rate_b)
    z = r_cg[:, 2] + site_altitude
    atm = sys.atmosphere
    rho, a = atm.density(z), atm.speed_of_sound(z)
    wind_i = sys.wind.velocity(r_cg[:, 2], s, run.gust_starts)
    wind_b = np.einsum("kji,kj->ki", C, wind_i)
    v_air = v + cross(w, cg_b) + cg_rate_b - wind_b  # CG relative to the air, B
    airspeed = np.linalg.norm(v_air, axis=1)
    safe = np.maximum(airspeed, 1e-12)
    still = airspeed < 1e-6  # α and β are undefined at rest in the air
    alpha = np.where(still, np.nan, np.arctan2(v_air[:, 2], v_air[:, 0]))
    beta = np.where(still, np.nan, np.arcsin(np.clip(v_air[:, 1] / safe, -1, 1)))
    total_alpha = np.where(still, np.nan, np.arccos(np.clip(v_air[:, 0] / safe, -1, 1)))
    mach = airspeed / a
    qbar = 0.5 * rho * airspeed**2
    thrust = np.zeros(T.size) if motor is None else motor.thrust(T)
    # Loads on the key nodes (numpy path, batched), power on while burning.
    fv_off = sys.vehicle
    F = np.zeros((T.size, len(fv_off.key_nodes), 3))
    M = np.zeros_like(F)
    burning = np.zeros(T.size, bool) if motor is None else (T >= 0) & (T < motor.burn_time)
    parts = ((fv_off, ~burning), (sys.vehicle_on, burning)) if loads else ()
    with np.errstate(all="ignore"):
        for fv, sel in parts:
            if fv is None:
                fv, sel = fv_off, sel
            if not np.any(sel):
                continue
            Fk, Mk, _ = fv.aero_loads_numpy(v[sel], w[sel], q[sel], qd[sel], wind_b[sel],
                                             rho[sel], a[sel])
            F[sel], M[sel] = Fk, Mk
    # Attitude angles.
    x_axis = C[:, :, 0]
    elevation = np.arcsin(np.clip(x_axis[:, 2], -1, 1))
    heading = np.arctan2(x_axis[:, 0], x_axis[:, 1])
    y_axis = C[:, :, 1]
    roll = np.arcsin(np.clip(y_axis[:, 2], -1, 1))
    probes = structural_probes(sys.mass.full, vehicle) if n else None
    labels = list(sys.mass.full.shape_labels)
    comp_names = fv_off.component_names
    fin_ids = np.arange(1, (probes.fin_tip_deflection.shape[0] if probes else 0) + 1)
    data = {
        "position_m": (("time", "xyz"), r_cg, {"units": "m",
                        "description": "CG position in I (x east, y north, z up, launch site)"}),
        "altitude_m": ("time", z, {"units": "m", "description": "CG altitude above sea level"}),
        "height_m": ("time", r_cg[:, 2], {"units": "m",
                                          "description": "CG height above the launch site"}),
        "velocity_mps": (("time", "xyz"), v_cg, {"units": "m/s",
                                                 "description": "CG velocity in I"}),
        "speed_mps": ("time", np.linalg.norm(v_cg, axis=1), {"units": "m/s",
                      "description": "CG speed relative to the ground"}),
        "airspeed_mps": ("time", airspeed, {"units": "m/s"}),
        "mach": ("time", mach, {"units": "1"}),
        "dynamic_pressure_pa": ("time", qbar, {"units": "Pa"}),
        "alpha_deg": ("time", np.degrees(alpha), {"units": "deg"}),
        "beta_deg": ("time", np.degrees(beta), {"units": "deg"}),
        "total_alpha_deg": ("time", np.degrees(total_alpha), {"units": "deg"}),
        "omega_b_radps": (("time", "xyz"), w, {"units": "rad/s",
                                               "description": "angular velocity in B"}),
        "quaternion": (("time", "wxyz"), Qn, {"units": "1",
                       "description": "attitude, scalar first, B to I"}),
        "elevation_deg": ("time", np.degrees(elevation), {"units": "deg"}),
        "heading_deg": ("time", np.degrees(heading), {"units": "deg"}),
        "roll_deg": ("time", np.degrees(roll), {"units": "deg"}),
        "thrust_n": ("time", thrust, {"units": "N"}),
        "mass_kg": ("time", mass, {"units": "kg"}),
        "wind_mps": (("time", "xyz"), wind_i, {"units": "m/s", "description": "wind in I"}),
        "air_path_m": ("time", s, {"units": "m", "description": "distance flown through the air"}),
        "phase": ("time", run.phases.astype(np.int8), {
            "description": "; ".join(f"{k}: {v}" for k, v in PHASES.items())}),
    }
    if loads:
        data["key_node_force_n"] = (("time", "component", "xyz"), F, {
            "units": "N", "description": "aerodynamic force on each component, B axes"})
        data["key_node_moment_nm"] = (("time", "component", "xyz"), M, {
            "units": "N m", "description": "aerodynamic moment at each key node, B axes"})
    if n:
        data["q"] = (("time", "shape"), q, {"units": "kg^0.5 m",
                                            "description": "elastic coordinates (mass-normalized "
                                                           "shapes)"})
        data["qdot"] = (("time", "shape"), qd, {"units": "kg^0.5 m/s"})
        data["fin_tip_deflection_m"] = (("time", "fin"), q @ probes.fin_tip_deflection.T, {
            "units": "m", "description": "fin tip (chord middle) normal deflection relative "
                                         "to the body at the root"})
        data["fin_tip_twist_deg"] = (("time", "fin"), np.degrees(q @ probes.fin_tip_twist.T),
                                     {"units": "deg"})
        data["body_tip_deflection_m"] = (("time", "yz"), q @ probes.body_tip.T, {
            "units": "m", "description": "nose-tip lateral elastic displacement in B"})
    else:
        data["q"] = (("time", "shape"), np.zeros((T.size, 0)), {"units": "kg^0.5 m"})
        data["qdot"] = (("time", "shape"), np.zeros((T.size, 0)), {"units": "kg^0.5 m/s"})
        data["fin_tip_deflection_m"] = (("time", "fin"), np.zeros((T.size, 0)), {"units": "m"})
    coords = {"time": ("time", T, {"units": "s"}), "xyz": ["x", "y", "z"],
              "wxyz": ["w", "x", "y", "z"], "yz": ["y", "z"], "shape": labels,
              "component": comp_names, "fin": fin_ids}
    events = dict(run.events)
    k_q = int(np.argmax(qbar))
    events.setdefault("max_q", float(T[k_q]))
    attrs = {
        "title": f"flexrocket {kind}" + (" (rigid)" if rigid else ""),
        "vehicle": vehicle.name, "kind": kind, "rigid": int(rigid),
        "reason": run.reason, "message": run.message,
        "events": "; ".join(f"{k}={v:.6g} s" for k, v in events.items()),
        "integrator": run.options.method + (" (compiled)" if run.compiled else " (numpy)"),
        "rtol": run.options.rtol,
        "n_rhs": run.stats.n_rhs, "n_steps": run.stats.n_steps,
        "site_altitude_m": site_altitude,
        "conventions": "SI; I: x east, y north, z up at the launch site; B: x forward",
    }
    ds = xr.Dataset({k: (d[0], d[1], d[2]) for k, d in data.items()}, coords=coords,
                    attrs=attrs)
    summary = flight_summary(ds, events, run)
    return Flight(dataset=ds, summary=summary, run=run)


def flight_summary(ds, events: dict, run) -> dict:
    """The DESIGN §10 keys of a flight.

    Parameters
    ----------
    ds : xarray.Dataset
        The flight's dataset (`flight_result`'s).
    events : dict of str to float
        Event name → time [s] (with ``max_q``).
    run : dynamics.simulator.FlightRun
        The run, for its work counters, wall time and end reason.

    Returns
    -------
    dict
        ``apogee_m`` (above the site), ``apogee_asl_m``, ``apogee_time_s``,
        ``rail_exit_speed_mps`` (None without a rail exit), ``max_speed_mps``, ``max_mach``,
        ``max_q_pa``, ``max_alpha_deg`` (free flight above 5 m/s airspeed),
        ``max_fin_tip_deflection_m``, ``events``, ``t_end_s``, ``n_rhs``, ``n_steps``,
        ``reason``, ``wall_s`` and ``message`` when the run gives one.
    """
    T = ds["time"].values
    h = ds["height_m"].values
    phase = ds["phase"].values
    t_rail = events.get("rail_exit")
    rail_speed = None
    if t_rail is not None:
        k = int(np.argmin(np.abs(T - t_rail)))
        rail_speed = float(ds["speed_mps"].values[k])
    fin = ds["fin_tip_deflection_m"].values
    # α is defined once the vehicle moves through the air: off the rail, above 5 m/s.
    air = ds["airspeed_mps"].values
    flight_part = (phase == 1) & (air > 5.0)
    out = {
        "apogee_m": float(h.max()),
        "apogee_asl_m": float(ds["altitude_m"].values.max()),
        "apogee_time_s": events.get("apogee"),
        "rail_exit_speed_mps": rail_speed,
        "max_speed_mps": float(ds["speed_mps"].values.max()),
        "max_mach": float(ds["mach"].values.max()),
        "max_q_pa": float(ds["dynamic_pressure_pa"].values.max()),
        "max_alpha_deg": float(np.nanmax(np.abs(ds["total_alpha_deg"].values[flight_part])))
        if np.any(flight_part) else 0.0,
        "max_fin_tip_deflection_m": float(np.abs(fin).max()) if fin.size else 0.0,
        "events": {k: float(v) for k, v in events.items()},
        "t_end_s": float(T[-1]),
        "n_rhs": int(run.stats.n_rhs),
        "n_steps": int(run.stats.n_steps),
        "reason": run.reason,
        "wall_s": float(run.wall_s),
    }
    if run.message:
        out["message"] = run.message
    return out


def summary_text(summary: dict, what: str) -> str:
    """A flight's `flight_summary` as text: how it ended, apogee, speeds, α, the fin tips,
    the events and the integration's work.

    Parameters
    ----------
    summary : dict
        A `flight_summary` (possibly with a drop's ``settling``).
    what : str
        The run's name in the first line.

    Returns
    -------
    str
        The report's lines (q in kPa, the fin-tip deflection in mm).
    """
    ev = ", ".join(f"{k} {v:.3f} s" for k, v in summary["events"].items())
    rail = summary["rail_exit_speed_mps"]
    lines = [f"{what}: ended by {summary['reason']} at t = {summary['t_end_s']:.3f} s"]
    if summary.get("message"):
        lines.append(f"  {summary['message']}")
    lines.append(f"  apogee             {summary['apogee_m']:.2f} m above the site")
    if rail is not None:
        lines.append(f"  rail-exit speed    {rail:.3f} m/s")
    lines += [f"  max speed          {summary['max_speed_mps']:.2f} m/s (Mach "
              f"{summary['max_mach']:.3f}), max q {summary['max_q_pa'] / 1e3:.2f} kPa",
              f"  max α              {summary['max_alpha_deg']:.3f} deg",
              f"  max fin-tip defl.  {summary['max_fin_tip_deflection_m'] * 1e3:.4f} mm",
              f"  events             {ev}",
              f"  integration        {summary['n_steps']} steps, {summary['n_rhs']} "
              f"right-hand sides, {summary['wall_s']:.3f} s"]
    ctl = summary.get("control")
    if ctl is not None:
        sat = ", ".join(f"{k} {v * 100:.1f} %" for k, v in ctl["saturated_fraction"].items())
        lines.append(f"  control            {ctl['controller']} at {ctl['rate_hz']:g} Hz, "
                     f"{ctl['samples']} samples; at a limit: {sat or 'none'}")
    settling = summary.get("settling")
    if settling is not None:
        lines.append("  settled            " + ("yes: the fall reached its terminal speed" + (
            ", the gust's response decayed" if settling["gust_decayed"] else "")
            if settling["settled"] else f"no: {settling['message']}"))
    return "\n".join(lines)


__all__ = ["Flight", "flight_result", "flight_summary", "summary_text"]
