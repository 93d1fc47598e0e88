"""[physics] rotating_frame reaches the tracker (its Omega and origin in the push's parameters, its line in the run's
notes); bad tables and 'case' without an SRF case are refused by name."""

import numpy as np
import pytest

from coupling.engine import Engine, RunSpec
from coupling.scene import SceneError, load_scene
from tracking import push
from tracking.errors import InputError

from .conftest import channel_scene


def _scene(tmp_path, value):
    text = channel_scene().replace('drag = "stokes"', f'drag = "stokes"\nrotating_frame = {value}')
    text = text.replace("gravity = [0.0, -9.81, 0.0]\n", "")  # (gravity is not rotated with a frame: an error)
    (tmp_path / "s.toml").write_text(text)
    return load_scene(tmp_path / "s.toml")


def test_rotating_frame_from_the_scene(tmp_path):
    engine = Engine(RunSpec(_scene(tmp_path, "{ rpm = 600, axis = [0, 0, -2], origin = [0.1, 0, 0] }")))
    tr = engine.tracker
    assert tr.ip[push.IP_FRAME] == 1
    np.testing.assert_allclose(tr.fp[push.FP_OMX:push.FP_OMZ + 1], [0.0, 0.0, -20 * np.pi])
    np.testing.assert_allclose(tr.fp[push.FP_OX:push.FP_OZ + 1], [0.1, 0.0, 0.0])
    assert any(n.startswith("rotating frame: 62.8319 rad/s (600 rpm) about the axis (0, 0, -1)") for n in engine.notes)
    assert Engine(RunSpec(load_scene_plain(tmp_path))).tracker.ip[push.IP_FRAME] == 0


def load_scene_plain(tmp_path):
    (tmp_path / "p.toml").write_text(channel_scene())
    return load_scene(tmp_path / "p.toml")


@pytest.mark.parametrize("value, words", [
    ('"spinning"', "must be 'case' or a table"),
    ("{ omega = 10, rpm = 100 }", "give omega (rad/s) or rpm, one of them"),
    ("{ omega = 10, centre = [0, 0, 0] }", "unknown keys"),
    ("{ omega = 10, axis = [0, 0] }", "axis: three finite numbers"),
])
def test_bad_rotating_frame(tmp_path, value, words):
    with pytest.raises(SceneError, match="rotating_frame") as err:
        _scene(tmp_path, value)
    assert words in str(err.value)


def test_case_frame_needs_an_srf_case(tmp_path):
    """The channel is an OpenFOAM case without constant/SRFProperties: 'case' names the file it looked for."""
    with pytest.raises(InputError, match="SRFProperties not found"):
        Engine(RunSpec(_scene(tmp_path, '"case"')))


def test_gravity_with_a_frame_is_refused(tmp_path):
    text = channel_scene().replace('drag = "stokes"', 'drag = "stokes"\nrotating_frame = { omega = 1.0 }')
    (tmp_path / "g.toml").write_text(text)
    with pytest.raises(InputError, match="gravity is not rotated with the frame"):
        Engine(RunSpec(load_scene(tmp_path / "g.toml")))
