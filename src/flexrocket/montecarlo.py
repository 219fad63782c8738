"""Monte Carlo dispersion of the flight: many flights of one case, each with its inputs drawn
from the case's ``[dispersion]`` table, and the statistics of what they give.

``[dispersion]`` names a distribution per input — ``{normal = [mean, sd]}``, ``{uniform =
[low, high]}``, ``{triangular = [low, mode, high]}`` or ``{choice = [a, b, …]}`` — with units
as anywhere in the case file. The inputs (all of them: `dispersion.INPUTS`) include:

- ``thrust_scale`` (the thrust curve × s, the propellant unchanged: the impulse scales) and
  ``burn_time_scale`` (time × b, thrust ÷ b: the same impulse, burnt faster or slower);
- ``elevation``, ``azimuth`` (the rail), ``rail_length``;
- ``wind_speed``, ``wind_direction`` (a constant wind, replacing the case's profile) or
  ``wind_scale`` (the case's profile × s);
- ``drag_scale`` (the axial force × s: the case's drag table, or the estimator's) and
  ``normal_force_scale`` (every component's normal-force slope, and C_N over α, × s);
- ``cd_s_scale`` and ``lag`` (every recovery device's drag area × s, its lag in seconds);
- ``mass_scale`` (every structural density and the vehicle's point masses × s; the motor's
  unchanged) and ``stiffness_scale`` (every Young's modulus × s) change the structure: a run
  drawing them meshes and reduces its own vehicle (the meshed vehicle only, not an imported
  FE model).

Run k draws from ``numpy.random.default_rng([seed, k])`` (`dispersion`): the same runs come
out whatever executor runs them and in whatever order. The structure (FE model, reduction)
is built once per process and shared by the runs; what the inputs change is rebuilt per run.

Outputs per run: apogee, its time, max speed, max q, max α, max fin-tip deflection, and with
recovery devices the landing point and descent rate; a failed run keeps its reason. The
statistics: mean, standard deviation and the 1st, 50th and 99th percentiles, and the landing
points' 1-, 2- and 3-σ ellipses (the covariance's principal axes × n).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np

from .dispersion import draw, parse_dispersion
from .errors import ConfigError, FlexrocketError, ParameterError
from .laminate import Laminate

OUTPUTS = ("apogee_m", "apogee_time_s", "max_speed_mps", "max_q_pa", "max_alpha_deg",
           "max_fin_tip_deflection_m", "landing_x_m", "landing_y_m", "descent_rate_mps",
           "min_flutter_margin", "max_equivalent_axial_n", "max_bending_nm",
           "max_fin_root_moment_nm")
STATION_OUTPUTS = ("equivalent_axial_n", "bending_nm")  # per run and station, with loads


def _scaled_drag(case, s: float):
    """The case's drag table (or the estimator's C_A as one) with C_A × s."""
    from .aero.table import AeroTable

    drag = case.spec.aero.drag
    if drag is None:
        total = case.aero_tables().total
        ca = np.asarray(total.coefficients["ca"], dtype=float)
        drag = AeroTable(name="drag", mach=np.asarray(total.mach, dtype=float),
                         coefficients={"ca": ca if ca.ndim == 1 else ca[:, 0]},
                         reference_area=total.reference_area,
                         reference_length=total.reference_length)
    coefs = {k: (np.asarray(v) * s if k in ("ca", "ca_on") else v)
             for k, v in drag.coefficients.items()}
    return replace(drag, coefficients=coefs)


def _scaled_lift(aero, s: float):
    """An `aero.summary.AeroSet` with every table's C_Nα (and C_N, C_m over α) × s."""
    def table(t):
        if t is None:
            return None
        coefs = {k: (np.asarray(v) * s if k in ("cn_alpha", "cm_alpha", "cn", "cm") else v)
                 for k, v in t.coefficients.items()}
        return replace(t, coefficients=coefs)

    return replace(aero, body=table(aero.body), fins=tuple(table(f) for f in aero.fins),
                   total=table(aero.total))


