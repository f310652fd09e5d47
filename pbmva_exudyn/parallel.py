"""Where independent simulations run: in this process, a process pool or any executor.

Example
-------
>>> make_executor(1)
(None, False)
"""

from __future__ import annotations

import multiprocessing
import signal
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

STOP_GRACE = 1.0
"""Seconds :func:`stop_pool` lets running tasks finish before it terminates their workers [s]."""

_POLL = 0.1
"""How often :func:`completed` looks for futures cancelled without notice [s]."""


def make_executor(workers):
    """``(executor or None, whether the caller owns it)`` for ``workers``: a count or an Executor.

    The optimizer and the sweeps share it: 1 runs in the calling process, a larger count
    starts a process pool, and any object with ``submit`` (dask's ``client.get_executor()``,
    ``mpi4py.futures``) is used as it is.

    The pool's workers ignore SIGINT: a Ctrl-C reaches the whole process group, and the
    parent alone is to stop the run (:func:`stop_pool`). A worker interrupted inside the
    pool's queues would print a traceback and could die holding a queue lock, which hangs
    the pool's shutdown. The initializer is ``signal.signal`` itself, so that unpickling it
    imports nothing: a function of this package would import all of it (numpy, exudyn)
    before SIGINT is ignored.
    """
    if hasattr(workers, "submit"):
        return workers, False
    if workers == 1:
        return None, False
    # forkserver: the optimizer threads are already running when the pool starts its workers
    return ProcessPoolExecutor(int(workers), mp_context=multiprocessing.get_context("forkserver"),
                               initializer=signal.signal, initargs=(signal.SIGINT, signal.SIG_IGN)), True


def stop_pool(executor: ProcessPoolExecutor, grace: float = STOP_GRACE):
    """Shut a process pool down now (an interrupt, a failure): queued tasks are cancelled, running
    ones get ``grace`` seconds to finish, and workers still busy after that are terminated.

    A plain ``shutdown(wait=True)`` would wait for every running task however long it takes.
    Calling this again, or ``shutdown`` after it, does nothing more.
    """
    # the pool forgets its workers on shutdown; ProcessPoolExecutor has no public list of them
    processes = list((executor._processes or {}).values())
    executor.shutdown(wait=False, cancel_futures=True)
    deadline = time.monotonic() + grace
    for process in processes:
        process.join(max(0.0, deadline - time.monotonic()))
    for process in processes:
        if process.is_alive():
            process.terminate()


def completed(futures):
    """The futures as they finish, like ``as_completed``, but waiting in steps of :data:`_POLL` seconds.

    A pool shut down with ``cancel_futures`` (and ``Future.cancel`` itself) cancels a
    future without notifying ``as_completed``, which then waits for it forever; here it is
    yielded (its ``result()`` raises ``CancelledError``). And the kernel hands a Ctrl-C to
    any thread of the process: a main thread blocked in a plain wait would raise the
    ``KeyboardInterrupt`` only when the wait ends, a main thread waiting here within a step.
    """
    pending = set(futures)
    while pending:
        done, _ = wait(pending, timeout=_POLL, return_when=FIRST_COMPLETED)
        done |= {f for f in pending if f.done()}
        pending -= done
        yield from done
