"""A flight's structural loads (issue #29): the internal loads at the case's body stations and
at every fin root over the flight, by force summation (`summation`), with their envelopes.

The motion at each output sample is the state's rate there: the exponential integrator's dense
output gives it with the state (`dynamics.etd.dense_rates`, within the interpolation error of the
step's N: on the example the loads differ from those of the right-hand side f(t, y) at the
samples by < 0.5 % of each load's largest value, `tests/test_loads.py`), the flight's own
right-hand side gives it at the other samples (or all of them, ``exact_rates``): the B origin's
acceleration a_O = v̇ + ω × v, α = ω̇, q̈, with q̇ and ω from the state; gravity g(z) at the CG's
altitude as the flight has it. The external loads are the aerodynamic loads on the key nodes
(the flight dataset's ``key_node_force_n`` and ``key_node_moment_nm``), the body's spread along
it where the air puts them (`loads.body`: the same force and moment), the thrust along its line
at the nozzle node and the jet-damping moment there. On the rail (and held before lift-off) the
rail's reactions at the guides are what balances the rest (`rail_reactions`); without two
guides those samples are NaN.

Every load is linear in the flight's inputs at a sample — the motion vector, the key-node loads,
the thrust, the body patterns' amplitudes — so a `LoadsSetup` computed once per vehicle and set
of stations maps them to every cut's loads in one matrix product per flight.

Fin roots: the loads the body exerts on each fin (the FE model's ``fin-k`` groups) about the
fin's root centre, in the fin's axes: ``shear_n`` normal to the fin (along e_x × e_span),
``moment_nm`` the root bending moment about the chord (e_x), ``torque_nm`` about the span
axis (positive nose-up about e_span).

The equivalent axial load (compression positive) P_eq = −N + 2 |M_b| / r, with the bending
moment's magnitude |M_b| = √(M_y² + M_z²) and the body's outer radius r at the station: the
compressive line load of a thin shell, × 2πr.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.equations import FREE, PHASES
from ..vecmath import cross, quat_matrices
from .allowables import section_allowables
from .body import BodyLoadPatterns, BodyStations, drag_shares
from .cuts import (
    axis_centres,
    point_load_operator,
    point_load_resultants,
    point_load_rows,
    station_weights,
)
from .summation import LOAD_NAMES, CutLoads

FIN_ROOT_NAMES = ("shear_n", "moment_nm", "torque_nm")
DEFAULT_EVEN_CUTS = 20


def default_stations(vehicle, n_even: int = DEFAULT_EVEN_CUTS) -> np.ndarray:
    """Every body section joint and ``n_even`` evenly spaced cuts inside the body [m].

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The geometry: its segments' fore ends (but the nose tip's) and its length.
    n_even : int
        Evenly spaced cuts strictly inside (0, length).

    Returns
    -------
    ndarray
        The stations [m aft of the nose tip], sorted and unique (rounded to 1e-9 m).
    """
    length = float(vehicle.length)
    joints = [seg.s0 for seg in vehicle.segments()[1:]]
    even = np.linspace(0.0, length, n_even + 2)[1:-1]
    return np.unique(np.round(np.concatenate([joints, even]), 9))


@dataclass(frozen=True)
class FlightLoads:
    """The loads of one flight: ``time`` (t,) [s]; ``stations`` (k,) [m]; ``loads`` (t, k, 6)
    named by `summation.LOAD_NAMES` [N, N·m]; ``radius`` (k,) the outer radius at each
    station [m]; ``fins`` the fin groups; ``fin_root`` (t, f, 3) named by `FIN_ROOT_NAMES`;
    ``residual`` (t, 6): the loads at a cut behind the whole vehicle, which vanish for a
    free body (their size is the summation's consistency with the flight's equations);
    ``allowable`` (k,) the section's ``allowable_axial`` at each station [N] (NaN where the
    case gives none), from the case or the section's material and wall (`loads.allowables`:
    ``allowable_mode`` says which, per station: given, strength, buckling, none); ``setup``
    the `LoadsSetup` used (for the next flight of the vehicle)."""

    time: np.ndarray
    stations: np.ndarray
    loads: np.ndarray
    radius: np.ndarray
    fins: tuple[str, ...]
    fin_root: np.ndarray
    residual: np.ndarray
    phase: np.ndarray
    allowable: np.ndarray | None = None
    setup: object = None  # the `LoadsSetup` they came from, for the next flight
    allowable_mode: tuple[str, ...] = ()

    @property
    def equivalent_axial(self) -> np.ndarray:
        """P_eq (t, k) [N], compression positive (module docstring)."""
        m_b = np.hypot(self.loads[..., 4], self.loads[..., 5])
        return -self.loads[..., 0] + 2.0 * m_b / self.radius[None, :]

    def envelope(self) -> dict:
        """Per load (`summation.LOAD_NAMES`, the resultant shear ``shear_n`` and bending
        moment ``bending_nm``, and ``equivalent_axial_n``), over the flight: its largest and
        smallest value at any station, with the station and the time.

        Returns
        -------
        dict
            Load name → {``max``, ``min`` [N or N·m], ``time_max_s``, ``time_min_s`` [s],
            ``station_max_m``, ``station_min_m`` [m]}; loads without a finite value are left
            out.
        """
        out = {}
        series = {name: self.loads[..., j] for j, name in enumerate(LOAD_NAMES)}
        series["shear_n"] = np.hypot(self.loads[..., 1], self.loads[..., 2])
        series["bending_nm"] = np.hypot(self.loads[..., 4], self.loads[..., 5])
        series["equivalent_axial_n"] = self.equivalent_axial
        for name, v in series.items():
            if not np.isfinite(v).any():
                continue
            kmax = np.unravel_index(np.nanargmax(v), v.shape)
            kmin = np.unravel_index(np.nanargmin(v), v.shape)
            out[name] = {"max": float(v[kmax]), "min": float(v[kmin]),
                         "time_max_s": float(self.time[kmax[0]]),
                         "time_min_s": float(self.time[kmin[0]]),
                         "station_max_m": float(self.stations[kmax[1]]),
                         "station_min_m": float(self.stations[kmin[1]])}
        return out

    def station_envelope(self) -> tuple[np.ndarray, np.ndarray]:
        """(max, min) over time of each load at each station: (k, 6) each.

        Returns
        -------
        max, min : ndarray
            (k, 6) each, named by `summation.LOAD_NAMES` [N, N·m], NaN samples ignored.
        """
        return np.nanmax(self.loads, axis=0), np.nanmin(self.loads, axis=0)

    def critical(self) -> dict | None:
        """The largest equivalent axial load: {load, station_m, time_s, value}.

        Returns
        -------
        dict or None
            ``load`` (``equivalent_axial_n``), ``station_m`` [m], ``time_s`` [s] and
            ``value`` [N, compression positive]; None when P_eq is nowhere finite.
        """
        env = self.envelope().get("equivalent_axial_n")
        if env is None:
            return None
        return {"load": "equivalent_axial_n", "station_m": env["station_max_m"],
                "time_s": env["time_max_s"], "value": env["max"]}

    def margin(self) -> dict | None:
        """The smallest margin allowable / P_eq − 1 over the stations with an allowable and
        the times of compression: {min, station_m, time_s, allowable_n, mode} (``mode``: how
        the allowable was found, `loads.allowables`), or None.

        Returns
        -------
        dict or None
            ``min`` the margin (dimensionless), ``station_m`` [m], ``time_s`` [s],
            ``allowable_n`` [N] and ``mode``; None without an allowable or without
            compression at a station that has one.
        """
        if self.allowable is None or not np.isfinite(self.allowable).any():
            return None
        p = self.equivalent_axial
        with np.errstate(all="ignore"):
            m = np.where(p > 0, self.allowable[None, :] / p - 1.0, np.inf)
        m = np.where(np.isfinite(self.allowable)[None, :] & np.isfinite(p), m, np.inf)
        k = np.unravel_index(np.argmin(m), m.shape)
        if not np.isfinite(m[k]):
            return None
        mode = self.allowable_mode[k[1]] if self.allowable_mode else "given"
        return {"min": float(m[k]), "station_m": float(self.stations[k[1]]),
                "time_s": float(self.time[k[0]]), "allowable_n": float(self.allowable[k[1]]),
                "mode": mode}

    def fin_root_peaks(self) -> dict:
        """Per fin, the largest magnitude of each root load over the flight.

        Returns
        -------
        dict
            Fin group name → {`FIN_ROOT_NAMES` name → largest |value| [N or N·m], or None
            where never finite}.
        """
        out = {}
        for i, fin in enumerate(self.fins):
            v = self.fin_root[:, i, :]
            out[fin] = {name: float(np.nanmax(np.abs(v[:, j]))) if np.isfinite(v[:, j]).any()
                        else None for j, name in enumerate(FIN_ROOT_NAMES)}
        return out

    def summary(self) -> dict:
        """The ``flexrocket loads --json`` keys (issue #29).

        Returns
        -------
        dict
            ``stations_m``, ``envelope`` (`envelope`), ``fin_root`` (`fin_root_peaks`),
            ``critical``, ``margin`` and ``free_body_residual`` (the largest |residual|
            force [N] and moment [N·m], and the largest |load| for scale).
        """
        res = np.abs(self.residual)
        scale = np.nanmax(np.abs(self.loads)) if np.isfinite(self.loads).any() else 0.0
        return {"stations_m": [float(s) for s in self.stations],
                "envelope": self.envelope(), "fin_root": self.fin_root_peaks(),
                "critical": self.critical(), "margin": self.margin(),
                "free_body_residual": {
                    "force_n": float(np.nanmax(res[:, :3])) if np.isfinite(res).any() else None,
                    "moment_nm": float(np.nanmax(res[:, 3:])) if np.isfinite(res).any()
                    else None,
                    "largest_load": float(scale)}}

    def text(self, what: str = "flight") -> str:
        """The envelope's extremes, the critical section, the margin and the fin roots as
        lines of text (``flexrocket loads``).

        Parameters
        ----------
        what : str
            The label of the first line (what flight these are the loads of).

        Returns
        -------
        str
            The report, lines joined by newlines.
        """
        out = self.summary()
        lines = [f"{what}: loads at {len(out['stations_m'])} stations"]
        for key in ("axial_n", "shear_n", "bending_nm", "equivalent_axial_n"):
            e = out["envelope"].get(key)
            if e:
                lines.append(f"  {key}: max {e['max']:.4g} ({e['station_max_m']:.3f} m, "
                             f"{e['time_max_s']:.2f} s), min {e['min']:.4g} "
                             f"({e['station_min_m']:.3f} m, {e['time_min_s']:.2f} s)")
        crit = out["critical"]
        if crit:
            lines.append(f"  critical: {crit['load']} {crit['value']:.4g} N at "
                         f"{crit['station_m']:.3f} m, t = {crit['time_s']:.2f} s")
        m = out.get("margin")
        if m:
            lines.append(f"  margin: {m['min']:.3g} at {m['station_m']:.3f} m, t = "
                         f"{m['time_s']:.2f} s (allowable {m['allowable_n']:.4g} N, "
                         f"{m['mode']})")
        for fin, peaks in out["fin_root"].items():
            lines.append(f"  {fin} root: |shear| {peaks['shear_n']:.3g} N, |bending| "
                         f"{peaks['moment_nm']:.3g} N m, |torque| {peaks['torque_nm']:.3g} N m")
        return "\n".join(lines)

    def to_dataset(self):
        """An xarray Dataset: the loads over (time, station) and the fin-root loads over
        (time, fin).

        Returns
        -------
        xarray.Dataset
            The `summation.LOAD_NAMES` variables and ``equivalent_axial_n`` over (time,
            station), ``fin_root_*`` over (time, fin), ``free_body_residual`` over (time,
            component), ``phase`` and, with allowables, ``allowable_axial_n``; SI units in
            the attributes.
        """
        import xarray as xr

        units = {"axial_n": "N", "shear_y_n": "N", "shear_z_n": "N", "torque_nm": "N m",
                 "bending_y_nm": "N m", "bending_z_nm": "N m"}
        data = {name: (("time", "station"), self.loads[..., j], {
            "units": units[name], "description": "internal load the part behind the cut "
            "exerts on the part ahead, B axes, about the cut's centre"
            + ("; tension positive" if name == "axial_n" else "")})
            for j, name in enumerate(LOAD_NAMES)}
        data["equivalent_axial_n"] = (("time", "station"), self.equivalent_axial, {
            "units": "N", "description": "−N + 2|M_b|/r, compression positive"})
        for j, name in enumerate(FIN_ROOT_NAMES):
            data[f"fin_root_{name}"] = (("time", "fin"), self.fin_root[:, :, j], {
                "units": "N" if name == "shear_n" else "N m",
                "description": "the body's load on the fin about its root centre, fin axes"})
        data["free_body_residual"] = (("time", "component"), self.residual, {
            "description": "loads at a cut behind the vehicle (zero for a free body)"})
        data["phase"] = ("time", self.phase.astype(np.int8), {
            "description": "; ".join(f"{k}: {v}" for k, v in PHASES.items())})
        if self.allowable is not None:
            data["allowable_axial_n"] = ("station", self.allowable, {
                "units": "N", "description": "the section's allowable equivalent axial load "
                "(NaN: none); how found: " + ", ".join(self.allowable_mode or ("given",) *
                                                     self.stations.size)})
        return xr.Dataset(data, coords={
            "time": ("time", self.time, {"units": "s"}),
            "station": ("station", self.stations, {"units": "m",
                                                   "description": "aft of the nose tip"}),
            "radius_m": ("station", self.radius, {"units": "m"}),
            "fin": list(self.fins), "component": ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]},
            attrs={"title": "flexrocket structural loads (force summation)"})


def _fin_parts(model, tol: float = 1e-3):
    """Per fin group: node weights (N,), root centre (3,), axes (e_x, e_span, e_normal)."""
    out = []
    for name in model.fin_groups:
        rows = model.node_rows(model.groups[name])
        pts = model.coords[rows]
        rad = np.hypot(pts[:, 1], pts[:, 2])
        root = pts[rad <= rad.min() + tol].mean(axis=0)
        mid = pts.mean(axis=0)
        span = mid - root
        span[0] = 0.0
        e_span = span / np.linalg.norm(span)
        e_x = np.array([1.0, 0.0, 0.0])
        e_n = np.cross(e_x, e_span)
        w = np.zeros(model.n_nodes)
        w[rows] = 1.0
        out.append((name, w, root, (e_x, e_span, e_n)))
    return out


@dataclass(frozen=True)
class LoadsSetup:
    """What the loads of every flight of one vehicle share, computed once: one cut set
    (`summation.CutLoads`) of the ``stations`` [m], a cut behind the vehicle (the free-body
    residual) and the fin roots (``fins``: name, root centre (3,), axes (e_x, e_span, e_n)),
    and the operator ``G`` (m, 6K) that maps one flight's inputs — the motion vector, its
    burnt-propellant copy, the key-node loads, the thrust's and the body patterns'
    amplitudes, in `inputs` order — to the loads at all K cuts in one product (the external
    loads enter with a minus: the part behind carries what the part ahead does not). The
    reduced ``body``, the flight's key nodes (``key_nodes``) and thrust point
    (``thrust_position``, or None) are those it was built for (`matches`)."""

    body: object
    stations: np.ndarray
    cut_stations: np.ndarray
    centres: np.ndarray
    fins: tuple
    key_nodes: tuple
    key_positions: np.ndarray
    thrust_position: np.ndarray | None
    body_index: int | None
    patterns: object  # body.BodyLoadPatterns, or None without a body component
    propellant: bool
    G: np.ndarray
    grid: np.ndarray
    radius: np.ndarray
    allowable: np.ndarray
    allowable_mode: tuple[str, ...]

    @classmethod
    def build(cls, model, body, vehicle, stations, *, key_nodes, component_names,
              thrust_position=None, m_prop=None) -> LoadsSetup:
        """For ``model`` (the FE model the flexible ``body`` was reduced from), ``vehicle``
        (the geometry), the cut ``stations`` [m], the flight vehicle's ``key_nodes`` and
        ``component_names``, the thrust's point of application [m, B] and the propellant's
        mass matrix ``m_prop``.

        Parameters
        ----------
        model : fem.model.FEModel
            The FE model: M, nodes, DOF table, ``body`` and ``fin-k`` groups.
        body : flexbody.body.FlexibleBody
            The reduced body (its shapes on the model's DOF; rigid when ``n_q`` is 0).
        vehicle : geometry.Vehicle
            The geometry: outer radius, body patterns, allowables.
        stations : array_like
            (k,) the cut stations [m aft of the nose tip].
        key_nodes : sequence of int
            The flight vehicle's key node ids, one per aerodynamic component.
        component_names : sequence of str
            The components' names, in key-node order (``body`` gets spread, `loads.body`).
        thrust_position : array_like, optional
            (3,) the thrust's point of application in B [m]; None without thrust.
        m_prop : scipy.sparse matrix, optional
            (n_dof, n_dof) the propellant's mass matrix; None without a propellant.

        Returns
        -------
        LoadsSetup
            The cut set, fin roots, operator ``G`` and the radius and allowables at the
            stations.
        """
        from ..flexbody.reduce import shape_matrix

        stations = np.atleast_1d(np.asarray(stations, dtype=float))
        Phi = shape_matrix(body, model) if body.n_q else np.zeros((model.n_dof, 0))
        grid = -model.coords[:, 0]
        behind = float(grid.max()) + 1.0  # a cut behind everything: the free-body residual
        cut_st = np.append(stations, behind)
        fins = _fin_parts(model)
        k = cut_st.size
        # (np.array, not np.stack, of the fins' rows: a model without fin groups has none)
        weights = np.concatenate([station_weights(model.coords, cut_st, grid),
                                  np.array([w for _n, w, _r, _a in fins]).reshape(
                                      len(fins), model.n_nodes)])
        centres = np.concatenate([axis_centres(cut_st),
                                  np.array([r for _n, _w, r, _a in fins]).reshape(-1, 3)])
        cuts = CutLoads.build(model.M, model.coords, model.dof_node_index, model.dofs[:, 1],
                              Phi, np.concatenate([cut_st, np.zeros(len(fins))]),
                              M_prop=m_prop, weights=weights, centres=centres)
        G, Gp = cuts.operators()
        key_ids = np.asarray(key_nodes)
        key_pos = body.coords[body.node_index(key_ids)]
        names = list(component_names)
        body_index = names.index("body") if "body" in names else None
        # the key nodes: a station cut takes its share of each; a fin root its own fin's
        key_w = np.concatenate([station_weights(key_pos, cut_st, grid),
                                np.array([np.isin(key_ids, model.groups[n]).astype(float)
                                          for n, _w, _r, _a in fins]).reshape(-1, key_ids.size)])
        blocks = [G]
        if m_prop is not None:
            blocks.append(-Gp)
        blocks.append(-point_load_operator(key_w, centres))

        def on_stations(pos):  # loads on the body only: no share in the fin roots
            w = np.zeros((centres.shape[0], pos.shape[0]))
            w[:k] = station_weights(pos, cut_st, grid)
            return point_load_operator(w, centres)

        if thrust_position is not None:
            thrust_position = np.asarray(thrust_position, dtype=float).reshape(3)
            blocks.append(-on_stations(thrust_position[None, :]))
        patterns = None
        if body_index is not None:
            patterns = BodyLoadPatterns.of(BodyStations.of(model, vehicle), vehicle)
            pos = patterns.positions
            # the patterns' own moments r × F: their [F; r × F] rows of the operator, once
            unit = point_load_rows(pos, patterns.patterns, np.zeros_like(patterns.patterns))
            blocks.append(-(unit @ on_stations(pos)))  # the 7 patterns' rows, once
        radius = np.asarray(vehicle.outer_radius(np.clip(stations, 0.0, vehicle.length)),
                            dtype=float)
        return cls(body, stations, cut_st, centres, tuple((n, r, ax) for n, _w, r, ax in fins),
                   tuple(int(i) for i in key_ids), key_pos,
                   thrust_position, body_index, patterns, m_prop is not None,
                   np.ascontiguousarray(np.concatenate(blocks, axis=0)), grid, radius,
                   *section_allowables(vehicle, stations))

    def matches(self, body, stations, key_nodes, thrust_position) -> bool:
        """Whether a flight of ``body`` (the same object) with these ``stations``, key nodes
        and thrust point can use this setup.

        Parameters
        ----------
        body : flexbody.body.FlexibleBody
            The reduced body (compared by identity).
        stations : array_like
            The cut stations [m].
        key_nodes : sequence of int
            The key node ids.
        thrust_position : array_like or None
            (3,) the thrust's point in B [m], or None.

        Returns
        -------
        bool
            True when all four match those it was built for (the model, vehicle and
            ``m_prop`` are not compared).
        """
        if body is not self.body or not np.array_equal(stations, self.stations):
            return False
        if tuple(int(i) for i in key_nodes) != self.key_nodes:
            return False
        if (thrust_position is None) != (self.thrust_position is None):
            return False
        return thrust_position is None or np.allclose(thrust_position, self.thrust_position)

    def inputs(self, x, burnt, key_loads, thrust_loads, amplitudes) -> np.ndarray:
        """Z (t, m), `G`'s rows: the motion vector ``x`` (t, 15 + 4n), b·x with the burnt
        fraction ``burnt`` (t,), the key nodes' [F; r × F + M] ``key_loads`` (t, 6c), the
        thrust's (t, 6) and the body patterns' ``amplitudes`` (t, 7) [N].

        Parameters
        ----------
        x : ndarray
            (t, 15 + 4n) the motion vector (`summation.CutLoads.motion_vector`).
        burnt : ndarray
            (t,) the burnt propellant fraction (unused without a propellant).
        key_loads : ndarray
            (t, 6c) the key nodes' loads as `cuts.point_load_rows` [N, N·m, B].
        thrust_loads : ndarray or None
            (t, 6) the thrust and jet-damping moment as `cuts.point_load_rows` (unused
            without a thrust point).
        amplitudes : ndarray or None
            (t, 7) the body patterns' amplitudes [N] (unused without patterns).

        Returns
        -------
        ndarray
            Z (t, m), so that Z @ ``G`` gives every cut's raw loads.
        """
        parts = [x]
        if self.propellant:
            parts.append(burnt[:, None] * x)
        parts.append(key_loads)
        if self.thrust_position is not None:
            parts.append(thrust_loads)
        if self.patterns is not None:
            parts.append(amplitudes)
        return np.concatenate(parts, axis=1)


def flight_loads(model, body, flight, *, stations, vehicle, m_prop=None,
                 simulator=None, guides=None, body_table=None,
                 exact_rates: bool = False, setup: LoadsSetup | None = None) -> FlightLoads:
    """The loads of ``flight`` (a `results.flight.Flight` with its key-node loads) on
    ``model`` (the FE model ``body`` was reduced from) at ``stations`` [m] (module
    docstring); ``m_prop`` the propellant's mass matrix on the model, ``vehicle`` the
    geometry (the outer radius), ``simulator`` a `dynamics.simulator.Simulator` of the flight's
    system (one is made otherwise), ``guides`` the rail guides' stations [m] (two or more:
    the loads on the rail, `rail_reactions`; else NaN there), ``body_table`` the body's
    aerodynamic table, whose axial-force parts spread its drag (`body.drag_shares`);
    ``exact_rates``: the accelerations from the right-hand side at every sample rather than
    from the dense output (module docstring); ``setup`` a `LoadsSetup` of the same
    arguments, computed once for many flights (built here otherwise).

    Parameters
    ----------
    model : fem.model.FEModel
        The FE model ``body`` was reduced from.
    body : flexbody.body.FlexibleBody
        The reduced body the flight was flown with.
    flight : results.flight.Flight
        The flight, flown with ``detail=True`` (its dataset has the key-node loads).
    stations : array_like
        (k,) the cut stations [m aft of the nose tip].
    vehicle : geometry.Vehicle
        The geometry (outer radius, body patterns, allowables).
    m_prop : scipy.sparse matrix, optional
        (n_dof, n_dof) the propellant's mass matrix on the model; None without one.
    simulator : dynamics.simulator.Simulator, optional
        A simulator of the flight's system; None makes one.
    guides : sequence of float, optional
        The rail guides' stations [m], forward first; with fewer than two (or None) the
        loads on the rail are NaN.
    body_table : aero.table.AeroTable, optional
        The body's aerodynamic table with the axial-force parts; None leaves the body's
        axial force at its key node.
    exact_rates : bool
        The accelerations from the right-hand side at every sample.
    setup : LoadsSetup, optional
        A setup to reuse when it `LoadsSetup.matches`; None (or no match) builds one.

    Returns
    -------
    FlightLoads
        The loads at the stations and fin roots over the flight's samples, the free-body
        residual and the allowables.

    Raises
    ------
    ValueError
        The flight's dataset has no key-node loads.
    """
    from ..dynamics.simulator import Simulator

    ds = flight.dataset
    if "key_node_force_n" not in ds:
        raise ValueError("flight_loads needs the flight's key-node loads: fly it with "
                         "detail=True")
    run = flight.run
    sys = run.system
    lay = sys.layout
    fv = sys.vehicle
    th = sys.thrust
    thrust_pos = None if th is None else th.position + th.offset
    stations = np.atleast_1d(np.asarray(stations, dtype=float))
    if setup is None or not setup.matches(body, stations, fv.key_nodes, thrust_pos):
        setup = LoadsSetup.build(model, body, vehicle, stations, key_nodes=fv.key_nodes,
                                 component_names=fv.component_names,
                                 thrust_position=thrust_pos, m_prop=m_prop)
    T, Y, ph = run.times, run.states, run.phases
    sim = simulator or Simulator(sys, run.options)
    sim.gusts[:, 2] = run.gust_starts  # the gusts' path origins as the flight had them
    Yd = _state_rates(run, sim, exact=exact_rates)
    R, Qt, v, w, q, qd, _s = lay.split(Y)
    vd, wd, qdd = Yd[:, lay.v], Yd[:, lay.omega], Yd[:, lay.qdot]
    a_o = vd + cross(w, v)
    C = quat_matrices(Qt / np.linalg.norm(Qt, axis=1, keepdims=True))  # B → I
    g = np.asarray(sys.atmosphere.gravity(ds["altitude_m"].values), dtype=float)
    g_b = -g[:, None] * C[:, 2, :]  # Cᵀ (0, 0, −g)
    motor = sys.motor
    burnt = np.zeros(T.size) if motor is None or sys.mass.propellant is None else \
        1.0 - motor.propellant_fraction(T)
    x = CutLoads.motion_vector(a_o, wd, w, qdd, qd, g_b)

    F_key = ds["key_node_force_n"].values
    M_key = ds["key_node_moment_nm"].values
    amps = None
    if setup.patterns is not None:  # the body's load where the air puts it (`loads.body`)
        ib = setup.body_index
        amps, F_b, M_b = setup.patterns.amplitudes(
            F_key[:, ib], M_key[:, ib], setup.key_positions[ib],
            None if body_table is None else drag_shares(body_table, ds["mach"].values))
        F_key, M_key = F_key.copy(), M_key.copy()
        F_key[:, ib], M_key[:, ib] = F_b, M_b
    key_loads = point_load_rows(setup.key_positions, np.nan_to_num(F_key), np.nan_to_num(M_key))
    thrust_loads = None
    if th is not None:
        Ft = ds["thrust_n"].values[:, None, None] * th.line[None, None, :]
        Mj = np.zeros_like(Ft)
        if motor.jet_damping:
            mdot = np.asarray(motor.mass_flow(T), dtype=float)
            cg = np.asarray(sys.mass.cg(1.0 - burnt, q), dtype=float)
            d = th.position[None, :] - cg
            Mj[:, 0, :] = -mdot[:, None] * cross(d, cross(w, d))
        thrust_loads = point_load_rows(thrust_pos[None, :], Ft, Mj)
    Z = setup.inputs(x, burnt, key_loads, thrust_loads, amps)
    raw = (Z @ setup.G).reshape(T.size, -1, 6)  # every cut's loads in one product
    k = setup.stations.size
    free = ph == FREE
    held = ~free
    if held.any():
        if guides is not None and len(guides) >= 2 and guides[0] != guides[-1]:
            # on the rail (and held before lift-off) the residual is the rail's reaction
            pos, F_r, M_r = rail_reactions(raw[held, k], guides, float(setup.cut_stations[-1]))
            raw[held, :k + 1] -= point_load_resultants(
                pos, F_r, M_r, station_weights(pos, setup.cut_stations, setup.grid),
                setup.centres[:k + 1])
        else:
            raw[held, :k + 1] = np.nan
    named = raw[:, :k]
    named[..., 0] *= -1.0  # `summation.loads_table` in place: axial tension positive
    residual = np.where(free[:, None], raw[:, k], np.nan)
    fin_root = np.full((T.size, len(setup.fins), 3), np.nan)
    for i, (_n, _r, (e_x, e_span, e_n)) in enumerate(setup.fins):
        fraw = -raw[:, k + 1 + i]  # the body's load on the fin: minus the fin's on the body
        fin_root[:, i, 0] = fraw[:, :3] @ e_n
        fin_root[:, i, 1] = fraw[:, 3:] @ e_x
        fin_root[:, i, 2] = fraw[:, 3:] @ e_span
    fin_root[held] = np.nan
    return FlightLoads(time=T, stations=stations, loads=named, radius=setup.radius,
                       fins=tuple(n for n, *_ in setup.fins), fin_root=fin_root,
                       residual=residual, phase=ph, allowable=setup.allowable, setup=setup,
                       allowable_mode=setup.allowable_mode)


def _state_rates(run, sim, *, exact: bool = False) -> np.ndarray:
    """ẏ at the flight's samples: the dense output's (``run.rates``) where it has them, and
    the right-hand side f(t, y) at the rest (every sample with ``exact``) — the compiled
    kernel's `rhs_many` in one call, or the numpy reference."""
    T, Y, ph = run.times, run.states, run.phases
    Yd = np.full_like(Y, np.nan) if exact or run.rates is None else np.array(run.rates)
    todo = np.flatnonzero(np.isnan(Yd).any(axis=1))
    if todo.size == 0:
        return Yd
    if sim.compiled:
        from ..dynamics import kernel

        out = np.empty((todo.size, Y.shape[1]))
        flag, bad = kernel.rhs_many(np.ascontiguousarray(T[todo], dtype=float),
                                    np.ascontiguousarray(Y[todo], dtype=float),
                                    np.ascontiguousarray(ph[todo], dtype=np.int64), sim.P, out)
        if flag != 0.0:
            run.system.aero_vehicle(float(T[todo[0]])).kernel_status(flag, bad)
        Yd[todo] = out
        return Yd
    fns = {}
    for k in todo:
        p = int(ph[k])
        if p not in fns:
            fns[p] = sim.f(p)
        Yd[k] = fns[p](float(T[k]), Y[k])
    return Yd


def rail_reactions(residual: np.ndarray, guides, aft: float):
    """The rail's loads on the vehicle while it holds it: ``residual`` (t, 6), the loads a
    cut behind the vehicle (at station ``aft``) would carry, which the rail's reactions
    cancel. The forward and aft guides (the first and last of ``guides`` [m], on the axis)
    take the lateral forces — two per plane, from the force and the moment about the cut —
    the aft guide the axial force (the pad before lift-off) and the roll torque. Returns
    (positions (2, 3), forces (t, 2, 3), moments (t, 2, 3)) in B.

    Parameters
    ----------
    residual : ndarray
        (t, 6) [F [N]; M [N·m]] at the cut behind the vehicle, about its centre, B axes.
    guides : sequence of float
        The guides' stations [m aft of the nose tip], forward first (two distinct ends).
    aft : float
        The station of that cut [m].

    Returns
    -------
    positions : ndarray
        (2, 3) the forward and aft guides on the axis in B [m].
    forces : ndarray
        (t, 2, 3) the rail's forces on the vehicle at the guides, B axes [N].
    moments : ndarray
        (t, 2, 3) the rail's moments at the guides, B axes [N·m] (roll, at the aft guide).
    """
    g1, g2 = float(guides[0]), float(guides[-1])
    pos = np.array([[-g1, 0.0, 0.0], [-g2, 0.0, 0.0]])
    d1, d2 = aft - g1, aft - g2  # the guides' arms ahead of the cut, along +x
    F = np.zeros((residual.shape[0], 2, 3))
    M = np.zeros_like(F)
    # the residual is what the rail must supply: R1 + R2 = F_res (y, z), and about the cut
    # (d_i e_x) × R_i = (0, −d_i R_iz, d_i R_iy) sums to M_res (y, z)
    A = np.array([[1.0, 1.0], [d1, d2]])
    ry = np.linalg.solve(A, np.stack([residual[:, 1], residual[:, 5]]))
    rz = np.linalg.solve(A, np.stack([residual[:, 2], -residual[:, 4]]))
    F[:, 0, 1], F[:, 1, 1] = ry
    F[:, 0, 2], F[:, 1, 2] = rz
    F[:, 1, 0] = residual[:, 0]
    M[:, 1, 0] = residual[:, 3]
    return pos, F, M


__all__ = ["DEFAULT_EVEN_CUTS", "FIN_ROOT_NAMES", "FlightLoads", "LoadsSetup", "default_stations",
           "flight_loads", "rail_reactions"]
