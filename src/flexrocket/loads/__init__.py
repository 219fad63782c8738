"""Structural loads of the flexible flight: internal loads at body stations by force
summation (`summation`, from the FE mass matrix, the nodes and the flight's motion), the cuts
they are taken at (`cuts`), and the flight's loads with their envelopes (`flight`)."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "allowables": ("MAX_RADIUS_TO_THICKNESS", "axial_buckling_stress", "knockdown_factor",
        "section_allowable", "section_allowables"),
    "body": ("BodyLoadPatterns", "BodyStations", "MIN_CENTROID_GAP", "SpreadBodyLoad",
        "drag_shares", "spread_body_load"),
    "cuts": ("axis_centres", "node_weights", "point_load_operator", "point_load_resultants",
        "point_load_rows", "station_weights", "summation_operator", "tributary"),
    "flight": ("DEFAULT_EVEN_CUTS", "FIN_ROOT_NAMES", "FlightLoads", "LoadsSetup",
        "default_stations", "flight_loads", "rail_reactions"),
    "summation": ("CutLoads", "LOAD_NAMES", "internal_loads", "loads_table", "mass_fields",
        "mode_displacement"),
})
