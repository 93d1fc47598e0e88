"""The camera direction that shows the deposit (pure numpy).

A wall face f of area A_f and unit normal n_f (pointing into the fluid, where a camera can be) covers
A_f max(0, n_f . v) of the picture seen from direction v. The best view maximises the deposit-weighted
visible area

    S(v) = sum_f w_f A_f max(0, n_f . v)

with w_f a weight per area: the deposit per area makes w_f A_f the mass on the face; the map passes 1 on each
face with a deposit and 0 elsewhere (``render._view``: the most coloured wall, not the heaviest grains); where
nothing is deposited, w_f = 1 and the view shows the wall geometry. S is searched over the weighted mean normal,
a preferred direction (the upstream side), and a Fibonacci sphere of a few hundred directions. Directions within
2 % of the best are ties; among them the one nearest the preferred direction, tipped a little toward up, wins (a
full cylinder with nothing on it is seen from upstream and above, not from a random side or from below). The
winner is then raised by ``tilt_deg`` toward ``tilt_toward`` (default: up) when that keeps 90 % of S: a face-on
view of a plate looks flat, a slightly oblique one shows depth, and it is never edge-on.

With ``flow`` given, the picture must also show which way the flow goes: a camera straight upstream of a
cylinder sees the flow arrow end-on. Directions keeping 75 % of S are then allowed, and among them those
that see the flow at 45° or more from the line of sight are preferred (the arrow shows 71 % of its length).

Up on screen: ``up_hint`` (default +z, against gravity in our scenes). When the hint is within 25° of the
line of sight, the camera looks mostly along one axis k and up is axis k+2 (cyclic), so that axis k+1 runs
left to right: from +z, y up and x to the right, as drawn on paper; but a part 1.5 times longer along k+2
(from ``points``) is turned to lie left to right, as pictures are wider than tall.
"""

from __future__ import annotations

import numpy as np

TIE = 0.02           # directions within this fraction of the best visible area are ties
KEEP_AFTER_TILT = 0.9
SEE_FLOW_LOSS = 0.25  # visible deposit given up, at most, to see the flow direction across the picture
SEE_FLOW_ANGLE = 45.0  # deg between the flow and the line of sight that is enough to read the flow arrow
FIBONACCI_COUNT = 400


def fibonacci_sphere(count: int) -> np.ndarray:
    """``count`` nearly evenly spread unit vectors (golden-angle spiral)."""
    i = np.arange(count) + 0.5
    z = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - z * z)
    phi = np.pi * (1.0 + 5.0**0.5) * i
    return np.column_stack([r * np.cos(phi), r * np.sin(phi), z])


def _unit(v) -> np.ndarray | None:
    v = np.asarray(v, float)
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else None


def _face_weights(areas, weights) -> np.ndarray:
    """w_f A_f, with area weights (the geometry) where nothing is deposited."""
    areas = np.asarray(areas, float)
    w = np.nan_to_num(np.asarray(weights, float), nan=0.0, posinf=0.0, neginf=0.0) if weights is not None else None
    if w is None or not (w > 0).any():
        w = np.ones_like(areas)
    return np.maximum(w, 0.0) * areas


def visible_area(normals, weighted_areas, directions) -> np.ndarray:
    """S(v) = sum_f (w_f A_f) max(0, n_f . v) for each row v of ``directions``."""
    return np.clip(np.asarray(directions, float) @ np.asarray(normals, float).T, 0.0, None) @ weighted_areas


def projected_fraction(normals, areas, weights, direction) -> float:
    """Visible projected weighted area / true weighted area, seen from ``direction`` (1 for a plate face-on)."""
    wa = _face_weights(areas, weights)
    total = wa.sum()
    if total <= 0:
        return 0.0
    return float(visible_area(normals, wa, _unit(direction)[None, :])[0] / total)


