"""Readers and writers of FE models, one module per format family, and the registry that picks
one: from the files' content (``sniff``) or by a name the user gives.

Families and their format names:

=================  ===========================================================================
``native``         ``native`` — flexrocket's own ``.npz`` (M, K, nodes, DOF, groups, metadata)
``matrix-market``  ``matrix-market`` (+ DOF-map and node CSVs), ``ansys-mmf`` (ANSYS *EXPORT)
``ansys``          ``ansys-hbmat`` (+ ``.mapping``), ``ansys-full`` (binary), ``ansys-cdb``
``nastran``        ``nastran-dmig`` (punch), ``nastran-bdf`` (GRID, CORD2*), ``nastran-f06``
``op4``            ``nastran-op4`` (ASCII and binary)
``abaqus``         ``abaqus-mtx`` (labelled and coordinate), ``abaqus-inp``
=================  ===========================================================================
"""

from __future__ import annotations

import dataclasses
import importlib
import re
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ...errors import ModelError
from ..model import FEModel

FAMILIES = ("native", "matrix-market", "ansys", "nastran", "op4", "abaqus")
_MODULES = {"native": "native", "matrix-market": "matrix_market", "ansys": "ansys",
            "nastran": "nastran", "op4": "op4", "abaqus": "abaqus"}
_FORMATS = {
    "native": "native", "npz": "native",
    "matrix-market": "matrix-market", "mm": "matrix-market", "ansys-mmf": "matrix-market",
    "ansys-hbmat": "ansys", "hbmat": "ansys", "ansys-full": "ansys", "full": "ansys",
    "ansys-cdb": "ansys", "cdb": "ansys", "ansys": "ansys",
    "nastran-dmig": "nastran", "dmig": "nastran", "nastran-bdf": "nastran", "bdf": "nastran",
    "nastran-f06": "nastran", "nastran": "nastran", "punch": "nastran",
    "nastran-op4": "op4", "op4": "op4",
    "abaqus-mtx": "abaqus", "abaqus-inp": "abaqus", "abaqus": "abaqus", "mtx": "abaqus",
}
# Output file suffix → family, for `write_model` and `flexrocket convert`.
_SUFFIX = {".npz": "native", ".mtx": "matrix-market", ".mm": "matrix-market",
           ".matrix": "ansys", ".hb": "ansys", ".cdb": "ansys", ".pch": "nastran",
           ".bdf": "nastran", ".op4": "op4", ".inp": "abaqus"}


def _module(family: str):
    return importlib.import_module(f"{__name__}.{_MODULES[family]}")


def family_of(format_name: str) -> str:
    """The reader family of a format name (case-insensitive), or a ModelError listing them.

    Parameters
    ----------
    format_name : str
        A format or family name (``"ansys-hbmat"``, ``"dmig"``, ``"op4"`` …).

    Returns
    -------
    str
        One of `FAMILIES`.

    Raises
    ------
    ModelError
        For an unknown name.
    """
    key = format_name.strip().lower()
    if key not in _FORMATS:
        raise ModelError(
            f"unknown FE format {format_name!r}; expected one of {', '.join(sorted(_FORMATS))}"
        )
    return _FORMATS[key]


def sniff(path: str | Path) -> str | None:
    """Format name of one file from its content, or None.

    Parameters
    ----------
    path : str or Path
        The file; a ``.npz`` suffix means native, any other file is asked of each family's
        ``sniff`` in the order of `FAMILIES`.

    Returns
    -------
    str or None
        Format name (``"native"``, ``"ansys-hbmat"``, ``"nastran-op4"`` …), None if no family
        recognises the content.
    """
    p = Path(path)
    if p.suffix.lower() == ".npz":
        return "native"
    for family in FAMILIES[1:]:
        fmt = _module(family).sniff(p)
        if fmt:
            return fmt
    return None


