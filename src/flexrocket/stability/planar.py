"""The planar low-detail model (paper fig. 6, DESIGN §9): the classical idealization the paper
contrasts the detailed model with — a rigid body, and each fin of the pitch plane a rigid flat
plate twisting by δ about its spanwise elastic axis against a root spring (or, as an option,
flapping by δ about its root chord).

**Coordinates** (small motion relative to the frame falling at the trim velocity V, the body
axis along the fall): axial displacement x, lateral displacement z of the CG in the pitch
plane, pitch θ of the axis (positive turning the nose toward +z), and the fins' common DOF δ.
A point ξ ahead of the CG moves laterally by z + ξθ; a fin point also by λδ, its lever: for
the twist (positive turning the leading edge toward +z) λ = ξ − ξ_ea, ξ_ea the elastic axis;
for the flap λ = s, the spanwise distance from the root.

**Structure.** N = Σ cos²φᵢ equivalent fins in the pitch plane (2 for a "+" cruciform, 2 for an
"×"). Each is a uniform plate of thickness t and density ρ_f, with the moments of its mass
over the lever, S_1 = ∫λ dm, S_2 = ∫λ² dm and S_ξ = ∫ξλ dm. The elastic axis of the twist is
the line through the mid-chord of the mean aerodynamic chord (the shear centre of a thin strip
is at its mid-chord), parallel to the span; its root spring the St-Venant torsion of the
cantilever plate up to the MAC, k = [∫₀^{y_MAC} ds / (G c(s) t³/3)]⁻¹. The flap's spring is
the hinge that gives the cantilever's deflection at the MAC under a load there,
k = y_MAC² / ∫₀^{y_MAC} (y_MAC − s)² ds / (D c(s)), D = E t³/12(1 − ν²) (3EI/L for a
rectangular fin). The kinetic energy adds to the rigid body's (m, I about the CG) the fin's
relative motion:

    M = [[m, 0, N S_1], [0, I, N S_ξ], [N S_1, N S_ξ, N S_2]]

in (z, θ, δ), and m alone for x.

**Aerodynamics** — the same tables as the detailed model, at the trim's Mach and dynamic
pressure q̄: the body's normal force q̄ S C_Nα,b α_b at its centre of pressure ξ_b, the fins'
q̄ S N C_Nα,f α_f at theirs ξ_f (C_Nα per panel with its interference factors), with the local
angles α_b = θ − (ż + ξ_b θ̇)/V and α_f = θ + r ι δ − (ż + ξ_f θ̇ + r e δ̇)/V: e the cp's lever
(ξ_f − ξ_ea for the twist, the table's cp_span for the flap), ι the change of incidence per
unit δ (1 for the twist, 0 for the flap), r the share of C_Nα the fin's own motion carries
(the table's deflection ratio, as the detailed model's fins: `vehicle`). The forces'
generalized directions by virtual work are (1, ξ_b, 0) and (1, ξ_f, e); the body's pitch
damping beyond what its normal force gives (C_mq,rest, as the component model); the axial
force D (= the weight at terminal trim) turning with the axis, −Dθ on z; and the axial
equation m ẍ = −(∂D/∂V) ẋ. The sign of the twist's coupling is not assumed: with the centre of
pressure ahead of the elastic axis (ξ_f > ξ_ea) the load twists the fin further (torsional
divergence at q̄ = k/((ξ_f − ξ_ea) S r C_Nα,f)); behind it the fin washes out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..geometry import Vehicle
from .trim import Trim

DOFS = ("torsion", "flap")
# the planar fin as the options name it: its DOF, its spring and inertia from the strip
# formulas (module docstring) or ``calibrated`` on the FE fin's own mode (`fincalibration`)
PLANAR_FINS = ("torsion", "flap", "calibrated", "calibrated-torsion", "calibrated-flap")


def planar_fin_kind(name: str) -> tuple[str, bool]:
    """(DOF, calibrated) of a planar-fin name (`PLANAR_FINS`): ``calibrated`` is the calibrated
    torsion.

    Parameters
    ----------
    name : str
        One of `PLANAR_FINS`.

    Returns
    -------
    dof : str
        ``torsion`` or ``flap``.
    calibrated : bool
        Whether the fin is calibrated on the FE fin (`fincalibration`).

    Raises
    ------
    ParameterError
        An unknown name.
    """
    if name not in PLANAR_FINS:
        from ..errors import ParameterError

        raise ParameterError("planar_dof", f"expected one of {', '.join(PLANAR_FINS)}, got "
                             f"{name!r}")
    if name.startswith("calibrated"):
        return (name.split("-", 1)[1] if "-" in name else "torsion"), True
    return name, False


@dataclass(frozen=True)
class FinPlate:
    """The planar model's fin (module docstring): ``count`` N equivalent fins, plate
    ``thickness`` [m], its degree of freedom ``dof`` (``torsion`` or ``flap``), one plate's
    ``mass`` [kg] and the moments of its mass over the DOF's lever λ (torsion: λ = ξ − ξ_ea,
    chordwise ahead of the elastic axis; flap: λ = s, spanwise from the root): ``first``
    ∫λ dm [kg·m], ``second`` ∫λ² dm [kg·m²], ``cross`` ∫ξλ dm [kg·m²] (ξ ahead of the CG);
    the root ``spring`` [N·m/rad]; ``xi_ea`` the elastic axis [m ahead of the CG] (torsion)
    and ``span_ref`` the spanwise station of the mean aerodynamic chord [m from the root]."""

    count: float
    thickness: float
    dof: str
    mass: float
    first: float
    second: float
    cross: float
    spring: float
    xi_ea: float
    span_ref: float

    @property
    def incidence(self) -> float:
        """The panel's change of incidence per unit DOF: 1 for the twist, 0 for the flap."""
        return 1.0 if self.dof == "torsion" else 0.0


