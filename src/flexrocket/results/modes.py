"""Modal results as data: the netCDF dataset of frequencies, kinds and shapes, and the CSV table
of frequencies."""

from __future__ import annotations

import csv
import io

import numpy as np

from ..atomic import write_text_atomic
from ..netcdf import write_netcdf


def modes_dataset(model, results: dict):
    """xarray Dataset of modal analyses ``results`` (name → `fem.modal.ModalResult`) on
    ``model``'s DOF: per analysis its frequencies [Hz], kinds, fin indices and mass-normalized
    shapes.

    Parameters
    ----------
    model : fem.model.FEModel
        The model whose DOF table (node, component 1–6) the shapes are on.
    results : dict of str to fem.modal.ModalResult
        Analysis name → its modes (e.g. ``free_free``, ``fin_root``).

    Returns
    -------
    xarray.Dataset
        Coordinates ``dof``, ``dof_node``, ``dof_component``; per analysis NAME over
        ``mode_NAME``: ``frequency_NAME`` [Hz], ``kind_NAME``, ``fin_NAME`` (1-based, 0 for
        none) and ``shape_NAME`` (n_dof × modes).
    """
    import xarray as xr

    ds = xr.Dataset(
        coords={
            "dof": np.arange(model.n_dof),
            "dof_node": ("dof", model.dofs[:, 0]),
            "dof_component": ("dof", model.dofs[:, 1]),
        },
        attrs={"title": "flexrocket modal analysis", "units": "SI; shapes mass-normalized"},
    )
    for name, res in results.items():
        mode = f"mode_{name}"
        ds = ds.assign_coords({mode: np.arange(1, res.eigenvalues.size + 1)})
        ds[f"frequency_{name}"] = (mode, res.frequencies_hz, {"units": "Hz"})
        ds[f"kind_{name}"] = (mode, np.asarray(res.kinds, dtype=str))
        ds[f"fin_{name}"] = (mode, np.asarray([0 if f is None else f for f in res.fins]),
                             {"description": "fin index (1-based), 0 for none"})
        ds[f"shape_{name}"] = (("dof", mode), res.shapes, {"units": "mass-normalized"})
    return ds


def write_modes(model, results: dict, nc_path, csv_path) -> None:
    """The modes dataset (netCDF) and the frequency table (CSV), each written atomically.

    Parameters
    ----------
    model : fem.model.FEModel
        The model the modes are of.
    results : dict of str to fem.modal.ModalResult
        Analysis name → its modes.
    nc_path : str or path
        The netCDF file (`modes_dataset`).
    csv_path : str or path
        The CSV table: analysis, index, frequency_hz, kind, fin per mode.
    """
    ds = modes_dataset(model, results)
    write_netcdf(ds, nc_path)
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(["analysis", "index", "frequency_hz", "kind", "fin"])
    for name, res in results.items():
        for row in res.table():
            writer.writerow([name, row["index"], f"{row['frequency_hz']:.6f}", row["kind"],
                             "" if row["fin"] is None else row["fin"]])
    write_text_atomic(csv_path, buf.getvalue())


__all__ = ["modes_dataset", "write_modes"]
