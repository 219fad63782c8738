"""Linearization about a trim, eigen-analysis and mode identification (DESIGN §9).

**Minimal state** x = [θ (3), v_B (3), ω_B (3), q (n), q̇ (n)]: the attitude as a small rotation
vector about the trim attitude (Q = Q₀ ⊗ exp(θ/2), not four quaternion components, which add a
spurious eigenvalue), the velocities and the elastic coordinates. The position and the air
path are left out: with the atmosphere frozen at the trim altitude (the paper's steady
assumption) nothing depends on them, so they would only add the kinematic zero eigenvalues of
position. At a trim with ω₀ = 0, θ̇ = ω to first order.

**Jacobian** A = ∂ẋ/∂x by central differences of the flight's right-hand side (the compiled
kernel, or the numpy reference), column j with the step ε^{1/3}·s_j on the state's scale s_j
(θ: 1 rad, v: the trim speed, ω: V/l, q: the coordinate of a 1 mm deflection, q̇: q's times
its frequency). The tests check it against a second step and the analytic structural part.

**Modes** are the eigenpairs of A. Each eigenvector's content is its kinetic energy per group,
from the velocity part and the diagonal blocks of the mass matrix: ``pitch`` (m v_z², I_yy ω_y²),
``yaw`` (m v_y², I_zz ω_z²), ``roll`` (I_xx ω_x²), ``axial`` (m v_x²), and one group per elastic
shape (q̇_k² of the mass-normalized shape), named from its label (``fin-3 torsion``,
``bending-y`` …). A mode is named after its largest group; the pitch and yaw of an
axisymmetric vehicle are degenerate and mix, so an oscillatory one is called ``weathercock``;
a real one of pitch/yaw content is the ``path`` mode (attitude and velocity turning together,
at a rate of about g/V in the fall). A mode whose kinetic energy vanishes (a pure rotation:
the roll angle) is named from its rotation-vector content.
**Kinematic neutral modes** — |λ| below ``neutral_tol`` (the roll angle, and the direction of
a steady flight's path about the vertical) — carry no stability information and are excluded
from σ_d = max Re(λ) over the rest; the result says how many were.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ..dynamics.equations import FREE, FlightSystem, rhs
from ..vecmath import quat_exp, quat_log, quat_multiply
from .trim import Trim

NEUTRAL_TOL = 1e-6  # |λ| [1/s] below this is a kinematic neutral mode


@dataclass(frozen=True)
class Linearization:
    """A (m × m) of the minimal state at a trim, its labels and scales, the eigenvalues and
    eigenvectors, each mode's kind and content, and σ_d."""

    trim: Trim
    A: np.ndarray
    labels: tuple[str, ...]
    scales: np.ndarray
    eigenvalues: np.ndarray
    eigenvectors: np.ndarray
    kinds: tuple[str, ...]
    content: np.ndarray
    groups: tuple[str, ...]
    neutral: np.ndarray
    sigma_d: float
    notes: tuple[str, ...] = ()

    def modes(self, *, include_neutral: bool = False) -> list[dict]:
        """One dict per mode (upper half-plane of each complex pair), fastest-growing first:
        ``real``, ``imag`` [1/s], ``frequency_hz``, ``damping_ratio``, ``kind``, ``neutral``.

        Parameters
        ----------
        include_neutral : bool
            Also the kinematic neutral modes.

        Returns
        -------
        list of dict
            Sorted by decreasing real part; ``frequency_hz`` = |Im λ|/2π, ``damping_ratio``
            = −Re λ/|λ| (0 for λ = 0).
        """
        out = []
        for k, lam in enumerate(self.eigenvalues):
            if lam.imag < -1e-9 * max(1.0, abs(lam)):
                continue
            if self.neutral[k] and not include_neutral:
                continue
            wn = abs(lam)
            out.append({"real": float(lam.real), "imag": float(lam.imag),
                        "frequency_hz": float(abs(lam.imag) / (2 * np.pi)),
                        "damping_ratio": float(-lam.real / wn) if wn > 0 else 0.0,
                        "kind": self.kinds[k], "neutral": bool(self.neutral[k])})
        return sorted(out, key=lambda d: -d["real"])

    def mode(self, kind: str) -> dict:
        """The least damped mode of ``kind``.

        Parameters
        ----------
        kind : str
            A mode kind (``weathercock``, ``path``, ``roll``, ``axial``, a shape group …).

        Returns
        -------
        dict
            The non-neutral mode of that kind with the largest real part (as `modes`).

        Raises
        ------
        KeyError
            No mode of that kind; the message lists the kinds there are.
        """
        hits = [m for m in self.modes() if m["kind"] == kind]
        if not hits:
            raise KeyError(f"no {kind!r} mode; kinds: {sorted({m['kind'] for m in self.modes()})}")
        return hits[0]


