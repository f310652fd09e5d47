"""Build the HTML API reference of ``pbmva_exudyn`` with pdoc.

``python3 docs/build.py [OUT]`` renders the numpydoc docstrings of every module of the
package, with the conventions of ``docs/index.md`` on the package page, into OUT (default
``docs/_build/html``), and beside it the README and every other page of ``docs/`` as HTML
(:data:`PAGES`), their links between each other made links between the HTML pages. It prints each
problem on one line and exits with status 1 if there is any: a warning of pdoc (a module, name or
type annotation it cannot import or resolve), a docstring it cannot convert, a Sphinx role such
as ``:class:`Name``` in a docstring or in ``docs/index.md`` that names nothing, or a relative link
in the README or a page of ``docs/`` to a file that does not exist.
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
import re
import shutil
import sys
import warnings
from pathlib import Path

import pdoc
import pdoc.doc
import pdoc.extract
import pdoc.render
from pdoc.render_helpers import qualname_candidates, to_html

PACKAGE = "pbmva_exudyn"
DOCS = Path(__file__).resolve().parent
DEFAULT_OUT = DOCS / "_build" / "html"
INTRO = DOCS / "index.md"
ROOT = DOCS.parent

PAGES = {ROOT / "README.md": "readme.html",
         **{page: page.stem + ".html" for page in sorted(DOCS.glob("*.md")) if page != INTRO}}
"""Markdown page -> its HTML page in the output; ``docs/index.md`` is the package page's intro."""

_LINK = re.compile(r"\]\(([^)\s]+)\)")

# pdoc shows a role as code and links it only if the name resolves; it says nothing about
# a name that does not, so the build looks each one up itself.
_ROLE = re.compile(r"(?::py)?:(?:mod|func|data|const|class|meth|attr|exc|obj):`~?([^`]+)`")


def build(out: Path = DEFAULT_OUT) -> list[str]:
    """Render the API reference into ``out``.

    Parameters
    ----------
    out : Path
        Output folder; it receives ``index.html``, ``pbmva_exudyn.html`` and one page per
        module under ``pbmva_exudyn/``. The default folder is cleared first so that pages
        of moved or removed modules do not linger; any other folder is written over.

    Returns
    -------
    list of str
        The problems found, one line each; empty when the reference is clean.
    """
    out = Path(out)
    if out.resolve() == DEFAULT_OUT:
        shutil.rmtree(out, ignore_errors=True)
    intro = INTRO.read_text(encoding="utf-8")
    problems = [problem for page in (INTRO, *PAGES) for problem in _broken_links(page)]
    pdoc.render.configure(docformat="numpy", template_directory=DOCS / "templates")
    pdoc.render.env.globals.update(intro=_html_links(intro, INTRO), intro_module=PACKAGE)
    error = None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            # the root's children by name: pdoc follows a package's __all__, which names only the
            # public API; each sub-package brings its own modules, and those of a package whose
            # __all__ leaves them out (exudyn_items lists its functions there) are named too
            children = pkgutil.iter_modules(importlib.import_module(PACKAGE).__path__, PACKAGE + ".")
            names = [PACKAGE, *(m.name for m in children if not m.name.endswith("__main__"))]
            names += _hidden_modules()
            pdoc.pdoc(*names, output_directory=out)
        except RuntimeError as raised:  # pdoc cannot import the package or convert a docstring
            error = raised
        else:
            modules = {name: pdoc.doc.Module.from_name(name) for name in pdoc.extract.walk_specs(names)}
    # Deprecation warnings concern the APIs of the libraries imported, not the reference.
    problems += [_one_line(str(w.message)) for w in caught if not issubclass(w.category, DeprecationWarning)]
    if error is not None:
        return [*problems, f"{_one_line(str(error))}: {error.__cause__!r}"]
    documented = {module.modulename: list(_members(module)) for module in modules.values()}
    qualnames = {doc.qualname for docs in documented.values() for doc in docs}
    for name, module in modules.items():
        for doc in (module, *documented[name]):
            problems += _unresolved(doc.docstring, module, doc.qualname, qualnames, f"{doc.fullname}:")
    problems += _unresolved(intro, modules[PACKAGE], "", qualnames, f"{INTRO.name}:")
    _render_pages(out)
    return problems


def _hidden_modules() -> list[str]:
    """Modules of a sub-package whose ``__all__`` does not name them, which pdoc would not walk."""
    hidden = []
    for info in pkgutil.walk_packages(importlib.import_module(PACKAGE).__path__, PACKAGE + "."):
        if info.ispkg and not any(part.startswith("_") for part in info.name.split(".")):
            package = importlib.import_module(info.name)
            public = getattr(package, "__all__", None)
            if public is not None:
                hidden += [f"{info.name}.{m.name}" for m in pkgutil.iter_modules(package.__path__)
                           if m.name not in public and not m.name.startswith("_")]
    return hidden


def _targets(page: Path):
    """``(link, file it names)`` of every relative link of a markdown page (anchors dropped)."""
    for match in _LINK.finditer(page.read_text(encoding="utf-8")):
        link = match.group(1)
        if not re.match(r"[a-z][a-z0-9+.-]*:|#", link):
            yield link, (page.parent / link.partition("#")[0]).resolve()


