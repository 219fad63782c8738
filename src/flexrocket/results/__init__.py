"""Results: datasets and their I/O, plots, reports."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "aeroplot": ("plot_aero",),
    "controlflightplot": ("plot_control_flight", "plot_csi_study"),
    "controlplot": ("plot_bode",),
    "dispersionplot": ("plot_dispersion",),
    "flight": ("Flight", "flight_result", "flight_summary", "summary_text"),
    "flightplot": ("plot_flight",),
    "flutterdata": ("flutter_dataset",),
    "flutterplot": ("plot_margins", "plot_thickness", "plot_vg"),
    "html": ("build_html", "markdown_to_html"),
    "loadsplot": ("plot_loads",),
    "modeplot": ("node_displacements", "plot_modes"),
    "modes": ("modes_dataset", "write_modes"),
    "report": ("demo_report",),
    "sweepplot": ("plot_sweep",),
    "vtk": ("VtkMesh", "vtk_mesh", "write_flight_series", "write_modes_vtu"),
})
