"""Shape selection and model reduction: FEModel → `FlexibleBody` (DESIGN §6, paper §2.1.3).

A reduction spec names the shapes, items joined by ``+`` (or ``;``):

* ``free-free:N`` — the first N elastic free-free modes;
* ``free-free:bending-y,bending-z,torsion`` — the first free-free mode of each named kind
  (kinds as `fem.identify` names them: bending-y, bending-z, torsion, axial, fin-flap, …);
* ``fin-root-clamped:flap,torsion`` — for every fin, its first root-clamped flapping and
  torsion modes (``fin-root-clamped:N``: the first N of each fin);
* ``static:accel-x|accel-y|accel-z|spin-x|spin-y|spin-z`` — the static (inertia-relieved)
  deflection under a unit acceleration field or the centrifugal load of a unit spin;
* user vectors (n_dof × k arrays) through the Python API.

The shapes are mass-orthonormalized in order (modified Gram–Schmidt in the M inner product).
A vector that lies (within ``tol``) in the span of the rigid motions is dropped as rigid; one that
lies in the span of the rigid motions and the shapes before it is dropped as dependent; the
dropped ones are listed in the body's notes. Rigid content of the kept shapes is *not*
projected out: free-free modes have none (P = 0, H₀ = 0: mean axes), root-clamped fin modes do,
and the body couples through it.
"""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np
import scipy.linalg as sla

from ..errors import ConfigError
from ..fem.modal import fin_root_clamped_modes, free_free_modes, known_free_free
from ..fem.model import FEModel
from .body import FlexibleBody
from .inertia import inertia_terms
from .static import static_deflection, support_dofs  # noqa: F401  (re-exported)

DEFAULT_DAMPING = 0.02
FIN_KIND = {"flap": "fin-flap", "torsion": "fin-torsion", "inplane": "fin-inplane"}


def _items(spec: str | Sequence[str]) -> list[tuple[str, str]]:
    parts = [spec] if isinstance(spec, str) else list(spec)
    out = []
    for part in parts:
        for item in re.split(r"[+;]", part):
            item = item.strip()
            if not item:
                continue
            kind, _, args = item.partition(":")
            out.append((kind.strip().lower(), args.strip()))
    if not out:
        raise ConfigError("reduction spec is empty; e.g. 'free-free:6+fin-root-clamped:flap'")
    return out


FREE_FREE_SEARCH = (40, 120, 360)  # mode counts searched in turn for a named free-free kind


def _free_free_shapes(model: FEModel, args: str, cache: dict):
    if args.isdigit():
        n = int(args)
        if n < 1:
            raise ConfigError("free-free:N needs N ≥ 1")
        res = known_free_free(model, n) or free_free_modes(model, n)
        return [(res.shapes[:, res.n_rigid + j], f"free-free {j + 1} ({res.kinds[res.n_rigid + j]}"
                 f", {res.frequencies_hz[res.n_rigid + j]:.2f} Hz)") for j in range(n)]
    wanted = [a.strip() for a in args.split(",") if a.strip()]
    if not wanted:
        raise ConfigError("free-free: give a count or kinds, e.g. free-free:bending-y,torsion")
    out = []
    for kind in wanted:
        # The lowest mode of each kind: among the first 40 modes, else 120, else 360 (thin
        # fins put many fin modes below the body's torsion).
        known = known_free_free(model, 1)  # the lowest modes found already may hold it
        hits = [] if known is None else [j for j in range(known.n_rigid, len(known.kinds))
                                         if known.kinds[j] == kind]
        res = known
        for want in () if hits else FREE_FREE_SEARCH:
            count = max(1, min(want, model.n_dof - 9))
            res = known_free_free(model, count) or free_free_modes(model, count)
            hits = [j for j in range(res.n_rigid, len(res.kinds)) if res.kinds[j] == kind]
            if hits or count < want:
                break
        if not hits:
            found = sorted(set(res.kinds[res.n_rigid:]))
            raise ConfigError(
                f"free-free:{kind}: no such mode among the first {count} free-free modes "
                f"(kinds found: {', '.join(found)})"
            )
        j = hits[0]
        out.append((res.shapes[:, j], f"free-free {kind} ({res.frequencies_hz[j]:.2f} Hz)"))
    return out