def _scaled_vehicle(vehicle, mass: float, stiffness: float, keep: tuple[str, ...] = ()):
    """``vehicle`` with every material's density × ``mass`` and modulus × ``stiffness``, and
    its point masses (and their inertias) × ``mass``, but those named in ``keep`` (the
    motor's)."""
    def mat(m):
        if isinstance(m, Laminate):  # the plies' moduli and density
            p = m.ply
            return replace(m, ply=replace(p, rho=p.rho * mass, E1=p.E1 * stiffness,
                                          E2=p.E2 * stiffness, G12=p.G12 * stiffness))
        return replace(m, rho=m.rho * mass, E=m.E * stiffness)

    return replace(
        vehicle, nose=replace(vehicle.nose, material=mat(vehicle.nose.material)),
        body=tuple(replace(b, material=mat(b.material)) for b in vehicle.body),
        boattail=None if vehicle.boattail is None else replace(
            vehicle.boattail, material=mat(vehicle.boattail.material)),
        fins=tuple(replace(f, material=mat(f.material)) for f in vehicle.fins),
        point_masses=tuple(p if p.name in keep else
                           replace(p, mass=p.mass * mass,
                                   inertia=tuple(i * mass for i in p.inertia))
                           for p in vehicle.point_masses))


def _moved_cg(vehicle, offset: float, keep: tuple[str, ...]):
    """``vehicle`` with its CG without the motor (the masses named in ``keep``) moved aft by
    ``offset`` [m]: every other point mass moved by offset × (that vehicle's mass) / (their
    mass), the structure where it is."""
    from .geometry import mass_properties

    movable = [p for p in vehicle.point_masses if p.name not in keep]
    if not movable:
        raise ConfigError("dispersion.cg_offset moves the vehicle's point masses (payload, "
                          "avionics, ballast); this vehicle has none besides the motor's")
    dry = replace(vehicle, point_masses=tuple(p for p in vehicle.point_masses
                                              if p.name not in keep))
    shift = offset * mass_properties(dry).mass / sum(p.mass for p in movable)
    moved = []
    for p in vehicle.point_masses:
        if p.name in keep:
            moved.append(p)
            continue
        station = p.station + shift
        if station < 0.0 or (station > vehicle.length and not p.off_body):
            raise ConfigError(
                f"dispersion.cg_offset = {offset:.4g} m moves point mass {p.name!r} by "
                f"{shift:.4g} m to {station:.4g} m, outside the body [0, "
                f"{vehicle.length:.4g}] m: the distribution is too wide for the masses "
                "there are to move")
        moved.append(replace(p, station=station))
    return replace(vehicle, point_masses=tuple(moved))


def _moved_motor(spec, offset: float):
    """``spec`` with the motor (nozzle, propellant, case and the vehicle point masses it
    names) ``offset`` [m] further aft."""
    m = spec.motor
    motor = replace(m, position=m.position + offset,
                    propellant_station=m.propellant_station + offset,
                    case_station=m.case_station + offset)
    vehicle = spec.vehicle
    if m.point_masses:
        vehicle = replace(vehicle, point_masses=tuple(
            replace(p, station=p.station + offset) if p.name in m.point_masses else p
            for p in vehicle.point_masses))
    if not 0.0 < motor.position <= vehicle.length + 1e-9 and not m.point_masses:
        raise ConfigError(f"dispersion.motor_position = {offset:.4g} m puts the nozzle at "
                          f"{motor.position:.4g} m, outside the body")
    return replace(spec, motor=motor, vehicle=vehicle)


def _scaled_inertia(body, s: float):
    """``body`` (a `flexbody.body.FlexibleBody`) with its rotational inertia about the CG × s:
    J0 + (s − 1)·J_cg, J_cg = J0 − m(|r|²I − r rᵀ), r = c/m; mass, CG and the elastic
    couplings unchanged."""
    r = np.asarray(body.c, dtype=float) / body.mass
    j_cg = body.J0 - body.mass * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return body.with_inertia(J0=body.J0 + (s - 1.0) * j_cg)


def _positive_inputs(inputs: dict, *names: str) -> None:
    for name in names:
        if name in inputs and not inputs[name] > 0:
            raise ConfigError(f"dispersion: {name} must be > 0, got {inputs[name]}")


