"""The switch of the compiled paths (numba, the ``fast`` extra), shared by every layer:
``FLEXROCKET_NO_JIT`` set to anything but empty, ``0``, ``false`` or ``no`` asks for the
NumPy paths."""

from __future__ import annotations

from collections.abc import Mapping


def jit_disabled(environ: Mapping[str, str]) -> bool:
    """Whether ``FLEXROCKET_NO_JIT`` in ``environ`` asks for the NumPy paths."""
    return environ.get("FLEXROCKET_NO_JIT", "").strip().lower() not in ("", "0", "false", "no")
