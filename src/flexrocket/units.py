"""Quantities with units, parsed once at the configuration edge.

Inside flexrocket every number is SI (m, kg, s, rad, Pa, N, ...). A configuration value may be a
plain number, taken as already SI, or a string such as ``"3 mm"``, ``"70 GPa"``,
``"2700 kg/m^3"``, ``"0.02 kg*m^2"``, ``"12 deg"``. :func:`parse_quantity` converts it to an SI
float after checking its dimensions against the expected *kind*.

The dimensional analysis is a small engine over exponent tuples ``(m, kg, s, rad)``. The radian
is carried as a fourth, pseudo base dimension so that an angle is not silently accepted where a
plain number is expected (and vice versa), but an angle given as a bare number is radians.

Unit grammar (whitespace is optional)::

    quantity := number [unit-expression]
    expr     := term { ("*" | "·" | "/" | whitespace) term }
    term     := atom [ ("^" | "**") exponent ]        # also the superscripts ² and ³
    atom     := unit-name | "(" expr ")"

``/`` applies to the next term only (``kg/m/s`` is kg·m⁻¹·s⁻¹; write ``kg/(m*s^2)`` for a
grouped denominator). SI prefixes (``G``, ``M``, ``k``, ``c``, ``m``, ``u``/``µ``, ``n``, ...)
apply to the SI units m, g, s, N, Pa, rad and Hz; customary units (in, ft, lb, lbf, psi, deg, ...)
take no prefix.
"""

from __future__ import annotations

import math
import re
from fractions import Fraction

import numpy as np

from .errors import ConfigError

__all__ = ["KINDS", "Dims", "parse_dimensions", "parse_integer", "parse_quantity", "parse_unit"]

Dims = tuple[int | float, int | float, int | float, int | float]
"""Exponents of (metre, kilogram, second, radian)."""

_NONE: Dims = (0, 0, 0, 0)
_LENGTH: Dims = (1, 0, 0, 0)
_MASS: Dims = (0, 1, 0, 0)
_TIME: Dims = (0, 0, 1, 0)
_ANGLE: Dims = (0, 0, 0, 1)
_FORCE: Dims = (1, 1, -2, 0)
_PRESSURE: Dims = (-1, 1, -2, 0)

# kind -> (accepted dimensions, example shown in error messages, noun used in messages)
KINDS: dict[str, tuple[tuple[Dims, ...], str, str]] = {
    "length": ((_LENGTH,), "3 mm", "a length"),
    "mass": ((_MASS,), "6 kg", "a mass"),
    "angle": ((_ANGLE, _NONE), "12 deg", "an angle"),
    "pressure": ((_PRESSURE,), "70 GPa", "a pressure or modulus"),
    "modulus": ((_PRESSURE,), "70 GPa", "a modulus"),
    "stress": ((_PRESSURE,), "270 MPa", "a stress"),
    "density": (((-3, 1, 0, 0),), "2700 kg/m^3", "a density"),
    "inertia": (((2, 1, 0, 0),), "0.02 kg*m^2", "a moment of inertia"),
    "dimensionless": ((_NONE,), "0.33", "a dimensionless number"),
    "time": ((_TIME,), "2 s", "a time"),
    "force": ((_FORCE,), "100 N", "a force"),
    "area": (((2, 0, 0, 0),), "0.01 m^2", "an area"),
    "volume": (((3, 0, 0, 0),), "2 L", "a volume"),
    "velocity": (((1, 0, -1, 0),), "300 m/s", "a velocity"),
    "acceleration": (((1, 0, -2, 0),), "9.81 m/s^2", "an acceleration"),
    "angular_rate": (((0, 0, -1, 1),), "10 deg/s", "an angular rate"),
    "frequency": (((0, 0, -1, 0),), "20 Hz", "a frequency"),
}

# Names of well-known dimensions, to say what a rejected value actually was.
_DIM_NAMES: dict[Dims, str] = {
    _NONE: "a dimensionless number",
    _LENGTH: "a length",
    _MASS: "a mass",
    _TIME: "a time",
    _ANGLE: "an angle",
    _FORCE: "a force",
    _PRESSURE: "a pressure",
    (-3, 1, 0, 0): "a density",
    (2, 1, 0, 0): "a moment of inertia",
    (2, 0, 0, 0): "an area",
    (3, 0, 0, 0): "a volume",
    (1, 0, -1, 0): "a velocity",
    (1, 0, -2, 0): "an acceleration",
    (0, 0, -1, 1): "an angular rate",
    (0, 0, -1, 0): "a frequency",
    (2, 1, -2, 0): "an energy or torque",
    (-2, 1, 0, 0): "a mass per area",
    (-1, 1, 0, 0): "a mass per length",
}

