"""The sampled-data loop of a controlled flight as one linear discrete system.

What `control.closedloop` flies, linearized: the plant (`control.plant.Plant`, continuous)
sampled with a zero-order hold at the controller's period T — x_{k+1} = Φ x_k + Γ ū_k —, the
sensors read at the samples (m_k = C x_k + D ū_{k−1}: the input held over the past interval),
the controller's difference equations (`control.controllers`; the PID loops' filters,
integral and filtered derivative exactly as they run), and the actuators' discrete servos
(`control.actuators.ActuatorChannel.discrete`: the mean position ū_k over the interval). The
closed loop's eigenvalues z map to s = ln(z)/T, the continuous poles the flight's response
shows; `loop_gain` opens the loop at the actuators' commands for Bode and Nyquist (the
loop gain L(e^{jωT}): stable closed loop ⇔ the Nyquist criterion on it).

Everything is linear: no saturation, and the sensors' noise and biases left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import block_diag, expm

from ..errors import ConfigError
from .actuators import ActuatorChannel, ActuatorModel, channel_bounds
from .controllers import LinearController, PIDController, PIDLoop, PIDLoopState, StateFeedback


@dataclass(frozen=True)
class DiscreteSystem:
    """x_{k+1} = A x_k + B u_k, y_k = C x_k + D u_k at the period ``dt`` [s]."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: float

    def frequency_response(self, frequency_hz) -> np.ndarray:
        """G(e^{jωT}) = C (zI − A)⁻¹ B + D at each frequency.

        Parameters
        ----------
        frequency_hz : array_like
            Frequencies [Hz] (below the Nyquist frequency to mean anything).

        Returns
        -------
        ndarray
            Complex (n_freq, n_out, n_in).
        """
        f = np.atleast_1d(np.asarray(frequency_hz, dtype=float))
        n = self.A.shape[0]
        out = np.empty((f.size, self.C.shape[0], self.B.shape[1]), dtype=complex)
        for i, fi in enumerate(f):
            z = np.exp(2j * np.pi * fi * self.dt)
            out[i] = self.C @ np.linalg.solve(z * np.eye(n) - self.A, self.B) + self.D
        return out


