"""A package's public names, imported on first use (the lazy loading of Scientific Python's
SPEC 1, as scikit-image and NetworkX do it).

Each subpackage's ``__init__`` names, per submodule, the public names it offers; `attach` turns
that table into the package's ``__getattr__``, ``__dir__`` and ``__all__``. ``import
flexrocket.aero`` then costs nothing, ``from flexrocket.aero import estimate`` imports only
`aero.estimator`, and the imports between modules still follow the data flow (the package
``__init__`` imports none of them). A submodule is reachable as an attribute too
(``flexrocket.aero.estimator``). `tests/test_api.py` checks every table against its modules'
``__all__``.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping


def attach(package: str, exports: Mapping[str, tuple[str, ...]]
           ) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """(``__getattr__``, ``__dir__``, ``__all__``) of ``package`` (its ``__name__``) whose
    public names live in its submodules: ``exports`` maps a submodule's name (relative) to
    the names it offers.

    Parameters
    ----------
    package : str
        The package's ``__name__`` (``"flexrocket.aero"``).
    exports : mapping of str to tuple of str
        Submodule name relative to the package (``"estimator"``, ``"fem.io"``) → the public
        names it offers.

    Returns
    -------
    __getattr__ : callable
        ``name → object``: imports the name's submodule on first use and sets the name on the
        package; an unlisted name is tried as a submodule, else AttributeError.
    __dir__ : callable
        ``() → list of str``: the exported names and the package's own attributes, sorted.
    __all__ : list of str
        The exported names, sorted.

    Raises
    ------
    ValueError
        If two submodules export the same name.
    """
    where: dict[str, str] = {}
    for module, names in exports.items():
        for name in names:
            if name in where:
                raise ValueError(f"{package}: {name!r} is exported by both {where[name]!r} "
                                 f"and {module!r}")
            where[name] = module

    def __getattr__(name: str) -> object:
        module = where.get(name)
        if module is None:
            try:
                return importlib.import_module(f"{package}.{name}")
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)  # found once: a plain attribute next time
        return value

    def __dir__() -> list[str]:
        return sorted(set(where) | set(vars(sys.modules[package])))

    return __getattr__, __dir__, sorted(where)


__all__ = ["attach"]
