"""The calibrated planar fin (``--planar-fin calibrated``): the planar model's fin DOF given the
FE fin's own stiffness and inertia, so that the planar and detailed models share the fin and
differ only in what the paper says they differ in (the body's flexibility, the 3-D body–fin
coupling, the mode shapes).

The planar fin is a rigid plate twisting by δ about a spanwise axis (or flapping by δ about its
root). Calibrated, δ is the amplitude of the FE fin's own root-clamped torsion (or flap) mode φ
— one Rayleigh–Ritz coordinate — scaled so that δ = 1 is a unit twist of the mean aerodynamic
chord (MAC) [rad] (for the flap: a deflection at the MAC of y_MAC, i.e. a unit rotation about
the root). With w(ξ) the mode's displacement normal to the fin plane along the MAC (ξ ahead of
the CG; `aeroelastic.finmodel.planform_displacement`, fitted by a straight line), b = dw/dξ
its twist and ξ_ea = ξ_mid − w_mid/b where it crosses zero (its elastic axis there); φ̃ = φ/b
(flap: φ̃ = φ y_MAC / w_mid). For a mass-normalized φ of frequency ω the planar plate's terms
(`planar.FinPlate`) are then exact energies of φ̃ on the FE mass and stiffness:

    S₂ = φ̃ᵀ M φ̃,   k = ω² S₂,   S₁ = φ̃ᵀ M T,   S_ξ = φ̃ᵀ M R,

T the rigid translation along the fin's normal and R the rigid rotation about x̂ × normal through
the CG (the pitch that moves a point ξ ahead of the CG by ξ). The fin plate alone (body held)
then vibrates at the FE fin's frequency, and the coupling to the rigid body is the mode's own.

The fin is taken at any thickness t from the model's thickness split restricted to the fin's
DOF, K(t) = K₀ + t K₁ + t³ K₃ and likewise M (meshed models): a `FinCalibration` is small and
dense, so a sweep's workers carry it instead of the FE model. An imported model, without a
split, gives the fin at its own thickness only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import ConfigError, ModelError
from ..geometry import Vehicle
from .planar import DOFS, FinPlate, fin_plate, planar_fin_kind

N_MODES = 6  # root-clamped fin modes searched for the flap and the torsion
N_CHORD = 21  # points along the MAC where the mode's displacement is read


@dataclass(frozen=True)
class FinCalibration:
    """One fin (``group``, of set ``set_index``) restricted to its root-clamped DOF: the
    thickness parts of its stiffness and mass (``K``, ``M``: (3, n, n) for the powers t⁰, t¹,
    t³), the same parts of M times the rigid translation along its normal (``m_t``: (3, n)) and
    times the rigid rotation about x̂ × normal through the B origin (``m_r``: (3, n)), the
    operator ``w_mac`` (2, n) giving a shape's (displacement at the MAC's mid-chord [m], twist
    dw/dξ there [rad]) from its values on those DOF, the MAC's spanwise station ``y_mac`` [m
    from the root], its chord ``c_mac`` [m] and mid-chord station ``mid_mac`` [m from the nose
    tip]; ``thickness`` the model's own [m] and ``split`` whether other thicknesses can be
    taken. The fin's modes are solved once per thickness and kept (`fin_modes`)."""

    group: str
    set_index: int
    K: np.ndarray
    M: np.ndarray
    m_t: np.ndarray
    m_r: np.ndarray
    w_mac: np.ndarray
    y_mac: float
    c_mac: float
    mid_mac: float
    thickness: float
    split: bool
    _modes: dict = field(default_factory=dict, compare=False, repr=False)

    def matrices(self, thickness: float) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray]:
        """(K, M, M·T, M·R_origin) of the fin at plate ``thickness`` [m].

        Parameters
        ----------
        thickness : float
            Fin plate thickness [m]; without a split, only the model's own.

        Returns
        -------
        K, M : ndarray
            Stiffness and mass on the fin's root-clamped DOF, ``(n, n)``.
        m_t : ndarray
            M times the rigid translation along the fin's normal, ``(n,)``.
        m_r : ndarray
            M times the rigid rotation about x̂ × normal through the B origin, ``(n,)``.

        Raises
        ------
        ConfigError
            Another thickness than the model's own without a thickness split.
        """
        if not self.split and not np.isclose(thickness, self.thickness, rtol=1e-9):
            raise ConfigError(
                f"the calibrated planar fin: the FE model has no fin-thickness split (only "
                f"meshed models do), so its fin is known at {self.thickness * 1e3:.4g} mm only, "
                f"not {thickness * 1e3:.4g} mm")
        p = np.array([1.0, thickness, thickness**3]) if self.split else np.array([1.0, 0, 0])
        return (np.tensordot(p, self.K, 1), np.tensordot(p, self.M, 1),
                p @ self.m_t, p @ self.m_r)


def _restricted(A: sp.spmatrix, rows: np.ndarray) -> np.ndarray:
    return sp.csr_matrix(A)[rows][:, rows].toarray()


