"""Studies on a dask LocalCluster of 2 workers against the 2-worker process pool: the same tables and
logs, a worker killed mid-study loses and repeats nothing, the progress bars count every
evaluation, a Ctrl-C stops cleanly, and a bad scheduler address is one line within seconds.

One LocalCluster (127.0.0.1 only, no dashboard) serves the module; the lost-worker test kills one
of its worker processes, which its nanny then starts afresh."""

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from unittest import mock

import pytest

distributed = pytest.importorskip("distributed")

from pbmva_exudyn import cluster  # noqa: E402
from pbmva_exudyn.absorbers import optimization  # noqa: E402
from pbmva_exudyn.absorbers.designs import PbmvaDesign  # noqa: E402
from pbmva_exudyn.absorbers.evaluation_log import read_log, record_key  # noqa: E402
from pbmva_exudyn import parallel  # noqa: E402
from pbmva_exudyn.analysis.comparison import compare_systems  # noqa: E402
from pbmva_exudyn.drivetrain.files.model_file import load_model  # noqa: E402
from pbmva_exudyn.drivetrain.description.settings import RPM, RunupSettings  # noqa: E402
from pbmva_exudyn.study.design_study import LOG_NAME, run_design_study  # noqa: E402

TIMINGS = {"wall_time_s", "simulation_time_s", "solve_time_s", "workers"}
"""Fields that say how long or where, not what: left out of the comparisons."""


def _timeless(value):
    """``value`` without the :data:`TIMINGS` fields, at any depth."""
    if isinstance(value, dict):
        return {k: _timeless(v) for k, v in value.items() if k not in TIMINGS}
    if isinstance(value, list):
        return [_timeless(v) for v in value]
    return value


def _records(out):
    """The study's log records as JSON strings without timings (for set comparison), in log order."""
    return [json.dumps(_timeless(r), sort_keys=True) for r in read_log(out / LOG_NAME)]


class _CountingBar(optimization.tqdm):
    """A tqdm bar that is on (whatever stderr is) and remembers itself, so a test can read its ``n``."""

    made = []

    def __init__(self, *args, **kwargs):
        kwargs.update(disable=False, file=open(os.devnull, "w"))
        super().__init__(*args, **kwargs)
        self.made.append(self)


@pytest.fixture(scope="module")
def model():
    return load_model("models/wind_turbine.toml")


@pytest.fixture(scope="module")
def client():
    with cluster.dask_client(2) as dask:
        yield dask


def _study(model, out, workers):
    return run_design_study(model, combinations="25", budget=6, workers=workers, out_dir=out, progress=True)


@pytest.fixture(scope="module")
def pool_study(model, tmp_path_factory):
    out = tmp_path_factory.mktemp("pool")
    return out, _study(model, out, 2)


@pytest.fixture(scope="module")
def dask_study(model, client, tmp_path_factory):
    out = tmp_path_factory.mktemp("dask")
    _CountingBar.made.clear()
    with mock.patch.object(optimization, "tqdm", _CountingBar):
        rows = _study(model, out, cluster.dask_executor(client))
    return out, rows, _CountingBar.made[-1]


def test_design_study_on_dask_gives_the_pool_tables(pool_study, dask_study):
    (pool_out, pool_rows), (dask_out, dask_rows, _) = pool_study, dask_study
    assert pool_rows[0]["reduction_percent"] > 30.0  # a real design came out (56.8 % measured)
    assert _timeless(dask_rows) == _timeless(pool_rows)
    table = [json.loads((out / "table.json").read_text()) for out in (pool_out, dask_out)]
    assert _timeless(table[0]) == _timeless(table[1])
    pool_log, dask_log = _records(pool_out), _records(dask_out)
    assert len(dask_log) == len(pool_log) == 15  # original, 6 probes, 2 starts, the budget of 6
    assert set(dask_log) == set(pool_log)


def test_progress_bar_counts_every_evaluation_on_dask(dask_study):
    out, rows, bar = dask_study
    study = json.loads((out / "study.json").read_text())
    # every evaluation ticks once, simulated (logged) or answered from the cache
    assert study["simulations"] == len(read_log(out / LOG_NAME)) == 15
    assert bar.n == bar.total == study["simulations"] + study["cache_hits"]
    assert bar.n >= 15


