"""What an ideal sensor on the structure reads: the truth the sensor models corrupt.

One home for the read-out of a located sensor, shared by the linear plants' outputs
(`control.plant.read_outputs`) and the sensors flown in the time domain (`control.sensors`):

* ``gyro`` — ω_node = R_eᵀ (ω + Φ_rot q̇) [rad/s]: the rigid angular velocity plus the
  elastic rotation rate at the node, in the node's deformed frame (R_e ≈ I + [Φ_rot q]×, to
  first order in the elastic rotation, as the plants are linear in it);
* ``accel`` — the specific force a − g [m/s²] at the deformed node, in its frame, with
  a = a_O + ω̇ × p + ω × (ω × p) + 2 ω × u̇ + ü (B axes; p = x + u the deformed position,
  a_O = v̇ + ω × v the B origin's acceleration);
* ``baro`` — the static pressure [Pa] of the atmosphere at the node's altitude;
* ``gnss`` — the CG's position above the site and its velocity in I [m, m/s] (a
  navigation solution, not raw pseudoranges).
"""

from __future__ import annotations

import numpy as np

from ..dynamics.equations import FlightSystem, cg_position
from ..vecmath import cross3, quat_to_matrix

# the located kinds' number of components
READING_SIZE = {"gyro": 3, "accel": 3, "baro": 1, "gnss": 6}


def structure_reading(sys: FlightSystem, body, kind: str, node: int, y: np.ndarray,
                      ydot: np.ndarray | None, *, row: int | None = None) -> np.ndarray:
    """The ideal reading of a ``kind`` sensor (module docstring) at ``node`` in state ``y``.

    Parameters
    ----------
    sys : dynamics.equations.FlightSystem
        The flight system (its layout, atmosphere and site altitude).
    body : flexbody.body.FlexibleBody
        The body: its node shapes, and for ``gnss`` its CG (the body at the moment's
        propellant fraction there).
    kind : str
        ``gyro``, ``accel``, ``baro`` or ``gnss``.
    node : int
        The sensor's node id (unused for ``gnss``: the CG's solution).
    y : ndarray
        The flight state (R, Q, v_B, ω_B, q, q̇, s).
    ydot : ndarray or None
        ẏ at the same point (needed for ``accel``; None otherwise).
    row : int, optional
        The node's row in the body's node tables, when the caller knows it (a flown sensor
        reads every sample).

    Returns
    -------
    ndarray
        ``READING_SIZE[kind]`` values: [rad/s] in the node's frame, [m/s²] in the node's
        frame, [Pa], or the CG's position [m] and velocity [m/s] in I.
    """
    lay = sys.layout
    w, q, qd = y[lay.omega], y[lay.q], y[lay.qdot]
    if kind == "gyro":  # the cheapest and the commonest: no attitude needed
        S = body.node_shapes[int(body.node_index([node])[0]) if row is None else row]
        rot = S[3:] @ q
        m = w + S[3:] @ qd
        return m - cross3(rot, m)
    R, v = y[lay.R], y[lay.v]
    C = quat_to_matrix(y[lay.Q])
    if kind == "gnss":
        cg = (body.c + body.P @ q) / body.mass
        vel = v + cross3(w, cg) + body.P @ qd / body.mass
        return np.concatenate([cg_position(body, R, C, q), C @ vel])
    r = int(body.node_index([node])[0]) if row is None else row
    S = body.node_shapes[r]
    if kind == "baro":
        pos = body.coords[r] + S[:3] @ q
        z = float((R + C @ pos)[2] + sys.site_altitude)
        return np.array([float(sys.atmosphere.pressure(z))])
    rot = S[3:] @ q  # the node's elastic rotation: its frame is turned by it
    a_b = ydot[lay.v] + cross3(w, v)  # the B origin's acceleration, B axes
    wd, qdd = ydot[lay.omega], ydot[lay.qdot]
    pos = body.coords[r] + S[:3] @ q
    ud, udd = S[:3] @ qd, S[:3] @ qdd
    acc = a_b + cross3(wd, pos) + cross3(w, cross3(w, pos)) + 2.0 * cross3(w, ud) + udd
    z = float((R + C @ pos)[2] + sys.site_altitude)  # gravity at the sensor itself
    g = float(sys.atmosphere.gravity(z))
    m = acc + g * C[2]  # the specific force a − g_B, g_B = Cᵀ(0, 0, −g) = −g C[2]
    return m - cross3(rot, m)


__all__ = ["READING_SIZE", "structure_reading"]
