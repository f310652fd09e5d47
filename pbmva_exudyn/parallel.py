"""Where independent simulations run: in this process, a process pool or any executor.

Example
-------
>>> make_executor(1)
(None, False)
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor


def make_executor(workers):
    """``(executor or None, whether the caller owns it)`` for ``workers``: a count or an Executor.

    The optimizer and the sweeps share it: 1 runs in the calling process, a larger count
    starts a process pool, and any object with ``submit`` (dask's ``client.get_executor()``,
    ``mpi4py.futures``) is used as it is.
    """
    if hasattr(workers, "submit"):
        return workers, False
    if workers == 1:
        return None, False
    # forkserver: the optimizer threads are already running when the pool starts its workers
    return ProcessPoolExecutor(int(workers), mp_context=multiprocessing.get_context("forkserver")), True