def fin_plate(vehicle: Vehicle, cg_station: float, thickness: float | None = None,
              set_index: int = 0, n_strips: int = 400, dof: str = "torsion") -> FinPlate:
    """The `FinPlate` of fin set ``set_index`` at ``thickness`` (default the set's own), its
    fin twisting (``dof="torsion"``) or flapping (``"flap"``) on its root spring.

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle (its fin sets' planform, material and roll angles).
    cg_station : float
        The CG's station [m aft of the nose tip]; ξ is measured ahead of it.
    thickness : float, optional
        Plate thickness [m]; None: the fin set's own.
    set_index : int
        The fin set (0-based).
    n_strips : int
        Spanwise strips of the mass integrals.
    dof : str
        ``torsion`` or ``flap``.

    Returns
    -------
    FinPlate
        The equivalent count, one plate's mass [kg] and moments S₁ [kg·m], S₂, S_ξ [kg·m²],
        the root spring [N·m/rad] of the strip formulas, the elastic axis [m ahead of the
        CG] and the MAC's spanwise station [m].

    Raises
    ------
    ConfigError
        An unknown ``dof``, a vehicle without fins or a thickness ≤ 0.
    """
    if dof not in DOFS:
        raise ConfigError(f"planar fin: expected a dof of {' or '.join(DOFS)}, got {dof!r}")
    if not vehicle.fins:
        raise ConfigError("the planar model needs a fin set")
    fs = vehicle.fins[set_index]
    t = fs.thickness if thickness is None else float(thickness)
    if not t > 0:
        raise ConfigError(f"fin thickness must be > 0 m, got {t}")
    mat = fs.material
    G = mat.E / (2 * (1 + mat.nu))
    b, cr, ct, sw = fs.span, fs.root_chord, fs.tip_chord, fs.sweep
    s = (np.arange(n_strips) + 0.5) / n_strips * b  # strip midpoints along the span
    ds = b / n_strips
    c = cr + (ct - cr) * s / b
    le = fs.position + sw * s / b  # leading-edge station of each strip
    lam = ct / cr
    y_mac = b / 3 * (1 + 2 * lam) / (1 + lam)
    c_mac = 2 / 3 * cr * (1 + lam + lam**2) / (1 + lam)
    le_mac = fs.position + sw * y_mac / b
    station_ea = le_mac + 0.5 * c_mac
    xi_ea = cg_station - station_ea  # ahead of the CG positive
    mid = le + 0.5 * c
    xi_mid = cg_station - mid  # each strip's mid-chord, ahead of the CG
    dm = mat.rho * t * c * ds  # strip masses
    mass = float(np.sum(dm))
    taper = (ct - cr) / b
    if dof == "torsion":
        # Strip integrals over ξ − ξ_ea = station_ea − station (chordwise: the strip's own
        # c²/12 about its mid-chord).
        d = station_ea - mid
        first = float(np.sum(dm * d))
        second = float(np.sum(dm * (d**2 + c**2 / 12)))
        cross = float(np.sum(dm * (xi_mid * d + c**2 / 12)))
        # Root spring: St-Venant torsion of the thin tapered strip, GJ(s) = G c(s) t³/3, from
        # the root to the MAC, compliance ∫₀^y_mac ds / GJ(s) in closed form (linear taper).
        if abs(taper) * y_mac < 1e-9 * cr:
            compliance = 3.0 * y_mac / (G * cr * t**3)
        else:
            compliance = 3.0 / (G * t**3) * np.log1p(taper * y_mac / cr) / taper
    else:
        first = float(np.sum(dm * s))
        second = float(np.sum(dm * s**2))
        cross = float(np.sum(dm * xi_mid * s))
        # Root spring of the rigid flapping plate: the hinge that gives the cantilever's
        # deflection at the MAC under a load there, k = y² / ∫₀^y (y − s)² ds / (D c(s)),
        # D = E t³ / 12(1 − ν²) (cylindrical bending of each chordwise strip).
        D = mat.E * t**3 / (12 * (1 - mat.nu**2))
        y = y_mac
        if abs(taper) * y < 1e-9 * cr:
            compliance = y / (3 * D * cr)  # ∫₀^y (y − s)² ds / (D c y²) = y / 3Dc
        else:
            # c(s) = cr + k s: ∫ (y − s)²/(cr + k s) ds in closed form (u = cr + k s).
            k = taper
            u0, u1, Y = cr, cr + k * y, cr + k * y  # (y − s) = (Y − u)/k
            integral = ((Y**2 * np.log(u1 / u0) - 2 * Y * (u1 - u0) + 0.5 * (u1**2 - u0**2))
                        / k**3)
            compliance = integral / (D * y**2)
    count = float(np.sum(np.cos(fs.roll_angles()) ** 2))
    return FinPlate(count=count, thickness=t, dof=dof, mass=mass, first=first, second=second,
                    cross=cross, spring=1.0 / float(compliance), xi_ea=xi_ea, span_ref=y_mac)


