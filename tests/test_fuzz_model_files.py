"""Fuzzing the model files: the shipped models mutated (keys dropped, types changed, extreme
numbers, long strings, nested tables, duplicate names, dangling references, added meshes and
springs, broken text) either load or fail with one :class:`ModelFileError`, never another
exception and never slowly; what loads resolves to finite numbers; through the CLI the failure
is exit status 2 and one stderr line. ``PBMVA_FUZZ_EXAMPLES`` scales the examples of every test
(default 1000 a load test, about 10 s in all; a longer hunt: ``PBMVA_FUZZ_EXAMPLES=20000``)."""

import contextlib
import copy
import io
import json
import math
import os
import signal
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from pbmva_exudyn.cli import main
from pbmva_exudyn.drivetrain.plant.mesh_resolution import resolve_meshes
from pbmva_exudyn.drivetrain.files.model_file import SCHEMA, ModelFileError, Range, parse_model

MODELS = Path(__file__).parent.parent / "models"
TEXTS = {name: (MODELS / f"{name}.toml").read_text() for name in ("wind_turbine", "reference_gear_pair")}
BASES = {name: tomllib.loads(text) for name, text in TEXTS.items()}
EXAMPLES = int(os.environ.get("PBMVA_FUZZ_EXAMPLES", "1000"))
TIME_LIMIT = 5.0  # [s] per load or stiffness example; a valid one takes milliseconds

EXTREMES = [0, -1, 1e-300, 1e300, -1e300, math.inf, -math.inf, math.nan, 2**63 - 1, -(2**63), 10**400, 5e-324,
            "", "x" * 10_000, "line\nbreak", "fast", True, False, [], [1, 2], [True], {"a": {"b": 1}}, [[[[]]]]]
VALUES = st.one_of(st.sampled_from(EXTREMES), st.floats(), st.integers(), st.booleans(),
                   st.text(st.characters(blacklist_categories=("Cs", "Cc")), max_size=20),
                   st.lists(st.integers(-5, 200), max_size=4))


class Raw(str):
    """TOML text written as it is (arrays nested deeper than the writer's recursion could go)."""


def fuzz(examples):
    """Hypothesis settings of a fuzz test: ``examples`` examples, each timed by :func:`time_limit`."""
    return settings(max_examples=max(1, examples), deadline=None, suppress_health_check=[HealthCheck.too_slow])


def toml_value(value) -> str:
    """``value`` as one line of TOML (inline tables and arrays)."""
    if isinstance(value, Raw):
        return value
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(map(toml_value, value)) + "]"
    return "{" + ", ".join(f"{json.dumps(k, ensure_ascii=False)} = {toml_value(v)}" for k, v in value.items()) + "}"


def toml_document(doc: dict) -> str:
    return "\n".join(f"{json.dumps(k, ensure_ascii=False)} = {toml_value(v)}" for k, v in doc.items()) + "\n"


def paths(node, prefix=()):
    """Every path below ``node`` to a table entry or array item."""
    items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
    for key, child in items:
        yield prefix + (key,)
        yield from paths(child, prefix + (key,))


def parent(doc, path):
    for key in path[:-1]:
        doc = doc[key]
    return doc


def range_of(path):
    """The :class:`Range` of the key at ``path``, if it has one."""
    kind = "tmd_variant" if path[:2] == ("tmd", "variants") else path[0]
    check = SCHEMA.get(kind, {}).get(path[-1], (None, None, None))[2] if isinstance(path[-1], str) else None
    return check if isinstance(check, Range) else None


def names(doc, key):
    """The string values of ``key`` of the gears and inertias (names or shafts)."""
    tables = [t for kind in ("gear", "inertia") if isinstance(doc.get(kind), list) for t in doc[kind]]
    return [t[key] for t in tables if isinstance(t, dict) and isinstance(t.get(key), str)]


ANY = ("value", "bound", "bound", "drop", "copy", "reference", "add", "unknown", "nest")  # "bound" twice as often
NEAR_RANGES = ("bound", "scale", "reference", "add")  # numbers at their ranges' ends, graphs changed
NUMBERS = ("bound", "scale")  # numbers at their ranges' ends or scaled


