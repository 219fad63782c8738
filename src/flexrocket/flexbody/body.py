"""`FlexibleBody`: the reduced unrestrained flexible body and its equations of motion.

State (DESIGN §8): v_B, ω_B (B components), elastic coordinates q and q̇. With a_B = v̇_B + ω_B × v_B
the inertial acceleration of the B origin in B components, the equations of motion are

    𝕄(q) [a_B; ω̇_B; q̈] + Q(ω, q, q̇) + [0; 0; f_el(q, q̇)] = [F; G; f]

(the paper's eq. 1 with the m ωˣ v term carried by a_B). 𝕄 is the mass matrix of eq. 1,

    𝕄 = [[m·1, −c_totalˣ, P], [c_totalˣ, J(q), H(q)], [Pᵀ, H(q)ᵀ, M_q]],   c_total = c + P q,

and Q the quadratic velocity vector that follows from the kinetic energy ½ wᵀ𝕄w (Lagrange's
equations in quasi-velocities; the v-dependent terms cancel exactly):

    Q_t = ω×(ω×c_total) + 2 ω×(P q̇)
    Q_r = J̇ ω + Ḣ q̇ + ω×(J ω + H q̇)
    Q_k = Σ_l (H1_l[:,k] − H1_k[:,l])·ω q̇_l − ½ ωᵀ (∂J/∂q_k) ω

F and G are the external force and moment about the B origin in B components, f the generalized
elastic forces Φᵀ·(nodal loads). f_el = K_q q + D_q q̇ (+ geometric stiffening K_G(ω, a) q).
Units: SI; lengths from the nose tip in B (x forward).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import ModelError
from ..vecmath import cross3, skew
from .inertia import InertiaTerms

SPIN_PAIRS = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))
_INERTIA_ARRAYS = ("c", "J0", "P", "H0", "Mq", "J1", "J2", "H1")


def _inertia_term(name: str, doc: str) -> property:
    """A read-only attribute of `FlexibleBody` that is its `InertiaTerms`' own ``name``."""
    return property(lambda self: getattr(self.inertia, name), doc=doc)


