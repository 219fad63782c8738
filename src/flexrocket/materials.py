"""Isotropic linear-elastic materials and a small library of rocketry materials.

Every material here is idealised as isotropic (E, ν, ρ). For the laminates (G10/FR4,
carbon/epoxy, plywood) that is an engineering approximation of the in-plane behaviour; give a
custom table ``{E = ..., nu = ..., rho = ...}`` when better data are known, or — for fins — an
orthotropic ply and its ``layup`` (`laminate`: classical laminate theory in the shells).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from .errors import ConfigError
from .units import parse_quantity

__all__ = ["LIBRARY", "Material", "get_material", "known_materials", "material_from_config"]


@dataclass(frozen=True)
class Material:
    """Isotropic material: Young's modulus ``E`` [Pa], Poisson's ratio ``nu`` [–], density
    ``rho`` [kg/m³]; ``compressive_strength`` [Pa] the compressive yield (or, for a laminate,
    failure) stress the structural margins use (`loads.allowables`), None when not known."""

    name: str
    E: float
    nu: float
    rho: float
    compressive_strength: float | None = None

    def __post_init__(self) -> None:
        for attr in ("E", "nu", "rho"):
            object.__setattr__(self, attr, float(getattr(self, attr)))
        _check_ranges(self.E, self.nu, self.rho, f"material {self.name!r}")
        if self.compressive_strength is not None:
            f = float(self.compressive_strength)
            if not (math.isfinite(f) and f > 0.0):
                raise ConfigError(f"material {self.name!r}.compressive_strength: expected a "
                                  f"stress > 0 Pa, got {self.compressive_strength!r}")
            object.__setattr__(self, "compressive_strength", f)

    @property
    def G(self) -> float:
        """Shear modulus ``E / (2 (1 + ν))`` [Pa]."""
        return self.E / (2.0 * (1.0 + self.nu))


def _check_ranges(E: float, nu: float, rho: float, where: str) -> None:
    if not (math.isfinite(E) and E > 0.0):
        raise ConfigError(f"{where}.E: expected a Young's modulus > 0 Pa, got {E!r} Pa")
    if not (math.isfinite(nu) and 0.0 <= nu < 0.5):
        raise ConfigError(f"{where}.nu: expected a Poisson's ratio in [0, 0.5), got {nu!r}")
    if not (math.isfinite(rho) and rho > 0.0):
        raise ConfigError(f"{where}.rho: expected a density > 0 kg/m^3, got {rho!r} kg/m^3")


# ---------------------------------------------------------------------------------------------
# Library. Handbook values at room temperature. The laminates and woods have no compressive
# strength here (it depends on the layup, the grain and the moisture): give one in a table.
# ---------------------------------------------------------------------------------------------
LIBRARY: dict[str, Material] = {
    # Aluminium 6061-T6: MatWeb "Aluminum 6061-T6; 6061-T651" / ASM Aerospace Specification
    # Metals data sheet: E = 68.9 GPa, ν = 0.33, ρ = 2.70 g/cm³, tensile yield 276 MPa
    # (typical; the compressive yield of the design handbooks, MIL-HDBK-5 / MMPDS sheet
    # F_cy ≈ 35 ksi = 241 MPa, is lower: that one is used).
    "aluminium-6061-t6": Material("aluminium-6061-t6", 68.9e9, 0.33, 2700.0, 241e6),
    # AISI 4130 steel, normalized: MatWeb "AISI 4130 Steel, normalized at 870 °C" / ASM
    # Handbook Vol. 1: E = 205 GPa, ν = 0.29, ρ = 7.85 g/cm³, yield 460 MPa (typical; the
    # compressive yield taken equal, as for the steels of MIL-HDBK-5).
    "steel-4130": Material("steel-4130", 205e9, 0.29, 7850.0, 460e6),
    # G10/FR4 glass-epoxy laminate (NEMA LI 1): MatWeb "NEMA Grade G-10 / FR-4 glass epoxy",
    # typical in-plane (lengthwise) tensile modulus 18.6 GPa, ν ≈ 0.12, ρ = 1.80–1.90 g/cm³.
    "g10-fr4": Material("g10-fr4", 18.6e9, 0.12, 1850.0),
    # Carbon/epoxy quasi-isotropic [0/±45/90]s laminate of a standard-modulus fibre (T300/AS4
    # class, V_f ≈ 0.6): in-plane E ≈ 50 GPa, ν ≈ 0.31, ρ ≈ 1.60 g/cm³ (Daniel & Ishai,
    # "Engineering Mechanics of Composite Materials", 2nd ed., laminate examples; MIL-HDBK-17).
    "carbon-epoxy-qi": Material("carbon-epoxy-qi", 50e9, 0.31, 1600.0),
    # Balsa (Ochroma pyramidale), medium grade, along the grain, 12 % moisture: USDA Wood
    # Handbook FPL-GTR-190 (2010), Table 5-3b: specific gravity 0.16, MOE 3.40 GPa (490 ksi);
    # Table 5-2: ν_LR ≈ 0.23. ρ = 160 kg/m³ (typical commercial balsa).
    "balsa": Material("balsa", 3.40e9, 0.23, 160.0),
    # Birch aircraft plywood (MIL-P-6070 / Finnish birch, equal face/cross plies), in-plane mean:
    # Handbook of Finnish Plywood (Finnish Forest Industries Federation, 2002): ρ ≈ 680 kg/m³,
    # E ≈ 9–12 GPa depending on ply count and direction; ν small (≈ 0.07).
    "birch-plywood": Material("birch-plywood", 10.0e9, 0.07, 680.0),
}

_ALIASES: dict[str, str] = {
    "aluminium-6061-t6": "aluminium-6061-t6",
    "aluminum-6061-t6": "aluminium-6061-t6",
    "aluminium-6061": "aluminium-6061-t6",
    "aluminum-6061": "aluminium-6061-t6",
    "al6061": "aluminium-6061-t6",
    "al-6061-t6": "aluminium-6061-t6",
    "6061-t6": "aluminium-6061-t6",
    "aluminium": "aluminium-6061-t6",
    "aluminum": "aluminium-6061-t6",
    "steel-4130": "steel-4130",
    "aisi-4130": "steel-4130",
    "4130": "steel-4130",
    "chromoly": "steel-4130",
    "steel": "steel-4130",
    "g10-fr4": "g10-fr4",
    "g10": "g10-fr4",
    "fr4": "g10-fr4",
    "fiberglass": "g10-fr4",
    "fibreglass": "g10-fr4",
    "glass-epoxy": "g10-fr4",
    "carbon-epoxy-qi": "carbon-epoxy-qi",
    "carbon-epoxy": "carbon-epoxy-qi",
    "carbon-epoxy-quasi-isotropic": "carbon-epoxy-qi",
    "cfrp": "carbon-epoxy-qi",
    "carbon-fibre": "carbon-epoxy-qi",
    "carbon-fiber": "carbon-epoxy-qi",
    "carbon": "carbon-epoxy-qi",
    "balsa": "balsa",
    "birch-plywood": "birch-plywood",
    "birch-aircraft-plywood": "birch-plywood",
    "aircraft-plywood": "birch-plywood",
    "plywood": "birch-plywood",
}


def _normalize(name: str) -> str:
    """Lower case without spaces, hyphens, underscores, slashes or dots."""
    return re.sub(r"[\s\-_/.]+", "", name.strip().lower())


_INDEX: dict[str, str] = {_normalize(alias): key for alias, key in _ALIASES.items()}


def known_materials() -> list[str]:
    """Canonical names of the library materials.

    Returns
    -------
    list of str
        The keys of `LIBRARY`, in its order (aliases not included).
    """
    return list(LIBRARY)


def get_material(name: str, field: str = "material") -> Material:
    """Library material by name (case, spacing and hyphen insensitive; aliases accepted).

    Parameters
    ----------
    name : str
        A canonical name or alias (``"aluminium-6061-t6"``, ``"al6061"``, ``"G10"``, ``"cfrp"``);
        blanks, hyphens, underscores, slashes and dots are ignored.
    field : str
        Dotted path of the value in the configuration, used in the error message.

    Returns
    -------
    Material
        The library entry (E [Pa], ν, ρ [kg/m³], compressive strength [Pa] or None).

    Raises
    ------
    ConfigError
        If the name matches no library material.
    """
    key = _INDEX.get(_normalize(name))
    if key is None:
        raise ConfigError(
            f"{field}: unknown material {name!r}; known materials: {', '.join(LIBRARY)} "
            "(aliases such as 'al6061', 'g10', 'cfrp' are accepted), or give a table "
            "{E = '70 GPa', nu = 0.33, rho = '2700 kg/m^3'}"
        )
    return LIBRARY[key]


_TABLE_KEYS = {"name": None, "E": "pressure", "nu": "dimensionless", "rho": "density",
               "compressive_strength": "pressure"}
_OPTIONAL_KEYS = ("compressive_strength",)


def material_from_config(value: object, field: str) -> Material:
    """Material from a configuration value: a library name or a table.

    A table has keys ``E``, ``nu``, ``rho`` (required, with units allowed), ``name``
    (optional, default ``"custom"``) and ``compressive_strength`` (optional, a stress). A
    :class:`Material` instance is returned unchanged.

    Parameters
    ----------
    value : str, dict or Material
        The configuration value: a library name (`get_material`), a table, or a Material.
    field : str
        Dotted path of the value in the configuration, used in error messages.

    Returns
    -------
    Material
        E [Pa], ν [–], ρ [kg/m³] and compressive strength [Pa] (None when not given), in SI.

    Raises
    ------
    ConfigError
        For an unknown name, a value of another type, an unknown or missing key, a value of the
        wrong kind, or one out of range (E, ρ, strength > 0; 0 ≤ ν < 0.5).
    """
    if isinstance(value, Material):
        return value
    if isinstance(value, str):
        return get_material(value, field)
    if not isinstance(value, dict):
        raise ConfigError(
            f"{field}: expected a material name such as 'aluminium-6061-t6' or a table "
            f"{{E = ..., nu = ..., rho = ...}}, got {value!r}"
        )
    unknown = [k for k in value if k not in _TABLE_KEYS]
    if unknown:
        raise ConfigError(
            f"{field}: unknown key {unknown[0]!r}; allowed keys: {', '.join(_TABLE_KEYS)}"
        )
    parsed: dict[str, float] = {}
    for key, kind in _TABLE_KEYS.items():
        if kind is None:
            continue
        if key not in value:
            if key in _OPTIONAL_KEYS:
                continue
            raise ConfigError(f"{field}: missing required key {key!r} of the material table")
        parsed[key] = parse_quantity(value[key], kind, f"{field}.{key}")
    name = value.get("name", "custom")
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{field}.name: expected a non-empty string, got {name!r}")
    _check_ranges(parsed["E"], parsed["nu"], parsed["rho"], field)
    strength = parsed.get("compressive_strength")
    if strength is not None and not (math.isfinite(strength) and strength > 0.0):
        raise ConfigError(f"{field}.compressive_strength: expected a stress > 0 Pa, got "
                          f"{value['compressive_strength']!r}")
    return Material(name, parsed["E"], parsed["nu"], parsed["rho"], strength)