@lru_cache(maxsize=4096)
def _shape_group(label: str) -> str:
    """A group name for a shape label: 'fin-2 flap (136.27 Hz)' → 'fin-2 flap',
    'free-free bending-y (56.56 Hz)' → 'bending-y'."""
    base = re.sub(r"\s*@\S*$", "", label).strip()  # the thickness basis' "@0.5mm"
    base = re.sub(r"\s*\(.*\)\s*$", "", base).strip()
    base = re.sub(r"^free-free\s+", "", base)
    return base or label


def state_map(sys: FlightSystem, trim: Trim):
    """(to_full(x) → y, from_full(y, ẏ) → ẋ, labels, scales, x0) of the minimal state.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system (FREE phase).
    trim : Trim
        The trim: its state y₀ and attitude Q₀ are the reference.

    Returns
    -------
    to_full : callable
        Minimal state x ``(9 + 2n,)`` → flight state y (position and air path the trim's).
    from_full : callable
        (y, ẏ) → ẋ, with θ̇ = ω + ½θ × ω.
    labels : tuple of str
        Name of each minimal-state coordinate.
    scales : ndarray
        ``(9 + 2n,)``: θ 1 rad, v the trim speed V [m/s], ω V/l [rad/s] (l the nodes' x
        extent), q the coordinate of a 1 mm peak node deflection, q̇ that times
        √(K_kk/M_kk) [rad/s] (at least 1).
    x0 : ndarray
        ``(9 + 2n,)``: the trim in the minimal state (θ = 0).
    """
    lay = sys.layout
    n = lay.n
    y0 = trim.y
    Q0 = y0[lay.Q]
    body = sys.mass.full
    peak = np.abs(body.node_shapes).max(axis=(0, 1)) if n else np.zeros(0)
    q_s = 1e-3 / np.where(peak > 0, peak, 1.0)
    wn = np.sqrt(np.maximum(np.diag(body.Kq) / np.diag(body.Mq), 1.0)) if n else np.zeros(0)
    V = max(trim.speed, 1.0)
    length = float(np.ptp(body.coords[:, 0])) or 1.0
    scales = np.concatenate([np.ones(3), np.full(3, V), np.full(3, V / length), q_s, q_s * wn])
    labels = (["theta_x", "theta_y", "theta_z", "v_x", "v_y", "v_z", "omega_x", "omega_y",
               "omega_z"] + [f"q[{lab}]" for lab in body.shape_labels]
              + [f"qdot[{lab}]" for lab in body.shape_labels])

    def to_full(x):
        y = y0.copy()
        y[lay.Q] = quat_multiply(Q0, quat_exp(x[0:3]))
        y[lay.v] = x[3:6]
        y[lay.omega] = x[6:9]
        y[lay.q] = x[9:9 + n]
        y[lay.qdot] = x[9 + n:]
        return y

    def from_full(y, ydot):
        # θ̇ = ω + ½θ × ω + O(θ²) (the rotation vector's kinematics).
        th = quat_log(quat_multiply(np.array([Q0[0], *(-Q0[1:])]), y[lay.Q]))
        w = y[lay.omega]
        th_dot = w + 0.5 * np.array([th[1] * w[2] - th[2] * w[1], th[2] * w[0] - th[0] * w[2],
                                     th[0] * w[1] - th[1] * w[0]])
        return np.concatenate([th_dot, ydot[lay.v], ydot[lay.omega], ydot[lay.q],
                               ydot[lay.qdot]])

    x0 = np.concatenate([np.zeros(3), y0[lay.v], y0[lay.omega], y0[lay.q], y0[lay.qdot]])
    return to_full, from_full, tuple(labels), scales, x0