def variant(case, inputs: dict[str, float]):
    """A `Case` flying ``inputs`` (module docstring), sharing ``case``'s structure
    (`case.Case.derived`) unless they change it.

    Parameters
    ----------
    case : case.Case
        The nominal case.
    inputs : dict of str to float
        Input name → value in SI units (`dispersion.draw`): the scales (-), ``elevation``,
        ``azimuth``, ``wind_direction`` [rad], ``rail_length``, ``cg_offset``,
        ``motor_position``, ``fin_thickness`` [m], ``wind_speed`` [m/s], ``lag`` [s],
        ``ensemble_member`` (an index). Inputs not named are left as in ``case``.

    Returns
    -------
    case.Case
        The varied case: a new structure (and aerodynamics) only for a structural input,
        new aerodynamic tables for ``drag_scale`` or ``normal_force_scale``.

    Raises
    ------
    ConfigError
        For a scale ≤ 0, a structural input on an imported FE model, a CG or motor moved
        out of the body, or an ensemble member the weather file does not have.
    """
    from .dynamics.wind import WindProfile

    _positive_inputs(inputs, "thrust_scale", "burn_time_scale", "mass_scale",
                     "stiffness_scale", "normal_force_scale", "inertia_scale", "fin_thickness")
    if "fin_thickness" in inputs:  # the FE model thickened in place (no re-mesh)
        case = case.with_fin_thickness(inputs["fin_thickness"])
    spec = case.spec
    m = spec.motor
    if m is not None and ("thrust_scale" in inputs or "burn_time_scale" in inputs):
        s, b = inputs.get("thrust_scale", 1.0), inputs.get("burn_time_scale", 1.0)
        curve = m.curve
        curve = replace(curve, time=np.asarray(curve.time) * b,
                        thrust=np.asarray(curve.thrust) * s / b)
        spec = replace(spec, motor=replace(m, curve=curve))
    launch = spec.launch
    for key in ("elevation", "azimuth", "rail_length"):
        if key in inputs:
            launch = replace(launch, **{key: inputs[key]})
    spec = replace(spec, launch=launch)
    wind = spec.wind
    if "ensemble_member" in inputs:
        spec, wind = _ensemble_member(spec, inputs["ensemble_member"])
    if "wind_speed" in inputs or "wind_direction" in inputs:
        prof = wind.profile
        speed = inputs.get("wind_speed", prof.speed if prof.kind == "constant" else 0.0)
        direction = inputs.get("wind_direction",
                               prof.direction if prof.kind == "constant" else 0.0)
        wind = replace(wind, profile=WindProfile("constant", speed=max(speed, 0.0),
                                                 direction=direction))
    if "wind_scale" in inputs:
        p = wind.profile
        s = max(inputs["wind_scale"], 0.0)
        if p.kind in ("constant", "power-law"):
            wind = replace(wind, profile=replace(p, speed=p.speed * s))
        elif p.kind == "table":
            wind = replace(wind, profile=replace(p, speeds=np.asarray(p.speeds) * s))
    spec = replace(spec, wind=wind)
    if "cd_s_scale" in inputs or "lag" in inputs:
        spec = replace(spec, recovery=tuple(
            replace(d, cd_s=d.cd_s * inputs.get("cd_s_scale", 1.0),
                    lag=max(inputs.get("lag", d.lag), 0.0)) for d in spec.recovery))
    structural = [k for k in ("mass_scale", "stiffness_scale", "cg_offset", "motor_position")
                  if k in inputs]
    if structural and case.fe_config is not None and structural != ["motor_position"]:
        raise ConfigError(f"dispersion: {', '.join(structural)} change the meshed vehicle; an "
                          "imported FE model ([fe_model]) is not changed by them")
    keep = tuple(spec.motor.point_masses) if spec.motor is not None else ()
    if "mass_scale" in inputs or "stiffness_scale" in inputs:
        spec = replace(spec, vehicle=_scaled_vehicle(spec.vehicle, inputs.get("mass_scale", 1.0),
                                                     inputs.get("stiffness_scale", 1.0), keep))
    if "cg_offset" in inputs:
        spec = replace(spec, vehicle=_moved_cg(spec.vehicle, inputs["cg_offset"], keep))
    if "motor_position" in inputs and spec.motor is not None:
        spec = _moved_motor(spec, inputs["motor_position"])
    drag_changed = "drag_scale" in inputs
    if drag_changed:
        spec = replace(spec, aero=replace(spec.aero, drag=_scaled_drag(case,
                                                                        inputs["drag_scale"])))
    lift = inputs.get("normal_force_scale")
    inertia = inputs.get("inertia_scale")
    # the structure is shared unless these inputs change it (its own aerodynamics then too:
    # the CG moved), the aerodynamics unless the drag or the lift changes
    return case.derived(spec, structure=not structural, aero=not drag_changed,
                        aero_transform=None if lift is None else partial(_scaled_lift, s=lift),
                        body_transform=None if inertia is None else
                        partial(_scaled_inertia, s=inertia))


def _ensemble_member(spec, value: float):
    """``spec`` flying ensemble member ``value`` (an index) of its ``[weather]`` file: that
    member's atmosphere and wind."""
    weather = spec.weather
    members = getattr(weather, "ensemble", ()) if weather is not None else ()
    k = int(round(value))
    if not members:
        raise ConfigError("dispersion.ensemble_member: the case's [weather] file has no "
                          "ensemble (a 'number' dimension, as ERA5's ensemble files have)")
    if not (0 <= k < len(members) and abs(value - k) < 1e-9):
        raise ConfigError(f"dispersion.ensemble_member: expected a member index 0 to "
                          f"{len(members) - 1}, got {value!r}")
    member = members[k]
    wind = replace(spec.wind, profile=member.wind_profile(spec.launch.site_altitude))
    return replace(spec, weather=member, wind=wind), wind


