"""Exceptions raised by the tracker. Each message names the field and the offending value."""


class TrackingError(Exception):
    """Base class of all tracking errors."""


class FlowFieldError(TrackingError, ValueError):
    """The flow field (file, array, value) is missing or unusable."""


class MeshError(FlowFieldError):
    """The volume mesh is unusable (degenerate/inverted cells, unsupported cell type, non-manifold faces)."""


class PatchError(FlowFieldError, KeyError):
    """A boundary patch name or type does not exist."""

    def __str__(self):  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class InputError(TrackingError, ValueError):
    """Bad particle or tracker input (shape, sign, NaN)."""


def three_numbers(value, what: str):
    """``value`` as a (3,) float array, or an InputError naming ``what`` and the value (a point, an axis)."""
    import numpy as np

    try:
        arr = np.asarray(value, dtype=float).reshape(3)
    except (TypeError, ValueError):
        arr = None
    if arr is None or not np.all(np.isfinite(arr)):
        raise InputError(f"{what}: three finite numbers, got {value!r}")
    return arr
