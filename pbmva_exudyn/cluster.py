"""Studies on a dask.distributed cluster: the ``workers=`` a study takes, from a LocalCluster on
this machine or from the scheduler of an existing cluster.

Sweeps, run-up batches, the optimizer and the design study take ``workers`` as a count or as
any ``concurrent.futures`` executor (:func:`~pbmva_exudyn.parallel.make_executor`);
:func:`executor` gives them the one the command line asks for (``--executor``, ``--scheduler``).
Every evaluation is one task whose result depends on its arguments alone, so a task that a
lost worker took with it is run again by the scheduler elsewhere, and the tables come out the
same as on the process pool.

dask and distributed are the optional extra ``cluster`` (``pip install 'pbmva-exudyn[cluster]'``);
this module imports them only when a dask executor is asked for.

Example
-------
>>> with executor("process", 2) as workers:
...     workers
2
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import signal
import threading

EXECUTORS = ("process", "dask")
"""Kinds of :func:`executor`: a process pool on this machine, or a dask cluster."""

CONNECT_TIMEOUT = 5.0
"""How long :func:`check_scheduler` and :func:`dask_client` try to reach a scheduler [s]."""

_PURE = False
"""dask's ``pure``: every submission is a task of its own, as on a process pool. With True dask would
hash each task's arguments (a whole drivetrain) into its key, and two equal submissions would share
one task, so that cancelling one cancelled the other."""


def check_executor(kind: str, scheduler: str | None = None):
    """Raise ValueError (one line, naming the option) for an unknown kind or a scheduler without dask.

    Example
    -------
    >>> check_executor("threads")
    Traceback (most recent call last):
    ...
    ValueError: --executor = 'threads': must be one of process, dask
    """
    if kind not in EXECUTORS:
        raise ValueError(f"--executor = {kind!r}: must be one of {', '.join(EXECUTORS)}")
    if scheduler is not None and kind != "dask":
        raise ValueError(f"--scheduler = {scheduler!r}: needs --executor dask")
    if kind == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise ValueError("--executor = 'dask': needs dask.distributed, the extra 'cluster' "
                             "(pip install 'pbmva-exudyn[cluster]')") from None


def _worker_version() -> str:
    """This package's version where it runs (a task: it fails on a worker that cannot import it)."""
    from .version import __version__

    return __version__


def _first_line(err) -> str:
    return str(err).strip().splitlines()[0] if str(err).strip() else ""


def _scheduler_error(address, reason) -> ValueError:
    return ValueError(f"--scheduler = {address!r}: {reason}")


def _parse(address: str) -> str:
    """The address as dask writes it (``tcp://host:port``); ValueError if it is not a TCP address with a port."""
    from distributed.comm.addressing import parse_address, parse_host_port, unparse_address

    if not isinstance(address, str) or not address.strip():
        raise _scheduler_error(address, "must be a scheduler address such as tcp://192.168.1.5:8786")
    address = address.strip()
    try:
        # tcp only: tls needs certificates this command line has no options for
        scheme, location = parse_address(address if "://" in address else f"tcp://{address}")
        host, port = parse_host_port(location)
        if scheme != "tcp" or not host or not 0 < port < 65536:
            raise ValueError
    except (TypeError, ValueError):
        raise _scheduler_error(address, "must be a scheduler address such as tcp://192.168.1.5:8786") from None
    return unparse_address(scheme, location)


async def _identity(address: str) -> dict:
    """What the server at ``address`` says it is (dask's ``identity`` call)."""
    from distributed.comm import connect

    comm = await connect(address)
    try:
        await comm.write({"op": "identity", "reply": True})
        return await comm.read()
    finally:
        await comm.close()


