"""A flow given in a rotating frame (a rotor passage solved relative to its blades: OpenFOAM's SRFSimpleFoam and its
``Urel``, a turbomachinery code's relative velocity): the particles are tracked in that frame, where the walls stand
still, with the frame's inertial forces.

In a frame turning at the angular velocity Omega = omega e (e a unit axis, right-handed) about the line through o,
a particle's relative velocity v at r = x - o changes, besides the fluid forces on the slip u - v (u the gas's
relative velocity), by the Coriolis and centrifugal accelerations (e.g. Crowe, Schwarzkopf, Sommerfeld & Tsuji,
Multiphase Flows with Droplets and Particles, 2nd ed. 2012, section 4.8)

    a = -2 Omega x v - Omega x (Omega x r).

The push adds them to the step's constant acceleration, as gravity (tracking/push.py), and corrects the step by
half their change over it (Heun: second order in the frame's turn per step, which FRAME_TURN = 0.05 rad bounds).
Measured against the closed forms of tests/tracking/test_rotating_frame.py over 3 rad: 9.5e-5 and 8.0e-5 of the
radius at 0.05 rad a step, 2.7e-5 and 3.4e-6 at 0.01; taken at each step's start only, 1.4e-3 at 0.01.
Impacts, fates and every velocity written are relative to the frame: the velocity a blade sees.  Gravity is not
rotated with the frame, so the two do not go together (an error).  Sign convention: omega > 0 turns
counter-clockwise seen from the axis's tip (looking down the axis towards o).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass

import numpy as np

from .errors import InputError, three_numbers
from .foam_dict import block, entry, read_without_comments, vector_entry


@dataclass(frozen=True)
class RotatingFrame:
    """omega [rad/s] about the unit ``axis`` through ``origin`` [m], right-handed."""

    omega: float
    axis: tuple = (0.0, 0.0, 1.0)
    origin: tuple = (0.0, 0.0, 0.0)
    source: str = "scene"

    @property
    def vector(self) -> np.ndarray:
        return self.omega * np.asarray(self.axis, float)

    def text(self) -> str:
        return (f"rotating frame: {self.omega:.6g} rad/s ({self.omega * 30.0 / math.pi:.6g} rpm) about the axis "
                f"({', '.join(f'{x:.6g}' for x in self.axis)}) through ({', '.join(f'{x:.6g}' for x in self.origin)}) m"
                f" (from {self.source})")

    @classmethod
    def parse(cls, item, case=None, where="rotating_frame"):
        """A frame from a RotatingFrame, ``{"omega": rad/s, "axis": [...], "origin": [...]}`` (``rpm`` instead of
        omega), or ``"case"``: the OpenFOAM case's constant/SRFProperties (``case`` its folder)."""
        if isinstance(item, RotatingFrame) or item is None:
            return item
        if item == "case":
            if case is None:
                raise InputError(f"{where} = 'case': the flow is not read from an OpenFOAM case folder (or an export "
                                 f"lying in one); give omega, axis and origin")
            return read_srf_properties(case, where)
        if not isinstance(item, dict):
            raise InputError(f"{where}: a table {{omega = rad/s, axis = [x, y, z], origin = [x, y, z]}} or 'case', "
                             f"got {item!r}")
        unknown = set(item) - {"omega", "rpm", "axis", "origin"}
        if unknown:
            raise InputError(f"{where}: unknown keys {sorted(unknown)}; use omega (rad/s) or rpm, axis, origin")
        if ("omega" in item) == ("rpm" in item):
            raise InputError(f"{where}: give omega (rad/s) or rpm, one of them")
        speed = item.get("omega", item.get("rpm"))
        if isinstance(speed, bool) or not isinstance(speed, int | float) or not math.isfinite(speed) or speed == 0:
            raise InputError(f"{where} {'omega' if 'omega' in item else 'rpm'}: a finite number, not 0, got {speed!r}")
        omega = float(speed) if "omega" in item else float(speed) * math.pi / 30.0
        axis = three_numbers(item.get("axis", (0.0, 0.0, 1.0)), f"{where} axis")
        if np.linalg.norm(axis) == 0:
            raise InputError(f"{where} axis: must not be zero")
        origin = three_numbers(item.get("origin", (0.0, 0.0, 0.0)), f"{where} origin")
        return cls(omega, tuple(axis / np.linalg.norm(axis)), tuple(origin))


def read_srf_properties(case, where="rotating_frame") -> RotatingFrame:
    """The frame of an OpenFOAM SRF case: constant/SRFProperties, ``SRFModel rpm`` with ``rpmCoeffs { rpm N; }``,
    ``origin`` and ``axis`` (the only SRF model OpenFOAM v1912 has)."""
    path = os.path.join(os.fspath(case), "constant", "SRFProperties")
    if not os.path.isfile(path):
        raise InputError(f"{where} = 'case': {path} not found (an SRFSimpleFoam case has it); give omega, axis and "
                         f"origin")
    text = read_without_comments(path)
    model = entry(text, "SRFModel")
    rpm = re.search(r"\brpm\s+([-+0-9.eE]+)\s*;", text)
    if model != "rpm" or rpm is None:
        raise InputError(f"{where}: {path}: SRFModel {model!r} with no rpm read here (only SRFModel rpm); give omega")

    return _frame_of(text, float(rpm.group(1)) * math.pi / 30.0, f"{where}: {path}", path)


