"""tracking: Lagrangian tracker for inertial particles in frozen CFD flow fields.

>>> import tracking
>>> sorted(tracking.FATES)
['active', 'escaped', 'lost', 'stuck']
"""

from .errors import FlowFieldError, InputError, MeshError, PatchError, TrackingError
from .fates import FATES, ImpactLog, TrackResult
from .flow import FlowField
from .gas import Sutherland
from .tracker import Tracker
from .walls import Impacts, Rebounds, Restitution, Specular, Stick, WallModel

__all__ = ["FATES", "FlowField", "FlowFieldError", "ImpactLog", "Impacts", "InputError", "MeshError",
           "PatchError", "Rebounds", "Restitution", "Specular", "Stick", "Sutherland", "TrackResult", "Tracker",
           "TrackingError", "WallModel"]
