"""Command-line front end: ``flexrocket SUBCOMMAND ...`` (DESIGN §10).

Each subcommand prints a readable table, or with ``--json`` one JSON object on stdout in SI
units (the keys are a contract users' scripts rely on: extend, never rename).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from . import schema
from .errors import FlexrocketError


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def load_model(paths, fmt: str | None = None, units: str | None = None):
    """FE model of a case file (meshed or imported, with the motor's masses), an OpenRocket
    ``.ork``, or FE files (`case.load_model`)."""
    from .case import load_model as load

    return load(paths, format=fmt, units=units)


def _cmd_model(args) -> dict:
    model = load_model(args.config, args.format, args.units)
    out = model.summary()
    if not args.json:
        print(model.text(", ".join(args.config)))
    return out


def _reduced(model, args, out: dict) -> None:
    """The `modes --reduce` part: build the flexible body and report it."""
    from .fem.modal import ModalResult
    from .flexbody.reduce import reduce_model

    t0 = time.perf_counter()
    body = reduce_model(model, args.reduce, geometric=args.geometric)
    out["reduce_time_s"] = time.perf_counter() - t0
    out.update(body.summary())
    if args.save_body:
        body.save(args.save_body)
    if args.plot:
        from .results.modeplot import plot_modes

        phi = body.node_shapes[model.dof_node_index, model.dofs[:, 1] - 1]
        shapes = ModalResult(
            eigenvalues=np.zeros(body.n_q), shapes=phi, n_rigid=0,
            kinds=tuple(body.shape_labels), fins=(None,) * body.n_q, label="reduced-model",
        )
        plot_modes(model, shapes, args.plot, max_modes=body.n_q, frequencies=False)
    if not args.json:
        print(body.text())


def _cmd_modes(args) -> dict:
    from .fem.modal import compute_modes

    model = load_model(args.config, args.format, args.units)
    t0 = time.perf_counter()
    modes = compute_modes(model, args.clamp, args.n)
    out = {"modes": modes.table(), "label": modes.label, "solver": modes.solver,
           "solve_time_s": time.perf_counter() - t0}
    if not args.json:
        print(modes.text(", ".join(args.config), model.n_dof))
    if args.vtk:
        from .results.vtk import write_modes_vtu

        out["vtk"] = str(write_modes_vtu(model, modes, args.vtk))
    if args.reduce:
        _reduced(model, args, out)
    elif args.plot:
        from .results.modeplot import plot_modes

        plot_modes(model, modes, args.plot, max_modes=args.n)
    return out


def _cmd_convert(args) -> dict:
    from .fem.io import write_model

    *inputs, output = args.files
    if not inputs:
        raise FlexrocketError("convert: give the input file(s) and then the output file")
    model = load_model(inputs, args.format, args.units)
    written = write_model(model, output, format=args.to)
    out = {"inputs": inputs, "written": [str(p) for p in written], "n_dof": model.n_dof,
           "n_nodes": model.n_nodes}
    if not args.json:
        print(f"read {model.n_nodes} nodes, {model.n_dof} DOF from {', '.join(inputs)}")
        for p in written:
            print(f"wrote {p}")
    return out


def _mach_list(text: str) -> np.ndarray:
    try:
        mach = np.array([float(v) for v in text.split(",") if v.strip()])
    except ValueError:
        raise FlexrocketError(
            f"--mach: expected numbers separated by commas, got {text!r}") from None
    if mach.size == 0 or np.any(~(mach > 0)):
        raise FlexrocketError(f"--mach: Mach numbers must be > 0, got {text!r}")
    return mach


def _cmd_aero(args) -> dict:
    from .aero.summary import format_summary
    from .case import load_case

    case = load_case(args.config)
    mach = _mach_list(args.mach)
    out = case.aero_summary(mach, source=args.source)
    if args.plot:
        from .results.aeroplot import plot_aero

        aero = case.aero_tables(source=args.source, mach_max=float(mach.max()))
        lo, hi = aero.total.mach[0], aero.total.mach[-1]
        plot_aero(case.aero_summary(np.linspace(lo, hi, 200), source=args.source), args.plot)
    if not args.json:
        print(format_summary(out))
    return out


def _gust_arg(text: str | None):
    if text is None:
        return None
    from .dynamics.wind import Gust

    try:
        speed, length, start = (float(v) for v in text.split(","))
    except ValueError:
        raise FlexrocketError(f"--gust: expected SPEED,LENGTH,TIME (m/s, m, s), got {text!r}"
                              ) from None
    try:
        return Gust(amplitude=speed, length=length, start_time=start)
    except FlexrocketError as exc:
        raise FlexrocketError(f"--gust: {exc}") from None


def _flight_outputs(case, flight, rigid_flight, out_dir, stem: str, args) -> None:
    """Dataset, plot and summary of a flight under ``out_dir``."""
    from pathlib import Path

    from .results.flightplot import plot_flight

    out = Path(out_dir)
    flight.to_netcdf(out / f"{stem}.nc")
    plot_flight(flight, out / f"{stem}.png", rigid=rigid_flight,
                title=f"{case.spec.vehicle.name}: {stem}")
    if getattr(flight, "control", None) is not None:
        from .results.controlflightplot import plot_control_flight

        plot_control_flight(flight, out / f"{stem}_control.png",
                            title=f"{case.spec.vehicle.name}: {stem}, controlled")


def _flight_command(args, case, flight, stem: str, title: str) -> dict:
    """The summary of a flown ``flight`` (files ``stem[_rigid]`` under --out, the printout);
    with --loads its structural loads join the dataset and the summary (``loads``)."""
    out = dict(flight.summary)
    if getattr(args, "loads", False):
        loads = case.loads(flight)
        flight = flight.with_loads(loads)
        out["loads"] = loads.summary()
    if args.out:
        _flight_outputs(case, flight, None, args.out, f"{stem}_rigid" if args.rigid else stem,
                        args)
        out["outputs"] = args.out
    if args.vtk:
        from .results.vtk import write_flight_series

        body = case.body(rigid=args.rigid)
        pvd = write_flight_series(case.model(), body, flight.dataset, args.vtk, name=stem,
                                  frames=args.vtk_frames, scale=args.vtk_scale,
                                  frame=args.vtk_frame)
        out["vtk"] = str(pvd)
        if not args.json:
            print(f"ParaView series: {pvd}")
    if not args.json:
        print(flight.text(f"{title} (rigid)" if args.rigid else title))
    return out


def _cmd_fly(args) -> dict:
    from .case import load_case

    case = load_case(args.config)
    flight = case.fly(rigid=args.rigid, progress=not args.json, controller=args.controller,
                      seed=args.seed)
    return _flight_command(args, case, flight, "flight", "ascent")


def _cmd_drop(args) -> dict:
    from .case import load_case
    from .units import parse_quantity

    case = load_case(args.config)
    if args.altitude is not None and not args.altitude > 0:
        raise FlexrocketError(f"--altitude: must be > 0 m, got {args.altitude}")
    duration = None if args.duration is None else parse_quantity(args.duration, "time",
                                                                   "--duration")
    flight = case.drop(altitude=args.altitude, gust=_gust_arg(args.gust), rigid=args.rigid,
                       duration=duration, progress=not args.json)
    return _flight_command(args, case, flight, "drop", "drop test")


def _one_thickness(text: str, command: str) -> float:
    """The fin thickness [m] of a one-point command: the range grammar of sweep and flutter
    (`units.parse_range`), holding a single value."""
    from .aeroelastic.analysis import thickness_grid

    t = thickness_grid(text, "--thickness")
    if t.size != 1:
        raise FlexrocketError(f"{command} --thickness: one thickness (e.g. 2mm) for one point, got "
                              f"{t.size} ({text!r}); sweep and flutter take a range")
    return float(t[0])


def _cmd_stability(args) -> dict:
    from .case import load_case
    from .units import parse_quantity

    case = load_case(args.config)
    if args.thickness is not None:
        case = case.with_fin_thickness(_one_thickness(args.thickness, args.command))
    if args.mach is None and args.altitude is None:
        raise FlexrocketError("stability: give --mach (the terminal fall at that Mach) or "
                              "--altitude")
    gamma = None if args.gamma is None else parse_quantity(args.gamma, "angle", "--gamma")
    res = case.stability(mach=args.mach, altitude=args.altitude, model=args.model,
                         rigid=args.rigid, planar_dof=args.planar_fin, gamma=gamma)
    out = res.as_dict()
    if not args.json:
        print(res.text())
    return out


def _cmd_sweep(args) -> dict:
    from pathlib import Path

    from .case import load_case
    from .units import parse_quantity, parse_range

    case = load_case(args.config)
    d = case.spec.sweep  # the case file's [sweep] defaults, then the built-in ones

    def given(name: str):
        v = getattr(args, name)
        return (v, f"--{name.replace('_', '-')}") if v is not None else (
            getattr(d, name), f"{case.path}: sweep.{name}")

    (thickness, t_where), (mach, m_where) = given("thickness"), given("mach")
    model, planar_fin = given("model")[0], given("planar_fin")[0]
    models = ("detailed", "planar") if model == "both" else (model,)
    gamma = -np.pi / 2 if args.gamma is None else parse_quantity(args.gamma, "angle",
                                                                   "--gamma")
    if args.gamma is not None and args.altitude is None:
        raise FlexrocketError("sweep: --gamma needs --altitude (steady flight)")
    # parsed here, so that a fault names the option (or the case file's key) it came from
    res = case.sweep(parse_range(thickness, t_where, "length"),
                     parse_range(mach, m_where, "dimensionless"), models=models,
                     planar_dof=planar_fin, altitude=args.altitude, gamma=gamma,
                     executor=given("executor")[0], out_dir=args.out, resume=args.resume,
                     progress=not args.json, check_basis=not args.no_check,
                     time_check=args.time_check, basis=given("basis")[0])
    out = res.as_dict()
    if args.out:
        from .results.sweepplot import plot_sweep

        plot_sweep(res, Path(args.out) / "stability_diagram.png",
                   title=f"{case.spec.vehicle.name}: σ_d over fin thickness × Mach")
        out["outputs"] = args.out
    if not args.json:
        print(res.text())
    return out


def _cmd_linearize(args) -> dict:
    from pathlib import Path

    from .case import load_case
    from .control.export import write_plant
    from .units import parse_quantity

    case = load_case(args.config)
    if args.thickness is not None:
        case = case.with_fin_thickness(_one_thickness(args.thickness, args.command))
    if (args.mach is None) == (args.time is None):
        raise FlexrocketError("linearize: give --mach (a trim) or --time T1,T2,... (frozen-time "
                              "plants along the ascent), not both")
    gamma = None if args.gamma is None else parse_quantity(args.gamma, "angle", "--gamma")
    inputs = None if args.inputs is None else args.inputs.split(",")
    outputs = None if args.outputs is None else args.outputs.split(",")
    if args.mach is not None:
        plants = [case.plant(mach=args.mach, altitude=args.altitude, gamma=gamma,
                             powered=args.powered, inputs=inputs, outputs=outputs,
                             rigid=args.rigid)]
    else:
        if args.altitude is not None or args.gamma is not None or args.powered:
            raise FlexrocketError("linearize: --altitude, --gamma and --powered go with --mach; "
                                  "--time takes the ascent's own state")
        times = [parse_quantity(t, "time", "--time") for t in args.time.split(",") if t.strip()]
        plants = case.plants(times, inputs=inputs, outputs=outputs, rigid=args.rigid)
    files = []
    if args.out:
        out = Path(args.out)
        for p in plants:
            stem = "plant" if p.time is None else f"plant_t{p.time:g}s"
            files.append(str(write_plant(p, out / f"{stem}.{args.format}", args.format)))
        if args.bode:
            from .control.plants import bode_study
            from .results.controlplot import plot_bode

            point = plants[0].point
            study = bode_study(case, mach=point.mach, altitude=point.altitude,
                               gamma=point.gamma if point.kind == "powered" else np.pi / 2)
            plot_bode(study, out / "bode.png")
            files.append(str(out / "bode.png"))
    res = plants[0].as_dict()
    res["file"] = files[0] if files else None
    res["files"] = files
    if len(plants) > 1:
        res["plants"] = [{**p.as_dict(), "file": f} for p, f in
                         zip(plants, files or [None] * len(plants), strict=False)]
    if not args.json:
        for p, f in zip(plants, files or [None] * len(plants), strict=False):
            print(p.text())
            if f:
                print(f"  written: {f}")
        if args.out and args.bode:
            print(f"Bode plot: {files[-1]}")
    return res


def _cmd_flutter(args) -> dict:
    from pathlib import Path

    from .aeroelastic.analysis import thickness_grid
    from .aeroelastic.study import FlutterOptions, governing_minimum, minimum_text
    from .case import load_case

    case = load_case(args.config)
    opts = FlutterOptions(n_modes=args.modes, damping_ratio=args.damping,
                          max_mach=args.max_mach, piston=args.piston,
                          transonic=args.transonic)
    if args.along_flight and args.altitude is not None:
        raise FlexrocketError("flutter: give --altitude H or --along-flight, not both")
    out: dict = {"method": args.method, "altitude_m": None, "fin_sets": [], "min_margin": None,
                 "margins": None, "thickness": None, "files": []}
    margins, flight = None, None
    altitude = 0.0 if args.altitude is None else float(args.altitude)
    if args.along_flight:
        _log("flutter: flying the ascent")
        flight = case.fly()
        margins = case.flutter_margins(flight, method=args.method, options=opts)
        best = governing_minimum(margins)
        out["min_margin"] = best
        out["margins"] = [{"fin_set": fm.fin_set, **{m: fm.minimum(m) for m in fm.margins}}
                          for fm in margins]
        if best is not None:
            altitude = best["altitude_m"]
    results = case.flutter(altitude=altitude, method=args.method, options=opts)
    out["altitude_m"] = altitude
    out["fin_sets"] = [r.as_dict() for r in results]
    study = None
    if args.thickness is not None:
        ts = thickness_grid(args.thickness, "--thickness")
        vmax = None if flight is None else float(flight.summary.get("max_speed_mps") or 0) or None
        study = case.flutter_thickness(ts, altitude=altitude, method=args.method,
                                       max_airspeed=vmax, options=opts)
        out["thickness"] = study.as_dict()
    if args.out:
        from .netcdf import write_netcdf
        from .results.flutterdata import flutter_dataset
        from .results.flutterplot import plot_margins, plot_thickness, plot_vg

        d = Path(args.out)
        d.mkdir(parents=True, exist_ok=True)
        for r in results:
            if r.sweep is not None:
                f = d / f"flutter_vg_set{r.fin.fin_set}.png"
                plot_vg(r, f)
                out["files"].append(str(f))
        if margins is not None:
            plot_margins(margins, d / "flutter_margins.png")
            out["files"].append(str(d / "flutter_margins.png"))
        if study is not None:
            plot_thickness(study, d / "flutter_thickness.png")
            out["files"].append(str(d / "flutter_thickness.png"))
        write_netcdf(flutter_dataset(results, margins, study, title=case.spec.vehicle.name),
                     d / "flutter.nc")
        out["files"].append(str(d / "flutter.nc"))
    if not args.json:
        for r in results:
            print(r.text())
        if out["min_margin"] is not None:
            print(minimum_text(out["min_margin"]))
        if study is not None:
            print(study.text())
        for f in out["files"]:
            print(f"written: {f}")
    return out


def _cmd_validate(args) -> dict:
    import warnings

    from .validate import check_case, report_text

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        problems = check_case(args.config)
    notes = list(dict.fromkeys(str(w.message) for w in caught
                               if issubclass(w.category, UserWarning)))
    out = {"valid": not problems, "problems": [p.as_dict() for p in problems],
           "warnings": notes}
    if not args.json:
        print(report_text(args.config, problems, notes))
    args.exit_code = 2 if problems else 0
    return out


def _cmd_montecarlo(args) -> dict:
    from pathlib import Path

    from .montecarlo import montecarlo, parse_until
    from .netcdf import write_netcdf

    if args.resume and not args.out:
        raise FlexrocketError("montecarlo: --resume needs --out (the runs recorded there)")
    res = montecarlo(args.config, args.n, seed=args.seed, executor=args.executor,
                     rigid=args.rigid, progress=not args.json,
                     record=Path(args.out) / "runs.jsonl" if args.out else None,
                     resume=args.resume,
                     until=parse_until(args.until) if args.until else None,
                     scenario=args.scenario, flutter=args.flutter, loads=args.loads)
    out = res.summary()
    if args.out:
        from .atomic import write_text_atomic
        from .case import load_case
        from .montecarlo import landing_kml

        target = Path(args.out) / "montecarlo.nc"
        target.parent.mkdir(parents=True, exist_ok=True)
        write_netcdf(res.to_dataset(), target)
        out["file"] = str(target)
        from .results.dispersionplot import plot_dispersion

        plot = Path(args.out) / "montecarlo.png"
        plot_dispersion(res, plot, title=f"{Path(args.config).stem}: {res.n_runs} runs")
        out["plot"] = str(plot)
        launch = load_case(args.config).spec.launch
        if out.get("landing") and launch.latitude is not None and launch.longitude is not None:
            kml = Path(args.out) / "landing.kml"
            write_text_atomic(kml, landing_kml(res, launch.latitude, launch.longitude,
                                               Path(args.config).stem))
            out["kml"] = str(kml)
    if not args.json:
        print(res.text())
        if args.out:
            print(f"written: {out['file']}")
    return out


def _cmd_loads(args) -> dict:
    from pathlib import Path

    from .case import load_case
    from .units import parse_range

    case = load_case(args.config)
    stations = None if args.stations is None else parse_range(args.stations, "--stations",
                                                              "length")
    flight = (case.drop(rigid=args.rigid, progress=not args.json) if args.scenario == "drop"
              else case.fly(rigid=args.rigid, progress=not args.json))
    loads = case.loads(flight, stations=stations)
    out = loads.summary()
    if args.out:
        from .netcdf import write_netcdf
        from .results.loadsplot import plot_loads

        d = Path(args.out)
        d.mkdir(parents=True, exist_ok=True)
        write_netcdf(loads.to_dataset(), d / "loads.nc")
        plot_loads(loads, d / "loads.png",
                   title=f"{case.spec.vehicle.name}: {args.scenario} loads")
        out["file"], out["plot"] = str(d / "loads.nc"), str(d / "loads.png")
    if not args.json:
        print(loads.text(args.scenario))
        if args.out:
            print(f"written: {out['file']}, {out['plot']}")
    return out


def _cmd_import_ork(args) -> dict:
    from .openrocket.convert import import_ork

    path, conv = import_ork(args.ork, args.output, motor_file=args.motor,
                            simulation=args.simulation, config=args.config)
    out = {"case": str(path), "approximations": conv.notes,
           "files": [str(path.parent / f"{path.stem}_{n}") for n in conv.files],
           "recovery": [r.as_dict() for r in conv.recovery], **conv.flown}
    if not args.json:
        print(f"written: {path}")
        for n in conv.notes:
            print(f"  approximated: {n}")
    return out


def _cmd_report(args) -> dict:
    from .results.html import build_html

    path = build_html(args.outdir)
    if not args.json:
        print(f"written: {path}")
    return {"file": str(path)}


def _cmd_demo(args) -> dict:
    from .demo import run_demo

    return run_demo(args.config, args.out)


PLANAR_FIN_HELP = ("the planar model's fin (stability.planar.PLANAR_FINS): it twists (torsion, "
                   "the default) or flaps (flap) on the strip formulas' root spring, or on the "
                   "FE fin's own root-clamped mode (calibrated = calibrated-torsion, "
                   "calibrated-flap)")


def build_parser() -> argparse.ArgumentParser:
    """The ``flexrocket`` argument parser: the global ``-v``/``--verbose`` and one sub-parser
    per subcommand (model, convert, modes, aero, fly, drop, stability, sweep, linearize,
    flutter, validate, montecarlo, loads, import-ork, report, demo).

    Returns
    -------
    argparse.ArgumentParser
        The parser; a parsed namespace has ``command``, ``verbose``, the subcommand's options
        and ``func``, the handler that takes the namespace and returns the JSON-ready result.
    """
    # Read whole (over 120 lines): the command table: one sub-parser after another.
    p = argparse.ArgumentParser(
        prog="flexrocket", description="Flight and aeroelastic stability of flexible rockets."
    )
    p.add_argument("-v", "--verbose", action="count", default=0,
                   help="log progress (-v) and details (-vv) to stderr")
    sub = p.add_subparsers(dest="command", required=True)

    def fe_inputs(sp):
        sp.add_argument("config", nargs="+", metavar="FILE",
                        help="a vehicle TOML, or FE model files (native .npz, Matrix Market, "
                             "ANSYS, Nastran, OP4, Abaqus)")
        sp.add_argument("--format", default=None,
                        help="FE format of the files (detected from their content otherwise)")
        sp.add_argument("--units", default=None,
                        help="unit system of the FE files, e.g. mm-t-s (default SI)")

    m = sub.add_parser("model", help="mass properties and size of the FE model")
    fe_inputs(m)
    m.add_argument("--json", action="store_true", help="one JSON object on stdout")
    m.set_defaults(func=_cmd_model)

    c = sub.add_parser("convert", help="convert an FE model between formats")
    c.add_argument("files", nargs="+", metavar="FILE", help="input file(s), then the output")
    c.add_argument("--format", default=None, help="format of the inputs (detected otherwise)")
    c.add_argument("--units", default=None, help="unit system of the inputs (default SI)")
    c.add_argument("--to", default=None,
                   help="output format (otherwise from the output's suffix: .npz, .mtx, "
                        ".matrix, .pch, .bdf, .op4, .inp)")
    c.add_argument("--json", action="store_true", help="one JSON object on stdout")
    c.set_defaults(func=_cmd_convert)

    md = sub.add_parser("modes", help="natural frequencies and identified mode kinds")
    fe_inputs(md)
    md.add_argument("--clamp", choices=["fin-roots"], default=None,
                    help="clamp a DOF set: 'fin-roots' gives each fin's root-clamped modes")
    md.add_argument("-n", type=int, default=12, help="number of elastic modes (default 12)")
    md.add_argument("--json", action="store_true", help="one JSON object on stdout")
    md.add_argument("--plot", metavar="FILE",
                    help="draw the mode shapes (with --reduce: the chosen shapes) to FILE")
    md.add_argument("--reduce", metavar="SPEC",
                    help="build the reduced flexible body from SPEC, e.g. "
                         "'free-free:bending-y,bending-z,torsion+fin-root-clamped:flap,torsion'")
    md.add_argument("--geometric", action="store_true",
                    help="with --reduce: also compute geometric-stiffening terms")
    md.add_argument("--save-body", metavar="FILE", help="with --reduce: write the body (.npz)")
    md.add_argument("--vtk", metavar="FILE",
                    help="the mesh with every mode as point data, for ParaView (.vtu; needs "
                         "meshio, the vtk extra)")
    md.set_defaults(func=_cmd_modes)

    a = sub.add_parser("aero", help="aerodynamic coefficients per component and in total")
    a.add_argument("config", help="case file (vehicle TOML) or OpenRocket design (.ork)")
    a.add_argument("--mach", default="0.3,0.6,0.9,1.2,1.5,2.0,2.5",
                   help="Mach numbers, comma separated (default 0.3,0.6,0.9,1.2,1.5,2.0,2.5)")
    a.add_argument("--source", default=None,
                   help="estimator, datcom:FOR006_FILE or csv:FILE[,FILE...] (default: the "
                        "case's [aero] source); the case's [aero] drag table applies to any")
    a.add_argument("--json", action="store_true", help="one JSON object on stdout")
    a.add_argument("--plot", metavar="FILE", help="draw the coefficients over Mach to FILE")
    a.set_defaults(func=_cmd_aero)


    def vtk_args(sp):
        sp.add_argument("--vtk", metavar="DIR",
                        help="also a ParaView time series of the deformed vehicle (DIR/*.pvd; "
                             "needs meshio, the vtk extra)")
        sp.add_argument("--vtk-frames", type=int, default=200, help="frames (default 200)")
        sp.add_argument("--vtk-scale", type=float, default=None,
                        help="deformation scale (default: the largest drawn as 5 %% of the "
                             "length)")
        sp.add_argument("--vtk-frame", choices=["body", "inertial"], default="body",
                        help="draw in body axes (default) or along the trajectory")

    fl = sub.add_parser("fly", help="3-D ascent from the rail to apogee")
    fl.add_argument("config", help="case file (vehicle TOML with [motor], [launch], ...)")
    fl.add_argument("--rigid", action="store_true", help="fly the rigid vehicle (no shapes)")
    fl.add_argument("--out", metavar="DIR", help="write flight.nc and flight.png to DIR")
    fl.add_argument("--loads", action="store_true",
                    help="the structural loads at the case's [loads] stations join the "
                         "dataset (loads_*) and the summary (as flexrocket loads gives them)")
    fl.add_argument("--controller", metavar="NAME",
                    help="fly under a controller: pid ([[control.loop]]), apogee "
                         "([control.apogee]), module:function or file.py:function (called "
                         "with the case), or none (default: the case's [control] controller)")
    fl.add_argument("--seed", type=int, help="the sensors' noise seed (default: [control] "
                    "seed)")
    vtk_args(fl)
    fl.add_argument("--json", action="store_true", help="one JSON object on stdout")
    fl.set_defaults(func=_cmd_fly)

    dr = sub.add_parser("drop", help="the drop test: free fall toward terminal speed, a gust")
    dr.add_argument("config", help="case file (vehicle TOML with [drop], ...)")
    dr.add_argument("--altitude", type=float, default=None,
                    help="release height above the site [m] (default: the case's [drop])")
    dr.add_argument("--gust", metavar="SPEED,LENGTH,TIME", default=None,
                    help="a 1-cosine side gust: peak speed [m/s], length [m], start time [s]")
    dr.add_argument("--duration", default=None,
                    help="length of the run, e.g. 60s (default: the case's [drop], else until "
                         "the fall is quasi-steady and the gust's response has decayed)")
    dr.add_argument("--rigid", action="store_true", help="drop the rigid vehicle")
    dr.add_argument("--out", metavar="DIR", help="write drop.nc and drop.png to DIR")
    dr.add_argument("--loads", action="store_true",
                    help="the structural loads join the dataset (loads_*) and the summary")
    vtk_args(dr)
    dr.add_argument("--json", action="store_true", help="one JSON object on stdout")
    dr.set_defaults(func=_cmd_drop)

    st = sub.add_parser("stability", help="trim, eigenvalues and σ_d at one flight condition")
    st.add_argument("config", help="case file")
    st.add_argument("--mach", type=float, default=None,
                    help="the terminal-velocity fall at this Mach (its altitude found)")
    st.add_argument("--altitude", type=float, default=None,
                    help="or the terminal fall at this altitude above sea level [m]; with "
                         "--mach, steady flight there")
    st.add_argument("--gamma", default=None,
                    help="flight-path angle of the steady flight (with --mach and --altitude; "
                         "default -90deg, nose down), e.g. 60deg")
    st.add_argument("--thickness", default=None, help="fin thickness, e.g. 2mm (default: "
                                                       "the vehicle's)")
    st.add_argument("--model", default="detailed", choices=["detailed", "planar"],
                    help="the detailed flexible model (default) or the planar low-detail one")
    st.add_argument("--rigid", action="store_true", help="detailed model without its shapes")
    st.add_argument("--planar-fin", default=schema.default_value("sweep", "planar_fin"),
                    metavar="FIN", help=PLANAR_FIN_HELP)
    st.add_argument("--json", action="store_true", help="one JSON object on stdout")
    st.set_defaults(func=_cmd_stability)

    sw = sub.add_parser("sweep", help="σ_d over fin thickness × Mach (the stability diagram)")
    sw.add_argument("config", help="case file")
    sw.add_argument("--thickness", default=None,
                    help="START:STOP:COUNT or a list (default: the case's [sweep], else "
                         "0.5mm:6mm:40)")
    sw.add_argument("--mach", default=None,
                    help="START:STOP:COUNT or a list (default: the case's [sweep], else "
                         "0.8:3.0:40: the terminal fall must reach the Mach)")
    sw.add_argument("--model", default=None, choices=["both", "detailed", "planar"],
                    help="default: the case's [sweep], else both")
    sw.add_argument("--planar-fin", default=None, metavar="FIN", help=PLANAR_FIN_HELP)
    sw.add_argument("--executor", default=None,
                    help="serial (default), processes[:N], dask-local[:N] or dask://HOST:PORT")
    sw.add_argument("--out", metavar="DIR", help="write sweep.nc, points.jsonl and the "
                                                  "stability diagram to DIR")
    sw.add_argument("--resume", action="store_true",
                    help="continue the sweep whose points.jsonl is in --out")
    sw.add_argument("--no-check", action="store_true",
                    help="skip the check of the thickness basis against fresh reductions")
    sw.add_argument("--altitude", type=float, default=None,
                    help="steady flight at this altitude above sea level [m] instead of the "
                         "terminal fall at each Mach")
    sw.add_argument("--gamma", default=None,
                    help="with --altitude: the flight-path angle (default -90deg, nose down)")
    sw.add_argument("--basis", default=None, choices=["union", "fresh"],
                    help="the detailed body over thickness: one Ritz basis of the shapes at "
                         "three thicknesses (union, the default: fast) or the case's shapes "
                         "reduced afresh at each (fresh: the model stability analyses)")
    sw.add_argument("--time-check", type=int, default=0, metavar="N",
                    help="check the detailed model's weathercock eigenvalue against a "
                         "time-domain fit at N Mach numbers (thickest fin)")
    sw.add_argument("--json", action="store_true", help="one JSON object on stdout")
    sw.set_defaults(func=_cmd_sweep)

    li = sub.add_parser("linearize", help="linear state-space plant (A, B, C, D) with sensors "
                                          "and actuators on the structure")
    li.add_argument("config", help="case file")
    li.add_argument("--mach", type=float, default=None,
                    help="a trim: the terminal fall at this Mach (with --altitude: steady "
                         "flight there)")
    li.add_argument("--time", default=None, metavar="T1,T2,...",
                    help="or frozen-time plants at these times of the ascent [s]")
    li.add_argument("--altitude", type=float, default=None,
                    help="with --mach: steady flight at this altitude above sea level [m]")
    li.add_argument("--gamma", default=None,
                    help="with --altitude: flight-path angle (default -90deg, or 90deg powered)")
    li.add_argument("--powered", action="store_true",
                    help="with --altitude: thrust balancing drag and weight along the path")
    li.add_argument("--inputs", default=None,
                    help="comma-separated: tvc, wind, force@LOC, moment@LOC, fin:K, fins "
                         "(default: the case's [actuators], else tvc when powered, else wind)")
    li.add_argument("--outputs", default=None,
                    help="comma-separated: gyro@LOC, accel@LOC, alpha, beta, attitude, fin_tip, "
                         "state:LABEL; LOC = node:ID, station:VALUE, cg or nozzle (default: "
                         "the case's [sensors], else gyro@cg,accel@cg,alpha,beta)")
    li.add_argument("--thickness", default=None, help="fin thickness, e.g. 2mm")
    li.add_argument("--rigid", action="store_true", help="the vehicle without its shapes")
    li.add_argument("--format", default="mat", choices=["mat", "npz", "nc"],
                    help="file format under --out (default mat)")
    li.add_argument("--out", metavar="DIR", help="write the plant file(s) to DIR")
    li.add_argument("--bode", action="store_true",
                    help="with --out: also the Bode plot of TVC → gyro/accelerometer ahead of "
                         "and behind the first bending antinode, flexible and rigid (bode.png)")
    li.add_argument("--json", action="store_true", help="one JSON object on stdout")
    li.set_defaults(func=_cmd_linearize)

    fu = sub.add_parser("flutter", help="fin flutter: NACA TN 4197 and a modal p–k analysis "
                                        "of the FE fin, at an altitude or along the ascent")
    fu.add_argument("config", help="case file")
    fu.add_argument("--method", default="both", choices=["tn4197", "modal", "both"],
                    help="TN 4197 estimate, modal p–k analysis, or both (default)")
    fu.add_argument("--altitude", type=float, default=None,
                    help="altitude above sea level [m] (default 0)")
    fu.add_argument("--along-flight", action="store_true",
                    help="fly the ascent and give the flutter margin V_f/V over it")
    fu.add_argument("--thickness", default=None, metavar="T1:T2:N",
                    help="also the flutter speed over N fin thicknesses, e.g. '1mm:6mm:11'")
    fu.add_argument("--modes", type=int, default=6,
                    help="root-clamped fin modes in the modal analysis (default 6)")
    fu.add_argument("--damping", type=float, default=0.01,
                    help="structural damping ratio of every fin mode (default 0.01, g = 0.02)")
    fu.add_argument("--piston", default="lighthill", choices=["lighthill", "van-dyke"],
                    help="supersonic theory: first-order piston theory (default) or Van Dyke's "
                         "quasi-steady form")
    fu.add_argument("--transonic", default="strip", choices=["strip", "blend"],
                    help="Mach 0.8-1.2: strip theory carried through (default) or blended into "
                         "piston theory")
    fu.add_argument("--max-mach", type=float, default=6.0,
                    help="highest Mach of the speed sweep (default 6)")
    fu.add_argument("--out", metavar="DIR",
                    help="write flutter.nc and the V–g, margin and thickness figures to DIR")
    fu.add_argument("--json", action="store_true", help="one JSON object on stdout")
    fu.set_defaults(func=_cmd_flutter)

    va = sub.add_parser("validate", help="check every table of a case file and report every "
                                         "problem at once")
    va.add_argument("config", help="case file")
    va.add_argument("--json", action="store_true", help="one JSON object on stdout")
    va.set_defaults(func=_cmd_validate)

    mc = sub.add_parser("montecarlo", help="dispersion: N flights with the [dispersion] "
                                           "table's inputs drawn")
    mc.add_argument("config", help="case file (with a [dispersion] table)")
    mc.add_argument("-n", type=int, default=100, help="number of runs (default 100)")
    mc.add_argument("--seed", type=int, default=None,
                    help="the runs' seed (default: the table's seed, else 0)")
    mc.add_argument("--executor", default="serial",
                    help="serial (default), processes[:N], dask-local[:N] or dask://HOST:PORT")
    mc.add_argument("--rigid", action="store_true", help="fly the rigid body")
    mc.add_argument("--scenario", choices=("ascent", "drop"), default="ascent",
                    help="fly the ascent (default; to landing with [[recovery]]) or the drop")
    mc.add_argument("--flutter", choices=("tn4197", "modal", "both", "none"), default="tn4197",
                    help="each run's minimum flutter margin by TN 4197 (default), the modal "
                         "analysis (slower), both, or none")
    mc.add_argument("--loads", action="store_true",
                    help="each run's structural loads too (flexrocket loads: the peaks and "
                         "per-station percentile bands; about doubles a run's time)")
    mc.add_argument("--out", metavar="DIR", help="write montecarlo.nc (one record per run) "
                                                  "and runs.jsonl (each run as it finishes)")
    mc.add_argument("--resume", action="store_true",
                    help="continue the runs recorded in --out (the same seed)")
    mc.add_argument("--until", metavar="OUTPUT:ci=X%",
                    help="stop once OUTPUT's mean is within ±X %% (95 %% interval), -n runs at "
                         "the most")
    mc.add_argument("--json", action="store_true", help="one JSON object on stdout")
    mc.set_defaults(func=_cmd_montecarlo)
    lo = sub.add_parser("loads", help="internal loads along the body and at the fin roots "
                                      "over a flight (force summation), with envelopes")
    lo.add_argument("config", help="case file")
    lo.add_argument("--scenario", choices=("ascent", "drop"), default="ascent",
                    help="the flight to load the structure with (default ascent)")
    lo.add_argument("--stations", default=None,
                    help="cut stations aft of the nose tip: a list (0.5m,1.2m) or "
                         "START:STOP:COUNT (default: the case's [loads], else every section "
                         "joint and 20 even cuts)")
    lo.add_argument("--rigid", action="store_true", help="fly the rigid vehicle")
    lo.add_argument("--out", metavar="DIR", help="write loads.nc and loads.png to DIR")
    lo.add_argument("--json", action="store_true", help="one JSON object on stdout")
    lo.set_defaults(func=_cmd_loads)
    io_ = sub.add_parser("import-ork", help="convert an OpenRocket design (.ork) into a case "
                                            "file (every command also takes the .ork itself)")
    io_.add_argument("ork", help="the OpenRocket design (.ork: a zip or the bare XML)")
    io_.add_argument("-o", "--output", default=None,
                     help="case file to write (default: beside the design, .toml)")
    io_.add_argument("--motor", default=None, metavar="FILE",
                     help="a thrust curve (.eng or CSV) instead of the stored simulation's")
    io_.add_argument("--simulation", type=int, default=None,
                     help="which stored simulation (index from 0) gives thrust, drag and launch "
                          "(default: the one of the chosen motor configuration)")
    io_.add_argument("--config", default=None, metavar="NAME|ID",
                     help="the motor configuration to fly, by name or id (default: the "
                          "design's default configuration)")
    io_.add_argument("--json", action="store_true", help="one JSON object on stdout")
    io_.set_defaults(func=_cmd_import_ork)

    rp = sub.add_parser("report", help="rebuild the self-contained report.html of an earlier "
                                       "run from its report.md and figures")
    rp.add_argument("outdir", help="the run's output folder (e.g. out/)")
    rp.add_argument("--json", action="store_true", help="one JSON object on stdout")
    rp.set_defaults(func=_cmd_report)

    d = sub.add_parser("demo", help="run the main job on a vehicle and write results")
    d.add_argument("config", nargs="?", default=None,
                   help="vehicle TOML (default: the built-in example vehicle)")
    d.add_argument("--out", default="out", help="output folder (default out/)")
    d.set_defaults(func=_cmd_demo, json=False)
    return p


def main(argv: list[str] | None = None) -> int:
    """Run a subcommand. Exit codes: 0 success, 1 a run that failed (an integration that could
    not finish, an internal error), 2 bad input (a case, FE file or argument at fault).

    Errors are reported in one line on standard error (an internal error's traceback is raised
    instead with ``-v``); with ``--json`` the result is one JSON object on standard output.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name (``["fly", "case.toml", "--json"]``); None for
        ``sys.argv[1:]``.

    Returns
    -------
    int
        The exit code: 0 success (``validate``: the file is valid), 1 a `RunError` or an
        internal error, 2 a `FlexrocketError` on bad input (``validate``: problems found), 130
        interrupted (Ctrl-C).

    Raises
    ------
    SystemExit
        From argparse: code 2 for unparsable arguments (or ``-n`` below 1), 0 after ``--help``.
    """
    import logging

    from .errors import RunError

    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "n", 1) is not None and getattr(args, "n", 1) < 1:
        parser.error("-n must be at least 1")
    level = {0: logging.WARNING, 1: logging.INFO}.get(args.verbose, logging.DEBUG)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    try:
        out = args.func(args)
        if args.json:
            _print_json(out)
    except RunError as exc:
        print(f"flexrocket: run failed: {exc}", file=sys.stderr)
        return 1
    except FlexrocketError as exc:
        print(f"flexrocket: error: {_in_option_words(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("flexrocket: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: one line, the traceback with -v
        if args.verbose:
            raise
        print(f"flexrocket: internal error: {type(exc).__name__}: {exc} (run with -v for the "
              "traceback, and please report it)", file=sys.stderr)
        return 1
    return getattr(args, "exit_code", 0)


# Library parameter → the option that sets it (a `ParameterError` is said in the CLI's words).
OPTION_OF_PARAMETER = {
    "thickness": "--thickness", "mach": "--mach", "altitude": "--altitude", "gamma": "--gamma",
    "model": "--model", "models": "--model", "planar_dof": "--planar-fin",
    "executor": "--executor", "basis": "--basis", "format": "--format", "inputs": "--inputs",
    "outputs": "--outputs", "method": "--method", "clamp": "--clamp", "duration": "--duration",
    "until": "--until", "resume": "--resume", "stations": "--stations", "scenario": "--scenario",
}


def _in_option_words(exc: Exception) -> str:
    from .errors import ParameterError

    if isinstance(exc, ParameterError) and exc.parameter in OPTION_OF_PARAMETER:
        return f"{OPTION_OF_PARAMETER[exc.parameter]}: {exc.detail}"
    return str(exc)


def _print_json(out) -> None:
    """The command's result as one JSON object on stdout (inside `main`'s handlers, so that
    an interrupt while it is written is an interrupt, not a traceback)."""
    try:
        json.dump(out, sys.stdout, indent=2)
        sys.stdout.write("\n")
        sys.stdout.flush()
    except BrokenPipeError:  # `flexrocket … --json | head`: the reader left, not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["build_parser", "main"]
