"""ANSYS MAPDL model files: HBMAT (Harwell-Boeing) matrices, the binary ``.full`` file and the
``.cdb`` archive.

``ansys-hbmat``
    What ``HBMAT,Fname,Ext,,STIFF|MASS,ASCII,,YES`` writes: a Harwell-Boeing ``RSA`` matrix
    (lower triangle, column by column, Fortran fixed-width fields such as ``(16I5)`` and
    ``(3D25.15)`` with ``D`` exponents) and a ``.mapping`` file of ``Matrix Eqn  Node  DOF``
    lines (DOF names UX UY UZ ROTX ROTY ROTZ). Our own parser: the header's card counts, the
    pointer, index and value counts are all checked. Reader and writer.
``ansys-full``
    The binary FULL file (Fortran records of 4-byte words, little- or big-endian, records
    optionally "bsparse"/"wsparse" compressed). Read in pure numpy: the header gives the
    number of equations, the nodal equivalence table and DOF per node give each equation's
    (node, DOF) and the constraint flags, K and M are one triangle column by column. The FULL
    file holds no node coordinates: they come from a ``.cdb`` or a node table.
    DOF constrained in ANSYS (negative constraint flag) are dropped and listed in
    ``metadata["constrained_dofs"]``; they are held, so the model admits fewer rigid motions.
``ansys-cdb``
    The ASCII archive (``CDWRITE``): ``NBLOCK`` node coordinates (fields from its format line,
    optional rotation angles THXY, THYZ, THZX → nodal frames), ``CMBLOCK`` node components →
    groups, ``MPDATA``/``MP`` material properties → ``metadata["materials"]``, ``ET`` and
    ``EBLOCK`` element kinds and counts.

Units: ANSYS has none of its own; ``units=`` names the system the files are in (default: the
one the FULL file or ``/UNITS`` declares if flexrocket knows it, else SI). Matrices of ANSYS are
in the nodal coordinate systems; the frames from a ``.cdb`` rotate them to the basic frame.
Every malformed or truncated file raises :class:`~flexrocket.errors.ModelError` naming the file,
the line (or binary word offset) and the field.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...errors import ModelError
from ..model import FEModel
from .ansys_cdb import (
    looks_like_cdb,
    write_cdb,
)
from .ansys_full import read_full
from .ansys_hb import (
    read_hbmat,
    write_hbmat_mapping,
    write_hbmat_matrix,
)
from .common import (
    head_text,
    matrix_role,
    read_head,
)

FORMATS: tuple[str, ...] = ("ansys-hbmat", "ansys-full", "ansys-cdb")


# ============================================================================ family
def sniff(path: str | Path) -> str | None:
    """``"ansys-full"`` (binary, file number 4), ``"ansys-cdb"`` (an archive with NBLOCK,
    /PREP7 …), ``"ansys-hbmat"`` (a Harwell-Boeing matrix or an HBMAT ``.mapping`` file), or
    None. Reads only the first few KB.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str or None
        One of `FORMATS`, or None.
    """
    path = Path(path)
    raw = read_head(path)
    if len(raw) >= 16:
        for e in ("<", ">"):
            w = np.frombuffer(raw[:16], dtype=f"{e}i4")
            if w[0] == 100 and w[2] == 4:
                return "ansys-full"
    text = head_text(path)
    if not text:
        return None
    lines = text.splitlines()
    first = next((ln for ln in lines if ln.strip()), "")
    if re.match(r"\s*matrix\s+eqn\s+node\s+dof", first, re.IGNORECASE):
        return "ansys-hbmat"
    if looks_like_cdb(text):
        return "ansys-cdb"
    if len(lines) >= 4 and re.fullmatch(r"[RCP][SUHZR][AE]", lines[2][:3].upper()):
        toks = lines[1].split()
        if 4 <= len(toks) <= 5 and all(t.isdigit() for t in toks) and "(" in lines[3]:
            return "ansys-hbmat"
    return None


def read(paths: Sequence[str | Path], *, units: str | None = None) -> FEModel:
    """Read an ANSYS file family given in any order: a ``.full`` file with a ``.cdb`` or node
    table, or HBMAT K and M with their ``.mapping`` file(s) and a ``.cdb`` or node table.

    K vs M of HBMAT files comes from the names (``stif``/``STIF``/``K``…, ``mass``/``MASS``/
    ``M``…) or, failing that, the title line. A missing or ambiguous role is a ModelError.

    Parameters
    ----------
    paths : sequence of str or Path
        The files (Matrix Market files are refused here).
    units : str, optional
        Unit system name of the files; None: the one the FULL file or the ``.cdb``'s
        ``/UNITS`` declares, if flexrocket knows it, else SI.

    Returns
    -------
    fem.model.FEModel
        The model, SI, basic frame.

    Raises
    ------
    ModelError
        For a missing or unknown file, an undecided K/M role, a missing node source, mapping
        or matrix, or files that do not pair up.
    """
    full, cdb, hb, maps, tables, unsure = [], [], {"K": [], "M": []}, [], [], []
    for p in map(Path, paths):
        if not p.is_file():
            raise ModelError(f"{p}: no such file")
        kind = sniff(p)
        if kind == "ansys-full":
            full.append(p)
        elif kind == "ansys-cdb":
            cdb.append(p)
        elif kind == "ansys-hbmat":
            first = next((ln for ln in head_text(p).splitlines() if ln.strip()), "")
            if re.match(r"\s*matrix\s+eqn", first, re.IGNORECASE):
                maps.append(p)
                continue
            role = matrix_role(p, [head_text(p).splitlines()[0]])
            (hb[role] if role else unsure).append(p)
        elif head_text(p).lstrip().lower().startswith("%%matrixmarket"):
            raise ModelError(f"{p}: a Matrix Market file (ANSYS *EXPORT MMF?): read it with "
                             "flexrocket.fem.io.matrix_market")
        elif head_text(p).strip():
            tables.append(p)
        else:
            raise ModelError(f"{p}: not an ANSYS file this reader knows (FULL, CDB, HBMAT, "
                             "mapping, node table)")
    names = lambda ps: [q.name for q in ps]  # noqa: E731
    if unsure:
        raise ModelError(f"cannot tell whether HBMAT file(s) {names(unsure)} hold the stiffness "
                         "or the mass: name them with 'stif'/'K' or 'mass'/'M', or call "
                         "read_hbmat(stiffness=..., mass=...)")
    node_sources = cdb + tables
    if len(node_sources) > 1:
        raise ModelError(f"more than one node source: {names(node_sources)}")
    nodes = node_sources[0] if node_sources else None
    if full:
        if len(full) > 1 or hb["K"] or hb["M"]:
            raise ModelError(f"give one FULL file or HBMAT matrices, not {names(full)} "
                             f"{names(hb['K'] + hb['M'])}")
        return read_full(full[0], nodes=nodes, units=units)
    if not (hb["K"] or hb["M"]):
        raise ModelError(f"no matrices among the files given ({names(list(map(Path, paths)))}): "
                         "an ANSYS model needs a .full file or HBMAT K and M")
    for role, what in (("K", "stiffness"), ("M", "mass")):
        if len(hb[role]) != 1:
            raise ModelError(f"expected one HBMAT {what} matrix, found {names(hb[role])}")
    if nodes is None:
        raise ModelError("HBMAT matrices hold no node coordinates: give a .cdb or a node,x,y,z "
                         "table too")
    if not maps:
        raise ModelError("no HBMAT .mapping file (Matrix Eqn  Node  DOF) among the files given")
    k_path, m_path = hb["K"][0], hb["M"][0]
    if len(maps) == 1:
        k_map = m_map = maps[0]
    else:
        by_stem = {q.stem: q for q in maps}
        k_map, m_map = by_stem.get(k_path.stem), by_stem.get(m_path.stem)
        if k_map is None or m_map is None or len(maps) > 2:
            raise ModelError(f"cannot pair the mapping files {names(maps)} with the matrices "
                             f"{k_path.name}, {m_path.name} (same base name expected)")
    return read_hbmat(stiffness=k_path, mass=m_path, mapping=k_map,
                      mass_mapping=None if m_map == k_map else m_map, nodes=nodes, units=units)


def write(model: FEModel, path: str | Path) -> list[Path]:
    """Write the model as HBMAT files ``base_stiff.matrix`` and ``base_mass.matrix``, the
    ``base.mapping`` file and the nodes and groups as ``base.cdb`` (SI, basic frame), each
    atomically. Returns the files written.

    Parameters
    ----------
    model : fem.model.FEModel
        The model (SI, basic frame).
    path : str or Path
        The base name; a suffix ``.matrix``, ``.mapping``, ``.cdb`` or ``.hb`` is dropped.

    Returns
    -------
    list of Path
        The two matrix files, the mapping file and the ``.cdb``.
    """
    base = Path(path)
    if base.suffix.lower() in (".matrix", ".mapping", ".cdb", ".hb"):
        base = base.with_suffix("")
    stem = base.name
    return [
        write_hbmat_matrix(base.with_name(f"{stem}_stiff.matrix"), model.K,
                           "flexrocket stiffness matrix K [N/m, N, N*m/rad], SI, basic frame",
                           "STIFF"),
        write_hbmat_matrix(base.with_name(f"{stem}_mass.matrix"), model.M,
                           "flexrocket mass matrix M [kg, kg*m, kg*m^2], SI, basic frame",
                           "MASS"),
        write_hbmat_mapping(base.with_name(f"{stem}.mapping"), model.dofs),
        write_cdb(base.with_name(f"{stem}.cdb"), model.node_ids, model.coords,
                  dict(model.groups), title=str(model.metadata.get("source", ""))),
    ]


write_hbmat = write

__all__ = ["FORMATS", "read", "sniff", "write"]