def _fin_shapes(model: FEModel, args: str, cache: dict):
    per_fin = cache.setdefault("fin", fin_root_clamped_modes(model, 12))
    out = []
    if args.isdigit():
        n = int(args)
        for fin, res in per_fin.items():
            out += [(res.shapes[:, j], f"{fin} root-clamped {j + 1} ({res.kinds[j]}, "
                     f"{res.frequencies_hz[j]:.2f} Hz)") for j in range(min(n, len(res.kinds)))]
        return out
    wanted = [a.strip() for a in args.split(",") if a.strip()]
    for w in wanted:
        if w not in FIN_KIND:
            raise ConfigError(
                f"fin-root-clamped:{w}: unknown fin mode kind; expected {', '.join(FIN_KIND)} "
                "or a count"
            )
    for fin, res in per_fin.items():
        for w in wanted:
            hits = [j for j, k in enumerate(res.kinds) if k == FIN_KIND[w]]
            if not hits:
                raise ConfigError(f"fin-root-clamped:{w}: {fin} has no {FIN_KIND[w]} mode among "
                                  "its first 12 root-clamped modes")
            j = hits[0]
            out.append((res.shapes[:, j], f"{fin} {w} ({res.frequencies_hz[j]:.2f} Hz)"))
    return out


def _static_shapes(model: FEModel, args: str):
    from .fields import cross_operators, rotation_field, translation_field

    m = re.fullmatch(r"(accel|spin)-([xyz])", args)
    if not m:
        raise ConfigError(
            f"static:{args}: unknown load; expected accel-x|y|z or spin-x|y|z"
        )
    axis = "xyz".index(m.group(2))
    if m.group(1) == "accel":
        load = -(model.M @ translation_field(model)[:, axis])
    else:
        # Centrifugal load of a unit spin: −M (ω × (ω × x)) field.
        w = np.eye(3)[axis]
        rigid = rotation_field(model) @ w  # ω × x on translations, ω on rotations
        field = cross_operators(model, rigid[:, None])[0] @ w  # ω × (ω × x) per triplet
        load = -(model.M @ field)
    try:
        return [(static_deflection(model, load), f"static {args}")]
    except ConfigError as exc:
        raise ConfigError(f"static:{args}: {exc}") from None


def reduce_model(
    model: FEModel,
    spec: str | Sequence[str] | None = None,
    *,
    vectors: np.ndarray | None = None,
    vector_labels: Sequence[str] | None = None,
    damping: float | Sequence[float] = DEFAULT_DAMPING,
    tol: float = 1e-6,
    geometric: bool = False,
) -> FlexibleBody:
    """Build the reduced unrestrained `FlexibleBody` of an FE model from chosen shapes.

    Parameters
    ----------
    model : fem.model.FEModel
        The free-free FE model.
    spec : str or sequence of str, optional
        The shapes by name: ``free-free:N`` or ``free-free:bending-y,torsion,…`` (the free
        model's modes by count or kind), ``fin-root-clamped:flap,torsion`` (each fin's
        clamped modes), ``static:…`` (inertia-relieved static shapes), joined by ``+``.
    vectors : ndarray, optional
        Further shapes (n_dof × k) given directly.
    vector_labels : sequence of str, optional
        Their names.
    damping : float or sequence of float
        Modal damping ratio ζ of each reduced mode (one value, or one per kept shape).
    tol : float
        Shapes whose M-orthogonal remainder is below this share of their norm are dropped as
        dependent (and said so in the notes).
    geometric : bool
        Also the geometric-stiffness terms of spin and thrust (needs element data: a meshed
        model).

    Returns
    -------
    FlexibleBody
        The inertia terms from M, K and the node coordinates (B axes, about the nose tip),
        K_q, D_q, the shapes at the nodes, the full and reduced free-free frequencies [Hz].

    Examples
    --------
    >>> import flexrocket
    >>> model = flexrocket.load_case("examples/sounding_rocket.toml").model()
    >>> body = reduce_model(model, "free-free:2")
    >>> body.n_q, body.shape_labels[0]
    (2, 'free-free 1 (bending-y, 56.56 Hz)')
    """
    Phi, labels, notes = reduction_shapes(model, spec, vectors=vectors,
                                          vector_labels=vector_labels, tol=tol)
    return body_from_shapes(model, Phi, labels, damping=damping, notes=notes,
                            geometric=geometric)


