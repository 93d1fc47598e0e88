"""Injection as a CFD user expects it (issue 9, part 3): patch injection weighted by the faces' mass flux, at the
fluid velocity; wall_margin; explicit points shared by every diameter class, inline or from a file; every patch
typed (an OpenFOAM 'patch' the scene does not classify is an error); warnings as one line, once."""

import re
import warnings
from pathlib import Path

import meshio
import numpy as np
import pytest
from scipy import stats

from bouncestick_cli import main
from coupling.injection import _closest_distance, face_mass_flux, inject
from coupling.run import run_scene
from coupling.scene import SceneError, load_scene
from tracking import FlowField, Tracker, meshgen
from tracking.errors import PatchError

ROOT = Path(__file__).resolve().parents[2]
CHANNEL = ROOT / "tests/data/openfoam_channel"
NY, NZ, H = 8, 4, 0.5  # inlet x = 0: NY x NZ quads over y in [0, 1], z in [0, H]
Y0 = 2.5 / NY  # u_x = y - Y0: rows j = 0, 1 flow out, row 2 (centre y = Y0) has zero net flux, rows 3..7 flow in


def u_field(p):
    return np.column_stack([p[:, 1] - Y0, np.full(len(p), 0.1), np.zeros(len(p))])


def rho_field(p):
    return 1.0 + 2.0 * p[:, 2]


@pytest.fixture(scope="module")
def flow_file(tmp_path_factory):
    """A mixed-cell box (hexahedra at the inlet x = 0) with u = (y - Y0, 0.1, 0) and rho = 1 + 2 z, both linear,
    so that interpolation is exact and each face's mass flux is rho(c) (u(c) . n) A at its centre c."""
    m = meshgen.box((4, NY, NZ), lo=(0, 0, 0), hi=(1, 1, H), jitter=0.06, seed=2)
    tags = m.cell_data["patch"]
    m.cell_data = {"gmsh:physical": tags, "gmsh:geometrical": tags}
    m.point_data = {"U": u_field(m.points), "rho": rho_field(m.points)}
    path = tmp_path_factory.mktemp("inj") / "box.msh"
    meshio.write(path, m, file_format="gmsh22", binary=True)
    return path


@pytest.fixture(scope="module")
def flow(flow_file):
    return FlowField.from_file(flow_file, velocity="U", density="rho")


OPEN = {"-x": "inlet", "+x": "outlet", "-y": "symmetry", "+y": "symmetry", "-z": "symmetry", "+z": "symmetry"}
WALLED = {**OPEN, "-y": "wall", "+y": "wall"}


def particles(injection, diameters=(1e-6,), count=1000, seed=3):
    return {"diameters": list(diameters), "count": count, "injection": {"wall_margin": 0.0, **injection},
            "velocity": "fluid", "seed": seed}


def bins(pos):
    """(row j in y, column k in z) of points on the inlet; the inlet's quads are exactly these bins."""
    return np.floor(pos[:, 1] * NY).astype(int), np.floor(pos[:, 2] / H * NZ).astype(int)


