"""Native `.npz` format of an `FEModel`: M, K, nodes, DOF table, groups, metadata and, for
meshed models, the fin matrices split by thickness power. Lossless round trip."""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...atomic import atomic_path
from ...errors import ModelError
from ..model import FEModel, ThicknessPart, ThicknessSplit

FORMAT_TAG = "flexrocket-femodel"
FORMAT_VERSION = 1


def _put_sparse(out: dict, key: str, mat: sp.spmatrix) -> None:
    c = sp.csr_matrix(mat)
    out[f"{key}.data"], out[f"{key}.indices"], out[f"{key}.indptr"] = c.data, c.indices, c.indptr
    out[f"{key}.shape"] = np.asarray(c.shape)


def _get_sparse(data, key: str, path: Path) -> sp.csr_matrix:
    try:
        shape = tuple(int(x) for x in data[f"{key}.shape"])
        return sp.csr_matrix(
            (data[f"{key}.data"], data[f"{key}.indices"], data[f"{key}.indptr"]), shape=shape
        )
    except KeyError as exc:
        raise ModelError(
            f"{path}: missing array {exc.args[0]!r} (not a complete model file)"
        ) from exc
    except ValueError as exc:
        raise ModelError(f"{path}: matrix {key!r} is malformed: {exc}") from exc


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (np.integer, np.floating)):
        return value.item()
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (str, int, float, bool)) or value is None:
        return value
    raise TypeError


def save_npz(model: FEModel, path: str | os.PathLike) -> None:
    """Write ``model`` to ``path`` (.npz, compressed), atomically.

    Parameters
    ----------
    model : fem.model.FEModel
        The model (SI); metadata values that are not JSON-able (arrays and NumPy scalars are)
        are left out.
    path : str or os.PathLike
        The output file.
    """
    out: dict[str, np.ndarray] = {
        "format": np.asarray([FORMAT_TAG]),
        "version": np.asarray([FORMAT_VERSION]),
        "node_ids": model.node_ids,
        "coords": model.coords,
        "dofs": model.dofs,
    }
    _put_sparse(out, "M", model.M)
    _put_sparse(out, "K", model.K)
    names = list(model.groups)
    out["group_names"] = np.asarray(names, dtype=str)
    for i, g in enumerate(names):
        out[f"group.{i}"] = model.groups[g]
    meta = {}
    for k, v in model.metadata.items():
        try:
            meta[k] = _jsonable(v)
        except TypeError:
            continue  # drawing aids and other objects are rebuilt, not stored
    out["metadata_json"] = np.asarray([json.dumps(meta)])
    out["element_kinds_json"] = np.asarray([json.dumps(dict(model.element_kinds))])
    split = model.thickness_split
    if split is not None:
        _put_sparse(out, "split.K0", split.K0)
        _put_sparse(out, "split.M0", split.M0)
        out["split.names"] = np.asarray([p.name for p in split.parts], dtype=str)
        out["split.thickness"] = np.asarray([p.thickness for p in split.parts])
        for i, p in enumerate(split.parts):
            for key in ("K1", "K3", "M1", "M3"):
                _put_sparse(out, f"split.{i}.{key}", getattr(p, key))
    with atomic_path(path, suffix=".npz") as tmp:
        np.savez_compressed(tmp, **out)


def load_npz(path: str | os.PathLike) -> FEModel:
    """Read a model written by :func:`save_npz` (the checks of `FEModel` run again).

    Parameters
    ----------
    path : str or os.PathLike
        A file written by `save_npz`.

    Returns
    -------
    fem.model.FEModel
        The model as saved (SI; metadata arrays come back as lists).

    Raises
    ------
    ModelError
        When the file is no readable ``.npz``, has no flexrocket tag or lacks an array.
    """
    path = Path(path)
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile) as exc:
        raise ModelError(f"{path}: not a readable .npz file ({exc})") from exc
    with data:
        if "format" not in data or str(data["format"][0]) != FORMAT_TAG:
            raise ModelError(f"{path}: not a flexrocket FE model file (no '{FORMAT_TAG}' tag)")
        try:
            groups = {
                str(g): data[f"group.{i}"] for i, g in enumerate(data["group_names"].tolist())
            }
            split = None
            if "split.names" in data:
                parts = tuple(
                    ThicknessPart(
                        name=str(name), thickness=float(data["split.thickness"][i]),
                        **{k: _get_sparse(data, f"split.{i}.{k}", path)
                           for k in ("K1", "K3", "M1", "M3")},
                    )
                    for i, name in enumerate(data["split.names"].tolist())
                )
                split = ThicknessSplit(
                    K0=_get_sparse(data, "split.K0", path),
                    M0=_get_sparse(data, "split.M0", path), parts=parts,
                )
            return FEModel(
                M=_get_sparse(data, "M", path), K=_get_sparse(data, "K", path),
                node_ids=data["node_ids"], coords=data["coords"], dofs=data["dofs"],
                groups=groups,
                element_kinds=json.loads(str(data["element_kinds_json"][0])),
                metadata=json.loads(str(data["metadata_json"][0])),
                thickness_split=split,
            )
        except KeyError as exc:
            raise ModelError(f"{path}: missing array {exc.args[0]!r}") from exc


__all__ = ["FORMAT_TAG", "FORMAT_VERSION", "load_npz", "save_npz"]
