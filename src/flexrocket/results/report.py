"""The demo's Markdown report: the FE model, its modes, the reduced body, the aerodynamics,
the ascent (flexible and rigid) and the drop test."""

from __future__ import annotations

import numpy as np

_ALLOWABLE_FROM = {"given": "the case's allowable_axial",
                   "strength": "the material's compressive strength × the wall area",
                   "buckling": "NASA SP-8007 shell buckling × the wall area"}


def _mode_rows(res) -> list[str]:
    rows = ["| mode | f [Hz] | kind |", "|---:|---:|---|"]
    for row in res.table():
        fin_txt = "" if row["fin"] is None else f" (fin {row['fin']})"
        rows.append(f"| {row['index']} | {row['frequency_hz']:.3f} | {row['kind']}{fin_txt} |")
    return rows


def _settling_lines(drop: dict) -> list[str]:
    """How far the drop came (`dynamics.scenarios.DropSettling`), as a sentence."""
    st = drop.get("settling")
    if not st:
        return []
    end = f"it ended at {drop['t_end_s']:.2f} s ({drop.get('reason', '')})"
    if st["settled"]:
        gust = (", and the gust's response had decayed by the end" if st["gust_decayed"]
                else "")
        return [f"The fall reached its terminal speed, {st['speed_peak_mps']:.1f} m/s, at "
                f"{st['t_peak_s']:.2f} s (drag = weight){gust}; {end}.", ""]
    return [f"The drop stopped before it settled: {st['message']}; {end}.", ""]


def _flight_rows(flights: dict) -> list[str]:
    names = list(flights)
    keys = [("apogee_m", "apogee above the site [m]", "{:.2f}"),
            ("apogee_time_s", "time to apogee [s]", "{:.3f}"),
            ("rail_exit_speed_mps", "rail-exit speed [m/s]", "{:.3f}"),
            ("max_speed_mps", "max speed [m/s]", "{:.2f}"), ("max_mach", "max Mach", "{:.4f}"),
            ("max_q_pa", "max dynamic pressure [kPa]", "{:.3f}"),
            ("max_alpha_deg", "max angle of attack [deg]", "{:.3f}"),
            ("max_fin_tip_deflection_m", "max fin-tip deflection [mm]", "{:.4f}"),
            ("t_end_s", "end [s]", "{:.3f}"), ("n_steps", "integrator steps", "{}"),
            ("n_rhs", "right-hand sides", "{}"), ("wall_s", "wall time [s]", "{:.3f}")]
    rows = ["| | " + " | ".join(names) + " |", "|---|" + "---:|" * len(names)]
    for k, label, fmt in keys:
        cells = []
        for n in names:
            v = flights[n].summary.get(k)
            if k == "max_q_pa" and v is not None:
                v = v / 1e3
            if k == "max_fin_tip_deflection_m" and v is not None:
                v = v * 1e3
            cells.append("—" if v is None else fmt.format(v))
        rows.append(f"| {label} | " + " | ".join(cells) + " |")
    return rows


