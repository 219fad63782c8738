"""Fin flutter: the NACA TN 4197 estimate and a modal p–k analysis of the FE fin.

`tn4197` (Martin's boundary), `strips` (a lifting surface as chordwise strips carrying modes),
`unsteady` (Theodorsen strip theory and piston theory generalized forces), `pk` (the p–k
solution, flutter and divergence), `finmodel` (a root-clamped FE fin as a flutter model),
`analysis` (at an altitude, along a flight, over fin thickness).
"""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "analysis": ("FinFlutter", "FlightMargins", "METHODS", "MatchedFlow", "TRANSONIC",
        "TRANSONIC_MODELS", "flutter_at_altitude", "margins_along_flight", "matched_flow",
        "required_thickness", "speed_grid", "thickness_grid"),
    "finmodel": ("CHORD_FIT_DEGREE", "FinFlutterModel", "STRUCTURAL_DAMPING", "fin_flutter_model",
        "fin_frame", "fin_groups_of_sets", "normal_displacement", "planform_displacement",
        "tn4197_fin_model"),
    "pk": ("FlutterPoint", "FlutterSweep", "ModalStructure", "pk_sweep"),
    "strips": ("LiftingStrips", "chord_points", "rigid_strips"),
    "study": ("FlutterOptions", "ThicknessStudy", "fin_models", "flight_margins", "flutter_of_case",
        "governing_minimum", "minimum_text", "thickness_study"),
    "tn4197": ("EPSILON", "FinPlanform", "GAMMA_AIR", "K_TN4197", "VARIANTS", "flutter_parameter",
        "tn4197_flutter_q", "tn4197_flutter_speed"),
    "unsteady": ("PISTON_FORMS", "PistonStrips", "TheodorsenStrips", "theodorsen"),
})