def test_patch_injection_follows_the_mass_flux(flow):
    """20 000 particles over the 32 inlet faces: none on the 16 faces with outflow or zero net flux; on the 20
    others the counts match N * (face flux / patch flux): Pearson chi-square below its 99.9 % quantile (19
    degrees of freedom, 43.8), and every face within 4.5 binomial standard deviations sqrt(N p (1 - p)).
    The particles start at the fluid velocity."""
    tm = flow.mesh
    faces = np.flatnonzero(flow.face_patch == flow.patch_names.index("-x"))
    c = tm.face_centre[faces]
    exact = rho_field(c) * (c[:, 1] - Y0) * tm.face_area[faces]  # n = +x into the fluid
    assert np.allclose(face_mass_flux(flow, faces), exact, rtol=1e-9, atol=1e-15)
    n = 20_000
    pos, vel, diam, klass = inject(flow, particles({"patch": "-x"}, count=n), patch_types=OPEN)
    assert pos.shape == (n, 3) and np.all(pos[:, 0] > 0) and np.all(pos[:, 0] < 1e-4)
    j, k = bins(pos)
    observed = np.zeros((NY, NZ))
    np.add.at(observed, (j, k), 1)
    expected = np.zeros((NY, NZ))
    fj, fk = bins(c)
    np.add.at(expected, (fj, fk), np.clip(exact, 0, None))
    expected *= n / expected.sum()
    assert observed[: 3].sum() == 0, "faces with outflow or zero net flux got particles"
    assert np.all(expected[3:] > 0)
    o, e = observed[3:].ravel(), expected[3:].ravel()
    chi2 = float(((o - e) ** 2 / e).sum())
    assert chi2 < stats.chi2.ppf(0.999, o.size - 1), chi2
    p = e / n
    assert np.all(np.abs(o - e) <= 4.5 * np.sqrt(n * p * (1 - p))), (o - e) / np.sqrt(n * p * (1 - p))
    assert np.allclose(vel, u_field(pos), rtol=0, atol=1e-9)  # velocity = "fluid" (the default)


@pytest.mark.parametrize("patch, why", [("+y", "outflow"), ("-z", "zero flux")])
def test_patch_without_inflow_is_an_error(flow, patch, why):
    with pytest.raises(SceneError, match=rf"injection patch '\{patch}' has no inflow: .* kg/s over its \d+ faces"):
        inject(flow, particles({"patch": patch}), patch_types=OPEN)


def test_wall_margin_keeps_starts_off_the_walls(flow):
    """Walls at y = 0 and y = 1: every start is at least wall_margin + its radius from both, for each class."""
    d = [1e-3, 0.04]
    pos, _, diam, _ = inject(flow, particles({"patch": "-x", "wall_margin": 0.1}, d, count=3000),
                             patch_types=WALLED)
    gap = np.minimum(pos[:, 1], 1 - pos[:, 1])
    assert np.all(gap >= 0.1 + diam / 2)
    assert gap[diam == 0.04].min() < 0.1 + 0.02 + 0.01  # the region up to the margin is used
    with pytest.raises(SceneError, match=r"injection patch '-x': no start points are at least wall_margin \+ "
                                         r"particle radius = 0\.5 m from the walls"):
        inject(flow, particles({"patch": "-x", "wall_margin": 0.5 - 5e-7}), patch_types=WALLED)
    disk = {"centre": [0.5, 0.5, 0.25], "normal": [0.0, 1.0, 0.0], "radius": 0.2}  # in a plane y = 0.5
    pos, *_ = inject(flow, particles({"disk": disk, "wall_margin": 0.45}, count=200), patch_types=WALLED)
    assert np.all(np.abs(pos[:, 1] - 0.5) < 1e-12) and len(pos) == 200
    # explicit points are not moved: one that is too close is an error naming it and the wall
    pts = np.array([[0.5, 0.5, 0.25], [0.5, 0.05, 0.25]])
    with pytest.raises(SceneError, match=r"1 injection point\(s\) lie closer to a wall than wall_margin \(0\.1 m\) "
                                         r"\+ the largest particle radius \(5e-07 m\): point 1 \[0\.5, 0\.05, 0\.25\] "
                                         r"is 0\.05 m from wall patch '-y'"):
        inject(flow, particles({"points": pts, "wall_margin": 0.1}, count=2), patch_types=WALLED)


def test_distance_to_triangles_is_exact():
    """The point-triangle distance the margin uses, against a dense sampling of each triangle."""
    rng = np.random.default_rng(1)
    a, b, c = (rng.normal(size=(40, 3)) for _ in range(3))
    p = rng.normal(size=(40, 3)) * 2
    d = _closest_distance(p, a, b, c)
    uv = rng.random((20_000, 2))
    uv[uv.sum(axis=1) > 1] = 1 - uv[uv.sum(axis=1) > 1]
    edge = np.linspace(0, 1, 2001)[:, None]
    for i in range(40):
        s = np.concatenate([a[i] + uv[:, :1] * (b[i] - a[i]) + uv[:, 1:] * (c[i] - a[i]),
                            a[i] + edge * (b[i] - a[i]), b[i] + edge * (c[i] - b[i]), c[i] + edge * (a[i] - c[i])])
        sampled = np.linalg.norm(s - p[i], axis=1).min()
        assert d[i] <= sampled + 1e-12 and d[i] >= sampled - 2e-2 * np.linalg.norm(b[i] - a[i]), (i, d[i], sampled)