def _sweep_rows(sweep, seconds: float) -> list[str]:
    """The stability sweep's section: t_crit per Mach for each model and their ratio."""
    sp = sweep.spec
    models = list(sweep.t_crit)
    lines = ["## Aeroelastic stability: fin thickness × Mach (paper fig. 7)", "",
             "The stability diagram: `stability_diagram.png`.", "",
             f"A coarse sweep ({sp.thickness.size} thicknesses from "
             f"{sp.thickness[0] * 1e3:.2g} to {sp.thickness[-1] * 1e3:.2g} mm × "
             f"{sp.mach.size} Mach numbers, terminal-fall trims; {seconds:.1f} s). "
             "σ_d = max Re(λ) over the non-neutral modes; t_crit is the thickest fin with "
             "σ_d = 0 (root finding in thickness), thinner fins are unstable. "
             "`flexrocket sweep` runs the full grid.", "",
             "| Mach | " + " | ".join(f"t_crit {m} [mm]" for m in models)
             + (" | detailed / planar |" if len(models) == 2 else " |"),
             "|---:|" + "---:|" * (len(models) + (len(models) == 2))]
    ratio = sweep.ratio()
    for j, mach in enumerate(sp.mach):
        cells = ["—" if sweep.t_crit[m][j] is None else f"{sweep.t_crit[m][j] * 1e3:.3f}"
                 for m in models]
        if len(models) == 2:
            cells.append("—" if ratio[j] is None else f"{ratio[j]:.2f}")
        lines.append(f"| {mach:.2f} | " + " | ".join(cells) + " |")
    for c in sweep.basis_check:
        lines.append("")
        lines.append(f"Thickness basis against a fresh reduction at {c['thickness_m'] * 1e3:.3g} "
                     f"mm, Mach {c['mach']:.3g}: σ_d {c['sigma_basis']:.4g} against "
                     f"{c['sigma_fresh']:.4g} 1/s.")
    return lines + [""]


def _control_rows(control: dict) -> list[str]:
    """The control plant's section: the flight point, the stations, the structural poles."""
    p = control["plant"]
    pt = p.point
    fwd, aft = control["stations"]
    lines = ["## Control plant: TVC in a powered vertical climb", "",
             f"`flexrocket linearize --mach {pt.mach:.2g} --altitude {pt.altitude:.0f} --gamma "
             f"90deg --powered --bode`: {len(p.states)} states; thrust = drag + weight. Gyros "
             f"and accelerometers at stations {fwd:.2f} m and {aft:.2f} m, ahead of and behind "
             f"the first bending antinode ({control['antinode']:.2f} m): `bode.png`; the plant "
             "for MATLAB: `tvc_plant.mat`.", "",
             "| pole | f [Hz] | ζ | Re λ [1/s] |", "|---|---:|---:|---:|"]
    for e in p.pole_table():
        if e["imag"] >= 0 and abs(e["real"]) + abs(e["imag"]) > 1e-6:
            lines.append(f"| {e['kind']} | {e['frequency_hz']:.2f} | {e['damping_ratio']:.4f} "
                         f"| {e['real']:.4g} |")
    lines.append("")
    if control.get("csi") is not None:
        lines += _csi_rows(control["csi"], control["burn"])
    return lines


CSI_LABELS = {"rigid": "rigid vehicle", "flexible": "flexible, gyro near the tail",
              "notch": "flexible, notch at the bending frequency",
              "moved": "flexible, gyro at the bending slope's node"}


def _csi_rows(csi, burn) -> list[str]:
    """The control–structure interaction section: the four configurations and the burn flown
    under the stable one."""
    lines = ["### Control–structure interaction", "",
             f"A TVC rate loop (δ = {-csi.kp:g} ω + {-csi.ki:g} ∫ω, {csi.rate:g} Hz, a "
             f"{csi.servo_hz:g} Hz servo) designed on the rigid vehicle: phase margin "
             f"{csi.phase_margin_deg:.0f}° at {csi.crossover_hz:.1f} Hz. Flown on the "
             f"flexible one (Mach {csi.mach:g}, {csi.altitude:.0f} m, powered vertical "
             f"climb) with the gyro near the tail, it feeds the first bending mode "
             f"({csi.bending_hz:.1f} Hz) back into itself: `csi.png` (the pitch gyro's "
             "elastic part after a rate kick, and the loop gain at the gimbal).", "",
             "| configuration | gyro station [m] | stable | least damped elastic pole [1/s] "
             "| flight's fitted pole [1/s] |", "|---|---:|---|---:|---:|"]
    for name, c in csi.configs.items():
        p, f = c.elastic_pole, c.fitted_pole
        lines.append(f"| {CSI_LABELS[name]} | {c.station:.2f} | {'yes' if c.stable else 'NO'} "
                     f"| {_pole(p)} | {_pole(f)} |")
    ctl = burn.summary["control"]
    cmd = ", ".join(f"{k} {np.degrees(v):.2f}°" for k, v in ctl["max_command"].items())
    sat = ", ".join(f"{k} {v * 100:.1f} %" for k, v in ctl["saturated_fraction"].items())
    el = ", ".join(f"{k} {v:.2e} rad/s" for k, v in ctl["elastic_rms"].items())
    lines += ["", f"The burn flown under the notched loop with a noisy gyro: "
              f"`controlled_burn.png`, `controlled_burn.nc` — largest commands {cmd}; at a "
              f"limit {sat or 'never'}; RMS of the gyros' elastic part {el}.", ""]
    return lines


