"""Monte Carlo dispersion of the flight: many flights of one case, each with its inputs drawn
from the case's ``[dispersion]`` table, and the statistics of what they give.

``[dispersion]`` names a distribution per input — ``{normal = [mean, sd]}``, ``{uniform =
[low, high]}``, ``{triangular = [low, mode, high]}`` or ``{choice = [a, b, …]}`` — with units
as anywhere in the case file. The inputs (`INPUTS`):

- ``thrust_scale`` (the thrust curve × s, the propellant unchanged: the impulse scales) and
  ``burn_time_scale`` (time × b, thrust ÷ b: the same impulse, burnt faster or slower);
- ``elevation``, ``azimuth`` (the rail), ``rail_length``;
- ``wind_speed``, ``wind_direction`` (a constant wind, replacing the case's profile) or
  ``wind_scale`` (the case's profile × s);
- ``drag_scale`` (the axial force × s: the case's drag table, or the estimator's) and
  ``normal_force_scale`` (every component's normal-force slope, and C_N over α, × s);
- ``cd_s_scale`` and ``lag`` (every recovery device's drag area × s, its lag in seconds);
- ``mass_scale`` (every structural density and the vehicle's point masses × s; the motor's
  unchanged) and ``stiffness_scale`` (every Young's modulus × s) change the structure: a run
  drawing them meshes and reduces its own vehicle (the meshed vehicle only, not an imported
  FE model).

Run k draws from ``numpy.random.default_rng([seed, k])`` (`dispersion`): the same runs come
out whatever executor runs them and in whatever order. The structure (FE model, reduction)
is built once per process and shared by the runs; what the inputs change is rebuilt per run.

Outputs per run: apogee, its time, max speed, max q, max α, max fin-tip deflection, and with
recovery devices the landing point and descent rate; a failed run keeps its reason. The
statistics: mean, standard deviation and the 1st, 50th and 99th percentiles, and the landing
points' 1-, 2- and 3-σ ellipses (the covariance's principal axes × n).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import partial
from pathlib import Path

import numpy as np

from .dispersion import draw, parse_dispersion
from .errors import ConfigError, FlexrocketError

OUTPUTS = ("apogee_m", "apogee_time_s", "max_speed_mps", "max_q_pa", "max_alpha_deg",
           "max_fin_tip_deflection_m", "landing_x_m", "landing_y_m", "descent_rate_mps")


def _scaled_drag(case, s: float):
    """The case's drag table (or the estimator's C_A as one) with C_A × s."""
    from .aero.table import AeroTable

    drag = case.spec.aero.drag
    if drag is None:
        total = case.aero_tables().total
        ca = np.asarray(total.coefficients["ca"], dtype=float)
        drag = AeroTable(name="drag", mach=np.asarray(total.mach, dtype=float),
                         coefficients={"ca": ca if ca.ndim == 1 else ca[:, 0]},
                         reference_area=total.reference_area,
                         reference_length=total.reference_length)
    coefs = {k: (np.asarray(v) * s if k in ("ca", "ca_on") else v)
             for k, v in drag.coefficients.items()}
    return replace(drag, coefficients=coefs)


def _scaled_lift(aero, s: float):
    """An `aero.summary.AeroSet` with every table's C_Nα (and C_N, C_m over α) × s."""
    def table(t):
        if t is None:
            return None
        coefs = {k: (np.asarray(v) * s if k in ("cn_alpha", "cm_alpha", "cn", "cm") else v)
                 for k, v in t.coefficients.items()}
        return replace(t, coefficients=coefs)

    return replace(aero, body=table(aero.body), fins=tuple(table(f) for f in aero.fins),
                   total=table(aero.total))


def _scaled_vehicle(vehicle, mass: float, stiffness: float, keep: tuple[str, ...] = ()):
    """``vehicle`` with every material's density × ``mass`` and modulus × ``stiffness``, and
    its point masses (and their inertias) × ``mass``, but those named in ``keep`` (the
    motor's)."""
    def mat(m):
        return replace(m, rho=m.rho * mass, E=m.E * stiffness)

    return replace(
        vehicle, nose=replace(vehicle.nose, material=mat(vehicle.nose.material)),
        body=tuple(replace(b, material=mat(b.material)) for b in vehicle.body),
        boattail=None if vehicle.boattail is None else replace(
            vehicle.boattail, material=mat(vehicle.boattail.material)),
        fins=tuple(replace(f, material=mat(f.material)) for f in vehicle.fins),
        point_masses=tuple(p if p.name in keep else
                           replace(p, mass=p.mass * mass,
                                   inertia=tuple(i * mass for i in p.inertia))
                           for p in vehicle.point_masses))