def reduction_shapes(
    model: FEModel,
    spec: str | Sequence[str] | None = None,
    *,
    vectors: np.ndarray | None = None,
    vector_labels: Sequence[str] | None = None,
    tol: float = 1e-6,
) -> tuple[np.ndarray, list[str], list[str]]:
    """The shapes `reduce_model` keeps, without the body: each candidate made M-orthonormal
    to the ones before it, those that are rigid motions or dependent dropped.

    Parameters
    ----------
    model : fem.model.FEModel
        The free-free FE model.
    spec : str or sequence of str, optional
        The shapes by name (`reduce_model`).
    vectors : ndarray, optional
        Further shapes (n_dof × k) given directly.
    vector_labels : sequence of str, optional
        Their names.
    tol : float
        Share of a shape's norm below which its remainder counts as dependent.

    Returns
    -------
    Phi : ndarray
        (n_dof, n_q) the kept shapes, M-orthonormal.
    labels : list of str
        Their names.
    notes : list of str
        What was dropped, and why.
    """
    cache: dict = {}
    candidates: list[tuple[np.ndarray, str]] = []
    if spec is not None:
        for kind, args in _items(spec):
            if kind == "free-free":
                candidates += _free_free_shapes(model, args, cache)
            elif kind == "fin-root-clamped":
                candidates += _fin_shapes(model, args, cache)
            elif kind == "static":
                candidates += _static_shapes(model, args)
            else:
                raise ConfigError(
                    f"unknown shape set {kind!r}; expected free-free, fin-root-clamped or static"
                )
    if vectors is not None:
        vec = np.asarray(vectors, dtype=float)
        vec = vec[:, None] if vec.ndim == 1 else vec
        if vec.shape[0] != model.n_dof:
            raise ConfigError(f"user vectors have {vec.shape[0]} rows, the model {model.n_dof} DOF")
        labels = list(vector_labels or [f"user {j + 1}" for j in range(vec.shape[1])])
        candidates += list(zip(vec.T, labels, strict=True))
    if not candidates:
        raise ConfigError("no shapes selected")

    M = model.M
    basis, _ = model.admissible_rigid_motions()
    R = model.rigid_body_fields() @ basis
    if R.shape[1]:
        R = R @ np.linalg.inv(np.linalg.cholesky(R.T @ (M @ R))).T  # M-orthonormal rigid fields
    kept: list[np.ndarray] = []
    ortho: list[np.ndarray] = []  # orthonormal basis of span(R, kept) for dependence tests
    labels: list[str] = []
    notes: list[str] = []
    for v, label in candidates:
        nv = np.sqrt(v @ (M @ v))
        if not nv > 0:
            notes.append(f"dropped {label}: zero vector")
            continue
        r = v - R @ (R.T @ (M @ v))
        if np.sqrt(max(r @ (M @ r), 0.0)) < tol * nv:
            notes.append(f"dropped {label}: a rigid-body motion")
            continue
        for b in ortho:
            r = r - b * (b @ (M @ r))
        rn = np.sqrt(max(r @ (M @ r), 0.0))
        if rn < tol * nv:
            notes.append(f"dropped {label}: dependent on the rigid motions and shapes before it")
            continue
        ortho.append(r / rn)
        u = v.copy()
        for p in kept:  # orthonormalize against earlier shapes only (rigid content kept)
            u = u - p * (p @ (M @ u))
        kept.append(u / np.sqrt(u @ (M @ u)))
        labels.append(label)
    if not kept:
        raise ConfigError("no shapes left: " + "; ".join(notes))
    return np.column_stack(kept), labels, notes


def shape_matrix(body: FlexibleBody, model: FEModel) -> np.ndarray:
    """The shapes Φ (n_dof × n_q) of ``body`` on the DOF of ``model`` (the model it was reduced
    from, or one with the same nodes).

    Parameters
    ----------
    body : FlexibleBody
        The reduced body.
    model : fem.model.FEModel
        A model whose nodes are all in ``body``.

    Returns
    -------
    ndarray
        (n_dof, n_q) the body's nodal shapes on the model's DOF.
    """
    rows = body.node_index(model.node_ids)
    return body.node_shapes[rows[model.dof_node_index], model.dofs[:, 1] - 1]