def _pole(p) -> str:
    return "—" if p is None else f"{p.real:+.3f} ± {abs(p.imag):.1f}j"


def _fmt(v, fmt: str = "{:.1f}") -> str:
    return "—" if v is None else fmt.format(v)


def _flutter_rows(flutter: dict) -> list[str]:
    """The fin-flutter section: both methods per fin set at sea level, the flight's minimum
    margin, and the thickness each method asks for."""
    lines = ["## Fin flutter", "",
             "`flexrocket flutter --along-flight`: NACA TN 4197 (Martin 1958) beside the modal "
             "p–k analysis of the root-clamped FE fin (strip theory with Theodorsen's function "
             "up to Mach 1.2, first-order piston theory above, structural damping ζ = 0.01; "
             "`docs/flutter.md`). V–g–f: `flutter_vg_set1.png`.", "",
             "| fin set | method | V_f at sea level [m/s] | Mach | q_f [kPa] | f [Hz] | modes |",
             "|---:|---|---:|---:|---:|---:|---|"]
    for r in flutter["results"]:
        e = r.as_dict()
        tn, m = e["tn4197"], e["modal"]
        lines.append(f"| {e['fin_set']} | TN 4197 | {tn['flutter_speed_mps']:.1f} | "
                     f"{tn['flutter_mach']:.3f} | {tn['flutter_q_pa'] / 1e3:.1f} | — | — |")
        if m is not None:
            q = None if m["flutter_q_pa"] is None else m["flutter_q_pa"] / 1e3
            modes = "—" if m["coalescing_modes"] is None else " + ".join(m["coalescing_modes"])
            tr = " (transonic)" if m["transonic"] else ""
            vf = (_fmt(m["flutter_speed_mps"]) if m["flutter_speed_mps"] is not None
                  else f"none up to {m['max_speed_checked_mps']:.0f}")
            lines.append(f"| {e['fin_set']} | modal p–k | {vf}{tr} | "
                         f"{_fmt(m['flutter_mach'], '{:.3f}')} | {_fmt(q)} | "
                         f"{_fmt(m['flutter_frequency_hz'])} | {modes} |")
    lines.append("")
    best = flutter.get("min_margin")
    if best is not None:
        lines += [f"Along the ascent the lowest flutter margin V_f/V is {best['value']:.3f} "
                  f"({best['method']}, fin set {best['fin_set']}) at t = {best['time_s']:.2f} s, "
                  f"Mach {best['mach']:.3f}, {best['altitude_m']:.0f} m: "
                  "`flutter_margins.png`.", ""]
        for fm in flutter["margins"]:
            for method in fm.margins:
                mm = fm.minimum(method)
                if mm["value"] is None:
                    lines.append(f"- fin set {fm.fin_set}, {method}: no instability up to "
                                 "Mach 6 at any altitude of the flight")
                    continue
                lines.append(f"- fin set {fm.fin_set}, {method}: minimum margin "
                             f"{mm['value']:.3f} at t = {mm['time_s']:.2f} s")
        lines.append("")
    study = flutter.get("study")
    if study is not None:
        req = {m: study.required(m) for m in ("modal", "tn4197")}
        lines += ["Flutter speed at sea level over fin thickness (`flutter_thickness.png`, with "
                  "the stability sweep's t_crit; — : none up to Mach 6):", "",
                  "| t [mm] | " + " | ".join(f"{1e3 * t:.2f}" for t in study.thickness) + " |",
                  "|---|" + "---:|" * study.thickness.size]
        for k in range(study.tn4197.shape[0]):
            if study.modal is not None:
                lines.append(f"| set {k + 1} modal [m/s] | " + " | ".join(
                    _fmt(None if not np.isfinite(v) else v) for v in study.modal[k]) + " |")
            lines.append(f"| set {k + 1} TN 4197 [m/s] | " + " | ".join(
                f"{v:.1f}" for v in study.tn4197[k]) + " |")
        lines.append("")
        if study.max_airspeed is not None:
            for m, vals in req.items():
                lines.append(f"- thinnest fin whose sea-level flutter speed reaches the flight's "
                             f"max airspeed ({study.max_airspeed:.0f} m/s), {m}: "
                             + ", ".join(_fmt(None if v is None else 1e3 * v, "{:.2f} mm")
                                         for v in vals))
        tc = flutter.get("t_crit") or {}
        for model, vals in tc.items():
            vals = [v for v in vals if v is not None]
            if vals:
                lines.append(f"- whole-vehicle t_crit ({model}): {1e3 * min(vals):.2f}–"
                             f"{1e3 * max(vals):.2f} mm over the sweep's Mach range")
        lines.append("")
    return lines