def _broken_links(page: Path) -> list[str]:
    """One line for each relative link of ``page`` to a file that does not exist."""
    return [f"{page.relative_to(ROOT)}: link to {link!r}: no such file" for link, target in _targets(page)
            if not target.exists()]


def _html_links(text: str, page: Path) -> str:
    """``text`` of ``page`` with its links to the rendered pages pointing at their HTML pages."""
    html = {**{source.resolve(): name for source, name in PAGES.items()}, INTRO.resolve(): PACKAGE + ".html"}
    for link, target in _targets(page):
        if target in html:
            anchor = link.partition("#")[2]
            text = text.replace(f"]({link})", f"]({html[target]}{'#' + anchor if anchor else ''})")
    return text


def _render_pages(out: Path):
    """The README and the pages of ``docs/`` as HTML pages in ``out``, beside the package page."""
    for page, name in PAGES.items():
        body = to_html(_html_links(page.read_text(encoding="utf-8"), page))
        title = page.read_text(encoding="utf-8").partition("\n")[0].lstrip("# ").strip()
        (out / name).write_text(
            f'<!doctype html>\n<html lang="en">\n<head><meta charset="utf-8"><title>{title}</title>\n'
            '<style>body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em;line-height:1.45}'
            'pre,code{background:#f4f4f4}pre{padding:.6em;overflow:auto}table{border-collapse:collapse}'
            'td,th{border:1px solid #ccc;padding:.2em .5em;vertical-align:top}</style></head>\n'
            f'<body>\n<p><a href="{PACKAGE}.html">API reference</a> | <a href="readme.html">README</a></p>\n'
            f'{body}\n</body>\n</html>\n', encoding="utf-8")


def _one_line(message: str) -> str:
    """pdoc's message on one line: its first line, with the file of a quoted docstring and
    the last line of a traceback."""
    lines = [line.strip() for line in message.splitlines() if line.strip()]
    where = [line for line in lines if line.startswith("source_file=")]
    last = [lines[-1]] if "Traceback (most recent call last):" in lines else []
    return " ".join([lines[0], *where, *last])


def _members(namespace: pdoc.doc.Namespace):
    """Documentation objects defined in ``namespace``, classes' members included."""
    for member in namespace.own_members:
        yield member
        if isinstance(member, pdoc.doc.Class):
            yield from _members(member)


def _unresolved(text: str, module: pdoc.doc.Module, qualname: str, qualnames: set[str], where: str) -> list[str]:
    """One line for each role in ``text`` that names nothing, see :func:`_resolves`."""
    return [f"{where} unresolved reference {match.group(0)}" for match in _ROLE.finditer(text)
            if not _resolves(match.group(1).removesuffix("()"), module, qualname, qualnames)]


def _resolves(name: str, module: pdoc.doc.Module, qualname: str, qualnames: set[str]) -> bool:
    """Whether ``name``, written in the scope ``qualname`` of ``module``, names something.

    It does if it is in that scope (pdoc links it), a dotted path importable from the top
    or from one of the module's enclosing packages (``iso6336.IsoMeshStiffness`` beside
    ``iso6336``), or the qualified name of an object documented in another module of the
    package (``Evaluator.evaluate``); pdoc shows the last two as code without a link.
    """
    if name.startswith("."):  # Sphinx's relative form, ":mod:`.mesh`" in a package's docstring
        package = module.modulename if module.is_package else module.modulename.rpartition(".")[0]
        return _importable(importlib.util.resolve_name(name, package))
    if any(module.get(candidate) for candidate in qualname_candidates(name, qualname)):
        return True
    if _has_path(module.obj, name.split(".")):  # a name imported into the module
        return True
    segments = module.modulename.split(".")
    paths = (".".join([*segments[:depth], name]) for depth in range(len(segments), -1, -1))
    return any(_importable(path) for path in paths) or name in qualnames


def _importable(path: str) -> bool:
    """Whether the longest importable module prefix of ``path`` has the rest as attributes."""
    parts = path.split(".")
    for split in range(len(parts), 0, -1):
        try:
            owner = importlib.import_module(".".join(parts[:split]))
        except ImportError:
            continue
        return _has_path(owner, parts[split:])
    return False


def _has_path(obj, parts: list[str]) -> bool:
    """Whether ``obj.a.b...`` exists for ``parts = ["a", "b", ...]``."""
    for i, part in enumerate(parts):
        if hasattr(obj, part):
            obj = getattr(obj, part)
        else:
            # a dataclass field without a default is an annotation of its class, not an attribute
            return i == len(parts) - 1 and any(part in getattr(k, "__annotations__", {})
                                               for k in getattr(obj, "__mro__", ()))
    return True


def main(argv: list[str] | None = None) -> int:
    """Command line: ``build.py [OUT]``; returns the exit status."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) > 1 or (args and args[0].startswith("-")):
        print("usage: python3 docs/build.py [OUT]", file=sys.stderr)
        return 2
    out = Path(args[0]) if args else DEFAULT_OUT
    problems = build(out)
    for problem in problems:
        print(problem, file=sys.stderr)
    if problems:
        print(f"docs: {len(problems)} problem(s); pages in {out}", file=sys.stderr)
        return 1
    print(f"docs: {out / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
