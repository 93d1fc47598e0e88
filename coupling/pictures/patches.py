"""A sparse deposit on a large 3-D wall, drawn in patches a reader can see (pure numpy).

A few hundred particles stuck over a duct of 20 000 faces 2.5 mm wide, drawn whole in a 1200-pixel picture,
colour single faces 2-3 pixels wide: specks, and a stuck particle's colour is that of its one face. When the
faces with a deposit would be drawn under SPECK_PX wide (their median), the picture shows per-area values
averaged over patches PATCH_PX wide instead: the wall's faces are grouped by the cube of that size their centre
falls in and by the side they face (the largest component of the normal and its sign, so the floor and a side
wall meeting at an edge stay apart), and each face shows its patch's area-weighted mean. The map's data
(deposition.vtp) keep every face; only the picture is coarser, and it says so.
"""

from __future__ import annotations

import numpy as np

SPECK_PX = 5.0   # faces with a deposit drawn narrower than this (median) are specks
PATCH_PX = 12.0  # the side of a patch in the picture
#: ... unless more than this share of the faces have one: then they are a coloured surface, not specks, and are
#: drawn as they are (OpenFOAM's TJunction with 52 000 of 100 000 grains stuck, on nearly every face, was drawn
#: in patches under the note "sparse deposit")
DENSE_SHARE = 0.5


def speck_patches(centres, normals, areas, values, px_per_length: float):
    """(values averaged per patch, patch side) when the faces where ``values`` > 0 would be specks at
    ``px_per_length`` pixels per unit of the coordinates and are at most DENSE_SHARE of the faces, else None.
    NaN stays NaN where a patch is all NaN or zero; a patch with any positive value gets its area-weighted mean
    over all its faces."""
    values = np.asarray(values, float)
    positive = np.isfinite(values) & (values > 0)
    if not positive.any() or px_per_length <= 0 or positive.mean() > DENSE_SHARE:
        return None
    width = np.sqrt(np.asarray(areas, float)) * px_per_length
    if np.median(width[positive]) >= SPECK_PX:
        return None
    side = PATCH_PX / px_per_length
    normals = np.asarray(normals, float)
    facing = np.argmax(np.abs(normals), axis=1)
    sign = np.sign(normals[np.arange(len(normals)), facing]).astype(np.int64)
    cube = np.floor(np.asarray(centres, float) / side).astype(np.int64)
    keys = np.column_stack([cube, facing, sign])
    _, patch = np.unique(keys, axis=0, return_inverse=True)
    patch = patch.ravel()
    weight = np.bincount(patch, weights=areas)
    total = np.bincount(patch, weights=np.where(positive, values, 0.0) * areas)
    mean = total / np.maximum(weight, 1e-300)
    out = np.where(total[patch] > 0, mean[patch], np.nan)
    return out, side
