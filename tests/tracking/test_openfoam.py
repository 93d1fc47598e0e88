"""The small OpenFOAM channel in tests/data/openfoam_channel: case folder and foamToVTK export."""

from pathlib import Path

import numpy as np
import pytest

from tracking import FlowField, Tracker

CASE = Path(__file__).resolve().parents[1] / "data" / "openfoam_channel"
VTK = CASE / "VTK"
pytestmark = pytest.mark.skipif(not (CASE / "case.foam").exists(), reason="openfoam_channel data missing")

OPEN = {"inlet": "inlet", "outlet": "outlet"}


@pytest.fixture(scope="module")
def case_flow():
    return FlowField.from_file(CASE, velocity="U", density=1.2, viscosity=1.8e-5)


@pytest.fixture(scope="module")
def vtk_flow():
    return FlowField.from_file(VTK / "openfoam_channel_215.vtk", velocity="U", density=1.2, viscosity=1.8e-5,
                               patch_files={p: VTK / p / f"{p}_215.vtk" for p in ("inlet", "outlet", "walls")})


def test_case_folder_patches_and_types(case_flow):
    f = case_flow
    assert f.n_cells == 400
    counts = {n: int(np.sum(f.face_patch == i)) for i, n in enumerate(f.patch_names)}
    assert counts == {"inlet": 10, "outlet": 10, "walls": 80, "frontAndBack": 800}
    # types from constant/polyMesh/boundary: wall -> wall, empty -> symmetry, patch -> must be given
    assert f.patch_file_types["walls"] == "wall" and f.patch_file_types["frontAndBack"] == "symmetry"
    assert Tracker(f, patch_types=OPEN, max_time=1.0).patch_types == {
        "inlet": "inlet", "outlet": "outlet", "walls": "wall", "frontAndBack": "symmetry"}
    # wall normals into the fluid
    sel = f.face_patch == f.patch_index("walls")
    y = f.face_centre[sel, 1]
    assert np.allclose(f.face_normal[sel, 1], np.where(y < 0.005, 1.0, -1.0))


def test_foamtovtk_export_matches_case(case_flow, vtk_flow):
    counts = {n: int(np.sum(vtk_flow.face_patch == i)) for i, n in enumerate(vtk_flow.patch_names)}
    # foamToVTK writes no file for the empty patch: those faces are unnamed (walls unless retyped)
    assert counts == {"inlet": 10, "outlet": 10, "walls": 80, "unnamed": 800}
    rng = np.random.default_rng(0)
    P = rng.uniform([0, 0, 0], [0.1, 0.01, 0.001], (200, 3))
    assert np.allclose(case_flow.velocity_at(P), vtk_flow.velocity_at(P), atol=1e-6)
    # the converged channel: centre-line speed grows towards the outlet, ~1.34 m/s there (README)
    u = case_flow.velocity_at([[0.0975, 0.005, 0.0005]])[0]
    assert u[0] == pytest.approx(1.34, abs=0.03)


@pytest.mark.parametrize("route", ["case", "vtk"])
def test_tracers_escape_and_heavy_particles_settle(case_flow, vtk_flow, route):
    flow = case_flow if route == "case" else vtk_flow
    types = dict(OPEN) if route == "case" else {**OPEN, "walls": "wall", "unnamed": "symmetry"}
    tr = Tracker(flow, patch_types=types, drag="schiller_naumann", gravity=(0, -9.81, 0), max_time=1.0)
    n = 50
    y0 = np.linspace(0.001, 0.009, n)
    X = np.column_stack([np.full(n, 0.002), y0, np.full(n, 0.0005)])
    small = tr.run(X, 1e-6, 1000.0)
    assert small.counts == {"active": 0, "stuck": 0, "escaped": n, "lost": 0}
    assert set(small.patch[small.fate == 2]) == {flow.patch_index("outlet")}
    # transit time of a tracer: integral of dx/u along its (nearly straight) path
    xs = np.linspace(0.002, 0.1, 400)
    mid = n // 2
    u = flow.velocity_at(np.column_stack([xs, np.full_like(xs, y0[mid]), np.full_like(xs, 0.0005)]))[:, 0]
    assert small.time[mid] == pytest.approx(np.trapezoid(1 / u, xs), rel=0.02)
    heavy = tr.run(X, 60e-6, 2500.0)
    assert heavy.counts["lost"] == 0 and heavy.counts["stuck"] == n
    assert set(heavy.patch) == {flow.patch_index("walls")}
    assert np.allclose(heavy.position[:, 1], 30e-6, atol=1e-7)  # touching the floor y = 0
    # the higher they start, the further downstream they land
    assert np.all(np.diff(heavy.position[:, 0]) > 0)


