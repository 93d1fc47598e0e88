"""Where the seconds of a ``bouncestick run`` go: ``bouncestick run SCENE --profile`` (and
benchmarks/bench_startup.py) time the driver's steps and print a start-up breakdown.

Timers are wrapped around the functions that do each step (the flow's read, preparation and cache, the tracker's
set-up, the load of the ahead-of-time kernel module or numba's loading of cached kernels and any compiling,
the push, the wall model, the outputs, the
pictures) for the duration of one run, like a profiler, and removed after it; a step that does not happen in a
run (e.g. the read on a cache hit) is not listed. Imports are timed from the start of the process (Linux: the
process start time in /proc) to the start of the command.
"""

from __future__ import annotations

import os
import time

LABELS = {"hash_s": "flow: cache: hash the files", "load_s": "flow: cache: load the entry",
          "prepare_s": "flow: read + prepare", "store_s": "flow: cache: store the entry"}
ORDER = ["imports (process start to command)", "scene: read and check", "flow (total)", "flow: read files",
         "flow: prepare: tet decomposition", "flow: prepare: patches", "flow: prepare: locator grid",
         "flow: read + prepare", "flow: cache: hash the files", "flow: cache: load the entry",
         "flow: cache: store the entry", "tracker set-up", "kernels: load the ahead-of-time module",
         "numba: load cached kernels", "numba: compile",
         "injection", "tracking (total)", "tracking: push", "tracking: wall model", "outputs: deposition map",
         "outputs: write files", "pictures: plotting imports", "pictures: drawing", "run (total)",
         "process so far"]


def since_process_start() -> float | None:
    """Seconds since this process started (Linux /proc), None where that is not known."""
    try:
        with open("/proc/self/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        start = int(fields[19]) / os.sysconf("SC_CLK_TCK")  # field 22: start time after boot, clock ticks
        with open("/proc/uptime") as f:
            return max(float(f.read().split()[0]) - start, 0.0)
    except (OSError, ValueError, IndexError):
        return None


class RunProfile:
    """Context manager: timers around the steps of the runs made inside it. ``times`` {step: seconds}."""

    def __init__(self, pictures: bool = True):
        self.times: dict[str, float] = {}
        self.pictures = pictures
        self._undo: list = []
        self._flows: list = []
        self._in_flow = False
        self._compile_log = None

    # ------------------------------------------------------------------ timers
    def _patch(self, owner, name, wrapper):
        original = owner.__dict__[name] if isinstance(owner, type) else getattr(owner, name)
        self._undo.append((owner, name, original))
        setattr(owner, name, wrapper)

    def _timed(self, owner, name, label, only_in_flow=False):
        if not hasattr(owner, name):  # the driver changed: time what exists
            return
        fn = getattr(owner, name)
        times = self.times

        def wrapper(*a, **k):
            if only_in_flow and not self._in_flow:
                return fn(*a, **k)
            t = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                times[label] = times.get(label, 0.0) + time.perf_counter() - t

        self._patch(owner, name, wrapper)

    def __enter__(self):
        import tracking.flow as FL
        import tracking.push as K
        from bouncestick import aot, jit
        from tracking import Tracker

        from . import run as R

        load_flow = R.load_flow

        def flow_wrapper(*a, **k):
            self._in_flow = True
            t = time.perf_counter()
            try:
                flow = load_flow(*a, **k)
                self._flows.append(flow)
                return flow
            finally:
                self.times["flow (total)"] = self.times.get("flow (total)", 0.0) + time.perf_counter() - t
                self._in_flow = False

        self._patch(R, "load_flow", flow_wrapper)
        for name in ("_read_volume_file", "read_multiblock", "read_openfoam_case", "_read_surfaces"):
            self._timed(FL, name, "flow: read files")
        self._timed(FL, "decompose", "flow: prepare: tet decomposition")
        self._timed(FL.FlowField, "_assign_patches", "flow: prepare: patches")
        self._timed(FL.Grid, "build", "flow: prepare: locator grid", only_in_flow=True)
        self._timed(Tracker, "__init__", "tracker set-up")
        self._timed(K, "push", "tracking: push")
        from . import chunks as CH
        from . import injection as INJ

        self._timed(INJ.Injector, "block", "injection")
        self._timed(R, "_run_in_process", "tracking (total)")  # chunks tracked, checkpointed, merged
        self._timed(CH.Merger, "deposition", "outputs: deposition map")
        for name in ("write_collection", "_trajectory_lines"):
            self._timed(R, name, "outputs: write files")
        from .surface import SurfaceMesh

        self._timed(SurfaceMesh, "save", "outputs: write files")  # a run writes its .vtp files without VTK
        if jit.MODE == "jit":
            from numba.core import caching

            self._timed(caching.Cache, "load_overload", "numba: load cached kernels")
        else:  # numba is not imported (a call the module lacks would import it: "numba: compile" then says so)
            self._timed(aot.Module, "extension", "kernels: load the ahead-of-time module")
        draw = R._pictures
        times = self.times

        def pictures(*a, **k):
            t = time.perf_counter()
            # what every run's pictures import: matplotlib's figure on an Agg canvas (a 2-D section is drawn with
            # it too, coupling/pictures/section.py); a 3-D map's VTK and pyvista.plotting count as drawing
            import matplotlib.backends.backend_agg  # noqa: F401
            import matplotlib.figure  # noqa: F401

            times["pictures: plotting imports"] = time.perf_counter() - t
            t = time.perf_counter()
            draw(*a, **k)
            times["pictures: drawing"] = time.perf_counter() - t

        self._patch(R, "_pictures", pictures if self.pictures else (lambda *a, **k: None))
        self._recorder = self._compile_log = None
        if jit.MODE == "jit":
            from numba.core import event

            self._recorder = event.install_recorder("numba:compile")
            self._compile_log = self._recorder.__enter__()
        return self

    def __exit__(self, *exc):
        if self._recorder is not None:
            self._recorder.__exit__(None, None, None)
        for owner, name, original in reversed(self._undo):
            setattr(owner, name, original)
        self._undo.clear()
        compile_s, depth, start = 0.0, 0, 0.0
        events = self._compile_log.buffer if self._compile_log is not None else ()
        for ts, ev in events:  # outermost compilations only (a kernel compiles its callees)
            if ev.is_start:
                if depth == 0:
                    start = ts
                depth += 1
            else:
                depth -= 1
                if depth == 0:
                    compile_s += ts - start
        if self._compile_log is not None:
            self.times["numba: compile"] = compile_s
        info = self.cache_info
        for k, label in LABELS.items():
            if k in info:
                self.times[label] = info[k]
        return False

    @property
    def cache_info(self) -> dict:
        return dict(self._flows[0].cache_info) if self._flows else {}

    def add_wall_model(self, summary: dict) -> None:
        """The wall model's share of the tracking, from the run's summary (its impacts per second)."""
        rate = summary.get("wall_model_impacts_per_s")
        self.times["tracking: wall model"] = summary["impacts"] / rate if rate else 0.0

    def table(self) -> str:
        """The breakdown, one step a line, in the order a run does them."""
        keys = [k for k in ORDER if k in self.times] + [k for k in self.times if k not in ORDER]
        width = max(len(k) for k in keys) + 2
        lines = [f"start-up breakdown (seconds; flow cache: {self.cache_info.get('cache', 'n/a')})"]
        lines += [f"  {k:<{width}}{self.times[k]:8.2f}" for k in keys]
        return "\n".join(lines)


__all__ = ["RunProfile", "since_process_start"]
