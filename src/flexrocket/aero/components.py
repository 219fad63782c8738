"""Component aerodynamics (paper §3.1): the body and each fin as separate lifting components.

Each component acts at its key node and sees the air there, in the key node's own (deformed)
frame. Given, per component, the air velocity relative to the key node ``v_air`` [m/s] (the air
moving past the node, in B axes rotated by the node's elastic rotation), the node's angular
velocity ``omega`` [rad/s], the density ρ and the speed of sound a, the loads are:

* every component's flow is taken at its centre of pressure: the air past the key node less
  ω × arm, the velocity the key node's rotation gives the cp (its pitch-rate term);
* body: total angle of attack α from the cross-flow of ``v_air`` against the deformed axis;
  normal force q S C_Nα(M)·α along the cross-flow — or, when the body's table has C_N over
  (Mach, α), q S C_N(M, α) at the centre of pressure x_m − l C_m/C_N that its C_m(M, α) gives
  (x_m the table's moment reference; the Mach-dependent linear cp without a C_m); axial force
  q S C_A(M) against the flight direction; a damping moment
  q S l C_mq,rest (l/2V)·ω⊥ for the part of the body's pitch damping its key-node motion does not
  already produce; and the transfer moment (x_cp − x_key) × F that puts the normal force at the
  Mach-dependent centre of pressure.
* fin (one panel): the local angle ᾱ between ``v_air`` and the panel's deformed plane — the
  paper's eq. 4, so twist, bending slope and flapping velocity of the fin all enter — normal
  force q S C_Nα,panel(M)·ᾱ along the panel's normal, axial force q S C_A,panel, and the transfer
  moment to the panel's cp.

Everything is vectorized over a leading batch axis and over components; the Mach-dependent
coefficients are resampled once onto a fine uniform grid (linear between 0.0005-Mach samples
of the PCHIP table), so an evaluation is a few array operations. A nonlinear body table is
resampled as its secant slope C_N/α and that times its cp onto a (0.005 Mach × 0.25°) grid
and interpolated bilinearly; across the table's own α it is the secants C_N/α and C_m/α that
are interpolated (PCHIP), with C_Nα and C_mα as their α = 0 values, so small angles give the
linear model. An α beyond the table's last one is an error, or — under
``out_of_range="clamp"`` — a warning and the last α's secant slope and cp, like Mach.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from ..errors import ConfigError
from ..vecmath import cross
from .table import AeroTable, OutOfRangeError

GRID_STEP = 5e-4  # Mach step of the resampled coefficient grid
NL_MACH_STEP = 5e-3  # Mach step of the nonlinear body grid
NL_ALPHA_STEP = np.radians(0.25)  # its α step [rad]


@dataclass(frozen=True)
class AeroComponent:
    """One aerodynamic component.

    kind
        ``"body"`` or ``"fin"``.
    table
        its coefficients (fin: ONE panel, per unit of its own local angle).
    axis
        (3,) unit vector of the component's axis in B, pointing forward (+x for a rocket).
    normal
        (3,) fin normal in B (thickness direction); None for the body.
    key_position
        (3,) undeformed position of the key node in B [m].
    cp_offset
        fin only: (3,) offset from the key node to the panel's cp along the span, B axes [m]
        (its chordwise position comes from the table's Mach-dependent ``cp``).
    damping_moment
        body only: include the residual pitch damping moment (C_mq beyond what the key-node
        kinematics give).
    """

    name: str
    kind: str
    table: AeroTable
    axis: np.ndarray
    key_position: np.ndarray
    normal: np.ndarray | None = None
    cp_offset: np.ndarray | None = None
    damping_moment: bool = True

    def __post_init__(self) -> None:
        if self.kind not in ("body", "fin"):
            raise ConfigError(f"component {self.name!r}: kind must be 'body' or 'fin'")
        if self.kind == "fin" and self.normal is None:
            raise ConfigError(f"fin component {self.name!r} needs its normal")
        for key in ("cn_alpha", "cp"):
            if not self.table.has(key):
                raise ConfigError(f"component {self.name!r}: its table has no {key!r}")


@dataclass(frozen=True)
class ComponentSet:
    """Components packed for fast, vectorized evaluation (see the module docstring)."""

    components: tuple[AeroComponent, ...]
    reference_area: float
    reference_length: float
    # (lo, hi): resample only the Mach range a job needs (a stability point at one Mach): the
    # grid's nodes are the full grid's own, so inside the window the loads are the same
    mach_window: tuple[float, float] | None = None
    # the coefficients on the uniform Mach grid (module docstring): what the loads and the
    # kernels' `aero.kernels.pack` read
    resampled: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        comps = self.components
        if not comps:
            raise ConfigError("no aerodynamic components")
        lo = max(c.table.mach[0] for c in comps)
        hi = min(c.table.mach[-1] for c in comps)
        mach = np.arange(lo, hi + GRID_STEP / 2, GRID_STEP)
        policy = "clamp" if any(c.table.out_of_range == "clamp" for c in comps) else "error"
        full_range = (lo, hi)
        if self.mach_window is not None:
            w_lo, w_hi = (float(x) for x in self.mach_window)
            if not (w_lo < w_hi and w_hi > lo and w_lo < hi):
                raise ConfigError(f"components: Mach window {self.mach_window} is outside "
                                  f"the tables' common range [{lo:g}, {hi:g}]")
            k0 = max(int(np.floor((w_lo - lo) / GRID_STEP)), 0)
            k1 = min(int(np.ceil((w_hi - lo) / GRID_STEP)), mach.size - 1)
            mach = mach[k0:k1 + 1]
            lo, hi = max(lo, w_lo), min(hi, w_hi)

        wanted = ("cn_alpha", "ca", "cp", "cmq", "deflection_ratio")
        # Each component's Mach-only coefficients from one interpolant (`AeroTable.sample`).
        at_grid = {}
        for c in comps:
            names = [k for k in wanted if c.table.has(k) and c.table.coefficients[k].ndim == 1]
            at_grid[id(c)] = dict(zip(names, c.table.sample(names, mach), strict=True))

        def sample(c: AeroComponent, name: str, default=0.0) -> np.ndarray:
            if not c.table.has(name):
                return np.full(mach.size, default)
            if c.table.coefficients[name].ndim == 2:  # over (Mach, α): its α = 0 value
                a0 = float(np.clip(0.0, c.table.alpha[0], c.table.alpha[-1]))
                return c.table(name, mach, np.full(mach.size, a0))
            return at_grid[id(c)][name]

        g = self.resampled
        g["mach0"], g["step"], g["n"] = float(mach[0]), GRID_STEP, mach.size
        g["policy"], g["range"] = policy, (lo, hi)
        g["cna"] = np.stack([sample(c, "cn_alpha") for c in comps])
        g["ca"] = np.stack([sample(c, "ca") for c in comps])
        g["cp"] = np.stack([sample(c, "cp") for c in comps])
        is_body = np.array([c.kind == "body" for c in comps])
        g["is_body"] = is_body
        g["axis"] = np.stack([c.axis for c in comps]).astype(float)
        g["normal"] = np.stack([c.normal if c.normal is not None else np.zeros(3)
                                for c in comps]).astype(float)
        g["key"] = np.stack([c.key_position for c in comps]).astype(float)
        g["cp_off"] = np.stack([c.cp_offset if c.cp_offset is not None else np.zeros(3)
                                for c in comps]).astype(float)
        # Residual body damping: C_mq of the body less what the force at its cp due to the
        # key node's rotation-induced velocity gives, −2 C_Nα ((x_cp − x_m)/l)² (both about
        # the table's moment reference x_m; stations measured aft, so x = −station).
        l_ref = self.reference_length
        rest = np.zeros((len(comps), mach.size))
        for i, c in enumerate(comps):
            if c.kind == "body" and c.damping_moment and c.table.has("cmq"):
                arm = (g["cp"][i] - c.table.moment_reference) / c.table.reference_length
                captured = -2.0 * g["cna"][i] * arm**2
                rest[i] = (sample(c, "cmq") - captured) * (
                    c.table.reference_area * c.table.reference_length**2
                    / (self.reference_area * l_ref**2))
        g["cmq_rest"] = rest
        # The share of C_Nα a fin's own deflection carries (1 for the body and for tables
        # without it: `aero.interference`).
        g["defl"] = np.stack([sample(c, "deflection_ratio", 1.0) if c.kind == "fin"
                              else np.ones(mach.size) for c in comps])
        # Coefficients to the common reference area.
        scale = np.array([c.table.reference_area / self.reference_area for c in comps])
        g["cna"] *= scale[:, None]
        g["ca"] *= scale[:, None]
        # One gather per evaluation: (n_comp, n_grid, 5) = cna, ca, cp, cmq_rest, deflection
        # ratio, and the differences to the next grid point for the linear blend.
        packed = np.stack([g["cna"], g["ca"], g["cp"], g["cmq_rest"], g["defl"]], axis=-1)
        g["packed"] = packed
        g["dpacked"] = np.concatenate([np.diff(packed, axis=1), packed[:, -1:] * 0], axis=1)
        g["has_rest"] = bool(np.any(rest != 0))
        g["comp"] = np.arange(len(comps))
        g["axis_normal"] = np.stack([g["axis"], g["normal"]], axis=1)  # (k, 2, 3)
        g["nl"] = tuple(_nonlinear_body(i, c, *full_range, scale[i])
                        for i, c in enumerate(comps)
                        if c.kind == "body" and c.table.has("cn")
                        and c.table.coefficients["cn"].ndim == 2)  # fmt: skip

    def out_of_range(self, mach: float, stacklevel: int = 2) -> None:
        """Raise `OutOfRangeError` (policy "error") or warn and go on clamped (policy "clamp")
        for a Mach number outside the tables' common range.

        Parameters
        ----------
        mach : float
            The offending Mach number (for the message).
        stacklevel : int
            As the caller would pass it to `warnings.warn`.

        Raises
        ------
        OutOfRangeError
            Under the "error" policy.
        """
        lo, hi = self.resampled["range"]
        self._out_of_range(f"aero components: Mach {mach:.4g} outside the tables' common "
                           f"range [{lo:.4g}, {hi:.4g}]", stacklevel + 1)

    def alpha_out_of_range(self, nl: NonlinearBody, alpha: float, stacklevel: int = 2) -> None:
        """As `out_of_range`, for a body angle of attack [rad] beyond its nonlinear table.

        Parameters
        ----------
        nl : NonlinearBody
            The nonlinear body table that was exceeded.
        alpha : float
            The offending total angle of attack [rad].
        stacklevel : int
            As the caller would pass it to `warnings.warn`.

        Raises
        ------
        OutOfRangeError
            Under the "error" policy.
        """
        self._out_of_range(f"aero component {self.components[nl.component].name!r}: angle of "
                           f"attack {np.degrees(alpha):.4g}° beyond its table's last α "
                           f"{np.degrees(nl.alpha_max):.4g}° ({nl.source})", stacklevel + 1)

    def _out_of_range(self, msg: str, stacklevel: int) -> None:
        if self.resampled["policy"] == "error":
            raise OutOfRangeError(msg)
        warnings.warn(msg + "; clamped", stacklevel=stacklevel + 1)

    def _index(self, mach: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.resampled
        lo, hi = g["range"]
        bad = (mach < lo - 1e-12) | (mach > hi + 1e-12)
        if np.any(bad):
            self.out_of_range(mach[bad].flat[0], stacklevel=3)
        x = (np.clip(mach, lo, hi) - g["mach0"]) / g["step"]
        i0 = np.clip(np.floor(x).astype(int), 0, g["n"] - 2)
        return i0, x - i0

    def _coef(self, name: str, comp_idx: np.ndarray, i0: np.ndarray, w: np.ndarray):
        a = self.resampled[name]
        return a[comp_idx, i0] * (1 - w) + a[comp_idx, i0 + 1] * w

    def deflection_ratio(self, mach: np.ndarray) -> np.ndarray:
        """Each component's deflection ratio at ``mach`` on the coefficients' grid (1: body).

        Mach numbers outside the common range are clamped quietly (`loads` reports them).

        Parameters
        ----------
        mach : ndarray
            Mach number per component, shape ``(..., n_comp)``.

        Returns
        -------
        ndarray
            Deflection ratio (dimensionless), shape ``(..., n_comp)``.
        """
        g = self.resampled
        lo, hi = g["range"]  # clamped quietly: `loads` reports a Mach out of range
        x = (np.clip(np.asarray(mach, dtype=float), lo, hi) - g["mach0"]) / g["step"]
        i0 = np.clip(np.floor(x).astype(int), 0, g["n"] - 2)
        w = x - i0
        comp = g["comp"]
        return g["packed"][comp, i0, 4] + g["dpacked"][comp, i0, 4] * w

    def loads(self, v_air: np.ndarray, omega: np.ndarray | None, density, speed_of_sound,
              axis: np.ndarray | None = None, normal: np.ndarray | None = None,
              v_flow: np.ndarray | None = None):
        """Force and moment on each component at its key node, B axes.

        Parameters
        ----------
        v_air : ndarray
            Air velocity relative to each key node, B axes [m/s], shape ``(..., n_comp, 3)``; it
            sets Mach and q̄ (and the angles too unless ``v_flow`` is given).
        omega : ndarray or None
            Angular velocity of each key node, B axes [rad/s], shape ``(..., n_comp, 3)``; None:
            no rotation (no ω × arm incidence, no residual pitch damping).
        density : float or ndarray
            Air density ρ [kg/m³], broadcast over the leading axes ``(...)``.
        speed_of_sound : float or ndarray
            Speed of sound a [m/s], broadcast over the leading axes ``(...)``.
        axis, normal : ndarray, optional
            The deformed component axes and fin normals in B, shape ``(..., n_comp, 3)``; None: the
            undeformed ones.
        v_flow : ndarray, optional
            The air velocity [m/s] whose direction sets the angles, shape ``(..., n_comp, 3)``, when
            it differs from ``v_air`` (a fin's flow kinematics split at its root: `vehicle`).

        Returns
        -------
        F : ndarray
            Force on each component [N], B axes, shape ``(..., n_comp, 3)``.
        M : ndarray
            Moment on each component about its key node [N m], B axes, shape ``(..., n_comp, 3)``.

        Raises
        ------
        OutOfRangeError
            A Mach number (or a nonlinear body's α) outside the tables under the "error" policy.
        """
        g = self.resampled
        v_air = np.asarray(v_air, dtype=float)
        ax = g["axis"] if axis is None else np.asarray(axis, dtype=float)
        nrm = g["normal"] if normal is None else np.asarray(normal, dtype=float)
        rho = np.asarray(density, dtype=float)[..., None]
        a = np.asarray(speed_of_sound, dtype=float)[..., None]
        vx, vy, vz = v_air[..., 0], v_air[..., 1], v_air[..., 2]
        speed2 = vx * vx + vy * vy + vz * vz
        speed = np.sqrt(speed2)
        i0, w = self._index(speed / a)
        comp = g["comp"]
        coef = g["packed"][comp, i0] + g["dpacked"][comp, i0] * w[..., None]  # (..., k, 5)
        cna, ca, cp = coef[..., 0], coef[..., 1], coef[..., 2]
        qs = (0.5 * self.reference_area) * rho * speed2  # (..., n_comp)
        safe = np.maximum(speed, 1e-12)
        # The flow angle is that at the centre of pressure: the air past the key node less the
        # velocity ω × arm the key node's rotation gives the cp (Mach and q̄ stay the key
        # node's: the difference is of second order).
        arm_lin = (-cp - g["key"][:, 0])[..., None] * ax + g["cp_off"]
        if v_flow is not None:
            v_air = np.asarray(v_flow, dtype=float)
        if omega is not None:
            v_air = v_air - cross(np.asarray(omega, dtype=float), arm_lin)
        vx, vy, vz = v_air[..., 0], v_air[..., 1], v_air[..., 2]
        # Air moving past the component: axial and cross-flow parts.
        u_ax = vx * ax[..., 0] + vy * ax[..., 1] + vz * ax[..., 2]  # < 0 in forward flight
        is_body = g["is_body"]
        # Body: total angle of attack between the flight direction (−v_air) and the axis.
        crossflow = v_air - u_ax[..., None] * ax
        cross_n = np.sqrt(np.einsum("...k,...k->...", crossflow, crossflow))
        alpha_b = np.arctan2(cross_n, -u_ax)
        dir_b = crossflow / np.maximum(cross_n, 1e-300)[..., None]
        # Fin: local angle between the flow and the panel plane, signed along the normal.
        # arctan2(u_n, |v − u_n n|) rather than arcsin(u_n/|v|): the same angle, but without
        # arcsin's infinite slope at 90°, which turns rounding into a spurious derivative
        # when the flow meets a panel square-on (a side wind at lift-off)
        u_n = vx * nrm[..., 0] + vy * nrm[..., 1] + vz * nrm[..., 2]
        in_plane = v_air - u_n[..., None] * nrm
        alpha_f = np.arctan2(u_n, np.sqrt(np.einsum("...k,...k->...", in_plane, in_plane)))
        for nl in g["nl"]:  # nonlinear body: secant slope and cp at (Mach, α)
            j = nl.component
            cna[..., j], cp[..., j] = self._nonlinear(nl, speed[..., j] / a[..., 0],
                                                      alpha_b[..., j])
        fn = qs * cna * np.where(is_body, alpha_b, alpha_f)
        F = np.where(is_body[:, None], dir_b, nrm) * fn[..., None]
        F += (qs * ca * np.sign(u_ax))[..., None] * ax  # axial force with the flow
        # Transfer to the cp: chordwise at the table's cp (stations aft: x = −station),
        # spanwise by the fin's cp offset.
        arm = (-cp - g["key"][:, 0])[..., None] * ax + g["cp_off"]
        M = cross(arm, F)
        if g["has_rest"] and omega is not None:
            om = np.asarray(omega, dtype=float)
            om_ax = om[..., 0] * ax[..., 0] + om[..., 1] * ax[..., 1] + om[..., 2] * ax[..., 2]
            om_perp = om - om_ax[..., None] * ax
            l_ref = self.reference_length
            M += (qs * (l_ref * l_ref) * coef[..., 3] / (2 * safe))[..., None] * om_perp
        return F, M


    def _nonlinear(self, nl: NonlinearBody, mach: np.ndarray, alpha: np.ndarray):
        """Bilinear secant slope C_N/α (on the set's reference area) and cp [m, station] of
        a nonlinear body at (Mach, α [rad])."""
        if np.any(alpha > nl.alpha_max + 1e-12):
            self.alpha_out_of_range(nl, float(np.max(alpha)), stacklevel=4)
        lo, hi = self.resampled["range"]
        xm = (np.clip(mach, lo, hi) - nl.mach0) / nl.mach_step
        xa = np.clip(alpha, 0.0, nl.alpha_max) / nl.alpha_step
        n_m, n_a = nl.grid.shape[:2]
        im = np.clip(np.floor(xm).astype(int), 0, n_m - 2)
        ia = np.clip(np.floor(xa).astype(int), 0, n_a - 2)
        wm, wa = (xm - im)[..., None], (xa - ia)[..., None]
        t = nl.grid
        val = ((t[im, ia] * (1 - wa) + t[im, ia + 1] * wa) * (1 - wm)
               + (t[im + 1, ia] * (1 - wa) + t[im + 1, ia + 1] * wa) * wm)  # fmt: skip
        sec = val[..., 0]
        return sec, val[..., 1] / np.where(sec != 0.0, sec, 1.0)


@dataclass(frozen=True)
class NonlinearBody:
    """A body component's C_N(M, α), C_m(M, α) resampled for `ComponentSet.loads`:
    ``grid`` (n_mach, n_alpha, 2) = secant slope C_N/α on the set's reference area (C_Nα at
    α = 0) and its product with the cp [m, station from the nose tip] — the interpolated
    quantities, linear in C_N and C_m, so the moment interpolates as well as the force — on
    uniform Mach from ``mach0`` by ``mach_step`` and α [rad] from 0 by ``alpha_step`` to
    ``alpha_max``."""

    component: int
    grid: np.ndarray
    mach0: float
    mach_step: float
    alpha_step: float
    alpha_max: float
    source: str


def _nonlinear_body(index: int, comp: AeroComponent, lo: float, hi: float,
                    area_scale: float) -> NonlinearBody:
    """Resample the nonlinear body table of ``comp`` (see `NonlinearBody`) over Mach [lo, hi]."""
    t = comp.table
    where = f"aero component {comp.name!r} ({t.source or t.name})"
    if not (t.alpha[0] <= 1e-12 < t.alpha[-1]):
        raise ConfigError(
            f"{where}: its C_N over α needs α from 0 (or below) up: the table has "
            f"{np.degrees(t.alpha[0]):.4g}° to {np.degrees(t.alpha[-1]):.4g}°; give α = 0 in "
            "the table, or drop its α axis for a linear body")
    n_m = max(2, int(np.ceil((hi - lo) / NL_MACH_STEP - 1e-9)) + 1)
    mach = np.linspace(lo, hi, n_m)
    a_max = float(t.alpha[-1])
    n_a = max(2, int(np.ceil(a_max / NL_ALPHA_STEP - 1e-9)) + 1)
    alpha = np.linspace(0.0, a_max, n_a)
    # Secants C_N/α and C_m/α at the table's own α > 0 (PCHIP in Mach), their limits C_Nα and
    # C_mα = −C_Nα (cp − x_m)/l at α = 0; PCHIP across α. Interpolating the secants, not C_N
    # itself, keeps small angles as accurate as the linear model.
    nodes = np.concatenate([[0.0], t.alpha[t.alpha > 1e-12]])
    mm, aa = np.meshgrid(mach, nodes[1:], indexing="ij")
    cna = t("cn_alpha", mach)
    cp_lin = t("cp", mach)
    sec_n = np.column_stack([cna, t("cn", mm, aa) / aa])
    has_cm = t.has("cm") and t.coefficients["cm"].ndim == 2
    if has_cm:
        cma = -cna * (cp_lin - t.moment_reference) / t.reference_length
        sec_m = np.column_stack([cma, t("cm", mm, aa) / aa])
    sec_n = PchipInterpolator(nodes, sec_n, axis=1)(alpha)  # linear for one α > 0
    if has_cm:
        sec_m = PchipInterpolator(nodes, sec_m, axis=1)(alpha)
        ok = np.abs(sec_n) > 1e-9 * max(1.0, float(np.max(np.abs(sec_n))))
        cp = np.where(ok, t.moment_reference - t.reference_length * sec_m
                      / np.where(ok, sec_n, 1.0), cp_lin[:, None])  # fmt: skip
    else:
        cp = np.repeat(cp_lin[:, None], n_a, axis=1)
    secant = sec_n * area_scale
    grid = np.ascontiguousarray(np.stack([secant, secant * cp], axis=-1))
    return NonlinearBody(component=index, grid=grid, mach0=lo,
                         mach_step=(hi - lo) / (n_m - 1) if hi > lo else 1.0,
                         alpha_step=a_max / (n_a - 1), alpha_max=a_max,
                         source=t.source or t.name)


def fin_normal(roll_angle: float) -> np.ndarray:
    """Thickness (normal) direction of a fin at roll angle φ: (0, −sin φ, cos φ).

    Parameters
    ----------
    roll_angle : float
        Roll angle φ of the fin about the body x axis [rad].

    Returns
    -------
    ndarray
        Unit normal in B axes, shape ``(3,)``.
    """
    return np.array([0.0, -np.sin(roll_angle), np.cos(roll_angle)])


def fin_span_direction(roll_angle: float) -> np.ndarray:
    """Span direction of a fin at roll angle φ: (0, cos φ, sin φ).

    Parameters
    ----------
    roll_angle : float
        Roll angle φ of the fin about the body x axis [rad].

    Returns
    -------
    ndarray
        Unit span direction in B axes, shape ``(3,)``.
    """
    return np.array([0.0, np.cos(roll_angle), np.sin(roll_angle)])


__all__ = ["AeroComponent", "ComponentSet", "NonlinearBody", "fin_normal", "fin_span_direction"]

