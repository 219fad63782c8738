"""One FE fin, root-clamped, as a flutter model: its modes on aerodynamic strips.

The modes are the fin's own (`fem.modal.clamped_modes` with every DOF outside the fin held, so
the root is clamped to a rigid body). The strips are laid over the fin set's planform from the
vehicle file (root at the body radius, leading edge swept, chord tapered), ``n_strips`` of equal
width from root to tip, with Gauss points along each chord. Each mode's displacement normal to
the fin plane is interpolated from the fin's FE nodes to those points (C¹ Clough–Tocher
interpolation over the planform, the clamped root line as w = 0, nearest node outside the
nodes' hull), and a cubic least-squares fit along each chord gives w and ∂w/∂ξ there. The fin
plane and its span direction come from the nodes themselves, so an imported model's fin works
as long as its group lies on the planform the vehicle file describes.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CloughTocher2DInterpolator, NearestNDInterpolator

from ..errors import ConfigError, ModelError
from ..fem.modal import ModalResult, clamped_modes, fin_root_dofs
from ..fem.model import FEModel
from ..geometry import FinSet, Vehicle
from .pk import ModalStructure
from .strips import LiftingStrips, chord_points
from .tn4197 import FinPlanform

CHORD_FIT_DEGREE = 3
STRUCTURAL_DAMPING = 0.01  # modal ζ_s (g = 0.02), the usual flutter-clearance allowance


@dataclass(frozen=True)
class FinFlutterModel:
    """A fin set's flutter model: one of its fins (``group``), its modes as a
    `ModalStructure` and on `LiftingStrips`, its planform and material shear modulus [Pa]."""

    fin_set: int
    group: str
    structure: ModalStructure | None  # None: a TN 4197-only model (`tn4197_fin_model`)
    strips: LiftingStrips | None
    planform: FinPlanform
    shear_modulus: float
    frequencies_hz: np.ndarray


def tn4197_fin_model(vehicle: Vehicle, fin_set: int) -> FinFlutterModel:
    """Fin set ``fin_set`` (0-based) for the TN 4197 estimate alone: its equivalent trapezoid
    and shear modulus, no FE modes.

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle.
    fin_set : int
        Index of the fin set, 0-based.

    Returns
    -------
    FinFlutterModel
        ``structure`` and ``strips`` None, no frequencies; ``fin_set`` 1-based and ``group`` the
        set's first fin as meshed (``"fin-<n>"``).
    """
    fs = vehicle.fins[fin_set]
    first = 1 + sum(f.count for f in vehicle.fins[:fin_set])  # its first fin, as meshed
    return FinFlutterModel(
        fin_set=fin_set + 1, group=f"fin-{first}", structure=None, strips=None,
        planform=FinPlanform(fs.root_chord, fs.tip_chord, fs.span, fs.thickness),
        shear_modulus=fs.material.G, frequencies_hz=np.zeros(0))


def fin_groups_of_sets(model: FEModel, vehicle: Vehicle) -> list[list[str]]:
    """The fin groups of each fin set, in order: set 1 owns the first ``count`` groups.

    Parameters
    ----------
    model : fem.model.FEModel
        The FE model, its fin groups in vehicle order.
    vehicle : geometry.Vehicle
        The vehicle whose fin sets the groups belong to.

    Returns
    -------
    list of list of str
        The group names of each fin set.

    Raises
    ------
    ModelError
        If the number of fin groups differs from the vehicle's number of fins.
    """
    groups = model.fin_groups
    need = sum(fs.count for fs in vehicle.fins)
    if len(groups) != need:
        raise ModelError(f"the FE model has {len(groups)} fin groups ({groups}) but the vehicle's "
                         f"fin sets have {need} fins")
    out, k = [], 0
    for fs in vehicle.fins:
        out.append(groups[k:k + fs.count])
        k += fs.count
    return out


def fin_frame(coords: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(e_r, e_t): span and normal directions of a fin from its node positions (B axes).

    Parameters
    ----------
    coords : ndarray
        The fin's node positions in B [m], shape ``(n_nodes, 3)``.

    Returns
    -------
    e_r : ndarray
        Unit span direction (radial, in the y–z plane), shape ``(3,)``.
    e_t : ndarray
        Unit normal x × e_r, shape ``(3,)``.

    Raises
    ------
    ModelError
        If the nodes are centred on the body axis.
    """
    yz = coords[:, 1:].mean(axis=0)
    if np.linalg.norm(yz) < 1e-12:
        raise ModelError("fin nodes are centred on the body axis: cannot find the span direction")
    e_r = np.array([0.0, *yz]) / np.linalg.norm(yz)
    e_t = np.cross([1.0, 0.0, 0.0], e_r)
    return e_r, e_t


