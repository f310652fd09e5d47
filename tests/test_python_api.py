"""The script author's path: a drivetrain built in Python, made a ``pv.Model``, gets an absorber
designed on worker processes, checked against independent runs, with public names only; and a
script that starts the workers without a main guard stops at once with one line."""

import dataclasses
import math
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import pbmva_exudyn as pv

ROOT = Path(__file__).resolve().parents[1]


def helical_two_stage() -> pv.Drivetrain:
    """The two-stage gearbox of models/two_stage_gearbox.toml with 15 deg helical gears: motor ->
    coupling -> 21/63 (m_n 4 mm) -> middle shaft -> 19/76 (m_n 6 mm) -> output hub."""
    def gear(name, shaft, teeth, module):
        return pv.Gear(name, shaft, pv.GearGeometry(teeth, module, face_width=0.03, helix_angle=math.radians(15.0)))

    return pv.Drivetrain("two_stage_helical", (
        pv.Inertia("e_machine", "motor", 0.5),
        pv.ShaftSpring("coupling", "motor", "input", stiffness=2.0e5, damping=5.0),
        gear("g1", "input", 21, 0.004), gear("g2", "middle", 63, 0.004),
        gear("g3", "middle", 19, 0.006), gear("g4", "output", 76, 0.006),
        pv.Inertia("hub", "output", 20.0),
        pv.GearMesh("stage1", "g1", "g2", damping_ratio=0.1),
        pv.GearMesh("stage2", "g3", "g4", damping_ratio=0.1)))


OPERATING_POINT = pv.OperatingPoint.from_rpm("motor", 1500.0, "output", 800.0)
CONTROLLER = pv.ControllerSettings(bandwidth=2.0)


@pytest.fixture(scope="module")
def model():
    # stage 2's first mesh order counted on the middle shaft is its 19 teeth
    return pv.Model(drivetrain=helical_two_stage(), operating_point=OPERATING_POINT, controller=CONTROLLER,
                    absorber=pv.AbsorberSettings("middle", orders=(19,), max_amplitude=200.0))


def test_a_model_needs_only_the_drivetrain_and_the_operating_point(model):
    plain = pv.Model(drivetrain=model.drivetrain, operating_point=OPERATING_POINT)
    # the defaults of a model file without the tables
    assert plain.controller == pv.ControllerSettings() and plain.runup == pv.RunupSettings()
    assert plain.absorber == pv.AbsorberSettings("motor") and plain.tmd is None and plain.dofs == 1
    assert (plain.name, plain.path) == ("two_stage_helical", "")
    # a model file's Model is the one a script builds of its parts, but for the path
    loaded = pv.load_model("two_stage_gearbox")
    built = pv.Model(loaded.drivetrain, loaded.operating_point, loaded.controller, loaded.absorber)
    assert loaded.path == "two_stage_gearbox.toml (shipped)" and dataclasses.replace(loaded, path="") == built


@pytest.mark.parametrize("call", [
    lambda dt: pv.optimize(dt), lambda dt: pv.run_design_study(dt), lambda dt: pv.tmd_tuning(dt),
    lambda dt: pv.tmd_for_model(dt), lambda dt: pv.sweep_systems(dt, {"original": dt})])
