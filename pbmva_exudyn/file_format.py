"""The header of saved results: kind, file-format version and package versions.

Every saved result (a :class:`~pbmva_exudyn.drivetrain.results.results.Result`, a sweep, a run-up
analysis, a design table) is one JSON document ``{"header": {...}, KIND: payload}``; in a
Result's NPZ the same document is the 0-d string array ``header``. The header names the kind,
the :data:`FORMAT_VERSION` it was written in and the versions of pbmva-exudyn, exudyn, numpy
and scipy that wrote it. A reader takes the format versions it knows (older ones stay
readable as long as their layout is) and raises one ValueError naming the file, the key and
the version of anything else. Format version 0 is a JSON file without a header, as the
commands wrote them before headers existed (``pbmva sweep --json``, ``optimize``'s
``table.json``, ``runup --json``).

Example
-------
>>> doc = document("sweep", {"settings": {}})
>>> doc["header"]["kind"], doc["header"]["format_version"], sorted(doc["header"]["versions"])
('sweep', 1, ['exudyn', 'numpy', 'pbmva-exudyn', 'scipy'])
>>> check_header("s.json", {"kind": "sweep", "format_version": 7}, "sweep", oldest=0)
Traceback (most recent call last):
...
ValueError: s.json: format_version = 7: this pbmva-exudyn (...) reads sweep files of format versions 0 to 1
"""

from __future__ import annotations

import contextlib
import importlib.metadata
import json

from .version import __version__

FORMAT_VERSION = 1
"""Version of the layout of every saved result [-]; raised when a layout changes so that an
older reader could misread it."""

HEADERLESS = 0
"""The format version of a JSON file without a header (written before headers existed)."""


def package_versions() -> dict:
    """Versions of pbmva-exudyn, exudyn, numpy and scipy (None for one not installed)."""
    versions = {"pbmva-exudyn": __version__}
    for name in ("exudyn", "numpy", "scipy"):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = None
    return versions


def document(kind: str, payload) -> dict:
    """``{"header": {kind, format_version, versions}, kind: payload}``, ready for JSON."""
    return {"header": {"kind": kind, "format_version": FORMAT_VERSION, "versions": package_versions()},
            kind: payload}


def check_header(path, header, kind: str, oldest: int = FORMAT_VERSION) -> int:
    """The format version of a header, after checking its kind and that it can be read.

    Parameters
    ----------
    path : str or Path
        Named in the error.
    header : dict
    kind : str
        The kind the caller reads.
    oldest : int
        Oldest format version the caller reads.

    Raises
    ------
    ValueError
        ``PATH: kind = ...`` for another kind, ``PATH: format_version = V: ...`` for a version
        outside ``oldest`` to :data:`FORMAT_VERSION`.
    """
    if not isinstance(header, dict):
        raise ValueError(f"{path}: header = {header!r}: must be a JSON object")
    if header.get("kind") != kind:
        raise ValueError(f"{path}: kind = {header.get('kind')!r}: not a {kind} file")
    version = header.get("format_version")
    if isinstance(version, bool) or not isinstance(version, int) or not oldest <= version <= FORMAT_VERSION:
        known = f"version {oldest}" if oldest == FORMAT_VERSION else f"versions {oldest} to {FORMAT_VERSION}"
        raise ValueError(f"{path}: format_version = {version!r}: this pbmva-exudyn ({__version__}) reads {kind} "
                         f"files of format {known}")
    return version


def read_json(path):
    """The JSON value of a file.

    Raises
    ------
    ValueError
        Naming the file, when it cannot be read or is not JSON.
    """
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as err:
        raise ValueError(f"{path}: cannot be read: {err.strerror or err}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{path}: not a JSON file: {err}") from None


def parse_document(path, doc, kind: str, headerless: bool = False) -> tuple[int, object]:
    """``(format version, payload)`` of a read document of ``kind``.

    ``headerless`` accepts a document without a header as the payload itself, of format
    version :data:`HEADERLESS`.
    """
    if isinstance(doc, dict) and "header" in doc:
        version = check_header(path, doc["header"], kind, HEADERLESS if headerless else FORMAT_VERSION)
        if kind not in doc:
            raise ValueError(f"{path}: {kind}: missing from this {kind} file (format version {version})")
        return version, doc[kind]
    if headerless:
        return HEADERLESS, doc
    raise ValueError(f"{path}: header: missing: not a {kind} file of pbmva-exudyn")


def read_document(path, kind: str, headerless: bool = False) -> tuple[int, object]:
    """:func:`parse_document` of a JSON file."""
    return parse_document(path, read_json(path), kind, headerless)


@contextlib.contextmanager
def decoding(path, kind: str, headerless: bool = False):
    """The payload of a JSON file of ``kind`` (:func:`read_document`), to decode inside
    :func:`reading`: ``with decoding(path, "sweep") as data: ...``."""
    version, payload = read_document(path, kind, headerless)
    with reading(path, kind, version):
        yield payload


@contextlib.contextmanager
def reading(path, kind: str, version: int):
    """Turn a missing key or a bad value met while decoding a payload into one ValueError
    naming the file, the key and the format version."""
    try:
        yield
    except KeyError as err:
        raise ValueError(f"{path}: {err.args[0]}: missing from this {kind} file (format version {version})") from None
    except (TypeError, ValueError, AttributeError, IndexError) as err:
        raise ValueError(f"{path}: not a readable {kind} file (format version {version}): {err}") from None