def normal_displacement(model: FEModel, nodes: np.ndarray, shapes: np.ndarray,
                        e_t: np.ndarray) -> np.ndarray:
    """(n_nodes, n_modes) displacement along ``e_t`` of each node in each mode.

    Parameters
    ----------
    model : fem.model.FEModel
        The FE model (its DOF table).
    nodes : ndarray
        Node ids, sorted ascending (a group's), shape ``(n_nodes,)``.
    shapes : ndarray
        Mode shapes over the model's DOFs, shape ``(n_dof, n_modes)``.
    e_t : ndarray
        The direction, B axes, shape ``(3,)``.

    Returns
    -------
    ndarray
        Translation along ``e_t`` of each node in each mode (the shapes' units, [m] per unit
        modal coordinate), shape ``(n_nodes, n_modes)``.
    """
    out = np.zeros((nodes.size, shapes.shape[1]))
    sel = np.nonzero(np.isin(model.dofs[:, 0], nodes) & (model.dofs[:, 1] <= 3))[0]
    rows = np.searchsorted(nodes, model.dofs[sel, 0])  # group node ids are sorted
    np.add.at(out, rows, e_t[model.dofs[sel, 1] - 1][:, None] * shapes[sel])
    return out


def planform_displacement(model: FEModel, vehicle: Vehicle, fin_set: int, group: str,
                          shapes: np.ndarray, station: np.ndarray, radial: np.ndarray
                          ) -> np.ndarray:
    """(n_points, n_shapes): the displacement normal to the fin plane of ``group`` (a fin of
    set ``fin_set``, 0-based) in each of ``shapes`` (n_dof × n_shapes) at planform points
    (``station`` [m aft of the nose tip], ``radial`` [m from the axis]): C¹ Clough–Tocher
    interpolation of its nodes' values over the planform, the clamped root line as w = 0,
    the nearest node outside the nodes' hull (module docstring).

    Parameters
    ----------
    model : fem.model.FEModel
        The FE model.
    vehicle : geometry.Vehicle
        The vehicle (the fin set's planform and root radius).
    fin_set : int
        Index of the fin set, 0-based.
    group : str
        The fin's node group.
    shapes : ndarray
        Shapes over the model's DOFs, shape ``(n_dof, n_shapes)``.
    station : ndarray
        Stations of the points [m aft of the nose tip], any shape (raveled).
    radial : ndarray
        Radial distances of the points from the body axis [m], as ``station``.

    Returns
    -------
    ndarray
        Normal displacement w along the fin normal e_t, shape ``(n_points, n_shapes)``.

    Raises
    ------
    ModelError
        If the fin's nodes do not lie on the vehicle's planform (span off by more than 5 %).
    """
    fs = vehicle.fins[fin_set]
    nodes = model.groups[group]
    xyz = model.coords[model.node_rows(nodes)]
    e_r, e_t = fin_frame(xyz)
    s_node, r_node = -xyz[:, 0], xyz @ e_r
    w_node = normal_displacement(model, nodes, shapes, e_t)
    R = vehicle.fin_root_radius(fin_set)
    lo, hi = r_node.min() - R, r_node.max() - R
    if lo < -0.05 * fs.span or hi > 1.05 * fs.span:
        raise ModelError(f"{group}: its nodes span {lo:.4g}–{hi:.4g} m from the body radius "
                         f"{R:.4g} m, but fin set {fin_set + 1} has a span of {fs.span:.4g} m: "
                         "the FE fin and the vehicle file disagree")
    root_s = np.linspace(fs.position, fs.position + fs.root_chord, 32)
    pts = np.vstack([np.column_stack([s_node, r_node]),
                     np.column_stack([root_s, np.full_like(root_s, R)])])
    vals = np.vstack([w_node, np.zeros((root_s.size, w_node.shape[1]))])
    scale = np.array([fs.root_chord, fs.span])  # interpolate in planform-normalized axes
    q_pts = np.column_stack([np.ravel(station), np.ravel(radial)]) / scale
    w = CloughTocher2DInterpolator(pts / scale, vals)(q_pts)
    miss = ~np.isfinite(w).all(axis=1)
    if miss.any():
        w[miss] = NearestNDInterpolator(pts / scale, vals)(q_pts[miss])
    return w