DISPERSION_ROWS = (("apogee_m", "apogee [m]", 1.0, "{:.0f}"),
                   ("max_speed_mps", "max speed [m/s]", 1.0, "{:.1f}"),
                   ("max_q_pa", "max q [kPa]", 1e-3, "{:.1f}"),
                   ("max_alpha_deg", "max α [deg]", 1.0, "{:.2f}"),
                   ("max_fin_tip_deflection_m", "max fin-tip deflection [mm]", 1e3, "{:.3f}"),
                   ("min_flutter_margin", "min flutter margin V_f/V (TN 4197)", 1.0, "{:.3f}"),
                   ("descent_rate_mps", "descent rate at landing [m/s]", 1.0, "{:.2f}"))


LOAD_ROWS = (("axial_n", "axial load N [kN] (tension +)", 1e-3),
             ("shear_n", "shear V, resultant [kN]", 1e-3),
             ("bending_nm", "bending M_b, resultant [kN m]", 1e-3),
             ("torque_nm", "torque [kN m]", 1e-3),
             ("equivalent_axial_n", "equivalent axial P_eq [kN] (compression +)", 1e-3))


def _loads_rows(loads: dict) -> list[str]:
    """The structural-loads section: the envelopes of the ascent (and of the drop), the
    critical section, the fin roots and the free-body check."""
    s = loads["summary"]
    lines = ["## Structural loads", "",
             "`flexrocket loads`: internal loads at the body stations by force summation — the "
             "external loads on the part ahead of each cut less its inertial loads (the FE "
             "mass matrix times the nodal accelerations, rigid and elastic) — and at the fin "
             f"roots: `loads.png`, `loads.nc`. {len(s['stations_m'])} stations; on the rail the "
             "guides' reactions balance the rest.", "",
             "| load | max | at [m, s] | min | at [m, s] |" + (" drop max | drop min |"
                                                             if loads.get("drop") else ""),
             "|---|---:|---|---:|---|" + ("---:|---:|" if loads.get("drop") else "")]
    drop = (loads.get("drop") or {}).get("envelope", {})
    for key, label, k in LOAD_ROWS:
        e = s["envelope"].get(key)
        if not e:
            continue
        row = (f"| {label} | {e['max'] * k:.4g} | {e['station_max_m']:.2f}, "
               f"{e['time_max_s']:.2f} | {e['min'] * k:.4g} | {e['station_min_m']:.2f}, "
               f"{e['time_min_s']:.2f} |")
        if loads.get("drop"):
            d = drop.get(key)
            row += (f" {d['max'] * k:.4g} | {d['min'] * k:.4g} |" if d else " — | — |")
        lines.append(row)
    lines.append("")
    crit = s.get("critical")
    if crit:
        lines += [f"Critical: P_eq = {crit['value'] / 1e3:.2f} kN at {crit['station_m']:.2f} m, "
                  f"t = {crit['time_s']:.2f} s" + (
                      f"; the smallest margin on the allowables is {s['margin']['min']:.2f} "
                      f"at {s['margin']['station_m']:.2f} m (allowable "
                      f"{s['margin']['allowable_n'] / 1e3:.3g} kN, "
                      f"{_ALLOWABLE_FROM.get(s['margin'].get('mode'), 'given')})"
                      if s.get("margin") else
                      " (no allowable: give [[body]] allowable_axial, or a material with a "
                      "compressive_strength)") + ".", ""]
    fins = s.get("fin_root") or {}
    if fins:
        lines.append("Fin roots (largest over the ascent): " + "; ".join(
            f"{fin}: shear {p['shear_n']:.3g} N, bending {p['moment_nm']:.3g} N m, torque "
            f"{p['torque_nm']:.3g} N m" for fin, p in fins.items()) + ".")
        lines.append("")
    r = s["free_body_residual"]
    lines += [f"Free-body check: at a cut behind the vehicle the loads vanish to "
              f"{r['force_n']:.2g} N and {r['moment_nm']:.2g} N m, against a largest load of "
              f"{r['largest_load'] / 1e3:.2f} kN. The body's normal force acts at its key "
              "node (the nose's centre of pressure, as slender-body theory puts it); its drag "
              "is spread where its parts act (friction along the body, the nose's pressure "
              "drag on the nose, the base drag at the base).", ""]
    return lines


