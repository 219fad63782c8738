"""Fin-flutter results as one xarray Dataset (``flutter.nc``): the V–g–f data of each fin set,
the margins along a flight and the thickness study, each where computed."""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError


def flutter_dataset(results, margins=None, study=None, *, title: str = ""):
    """``results``: `aeroelastic.analysis.FinFlutter` per fin set; ``margins``:
    `FlightMargins` per fin set; ``study``: a `ThicknessStudy`.

    Parameters
    ----------
    results : sequence of aeroelastic.analysis.FinFlutter
        Per fin set: the p–k sweep (when computed) and TN 4197's speed.
    margins : sequence of aeroelastic.analysis.FlightMargins, optional
        Per fin set: the margins along one flight. They share one ``time`` axis and its
        altitude, airspeed and q (`aeroelastic.study.flight_margins` evaluates every fin set
        on the flight's own samples), written once.
    study : aeroelastic.study.ThicknessStudy, optional
        The flutter speeds over fin thickness.
    title : str
        The dataset's title (default ``fin flutter``).

    Returns
    -------
    xarray.Dataset
        Per set k the decay rate [1/s], frequency [Hz] and damping ratio over
        (``speed_setk`` [m/s], ``branch_setk``), the margins, flutter speeds [m/s] and flutter
        q [Pa] over ``time``, the study's speeds over (``fin_set``, ``thickness`` [m]); the
        scalar speeds [m/s] and altitudes [m] as attributes.

    Raises
    ------
    ConfigError
        When the fin sets' margins differ in their time, altitude, airspeed or density (not
        of one flight).
    """
    import xarray as xr

    ds = xr.Dataset(attrs={"title": title or "fin flutter", "conventions":
                           "SI; p = σ + iω of each p–k branch; margin = V_f / V"})
    for r in results:
        k = r.fin.fin_set
        ds.attrs[f"set{k}_tn4197_flutter_speed_mps"] = r.tn4197_speed
        ds.attrs[f"set{k}_altitude_m"] = r.altitude
        if r.sweep is None:
            continue
        sw = r.sweep
        dims = (f"speed_set{k}", f"branch_set{k}")
        ds = ds.assign_coords({dims[0]: sw.speeds, dims[1]: list(sw.names)})
        ds[f"decay_rate_set{k}"] = (dims, sw.eigenvalues.real, {"units": "1/s"})
        ds[f"frequency_hz_set{k}"] = (dims, sw.frequency_hz, {"units": "Hz"})
        ds[f"damping_ratio_set{k}"] = (dims, sw.damping_ratio, {"units": "1"})
        if sw.flutter is not None:
            ds.attrs[f"set{k}_flutter_speed_mps"] = sw.flutter.speed
            ds.attrs[f"set{k}_flutter_frequency_hz"] = sw.flutter.frequency_hz
        if sw.divergence_speed is not None:
            ds.attrs[f"set{k}_divergence_speed_mps"] = sw.divergence_speed
    margins = list(margins or ())
    if margins:
        first = margins[0]
        for fm in margins[1:]:
            for name in ("time", "altitude", "airspeed", "density"):
                a, b = getattr(first, name), getattr(fm, name)
                same = a is b or (a is not None and b is not None
                                  and np.array_equal(a, b, equal_nan=True))
                if not same:
                    raise ConfigError(
                        f"margins: fin set {fm.fin_set}'s {name} differs from fin set "
                        f"{first.fin_set}'s; flutter.nc puts every fin set on one time axis, "
                        "so the margins must be of one flight (`flight_margins`)")
        ds = ds.assign_coords({"time": first.time})
        ds["altitude_m"] = ("time", first.altitude)
        ds["airspeed_mps"] = ("time", first.airspeed)
        ds["dynamic_pressure_pa"] = ("time", first.dynamic_pressure)
    for fm in margins:
        k = fm.fin_set
        for method, m in fm.margins.items():
            ds[f"margin_{method}_set{k}"] = ("time", m, {"units": "1"})
            ds[f"flutter_speed_{method}_set{k}"] = ("time", fm.flutter_speed[method],
                                                   {"units": "m/s"})
            ds[f"flutter_q_{method}_set{k}"] = ("time", fm.flutter_q(method), {"units": "Pa"})
    if study is not None:
        ds = ds.assign_coords({"thickness": study.thickness,
                               "fin_set": np.arange(1, study.tn4197.shape[0] + 1)})
        ds["tn4197_flutter_speed_mps"] = (("fin_set", "thickness"), study.tn4197)
        if study.modal is not None:
            ds["modal_flutter_speed_mps"] = (("fin_set", "thickness"), study.modal)
        ds.attrs["thickness_altitude_m"] = study.altitude
    return ds


__all__ = ["flutter_dataset"]
