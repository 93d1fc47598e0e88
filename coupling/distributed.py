"""Track a run's chunks on a Dask cluster (optional: ``pip install -e ".[dask]"``).

``local:N`` starts a LocalCluster of N worker processes on this machine (one thread each; each worker's numba
threads share the cores: cores // N each); ``tcp://HOST:PORT`` connects to a running scheduler (``dask
scheduler`` and ``dask worker`` started by hand, or dask-jobqueue on SLURM/PBS: docs/large_clouds.md).

Start-up is paid once per worker, not per chunk: as soon as the workers are up, each builds the run's engine
(:func:`prepare`: the flow from the prepared-mesh cache when the cache directory is shared, the wall models,
the tracker, numba's kernels loaded), in parallel with the client building its own; every chunk then reuses it
(:func:`track_chunk`). The client checkpoints every chunk it receives and merges them in chunk order, so the
outputs are those of the in-process run, whatever the worker count.
"""

from __future__ import annotations

import os
import threading
import time

from bouncestick.errors import InputError

INSTALL = 'pip install -e ".[dask]" (or pip install "dask[distributed]")'


def parse_scheduler(text: str) -> tuple[str, object]:
    """('local', N) or ('address', 'tcp://host:port'); a bad value or missing dask is an InputError."""
    text = str(text).strip()
    if text.startswith("local:"):
        n = text[len("local:"):]
        if not n.isdigit() or int(n) < 1:
            raise InputError(f"--scheduler {text!r}: give local:N with N >= 1 worker processes")
        target = ("local", int(n))
    elif "://" in text and text.split("://", 1)[1]:
        target = ("address", text)
    else:
        raise InputError(f"--scheduler {text!r}: give local:N (a LocalCluster of N processes) or the address of a "
                         f"Dask scheduler, tcp://HOST:PORT")
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise InputError(f"--scheduler needs Dask: {INSTALL}") from None
    return target


class DaskSession:
    """The client (and, for ``local:N``, the LocalCluster) of one run. Created before the client builds its own
    engine: the workers are told to build theirs (:func:`prepare`) at once, so that start-up overlaps."""

    def __init__(self, target, spec):
        from dataclasses import replace

        from distributed import Client, LocalCluster

        kind, value = target
        self.cluster = None
        if kind == "local":
            threads = max(1, (os.cpu_count() or 1) // value)  # the workers share this machine's cores
            self.cluster = LocalCluster(n_workers=value, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=40)
            self.client = Client(self.cluster)
            # every worker registered before the preparations are pinned below: one that joins later would get
            # no engine of its own in advance (and, with few chunks, possibly no chunk)
            self.client.wait_for_workers(value, timeout=120)
        else:
            threads = None  # a worker's numba threads: its own NUMBA_NUM_THREADS (docs/large_clouds.md)
            try:
                self.client = Client(value, timeout=30)
            except (OSError, TimeoutError) as exc:
                raise InputError(f"--scheduler {value!r}: cannot connect to the Dask scheduler: {exc}") from None
        self.spec = replace(spec, threads=threads)
        self.t0 = time.perf_counter()
        self.spec_f = self.client.scatter(self.spec, broadcast=True)
        # one preparation per worker, pinned to it; chunks submitted later queue behind it on that worker
        self.ready = [self.client.submit(prepare, self.spec_f, key=f"bouncestick-prepare-{spec.key}-{i}",
                                         workers=[w], allow_other_workers=False, pure=False)
                      for i, w in enumerate(self.client.scheduler_info().get("workers", {}))]

    @property
    def workers(self) -> int:
        return max(1, len(self.client.scheduler_info().get("workers", {})))

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None


# ---------------------------------------------------------------------- in the worker processes
_ENGINE: dict = {}  # this worker's engine, by RunSpec.key (one run's at a time)
_LOCK = threading.Lock()  # a worker with several Dask threads builds one engine and tracks one chunk at a time
_BUILDS = [0]  # engines this process has built (tests: one per worker, whatever the number of chunks)


def _engine(spec):
    key = spec.key
    if key not in _ENGINE:
        from .engine import Engine

        _ENGINE.clear()
        _ENGINE[key] = Engine(spec)
        _BUILDS[0] += 1
    if spec.threads:  # numba's thread count is per calling thread: set it in the thread that runs the task
        from bouncestick import jit

        jit.set_num_threads(spec.threads)
    return _ENGINE[key]


def prepare(spec) -> float:
    """Build this worker's engine for the run (once): the flow, from the prepared-mesh cache when it has an
    entry; the wall models; the tracker (numba's kernels loaded from their cache). Returns the seconds taken."""
    t = time.perf_counter()
    with _LOCK:
        _engine(spec)
    return time.perf_counter() - t


def builds() -> int:
    return _BUILDS[0]


def track_chunk(spec, b0: int, b1: int) -> dict:
    """Track blocks [b0, b1) with this worker's engine (built by :func:`prepare`, or here if it was not)."""
    with _LOCK:  # the engine's wall models keep per-call state: one chunk at a time per process
        return _engine(spec).track(b0, b1)


# ---------------------------------------------------------------------- in the client
def run_on_dask(session: DaskSession, plan, ckpt, merger, progress, n_total) -> None:
    """Track the chunks of ``plan`` not yet in ``ckpt`` on the workers, at most two per worker in flight;
    checkpoint each result as it arrives and merge in chunk order."""
    from distributed import as_completed

    from .outputs import _die_here_for_tests
    from .run import _progress

    client, spec_f, key = session.client, session.spec_f, session.spec.key
    todo = [k for k in range(len(plan)) if not ckpt.has(k)]
    pending = {}  # results received out of order, merged when their turn comes
    nxt, done, t0 = 0, 0, time.perf_counter()
    queue = iter(todo)
    futures = as_completed()
    index = {}

    def submit():
        k = next(queue, None)
        if k is not None:
            f = client.submit(track_chunk, spec_f, *plan[k], key=f"bouncestick-chunk-{key}-{k}", pure=False)
            index[f.key] = k
            futures.add(f)

    for _ in range(2 * session.workers):
        submit()

    def merge_ready():
        nonlocal nxt, done
        while nxt < len(plan) and (nxt in pending or ckpt.has(nxt)):
            chunk = pending.pop(nxt) if nxt in pending else ckpt.load(nxt)
            merger.add(chunk)
            _die_here_for_tests(f"merged-{nxt + 1}")
            done += int(chunk["n"])
            nxt += 1
            _progress(done, n_total, merger.n_impacts, t0, progress)

    merge_ready()
    for f in futures:
        k = index.pop(f.key)
        chunk = f.result()
        f.release()
        ckpt.save(k, chunk)
        _die_here_for_tests(f"chunk-{k + 1}")
        pending[k] = chunk
        merge_ready()
        submit()
    merge_ready()
    if nxt != len(plan):
        raise RuntimeError(f"Dask run merged {nxt} of {len(plan)} chunks")
    if progress is not None:
        seconds = [f.result() for f in session.ready]  # raised already if a worker could not build its engine
        progress.write(f"\n{session.workers} Dask workers; engine built in {min(seconds):.1f}-{max(seconds):.1f} s "
                       "each (once per worker)\n" if seconds else "\n")
