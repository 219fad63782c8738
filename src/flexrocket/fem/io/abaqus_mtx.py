"""Abaqus matrix output (``.mtx``, ``*MATRIX GENERATE``): labelled and coordinate entries
(`fem.io.abaqus` for the format)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import ModelError
from . import records
from .numbers import parse_real_lines


# ============================================================================ .mtx data
@dataclass(frozen=True)
class MtxData:
    """One matrix file. ``form`` is "labelled" (rows/cols are (n, 2) node/DOF labels) or
    "coordinate" (rows/cols are (n,) 1-based equation numbers). ``lines``: file line of each
    entry."""

    path: Path
    form: str
    rows: np.ndarray
    cols: np.ndarray
    values: np.ndarray
    lines: np.ndarray


def read_mtx(path: str | Path) -> MtxData:
    """Read one Abaqus matrix file in either form (detected from the first data line).

    Parameters
    ----------
    path : str or Path
        The ``.mtx`` file.

    Returns
    -------
    MtxData
        The entries as the file stores them (file units, nodal frames), with their form and
        file line numbers.

    Raises
    ------
    ModelError
        For an unreadable, empty or truncated file, or an entry with the wrong field count,
        a non-number, non-integer or non-positive label, or a non-finite value.
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ModelError(f"{path}: cannot read ({exc.strerror or exc})") from exc
    if not data.endswith((b"\n", b"\r")) and data and not data.isspace():
        n_lines = data.count(b"\n") + 1
        raise ModelError(
            f"{path.name} line {n_lines}: the file ends in the middle of a "
            "line, so it looks truncated (Abaqus ends every line; add a newline if the file "
            "is complete)"
        )
    fast = _read_mtx_fast(path, data)
    if fast is not None:
        return fast
    text = data.decode("latin-1")
    raw = text.splitlines()
    keep = [(i + 1, s) for i, s in enumerate(raw) if s.strip() and not s.lstrip().startswith("**")]
    if not keep:
        raise ModelError(f"{path.name}: no matrix entries (empty file)")
    first_no, first = keep[0]
    if first.lstrip().startswith("*"):
        raise ModelError(f"{path.name} line {first_no}: a keyword line ({first.strip()!r}) in a "
                         "matrix file: expected 'node, dof, node, dof, value' or 'row col value'")
    form = "labelled" if "," in first else "coordinate"
    nf = 5 if form == "labelled" else 3
    expect = "row node, row dof, col node, col dof, value" if form == "labelled" else \
        "row col value"
    line_no = np.fromiter((n for n, _ in keep), dtype=np.int64, count=len(keep))
    if form == "labelled":
        split = [s.replace(",", " ").split() for _, s in keep]
        # A trailing comma leaves no extra field after the replace.
    else:
        split = [s.split() for _, s in keep]
    counts = np.fromiter((len(f) for f in split), dtype=np.int64, count=len(split))
    bad = np.nonzero(counts != nf)[0]
    if form == "labelled" and not bad.size:
        ncomma = np.fromiter((s.rstrip().rstrip(",").count(",") for _, s in keep),
                             dtype=np.int64, count=len(keep))
        bad = np.nonzero(ncomma != 4)[0]
    if bad.size:
        k = int(bad[0])
        raise ModelError(
            f"{path.name} line {line_no[k]}: matrix entry: expected '{expect}' ({nf} fields), "
            f"got {keep[k][1].strip()!r}" + (" (truncated?)" if k == len(keep) - 1 else "")
        )
    flat = [f for fields in split for f in fields]
    try:
        arr = np.array(flat, dtype=float).reshape(-1, nf)
    except ValueError:
        names = (["row node", "row dof", "col node", "col dof", "value"] if form == "labelled"
                 else ["row", "col", "value"])
        for k, fields in enumerate(split):
            for j, f in enumerate(fields):
                try:
                    float(f)
                except ValueError:
                    raise ModelError(
                        f"{path.name} line {line_no[k]}: matrix entry: field {j + 1} "
                        f"({names[j]}) is not a number: {f!r} in {keep[k][1].strip()!r}"
                    ) from None
        raise
    ints = arr[:, :-1]
    # labels are integers an int64 holds exactly (inf == round(inf), so test finiteness too)
    nonint = ~np.all(np.isfinite(ints) & (ints == np.round(ints)) & (np.abs(ints) < 2.0**53),
                     axis=1)
    if np.any(nonint):
        k = int(np.nonzero(nonint)[0][0])
        raise ModelError(f"{path.name} line {line_no[k]}: matrix entry: expected integer "
                         f"labels in '{expect}', got {keep[k][1].strip()!r}")
    if not np.all(np.isfinite(arr[:, -1])):
        k = int(np.nonzero(~np.isfinite(arr[:, -1]))[0][0])
        raise ModelError(f"{path.name} line {line_no[k]}: matrix entry: non-finite value in "
                         f"{keep[k][1].strip()!r}")
    ints = ints.astype(np.int64)
    if form == "labelled":
        rows, cols = ints[:, 0:2], ints[:, 2:4]
        badc = (rows[:, 1] < 1) | (cols[:, 1] < 1)
        if badc.any():
            k = int(np.nonzero(badc)[0][0])
            raise ModelError(f"{path.name} line {line_no[k]}: matrix entry: DOF number must be "
                             f"≥ 1, got {keep[k][1].strip()!r}")
    else:
        rows, cols = ints[:, 0], ints[:, 1]
        bad1 = (rows < 1) | (cols < 1)
        if bad1.any():
            k = int(np.nonzero(bad1)[0][0])
            raise ModelError(f"{path.name} line {line_no[k]}: matrix entry: equation numbers "
                             f"are 1-based, got {keep[k][1].strip()!r}")
    return MtxData(path, form, rows, cols, arr[:, -1].copy(), line_no)


