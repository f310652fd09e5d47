"""Every docstring example of the package runs and prints what it says."""

import doctest
import importlib
import pkgutil

import pytest

import pbmva_exudyn

MODULES = sorted(m.name for m in pkgutil.walk_packages(pbmva_exudyn.__path__, "pbmva_exudyn.")
                 if m.name not in ("pbmva_exudyn.__main__",))


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name, monkeypatch):
    # examples refer to models/... relative to the repository root
    monkeypatch.chdir(pbmva_exudyn.__path__[0] + "/..")
    module = importlib.import_module(name)
    assert doctest.testmod(module, optionflags=doctest.ELLIPSIS).failed == 0
