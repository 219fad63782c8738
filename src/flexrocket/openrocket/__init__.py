"""OpenRocket designs: `reader` (the ``.ork`` XML into components, motors and stored
simulations), `mass` (the components' masses and CGs by OpenRocket's idealizations),
`storedsim` (a stored simulation's thrust curve, drag table and launch conditions), `convert`
(a flexrocket case, with what was approximated listed)."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "columns": ("COLUMN_NAMES", "MOTOR_OR_PROPELLANT_MASS", "canonical_names"),
    "convert": ("CONVERTER_VERSION", "Conversion", "DEFAULT_ELASTIC", "ELASTIC_BY_NAME",
        "FINISH_ROUGHNESS", "MIN_DENSITY", "NOSE_SHAPES", "design_to_case", "import_ork",
        "protuberances", "refuse_unsupported"),
    "mass": ("ComponentMass", "RELATIVE_VOLUME", "component_masses", "fillet_area", "fin_planform",
        "shape_radius", "structure_mass", "tube_fin_radii"),
    "reader": ("ASSEMBLY_KINDS", "AutoValue", "BODY_KINDS", "DEFAULT_RADIUS", "FIN_KINDS",
        "INNER_KINDS", "Material", "MotorChoice", "MotorConfiguration", "OrkComponent", "OrkDesign",
        "OrkError", "SUPPORTED", "StoredSimulation", "is_auto", "read_ork"),
    "recovery": ("PARACHUTE_DEFAULT_CD", "RecoveryDevice", "STREAMER_MAX_CD", "recovery_devices"),
    "selection": ("FlightSelection", "select_flight"),
    "storedsim": ("DragTable", "descent_drift_direction", "drag_table", "liftoff_mass_cg",
        "motor_masses", "thrust_curve"),
})
