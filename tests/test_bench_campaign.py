"""Campaigns on dask.distributed (issue 18): a 2-worker local cluster gives the serial
run's rows, a killed worker or an interruption loses no run, and --resume runs only
what is missing."""

import json
import os
import subprocess
import sys
import time
from argparse import Namespace
from pathlib import Path

import dask
import distributed  # noqa: F401  (its config defaults, before dask.config.set below)
import pytest

import campaign_tasks as tasks
from drake_nav.bench import campaign
from drake_nav.bench.results import ResultStore, read_rows
from drake_nav.cli import main
from drake_nav.errors import InputError

TESTS = Path(__file__).resolve().parent


@pytest.fixture
def worker_path(monkeypatch):
    """Dask's worker processes import this work tree and tests/campaign_tasks.py."""
    paths = [str(TESTS.parent), str(TESTS), os.environ.get("PYTHONPATH", "")]
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(p for p in paths if p))


def _options(jobs=1, results=None, resume=False):
    return Namespace(jobs=jobs, scheduler=None, results=results, resume=resume)


def _runs(function_kwargs, n=4):
    return [campaign.Run({"k": k}, {"k": k, **function_kwargs}) for k in range(n)]


def _comparable(row):
    return {key: value for key, value in row.items()
            if key not in ("wall_time_s", "cpu_time_s", "worker")}


def test_a_two_worker_cluster_gives_the_serial_rows(tmp_path, worker_path):
    """Real simulations (pd, 2 simulated seconds, a plant sweep): the same rows through
    LocalCluster(2 workers) as in this process, every row stored in the Parquet
    dataset, and the JSON of the campaign in its usual shape."""
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("plant: [kinematic, realistic]\n")
    results = {}
    for jobs in (1, 2):
        out = tmp_path / f"mc{jobs}.json"
        code = main(["bench", "montecarlo", "--runs", "2", "--method", "pd",
                     "--time-limit", "2", "--sweep", str(sweep), "--jobs", str(jobs),
                     "--results", str(tmp_path / f"runs{jobs}.parquet"), "--json", str(out)])
        assert code == 0
        results[jobs] = json.loads(out.read_text())
    serial, cluster = results[1], results[2]
    for key in ("method", "runs", "success", "collision", "violation", "timeout", "stuck",
                "success_rate", "constraint_violations", "min_clearance_m", "sites"):
        assert key in cluster
    assert cluster["runs"] == 4 and cluster["errors"] == 0
    assert [_comparable(r) for r in cluster["sites"]] == [_comparable(r) for r in serial["sites"]]
    assert [(r["seed"], r["plant"]) for r in cluster["sites"]] == [
        (0, "kinematic"), (1, "kinematic"), (0, "realistic"), (1, "realistic")]
    assert all(r["worker"].startswith("tcp://127.0.0.1:") for r in cluster["sites"])
    stored = read_rows(tmp_path / "runs2.parquet")
    assert sorted(json.dumps(_comparable({k: v for k, v in r.items() if k != "run_id"}),
                             sort_keys=True) for r in stored) == sorted(
        json.dumps(_comparable(r), sort_keys=True) for r in cluster["sites"])
    for row in stored:  # every field of simulate's summary, the parameters, seed, worker
        assert {"scenario", "reached_goal", "max_abs_v", "wall_time_s", "seed", "plant",
                "method", "worker", "error"} <= set(row)


def test_a_killed_worker_loses_no_run(tmp_path, worker_path):
    rows = campaign.run_campaign(tasks.dies_once, _runs({"marker": str(tmp_path)}),
                                 _options(jobs=2, results=tmp_path / "r"), "test")
    assert (tmp_path / "killed").exists()  # a worker process did die
    assert [(r["k"], r["value"], r["error"]) for r in rows] == [
        (k, k * k, None) for k in range(4)]
    assert sorted(r["k"] for r in read_rows(tmp_path / "r")) == [0, 1, 2, 3]


def test_a_run_that_keeps_killing_workers_is_a_row_with_its_error(tmp_path, worker_path):
    """Dask gives up on a run after ``allowed-failures`` dead workers (0 here, to be
    quick): its row says so. (A run queued on the dying worker may share its fate:
    a row with the error too, which --resume runs again.) ``distributed`` is imported
    above: had its defaults not been in dask's config when ``set`` was entered, its
    exit would remove the whole ``distributed`` key, and a later Client in this
    process would fail with KeyError: 'distributed'."""
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        rows = campaign.run_campaign(tasks.always_dies, _runs({}), _options(jobs=2), "test")
    assert [r["k"] for r in rows] == [0, 1, 2, 3]
    assert rows[1]["error"].startswith("KilledWorker")
    assert all(r.get("value") == r["k"] ** 2 or r["error"].startswith("KilledWorker")
               for r in rows)