def _read_mtx_fast(path: Path, data: bytes | str) -> MtxData | None:
    """`read_mtx` by NumPy's C parser for a clean file (``data``: its bytes) — every line an
    entry of five comma-separated (labelled) or three blank-separated (coordinate) numbers,
    no comments or blank lines — whose labels are integral and positive and whose values are
    finite; None for anything else (the careful parser then names the line)."""
    if isinstance(data, str):
        data = data.encode("latin-1")
    if not data[:1].isdigit() or b"\r" in data or b"*" in data:
        return None  # (blank lines: the count of rows read below)
    first = data[:200].split(b"\n", 1)[0]
    labelled = b"," in first
    n_int = 4 if labelled else 2
    recs = records.scan_records(data, n_int, comma=labelled)  # (large files, with numba)
    if recs is not None:
        vals = parse_real_lines(recs.reals, recs.n) if recs.lo >= 1 else None
        if vals is None:
            return None
        return _mtx_data(path, labelled, recs.ints, vals)
    # Integer label columns and a float value: numpy.loadtxt parses the integers as such
    # (faster than floats, and a non-integer label is an error, not a rounding).
    dtype = np.dtype([(f"i{k}", np.int64) for k in range(n_int)] + [("v", float)])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            rec = np.loadtxt(path, delimiter="," if labelled else None, dtype=dtype, ndmin=1,
                             comments=None, encoding="latin-1")
    except (ValueError, UserWarning):
        return None
    if rec.shape[0] != data.count(b"\n"):
        return None
    # The records are n_int int64 and one float64, packed: the labels as a view, not a copy.
    ints = rec.view(np.int64).reshape(rec.shape[0], n_int + 1)[:, :n_int]
    vals = np.ascontiguousarray(rec["v"])
    if ints.min() < 1 or not np.all(np.isfinite(vals)):
        return None
    return _mtx_data(path, labelled, ints, vals)


def _mtx_data(path: Path, labelled: bool, ints: np.ndarray, vals: np.ndarray) -> MtxData:
    """The `MtxData` of a file whose every line is an entry: integer columns and values."""
    lines = np.arange(1, ints.shape[0] + 1)
    if labelled:
        return MtxData(path, "labelled", ints[:, 0:2], ints[:, 2:4], vals, lines)
    return MtxData(path, "coordinate", ints[:, 0], ints[:, 1], vals, lines)


__all__ = ["MtxData", "read_mtx"]