def test_sweeps_and_runups_on_dask_give_the_pool_tables(model, client):
    springs = PbmvaDesign.from_model(model, (25,), (800.0,), (-1.2,)).elements()
    systems = {"original": model.drivetrain, "pbmva": model.drivetrain.replace(add=springs)}
    options = dict(runup=RunupSettings(600 * RPM, 0.6), speed_fractions=(0.6, 1.0), torque_fractions=(0.75, 1.0))
    bars = []

    def bar(enabled, total, desc):
        made = _CountingBar(total=total, desc=desc)
        bars.append(made)
        return made

    with mock.patch.object(parallel, "progress_bar", bar):
        on_dask = compare_systems(model, systems, workers=cluster.dask_executor(client), **options)
    on_pool = compare_systems(model, systems, workers=2, progress=False, **options)
    assert [b.n for b in bars] == [2, 8]  # a run-up a system, 2 systems x 2 torques x 2 speeds
    assert _timeless(on_dask.sweep.to_json()) == _timeless(on_pool.sweep.to_json())
    assert {k: _timeless(a.to_json()) for k, a in on_dask.runups.items()} == \
        {k: _timeless(a.to_json()) for k, a in on_pool.runups.items()}
    p2p = on_pool.sweep.metric("original", "contact_force_p2p_N")
    assert 30e3 < p2p[-1] < 40e3  # 36 kN at nominal: the pool ran the real model


def _worker_processing(client):
    """``(address, keys)`` of a worker running a task now, or None."""
    return next(((w, keys) for w, keys in client.processing().items() if keys), None)


def test_lost_worker_loses_and_repeats_nothing(model, client, pool_study, tmp_path):
    """SIGKILL one worker process while it runs an evaluation, after 4 are logged: the scheduler
    runs that evaluation again on a worker alive, and the log holds the undisturbed study's
    records, each design once."""
    out = tmp_path / "lost"
    log = out / LOG_NAME
    pids = client.run(os.getpid)
    killed = {}
    finished = threading.Event()

    def kill_one():
        while not finished.is_set():
            busy = _worker_processing(client) if log.exists() and log.read_text().count("\n") >= 4 else None
            if busy is not None:
                address, keys = busy
                os.kill(pids[address], signal.SIGKILL)
                killed.update(address=address, keys=keys, at_records=log.read_text().count("\n"))
                return
            time.sleep(0.005)

    killer = threading.Thread(target=kill_one)
    killer.start()
    try:
        rows = _study(model, out, cluster.dask_executor(client))
    finally:
        finished.set()
        killer.join()
    assert killed, "the study ended before a worker could be killed"
    assert 4 <= killed["at_records"] < 15
    keys = [record_key(r) for r in read_log(log)]
    assert len(keys) == len(set(keys)) == 15
    assert set(_records(out)) == set(_records(pool_study[0]))
    assert _timeless(rows) == _timeless(pool_study[1])
    # the nanny starts the killed worker afresh: the module's cluster has 2 workers again
    deadline = time.monotonic() + 30
    while len(client.scheduler_info()["workers"]) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    assert killed["address"] not in client.scheduler_info()["workers"]


def test_interrupt_cancels_the_futures_and_keeps_the_log(model, client, tmp_path):
    """A KeyboardInterrupt (here from the evaluation callback, as the study documents) stops a dask
    study: the log keeps the finished evaluations, each once, and nothing is left queued."""
    log = tmp_path / LOG_NAME
    logged = []

    def interrupt_after_five(record):
        logged.append(record)
        if len(logged) == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        optimization.optimize(model, combinations="25;50", budget=40, workers=cluster.dask_executor(client),
                              log_path=log, progress=False, on_evaluation=interrupt_after_five)
    keys = [record_key(r) for r in read_log(log)]
    assert 5 <= len(keys) < 20 and len(keys) == len(set(keys))
    deadline = time.monotonic() + 5
    while _worker_processing(client) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert _worker_processing(client) is None


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address", ["", "   ", "tcp://host:port", "tcp://:8786", "127.0.0.1:99999", "host", 8786,
                                     "tls://127.0.0.1:8786", "inproc://x"])
def test_malformed_scheduler_address_is_one_line(address):
    started = time.monotonic()
    with pytest.raises(ValueError) as err:
        cluster.check_scheduler(address)
    message = str(err.value)
    assert message.startswith(f"--scheduler = {address!r}: ") and "\n" not in message
    assert time.monotonic() - started < 1.0