def test_an_error_is_a_row_and_resume_runs_it_again(tmp_path):
    results, marker = tmp_path / "r.parquet", tmp_path / "calls"
    marker.mkdir()
    rows = campaign.run_campaign(tasks.raises_on, _runs({"bad": 2, "marker": str(marker)}),
                                 _options(results=results), "test")
    assert rows[2]["error"] == "ValueError: run 2 is bad" and "value" not in rows[2]
    assert [r["value"] for r in rows if r["k"] != 2] == [0, 1, 9]
    assert len(read_rows(results)) == 4
    # Resumed with the error fixed: only run 2 runs again, and its row replaces the error.
    rows = campaign.run_campaign(tasks.raises_on, _runs({"bad": -1, "marker": str(marker)}),
                                 _options(results=results, resume=True), "test")
    assert [r["value"] for r in rows] == [0, 1, 4, 9]
    assert len(list(marker.iterdir())) == 3 + 1
    assert sorted((r["k"], r["error"]) for r in read_rows(results)) == [
        (k, None) for k in range(4)]


def test_an_interrupted_campaign_keeps_what_finished_and_resumes(tmp_path):
    results, marker = tmp_path / "r.parquet", tmp_path / "calls"
    marker.mkdir()
    with pytest.raises(KeyboardInterrupt):
        campaign.run_campaign(tasks.interrupted_at,
                              _runs({"stop": 3, "marker": str(marker)}, n=6),
                              _options(results=results), "test")
    assert sorted(r["k"] for r in read_rows(results)) == [0, 1, 2]
    (results / ".part-crashed.parquet.tmp").write_bytes(b"half a file")  # ignored
    rows = campaign.run_campaign(tasks.interrupted_at,
                                 _runs({"stop": -1, "marker": str(marker)}, n=6),
                                 _options(results=results, resume=True), "test")
    assert [r["value"] for r in rows] == [k * k for k in range(6)]
    assert len(list(marker.iterdir())) == 6  # runs 0-2 were not run again
    assert sorted(r["k"] for r in read_rows(results)) == list(range(6))


def test_results_are_not_mixed_into_another_campaign_without_resume(tmp_path):
    ResultStore(tmp_path / "r").write([{"run_id": "x", "value": 1}])
    with pytest.raises(InputError, match="--resume continues"):
        campaign.run_campaign(tasks.square, _runs({}), _options(results=tmp_path / "r"), "t")
    with pytest.raises(InputError, match="--resume: needs --results"):
        campaign.run_campaign(tasks.square, _runs({}), _options(resume=True), "t")


def test_a_lost_scheduler_stops_the_campaign_and_resume_completes_it(tmp_path, worker_path):
    """``dask scheduler`` and ``dask worker`` processes (127.0.0.1); run 2 kills the
    scheduler: the campaign stops with what had finished stored, and a resumed one
    (here in this process) runs the rest."""
    dask_cli = str(Path(sys.executable).parent / "dask")
    info, pid_file, results = tmp_path / "scheduler.json", tmp_path / "pid", tmp_path / "r"
    scheduler = subprocess.Popen([dask_cli, "scheduler", "--host", "127.0.0.1", "--port", "0",
                                  "--dashboard-address", "127.0.0.1:0", "--scheduler-file",
                                  str(info)],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = None
    try:
        pid_file.write_text(str(scheduler.pid))
        deadline = time.monotonic() + 60
        while not info.exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        address = json.loads(info.read_text())["address"]
        worker = subprocess.Popen([dask_cli, "worker", address, "--nthreads", "1",
                                   "--no-dashboard", "--host", "127.0.0.1"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        options = Namespace(jobs=1, scheduler=address, results=results, resume=False)
        runs = [campaign.Run({"k": k}, {"k": k, "pid_file": str(pid_file)}) for k in range(4)]
        with pytest.raises(campaign.LostScheduler):
            campaign.run_campaign(tasks.kills_the_scheduler, runs, options, "test")
    finally:
        for process in (worker, scheduler):
            if process is not None:
                process.kill()
                process.wait()
    # One single-threaded worker runs 0, 1, then 2, which kills the scheduler (run 1's
    # row may not have reached this process by then: it was in flight).
    assert sorted(r["k"] for r in read_rows(results)) in ([0], [0, 1])
    rows = campaign.run_campaign(tasks.square, [campaign.Run(r.params, {"k": r.params["k"]})
                                                for r in runs],
                                 _options(results=results, resume=True), "test")
    assert [r["value"] for r in rows] == [0, 1, 4, 9]
    assert sorted(r["k"] for r in read_rows(results)) == [0, 1, 2, 3]
