"""Detailed finite-element model: element matrices, mesher, FEModel and modal analysis."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "io": ("read_model", "write_model"),
    "assembly": ("assemble", "rotate_element_matrices"),
    "beam": ("BeamSection", "beam_frame", "beam_matrices", "cowper_kappa_hollow_circle",
        "hollow_circular_section"),
    "fin_mesh": ("CORNER_DEG", "PlanformMesh", "ROOT_TOL", "element_size",
        "structured_planform_mesh", "unstructured_planform_mesh"),
    "identify": ("DEGENERATE_RTOL", "SPURIOUS_DRILLING_SHARE", "align_degenerate", "body_axis",
        "drilling_share", "identify_modes"),
    "linsolve": ("Factorization", "LARGE_DOF", "PARDISO_FROM", "SOLVERS", "amg_preconditioner",
        "available_bytes", "check_memory", "factor_bytes_estimate", "factorize", "fits_in_memory",
        "have_pardiso", "have_pyamg", "requested_solver", "resolve_solver"),
    "masses": ("point_mass_matrix", "with_added_mass"),
    "mesher": ("FinMesh", "MIN_TIP_CHORD", "mesh_beam_line", "mesh_vehicle", "offset_mass_block",
        "planform_mesh"),
    "modal": ("DENSE_LIMIT", "LOBPCG_MAXITER", "LOBPCG_RTOL", "ModalResult", "PROGRESS_FROM",
        "ZERO_RTOL", "amg_shifted", "clamped_modes", "fin_root_clamped_modes", "fin_root_dofs",
        "free_free_modes", "free_free_path", "is_dense", "iterative_eigen", "known_free_free",
        "shift_and_factor", "shifted_factorization", "shifted_preconditioner", "solve_eigen",
        "zero_energy_threshold"),
    "model": ("COMPONENT_NAMES", "CONDENSE_LIMIT", "FEModel", "MassProperties",
        "RIGID_MOTION_NAMES", "RIGID_RESIDUAL_RTOL", "SYMMETRY_RTOL", "ThicknessPart",
        "ThicknessSplit", "condense_massless", "dof_label", "rigid_body_fields", "rigid_residual",
        "symmetric_by_construction"),
    "shell": ("DEFAULT_DRILL_FACTOR", "DRILL_FREQUENCY_RATIO", "ShellMatrices", "local_frame",
        "shell_matrices"),
    "stress_stiffness": ("BeamElements", "ElementData", "ShellElements", "geometric_stiffness"),
})