def test_unreachable_scheduler_is_one_line_within_seconds():
    address = f"tcp://127.0.0.1:{_free_port()}"
    started = time.monotonic()
    with pytest.raises(ValueError) as err:
        cluster.check_scheduler(address)
    elapsed = time.monotonic() - started
    assert elapsed < 10.0
    message = str(err.value)
    assert message == f"--scheduler = {address!r}: no dask scheduler answered within 5 s"


def test_silent_listener_is_no_scheduler_and_no_hang():
    """A port that accepts and says nothing (not a dask scheduler) fails like an unreachable one."""
    with socket.socket() as server:
        server.bind(("127.0.0.1", 0))
        server.listen()
        address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
        started = time.monotonic()
        with pytest.raises(ValueError, match="no dask scheduler answered"):
            cluster.check_scheduler(address, timeout=2.0)
        assert time.monotonic() - started < 10.0


def test_scheduler_of_a_running_cluster_is_accepted(client):
    address = client.scheduler.address
    assert cluster.check_scheduler(address) == address
    assert cluster.check_scheduler(address.removeprefix("tcp://")) == address
    with cluster.executor("dask", scheduler=address) as pool:
        assert pool.submit(sum, [1, 2, 3]).result(timeout=10) == 6
    assert len(client.scheduler_info()["workers"]) >= 1  # a cluster given by address is left running


@pytest.mark.parametrize("kind, scheduler, message", [
    ("threads", None, "--executor = 'threads': must be one of process, dask"),
    ("process", "tcp://127.0.0.1:8786", "--scheduler = 'tcp://127.0.0.1:8786': needs --executor dask"),
])
def test_bad_executor_options_are_one_line(kind, scheduler, message):
    with pytest.raises(ValueError) as err:
        with cluster.executor(kind, 2, scheduler):
            pass
    assert str(err.value) == message


def test_process_kind_leaves_the_pool_to_the_study():
    with cluster.executor("process", 3) as workers:
        assert workers == 3
    with cluster.executor("process") as workers:
        assert workers is None


SCRIPT = """
import sys
from pbmva_exudyn.cluster import executor
from pbmva_exudyn.drivetrain.files.model_file import load_model
from pbmva_exudyn.study.design_study import run_design_study

if __name__ == "__main__":
    try:
        with executor("dask", 2) as workers:
            run_design_study(load_model("wind_turbine"), combinations="25;50", budget=60, workers=workers,
                             out_dir=sys.argv[1], progress=False)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
"""


@pytest.mark.slow
def test_ctrl_c_on_the_process_group_stops_a_dask_study(tmp_path):
    """SIGINT to the whole group, as a terminal sends it: the study ends within 5 s, no worker of the
    LocalCluster prints a traceback (they ignore SIGINT), the log keeps whole records only."""
    script = tmp_path / "study.py"
    script.write_text(SCRIPT)
    out = tmp_path / "out"
    log = out / LOG_NAME
    study = subprocess.Popen([sys.executable, str(script), str(out)], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while not (log.exists() and log.read_text().count("\n") >= 20):
        assert study.poll() is None and time.monotonic() < deadline, study.communicate()
        time.sleep(0.02)
    sent = time.monotonic()
    os.killpg(study.pid, signal.SIGINT)
    _, err = study.communicate(timeout=10)
    assert time.monotonic() - sent < 5.0
    assert study.returncode == 130
    assert err.strip() == "interrupted"
    keys = [record_key(json.loads(line)) for line in log.read_text().splitlines()]
    assert len(keys) == len(set(keys)) >= 20


def test_the_command_line_runs_a_study_on_a_local_dask_cluster(tmp_path):
    from pbmva_exudyn.cli import main

    tables = {}
    for kind in ("process", "dask"):
        out = tmp_path / kind
        assert main(["-q", "optimize", "wind_turbine", "--orders", "25", "--combinations", "25", "--budget", "4",
                     "--workers", "2", "--executor", kind, "--out", str(out)]) == 0
        rows = json.loads((out / "table.json").read_text())
        tables[kind] = [{k: v for k, v in row.items() if "time" not in k} for row in rows]
    assert tables["dask"] == tables["process"]