_CASES: dict = {}  # per process: the loaded case by file (its structure built once)


def _file_key(path: str) -> tuple:
    """The case file's path and its modification stamp: an edited file is loaded again."""
    st = os.stat(path)
    return path, st.st_mtime_ns, st.st_size


def _cached_case(path: str):
    from .case import load_case

    key = _file_key(path)
    if key not in _CASES:
        _CASES.clear()  # one case per process at a time (a worker serves one Monte Carlo)
        _CASES[key] = load_case(path)
    return _CASES[key]


def _run_loads(case, flight) -> dict:
    """A run's structural loads (`case.Case.loads`): its peaks, and per station the largest
    equivalent axial load and bending moment over the flight."""
    fl = case.loads(flight)
    with np.errstate(all="ignore"):
        p_eq = np.nanmax(fl.equivalent_axial, axis=0)
        m_b = np.nanmax(np.hypot(fl.loads[..., 4], fl.loads[..., 5]), axis=0)
        fin = float(np.nanmax(np.abs(fl.fin_root[..., 1]))) if fl.fins else float("nan")
    return {"stations_m": [float(v) for v in fl.stations],
            "station_outputs": {"equivalent_axial_n": [float(v) for v in p_eq],
                                "bending_nm": [float(v) for v in m_b]},
            "load_peaks": {"max_equivalent_axial_n": float(np.nanmax(p_eq)),
                           "max_bending_nm": float(np.nanmax(m_b)),
                           "max_fin_root_moment_nm": fin}}


CHUNK_MAX = 8  # runs per executor task at the most


def run_chunk(jobs: list) -> list:
    """Several runs in one task (`run_one` each, in order).

    Parameters
    ----------
    jobs : list of tuple
        `run_one`'s jobs.

    Returns
    -------
    list of dict
        Their results, in order.
    """
    return [run_one(job) for job in jobs]


SCENARIOS = ("ascent", "drop")
FLUTTER_METHODS = ("none", "tn4197", "modal", "both")


def run_one(job: tuple) -> dict:
    """One run (picklable for the executors): ``job`` = (case path, index, inputs, rigid,
    scenario, flutter method, loads).

    Parameters
    ----------
    job : tuple
        (case path (str), run index (int), inputs (dict, `variant`), rigid (bool: a rigid
        body), scenario (``ascent`` or ``drop``), flutter method (`FLUTTER_METHODS`), loads
        (bool: the structural loads too)).

    Returns
    -------
    dict
        ``index``, ``inputs``, ``error`` (the first line of a `FlexrocketError`, empty when
        it flew) and, when it flew, ``outputs`` (name in `OUTPUTS` → value, SI as named);
        with loads also ``stations_m`` and ``station_outputs``.
    """
    path, index, inputs, rigid, scenario, flutter, loads = job
    out = {"index": index, "inputs": inputs, "error": ""}
    try:
        case = variant(_cached_case(path), inputs)
        if scenario == "drop":
            flight = case.drop(altitude=inputs.get("release_altitude"), rigid=rigid)
        else:
            flight = case.fly(rigid=rigid, detail=loads)
        s = flight.summary
        keep = OUTPUTS[:6] if scenario == "ascent" else OUTPUTS[2:6]
        out["outputs"] = {k: float(s[k]) for k in keep if k in s}
        if "landing_xy_m" in s:
            out["outputs"].update(landing_x_m=float(s["landing_xy_m"][0]),
                                  landing_y_m=float(s["landing_xy_m"][1]),
                                  descent_rate_mps=float(s["descent_rate_mps"]))
        if flutter != "none" and case.vehicle.fins:
            from .aeroelastic.study import governing_minimum

            low = governing_minimum(case.flutter_margins(flight, method=flutter))
            out["outputs"]["min_flutter_margin"] = \
                float("inf") if low is None or low["value"] is None else float(low["value"])
        if loads:
            out.update(_run_loads(case, flight))
            out["outputs"].update(out.pop("load_peaks"))
    except FlexrocketError as exc:
        out["error"] = str(exc).splitlines()[0]
    return out


