"""The DEM model's names that need none of its numerics: the integrators, the adaptive one's tolerance, the result
keys, and the check of integrator options. The plugin's command line, the scene checks and a run whose walls are
not the DEM import these without the DEM (bouncestick.model, its numba kernels: ~50 ms of a run's start-up)."""

from __future__ import annotations

from .errors import InputError, require
from .kernels import layout as L

#: Time integrators (bouncestick.integrators), the default first.
INTEGRATORS = L.INTEGRATORS
DEFAULT_INTEGRATOR = L.INTEGRATORS[0]
#: Local error tolerance of the adaptive integrator (docs/physics.md, Adaptive integrator), and its range.
DEFAULT_TOLERANCE = 3e-6
MAX_TOLERANCE = 0.1
VALIDITY_DOC = "docs/physics.md, Validity range"

RESULT_KEYS = (
    "stuck", "cor_n", "cor_t", "omega", "contact_time", "max_overlap", "max_normal_force", "steps",
    "outcome", "vn_rebound", "vt_rebound", "time_step",
)


def check_integrator_options(integrator, fdt, tolerance, prefix: str = "") -> None:
    """InputError for numerics given to the integrator that does not use them: ``fdt`` is the step of
    "verlet", ``tolerance`` the accuracy of "adaptive" (None = not given; ``prefix`` "--" for CLI flags)."""
    name = DEFAULT_INTEGRATOR if integrator is None else integrator
    require(name in INTEGRATORS, f"{prefix}integrator", name, "one of " + ", ".join(INTEGRATORS))
    if fdt is not None and name != "verlet":
        raise InputError(f"{prefix}fdt is the time step of the verlet integrator; give {prefix}integrator verlet "
                         f"with it (the {name} integrator takes {prefix}tolerance), got fdt {fdt!r}")
    if tolerance is not None and name == "verlet":
        raise InputError(f"{prefix}tolerance is the accuracy of the adaptive integrator; the verlet integrator "
                         f"takes {prefix}fdt, got tolerance {tolerance!r}")
