"""Shared test set-up."""

import logging

import pytest


@pytest.fixture(autouse=True)
def _package_logger_as_imported():
    """Every test starts with the package logger as a library user has it: a CLI test that ran ``main``
    in this process has set it to not propagate (the command line owns stderr), which hides its
    records from ``caplog`` in the tests after it."""
    package = logging.getLogger("pbmva_exudyn")
    state = package.propagate, package.level, list(package.handlers)
    package.propagate, package.handlers[:] = True, []
    package.setLevel(logging.NOTSET)
    yield
    package.propagate, package.handlers[:] = state[0], state[2]
    package.setLevel(state[1])
