"""The recovery devices of an OpenRocket design, kept for the case's recovery table: each
parachute and streamer with its drag area and its deployment as the design sets it.

A device's C_D is the design's, or where OpenRocket computes it ("auto"), OpenRocket's value:
a parachute's own field (``auto 0.8``), 0.8 when bare (``Parachute.DEFAULT_CD``); a
streamer's 0.034 (ρ_s + 0.025)/0.105 × (L + 1)/L, at most 0.4 (``Streamer.getComponentCD``:
ρ_s its material's surface density [kg/m²], L its strip length [m]).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from .reader import OrkComponent, OrkDesign, is_auto

PARACHUTE_DEFAULT_CD = 0.8
STREAMER_MAX_CD = 0.4


@dataclass(frozen=True)
class RecoveryDevice:
    """One device: ``kind`` (parachute | streamer), ``name``, ``cd`` and ``area`` [m²] (the
    canopy's π d²/4, or the strip's length × width), the deployment ``event`` (OpenRocket's:
    apogee, altitude, ejection, launch, burnout, …), its ``altitude`` [m] and ``delay`` [s], and
    the station [m from the nose tip] where it is packed."""

    kind: str
    name: str
    cd: float
    area: float
    event: str
    altitude: float
    delay: float
    station: float

    @property
    def drag_area(self) -> float:
        """C_D·S [m²]."""
        return self.cd * self.area

    def as_dict(self) -> dict:
        """The device's fields as a dict, with its ``drag_area``.

        Returns
        -------
        dict
            ``kind``, ``name``, ``cd``, ``area`` [m²], ``event``, ``altitude`` [m],
            ``delay`` [s], ``station`` [m] and ``drag_area`` C_D·S [m²].
        """
        return {**asdict(self), "drag_area": self.drag_area}


def _cd(c: OrkComponent, auto: float, *, written_auto: bool = False) -> float:
    """The design's C_D; for an automatic one ``auto``, or with ``written_auto`` the value
    written beside it (a parachute's automatic C_D is its own field, ``auto 0.8``)."""
    v = c.values.get("cd")
    ok = isinstance(v, float) and (written_auto or not is_auto(v)) and math.isfinite(v) \
        and v >= 0  # an explicit 0 is no drag (OpenRocket flies it so)
    return float(v) if ok else auto


def recovery_devices(design: OrkDesign) -> list[RecoveryDevice]:
    """Every parachute and streamer of ``design`` (module docstring), nose to tail.

    Parameters
    ----------
    design : reader.OrkDesign
        The design.

    Returns
    -------
    list of RecoveryDevice
        The devices, sorted by the station of their packed centre [m from the nose tip].

    Raises
    ------
    OrkError
        A parachute diameter or streamer strip length or width missing or not > 0.
    """
    out = []
    for c in design.components():
        if c.kind == "parachute":
            d = c.positive("diameter")
            cd, area = _cd(c, PARACHUTE_DEFAULT_CD, written_auto=True), math.pi * d * d / 4
        elif c.kind == "streamer":
            length, width = c.positive("striplength"), c.positive("stripwidth")
            rho_s = c.material.density if c.material is not None else 0.0
            auto = min(0.034 * ((rho_s + 0.025) / 0.105) * (length + 1) / length,
                       STREAMER_MAX_CD)
            cd, area = _cd(c, auto), length * width
        else:
            continue
        out.append(RecoveryDevice(
            kind=c.kind, name=c.name, cd=cd, area=area,
            event=str(c.values.get("deployevent", "ejection")),
            altitude=c.number("deployaltitude", 0.0), delay=c.number("deploydelay", 0.0),
            station=c.start + c.length / 2))
    return sorted(out, key=lambda r: r.station)


__all__ = ["PARACHUTE_DEFAULT_CD", "RecoveryDevice", "STREAMER_MAX_CD", "recovery_devices"]
