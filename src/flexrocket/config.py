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

from .errors import ConfigError

FE_MODEL_KEYS = ("files", "format", "units", "groups", "key_nodes")


def fe_model_config(vehicle, base_dir: Path) -> dict | None:
    """The validated ``[fe_model]`` table of a vehicle (paths made absolute), or None."""
    table = vehicle.extra.get("fe_model")
    if table is None:
        return None
    if not isinstance(table, dict):
        raise ConfigError("fe_model: expected a table")
    unknown = set(table) - set(FE_MODEL_KEYS)
    if unknown:
        raise ConfigError(
            f"fe_model: unknown key(s) {sorted(unknown)}; allowed: {', '.join(FE_MODEL_KEYS)}"
        )
    files = table.get("files")
    if isinstance(files, str):
        files = [files]
    if not files or not all(isinstance(f, str) for f in files):
        raise ConfigError("fe_model.files: expected a list of file paths")
    out = dict(table)
    out["files"] = [str((base_dir / f).resolve()) if not Path(f).is_absolute() else f
                    for f in files]
    for key in ("format", "units"):
        if key in out and not isinstance(out[key], str):
            raise ConfigError(f"fe_model.{key}: expected a string")
    for key in ("groups", "key_nodes"):
        if key in out and not isinstance(out[key], dict):
            raise ConfigError(f"fe_model.{key}: expected a table")
    return out


DEFAULT_SHAPES = "free-free:bending-y,bending-z,torsion+fin-root-clamped:flap,torsion"


__all__ = ["DEFAULT_SHAPES", "FE_MODEL_KEYS", "fe_model_config"]