def jacobian(sys: FlightSystem, trim: Trim, f=None, *, rel_step: float | None = None,
             kernel=None):
    """A = ∂ẋ/∂x at the trim (module docstring) and the minimal-state labels and scales.
    ``f``: the FREE-phase right-hand side (default: the numpy reference); ``kernel``: a
    `dynamics.simulator.Simulator` whose compiled kernel does the whole difference loop in one
    call: `etd_kernel.minimal_jacobian_at_rest` at a state with ω = 0 and q̇ = 0 (every trim:
    only the external loads differenced, the inertia and structural terms exact), otherwise
    `etd_kernel.minimal_jacobian` (the same arithmetic as the numpy path).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system (FREE phase).
    trim : Trim
        The trim point.
    f : callable, optional
        ``f(t, y) -> ẏ`` of the FREE phase; None: the numpy reference.
    rel_step : float, optional
        Relative step (column j: rel_step·scales[j]); None: ε^(1/3).
    kernel : dynamics.simulator.Simulator, optional
        Its compiled kernel, when it has one, does the differencing instead of ``f``.

    Returns
    -------
    A : ndarray
        ∂ẋ/∂x, ``(9 + 2n, 9 + 2n)``.
    labels : tuple of str
        The minimal-state coordinates' names.
    scales : ndarray
        Their scales, ``(9 + 2n,)`` (`state_map`).
    """
    f = f or (lambda t, y: rhs(sys, t, y, FREE))
    to_full, from_full, labels, scales, x0 = state_map(sys, trim)
    h_rel = rel_step if rel_step is not None else np.finfo(float).eps ** (1 / 3)
    if kernel is not None and kernel.compiled:
        from ..dynamics import etd_kernel, warmup

        lay = sys.layout
        at_rest = not (np.any(trim.y[lay.omega]) or np.any(trim.y[lay.qdot]))
        name = "minimal_jacobian_at_rest" if at_rest else "minimal_jacobian"
        if name in warmup.CHILD_SHARE:
            warmup.wait(name)
        A = np.empty((x0.size, x0.size))
        flags = getattr(etd_kernel, name)(trim.y, kernel.P, scales, h_rel, A)
        if flags[0] != 0.0:
            sys.aero_vehicle(0.0).kernel_status(flags[0], flags[1])
        return A, labels, scales
    m = x0.size
    A = np.empty((m, m))
    for j in range(m):
        h = h_rel * scales[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        yp, ym = to_full(xp), to_full(xm)
        A[:, j] = (from_full(yp, f(0.0, yp)) - from_full(ym, f(0.0, ym))) / (2 * h)
    return A, labels, scales


def analyse(sys: FlightSystem, trim: Trim, f=None, *, neutral_tol: float = NEUTRAL_TOL,
            rel_step: float | None = None, kernel=None) -> Linearization:
    """Linearize about ``trim``, solve the eigenproblem, name the modes, compute σ_d
    (``kernel``: see `jacobian`).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system (FREE phase).
    trim : Trim
        The trim point.
    f : callable, optional
        ``f(t, y) -> ẏ`` of the FREE phase; None: the numpy reference.
    neutral_tol : float
        |λ| [1/s] below which a mode is kinematic neutral (left out of σ_d).
    rel_step : float, optional
        Relative difference step (`jacobian`).
    kernel : dynamics.simulator.Simulator, optional
        Its compiled kernel differences (`jacobian`).

    Returns
    -------
    Linearization
        A, the eigenvalues [1/s] and eigenvectors, the modes' kinds and group contents, the
        neutral flags, σ_d [1/s] (NaN if every mode is neutral) and notes.
    """
    A, labels, scales = jacobian(sys, trim, f, rel_step=rel_step, kernel=kernel)
    lam, vec = np.linalg.eig(A)
    n = sys.layout.n
    body = sys.mass.full
    groups = ["pitch", "yaw", "roll", "axial"]
    members = [[1, 5, 7], [2, 4, 8], [0, 6], [3]]
    shape_groups: dict[str, list[int]] = {}
    for k, lab in enumerate(body.shape_labels):
        shape_groups.setdefault(_shape_group(lab), []).extend([9 + k, 9 + n + k])
    groups += list(shape_groups)
    members += list(shape_groups.values())
    # Kinetic energy per group (the velocity part of each eigenvector, diagonal mass blocks).
    Mm = body.generalized_mass(trim.y[sys.layout.q])
    diag = np.concatenate([np.zeros(3), np.diag(Mm)[:6], np.zeros(n), np.diag(Mm)[6:]])
    ke = diag[:, None] * np.abs(vec) ** 2
    content = np.array([ke[idx].sum(axis=0) for idx in members])  # (groups, modes)
    total = content.sum(axis=0)
    # Modes with (next to) no kinetic energy: their rotation-vector content names them.
    rot = np.abs(vec[0:3] / scales[0:3, None]) ** 2
    scaled = np.sum(np.abs(vec / scales[:, None]) ** 2, axis=0)
    still = total < 1e-12 * np.maximum(scaled * np.max(diag), 1e-300)
    content[:, still] = 0.0
    content[0, still], content[1, still], content[2, still] = rot[1, still], rot[2, still], \
        rot[0, still]
    content = content / np.maximum(content.sum(axis=0, keepdims=True), 1e-300)
    kinds = [groups[g] for g in np.argmax(content, axis=0)]
    oscillating = np.abs(lam.imag) > 1e-9 * np.maximum(np.abs(lam), 1e-12)
    for k, g in enumerate(kinds):
        if g in ("pitch", "yaw"):
            kinds[k] = "weathercock" if oscillating[k] else "path"
    neutral = np.abs(lam) < neutral_tol
    relevant = lam[~neutral]
    sigma = float(relevant.real.max()) if relevant.size else float("nan")
    notes = list(trim.notes) + [
        f"{int(neutral.sum())} kinematic neutral mode(s) (|λ| < {neutral_tol:g} 1/s: roll "
        "angle, path direction) excluded from σ_d",
        "position and air path not in the state (the atmosphere is frozen)"]
    return Linearization(trim=trim, A=A, labels=labels, scales=scales, eigenvalues=lam,
                         eigenvectors=vec, kinds=tuple(kinds), content=content,
                         groups=tuple(groups), neutral=neutral, sigma_d=sigma,
                         notes=tuple(notes))


def angle_of_attack(sys: FlightSystem, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(α, β) of the B origin's velocity in B [rad] (for the time-domain cross-check).

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system (FREE phase).
    y : ndarray
        Flight states, ``(..., size)``.

    Returns
    -------
    alpha : ndarray
        atan2(v_z, v_x) [rad], shape ``(...)``.
    beta : ndarray
        asin(v_y/|v|) [rad], shape ``(...)``.
    """
    lay = sys.layout
    v = y[..., lay.v]
    return np.arctan2(v[..., 2], v[..., 0]), np.arcsin(v[..., 1] / np.linalg.norm(v, axis=-1))


__all__ = ["NEUTRAL_TOL", "Linearization", "analyse", "angle_of_attack", "jacobian",
           "state_map"]
