"""Exceptions flexrocket raises on purpose. Bad input (every error but `RunError`) names the
file, field or node at fault; the CLI exits with 2 for it, with 1 for a `RunError`."""


class FlexrocketError(Exception):
    """Base class of every error flexrocket raises on purpose."""


class ConfigError(FlexrocketError, ValueError):
    """A configuration value is missing, of the wrong kind, or out of range."""


class ParameterError(ConfigError):
    """A bad value of a named parameter of a library call. ``parameter`` is its name and
    ``detail`` what is wrong, so that a face can say it in its own words (the CLI names the
    option the value came from)."""

    def __init__(self, parameter: str, detail: str):
        self.parameter = parameter
        self.detail = detail
        super().__init__(f"{parameter}: {detail}")


class ModelError(FlexrocketError, ValueError):
    """A finite-element model fails a construction check (sizes, symmetry, mass, rigid modes)."""


class RunError(FlexrocketError):
    """A run that could not finish on valid input (an integration that cannot go on)."""


__all__ = ["ConfigError", "FlexrocketError", "ModelError", "ParameterError", "RunError"]