def variant(case, inputs: dict[str, float]):
    """A `Case` flying ``inputs`` (module docstring), sharing ``case``'s structure
    (`case.Case.derived`)."""
    from .dynamics.wind import WindProfile

    spec = case.spec
    m = spec.motor
    if m is not None and ("thrust_scale" in inputs or "burn_time_scale" in inputs):
        s, b = inputs.get("thrust_scale", 1.0), inputs.get("burn_time_scale", 1.0)
        if not (s > 0 and b > 0):
            raise ConfigError(f"dispersion: thrust_scale and burn_time_scale must be > 0, got "
                              f"{s}, {b}")
        curve = m.curve
        curve = replace(curve, time=np.asarray(curve.time) * b,
                        thrust=np.asarray(curve.thrust) * s / b)
        spec = replace(spec, motor=replace(m, curve=curve))
    launch = spec.launch
    for key in ("elevation", "azimuth", "rail_length"):
        if key in inputs:
            launch = replace(launch, **{key: inputs[key]})
    spec = replace(spec, launch=launch)
    wind = spec.wind
    if "wind_speed" in inputs or "wind_direction" in inputs:
        prof = wind.profile
        speed = inputs.get("wind_speed", prof.speed if prof.kind == "constant" else 0.0)
        direction = inputs.get("wind_direction",
                               prof.direction if prof.kind == "constant" else 0.0)
        wind = replace(wind, profile=WindProfile("constant", speed=max(speed, 0.0),
                                                 direction=direction))
    if "wind_scale" in inputs:
        p = wind.profile
        s = max(inputs["wind_scale"], 0.0)
        if p.kind in ("constant", "power-law"):
            wind = replace(wind, profile=replace(p, speed=p.speed * s))
        elif p.kind == "table":
            wind = replace(wind, profile=replace(p, speeds=np.asarray(p.speeds) * s))
    spec = replace(spec, wind=wind)
    if "cd_s_scale" in inputs or "lag" in inputs:
        spec = replace(spec, recovery=tuple(
            replace(d, cd_s=d.cd_s * inputs.get("cd_s_scale", 1.0),
                    lag=max(inputs.get("lag", d.lag), 0.0)) for d in spec.recovery))
    structure = "mass_scale" in inputs or "stiffness_scale" in inputs
    if structure:
        ms, ks = inputs.get("mass_scale", 1.0), inputs.get("stiffness_scale", 1.0)
        if not (ms > 0 and ks > 0):
            raise ConfigError(f"dispersion: mass_scale and stiffness_scale must be > 0, got "
                              f"{ms}, {ks}")
        if case.fe_config is not None:
            raise ConfigError("dispersion: mass_scale and stiffness_scale scale the meshed "
                              "vehicle; an imported FE model ([fe_model]) is not scaled")
        keep = tuple(spec.motor.point_masses) if spec.motor is not None else ()
        spec = replace(spec, vehicle=_scaled_vehicle(spec.vehicle, ms, ks, keep))
    drag_changed = "drag_scale" in inputs
    if drag_changed:
        spec = replace(spec, aero=replace(spec.aero, drag=_scaled_drag(case,
                                                                        inputs["drag_scale"])))
    lift = inputs.get("normal_force_scale")
    if lift is not None and not lift > 0:
        raise ConfigError(f"dispersion: normal_force_scale must be > 0, got {lift}")
    # the structure is shared unless these inputs change it (its own aerodynamics then too:
    # the CG moved), the aerodynamics unless the drag or the lift changes
    return case.derived(spec, structure=not structure, aero=not drag_changed,
                        aero_transform=None if lift is None else partial(_scaled_lift, s=lift))


_CASES: dict = {}  # per process: the loaded case by path (its structure built once)


def run_one(job: tuple) -> dict:
    """One run (picklable for the executors): ``job`` = (case path, index, inputs, rigid)."""
    from .case import load_case

    path, index, inputs, rigid = job
    if path not in _CASES:
        _CASES[path] = load_case(path)
    out = {"index": index, "inputs": inputs, "error": ""}
    try:
        s = variant(_CASES[path], inputs).fly(rigid=rigid, loads=False).summary
        out["outputs"] = {k: float(s[k]) for k in OUTPUTS[:6] if k in s}
        if "landing_xy_m" in s:
            out["outputs"].update(landing_x_m=float(s["landing_xy_m"][0]),
                                  landing_y_m=float(s["landing_xy_m"][1]),
                                  descent_rate_mps=float(s["descent_rate_mps"]))
    except FlexrocketError as exc:
        out["error"] = str(exc).splitlines()[0]
    return out


