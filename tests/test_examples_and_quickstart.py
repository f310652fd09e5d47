"""The example script runs; the README's two quick-start commands work in a fresh
virtual environment (slow: it installs from the package registry)."""

import re
import runpy
import shlex
import subprocess
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).parent.parent


def test_two_stage_example_balances_torque(tmp_path):
    example = runpy.run_path(str(ROOT / "examples" / "two_stage_gearbox.py"))
    result = example["main"](tmp_path)
    stage2 = result.metrics("stage2")
    assert stage2["contact_force_mean_N"] == pytest.approx(800.0 / result.meshes[1].driven_radius, rel=0.005)
    assert (tmp_path / "stage1_contact_force.png").stat().st_size > 10_000


def quick_start_commands():
    """The two commands of the README's quick start, as written there."""
    text = (ROOT / "README.md").read_text()
    block = re.search(r"## Quick start\s+```bash\n(.*?)```", text, re.S).group(1)
    commands = [line for line in block.splitlines() if line.strip()]
    assert len(commands) == 2, "the quick start has exactly two commands"
    return commands


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert quick_start_commands()[1] in ci


@pytest.mark.slow
def test_quick_start_in_a_fresh_virtual_environment(tmp_path):
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    python = str(env_dir / "bin" / "python")
    main_job, test_job = quick_start_commands()

    def run(command, **kwargs):
        # the README says python3; here it is the fresh environment's interpreter
        args = [python if a == "python3" else a for a in shlex.split(command)]
        return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=1500, **kwargs)

    install, job = (part.strip() for part in test_job.split("&&"))
    done = run(install)
    assert done.returncode == 0, done.stderr[-3000:]
    done = run(job.replace("pytest", "pytest --collect-only -q"))
    assert done.returncode == 0, done.stdout[-3000:]
    assert re.search(r"\d+ tests collected", done.stdout)
    install, job = (part.strip() for part in main_job.split("&&"))
    out = tmp_path / "results"
    # the main job with --quick: the full study takes ~20 minutes
    done = run(job.replace("--out pbmva-results", f"--out {out} --quick --no-progress"))
    assert done.returncode == 0, done.stderr[-3000:]
    report = (out / "report.md").read_text()
    links = re.findall(r"\]\(([^)]+)\)", report)
    assert links, "the report links its figures"
    for link in links:
        assert (out / link).stat().st_size > 0, link
    assert "<img" in (out / "report.html").read_text()


def test_readme_python_example_runs(tmp_path, monkeypatch):
    """The README's Python API example, run as written: it prints the p2p and writes a plot."""
    text = (ROOT / "README.md").read_text()
    code = re.search(r"## Python API\s+```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    p2p = namespace["result"].metrics()["contact_force_p2p_N"]
    # the example's order-25 spring is the Table 3 design, 59.6 % off the 35.9 kN original (here
    # without its rotor inertia)
    assert p2p == pytest.approx((1 - 0.596) * 35.9e3, rel=0.03)
    assert (tmp_path / "contact_force.png").stat().st_size > 10_000
