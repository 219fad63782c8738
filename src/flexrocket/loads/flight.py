"""A flight's structural loads (issue #29): the internal loads at the case's body stations and
at every fin root over the flight, by force summation (`summation`), with their envelopes.

The motion at each output sample comes from the flight's own right-hand side at the sampled
state (the compiled kernel, or the numpy reference): the B origin's acceleration a_O = v̇ + ω × v,
α = ω̇, q̈, with q̇ and ω from the state; gravity g(z) at the CG's altitude as the flight has it.
The external loads are the aerodynamic loads on the key nodes (the flight dataset's
``key_node_force_n`` and ``key_node_moment_nm``), the thrust along its line at the nozzle node
and the jet-damping moment there; the body's drag spread where its parts act
(`spread_body_drag`). On the rail (and held before lift-off) the rail's reactions
at the guides are what balances the rest (`rail_reactions`); without two guides those samples
are NaN.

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
from .cuts import point_load_resultants, station_weights, tributary
from .summation import LOAD_NAMES, CutLoads, internal_loads, loads_table, mass_fields

FIN_ROOT_NAMES = ("shear_n", "moment_nm", "torque_nm")
DEFAULT_EVEN_CUTS = 20


def default_stations(vehicle, n_even: int = DEFAULT_EVEN_CUTS) -> np.ndarray:
    """Every body section joint and ``n_even`` evenly spaced cuts inside the body [m]."""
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
    case gives none)."""

    time: np.ndarray
    stations: np.ndarray
    loads: np.ndarray
    radius: np.ndarray
    fins: tuple[str, ...]
    fin_root: np.ndarray
    residual: np.ndarray
    phase: np.ndarray
    allowable: np.ndarray | None = None

    @property
    def equivalent_axial(self) -> np.ndarray:
        """P_eq (t, k) [N], compression positive (module docstring)."""
        m_b = np.hypot(self.loads[..., 4], self.loads[..., 5])
        return -self.loads[..., 0] + 2.0 * m_b / self.radius[None, :]

    def envelope(self) -> dict:
        """Per load (`summation.LOAD_NAMES`, the resultant shear ``shear_n`` and bending
        moment ``bending_nm``, and ``equivalent_axial_n``), over the flight: its largest and
        smallest value at any station, with the station and the time."""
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
        """(max, min) over time of each load at each station: (k, 6) each."""
        return np.nanmax(self.loads, axis=0), np.nanmin(self.loads, axis=0)

    def critical(self) -> dict | None:
        """The largest equivalent axial load: {load, station_m, time_s, value}."""
        env = self.envelope().get("equivalent_axial_n")
        if env is None:
            return None
        return {"load": "equivalent_axial_n", "station_m": env["station_max_m"],
                "time_s": env["time_max_s"], "value": env["max"]}

    def margin(self) -> dict | None:
        """The smallest margin allowable / P_eq − 1 over the stations with an allowable and
        the times of compression: {min, station_m, time_s, allowable_n}, or None."""
        if self.allowable is None or not np.isfinite(self.allowable).any():
            return None
        p = self.equivalent_axial
        with np.errstate(all="ignore"):
            m = np.where(p > 0, self.allowable[None, :] / p - 1.0, np.inf)
        m = np.where(np.isfinite(self.allowable)[None, :] & np.isfinite(p), m, np.inf)
        k = np.unravel_index(np.argmin(m), m.shape)
        if not np.isfinite(m[k]):
            return None
        return {"min": float(m[k]), "station_m": float(self.stations[k[1]]),
                "time_s": float(self.time[k[0]]), "allowable_n": float(self.allowable[k[1]])}

    def fin_root_peaks(self) -> dict:
        """Per fin, the largest magnitude of each root load over the flight."""
        out = {}
        for i, fin in enumerate(self.fins):
            v = self.fin_root[:, i, :]
            out[fin] = {name: float(np.nanmax(np.abs(v[:, j]))) if np.isfinite(v[:, j]).any()
                        else None for j, name in enumerate(FIN_ROOT_NAMES)}
        return out

    def summary(self) -> dict:
        """The ``flexrocket loads --json`` keys (issue #29)."""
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

    def to_dataset(self):
        """An xarray Dataset: the loads over (time, station) and the fin-root loads over
        (time, fin)."""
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