@dataclass(frozen=True)
class Dispersion:
    """The runs: ``inputs`` and ``outputs`` (name → (n,) arrays, NaN where a run failed),
    ``errors`` (n,) (empty where it flew), ``seed``."""

    seed: int
    inputs: dict
    outputs: dict
    errors: tuple

    @property
    def n_runs(self) -> int:
        return len(self.errors)

    def statistics(self, name: str) -> dict:
        v = self.outputs[name]
        v = v[np.isfinite(v)]
        if v.size == 0:
            return {}
        return {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
                "p01": float(np.percentile(v, 1)), "p50": float(np.percentile(v, 50)),
                "p99": float(np.percentile(v, 99))}

    def landing_ellipses(self) -> dict:
        """The landing points' mean and 1-, 2-, 3-σ ellipses (semi-axes, major first, and the
        major axis's angle [deg] from east, counter-clockwise)."""
        x, y = self.outputs.get("landing_x_m"), self.outputs.get("landing_y_m")
        if x is None:
            return {}
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 3:
            return {}
        pts = np.column_stack([x[ok], y[ok]])
        lam, vec = np.linalg.eigh(np.cov(pts.T))
        lam, vec = lam[::-1], vec[:, ::-1]
        angle = math.degrees(math.atan2(vec[1, 0], vec[0, 0]))
        return {"mean_xy_m": [float(v) for v in pts.mean(axis=0)],
                "ellipses": [{"sigma": n, "semi_axes_m": [float(n * math.sqrt(max(e, 0.0)))
                                                          for e in lam],
                              "angle_deg": angle} for n in (1, 2, 3)]}

    def summary(self) -> dict:
        """The JSON keys (DESIGN §10): n_runs, n_failed, seed, per output its statistics,
        landing."""
        out = {"n_runs": self.n_runs, "n_failed": int(sum(1 for e in self.errors if e)),
               "seed": self.seed}
        for name in OUTPUTS:
            if name in self.outputs and name not in ("landing_x_m", "landing_y_m"):
                out[name] = self.statistics(name)
        land = self.landing_ellipses()
        if land:
            out["landing"] = land
        return out

    def to_dataset(self):
        import xarray as xr

        data = {f"input_{k}": ("run", v) for k, v in self.inputs.items()}
        data.update({k: ("run", v) for k, v in self.outputs.items()})
        data["error"] = ("run", np.asarray(self.errors, dtype=str))
        return xr.Dataset(data, coords={"run": np.arange(self.n_runs)},
                          attrs={"seed": self.seed, "title": "flexrocket Monte Carlo runs"})


EARTH_RADIUS = 6_371_008.8  # m, the mean radius (a local east/north map of the site)


def landing_kml(res: Dispersion, latitude: float, longitude: float, name: str = "") -> str:
    """A KML document (Google Earth) of the landing points and their 1-, 2-, 3-σ ellipses
    around the site at ``latitude``, ``longitude`` [deg] (east and north metres mapped on the
    sphere of the mean radius: a local map, exact enough within tens of kilometres)."""
    from xml.sax.saxutils import escape

    lat0 = math.radians(latitude)

    def geo(east: float, north: float) -> str:
        lat = latitude + math.degrees(north / EARTH_RADIUS)
        lon = longitude + math.degrees(east / (EARTH_RADIUS * math.cos(lat0)))
        return f"{lon:.7f},{lat:.7f},0"

    parts = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<kml xmlns="http://www.opengis.net/kml/2.2"><Document>',
             f"<name>{escape(name or 'flexrocket landing dispersion')}</name>",
             f"<Placemark><name>launch site</name><Point><coordinates>{geo(0, 0)}"
             "</coordinates></Point></Placemark>"]
    land = res.landing_ellipses()
    x, y = res.outputs.get("landing_x_m"), res.outputs.get("landing_y_m")
    if x is not None:
        for k, (e, n) in enumerate(zip(x, y, strict=True)):
            if np.isfinite(e) and np.isfinite(n):
                parts.append(f"<Placemark><name>run {k}</name><Point><coordinates>"
                             f"{geo(float(e), float(n))}</coordinates></Point></Placemark>")
    if land:
        cx, cy = land["mean_xy_m"]
        for ell in land["ellipses"]:
            a, b = ell["semi_axes_m"]
            th = math.radians(ell["angle_deg"])
            ring = []
            for s in np.linspace(0.0, 2 * math.pi, 73):
                u, v = a * math.cos(s), b * math.sin(s)
                ring.append(geo(cx + u * math.cos(th) - v * math.sin(th),
                                cy + u * math.sin(th) + v * math.cos(th)))
            parts.append(f"<Placemark><name>{ell['sigma']}-sigma</name><Polygon><outerBoundaryIs>"
                         f"<LinearRing><coordinates>{' '.join(ring)}</coordinates></LinearRing>"
                         "</outerBoundaryIs></Polygon></Placemark>")
    parts.append("</Document></kml>")
    return "\n".join(parts) + "\n"


