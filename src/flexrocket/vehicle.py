"""`FlightVehicle`: the reduced flexible body with its aerodynamic components on key nodes.

The link of paper §3.1.3: each component (the body, every fin) is tied to a key node of the
structure. At each instant the key node's motion relative to the air — rigid motion, elastic
motion from q̇, wind — in its deformed frame gives the component's local flow; the component's
loads act at the key node and return to the equations of motion as

    F = Σ F_k,   G = Σ (x_k + u_k) × F_k + M_k,   f = Σ Φ_kᵀ [F_k; M_k]

(B axes; x_k + u_k the deformed key-node position, Φ_k its 6 × n shape rows). Key nodes are
chosen by id, or automatically: the body node nearest the body's centre of pressure, and on
each fin the node nearest that panel's centre of pressure. Gravity enters as F = m g_B,
G = c_total × g_B, f = Pᵀ g_B (exact for the consistent mass).

Each fin also has a root node: the body node nearest the middle of its root chord (by id as
``fin-N-root``). The fin's flow is split into what the body section at its root gives it —
the root node's motion carried rigidly to the key node, Φ_R→K = [u_R + θ_R × (x_K − x_R); θ_R]
— and the fin's own deflection relative to that, which carries the deflection interference
factors instead of the angle-of-attack ones (`aero.interference`): the flow kinematics are

    u_flow = u_R→K + r(M) (u_K − u_R→K),  r = (k_W(B) + k_B(W)) / (K_W(B) + K_B(W)),

the table's ``deflection_ratio`` (1 when absent: no distinction), at the key node's Mach.
The loads still act at the key node; Mach and q̄ are the key node's.

One state (v, ω, wind (3,), q, q̇ (n,), scalar ρ and a) goes to the compiled kernel of
`aero.kernels` when numba is installed (the ``fast`` extra) and ``FLEXROCKET_NO_JIT`` is unset;
batches, and every call without numba, take the vectorized numpy path, the reference.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from .aero import kernels as _kernels
from .aero.components import AeroComponent, ComponentSet, fin_normal, fin_span_direction
from .aero.table import AeroTable
from .errors import ConfigError
from .flexbody.body import FlexibleBody
from .geometry import Vehicle
from .jit import HAVE_NUMBA
from .vecmath import cross

_F8 = np.dtype(np.float64)


def _kernel_state(v, omega, q, qdot, wind_b, density, speed_of_sound):
    """The arguments as one kernel state — five 1-D float64 arrays and two floats — or None
    when they are not one state (a batch, or not numeric): the numpy path takes those."""
    if not (type(v) is np.ndarray and v.ndim == 1 and v.dtype is _F8
            and type(omega) is np.ndarray and omega.ndim == 1 and omega.dtype is _F8
            and type(q) is np.ndarray and q.ndim == 1 and q.dtype is _F8
            and type(qdot) is np.ndarray and qdot.ndim == 1 and qdot.dtype is _F8
            and type(wind_b) is np.ndarray and wind_b.ndim == 1 and wind_b.dtype is _F8):
        args = (v, omega, q, qdot, wind_b)
        if any(np.iscomplexobj(x) for x in args):
            return None
        try:  # lists, other real dtypes: convert, still one state?
            v, omega, q, qdot, wind_b = (np.ascontiguousarray(x, dtype=float) for x in args)
        except (TypeError, ValueError):
            return None
        if not v.ndim == omega.ndim == q.ndim == qdot.ndim == wind_b.ndim == 1:
            return None
    if not isinstance(density, float):
        if np.ndim(density) != 0 or np.iscomplexobj(density):
            return None
        density = float(density)
    if not isinstance(speed_of_sound, float):
        if np.ndim(speed_of_sound) != 0 or np.iscomplexobj(speed_of_sound):
            return None
        speed_of_sound = float(speed_of_sound)
    return v, omega, q, qdot, wind_b, density, speed_of_sound


def _nearest(body: FlexibleBody, nodes: np.ndarray, target: np.ndarray) -> int:
    rows = body.node_index(nodes)
    d = np.linalg.norm(body.coords[rows] - target, axis=1)
    return int(nodes[int(np.argmin(d))])


@dataclass(frozen=True)
class FlightVehicle:
    """A `FlexibleBody` with aerodynamic components on key nodes (see the module docstring).

    ``key_nodes``: node id of each component, in the order of ``components.components``;
    ``root_nodes``: each component's root node id (module docstring), −1 for none (the body);
    empty for none at all.
    """

    body: FlexibleBody
    components: ComponentSet
    key_nodes: tuple[int, ...]
    root_nodes: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        rows = self.body.node_index(self.key_nodes)
        shapes = self.body.node_shapes[rows]  # (k, 6, n)
        k, n = shapes.shape[0], shapes.shape[2]
        roots = tuple(int(r) for r in self.root_nodes) or (-1,) * k
        if len(roots) != k:
            raise ConfigError(f"{len(roots)} root nodes for {k} aerodynamic components")
        object.__setattr__(self, "root_nodes", roots)
        key_pos = self.body.coords[rows]
        # The root section's motion carried rigidly to the key node (a copy of the key node's
        # own rows where there is no root: the blend is then the identity).
        rigid = shapes.copy()
        for c, node in enumerate(roots):
            if node >= 0:
                r = int(self.body.node_index([node])[0])
                S = self.body.node_shapes[r]
                arm = key_pos[c] - self.body.coords[r]
                rigid[c, :3] = S[:3] + np.cross(S[3:].T, arm).T
                rigid[c, 3:] = S[3:]
        object.__setattr__(self, "_has_root", any(node >= 0 for node in roots))
        object.__setattr__(self, "_key_shapes", shapes)
        object.__setattr__(self, "_key_pos", key_pos)
        # Flattened layouts: u = q @ S6ᵀ for all key nodes at once; f = F @ St + M @ Sr.
        object.__setattr__(self, "_S6T", np.ascontiguousarray(shapes.reshape(k * 6, n).T))
        object.__setattr__(self, "_R6T", np.ascontiguousarray(rigid.reshape(k * 6, n).T))
        object.__setattr__(self, "_St", np.ascontiguousarray(shapes[:, :3].reshape(k * 3, n)))
        object.__setattr__(self, "_Sr", np.ascontiguousarray(shapes[:, 3:].reshape(k * 3, n)))
        # Static arguments of the compiled single-state kernel (only with numba).
        if HAVE_NUMBA:
            c = self.components
            object.__setattr__(self, "kernel_args", _kernels.pack(
                c.resampled, key_pos, np.concatenate([shapes, rigid], axis=1), c.reference_area,
                c.reference_length, np.array([node >= 0 for node in roots], dtype=float)))

    @property
    def component_names(self) -> list[str]:
        return [c.name for c in self.components.components]

    def key_node_motion(self, v, omega, q, qdot, *, rigid_root: bool = False):
        """Key-node positions, velocities, rotations and angular velocities in B.

        Inputs may carry a leading batch axis: v, ω (..., 3), q, q̇ (..., n). Returns arrays
        (..., k, 3). ``rigid_root``: the motion the fins' root sections carry rigidly to their
        key nodes instead (module docstring; the key node's own for the others).

        Parameters
        ----------
        v : array_like
            Velocity of the B origin [m/s] in B, (..., 3).
        omega : array_like
            Angular velocity ω [rad/s] in B, (..., 3).
        q, qdot : array_like
            Elastic coordinates and their rates, (..., n).
        rigid_root : bool
            The root sections' rigid motion at the key nodes instead of the key nodes' own.

        Returns
        -------
        pos : ndarray
            Deformed key-node positions x_k + u_k [m], (..., k, 3).
        vel : ndarray
            Their velocities [m/s] (rigid motion plus elastic rate), (..., k, 3).
        theta : ndarray
            Their elastic rotations [rad], (..., k, 3).
        omega_k : ndarray
            Their angular velocities ω + θ̇ [rad/s], (..., k, 3).
        """
        k = len(self.key_nodes)
        lead = np.shape(q)[:-1]
        S = self._R6T if rigid_root else self._S6T
        u = (np.asarray(q, dtype=float) @ S).reshape(*lead, k, 6)
        ud = (np.asarray(qdot, dtype=float) @ S).reshape(*lead, k, 6)
        pos = self._key_pos + u[..., :3]
        om = np.asarray(omega, dtype=float)[..., None, :]
        vel = np.asarray(v, dtype=float)[..., None, :] + cross(om, pos) + ud[..., :3]
        return pos, vel, u[..., 3:], om + ud[..., 3:]

    def aero_loads(self, v, omega, q, qdot, wind_b, density, speed_of_sound):
        """Per-component force [N] and moment [N·m] at the key nodes and the deformed key-node
        positions [m], B axes: (F, M, pos), each (..., k, 3).

        v [m/s], ω [rad/s], wind_b [m/s] (..., 3) in B; q, q̇ (..., n); density [kg/m³] and
        speed_of_sound [m/s] broadcast over the leading axes.

        Parameters
        ----------
        v : array_like
            Velocity of the B origin [m/s] in B, (..., 3).
        omega : array_like
            Angular velocity ω [rad/s] in B, (..., 3).
        q, qdot : array_like
            Elastic coordinates and their rates, (..., n).
        wind_b : array_like
            Wind velocity [m/s] in B, (..., 3).
        density : float or array_like
            Air density ρ [kg/m³].
        speed_of_sound : float or array_like
            Speed of sound a [m/s].

        Returns
        -------
        F : ndarray
            Force on each component [N], (..., k, 3).
        M : ndarray
            Moment on each component at its key node [N·m], (..., k, 3).
        pos : ndarray
            Deformed key-node positions [m], (..., k, 3).
        """
        if _kernels.ENABLED:
            state = _kernel_state(v, omega, q, qdot, wind_b, density, speed_of_sound)
            if state is not None:
                out, status = _kernels.component_loads(*state, *self.kernel_args)
                if status[0] != _kernels.BAD_SHAPE:
                    self.kernel_status(status[0], status[1])
                    return out[0], out[1], out[2]
        return self.aero_loads_numpy(v, omega, q, qdot, wind_b, density, speed_of_sound)

    def kernel_status(self, flag: float, value: float) -> None:
        """Raise or warn, as the numpy path does, for a kernel's out-of-range flag.

        Parameters
        ----------
        flag : float
            The kernel's status flag (`aero.kernels`: ``BAD_MACH``, ``BAD_ALPHA``; any other
            does nothing).
        value : float
            The offending Mach number or angle of attack [rad].
        """
        if flag == _kernels.BAD_MACH:
            self.components.out_of_range(value, stacklevel=3)
        elif flag == _kernels.BAD_ALPHA:
            nl = next(b for b in self.components.resampled["nl"] if b.alpha_max < value)
            self.components.alpha_out_of_range(nl, value, stacklevel=3)

    def aero_loads_numpy(self, v, omega, q, qdot, wind_b, density, speed_of_sound):
        """`aero_loads` vectorized with numpy over any leading batch axes (the reference).

        Parameters
        ----------
        v : array_like
            Velocity of the B origin [m/s] in B, (..., 3).
        omega : array_like
            Angular velocity ω [rad/s] in B, (..., 3).
        q, qdot : array_like
            Elastic coordinates and their rates, (..., n).
        wind_b : array_like
            Wind velocity [m/s] in B, (..., 3).
        density : float or array_like
            Air density ρ [kg/m³], broadcast over the leading axes.
        speed_of_sound : float or array_like
            Speed of sound a [m/s], broadcast over the leading axes.

        Returns
        -------
        F : ndarray
            Force on each component [N], (..., k, 3), B axes.
        M : ndarray
            Moment on each component at its key node [N·m], (..., k, 3).
        pos : ndarray
            Deformed key-node positions [m], (..., k, 3).
        """
        pos, vel, theta, om = self.key_node_motion(v, omega, q, qdot)
        wind = np.asarray(wind_b, dtype=float)[..., None, :]
        v_air = wind - vel
        v_flow = None
        if self._has_root:
            # The flow kinematics: the root's rigid motion plus r × the fin's own deflection,
            # r at the key node's Mach (module docstring).
            _, vel_r, theta_r, om_r = self.key_node_motion(v, omega, q, qdot, rigid_root=True)
            speed = np.sqrt(np.einsum("...k,...k->...", v_air, v_air))
            r = self.components.deflection_ratio(speed / np.asarray(speed_of_sound,
                                                                    dtype=float)[..., None])
            r = r[..., None]
            v_flow = wind - (vel_r + r * (vel - vel_r))
            theta = theta_r + r * (theta - theta_r)
            om = om_r + r * (om - om_r)
        g = self.components.resampled
        # Deformed axes: both rotated by the (flow's) elastic rotation θ (first order).
        both = cross(theta[..., None, :], g["axis_normal"])  # (..., k, 2, 3)
        axis = g["axis"] + both[..., 0, :]
        normal = g["normal"] + both[..., 1, :]
        F, M = self.components.loads(v_air, om, density, speed_of_sound, axis=axis,
                                     normal=normal, v_flow=v_flow)
        return F, M, pos

    def generalized_aero_forces(self, v, omega, q, qdot, wind_b, density, speed_of_sound):
        """(F [N] (..., 3), G [N·m] (..., 3), f (..., n)) of the aerodynamic loads, B axes,
        G about the B origin; arguments as for `aero_loads`. One state runs compiled when
        numba is available (see the module docstring), identical to the numpy path.

        Parameters
        ----------
        v : array_like
            Velocity of the B origin [m/s] in B, (..., 3).
        omega : array_like
            Angular velocity ω [rad/s] in B, (..., 3).
        q, qdot : array_like
            Elastic coordinates and their rates, (..., n).
        wind_b : array_like
            Wind velocity [m/s] in B, (..., 3).
        density : float or array_like
            Air density ρ [kg/m³].
        speed_of_sound : float or array_like
            Speed of sound a [m/s].

        Returns
        -------
        F : ndarray
            Total aerodynamic force [N], (..., 3).
        G : ndarray
            Total moment about the B origin [N·m], (..., 3).
        f : ndarray
            Generalized elastic forces Σ Φ_kᵀ [F_k; M_k], (..., n).
        """
        if _kernels.ENABLED:
            state = _kernel_state(v, omega, q, qdot, wind_b, density, speed_of_sound)
            if state is not None:
                out = _kernels.generalized_forces(*state, *self.kernel_args)
                flag = out[-2]  # status slots: flag, first out-of-range Mach or α
                if flag != _kernels.BAD_SHAPE:
                    if flag != _kernels.OK:
                        self.kernel_status(flag, out[-1])
                    return out[:3], out[3:6], out[6:-2]
                # BAD_SHAPE: the numpy path raises its own error
        Fk, Mk, pos = self.aero_loads_numpy(v, omega, q, qdot, wind_b, density,
                                             speed_of_sound)
        lead = Fk.shape[:-2]
        k = len(self.key_nodes)
        F = Fk.sum(axis=-2)
        G = (cross(pos, Fk) + Mk).sum(axis=-2)
        f = Fk.reshape(*lead, 3 * k) @ self._St + Mk.reshape(*lead, 3 * k) @ self._Sr
        return F, G, f

    def gravity_forces(self, q, gravity_b):
        """(F, G, f) of gravity g_B [m/s², B axes]: m g, c_total × g, Pᵀ g.

        Parameters
        ----------
        q : array_like
            Elastic coordinates (n,) (the first moment c_total = c + P q).
        gravity_b : array_like
            Gravity's acceleration g_B [m/s²] in B, (3,).

        Returns
        -------
        F : ndarray
            Weight m g_B [N], (3,).
        G : ndarray
            Its moment about the B origin [N·m], (3,).
        f : ndarray
            Generalized elastic forces Pᵀ g_B, (n,).
        """
        g = np.asarray(gravity_b, dtype=float)
        b = self.body
        ct = b.c + np.asarray(q) @ b.P.T
        return b.mass * g, cross(ct, g), g @ b.P


def build_flight_vehicle(
    body: FlexibleBody,
    vehicle: Vehicle,
    body_table: AeroTable,
    fin_tables: Sequence[AeroTable],
    *,
    key_nodes: Mapping[str, int] | None = None,
    reference_area: float | None = None,
    reference_length: float | None = None,
    root_nodes: bool = True,
    mach_window: tuple[float, float] | None = None,
) -> FlightVehicle:
    """Components for the body and every fin of ``vehicle`` (geometry gives the fins' roll
    angles; ``body`` the structure, with groups ``body`` and ``fin-1`` … in fin order).

    ``fin_tables``: one single-panel table per fin set. ``key_nodes``: component name →
    node id to override the automatic choice (names ``body``, ``fin-1`` …, and the fins'
    root nodes ``fin-1-root`` …). ``root_nodes=False`` leaves the fins without root nodes
    (every fin motion then carries the angle-of-attack factors).

    The automatic key nodes: the body node nearest the body's centre of pressure, each fin's
    node nearest its panel's (both at the tables' first Mach).

    Parameters
    ----------
    body : flexbody.body.FlexibleBody
        The reduced structure.
    vehicle : geometry.Vehicle
        The parametric vehicle (fin positions, roll angles, root radii).
    body_table : aero.table.AeroTable
        The body-alone table (its ``cp`` [m aft of the nose tip] places the key node).
    fin_tables : sequence of aero.table.AeroTable
        One single-panel table per fin set.
    key_nodes : mapping of str to int, optional
        Component name → node id overriding the automatic choice.
    reference_area : float, optional
        Reference area [m²] (default the body table's).
    reference_length : float, optional
        Reference length [m] (default the body table's).
    root_nodes : bool
        Choose each fin's root node (the body node nearest its root mid-chord) when
        ``key_nodes`` names none; False leaves those fins without one.
    mach_window : (float, float), optional
        Resample the coefficients for the kernels over this Mach range only (a job at one
        Mach; `aero.components.ComponentSet`); outside it the tables' out-of-range policy
        applies. None: the tables' whole common range.

    Returns
    -------
    FlightVehicle
        The body component then one component per fin (``fin-1`` …, in fin order) on their
        key nodes.

    Raises
    ------
    ConfigError
        For a count of fin tables other than the fin sets', a fin without its group and no
        key node given, or key nodes naming unknown components.
    """
    key_nodes = dict(key_nodes or {})
    s_ref = reference_area or body_table.reference_area
    l_ref = reference_length or body_table.reference_length
    if len(fin_tables) != len(vehicle.fins):
        raise ConfigError(f"{len(fin_tables)} fin tables for {len(vehicle.fins)} fin sets")
    groups = body.groups
    body_nodes = groups.get("body", body.node_ids)
    comps: list[AeroComponent] = []
    keys: list[int] = []
    roots: list[int] = [-1]
    axis = np.array([1.0, 0.0, 0.0])
    m0 = body_table.mach[0]
    cp_body = float(body_table("cp", m0))
    key = key_nodes.pop("body", None)
    if key is None:
        key = _nearest(body, body_nodes, np.array([-cp_body, 0.0, 0.0]))
    keys.append(int(key))
    comps.append(AeroComponent("body", "body", body_table, axis,
                               body.coords[body.node_index([key])[0]]))
    fin_no = 0
    for fs, table in zip(vehicle.fins, fin_tables, strict=True):
        r_root = vehicle.body_radius_at(fs.position + 0.5 * fs.root_chord)
        cp_st = float(table("cp", table.mach[0]))
        cp_span = float(table("cp_span", table.mach[0])) if table.has("cp_span") else (
            fs.span / 3)
        for phi in fs.roll_angles():
            fin_no += 1
            name = f"fin-{fin_no}"
            e_s = fin_span_direction(phi)
            key = key_nodes.pop(name, None)
            if key is None:
                if name not in groups:
                    raise ConfigError(
                        f"the structure has no group {name!r} for the fin's key node; give "
                        "its key node id explicitly"
                    )
                target = np.array([-cp_st, 0.0, 0.0]) + (r_root + cp_span) * e_s
                key = _nearest(body, groups[name], target)
            kpos = body.coords[body.node_index([key])[0]]
            offset = e_s * ((r_root + cp_span) - kpos @ e_s)
            keys.append(int(key))
            root = key_nodes.pop(f"{name}-root", None)
            if root is None and root_nodes:
                mid = np.array([-(fs.position + 0.5 * fs.root_chord), 0.0, 0.0]) + r_root * e_s
                root = _nearest(body, body_nodes, mid)
            roots.append(-1 if root is None else int(root))
            comps.append(AeroComponent(name, "fin", table, axis, kpos, normal=fin_normal(phi),
                                       cp_offset=offset))
    if key_nodes:
        raise ConfigError(f"key nodes given for unknown components: {sorted(key_nodes)}")
    return FlightVehicle(body=body, components=ComponentSet(tuple(comps), s_ref, l_ref,
                                                            mach_window=mach_window),
                         key_nodes=tuple(keys), root_nodes=tuple(roots))


def drag_applied(table: AeroTable, drag: AeroTable, *, kind: str,
                 power_on: bool = False) -> AeroTable:
    """``table`` with the axial force of a drag table: a ``body`` (or whole-vehicle) table's
    C_A becomes the drag table's (``ca``, or ``ca_on`` with ``power_on`` when it has one,
    scaled to ``table``'s reference area), a ``fin`` table's zero, so that the vehicle's C_A
    at α = 0 is the drag table's. The table is restricted to the Mach range it shares with
    the drag table.

    Parameters
    ----------
    table : aero.table.AeroTable
        The component's (or whole vehicle's) table.
    drag : aero.table.AeroTable
        The case's drag table (``ca``, optionally ``ca_on``).
    kind : str
        ``body`` for a table that takes the drag (the body, the whole vehicle); any other
        (``fin``) gets C_A = 0.
    power_on : bool
        Use the drag table's ``ca_on`` (when it has one).

    Returns
    -------
    aero.table.AeroTable
        The table on the union of both Mach grids inside their common range, its other
        coefficients interpolated there.

    Raises
    ------
    ConfigError
        When the Mach ranges do not overlap.
    """
    key = "ca_on" if power_on and drag.has("ca_on") else "ca"
    t = table
    lo, hi = max(t.mach[0], drag.mach[0]), min(t.mach[-1], drag.mach[-1])
    if not hi > lo:
        raise ConfigError(f"aero.drag: its Mach range [{drag.mach[0]:g}, {drag.mach[-1]:g}] "
                          f"does not overlap {t.name or kind!r}'s [{t.mach[0]:g}, "
                          f"{t.mach[-1]:g}]")
    grid = np.unique(np.concatenate([t.mach[(t.mach >= lo) & (t.mach <= hi)],
                                     drag.mach[(drag.mach >= lo) & (drag.mach <= hi)]]))
    coefs = {}
    for name, arr in t.coefficients.items():
        if arr.ndim == 1:
            coefs[name] = t(name, grid)
        else:
            mm, aa = np.meshgrid(grid, t.alpha, indexing="ij")
            coefs[name] = t(name, mm, aa)
    ca = drag(key, grid) * (drag.reference_area / t.reference_area)
    coefs["ca"] = ca if kind == "body" else np.zeros_like(grid)
    return replace(t, mach=grid, coefficients=coefs,
                   source=f"{t.source or t.name} + drag {drag.source or drag.name}")


def with_drag_tables(aero, drag: AeroTable, *, power_on: bool = False):
    """An `aero.summary.AeroSet` with the drag table's axial force (`drag_applied`): on the
    body and the whole vehicle, none on the fins.

    Parameters
    ----------
    aero : aero.summary.AeroSet
        The aerodynamic tables (body, fins, total).
    drag : aero.table.AeroTable
        The case's drag table.
    power_on : bool
        Use its ``ca_on`` (when it has one).

    Returns
    -------
    aero.summary.AeroSet
        A copy with the drag applied and a note saying so.
    """
    body = None if aero.body is None else drag_applied(aero.body, drag, kind="body",
                                                       power_on=power_on)
    fins = tuple(drag_applied(f, drag, kind="fin", power_on=power_on) for f in aero.fins)
    total = drag_applied(aero.total, drag, kind="body", power_on=power_on)
    what = "power on" if power_on and drag.has("ca_on") else "power off"
    note = f"C_A from the case's drag table ({drag.source or drag.name}, {what})"
    return replace(aero, body=body, fins=fins, total=total, notes=(*aero.notes, note))


def with_drag(fv: FlightVehicle, drag: AeroTable, *, power_on: bool = False) -> FlightVehicle:
    """``fv`` with the axial force of a drag table on its components (`drag_applied`).

    Parameters
    ----------
    fv : FlightVehicle
        The flight vehicle.
    drag : aero.table.AeroTable
        The drag table.
    power_on : bool
        Use its ``ca_on`` (when it has one).

    Returns
    -------
    FlightVehicle
        A new vehicle on the same body and key nodes.
    """
    comps = tuple(replace(c, table=drag_applied(c.table, drag, kind=c.kind, power_on=power_on))
                  for c in fv.components.components)
    cs = fv.components
    return FlightVehicle(body=fv.body, components=ComponentSet(comps, cs.reference_area,
                                                               cs.reference_length,
                                                               mach_window=cs.mach_window),
                         key_nodes=fv.key_nodes, root_nodes=fv.root_nodes)


def with_out_of_range(fv: FlightVehicle, policy: str) -> FlightVehicle:
    """``fv`` with every component table's out-of-range policy set (``error``/``clamp``).

    Parameters
    ----------
    fv : FlightVehicle
        The flight vehicle.
    policy : str
        ``error`` (raise outside a table's Mach or α range) or ``clamp`` (clamp with a
        warning).

    Returns
    -------
    FlightVehicle
        A new vehicle on the same body and key nodes.
    """
    comps = tuple(replace(c, table=replace(c.table, out_of_range=policy))
                  for c in fv.components.components)
    cs = fv.components
    return FlightVehicle(body=fv.body, components=ComponentSet(comps, cs.reference_area,
                                                               cs.reference_length,
                                                               mach_window=cs.mach_window),
                         key_nodes=fv.key_nodes, root_nodes=fv.root_nodes)


@dataclass(frozen=True)
class StructuralProbes:
    """Linear read-outs of the elastic coordinates (each a matrix on q, SI):

    ``fin_tip_deflection`` (n_fin, n): displacement along the fin's normal of the tip chord's
    middle, relative to the rigid motion of the body section at the fin's root (translation and
    rotation of the body node nearest the root chord's middle) [m];
    ``fin_tip_twist`` (n_fin, n): the tip chord's rotation about the span, relative to the root
    section's [rad] (normal displacement of the tip leading edge less the trailing edge's, over
    their distance); ``body_tip`` (2, n): the nose-tip node's lateral elastic displacement
    (y, z) in B [m]; the node ids used."""

    fin_tip_deflection: np.ndarray
    fin_tip_twist: np.ndarray
    body_tip: np.ndarray
    tip_nodes: tuple[int, ...]
    root_nodes: tuple[int, ...]


def _nearest_row(body: FlexibleBody, rows: np.ndarray, target: np.ndarray) -> int:
    return int(rows[int(np.argmin(np.linalg.norm(body.coords[rows] - target, axis=1)))])


def _normal_relative(body: FlexibleBody, r: int, r_root: int, normal: np.ndarray) -> np.ndarray:
    """(n,): displacement of node row ``r`` along ``normal`` less the rigid motion of the root
    section's node ``r_root`` (u + θ × arm), per unit q."""
    S = body.node_shapes
    arm = body.coords[r] - body.coords[r_root]
    rigid = S[r_root, :3] + np.cross(S[r_root, 3:].T, arm).T
    return normal @ (S[r, :3] - rigid)


