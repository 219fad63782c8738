"""Aerodynamics: atmosphere, coefficient tables and their sources, components and key nodes.

`aero` knows nothing of `fem`: it works on velocities, frames and tables.
"""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "atmosphere": ("AltitudeOutOfRangeError", "AtmosphereState", "StandardAtmosphere1976",
        "gravity", "standard_atmosphere"),
    "carryover": ("Carryover", "supersonic_carryover"),
    "components": ("AeroComponent", "ComponentSet", "NonlinearBody", "fin_normal",
        "fin_span_direction"),
    "csv_table": ("COLUMN_ALIASES", "read_csv_table", "write_csv_table"),
    "datcom": ("DB1_NAMES", "DEG", "DYNAMIC_NAMES", "DatcomCase", "DatcomOutput", "DatcomReference",
        "LENGTH_TO_M", "SB1_NAMES", "STATIC_DERIVATIVES", "UNIT_WORDS", "column_name",
        "datcom_float", "listing_lines", "read_for006"),
    "datcom_convert": ("to_aero_table", "vehicle_from_case"),
    "datcom_files": ("case_from_for004", "read_for004", "read_for042"),
    "drag": ("base_drag_coefficient", "cone_pressure_drag", "nose_pressure_drag",
        "rounded_leading_edge_drag", "skin_friction_coefficient", "stagnation_drag_coefficient"),
    "estimator": ("BODY_LIFT_K", "EstimatedAero", "FIN_PROFILES", "FinGeometry", "MACH_BLEND",
        "NoseProperties", "body_carryover", "estimate", "fin_cn_alpha", "fin_cp_fraction",
        "fin_geometry", "fin_interference_factor", "nose_properties"),
    "interference": ("K_body_wing", "K_wing_body", "deflection_ratio", "k_body_wing", "k_wing_body",
        "tau_of"),
    "protuberance": ("KINDS", "Protuberance", "STALL", "protuberance_drag", "tube_fin_lift",
        "tube_fin_moment2"),
    "summary": ("AeroSet", "DEFAULT_MACH", "aero_set_from_datcom", "aero_summary", "aero_tables",
        "format_summary"),
    "table": ("AeroTable", "OutOfRangeError"),
})