def _frame_of(body: str, omega: float, where: str, source: str) -> RotatingFrame:
    """The frame turning at ``omega`` about a dictionary body's ``axis`` through its ``origin`` (both required)."""
    vec = []
    for key in ("axis", "origin"):
        parts = vector_entry(body, key)
        if parts is None:
            raise InputError(f"{where} has no {key}")
        vec.append(three_numbers(parts, f"{where} {key}"))
    if np.linalg.norm(vec[0]) == 0:
        raise InputError(f"{where} axis: must not be zero")
    return RotatingFrame(omega, tuple(vec[0] / np.linalg.norm(vec[0])), tuple(vec[1]), source=source)


def read_cell_zones(case) -> dict:
    """{zone name: its cell ids} from an OpenFOAM case's constant/polyMesh/cellZones (ASCII; the ids index the
    cells in polyMesh order, which VTK's OpenFOAM reader keeps for a mesh of no decomposed polyhedra)."""
    path = os.path.join(os.fspath(case), "constant", "polyMesh", "cellZones")
    if not os.path.isfile(path):
        raise InputError(f"rotating_zones = 'case': {path} not found (the MRF zones' cells are listed there)")
    text = read_without_comments(path)
    if re.search(r"\bformat\s+binary\s*;", text):
        raise InputError(f"rotating_zones: {path} is binary; write it as ascii (foamFormatConvert) to read its zones")
    zones = {}
    for m in re.finditer(r"(\w[\w.:-]*)\s*\{[^{}]*?\bcellLabels\s+List<label>\s*(\d+)\s*\(([^)]*)\)", text):
        ids = np.array(m.group(3).split(), dtype=np.int64)
        if len(ids) != int(m.group(2)):
            raise InputError(f"rotating_zones: {path}: zone {m.group(1)!r} lists {len(ids)} cells, not {m.group(2)}")
        zones[m.group(1)] = ids
    for m in re.finditer(r"(\w[\w.:-]*)\s*\{[^{}]*?\bcellLabels\s+List<label>\s*(\d+)\s*\{\s*(\d+)\s*\}", text):
        zones[m.group(1)] = np.full(int(m.group(2)), int(m.group(3)), dtype=np.int64)  # N{value}: all the same
    return zones


def read_mrf_zones(case) -> list:
    """[(cellZone name, RotatingFrame)] of the active zones of an OpenFOAM case's constant/MRFProperties, or else
    the zone its constant/dynamicMeshDict turns (solidBody rotatingMotion: a rotor's mesh turned in a transient
    run; frozen at the time read, it is tracked as an MRF zone)."""
    path = os.path.join(os.fspath(case), "constant", "MRFProperties")
    moving = os.path.join(os.fspath(case), "constant", "dynamicMeshDict")
    if not os.path.isfile(path) and os.path.isfile(moving):
        return [_turned_zone(moving)]
    if not os.path.isfile(path):
        raise InputError(f"rotating_zones = 'case': {path} not found (an MRF case has it; a rotor turned by the "
                         f"mesh motion has constant/dynamicMeshDict)")
    text = read_without_comments(path)
    out = []
    for m in re.finditer(r"(\w[\w.:-]*)\s*\{", text):
        body = block(text, m.group(1)) or ""
        zone = entry(body, "cellZone")
        if zone is None or (entry(body, "active") or "yes") in ("no", "false", "off", "none"):
            continue
        speed = entry(body, "omega")
        rpm = entry(body, "rpm")
        try:
            omega = float(speed) if speed is not None else float(rpm) * math.pi / 30.0
        except (TypeError, ValueError):
            raise InputError(f"rotating_zones: {path}: zone {zone!r} has no omega or rpm read here (got omega "
                             f"{speed!r}, rpm {rpm!r})") from None

        out.append((zone, _frame_of(body, omega, f"rotating_zones: {path}: zone {zone!r}", f"{path} ({zone})")))
    if not out:
        raise InputError(f"rotating_zones = 'case': {path} has no active zone")
    return out


def _turned_zone(path) -> tuple:
    """(cellZone, RotatingFrame) of a dynamicMeshDict's solidBody rotatingMotion (its keys found wherever they
    are: v1912's flat layout or its solidBodyCoeffs / rotatingMotionCoeffs sub-dictionaries)."""
    text = read_without_comments(path)
    if entry(text, "solidBodyMotionFunction") != "rotatingMotion" or entry(text, "cellZone") is None:
        raise InputError(f"rotating_zones = 'case': {path} turns no cellZone by solidBody rotatingMotion")
    zone = entry(text, "cellZone")
    try:
        omega = float(entry(text, "omega"))
    except (TypeError, ValueError):
        raise InputError(f"rotating_zones: {path}: omega {entry(text, 'omega')!r} is no number read here") from None

    return zone, _frame_of(text, omega, f"rotating_zones: {path}", path)