def flight_loads(model, body, flight, *, stations, vehicle, m_prop=None,
                 simulator=None, guides=None, body_table=None) -> FlightLoads:
    """The loads of ``flight`` (a `results.flight.Flight` with its key-node loads) on
    ``model`` (the FE model ``body`` was reduced from) at ``stations`` [m] (module
    docstring); ``m_prop`` the propellant's mass matrix on the model, ``vehicle`` the
    geometry (the outer radius), ``simulator`` a `dynamics.flight.Simulator` of the flight's
    system (one is made otherwise), ``guides`` the rail guides' stations [m] (two or more:
    the loads on the rail, `rail_reactions`; else NaN there), ``body_table`` the body's
    aerodynamic table, whose axial-force parts spread its drag (`spread_body_drag`)."""
    from ..dynamics.flight import Simulator
    from ..flexbody.reduce import shape_matrix

    ds = flight.dataset
    if "key_node_force_n" not in ds:
        raise ValueError("flight_loads needs the flight's key-node loads: fly it with "
                         "detail=True")
    run = flight.run
    sys = run.system
    lay = sys.layout
    T, Y, ph = run.times, run.states, run.phases
    sim = simulator or Simulator(sys, run.options)
    sim.gusts[:, 2] = run.gust_starts  # the gusts' path origins as the flight had them
    Yd = np.empty_like(Y)
    if sim.compiled:  # every sample in one call (`dynamics.kernel.rhs_many`)
        from ..dynamics import kernel

        flag, bad = kernel.rhs_many(np.ascontiguousarray(T, dtype=float),
                                    np.ascontiguousarray(Y, dtype=float),
                                    np.ascontiguousarray(ph, dtype=np.int64), sim.P, Yd)
        if flag != 0.0:
            sys.aero_vehicle(float(T[0]))._kernel_status(flag, bad)
    else:
        fns = {}
        for k in range(T.size):
            p = int(ph[k])
            if p not in fns:
                fns[p] = sim.f(p)
            Yd[k] = fns[p](float(T[k]), Y[k])
    R, Qt, v, w, q, qd, _s = lay.split(Y)
    vd, wd, qdd = Yd[:, lay.v], Yd[:, lay.omega], Yd[:, lay.qdot]
    a_o = vd + cross(w, v)
    C = quat_matrices(Qt / np.linalg.norm(Qt, axis=1, keepdims=True))  # B → I
    g = sys.atmosphere.gravity(ds["altitude_m"].values)
    g_b = np.einsum("kji,kj->ki", C, np.column_stack([np.zeros(T.size), np.zeros(T.size),
                                                       -np.asarray(g, dtype=float)]))
    motor = sys.motor
    burnt = np.zeros(T.size) if motor is None or sys.mass.propellant is None else \
        1.0 - motor.propellant_fraction(T)
    motion = dict(burnt=burnt, a_origin=a_o, alpha=wd, omega=w, q_dd=qdd, q_d=qd, g_b=g_b)

    Phi = shape_matrix(body, model) if body.n_q else np.zeros((model.n_dof, 0))
    grid = -model.coords[:, 0]
    stations = np.atleast_1d(np.asarray(stations, dtype=float))
    behind = float(grid.max()) + 1.0  # a cut behind everything: the free-body residual
    all_st = np.append(stations, behind)
    mass = mass_fields(model.M, model.coords, model.dof_node_index, model.dofs[:, 1], Phi,
                       M_prop=m_prop)  # shared by the station cuts and the fin roots
    cuts = CutLoads.build(model.M, model.coords, model.dof_node_index, model.dofs[:, 1], Phi,
                          all_st, mass=mass)
    fv = sys.vehicle
    key_rows = body.node_index(np.asarray(fv.key_nodes))
    key_pos = body.coords[key_rows]
    F_key = ds["key_node_force_n"].values
    M_key = ds["key_node_moment_nm"].values
    names = list(fv.component_names)
    if body_table is not None and "body" in names:
        F_key = F_key.copy()
        pos, F_spread = spread_body_drag(model, vehicle, body_table, ds["mach"].values,
                                         F_key[:, names.index("body"), 0])
        if pos is not None:
            F_key[:, names.index("body"), 0] -= F_spread[:, :, 0].sum(axis=1)
            point_extra = [(pos, F_spread, np.zeros_like(F_spread),
                            station_weights(pos, all_st, grid))]
        else:
            point_extra = []
    else:
        point_extra = []
    point = [(key_pos, F_key, M_key, station_weights(key_pos, all_st, grid)), *point_extra]
    if sys.thrust is not None:
        th = sys.thrust
        pos = (th.position + th.offset)[None, :]
        thrust = ds["thrust_n"].values
        Ft = thrust[:, None, None] * th.line[None, None, :]
        Mj = np.zeros_like(Ft)
        mdot = np.asarray(motor.mass_flow(T), dtype=float)
        if motor.jet_damping:
            cg = np.asarray(sys.mass.cg(1.0 - burnt, q), dtype=float)
            d = th.position[None, :] - cg
            Mj[:, 0, :] = -mdot[:, None] * cross(d, cross(w, d))
        point.append((pos, Ft, Mj, station_weights(pos, all_st, grid)))
    raw = internal_loads(cuts, motion, point)
    free = ph == FREE
    held = ~free
    if held.any():
        if guides is not None and len(guides) >= 2 and guides[0] != guides[-1]:
            # on the rail (and held before lift-off) the residual is the rail's reaction
            pos, F_r, M_r = rail_reactions(raw[held, -1], guides, float(all_st[-1]))
            react = np.zeros((T.size, 2, 3))
            react_m = np.zeros((T.size, 2, 3))
            react[held], react_m[held] = F_r, M_r
            raw = raw - point_load_resultants(pos, react, react_m,
                                              station_weights(pos, all_st, grid),
                                              cuts.centres)
        else:
            raw[held] = np.nan
    named = loads_table(raw[:, :-1])
    residual = np.where(free[:, None], raw[:, -1], np.nan)

    fins = _fin_parts(model)
    fin_root = np.full((T.size, len(fins), 3), np.nan)
    if fins:
        weights = np.stack([w_ for _n, w_, _r, _a in fins])
        centres = np.stack([r_ for _n, _w, r_, _a in fins])
        fcuts = CutLoads.build(model.M, model.coords, model.dof_node_index, model.dofs[:, 1],
                               Phi, np.zeros(len(fins)), weights=weights, centres=centres,
                               mass=mass)
        key_ids = np.asarray(fv.key_nodes)
        member = np.stack([np.isin(key_ids, model.groups[n]).astype(float)
                           for n, _w, _r, _a in fins])
        fraw = internal_loads(fcuts, motion, [(key_pos, F_key, M_key, member)])
        fraw = -fraw  # the body's load on the fin: minus the fin's on the body
        for i, (_n, _w, _r, (e_x, e_span, e_n)) in enumerate(fins):
            fin_root[:, i, 0] = fraw[:, i, :3] @ e_n
            fin_root[:, i, 1] = fraw[:, i, 3:] @ e_x
            fin_root[:, i, 2] = fraw[:, i, 3:] @ e_span
        fin_root[~free] = np.nan
    radius = np.asarray(vehicle.outer_radius(np.clip(stations, 0.0, vehicle.length)),
                        dtype=float)
    return FlightLoads(time=T, stations=stations, loads=named, radius=radius,
                       fins=tuple(n for n, *_ in fins), fin_root=fin_root, residual=residual,
                       phase=ph, allowable=section_allowables(vehicle, stations))


