"""Regression checks: assert_matches and check_files on results and saved files of every kind,
their table, bad input, and the deliberate update of a reference."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

import pbmva_exudyn as pv
from pbmva_exudyn.analysis.analysis_files import save_sweep
from pbmva_exudyn.analysis.sweeps import Sweep
from pbmva_exudyn.cli import main
from pbmva_exudyn.files import write_json
from pbmva_exudyn.study.check import check_files, format_rows, read_metrics, summary, update_reference
from pbmva_exudyn.study.table_files import save_table
from pbmva_exudyn.testing import assert_matches


@pytest.fixture(scope="module")
def runs():
    m = pv.load_model("wind_turbine")
    return {"nominal": pv.nominal(m.drivetrain, m.operating_point, m.controller),
            "slower": pv.nominal(m.drivetrain, m.operating_point.scaled(0.98, 1.0), m.controller)}


def _sweep(p2p):
    point = {"speed_rpm": 1000.0, "contact_force_p2p_N": p2p, "order_amplitudes_N": {"25": 4e3}, "error": None,
             "retried": False, "step_s": 2.87e-5}
    return Sweep((1.0,), (1.0,), 1000 * pv.RPM, 15e3, {"original": [[point]]}, 0.3, 1)


def test_a_result_matches_itself_and_its_files(runs, tmp_path):
    r = runs["nominal"]
    r.save(tmp_path / "ref.npz")
    r.save(tmp_path / "ref.json")
    for reference in (r, tmp_path / "ref.npz", str(tmp_path / "ref.json")):
        assert_matches(r, reference, rtol=0.0)
    rows, ok = check_files(tmp_path / "ref.npz", tmp_path / "ref.json", rtol=0.0)
    assert ok and {"stage/order_amplitudes_N/25", "window_s", "settings/ki_Nm_per_rad"} <= {r["metric"] for r in rows}
    assert not {"settings/solve_time_s", "stage/order_shaft", "settings/method"} & {r["metric"] for r in rows}


def test_drift_is_reported_as_a_table(runs, tmp_path):
    runs["nominal"].save(tmp_path / "ref.json")
    with pytest.raises(AssertionError) as err:
        assert_matches(runs["slower"], tmp_path / "ref.json", rtol=0.005, metrics=["order_amplitudes_N"])
    lines = str(err.value).splitlines()
    assert lines[0].startswith("the Result against ")
    assert lines[0].endswith("of 3 metrics out of tolerance (rtol 0.005)")
    assert lines[1].split() == ["metric", "value", "reference", "difference", "drift", "[%]", "status"]
    assert all(line.split()[-1] == "OUT" for line in lines[2:]) and len(lines) > 2
    # the speed and what follows from it differ; the orders of another speed within 10 % pass
    assert_matches(runs["slower"], tmp_path / "ref.json", rtol=0.1, metrics="order_amplitudes_N/25")


def test_selection_tolerances_and_missing_metrics(tmp_path):
    ref = [{"orders": [25, 50], "amplitudes_Nm": [1200.0, 300.0], "reduction_percent": 62.5, "wall_time_s": 9.0}]
    new = [{"orders": [25, 50], "amplitudes_Nm": [1201.0, 290.0], "reduction_percent": 62.9, "wall_time_s": 1.0}]
    assert read_metrics(ref)[1] == {"25+50/amplitudes_Nm/25": 1200.0, "25+50/amplitudes_Nm/50": 300.0,
                                    "25+50/reduction_percent": 62.5}
    assert_matches(new, ref, rtol=0.0, atol=0.5, metrics="reduction_percent")
    with pytest.raises(AssertionError, match="1 of 1 metrics out of tolerance \\(rtol 0, atol 0.3\\)"):
        assert_matches(new, ref, rtol=0.0, atol=0.3, metrics="reduction_percent")
    rows, ok = check_files(new, ref, rtol=0.01, metrics=["amplitudes_Nm"])
    assert [r["ok"] for r in rows] == [True, False] and not ok
    rows, ok = check_files([{"orders": [25, 50]}], ref, metrics="reduction_percent")
    assert not ok and rows[0]["value"] is None and "MISSING" in format_rows(rows)


def test_nan_matches_nan_only(tmp_path):
    save_sweep(_sweep(float("nan")), tmp_path / "failed.json")
    assert check_files(tmp_path / "failed.json", tmp_path / "failed.json", rtol=0.0)[1]
    save_sweep(_sweep(3.6e4), tmp_path / "ok.json")
    rows, ok = check_files(tmp_path / "ok.json", tmp_path / "failed.json", metrics="contact_force_p2p_N")
    assert not ok and rows[0]["metric"] == "original/15000Nm/1000rpm/contact_force_p2p_N"


def test_bad_input_is_one_value_error(runs, tmp_path):
    save_sweep(_sweep(3.6e4), tmp_path / "sweep.json")
    save_table([{"orders": [25], "reduction_percent": 60.0}], tmp_path / "table.json")
    with pytest.raises(ValueError, match="is a sweep, .*table.json' a design_table: they cannot be compared"):
        check_files(tmp_path / "sweep.json", tmp_path / "table.json")
    with pytest.raises(ValueError, match="metric 'p2p' is none of its 4 metrics"):
        check_files(tmp_path / "sweep.json", tmp_path / "sweep.json", metrics=["p2p"])
    with pytest.raises(ValueError, match="rtol = -1: must be a finite number >= 0"):
        check_files(tmp_path / "sweep.json", tmp_path / "sweep.json", rtol=-1)
    with pytest.raises(ValueError, match="absent.json: cannot be read"):
        check_files(tmp_path / "absent.json", tmp_path / "sweep.json")
    write_json(tmp_path / "other.json", {"header": {"kind": "figure", "format_version": 1}})
    with pytest.raises(ValueError, match="other.json: kind = 'figure': none of result, sweep, runup, design_table"):
        check_files(tmp_path / "other.json", tmp_path / "sweep.json")
    write_json(tmp_path / "summary.json", runs["nominal"].summary())
    with pytest.raises(ValueError, match="summary.json' is a result, .*sweep.json' a sweep: they cannot be compared"):
        check_files(tmp_path / "summary.json", tmp_path / "sweep.json")
    write_json(tmp_path / "loose.json", {"p2p": 1.0})
    with pytest.raises(ValueError, match="loose.json: header: missing, and the layout is none of a run summary"):
        check_files(tmp_path / "loose.json", tmp_path / "sweep.json")
    write_json(tmp_path / "broken.json", dict(runs["nominal"].summary(), window_s=["a", "b"]))
    with pytest.raises(ValueError, match="broken.json: not a readable summary file"):
        check_files(tmp_path / "broken.json", tmp_path / "summary.json")
    with pytest.raises(ValueError, match="cannot compare a dict"):
        assert_matches({"p2p": 1.0}, tmp_path / "sweep.json")


def test_update_reference_copies_on_purpose(tmp_path):
    save_sweep(_sweep(3.6e4), tmp_path / "new.json")
    save_sweep(_sweep(3.0e4), tmp_path / "ref.json")
    assert not check_files(tmp_path / "new.json", tmp_path / "ref.json")[1]
    assert update_reference(tmp_path / "new.json", tmp_path / "ref.json") == tmp_path / "ref.json"
    rows, ok = check_files(tmp_path / "new.json", tmp_path / "ref.json", rtol=0.0)
    assert ok and summary(rows) == "0 of 4 metrics out of tolerance (rtol 0)"
    update_reference(tmp_path / "new.json", tmp_path / "fresh" / "first.json")
    assert (tmp_path / "fresh" / "first.json").read_bytes() == (tmp_path / "new.json").read_bytes()
    save_table([{"orders": [25], "reduction_percent": 60.0}], tmp_path / "table.json")
    with pytest.raises(ValueError, match="ref.json: is a sweep, .*table.json a design_table: not replaced"):
        update_reference(tmp_path / "table.json", tmp_path / "ref.json")
    with pytest.raises(ValueError, match="ref.npz: a .json file cannot replace it"):
        update_reference(tmp_path / "new.json", tmp_path / "ref.npz")


def test_readme_regression_example_runs(tmp_path, monkeypatch):
    """The README's regression test, as written there: record the reference, then the test passes."""
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = re.search(r"## Regression tests\s.*?```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    namespace["run"]().save("reference.npz")
    namespace["test_nominal_point_is_unchanged"]()


def _check(argv, capsys):
    """``pbmva check ARGV`` in this process: ``(exit status, stdout lines, stderr lines)``."""
    status = main(["check", *map(str, argv)])
    captured = capsys.readouterr()
    return status, captured.out.splitlines(), captured.err.splitlines()


def test_check_command_prints_the_table_and_exits_by_the_tolerance(tmp_path, capsys):
    save_sweep(_sweep(3.6e4), tmp_path / "new.json")
    save_sweep(_sweep(3.0e4), tmp_path / "ref.json")
    status, out, err = _check([tmp_path / "new.json", "--against", tmp_path / "ref.json"], capsys)
    assert status == 1 and err == []
    assert out[0] == f"{tmp_path / 'new.json'} against {tmp_path / 'ref.json'}: 1 of 4 metrics out of tolerance " \
                     "(rtol 0.005)"
    # 36 kN against 30 kN: +20 % by hand
    p2p = next(line.split() for line in out if "contact_force_p2p_N" in line)
    assert p2p == ["original/15000Nm/1000rpm/contact_force_p2p_N", "36000", "30000", "6000", "+20.000", "OUT"]
    # within 20 % (plus the last digit) every metric passes; the p2p alone at 21 %
    assert _check([tmp_path / "new.json", "--against", tmp_path / "ref.json", "--rtol", "0.2000001"], capsys)[0] == 0
    status, out, _ = _check([tmp_path / "new.json", "--against", tmp_path / "ref.json", "--rtol", "0.21",
                             "--metrics", "contact_force_p2p_N"], capsys)
    assert status == 0 and len(out) == 3 and out[2].split()[-1] == "ok"
    # an absolute tolerance of 6 kN takes the 6 kN difference, 5.9 kN does not
    assert _check([tmp_path / "new.json", "--against", tmp_path / "ref.json", "--rtol", "0", "--atol", "6000",
                   "--metrics", "contact_force_p2p_N"], capsys)[0] == 0
    assert _check([tmp_path / "new.json", "--against", tmp_path / "ref.json", "--rtol", "0", "--atol", "5900",
                   "--metrics", "contact_force_p2p_N"], capsys)[0] == 1


def test_check_command_update_rerecords_the_reference_and_says_so(tmp_path, capsys):
    save_sweep(_sweep(3.6e4), tmp_path / "new.json")
    save_sweep(_sweep(3.0e4), tmp_path / "ref.json")
    status, out, err = _check([tmp_path / "new.json", "--against", tmp_path / "ref.json", "--update"], capsys)
    assert status == 0 and "1 of 4 metrics out of tolerance" in out[0]
    assert err == [f"pbmva: wrote {tmp_path / 'ref.json'}: the reference is now a copy of {tmp_path / 'new.json'}"]
    assert (tmp_path / "ref.json").read_bytes() == (tmp_path / "new.json").read_bytes()
    assert not list(tmp_path.glob(".*"))  # no temporary left behind
    # a first reference: nothing to compare with, the file is written
    status, out, err = _check([tmp_path / "new.json", "--against", tmp_path / "first.json", "--update"], capsys)
    assert status == 0 and out == [] and err[0].startswith(f"pbmva: wrote {tmp_path / 'first.json'}")
    assert _check([tmp_path / "new.json", "--against", tmp_path / "first.json", "--rtol", "0"], capsys)[0] == 0


@pytest.mark.parametrize("argv, message", [
    (["absent.json", "--against", "ref.json"], "NEW '{tmp}/absent.json': no such file"),
    (["new.json", "--against", "absent.json"], "--against '{tmp}/absent.json': no such file"),
    (["new.json", "--against", "table.json"], "'{tmp}/new.json' is a sweep, '{tmp}/table.json' a design_table: "
                                              "they cannot be compared"),
    (["new.json", "--against", "ref.json", "--rtol", "-0.1"], "argument --rtol: must be >= 0, got -0.1"),
    (["new.json", "--against", "ref.json", "--rtol", "nan"], "argument --rtol: must be a finite number, got nan"),
    (["new.json", "--against", "ref.json", "--metrics", " , "], "--metrics ' , ': names no metric"),
    (["new.json", "--against", "ref.json", "--metrics", "p2p"], "metric 'p2p' is none of its 4 metrics"),
    # --update compares first: a reference of another kind is not replaced
    (["table.json", "--against", "ref.json", "--update"], "'{tmp}/table.json' is a design_table, '{tmp}/ref.json' "
                                                          "a sweep: they cannot be compared"),
])
def test_check_command_bad_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    save_sweep(_sweep(3.6e4), tmp_path / "new.json")
    save_sweep(_sweep(3.0e4), tmp_path / "ref.json")
    save_table([{"orders": [25], "reduction_percent": 60.0}], tmp_path / "table.json")
    before = (tmp_path / "ref.json").read_bytes()
    try:
        status = main(["check", *(str(tmp_path / a) if a.endswith(".json") else a for a in argv)])
    except SystemExit as exit_:  # argparse
        status = exit_.code
    err = capsys.readouterr().err.splitlines()
    assert status == 2 and len(err) == 1 and err[0].startswith("pbmva: error: ")
    assert message.format(tmp=tmp_path) in err[0]
    assert (tmp_path / "ref.json").read_bytes() == before


def test_check_command_as_a_process(runs, tmp_path):
    runs["nominal"].save(tmp_path / "ref.npz")
    runs["slower"].save(tmp_path / "new.npz")
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "check", str(tmp_path / "new.npz"), "--against",
                           str(tmp_path / "ref.npz"), "--metrics", "contact_force_mean_N"],
                          capture_output=True, text=True, timeout=120)
    # 2 % slower at the same load torque: the mean contact force (torque over base radius) is unchanged
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert done.stdout.splitlines()[0].endswith("0 of 1 metrics out of tolerance (rtol 0.005)")
    done = subprocess.run([sys.executable, "-m", "pbmva_exudyn", "check", str(tmp_path / "new.npz"), "--against",
                           str(tmp_path / "ref.npz"), "--metrics", "settings/speed_rpm"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 1 and done.stdout.splitlines()[2].split()[1:5] == ["980", "1000", "-20", "-2.000"]


def test_check_compares_one_run_across_its_three_formats(runs, tmp_path, capsys):
    """The summary of ``simulate --json``, the NPZ and the header JSON of one run hold the same
    metrics, each way round; another run is out of tolerance in every format."""
    formats = {}
    for name, run in runs.items():
        run.save_json(tmp_path / f"{name}_summary.json")
        run.save(tmp_path / f"{name}.npz")
        run.save(tmp_path / f"{name}.json")
        formats[name] = [tmp_path / f"{name}{suffix}" for suffix in ("_summary.json", ".npz", ".json")]
    metrics = [read_metrics(path) for path in formats["nominal"]]
    assert metrics[0] == metrics[1] == metrics[2] and len(metrics[0][1]) > 20
    assert {"stage/contact_force_p2p_N", "window_s", "settings/step_s"} <= set(metrics[0][1])
    for new in formats["nominal"]:
        for reference in formats["nominal"]:
            assert _check([new, "--against", reference, "--rtol", "0"], capsys)[0] == 0
        for reference in formats["slower"]:
            status, out, _ = _check([new, "--against", reference], capsys)
            assert status == 1 and "settings/speed_rpm" in "\n".join(out)


def test_a_run_with_unresolved_orders_says_so_in_one_line(capsys):
    """The two-stage example over one motor revolution: stage 2's orders (6.33 per motor
    revolution) complete no whole cycles, on the middle shaft (19) they do. (Many meshes in one
    line: the doctest of unresolved_orders and the slow NREL test below.)"""
    assert main(["simulate", "two_stage_gearbox", "--revolutions", "1"]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if "no order analysis" in line]
    assert len(lines) == 1 and lines[0].startswith("pbmva: mesh 'stage2': no order analysis on shaft 'motor': orders")
    assert lines[0].endswith("; on shaft 'middle' they are whole (--order-shaft middle)")


@pytest.mark.slow
def test_the_nrel_gearbox_warns_once_for_its_twelve_planet_meshes(capsys):
    # the run: 2 generator revolutions hold no whole cycle of the planet meshes (0.58 and 3.81 a turn)
    assert main(["simulate", "nrel_5mw_gearbox", "--order-shaft", "generator", "--revolutions", "2"]) == 0
    lines = [line for line in capsys.readouterr().err.splitlines() if "no order analysis" in line]
    assert len(lines) == 1 and "for 12 of 13 meshes" in lines[0] and "stage1.sun-planet1" in lines[0]
    assert "stage3" not in lines[0].split("):")[0]
