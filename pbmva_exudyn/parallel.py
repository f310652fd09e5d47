"""Where independent simulations run: in this process, a process pool or any executor.

Example
-------
>>> make_executor(1)
(None, False)
"""

from __future__ import annotations

import ast
import contextlib
import multiprocessing
import multiprocessing.forkserver
import multiprocessing.resource_tracker
import os
import signal
import threading
import time
import sys
import weakref
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from tqdm import tqdm

STOP_GRACE = 1.0
"""Seconds :func:`stop_pool` lets running tasks finish before it terminates their workers [s]."""

_POLL = 0.1
"""How often :func:`completed` looks for futures cancelled without notice [s]."""


def make_executor(workers, preload=()):
    """``(executor or None, whether the caller owns it)`` for ``workers``: a count or an Executor.

    The optimizer and the sweeps share it: 1 runs in the calling process, a larger count
    starts a process pool, and any object with ``submit`` (dask's ``client.get_executor()``,
    ``mpi4py.futures``) is used as it is.

    The pool's workers ignore SIGINT: a Ctrl-C reaches the whole process group, and the
    parent alone is to stop the run (:func:`stop_pool`). A worker interrupted inside the
    pool's queues would print a traceback and could die holding a queue lock, which hangs
    the pool's shutdown. The initializer is ``signal.signal`` itself, so that unpickling it
    imports nothing: a function of this package would import all of it (numpy, exudyn)
    before SIGINT is ignored. Before the initializer runs, a worker is shielded by the
    forkserver it is forked from, which starts with SIGINT blocked (:func:`_start_forkserver`).

    ``preload`` names the modules the workers' tasks import: the forkserver imports them once, when
    this starts it, and every worker is forked with them (scipy and exudyn alone are 2 s of CPU a
    worker otherwise, at its first task). A forkserver already running keeps the modules it started with.
    """
    if hasattr(workers, "submit"):
        return workers, False
    if workers == 1:
        return None, False
    check_main_guard(workers)
    # forkserver: the optimizer threads are already running when the pool starts its workers
    _start_forkserver(preload)
    pool = ProcessPoolExecutor(int(workers), mp_context=multiprocessing.get_context("forkserver"),
                               initializer=signal.signal, initargs=(signal.SIGINT, signal.SIG_IGN))
    _POOLS.add(pool)
    return pool, True


class MainGuardMissing(SystemExit):
    """A process pool asked for from a script's top level outside ``if __name__ == "__main__":``.

    A SystemExit, so that the script stops with the one line of the message and no traceback.
    """


def check_main_guard(workers):
    """Raise :class:`MainGuardMissing` if a pool of ``workers`` processes cannot start from here.

    The pool's workers start from multiprocessing's forkserver, and each first runs the main
    script's top level again, as module ``__mp_main__``, to find what the tasks may name. A
    script that starts the pool from its top level, not under ``if __name__ == "__main__":``,
    would start another pool in every worker: multiprocessing refuses that in the worker, and
    the parent sees its workers die (``BrokenProcessPool``) only after the script's work up to
    the pool has run a second time in each of them. So the main thread's stack is read here,
    in the parent, before anything starts: if it runs the top level of a main script that the
    workers would run again (multiprocessing's own rule: a file run as a script or a module
    run with ``-m`` other than a package's ``__main__``) at a line outside a main guard, the
    run stops at once with one line naming the guard to add. A count of 1, an executor and
    interactive sessions pass.

    Example
    -------
    >>> check_main_guard(2)  # a doctest runs under no script's top level
    """
    if hasattr(workers, "submit") or workers == 1:
        return
    line = _unguarded_main_line()
    if line is not None:
        path, number = line
        raise MainGuardMissing(
            f"pbmva: workers={workers!r} starts worker processes, which run the top level of {path} again: put "
            f'the script\'s code under if __name__ == "__main__": (line {number} is outside it), or pass workers=1')


def _unguarded_main_line():
    """``(path, line)`` of the main script's top level running in the main thread outside a main guard, or None."""
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    spec = getattr(getattr(main, "__spec__", None), "name", None)
    # multiprocessing.spawn runs neither a package's __main__ again nor IPython's
    if path is None or (spec or "").rpartition(".")[2] == "__main__" \
            or os.path.splitext(os.path.basename(path))[0] == "ipython":
        return None
    frame = sys._current_frames().get(threading.main_thread().ident)
    while frame is not None and not (frame.f_globals is vars(main) and frame.f_code.co_name == "<module>"):
        frame = frame.f_back
    if frame is None:
        return None
    try:
        with open(frame.f_code.co_filename, encoding="utf-8") as f:
            tree = ast.parse(f.read())
    except (OSError, SyntaxError, ValueError):
        return None
    line = frame.f_lineno
    guarded = any(node.body[0].lineno <= line <= node.body[-1].end_lineno for node in ast.walk(tree)
                  if isinstance(node, ast.If) and _is_main_test(node.test))
    return None if guarded else (frame.f_code.co_filename, line)