def _up_axis(direction, up_hint, points) -> np.ndarray:
    hint = _unit(up_hint) if up_hint is not None else np.array([0.0, 0.0, 1.0])
    if hint is None or abs(hint @ direction) > np.cos(np.radians(25.0)):
        # looking along axis k: up is axis k+2, so that axis k+1 runs left to right (y up, x right from +z),
        # unless the part is clearly longer along k+2: pictures are wider than tall
        k = int(np.argmax(np.abs(direction)))
        extent = np.ptp(points, axis=0) if len(points) else np.ones(3)
        first, second = (k + 2) % 3, (k + 1) % 3
        if extent[first] > 1.5 * extent[second]:
            first, second = second, first
        hint = np.eye(3)[first]
        if abs(hint @ direction) > np.cos(np.radians(25.0)):
            hint = np.eye(3)[second]
    up = hint - (hint @ direction) * direction
    return up / np.linalg.norm(up)


def choose_view(centres, normals, areas, weights, points, *, prefer=None, flow=None, up_hint=None,
                tilt_toward=None, tilt_deg: float = 15.0) -> tuple[np.ndarray, np.ndarray]:
    """Camera direction (unit vector from the focal point toward the camera) and up vector.

    Parameters
    ----------
    centres, normals, areas : (F, 3), (F, 3), (F,) face centres, unit normals into the fluid, areas
    weights : (F,) deposit per area (any non-negative weight); all zero or None: the wall geometry
    prefer : direction to break ties toward (the upstream side, -flow_direction)
    flow : mean flow direction, to be seen across the picture rather than along the line of sight
    points : (P, 3) vertices, for the part's extents (the centres when empty)
    up_hint : wanted up on screen (default +z)
    tilt_toward, tilt_deg : raise the view this far toward this direction (default up) to show depth
    """
    normals = np.asarray(normals, float)
    points = np.asarray(points, float) if points is not None and len(points) else np.asarray(centres, float)
    wa = _face_weights(areas, weights)
    prefer = _unit(prefer) if prefer is not None else None
    mean_normal = _unit(wa @ normals) if len(normals) else None
    candidates = [c for c in (mean_normal, prefer) if c is not None] + list(fibonacci_sphere(FIBONACCI_COUNT))
    candidates = np.asarray(candidates)
    score = visible_area(normals, wa, candidates) if len(normals) else np.zeros(len(candidates))
    best = score.max()
    if best <= 0:  # no faces or no area: any honest 3-D view
        direction = np.ones(3) / np.sqrt(3.0)
        return direction, _up_axis(direction, up_hint, points)
    allowed = score >= (1.0 - (SEE_FLOW_LOSS if flow is not None else TIE)) * best
    if flow is not None:  # first: the flow seen across the picture, up to 45° from the line of sight
        seen = np.linalg.norm(np.cross(candidates, _unit(flow)), axis=1)  # sine of flow to line of sight
        across = np.minimum(seen, np.sin(np.radians(SEE_FLOW_ANGLE)))
        allowed &= across >= across[allowed].max() - 1e-3
        allowed &= score >= (1.0 - TIE) * score[allowed].max()
    ties = np.flatnonzero(allowed)
    if prefer is not None:  # toward the preferred side, and a little from above rather than below
        toward = _unit(prefer + 0.3 * (_unit(up_hint) if up_hint is not None else np.array([0.0, 0.0, 1.0])))
        pick = ties[int(np.argmax(candidates[ties] @ (toward if toward is not None else prefer)))]
    else:
        pick = ties[int(np.argmax(score[ties]))]
    direction = candidates[pick]
    up = _up_axis(direction, up_hint, points)
    raise_to = _unit(tilt_toward) if tilt_toward is not None else up
    if raise_to is not None and tilt_deg:
        side = _unit(raise_to - (raise_to @ direction) * direction)
        if side is not None:
            tilted = _unit(direction + np.tan(np.radians(tilt_deg)) * side)
            if visible_area(normals, wa, tilted[None, :])[0] >= KEEP_AFTER_TILT * score[pick]:
                direction = tilted  # keep the same up on screen: the camera was raised along it
                up = _unit(up - (up @ direction) * direction)
    return direction, up