# Factors are exact fractions where the definition is exact (all but the degree), so that the
# conversion is rounded once, at the end: "1.5 in" is exactly the float nearest 0.0381 m.
_Factor = Fraction | float

# SI units that take a prefix: name -> (factor to SI, dims)
_PREFIXABLE: dict[str, tuple[_Factor, Dims]] = {
    "m": (Fraction(1), _LENGTH),
    "g": (Fraction(1, 1000), _MASS),
    "s": (Fraction(1), _TIME),
    "N": (Fraction(1), _FORCE),
    "Pa": (Fraction(1), _PRESSURE),
    "rad": (Fraction(1), _ANGLE),
    "Hz": (Fraction(1), (0, 0, -1, 0)),
    "L": (Fraction(1, 1000), (3, 0, 0, 0)),
}

# Units without prefixes. Exact factors: international inch/foot/pound (1959 agreement),
# standard gravity 9.80665 m/s² for lbf, psi = lbf/in².
_IN = Fraction("0.0254")
_LB = Fraction("0.45359237")
_LBF = _LB * Fraction("9.80665")
_PSI = _LBF / _IN**2
_PLAIN: dict[str, tuple[_Factor, Dims]] = {
    "deg": (math.pi / 180.0, _ANGLE),
    "°": (math.pi / 180.0, _ANGLE),
    "in": (_IN, _LENGTH),
    "ft": (12 * _IN, _LENGTH),
    "lb": (_LB, _MASS),
    "lbm": (_LB, _MASS),
    "oz": (_LB / 16, _MASS),
    "lbf": (_LBF, _FORCE),
    "kgf": (Fraction("9.80665"), _FORCE),
    "psi": (_PSI, _PRESSURE),
    "ksi": (1000 * _PSI, _PRESSURE),
    "Msi": (10**6 * _PSI, _PRESSURE),
    "bar": (Fraction(10**5), _PRESSURE),
    "atm": (Fraction(101325), _PRESSURE),
    "min": (Fraction(60), _TIME),
    "h": (Fraction(3600), _TIME),
    "%": (Fraction(1, 100), _NONE),
}

_PREFIXES: dict[str, Fraction] = {
    p: Fraction(10) ** n
    for p, n in {
        "Y": 24, "Z": 21, "E": 18, "P": 15, "T": 12, "G": 9, "M": 6, "k": 3, "h": 2, "da": 1,
        "d": -1, "c": -2, "m": -3, "u": -6, "µ": -6, "μ": -6, "n": -9, "p": -12, "f": -15,
        "a": -18,
    }.items()
}  # fmt: skip

_NUMBER_RE = re.compile(r"\s*([+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?)")
_TOKEN_RE = re.compile(
    r"\s*(?:(?P<num>[+-]?\d+(?:\.\d+)?)|(?P<name>[A-Za-z°%µμ]+)|(?P<op>\*\*|\^|\*|·|⋅|/|\(|\)))"
)
# Replaced in this order (the negative powers before the bare superscripts).
_SUPERSCRIPTS = {"⁻¹": "^-1", "⁻²": "^-2", "⁻³": "^-3", "²": "^2", "³": "^3", "−": "-"}


class _UnitSyntaxError(Exception):
    pass


def _lookup(name: str) -> tuple[_Factor, Dims]:
    if name in _PLAIN:
        return _PLAIN[name]
    if name in _PREFIXABLE:
        return _PREFIXABLE[name]
    for plen in (2, 1):
        prefix, rest = name[:plen], name[plen:]
        if prefix in _PREFIXES and rest in _PREFIXABLE:
            factor, dims = _PREFIXABLE[rest]
            return _PREFIXES[prefix] * factor, dims
    raise _UnitSyntaxError(f"unknown unit {name!r}")


def _tokenize(text: str) -> list[tuple[str, str]]:
    for sup, rep in _SUPERSCRIPTS.items():
        text = text.replace(sup, rep)
    tokens: list[tuple[str, str]] = []
    pos = 0
    text = text.rstrip()
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        if m is None or m.end() == pos:
            raise _UnitSyntaxError(f"unexpected character {text[pos:].strip()[:1]!r}")
        kind = m.lastgroup
        assert kind is not None
        tokens.append((kind, m.group(kind)))
        pos = m.end()
    return tokens


