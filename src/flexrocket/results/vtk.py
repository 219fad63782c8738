"""VTK output for ParaView (through meshio, the ``vtk`` extra): the FE mesh with its parts,
each mode shape as point data, and the deformed vehicle along a flight or a drop as a ``.pvd``
time series.

The mesh: a meshed model's own elements (beams as lines, fin shells as quads, over the full
node table including the nodes the rigid links eliminate, displaced through the constraint
map u_full = T u); an imported model without element data gives its nodes as vertices.
Point data ``part`` is 0 on the body and the fin's number (``fin-N``) on a fin.

Mode shapes are mass-normalized translations [m per unit modal coordinate], one vector field a
mode (``mode_03_56.6Hz_bending-y``). The flight series has, in every frame, the elastic
displacement Φ q(t) [m] in body axes (``displacement_m``, true size), its magnitude, and the
points displaced by ``deformation_scale`` × that. The scale is stated as point data of every
file (meshio's VTU writer keeps no field data) and in the ``.pvd``. ParaView shows the vehicle
deformed that much, in body axes (``frame="body"``), or carried along its trajectory and
attitude (``frame="inertial"``, launch-site axes).
"""

from __future__ import annotations

import xml.sax.saxutils as su
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..atomic import atomic_path, write_text_atomic
from ..errors import FlexrocketError


def _meshio():
    try:
        import meshio
    except ImportError:
        raise FlexrocketError("VTK output needs meshio: pip install 'flexrocket[vtk]' "
                              "(or pip install meshio)") from None
    return meshio


@dataclass(frozen=True)
class VtkMesh:
    """Points (n, 3) [m, B], cells [(meshio type, connectivity)], the map of the model's DOF
    to point translations, and ``part`` per point."""

    points: np.ndarray
    cells: list
    part: np.ndarray
    T: object  # sparse (6 n_points × n_dof) or None: the DOF table itself
    model: object

    def translations(self, u: np.ndarray) -> np.ndarray:
        """(n_points, 3[, k]) translations of DOF vector(s) ``u`` (n_dof[, k]).

        Parameters
        ----------
        u : ndarray
            One DOF vector (n_dof,) or k of them as columns (n_dof, k).

        Returns
        -------
        ndarray
            The points' translations (n_points, 3) or (n_points, 3, k), in the units of ``u``
            (B axes).
        """
        u = np.asarray(u, dtype=float)
        if self.T is not None:
            full = self.T @ u
            return full.reshape(self.points.shape[0], 6, *u.shape[1:])[:, :3]
        m = self.model
        out = np.zeros((self.points.shape[0], 3, *u.shape[1:]))
        trans = m.dofs[:, 1] <= 3
        out[m.dof_node_index[trans], m.dofs[trans, 1] - 1] = u[trans]
        return out


def vtk_mesh(model) -> VtkMesh:
    """The mesh of ``model`` (module docstring).

    Parameters
    ----------
    model : fem.model.FEModel
        A meshed model (with element data) or an imported one.

    Returns
    -------
    VtkMesh
        Points [m, B], lines and quads (or vertices), ``part`` per point and the DOF map.
    """
    el = getattr(model, "elements", None)
    if el is not None:
        pts = np.asarray(el.coords, dtype=float)
        part = np.zeros(pts.shape[0], dtype=np.int32)
        cells = []
        for b in el.beams:
            cells.append(("line", np.asarray(b.nodes, dtype=np.int64)))
        for k, s in enumerate(el.shells, start=1):
            conn = np.asarray(s.nodes, dtype=np.int64)
            cells.append(("quad", conn))
            part[conn.ravel()] = k
        return VtkMesh(pts, cells, part, el.T.tocsr(), model)
    pts = np.asarray(model.coords, dtype=float)
    part = np.zeros(pts.shape[0], dtype=np.int32)
    for name, ids in model.groups.items():
        if name.startswith("fin-"):
            part[model.node_rows(ids)] = int(name.split("-")[1]) if name[4:].isdigit() else 1
    cells = [("vertex", np.arange(pts.shape[0], dtype=np.int64)[:, None])]
    return VtkMesh(pts, cells, part, None, model)


def _write(meshio, path: Path, points, cells, point_data) -> None:
    mesh = meshio.Mesh(points, cells, point_data=point_data)
    with atomic_path(path) as tmp:
        meshio.write(tmp, mesh, file_format="vtu")


