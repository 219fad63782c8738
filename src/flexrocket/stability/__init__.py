"""Aeroelastic stability (DESIGN §9): trim, linearization, eigen-analysis with mode
identification, the planar low-detail model, and sweeps over fin thickness × Mach."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "analysis": ("MODELS", "StabilityResult", "stability_at"),
    "fincalibration": ("FinCalibration", "N_CHORD", "N_MODES", "calibrated_plate",
        "fin_calibration", "fin_modes", "planar_plate"),
    "linear": ("Linearization", "NEUTRAL_TOL", "analyse", "angle_of_attack", "jacobian",
        "state_map"),
    "planar": ("DOFS", "FinPlate", "PLANAR_FINS", "PlanarAero", "PlanarModel", "fin_plate",
        "planar_aero", "planar_fin_kind", "planar_model", "planar_modes", "planar_sigma"),
    "sweep": ("MACH_WINDOW", "ROOT_RTOL", "ROOT_XTOL", "SweepResult", "SweepSpec", "modes_at",
        "neutral_thickness", "point", "row_task", "run_sweep", "sigma_at", "sweep_context",
        "write_sweep"),
    "thickness": ("BASES", "FreshReductions", "ThicknessBasis", "thickness_basis"),
    "timedomain": ("frozen_atmosphere", "gust_response_check", "matrix_pencil",
        "time_domain_check"),
    "trim": ("Trim", "axial_area", "axial_force", "mach_range", "steady_trim", "terminal_altitude",
        "terminal_mach", "terminal_speed", "terminal_trim"),
})