@dataclass(frozen=True)
class Dispersion:
    """The runs: ``inputs`` and ``outputs`` (name → (n,) arrays, NaN where a run failed),
    ``errors`` (n,) (empty where it flew), ``seed``."""

    seed: int
    inputs: dict
    outputs: dict
    errors: tuple
    stations: np.ndarray | None = None  # [m], with loads: the cuts of station_outputs
    station_outputs: dict | None = None  # name → (n, k): per run, the largest at each cut

    @property
    def n_runs(self) -> int:
        return len(self.errors)

    def statistics(self, name: str) -> dict:
        """The statistics of one output over the runs that gave it.

        Parameters
        ----------
        name : str
            An output in ``outputs`` (`OUTPUTS`).

        Returns
        -------
        dict
            ``mean``, ``std`` (sample, ddof = 1; 0 for one run), ``p01``, ``p50``, ``p99``
            in the output's unit; empty when no run gave a finite value.
        """
        v = self.outputs[name]
        v = v[np.isfinite(v)]
        if v.size == 0:
            return {}
        return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                "p01": float(np.percentile(v, 1)), "p50": float(np.percentile(v, 50)),
                "p99": float(np.percentile(v, 99))}

    def convergence(self, name: str) -> dict:
        """How the statistics of output ``name`` settle with the number of runs, in run
        order: ``n`` (1 … N flown), the running ``mean`` with its 95 % ``half_width``
        (1.96 s/√n), and the running ``p01`` and ``p99``.

        Parameters
        ----------
        name : str
            An output in ``outputs``.

        Returns
        -------
        dict of str to ndarray
            ``n``, ``mean``, ``half_width`` (NaN at n = 1), ``p01``, ``p99``, each (N,) over
            the N finite values.
        """
        v = self.outputs[name]
        v = v[np.isfinite(v)]
        n = np.arange(1, v.size + 1)
        mean = np.cumsum(v) / n
        sq = np.cumsum(v * v)
        var = np.where(n > 1, (sq - n * mean**2) / np.maximum(n - 1, 1), np.nan)
        half = 1.96 * np.sqrt(np.maximum(var, 0.0) / n)
        p01 = np.array([np.percentile(v[:k], 1) for k in n])
        p99 = np.array([np.percentile(v[:k], 99) for k in n])
        return {"n": n, "mean": mean, "half_width": half, "p01": p01, "p99": p99}

    def landing_ellipses(self) -> dict:
        """The landing points' mean and 1-, 2-, 3-σ ellipses (semi-axes, major first, and the
        major axis's angle [deg] from east, counter-clockwise).

        Returns
        -------
        dict
            ``mean_xy_m`` [x east, y north] and ``ellipses``: per ``sigma`` 1, 2, 3 its
            ``semi_axes_m`` and ``angle_deg``; empty without landings or with fewer than
            three.
        """
        x, y = self.outputs.get("landing_x_m"), self.outputs.get("landing_y_m")
        if x is None:
            return {}
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 3:
            return {}
        pts = np.column_stack([x[ok], y[ok]])
        lam, vec = np.linalg.eigh(np.cov(pts.T))
        lam, vec = lam[::-1], vec[:, ::-1]
        angle = math.degrees(math.atan2(vec[1, 0], vec[0, 0]))
        return {"mean_xy_m": [float(v) for v in pts.mean(axis=0)],
                "ellipses": [{"sigma": n, "semi_axes_m": [float(n * math.sqrt(max(e, 0.0)))
                                                          for e in lam],
                              "angle_deg": angle} for n in (1, 2, 3)]}

    def summary(self) -> dict:
        """The JSON keys (DESIGN §10): n_runs, n_failed, seed, per output its statistics,
        landing.

        Returns
        -------
        dict
            ``n_runs``, ``n_failed``, ``seed``, each output's `statistics` (the landing
            coordinates apart), ``landing`` (`landing_ellipses`) and, with loads, ``loads``:
            ``stations_m`` and per `STATION_OUTPUTS` name its ``p01``, ``p50``, ``p99`` over
            the runs at each station.
        """
        out = {"n_runs": self.n_runs, "n_failed": int(sum(1 for e in self.errors if e)),
               "seed": self.seed}
        for name in OUTPUTS:
            if name in self.outputs and name not in ("landing_x_m", "landing_y_m"):
                out[name] = self.statistics(name)
        land = self.landing_ellipses()
        if land:
            out["landing"] = land
        if self.station_outputs:
            out["loads"] = {"stations_m": [float(v) for v in self.stations]}
            for name, v in self.station_outputs.items():
                with np.errstate(all="ignore"):
                    out["loads"][name] = {p: [float(x) for x in np.nanpercentile(v, q, axis=0)]
                                          for p, q in (("p01", 1), ("p50", 50), ("p99", 99))}
        return out

    def text(self) -> str:
        """The `flexrocket montecarlo` report: runs, failures and seed, each output's mean,
        standard deviation and 1st/99th percentiles, the landing's mean and 1σ ellipse.

        Returns
        -------
        str
            Lines of text, no trailing newline (apogee, max speed, max q, descent rate,
            minimum flutter margin where present).
        """
        out = self.summary()
        lines = [f"{out['n_runs']} runs ({out['n_failed']} failed), seed {out['seed']}"]
        for key in ("apogee_m", "max_speed_mps", "max_q_pa", "descent_rate_mps",
                    "min_flutter_margin"):
            st = out.get(key)
            if st:
                lines.append(f"  {key}: mean {st['mean']:.4g}, sd {st['std']:.3g}, p01 "
                             f"{st['p01']:.4g}, p99 {st['p99']:.4g}")
        land = out.get("landing")
        if land:
            e = land["ellipses"][0]
            lines.append(f"  landing: mean {land['mean_xy_m'][0]:.1f}, "
                         f"{land['mean_xy_m'][1]:.1f} m; 1σ ellipse {e['semi_axes_m'][0]:.1f} "
                         f"× {e['semi_axes_m'][1]:.1f} m at {e['angle_deg']:.0f}°")
        return "\n".join(lines)

    def to_dataset(self):
        """The runs as an xarray Dataset.

        Returns
        -------
        xarray.Dataset
            Over ``run``: ``input_<name>``, each output, ``error``; with loads
            ``station_max_<name>`` over (run, station), ``station`` [m]; ``seed`` in the
            attributes.
        """
        import xarray as xr

        data = {f"input_{k}": ("run", v) for k, v in self.inputs.items()}
        data.update({k: ("run", v) for k, v in self.outputs.items()})
        data["error"] = ("run", np.asarray(self.errors, dtype=str))
        coords = {"run": np.arange(self.n_runs)}
        if self.station_outputs:
            coords["station"] = ("station", np.asarray(self.stations), {"units": "m"})
            for name, v in self.station_outputs.items():
                data[f"station_max_{name}"] = (("run", "station"), v, {
                    "description": "the run's largest over the flight at each station"})
        return xr.Dataset(data, coords=coords,
                          attrs={"seed": self.seed, "title": "flexrocket Monte Carlo runs"})


