"""From what the user names to the detailed FE model: a vehicle TOML (meshed, or naming an
imported FE model in its ``[fe_model]`` table) or FE files given directly.

The ``[fe_model]`` table of a vehicle file::

    [fe_model]
    files = ["rocket.pch", "rocket.bdf"]   # paths relative to the TOML file
    format = "nastran"                      # optional: detected from the files otherwise
    units = "mm-t-s"                        # optional: the files' unit system (default SI)
    [fe_model.groups]                       # body and fins: node ids, ranges or named sets
    body = "1-240"
    fin-1 = "group:FIN1"
    [fe_model.key_nodes]                    # optional aerodynamic key nodes (node ids)
    body = 57

The geometry tables still describe the outer shape (for the aerodynamics); the structure, its
mass and its stiffness then come from the imported matrices alone. The model is built in one
place, `case.Case.model` (with the motor's masses), which every face uses.
"""

from __future__ import annotations

from pathlib import Path

from ..configtable import REQUIRED, ConfigTable

FE_MODEL_KEYS = ("files", "format", "units", "groups", "key_nodes")


def fe_model_config(vehicle, base_dir: Path) -> dict | None:
    """The validated ``[fe_model]`` table of a vehicle (paths made absolute), or None.

    Parameters
    ----------
    vehicle : geometry.Vehicle
        The vehicle, whose ``extra`` holds the file's non-vehicle tables.
    base_dir : pathlib.Path
        The directory relative ``files`` are taken from (the TOML file's).

    Returns
    -------
    dict or None
        A copy of the table with ``files`` as absolute path strings; None without an
        ``[fe_model]`` table.

    Raises
    ------
    ConfigError
        An unknown key, no ``files``, or a key of the wrong type.
    """
    value = vehicle.extra.get("fe_model")
    if value is None:
        return None
    t = ConfigTable(value, "fe_model", FE_MODEL_KEYS)
    files = t.strings("files", REQUIRED)
    out = dict(value)
    out["files"] = [str((base_dir / f).resolve()) if not Path(f).is_absolute() else f
                    for f in files]
    for key in ("format", "units"):
        t.string(key, None)
    for key in ("groups", "key_nodes"):
        t.table(key)
    return out


__all__ = ["FE_MODEL_KEYS", "fe_model_config"]
