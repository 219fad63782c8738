"""RocketPy 1.13 reference flight for side-by-side comparison with flexrocket's
rigid-body 6-DOF flight (a test helper: RocketPy is a test extra).

What RocketPy models and how each input maps onto it was read from RocketPy 1.13's source
(flight.py ``u_dot_generalized``, ``udot_rail1``, the rail-exit distance ``effective_1rl``;
motors/motor.py's mass flow and GenericMotor inertia): the propellant mass falls with the burned
impulse; the GenericMotor's solid-cylinder propellant inertia scales with its mass (so a chamber
radius and height reproduce a given inertia exactly); drag acts along the body axis on π r²;
power-on drag while burning; the rail phase is 1-DOF and ends when the upper button leaves the
rail; gravity is sampled from the given function; the Coriolis term is switched off here (flat,
non-rotating Earth, as flexrocket).

One public function: ``fly_rocketpy(spec) -> dict``.  ``spec`` holds plain
numbers / arrays in SI units; positions ("stations") are measured from the nose
tip, positive aft.  See NOTES.md for what RocketPy models and how each input is
mapped.

Required spec keys
------------------
dry_mass, dry_cg_station, dry_inertia=(I_xx_axial, I_yy_transverse)
propellant_mass, propellant_cg_station, propellant_inertia=(axial, transverse)
thrust : (N, 2) array [t, F], piecewise linear, t[0] == 0, t[-1] = burnout
nozzle_station, reference_radius, length
drag_mach, cd_power_off, cd_power_on          (C_D at alpha=0, ref. area pi r_ref^2)
nose_length, nose_kind                        (RocketPy kind string, e.g. "von karman")
fin_n, fin_root_chord, fin_tip_chord, fin_span, fin_sweep_length, fin_le_station
rail_length, inclination [deg from horizontal], heading [deg from north]
upper_button_station, lower_button_station
elevation                                      (site height above sea level, m)
atmosphere : dict with arrays alt (geometric, above sea level), rho, p, T, a
             -- or a callable h -> (rho, p, T, a) (it is tabulated on a 10 m grid)

Optional spec keys
------------------
gravity : callable g(h_asl) [m/s^2]; default g0 (Re/(Re+h))^2, g0=9.80665,
          Re=6371008.8 m
nozzle_radius : nozzle exit radius [m] (only enters RocketPy's jet-damping /
          rotational mass-flow terms); default 0.5 * reference_radius
earth_rotation : bool, default False -> Coriolis term switched off
max_time : float, default 600 s
ode_solver, rtol, atol, max_time_step, time_overshoot : forwarded to Flight (defaults =
          RocketPy's)
air_brakes : dict with ``cd_max`` (ΔC_D at full deployment on π r_ref²), ``rate`` [Hz] and
          ``law(t, height_above_site, v_z, level) -> level``: RocketPy's AirBrakes driven by
          a discrete controller calling the law
"""

from __future__ import annotations

import warnings

import numpy as np

G0 = 9.80665
R_EARTH = 6371008.8


def _default_gravity(h):
    return G0 * (R_EARTH / (R_EARTH + h)) ** 2


def _atmosphere_tables(atm):
    """Return (alt, rho, p, T, a) arrays from a dict of tables or a callable."""
    if callable(atm):
        alt = np.arange(-500.0, 80000.0 + 1.0, 10.0)
        vals = np.array([atm(h) for h in alt], dtype=float)
        return alt, vals[:, 0], vals[:, 1], vals[:, 2], vals[:, 3]
    alt = np.asarray(atm["alt"], dtype=float)
    order = np.argsort(alt)
    get = lambda k: np.asarray(atm[k], dtype=float)[order]  # noqa: E731
    return alt[order], get("rho"), get("p"), get("T"), get("a")


def propellant_chamber_geometry(m_p, i_axial, i_transverse):
    """GenericMotor chamber (radius, height) whose solid-cylinder formulas
    I_33 = m r^2/2, I_11 = m (3 r^2 + h^2)/12 reproduce the given propellant
    inertias at full load.  Both formulas are linear in the current propellant
    mass, so the reproduction is exact at every instant (same geometry,
    falling density).  Needs i_transverse >= i_axial / 2."""
    r = np.sqrt(2.0 * i_axial / m_p)
    h2 = 12.0 * i_transverse / m_p - 3.0 * r**2
    if h2 < 0:
        raise ValueError(
            "propellant_inertia transverse < axial/2: no solid cylinder fits; "
            "RocketPy's GenericMotor cannot reproduce it"
        )
    return float(r), float(np.sqrt(h2))