def _strip_layout(fs: FinSet, root_radius: float, n_strips: int, n_gauss: int):
    eta_edges = np.linspace(0.0, 1.0, n_strips + 1)
    eta = 0.5 * (eta_edges[1:] + eta_edges[:-1])
    shape = fs.shape()  # the exact planform: trapezoid, elliptical or free-form
    chord = np.maximum(shape.chord(eta), 1e-9 * fs.root_chord)
    le = fs.position + shape.leading_edge(eta)
    width = np.diff(eta_edges) * fs.span
    xi, wq = chord_points(0.5 * chord, n_gauss)
    station = (le + 0.5 * chord)[:, None] + xi  # flow runs aft: ξ aft = station up
    radial = np.broadcast_to((root_radius + eta * fs.span)[:, None], xi.shape)
    return width, 0.5 * chord, xi, wq, station, radial, eta * fs.span


def fin_flutter_model(model: FEModel, vehicle: Vehicle, fin_set: int, *, n_modes: int = 6,
                      n_strips: int = 24, n_gauss: int = 8,
                      damping_ratio: float = STRUCTURAL_DAMPING,
                      modes: ModalResult | None = None, group: str | None = None
                      ) -> FinFlutterModel:
    """The flutter model of fin set ``fin_set`` (0-based) from its first fin (or ``group``).

    Parameters
    ----------
    model : fem.model.FEModel
        The vehicle's FE model.
    vehicle : geometry.Vehicle
        The vehicle (planform, root radius, material).
    fin_set : int
        Index of the fin set, 0-based.
    n_modes : int
        Root-clamped modes to compute (ignored when ``modes`` is given).
    n_strips : int
        Strips of equal width from root to tip.
    n_gauss : int
        Gauss points along each strip's chord.
    damping_ratio : float
        Structural damping ratio ζ_s of every mode.
    modes : fem.modal.ModalResult, optional
        The fin's modes over the model's DOFs; None: the root-clamped modes of ``group``.
    group : str, optional
        The fin's node group; None: the set's first fin.

    Returns
    -------
    FinFlutterModel
        The fin's `ModalStructure` (mass-normalized: M = I, K = diag ω², C = diag 2ζω), its
        `LiftingStrips`, TN 4197 planform, shear modulus [Pa] and frequencies [Hz].

    Raises
    ------
    ConfigError
        A free-form outline with several chord pieces at one span station.
    ModelError
        FE fin groups that do not match the vehicle's fin sets or planform.
    """
    fs = vehicle.fins[fin_set]
    if not fs.shape().single_chord:
        raise ConfigError(
            f"fin set {fin_set + 1}: the modal flutter analysis lays the fin out in chordwise "
            "strips, one chord per span station, and this free-form outline has stations "
            "with several chord pieces (a notch or fork); use the TN 4197 estimate "
            "(method 'tn4197'), which takes its equivalent trapezoid")
    group = group or fin_groups_of_sets(model, vehicle)[fin_set][0]
    if modes is None:
        modes = clamped_modes(model, ~fin_root_dofs(model, group), n_modes,
                              label=f"{group} root clamped")
    R = vehicle.fin_root_radius(fin_set)
    width, b, xi, wq, st, rad, y = _strip_layout(fs, R, n_strips, n_gauss)
    w = planform_displacement(model, vehicle, fin_set, group, modes.shapes, st.ravel(),
                              rad.ravel()).reshape(*xi.shape, -1)
    # cubic fit along each chord: smooth w and its slope at the Gauss points
    u = xi / b[:, None]
    V = np.stack([u**k for k in range(CHORD_FIT_DEGREE + 1)], axis=-1)  # (n_s, n_g, d+1)
    coef = np.stack([np.linalg.lstsq(V[j], w[j], rcond=None)[0] for j in range(xi.shape[0])])
    w_fit = np.einsum("sgk,skm->sgm", V, coef)
    dV = np.stack([k * u ** max(k - 1, 0) for k in range(CHORD_FIT_DEGREE + 1)], axis=-1)
    w_xi = np.einsum("sgk,skm->sgm", dV, coef) / b[:, None, None]
    strips = LiftingStrips(width, b, xi, wq, w_fit, w_xi, y)
    omega = np.sqrt(np.maximum(modes.eigenvalues, 0.0))
    names = tuple(f"{i + 1}:{k}" for i, k in enumerate(modes.kinds))
    structure = ModalStructure.from_modes(omega, names, damping_ratio)
    return FinFlutterModel(
        fin_set=fin_set + 1, group=group, structure=structure, strips=strips,
        planform=FinPlanform(fs.root_chord, fs.tip_chord, fs.span, fs.thickness),
        shear_modulus=fs.material.G, frequencies_hz=omega / (2 * np.pi))


__all__ = ["CHORD_FIT_DEGREE", "FinFlutterModel", "STRUCTURAL_DAMPING", "fin_flutter_model",
           "fin_frame", "fin_groups_of_sets", "normal_displacement", "planform_displacement",
           "tn4197_fin_model"]
