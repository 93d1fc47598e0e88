"""bouncestick: DEM bounce-stick wall model for particle deposition in gas turbines.

>>> import bouncestick
>>> model = bouncestick.ImpactModel.from_names("alumina", "float_glass")
>>> model.impact(diameter=5e-3, speed=3.9, angle=30.0).stuck
False
"""

from ._version import __version__
from .errors import InputError
from .materials import Material, Pair, load_library
from .options import RESULT_KEYS

__all__ = ["__version__", "ImpactModel", "ImpactResult", "InputError", "Material", "Pair", "RESULT_KEYS",
           "load_library"]


def __getattr__(name):
    """ImpactModel and ImpactResult on first use (PEP 562): the DEM's numba kernels load only when a program uses
    them, not for a run whose walls are another model."""
    if name in ("ImpactModel", "ImpactResult"):
        from . import model

        return getattr(model, name)
    raise AttributeError(f"module 'bouncestick' has no attribute {name!r}")