SCENE = """
[flow]
file = "{flow}"
density = "rho"
[boundaries]
inlets = ["-x"]
outlets = ["+x"]
walls = ["-y", "+y"]
symmetry = ["-z", "+z"]
[particles]
material = "quartz"
diameters = [1e-6, 2e-6, 3e-6]
{count}
injection = {injection}
[wall]
model = "stick"
[numerics]
max_time = 0.01
[output]
picture = false
"""
POINTS = np.array([[0.2, 0.5, 0.1], [0.4, 0.6, 0.2], [0.6, 0.7, 0.3]])


def write_scene(tmp_path, flow_file, injection, count="", name="scene.toml"):
    path = tmp_path / name
    path.write_text(SCENE.format(flow=flow_file.as_posix(), count=count, injection=injection))
    return path


def inline(points):
    return "{ points = [" + ", ".join(f"[{float(x)!r}, {float(y)!r}, {float(z)!r}]" for x, y, z in points) + "] }"


def test_points_same_starts_for_every_class_and_count(tmp_path, flow, flow_file):
    """Every diameter class starts from the same points, in order; a count that is a multiple of the points
    repeats them; without count, one particle per point and class."""
    scene = load_scene(write_scene(tmp_path, flow_file, inline(POINTS)))
    assert scene.particles["count"] == 3
    for count in (None, 6, 9):
        pos, vel, diam, klass = inject(flow, scene.particles, count=count, patch_types=OPEN)
        per = 3 if count is None else count
        for c in range(3):
            assert np.array_equal(pos[klass == c], np.tile(POINTS, (per // 3, 1)))
            assert np.all(diam[klass == c] == scene.particles["diameters"][c])
        assert np.allclose(vel, u_field(pos), atol=1e-12)
    res = run_scene(scene, output_dir=tmp_path / "out", count=6, progress=None)
    assert res.summary["injected"] == 18 and res.summary["fates"]["lost"] == 0


def test_count_not_a_multiple_of_the_points(tmp_path, capfd, flow_file):
    path = write_scene(tmp_path, flow_file, inline(POINTS), count="count = 4")
    with pytest.raises(SceneError, match=r"\[particles\] count = 4 is not a multiple of the 3 injection points: every "
                                         r"diameter class starts from each point count/3 times; give 3, 6, 9, \.\.\."):
        load_scene(path)
    path = write_scene(tmp_path, flow_file, inline(POINTS), count="count = 6")
    assert main(["run", str(path), "--count", "5", "--quiet"]) == 2
    out, err = capfd.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1, err
    assert "--count = 5 is not a multiple of the 3 injection points" in err and "Traceback" not in err
    assert not (tmp_path / "results").exists()


def test_points_file_csv_and_vtk(tmp_path, flow, flow_file):
    """points_file: a CSV with or without a header (a header picks the x, y, z columns), or any file pyvista reads
    (its points); the same starts as the inline points."""
    import pyvista as pv

    (tmp_path / "plain.csv").write_text("\n".join(",".join(repr(float(v)) for v in p) for p in POINTS) + "\n")
    rows = "".join(f"{i},{float(z)!r},{float(y)!r},{float(x)!r}\n\n" for i, (x, y, z) in enumerate(POINTS))
    (tmp_path / "header.csv").write_text("# start points\nid, z, y, x\n" + rows)
    pv.PolyData(POINTS).save(tmp_path / "starts.vtp")
    pv.PolyData(POINTS).cast_to_unstructured_grid().save(tmp_path / "starts.vtk")
    for name in ("plain.csv", "header.csv", "starts.vtp", "starts.vtk"):
        scene = load_scene(write_scene(tmp_path, flow_file, f'{{ points_file = "{name}" }}', count="count = 6"))
        assert np.array_equal(scene.particles["injection"]["points"], POINTS), name
        pos, _, _, klass = inject(flow, scene.particles, patch_types=WALLED)
        assert np.array_equal(pos[klass == 2], np.tile(POINTS, (2, 1))), name
    with pytest.raises(SceneError, match=r"count = 4 is not a multiple of the 3 injection points of starts\.vtp"):
        load_scene(write_scene(tmp_path, flow_file, '{ points_file = "starts.vtp" }', count="count = 4"))


@pytest.mark.parametrize("text, words", [
    ("x,y,z\n0.1,0.2,0.3\n0.1,abc,0.3\n", r"line 3: y = 'abc' is not a number"),
    ("0.1,0.2,0.3\n0.1,0.2\n", r"line 2 has 2 values, expected 3 \(x, y, z\): '0\.1,0\.2'"),
    ("0.1,0.2,0.3\n0.1,0.2,nan\n", r"line 2: z = 'nan' is not finite"),
    ("a,b,c\n0.1,0.2,0.3\n", r"line 1: the header \['a', 'b', 'c'\] does not name columns x, y, z"),
    ("# nothing\n\n", r"the file has no points"),
])
def test_points_file_errors_name_the_file_and_line(tmp_path, flow_file, text, words):
    (tmp_path / "starts.csv").write_text(text)
    with pytest.raises(SceneError, match=r"\[particles\.injection\] points_file 'starts\.csv': " + words):
        load_scene(write_scene(tmp_path, flow_file, '{ points_file = "starts.csv" }'))


def test_points_file_unreadable_or_missing(tmp_path, flow_file):
    (tmp_path / "bad.vtp").write_bytes(b"not a VTK file\x00\x01" * 30)
    with pytest.raises(SceneError, match=r"points_file 'bad\.vtp': cannot read the file"):
        load_scene(write_scene(tmp_path, flow_file, '{ points_file = "bad.vtp" }'))
    with pytest.raises(SceneError, match=r"points_file 'none\.csv': file not found"):
        load_scene(write_scene(tmp_path, flow_file, '{ points_file = "none.csv" }'))
    with pytest.raises(SceneError, match=r"wall_margin must be a number >= 0 \(m\), got -1"):
        load_scene(write_scene(tmp_path, flow_file, '{ patch = "-x", wall_margin = -1 }'))
    with pytest.raises(SceneError, match=r"exactly one of 'patch', 'points', 'points_file', 'disk'"):
        load_scene(write_scene(tmp_path, flow_file, '{ patch = "-x", points_file = "a.csv" }'))


def test_patch_injection_scene_runs(tmp_path, flow_file):
    """A scene with patch injection and wall_margin, end to end."""
    path = write_scene(tmp_path, flow_file, '{ patch = "-x", wall_margin = 0.05 }', count="count = 20")
    res = run_scene(load_scene(path), output_dir=tmp_path / "out", progress=None)
    assert res.summary["injected"] == 60 and res.summary["fates"]["lost"] == 0


CHANNEL_SCENE = f"""
[flow]
file = "{CHANNEL.as_posix()}"
[boundaries]
walls = ["walls"]
{{extra}}
[particles]
material = "quartz"
diameters = [1e-5]
count = 4
injection = {{{{ patch = "inlet" }}}}
[wall]
model = "stick"
[numerics]
max_time = 0.01
[output]
picture = false
"""


def test_unclassified_openfoam_patch_is_an_error(tmp_path, capfd):
    """The channel's inlet and outlet are OpenFOAM type 'patch': a scene that does not list them stops with
    exit 2 and one line naming them and the [boundaries] keys; the Python API raises a PatchError."""
    path = tmp_path / "s.toml"
    path.write_text(CHANNEL_SCENE.format(extra='outlets = ["outlet"]'))
    assert main(["run", str(path), "--quiet", "--output", str(tmp_path / "out")]) == 2
    out, err = capfd.readouterr()
    line = err.strip()
    assert len(line.splitlines()) == 1 and out == "", err
    assert re.search(r"patch 'inlet' \(OpenFOAM type patch\) of .*openfoam_channel is in no \[boundaries\] list: "
                     r"name each in \[boundaries\] inlets, outlets, walls, symmetry or periodic \(pairs\)", line), line
    assert "outlet" not in line.replace("outlets", "") and not (tmp_path / "out").exists()
    path.write_text(CHANNEL_SCENE.format(extra=""))
    assert main(["run", str(path), "--quiet", "--output", str(tmp_path / "out")]) == 2
    assert "patches 'inlet' (OpenFOAM type patch), 'outlet' (OpenFOAM type patch)" in capfd.readouterr().err
    flow = FlowField.from_file(CHANNEL)
    with pytest.raises(PatchError, match=r"patches 'inlet' \(OpenFOAM type patch\), 'outlet' \(OpenFOAM type patch\) "
                                         r"of .* have no type; give each one in patch_types") as info:
        Tracker(flow)
    assert info.value.untyped == {"inlet": "patch", "outlet": "patch"}
    types = flow.resolve_patch_types({"inlet": "inlet", "outlet": "outlet"})
    assert types == {"inlet": "inlet", "outlet": "outlet", "walls": "wall", "frontAndBack": "symmetry"}


def test_warnings_print_once_as_one_line(monkeypatch, capfd):
    """bouncestick's main() prints each warning message once, as 'bouncestick: warning: <message>', without the
    Python source line; the caller's warning settings are restored."""
    import coupling.cli

    def noisy(args):
        for _ in range(3):
            warnings.warn("the flow is strange\n  (twice)", stacklevel=1)
        warnings.warn("another thing", RuntimeWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(coupling.cli, "cmd_run", noisy)
    before = warnings.showwarning
    assert main(["run", "any.toml"]) == 0
    assert warnings.showwarning is before
    out, err = capfd.readouterr()
    assert err.splitlines() == ["bouncestick: warning: the flow is strange (twice)",
                                "bouncestick: warning: another thing"], err
    assert main(["run", "any.toml"]) == 0  # a second run in the same process says it again
    assert len(capfd.readouterr().err.splitlines()) == 2


def test_points_file_read_at_once_gives_what_the_line_reader_gives(tmp_path, monkeypatch):
    """A plain points file (numbers, or an x, y, z header first) is read by numpy at once; the same numbers bit
    for bit as the line-by-line reader, with and without a header that reorders the columns; anything else
    (a bad line, a comment, a non-finite value) is left to the line reader, which names the line at fault."""
    import coupling.scene as S

    rng = np.random.default_rng(5)
    P = rng.normal(size=(2000, 3)) * 10.0 ** rng.integers(-8, 3, (2000, 1))
    files = {"plain.csv": "".join(f"{float(a)!r},{float(b)!r},{float(c)!r}\n" for a, b, c in P),
             "header.csv": "id, z, y, x\n" + "".join(f"{i}, {float(c)!r},{float(b)!r} ,{float(a)!r}\n\n"
                                                     for i, (a, b, c) in enumerate(P))}
    for name, text in files.items():
        (tmp_path / name).write_text(text)
        assert S._points_csv_numbers(text) is not None, name
        fast = S._read_points_csv(tmp_path / name, name)
        monkeypatch.setattr(S, "_points_csv_numbers", lambda text: None)
        slow = S._read_points_csv(tmp_path / name, name)
        monkeypatch.undo()
        assert np.array_equal(fast, slow) and np.array_equal(fast, P), name
    for text in ("1,2,3\n4,5\n", "1,2,3,4\n", "1,2,nan\n", "x,y\n1,2\n", "# starts\n1,2,3\n", '"1",2,3\n', "\n\n"):
        assert S._points_csv_numbers(text) is None, text