def structural_probes(body: FlexibleBody, vehicle: Vehicle) -> StructuralProbes:
    """The `StructuralProbes` of ``body`` (groups ``body``, ``fin-1`` …) for ``vehicle``'s
    fin geometry.

    Parameters
    ----------
    body : flexbody.body.FlexibleBody
        The reduced structure (its node shapes and groups).
    vehicle : geometry.Vehicle
        The parametric vehicle whose fin corners place the tip probes.

    Returns
    -------
    StructuralProbes
        Rows on q: fin-tip deflections [m] and twists [rad] (n_fin, n), the nose tip's
        lateral displacement (2, n) [m]; the tip and root node ids.
    """
    n = body.n_q
    groups = body.groups
    rows_b = body.node_index(groups.get("body", body.node_ids))
    defl, twist, tips, roots = [], [], [], []
    fin_no = 0
    for k, fs in enumerate(vehicle.fins):
        corners = vehicle.fin_corners_b(k)  # (count, 4, 3): root LE, tip LE, tip TE, root TE
        for j, phi in enumerate(fs.roll_angles()):
            fin_no += 1
            name = f"fin-{fin_no}"
            nodes = groups.get(name)
            if nodes is None or not len(nodes):
                raise ConfigError(f"the structure has no group {name!r} for the fin probes")
            rows_f = body.node_index(nodes)
            c = corners[j]
            normal, span = fin_normal(phi), fin_span_direction(phi)
            r_tip = _nearest_row(body, rows_f, 0.5 * (c[1] + c[2]))
            r_le = _nearest_row(body, rows_f, c[1])
            r_te = _nearest_row(body, rows_f, c[2])
            root_x = 0.5 * (c[0, 0] + c[3, 0])
            r_root = _nearest_row(body, rows_b, np.array([root_x, 0.0, 0.0]))
            defl.append(_normal_relative(body, r_tip, r_root, normal))
            # A twist θ about the span moves a point by θ·span × (x − x_ref): over the tip chord
            # the normal displacements differ by θ·(span × (x_LE − x_TE))·normal.
            lever = np.cross(span, body.coords[r_le] - body.coords[r_te]) @ normal
            dw = _normal_relative(body, r_le, r_root, normal) - _normal_relative(
                body, r_te, r_root, normal)
            twist.append(dw / lever if abs(lever) > 1e-6 else np.zeros(n))
            tips.append(int(body.node_ids[r_tip]))
            roots.append(int(body.node_ids[r_root]))
    r_nose = rows_b[int(np.argmax(body.coords[rows_b, 0]))]
    tip = body.node_shapes[r_nose, 1:3]
    return StructuralProbes(np.array(defl).reshape(-1, n), np.array(twist).reshape(-1, n),
                            tip.reshape(2, n), tuple(tips), tuple(roots))


__all__ = ["FlightVehicle", "StructuralProbes", "build_flight_vehicle", "drag_applied",
           "structural_probes", "with_drag", "with_drag_tables", "with_out_of_range"]
