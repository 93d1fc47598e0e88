"""The ``bouncestick`` command: the plugin's commands (impact, sweep, surrogate: :mod:`bouncestick.cli`) and the
scene commands (run, show: :mod:`coupling.cli`), and ``compile`` (every kernel a run needs, once after installing:
:mod:`bouncestick_cli.compile`).

This package sits above the three packages (bouncestick <- tracking <- coupling): it is the one place that
imports all of them, so that the plugin never imports the packages built on it. ``python -m bouncestick_cli``
is the same command as the ``bouncestick`` console script.

>>> sorted(make_parser()._subparsers._group_actions[0].choices)
['compile', 'impact', 'run', 'show', 'surrogate', 'sweep']
"""

from __future__ import annotations

import bouncestick.cli as plugin_cli


def make_parser():
    from coupling.cli import add_commands as scene_commands

    from .compile import add_command as compile_command

    return plugin_cli.make_parser(scene_commands, compile_command, description="where sand and dust stick in "
                                  "gas-turbine parts: wall impacts (impact, sweep, surrogate), scenes (run, show) "
                                  "and compile (the kernels, once after installing)")


def main(argv: list[str] | None = None) -> int:
    return plugin_cli.main(argv, make_parser())


__all__ = ["main", "make_parser"]
