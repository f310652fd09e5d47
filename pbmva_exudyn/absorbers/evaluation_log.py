"""Evaluations of PBMVA designs in batches, and their on-disk log.

One evaluation is one :func:`~pbmva_exudyn.absorbers.design_problem.simulate` of a
:class:`~pbmva_exudyn.absorbers.design_problem.DesignProblem`: one ``nominal`` scenario run of
the plant with a set of magnetic springs (on a :class:`~pbmva_exudyn.absorbers.map_design.MapProblem`,
one run per point of its grid, joined into one record). :class:`Evaluator` runs batches of them on a
``concurrent.futures`` executor, answers repeated designs from a cache, and appends every finished evaluation to a
JSON-lines :class:`EvaluationLog` (line-atomic and fsynced), so an interrupted study keeps
its work and a resumed one replays it without simulating again.

Example
-------
>>> from pbmva_exudyn.absorbers.design_problem import DesignProblem
>>> from pbmva_exudyn.drivetrain.files.model_file import load_model
>>> problem = DesignProblem.from_model(load_model("models/wind_turbine.toml"))
>>> log = EvaluationLog(None, problem.fingerprint)
>>> first, again = Evaluator(problem, log).evaluate([((25,), (600.0,), (-1.8,))] * 2)
>>> first is again and len(log.cache)  # the second is answered from the cache
1
"""

from __future__ import annotations

import json
import logging
import math
import threading
from pathlib import Path

from .design_problem import simulate
from ..files import JsonLines, read_json_lines
from ..parallel import completed, stop_pool

logger = logging.getLogger(__name__)


def design_key(orders, amplitudes, phases) -> str:
    """Cache key of a design: exact floats, so a replayed optimizer path hits it."""
    return json.dumps([[int(n) for n in orders], [float(a) for a in amplitudes], [float(p) for p in phases]])


def record_key(record) -> str:
    """:func:`design_key` of a logged record."""
    return design_key(record["orders"], record["amplitudes_Nm"], record["phases_rad"])


class EvaluationLog:
    """Append-only JSON-lines log of evaluations, one record a line, and its cache.

    The file is a :class:`~pbmva_exudyn.files.JsonLines`: each record is on disk, whole,
    before :meth:`append` returns, and a resumed log sets a damaged line (a crash cut it
    short) aside into ``<log>.corrupt``, so that its design is simulated again.

    Parameters
    ----------
    path : str or Path, optional
        The log file; without it the cache lives in memory only.
    fingerprint : str
        :attr:`DesignProblem.fingerprint`; records of other problems are not used.
    resume : bool
        Keep an existing file and load its records; otherwise start it afresh.

    Attributes
    ----------
    cache : dict
        :func:`design_key` -> record, of this problem.
    loaded : frozenset
        Keys that came from the file when it was opened.
    """

    def __init__(self, path=None, fingerprint: str = "", resume: bool = False):
        self.path = None if path is None else Path(path)
        self.fingerprint = fingerprint
        self._file = None if path is None else JsonLines(path, resume, _is_record)
        if self._file is not None and self._file.set_aside:
            logger.warning("%s: set %d damaged line(s) aside into %s; their designs are simulated again",
                           self.path, self._file.set_aside, self._file.corrupt)
        self.cache = {record_key(r): r for r in getattr(self._file, "records", ()) if r["problem"] == fingerprint}
        self.loaded = frozenset(self.cache)

    def append(self, record: dict):
        """Store a record, on disk before this returns."""
        record = dict(record, problem=self.fingerprint)
        self.cache[record_key(record)] = record
        if self._file is not None:
            self._file.append(record)

    def close(self):
        if self._file is not None:
            self._file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_RECORD_KEYS = ("orders", "amplitudes_Nm", "phases_rad", "metrics", "problem")


def _is_record(obj) -> bool:
    """Whether a logged JSON object is a whole record: its keys, a metrics dict, numbers for the design."""
    if not (all(k in obj for k in _RECORD_KEYS) and isinstance(obj["metrics"], dict)):
        return False
    try:
        record_key(obj)
    except (TypeError, ValueError):
        return False
    return True


