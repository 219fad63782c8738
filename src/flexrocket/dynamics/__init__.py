"""Flight dynamics of the flexible rocket (DESIGN §8): state layout, atmosphere and wind on
the flight path, equations of motion with thrust, gravity and component aerodynamics, the
exponential integrator, events and scenarios (ascent, drop test, custom)."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "environment": ("AtmosphereTable", "standard_atmosphere_table"),
    "equations": ("ELASTIC_START", "FREE", "FlightSystem", "HOLD", "LoadSchedule", "OMEGA_START",
        "PHASES", "POSITION_START", "QUATERNION_START", "RAIL", "Rail", "StateLayout", "Thrust",
        "VELOCITY_START", "cg_position", "generalized_loads", "rail_acceleration", "rhs",
        "thrust_line"),
    "etd": ("LinearPart", "MAX_COND", "dense_output", "dense_rates", "etd4_step", "phi_functions"),
    "integrate": ("Event", "IntegrationError", "NumpyStepper", "SegmentResult", "Settings", "Stats",
        "difference_linearizer", "elastic_jacobian", "first_step", "integrate_segment",
        "linear_part"),
    "jacobian": ("rows_from_loads", "structural_loads_jacobian"),
    "massmodel": ("MASS_FIELDS", "VariableMassBody"),
    "recovery": ("Descent", "RecoveryDevice", "descend"),
    "scenarios": ("DropSettling", "Launch", "ascent", "attitude_from_axes", "custom", "drop",
        "drop_settling", "quasi_static_q", "rail_for"),
    "simulator": ("FlightRun", "Sampler", "Segment", "Simulator", "SolverOptions"),
    "tables": ("UniformTable", "hermite"),
    "weather": ("Sounding", "geometric_height", "read_era5", "read_sounding_csv", "read_wyoming"),
    "wind": ("DrydenTurbulence", "Gust", "WindModel", "WindProfile", "from_direction"),
})