class _Parser:
    def __init__(self, tokens: list[tuple[str, str]]):
        self.tokens = tokens
        self.i = 0

    def peek(self) -> tuple[str, str] | None:
        return self.tokens[self.i] if self.i < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        tok = self.peek()
        if tok is None:
            raise _UnitSyntaxError("unit expression ends unexpectedly")
        self.i += 1
        return tok

    def expr(self) -> tuple[_Factor, list[float]]:
        factor, dims = self.term()
        while True:
            tok = self.peek()
            if tok is None or tok == ("op", ")"):
                return factor, dims
            if tok[0] == "op" and tok[1] in ("*", "·", "⋅", "/"):
                self.take()
                sign = -1.0 if tok[1] == "/" else 1.0
            elif tok[0] == "name" or tok == ("op", "("):
                sign = 1.0  # implicit multiplication: "kg m^2"
            else:
                raise _UnitSyntaxError(f"unexpected {tok[1]!r}")
            f2, d2 = self.term()
            factor = factor * f2 if sign > 0 else factor / f2
            dims = [a + sign * b for a, b in zip(dims, d2, strict=True)]

    def term(self) -> tuple[_Factor, list[float]]:
        tok = self.take()
        if tok[0] == "name":
            factor, dims0 = _lookup(tok[1])
            dims = [float(d) for d in dims0]
        elif tok == ("op", "("):
            factor, dims = self.expr()
            if self.peek() != ("op", ")"):
                raise _UnitSyntaxError("missing ')'")
            self.take()
        else:
            raise _UnitSyntaxError(f"expected a unit name, got {tok[1]!r}")
        nxt = self.peek()
        if nxt is not None and nxt[0] == "op" and nxt[1] in ("^", "**"):
            self.take()
            tok = self.take()
            if tok == ("op", "("):
                tok = self.take()
                if self.take() != ("op", ")"):
                    raise _UnitSyntaxError("missing ')' after exponent")
            if tok[0] != "num":
                raise _UnitSyntaxError(f"expected an exponent, got {tok[1]!r}")
            p = float(tok[1])
            if abs(p) > 12:
                raise _UnitSyntaxError(f"exponent {tok[1]} is out of range")
            if p.is_integer() and isinstance(factor, Fraction):
                factor = factor ** int(p)
            else:
                factor = float(factor) ** p
            dims = [d * p for d in dims]
        return factor, dims


def _clean_dims(dims: list[float]) -> Dims:
    out = []
    for d in dims:
        r = round(d)
        out.append(int(r) if abs(d - r) < 1e-12 else d)
    return tuple(out)  # type: ignore[return-value]


def _parse_unit_exact(text: str) -> tuple[_Factor, Dims]:
    try:
        tokens = _tokenize(text)
        if not tokens:
            return Fraction(1), _NONE
        parser = _Parser(tokens)
        factor, dims = parser.expr()
        if parser.peek() is not None:
            raise _UnitSyntaxError(f"unexpected {parser.peek()[1]!r}")  # type: ignore[index]
    except _UnitSyntaxError as exc:
        raise ValueError(str(exc)) from None
    return factor, _clean_dims(dims)


def parse_unit(text: str) -> tuple[float, Dims]:
    """Return ``(factor to SI, dims)`` of a unit expression such as ``"kg/m^3"``.

    An empty expression is dimensionless with factor 1. Raises ``ValueError`` on a syntax error
    or an unknown unit name.

    Parameters
    ----------
    text : str
        The unit expression (module docstring's grammar), without a number.

    Returns
    -------
    factor : float
        The SI value of one of the unit (``"mm"`` → 0.001).
    dims : Dims
        Its exponents of (m, kg, s, rad); ints where integral, else floats.
    """
    factor, dims = _parse_unit_exact(text)
    return float(factor), dims


def parse_dimensions(value: str) -> tuple[float, Dims, bool]:
    """Split a quantity string ``"<number> <unit>"`` into its SI value, dims and whether a unit
    was given at all.

    Parameters
    ----------
    value : str
        A number, optionally followed by a unit expression (``"3 mm"``, ``"12deg"``, ``"0.5"``).

    Returns
    -------
    si : float
        The value in SI units (``inf`` when it overflows).
    dims : Dims
        The unit's exponents of (m, kg, s, rad); all zero without a unit.
    has_unit : bool
        Whether anything but blanks follows the number.

    Raises
    ------
    ValueError
        If the string does not start with a number, or the unit has a syntax error or an
        unknown name.
    """
    m = _NUMBER_RE.match(value)
    if m is None:
        raise ValueError("does not start with a number")
    unit = value[m.end() :]
    factor, dims = _parse_unit_exact(unit)
    approx = float(m.group(1))
    if approx == 0.0 or not 1e-300 < abs(approx) < 1e300:
        si = approx * float(factor)  # keep huge decimal exponents out of exact arithmetic
    else:
        try:
            si = float(Fraction(m.group(1)) * factor)
        except OverflowError:
            si = math.inf
    return si, dims, bool(unit.strip())


