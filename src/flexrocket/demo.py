"""The main job on a case, as ``make demo`` runs it: model, modes, reduced body,
aerodynamics, the ascent (flexible and rigid), the drop test, the stability sweep, plots, data
and a report.

Writes under the output folder: ``model.npz`` (native FE model), ``body.npz`` (the reduced
flexible body), ``modes.nc`` (netCDF: frequencies, kinds, shapes), ``frequencies.csv``,
``modes_free_free.png``, ``modes_fin_root.png``, ``aero.png``, ``flight.nc`` and
``flight_rigid.nc`` (the ascent's time histories), ``flight.png``, ``drop.nc``, ``drop.png``,
``sweep.nc`` and ``stability_diagram.png`` (a coarse fin thickness × Mach sweep of both models),
``tvc_plant.mat`` and ``bode.png`` (the TVC plant), ``csi.png``, ``controlled_burn.nc`` and
``controlled_burn.png`` (a TVC rate loop on the flexible vehicle: the control–structure
interaction study, and the burn flown under its notched design), ``flutter.nc``,
``flutter_vg_set*.png``, ``flutter_margins.png`` and ``flutter_thickness.png`` (fin flutter),
``loads.nc`` and ``loads.png`` (the structural loads of the ascent, force summation),
``montecarlo.nc``, ``montecarlo.png`` and ``landing.kml`` (a Monte Carlo of the case's
``[dispersion]``, when it has one), ``report.md`` and ``report.html`` (one self-contained page
with every figure). Every file is written atomically.
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np
from tqdm import tqdm

from .atomic import write_text_atomic
from .errors import FlexrocketError

DEFAULT_CONFIG = Path("examples") / "sounding_rocket.toml"
REPORT_MACH = np.array([0.3, 0.6, 0.9, 1.2, 1.5, 2.0, 2.5])
DEMO_SWEEP = (12, 8)  # the demo's coarse stability sweep: thicknesses × Mach numbers


def run_demo(config: str | None, out_dir: str | Path) -> dict:
    """Run the demo job on ``config`` (a case file) and write results to ``out_dir``.

    The steps show as a progress bar on standard error; the files written are those of the
    module docstring.

    Parameters
    ----------
    config : str, optional
        Path of the case's TOML file; None (or empty) for `DEFAULT_CONFIG`, relative to the
        working directory.
    out_dir : str or pathlib.Path
        Output folder, created if missing.

    Returns
    -------
    dict
        The JSON summary: ``model`` (the FE model's summary), ``free_free`` and
        ``fin_root_clamped`` (mode tables), ``reduced_frequencies_hz`` [Hz], ``aero``,
        ``flights`` (summary per ``flexible``/``rigid`` ascent), ``drop``, and ``sweep``,
        ``control``, ``flutter``, ``montecarlo``, ``loads`` (each None when that step was
        skipped).

    Raises
    ------
    FlexrocketError
        If the case file does not exist (and as the steps raise).
    """
    from .aero.summary import aero_summary
    from .case import load_case
    from .fem.io.native import save_npz
    from .results.aeroplot import plot_aero
    from .results.flightplot import plot_flight
    from .results.html import build_html
    from .results.modeplot import plot_modes
    from .results.modes import write_modes
    from .results.report import demo_report
    from .results.sweepplot import plot_sweep
    from .stability.sweep import run_sweep, write_sweep

    path = Path(config) if config else DEFAULT_CONFIG
    if not path.exists():
        raise FlexrocketError(
            f"{path}: no such case file (run from the repository root, or name a TOML file)")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    steps = tqdm(total=13, desc="demo", unit="step", file=sys.stderr)

    def step(label: str) -> None:
        steps.set_postfix_str(label)
        steps.update()

    case = load_case(path)
    t0 = time.perf_counter()
    model = case.model()
    timings["mesh_s"] = time.perf_counter() - t0
    step("FE model")
    t0 = time.perf_counter()
    free = case.modes(12)
    fin = case.modes(8, clamp="fin-roots")
    timings["modes_s"] = time.perf_counter() - t0
    save_npz(model, out / "model.npz")
    write_modes(model, {"free_free": free, "fin_root": fin}, out / "modes.nc",
                out / "frequencies.csv")
    step("modes")
    t0 = time.perf_counter()
    body = case.body()
    timings["reduce_s"] = time.perf_counter() - t0
    body.save(out / "body.npz")
    step("reduced body")
    aero = case.aero()
    aero_report = aero_summary(case.vehicle, aero, REPORT_MACH)
    lo, hi = max(aero.total.mach[0], 0.05), aero.total.mach[-1]
    plot_aero(aero_summary(case.vehicle, aero, np.linspace(lo, hi, 200)), out / "aero.png")
    step("aerodynamics")
    plot_modes(model, free, out / "modes_free_free.png", max_modes=8)
    plot_modes(model, fin, out / "modes_fin_root.png", max_modes=4)
    step("mode plots")
    flights = {}
    if case.spec.motor is not None:
        flights["flexible"] = case.fly()
        flights["rigid"] = case.fly(rigid=True)
        flights["flexible"].to_netcdf(out / "flight.nc")
        flights["rigid"].to_netcdf(out / "flight_rigid.nc")
        plot_flight(flights["flexible"], out / "flight.png", rigid=flights["rigid"],
                    title=f"{case.spec.vehicle.name}: ascent, flexible and rigid")
    step("ascent")
    drop = case.drop()
    drop.to_netcdf(out / "drop.nc")
    plot_flight(drop, out / "drop.png", title=f"{case.spec.vehicle.name}: drop test with a "
                                                "side gust")
    step("drop test")
    sweep = None
    if case.vehicle.fins and model.thickness_split is not None:
        t0 = time.perf_counter()
        sweep = run_sweep(case, coarse_sweep_spec(case), out_dir=None)
        timings["sweep_s"] = time.perf_counter() - t0
        write_sweep(sweep, out / "sweep.nc")
        plot_sweep(sweep, out / "stability_diagram.png",
                   title=f"{case.spec.vehicle.name}: σ_d over fin thickness × Mach")
    step("stability sweep")
    control = demo_control(case, out)
    step("control plant")
    flutter = demo_flutter(case, out, flights.get("flexible"), sweep)
    step("fin flutter")
    loads = demo_loads(case, out, flights.get("flexible"), drop)
    step("structural loads")
    t0 = time.perf_counter()
    dispersion = demo_dispersion(case, out)
    timings["montecarlo_s"] = time.perf_counter() - t0
    step("Monte Carlo")
    vtk = demo_vtk(case, out, free, flights.get("flexible"), drop)
    summary = model.summary()
    write_text_atomic(out / "report.md", demo_report(
        path, case.vehicle, summary, free, fin, body, case.spec.flight.shapes, aero_report,
        flights, drop, timings, sweep, control, flutter, vtk, dispersion, loads))
    build_html(out)
    step("report")
    steps.close()
    print(f"results written to {out}/", file=sys.stderr)
    return {"model": summary, "free_free": free.table(), "fin_root_clamped": fin.table(),
            "reduced_frequencies_hz": body.frequencies_reduced_hz.tolist(), "aero": aero_report,
            "flights": {k: f.summary for k, f in flights.items()}, "drop": drop.summary,
            "sweep": None if sweep is None else sweep.as_dict(),
            "control": None if control is None else {
                **control["plant"].as_dict(), "csi": control["csi"].summary(),
                "controlled_burn": control["burn"].summary["control"]},
            "flutter": None if flutter is None else flutter["json"],
            "montecarlo": None if dispersion is None else dispersion["summary"],
            "loads": None if loads is None else loads["summary"]}


DEMO_PLANT = (0.6, 2000.0)  # the demo's TVC plant: a powered vertical climb at Mach, altitude


def demo_control(case, out: Path) -> dict | None:
    """The TVC plant of a powered vertical climb (`tvc_plant.mat`) and its Bode plot
    (`bode.png`), for a case with a motor and bending shapes; None otherwise.

    The plant is taken at `DEMO_PLANT` (Mach 0.6, 2000 m).

    Parameters
    ----------
    case : case.Case
        The loaded case.
    out : pathlib.Path
        Output folder (existing).

    Returns
    -------
    dict or None
        ``plant`` (the flexible vehicle's TVC → gyro and accelerometer plant), ``stations``
        (the forward and aft sensor stations [m aft of the nose tip]) and ``antinode`` (the
        first bending antinode's station [m]); None without a motor or a bending shape.
    """
    from .control.export import write_plant
    from .control.plants import bode_study
    from .results.controlplot import plot_bode

    body = case.body()
    if case.spec.motor is None or not any("bending" in s for s in body.shape_labels):
        return None
    mach, alt = DEMO_PLANT
    study = bode_study(case, mach=mach, altitude=alt)
    plot_bode(study, out / "bode.png")
    write_plant(study["flexible"], out / "tvc_plant.mat")
    csi, burn = demo_csi(case, out)
    return {"plant": study["flexible"], "stations": study["stations"],
            "antinode": study["antinode"], "csi": csi, "burn": burn}


def demo_csi(case, out: Path):
    """The control–structure interaction study (`control.csi.csi_study`, `csi.png`) and the
    burn flown under its stable design — the rate loop with the notch — with a noisy gyro
    (`controlled_burn.nc`, `controlled_burn.png`).

    Parameters
    ----------
    case : case.Case
        The loaded case (with a motor and bending shapes).
    out : pathlib.Path
        Output folder (existing).

    Returns
    -------
    csi : control.csi.CSIStudy
        The study.
    burn : results.flight.Flight
        The ascent to burnout + 0.5 s under the controller.
    """
    from .control.actuators import ActuatorModel, ActuatorSpec
    from .control.controllers import PIDController, PIDLoop
    from .control.csi import csi_study
    from .control.sensors import SensorModel, SensorSpec
    from .results.controlflightplot import plot_control_flight, plot_csi_study

    csi = csi_study(case)
    plot_csi_study(csi, out / "csi.png")
    notch = csi.configs["notch"]
    curve = case.spec.motor.curve
    burn_time = float(curve.burn_time)
    # the gains scaled from the trim's thrust to the burn's mean: the same loop gain
    scale = csi.thrust / (float(curve.total_impulse) / burn_time)
    ctrl = PIDController(tuple(PIDLoop(f"gyro_{ax}", f"gimbal_{cmd}", kp=csi.kp * scale,
                                       ki=csi.ki * scale, notch_hz=notch.notch_hz)
                               for ax, cmd in (("y", "pitch"), ("z", "yaw"))), csi.rate,
                         until=burn_time)
    gyro = SensorModel(noise_density=DEMO_GYRO_NOISE)
    servo = ActuatorModel(frequency=csi.servo_hz, damping=0.7, limit=np.radians(5.0),
                          rate_limit=np.radians(300.0))
    burn = case.fly(controller=ctrl, options=case.solver_options(max_time=burn_time + 0.5),
                    sensors=[SensorSpec("gyro", f"gyro@station:{notch.station:.4f}m", gyro)],
                    actuators=[ActuatorSpec("gimbal", "tvc", servo)])
    burn.to_netcdf(out / "controlled_burn.nc")
    plot_control_flight(burn, out / "controlled_burn.png",
                        title=f"{case.spec.vehicle.name}: the burn under the notched TVC "
                              "rate loop")
    return csi, burn


DEMO_GYRO_NOISE = 1e-4  # [rad/s/√Hz] the demo gyro's white noise (a MEMS rate gyro's order)


def demo_vtk(case, out: Path, modes, flight, drop) -> list[str] | None:
    """ParaView files under ``out/vtk/`` (the free-free modes, the ascent and the drop as time
    series) when meshio (the ``vtk`` extra) is installed; None otherwise.

    Parameters
    ----------
    case : case.Case
        The loaded case.
    out : pathlib.Path
        Output folder.
    modes : fem.modal.ModalResult
        The free-free modes to write.
    flight : results.flight.Flight or None
        The ascent, or None to leave it out.
    drop : results.flight.Flight or None
        The drop test, or None to leave it out.

    Returns
    -------
    list of str or None
        The files written (``.vtu`` for the modes, ``.pvd`` per time series), relative to
        ``out``; None without meshio.
    """
    try:
        import meshio  # noqa: F401
    except ImportError:
        return None
    from .results.vtk import write_flight_series, write_modes_vtu

    d = out / "vtk"
    files = [write_modes_vtu(case.model(), modes, d / "modes.vtu")]
    body = case.body()
    for name, run in (("flight", flight), ("drop", drop)):
        if run is not None:
            files.append(write_flight_series(case.model(), body, run.dataset, d, name=name))
    return [str(f.relative_to(out)) for f in files]


def demo_loads(case, out: Path, flight, drop) -> dict | None:
    """The structural loads of the ascent (``loads.nc``, ``loads.png``) and the drop's
    envelope: `case.Case.loads` (force summation); None without a flight.

    Parameters
    ----------
    case : case.Case
        The loaded case.
    out : pathlib.Path
        Output folder.
    flight : results.flight.Flight or None
        The ascent; None skips the step.
    drop : results.flight.Flight or None
        The drop test, whose loads are summarized (not written) when given.

    Returns
    -------
    dict or None
        ``summary`` (the ascent loads' summary) and ``drop`` (the drop's, or None); None
        without a flight.
    """
    from .netcdf import write_netcdf
    from .results.loadsplot import plot_loads

    if flight is None:
        return None
    ascent = case.loads(flight)
    write_netcdf(ascent.to_dataset(), out / "loads.nc")
    plot_loads(ascent, out / "loads.png", title=f"{case.spec.vehicle.name}: ascent loads")
    return {"summary": ascent.summary(),
            "drop": None if drop is None else case.loads(drop).summary()}


DEMO_RUNS = 40  # the demo's Monte Carlo: flexible flights of the case's [dispersion]


def demo_dispersion(case, out: Path, n: int = DEMO_RUNS) -> dict | None:
    """``n`` flexible flights with the case's ``[dispersion]`` inputs (`montecarlo`), to
    landing with its recovery devices: ``montecarlo.nc``, ``montecarlo.png`` and, at a site
    with a latitude and longitude, ``landing.kml``; None for a case without the table.

    Parameters
    ----------
    case : case.Case
        The loaded case.
    out : pathlib.Path
        Output folder.
    n : int
        Number of flights (default `DEMO_RUNS`).

    Returns
    -------
    dict or None
        ``result`` (the `montecarlo.Dispersion`), ``summary`` (its summary dict) and ``inputs``
        (each dispersed input's [min, max] over the runs); None without a ``[dispersion]``
        table or without a motor.
    """
    from .montecarlo import landing_kml, montecarlo
    from .netcdf import write_netcdf
    from .results.dispersionplot import plot_dispersion

    if "dispersion" not in case.spec.vehicle.extra or case.spec.motor is None:
        return None
    res = montecarlo(case.path, n, progress=True, case=case)
    write_netcdf(res.to_dataset(), out / "montecarlo.nc")
    plot_dispersion(res, out / "montecarlo.png",
                    title=f"{case.spec.vehicle.name}: {res.n_runs} flexible flights")
    launch = case.spec.launch
    summary = res.summary()
    if summary.get("landing") and launch.latitude is not None and launch.longitude is not None:
        write_text_atomic(out / "landing.kml", landing_kml(res, launch.latitude,
                                                           launch.longitude,
                                                           case.spec.vehicle.name))
    inputs = {d: [float(v.min()), float(v.max())] for d, v in res.inputs.items()}
    return {"result": res, "summary": summary, "inputs": inputs}


DEMO_FLUTTER_THICKNESSES = 9  # the flutter-over-thickness study's points over the sweep range


def demo_flutter(case, out: Path, flight, sweep) -> dict | None:
    """Fin flutter of every fin set: the V–g–f at sea level (`flutter_vg_set*.png`), the
    margins along the ascent (`flutter_margins.png`), the flutter speed over the sweep's
    thickness range beside its t_crit (`flutter_thickness.png`), and `flutter.nc`; None for a
    vehicle without fins.

    Also None (with a warning) when a fin set has span stations with several chord pieces.
    Without a sweep the thickness study spans 0.5 to 1.5 times the first fin set's thickness.

    Parameters
    ----------
    case : case.Case
        The loaded case.
    out : pathlib.Path
        Output folder.
    flight : results.flight.Flight or None
        The ascent, for the margins and the largest airspeed; None leaves them out.
    sweep : stability.sweep.SweepResult or None
        The stability sweep, for its thickness range and t_crit; None if not run.

    Returns
    -------
    dict or None
        ``results`` (list of aeroelastic.analysis.FinFlutter), ``margins`` (list of
        FlightMargins or None), ``study`` (ThicknessStudy or None), ``min_margin`` (the
        governing minimum or None), ``t_crit`` (the sweep's, or None) and ``json`` (the
        JSON-ready part).
    """
    from .aeroelastic.study import governing_minimum
    from .netcdf import write_netcdf
    from .results.flutterdata import flutter_dataset
    from .results.flutterplot import plot_margins, plot_thickness, plot_vg

    if not case.vehicle.fins:
        return None
    split = [k + 1 for k, fs in enumerate(case.vehicle.fins) if not fs.shape().single_chord]
    if split:  # the modal strips need one chord per span station (`finmodel`)
        warnings.warn(f"fin flutter left out of the demo: fin set(s) {split} have span "
                      "stations with several chord pieces; `flexrocket flutter --method "
                      "tn4197` estimates them", stacklevel=2)
        return None
    results = case.flutter(altitude=0.0)
    for r in results:
        plot_vg(r, out / f"flutter_vg_set{r.fin.fin_set}.png")
    margins = None if flight is None else case.flutter_margins(flight)
    study = None
    if case.model().thickness_split is not None:
        t = (sweep.spec.thickness if sweep is not None
             else np.array([case.vehicle.fins[0].thickness]) * np.array([0.5, 1.0, 1.5]))
        ts = np.linspace(t.min(), t.max(), DEMO_FLUTTER_THICKNESSES)
        vmax = None if flight is None else flight.summary.get("max_speed_mps")
        study = case.flutter_thickness(ts, max_airspeed=vmax)
        plot_thickness(study, out / "flutter_thickness.png",
                       t_crit=None if sweep is None else sweep.t_crit)
    if margins is not None:
        plot_margins(margins, out / "flutter_margins.png")
    write_netcdf(flutter_dataset(results, margins, study, title=case.spec.vehicle.name),
                 out / "flutter.nc")
    best = None if margins is None else governing_minimum(margins)
    return {"results": results, "margins": margins, "study": study, "min_margin": best,
            "t_crit": None if sweep is None else sweep.t_crit,
            "json": {"fin_sets": [r.as_dict() for r in results], "min_margin": best,
                     "thickness": None if study is None else study.as_dict()}}


def coarse_sweep_spec(case, n_thickness: int = DEMO_SWEEP[0], n_mach: int = DEMO_SWEEP[1]):
    """The demo's sweep: the case's [sweep] ranges at ``n_thickness`` × ``n_mach`` points.

    Parameters
    ----------
    case : case.Case
        The loaded case (its ``[sweep]`` table).
    n_thickness : int
        Evenly spaced fin thicknesses from the range's smallest to largest value.
    n_mach : int
        Evenly spaced Mach numbers likewise.

    Returns
    -------
    stability.sweep.SweepSpec
        Thickness [m] and Mach grids, the models (``detailed`` and ``planar`` for ``both``), the
        planar model's fin DOF.
    """
    from .stability.sweep import SweepSpec
    from .units import parse_range

    d = case.spec.sweep
    t = parse_range(d.thickness, f"{case.path}: sweep.thickness", "length")
    m = parse_range(d.mach, f"{case.path}: sweep.mach", "dimensionless")
    models = ("detailed", "planar") if d.model == "both" else (d.model,)
    return SweepSpec(thickness=np.linspace(t.min(), t.max(), n_thickness),
                     mach=np.linspace(m.min(), m.max(), n_mach), models=models,
                     planar_dof=d.planar_fin)


__all__ = ["DEFAULT_CONFIG", "DEMO_FLUTTER_THICKNESSES", "DEMO_PLANT", "DEMO_RUNS", "DEMO_SWEEP",
           "REPORT_MACH", "coarse_sweep_spec", "demo_control", "demo_dispersion", "demo_flutter",
           "demo_loads", "demo_vtk", "run_demo"]
