"""The ANSYS binary FULL file: K and M with their equations' (node, DOF) labels, read in
NumPy (`fem.io.ansys` for the format)."""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ...errors import ModelError
from ..model import FEModel
from .ansys_cdb import load_nodes
from .ansys_format import ANSYS_UNITS, DOF_NAMES
from .common import (
    CONSTRAINED_DIAGONAL,
    UNIT_SYSTEMS,
    all_distinct,
    build_model,
    labelled_matrix,
)


# ============================================================================ FULL
@dataclass(frozen=True)
class FullMatrices:
    """The labelled matrices of a FULL file, every equation (constrained ones too).

    ``K``, ``M``: (neqn × neqn) symmetric CSR in the file's units and the nodal frames;
    constrained equations hold what ANSYS stored (a unit diagonal in K). ``dofs`` (neqn, 2):
    (node id, component 1..6) of each equation; ``constrained`` (neqn,) bool.
    """

    path: Path
    K: sp.csr_matrix
    M: sp.csr_matrix
    dofs: np.ndarray
    constrained: np.ndarray
    header: dict[str, int]
    version: str
    title: str
    units: str | None

    @property
    def neqn(self) -> int:
        return int(self.dofs.shape[0])

    @property
    def constrained_dofs(self) -> np.ndarray:
        return self.dofs[self.constrained]


_FULL_KEYS = {
    "fun04": 0, "neqn": 1, "nmrow": 2, "nmatrx": 3, "kan": 4, "wfmax": 5, "lenbac": 6,
    "numdof": 7, "ntermKl": 8, "ntermKh": 9, "lumpm": 10, "keyuns": 13, "extopt": 14,
    "ptrSTFl": 18, "ptrSTFh": 19, "ntermMh": 21, "ptrENDl": 22, "ptrENDh": 23, "ptrMASl": 26,
    "ptrMASh": 27, "ptrDMPl": 28, "ptrDMPh": 29, "nNodes": 32, "ntermMl": 33, "ptrDOFl": 35,
    "ptrDOFh": 36,
}