def test_a_drivetrain_where_a_model_belongs_says_what_to_pass(model, call, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(TypeError, match=r"^\w+\(\) needs a pv\.Model\(drivetrain=\.\.\., operating_point=\.\.\.\), "
                                        r"got a Drivetrain$"):
        call(model.drivetrain)
    assert list(tmp_path.iterdir()) == []


def test_model_fields_of_the_wrong_kind_are_named(model):
    with pytest.raises(TypeError, match=r"Model\(operating_point=\.\.\.\) takes a pv\.OperatingPoint, "
                                        r"got a Drivetrain"):
        pv.Model(model.drivetrain, model.drivetrain)
    with pytest.raises(TypeError, match=r"Model\(controller=\.\.\.\) takes a pv\.ControllerSettings, got an Absorber"):
        pv.Model(model.drivetrain, OPERATING_POINT, pv.AbsorberSettings("middle"))
    with pytest.raises(ValueError, match=r"absorber\.shaft = 'slow': not a shaft of drivetrain 'two_stage_helical' "
                                         r"\(shafts: motor, input, middle, output\)"):
        pv.Model(model.drivetrain, OPERATING_POINT, absorber=pv.AbsorberSettings("slow"))
    with pytest.raises(TypeError, match=r"systems as a dict of name -> pv\.Drivetrain.*got \{'a': Model\}"):
        pv.sweep_systems(model, {"a": model})


@pytest.fixture(scope="module")
def design(model):
    """A small budget, which the starts use up: 11 simulations of about 0.7 s CPU and the step check,
    11 s CPU in all (measured with workers=1)."""
    return pv.optimize(model, budget=6, workers=2, progress=False, mesh="stage2")


@pytest.fixture(scope="module")
def independent(model, design):
    """``pv.nominal`` of the drivetrain without and with the design's springs."""
    with_springs = model.drivetrain.replace(add=design.best.design.elements())
    return {name: pv.nominal(plant, OPERATING_POINT, CONTROLLER)
            for name, plant in (("original", model.drivetrain), ("pbmva", with_springs))}


def test_python_built_helical_gearbox_gets_an_absorber(design, independent):
    best = design.best
    # measured: stage 2's p2p from 3207 N to 457 N (86 %) with 54 Nm at order 19 (A = 0 would be 0 %)
    assert best.orders == (19,) and best.reduction_percent >= 0.0
    assert best.reduction_percent > 50.0 and best.design.amplitudes[0] > 10.0
    p2p = {name: r.metrics("stage2")["contact_force_p2p_N"] for name, r in independent.items()}
    assert design.original_cost == pytest.approx(p2p["original"], rel=0.005)
    assert best.metrics["contact_force_p2p_N"] == pytest.approx(p2p["pbmva"], rel=0.005)
    # the springs sit on the model's absorber shaft, with their rotor inertias
    assert best.design.shaft == "middle" and all(j > 0 for j in best.design.rotor_inertias)


def test_a_sweep_of_the_python_model_runs_its_operating_point(model, design, independent):
    systems = {"original": model.drivetrain, "pbmva": model.drivetrain.replace(add=design.best.design.elements())}
    sweep = pv.sweep_systems(model, systems, speed_fractions=(1.0,), torque_fractions=(1.0,), workers=1,
                             progress=False)
    assert sweep.speed_rpm.tolist() == pytest.approx([1500.0]) and sweep.torque_Nm.tolist() == [800.0]
    # a sweep point's metrics are its first mesh's (stage 1); the same solve as pv.nominal's
    for name, result in independent.items():
        assert sweep.metric(name, "contact_force_p2p_N")[0] == pytest.approx(
            result.metrics()["contact_force_p2p_N"], rel=1e-9), name
    verdict = pv.absorber_verdict(sweep, "pbmva")
    p2p = [r.metrics()["contact_force_p2p_N"] for r in independent.values()]
    assert verdict["p2p_reduction_percent"][0] == pytest.approx(100.0 * (1.0 - p2p[1] / p2p[0]), rel=1e-9)


def test_tmd_tuning_of_a_python_model_is_the_model_file_s():
    wind = pv.load_model("wind_turbine")
    built = pv.Model(wind.drivetrain, wind.operating_point,
                     tmd=pv.TmdSettings("fast", target_order=25, inertia=wind.tmd.inertia))
    # K_TMD = J (2 pi f0 / (1 + mu))^2 of DESIGN-NOTES sec. 4: 4.638e6 Nm/rad within 0.2 %
    assert pv.tmd_tuning(built).stiffness == pytest.approx(pv.tmd_tuning(wind).stiffness, rel=1e-12)
    assert pv.tmd_tuning(built).stiffness == pytest.approx(4.638e6, rel=0.002)
    assert pv.tmd_for_model(built).damping == pytest.approx(pv.tmd_for_model(wind).damping, rel=1e-12)
    with pytest.raises(ValueError, match=r"tmd_tuning\(\) needs the model's TMD settings: pv\.Model\(\.\.\., "
                                         r"tmd=pv\.TmdSettings\("):
        pv.tmd_tuning(pv.Model(wind.drivetrain, wind.operating_point))


def _run_script(tmp_path, body):
    """Run ``body`` as a script (its own ``__main__``) that builds the test's gearbox first."""
    source = Path(__file__).read_text()
    builder = source[source.index("def helical_two_stage"):source.index("OPERATING_POINT =")]
    script = tmp_path / "script.py"
    script.write_text("import math\nimport pbmva_exudyn as pv\n\n" + builder + textwrap.dedent(body))
    return subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=600, cwd=tmp_path)


@pytest.mark.parametrize("body", [
    """
    print("top level ran")
    op = pv.OperatingPoint.from_rpm("motor", 1500.0, "output", 800.0)
    model = pv.Model(helical_two_stage(), op, absorber=pv.AbsorberSettings("middle", (19,), max_amplitude=200.0))
    pv.optimize(model, budget=6, workers=2, progress=False)
    """,
    """
    print("top level ran")

    def main():
        op = pv.OperatingPoint.from_rpm("motor", 1500.0, "output", 800.0)
        model = pv.Model(helical_two_stage(), op)
        pv.sweep_systems(model, {"original": model.drivetrain}, (0.5, 1.0), (1.0,), workers=2, progress=False)

    main()
    """,
    """
    print("top level ran")
    from pbmva_exudyn.cluster import executor

    with executor("dask", 2) as workers:
        pass
    """], ids=["optimize", "sweep-in-a-function", "dask-local-cluster"])