def test_all_force_models_with_rebounds_lose_nothing(case_flow):
    from tracking import Restitution

    rng = np.random.default_rng(11)
    tr = Tracker(case_flow, patch_types=OPEN, drag="schiller_naumann", gravity=(0, -9.81, 0), lift="saffman_mei",
                 magnus=True, rotational_drag=True, wall_models={"walls": Restitution(0.7, 0.9)}, courant=0.5,
                 max_time=0.5)
    n = 2000
    X = rng.uniform([0, 0, 0], [0.1, 0.01, 0.001], (n, 3))
    d = 10 ** rng.uniform(-7, -4, n)
    res = tr.run(X, d, rng.uniform(1000, 3000, n), spins=rng.normal(0, 1e3, (n, 3)))
    assert res.counts["lost"] == 0 and res.counts["stuck"] == 0
    assert len(res.impacts) > 0 and np.all(res.impacts.stuck == 0)
    inside = res.fate == 0
    y = res.position[inside, 1]
    assert np.all((y >= d[inside] / 2 * (1 - 1e-6)) & (y <= 0.01 - d[inside] / 2 * (1 - 1e-6)))


def test_boundary_types_of_patches_named_after_surface_regions(tmp_path):
    """snappyHexMesh names patches after the surface's regions (the motorBike tutorial's
    'motorBike_frt-fairing:001%1'): any OpenFOAM word is a patch name."""
    from tracking.flow import read_openfoam_boundary_types

    (tmp_path / "constant" / "polyMesh").mkdir(parents=True)
    (tmp_path / "constant" / "polyMesh" / "boundary").write_text("""FoamFile { version 2.0; format ascii;
    class polyBoundaryMesh; object boundary; }
3
(
    motorBike_frt-fairing:001%1 { type wall; inGroups 2(motorBikeGroup wall); nFaces 5309; startFace 10; }
    frontAndBack { type patch; nFaces 360; startFace 0; }
    side+1 { type symmetryPlane; nFaces 2; startFace 5319; }
)
""")
    assert read_openfoam_boundary_types(tmp_path) == {"motorBike_frt-fairing:001%1": "wall", "frontAndBack": None,
                                                      "side+1": "symmetry"}


def test_field_files_vtk_cannot_parse_are_named_in_a_note_not_printed(tmp_path, capfd, monkeypatch):
    """A time folder holding a file with an '#includeEtc' directive (as a tutorial's 0/ files do): VTK's reader
    leaves that field out and printed its error twice on stderr; now nothing is printed and one note names the
    file, its line and the reason, also when the flow comes from the cache."""
    import shutil

    monkeypatch.setenv("BOUNCESTICK_CACHE_DIR", str(tmp_path / "cache"))
    case = tmp_path / "channel"
    shutil.copytree(CASE, case, ignore=shutil.ignore_patterns("VTK*"))
    (case / "215" / "nut").write_text("""FoamFile { version 2.0; format ascii; class volScalarField; object nut; }
dimensions [0 2 -1 0 0 0 0];
internalField uniform 0;
boundaryField
{
    #includeEtc "caseDicts/setConstraintTypes"
    walls { type zeroGradient; }
}
""")
    capfd.readouterr()
    for expect in ("miss", "hit"):
        flow = FlowField.from_file(case)
        assert flow.cache_info["cache"] == expect
        notes = [n for n in flow.notes if "could not read" in n]
        assert len(notes) == 1 and "1 field file(s) of time 215" in notes[0]
        assert "nut (line 6: Unsupported directive includeEtc)" in notes[0]
        assert "nut" not in flow.volume.cell_data and "U" in flow.volume.cell_data
    err = capfd.readouterr().err
    assert "includeEtc" not in err and "ERR" not in err
