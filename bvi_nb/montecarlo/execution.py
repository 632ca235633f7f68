"""Where chunks run: in this process, a named process pool, or any executor (dask's
``Client.get_executor()``); results are consumed in sample order whatever the completion
order."""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time
from collections.abc import Iterator
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed

__all__ = ["check_executor", "consume_in_order", "executor_scope", "exit_with_parent",
           "open_executor", "progress_bar", "run_in_order"]

def progress_bar(total: int, enabled: bool, desc: str):
    if not enabled:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # tqdm is an optional extra: run without a bar
        return None
    return tqdm(total=total, desc=desc, unit="sample")


def consume_in_order(executor: Executor, work, tasks: list, consume, bar) -> None:
    """Submit ``work(task)`` of every chunk to ``executor`` and ``consume`` the results in
    sample order (``bar``, if not None, advances by each task's ``count`` as it finishes)."""
    futures = [executor.submit(work, task) for task in tasks]
    index = {id(f): i for i, f in enumerate(futures)}
    ready: dict[int, tuple] = {}
    next_i = 0
    for fut in as_completed(futures):
        i = index.pop(id(fut))
        ready[i] = fut.result()
        futures[i] = None  # drop the future (and an executor's copy) once read
        if bar is not None:
            bar.update(tasks[i].count)
        while next_i in ready:  # accumulate in sample order only
            consume(*ready.pop(next_i))
            next_i += 1


def run_in_order(executor, work, tasks: list, consume, bar) -> None:
    """``work(task)`` of every task, in this process (``executor`` ``None`` or ``"none"``)
    or on it (:func:`executor_scope`), each result ``consume``-d in task order; ``bar``, if
    not None, advances by each task's ``count``."""
    with executor_scope(executor) as pool:
        if pool is None:
            for task in tasks:
                consume(*work(task))
                if bar is not None:
                    bar.update(task.count)
        else:
            consume_in_order(pool, work, tasks, consume, bar)


def check_executor(executor) -> None:
    """Refuse an ``executor`` that is not ``None``, ``"processes"``, ``"none"`` or an object
    with a ``submit`` method, naming the argument."""
    if isinstance(executor, str):
        if executor not in ("processes", "none"):
            raise ValueError(f"executor {executor!r} unknown; pass 'processes', 'none', None "
                             "or a concurrent.futures.Executor")
    elif executor is not None and not callable(getattr(executor, "submit", None)):
        raise ValueError(f"executor must be a concurrent.futures.Executor, 'processes', "
                         f"'none' or None, got {executor!r}")


def exit_with_parent(poll_seconds: float = 1.0) -> None:
    """Pool-worker initializer: make this process exit when its parent dies.

    On Linux ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` has the kernel kill the worker when its
    parent process goes; everywhere a daemon thread also polls ``os.getppid()`` every
    ``poll_seconds`` [s] and exits when the parent has changed (re-parented to init).
    """
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        with contextlib.suppress(Exception):
            import ctypes
            import signal

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    if os.getppid() != parent or parent == 1:  # the parent died before prctl took effect
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(poll_seconds)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="bvi_nb-parent-watchdog").start()


@contextlib.contextmanager
def executor_scope(executor: Executor | str | None) -> Iterator[Executor | None]:
    """The executor to submit work to, for the duration of a ``with`` block.

    ``"processes"`` opens a process pool (one worker per core, workers exit with this
    process) and shuts it down at the end of the block; ``"none"`` and ``None`` yield
    ``None`` (run in this process); an object with a ``submit`` method (a
    :class:`concurrent.futures.Executor`, a dask ``Client.get_executor()``) is yielded
    unchanged and left open. Functions that submit several runs (e.g.
    :func:`bvi_nb.paper.calibrate_pavements`) use it so that one named pool serves them all.
    The results do not depend on the choice: the samples and their arithmetic are the same.
    """
    check_executor(executor)
    if executor != "processes":
        yield None if executor == "none" else executor
        return
    pool = ProcessPoolExecutor(initializer=exit_with_parent)
    try:
        yield pool
    except BaseException:  # an error or an interrupt: drop the chunks not yet started
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


@contextlib.contextmanager
def open_executor(kind: str, workers: int) -> Iterator[Executor | None]:
    """Yield an executor for ``kind`` with ``workers`` workers, shut down at the end.

    ``"none"``: ``None`` (run in this process); ``"processes"``: a local process pool whose
    workers exit with this process; ``"dask-local"``: a loopback-only dask ``LocalCluster``
    of single-threaded worker processes (needs the ``parallel`` extra) and its client's
    executor. The numbers do not depend on the choice.
    """
    if kind == "none":
        yield None
    elif kind == "processes":
        with ProcessPoolExecutor(max_workers=workers, initializer=exit_with_parent) as pool:
            yield pool
    elif kind == "dask-local":
        try:
            from distributed import Client, LocalCluster
        except ImportError as err:  # pragma: no cover - optional extra
            raise ValueError(
                "executor 'dask-local' needs dask.distributed: "
                "python -m pip install -e \".[parallel]\"") from err
        import dask

        # dask's workers default to MALLOC_TRIM_THRESHOLD_=65536, which slows the solver's
        # per-step allocations by ~40 % (measured); leave malloc at its default
        with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_":
                              None}):
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None)
        with cluster, Client(cluster) as client:
            yield client.get_executor()
    else:
        raise ValueError(f"executor must be 'processes', 'dask-local' or 'none', got {kind!r}")

