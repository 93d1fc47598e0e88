"""deposition_profile.png with many wall patches (OpenFOAM's motorBike tutorial has 68): the walls with the most
stuck mass get a line each, the rest one line whose bins are area-weighted over all their rows."""

import numpy as np

from coupling.pictures.profiles import MAX_WALL_LINES, Profile, binned_profile, grouped_for_plot


def _wall(i, n=40):
    s = np.linspace(0.0, 1.0, n) + 0.001 * i
    area = np.full(n, 0.01 * (i + 1))
    mass = np.full(n, 1e-9 * i)
    return Profile(patch=f"w{i}", chain=0, kind="duct_distance", s=s, angle=None, length=1.0 + 0.001 * i,
                   columns={"area": area, "stuck_mass": mass, "stuck_mass_per_area": mass / area,
                            "stuck": np.full(n, 2.0)})


def test_many_walls_are_drawn_as_the_heaviest_and_the_rest_together():
    walls = [_wall(i) for i in range(12)]
    drawn = grouped_for_plot(walls)
    assert len(drawn) == MAX_WALL_LINES
    assert [p.patch for p in drawn[:-1]] == [f"w{i}" for i in (11, 10, 9, 8, 7, 6, 5)]
    rest = drawn[-1]
    assert rest.patch == "5 other walls" and len(rest.s) == 5 * 40 and np.all(np.diff(rest.s) >= 0)
    # its bins: the rest's stuck mass over the rest's area, bin by bin
    edges, binned = binned_profile(rest, ["stuck_mass_per_area"])
    rows = [w for w in walls if w.patch in {f"w{i}" for i in range(5)}]
    s = np.concatenate([w.s for w in rows])
    which = np.clip(np.searchsorted(edges, s, side="right") - 1, 0, len(edges) - 2)
    mass = np.bincount(which, weights=np.concatenate([w.columns["stuck_mass"] for w in rows]), minlength=len(edges) - 1)
    area = np.bincount(which, weights=np.concatenate([w.columns["area"] for w in rows]), minlength=len(edges) - 1)
    assert np.allclose(binned["stuck_mass_per_area"], mass / area, rtol=1e-12)
    assert grouped_for_plot(walls[:MAX_WALL_LINES]) == walls[:MAX_WALL_LINES]