@st.composite
def mutated(draw, actions=ANY):
    """A shipped model mutated one to four times by ``actions``."""
    doc = copy.deepcopy(BASES[draw(st.sampled_from(sorted(BASES)))])
    for _ in range(draw(st.integers(1, 4))):
        where = draw(st.sampled_from(list(paths(doc)) or [("model",)]))
        table = parent(doc, where)
        action = draw(st.sampled_from(actions))
        if action == "bound" and range_of(where):
            r = range_of(where)
            table[where[-1]] = draw(st.sampled_from([r.low, r.high, r.low * (1 - 1e-9) - 1e-12, r.high * 1.5]))
        elif action == "scale" and isinstance(table[where[-1]], float):
            table[where[-1]] *= draw(st.sampled_from([1e-3, 0.5, 2.0, 1e3]))
        elif action == "value":
            table[where[-1]] = draw(VALUES)
        elif action == "drop":
            del table[where[-1]]
        elif action == "copy" and isinstance(table, list):
            table.append(copy.deepcopy(table[where[-1]]))
        elif action == "reference" and isinstance(table[where[-1]], str):
            table[where[-1]] = draw(st.sampled_from(names(doc, "name") + names(doc, "shaft") + ["nowhere"]))
        elif action == "add":
            gears, shafts = names(doc, "name"), names(doc, "shaft")
            kind = draw(st.sampled_from(["mesh", "shaft_spring", "gear"]))
            element = {"mesh": {"name": "extra", "driver": draw(st.sampled_from(gears or ["g"])),
                                "driven": draw(st.sampled_from(gears or ["g"])), "damping_ratio": 0.1},
                       "shaft_spring": {"name": "extra", "shaft_a": draw(st.sampled_from(shafts or ["s"])),
                                        "shaft_b": draw(st.sampled_from(shafts or ["s"])),
                                        "stiffness_Nm_per_rad": 1e5},
                       "gear": {"name": "extra", "shaft": draw(st.sampled_from(shafts or ["s"])),
                                "teeth": draw(st.integers(5, 200)), "module_m": 0.008, "face_width_m": 0.02}}[kind]
            if isinstance(doc.get(kind, []), list):
                doc.setdefault(kind, []).append(element)
        elif action == "unknown" and isinstance(table, dict):
            table[draw(st.sampled_from(["colour", "a.b", "line\nbreak", ""]))] = 1
        elif action == "nest":
            depth = draw(st.sampled_from([2, 50, 2000]))
            table[where[-1]] = Raw("[" * depth + "]" * depth)
    return doc


@st.composite
def broken_text(draw):
    """A shipped model's text with a slice cut out, repeated or replaced by odd characters."""
    text = TEXTS[draw(st.sampled_from(sorted(TEXTS)))]
    start = draw(st.integers(0, len(text)))
    end = draw(st.integers(start, min(len(text), start + 200)))
    insert = draw(st.sampled_from(["", text[start:end] * 2, "\x00", "\ufeff", "[[", "=", '"', "\n[gear]\n",
                                   "\n[[mesh]]\n", "1e999", "é"]))
    return text[:start] + insert + text[end:]


@contextlib.contextmanager
def time_limit(seconds):
    """Fail an example that runs longer than ``seconds`` (a hang included) instead of waiting for it."""
    def expired(signum, frame):
        raise TimeoutError(f"longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def assert_resolves_to_finite_numbers(model):
    dt = model.drivetrain
    for p in resolve_meshes(dt):
        assert math.isfinite(p.k_ave) and p.k_ave > 0, p
        assert 1.0 <= p.contact_ratio < 2.0 and math.isfinite(p.damping) and p.damping >= 0
        assert math.isfinite(p.natural_frequency) and p.natural_frequency > 0
    for shaft in dt.shafts:
        assert math.isfinite(dt.shaft_inertia(shaft)) and dt.shaft_inertia(shaft) > 0
    ratios = dt.speed_ratios(model.operating_point.drive_shaft)
    assert all(math.isfinite(r) and r > 0 for r in ratios.values())
    reflected = dt.reflected_inertia(model.operating_point.drive_shaft)
    assert math.isfinite(reflected) and reflected > 0


def load(text):
    """The model of ``text``, or None after one ModelFileError that names the file."""
    try:
        with time_limit(TIME_LIMIT):
            model = parse_model(text, "fuzz.toml")
    except ModelFileError as err:
        message = str(err)
        assert message.startswith("fuzz.toml: ") and "\n" not in message, message
        event(f"refused at {err.key.split('[')[0].split('.')[0]}")
        return None
    event("accepted")
    assert_resolves_to_finite_numbers(model)
    return model


@fuzz(EXAMPLES)
@given(mutated())
def test_mutated_model_loads_or_fails_with_one_model_file_error(doc):
    load(toml_document(doc))


@fuzz(EXAMPLES)
@given(mutated(NEAR_RANGES))
def test_model_at_its_ranges_ends_loads_or_fails_with_one_model_file_error(doc):
    load(toml_document(doc))


@fuzz(EXAMPLES // 3)
@given(broken_text())
def test_broken_model_text_loads_or_fails_with_one_model_file_error(text):
    load(text)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


def run_cli(argv, seconds):
    """``(exit status, stderr lines)`` of an in-process ``pbmva`` run."""
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out), time_limit(seconds):
        status = main(argv)
    return status, err.getvalue().splitlines()


@fuzz(EXAMPLES // 5)
@given(mutated())
def test_stiffness_command_ends_in_success_or_one_error_line(folder, doc):
    path = folder / "stiffness.toml"
    path.write_text(toml_document(doc))
    status, lines = run_cli(["stiffness", str(path)], TIME_LIMIT)
    if status == 0:
        assert lines == []
    else:
        assert status == 2 and len(lines) == 1 and lines[0].startswith(f"pbmva: error: {path}: "), lines


@fuzz(max(4, EXAMPLES // 150))
@given(mutated(NUMBERS))
def test_simulate_command_ends_in_success_or_one_error_line(folder, doc):
    path = folder / "simulate.toml"
    path.write_text(toml_document(doc))
    status, lines = run_cli(["-q", "simulate", str(path), "--max-steps", "2e5", "--max-memory", "0.2"], 60.0)
    assert status in (0, 1, 2)
    event(f"status {status}: {lines[0][:200] if lines else ''}")
    if status:
        assert len(lines) == 1, lines
        assert lines[0].startswith("pbmva: error: " if status == 2 else "pbmva: solver failure: "), lines