def detect_family(paths: Sequence[str | Path]) -> str:
    """The family the files belong to (all the files that can be told must agree).

    Parameters
    ----------
    paths : sequence of str or Path
        The model's files; those no family recognises are ignored.

    Returns
    -------
    str
        One of `FAMILIES` (Matrix Market files beside another family, and bulk-data files
        beside OP4, count as that family).

    Raises
    ------
    ModelError
        When no file can be told, or the files look like different families.
    """
    found = {}
    for p in paths:
        fmt = sniff(p)
        if fmt is not None:
            found[str(p)] = family_of(fmt)
    fams = set(found.values())
    # Matrix Market files may ride along with ANSYS (MMF export) or Abaqus node files.
    if len(fams) > 1 and "matrix-market" in fams and len(fams - {"matrix-market"}) == 1:
        fams.discard("matrix-market")
    if fams == {"op4", "nastran"}:  # OP4 matrices with the grids of a bulk-data file
        fams = {"op4"}
    if len(fams) == 1:
        return fams.pop()
    if not fams:
        raise ModelError(
            "cannot tell the FE format of " + ", ".join(str(p) for p in paths)
            + "; name it with --format (" + ", ".join(FAMILIES) + ")"
        )
    raise ModelError(
        "the files look like different formats: "
        + "; ".join(f"{p}: {f}" for p, f in found.items()) + " — name one with --format"
    )


def read_model(
    paths: str | Path | Sequence[str | Path], *, format: str | None = None,
    units: str | None = None, groups: Mapping[str, object] | None = None,
) -> FEModel:
    """Read an FE model from one or more files, converted to SI.

    Parameters
    ----------
    paths : path or sequence of paths
        The model's files: ANSYS (HBMAT + mapping, ``.full``, ``.cdb``, MMF export), Nastran
        (DMIG punch or OP4 with the bulk deck), Abaqus (``.mtx`` with the ``.inp``), Matrix
        Market with its DOF and node tables, OP4, or the native ``.npz``.
    format : str, optional
        ``ansys``, ``nastran``, ``abaqus``, ``matrix-market``, ``op4`` or ``native``
        (detected from the files' content when not given).
    units : str, optional
        The files' unit system, e.g. ``mm-t-s`` (default SI).
    groups : mapping, optional
        Node groups to add or replace: name → node ranges (``"1-200"``), lists, or
        ``group:NAME``.

    Returns
    -------
    fem.model.FEModel
        M and K aligned by (node, component), nodal frames rotated to basic, massless DOF
        condensed; the notes say what was dropped or assumed.

    Raises
    ------
    ModelError
        Naming the file, line and field of a fault; a truncated file is an error.

    Examples
    --------
    >>> import tempfile, flexrocket
    >>> model = flexrocket.load_case("examples/sounding_rocket.toml").model()
    >>> [path] = write_model(model, tempfile.mkdtemp() + "/rocket.npz")
    >>> back = read_model(path)         # the format is found from the file's content
    >>> back.n_dof, back.n_nodes, (back.M != model.M).nnz
    (2220, 370, 0)
    """
    if isinstance(paths, (str, Path)):
        paths = [paths]
    paths = [Path(p) for p in paths]
    for p in paths:
        if not p.exists():
            raise ModelError(f"{p}: no such file")
    family = family_of(format) if format else detect_family(paths)
    mod = _module(family)
    try:
        if family == "native":
            if len(paths) != 1:
                raise ModelError("a native model is one .npz file")
            if units not in (None, "si"):
                raise ModelError("a native model is in SI already; do not give units")
            model = mod.load_npz(paths[0])
        else:
            model = mod.read(paths, units=units)
    except ModelError as exc:
        # the construction checks see arrays, not files: say which files they came from
        msg = str(exc)
        if not any(p.name in msg for p in paths):
            raise ModelError(f"{', '.join(str(p) for p in paths)}: {msg}") from None
        raise
    except OverflowError as exc:  # a number too large for its field, wherever it was parsed
        raise ModelError(f"{', '.join(str(p) for p in paths)}: a number is too large for its "
                         f"field ({exc})") from None
    if groups:
        model = apply_groups(model, groups)
    return model


