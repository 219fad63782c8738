"""The case file's schema: every table and key, its kind, default and meaning.

This is the one place the user guide's case-file reference (``docs/case-file.md``) is generated
from (``python -m flexrocket.schema > docs/case-file.md``). `tests/test_schema.py` checks that
its keys are exactly the loader's (`casefile`: `[motor]`, `[launch]`, `[aero]`, `[drop]`,
`[flight]` and `[sweep]` read their keys and value defaults from here, `keys` and `defaults`)
and that the committed page is the generated one, so neither can drift from the code.

A key is ``(kind, default, meaning)``: kind a quantity kind of `units` (``length``,
``mass``, …, given as ``"3 mm"`` or a bare SI number), or ``string``, ``integer``,
``number``, ``boolean``, ``list``, ``table``; default ``REQUIRED`` when the key must be given.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from fractions import Fraction

from .units import KINDS, parse_quantity

REQUIRED = "required"
NONE = "none"


@dataclass(frozen=True)
class Table:
    """One table: its TOML header, whether it is an array of tables, what it is, its keys."""

    header: str
    array: bool
    about: str
    keys: dict[str, tuple[str, str, str]]


MATERIAL = ("string or table", REQUIRED,
            "a library name (aluminium-6061-t6, steel-4130, g10-fr4, carbon-epoxy-qi, balsa, "
            "birch-plywood) or a table {E, nu, rho, compressive_strength (optional: the "
            "structural margins)} (an isotropic idealization)")

VEHICLE = {
    "vehicle": Table("[vehicle]", False, "The vehicle's name.", {
        "name": ("string", REQUIRED, "the vehicle's name (in reports and file titles)")}),
    "nose": Table("[nose]", False, "The nose cone: a thin-walled shell of revolution.", {
        "shape": ("string", REQUIRED, "conical, tangent-ogive, von-karman, haack or elliptical"),
        "length": ("length", REQUIRED, "tip to base"),
        "wall_thickness": ("length", REQUIRED, "shell wall"),
        "material": MATERIAL,
        "base_radius": ("length", "the first body section's radius", "radius at the base"),
        "shape_parameter": ("number", "the shape's own (Haack C = 1/3 for von-karman)",
                            "Haack C, or the ogive's parameter")}),
    "body": Table("[[body]]", True, "Body sections, nose to tail: thin-walled tubes and "
                  "conical transitions.", {
        "name": ("string", "bodyN", "the section's name (groups, reports)"),
        "length": ("length", REQUIRED, "axial length"),
        "outer_diameter": ("length", REQUIRED, "outer diameter"),
        "wall_thickness": ("length", REQUIRED, "tube wall"),
        "material": MATERIAL,
        "aft_diameter": ("length", "outer_diameter (a tube)",
                         "a conical transition to this diameter at the aft end: a shoulder, "
                         "boat tail or diameter change anywhere along the body"),
        "allowable_axial": ("force", "from the material and wall",
                            "the section's allowable equivalent axial (compressive) load: "
                            "flexrocket loads gives the margin; without it, the wall area "
                            "times the lower of the material's compressive strength and "
                            "NASA SP-8007's knocked-down shell buckling stress")}),
    "boattail": Table("[boattail]", False, "A conical boat tail (or flare) after the last "
                      "section.", {
        "length": ("length", REQUIRED, "axial length"),
        "aft_diameter": ("length", REQUIRED, "outer diameter at the aft end"),
        "wall_thickness": ("length", REQUIRED, "shell wall"),
        "material": MATERIAL}),
    "fins": Table("[[fins]]", True, "Fin sets: flat plates equally spaced in roll, trapezoidal, "
                  "elliptical or free-form.", {
        "count": ("integer", REQUIRED, "fins in the set (≥ 1)"),
        "root_chord": ("length", "required (free-form: from the points)", "root chord"),
        "tip_chord": ("length", "required for a trapezoid", "tip chord (0: pointed)"),
        "span": ("length", "required (free-form: from the points)", "radial height root to tip"),
        "sweep": ("length", "required for a trapezoid",
                  "axial distance root leading edge to tip leading edge"),
        "thickness": ("length", REQUIRED, "plate thickness"),
        "position": ("length", REQUIRED, "station of the root leading edge"),
        "roll_offset": ("angle", "0 deg", "roll angle of fin 1 from +y"),
        "material": MATERIAL,
        "layup": ("list of numbers", "none", "a symmetric laminate: ply angles in degrees from the "
                  "body axis, first to last through the thickness (e.g. [0, 45, -45, 90, 90, "
                  "-45, 45, 0]), equal plies filling the thickness; material then names the "
                  "ply (carbon-epoxy-ud, e-glass-epoxy-ud) or gives {E1, E2, G12, nu12, rho}"),
        "planform": ("string", "trapezoid", "trapezoid, elliptical (the half ellipse on the root "
                     "chord) or free-form"),
        "points": ("list of [x, y] lengths", "free-form only", "the outline: x aft of the root "
                   "leading edge, y along the span, the root on y = 0; any simple polygon, "
                   "notched or forked outlines too")}),
    "point_mass": Table("[[point_mass]]", True, "Lumped masses on the axis (payload, "
                        "avionics, motor parts).", {
        "name": ("string", "massN", "name (motor.point_masses refers to it)"),
        "station": ("length", REQUIRED, "station of its CG"),
        "mass": ("mass", REQUIRED, "mass"),
        "inertia": ("list of 3 inertias", "[0, 0, 0]", "Ixx, Iyy, Izz about its CG, B axes"),
        "off_body": ("boolean", "false", "the station may lie aft of the airframe (carried "
                     "rigidly by the aft end node)")}),
    "mesh": Table("[mesh]", False, "The mesher's density.", {
        "body_element_length": ("length", "0.03 m", "body beam element length"),
        "fin_chordwise": ("integer", "10", "shell elements along a fin's chord"),
        "fin_spanwise": ("integer", "6", "shell elements along a fin's span"),
        "fin_mesh": ("string", "auto", "the fin mesher, auto, structured or unstructured: a "
                     "chord × span grid, or quadrilaterals from a triangulation of any outline "
                     "(about chordwise × spanwise of them); auto takes the grid where every "
                     "span station is one chord")}),
}

CASE = {
    "fe_model": Table("[fe_model]", False, "An imported FE model in place of the mesher.", {
        "files": ("list of paths", REQUIRED, "the model's files, relative to the case file"),
        "format": ("string", "detected", "ansys, nastran, abaqus, matrix-market, op4, native"),
        "units": ("string", "si", "the files' unit system, e.g. mm-t-s"),
        "groups": ("table", "the files' own", "name = node ranges, lists or group:NAME"),
        "key_nodes": ("table", "automatic", "body, fin-N: the component key nodes by id")}),
    "motor": Table("[motor]", False, "The motor.", {
        "file": ("path", "one of file/thrust", "a RASP .eng, or a CSV of time [s], thrust [N]"),
        "thrust": ("path", "one of file/thrust", "a CSV thrust curve"),
        "position": ("length", "the aft end", "station of the nozzle exit"),
        "propellant_mass": ("mass", "the .eng header", "propellant mass"),
        "loaded_mass": ("mass", "the .eng header", "loaded motor mass"),
        "length": ("length", "the .eng header", "motor length"),
        "diameter": ("length", "the .eng header", "motor diameter"),
        "propellant_station": ("length", "the motor's middle", "the grain's centre"),
        "point_masses": ("list of names", "[]", "vehicle point masses that already hold the "
                         "case and the propellant"),
        "misalignment": ("list of 2 angles", "[0, 0]", "thrust misalignment (pitch, yaw)"),
        "offset": ("list of 2 lengths", "[0, 0]", "thrust line offset (y, z)"),
        "jet_damping": ("boolean", "true", "the jet-damping moment")}),
    "launch": Table("[launch]", False, "The launcher.", {
        "rail_length": ("length", "6 m", "rail length"),
        "guides": ("list of 2 lengths", "the nozzle", "forward and aft rail-guide stations"),
        "elevation": ("angle", "84 deg", "rail elevation"),
        "azimuth": ("angle", "90 deg", "rail azimuth, from north clockwise"),
        "site_altitude": ("length", "0 m", "launch site above sea level"),
        "latitude": ("number", "none", "the site's latitude [deg], −90 to 90 (the landing map)"),
        "longitude": ("number", "none", "the site's longitude [deg], −360 to 360")}),
    "aero": Table("[aero]", False, "The aerodynamics.", {
        "source": ("string", "estimator", "estimator, datcom:FILE or csv:FILE[,FILE]"),
        "drag": ("path", "none", "CSV of C_A over Mach (mach, ca_power_off[, ca_power_on]) "
                 "replacing the source's axial force"),
        "mach_max": ("number", "4", "the estimator's top Mach"),
        "out_of_range": ("string", "error", "error or clamp outside a table's Mach range"),
        "key_nodes": ("table", "automatic", "body, fin-N, fin-N-root: key nodes by id"),
        "fin_roots": ("boolean", "true", "fin deflection relative to its root carries the "
                      "deflection interference factors"),
        "fin_profile": ("string", "rounded", "the estimator's fin edges: rounded, square, "
                        "airfoil or wedge (their pressure and wave drag)"),
        "roughness": ("length", "none (smooth)", "surface roughness height for the "
                      "roughness-limited skin friction (TD eq. 3.80), e.g. 60 µm for paint"),
        "protuberance": ("array of tables", "none", "[[aero.protuberance]]: launch lugs, "
                         "rail buttons and tube fins (below)")}),
    "recovery": Table("[[recovery]]", True, "Parachutes and streamers: the descent from apogee "
                      "to the ground (a point mass on its devices in the mean wind).", {
        "name": ("string", "deviceN", "its name"),
        "kind": ("string", "parachute", "parachute or streamer"),
        "cd_s": ("area", "required unless cd with diameter or area", "drag area C_D·S"),
        "cd": ("number", "none", "drag coefficient, with diameter or area (not with cd_s)"),
        "diameter": ("length", "none", "canopy diameter (S = π d²/4)"),
        "area": ("area", "none", "reference area S (a streamer's length × width)"),
        "trigger": ("string", "apogee", "apogee, altitude (on the way down) or time (after an "
                    "event)"),
        "altitude": ("length", "0 m", "the altitude trigger's height above the site"),
        "after": ("string", "apogee", "the time trigger's event: liftoff, burnout, apogee or "
                  "a device's name (its opening)"),
        "delay": ("time", "0 s", "the time trigger's delay after its event"),
        "lag": ("time", "0 s", "from trigger to opening"),
        "inflation": ("time", "0 s", "the drag area grows linearly over it"),
        "noise": ("pressure", "0 Pa", "the altitude trigger's barometer noise (standard "
                  "deviation, white; sampled at 100 Hz)"),
        "seed": ("integer", "0", "the barometer noise's seed")}),
    "dispersion": Table("[dispersion]", False, "Monte Carlo inputs (flexrocket montecarlo): per "
                        "input {normal = [mean, sd]}, {uniform = [low, high]}, {triangular = "
                        "[low, mode, high]} or {choice = [...]}.", {
        "seed": ("integer", "0", "the runs' seed (run k draws from [seed, k])"),
        "thrust_scale": ("distribution", "none", "thrust × s (the impulse scales)"),
        "burn_time_scale": ("distribution", "none", "time × b, thrust ÷ b (same impulse)"),
        "elevation": ("distribution of angles", "none", "the rail's elevation"),
        "azimuth": ("distribution of angles", "none", "the rail's azimuth"),
        "rail_length": ("distribution of lengths", "none", "the rail's length"),
        "wind_speed": ("distribution of velocities", "none", "a constant wind's speed"),
        "wind_direction": ("distribution of angles", "none", "a constant wind's direction "
                           "(from)"),
        "wind_scale": ("distribution", "none", "the case's wind profile × s"),
        "drag_scale": ("distribution", "none", "the axial force × s"),
        "normal_force_scale": ("distribution", "none", "every component's C_Nα × s"),
        "mass_scale": ("distribution", "none", "every structural density and point mass × s "
                       "(a reduction per run)"),
        "stiffness_scale": ("distribution", "none", "every Young's modulus × s (a reduction "
                            "per run)"),
        "cd_s_scale": ("distribution", "none", "every recovery device's C_D·S × s"),
        "lag": ("distribution of times", "none", "every recovery device's lag"),
        "cg_offset": ("distribution of lengths", "none", "the CG without the motor moved aft "
                      "(the non-motor point masses moved; a reduction per run)"),
        "inertia_scale": ("distribution", "none", "the rotational inertia about the CG × s "
                          "(mass, CG and elastic couplings unchanged)"),
        "motor_position": ("distribution of lengths", "none", "the motor moved aft (a "
                           "reduction per run)"),
        "fin_thickness": ("distribution of lengths", "none", "every fin set's thickness (the "
                          "FE model thickened in place, a reduction per run)"),
        "ensemble_member": ("distribution", "none", "the [weather] ensemble member flown "
                            "(choice of indices)"),
        "release_altitude": ("distribution of lengths", "none", "the drop's release height "
                             "(montecarlo --scenario drop)")}),
    "loads": Table("[loads]", False, "flexrocket loads: where the body is cut.", {
        "stations": ("lengths or range", "every section joint and 20 even cuts",
                     "the cut stations aft of the nose tip: a list, or START:STOP:COUNT")}),
    "weather": Table("[weather]", False, "The day's atmosphere and wind, from a reanalysis file or "
                     "a sounding (replaces [wind]'s profile; its gusts and turbulence stay).", {
        "file": ("path", "required", "an ERA5 (z, t, u, v) or NOAA GFS/GEFS (hgtprs, tmpprs, "
                 "ugrdprs, vgrdprs) pressure-level netCDF, a University "
                 "of Wyoming sounding (Text: List) or a sounding CSV (height ASL, pressure, "
                 "temperature, wind speed, direction from)"),
        "format": ("string", "from the suffix", "era5 (.nc), wyoming (.txt) or csv"),
        "latitude": ("number", "required by era5", "the site's latitude [deg], −90 to 90"),
        "longitude": ("number", "required by era5", "the site's longitude [deg], −360 to 360"),
        "time": ("string", "required by era5", "ISO 8601; the file's nearest time is read"),
        "member": ("integer", "0", "the member of an ensemble file (its 'number' dimension)")}),
    "wind": Table("[wind]", False, "Wind, gusts and turbulence.", {
        "profile": ("string", "constant with a speed, else none",
                    "none, constant, power-law or table"),
        "speed": ("velocity", "required by constant and power-law",
                  "speed (at the reference height)"),
        "direction": ("angle", "270 deg", "where it blows from, clockwise from north"),
        "reference_height": ("length", "10 m", "the power law's reference height"),
        "exponent": ("number", "1/7", "the power law's exponent"),
        "table": ("path", "none", "CSV of height [m], speed [m/s], direction [deg]"),
        "gust": ("array of tables", "none", "[[wind.gust]]: 1-cosine gusts (below)"),
        "turbulence": ("table", "none", "[wind.turbulence]: Dryden turbulence (below)")}),
    "drop": Table("[drop]", False, "The drop test (paper §4.2).", {
        "altitude": ("length", "3000 m", "release height above the site"),
        "pitch": ("angle", "0 deg", "attitude from the vertical"),
        "heading": ("angle", "0 deg", "heading"),
        "duration": ("time", "until settled", "length of the run (by default until the fall is "
                     "quasi-steady and the gust's response has decayed, at most "
                     "flight.max_time)"),
        "gust": ("table", "none", "[drop.gust]: one 1-cosine gust, keys as [[wind.gust]]")}),
    "flight": Table("[flight]", False, "The simulator.", {
        "rtol": ("number", "1e-6", "relative tolerance of the rigid-body states"),
        "max_step": ("time", "1 s", "largest step"),
        "output_rate": ("frequency", "200 Hz", "output samples per second"),
        "max_time": ("time", "600 s", "longest flight"),
        "to_ground": ("boolean", "false", "fly on past apogee to the ground"),
        "compiled_loop": ("boolean", "false", "step each segment inside compiled code: the "
                          "same flight, faster; its first compilation costs ~50 s more, once"),
        "shapes": ("string", "free-free bending and torsion + the fins' flap and torsion",
                   "the reduction spec (flexrocket modes --reduce)"),
        "damping": ("number", "0.02", "modal damping ratio of the shapes")}),
    "sweep": Table("[sweep]", False, "flexrocket sweep's defaults for this case.", {
        "thickness": ("range", "0.5mm:6mm:40", "fin thicknesses, START:STOP:COUNT or a list"),
        "mach": ("range", "0.8:3.0:40", "Mach numbers"),
        "model": ("string", "both", "both, detailed or planar"),
        "planar_fin": ("string", "torsion", "the planar model's fin DOF: torsion or flap on "
                       "the strip formulas' spring, or calibrated (calibrated-torsion), "
                       "calibrated-flap: the FE fin's own root-clamped mode"),
        "executor": ("string", "serial", "serial, processes:N, dask-local or dask://ADDRESS"),
        "basis": ("string", "union", "the detailed body over thickness: union (one Ritz "
                  "basis of the shapes at three sample thicknesses: a few sums a point) or "
                  "fresh (the case's shapes reduced afresh at each thickness: the model "
                  "flexrocket stability analyses)")}),
    "sensors": Table("[sensors]", False, "The sensors: flexrocket linearize's default "
                     "outputs, and what a controlled flight reads. name = spec, or a table "
                     "[sensors.NAME] with the spec and a noise model.",
                     {"NAME": ("string or table", "none", "gyro@LOC, accel@LOC, baro@LOC, "
                               "gnss, alpha, beta, attitude, fin_tip, state:LABEL; LOC = "
                               "node:ID, station:VALUE, cg, nozzle")}),
    "actuators": Table("[actuators]", False, "The actuators: flexrocket linearize's default "
                       "inputs, and what a controlled flight drives. name = spec, or a table "
                       "[actuators.NAME] with the spec and a servo.",
                       {"NAME": ("string or table", "none", "tvc, wind, force@LOC, "
                                 "moment@LOC, fin:K, fins, airbrake")}),
    "control": Table("[control]", False, "A controller flown with the ascent (flexrocket fly; "
                     "--controller overrides it).", {
        "controller": ("string", "none", "pid (the [[control.loop]] loops), apogee "
                       "([control.apogee]), or module:function / file.py:function (called "
                       "with the case: returns a controller, or a law f(t, readings) -> "
                       "commands run at the rate)"),
        "rate": ("frequency", "100 Hz", "the controller's sample rate (and the sensors' and "
                 "actuators' unless they give their own)"),
        "seed": ("integer", "0", "the sensors' noise seed"),
        "until": ("time", "none", "the pid controller's commands are zero from this time "
                  "on (e.g. the burn time: a gimbal without thrust has no authority)")}),
}


# tables inside a table: their keys are read like a table's (`default_value`, `keys`)
SUBTABLES = {
    "sensors.NAME": Table("[sensors.NAME]", False, "A sensor with its noise model "
                          "(control.sensors), each value in the reading's SI unit (rad/s, "
                          "m/s^2, Pa, m).", {
        "signal": ("string", REQUIRED, "the output spec, as [sensors]' values"),
        "rate": ("frequency", "none", "samples per second (default the controller's)"),
        "noise_density": ("number", "0", "white noise density N [unit/sqrt(Hz)] (a gyro's "
                          "angle random walk)"),
        "bias": ("number", "0", "constant bias [unit]"),
        "bias_instability": ("number", "0", "the bias random walk's density K [unit/sqrt(s)]"),
        "scale_factor": ("number", "0", "relative scale-factor error"),
        "quantization": ("number", "0", "the reading's step [unit]"),
        "range": ("number", "none", "saturation at +-range [unit]")}),
    "actuators.NAME": Table("[actuators.NAME]", False, "An actuator with its servo "
                            "(control.actuators); limits in the input's unit (angles for tvc "
                            "and fins, the level 0-1 for air brakes).", {
        "signal": ("string", REQUIRED, "the input spec, as [actuators]' values"),
        "frequency": ("frequency", "none", "the second-order servo's natural frequency "
                      "(none: ideal)"),
        "damping": ("number", "0.7", "the servo's damping ratio"),
        "limit": ("angle", "none", "position limit +-limit (a bare number for loads)"),
        "rate_limit": ("angular_rate", "none", "rate limit (a bare number per second for "
                       "air brakes and loads)"),
        "rate": ("frequency", "none", "updates per second (default the controller's)"),
        "drag_coefficient": ("number", "0", "air brakes: their C_D increment at full "
                             "deployment, on the reference area")}),
    "control.loop": Table("[[control.loop]]", True, "The pid controller's loops: u = kp e + "
                          "ki integral(e) + kd de/dt, e = setpoint - measurement.", {
        "measurement": ("string", REQUIRED, "a reading's name (sensor name _ axis, e.g. "
                        "gyro_y)"),
        "command": ("string", REQUIRED, "an actuator command's name (e.g. gimbal_pitch)"),
        "kp": ("number", "0", "proportional gain"),
        "ki": ("number", "0", "integral gain [1/s]"),
        "kd": ("number", "0", "derivative gain [s]"),
        "setpoint": ("number", "0", "the measurement's target"),
        "notch": ("frequency", "none", "a notch filter on the measurement at this frequency"),
        "notch_width": ("number", "0.5", "the notch's relative width"),
        "notch_depth": ("number", "0", "the notch's gain at its centre"),
        "lowpass": ("frequency", "none", "a second-order Butterworth low-pass on the "
                    "measurement"),
        "derivative_filter": ("frequency", "none", "the derivative's first-order filter "
                              "corner (none: the backward difference)"),
        "limit": ("angle", "none", "command limit +-limit (a bare number: SI)"),
        "offset": ("angle", "0", "added to the command (a bare number: SI)")}),
    "control.apogee": Table("[control.apogee]", False, "The apogee controller: air brakes "
                            "aimed at a target apogee from the GNSS height and vertical "
                            "speed (each sample commands the level whose predicted apogee, "
                            "the brakes held, is the target).", {
        "target": ("length", REQUIRED, "the apogee aimed at, above the site"),
        "command": ("string", REQUIRED, "the air brakes' command name"),
        "after": ("time", "the motor's burn time", "no deployment before this time"),
        "height": ("string", "gnss_z", "the height reading"),
        "vertical_speed": ("string", "gnss_vz", "the vertical-speed reading")}),
    "wind.gust": Table("[[wind.gust]]", True, "1-cosine discrete gusts (MIL-F-8785C); "
                       "[drop.gust] takes the same keys.", {
        "speed": ("velocity", REQUIRED, "peak gust speed"),
        "length": ("length", REQUIRED, "the gust's length along the air path (the full "
                   "1-cosine)"),
        "time": ("time", REQUIRED, "when the vehicle meets it"),
        "direction": ("angle", "270 deg", "where it blows from, clockwise from north "
                      "(horizontal)"),
        "vector": ("list of 3 numbers", "none", "its direction as a vector (east, north, up) "
                   "in place of direction")}),
    "wind.turbulence": Table("[wind.turbulence]", False, "Dryden turbulence (MIL-F-8785C), "
                             "the u component along the rail.", {
        "intensity": ("velocity", REQUIRED, "σ: one value or three (u, v, w)"),
        "scale": ("length", "533.4 m", "L: one value or three (u, v, w); 533.4 m (1750 ft) "
                  "is MIL-F-8785C's medium/high-altitude scale"),
        "seed": ("integer", "0", "the random seed"),
        "step": ("length", "none", "the air-path step it is generated at (from the scales)"),
        "max_path": ("length", "100 km", "the longest air path generated")}),
    "aero.protuberance": Table("[[aero.protuberance]]", True, "Launch lugs, rail buttons and "
                               "tube fins: their drag, and the tube fins' lift (OpenRocket's "
                               "TubeCalc, RailButtonCalc, TubeFinSetCalc).", {
        "kind": ("string", REQUIRED, "launch-lug, rail-button or tube-fins"),
        "station": ("length", REQUIRED, "its station (the lug's or tubes' forward end)"),
        "outer_diameter": ("length", REQUIRED, "outer diameter"),
        "inner_diameter": ("length", "0 m", "inner diameter (lug, tubes)"),
        "length": ("length", "0 m", "length (lug, tubes)"),
        "height": ("length", "0 m", "the button's height"),
        "inner_height": ("length", "0 m", "the button's waist height"),
        "count": ("integer", "1", "how many")}),
}


def table_spec(table: str) -> Table:
    """The schema's `Table` named ``table``: a case or vehicle table, or a sub-table such as
    ``wind.gust``.

    Parameters
    ----------
    table : str
        The table's name without brackets (``motor``, ``fins``, ``wind.gust``).

    Returns
    -------
    Table
        Its header, whether it is an array of tables, its description and keys.

    Raises
    ------
    KeyError
        If the schema has no such table.
    """
    for tables in (CASE, VEHICLE, SUBTABLES):
        if table in tables:
            return tables[table]
    raise KeyError(f"no table {table!r} in the schema")


def quantity_kind(table: str, key: str) -> str:
    """The `units` quantity kind a key's values are read in: its kind itself, or the kind of
    a ``list of 3 angles`` or ``distribution of velocities``; ``dimensionless`` for a plain
    ``distribution``, ``number`` or ``list of 3 numbers``.

    Parameters
    ----------
    table : str
        The table's name (as `table_spec`).
    key : str
        The key in it.

    Returns
    -------
    str
        A key of `units.KINDS` (``length``, ``angle``, …, ``dimensionless``).

    Raises
    ------
    KeyError
        If the table or the key is not in the schema.
    """
    return _item_kind(table_spec(table).keys[key][0]) or "dimensionless"


def _item_kind(kind: str) -> str | None:
    """The `units` quantity kind named by the last word of a schema kind, singular or plural
    (``angle``, ``list of 3 angles`` → angle; ``distribution of velocities`` → velocity), or
    None when it names none (``number``, ``list of names``)."""
    word = kind.split()[-1]
    for plural, singular in (("ies", "y"), ("ses", "s"), ("s", "")):
        if word.endswith(plural) and word[:-len(plural)] + singular in KINDS:
            return word[:-len(plural)] + singular
    return word if word in KINDS else None

def default_value(table: str, key: str) -> object:
    """The value a case-file key takes when it is left out, from its schema entry — the one
    place it is written: ``none`` → None; a quantity kind's default (``"6 m"``, ``"84 deg"``)
    in SI; a number, an integer, a boolean (``true``/``false``); a list of quantities
    (``"[0, 0]"`` for ``list of 2 angles``) as a tuple; a string kind's text. A default that
    only says what is taken (``"the nozzle"``) is a ValueError: the parser computes it.

    Parameters
    ----------
    table : str
        The table's name (as `table_spec`).
    key : str
        The key in it.

    Returns
    -------
    object
        None, a float in SI units (quantities, numbers), an int, a bool, a tuple, or a str
        (strings and ranges, as written).

    Raises
    ------
    ValueError
        If the key is required or its default is computed by the parser.
    KeyError
        If the table or the key is not in the schema.
    """
    spec = table_spec(table).keys[key]
    kind, text = spec[0], spec[1]
    where = f"schema [{table}] {key}"
    if text == REQUIRED:
        raise ValueError(f"{where}: required, no default")
    if text == NONE:
        return None
    if kind in KINDS:
        return parse_quantity(text, kind, where)
    if kind == "number":
        return float(Fraction(text))  # "1/7" reads as written
    if kind == "integer":
        return int(text)
    if kind == "boolean" and text in ("true", "false"):
        return text == "true"
    if kind.startswith("list of ") and text.startswith("["):
        item = _item_kind(kind)
        values = ast.literal_eval(text)
        return tuple(v if item is None else parse_quantity(v, item, where) for v in values)
    if kind in ("string", "range") and " " not in text:
        return text
    raise ValueError(f"{where}: the default {text!r} is computed by the parser")


def defaults(table: str) -> dict[str, object]:
    """Every key of ``table`` whose default is a value (`default_value`), with that value.

    Parameters
    ----------
    table : str
        The table's name (as `table_spec`).

    Returns
    -------
    dict of str to object
        Key → default value, in the schema's order; required keys and parser-computed defaults
        left out.
    """
    out = {}
    for key in table_spec(table).keys:
        try:
            out[key] = default_value(table, key)
        except ValueError:
            continue
    return out


def keys(table: str) -> tuple[str, ...]:
    """The keys of ``table``, in the schema's order (the parsers' allowed keys).

    Parameters
    ----------
    table : str
        The table's name (as `table_spec`).

    Returns
    -------
    tuple of str
        The key names.
    """
    return tuple(table_spec(table).keys)


def markdown() -> str:
    """The case-file reference as Markdown (``docs/case-file.md``).

    Returns
    -------
    str
        The page: one section per vehicle, case and sub-table, one table of key, kind, default
        and meaning each (no trailing newline).
    """
    lines = ["# Case-file reference", "",
             "Generated from `src/flexrocket/schema.py` by `python -m flexrocket.schema`; "
             "`tests/test_schema.py` keeps both true to the loader. Do not edit by hand.", "",
             "A case file is one TOML file: the vehicle's tables, then the case's. Values "
             "with a unit are strings (`\"3 mm\"`, `\"70 GPa\"`, `\"84 deg\"`); a bare number "
             "is SI (angles in radians). `flexrocket validate CASE` checks a file and lists "
             "every problem.", ""]
    for title, tables in (("The vehicle", VEHICLE), ("The case", CASE),
                          ("Tables inside tables", SUBTABLES)):
        lines += [f"## {title}", ""]
        for tab in tables.values():
            lines += [f"### `{tab.header}`", "", tab.about, "",
                      "| key | kind | default | meaning |", "|---|---|---|---|"]
            for key, (kind, default, meaning) in tab.keys.items():
                d = "**required**" if default == REQUIRED else default
                lines.append(f"| `{key}` | {kind} | {d} | {meaning} |")
            lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    print(markdown(), end="")


__all__ = ["CASE", "MATERIAL", "NONE", "REQUIRED", "SUBTABLES", "Table", "VEHICLE", "default_value",
           "defaults", "keys", "markdown", "quantity_kind", "table_spec"]