def build_rocketpy_objects(spec):
    """Build (env, rocket, motor, flight_kwargs) without flying."""
    from rocketpy import Environment, Function, GenericMotor, Rocket

    elev = float(spec.get("elevation", 0.0))
    alt, rho, p, T, a = _atmosphere_tables(spec["atmosphere"])
    gravity = spec.get("gravity", _default_gravity)

    # ---------------- environment ----------------
    env = Environment(
        gravity=gravity,  # RocketPy samples it: 100 pts on [0, max_expected_height], spline
        latitude=0.0,
        longitude=0.0,
        elevation=elev,
        max_expected_height=float(min(alt.max(), 80000.0)),
    )
    env.set_atmospheric_model(
        type="custom_atmosphere",
        pressure=np.column_stack([alt, p]),
        temperature=np.column_stack([alt, T]),
        wind_u=0.0,
        wind_v=0.0,
    )
    # RocketPy derives rho = p/(R T) (R = 287.05287) and a = sqrt(1.4 R T)
    # itself; override them with the supplied tables so both simulators read
    # exactly the same linearly interpolated rho(h) and a(h).
    env.density = Function(
        np.column_stack([alt, rho]),
        "Height Above Sea Level (m)",
        "Air Density (kg/m³)",
        interpolation="linear",
        extrapolation="constant",
    )
    env.speed_of_sound = Function(
        np.column_stack([alt, a]),
        "Height Above Sea Level (m)",
        "Speed of Sound (m/s)",
        interpolation="linear",
        extrapolation="constant",
    )
    if not spec.get("earth_rotation", False):
        env.earth_rotation_vector = [0.0, 0.0, 0.0]  # no Coriolis (flat, non-rotating)

    # ---------------- motor ----------------
    thrust = np.asarray(spec["thrust"], dtype=float)
    if abs(thrust[0, 0]) > 0:
        raise ValueError("thrust curve must start at t = 0")
    m_p = float(spec["propellant_mass"])
    i_ax, i_tr = (float(v) for v in spec["propellant_inertia"])
    r_c, h_c = propellant_chamber_geometry(m_p, i_ax, i_tr)
    nozzle = float(spec["nozzle_station"])
    r_ref = float(spec["reference_radius"])
    nozzle_radius = float(spec.get("nozzle_radius", 0.5 * r_ref))

    # Motor frame: origin at the nozzle exit, axis pointing forward
    # ("nozzle_to_combustion_chamber"); the rocket frame is "nose_to_tail",
    # so motor coordinate s maps to station nozzle - s.
    motor = GenericMotor(
        thrust_source=thrust,
        burn_time=(0.0, float(thrust[-1, 0])),
        chamber_radius=r_c,
        chamber_height=h_c,
        chamber_position=nozzle - float(spec["propellant_cg_station"]),
        propellant_initial_mass=m_p,
        nozzle_radius=nozzle_radius,
        dry_mass=0.0,  # the motor case is part of spec["dry_mass"]
        center_of_dry_mass_position=nozzle - float(spec["propellant_cg_station"]),
        dry_inertia=(0.0, 0.0, 0.0),
        nozzle_position=0.0,
        interpolation_method="linear",
        coordinate_system_orientation="nozzle_to_combustion_chamber",
    )

    # ---------------- rocket ----------------
    i_xx, i_yy = (float(v) for v in spec["dry_inertia"])
    mach = np.asarray(spec["drag_mach"], dtype=float)
    cd_off = Function(
        np.column_stack([mach, np.asarray(spec["cd_power_off"], dtype=float)]),
        "Mach Number", "Cd power off", interpolation="linear", extrapolation="constant",
    )
    cd_on = Function(
        np.column_stack([mach, np.asarray(spec["cd_power_on"], dtype=float)]),
        "Mach Number", "Cd power on", interpolation="linear", extrapolation="constant",
    )
    rocket = Rocket(
        radius=r_ref,
        mass=float(spec["dry_mass"]),
        inertia=(i_yy, i_yy, i_xx),  # (I_11, I_22, I_33) about the dry CG
        power_off_drag=cd_off,
        power_on_drag=cd_on,
        center_of_mass_without_motor=float(spec["dry_cg_station"]),
        coordinate_system_orientation="nose_to_tail",
    )
    rocket.add_motor(motor, position=nozzle)
    rocket.add_nose(
        length=float(spec["nose_length"]),
        kind=spec.get("nose_kind", "von karman"),
        position=0.0,
    )
    rocket.add_trapezoidal_fins(
        n=int(spec["fin_n"]),
        root_chord=float(spec["fin_root_chord"]),
        tip_chord=float(spec["fin_tip_chord"]),
        span=float(spec["fin_span"]),
        position=float(spec["fin_le_station"]),
        sweep_length=float(spec["fin_sweep_length"]),
        cant_angle=0.0,
    )
    rocket.set_rail_buttons(
        upper_button_position=float(spec["upper_button_station"]),
        lower_button_position=float(spec["lower_button_station"]),
        angular_position=45.0,
    )

    brakes = spec.get("air_brakes")
    if brakes is not None:  # a ΔC_D = cd_max · level on π r², the level set by a law
        law, cd_max = brakes["law"], float(brakes["cd_max"])

        def controller(time, sampling_rate, state, state_history, observed, air_brakes,
                       sensors=None, environment=None):
            level = law(time, state[2] - elev, state[5], air_brakes.deployment_level)
            air_brakes.deployment_level = level
            return (time, level)

        rocket.add_air_brakes(
            drag_coefficient_curve=lambda level, mach: cd_max * level,
            controller_function=controller, sampling_rate=float(brakes["rate"]),
            clamp=True, reference_area=None, override_rocket_drag=False)

    flight_kwargs = dict(
        rail_length=float(spec["rail_length"]),
        inclination=float(spec["inclination"]),
        heading=float(spec["heading"]),
        terminate_on_apogee=True,
        max_time=float(spec.get("max_time", 600.0)),
    )
    for key in ("ode_solver", "rtol", "atol", "max_time_step", "time_overshoot"):
        if key in spec:
            flight_kwargs[key] = spec[key]
    return env, rocket, motor, flight_kwargs


