"""The case file: its vehicle tables (`vehicle`), its flight tables (`flight`: `[motor]`,
`[launch]`, `[aero]`, `[wind]`, `[drop]`, `[flight]`, `[sweep]`, `[[recovery]]`, `[weather]`,
`[loads]`, …) as typed specs, and the writer (`writer`). The keys, kinds, units and defaults
are documented in `schema` (the source of `docs/case-file.md`)."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "control": ("ACTUATOR_KEYS", "APOGEE_KEYS", "CONTROL_KEYS", "ControlSpec", "LOOP_KEYS",
        "SENSOR_KEYS", "parse_actuators", "parse_control", "parse_sensors"),
    "fe_model": ("FE_MODEL_KEYS", "fe_model_config"),
    "flight": ("AERO_KEYS", "AeroSpec", "CASE_TABLES", "CaseSpec", "DEFAULT_SHAPES", "DROP_KEYS",
        "DropSpec", "FLIGHT_KEYS", "FlightSpec", "GUST_KEYS", "LAUNCH_KEYS", "MOTOR_KEYS",
        "MotorSpec", "PROTUBERANCE_KEYS", "RECOVERY_KEYS", "SWEEP_KEYS", "SweepDefaults",
        "TURBULENCE_KEYS", "WEATHER_KEYS", "WIND_KEYS", "case_spec", "cylinder_inertia",
        "load_case_spec", "parse_aero", "parse_drop", "parse_flight", "parse_gust", "parse_launch",
        "parse_loads", "parse_motor", "parse_recovery", "parse_sweep", "parse_weather",
        "parse_wind", "unknown_table"),
    "vehicle": ("VEHICLE_KEYS", "VEHICLE_TABLES", "VehicleTable", "as_list", "is_table_like",
        "load_vehicle", "parse_boattail", "parse_body", "parse_fins", "parse_mesh", "parse_nose",
        "parse_point_mass", "vehicle_from_dict"),
    "writer": ("dumps_toml", "save_vehicle", "vehicle_to_dict"),
})
