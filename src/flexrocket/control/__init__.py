"""Control-design plants: linear state-space models with sensors and actuators on the structure."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "export": ("FORMATS", "plant_arrays", "to_control", "to_dataset", "write_plant"),
    "plant": ("Plant", "build_plant", "deflect_fins", "flight_point", "held_system",
        "in_vacuo_modes", "powered_trim", "read_outputs", "with_inputs"),
    "plants": ("DEFAULT_OUTPUTS", "ascent_state", "plant_at", "plants_along_ascent"),
    "signals": ("INPUT_KINDS", "OUTPUT_KINDS", "Signal", "check_location", "check_spec",
        "parse_inputs", "parse_outputs", "resolve_location"),
})