def sample_plant(A: np.ndarray, B: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """The zero-order-hold sampling Φ = e^{A T}, Γ = ∫₀^T e^{A s} ds B (one exponential of
    the block matrix [[A, B], [0, 0]] T: Van Loan, IEEE TAC 23 (3), 1978).

    Parameters
    ----------
    A, B : ndarray
        The continuous plant (n, n), (n, m).
    dt : float
        T [s].

    Returns
    -------
    Phi : ndarray
        (n, n).
    Gamma : ndarray
        (n, m).
    """
    n, m = B.shape
    big = np.zeros((n + m, n + m))
    big[:n, :n], big[:n, n:] = A, B
    E = expm(big * dt)
    return E[:n, :n], E[:n, n:]


def _biquad_ss(f) -> DiscreteSystem:
    """A `Biquad` (direct form II transposed) as a state space."""
    b0, b1, b2 = f.b
    _, a1, a2 = f.a
    return DiscreteSystem(np.array([[-a1, 1.0], [-a2, 0.0]]),
                          np.array([[b1 - a1 * b0], [b2 - a2 * b0]]), np.array([[1.0, 0.0]]),
                          np.array([[b0]]), 0.0)


def _series(first: DiscreteSystem, then: DiscreteSystem) -> DiscreteSystem:
    """``then`` after ``first`` (SISO or matching sizes)."""
    A = np.block([[first.A, np.zeros((first.A.shape[0], then.A.shape[0]))],
                  [then.B @ first.C, then.A]])
    B = np.vstack([first.B, then.B @ first.D])
    C = np.hstack([then.D @ first.C, then.C])
    return DiscreteSystem(A, B, C, then.D @ first.D, first.dt)


def pid_system(loop: PIDLoop, rate: float) -> DiscreteSystem:
    """One PID loop (`control.controllers.PIDLoop`) as the discrete system from its
    measurement to its command, the same difference equations as it runs (unsaturated, the
    setpoint and offset left out): filters, then with e = −y_f the states (I, d, e_prev),
    u = k_p e + k_i (I + eT) + k_d (a d + b (e − e_prev)).

    Parameters
    ----------
    loop : control.controllers.PIDLoop
        The loop.
    rate : float
        The controller's rate [Hz].

    Returns
    -------
    DiscreteSystem
        SISO, at T = 1/rate.
    """
    st = PIDLoopState(loop, rate)
    T, a, b = st.T, st.d_a, st.d_b
    kp, ki, kd = loop.kp, loop.ki, loop.kd
    # states (I, d, e_prev), input y_f, e = −y_f
    A = np.array([[1.0, 0.0, 0.0], [0.0, a, -b], [0.0, 0.0, 0.0]])
    B = np.array([[-T], [-b], [-1.0]])
    C = np.array([[ki, kd * a, -kd * b]])
    D = np.array([[-(kp + ki * T + kd * b)]])
    core = DiscreteSystem(A, B, C, D, T)
    sys = None
    for f in st.filters:
        s = _biquad_ss(f)
        s = DiscreteSystem(s.A, s.B, s.C, s.D, T)
        sys = s if sys is None else _series(sys, s)
    return core if sys is None else _series(sys, core)


def controller_system(controller, measurements: list[str],
                      commands: list[str]) -> DiscreteSystem:
    """A built-in controller as the discrete system from the named ``measurements`` to the
    named ``commands`` (a `PIDController`'s loops summed per command; a `StateFeedback`'s
    −K).

    Parameters
    ----------
    controller : PIDController, StateFeedback or LinearController
        The controller.
    measurements : list of str
        The plant outputs' names, in the plant's order.
    commands : list of str
        The plant inputs' names, in the plant's order.

    Returns
    -------
    DiscreteSystem
        At the controller's period.
    """
    T = 1.0 / controller.rate
    ny, nu = len(measurements), len(commands)
    if isinstance(controller, StateFeedback):
        D = np.zeros((nu, ny))
        for i, c in enumerate(controller.commands):
            for j, s in enumerate(controller.states):
                D[_index(commands, c, "command"), _index(measurements, s, "reading")] -= \
                    controller.gain[i, j]
        return DiscreteSystem(np.zeros((0, 0)), np.zeros((0, ny)), np.zeros((nu, 0)), D, T)
    if isinstance(controller, LinearController):
        B = np.zeros((controller.A.shape[0], ny))
        C = np.zeros((nu, controller.A.shape[0]))
        D = np.zeros((nu, ny))
        for j, r in enumerate(controller.readings):
            B[:, _index(measurements, r, "reading")] += controller.B[:, j]
        for i, c in enumerate(controller.commands):
            ii = _index(commands, c, "command")
            C[ii] += controller.C[i]
            for j, r in enumerate(controller.readings):
                D[ii, _index(measurements, r, "reading")] += controller.D[i, j]
        return DiscreteSystem(controller.A, B, C, D, T)
    if not isinstance(controller, PIDController):
        raise ConfigError(f"a linear loop needs a built-in PID, state-feedback or linear "
                          f"controller, "
                          f"got {type(controller).__name__}")
    parts = [pid_system(lp, controller.rate) for lp in controller.loops]
    A = block_diag(*[p.A for p in parts]) if parts else np.zeros((0, 0))
    B = np.zeros((A.shape[0], ny))
    C = np.zeros((nu, A.shape[0]))
    D = np.zeros((nu, ny))
    k = 0
    for lp, p in zip(controller.loops, parts, strict=True):
        j = _index(measurements, lp.measurement, "reading")
        i = _index(commands, lp.command, "command")
        n = p.A.shape[0]
        B[k:k + n, j] = p.B[:, 0]
        C[i, k:k + n] += p.C[0]
        D[i, j] += p.D[0, 0]
        k += n
    return DiscreteSystem(A, B, C, D, T)


def actuator_system(models: list[ActuatorModel], kinds: list[str], dt: float,
                    gains: list[float] | None = None) -> DiscreteSystem:
    """The actuators' channels as one discrete system from the commands to the mean
    positions the plant feels (`ActuatorChannel.discrete`), each times its gain (air
    brakes: ΔC_D per level).

    Parameters
    ----------
    models : list of ActuatorModel
        One per channel (plant input).
    kinds : list of str
        Their input kinds.
    dt : float
        The update period [s] (the controller's).
    gains : list of float, optional
        The applied value per unit position (default 1).

    Returns
    -------
    DiscreteSystem
        Square, one input and output per channel.
    """
    parts = [ActuatorChannel(m, dt, channel_bounds(k, m)).discrete()
             for m, k in zip(models, kinds, strict=True)]
    g = np.ones(len(parts)) if gains is None else np.asarray(gains, dtype=float)
    A = block_diag(*[p[0] for p in parts]) if parts else np.zeros((0, 0))
    n = A.shape[0]
    B, C, D = np.zeros((n, len(parts))), np.zeros((len(parts), n)), np.diag(
        [p[3][0, 0] for p in parts]) * g
    k = 0
    for i, p in enumerate(parts):
        s = p[0].shape[0]
        B[k:k + s, i] = p[1][:, 0]
        C[i, k:k + s] = p[2][0] * g[i]
        k += s
    return DiscreteSystem(A, B, C, D, dt)


def closed_loop(plant, controller, actuators: DiscreteSystem) -> DiscreteSystem:
    """The sampled-data closed loop (module docstring) as one autonomous discrete system:
    state (x, z_actuators, z_controller, ū_{k−1}).

    Parameters
    ----------
    plant : control.plant.Plant
        The continuous plant; its inputs the actuators' (in order), its outputs the
        controller's readings.
    controller : PIDController, StateFeedback or LinearController
        The controller.
    actuators : DiscreteSystem
        `actuator_system` of the plant's inputs, at the controller's period.

    Returns
    -------
    DiscreteSystem
        A the closed loop's transition matrix; B, C, D empty.
    """
    T = 1.0 / controller.rate
    Phi, Gam = sample_plant(plant.A, plant.B, T)
    K = controller_system(controller, plant.output_names, plant.input_names)
    Ac, Bc, Cc, Dc = K.A, K.B, K.C, K.D
    Aa, Ba, Ca, Da = actuators.A, actuators.B, actuators.C, actuators.D
    C, D = plant.C, plant.D
    nx, na, nc, nu = Phi.shape[0], Aa.shape[0], Ac.shape[0], Gam.shape[1]
    # m_k = C x + D u_prev; c_k = Cc zc + Dc m_k; ū_k = Ca za + Da c_k
    # c = Dc C x + Cc zc + Dc D u_prev
    cx, cc, cu = Dc @ C, Cc, Dc @ D
    ux, ua, uc, uu = Da @ cx, Ca, Da @ cc, Da @ cu
    rows = [
        [Phi + Gam @ ux, Gam @ ua, Gam @ uc, Gam @ uu],
        [Ba @ cx, Aa, Ba @ cc, Ba @ cu],
        [Bc @ C, np.zeros((nc, na)), Ac, Bc @ D],
        [ux, ua, uc, uu],
    ]
    sizes = (nx, na, nc, nu)
    A = np.block([[np.asarray(b, dtype=float).reshape(sizes[i], sizes[j])
                   for j, b in enumerate(r)] for i, r in enumerate(rows)])
    return DiscreteSystem(A, np.zeros((A.shape[0], 0)), np.zeros((0, A.shape[0])),
                          np.zeros((0, 0)), T)


def closed_loop_poles(plant, controller, actuators: DiscreteSystem) -> np.ndarray:
    """The closed loop's poles as continuous ones, s = ln(z)/T [1/s] (z ≠ 0).

    Parameters
    ----------
    plant : control.plant.Plant
        The continuous plant.
    controller : PIDController, StateFeedback or LinearController
        The controller.
    actuators : DiscreteSystem
        `actuator_system` at the controller's period.

    Returns
    -------
    ndarray
        Complex poles [1/s], the discrete ones at the origin (pure delays) left out.
    """
    cl = closed_loop(plant, controller, actuators)
    z = np.linalg.eigvals(cl.A)
    z = z[np.abs(z) > 1e-8]  # the delay states: z = 0 to round-off
    return np.log(z.astype(complex)) / cl.dt


def loop_gain(plant, controller, actuators: DiscreteSystem, frequency_hz) -> np.ndarray:
    """The loop broken at the actuators' commands: L = −K(z) G_d(z) A(z) (the return ratio;
    sign so that the closed loop is (I + L)⁻¹ … and the Nyquist criterion counts encirclements
    of −1), at each frequency.

    Parameters
    ----------
    plant : control.plant.Plant
        The continuous plant.
    controller : PIDController, StateFeedback or LinearController
        The controller.
    actuators : DiscreteSystem
        `actuator_system` at the controller's period.
    frequency_hz : array_like
        Frequencies [Hz], below the Nyquist frequency.

    Returns
    -------
    ndarray
        Complex (n_freq, n_commands, n_commands).
    """
    T = 1.0 / controller.rate
    Phi, Gam = sample_plant(plant.A, plant.B, T)
    nx, nu = Gam.shape
    # the sampled plant with the held input as a state: m_k = C x_k + D ū_{k−1}
    G = DiscreteSystem(np.block([[Phi, np.zeros((nx, nu))], [np.zeros((nu, nx)),
                                                              np.zeros((nu, nu))]]),
                       np.vstack([Gam, np.eye(nu)]), np.hstack([plant.C, plant.D]),
                       np.zeros((plant.C.shape[0], nu)), T)
    K = controller_system(controller, plant.output_names, plant.input_names)
    Ga = actuators.frequency_response(frequency_hz)
    Gp = G.frequency_response(frequency_hz)
    Kc = K.frequency_response(frequency_hz)
    return -np.einsum("fij,fjk,fkl->fil", Kc, Gp, Ga)


def _index(names: list[str], name: str, what: str) -> int:
    try:
        return names.index(name)
    except ValueError:
        raise ConfigError(f"the controller's {what} {name!r} is not a plant "
                          f"{'output' if what == 'reading' else 'input'}; they are: "
                          f"{', '.join(names)}") from None


__all__ = ["DiscreteSystem", "actuator_system", "closed_loop", "closed_loop_poles",
           "controller_system", "loop_gain", "pid_system", "sample_plant"]