class _Words:
    """Fortran records of 4-byte words: ``[n, flags, n words, n]``."""

    def __init__(self, path: Path) -> None:
        self.path = path
        try:
            size = path.stat().st_size
        except OSError as exc:
            raise ModelError(f"{path}: cannot read ({exc.strerror or exc})") from exc
        if size < 16:
            raise ModelError(f"{path}: {size} bytes is too short for an ANSYS binary file")
        first = np.fromfile(path, dtype="<i4", count=1)[0]
        if first == 100:
            self.endian = "<"
        elif first.byteswap() == 100:
            self.endian = ">"
        else:
            raise ModelError(f"{path}: not an ANSYS binary file (the first record is not the "
                             "100-word standard header)")
        mapped = np.memmap(path, dtype=f"{self.endian}i4", mode="r", shape=(size // 4,))
        self.w = np.asarray(mapped)  # a plain ndarray view: cheaper indexing
        self.n = self.w.size

    def record(self, pos: int, what: str) -> tuple[np.ndarray, int]:
        """(values, next position) of the record at word ``pos``: int32, float64 or float32."""
        w, n = self.w, self.n
        if pos < 0 or pos + 2 > n:
            raise ModelError(f"{self.path}: {what}: the record at word {pos} lies beyond the end "
                             f"of the file ({n} words): truncated?")
        size = int(w[pos])
        if size < 0 or pos + 3 + size > n:
            raise ModelError(f"{self.path}: {what}: the record at word {pos} declares {size} "
                             f"words, past the end of the file ({n} words): truncated?")
        if int(w[pos + 2 + size]) != size:
            raise ModelError(f"{self.path}: {what}: the record at word {pos} has length {size} "
                             f"but its trailer says {int(w[pos + 2 + size])} (corrupt file)")
        flags = int(w[pos + 1]) & 0xFFFFFFFF
        fb = (flags >> 24) & 0xFF if self.endian == "<" else flags & 0xFF
        bsparse, wsparse, zlib = (fb >> 3) & 1, (fb >> 4) & 1, (fb >> 5) & 1
        prec, is_int = (fb >> 6) & 1, (fb >> 7) & 1
        if zlib:
            raise ModelError(f"{self.path}: {what}: zlib-compressed records are not supported "
                             "(write the file with /FCOMP,FULL,0)")
        dtype = {(1, 0): "i4", (0, 0): "f8", (0, 1): "f4"}.get((is_int, prec))
        if dtype is None:
            raise ModelError(f"{self.path}: {what}: 2-byte integer records are not supported")
        data = np.asarray(w[pos + 2:pos + 2 + size])
        if dtype == "f8" and not (bsparse or wsparse) and size % 2:
            raise ModelError(f"{self.path}: {what}: the double-precision record at word {pos} "
                             f"has an odd length {size} (corrupt file)")
        if bsparse or wsparse:
            vals = self._decompress(data, dtype, bool(bsparse), pos, what)
        else:
            vals = data.view(f"{self.endian}{dtype}") if dtype != "i4" else data
        return np.asarray(vals), pos + size + 3

    def _decompress(self, data: np.ndarray, dtype: str, bsparse: bool, pos: int, what: str):
        step = {"i4": 1, "f8": 2, "f4": 1}[dtype]

        def value(k: int):
            return data[k:k + step].view(f"{self.endian}{dtype}")[0]

        try:
            size = int(data[0])
            out = np.zeros(size, dtype=dtype)
            if bsparse:
                bits = int(data[1]) & 0xFFFFFFFF
                k = 2
                for loc in range(size):
                    if bits >> loc & 1:
                        out[loc] = value(k)
                        k += step
                return out
            n_win, k = int(data[1]), 2
            for _ in range(n_win):
                loc = int(data[k])
                k += 1
                if loc > 0:
                    out[loc] = value(k)
                    k += step
                    continue
                length = int(data[k])
                k += 1
                if length > 0:
                    out[-loc:-loc + length] = data[k:k + step * length].view(
                        f"{self.endian}{dtype}")
                    k += step * length
                else:
                    out[-loc:-loc - length] = value(k)
                    k += step
            return out
        except (IndexError, ValueError) as exc:
            raise ModelError(f"{self.path}: {what}: the compressed record at word {pos} is "
                             f"corrupt ({exc})") from None


def _same_units(a: str, b: str) -> bool:
    ua, ub = UNIT_SYSTEMS.get(a.strip().lower()), UNIT_SYSTEMS.get(b.strip().lower())
    return ua is not None and ub is not None and np.allclose(
        (ua.length, ua.mass, ua.time), (ub.length, ub.mass, ub.time), rtol=1e-12)


def _long(h: dict[str, int], name: str) -> int:
    return (int(h[name + "h"]) << 32) | (int(h[name + "l"]) & 0xFFFFFFFF)


def _text_words(words: np.ndarray) -> str:
    raw = b"".join(int(v).to_bytes(4, "big", signed=True) for v in words)
    return raw.decode("latin-1").strip().strip("\x00").strip()


def read_full_matrices(path: str | Path) -> FullMatrices:
    """Read K, M and the equation labels of an ANSYS FULL file (pure numpy, no extra needed).

    Checked: the file is a FULL file (file number 4) of sparse (symbolic) assembly; record
    lengths and trailers; the DOF per node add up to the number of equations; the number of
    stored terms of K and M equals the header's ``ntermK``/``ntermM``; indices in range.

    Parameters
    ----------
    path : str or Path
        The ``.full`` file (little- or big-endian; not zlib-compressed).

    Returns
    -------
    FullMatrices
        K and M over every equation (file units, nodal frames), the equations' (node id,
        component) labels, their constraint flags, header words, version, title and the
        ``/UNITS`` label.

    Raises
    ------
    ModelError
        For a file that is not a sparse-assembly symmetric FULL file, holds no mass matrix,
        or fails one of the checks.
    """
    path = Path(path)
    f = _Words(path)
    std, pos = f.record(0, "standard header")
    if int(std[0]) != 4:
        raise ModelError(f"{path}: ANSYS binary file number {int(std[0])} is not a FULL file (4)")
    version = _text_words(std[9:10])
    title = _text_words(std[40:60]) if std.size >= 60 else ""
    unit_code = int(std[4]) if std.size > 4 else -1
    hrec, pos = f.record(pos, "FULL header")
    h = {k: int(hrec[i]) if i < hrec.size else 0 for k, i in _FULL_KEYS.items()}
    if h["fun04"] > 0:
        raise ModelError(f"{path}: a frontal-assembly FULL file (fun04 = {h['fun04']}) is not "
                         "supported; write it with the sparse solver (EQSLV,SPARSE)")
    if h["keyuns"]:
        raise ModelError(f"{path}: unsymmetric matrices (keyuns = {h['keyuns']}) are not "
                         "supported")
    end = _long(h, "ptrEND")
    if end > f.n:
        raise ModelError(f"{path}: the FULL header says the file has {end} words, it has {f.n} "
                         "(truncated?)")
    neqn = h["neqn"]
    if neqn <= 0:
        raise ModelError(f"{path}: the FULL header gives {neqn} equations")
    curdof, pos = f.record(pos, "DOF reference record")
    neqv, pos = f.record(pos, "nodal equivalence table")
    numdof = h["numdof"]
    if curdof.size != numdof:
        raise ModelError(f"{path}: the DOF reference record holds {curdof.size} DOF, the header "
                         f"numdof = {numdof}")
    ndof, p2 = f.record(_long(h, "ptrDOF"), "DOF-per-node record")
    const, _ = f.record(p2, "constraint record")
    ndof = ndof.astype(np.int64)
    neqv = neqv.astype(np.int64)
    if ndof.size != neqv.size:
        raise ModelError(f"{path}: {ndof.size} DOF counts for {neqv.size} nodes in the nodal "
                         "equivalence table")
    if int(ndof.sum()) != neqn or const.size < neqn:
        raise ModelError(f"{path}: the DOF per node add up to {int(ndof.sum())} equations and "
                         f"the constraint record holds {const.size}, the header says {neqn}")
    const = const[:neqn].astype(np.int64)
    # Equation e: the j-th DOF of its node; its DOF label from the reference record.
    node_of = np.repeat(neqv, ndof)
    j = np.arange(neqn) - np.repeat(np.cumsum(ndof) - ndof, ndof)
    full_nodes = np.repeat(ndof == numdof, ndof)
    pos_code = np.where(full_nodes, j + 1, np.abs(const))
    if np.any((pos_code < 1) | (pos_code > numdof)):
        e = int(np.nonzero((pos_code < 1) | (pos_code > numdof))[0][0])
        raise ModelError(f"{path}: equation {e + 1} (node {node_of[e]}) has DOF index "
                         f"{pos_code[e]}, outside 1..{numdof}")
    # A full node's flag: ±(its DOF position) or ±(that position's DOF reference number).
    odd = full_nodes & (np.abs(const) != j + 1) & (np.abs(const) != curdof[j % numdof])
    if np.any(odd):
        e = int(np.flatnonzero(odd)[0])
        raise ModelError(f"{path}: equation {e + 1}: constraint flag {const[e]} does not match "
                         f"its DOF position (±{j[e] + 1}, or its DOF reference number "
                         f"±{int(curdof[j[e]])}): unknown FULL layout")
    label = curdof.astype(np.int64)[pos_code - 1]
    if np.any((label < 1) | (label > 6)):
        bad = int(label[(label < 1) | (label > 6)][0])
        raise ModelError(f"{path}: DOF reference number {bad} is not a structural DOF "
                         f"({' '.join(DOF_NAMES)} = 1..6)")
    dofs = np.column_stack([node_of, label])
    constrained = const < 0
    K = _full_matrix(f, _long(h, "ptrSTF"), neqn, _long(h, "ntermK"), "K")
    n_m = (int(h["ntermMh"]) << 32) | (int(h["ntermMl"]) & 0xFFFFFFFF)
    if _long(h, "ptrMAS") == 0 or n_m == 0:
        raise ModelError(f"{path}: the FULL file holds no mass matrix (write it from a modal "
                         "analysis, or with WRFULL after the mass is formed)")
    M = _full_matrix(f, _long(h, "ptrMAS"), neqn, n_m, "M")
    header = {k: v for k, v in h.items() if not k.endswith(("l", "h")) or k == "lumpm"}
    header.update({"ntermK": _long(h, "ntermK"), "ntermM": n_m, "units_code": unit_code})
    units = ANSYS_UNITS.get(unit_code, (None, None))[0]
    return FullMatrices(path=path, K=K, M=M, dofs=dofs, constrained=constrained, header=header,
                        version=version, title=title, units=units)


def _full_columns_fast(f: _Words, ptr: int, neqn: int):
    """Row indices, values and column lengths of the 2·neqn plain (uncompressed) records from
    word ``ptr``, gathered with numpy; None when a record is compressed (the slow path)."""
    w, n = f.w, f.n
    starts = np.empty(2 * neqn, dtype=np.int64)
    sizes = np.empty(2 * neqn, dtype=np.int64)
    pos = ptr
    for k in range(2 * neqn):
        if pos < 0 or pos + 2 > n:
            return None
        size = int(w[pos])
        starts[k], sizes[k] = pos, size
        if size < 0 or pos + 3 + size > n:
            return None
        pos += size + 3
    flags = w[starts + 1].astype(np.int64) & 0xFFFFFFFF
    fb = (flags >> 24) & 0xFF if f.endian == "<" else flags & 0xFF
    want = np.tile([0x80, 0x00], neqn)  # an integer record, then a double one
    if np.any(fb != want) or np.any(w[starts + 2 + sizes] != sizes):
        return None
    isz, vsz = sizes[0::2], sizes[1::2]
    if np.any(vsz != 2 * isz):
        return None

    def gather(first: np.ndarray, count: np.ndarray) -> np.ndarray:
        total = int(count.sum())
        offs = np.repeat(first - np.cumsum(count) + count, count)
        return w[offs + np.arange(total)]

    rows = gather(starts[0::2] + 2, isz)
    vals = gather(starts[1::2] + 2, vsz)
    return rows, np.ascontiguousarray(vals).view(f"{f.endian}f8"), isz


def _full_matrix(f: _Words, ptr: int, neqn: int, nterm: int, name: str) -> sp.csr_matrix:
    fast = _full_columns_fast(f, ptr, neqn)
    if fast is not None:
        r_all, v_all, lens = fast
        rows, vals = [r_all], [v_all]
    else:
        rows, vals, lens = [], [], np.empty(neqn, dtype=np.int64)
        pos = ptr
        for i in range(neqn):
            r, pos = f.record(pos, f"{name} column {i + 1} indices")
            v, pos = f.record(pos, f"{name} column {i + 1} values")
            if r.dtype.kind != "i" or v.dtype.kind != "f" or r.size != v.size:
                raise ModelError(f"{f.path}: {name} column {i + 1}: expected {r.size} row "
                                 f"indices and as many values, found a {r.dtype} and a "
                                 f"{v.size}-value {v.dtype} record (word {pos})")
            rows.append(r)
            vals.append(v)
            lens[i] = r.size
    total = int(lens.sum())
    if total != nterm:
        raise ModelError(f"{f.path}: {name} holds {total} terms, the FULL header says {nterm}")
    r = np.concatenate(rows).astype(np.int64) - 1
    c = np.repeat(np.arange(neqn), lens)
    v = np.concatenate(vals).astype(float)
    if r.size and (r.min() < 0 or r.max() >= neqn):
        raise ModelError(f"{f.path}: {name} has a row index outside 1..{neqn}")
    lo, hi = np.maximum(r, c), np.minimum(r, c)
    A = sp.coo_matrix((v, (lo, hi)), shape=(neqn, neqn)).tocsr()
    if not all_distinct(lo * neqn + hi):
        raise ModelError(f"{f.path}: {name} stores an entry twice (both triangles?)")
    return (A + sp.tril(A, -1).T).tocsr()


def read_full(path: str | Path, *, nodes=None, units: str | None = None) -> FEModel:
    """Build a model from a FULL file and the node coordinates it lacks.

    ``nodes``: a ``.cdb`` (nodal rotations, groups, materials applied), a node table, or
    ``(node_ids, coords)``; required, since the rigid-body fields and the model checks need
    the geometry (:func:`read_full_matrices` returns the labelled matrices alone). DOF
    constrained in ANSYS are dropped and recorded in ``metadata["constrained_dofs"]``.
    ``units`` defaults to the system the FULL header declares when flexrocket knows it.
    Result: SI, basic frame.

    Parameters
    ----------
    path : str or Path
        The ``.full`` file.
    nodes : str, Path or tuple
        The node source (see above; `ansys_cdb.load_nodes`); None raises.
    units : str, optional
        Unit system name of the files; None: the FULL header's, else the ``.cdb``'s, else SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame, without the constrained DOF.

    Raises
    ------
    ModelError
        Without ``nodes``, for a declared system flexrocket cannot convert, FULL and ``.cdb``
        unit systems that disagree, or a bad file.
    """
    path = Path(path)
    if nodes is None:
        raise ModelError(
            f"{path}: a FULL file holds no node coordinates; give nodes= (a .cdb or a "
            "node,x,y,z table) — the rigid-body fields and the model checks need them "
            "(read_full_matrices() returns the labelled matrices alone)"
        )
    fm = read_full_matrices(path)
    declared = ANSYS_UNITS.get(fm.header["units_code"], (None, None))
    if units is None and declared[0] not in (None, "USER") and declared[1] is None:
        raise ModelError(f"{path}: the FULL file declares /UNITS,{declared[0]}, a system "
                         "flexrocket cannot convert; pass units=")
    nd = load_nodes(nodes, units if units is not None else declared[1])
    if units is None:
        if nd.units and declared[1] and not _same_units(nd.units, declared[1]):
            raise ModelError(f"{path}: the FULL file declares /UNITS,{declared[0]} but "
                             f"{nodes} declares {nd.metadata.get('ansys_units')}; pass units=")
        units = declared[1] or nd.units
    elif declared[1] is not None and not _same_units(units, declared[1]):
        warnings.warn(f"{path}: the FULL file declares /UNITS,{declared[0]} but units="
                      f"{units!r} was given; using {units!r}", stacklevel=2)
    free = ~fm.constrained
    K = fm.K.tocoo()
    M = fm.M.tocoo()
    # Constrained equations: drop their couplings and give K a penalty diagonal, which
    # build_model removes and records as constrained (held) DOF.
    def lower_free(A):
        keep = (A.row >= A.col) & free[A.row] & free[A.col] & (A.data != 0.0)
        return A.row[keep], A.col[keep], A.data[keep]

    kr, kc, kv = lower_free(K)
    ci = np.nonzero(fm.constrained)[0]
    kr, kc = np.concatenate([kr, ci]), np.concatenate([kc, ci])
    kv = np.concatenate([kv, np.full(ci.size, 10 * CONSTRAINED_DIAGONAL)])
    mr, mc, mv = lower_free(M)
    meta = dict(nd.metadata)
    meta.update({"format": "ansys-full", "files": [str(path)], "ansys_version": fm.version,
                 "ansys_title": fm.title, "full_header": fm.header})
    return build_model(
        K=labelled_matrix(kr, kc, kv, fm.dofs, True, "K"),
        M=labelled_matrix(mr, mc, mv, fm.dofs, True, "M"),
        node_ids=nd.node_ids, coords=nd.coords, frames=nd.frames or None, groups=nd.groups,
        element_kinds=nd.element_kinds, units=units, source=str(path), metadata=meta,
    )


def read_full_with_extra(path: str | Path):
    """(dof_ref, K, M) from the optional ``ansys-mapdl-reader`` (``flexrocket[ansys]``), as
    ``load_km(sort=True)`` returns them; a cross-check of :func:`read_full_matrices`.

    Parameters
    ----------
    path : str or Path
        The ``.full`` file.

    Returns
    -------
    tuple
        ansys-mapdl-reader's ``(dof_ref, k, m)``: the (n, 2) node and DOF reference number of
        each row, and K and M as sparse matrices (file units).

    Raises
    ------
    ModelError
        When ansys-mapdl-reader is not installed.
    """
    try:
        from ansys.mapdl import reader as pymapdl_reader  # type: ignore[import-not-found]
    except ImportError as exc:
        raise ModelError(
            "reading a FULL file with ansys-mapdl-reader needs the optional extra: "
            "pip install 'flexrocket[ansys]' (flexrocket's own read_full() needs nothing)"
        ) from exc
    return pymapdl_reader.read_binary(str(path)).load_km(sort=True)



__all__ = ["FullMatrices", "read_full", "read_full_matrices", "read_full_with_extra"]