def _input_range(name: str, lo: float, hi: float) -> str:
    """A dispersed input's drawn range in the unit its kind is written in."""
    from ..dispersion import INPUTS

    kind = INPUTS.get(name)
    if kind == "angle":
        return f"{name} {np.degrees(lo):.2f}° to {np.degrees(hi):.2f}°"
    unit = {"length": " m", "velocity": " m/s", "time": " s"}.get(kind, "")
    return f"{name} {lo:.4g}{unit} to {hi:.4g}{unit}"


def _dispersion_rows(mc: dict, seconds: float) -> list[str]:
    """The Monte Carlo section: the inputs' ranges, the outputs' statistics and the landing
    ellipses."""
    s = mc["summary"]
    lines = ["## Monte Carlo dispersion", "",
             f"`flexrocket montecarlo`: {s['n_runs']} flexible flights ({s['n_failed']} "
             f"failed), seed {s['seed']}, the case's `[dispersion]` inputs drawn per run, "
             f"{seconds:.1f} s: `montecarlo.png`, `montecarlo.nc`"
             + (", `landing.kml`" if s.get("landing") else "") + ".", "",
             "Inputs drawn (the runs' range): " + "; ".join(
                 _input_range(k, lo, hi) for k, (lo, hi) in mc["inputs"].items()) + ".", "",
             "| output | mean | sd | p01 | p50 | p99 |", "|---|---:|---:|---:|---:|---:|"]
    for key, label, k, fmt in DISPERSION_ROWS:
        st = s.get(key)
        if st:
            lines.append(f"| {label} | " + " | ".join(fmt.format(st[c] * k) for c in
                                                      ("mean", "std", "p01", "p50", "p99"))
                         + " |")
    lines.append("")
    low = (s.get("min_flutter_margin") or {}).get("p01")
    if low is not None and low < 1.0:
        lines += [f"The minimum flutter margin V_f/V falls below 1 ({low:.3f} at the 1st "
                  "percentile): TN 4197 predicts fin flutter within these flights; the fin "
                  "flutter section above sets it beside the modal analysis.", ""]
    land = s.get("landing")
    if land:
        cx, cy = land["mean_xy_m"]
        lines.append(f"Mean landing point {cx:.0f} m east, {cy:.0f} m north of the rail; "
                     "ellipses (semi-axes, major axis from east):")
        lines.append("")
        for e in land["ellipses"]:
            a, b = e["semi_axes_m"]
            lines.append(f"- {e['sigma']} σ: {a:.0f} m × {b:.0f} m at {e['angle_deg']:.0f}°")
        lines.append("")
    return lines


