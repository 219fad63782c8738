"""A plant's files and objects for other tools: MATLAB ``.mat``, NumPy ``.npz``, netCDF, and a
python-control ``StateSpace``.

Every file holds A, B, C, D (SI, angles in rad), the state, input and output names and units,
the poles with their kinds, the reduced model's shapes with their in-vacuo frequencies [Hz] and
damping ratios, and the flight point (Mach, altitude [m above sea level], speed [m/s], γ [deg],
time [s] for a frozen-time plant). Files are written atomically.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from ..errors import ConfigError, ParameterError
from ..netcdf import write_netcdf
from .plant import Plant

FORMATS = ("mat", "npz", "nc")


def plant_arrays(plant: Plant) -> dict:
    """The plant as named arrays (what every file format holds).

    Parameters
    ----------
    plant : control.plant.Plant
        The plant.

    Returns
    -------
    dict of str to ndarray
        ``A``, ``B``, ``C``, ``D``, the names and units of the states, inputs and outputs,
        the complex ``poles`` and ``pole_kinds``, the shapes with ``shape_frequencies_hz``
        and ``shape_damping_ratios``, the point (``point_kind``, ``mach``, ``altitude_m``,
        ``speed_mps``, ``gamma_deg``, ``time_s``: NaN at a trim) and the ``notes``.
    """
    p = plant.point
    return {
        "A": plant.A, "B": plant.B, "C": plant.C, "D": plant.D,
        "states": np.array(plant.states), "inputs": np.array(plant.input_names),
        "outputs": np.array(plant.output_names),
        "input_units": np.array([s.unit for s in plant.inputs]),
        "output_units": np.array([s.unit for s in plant.outputs]),
        "poles": plant.poles.astype(complex),
        "pole_kinds": np.array(plant.linearization.kinds),
        "shapes": np.array(plant.shapes, dtype=str),
        "shape_frequencies_hz": np.asarray(plant.frequencies_hz, dtype=float),
        "shape_damping_ratios": np.asarray(plant.damping_ratios, dtype=float),
        "point_kind": np.array(p.kind), "mach": np.float64(p.mach),
        "altitude_m": np.float64(p.altitude), "speed_mps": np.float64(p.speed),
        "gamma_deg": np.float64(np.degrees(p.gamma)),
        "time_s": np.float64(np.nan if plant.time is None else plant.time),
        "notes": np.array(plant.notes, dtype=str),
    }


def write_plant(plant: Plant, path, fmt: str | None = None) -> Path:
    """Write ``plant`` to ``path`` as ``fmt`` (``mat``, ``npz`` or ``nc``; default: from the
    suffix). Returns the path.

    Parameters
    ----------
    plant : control.plant.Plant
        The plant.
    path : str or path
        The file written (atomically).
    fmt : str, optional
        ``mat`` (MATLAB, strings as cell arrays), ``npz`` or ``nc`` (netCDF-3); default the
        suffix of ``path``.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".")
    if fmt not in FORMATS:
        raise ParameterError("format", f"expected one of {', '.join(FORMATS)}, got {fmt!r}")
    arrays = plant_arrays(plant)
    if fmt == "mat":
        from scipy.io import savemat

        # Strings as cell arrays of char (MATLAB's {'a', 'b'}).
        data = {k: (np.array(list(v), dtype=object) if v.dtype.kind == "U" and v.ndim else
                    (str(v) if v.dtype.kind == "U" else v)) for k, v in arrays.items()}
        with atomic_path(path) as tmp:
            savemat(tmp, data, do_compression=True, oned_as="column")
    elif fmt == "npz":
        with atomic_path(path, suffix=".npz") as tmp:
            np.savez(tmp, **arrays)
    else:
        write_netcdf(to_dataset(plant), path)  # netCDF-3 (`netcdf`): no extra dependency
    return path


def to_dataset(plant: Plant):
    """The plant as an xarray `Dataset` (dims ``state``, ``state_from``, ``input``,
    ``output``, ``pole``, ``shape``).

    Parameters
    ----------
    plant : control.plant.Plant
        The plant.

    Returns
    -------
    xarray.Dataset
        A, B, C, D, the poles' real and imaginary parts [1/s] and kinds, the shapes'
        frequencies [Hz] and damping ratios, the signals' units; the point in the attributes
        (γ in degrees).
    """
    import xarray as xr

    a = plant_arrays(plant)
    st = list(plant.states)
    ds = xr.Dataset(
        {"A": (("state", "state_from"), plant.A), "B": (("state", "input"), plant.B),
         "C": (("output", "state"), plant.C), "D": (("output", "input"), plant.D),
         "pole_real": ("pole", plant.poles.real), "pole_imag": ("pole", plant.poles.imag),
         "pole_kind": ("pole", a["pole_kinds"]),
         "shape_frequency_hz": ("shape", a["shape_frequencies_hz"]),
         "shape_damping_ratio": ("shape", a["shape_damping_ratios"]),
         "input_unit": ("input", a["input_units"]), "output_unit": ("output", a["output_units"])},
        coords={"state": st, "state_from": st, "input": plant.input_names,
                "output": plant.output_names, "shape_label": ("shape", list(plant.shapes))})
    ds.attrs.update({"point_kind": plant.point.kind, "mach": float(a["mach"]),
                     "altitude_m": float(a["altitude_m"]), "speed_mps": float(a["speed_mps"]),
                     "gamma_deg": float(a["gamma_deg"]), "time_s": float(a["time_s"]),
                     "notes": "; ".join(plant.notes),
                     "description": "continuous linear plant dx/dt = A x + B u, y = C x + D u "
                                    "(SI units, angles in rad) from flexrocket"})
    return ds


def to_control(plant: Plant):
    """A python-control ``StateSpace`` with the named states, inputs and outputs (the
    optional extra ``control``: ``pip install 'flexrocket[control]'``); a '.' in a name, which
    python-control does not allow, becomes 'p' (``station:0p3m``).

    Parameters
    ----------
    plant : control.plant.Plant
        The plant.

    Returns
    -------
    control.StateSpace
        The continuous state-space system (SI units, angles in rad).
    """
    try:
        import control
    except ImportError:
        raise ConfigError("the python-control export needs the optional package 'control': "
                          "pip install 'flexrocket[control]'") from None
    def clean(names):  # python-control forbids '.' in signal names: 0.3m → 0p3m
        return [n.replace(".", "p") for n in names]

    return control.ss(plant.A, plant.B, plant.C, plant.D, states=clean(plant.states),
                      inputs=clean(plant.input_names), outputs=clean(plant.output_names))


__all__ = ["FORMATS", "plant_arrays", "to_control", "to_dataset", "write_plant"]