def spread_body_drag(model, vehicle, body_table, mach: np.ndarray, axial: np.ndarray):
    """The body component's axial force ``axial`` (t,) [N, B x] — which the flight applies
    at its key node — spread where its parts act, by the shares of the body table's
    ``ca_friction``, ``ca_nose`` and ``ca_base`` in its ``ca`` at each sample's ``mach``:
    the skin friction over the body nodes by their wetted area (outer radius × tributary
    length), the nose's pressure drag over the nose's nodes by the growth of the frontal
    area (d(r²)/ds), the base drag on the aft-most body node; the rest (steps, boat tail,
    protuberances) stays at the key node. Along the axis, so the total force and moment are
    unchanged. Returns (positions (p, 3), forces (t, p, 3)), or (None, None) for a table
    without those parts (DATCOM, CSV)."""
    c = body_table.coefficients
    if not all(k in c for k in ("ca", "ca_friction", "ca_nose", "ca_base")):
        return None, None
    m = np.asarray(body_table.mach, dtype=float)

    def share(key):
        with np.errstate(all="ignore"):
            ratio = np.asarray(c[key], dtype=float).reshape(m.size, -1)[:, 0] / np.asarray(
                c["ca"], dtype=float).reshape(m.size, -1)[:, 0]
        return np.interp(mach, m, np.nan_to_num(ratio))

    rows = model.node_rows(model.groups.get("body", model.node_ids))
    pts = model.coords[rows]
    order = np.argsort(-pts[:, 0])
    rows, pts = rows[order], pts[order]
    s = -pts[:, 0]
    u, lo, hi = tributary(s)
    at = np.searchsorted(u, s)  # nodes at one station (a solid model's) share its interval
    lo, hi = lo[at], hi[at]
    r = np.asarray(vehicle.outer_radius(np.clip(s, 0.0, vehicle.length)), dtype=float)
    wet = r * (hi - lo)
    nose = next(seg for seg in vehicle.segments() if seg.kind == "nose")
    r_lo = np.asarray(vehicle.outer_radius(np.clip(lo, 0.0, nose.s1)), dtype=float)
    r_hi = np.asarray(vehicle.outer_radius(np.clip(hi, 0.0, nose.s1)), dtype=float)
    frontal = np.where(s <= nose.s1 + 1e-9, np.maximum(r_hi**2 - r_lo**2, 0.0), 0.0)
    base = np.zeros(s.size)
    base[-1] = 1.0
    shapes = []
    for weights in (wet, frontal, base):
        total = weights.sum()
        shapes.append(weights / total if total > 0 else weights)
    fr, no, ba = share("ca_friction"), share("ca_nose"), share("ca_base")
    dist = fr[:, None] * shapes[0] + no[:, None] * shapes[1] + ba[:, None] * shapes[2]
    F = np.zeros((mach.size, s.size, 3))
    F[:, :, 0] = np.nan_to_num(axial)[:, None] * dist
    return pts, F


