"""Control: linear plants with sensors and actuators on the structure (`plant`, `plants`,
`export`), and controllers flying the flexible vehicle — sensor and actuator models
(`sensors`, `actuators`), discrete controllers (`controllers`), the flown loop (`closedloop`,
`flown`), its linear sampled-data model (`loop`) and the control–structure interaction study
(`csi`)."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "actuators": ("ActuatorChannel", "ActuatorModel", "ActuatorSpec", "channel_bounds"),
    "closedloop": ("ControlLoop", "ControlRecord", "controlled_system"),
    "controllers": ("ApogeeController", "Biquad", "CallableController", "LinearController",
        "PIDController", "PIDLoop", "PIDLoopState", "StateFeedback", "bilinear_biquad",
        "from_statespace", "lowpass", "lqr_controller", "lqr_gain", "notch"),
    "csi": ("CONFIGS", "CSIConfig", "CSIStudy", "csi_study", "rate_loop"),
    "export": ("FORMATS", "plant_arrays", "to_control", "to_dataset", "write_plant"),
    "flown": ("BUILT_IN", "controlled_simulator", "make_controller"),
    "loop": ("DiscreteSystem", "actuator_system", "closed_loop", "closed_loop_poles",
        "controller_system", "loop_gain", "pid_system", "sample_plant"),
    "plant": ("Plant", "build_plant", "deflect_fins", "flight_point", "held_system",
        "in_vacuo_modes", "powered_trim", "read_outputs", "with_inputs"),
    "plants": ("DEFAULT_OUTPUTS", "ascent_state", "nozzle_node", "plant_at",
        "plants_along_ascent"),
    "readout": ("READING_SIZE", "structure_reading"),
    "sensors": ("SensorChannels", "SensorModel", "SensorSpec", "allan_deviation",
        "allan_model", "state_sensors"),
    "signals": ("INPUT_KINDS", "OUTPUT_KINDS", "Signal", "check_location", "check_spec",
        "parse_inputs", "parse_outputs", "resolve_location"),
})
