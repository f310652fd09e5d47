"""Regression tests on saved results, for pytest: :func:`assert_matches`.

Save a result once (:meth:`~pbmva_exudyn.drivetrain.results.results.Result.save`,
:func:`~pbmva_exudyn.analysis.analysis_files.save_sweep`,
:func:`~pbmva_exudyn.analysis.analysis_files.save_runup`,
:func:`~pbmva_exudyn.study.table_files.save_table`), keep the file with the tests, and compare
every fresh run with it. What is compared, and how metrics are named, is said in
:mod:`pbmva_exudyn.study.check`.

Example
-------
Objects compare as their files do (here two design tables' rows):

>>> reference = [{"orders": [25], "amplitudes_Nm": [1181.4], "reduction_percent": 59.41}]
>>> assert_matches([{"orders": [25], "amplitudes_Nm": [1183.0], "reduction_percent": 59.5}], reference)
>>> assert_matches([{"orders": [25], "amplitudes_Nm": [1250.0], "reduction_percent": 59.5}], reference)
Traceback (most recent call last):
...
AssertionError: the list against the list: 1 of 2 metrics out of tolerance (rtol 0.005)
  metric               value  reference  difference  drift [%]  status
  25/amplitudes_Nm/25   1250     1181.4        68.6     +5.807  OUT
"""

from __future__ import annotations

from .study.check import describe, compare, format_rows, summary


def assert_matches(result, reference, rtol: float = 0.005, metrics=None, *, atol: float = 0.0):
    """Assert that the metrics of a result match those of a reference within tolerance.

    Parameters
    ----------
    result, reference
        Result, Sweep, RunupAnalysis or design-table rows, or the path of a saved one (an NPZ
        or JSON result file, a sweep, run-up or design-table file); both of one kind.
    rtol : float
        Relative tolerance [-] (0.005: 0.5 %).
    metrics : str or sequence of str, optional
        Names of the metrics to compare, e.g. ``["contact_force_p2p_N", "order_amplitudes_N"]``
        (every order) or ``"order_amplitudes_N/25"``; default every metric of the reference.
    atol : float
        Absolute tolerance [unit of the metrics], added to ``rtol |reference|``
        (e.g. 0.5 points on a reduction in %).

    Raises
    ------
    AssertionError
        With the table of metric, value, reference, difference and drift of every metric out
        of tolerance (or missing in ``result``).
    ValueError
        For bad input: an unreadable file, kinds that differ, a metric name that names none.
    """
    rows = compare(result, reference, rtol, metrics, atol)
    failed = [r for r in rows if not r["ok"]]
    if failed:
        raise AssertionError(format_rows(failed, f"{describe(result)} against {describe(reference)}: {summary(rows)}"))