def rail_reactions(residual: np.ndarray, guides, aft: float):
    """The rail's loads on the vehicle while it holds it: ``residual`` (t, 6), the loads a
    cut behind the vehicle (at station ``aft``) would carry, which the rail's reactions
    cancel. The forward and aft guides (the first and last of ``guides`` [m], on the axis)
    take the lateral forces — two per plane, from the force and the moment about the cut —
    the aft guide the axial force (the pad before lift-off) and the roll torque. Returns
    (positions (2, 3), forces (t, 2, 3), moments (t, 2, 3)) in B."""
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


def section_allowables(vehicle, stations: np.ndarray) -> np.ndarray:
    """The ``allowable_axial`` [N] of the body section at each station (NaN for none, the
    nose and the boat tail)."""
    allow = {b.name: b.allowable_axial for b in vehicle.body}
    out = np.full(np.size(stations), np.nan)
    for seg in vehicle.segments():
        a = allow.get(seg.name) if seg.kind in ("body", "transition") else None
        if a is not None:
            out[(stations >= seg.s0) & (stations <= seg.s1)] = a
    return out


__all__ = ["DEFAULT_EVEN_CUTS", "FIN_ROOT_NAMES", "FlightLoads", "default_stations",
           "flight_loads", "rail_reactions", "section_allowables", "spread_body_drag"]