def write_modes_vtu(model, modes, path) -> Path:
    """The mesh with every mode of ``modes`` (a `fem.modal.ModalResult`) as a vector field.

    Parameters
    ----------
    model : fem.model.FEModel
        The model the modes are of.
    modes : fem.modal.ModalResult
        The modes (mass-normalized shapes).
    path : str or path
        The ``.vtu`` file written (atomically).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    meshio = _meshio()
    mesh = vtk_mesh(model)
    disp = mesh.translations(modes.shapes)  # (n_points, 3, n_modes)
    data = {"part": mesh.part}
    for i, (f, kind) in enumerate(zip(modes.frequencies_hz, modes.kinds, strict=True)):
        data[f"mode_{i + 1:02d}_{f:.1f}Hz_{kind}"] = disp[:, :, i]
    path = Path(path)
    _write(meshio, path, mesh.points, mesh.cells, data)
    return path


def write_flight_series(model, body, dataset, directory, *, name: str = "flight",
                        frames: int = 200, scale: float | None = None, frame: str = "body"
                        ) -> Path:
    """``directory/name.pvd`` and one ``.vtu`` a frame of the deformed vehicle along
    ``dataset`` (a flight's xarray Dataset: ``time``, ``q``, ``position_m``, ``quaternion``).
    ``scale`` defaults to the factor that shows the largest deformation as 5 % of the
    vehicle's length. Returns the ``.pvd`` path.

    Parameters
    ----------
    model : fem.model.FEModel
        The detailed model, whose mesh is drawn.
    body : flexbody.body.FlexibleBody
        The reduced body flown (its shapes expanded to the model's DOF).
    dataset : xarray.Dataset
        The flight's dataset (`results.flight.Flight.dataset`).
    directory : str or path
        The folder written (created when missing).
    name : str
        The files' stem: ``name.pvd`` and ``name_0000.vtu``, ….
    frames : int
        At most this many frames (≥ 1), evenly spaced over the samples.
    scale : float, optional
        The deformation's drawing factor (> 0).
    frame : str
        ``body`` (B axes) or ``inertial`` (carried along the trajectory and attitude, I
        axes).

    Returns
    -------
    pathlib.Path
        ``directory/name.pvd``.
    """
    from ..flexbody.reduce import shape_matrix
    from ..vecmath import quat_to_matrix

    meshio = _meshio()
    if frame not in ("body", "inertial"):
        raise FlexrocketError(f"VTK frame: expected 'body' or 'inertial', got {frame!r}")
    if frames < 1:
        raise FlexrocketError(f"VTK frames: expected at least 1, got {frames}")
    mesh = vtk_mesh(model)
    t = np.asarray(dataset["time"], dtype=float)
    idx = np.unique(np.linspace(0, t.size - 1, min(frames, t.size)).round().astype(int))
    q = np.asarray(dataset["q"], dtype=float)[idx] if body.n_q else np.zeros((idx.size, 0))
    phi = shape_matrix(body, model) if body.n_q else np.zeros((model.n_dof, 0))
    disp = mesh.translations(phi @ q.T)  # (n_points, 3, n_frames)
    peak = float(np.max(np.linalg.norm(disp, axis=1))) if disp.size else 0.0
    length = float(np.ptp(mesh.points[:, 0])) or 1.0
    if scale is None:
        scale = 0.05 * length / peak if peak > 0 else 1.0
    if not (np.isfinite(scale) and scale > 0):
        raise FlexrocketError(f"VTK deformation scale: expected > 0, got {scale}")
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    pos = np.asarray(dataset["position_m"])[idx] if frame == "inertial" else None
    quat = np.asarray(dataset["quaternion"])[idx] if frame == "inertial" else None
    entries = []
    for k, i in enumerate(idx):
        u = disp[:, :, k]
        pts = mesh.points + scale * u
        if frame == "inertial":
            pts = pos[k] + pts @ quat_to_matrix(quat[k]).T
        fname = f"{name}_{k:04d}.vtu"
        _write(meshio, out / fname, pts, mesh.cells,
               {"part": mesh.part, "displacement_m": u,
                "deformation_m": np.linalg.norm(u, axis=1),
                "deformation_scale": np.full(pts.shape[0], scale)})
        entries.append(f'    <DataSet timestep="{t[i]:.6g}" part="0" file="{su.escape(fname)}"/>')
    pvd = out / f"{name}.pvd"
    write_text_atomic(pvd, '<?xml version="1.0"?>\n'
                      f"<!-- flexrocket: elastic deformation drawn x{scale:.4g} ({frame} axes); "
                      "point data displacement_m is true size -->\n"
                      '<VTKFile type="Collection" version="0.1">\n  <Collection>\n'
                      + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd


__all__ = ["VtkMesh", "vtk_mesh", "write_flight_series", "write_modes_vtu"]