EARTH_RADIUS = 6_371_008.8  # m, the mean radius (a local east/north map of the site)


def landing_kml(res: Dispersion, latitude: float, longitude: float, name: str = "") -> str:
    """A KML document (Google Earth) of the landing points and their 1-, 2-, 3-σ ellipses
    around the site at ``latitude``, ``longitude`` [deg] (east and north metres mapped on the
    sphere of the mean radius: a local map, exact enough within tens of kilometres).

    Parameters
    ----------
    res : Dispersion
        The runs.
    latitude, longitude : float
        The launch site [deg].
    name : str
        The document's name; empty: ``flexrocket landing dispersion``.

    Returns
    -------
    str
        The KML text: the site, each landing point, the 1-, 2-, 3-σ ellipses as polygons.
    """
    from xml.sax.saxutils import escape

    lat0 = math.radians(latitude)

    def geo(east: float, north: float) -> str:
        lat = latitude + math.degrees(north / EARTH_RADIUS)
        lon = longitude + math.degrees(east / (EARTH_RADIUS * math.cos(lat0)))
        return f"{lon:.7f},{lat:.7f},0"

    parts = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<kml xmlns="http://www.opengis.net/kml/2.2"><Document>',
             f"<name>{escape(name or 'flexrocket landing dispersion')}</name>",
             f"<Placemark><name>launch site</name><Point><coordinates>{geo(0, 0)}"
             "</coordinates></Point></Placemark>"]
    land = res.landing_ellipses()
    x, y = res.outputs.get("landing_x_m"), res.outputs.get("landing_y_m")
    if x is not None:
        for k, (e, n) in enumerate(zip(x, y, strict=True)):
            if np.isfinite(e) and np.isfinite(n):
                parts.append(f"<Placemark><name>run {k}</name><Point><coordinates>"
                             f"{geo(float(e), float(n))}</coordinates></Point></Placemark>")
    if land:
        cx, cy = land["mean_xy_m"]
        for ell in land["ellipses"]:
            a, b = ell["semi_axes_m"]
            th = math.radians(ell["angle_deg"])
            ring = []
            for s in np.linspace(0.0, 2 * math.pi, 73):
                u, v = a * math.cos(s), b * math.sin(s)
                ring.append(geo(cx + u * math.cos(th) - v * math.sin(th),
                                cy + u * math.sin(th) + v * math.cos(th)))
            parts.append(f"<Placemark><name>{ell['sigma']}-sigma</name><Polygon><outerBoundaryIs>"
                         f"<LinearRing><coordinates>{' '.join(ring)}</coordinates></LinearRing>"
                         "</outerBoundaryIs></Polygon></Placemark>")
    parts.append("</Document></kml>")
    return "\n".join(parts) + "\n"