def _counting_flight_class():
    from rocketpy import Flight

    class CountingFlight(Flight):
        """Flight that counts calls of the equations of motion made while
        integrating (the rail 1-DOF rhs and the 6-DOF rhs separately)."""

        def __init__(self, *args, **kwargs):
            self.n_rail_rhs = 0
            self.n_6dof_rhs = 0
            self._counting = True
            super().__init__(*args, **kwargs)
            self._counting = False

        def udot_rail1(self, t, u, post_processing=False):
            if self._counting and not post_processing:
                self.n_rail_rhs += 1
            return super().udot_rail1(t, u, post_processing)

        def u_dot_generalized(self, t, u, post_processing=False):
            if self._counting and not post_processing:
                self.n_6dof_rhs += 1
            return super().u_dot_generalized(t, u, post_processing)

    return CountingFlight


def fly_rocketpy(spec: dict) -> dict:
    """Fly the vehicle described by ``spec`` with RocketPy (6-DOF, default
    'standard' equations of motion, LSODA, rtol 1e-6) until apogee."""
    env, rocket, motor, fkw = build_rocketpy_objects(spec)
    elev = env.elevation
    CountingFlight = _counting_flight_class()

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        flight = CountingFlight(rocket=rocket, environment=env, **fkw)

    sol = np.array(flight.solution)
    t = sol[:, 0]
    z = sol[:, 3] - elev
    speed = np.sqrt(sol[:, 4] ** 2 + sol[:, 5] ** 2 + sol[:, 6] ** 2)
    nfev_solver = int(sum(
        fe for fe, nxt in zip(flight.function_evaluations, flight.function_evaluations[1:] + [0],
                              strict=True)
        if nxt <= fe
    ))  # last (cumulative) nfev of each phase
    return {
        "apogee_m": float(flight.apogee - elev),
        "t_apogee_s": float(flight.apogee_time),
        "max_speed_mps": float(flight.max_speed),
        "max_speed_time_s": float(flight.max_speed_time),
        "rail_exit_speed_mps": float(flight.out_of_rail_velocity),
        "rail_exit_time_s": float(flight.out_of_rail_time),
        "burnout_time_s": float(motor.burn_out_time),
        "max_mach": float(flight.max_mach_number),
        "t": t,
        "z": z,
        "speed": speed,
        "n_rhs": int(flight.n_rail_rhs + flight.n_6dof_rhs),
        "n_rhs_rail": int(flight.n_rail_rhs),
        "n_rhs_6dof": int(flight.n_6dof_rhs),
        "n_rhs_solver_nfev": nfev_solver,
        "n_steps": int(len(t) - 1),
        "effective_rail_length_m": float(flight.effective_1rl),
        "flight": flight,
    }