def body_from_shapes(
    model: FEModel,
    Phi: np.ndarray,
    labels: Sequence[str],
    *,
    damping: float | Sequence[float] = DEFAULT_DAMPING,
    notes: Sequence[str] = (),
    geometric: bool = False,
    full_modes=None,
) -> FlexibleBody:
    """The `FlexibleBody` of the M-orthonormal shapes Φ (n_dof × n_q, n_q ≥ 0) on ``model``:
    inertia terms, K_q = ΦᵀKΦ, modal damping D_q (ζ per reduced mode), the reduced and full
    free-free frequencies (those found already, `fem.modal.known_free_free`, else one solve).
    With no shapes it is the rigid body of the model's mass. ``full_modes``: free-free modes
    to quote instead.

    Parameters
    ----------
    model : fem.model.FEModel
        The free-free FE model.
    Phi : ndarray
        (n_dof, n_q) M-orthonormal shapes (reshaped to that; n_q may be 0).
    labels : sequence of str
        Name of each shape.
    damping : float or sequence of float
        Modal damping ratio ζ of each reduced mode (one value, or one per shape), ≥ 0.
    notes : sequence of str
        Notes to keep on the body (e.g. the shapes dropped).
    geometric : bool
        Also the geometric-stiffness terms of spin and thrust (needs element data).
    full_modes : fem.modal.ModalResult, optional
        Free-free modes whose frequencies to quote as the full model's; None to look them up
        or solve.

    Returns
    -------
    FlexibleBody
        Inertia terms (B axes, about the nose tip), K_q, D_q, the shapes at the nodes, the full
        and reduced free-free frequencies [Hz].
    """
    Phi = np.asarray(Phi, dtype=float).reshape(model.n_dof, -1)
    notes = list(notes)
    M, K = model.M, model.K
    n = Phi.shape[1]
    terms = inertia_terms(model, Phi)
    Kq = Phi.T @ (K @ Phi)
    Kq = 0.5 * (Kq + Kq.T)
    Mq = terms.Mq
    zeta = np.broadcast_to(np.asarray(damping, dtype=float), (n,))
    if np.any(zeta < 0):
        raise ConfigError("damping ratios must be ≥ 0")
    if n:
        lam, psi = sla.eigh(Kq, Mq)
        wn = np.sqrt(np.maximum(lam, 0.0))
        Dq = Mq @ psi @ np.diag(2 * zeta * wn) @ psi.T @ Mq
        full = full_modes or known_free_free(model, n) or free_free_modes(model, n + 2)
        f_full = full.frequencies_hz[full.n_rigid: full.n_rigid + n]
        basis, _ = model.admissible_rigid_motions()
        R = model.rigid_body_fields() @ basis
        B = np.hstack([R, Phi])
        lam_r = sla.eigh(B.T @ (K @ B), B.T @ (M @ B), eigvals_only=True)
        f_red = np.sqrt(np.maximum(lam_r[R.shape[1]:], 0.0)) / (2 * np.pi)
    else:
        Dq = np.zeros((0, 0))
        f_full = f_red = np.zeros(0)

    node_shapes = np.zeros((model.n_nodes, 6, n))
    node_shapes[model.dof_node_index, model.dofs[:, 1] - 1] = Phi

    kg_spin = kg_accel = None
    if geometric and n:
        from .stiffening import reduced_geometric_stiffness

        kg_spin, kg_accel = reduced_geometric_stiffness(model, Phi)

    if terms.inertia_method != "exact" and n:
        notes.append(
            "q-dependent inertia (J1, J2, H1) by the consistent-nodal-cross approximation "
            "(beam/shell model)"
        )
    return FlexibleBody(
        shape_labels=tuple(labels), inertia=terms, Kq=Kq, Dq=Dq,
        node_ids=model.node_ids.copy(), coords=model.coords.copy(), node_shapes=node_shapes,
        damping_ratios=np.array(zeta, dtype=float),
        frequencies_full_hz=np.asarray(f_full), frequencies_reduced_hz=np.asarray(f_red),
        Kg_spin=kg_spin, Kg_accel=kg_accel,
        groups={k: np.asarray(v) for k, v in model.groups.items()}, notes=tuple(notes),
    )


def rigid_body(model: FEModel) -> FlexibleBody:
    """The rigid body of ``model`` (no elastic shapes): the flight simulator's rigid mode.

    Parameters
    ----------
    model : fem.model.FEModel
        The FE model whose mass properties the body carries.

    Returns
    -------
    FlexibleBody
        A body with n_q = 0: mass, first moment and inertia about the B origin only.
    """
    return body_from_shapes(model, np.zeros((model.n_dof, 0)), (),
                            notes=("rigid: no elastic shapes",))


__all__ = ["DEFAULT_DAMPING", "FIN_KIND", "FREE_FREE_SEARCH", "body_from_shapes", "reduce_model",
           "reduction_shapes", "rigid_body", "shape_matrix"]