@dataclass(frozen=True)
class FlexibleBody:
    """Reduced-order unrestrained flexible body (all arrays SI, B axes, about the B origin).

    Inertia: ``inertia``, the `flexbody.inertia.InertiaTerms` (also read as the body's own
    ``mass`` [kg], ``c`` (3,) first moment [kg·m], ``J0`` (3,3) [kg·m²], ``P`` (3,n), ``H0``
    (3,n), ``Mq`` (n,n), ``J1`` (n,3,3), ``J2`` (n,n,3,3), ``H1`` (n,3,n), ``inertia_method``;
    `with_inertia` changes them). Elastic: ``Kq`` (n,n) [N/m per unit q], ``Dq`` (n,n) modal
    damping.
    Geometric stiffening (optional): ``Kg_spin`` (6,n,n) per ω_aω_b for the pairs xx, yy, zz,
    xy, xz, yz [per (rad/s)²]; ``Kg_accel`` (3,n,n) per unit frame acceleration a_B [per m/s²].
    Shapes at nodes: ``node_ids`` (N,), ``coords`` (N,3) [m], ``node_shapes`` (N,6,n) —
    translations and rotations of node i for unit q_k.
    """

    shape_labels: tuple[str, ...]
    inertia: InertiaTerms
    Kq: np.ndarray
    Dq: np.ndarray
    node_ids: np.ndarray
    coords: np.ndarray
    node_shapes: np.ndarray
    damping_ratios: np.ndarray
    frequencies_full_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frequencies_reduced_hz: np.ndarray = field(default_factory=lambda: np.zeros(0))
    Kg_spin: np.ndarray | None = None
    Kg_accel: np.ndarray | None = None
    groups: dict = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        n = len(self.shape_labels)
        checked = {}
        for name, shape in (("c", (3,)), ("J0", (3, 3)), ("P", (3, n)), ("H0", (3, n)),
                            ("Mq", (n, n)), ("J1", (n, 3, 3)), ("J2", (n, n, 3, 3)),
                            ("H1", (n, 3, n)), ("Kq", (n, n)), ("Dq", (n, n))):
            arr = np.asarray(getattr(self, name), dtype=float)
            if arr.shape != shape:
                raise ModelError(f"FlexibleBody.{name} has shape {arr.shape}, expected {shape}")
            checked[name] = arr
        object.__setattr__(self, "Kq", checked.pop("Kq"))
        object.__setattr__(self, "Dq", checked.pop("Dq"))
        object.__setattr__(self, "inertia", replace(self.inertia, mass=float(self.inertia.mass),
                                                    **checked))
        # Precomputed layouts so that one evaluation is a handful of small matrix products.
        # Gyroscopic tensor of the elastic equations, G[k, l, a] = H1[l, a, k] − H1[k, a, l].
        g = self.H1.transpose(2, 0, 1) - self.H1.transpose(0, 2, 1)
        self._cache["G_a"] = np.ascontiguousarray(g.transpose(2, 0, 1)).reshape(3, n * n)
        self._cache["J2_kab_l"] = np.ascontiguousarray(
            self.J2.transpose(0, 2, 3, 1).reshape(n * 9, n))  # x = (J2 · q) as (n·9)
        self._cache["J1_f"] = self.J1.reshape(n, 9)
        self._cache["H1_f"] = np.ascontiguousarray(self.H1.reshape(n, 3 * n))
        self._cache["J0_f"] = self.J0.reshape(9)

    # ------------------------------------------------------ the inertia terms
    mass = _inertia_term("mass", "Total mass [kg].")
    c = _inertia_term("c", "First moment of mass about the B origin at q = 0, (3,) [kg·m].")
    J0 = _inertia_term("J0", "Inertia tensor about the B origin at q = 0, (3, 3) [kg·m²].")
    P = _inertia_term("P", "Translational coupling of the shapes, (3, n) [kg per unit q].")
    H0 = _inertia_term("H0", "Rotational coupling of the shapes at q = 0, (3, n) [kg·m per "
                       "unit q].")
    Mq = _inertia_term("Mq", "Generalized mass of the shapes, (n, n).")
    J1 = _inertia_term("J1", "First-order change of J with q, (n, 3, 3).")
    J2 = _inertia_term("J2", "Second-order change of J with q, (n, n, 3, 3).")
    H1 = _inertia_term("H1", "First-order change of H with q, (n, 3, n).")
    inertia_method = _inertia_term("inertia_method", "How the q-dependent terms were formed: "
                                   "``exact`` or ``consistent-nodal-cross``.")

    def with_inertia(self, **changes) -> FlexibleBody:
        """This body with some inertia terms replaced (``J0=…``: `InertiaTerms`' fields).

        Parameters
        ----------
        **changes
            `InertiaTerms` field name → new value (``mass`` [kg], ``c`` [kg·m], ``J0``
            [kg·m²], ``P``, ``H0``, ``Mq``, ``J1``, ``J2``, ``H1``, ``inertia_method``), shapes
            as in the class docstring.

        Returns
        -------
        FlexibleBody
            A new body (shapes checked again); the rest is shared.
        """
        return replace(self, inertia=replace(self.inertia, **changes))

    # ----------------------------------------------------------------- sizes
    @property
    def n_q(self) -> int:
        """Number of elastic coordinates."""
        return len(self.shape_labels)

    @property
    def n_w(self) -> int:
        """Size of the velocity vector w = (v_B, ω_B, q̇)."""
        return 6 + self.n_q

    # --------------------------------------------------------- inertia terms
    def c_total(self, q: np.ndarray) -> np.ndarray:
        """First moment of mass about the B origin of the deformed body, c + P q [kg·m].

        Parameters
        ----------
        q : ndarray
            (n,) elastic coordinates.

        Returns
        -------
        ndarray
            (3,) first moment m·x_cg [kg·m], B axes.
        """
        return self.c + self.P @ q

    def _x(self, q: np.ndarray) -> np.ndarray:
        """x_k = Σ_l q_l J2_kl, as (n, 9)."""
        return (self._cache["J2_kab_l"] @ q).reshape(self.n_q, 9)

    def inertia_tensor(self, q: np.ndarray) -> np.ndarray:
        """J(q) = J₀ + Σ q_k J1_k + Σ q_k q_l J2_kl [kg·m²], about the B origin.

        Parameters
        ----------
        q : ndarray
            (n,) elastic coordinates.

        Returns
        -------
        ndarray
            (3, 3) inertia tensor [kg·m²] in B axes.
        """
        q = np.asarray(q, dtype=float)
        return (self._cache["J0_f"] + q @ (self._cache["J1_f"] + self._x(q))).reshape(3, 3)

    def H(self, q: np.ndarray) -> np.ndarray:
        """Rotation–elastic coupling H(q) = H₀ + Σ q_k H1_k (3 × n).

        Parameters
        ----------
        q : ndarray
            (n,) elastic coordinates.

        Returns
        -------
        ndarray
            (3, n) angular momentum about the B origin per unit q̇ (B axes).
        """
        return self.H0 + (np.asarray(q, dtype=float) @ self._cache["H1_f"]).reshape(3, self.n_q)

    def generalized_mass(self, q: np.ndarray) -> np.ndarray:
        """𝕄(q), (6+n)×(6+n), symmetric positive definite, for w = (v_B, ω_B, q̇).

        Parameters
        ----------
        q : ndarray
            (n,) elastic coordinates.

        Returns
        -------
        ndarray
            (6+n, 6+n) mass matrix of eq. 1 (module docstring): blocks [kg], [kg·m], [kg·m²]
            and the elastic ones.
        """
        q = np.asarray(q, dtype=float)
        n = self.n_q
        out = np.empty((6 + n, 6 + n))
        cx = skew(self.c_total(q))
        Hq = self.H(q)
        out[:3, :3] = self.mass * np.eye(3)
        out[:3, 3:6] = -cx
        out[3:6, :3] = cx
        out[:3, 6:] = self.P
        out[6:, :3] = self.P.T
        out[3:6, 3:6] = self.inertia_tensor(q)
        out[3:6, 6:] = Hq
        out[6:, 3:6] = Hq.T
        out[6:, 6:] = self.Mq
        return out

    def quadratic_velocity(self, omega: np.ndarray, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Q(ω, q, q̇) of the equations of motion (module docstring), length 6+n.

        Centrifugal, Coriolis and gyroscopic terms; with the translational unknown a_B the
        terms in v_B cancel, so v_B is not needed.

        Parameters
        ----------
        omega : ndarray
            (3,) angular velocity ω_B [rad/s], B components.
        q, qdot : ndarray
            (n,) elastic coordinates and their rates.

        Returns
        -------
        ndarray
            (6+n,) Q = (Q_t [N], Q_r [N·m] about the B origin, Q_k generalized forces).
        """
        w = np.asarray(omega, dtype=float)
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qdot, dtype=float)
        n = self.n_q
        cache = self._cache
        x = self._x(q)  # (n, 9)
        j1x = cache["J1_f"] + x
        dJ = (j1x + x.reshape(n, 3, 3).transpose(0, 2, 1).reshape(n, 9))  # ∂J/∂q_k, (n, 9)
        J = (cache["J0_f"] + q @ j1x).reshape(3, 3)
        Hq = self.H0 + (q @ cache["H1_f"]).reshape(3, n)
        Jdot = (qd @ dJ).reshape(3, 3)
        Hdot = (qd @ cache["H1_f"]).reshape(3, n)
        ct = self.c + self.P @ q
        Pqd = self.P @ qd
        out = np.empty(6 + n)
        out[:3] = cross3(w, cross3(w, ct) + 2.0 * Pqd)
        out[3:6] = Jdot @ w + Hdot @ qd + cross3(w, J @ w + Hq @ qd)
        gw = (w @ cache["G_a"]).reshape(n, n)
        out[6:] = gw @ qd - 0.5 * (dJ @ np.outer(w, w).ravel())
        return out

    def geometric_stiffness(self, omega=None, accel=None) -> np.ndarray:
        """K_G(ω, a) (n×n): stress stiffening from the steady spin ω [rad/s] and frame
        acceleration a [m/s²], linear in ω_aω_b and in a. Zero when not computed.

        Parameters
        ----------
        omega : ndarray, optional
            (3,) spin ω [rad/s], B components; None for no spin term.
        accel : ndarray, optional
            (3,) frame acceleration a_B [m/s²], B components; None for no thrust term.

        Returns
        -------
        ndarray
            (n, n) Σ ω_aω_b Kg_spin + Σ a_i Kg_accel (zero for a term not computed).
        """
        kg = np.zeros((self.n_q, self.n_q))
        if omega is not None and self.Kg_spin is not None:
            w = np.asarray(omega, dtype=float)
            coef = np.array([w[a] * w[b] for a, b in SPIN_PAIRS])
            kg += np.tensordot(coef, self.Kg_spin, axes=1)
        if accel is not None and self.Kg_accel is not None:
            kg += np.tensordot(np.asarray(accel, dtype=float), self.Kg_accel, axes=1)
        return kg

    def centrifugal_stiffness(self, omega: np.ndarray) -> np.ndarray:
        """Spin softening −∂²(½ωᵀJω)/∂q² = −ωᵀ(J2_kl + J2_lk)ω/2 (n×n): the q-linear part
        of the centrifugal generalized force, as a stiffness (negative semi-definite).

        Parameters
        ----------
        omega : ndarray
            (3,) angular velocity ω [rad/s], B components.

        Returns
        -------
        ndarray
            (n, n) symmetric stiffness, to add to K_q.
        """
        w = np.asarray(omega, dtype=float)
        ks = -np.einsum("a,klab,b->kl", w, self.J2, w)
        return 0.5 * (ks + ks.T)

    def centrifugal_load(self, omega: np.ndarray) -> np.ndarray:
        """Constant centrifugal generalized force ½ωᵀJ1_kω on the shapes (n,) [N per q].

        Parameters
        ----------
        omega : ndarray
            (3,) angular velocity ω [rad/s], B components.

        Returns
        -------
        ndarray
            (n,) generalized force, one entry per shape.
        """
        w = np.asarray(omega, dtype=float)
        return 0.5 * np.einsum("a,kab,b->k", w, self.J1, w)

    def elastic_force(self, q: np.ndarray, qdot: np.ndarray, *, omega=None,
                      accel=None) -> np.ndarray:
        """f_el = K_q q + D_q q̇ (+ K_G(ω, a) q when ω or a is given and K_G was computed).

        Parameters
        ----------
        q, qdot : ndarray
            (n,) elastic coordinates and their rates.
        omega : ndarray, optional
            (3,) spin ω [rad/s] for the geometric stiffening; None for none.
        accel : ndarray, optional
            (3,) frame acceleration a_B [m/s²] for the geometric stiffening; None for none.

        Returns
        -------
        ndarray
            (n,) elastic generalized force.
        """
        q = np.asarray(q, dtype=float)
        f = self.Kq @ q + self.Dq @ np.asarray(qdot, dtype=float)
        if omega is not None or accel is not None:
            f = f + self.geometric_stiffness(omega, accel) @ q
        return f

    def kinetic_energy(self, v: np.ndarray, omega: np.ndarray, q: np.ndarray,
                       qdot: np.ndarray) -> float:
        """½ wᵀ𝕄(q)w [J].

        Parameters
        ----------
        v : ndarray
            (3,) velocity of the B origin v_B [m/s], B components.
        omega : ndarray
            (3,) angular velocity ω_B [rad/s], B components.
        q, qdot : ndarray
            (n,) elastic coordinates and their rates.

        Returns
        -------
        float
            Kinetic energy [J].
        """
        w = np.concatenate([v, omega, qdot])
        return 0.5 * float(w @ self.generalized_mass(q) @ w)

    def strain_energy(self, q: np.ndarray) -> float:
        """½ qᵀK_q q [J].

        Parameters
        ----------
        q : ndarray
            (n,) elastic coordinates.

        Returns
        -------
        float
            Strain energy [J] (geometric stiffening not included).
        """
        return 0.5 * float(q @ self.Kq @ q)

    def momentum(self, v, omega, q, qdot) -> tuple[np.ndarray, np.ndarray]:
        """Linear momentum p and angular momentum about the B origin h, in B components.

        Parameters
        ----------
        v : ndarray
            (3,) velocity of the B origin v_B [m/s], B components.
        omega : ndarray
            (3,) angular velocity ω_B [rad/s], B components.
        q, qdot : ndarray
            (n,) elastic coordinates and their rates.

        Returns
        -------
        p : ndarray
            (3,) linear momentum [kg·m/s].
        h : ndarray
            (3,) angular momentum about the B origin [kg·m²/s].
        """
        w = np.concatenate([v, omega, qdot])
        mw = self.generalized_mass(q) @ w
        return mw[:3], mw[3:6]

    # ------------------------------------------------------------ node data
    def node_index(self, node_ids) -> np.ndarray:
        """Rows of the node tables for the given node ids.

        Parameters
        ----------
        node_ids : int or array_like of int
            Node ids.

        Returns
        -------
        ndarray
            1-D integer rows of ``node_ids``, ``coords`` and ``node_shapes``.

        Raises
        ------
        KeyError
            When an id is not a node of the body.
        """
        ids = np.atleast_1d(np.asarray(node_ids, dtype=np.int64))
        order = np.argsort(self.node_ids)
        pos = np.clip(np.searchsorted(self.node_ids[order], ids), 0, self.node_ids.size - 1)
        rows = order[pos]
        if not np.array_equal(self.node_ids[rows], ids):
            bad = ids[self.node_ids[rows] != ids]
            raise KeyError(f"nodes {bad[:5].tolist()} are not in the flexible body")
        return rows

    def node_displacements(self, q: np.ndarray, node_ids=None) -> np.ndarray:
        """(N, 6) translations [m] and rotations [rad] of the nodes for coordinates q.

        Parameters
        ----------
        q : ndarray
            (n,) elastic coordinates.
        node_ids : array_like of int, optional
            The nodes wanted; None for all, in the body's node order.

        Returns
        -------
        ndarray
            (N, 6) elastic displacements (ux, uy, uz [m], rx, ry, rz [rad]) in B axes.
        """
        shapes = self.node_shapes if node_ids is None else self.node_shapes[
            self.node_index(node_ids)]
        return shapes @ np.asarray(q, dtype=float)

    def summary(self) -> dict:
        """The reduced body's part of `flexrocket modes --reduce --json` (DESIGN §10): its
        shapes, the free-free frequencies of the full and the reduced model [Hz], ‖P‖, ‖H₀‖,
        the inertia method and the reduction's notes.

        Returns
        -------
        dict
            ``shapes`` (labels), ``reduced_frequencies_hz`` and ``full_frequencies_hz`` [Hz],
            ``P_norm``, ``H0_norm``, ``inertia_method`` and ``notes``.
        """
        return {"shapes": list(self.shape_labels),
                "reduced_frequencies_hz": self.frequencies_reduced_hz.tolist(),
                "full_frequencies_hz": self.frequencies_full_hz.tolist(),
                "P_norm": float(np.linalg.norm(self.P)), "H0_norm": float(np.linalg.norm(self.H0)),
                "inertia_method": self.inertia_method, "notes": list(self.notes)}

    def text(self) -> str:
        """The `flexrocket modes --reduce` report: the shapes, the full and reduced models'
        free-free frequencies side by side [Hz], ‖P‖ and ‖H₀‖, the notes.

        Returns
        -------
        str
            The multi-line report.
        """
        lines = [f"reduced model: {self.n_q} shapes, inertia method {self.inertia_method}"]
        lines += [f"  shape {i + 1:>2}: {label}" for i, label in enumerate(self.shape_labels)]
        lines += ["free-free frequencies, lowest first [Hz]:",
                  f"{'#':>4}  {'full model':>12}  {'reduced model':>14}"]
        full = self.frequencies_full_hz
        for i, fr in enumerate(self.frequencies_reduced_hz):
            ff = full[i] if i < full.size else np.nan
            lines.append(f"{i + 1:>4}  {ff:12.4f}  {fr:14.4f}")
        lines.append(f"‖P‖ = {np.linalg.norm(self.P):.4g}, ‖H0‖ = {np.linalg.norm(self.H0):.4g}")
        lines += [f"note: {note}" for note in self.notes]
        return "\n".join(lines)

    # ------------------------------------------------------------------ I/O
    _ARRAYS = ("c", "J0", "P", "H0", "Mq", "J1", "J2", "H1", "Kq", "Dq", "node_ids", "coords",
               "node_shapes", "damping_ratios", "frequencies_full_hz", "frequencies_reduced_hz")

    def save(self, path: str | os.PathLike) -> None:
        """Write to ``path`` (.npz), atomically.

        Parameters
        ----------
        path : str or os.PathLike
            Destination file (written through a temporary file, then renamed).
        """
        out = {k: np.asarray(getattr(self, k)) for k in self._ARRAYS}
        for k in ("Kg_spin", "Kg_accel"):
            if getattr(self, k) is not None:
                out[k] = getattr(self, k)
        meta = {
            "format": "flexrocket-flexiblebody", "version": 1, "mass": self.mass,
            "shape_labels": list(self.shape_labels), "inertia_method": self.inertia_method,
            "notes": list(self.notes),
            "groups": {g: np.asarray(v).tolist() for g, v in self.groups.items()},
        }
        out["meta_json"] = np.asarray([json.dumps(meta)])
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez_compressed(tmp, **out)

    @classmethod
    def load(cls, path: str | os.PathLike) -> FlexibleBody:
        """Read a body written by :meth:`save`.

        Parameters
        ----------
        path : str or os.PathLike
            The .npz file.

        Returns
        -------
        FlexibleBody
            The body as saved.

        Raises
        ------
        ModelError
            When the file cannot be read or is not a flexrocket flexible-body file.
        """
        path = Path(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta_json"][0]))
                if meta.get("format") != "flexrocket-flexiblebody":
                    raise ModelError(f"{path}: not a flexrocket flexible-body file")
                arrays = {k: data[k] for k in cls._ARRAYS}
                for k in ("Kg_spin", "Kg_accel"):
                    arrays[k] = data[k] if k in data else None
        except (OSError, KeyError, ValueError) as exc:
            raise ModelError(f"{path}: cannot read a flexible body ({exc})") from exc
        inertia = InertiaTerms(mass=float(meta["mass"]),
                               inertia_method=meta["inertia_method"],
                               **{k: arrays.pop(k) for k in _INERTIA_ARRAYS})
        return cls(
            shape_labels=tuple(meta["shape_labels"]), inertia=inertia,
            notes=tuple(meta["notes"]),
            groups={g: np.asarray(v, dtype=np.int64) for g, v in meta["groups"].items()},
            **arrays,
        )


__all__ = ["FlexibleBody", "SPIN_PAIRS"]