def _describe(dims: Dims) -> str:
    if dims in _DIM_NAMES:
        return _DIM_NAMES[dims]
    parts = [
        f"{name}^{d:g}" for name, d in zip(("m", "kg", "s", "rad"), dims, strict=True) if d != 0
    ]
    return "a quantity of dimensions " + "·".join(parts)


def _show(value: object) -> str:
    # control characters (a newline) are escaped: an error message stays on one line
    return f"'{value}'" if isinstance(value, str) and value.isprintable() else repr(value)


def parse_quantity(value: object, kind: str, field: str) -> float:
    """Convert a configuration value to an SI float of the given *kind*.

    Parameters
    ----------
    value : int, float or str
        A number (``int`` or ``float``, taken as SI) or a string ``"<number> [unit]"``. A string
        without a unit is also taken as SI (for ``kind="angle"``: radians).
    kind : str
        One of the keys of :data:`KINDS`: ``"length"``, ``"mass"``, ``"angle"``, ``"pressure"``
        (also ``"modulus"``, ``"stress"``), ``"density"``, ``"inertia"`` (kg·m²),
        ``"dimensionless"``, ``"time"``, ``"force"``, ``"area"``, ``"volume"``, ``"velocity"``,
        ``"acceleration"``, ``"angular_rate"``, ``"frequency"``.
    field : str
        Dotted path of the value in the configuration, used in error messages.

    Returns
    -------
    float
        The finite value in SI units (m, kg, s, rad, Pa, N, …).

    Raises
    ------
    ConfigError
        ``"<field>: expected a length such as '3 mm', got '3 kg' (a mass)"`` and similar, for a
        wrong type, a syntax error, an unknown unit, wrong dimensions or a non-finite value.
    ValueError
        If ``kind`` is not a key of `KINDS` (a programming error, not a ConfigError).
    """
    try:
        accepted, example, noun = KINDS[kind]
    except KeyError:
        raise ValueError(f"unknown quantity kind {kind!r}; known: {', '.join(KINDS)}") from None
    expected = f"{field}: expected {noun} such as '{example}'"
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ConfigError(f"{expected}, got {_show(value)} (a {type(value).__name__})")
    if isinstance(value, str):
        try:
            si, dims, has_unit = parse_dimensions(value)
        except ValueError as exc:
            raise ConfigError(f"{expected}, got {_show(value)} ({exc})") from None
        if has_unit and dims not in accepted:
            raise ConfigError(f"{expected}, got {_show(value)} ({_describe(dims)})")
    else:
        si = float(value)
    if not math.isfinite(si):
        raise ConfigError(f"{expected}, got {_show(value)} (not a finite number)")
    return si


def parse_integer(value: object, field: str, minimum: int | None = None) -> int:
    """Check that a configuration value is an integer (optionally ``>= minimum``).

    A float with an integral value (``4.0``) is accepted; ``True``/``False`` are not.

    Parameters
    ----------
    value : int or float
        The configuration value.
    field : str
        Dotted path of the value in the configuration, used in error messages.
    minimum : int, optional
        The least value allowed; None for no bound.

    Returns
    -------
    int
        The value as an int.

    Raises
    ------
    ConfigError
        If the value is not an integer (a bool, a string, a fractional or non-finite float) or
        is below ``minimum``.
    """
    bound = "" if minimum is None else f" >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{field}: expected an integer{bound}, got {_show(value)}")
    if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
        raise ConfigError(f"{field}: expected an integer{bound}, got {value!r}")
    n = int(value)
    if minimum is not None and n < minimum:
        raise ConfigError(f"{field}: expected an integer{bound}, got {n}")
    return n


def parse_range(text: str, what: str, kind: str) -> np.ndarray:
    """``A:B:N`` (N values from A to B) or a comma list of ``kind`` quantities, values with or
    without units (``0.5mm:6mm:40``, ``1mm,2mm``), in SI; ``what`` names the value in errors.
    The one grammar of every range (sweep thickness and Mach, flutter thickness)."""
    from .errors import ConfigError

    try:
        if ":" in text:
            a, b, n = text.split(":")
            lo, hi = parse_quantity(a, kind, what), parse_quantity(b, kind, what)
            count = int(n)
            if count < 1:
                raise ValueError(n)
            return np.linspace(lo, hi, count)
        values = [parse_quantity(v, kind, what) for v in text.split(",") if v.strip()]
        if not values:
            raise ValueError(text)
        return np.array(values)
    except (ValueError, TypeError):
        raise ConfigError(f"{what}: expected START:STOP:COUNT or a comma list, got {text!r}") \
            from None
