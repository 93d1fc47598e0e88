"""Reading OpenFOAM dictionaries as text (constant/polyMesh/boundary, constant/thermophysicalProperties): comments
removed, a named sub-dictionary's body, a keyword's value. Enough for the few entries the readers take; not a
parser of the whole format (no #include, no $macros)."""

from __future__ import annotations

import re


def read_without_comments(path) -> str:
    """The file's text without its /* ... */ and // comments."""
    with open(path) as fh:
        text = fh.read()
    return re.sub(r"//.*", "", re.sub(r"/\*.*?\*/", "", text, flags=re.S))


def block(text: str, name: str) -> str | None:
    """The body of the first dictionary ``name { ... }`` (nested braces allowed), or None."""
    m = re.search(r"\b" + re.escape(name) + r"\s*\{", text)
    if m is None:
        return None
    depth, i = 1, m.end()
    while depth and i < len(text):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
    return text[m.end(): i - 1]


def entry(body: str, key: str) -> str | None:
    """The value of ``key value;`` in a dictionary body, or None."""
    m = re.search(r"(?:^|[\s;{}])" + re.escape(key) + r"\s+([^;{}]+);", body)
    return m.group(1).strip() if m else None


def vector_entry(body: str, key: str) -> list[str] | None:
    """The parts of ``key (x y z);`` in a dictionary body (as text), or None."""
    m = re.search(rf"\b{re.escape(key)}\s*\(\s*([^()]*?)\s*\)\s*;", body)
    return m.group(1).split() if m else None


def moving_parts(case) -> list[str]:
    """Notes on what moves in an OpenFOAM case whose flow is tracked frozen: a moving mesh
    (constant/dynamicMeshDict other than staticFvMesh: a rotor turned by solidBody rotatingMotion) and MRF zones
    (constant/MRFProperties, those not switched off).  The tracker reads the mesh as it stands at the time read
    and takes every wall as still, in the still frame: a rotor's blades, which move at omega r in the case, are
    hit as if they stood (no rotating frame).  Empty where nothing moves or the files are not there."""
    import os

    notes = []
    path = os.path.join(case, "constant", "dynamicMeshDict")
    if os.path.isfile(path):
        text = read_without_comments(path)
        kind = entry(text, "dynamicFvMesh")
        if kind is not None and kind != "staticFvMesh":
            how = ", ".join(f"{k} {v}{' rad/s' if k == 'omega' else ''}"
                            for k in ("motionSolver", "solidBodyMotionFunction", "cellZone", "omega")
                            if (v := entry(text, k)) is not None)
            notes.append(f"{path}: the mesh moves in the case ({kind}{', ' + how if how else ''}); it is read as "
                         f"it stands at the time read and frozen, its walls taken as still, unless [physics] "
                         f"rotating_zones = 'case' (a turned zone tracked in its frame: the frozen-rotor model)")
    path = os.path.join(case, "constant", "MRFProperties")
    if os.path.isfile(path):
        text = read_without_comments(path)
        for m in re.finditer(r"(\w[\w.:-]*)\s*\{", text):
            body = block(text, m.group(1))
            zone = entry(body or "", "cellZone")
            if zone is None or (entry(body, "active") or "yes") in ("no", "false", "off", "none"):
                continue
            omega = (f"{entry(body, 'omega')} rad/s" if entry(body, "omega") else
                     f"{entry(body, 'rpm')} rpm" if entry(body, "rpm") else "a speed not read here")
            notes.append(f"{path}: cellZone {zone} turns at {omega} in the case (MRF); tracked in the "
                         f"still frame with the case's absolute velocity, its walls taken as still, unless "
                         f"[physics] rotating_zones = 'case' (the frozen-rotor model)")
    return notes
