"""The application layer: one case, loaded once, and the jobs run on it.

The command line, the demo and the Python API all go through `Case`:

>>> case = load_case("examples/sounding_rocket.toml")
>>> case.model().n_dof                  # the meshed FE model, with the motor's masses
2220
>>> modes = case.modes(4)               # its free-free modes
>>> [round(float(f), 1) for f in modes.frequencies_hz[modes.n_rigid:]]
[56.6, 56.6, 132.8, 132.8]
>>> flight = case.fly()                 # the flexible ascent
>>> 10_000 < flight.summary["apogee_m"] < 11_000
True

Each stage is computed on first use and kept: the FE model (meshed with the motor's masses, or
imported with them attached), its modes, the reduced body (the case's shapes, or none for the
rigid mode), the propellant's share of it, the aerodynamic tables on the flight's Mach grid,
the `FlightVehicle`, and the `FlightSystem` a flight integrates.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from functools import cached_property
from pathlib import Path

import numpy as np

from .aero.estimator import FLIGHT_MACH_STEP, flight_mach_grid  # noqa: F401 (re-exported)
from .casefile.flight import CaseSpec, load_case_spec
from .errors import ConfigError, FlexrocketError, ParameterError


class Case:
    """A loaded case file and the jobs on it (module docstring)."""

    def __init__(self, spec: CaseSpec, *, aero_transform=None):
        self.spec = spec
        self._bodies: dict = {}
        self._fv: dict = {}
        self._aero: dict = {}
        self._aero_transform = aero_transform  # AeroSet → AeroSet, applied to every table set
        self._body_transform = None  # FlexibleBody → FlexibleBody, applied to each body built
        self._body_parent = None  # the case whose bodies are transformed (`derived`)

    def derived(self, spec: CaseSpec, *, structure: bool = True, aero: bool = True,
                aero_transform=None, body_transform=None) -> Case:
        """A case for ``spec`` — this one's with some inputs changed — that shares what they
        leave alone: the built structure (FE model, vehicle with the motor's masses, reduced
        bodies) when ``structure``, and with it the aerodynamic tables and flight vehicles
        when ``aero`` (and no ``aero_transform``, a map applied to each table set it builds);
        the atmosphere when the weather is the same. ``body_transform``: a map applied to each
        reduced body (`body`) of the new case — this case's when ``structure`` — its flight
        vehicles built on them.

        Parameters
        ----------
        spec : casefile.flight.CaseSpec
            The new case's inputs.
        structure : bool
            Share this case's FE model, vehicle and reduced bodies (built here first).
        aero : bool
            With ``structure``, also share the aerodynamic tables (and, without a
            ``body_transform``, the flight vehicles).
        aero_transform : callable, optional
            AeroSet → AeroSet, applied to every table set the new case builds (no sharing of
            tables then).
        body_transform : callable, optional
            FlexibleBody → FlexibleBody, applied to each reduced body of the new case.

        Returns
        -------
        Case
            The new case; this one is unchanged (apart from what it builds to share).
        """
        new = Case(spec, aero_transform=aero_transform)
        new._body_transform = body_transform
        if spec.weather is self.spec.weather:
            new.__dict__["atmosphere"] = self.atmosphere
        if structure:
            self._model, self.vehicle  # noqa: B018 (built here, once, for every derived case)
            for key in ("_model", "vehicle", "fe_config"):
                if key in self.__dict__:
                    new.__dict__[key] = self.__dict__[key]
            if body_transform is None:
                new._bodies = self._bodies
            else:
                new._body_parent = self
            if aero and aero_transform is None:
                new._aero = self._aero
                if body_transform is None:
                    new._fv = self._fv
        return new

    @classmethod
    def load(cls, path: str | os.PathLike) -> Case:
        """A case file, or an OpenRocket design (``.ork``, converted on the fly:
        `openrocket.convert`).

        Parameters
        ----------
        path : str or path
            The ``.toml`` case file or ``.ork`` design.

        Returns
        -------
        Case
            The loaded case; implausible values (`geometry.plausibility_warnings`) are warned
            about as `UserWarning`.
        """
        import warnings

        from .geometry import plausibility_warnings

        case = cls(load_case_spec(case_file(path)))
        for message in plausibility_warnings(case.spec.vehicle):
            warnings.warn(f"{case.path}: {message}", UserWarning, stacklevel=2)
        return case

    def __repr__(self) -> str:
        m = self.spec.motor
        return (f"Case({str(self.spec.path)!r}, vehicle={self.spec.vehicle.name!r}, "
                f"motor={m.curve.designation or m.curve.source if m else None!r})")

    # ------------------------------------------------------------------ structure
    @property
    def path(self) -> Path:
        return self.spec.path

    @cached_property
    def vehicle(self):
        """The parametric vehicle, with the motor's masses when the motor adds them."""
        v = self.spec.vehicle
        m = self.spec.motor
        if m is not None and m.added_point_masses():
            v = replace(v, point_masses=tuple(v.point_masses) + m.added_point_masses())
        return v

    @cached_property
    def atmosphere(self):
        """The atmosphere flown: the ``[weather]`` sounding's (`dynamics.weather`), else the
        1976 standard atmosphere."""
        from .dynamics.environment import standard_atmosphere_table

        w = self.spec.weather
        return standard_atmosphere_table() if w is None else w.atmosphere_table()

    @cached_property
    def fe_config(self) -> dict | None:
        from .casefile.fe_model import fe_model_config

        return fe_model_config(self.spec.vehicle, self.spec.base_dir)

    def model(self):
        """The detailed FE model: meshed, or imported with the motor's masses attached to the
        body nodes (`fem.masses`).

        Returns
        -------
        fem.model.FEModel
            M and K (SI, B axes), nodes, DOF table and groups; built once and kept.
        """
        return self._model

    @cached_property
    def _model(self):
        from .fem.io import read_model
        from .fem.masses import point_mass_matrix, with_added_mass
        from .fem.mesher import mesh_vehicle

        fe = self.fe_config
        if fe is None:
            return mesh_vehicle(self.vehicle)
        try:
            model = read_model(fe["files"], format=fe.get("format"), units=fe.get("units"),
                               groups=fe.get("groups"))
        except FlexrocketError as exc:
            raise type(exc)(f"{self.path}: [fe_model]: {exc}") from None
        m = self.spec.motor
        if m is not None:
            if m.point_masses:
                raise ConfigError(f"{self.path}: motor.point_masses names vehicle point masses, "
                                  "which an imported FE model does not use; let the motor add "
                                  "its masses, or put them in the FE model and say so in the "
                                  "model")
            body = model.groups.get("body")
            for pm in m.added_point_masses():
                M = point_mass_matrix(model, [-pm.station, 0.0, 0.0], pm.mass, pm.inertia,
                                      nodes=body, name=f"motor.{pm.name}")
                model = with_added_mass(model, M, f"{pm.name} ({pm.mass:g} kg at "
                                                  f"{pm.station:g} m) attached by the motor")
        return model

    def modes(self, n: int = 12, clamp: str | None = None):
        """Natural modes of the case's FE model (`flexrocket modes`).

        Parameters
        ----------
        n : int
            Elastic modes wanted (free-free), or modes per fin (``fin-roots``).
        clamp : str, optional
            None for the free-free modes (the six rigid ones first), or ``fin-roots`` for
            every fin clamped at its root (their spectra merged, lowest first).

        Returns
        -------
        fem.modal.ModalResult
            Eigenvalues ω² [rad²/s²], mass-normalized shapes, identified kinds, the solver.
        """
        from .fem.modal import compute_modes

        return compute_modes(self.model(), clamp, n)

    def body(self, *, rigid: bool = False, shapes: str | None = None):
        """The reduced unrestrained body of the case's FE model, built once and kept.

        Parameters
        ----------
        rigid : bool
            The rigid body of the model's mass (no elastic shapes) instead.
        shapes : str, optional
            A reduction spec (`flexbody.reduce.reduce_model`), default the case's
            ``flight.shapes``.

        Returns
        -------
        flexbody.body.FlexibleBody
            Inertia terms (B axes, about the nose tip), K_q, D_q, shapes at the nodes.
        """
        from .flexbody.reduce import reduce_model, rigid_body

        key = "rigid" if rigid else (shapes or self.spec.flight.shapes)
        if key not in self._bodies:
            if self._body_parent is not None:
                body = self._body_parent.body(rigid=rigid, shapes=shapes)
            else:
                model = self.model()
                body = rigid_body(model) if rigid else reduce_model(
                    model, key, damping=self.spec.flight.damping)
            self._bodies[key] = body if self._body_transform is None else \
                self._body_transform(body)
        return self._bodies[key]

    def propellant_mass_matrix(self):
        """The propellant's mass matrix on the FE model (sparse, n_dof²), or None without a
        motor: its point mass on the body nodes (`fem.masses.point_mass_matrix`).

        Returns
        -------
        scipy.sparse matrix or None
            (n_dof, n_dof) [kg, kg·m²] on the FE model's DOF; kept with the bodies.
        """
        from .fem.masses import point_mass_matrix

        m = self.spec.motor
        if m is None:
            return None
        model = self.model()
        name = m.propellant_point_mass
        pm = next(p for p in self.vehicle.point_masses if p.name == name) \
            if self.fe_config is None else next(p for p in m.added_point_masses()
                                                if p.name == name)
        key = ("propellant matrix", pm.station, pm.mass, tuple(pm.inertia))
        if key not in self._bodies:  # cached with the bodies (shared by derived cases)
            self._bodies[key] = point_mass_matrix(
                model, [-pm.station, 0.0, 0.0], pm.mass, pm.inertia,
                nodes=model.groups.get("body"), name=f"propellant {name!r}")
        return self._bodies[key]

    def propellant_terms(self, body):
        """The propellant's reduced inertia with ``body``'s shapes (None without a motor).

        Parameters
        ----------
        body : flexbody.body.FlexibleBody
            A reduced body of this case's FE model.

        Returns
        -------
        flexbody.inertia.InertiaTerms or None
            The propellant's mass [kg], c [kg·m], J₀ [kg·m²] about the B origin, P, … on the
            body's shapes; None without a motor.
        """
        from .flexbody.inertia import inertia_terms
        from .flexbody.reduce import shape_matrix

        M = self.propellant_mass_matrix()
        if M is None:
            return None
        # cached with the bodies: shared by derived cases that keep the structure and motor
        key = ("propellant", id(body), id(M))
        if key not in self._bodies:
            model = self.model()
            self._bodies[key] = (body, inertia_terms(model, shape_matrix(body, model), M=M))
        return self._bodies[key][1]

    # ------------------------------------------------------------------ aerodynamics
    def aero_tables(self, *, source: str | None = None, mach_max: float | None = None,
                    power_on: bool = False):
        """The aerodynamic tables flown: the case's source (or ``source``), the estimator's on
        the flight's Mach grid (from rest to the case's ``mach_max``, or ``mach_max``), with
        the case's drag table (power off, or on) in place of the source's axial force
        (`vehicle.with_drag_tables`). One grid and one drag for every face: the flight, the
        stability, ``flexrocket aero`` and the API.

        Parameters
        ----------
        source : str, optional
            ``estimator``, ``datcom:PATH`` or ``csv:PATH`` (default the case's
            ``aero.source``).
        mach_max : float, optional
            Extend the estimator's Mach grid to at least this Mach number (never below the
            case's ``mach_max``).
        power_on : bool
            The drag table's power-on axial force (``ca_on``, when it has one).

        Returns
        -------
        aero.summary.AeroSet
            The body, per-fin-set and whole-vehicle tables; built once per (source, grid top,
            power) and kept.
        """
        from .aero.summary import aero_tables
        from .vehicle import with_drag_tables

        a = self.spec.aero
        src = a.source if source is None else source
        top = a.mach_max if mach_max is None else max(float(mach_max), a.mach_max)
        key = (src, top, power_on)
        if key not in self._aero:
            grid = flight_mach_grid(top) if src == "estimator" else None
            aero = aero_tables(self.vehicle, src, grid, fin_profile=a.fin_profile,
                               roughness=a.roughness, protuberances=a.protuberances)
            if a.drag is not None:
                aero = with_drag_tables(aero, a.drag, power_on=power_on)
            if self._aero_transform is not None:
                aero = self._aero_transform(aero)
            self._aero[key] = aero
        return self._aero[key]

    @property
    def aero_set(self):
        """`aero_tables` of the case as flown (power off)."""
        aero = self.aero_tables()
        if aero.body is None:
            raise ConfigError(f"{self.path}: the aero source {self.spec.aero.source!r} gives no "
                              "body-alone table, which the component model needs")
        return aero

    def aero(self):
        """The aerodynamic tables flown (`aero_set`).

        Returns
        -------
        aero.summary.AeroSet
            `aero_tables` power off, which must include a body-alone table.
        """
        return self.aero_set

    def aero_summary(self, mach, *, source: str | None = None) -> dict:
        """The ``flexrocket aero --json`` object at ``mach`` (`aero.summary.aero_summary`) of
        the tables flown (`aero_tables`): the vehicle with the motor's masses (its CG), the
        case's source and drag table.

        Parameters
        ----------
        mach : float or array_like
            Mach number(s) of the summary.
        source : str, optional
            The aero source (default the case's).

        Returns
        -------
        dict
            The JSON-like summary: C_Nα [1/rad], centre of pressure [m], C_A per component
            and in total, the CG [m] and the static margin [calibres] per Mach.
        """
        from .aero.summary import aero_summary

        mach = np.atleast_1d(np.asarray(mach, dtype=float))
        return aero_summary(self.vehicle, self.aero_tables(source=source,
                                                           mach_max=float(mach.max())), mach)

    def flight_vehicle(self, *, rigid: bool = False, power_on: bool = False):
        """The `FlightVehicle`: the body and fin components of `aero_tables` (the case's drag
        table, power off or on, in place of the source's axial force) on key nodes of the
        reduced body.

        Parameters
        ----------
        rigid : bool
            On the rigid body (no elastic shapes).
        power_on : bool
            With the drag table's power-on axial force.

        Returns
        -------
        vehicle.FlightVehicle
            Built once per (rigid, power) and kept; the key nodes the case's (``key_nodes``)
            or chosen automatically.
        """
        from .vehicle import build_flight_vehicle, with_out_of_range

        key = (rigid, power_on, None if rigid else self.spec.flight.shapes)  # on its body
        if key not in self._fv:
            a = self.spec.aero
            keys = dict((self.fe_config or {}).get("key_nodes", {}))
            keys.update(a.key_nodes)
            body = self.body(rigid=rigid)
            known = set(body.node_ids.tolist())
            for name, node in keys.items():
                if not isinstance(node, int) or node not in known:
                    raise ConfigError(f"{self.path}: key_nodes.{name}: {node!r} is not a node of "
                                      "the model")
            aero = self.aero_set if not power_on else self.aero_tables(power_on=True)
            fv = build_flight_vehicle(body, self.vehicle, aero.body, aero.fins, key_nodes=keys,
                                      root_nodes=a.fin_roots)
            if a.out_of_range != "error":
                fv = with_out_of_range(fv, a.out_of_range)
            self._fv[key] = fv
        return self._fv[key]

    def with_fin_thickness(self, thickness: float) -> Case:
        """This case with every fin set's plate thickness changed: the parametric vehicle (for
        the aerodynamics), and the FE model by a sparse add of its thickness split (no
        re-mesh).

        Parameters
        ----------
        thickness : float
            The fins' plate thickness [m], > 0.

        Returns
        -------
        Case
            A new case; this one is unchanged.

        Raises
        ------
        ConfigError
            For an imported FE model, which has no thickness split.
        """
        if not thickness > 0:
            raise ConfigError(f"fin thickness must be > 0 m, got {thickness!r}")
        v = self.spec.vehicle
        spec = replace(self.spec, vehicle=replace(
            v, fins=tuple(replace(fs, thickness=float(thickness)) for fs in v.fins)))
        other = Case(spec)
        model = self.model()
        if model.thickness_split is None:
            raise ConfigError(f"{self.path}: the FE model has no fin-thickness split (only "
                              "meshed models do), so its fin thickness cannot be varied")
        other.__dict__["_model"] = model.with_fin_thickness(float(thickness))
        return other

    def drop_system(self, *, rigid: bool = False):
        """The unpowered `FlightSystem` of the drop test and of the stability trims.

        Parameters
        ----------
        rigid : bool
            On the rigid body.

        Returns
        -------
        dynamics.equations.FlightSystem
            `flight_system` without rail, thrust or power-on aerodynamics.
        """
        sys = self.flight_system(rigid=rigid, rail=False)
        return replace(sys, thrust=None, vehicle_on=None)

    def stability(self, *, mach: float | None = None, altitude: float | None = None,
                  model: str = "detailed", rigid: bool = False, planar_dof: str = "torsion",
                  gamma: float | None = None):
        """Trim and eigen-analysis at one flight condition (`flexrocket stability`).

        Parameters
        ----------
        mach : float, optional
            The terminal fall's Mach number (the altitude where the drop reaches it), or with
            ``altitude`` the steady flight's.
        altitude : float, optional
            Geometric altitude [m] of the condition.
        model : str
            ``detailed`` (the reduced flexible body) or ``planar`` (the low-detail model).
        rigid : bool
            The detailed model without its elastic shapes.
        planar_dof : str
            The planar model's fin freedom: ``torsion`` or ``flap``.
        gamma : float, optional
            Flight-path angle [rad] of a steady flight (default: the vertical fall).

        Returns
        -------
        stability.analysis.StabilityResult
            The trim, the eigenvalues [1/s] and the damping measure σ_d (its ``text()`` and
            ``as_dict()`` are the CLI's).
        """
        from .stability.analysis import stability_at

        return stability_at(self, mach=mach, altitude=altitude, model=model, rigid=rigid,
                            planar_dof=planar_dof, gamma=gamma)

    def sweep(self, thickness=None, mach=None, *, models=None, planar_dof: str | None = None,
              altitude: float | None = None, gamma: float | None = None, executor=None,
              out_dir=None, resume: bool = False, progress: bool = False,
              check_basis: bool = True, time_check: int = 0, basis: str | None = None):
        """The stability diagram: σ_d over fin thickness × Mach, and t_crit at each Mach
        (`flexrocket sweep`, the paper's fig. 7).

        Parameters
        ----------
        thickness, mach : array_like or str, optional
            Fin thicknesses [m] and Mach numbers: arrays, or ``"A:B:N"`` / comma lists with
            units (`units.parse_range`); default the case's ``[sweep]``.
        models : sequence of str or str, optional
            ``detailed``, ``planar`` or ``both`` (default the case's).
        planar_dof : str, optional
            The planar model's fin freedom, ``torsion`` or ``flap``.
        altitude, gamma : float, optional
            A steady flight at ``altitude`` [m] and path angle ``gamma`` [rad] instead of the
            terminal fall.
        executor : str or executor, optional
            ``serial``, ``processes:N``, ``dask-local`` or ``dask://ADDRESS``, or a `parallel`
            executor.
        out_dir : path, optional
            Where the points' log (for ``resume``) and ``sweep.nc`` are written.
        resume : bool
            Take the finished points of ``out_dir``'s log.
        progress : bool
            A progress bar on standard error.
        check_basis : bool
            Check the thickness basis against fresh reductions at a few points.
        time_check : int
            Points at which a time-domain drop cross-checks the eigenvalue.
        basis : str, optional
            The detailed body over thickness: ``union`` (one Ritz basis of the shapes at three
            sample thicknesses, fast) or ``fresh`` (the case's shapes reduced afresh at each
            thickness, exact); default the case's ``sweep.basis``.

        Returns
        -------
        stability.sweep.SweepResult
            The σ_d grids per model, t_crit [m] per Mach, the checks (``text()``,
            ``as_dict()``).
        """
        from .parallel import get_executor
        from .stability.sweep import SweepSpec, run_sweep
        from .units import parse_range

        d = self.spec.sweep

        def grid(value, default, what, kind):
            if value is None:
                value = default
            if isinstance(value, str):
                return parse_range(value, what, kind)
            return np.asarray(value, dtype=float)

        model = models or d.model
        if isinstance(model, str):
            model = ("detailed", "planar") if model == "both" else (model,)
        spec = SweepSpec(thickness=grid(thickness, d.thickness, "sweep thickness", "length"),
                         mach=grid(mach, d.mach, "sweep mach", "dimensionless"),
                         models=tuple(model), planar_dof=planar_dof or d.planar_fin,
                         altitude=altitude, gamma=-np.pi / 2 if gamma is None else gamma,
                         basis=basis or d.basis)
        kw = dict(out_dir=out_dir, resume=resume, progress=progress, check_basis=check_basis,
                  time_check=time_check)
        if executor is None or isinstance(executor, str):
            with get_executor(executor or d.executor) as ex:
                return run_sweep(self, spec, executor=ex, **kw)
        return run_sweep(self, spec, executor=executor, **kw)

    # ------------------------------------------------------------------ control
    def plant(self, *, mach: float, altitude: float | None = None, gamma: float | None = None,
              powered: bool = False, inputs=None, outputs=None, rigid: bool = False):
        """The linear control-design plant (A, B, C, D) at a trim (`flexrocket linearize`).

        Parameters
        ----------
        mach : float
            Mach number of the trim: the terminal fall's, or with ``altitude`` a steady
            flight's.
        altitude : float, optional
            Altitude [m] of a steady flight.
        gamma : float, optional
            Its flight-path angle [rad].
        powered : bool
            The thrust balancing drag and weight (a powered trim).
        inputs, outputs : sequence of str or dict, optional
            Signal specs (`control.signals`: ``tvc``, ``fin:2``, ``gyro@station:0.4m``, …);
            default the case's ``[actuators]`` and ``[sensors]``.
        rigid : bool
            Without the elastic shapes.

        Returns
        -------
        control.plant.Plant
            The state-space matrices with the signals' names and units, its poles.
        """
        from .control.plants import plant_at

        return plant_at(self, mach=mach, altitude=altitude, gamma=gamma, powered=powered,
                        inputs=inputs, outputs=outputs, rigid=rigid)

    def plants(self, times, *, inputs=None, outputs=None, rigid: bool = False, flight=None):
        """Frozen-time plants along the ascent.

        Parameters
        ----------
        times : sequence of float
            Times [s] after lift-off.
        inputs, outputs : sequence of str or dict, optional
            Signal specs, as in `plant`.
        rigid : bool
            Without the elastic shapes.
        flight : results.flight.Flight, optional
            The ascent to freeze (default: flown here).

        Returns
        -------
        list of control.plant.Plant
            One plant per time, linearized about the flight's state there.
        """
        from .control.plants import plants_along_ascent

        return plants_along_ascent(self, times, inputs=inputs, outputs=outputs, rigid=rigid,
                                   flight=flight)

    # ------------------------------------------------------------------ flutter
    def flutter(self, *, altitude: float = 0.0, method: str = "both", options=None):
        """Every fin set's flutter at one altitude (`flexrocket flutter`).

        Parameters
        ----------
        altitude : float
            Altitude [m] (the standard atmosphere's density and speed of sound there).
        method : str
            ``modal`` (p–k on the FE fin's root-clamped modes), ``tn4197`` (NACA TN 4197's
            estimate) or ``both``.
        options : aeroelastic.study.FlutterOptions, optional
            Modes, damping, Mach range, piston-theory form, the transonic treatment.

        Returns
        -------
        list of aeroelastic.analysis.FinFlutter
            Per fin set: the p–k sweep (flutter and divergence speeds [m/s]) and TN 4197's.
        """
        from .aeroelastic.study import FlutterOptions, flutter_of_case

        return flutter_of_case(self, altitude, method=method,
                               options=options or FlutterOptions())

    def flutter_margins(self, flight=None, *, method: str = "both", options=None,
                        progress=None):
        """The flutter margin V_f / V of every fin set along a flight.

        Parameters
        ----------
        flight : results.flight.Flight, optional
            The flight (default: the case's ascent, flown here).
        method : str
            ``modal``, ``tn4197`` or ``both``.
        options : aeroelastic.study.FlutterOptions, optional
            As in `flutter`.
        progress : callable, optional
            Called once per flight sample done.

        Returns
        -------
        list of aeroelastic.analysis.FlightMargins
            Per fin set: the margin over time per method, its minimum and where.
        """
        from .aeroelastic.study import FlutterOptions, flight_margins

        return flight_margins(self, flight or self.fly(), method=method,
                              options=options or FlutterOptions(), progress=progress)

    def flutter_thickness(self, thickness, *, altitude: float = 0.0, method: str = "both",
                          max_airspeed: float | None = None, options=None, progress=None):
        """The fins' flutter speed over their thickness.

        Parameters
        ----------
        thickness : sequence of float
            Fin thicknesses [m].
        altitude : float
            Altitude [m].
        method : str
            ``modal``, ``tn4197`` or ``both``.
        max_airspeed : float, optional
            The flight's largest airspeed [m/s]: the study then gives the thinnest fin that
            reaches it.
        options : aeroelastic.study.FlutterOptions, optional
            As in `flutter`.
        progress : callable, optional
            Called once per thickness done.

        Returns
        -------
        aeroelastic.study.ThicknessStudy
            Flutter speeds [m/s] per fin set × thickness, the required thickness.
        """
        from .aeroelastic.study import FlutterOptions, thickness_study

        return thickness_study(self, thickness, altitude=altitude, method=method,
                               max_airspeed=max_airspeed, options=options or FlutterOptions(),
                               progress=progress)

    # ------------------------------------------------------------------ flight
    def flight_system(self, *, rigid: bool = False, wind=None, rail: bool = True):
        """The `FlightSystem` of an ascent (with the rail) or a drop (``rail=False``).

        Parameters
        ----------
        rigid : bool
            On the rigid body.
        wind : dynamics.wind.WindModel, optional
            The wind (default the case's).
        rail : bool
            Include the launch rail.

        Returns
        -------
        dynamics.equations.FlightSystem
            The flight vehicle, variable mass body, atmosphere, wind, site altitude [m], the
            motor's thrust at the body node nearest the nozzle (with a motor), the rail.
        """
        from .dynamics.environment import standard_atmosphere_table
        from .dynamics.equations import FlightSystem, Thrust, thrust_line
        from .dynamics.massmodel import VariableMassBody
        from .dynamics.scenarios import rail_for

        fv = self.flight_vehicle(rigid=rigid)
        body = fv.body
        m = self.spec.motor
        thrust = None
        mass = VariableMassBody(body, self.propellant_terms(body))
        if m is not None:
            from .propulsion import Motor

            motor = Motor(curve=m.curve, nozzle_station=m.position,
                          propellant_mass=m.propellant_mass,
                          propellant_station=m.propellant_station,
                          propellant_inertia=m.propellant_inertia, misalignment=m.misalignment,
                          offset=m.offset, jet_damping=m.jet_damping,
                          point_masses=m.point_masses)
            nodes = body.groups.get("body", body.node_ids)
            rows = body.node_index(nodes)
            r = rows[int(np.argmin(np.linalg.norm(body.coords[rows] - [-m.position, 0, 0],
                                                  axis=1)))]
            thrust = Thrust(motor=motor, node=int(body.node_ids[r]), position=body.coords[r],
                            shapes=body.node_shapes[r],
                            line=thrust_line(m.misalignment),
                            offset=np.array([0.0, *m.offset]))
        launch = self.spec.launch
        rail_obj = None
        if rail:
            nozzle = m.position if m is not None else self.vehicle.length
            fwd = launch.guides[0] if launch.guides else None
            rail_obj = rail_for(launch, nozzle, fwd)
        vehicle_on = None
        if m is not None and self.spec.aero.drag is not None and \
                self.spec.aero.drag.has("ca_on"):
            vehicle_on = self.flight_vehicle(rigid=rigid, power_on=True)
        atmosphere = standard_atmosphere_table() if self.spec.weather is None else \
            self.atmosphere
        return FlightSystem(vehicle=fv, mass=mass, atmosphere=atmosphere,
                            wind=self.spec.wind if wind is None else wind,
                            site_altitude=launch.site_altitude, thrust=thrust, rail=rail_obj,
                            vehicle_on=vehicle_on)

    def solver_options(self, **overrides):
        """The integrator's options from the case's ``[flight]`` table.

        Parameters
        ----------
        **overrides
            `dynamics.simulator.SolverOptions` fields replacing the case's (``rtol``,
            ``max_step`` [s], ``output_rate`` [Hz], ``max_time`` [s], ``compiled_loop``, or
            any other field).

        Returns
        -------
        dynamics.simulator.SolverOptions
            The options.
        """
        from .dynamics.simulator import SolverOptions

        f = self.spec.flight
        kw = dict(rtol=f.rtol, max_step=f.max_step, output_rate=f.output_rate,
                  max_time=f.max_time, compiled_loop=f.compiled_loop)
        kw.update(overrides)
        return SolverOptions(**kw)

    def fly(self, *, rigid: bool = False, options=None, progress: bool = False,
            to_ground: bool | None = None, detail: bool = True, controller=None,
            sensors=None, actuators=None, seed: int | None = None):
        """The powered ascent from the rail to apogee (or to the ground), and on the case's
        recovery devices to landing (`flexrocket fly`).

        Parameters
        ----------
        rigid : bool
            Fly the rigid body (no elastic shapes).
        options : dynamics.simulator.SolverOptions, optional
            Tolerances, steps and output rate (default the case's ``[flight]``).
        progress : bool
            A progress bar of simulated time on standard error.
        to_ground : bool, optional
            Fly on past apogee (default the case's ``flight.to_ground``).
        detail : bool
            False leaves out of the dataset what the summary does not need (the Monte
            Carlo's runs): the key-node loads and the descent (kept in ``Flight.descent``).
        controller : str or object, optional
            Fly under a controller (`control.flown.make_controller`: ``pid``, ``apogee``,
            ``module:function``, or a controller object); default the case's ``[control]
            controller`` (``"none"``: none).
        sensors, actuators : sequence, optional
            The flown `control.sensors.SensorSpec` and `control.actuators.ActuatorSpec`
            (default the case's ``[sensors]`` and ``[actuators]``).
        seed : int, optional
            The sensors' noise seed (default ``[control] seed``).

        Returns
        -------
        results.flight.Flight
            The time histories (an xarray Dataset, SI units), the summary (apogee [m], max
            speed [m/s], max q [Pa], …), the run; ``text()`` is the CLI's report. Under a
            controller, its record (``control``, the dataset's ``control_time`` variables,
            the summary's ``control``); the key-node loads are left out when it moves the fins,
            air brakes or node loads (the dataset's aerodynamics are those of the vehicle
            without its inputs).
        """
        from .dynamics.scenarios import ascent
        from .dynamics.simulator import Simulator
        from .results.flight import flight_result

        if self.spec.motor is None:
            raise ConfigError(f"{self.path}: an ascent needs a [motor] table")
        sys = self.flight_system(rigid=rigid)
        options = options or self.solver_options()
        if controller is None and self.spec.control is not None:
            controller = self.spec.control.controller
        if controller is None or controller == "none":
            sim, loop = Simulator(sys, options), None
        else:
            from .control.flown import controlled_simulator

            sim, loop = controlled_simulator(self, sys, options, controller, sensors=sensors,
                                             actuators=actuators, seed=seed)
            sys = sim.sys
        down = self.spec.flight.to_ground if to_ground is None else to_ground
        y0, plan = ascent(sys, sim, to_ground=down)
        run = _run_with_progress(sim, y0, plan, progress, "ascent")
        moved_aero = loop is not None and any(s.kind != "tvc" for s in loop.inputs)
        flight = flight_result(run, self.vehicle, kind="ascent", rigid=rigid,
                               site_altitude=self.spec.launch.site_altitude,
                               loads=detail and not moved_aero)
        if loop is not None:
            name = controller if isinstance(controller, str) else type(controller).__name__
            flight = flight.with_control(loop.record, name)
        if self.spec.recovery and flight.summary.get("reason") == "apogee":
            descent = self.descend(flight)
            ds = _with_descent(flight.dataset, descent) if detail else flight.dataset
            flight = replace(flight, descent=descent, dataset=ds,
                             summary={**flight.summary, **descent.summary()})
        return flight

    def descend(self, flight):
        """The descent on the case's ``[[recovery]]`` devices from the end of ``flight`` (its
        apogee) to the ground (`dynamics.recovery`): the burnt-out vehicle a point mass, its
        own axial drag (the flight's C_A, at zero α) until the first device opens.

        Parameters
        ----------
        flight : results.flight.Flight
            The ascent (its last sample the start of the descent).

        Returns
        -------
        dynamics.recovery.Descent
            The descent's trajectory over its own time [s] (position and velocity in I [m,
            m/s]), the devices' drag area [m²], opening times and shocks, the landing.
        """
        from .dynamics.environment import standard_atmosphere_table
        from .dynamics.recovery import descend

        ds = flight.dataset
        atm = standard_atmosphere_table() if self.spec.weather is None else self.atmosphere
        aero = self.aero_tables()
        total = aero.total
        ca = np.asarray(total.coefficients["ca"], dtype=float)
        ca = ca if ca.ndim == 1 else ca[:, 0]
        mach_grid, a_ref = np.asarray(total.mach, dtype=float), total.reference_area
        profile = self.spec.wind.profile

        # the column the descent falls through, tabulated every 5 m (the per-call cost of the
        # tables' Hermite evaluation would dominate the point-mass integration)
        site = self.spec.launch.site_altitude
        top = float(ds["position_m"].values[:, 2].max()) + 100.0
        zs = np.arange(-50.0, top + 5.0, 5.0)
        ln_rho = np.log(atm.density(zs + site))
        a_col, g_col = atm.speed_of_sound(zs + site), atm.gravity(zs + site)
        w_col = np.asarray(profile.velocity(np.maximum(zs, 0.0)), dtype=float).reshape(-1, 3)

        def column(values):
            return lambda z_asl: float(np.interp(z_asl - site, zs, values))

        sound = column(a_col)

        def body_cd_a(speed, z_asl):
            return float(np.interp(speed / sound(z_asl), mach_grid, ca)) * a_ref

        def wind(h):
            return np.array([np.interp(h, zs, w_col[:, 0]), np.interp(h, zs, w_col[:, 1]), 0.0])

        log_density = column(ln_rho)
        return descend(
            float(ds["time"].values[-1]), ds["position_m"].values[-1],
            ds["velocity_mps"].values[-1], float(ds["mass_kg"].values[-1]), self.spec.recovery,
            density=lambda z: math.exp(log_density(z)), gravity=column(g_col),
            wind=wind, body_cd_a=body_cd_a,
            events=dict(flight.summary.get("events", {})),
            site_altitude=self.spec.launch.site_altitude,
            max_time=max(3600.0, self.spec.flight.max_time))

    def load_stations(self) -> np.ndarray:
        """The case's ``[loads] stations`` [m] (`casefile.parse_loads`), else every body
        section joint and 20 evenly spaced cuts (`loads.flight.default_stations`).

        Returns
        -------
        ndarray
            Cut stations [m aft of the nose tip].
        """
        from .casefile.flight import parse_loads
        from .loads.flight import default_stations

        given = parse_loads(self.spec.vehicle.extra.get("loads", {}))
        return default_stations(self.vehicle) if given is None else given

    def loads(self, flight=None, *, scenario: str = "ascent", stations=None,
              rigid: bool = False):
        """The structural loads along the body and at the fin roots over a flight, by force
        summation (`flexrocket loads`).

        Parameters
        ----------
        flight : results.flight.Flight, optional
            The flight (default: the case's ``scenario``, flown here).
        scenario : str
            ``ascent`` or ``drop``, when no flight is given.
        stations : sequence of float, optional
            Cut stations [m aft of the nose tip] (default the case's ``[loads]``, else every
            section joint and 20 evenly spaced cuts).
        rigid : bool
            Fly the rigid body, when no flight is given.

        Returns
        -------
        loads.flight.FlightLoads
            Axial force, shears, bending moments and torque per station over time, their
            envelopes, the equivalent axial load and the margins on the allowables.
        """
        from .loads.flight import flight_loads

        if flight is None:
            if scenario == "drop":
                flight = self.drop(rigid=rigid)
            elif scenario == "ascent":
                flight = self.fly(rigid=rigid)
            else:
                raise ParameterError("scenario", f"expected ascent or drop, got {scenario!r}")
        if getattr(flight, "control", None) is not None:
            raise ConfigError(f"{self.path}: the structural loads of a controlled flight are "
                              "not computed: the loads' operator does not yet carry the "
                              "actuators' loads (the gimbaled thrust, the moved fins)")
        rigid = bool(flight.run.system.layout.n == 0)
        if stations is None:
            stations = self.load_stations()
        st = np.atleast_1d(np.asarray(stations, dtype=float))
        if st.size == 0 or np.any(~np.isfinite(st)) or np.any(st <= 0) or \
                np.any(st >= self.vehicle.length):
            raise ParameterError("stations", f"expected stations inside the body (0, "
                                 f"{self.vehicle.length:g}) m, got {st.tolist()}")
        body = self.body(rigid=rigid)
        key = ("loads", id(body), st.tobytes())  # the bodies live in the same cache
        result = flight_loads(self.model(), body, flight, stations=st,
                              vehicle=self.vehicle, m_prop=self.propellant_mass_matrix(),
                              guides=self.spec.launch.guides or None,
                              body_table=self._drag_parts_table(),
                              setup=self._bodies.get(key))
        self._bodies[key] = result.setup
        return result

    def _drag_parts_table(self):
        """The body table whose axial-force parts spread the drag in the loads: the source's,
        or — for a source without them (DATCOM, CSV) — the estimator's for this vehicle."""
        body = self.aero_tables().body
        if body is not None and "ca_friction" in body.coefficients:
            return body
        return self.aero_tables(source="estimator").body

    def drop(self, *, altitude: float | None = None, gust=None, duration: float | None = None,
             rigid: bool = False, options=None, progress: bool = False):
        """The drop test (paper §4.2): released at rest, nose down, falling to its terminal
        speed, then met by the drop's side gust (`flexrocket drop`).

        Without a ``duration`` (here or the case's ``drop.duration``) the drop runs until the
        fall is quasi-steady and the gust's response has decayed
        (`dynamics.scenarios.drop_settling`), doubling its length from 30 s (or the gust's
        start + 20 s) up to ``flight.max_time``, or until the ground. The summary's
        ``settled`` and ``settling`` say how far it came; ``settling.message`` what it did
        not reach.

        Parameters
        ----------
        altitude : float, optional
            Release height [m above the site] (default the case's ``drop.altitude``).
        gust : dynamics.wind.Gust, optional
            The side gust (default the case's ``[drop.gust]``), added to the case's wind.
        duration : float, optional
            Length of the run [s].
        rigid : bool
            Drop the rigid body.
        options : dynamics.simulator.SolverOptions, optional
            As in `fly`.
        progress : bool
            A progress bar on standard error.

        Returns
        -------
        results.flight.Flight
            As in `fly`, with ``settled`` and ``settling`` in the summary.
        """
        from .dynamics.scenarios import drop as drop_plan
        from .dynamics.scenarios import drop_settling
        from .dynamics.simulator import Simulator
        from .results.flight import flight_result

        d = self.spec.drop
        gust = d.gust if gust is None else gust
        wind = self.spec.wind
        if gust is not None:
            wind = replace(wind, gusts=tuple(wind.gusts) + (gust,))
        given = duration if duration is not None else d.duration
        if given is not None and not given > 0:
            raise ParameterError("duration", f"must be > 0 s, got {given}")
        max_time = self.spec.flight.max_time
        length = given if given is not None else min(
            max(30.0, gust.start_time + 20.0 if gust is not None else 0.0), max_time)
        sys = replace(self.drop_system(rigid=rigid), wind=wind)
        while True:  # a fresh Simulator each time: it keeps the air path where gusts began
            sim = Simulator(sys, options or self.solver_options())
            y0, plan = drop_plan(sys, altitude=d.altitude if altitude is None else altitude,
                                 pitch=d.pitch, heading=d.heading, duration=length)
            run = _run_with_progress(sim, y0, plan, progress, "drop")
            flight = flight_result(run, self.vehicle, kind="drop", rigid=rigid,
                                   site_altitude=self.spec.launch.site_altitude)
            ds = flight.dataset
            settling = drop_settling(
                ds["time"].values, ds["airspeed_mps"].values, ds["total_alpha_deg"].values,
                gust_start=None if gust is None else gust.start_time,
                gust_length=None if gust is None else gust.length)
            if (given is not None or settling.settled or run.reason != "end time"
                    or length >= max_time):
                break
            length = min(2.0 * length, max_time)
        flight.summary["settled"] = settling.settled
        flight.summary["settling"] = settling.as_dict()
        return flight


