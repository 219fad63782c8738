"""flexrocket: flight and aeroelastic stability of flexible rockets.

Data flow (DESIGN §2): geometry → fem (FEModel) → flexbody → aero/vehicle → dynamics/stability.
SI units everywhere inside the package. The entry points are here (imported on first use,
`lazy`); each subpackage offers its own public names the same way.

>>> import flexrocket
>>> case = flexrocket.load_case("examples/sounding_rocket.toml")
>>> case.vehicle.name, round(case.vehicle.length, 3)
('flexrocket-demo-sounding-rocket', 3.0)
"""

from .lazy import attach

__version__ = "0.1.0"

__getattr__, __dir__, _names = attach(__name__, {
    "case": ("Case", "load_case", "load_model"),
    "geometry": ("Vehicle",),
    "casefile.vehicle": ("load_vehicle",),
    "errors": ("ConfigError", "FlexrocketError", "ModelError", "ParameterError", "RunError"),
    "fem.io": ("read_model", "write_model"),
    "fem.model": ("FEModel",),
    "flexbody.body": ("FlexibleBody",),
    "flexbody.reduce": ("reduce_model",),
    "aero.estimator": ("estimate",),
})
__all__ = ["__version__", *_names]