def fin_calibration(model, vehicle: Vehicle, set_index: int = 0) -> FinCalibration:
    """The `FinCalibration` of the first fin of set ``set_index`` (0-based) of ``model`` (the
    FE model whose fin groups the vehicle's fin sets own, `aeroelastic.finmodel`).

    Parameters
    ----------
    model : fem.model.FEModel
        The vehicle's FE model (with a thickness split for other thicknesses than its own).
    vehicle : geometry.Vehicle
        The parametric vehicle: the fin set's planform gives the MAC.
    set_index : int
        The fin set (0-based).

    Returns
    -------
    FinCalibration
        The fin's thickness parts of K and M on its root-clamped DOF, the rigid-motion
        products and the MAC read-out.

    Raises
    ------
    ModelError
        No DOF of the fin is free with its root clamped.
    """
    from ..aeroelastic.finmodel import fin_frame, fin_groups_of_sets, planform_displacement
    from ..fem.modal import fin_root_dofs

    fs = vehicle.fins[set_index]
    group = fin_groups_of_sets(model, vehicle)[set_index][0]
    rows = np.flatnonzero(fin_root_dofs(model, group))
    if rows.size == 0:
        raise ModelError(f"{group}: no DOF free when its root is clamped")
    split = model.thickness_split
    if split is not None:
        zero = sp.csr_matrix(model.K.shape)
        K1 = sum((p.K1 for p in split.parts), zero)
        K3 = sum((p.K3 for p in split.parts), zero)
        M1 = sum((p.M1 for p in split.parts), zero)
        M3 = sum((p.M3 for p in split.parts), zero)
        parts = [(split.K0, split.M0), (K1, M1), (K3, M3)]
        thickness = float(split.parts[set_index].thickness)
    else:
        parts = [(model.K, model.M)]
        thickness = float(fs.thickness)
    xyz = model.coords[model.node_rows(model.groups[group])]
    _, e_t = fin_frame(xyz)
    R = model.rigid_body_fields()
    translation = R[:, :3] @ e_t
    rotation = R[:, 3:] @ np.cross([1.0, 0.0, 0.0], e_t)  # about the B origin
    K = np.zeros((3, rows.size, rows.size))
    M = np.zeros_like(K)
    m_t = np.zeros((3, rows.size))
    m_r = np.zeros_like(m_t)
    for k, (Kp, Mp) in enumerate(parts):
        K[k] = _restricted(Kp, rows)
        M[k] = _restricted(Mp, rows)
        m_t[k] = (sp.csr_matrix(Mp) @ translation)[rows]
        m_r[k] = (sp.csr_matrix(Mp) @ rotation)[rows]
    # the MAC: of the equivalent trapezoid (the planar model's), read on the planform
    lam = fs.tip_chord / fs.root_chord
    y_mac = fs.span / 3 * (1 + 2 * lam) / (1 + lam)
    c_mac = 2 / 3 * fs.root_chord * (1 + lam + lam**2) / (1 + lam)
    le_mac = fs.position + fs.sweep * y_mac / fs.span
    mid = le_mac + 0.5 * c_mac
    station = le_mac + np.linspace(0.02, 0.98, N_CHORD) * c_mac
    radial = np.full(N_CHORD, vehicle.fin_root_radius(set_index) + y_mac)
    unit = np.zeros((model.n_dof, rows.size))
    unit[rows, np.arange(rows.size)] = 1.0
    w = planform_displacement(model, vehicle, set_index, group, unit, station, radial)
    # a straight line w = w_mid + b ξ' through the chord (ξ' = mid − station, forward)
    V = np.column_stack([np.ones(N_CHORD), mid - station])
    fit = np.linalg.pinv(V) @ w  # (2, n): (w_mid, b) per unit DOF value
    return FinCalibration(group=group, set_index=set_index, K=K, M=M, m_t=m_t, m_r=m_r,
                          w_mac=fit, y_mac=float(y_mac), c_mac=float(c_mac), mid_mac=float(mid),
                          thickness=thickness, split=split is not None)


def fin_modes(calib: FinCalibration, thickness: float, n: int = N_MODES):
    """(ω² [rad²/s²], mass-normalized shapes (n_dof_fin × n), their (w_mid, twist) at the
    MAC (2 × n)) of the root-clamped fin at ``thickness`` [m], lowest first: solved once per
    thickness (a sweep's row asks again at every Mach).

    Parameters
    ----------
    calib : FinCalibration
        The fin; its cache keeps the result.
    thickness : float
        Fin plate thickness [m].
    n : int
        Modes wanted (at most the fin's DOF count).

    Returns
    -------
    lam : ndarray
        ω² [rad²/s²], ``(k,)``.
    phi : ndarray
        Mass-normalized shapes on the fin's DOF, ``(n_dof_fin, k)``.
    at_mac : ndarray
        ``(2, k)``: each shape's displacement at the MAC's mid-chord [m] and its twist dw/dξ
        there [rad].
    """
    from ..fem.modal import solve_eigen

    key = (float(thickness), int(n))
    if key not in calib._modes:
        K, M, _, _ = calib.matrices(thickness)
        lam, phi = solve_eigen(sp.csr_matrix(K), sp.csr_matrix(M), min(n, K.shape[0]))
        calib._modes[key] = (lam, phi, calib.w_mac @ phi)
    return calib._modes[key]


