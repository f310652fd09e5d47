"""Files the tool writes: atomic writes, JSON with numpy values, figure paths.

Example
-------
>>> check_figure_path("fig9.png")
>>> check_figure_path("fig9.pdf")
Traceback (most recent call last):
...
ValueError: figure 'fig9.pdf': must end in .png or .svg (or have no suffix for both)
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

_FIGURE_SUFFIXES = ("", ".png", ".svg")


def write_atomic(path, write):
    """Call ``write(tmp_path)`` then rename onto ``path``, so a reader never sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    # mkstemp makes the file private; results are ordinary files
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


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


def check_figure_path(path):
    """Raise ValueError unless ``path`` is None or ends in .png, .svg or nothing (both)."""
    if path is not None and Path(path).suffix.lower() not in _FIGURE_SUFFIXES:
        raise ValueError(f"figure {str(path)!r}: must end in .png or .svg (or have no suffix for both)")