def _ask_identity(address: str, timeout: float) -> dict:
    """:func:`_identity` within ``timeout`` seconds, on a loop of its own in a thread of its own.

    dask's ``Client`` keeps its timeout while it connects but not while it waits for the
    first answer: a port that accepts and never answers would hold it for good. The thread
    lets this run also where the caller's thread already has an event loop.
    """
    answer = {}

    def ask():
        try:
            answer["identity"] = asyncio.run(asyncio.wait_for(_identity(address), timeout))
        except TimeoutError:
            pass
        except Exception as err:  # something that is not dask answered (a proxy, another protocol)
            answer["error"] = f"{type(err).__name__}: {_first_line(err)}"

    thread = threading.Thread(target=ask, name="pbmva-scheduler-check", daemon=True)
    thread.start()
    thread.join(timeout + 1.0)
    if "error" in answer:
        raise _scheduler_error(address, f"no dask scheduler there ({answer['error']})")
    if "identity" not in answer:
        raise _scheduler_error(address, f"no dask scheduler answered within {timeout:g} s")
    return answer["identity"]


def _connect(address: str, timeout: float):
    """A Client of the scheduler at ``address`` whose workers run this package's version; else ValueError."""
    from distributed import Client

    from .version import __version__

    address = _parse(address)
    kind = _ask_identity(address, timeout).get("type")
    if kind != "Scheduler":
        raise _scheduler_error(address, f"is a dask {kind or 'server'}, not a scheduler")
    try:
        client = Client(address, timeout=timeout, set_as_default=False)
    except (OSError, TimeoutError) as err:  # the scheduler went away since it answered
        raise _scheduler_error(address, f"no dask scheduler answered within {timeout:g} s "
                                        f"({_first_line(err)})") from None
    try:
        versions = client.run(_worker_version)
    except Exception as err:  # a worker without this package: every task would fail the same way
        client.close()
        raise _scheduler_error(address, f"a worker cannot import pbmva_exudyn ({type(err).__name__}: "
                                        f"{_first_line(err)})") from None
    other = {worker: v for worker, v in versions.items() if v != __version__}
    if other:
        client.close()
        worker, version = next(iter(other.items()))
        raise _scheduler_error(address, f"worker {worker} runs pbmva_exudyn {version}, this is {__version__}")
    return client


def check_scheduler(address: str, timeout: float = CONNECT_TIMEOUT) -> str:
    """Check that a dask scheduler answers at ``address`` and its workers can run the study.

    Parameters
    ----------
    address : str
        ``tcp://host:port`` or ``host:port`` of a ``dask scheduler``.
    timeout : float
        How long to try [s].

    Returns
    -------
    str
        The address as dask writes it.

    Raises
    ------
    ValueError
        One line naming ``--scheduler`` and the value: a malformed address, no scheduler
        answering within ``timeout``, a worker that cannot import this package or runs
        another version of it.

    Example
    -------
    >>> check_scheduler("tcp://host:port")
    Traceback (most recent call last):
    ...
    ValueError: --scheduler = 'tcp://host:port': must be a scheduler address such as tcp://192.168.1.5:8786
    """
    check_executor("dask", address)
    client = _connect(address, timeout)
    client.close()
    return _parse(address)


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, timeout: float = CONNECT_TIMEOUT):
    """A dask ``Client``: of the scheduler at ``scheduler``, or of a new LocalCluster on this machine.

    The LocalCluster has ``workers`` worker processes (default: the CPU count) of one thread
    each, as many simulations at a time as the process pool; it listens on 127.0.0.1 only and
    has no dashboard. It is closed with the block, and its workers with it; a cluster given by
    its address is left running.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the LocalCluster [-]; ignored with ``scheduler``.
    scheduler : str, optional
        Address of an existing cluster's scheduler (:func:`check_scheduler`).
    timeout : float
        How long to try to reach the scheduler [s].

    Example
    -------
    >>> with dask_client(2) as client:  # doctest: +SKIP
    ...     len(client.scheduler_info()["workers"])
    2
    """
    check_executor("dask", scheduler)
    if scheduler is not None:
        client = _connect(scheduler, timeout)
        try:
            yield client
        finally:
            client.close()
        return
    from distributed import Client, LocalCluster

    from .parallel import check_main_guard

    # a LocalCluster's worker processes run an unguarded script's top level again, as a pool's do
    check_main_guard(int(workers or os.cpu_count() or 1))
    # silent but for critical errors: a worker whose scheduler closes first logs a failed heartbeat as an
    # error, and a failed task reaches the study as its exception anyway. Without a dashboard the scheduler
    # still serves its health page, by default on port 8787 (with a warning when another cluster has it)
    with LocalCluster(n_workers=int(workers or os.cpu_count() or 1), threads_per_worker=1, processes=True,
                      host="127.0.0.1", dashboard_address=None, silence_logs=logging.CRITICAL,
                      scheduler_kwargs={"dashboard": False, "dashboard_address": "127.0.0.1:0"}) as cluster, \
            Client(cluster, set_as_default=False) as client:
        client.register_plugin(_ignore_interrupts())
        # each worker imports the package (numpy, exudyn) now, not inside the study's first evaluation
        client.run(_worker_version)
        yield client


