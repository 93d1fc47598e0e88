"""foamToVTK's exports as a user points at them: ParaView's ``.series`` files, a JSON list of the files of a time
series (``VTK/<case>.vtm.series`` or, with ``-legacy``, ``VTK/<case>.vtk.series``), whose flow is the file of the
latest time or of the time asked for; and the legacy export's patches, one file per patch and time beside the
internal mesh (``VTK/<patch>/<patch>_<time>.vtk``).

foamToVTK v1912's legacy series names its files ``"_282"`` instead of ``"pitzDaily_282.vtk"``; an entry whose
file does not exist is then looked for as ``<series name without .vtk.series><entry name>.vtk`` beside it.
"""

from __future__ import annotations

import json
import os

from .errors import FlowFieldError

SUFFIX = ".series"


def series_entry(path: str, time: float | None = None) -> tuple[str, float, int]:
    """(the file of the series' latest time, or of ``time``; that time; the number of times)."""
    try:
        with open(path) as f:
            doc = json.load(f)
        files = [(str(e["name"]), float(e["time"])) for e in doc["files"]]
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise FlowFieldError(f"{path}: not a readable ParaView .series file (JSON with \"files\": [{{\"name\", "
                             f"\"time\"}}, ...]): {exc}") from None
    if not files:
        raise FlowFieldError(f"{path}: the series lists no files")
    if time is None:
        name, t = max(files, key=lambda e: e[1])
    else:
        match = [e for e in files if abs(e[1] - time) <= 1e-9 * max(1.0, abs(time))]
        if not match:
            raise FlowFieldError(f"{path}: no file at time {time:g}; the series has times "
                                 f"{', '.join(f'{t:g}' for _, t in files)}")
        name, t = match[0]
    folder = os.path.dirname(os.path.abspath(path))
    target = os.path.join(folder, name)
    if not os.path.exists(target):  # foamToVTK's legacy series: "_282" for "<case>_282.vtk"
        stem, ext = os.path.splitext(os.path.basename(path)[: -len(SUFFIX)])
        guess = os.path.join(folder, stem + name + ext)
        if not os.path.exists(guess):
            raise FlowFieldError(f"{path}: its file for time {t:g}, {name!r}, does not exist (looked for {target!r} "
                                 f"and {guess!r})")
        target = guess
    return target, t, len(files)


def legacy_patch_files(path: str) -> dict[str, str]:
    """{patch: file} of a foamToVTK ``-legacy`` export's internal mesh ``VTK/<case>_<time>.vtk``: every folder
    beside it holding ``<folder>_<time>.vtk``; {} for any other file."""
    folder, name = os.path.split(os.path.abspath(path))
    stem, ext = os.path.splitext(name)
    if ext.lower() != ".vtk" or "_" not in stem:
        return {}
    suffix = stem[stem.rindex("_"):]  # "_282"
    out = {}
    for entry in sorted(os.listdir(folder)):
        candidate = os.path.join(folder, entry, entry + suffix + ext)
        if os.path.isdir(os.path.join(folder, entry)) and os.path.exists(candidate):
            out[entry] = candidate
    return out
