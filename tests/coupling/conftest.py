"""Shared scene text for the coupling tests."""

import re
import signal
from pathlib import Path

CHANNEL = Path(__file__).resolve().parents[1] / "data" / "openfoam_channel"

_CHANNEL_SCENE = """
[flow]
file = "{file}"
viscosity = 1.8e-5
[boundaries]
walls = ["walls"]
inlets = ["inlet"]
outlets = ["outlet"]
[particles]
material = "dust"
diameters = [20e-6, 40e-6]
count = 60
injection = {{ patch = "inlet" }}
mass_flow_rate = 2e-6
[physics]
drag = "stokes"
gravity = [0.0, -9.81, 0.0]
[wall]
model = "stick"
[numerics]
max_time = 0.5
[output]
picture = false
[materials.dust]
youngs_modulus = 70e9
poisson_ratio = 0.17
density = 2600.0
"""


def channel_scene(file=None, **keys) -> str:
    """Dust settling in the real OpenFOAM channel (tests/data/openfoam_channel) onto its stick walls; ``keys``
    replace the count, diameters, max_time or mass_flow_rate lines."""
    return _with_keys(_CHANNEL_SCENE.format(file=file or CHANNEL.as_posix()), keys)


def _with_keys(text: str, keys: dict) -> str:
    """The scene text with the first line of each key replaced by ``key = value``."""
    for key, value in keys.items():
        text = re.sub(rf"^{key} = .*$", f"{key} = {value}", text, count=1, flags=re.M)
    return text


HOT_BEND = Path(__file__).resolve().parents[1] / "data" / "openfoam_squarebendhot"

_HOT_BEND_SCENE = """
[flow]
file = "{file}"
density = "rho"
viscosity = {{ law = "sutherland" }}
[boundaries]
walls = ["walls"]
outlets = ["outlet"]
inlets = ["inlet"]
[particles]
material = "quartz"
diameters = [1e-6, 2e-6, 20e-6]
count = 20
injection = {{ patch = "inlet" }}
[wall]
model = "stick"
[numerics]
max_time = 0.05
[output]
directory = "{output}"
picture = false
"""


def hot_bend_scene(output, file=None, **keys) -> str:
    """Quartz in the compressible squareBend tutorial's hot air (tests/data/openfoam_squarebendhot, its case
    folder unless ``file``), density = "rho" and Sutherland's viscosity from the case, onto stick walls; ``keys``
    replace the viscosity, diameters or count lines."""
    return _with_keys(_HOT_BEND_SCENE.format(file=file or HOT_BEND.as_posix(), output=Path(output).as_posix()), keys)


def sigint_as_on_a_terminal() -> None:
    """preexec_fn of a run that the test stops with SIGINT: Ctrl-C's default disposition in the child. A shell
    starts background jobs (``cmd &``, nohup, some CI runners) with SIGINT ignored, and the child inherits that:
    Python then installs no KeyboardInterrupt handler and the signal does nothing."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