def write_model(model: FEModel, path: str | Path, *, format: str | None = None) -> list[Path]:
    """Write an FE model, atomically.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.
    path : path
        The output file; its suffix names the format unless ``format`` does (``.npz``
        native, ``.mtx`` Matrix Market with its CSV tables, ``.op4``, …).
    format : str, optional
        The format family, as in `read_model`.

    Returns
    -------
    list of Path
        Every file written (a Matrix Market model is several).
    """
    path = Path(path)
    family = family_of(format) if format else _SUFFIX.get(path.suffix.lower())
    if family is None:
        raise ModelError(
            f"{path}: cannot tell the output format from the suffix {path.suffix!r}; "
            f"use one of {', '.join(sorted(_SUFFIX))} or name the format"
        )
    mod = _module(family)
    if family == "native":
        mod.save_npz(model, path)
        return [path]
    return list(mod.write(model, path))


def parse_node_set(spec: object, model: FEModel, name: str) -> np.ndarray:
    """Node ids from a group spec: a list of ids; a string of ids and ranges
    (``"1001-1200, 1300"``); or ``"group:NAME"``/``"nset:NAME"``/``"set:NAME"`` naming a group the
    reader found (node set, element set, component, property id).

    Parameters
    ----------
    spec : object
        List, tuple or array of node ids, or a string as above (``elset:``, ``cm:`` and
        ``pid:`` prefixes are accepted too; group names are case-insensitive).
    model : fem.model.FEModel
        The model whose nodes and groups are looked up.
    name : str
        The group's name, for messages.

    Returns
    -------
    ndarray
        int64 node ids: a named group as the model holds it, else the given ids that are in the
        model (in the given order; a range may span absent ids, a list may not).

    Raises
    ------
    ModelError
        For an unknown group, a malformed string, a listed id not in the model, or no node of
        the model in the spec.
    """
    if isinstance(spec, (list, tuple, np.ndarray)):
        ids = np.asarray(spec, dtype=np.int64)
    elif isinstance(spec, str):
        m = re.fullmatch(r"\s*(?:group|nset|elset|set|cm|pid)\s*:\s*(.+?)\s*", spec, re.I)
        if m:
            key = m.group(1).lower()
            known = {g.lower(): g for g in model.groups}
            if key not in known:
                raise ModelError(
                    f"groups.{name}: the model has no group {m.group(1)!r}; it has "
                    f"{', '.join(sorted(model.groups)) or 'none'}"
                )
            return model.groups[known[key]]
        ids_list = []
        for part in spec.split(","):
            part = part.strip()
            r = re.fullmatch(r"(\d+)\s*(?:-|\.\.|:)\s*(\d+)", part)
            if r:
                lo, hi = int(r.group(1)), int(r.group(2))
                if hi < lo:
                    raise ModelError(f"groups.{name}: range {part!r} runs backwards")
                ids_list.extend(range(lo, hi + 1))
            elif part.isdigit():
                ids_list.append(int(part))
            elif part:
                raise ModelError(
                    f"groups.{name}: {part!r} is not a node id, a range like '1001-1200' or "
                    "'group:NAME'"
                )
        ids = np.asarray(ids_list, dtype=np.int64)
    else:
        raise ModelError(f"groups.{name}: expected node ids, ranges or 'group:NAME'")
    present = np.isin(ids, model.node_ids)
    # Ranges may span ids the model does not use; explicit lists must all exist.
    if isinstance(spec, (list, tuple, np.ndarray)) and not present.all():
        raise ModelError(f"groups.{name}: nodes {ids[~present][:5].tolist()} are not in the model")
    ids = ids[present]
    if ids.size == 0:
        raise ModelError(f"groups.{name}: no node of the model is in {spec!r}")
    return ids


def apply_groups(model: FEModel, groups: Mapping[str, object]) -> FEModel:
    """A copy of ``model`` with the user's groups (``body``, ``fin-1`` …) set from node ids,
    ranges or named sets (see `parse_node_set`); the reader's own groups are kept.

    Parameters
    ----------
    model : fem.model.FEModel
        The model.
    groups : Mapping[str, object]
        Group name → spec for `parse_node_set`; a name the model has already is replaced.

    Returns
    -------
    fem.model.FEModel
        The copy with the groups set.
    """
    new = dict(model.groups)
    for name, spec in groups.items():
        new[str(name)] = parse_node_set(spec, model, str(name))
    return dataclasses.replace(model, groups=new)


__all__ = ["FAMILIES", "apply_groups", "detect_family", "family_of", "parse_node_set",
           "read_model", "sniff", "write_model"]