def _with_descent(ds, descent):
    """``ds`` with the descent's trajectory on its own time axis (``descent_time``)."""
    return ds.assign_coords(descent_time=("descent_time", descent.time, {"units": "s"})).assign(
        descent_position_m=(("descent_time", "xyz"), descent.position,
                            {"units": "m", "description": "position in I (x east, y north, "
                             "z up above the site), the descent on the recovery devices"}),
        descent_velocity_mps=(("descent_time", "xyz"), descent.velocity, {"units": "m/s"}),
        descent_drag_area_m2=("descent_time", descent.drag_area,
                              {"units": "m^2", "description": "the open devices' C_D·S"}))


def _run_with_progress(sim, y0, plan, progress: bool, label: str):
    if not progress:
        return sim.run(y0, 0.0, plan)
    import sys

    from tqdm import tqdm

    bar = tqdm(desc=label, unit="s", total=None, file=sys.stderr, bar_format=(
        "{desc}: t = {n:.2f} s simulated [{elapsed}, {rate_fmt}]"))

    def tick(t):
        bar.update(float(t) - bar.n)  # tqdm redraws at most every mininterval

    try:
        return sim.run(y0, 0.0, plan, progress=tick)
    finally:
        bar.close()


def case_file(path: str | os.PathLike) -> Path:
    """``path`` itself, or for an OpenRocket ``.ork`` the case converted from it (written once
    per design content under the temporary folder, with its thrust and drag files).

    Parameters
    ----------
    path : str or path
        A case file or an OpenRocket design (``.ork``, by its suffix).

    Returns
    -------
    pathlib.Path
        ``path`` itself, or the converted case file (``flexrocket-ork-<digest>/<stem>.toml``).

    Raises
    ------
    ConfigError
        When the design cannot be read.
    """
    path = Path(path)
    if path.suffix.lower() != ".ork":
        return path
    import hashlib
    import tempfile

    from .openrocket.convert import CONVERTER_VERSION, import_ork

    try:
        digest = hashlib.sha1(path.read_bytes() + CONVERTER_VERSION.encode()).hexdigest()[:16]
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    target = Path(tempfile.gettempdir()) / f"flexrocket-ork-{digest}" / f"{path.stem}.toml"
    if not target.exists():
        import_ork(path, target)
    return target


