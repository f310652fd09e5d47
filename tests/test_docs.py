"""The API reference (``docs/build.py``) builds without problems and covers every module; the README
is a front page whose links, like those of the pages of ``docs/``, all lead somewhere; the model-file
reference names every key of the schema with its range."""

import importlib.util
import pkgutil
import re
from pathlib import Path

import pytest

import pbmva_exudyn
from pbmva_exudyn.drivetrain.files.model_schema import SCHEMA, Range

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = ["python_api", "model_files", "cli", "input_checks", "multi_stage", "paper_study", "regression_tests",
         "result_files", "performance", "sixdof", "planetary_6dof", "steady_state", "plugin", "nrel_5mw",
         "load_spectrum"]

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


def _links(page: Path):
    """The relative links of a markdown page, anchors dropped."""
    for link in re.findall(r"\]\(([^)\s]+)\)", page.read_text(encoding="utf-8")):
        if not re.match(r"[a-z][a-z0-9+.-]*:|#", link):
            yield link.partition("#")[0]


@pytest.mark.parametrize("page", ["README.md", "docs/index.md"] + [f"docs/{name}.md" for name in PAGES])
def test_every_relative_link_leads_to_a_file(page):
    path = ROOT / page
    assert path.is_file()
    missing = [link for link in _links(path) if not (path.parent / link).exists()]
    assert missing == []


def test_readme_is_a_front_page_that_links_every_reference_page():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(readme.splitlines()) <= 250
    for heading in ("## Quick start", "## Python API", "## A tour of the commands", "## Reference documentation"):
        assert heading in readme, heading
    linked = set(_links(ROOT / "README.md")) | {f"docs/{link}" for link in _links(DOCS / "index.md")}
    for name in PAGES:
        assert f"docs/{name}.md" in linked, name
    # one rule for units, stated once
    assert "SI inside, conversions only at the edges" in readme


def test_pages_are_built_beside_the_reference_and_linked_as_html(site):
    out, _ = site
    for name in ["readme"] + PAGES:
        assert (out / f"{name}.html").is_file(), name
    package = (out / (pbmva_exudyn.__name__ + ".html")).read_text(encoding="utf-8")
    assert 'href="model_files.html"' in package and 'href="readme.html"' in package
    for page in out.glob("*.html"):
        for link in re.findall(r'href="([^"#:]+\.html)', page.read_text(encoding="utf-8")):
            assert (out / link).is_file(), f"{page.name}: {link}"
    assert "| `[operating_point]` |" not in (out / "model_files.html").read_text(encoding="utf-8")  # a table


def test_model_file_reference_names_every_key_with_its_range():
    """The table of model-file keys in docs/model_files.md is written by hand: it must name each key of
    SCHEMA in its table's row, required keys in bold, with the range that loading enforces."""
    text = (DOCS / "model_files.md").read_text(encoding="utf-8")
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `\[\[?(\w+)\]\]?` \| (.*) \|$", text, re.M)}
    rows["tmd_variant"] = rows["tmd"].partition("[tmd.variants.NAME]")[2]
    assert set(rows) == set(SCHEMA)
    for table, keys in SCHEMA.items():
        for key, (_, required, check) in keys.items():
            shown = rf"\*\*{key}\*\*" if required else rf"(?<![\w*]){key}(?![\w*])"
            assert re.search(shown, rows[table]), \
                f"model_files.md: [{table}] does not name {'required ' * required}{key}"
            if isinstance(check, Range):
                found = re.search(shown + r"[^:;|]*: (?:integer in )?([\[(])([-+.\de]+), ([-+.\de]+)([\])])",
                                  rows[table])
                assert found, f"model_files.md: [{table}] {key} shows no range ({check})"
                low, high = float(found.group(2)), float(found.group(3))
                shown_range = (low, high, found.group(1) == "(", found.group(4) == ")")
                assert shown_range == (check.low, check.high, check.open_low, check.open_high), \
                    f"model_files.md: [{table}] {key}: {check}"