def _ignore_interrupts():
    """A dask worker plugin: the worker process ignores SIGINT, also when restarted after a loss.

    A Ctrl-C at the terminal reaches the whole process group, the LocalCluster's workers too;
    the study alone is to stop (and then closes the cluster), not every worker with a
    ``KeyboardInterrupt`` traceback of its own. The plugin's ``setup`` runs in the worker's
    event loop, its main thread, where a handler can be set.
    """
    from distributed import WorkerPlugin

    class IgnoreInterrupts(WorkerPlugin):
        name = "pbmva-ignore-sigint"

        def setup(self, worker):
            signal.signal(signal.SIGINT, signal.SIG_IGN)

    return IgnoreInterrupts()


def workers_text(workers) -> str:
    """What runs a study's tasks, in words: ``"2 worker(s)"`` of a count, ``"a dask cluster of 2 worker(s)"``
    of a dask executor, the text itself of one stored so.

    Example
    -------
    >>> workers_text(2)
    '2 worker(s)'
    """
    if isinstance(workers, str):
        return workers
    if isinstance(workers, int):
        return f"{workers} worker(s)"
    client = getattr(workers, "_client", None)
    if client is not None:  # distributed's ClientExecutor
        return f"a dask cluster of {len(client.scheduler_info()['workers'])} worker(s)"
    return f"a {type(workers).__name__}"


def dask_executor(client):
    """The ``concurrent.futures`` executor of a dask ``client`` that studies take as ``workers``."""
    return client.get_executor(pure=_PURE)


@contextlib.contextmanager
def executor(kind: str = "process", workers: int | None = None, scheduler: str | None = None):
    """What to pass a study as ``workers``: the command line's ``--executor`` and ``--scheduler``.

    Parameters
    ----------
    kind : {"process", "dask"}
        ``"process"``: ``workers`` itself, so that each study makes (and on Ctrl-C stops) its
        own process pool as before. ``"dask"``: the executor of a dask cluster
        (:func:`dask_executor`).
    workers : int, optional
        Worker processes [-] (the process pool's, or the LocalCluster's); None leaves the
        choice to the study (process) or takes the CPU count (dask).
    scheduler : str, optional
        An existing cluster's scheduler (``--scheduler``); without it, a LocalCluster.

    Yields
    ------
    int or None or concurrent.futures.Executor

    Raises
    ------
    ValueError
        One line naming the option: an unknown kind, ``scheduler`` without dask, dask not
        installed, or a scheduler that cannot be used (:func:`check_scheduler`).

    Notes
    -----
    Ctrl-C with dask: the study cancels its futures that have not started and re-raises
    ``KeyboardInterrupt``; the evaluation log keeps every evaluation that had finished
    (``--resume`` continues from it). Leaving the block cancels whatever is left and closes
    the LocalCluster, whose worker processes end with it; simulations already running on an
    external cluster run to their end and their results are dropped.

    Example
    -------
    >>> with executor("dask", 2) as workers:  # doctest: +SKIP
    ...     rows = run_design_study(model, combinations="25", workers=workers)
    """
    check_executor(kind, scheduler)
    if kind == "process":
        yield workers
        return
    with dask_client(workers, scheduler) as client:
        pool = dask_executor(client)
        try:
            yield pool
        finally:
            pool.shutdown(wait=False)
