"""Design table files: the rows of :func:`~pbmva_exudyn.study.design_study.run_design_study`
(paper Table 3) saved as JSON with a header and loaded back.

The file is the document of :mod:`pbmva_exudyn.file_format` (kind ``"design_table"``) around
the list of rows; :func:`load_table` also reads the headerless ``table.json`` that
``pbmva optimize`` writes (format version 0). Saving is atomic.

Example
-------
>>> import tempfile
>>> rows = [{"orders": [25], "amplitudes_Nm": [1181.4], "phases_rad": [-1.006], "reduction_percent": 59.41}]
>>> path = tempfile.mkdtemp() + "/table.json"
>>> save_table(rows, path)
>>> load_table(path) == rows
True
"""

from __future__ import annotations

from ..file_format import decoding, document
from ..files import write_json


def save_table(rows, path):
    """Write design-table rows (dicts with at least ``orders``) as a JSON file with a header."""
    write_json(path, document("design_table", list(rows)))


def load_table(path) -> list:
    """The rows of a file of :func:`save_table` or of ``pbmva optimize``'s ``table.json``.

    Raises
    ------
    ValueError
        Naming the file and the format version, for a file that is no list of rows with orders.
    """
    with decoding(path, "design_table", headerless=True) as rows:
        if not isinstance(rows, list) or not all(isinstance(r, dict) and isinstance(r["orders"], list) for r in rows):
            raise ValueError("must be a list of rows, each with its orders")
    return rows
