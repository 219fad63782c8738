"""The unrestrained flexible body (DESIGN §6): rigid and linear fields from node geometry,
inertia terms from M, shape selection and reduction, and the reduced `FlexibleBody`."""

from ..lazy import attach

__getattr__, __dir__, __all__ = attach(__name__, {
    "body": ("FlexibleBody", "SPIN_PAIRS"),
    "fields": ("cross_operators", "linear_fields", "rotation_field", "translation_field",
        "triplet_index"),
    "inertia": ("InertiaTerms", "inertia_terms", "is_solid_model"),
    "motion": ("initial_state", "invariants", "make_rhs", "state_slices"),
    "reduce": ("DEFAULT_DAMPING", "FIN_KIND", "FREE_FREE_SEARCH", "body_from_shapes",
        "reduce_model", "reduction_shapes", "rigid_body", "shape_matrix"),
    "static": ("REFINE_RTOL", "REFINE_STEPS", "static_deflection", "support_dofs"),
    "stiffening": ("centrifugal_field", "default_thrust_node", "reduced_geometric_stiffness"),
})
