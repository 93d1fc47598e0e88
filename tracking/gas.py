"""Gas properties that vary through the flow: Sutherland's viscosity and the kinetic mean free path on the flow's
temperature field.

A compressible solver (OpenFOAM's rhoSimpleFoam, rhoPimpleFoam, ...) writes U, p, T and rho but not the
viscosity, which it evaluates from T with the transport model of ``constant/thermophysicalProperties``.  A hot
gas-turbine flow at 1000 K has 2.3 times the viscosity of air at room temperature, so the drag of a constant
viscosity would be wrong by that factor.  ``Sutherland`` gives the viscosity at every point of the field from
its temperature array, with the coefficients given or read from the case (``read_openfoam_sutherland``).
The slip correction's mean free path grows with the temperature and falls with the pressure (0.066 um in air at
293 K and 1 bar, 0.28 um at 1000 K): ``KineticMeanFreePath`` gives it at every point from the flow's viscosity,
density and temperature.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

import numpy as np

from .errors import FlowFieldError
from .foam_dict import block, entry, read_without_comments

#: where an OpenFOAM case keeps its gas properties, relative to the case folder
THERMO_FILE = os.path.join("constant", "thermophysicalProperties")


@dataclass(frozen=True)
class Sutherland:
    """Sutherland (1893): mu = As T^(3/2) / (T + Ts), in OpenFOAM's form (sutherlandTransport: As in Pa s K^-1/2,
    Ts in K).  Air: As = 1.458e-6, Ts = 110.4, the U.S. Standard Atmosphere (1976) values of its viscosity
    formula (mu = 1.716e-5 Pa s at 273 K, as White, Viscous Fluid Flow, Table 1-2, has it with S = 111 K).
    As, Ts None: read from the OpenFOAM case the flow comes from (``for_case``).  temperature: the name of the
    flow's temperature array (K).

    >>> print(f"{Sutherland(1.458e-6, 110.4).viscosity(273.15):.4g} Pa s")
    1.716e-05 Pa s
    """

    As: float | None = None
    Ts: float | None = None
    temperature: str = "T"
    source: str = ""  # the file the coefficients came from, for the run's notes

    def viscosity(self, T):
        """mu [Pa s] at the temperatures T [K]."""
        T = np.asarray(T, dtype=np.float64)
        return self.As * T * np.sqrt(T) / (T + self.Ts)

    def for_case(self, case_dir: str) -> Sutherland:
        """This law with As and Ts from the case's constant/thermophysicalProperties when not given."""
        if self.As is not None:
            return self
        As, Ts, path = read_openfoam_sutherland(case_dir)
        return replace(self, As=As, Ts=Ts, source=path)

    def describe(self) -> str:
        where = f" from {self.source}" if self.source else ""
        return (f"viscosity: Sutherland's law on the temperature array {self.temperature!r}, As = {self.As:g} "
                f"Pa s/K^0.5, Ts = {self.Ts:g} K{where}")


#: specific gas constant of dry air, R / M with R = 8.314462618 J/mol/K and M = 28.9647 g/mol [J/kg/K]
AIR_GAS_CONSTANT = 287.05


@dataclass(frozen=True)
class KineticMeanFreePath:
    """The gas mean free path from kinetic theory, lambda = mu / (0.4987445 rho c), c = sqrt(8 R_s T / pi) the mean
    molecular speed (Jennings 1988, J. Aerosol Sci. 19, 159: lambda = sqrt(pi/8) mu / (0.4987445 sqrt(p rho)),
    with the ideal gas p = rho R_s T), from the flow's viscosity, density and temperature at each point.
    gas_constant: R_s [J/kg/K], air's by default; temperature: the name of the flow's temperature array (K).
    Air at 296.15 K and 101.325 kPa (mu = 1.8325e-5 Pa s): 0.0663 um (Allen & Raabe 1985 give 0.0673 um).

    >>> law = KineticMeanFreePath()
    >>> rho = 101325.0 / (AIR_GAS_CONSTANT * 296.15)
    >>> print(f"{law.mean_free_path(1.8325e-5, rho, 296.15) * 1e6:.4f} um")
    0.0663 um
    """

    gas_constant: float = AIR_GAS_CONSTANT
    temperature: str = "T"

    def mean_free_path(self, mu, rho, T):
        """lambda [m] from mu [Pa s], rho [kg/m3] and T [K] (numbers or arrays)."""
        c = np.sqrt(8.0 * self.gas_constant * np.asarray(T, dtype=np.float64) / np.pi)
        return mu / (0.4987445 * rho * c)

    def describe(self) -> str:
        return (f"mean free path: kinetic, mu / (0.4987445 rho sqrt(8 R_s T / pi)) on the temperature array "
                f"{self.temperature!r}, R_s = {self.gas_constant:g} J/kg/K")


def read_openfoam_sutherland(case_dir: str) -> tuple[float, float, str]:
    """(As, Ts, path) of a case whose constant/thermophysicalProperties has ``transport sutherland`` and one
    mixture (pureMixture).  Any other transport, a missing file or missing coefficients is a FlowFieldError that
    names the file and what to write in the scene instead."""
    path = os.path.join(case_dir, THERMO_FILE)
    if not os.path.exists(path):
        raise FlowFieldError(f"viscosity: the Sutherland law without As and Ts reads them from an OpenFOAM case's "
                             f"{THERMO_FILE}, and {path!r} does not exist; give them, e.g. viscosity = "
                             f"{{ law = \"sutherland\", As = 1.458e-6, Ts = 110.4 }} (air)")
    text = read_without_comments(path)
    thermo_type = block(text, "thermoType") or ""
    transport = entry(thermo_type, "transport")
    mixture = block(text, "mixture")
    coeffs = block(mixture, "transport") if mixture is not None else None
    if transport != "sutherland" or coeffs is None:
        mu = entry(coeffs, "mu") if coeffs is not None else None
        hint = f"; it gives mu = {mu} Pa s: set [flow] viscosity = {mu}" if transport == "const" and mu else ""
        raise FlowFieldError(f"viscosity: {path} has transport {transport!r} (thermoType) "
                             f"{'and a mixture' if mixture is not None else 'and no mixture'} dictionary, not "
                             f"Sutherland's law with one mixture{hint}")
    values = {}
    for key in ("As", "Ts"):
        raw = entry(coeffs, key)
        try:
            values[key] = float(raw)
        except (TypeError, ValueError):
            raise FlowFieldError(f"viscosity: {path}: mixture/transport has no number {key} (got {raw!r})") from None
        if not (np.isfinite(values[key]) and values[key] > 0):
            raise FlowFieldError(f"viscosity: {path}: mixture/transport {key} = {raw} must be > 0")
    return values["As"], values["Ts"], path


def case_of_export(path: str, marker: str = THERMO_FILE) -> str | None:
    """The OpenFOAM case folder a foamToVTK export lies in (``case/VTK/name_T.vtm`` or a file below
    ``case/VTK/``): the nearest folder above ``path`` holding ``marker`` (constant/thermophysicalProperties,
    or constant/polyMesh/boundary), at most three levels up; None if there is none."""
    here = os.path.dirname(os.path.abspath(path))
    for _ in range(3):
        if os.path.exists(os.path.join(here, marker)):
            return here
        here = os.path.dirname(here)
    return None
