"""flexrocket: flight and aeroelastic stability of flexible rockets.

Data flow (DESIGN §2): geometry → fem (FEModel) → flexbody → aero/vehicle → dynamics/stability.
SI units everywhere inside the package.
"""

__version__ = "0.1.0"


def load_case(path):
    """The `case.Case` of a case file (vehicle TOML with its flight tables): the Python API's
    entry point, the one the CLI uses."""
    from .case import load_case as _load_case

    return _load_case(path)


__all__ = ["__version__", "load_case"]
