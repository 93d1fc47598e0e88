"""[physics] near_wall_velocity reaches the tracker; a bad value is refused by name."""

import pytest

from coupling.engine import Engine, RunSpec
from coupling.scene import SceneError, load_scene
from tracking import push

from .conftest import channel_scene


def _scene(tmp_path, value):
    text = channel_scene().replace('drag = "stokes"', f'drag = "stokes"\nnear_wall_velocity = {value}')
    (tmp_path / "s.toml").write_text(text)
    return load_scene(tmp_path / "s.toml")


def test_near_wall_velocity_from_the_scene(tmp_path):
    assert Engine(RunSpec(_scene(tmp_path, '"quadratic"'))).tracker.ip[push.IP_NEARWALL] == 1
    assert Engine(RunSpec(_scene(tmp_path, '"linear"'))).tracker.ip[push.IP_NEARWALL] == 0
    with pytest.raises(SceneError, match="near_wall_velocity"):
        _scene(tmp_path, '"cubic"')