def calibrated_plate(calib: FinCalibration, vehicle: Vehicle, cg_station: float,
                     thickness: float | None = None, dof: str = "torsion") -> FinPlate:
    """The planar model's `FinPlate` with the FE fin's own stiffness and inertia (module
    docstring) at plate ``thickness`` [m] (default the fin set's), about the CG at
    ``cg_station`` [m]: ``dof`` ``torsion`` calibrates the twist on the fin's first mode whose
    motion at the MAC is mostly twist (|b| c/2 > |w_mid|), ``flap`` the flap on its first mode
    that is mostly deflection.

    Parameters
    ----------
    calib : FinCalibration
        The FE fin.
    vehicle : geometry.Vehicle
        The vehicle: the fin set's equivalent count and plate mass (`planar.fin_plate`).
    cg_station : float
        The CG's station [m aft of the nose tip].
    thickness : float, optional
        Fin plate thickness [m]; None: the fin set's.
    dof : str
        ``torsion`` or ``flap``.

    Returns
    -------
    planar.FinPlate
        The plate with the FE mode's moments of mass S₁ [kg·m], S₂, S_ξ [kg·m²], its spring
        k = ω² S₂ [N·m/rad] and (torsion) its elastic axis [m ahead of the CG].

    Raises
    ------
    ConfigError
        An unknown ``dof``, or a thickness the calibration cannot give.
    ModelError
        None of the lowest `N_MODES` fin modes is of the kind asked.
    """
    if dof not in DOFS:
        raise ConfigError(f"planar fin: expected a dof of {' or '.join(DOFS)}, got {dof!r}")
    fs = vehicle.fins[calib.set_index]
    t = fs.thickness if thickness is None else float(thickness)
    strip = fin_plate(vehicle, cg_station, t, calib.set_index, dof=dof)  # count, mass, span_ref
    lam, phi, at_mac = fin_modes(calib, t)
    w_mid, twist = at_mac
    twisting = np.abs(twist) * 0.5 * calib.c_mac > np.abs(w_mid)
    pick = np.flatnonzero(twisting if dof == "torsion" else ~twisting)
    if pick.size == 0:
        raise ModelError(f"{calib.group}: none of its {lam.size} lowest root-clamped modes is a "
                         f"{'torsion' if dof == 'torsion' else 'flap'} mode at the MAC")
    k = int(pick[0])
    scale = 1.0 / twist[k] if dof == "torsion" else calib.y_mac / w_mid[k]
    shape = phi[:, k] * scale  # δ = 1: a unit twist of the MAC, or a unit flap rotation
    _, M, m_t, m_r = calib.matrices(t)
    x_cg = -cg_station  # B axes: x forward from the nose tip
    second = float(shape @ M @ shape)
    first = float(shape @ m_t)
    cross = float(shape @ (m_r - x_cg * m_t))  # the pitch about the CG, not the origin
    xi_mid = cg_station - calib.mid_mac
    xi_ea = xi_mid - w_mid[k] / twist[k] if dof == "torsion" else strip.xi_ea
    return FinPlate(count=strip.count, thickness=t, dof=dof, mass=strip.mass, first=first,
                    second=second, cross=cross, spring=float(lam[k]) * second,
                    xi_ea=float(xi_ea), span_ref=calib.y_mac)


def planar_plate(vehicle, cg_station: float, planar_dof: str, calibration=None):
    """The planar model's `FinPlate` named by ``planar_dof`` (`planar.PLANAR_FINS`): the strip
    formulas', or with ``calibrated`` the FE fin's own (`fincalibration`, from
    ``calibration``), at the vehicle's fin thickness.

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle.
    cg_station : float
        The CG's station [m aft of the nose tip].
    planar_dof : str
        The planar fin's name (`planar.PLANAR_FINS`).
    calibration : FinCalibration, optional
        The FE fin; needed for the ``calibrated`` kinds.

    Returns
    -------
    planar.FinPlate
        The plate of the strip formulas or of the FE fin.

    Raises
    ------
    ConfigError
        A calibrated kind without ``calibration``.
    """
    dof, calibrated = planar_fin_kind(planar_dof)
    if not calibrated:
        return fin_plate(vehicle, cg_station, dof=dof)
    if calibration is None:
        raise ConfigError("the calibrated planar fin needs the FE fin (a FinCalibration)")
    return calibrated_plate(calibration, vehicle, cg_station, dof=dof)


__all__ = ["FinCalibration", "N_CHORD", "N_MODES", "calibrated_plate", "fin_calibration",
           "fin_modes", "planar_plate"]