def read_log(path) -> list:
    """Records of a log file; damaged lines (a last line cut short by a crash) are left out."""
    return read_json_lines(path, _is_record)


class Stopped(Exception):
    """Raised in the optimizer threads once the study is being stopped."""


class Evaluator:
    """Runs batches of designs on an executor, through the log's cache.

    Parameters
    ----------
    problem : DesignProblem
    log : EvaluationLog
    executor : concurrent.futures.Executor, optional
        Where simulations run (any object with ``submit``); inline without one.
    progress : tqdm-like, optional
        Gets ``update(1)`` per evaluation and the best cost as postfix (``best 13.31 kN``).
    on_evaluation : callable, optional
        Called with each newly simulated record after it was logged; an exception it
        raises (e.g. ``KeyboardInterrupt``) stops the study.
    cost : str
        Name in :data:`COSTS` shown as the best so far.
    own_executor : bool
        The executor is a process pool made for this evaluator: :meth:`stop` shuts it down
        (:func:`~pbmva_exudyn.parallel.stop_pool`), so that no simulation outlives the study.

    Thread safe: the optimizers of several configurations share one evaluator.
    """

    def __init__(self, problem, log, executor=None, progress=None, on_evaluation=None,
                 cost="contact_force_p2p", own_executor=False):
        self.problem, self.log, self.executor, self.own_executor = problem, log, executor, own_executor
        self.progress, self.on_evaluation = progress, on_evaluation
        self.cost_name, self.metric = cost, problem.metric(cost)
        self.simulations = 0
        self.cache_hits = 0
        self._best = math.inf
        self._lock = threading.Lock()
        self._stopped = threading.Event()
        self._pending = set()

    def evaluate(self, designs) -> list:
        """Records of ``designs``, each ``(orders, amplitudes, phases)``, in that order."""
        if self._stopped.is_set():
            raise Stopped
        keys = [design_key(*d) for d in designs]
        with self._lock:
            todo = {k: d for k, d in zip(keys, designs) if k not in self.log.cache}
            for k in keys:
                if k not in todo:
                    self.cache_hits += 1
                    self._tick(self.log.cache[k])
        points = self.problem.points
        if self.executor is None:
            for d in todo.values():
                self._finish(self.problem.combine([simulate(point, *d) for point in points]))
        elif todo:
            # every point of every design is one task: a map problem's points run in parallel too
            futures = {self.executor.submit(simulate, point, *d): (k, i)
                       for k, d in todo.items() for i, point in enumerate(points)}
            parts = {k: [None] * len(points) for k in todo}
            with self._lock:
                self._pending.update(futures)
            try:
                for future in completed(futures):
                    k, i = futures[future]
                    parts[k][i] = future.result()
                    if all(r is not None for r in parts[k]):
                        self._finish(self.problem.combine(parts[k]))
            finally:
                for future in futures:
                    future.cancel()
                with self._lock:
                    self._pending.difference_update(futures)
        return [self.log.cache[k] for k in keys]

    def cost(self, record) -> float:
        """The record's cost metric (``inf`` for a failed solve)."""
        return record["metrics"][self.metric]

    def stop(self):
        """Make every further :meth:`evaluate` raise :class:`Stopped`; cancel what has not started.

        An own pool is shut down at once: the simulations running get a short grace to finish
        (and be logged by the threads waiting for them), stragglers are terminated.
        """
        self._stopped.set()
        with self._lock:
            pending = list(self._pending)
        for future in pending:
            future.cancel()
        if self.own_executor:
            stop_pool(self.executor)

    def _finish(self, record):
        with self._lock:
            self.log.append(record)
            self.simulations += 1
            self._tick(record)
        if self.on_evaluation is not None:
            self.on_evaluation(record)

    def _tick(self, record):
        if self.progress is None:
            return
        self._best = min(self._best, self.cost(record))
        # a metric's name ends in its unit, N or Nm: shown in kN or kNm; a map cost is a ratio [-]
        unit = self.metric.rpartition("_")[2]
        best = f"{self._best / 1e3:.4g} k{unit}" if unit in ("N", "Nm") else f"{self._best:.4g}"
        self.progress.set_postfix_str(f"best {best}", refresh=False)
        self.progress.update(1)
