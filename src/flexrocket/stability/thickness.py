"""One Ritz basis over a fin-thickness range (DESIGN §9): the detailed model at any thickness for
the cost of a few small sums.

The meshed model keeps its fin matrices split by powers of the plate thickness t,
K(t) = K₀ + t K₁ + t³ K₃ and M(t) = M₀ + t M₁ + t³ M₃ (`fem.model.ThicknessSplit`). The paper's
shapes are computed at a few sample thicknesses, stacked, and made one M-orthonormal basis Φ
(at the middle sample; shapes that add less than ``tol`` of a new direction are dropped). Every
reduced term is linear in K or M, so each is projected once per power:

    K_q(t) = ΦᵀK₀Φ + t ΦᵀK₁Φ + t³ ΦᵀK₃Φ,   inertia terms T(t) = T[M₀] + t T[M₁] + t³ T[M₃],

and a thickness costs these sums and one small eigen-solve for the modal damping. The shapes
are fixed, so the key-node shape rows, and the aerodynamic components built on them, do not
change. The sweep checks σ_d from this basis against fresh reductions at a few thicknesses and
reports the difference.

The union basis is a richer Ritz model than the case's own shapes at any one thickness (17
shapes against 11 on the example), and near a neutral curve the extra freedom can matter: on a
short, stiff vehicle at Mach 2.5 it finds the fins' static loss of effectiveness that the
11-shape model does not. `FreshReductions` is the exact alternative (``flexrocket sweep
--basis fresh``): the case's shapes reduced afresh at every thickness, the model that
``flexrocket stability`` analyses at one point, for a reduction per thickness.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg as sla

from ..errors import ConfigError
from ..flexbody.body import FlexibleBody
from ..flexbody.inertia import InertiaTerms, inertia_terms
from ..flexbody.reduce import DEFAULT_DAMPING, reduce_model, reduction_shapes, shape_matrix

TERMS = ("mass", "c", "J0", "P", "H0", "Mq", "J1", "J2", "H1")


@dataclass(frozen=True)
class ThicknessBasis:
    """The projected split (module docstring): ``base`` a `FlexibleBody` of the basis (its
    shapes, nodes, labels), the inertia terms and K_q of each power (0, 1, 3), the sample
    thicknesses [m] and the modal damping ratio."""

    base: FlexibleBody
    terms: tuple[InertiaTerms, InertiaTerms, InertiaTerms]
    Kq: tuple[np.ndarray, np.ndarray, np.ndarray]
    samples: tuple[float, ...]
    damping: float = DEFAULT_DAMPING

    @property
    def n_q(self) -> int:
        return self.base.n_q

    def body(self, thickness: float) -> FlexibleBody:
        """The reduced body at fin ``thickness`` [m].

        Parameters
        ----------
        thickness : float
            Fin plate thickness [m] (> 0; outside the samples it extrapolates the same sums).

        Returns
        -------
        flexbody.body.FlexibleBody
            The basis' shapes with the inertia terms and K_q summed at t, D_q from the modal
            damping ratio on the reduced modes, the reduced frequencies [Hz].

        Raises
        ------
        ConfigError
            A thickness ≤ 0.
        """
        t = float(thickness)
        if not t > 0:
            raise ConfigError(f"fin thickness must be > 0 m, got {t}")
        w = (1.0, t, t**3)
        kw = {k: sum(wi * np.asarray(getattr(T, k)) for wi, T in zip(w, self.terms,
                                                                      strict=True))
              for k in TERMS}
        kw["mass"] = float(kw["mass"])
        Kq = sum(wi * K for wi, K in zip(w, self.Kq, strict=True))
        Kq = 0.5 * (Kq + Kq.T)
        Mq = 0.5 * (kw["Mq"] + kw["Mq"].T)
        lam, psi = sla.eigh(Kq, Mq)
        wn = np.sqrt(np.maximum(lam, 0.0))
        zeta = np.full(lam.shape, self.damping)
        Dq = Mq @ psi @ np.diag(2 * zeta * wn) @ psi.T @ Mq
        return replace(self.base, inertia=replace(self.base.inertia, **{**kw, "Mq": Mq}),
                       Kq=Kq, Dq=Dq, damping_ratios=zeta,
                       frequencies_reduced_hz=wn / (2 * np.pi),
                       notes=self.base.notes + (f"fin thickness {t * 1e3:.4g} mm from the "
                                                "thickness basis",))


def thickness_basis(model, samples, spec: str, *, damping: float = DEFAULT_DAMPING,
                    tol: float = 1e-3) -> ThicknessBasis:
    """The `ThicknessBasis` of a meshed ``model`` over the sample thicknesses [m], with the
    shapes of the reduction ``spec`` at each.

    Parameters
    ----------
    model : fem.model.FEModel
        A meshed model with a fin-thickness split.
    samples : iterable of float
        Sample thicknesses [m] (> 0), sorted here.
    spec : str
        The reduction spec (`flexbody.reduce.reduce_model`) solved at each sample.
    damping : float
        Modal damping ratio ζ of every reduced mode.
    tol : float
        Stacked shapes whose M-orthogonal remainder is below this share of their norm are
        dropped as dependent.

    Returns
    -------
    ThicknessBasis
        The basis body (at the middle sample) and the projected thickness parts.

    Raises
    ------
    ConfigError
        A model without a thickness split, or no or non-positive samples.
    """
    split = model.thickness_split
    if split is None:
        raise ConfigError("the FE model has no fin-thickness split (only meshed models do): "
                          "a thickness sweep needs one")
    samples = tuple(sorted(float(t) for t in samples))
    if not samples or samples[0] <= 0:
        raise ConfigError("thickness samples must be > 0 m")
    models = {t: model.with_fin_thickness(t) for t in samples}
    ref = models[samples[len(samples) // 2]]  # its free-free modes, once solved, are kept
    vecs, labels = [], []
    for t in samples:  # each sample's kept shapes (its body's inertia terms are not needed)
        phi_t, labels_t, _ = reduction_shapes(models[t], spec)
        vecs.append(phi_t)
        labels += [f"{lab} @{t * 1e3:.3g}mm" for lab in labels_t]
    base = reduce_model(ref, vectors=np.hstack(vecs), vector_labels=labels, tol=tol,
                        damping=damping)
    Phi = shape_matrix(base, ref)
    K1 = sum(p.K1 for p in split.parts)
    K3 = sum(p.K3 for p in split.parts)
    M1 = sum(p.M1 for p in split.parts)
    M3 = sum(p.M3 for p in split.parts)
    terms = tuple(inertia_terms(ref, Phi, M=Mp) for Mp in (split.M0, M1, M3))
    Kq = tuple(Phi.T @ (Kp @ Phi) for Kp in (split.K0, K1, K3))
    return ThicknessBasis(base=base, terms=terms, Kq=Kq, samples=samples, damping=damping)


@dataclass(frozen=True)
class FreshReductions:
    """The detailed body at each fin thickness reduced afresh on the shapes ``spec`` of the
    meshed ``model`` (module docstring): the same interface as `ThicknessBasis` (``body``,
    ``n_q``), each thickness reduced once and kept."""

    model: object  # fem.model.FEModel with a thickness split
    spec: str
    damping: float = DEFAULT_DAMPING
    samples: tuple[float, ...] = ()
    _bodies: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.model.thickness_split is None:
            raise ConfigError("the FE model has no fin-thickness split (only meshed models "
                              "do): a thickness sweep needs one")

    @property
    def n_q(self) -> int:
        t = self.samples[0] if self.samples else self.model.thickness_split.parts[0].thickness
        return self.body(t).n_q

    def body(self, thickness: float) -> FlexibleBody:
        """The body reduced at fin ``thickness`` [m].

        Parameters
        ----------
        thickness : float
            Fin plate thickness [m] (> 0).

        Returns
        -------
        flexbody.body.FlexibleBody
            `flexbody.reduce.reduce_model` of the model at that thickness (kept for the next
            call).

        Raises
        ------
        ConfigError
            A thickness ≤ 0.
        """
        t = float(thickness)
        if not t > 0:
            raise ConfigError(f"fin thickness must be > 0 m, got {t}")
        if t not in self._bodies:
            self._bodies[t] = reduce_model(self.model.with_fin_thickness(t), self.spec,
                                           damping=self.damping)
        return self._bodies[t]


BASES = ("union", "fresh")


__all__ = ["BASES", "FreshReductions", "ThicknessBasis", "thickness_basis"]