def _is_main_test(test) -> bool:
    """Whether an ``if`` test holds only where ``__name__ == "__main__"`` (either way round, or as one
    operand of an ``and``): a worker, which runs the top level as ``__mp_main__``, skips its block."""
    if isinstance(test, ast.BoolOp) and isinstance(test.op, ast.And):
        return any(_is_main_test(value) for value in test.values)
    if not (isinstance(test, ast.Compare) and len(test.ops) == 1 and isinstance(test.ops[0], ast.Eq)):
        return False
    sides = {ast.dump(test.left), ast.dump(test.comparators[0])}
    return sides == {ast.dump(ast.Name("__name__", ast.Load())), ast.dump(ast.Constant("__main__"))}


_POOLS = weakref.WeakSet()
"""The process pools :func:`make_executor` made, for :func:`interrupt_stops_pools`."""


def _start_forkserver(preload=()):
    """Start multiprocessing's forkserver (if it is not running) with SIGINT blocked, importing the
    modules ``preload`` names (with SIGINT still blocked).

    Every worker is forked from it and inherits the blocked signal, up to its initializer,
    which ignores SIGINT. A worker forked with Python's own handler instead, as the forkserver
    otherwise gives it back, turns a Ctrl-C during its start into a ``KeyboardInterrupt``
    traceback on the terminal (seen once in 52 interrupted studies). The mask is the calling
    thread's, so this works in any thread; a Ctrl-C meanwhile reaches another thread or waits.
    """
    # first the resource tracker the forkserver starts: it unblocks SIGINT when it has started
    multiprocessing.resource_tracker.ensure_running()
    multiprocessing.forkserver.set_forkserver_preload(list(preload))
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        multiprocessing.forkserver.ensure_running()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)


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


@contextlib.contextmanager
def interrupt_stops_pools():
    """Within the block, a Ctrl-C stops every pool of :func:`make_executor` at once (:func:`stop_pool`),
    then raises ``KeyboardInterrupt`` in the main thread as Python's own handler does.

    Python raises the interrupt wherever the main thread is, and not every such place stops
    the work: raised while the main thread starts the threads that wait on a pool (inside
    ``Thread.start``, before the code that would stop the pool on an interrupt is entered),
    it leaves those threads running, and the ``with ThreadPoolExecutor`` around them waits
    until they have finished their whole budget. With the pools stopped, every thread
    waiting on one gets its cancelled or broken futures within :data:`STOP_GRACE` and ends.

    The pools are stopped by a thread started here, not by the handler: the handler runs
    between two bytecodes of the main thread, which may hold a pool's lock at that moment.
    Outside the main thread (where no handler can be set) the block changes nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    wake, interrupted = threading.Event(), []

    def stop_pools():
        wake.wait()
        for pool in list(_POOLS) if interrupted else ():
            stop_pool(pool)

    def handler(signum, frame):
        interrupted.append(signum)
        wake.set()
        raise KeyboardInterrupt

    stopper = threading.Thread(target=stop_pools, name="pbmva-interrupt", daemon=True)
    stopper.start()
    previous = signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        wake.set()
        stopper.join()


def progress_bar(enabled, total, desc):
    return tqdm(total=total, unit="run", desc=desc, file=sys.stderr, dynamic_ncols=True,
                disable=not (enabled and sys.stderr.isatty()))


def map_tasks(function, tasks, workers, progress, desc):
    """``[function(*task) for task in tasks]``, on the executor of ``workers`` with a progress bar."""
    executor, own = make_executor(workers)
    results = [None] * len(tasks)
    with progress_bar(progress, len(tasks), desc) as bar:
        try:
            if executor is None:
                for i, task in enumerate(tasks):
                    results[i] = function(*task)
                    bar.update(1)
            else:
                futures = {executor.submit(function, *task): i for i, task in enumerate(tasks)}
                for future in completed(futures):
                    results[futures[future]] = future.result()
                    bar.update(1)
        except BaseException:
            # interrupted: an own pool stops at once, not after every running point
            if own:
                stop_pool(executor)
            raise
        finally:
            if own:
                executor.shutdown(wait=True, cancel_futures=True)
    return results
