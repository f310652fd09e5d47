"""The house rule: a package module imports only from its own layer or the layers below it, and
the imports form no circle. Every import counts, also those inside functions and type-checking
blocks. The package root only re-exports the everyday names, so it is left out."""

import ast
import pathlib

LAYERS = [
    ("pbmva_exudyn.version", "pbmva_exudyn.files", "pbmva_exudyn.parallel",
     "pbmva_exudyn.file_format", "pbmva_exudyn.cluster"),  # versions, files, executors, file headers, dask
    ("pbmva_exudyn.gears", "pbmva_exudyn.signals"),  # gear numbers, angle-domain signal processing
    ("pbmva_exudyn.drivetrain",),  # the layer's docstring
    ("pbmva_exudyn.drivetrain.description",),  # what the user describes
    ("pbmva_exudyn.drivetrain.plant",),  # resolved numbers, statics, linear modes
    ("pbmva_exudyn.exudyn_items",),  # the plugin: items added to a user's exudyn system
    ("pbmva_exudyn.drivetrain.build", "pbmva_exudyn.drivetrain.files"),  # the exudyn system; model and result files
    ("pbmva_exudyn.drivetrain.results",),  # the result object, metrics, plots, topology
    ("pbmva_exudyn.drivetrain.solve",),  # scenarios, start state, window, step check
    ("pbmva_exudyn.absorbers",),  # PBMVA and TMD design, the named systems
    ("pbmva_exudyn.analysis",),  # sweeps, run-ups, comparisons and their figures
    ("pbmva_exudyn.absorbers.damping",),  # damping sensitivity, robust design, identification from run-ups
    ("pbmva_exudyn.study", "pbmva_exudyn.testing"),  # design and map studies, the commands' studies, checks
    ("pbmva_exudyn.study.reproduce",),  # the paper study's sections and its report
    ("pbmva_exudyn.cli", "pbmva_exudyn.cli_commands", "pbmva_exudyn.cli_model_commands", "pbmva_exudyn.cli_parser",
     "pbmva_exudyn.__main__"),  # the command line
]

# read from the files, not imported: a circle would stop the import before the test could name it
ROOT = pathlib.Path(__file__).resolve().parents[1] / "pbmva_exudyn"


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        parts = path.relative_to(ROOT.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        if name != "pbmva_exudyn":
            yield name, path


def _layer(module):
    """The layer of the longest prefix that names the module: a sub-package may stand above its parent."""
    matches = [(len(p), i) for i, prefixes in enumerate(LAYERS) for p in prefixes
               if module == p or module.startswith(p + ".")]
    assert matches, f"{module} is in no layer of the rule"
    return max(matches)[1]


def _imports(name, path):
    """Package modules imported by a module (relative imports resolved)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            if not base.startswith("pbmva_exudyn"):
                continue
            for alias in node.names:
                candidate = f"{base}.{alias.name}"
                found.add(candidate if (ROOT.parent / (candidate.replace(".", "/") + ".py")).exists() else base)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("pbmva_exudyn")}
    return found - {name}


GRAPH = {name: _imports(name, path) for name, path in _modules()}


def test_every_module_imports_only_its_layer_or_below():
    upward = [f"{a} -> {b}" for a, deps in GRAPH.items() for b in deps
              if b != "pbmva_exudyn" and _layer(b) > _layer(a)]
    assert not upward, upward
    assert not [a for a, deps in GRAPH.items() if "pbmva_exudyn" in deps], "a module imports the package root"


def test_the_imports_form_no_circle():
    state = {}

    def visit(node, path):
        state[node] = "open"
        for dep in GRAPH.get(node, ()):
            if state.get(dep) == "open":
                raise AssertionError(" -> ".join(path[path.index(dep):] + [dep]))
            if dep not in state:
                visit(dep, path + [dep])
        state[node] = "done"

    for module in GRAPH:
        if module not in state:
            visit(module, [module])


def test_no_folder_holds_more_than_15_modules():
    crowded = {str(d.relative_to(ROOT.parent)): n for d in [ROOT, *ROOT.rglob("*/")] if d.name != "__pycache__"
               if (n := len([p for p in d.glob("*.py") if p.name != "__init__.py"])) > 15}
    assert not crowded, crowded