def test_a_script_without_main_guard_stops_at_once_with_one_line(tmp_path, body):
    done = _run_script(tmp_path, body)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 1 and len(lines) == 1, done.stderr
    assert 'if __name__ == "__main__":' in lines[0] and "script.py" in lines[0] and "workers=1" in lines[0]
    # no worker started: each would have run the top level again
    assert done.stdout.count("top level ran") == 1


def test_the_design_example_runs_as_a_script(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "design_own_gearbox.py"), "--budget", "4",
                           "--workers", "2", "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    best = re.search(r"best: orders (\S+), p2p ([\d.]+) N, independent nominal run ([\d.]+) N", done.stdout)
    original = float(re.search(r"original contact-force p2p ([\d.]+) N", done.stdout).group(1))
    # measured at budget 4: 1858 N -> 163 N (91 %) with orders 23+46
    assert float(best.group(2)) == pytest.approx(float(best.group(3)), rel=0.005)
    assert float(best.group(2)) < 0.5 * original
    springs = pv.load_absorber(tmp_path / "absorber.json")
    assert {e.shaft for e in springs} == {"input"}
    assert "+".join(str(e.pole_pairs) for e in springs) == best.group(1)


@pytest.fixture(scope="module")
def page(tmp_path_factory):
    """The namespace of the code blocks of docs/python_api.md, run in order as one script, and its folder."""
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "docs" / "python_api.md").read_text(), re.S)
    folder = tmp_path_factory.mktemp("page")
    with pytest.MonkeyPatch.context() as patch:
        patch.chdir(folder)
        namespace = {}
        exec(compile("\n".join(blocks), "docs/python_api.md", "exec"), namespace)
    return namespace, folder


def test_the_python_api_page_runs(page):
    namespace, folder = page
    # measured: the helical stage's 1858 N p2p falls by 90 % with 35 Nm at order 23
    assert namespace["best"].reduction_percent > 50.0
    assert namespace["checked"] == pytest.approx(namespace["best"].cost, rel=0.005)
    assert (folder / "absorber.json").is_file()
    assert namespace["verdict"]["p2p_reduction_percent"][1] > 50.0


def test_a_design_study_of_a_python_model_writes_a_design_that_reproduces(page, tmp_path):
    model = page[0]["model"]
    rows = pv.run_design_study(model, budget=2, workers=1, out_dir=tmp_path, progress=False)
    assert [row["orders"] for row in rows] == [[23]]
    springs = pv.load_absorber(tmp_path / "best_absorber.json")
    p2p = pv.nominal(model.drivetrain.replace(add=springs), model.operating_point, model.controller).metrics()
    assert rows[0]["cost_N"] == pytest.approx(p2p["contact_force_p2p_N"], rel=0.005)
    assert rows[0]["reduction_percent"] > 50.0
    assert (tmp_path / "validation_resonance.png").stat().st_size > 10_000


@pytest.mark.parametrize("script, refused", [
    ('if __name__ == "__main__":\n    check_main_guard(2)\n', False),
    ('def main():\n    check_main_guard(2)\n\n\nif "__main__" == __name__ and len(sys.argv) > 0:\n    main()\n', False),
    ('if len(sys.argv) > 5:\n    pass\nelif __name__ == "__main__":\n    check_main_guard(2)\n', False),
    ("check_main_guard(1)\n", False),
    ('if __name__ == "__main__" or len(sys.argv) > 0:\n    check_main_guard(2)\n', True),
    ('try:\n    if __name__ == "__main__":\n        check_main_guard(2)\nexcept ValueError:\n    pass\n', False),
    ("try:\n    check_main_guard(2)\nfinally:\n    pass\n", True),
    ("def main():\n    check_main_guard(3)\n\n\nmain()\n", True)],
    ids=["guard", "guard-and", "elif-guard", "one-worker", "guard-or", "guard-in-try", "try", "unguarded-main"])
def test_which_scripts_the_main_guard_check_refuses(tmp_path, script, refused):
    """The guard check alone (it imports no exudyn): a worker skips exactly the blocks of a true guard."""
    path = tmp_path / "script.py"
    path.write_text("import sys\n\nfrom pbmva_exudyn.parallel import check_main_guard\n\n" + script)
    done = subprocess.run([sys.executable, str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == (1 if refused else 0), done.stderr
    assert ("if __name__" in done.stderr) == refused


def test_a_scenario_given_a_model_says_what_to_pass():
    model = pv.load_model("wind_turbine")
    with pytest.raises(TypeError, match=r"got a Model \(of a pv.Model m: m.drivetrain, m.operating_point"):
        pv.nominal(model, model.operating_point)
    with pytest.raises(TypeError, match="at a pv.OperatingPoint, got a ControllerSettings"):
        pv.runup(model.drivetrain, model.controller)