@dataclass(frozen=True)
class PlanarModel:
    """M ẍ + C ẋ + K x = 0 in x = (x, z, θ, δ) (module docstring), at a trim."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    trim: Trim
    plate: FinPlate
    labels: tuple[str, ...] = ("x", "z", "theta", "delta")

    def state_matrix(self) -> np.ndarray:
        """The first-order A of (x, ẋ).

        Returns
        -------
        ndarray
            ``(2k, 2k)`` for the k coordinates: [[0, I], [−M⁻¹K, −M⁻¹C]].
        """
        n = self.M.shape[0]
        Minv = np.linalg.inv(self.M)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.C]])

    def eigenvalues(self) -> np.ndarray:
        """The eigenvalues of `state_matrix`.

        Returns
        -------
        ndarray
            Complex ``(2k,)`` [1/s], unordered.
        """
        return np.linalg.eigvals(self.state_matrix())


@dataclass(frozen=True)
class PlanarAero:
    """The aerodynamic data the planar model reads at one Mach: body and fin (one panel) C_Nα
    [1/rad] on ``area`` [m²], their centres of pressure [m ahead of the CG], the body's residual
    pitch damping coefficient C_mq,rest (on area·length²), the axial force's C_A·S [m²] and its
    Mach slope [m²], the reference length [m]; the share of the fin's C_Nα its own twist
    relative to the body carries (`aero.interference`); the fin cp's spanwise distance from
    the root [m] (NaN when the table has none)."""

    cna_body: float
    cna_fin: float
    xi_body: float
    xi_fin: float
    cmq_rest: float
    area: float
    length: float
    ca_s: float
    dca_s_dmach: float
    deflection_ratio: float = 1.0
    cp_span: float = float("nan")


def planar_aero(fv, cg_station: float, mach: float) -> PlanarAero:
    """`PlanarAero` from a `vehicle.FlightVehicle`'s component set (the same tables and the
    same packing as the detailed model's), at ``mach``: the body component and the first fin.

    Parameters
    ----------
    fv : vehicle.FlightVehicle
        The detailed model's aerodynamic vehicle.
    cg_station : float
        The CG's station [m aft of the nose tip]: the centres of pressure are measured ahead
        of it.
    mach : float
        Mach number (linear interpolation in the resampled tables).

    Returns
    -------
    PlanarAero
        C_Nα of the body and of one fin panel [1/rad], their centres of pressure [m ahead of
        the CG], C_mq,rest, C_A·S [m²] and its Mach slope, the reference area and length, the
        fin's deflection ratio and cp span.
    """
    cs = fv.components
    g = cs.resampled
    lo = g["mach0"]
    x = (mach - lo) / g["step"]
    i0 = int(np.clip(np.floor(x), 0, g["n"] - 2))
    w = x - i0
    coef = g["packed"][:, i0] + g["dpacked"][:, i0] * w  # (k, 5): cna, ca, cp, cmq_rest, r
    kinds = [c.kind for c in cs.components]
    ib, jf = kinds.index("body"), kinds.index("fin")
    fin = cs.components[jf]

    def ca_s_at(m):
        xx = (m - lo) / g["step"]
        k = int(np.clip(np.floor(xx), 0, g["n"] - 2))
        c = g["packed"][:, k, 1] + g["dpacked"][:, k, 1] * (xx - k)
        return float(c.sum() * cs.reference_area)

    dm = 1e-3
    return PlanarAero(cna_body=float(coef[ib, 0]), cna_fin=float(coef[jf, 0]),
                      xi_body=cg_station - float(coef[ib, 2]),
                      xi_fin=cg_station - float(coef[jf, 2]), cmq_rest=float(coef[ib, 3]),
                      area=cs.reference_area, length=cs.reference_length,
                      ca_s=ca_s_at(mach),
                      dca_s_dmach=(ca_s_at(mach + dm) - ca_s_at(max(mach - dm, lo))) /
                      (mach + dm - max(mach - dm, lo)),
                      deflection_ratio=float(coef[jf, 4]) if fv.root_nodes[jf] >= 0 else 1.0,
                      cp_span=float(fin.table("cp_span", mach)) if fin.table.has("cp_span")
                      else float("nan"))


def planar_model(trim: Trim, aero: PlanarAero, plate: FinPlate, mass: float,
                 inertia: float, *, fix_fin: bool = False) -> PlanarModel:
    """The planar model's matrices (module docstring) at ``trim`` (its V, q̄, a); ``mass`` [kg]
    and pitch ``inertia`` about the CG [kg·m²] of the whole vehicle (fins included);
    ``fix_fin``: the fin held (a rigid fin: the rigid vehicle's weathercock alone).

    Parameters
    ----------
    trim : Trim
        The trim: speed V [m/s], density, speed of sound.
    aero : PlanarAero
        The aerodynamic data at the trim's Mach.
    plate : FinPlate
        The planar fin.
    mass : float
        Vehicle mass [kg].
    inertia : float
        Pitch moment of inertia about the CG [kg·m²].
    fix_fin : bool
        Drop the fin DOF δ.

    Returns
    -------
    PlanarModel
        M, C, K (SI units) in (x [m], z [m], θ [rad], δ), or in (x, z, θ) with
        ``fix_fin``; the trim and the plate.
    """
    V = trim.speed
    qbar = 0.5 * trim.density * V**2
    S = aero.area
    N = plate.count
    # The cp's displacement per unit fin DOF: chordwise ahead of the axis for the twist,
    # spanwise from the root for the flap.
    if plate.dof == "torsion":
        e = aero.xi_fin - plate.xi_ea
    else:
        e = aero.cp_span if np.isfinite(aero.cp_span) else plate.span_ref
    D = qbar * aero.ca_s  # the axial force
    M = np.zeros((4, 4))
    M[0, 0] = mass
    M[1:, 1:] = [[mass, 0.0, N * plate.first],
                 [0.0, inertia, N * plate.cross],
                 [N * plate.first, N * plate.cross, N * plate.second]]
    # Generalized directions of the body's and the fins' normal forces (virtual work).
    eb = np.array([0.0, 1.0, aero.xi_body, 0.0])
    ef = np.array([0.0, 1.0, aero.xi_fin, e])
    r = aero.deflection_ratio
    cb = qbar * S * aero.cna_body
    cf = qbar * S * N * aero.cna_fin
    # Local angles: α_b = θ − (ż + ξ_b θ̇)/V, α_f = θ + r ι δ − (ż + ξ_f θ̇ + r e δ̇)/V (ι the
    # incidence per unit DOF; the fin's own motion carries the deflection factors).
    K = -(cb * np.outer(eb, [0, 0, 1, 0]) + cf * np.outer(ef, [0, 0, 1, r * plate.incidence]))
    C = (cb / V) * np.outer(eb, eb) + (cf / V) * np.outer(ef, ef * [1, 1, 1, r])
    K[1, 2] += D  # the axial force turning with the axis: −Dθ on z
    K[3, 3] += N * plate.spring
    C[2, 2] -= qbar * S * aero.length**2 * aero.cmq_rest / (2 * V)  # C_mq,rest < 0: damping
    a = trim.speed_of_sound
    C[0, 0] = (2 * D / V) + qbar * aero.dca_s_dmach / a  # ∂D/∂V: m ẍ = −(∂D/∂V) ẋ
    if fix_fin:
        keep = [0, 1, 2]
        M, C, K = (X[np.ix_(keep, keep)] for X in (M, C, K))
        return PlanarModel(M=M, C=C, K=K, trim=trim, plate=plate,
                           labels=("x", "z", "theta"))
    return PlanarModel(M=M, C=C, K=K, trim=trim, plate=plate)


def planar_modes(model: PlanarModel, neutral_tol: float = 1e-6) -> list[dict]:
    """The planar model's modes (upper half-plane), fastest-growing first, named by their
    content: ``weathercock``, ``fin-torsion`` (or ``fin-flap``), ``path``, ``axial``, neutral
    ones flagged.

    Parameters
    ----------
    model : PlanarModel
        The planar model at a trim.
    neutral_tol : float
        |λ| [1/s] below which a mode is flagged ``neutral``.

    Returns
    -------
    list of dict
        Per mode (Im λ ≥ 0): ``real`` [1/s], ``imag`` [rad/s], ``frequency_hz``,
        ``damping_ratio``, ``kind``, ``neutral``; sorted by decreasing real part.
    """
    A = model.state_matrix()
    lam, vec = np.linalg.eig(A)
    n = model.M.shape[0]
    vel = vec[n:]  # velocities of each eigenvector
    ke = np.real(np.einsum("im,ij,jm->m", vel.conj(), model.M, vel))
    out = []
    for k, lm in enumerate(lam):
        if lm.imag < -1e-9 * max(1.0, abs(lm)):
            continue
        parts = np.abs(vel[:, k]) ** 2 * np.diag(model.M)
        idx = int(np.argmax(parts)) if ke[k] > 1e-300 else int(np.argmax(np.abs(vec[:n, k])))
        name = model.labels[idx]
        oscill = abs(lm.imag) > 1e-9 * max(abs(lm), 1e-12)
        kind = {"x": "axial", "z": "path" if not oscill else "weathercock",
                "theta": "weathercock" if oscill else "path",
                "delta": f"fin-{model.plate.dof}"}[name]
        wn = abs(lm)
        out.append({"real": float(lm.real), "imag": float(lm.imag),
                    "frequency_hz": float(abs(lm.imag) / (2 * np.pi)),
                    "damping_ratio": float(-lm.real / wn) if wn > 0 else 0.0,
                    "kind": kind, "neutral": bool(wn < neutral_tol)})
    return sorted(out, key=lambda d: -d["real"])


def planar_sigma(model: PlanarModel, neutral_tol: float = 1e-6) -> float:
    """σ_d of the planar model: the largest real part over its non-neutral eigenvalues.

    Parameters
    ----------
    model : PlanarModel
        The planar model at a trim.
    neutral_tol : float
        Eigenvalues with |λ| [1/s] below this are left out.

    Returns
    -------
    float
        σ_d [1/s]; NaN when every eigenvalue is neutral.
    """
    lam = model.eigenvalues()
    lam = lam[np.abs(lam) >= neutral_tol]
    return float(lam.real.max()) if lam.size else float("nan")  # as `linear.analyse`


__all__ = ["DOFS", "FinPlate", "PLANAR_FINS", "PlanarAero", "PlanarModel", "fin_plate",
           "planar_aero", "planar_fin_kind", "planar_model", "planar_modes", "planar_sigma"]
