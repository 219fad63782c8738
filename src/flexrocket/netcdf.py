"""The one netCDF writer and reader of flexrocket's datasets (flights, modes, sweeps, plants,
flutter).

Format: **netCDF-3 (64-bit offset), through SciPy** — no extra dependency, and every netCDF
reader opens it (xarray's ``scipy`` and ``netcdf4`` engines, netCDF4-python, ncdump,
ParaView). netCDF-3 has no zero-length fixed dimension: a dimension of length 0 *is* its one
unlimited (record) dimension, allowed once per file and first in every variable that uses it,
so a run with nothing along a dimension (a rigid flight has no shapes, a vehicle no fins, a
flight no events) would make an invalid file. Such variables hold no values; they are left
out of the file and described in the global attribute ``flexrocket_empty_variables`` (JSON:
name → dims, shape, dtype, attrs, whether a coordinate), from which `read_netcdf` restores
them as empty arrays: every variable and dimension survives the round trip, and the file opens
in any reader.

Strings (coordinates and data) are written as fixed-width characters, booleans as int8 (with
xarray's ``dtype: bool`` encoding), 64-bit integers as 32-bit where they fit (netCDF-3 has no
int64; a value outside int32 is an error naming the variable).
"""

from __future__ import annotations

import json

import numpy as np

from .atomic import atomic_path
from .errors import FlexrocketError

EMPTY_ATTR = "flexrocket_empty_variables"
INT32 = np.iinfo(np.int32)


def _prepared(ds):
    """``ds`` as netCDF-3 can hold it, and the description of what was left out."""
    out = ds.copy()
    empty = {}
    for name in list(out.variables):
        var = out[name].variable
        if 0 in var.shape:
            empty[name] = {"dims": list(var.dims), "shape": list(var.shape),
                           "dtype": str(var.dtype), "attrs": _plain(var.attrs),
                           "coord": name in out.coords}
    out = out.drop_vars(list(empty))  # and with them every zero-length dimension
    for name in list(out.variables):
        var = out[name].variable
        if var.dtype.kind in "OU":
            out[name] = out[name].astype(str)
        elif var.dtype.kind in "iu" and var.dtype.itemsize > 4:
            values = np.asarray(var.values)
            if values.size and (values.min() < INT32.min or values.max() > INT32.max):
                raise FlexrocketError(f"netCDF: variable {name!r} holds integers beyond 32 "
                                      "bits, which netCDF-3 cannot store")
            out[name] = out[name].astype(np.int32)
    if empty:
        out.attrs[EMPTY_ATTR] = json.dumps(empty)
    elif EMPTY_ATTR in out.attrs:
        del out.attrs[EMPTY_ATTR]
    return out


def _plain(attrs) -> dict:
    """Attributes as JSON can hold them."""
    out = {}
    for k, v in attrs.items():
        if isinstance(v, np.ndarray):
            v = v.tolist()
        elif isinstance(v, np.generic):
            v = v.item()
        out[str(k)] = v
    return out


def write_netcdf(ds, path) -> None:
    """Write the xarray Dataset ``ds`` to ``path`` atomically, as netCDF-3 (module
    docstring).

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset; it is copied, not changed.
    path : str or os.PathLike
        The file to write (its folder created if missing, an existing file replaced).

    Raises
    ------
    FlexrocketError
        If an integer variable holds values beyond 32 bits.
    """
    with atomic_path(path) as tmp:
        _prepared(ds).to_netcdf(tmp, engine="scipy", format="NETCDF3_64BIT")


def read_netcdf(path, *, engine: str | None = None):
    """The Dataset a `write_netcdf` file holds, its empty variables restored (loaded into
    memory, the file closed); ``engine`` as in `xarray.open_dataset` (default: xarray's
    choice).

    Parameters
    ----------
    path : str or os.PathLike
        The netCDF file.
    engine : str, optional
        The xarray backend (``"scipy"``, ``"netcdf4"``, …); None for xarray's choice.

    Returns
    -------
    xarray.Dataset
        The data in memory, without the ``flexrocket_empty_variables`` attribute; the
        variables it described back as empty arrays (coordinates as coordinates).
    """
    import xarray as xr

    with xr.open_dataset(path, engine=engine) as f:
        ds = f.load()
    text = ds.attrs.pop(EMPTY_ATTR, None)
    if not text:
        return ds
    for name, d in json.loads(text).items():
        data = np.empty(d["shape"], dtype=np.dtype(d["dtype"]) if d["dtype"] != "object"
                        else str)
        var = xr.Variable(d["dims"], data, d["attrs"])
        if d["coord"]:
            ds = ds.assign_coords({name: var})
        else:
            ds[name] = var
    return ds


__all__ = ["EMPTY_ATTR", "read_netcdf", "write_netcdf"]
