"""An OpenFOAM case whose rotor moves (a moving mesh, an MRF zone) is tracked frozen, its walls still: the run
says so (tracking.foam_dict.moving_parts), with what the case's dictionaries say moves.  The texts are the
mixerVesselAMI2D tutorial's dynamicMeshDict and the mixerVessel2D tutorial's MRFProperties (trimmed)."""

from tracking.foam_dict import moving_parts

DYNAMIC = """FoamFile { version 2.0; format ascii; class dictionary; object dynamicMeshDict; }
dynamicFvMesh   dynamicMotionSolverFvMesh;
motionSolver    solidBody;
cellZone        rotor;
solidBodyMotionFunction  rotatingMotion;
origin        (0 0 0);
axis          (0 0 1);
omega         6.2832; // rad/s
"""

MRF = """FoamFile { version 2.0; format ascii; class dictionary; object MRFProperties; }
MRF1
{
    cellZone    rotor;
    active      yes;
    nonRotatingPatches ();
    origin    (0 0 0);
    axis      (0 0 1);
    omega     104.72;
}
MRF2 { cellZone idle; active no; omega 5; }
MRF3 { cellZone fan; rpm 1500; }
"""


def test_a_moving_mesh_and_mrf_zones_are_named(tmp_path):
    (tmp_path / "constant").mkdir()
    assert moving_parts(tmp_path) == []
    (tmp_path / "constant" / "dynamicMeshDict").write_text(DYNAMIC)
    (tmp_path / "constant" / "MRFProperties").write_text(MRF)
    notes = moving_parts(tmp_path)
    assert len(notes) == 3
    assert notes[0].endswith("dynamicMeshDict: the mesh moves in the case (dynamicMotionSolverFvMesh, motionSolver "
                             "solidBody, solidBodyMotionFunction rotatingMotion, cellZone rotor, omega 6.2832 rad/s); "
                             "it is read as it stands at the time read and frozen, its walls taken as still, unless "
                             "[physics] rotating_zones = 'case' (a turned zone tracked in its frame: the frozen-rotor "
                             "model)")
    assert "cellZone rotor turns at 104.72 rad/s in the case (MRF)" in notes[1]
    assert "cellZone fan turns at 1500 rpm" in notes[2]  # and the zone switched off is not named


def test_a_static_mesh_says_nothing(tmp_path):
    (tmp_path / "constant").mkdir()
    (tmp_path / "constant" / "dynamicMeshDict").write_text("dynamicFvMesh   staticFvMesh;\n")
    assert moving_parts(tmp_path) == []


def test_the_run_notes_say_it(tmp_path):
    """The notes of a flow read from a case folder, and from its foamToVTK export lying in it, carry the moving
    parts (the pipeCyclic test case, given the mixerVesselAMI2D tutorial's dynamicMeshDict)."""
    import shutil
    from pathlib import Path

    from tracking import FlowField

    case = tmp_path / "pipe"
    shutil.copytree(Path(__file__).resolve().parents[1] / "data" / "openfoam_pipecyclic", case)
    (case / "constant" / "dynamicMeshDict").write_text(DYNAMIC)
    for source in (case, case / "VTK" / "openfoam_pipecyclic_241.vtm"):
        flow = FlowField.from_file(source, velocity="U", density=1.2, viscosity=1.8e-5, cache=False)
        assert sum("the mesh moves in the case" in n for n in flow.notes) == 1, flow.notes


def test_the_turned_zone_of_a_moving_mesh(tmp_path):
    """tracking.frame.read_mrf_zones of a case without MRFProperties: the zone its dynamicMeshDict turns."""
    from tracking.frame import read_mrf_zones

    (tmp_path / "constant").mkdir()
    (tmp_path / "constant" / "dynamicMeshDict").write_text(DYNAMIC)
    ((zone, frame),) = read_mrf_zones(tmp_path)
    assert zone == "rotor" and frame.omega == 6.2832 and frame.axis == (0.0, 0.0, 1.0)