def demo_report(path, vehicle, summary, free, fin, body, shapes_spec, aero, flights: dict,
                drop, timings: dict, sweep=None, control=None, flutter=None,
                vtk: list[str] | None = None, dispersion=None, loads=None) -> str:
    """The report's Markdown text.

    Parameters
    ----------
    path : str or path
        The case file, named in the report.
    vehicle : geometry.Vehicle
        The parametric vehicle (its name).
    summary : dict
        The FE model's summary (`fem.model.FEModel.summary`: ``n_nodes``, ``n_dof``,
        ``mass_kg``, ``cg_m``, ``inertia_cg_kgm2``, ``groups``).
    free, fin : fem.modal.ModalResult
        The free-free modes and the fins' root-clamped modes.
    body : flexbody.body.FlexibleBody
        The reduced body.
    shapes_spec : str
        Its reduction spec.
    aero : dict
        The aerodynamic summary at the report's Mach numbers (`aero.summary.aero_summary`).
    flights : dict of str to results.flight.Flight
        The ascents by name (``flexible``, ``rigid``); may be empty.
    drop : results.flight.Flight or None
        The drop test.
    timings : dict of str to float
        Wall times [s]: ``mesh_s``, ``modes_s``, ``reduce_s`` (and ``sweep_s``,
        ``montecarlo_s``).
    sweep : stability.sweep.SweepResult, optional
        The coarse stability sweep.
    control : dict, optional
        `demo.demo_control`'s: ``plant``, ``stations``, ``antinode``.
    flutter : dict, optional
        `demo.demo_flutter`'s: ``results``, ``margins``, ``study``, ``min_margin``, ``t_crit``.
    vtk : list of str, optional
        The VTK files written (relative names); None or empty says they were not.
    dispersion : dict, optional
        `demo.demo_dispersion`'s: ``summary`` and ``inputs``.
    loads : dict, optional
        `demo.demo_loads`'s: ``summary`` and ``drop``.

    Returns
    -------
    str
        The Markdown of ``report.md``.
    """
    lines = [
        f"# flexrocket demo: {vehicle.name}", "", f"Case file: `{path}`", "",
        "## Detailed FE model", "",
        f"- nodes: {summary['n_nodes']}, DOF: {summary['n_dof']}",
        f"- mass: {summary['mass_kg']:.3f} kg, CG {summary['cg_m']:.4f} m from the nose tip",
        "- inertia about the CG (B axes, kg·m²): "
        + "; ".join(" ".join(f"{v:.5g}" for v in row) for row in summary["inertia_cg_kgm2"]),
        "- groups: " + ", ".join(f"{k} ({v})" for k, v in summary["groups"].items()),
        f"- mesh {timings['mesh_s']:.2f} s, modes {timings['modes_s']:.2f} s", "",
        "## Free-free modes", "", "Shapes: `modes_free_free.png`.", "", *_mode_rows(free), "",
        "## Fins clamped at the root", "", "Shapes: `modes_fin_root.png`.", "",
        *_mode_rows(fin), "",
        "## Reduced flexible body (paper §2.1.3)", "",
        f"Shapes: `{shapes_spec}` → {body.n_q} shapes; inertia method `{body.inertia_method}`; "
        f"reduced in {timings['reduce_s']:.2f} s.", "",
        "Shapes: " + "; ".join(body.shape_labels) + ".", "",
        "Free-free frequencies, lowest first (the reduced model keeps the shapes it was given, "
        "so it skips the full model's other modes):", "",
        "| # | full model f [Hz] | reduced model f [Hz] |", "|---:|---:|---:|"]
    for i, fr in enumerate(body.frequencies_reduced_hz):
        ff = body.frequencies_full_hz[i] if i < body.frequencies_full_hz.size else float("nan")
        lines.append(f"| {i + 1} | {ff:.3f} | {fr:.3f} |")
    lines += ["", f"‖P‖ = {np.linalg.norm(body.P):.4g}, ‖H₀‖ = {np.linalg.norm(body.H0):.4g} "
              "(zero for the free-free shapes: mean axes; the fin shapes couple the body)", "",
              "## Aerodynamics (built-in estimator)", "",
              "Per component over Mach: `aero.png`.", "",
              "| Mach | C_Nα [1/rad] | cp [m] | C_A | static margin [cal] |",
              "|---:|---:|---:|---:|---:|"]
    tot = aero["total"]
    for k, m in enumerate(aero["mach"]):
        lines.append(f"| {m:.2f} | {tot['cn_alpha_per_rad'][k]:.3f} | {tot['cp_m'][k]:.3f} | "
                     f"{tot['ca'][k]:.3f} | {aero['static_margin_cal'][k]:.2f} |")
    lines += ["", "## Ascent: flexible and rigid", "",
              "The same simulator with and without the elastic shapes (`flexrocket fly`, "
              "`--rigid`): `flight.png`.", "", *_flight_rows(flights), ""]
    fl, rg = flights.get("flexible"), flights.get("rigid")
    if fl is not None and rg is not None:
        da = fl.summary["apogee_m"] - rg.summary["apogee_m"]
        lines += [f"Flexibility moves the apogee by {da:+.3f} m "
                  f"({da / rg.summary['apogee_m']:+.2e} relative).", ""]
    if drop is not None:
        ev = drop.summary["events"]
        lines += ["## Drop test (paper §4.2)", "",
                  "Released at rest, nose down; a 1-cosine side gust at "
                  f"{ev.get('gust', float('nan')):.2f} s: `drop.png`.", "",
                  *_flight_rows({"drop": drop}), "", *_settling_lines(drop.summary)]
    if sweep is not None:
        lines += _sweep_rows(sweep, timings.get("sweep_s", float("nan")))
    if control is not None:
        lines += _control_rows(control)
    if flutter is not None:
        lines += _flutter_rows(flutter)
    if loads is not None:
        lines += _loads_rows(loads)
    if dispersion is not None:
        lines += _dispersion_rows(dispersion, timings.get("montecarlo_s", float("nan")))
    lines += ["## ParaView", "",
              ("Open " + ", ".join(f"`{f}`" for f in vtk) + ": the mesh with each free-free "
               "mode as point data, and the ascent and the drop as time series of the "
               "deformed vehicle (the scale is in each file and in the `.pvd`)."
               if vtk else "VTK files were not written: install the `vtk` extra "
               "(`pip install -e \".[vtk]\"`, meshio) and run the demo again."), ""]
    lines += ["Plots: `modes_free_free.png`, `modes_fin_root.png`, `aero.png`, `flight.png`, "
              "`drop.png`" + (", `stability_diagram.png`" if sweep is not None else "")
              + (", `bode.png`, `csi.png`, `controlled_burn.png`" if control is not None
                 else "")
              + (", `flutter_vg_set1.png`, `flutter_margins.png`, `flutter_thickness.png`"
                 if flutter is not None else "")
              + (", `loads.png`" if loads is not None else "")
              + (", `montecarlo.png`" if dispersion is not None else "")
              + ". Data: `modes.nc`, `frequencies.csv`, `model.npz`, `body.npz`, "
              "`flight.nc`, `flight_rigid.nc`, `drop.nc`"
              + (", `sweep.nc`" if sweep is not None else "")
              + (", `tvc_plant.mat`, `controlled_burn.nc`" if control is not None else "")
              + (", `flutter.nc`" if flutter is not None else "")
              + (", `loads.nc`" if loads is not None else "")
              + (", `montecarlo.nc`" if dispersion is not None else "") + ".", ""]
    return "\n".join(lines)


__all__ = ["demo_report"]
