"""The example case as a RocketPy specification (`rocketpy_reference.fly_rocketpy`): the same
mass properties (the rigid body's, split into dry vehicle and propellant), motor, drag table,
atmosphere (flexrocket's tabulated 1976 model), gravity and rail. Shared by the side-by-side
test and the flight benchmark."""

from __future__ import annotations

import numpy as np

from flexrocket.aero.atmosphere import standard_atmosphere


def drag_csv(case, path) -> np.ndarray:
    """Write the case's estimated C_A at α = 0 over Mach as an ``[aero] drag`` CSV (power off
    and on alike) and return it as (mach, ca)."""
    aero = case.aero_set
    mach = aero.total.mach[aero.total.mach <= 3.5]
    ca = aero.total("ca", mach)
    lines = ["mach,ca_power_off,ca_power_on"] + [f"{m:.6g},{c:.8g},{c:.8g}"
                                                 for m, c in zip(mach, ca, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return np.column_stack([mach, ca])


def rocketpy_spec(case, drag: np.ndarray) -> dict:
    """The RocketPy spec of ``case`` (its rigid body, motor, launch) with ``drag`` (mach, C_D)."""
    v = case.vehicle
    m = case.spec.motor
    launch = case.spec.launch
    body = case.body(rigid=True)
    prop = case.propellant_terms(body)
    m_dry = body.mass - prop.mass
    c_dry = (body.c - prop.c) / m_dry
    J_dry = body.J0 - prop.J0  # about the nose tip (B origin)
    d = c_dry
    J_cg = J_dry - m_dry * (d @ d * np.eye(3) - np.outer(d, d))
    ip = m.propellant_inertia
    z = np.arange(-500.0, 40_000.0 + 1.0, 10.0)
    atm = standard_atmosphere(z)
    fins = v.fins[0]
    return {
        "dry_mass": m_dry, "dry_cg_station": -c_dry[0],
        "dry_inertia": (J_cg[0, 0], 0.5 * (J_cg[1, 1] + J_cg[2, 2])),
        "propellant_mass": prop.mass, "propellant_cg_station": m.propellant_station,
        "propellant_inertia": (ip[0], ip[1]),
        "thrust": np.column_stack([m.curve.time, m.curve.thrust]),
        "nozzle_station": m.position, "reference_radius": 0.5 * v.reference_diameter,
        "length": v.length,
        "drag_mach": drag[:, 0], "cd_power_off": drag[:, 1], "cd_power_on": drag[:, 1],
        "nose_length": v.nose.length, "nose_kind": "von karman",
        "fin_n": fins.count, "fin_root_chord": fins.root_chord, "fin_tip_chord": fins.tip_chord,
        "fin_span": fins.span, "fin_sweep_length": fins.sweep, "fin_le_station": fins.position,
        "rail_length": launch.rail_length, "inclination": np.degrees(launch.elevation),
        "heading": np.degrees(launch.azimuth),
        "upper_button_station": launch.guides[0], "lower_button_station": launch.guides[1],
        "elevation": launch.site_altitude,
        "atmosphere": {"alt": z, "rho": atm.density, "p": atm.pressure, "T": atm.temperature,
                       "a": atm.speed_of_sound},
        "gravity": lambda h: 9.80665 * (6_356_766.0 / (6_356_766.0 + h)) ** 2,
    }


def without_recovery(text: str) -> str:
    """The example's text without its ``[[recovery]]`` devices and ``[dispersion]`` table (the
    last tables of the file): for tests that fly to apogee or add their own."""
    return text.split("\n[[recovery]]")[0].split("\n[dispersion]")[0] + "\n"


def case_with_drag(tmp_path, example_path):
    """A copy of the example case that flies the drag table (``[aero] drag``), without its
    recovery devices and dispersion (`without_recovery`); returns the Case and the (mach,
    C_A) table."""
    from flexrocket.case import load_case

    base = load_case(example_path)
    drag = drag_csv(base, tmp_path / "drag.csv")
    text = without_recovery(example_path.read_text())
    text = text.replace('source = "estimator"', 'source = "estimator"\ndrag = "drag.csv"')
    here = example_path.resolve().parent.as_posix()
    text = text.replace('file = "motors/', f'file = "{here}/motors/')
    case_path = tmp_path / "case.toml"
    case_path.write_text(text)
    return load_case(case_path), drag