def parse_until(text: str) -> tuple[str, float]:
    """``OUTPUT:ci=X%`` → (output, relative half-width): stop once the 95 % confidence
    interval of that output's mean is within ±X % of the mean.

    Parameters
    ----------
    text : str
        ``OUTPUT:ci=X%`` (or ``OUTPUT:ci=F``, F a fraction), OUTPUT one of `OUTPUTS`.

    Returns
    -------
    name : str
        The output.
    width : float
        The relative half-width (a fraction: 0.01 for 1 %), > 0.

    Raises
    ------
    ParameterError
        For any other form, an unknown output or a width not > 0.
    """
    name, sep, rule = text.partition(":")
    key, eq, value = rule.partition("=")
    if not sep or key.strip() != "ci" or not eq or name.strip() not in OUTPUTS:
        raise ParameterError("until", f"expected OUTPUT:ci=X% with OUTPUT one of "
                             f"{', '.join(OUTPUTS)}, got {text!r}")
    v = value.strip()
    try:
        width = float(v[:-1]) / 100.0 if v.endswith("%") else float(v)
    except ValueError:
        raise ParameterError("until", f"the interval's width {v!r} is not a number") from None
    if not width > 0:
        raise ParameterError("until", f"the interval's width must be > 0, got {v!r}")
    return name.strip(), width


def _converged(results: list, until: tuple[str, float] | None) -> bool:
    if until is None:
        return False
    name, width = until
    v = np.array([r.get("outputs", {}).get(name, np.nan) for r in results if r is not None])
    v = v[np.isfinite(v)]
    if v.size < 10:
        return False
    half = 1.96 * v.std(ddof=1) / np.sqrt(v.size)
    return bool(half <= width * abs(v.mean()))


