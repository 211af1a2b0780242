"""Where the units of a batch run: in this process, in a local pool of
processes, or on a Dask cluster.  Each executor yields the manifest entries
as the units finish."""

from __future__ import annotations

import logging
import os
import signal
from collections import deque

from .errors import BatchError
from .signals import children_ignore_sigint, pool_unit, worker_init
from .unit import draw_mesh, error_message, failed


def run_serial(units):
    for u in units:
        yield draw_mesh(u)


def run_pool(units, workers, target=None):
    """A pool of ``workers`` spawned processes, at most ``workers`` units in
    flight.  When a worker dies (crash, out of memory), the units it may have
    held are run again one at a time; one that kills its worker alone is
    recorded as failed.  ``target`` (default: a unit's drawing) is what each
    worker runs on a unit."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    target = target or pool_unit
    ctx = multiprocessing.get_context("spawn")  # never fork a process that may hold Embree threads
    width = max(1, min(workers, len(units)))

    def make():
        return ProcessPoolExecutor(max_workers=width, mp_context=ctx, initializer=worker_init,
                                   initargs=(os.getpid(),))

    def submit(u):
        with children_ignore_sigint():  # workers start inside submit
            running[ex.submit(target, u)] = u

    pending, alone = deque(units), deque()
    running, isolated = {}, False
    ex = make()
    try:
        while pending or alone or running:
            if alone:
                if not running:
                    u = alone.popleft()
                    submit(u)
                    isolated = True
            else:
                isolated = False
                while pending and len(running) < width:
                    u = pending.popleft()
                    submit(u)
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            broken = []
            for f in finished:
                u = running.pop(f)
                try:
                    yield f.result()
                except BrokenProcessPool:
                    broken.append(u)
                except Exception as exc:
                    yield failed(u, error_message(exc))
            if broken:
                wait(list(running))  # a broken pool fails every unit in flight
                broken += list(running.values())
                running.clear()
                ex.shutdown(wait=True)
                ex = make()
                if isolated:
                    for u in broken:
                        yield failed(u, "the worker process died while drawing this mesh "
                                        "(it crashed or was killed, e.g. for lack of memory)")
                else:
                    alone.extend(broken)
    except BaseException:
        for p in list(getattr(ex, "_processes", {}).values()):  # Ctrl-C: workers stop their unit
            try:
                os.kill(p.pid, signal.SIGINT)
            except (OSError, AttributeError):
                pass
        raise
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def import_dask():
    """``dask.distributed``, or a ``BatchError`` that says how to install it."""
    try:
        from dask import distributed
    except ImportError as exc:
        raise BatchError(f"scheduler= needs Dask: pip install 'linegeo[dask]' (or 'dask[distributed]'); {exc}") \
            from None
    return distributed


def dask_client(scheduler, workers):
    """A ``dask.distributed.Client``: of a new ``LocalCluster`` for
    ``"local"``, else of the running scheduler at that address; and the
    function that closes it (and the cluster)."""
    distributed = import_dask()
    if scheduler == "local":
        with children_ignore_sigint():
            cluster = distributed.LocalCluster(n_workers=max(1, workers or 1), threads_per_worker=1,
                                               processes=True, dashboard_address=None,
                                               silence_logs=logging.ERROR)  # not each cancelled task
        client = distributed.Client(cluster)

        def close():
            try:
                client.close()
            finally:
                cluster.close()
        return client, close
    try:
        client = distributed.Client(scheduler, timeout="20s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise BatchError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    return client, client.close


def run_dask(units, client):
    """The units as tasks of a Dask cluster, biggest first."""
    distributed = import_dask()
    futures = {}
    try:
        for i, u in enumerate(units):
            f = client.submit(draw_mesh, u, pure=False, priority=len(units) - i,
                              key=f"linegeo-batch-{u.name}-{os.urandom(4).hex()}")
            futures[f] = u
        for f in distributed.as_completed(list(futures)):
            try:
                yield f.result()
            except Exception as exc:  # the worker died (KilledWorker), or linegeo is missing there
                yield failed(futures[f], error_message(exc))
    finally:
        client.cancel(list(futures))