CASE_SUFFIXES = (".toml", ".ork")


def load_model(paths, *, format: str | None = None, units: str | None = None):
    """The detailed FE model of a case file or OpenRocket design, or of FE files given directly.
    The one way every face loads a model.

    Parameters
    ----------
    paths : path or sequence of paths
        One case file (``.toml``) or design (``.ork``): its model (`Case.model`: meshed, or
        imported through ``[fe_model]``, with the motor's masses). Else FE files (ANSYS,
        Nastran, Abaqus, Matrix Market, OP4, native: `fem.io.read_model`).
    format : str, optional
        The FE files' format (detected from their content when not given).
    units : str, optional
        The FE files' unit system, e.g. ``mm-t-s`` (default SI).

    Returns
    -------
    fem.model.FEModel
        M and K (SI, B axes), nodes, DOF table and groups.

    Examples
    --------
    >>> from flexrocket import load_model
    >>> model = load_model("examples/sounding_rocket.toml")
    >>> model.n_dof
    2220
    """
    from .fem.io import read_model

    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    paths = [Path(p) for p in paths]
    for p in paths:
        if not p.exists():
            raise ConfigError(f"{p}: no such file")
    if len(paths) == 1 and paths[0].suffix.lower() in CASE_SUFFIXES:
        if format or units:
            raise ConfigError(f"{paths[0]}: format and units apply to FE files; a case file "
                              "says them in its [fe_model] table")
        return Case.load(paths[0]).model()
    return read_model(paths, format=format, units=units)


def load_case(path: str | os.PathLike) -> Case:
    """Load a case: a case file (the vehicle's TOML with its flight tables) or an OpenRocket
    design (``.ork``, converted on the fly).

    Parameters
    ----------
    path : path
        The ``.toml`` case file or ``.ork`` design.

    Returns
    -------
    Case
        The jobs on it (``model``, ``modes``, ``body``, ``fly``, ``drop``, ``stability``,
        ``sweep``, ``plant``, ``flutter``, ``loads``, …), each built once and kept.

    Raises
    ------
    ConfigError
        Naming the file, the table and the key of a bad input.
    """
    return Case.load(path)


__all__ = ["Case", "case_file", "load_case", "load_model"]