def montecarlo(path: str | Path, n: int, *, seed: int | None = None, executor: str = "serial",
               rigid: bool = False, progress: bool = False, record: str | Path | None = None,
               resume: bool = False, until: tuple[str, float] | None = None,
               scenario: str = "ascent", flutter: str = "tn4197", loads: bool = False,
               case=None) -> Dispersion:
    """``n`` flights of the case at ``path`` with the inputs of its ``[dispersion]`` table
    (module docstring), run by ``executor`` (`parallel.get_executor`): ascents (to landing
    with recovery devices) or drops (``scenario``), each with its minimum flutter margin by
    ``flutter`` (tn4197, modal, both or none; `aeroelastic.study.flight_margins`) and, with
    ``loads``, their structural loads (`case.Case.loads`: the peaks, and per station the
    largest equivalent axial load and bending moment, as percentile bands).

    ``record``: a JSON-lines file each run is appended to as it finishes (flushed); with
    ``resume`` the runs it holds already are not run again (the same seed: the same draws).
    ``until`` (`parse_until`): stop, in batches, once that output's mean is known to within
    the given relative 95 % half-width, ``n`` runs at the most. ``case``: the file already
    loaded (a `Case` of ``path``), whose built structure the runs in this process reuse.

    Parameters
    ----------
    path : str or Path
        The case file (with a ``[dispersion]`` table).
    n : int
        Number of runs, ≥ 1 (the most with ``until``).
    seed : int, optional
        The runs' seed; None: the table's.
    executor : str
        `parallel.get_executor` spec.
    rigid : bool
        Fly a rigid body.
    progress : bool
        Show a progress bar (tqdm).
    record : str or Path, optional
        The JSON-lines record file; None: none.
    resume : bool
        Keep the runs ``record`` holds for this seed and scenario.
    until : tuple of (str, float), optional
        (output, relative half-width) from `parse_until`; None: all ``n`` runs.
    scenario : str
        ``ascent`` or ``drop``.
    flutter : str
        ``tn4197``, ``modal``, ``both`` or ``none``.
    loads : bool
        Compute each run's structural loads.
    case : case.Case, optional
        ``path`` already loaded.

    Returns
    -------
    Dispersion
        The runs made (in index order), their inputs, outputs and errors, and with
        ``loads`` the per-station maxima.

    Raises
    ------
    ConfigError
        For n < 1, an unknown scenario or flutter method, no ``[dispersion]`` table, or
        inputs that do not apply to the scenario.
    """
    import json

    from .atomic import write_text_atomic
    from .parallel import get_executor

    if not (isinstance(n, int) and n >= 1):
        raise ConfigError(f"montecarlo: the number of runs must be an integer >= 1, got {n!r}")
    if scenario not in SCENARIOS:
        raise ConfigError(f"montecarlo: the scenario must be one of {', '.join(SCENARIOS)}, "
                          f"got {scenario!r}")
    if flutter not in FLUTTER_METHODS:
        raise ConfigError(f"montecarlo: the flutter method must be one of "
                          f"{', '.join(FLUTTER_METHODS)}, got {flutter!r}")
    path = str(Path(path).resolve())
    if case is not None:
        _CASES.clear()
        _CASES[_file_key(path)] = case
    case = _cached_case(path)  # the serial runs share it
    extra = dict(case.spec.vehicle.extra)
    if "dispersion" not in extra:
        raise ConfigError(f"{path}: no [dispersion] table: say which inputs vary and how")
    file_seed, dists = parse_dispersion(extra["dispersion"])
    seed = file_seed if seed is None else int(seed)
    names = {d.name for d in dists}
    if scenario == "ascent" and "release_altitude" in names:
        raise ConfigError(f"{path}: dispersion.release_altitude is the drop's: run "
                          "montecarlo --scenario drop")
    ascent_only = sorted(names & {"thrust_scale", "burn_time_scale", "elevation", "azimuth",
                                  "rail_length", "motor_position"})
    if scenario == "drop" and ascent_only:
        raise ConfigError(f"{path}: the drop has no motor and no rail: dispersion."
                          f"{', '.join(ascent_only)} do not apply to it")
    results: list = [None] * n
    log = Path(record) if record is not None else None
    if log is not None and resume and log.exists():
        for line in log.read_text(encoding="utf-8").splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by a kill
            if (r.get("seed") == seed and r.get("scenario", "ascent") == scenario
                    and 0 <= r.get("index", -1) < n):
                results[r["index"]] = r
        # written again with the whole records only (a kill may have cut the last line)
        write_text_atomic(log, "".join(json.dumps(r) + "\n" for r in results if r is not None))
    elif log is not None:
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text("", encoding="utf-8")
    todo = [k for k in range(n) if results[k] is None]
    with get_executor(executor) as ex:
        batch = len(todo) if until is None else max(10, 4 * getattr(ex, "workers", 1))
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n, initial=n - len(todo), desc="montecarlo", unit="run")
        while todo and not _converged(results, until):
            now, todo = todo[:batch], todo[batch:]
            jobs = [(path, k, draw(dists, seed, k), rigid, scenario, flutter, loads)
                    for k in now]
            # a few runs per task: the executors' per-task cost (Dask's scheduling above
            # all) shared, and still several tasks per worker to balance the load
            size = max(1, min(CHUNK_MAX, len(jobs) // (4 * getattr(ex, "workers", 1))))
            chunks = [jobs[i:i + size] for i in range(0, len(jobs), size)]
            for _i, chunk in ex.map_unordered(run_chunk, chunks):
                for res in chunk:
                    res["seed"], res["scenario"] = seed, scenario
                    results[res["index"]] = res
                    if log is not None:
                        with log.open("a", encoding="utf-8") as fh:
                            fh.write(json.dumps(res) + "\n")
                    if bar is not None:
                        bar.update(1)
        if bar is not None:
            bar.close()
    done = [r for r in results if r is not None]
    inputs = {d.name: np.array([r["inputs"][d.name] for r in done]) for d in dists}
    names = sorted({k for r in done for k in r.get("outputs", {})},
                   key=lambda k: OUTPUTS.index(k))
    outputs = {k: np.array([r.get("outputs", {}).get(k, np.nan) for r in done])
               for k in names}
    with_loads = [r for r in done if "station_outputs" in r]
    stations = station_outputs = None
    if with_loads:
        stations = np.asarray(with_loads[0]["stations_m"])
        blank = [np.nan] * stations.size
        station_outputs = {k: np.array([r.get("station_outputs", {}).get(k, blank)
                                        for r in done]) for k in STATION_OUTPUTS}
    return Dispersion(seed, inputs, outputs, tuple(r["error"] for r in done), stations,
                      station_outputs)


__all__ = ["OUTPUTS", "Dispersion", "landing_kml", "montecarlo", "parse_until", "run_chunk",
           "run_one", "variant"]