def parse_until(text: str) -> tuple[str, float]:
    """``OUTPUT:ci=X%`` → (output, relative half-width): stop once the 95 % confidence
    interval of that output's mean is within ±X % of the mean."""
    name, sep, rule = text.partition(":")
    key, eq, value = rule.partition("=")
    if not sep or key.strip() != "ci" or not eq or name.strip() not in OUTPUTS:
        raise ConfigError(f"--until: expected OUTPUT:ci=X% with OUTPUT one of "
                          f"{', '.join(OUTPUTS)}, got {text!r}")
    v = value.strip()
    try:
        width = float(v[:-1]) / 100.0 if v.endswith("%") else float(v)
    except ValueError:
        raise ConfigError(f"--until: the interval's width {v!r} is not a number") from None
    if not width > 0:
        raise ConfigError(f"--until: the interval's width must be > 0, got {v!r}")
    return name.strip(), width


def _converged(results: list, until: tuple[str, float] | None) -> bool:
    if until is None:
        return False
    name, width = until
    v = np.array([r.get("outputs", {}).get(name, np.nan) for r in results if r is not None])
    v = v[np.isfinite(v)]
    if v.size < 10:
        return False
    half = 1.96 * v.std(ddof=1) / np.sqrt(v.size)
    return bool(half <= width * abs(v.mean()))


def montecarlo(path: str | Path, n: int, *, seed: int | None = None, executor: str = "serial",
               rigid: bool = False, progress: bool = False, record: str | Path | None = None,
               resume: bool = False, until: tuple[str, float] | None = None) -> Dispersion:
    """``n`` flights of the case at ``path`` with the inputs of its ``[dispersion]`` table
    (module docstring), run by ``executor`` (`parallel.get_executor`).

    ``record``: a JSON-lines file each run is appended to as it finishes (flushed); with
    ``resume`` the runs it holds already are not run again (the same seed: the same draws).
    ``until`` (`parse_until`): stop, in batches, once that output's mean is known to within
    the given relative 95 % half-width, ``n`` runs at the most."""
    import json

    from .atomic import write_text_atomic
    from .case import load_case
    from .parallel import get_executor

    if not (isinstance(n, int) and n >= 1):
        raise ConfigError(f"montecarlo: the number of runs must be an integer >= 1, got {n!r}")
    path = str(Path(path).resolve())
    case = load_case(path)
    extra = dict(case.spec.vehicle.extra)
    if "dispersion" not in extra:
        raise ConfigError(f"{path}: no [dispersion] table: say which inputs vary and how")
    file_seed, dists = parse_dispersion(extra["dispersion"])
    seed = file_seed if seed is None else int(seed)
    results: list = [None] * n
    log = Path(record) if record is not None else None
    if log is not None and resume and log.exists():
        for line in log.read_text(encoding="utf-8").splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by a kill
            if r.get("seed") == seed and 0 <= r.get("index", -1) < n:
                results[r["index"]] = r
        # written again with the whole records only (a kill may have cut the last line)
        write_text_atomic(log, "".join(json.dumps(r) + "\n" for r in results if r is not None))
    elif log is not None:
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text("", encoding="utf-8")
    todo = [k for k in range(n) if results[k] is None]
    with get_executor(executor) as ex:
        batch = len(todo) if until is None else max(10, 4 * getattr(ex, "workers", 1))
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n, initial=n - len(todo), desc="montecarlo", unit="run")
        while todo and not _converged(results, until):
            now, todo = todo[:batch], todo[batch:]
            jobs = [(path, k, draw(dists, seed, k), rigid) for k in now]
            for i, res in ex.map_unordered(run_one, jobs):
                res["seed"] = seed
                results[now[i]] = res
                if log is not None:
                    with log.open("a", encoding="utf-8") as fh:
                        fh.write(json.dumps(res) + "\n")
                if bar is not None:
                    bar.update(1)
        if bar is not None:
            bar.close()
    done = [r for r in results if r is not None]
    inputs = {d.name: np.array([r["inputs"][d.name] for r in done]) for d in dists}
    names = sorted({k for r in done for k in r.get("outputs", {})},
                   key=lambda k: OUTPUTS.index(k))
    outputs = {k: np.array([r.get("outputs", {}).get(k, np.nan) for r in done])
               for k in names}
    return Dispersion(seed, inputs, outputs, tuple(r["error"] for r in done))


__all__ = ["OUTPUTS", "Dispersion", "landing_kml", "montecarlo", "parse_until", "run_one",
           "variant"]
