"""The API reference (``docs/build.py``) builds without problems and covers every module."""

import importlib.util
import pkgutil
from pathlib import Path

import pytest

import pbmva_exudyn

DOCS = Path(__file__).resolve().parents[1] / "docs"

# pdoc leaves out every module with a part that starts with "_" (__main__ would run the CLI);
# walking the package, not listing files, keeps this right when modules move into sub-packages.
MODULES = [pbmva_exudyn.__name__] + sorted(
    m.name for m in pkgutil.walk_packages(pbmva_exudyn.__path__, pbmva_exudyn.__name__ + ".")
    if not any(part.startswith("_") for part in m.name.split(".")))


def _load_build():
    spec = importlib.util.spec_from_file_location("docs_build", DOCS / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The output folder of one build and the problems it reported."""
    out = tmp_path_factory.mktemp("html")
    return out, _load_build().build(out)


def test_builds_without_problems(site):
    _, problems = site
    assert problems == []


def test_index_and_one_page_per_module(site):
    out, _ = site
    assert (out / "index.html").is_file()
    missing = [name for name in MODULES if not (out / (name.replace(".", "/") + ".html")).is_file()]
    assert missing == []


def test_public_names_rendered(site):
    out, _ = site
    html = "\n".join(page.read_text(encoding="utf-8") for page in out.rglob("*.html"))
    for name in ("Drivetrain", "GearMesh", "load_model", "nominal", "OperatingPoint"):
        assert f'id="{name}"' in html, name


def test_package_page_states_the_conventions(site):
    out, _ = site
    page = (out / (pbmva_exudyn.__name__ + ".html")).read_text(encoding="utf-8")
    for phrase in ("Conventions", "rad/s", "per revolution of a chosen shaft", "damping_basis"):
        assert phrase in page, phrase
