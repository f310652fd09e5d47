"""Files the tool writes: atomic writes, JSON with numpy values, line-atomic JSON-lines logs, output
paths checked before a run, and the lock of an output folder that a long run holds.

Example
-------
>>> check_figure_path("fig9.png")
>>> check_figure_path("fig9.pdf")
Traceback (most recent call last):
...
ValueError: figure 'fig9.pdf': must end in .png or .svg (or have no suffix for both)
"""

from __future__ import annotations

import contextlib
import glob
import json
import logging
import os
import tempfile
import time
from pathlib import Path

import numpy as np

FIGURE_SUFFIXES = ("", ".png", ".svg")
"""Suffixes of a figure path: PNG, SVG, or none for both."""

LOCK_NAME = ".pbmva.lock"
"""The lock file of an output folder in use (:func:`folder_lock`); it holds the pid of its run."""

_FRESH_LOCK_S = 5.0
"""A lock without a pid younger than this is being written by its run, an older one is stale [s]."""

_held = set()
"""Lock files this process holds: a lock with this pid that is not among them is stale (a pid reused)."""

logger = logging.getLogger(__name__)


class FolderInUse(OSError):
    """Another run holds the lock of an output folder."""


def write_atomic(path, write):
    """Call ``write(tmp_path)`` then rename onto ``path``, so a reader never sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    # lower case: numpy adds ".npz" to a temporary ending in ".NPZ" and leaves this one empty
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix.lower())
    os.close(fd)
    # mkstemp makes the file private; results are ordinary files
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        # with the temporary, whatever a writer made of its name (numpy's savez adds .npz to a path without)
        for leftover in Path(tmp).parent.glob(glob.escape(Path(tmp).name) + "*"):
            leftover.unlink()


def write_json(path, data):
    """Write JSON atomically (numpy scalars and arrays allowed)."""
    def encode(obj):
        if isinstance(obj, np.ndarray):
            return obj.tolist()
        if isinstance(obj, np.generic):
            return obj.item()
        raise TypeError(f"not JSON serialisable: {type(obj).__name__}")

    def write(tmp):
        with open(tmp, "w") as f:
            json.dump(data, f, indent=2, default=encode)
            f.write("\n")
    write_atomic(path, write)


def _json_lines(data: bytes, valid) -> list:
    """``(line, object or None)`` per non-blank line, each ending in a newline; None for a damaged line:
    cut short, not a JSON object, or one ``valid`` refuses."""
    lines = [line + b"\n" for line in data.splitlines() if line.strip()]
    out = []
    for line in lines:
        try:
            obj = json.loads(line)
        except ValueError:  # bad JSON or bad bytes
            obj = None
        out.append((line, obj if isinstance(obj, dict) and valid(obj) else None))
    return out


def read_json_lines(path, valid=lambda obj: True) -> list:
    """The objects of a JSON-lines file; damaged lines (see :class:`JsonLines`) are left out."""
    return [obj for _, obj in _json_lines(Path(path).read_bytes(), valid) if obj is not None]


class JsonLines:
    """An append-only JSON-lines file: one JSON object a line, each on disk, whole, once appended.

    A line is one ``write`` (of the whole line and its newline) to a file opened with
    ``O_APPEND``, then an fsync: a crash leaves at most the last line cut short. Reopened
    with ``resume``, damaged lines (cut short, not a JSON object, or one that ``valid``
    refuses) are appended to ``<path>.corrupt`` and the file is rewritten without them,
    ending in a newline, so that the next line does not join one cut short.

    Parameters
    ----------
    path : str or Path
    resume : bool
        Keep the file's objects (``records``) and append to it; otherwise empty it.
    valid : callable
        ``valid(obj)`` is False for an object that is not a whole record.

    Attributes
    ----------
    records : list
        The objects of a resumed file.
    set_aside : int
        Damaged lines moved to ``corrupt`` (the path ``<path>.corrupt``) when it was opened.
    """

    def __init__(self, path, resume: bool = False, valid=lambda obj: True):
        self.path = Path(path)
        self.corrupt = self.path.with_name(self.path.name + ".corrupt")
        self.records, self.set_aside = [], 0
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if resume and self.path.exists():
            self.records = self._repair(valid)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_APPEND | (0 if resume else os.O_TRUNC), 0o666)

    def _repair(self, valid) -> list:
        data = self.path.read_bytes()
        lines = _json_lines(data, valid)
        damaged = [line for line, obj in lines if obj is None]
        if damaged:
            with open(self.corrupt, "ab") as f:
                f.writelines(damaged)
                f.flush()
                os.fsync(f.fileno())
        self.set_aside = len(damaged)
        if damaged or not data.endswith(b"\n"):
            kept = b"".join(line for line, obj in lines if obj is not None)
            write_atomic(self.path, lambda tmp: Path(tmp).write_bytes(kept))
        return [obj for _, obj in lines if obj is not None]

    def append(self, obj):
        """Write ``obj`` as one line; on disk before this returns."""
        line = (json.dumps(obj) + "\n").encode()
        written = os.write(self._fd, line)
        os.fsync(self._fd)
        if written != len(line):
            raise OSError(f"{self.path}: wrote {written} of the {len(line)} bytes of a line (disk full?)")

    def close(self):
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _check_suffix(path, suffixes, what):
    if Path(path).suffix.lower() not in suffixes:
        named = " or ".join(s for s in suffixes if s)
        raise ValueError(f"{what} {str(path)!r}: must end in {named}"
                         + (" (or have no suffix for both)" if "" in suffixes else ""))


def check_figure_path(path):
    """Raise ValueError unless ``path`` is None or ends in .png, .svg or nothing (both)."""
    if path is not None:
        _check_suffix(path, FIGURE_SUFFIXES, "figure")


def _check_writable(folder: Path, what: str):
    """Raise ValueError unless files can be made in ``folder`` (tried: permissions alone mislead root)."""
    if not folder.is_dir():
        raise ValueError(f"{what}: {str(folder)!r} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(dir=folder, prefix=".pbmva-probe-")
    except OSError as err:
        raise ValueError(f"{what}: cannot write into {str(folder)!r} ({err.strerror})") from None
    os.close(fd)
    os.unlink(probe)


def check_output_file(path, suffixes, option):
    """Raise ValueError, naming ``option`` and ``path``, unless the file can be written there.

    Checked before a run: the suffix (one of ``suffixes``; ``""`` means one file per other
    suffix), that no folder stands where a file goes, and that its folder exists and takes files.
    """
    what = f"{option} {str(path)!r}"
    if not str(path).strip():
        raise ValueError(f"{option}: the path is empty")
    path = Path(path)
    _check_suffix(path, suffixes, option)
    for target in [path] if path.suffix else [path.with_suffix(s) for s in suffixes if s]:
        if target.is_dir():
            raise ValueError(f"{what}: {str(target)!r} is a folder")
    if not path.parent.exists():
        raise ValueError(f"{what}: the folder {str(path.parent)!r} does not exist")
    _check_writable(path.parent, what)


def check_output_folder(path, option):
    """Raise ValueError, naming ``option`` and ``path``, unless ``path`` is or can be made a writable folder."""
    what = f"{option} {str(path)!r}"
    if not str(path).strip():
        raise ValueError(f"{option}: the path is empty")
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{what}: not a folder")
    _check_writable(next(p for p in (path, *path.parents) if p.exists()), what)


def earlier_output(folder) -> list:
    """Names in an output folder other than its lock, sorted (an earlier run's files)."""
    folder = Path(folder)
    return sorted(p.name for p in folder.iterdir() if p.name != LOCK_NAME) if folder.is_dir() else []


@contextlib.contextmanager
def folder_lock(folder):
    """Hold the lock of an output folder while the body runs; a second run on the folder is refused.

    The lock ``folder/.pbmva.lock`` is made with ``O_CREAT | O_EXCL``, so that of two runs
    starting at once only one gets it, and holds the pid of its run. A lock whose process
    is gone (killed, the machine restarted) is stale: it is taken over with a warning. The
    folder is made if missing, and removed again if the run leaves it empty.

    Raises
    ------
    FolderInUse
        (an OSError) naming the folder and the pid of the run holding it.
    """
    folder = Path(folder)
    made = [p for p in (folder, *folder.parents) if not p.exists()]
    folder.mkdir(parents=True, exist_ok=True)
    lock = folder / LOCK_NAME
    try:
        _acquire(lock)
        _held.add(lock.resolve())
        try:
            yield folder
        finally:
            _held.discard(lock.resolve())
            lock.unlink(missing_ok=True)
    finally:
        for p in made:  # innermost first; a folder holding anything stays
            try:
                p.rmdir()
            except OSError:
                break


def _acquire(lock: Path):
    for _ in range(2):
        try:
            fd = os.open(lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            pid = _lock_pid(lock)
            if _in_use(lock, pid):
                holder = "another process (its lock is being written)" if pid is None else f"process {pid}"
                raise FolderInUse(f"{lock.parent} is in use by {holder}: wait for that run to end, or remove "
                                  f"{lock} if it is no pbmva run") from None
            logger.warning("%s: took over the stale lock of %s, which is no longer running", lock.parent,
                           "a process" if pid is None else f"process {pid}")
            lock.unlink(missing_ok=True)
            continue
        with os.fdopen(fd, "w") as f:
            f.write(f"{os.getpid()}\n")
        return
    raise FolderInUse(f"{lock.parent} is in use: another run took its stale lock {lock} at the same moment")


def _lock_pid(lock: Path) -> int | None:
    try:
        pid = int(lock.read_text().strip())
    except (OSError, ValueError):
        return None
    return pid if pid > 0 else None


def _in_use(lock: Path, pid: int | None) -> bool:
    """Whether the run that made ``lock`` (pid ``pid``, None if unreadable) still holds it."""
    if pid is None:
        try:
            return time.time() - lock.stat().st_mtime < _FRESH_LOCK_S
        except FileNotFoundError:  # released meanwhile
            return False
    if pid == os.getpid():
        return lock.resolve() in _held
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # a process of another user
        return True
    return True
