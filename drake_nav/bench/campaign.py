"""Runs a campaign's independent simulations on dask.distributed (issue 18).

A campaign is a list of :class:`Run` s and a task function (module level, so that a
worker imports it from the installed ``drake_nav``). Every run becomes one row,
:func:`run_task`: the run's parameters, the function's row, ``error`` (None, or the
exception that the run raised: a failed run is a row, never a lost one) and
``worker``. Where the runs go:

* ``--scheduler ADDRESS``: a running cluster (``dask scheduler``, ``dask worker``);
* otherwise a ``LocalCluster`` on 127.0.0.1 of ``--jobs`` worker processes (default one
  per core, one thread each), its dashboard on a free localhost port when Bokeh is
  installed (the URL goes to stderr);
* ``--jobs 1`` (and no scheduler): in this process, through the same task function.

With ``--results PATH`` rows stream to a Parquet dataset as runs finish
(:mod:`drake_nav.bench.results`); ``--resume`` skips the runs stored there without an
error, so an interrupted campaign loses at most the runs in flight. A worker that dies
mid-run has its run rescheduled by Dask (a run that keeps killing its workers becomes
an error row).
"""

from __future__ import annotations

import contextlib
import dataclasses as dc
import importlib.util
import json
import logging
import os
import socket
import sys
from pathlib import Path

from tqdm import tqdm

from drake_nav.bench.results import BatchWriter, ResultStore
from drake_nav.errors import DrakeNavError, InputError

#: The longest error message kept in a row.
MAX_ERROR = 500


class LostScheduler(DrakeNavError):
    """The connection to the Dask scheduler was lost mid-campaign."""


@dc.dataclass(frozen=True)
class Run:
    """One simulation: ``params`` (JSON scalars) identify it and are stored as columns;
    ``kwargs`` are the task function's keyword arguments (e.g. a BARN world)."""

    params: dict
    kwargs: dict

    @property
    def run_id(self) -> str:
        return json.dumps(self.params, sort_keys=True, default=str)


def default_jobs() -> int:
    """One worker per core."""
    return os.cpu_count() or 1


def add_arguments(parser, what: str = "runs") -> None:
    """The options every campaign benchmark takes."""
    parser.add_argument("--jobs", type=int, default=default_jobs(),
                        help=f"{what} simulated at once on a local cluster (default: one "
                             "per core; 1: in this process)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on this Dask scheduler (e.g. tcp://host:8786) instead of "
                             "a local cluster")
    parser.add_argument("--results", type=Path, default=None, metavar="PATH",
                        help="stream one row per run to this Parquet dataset (a directory)")
    parser.add_argument("--resume", action="store_true",
                        help="skip the runs already stored at --results")


def check_options(args) -> None:
    """The campaign options' typed errors, before anything runs."""
    if args.jobs < 1:
        raise InputError(f"must be at least 1, got {args.jobs}", field="--jobs")
    if args.resume and args.results is None:
        raise InputError("needs --results PATH (the campaign to continue)", field="--resume")
    if args.scheduler is not None and not args.scheduler.strip():
        raise InputError("must be an address, e.g. tcp://host:8786", field="--scheduler")


def run_campaign(function, runs: list[Run], args, desc: str) -> list[dict]:
    """The rows of ``runs`` (in their order): stored ones from ``--results`` when
    resuming, the others computed by ``function(**run.kwargs)`` wherever the options
    say. Rows are stored as they finish; an interruption stores what has finished and
    re-raises."""
    check_options(args)
    store = ResultStore(args.results, args.resume) if args.results is not None else None
    stored = store.finished() if store is not None else {}
    rows = {run.run_id: _public(stored[run.run_id]) for run in runs if run.run_id in stored}
    todo = [run for run in runs if run.run_id not in rows]
    if store is not None and args.resume:
        print(f"{desc}: {len(rows)} of {len(runs)} runs already stored in {store.path}",
              file=sys.stderr)
    writer = BatchWriter(store)
    bar = tqdm(total=len(runs), initial=len(rows), desc=desc, disable=None)
    try:
        for row in _execute(function, todo, args):
            writer.add(row)
            rows[row["run_id"]] = _public(row)
            bar.update()
    except BaseException:
        if store is not None:
            print(f"{desc}: stopped; the finished runs are stored in {store.path} "
                  "(--resume continues)", file=sys.stderr)
        raise
    finally:
        bar.close()
        writer.flush()
    return [rows[run.run_id] for run in runs]


def run_task(function, run: Run) -> dict:
    """One run as a row (on a worker, or in this process)."""
    try:
        row = {**run.params, **function(**run.kwargs), "error": None}
    except Exception as error:  # noqa: BLE001 - a failed run is a row with its error
        row = {**run.params, "error": _describe(error)}
    return {**row, "run_id": run.run_id, "worker": _worker_name()}


def ok_rows(rows: list[dict]) -> list[dict]:
    """The rows of the runs that did not raise."""
    return [row for row in rows if row.get("error") is None]


def _execute(function, runs: list[Run], args):
    """Yields each run's row as it finishes."""
    if not runs:
        return
    if args.scheduler is None and args.jobs == 1:
        for run in runs:
            yield run_task(function, run)
        return
    from concurrent.futures import CancelledError

    from distributed import as_completed

    with _client(args) as client:
        futures = {client.submit(run_task, function, run, pure=False): run for run in runs}
        for future in as_completed(futures, loop=client.loop):
            run = futures.pop(future)
            try:
                row = future.result()
            except CancelledError as error:  # the scheduler is gone, or cancelled them
                raise LostScheduler(f"the campaign's runs were cancelled ({error})"[
                    :MAX_ERROR]) from None
            except Exception as error:  # noqa: BLE001 - e.g. KilledWorker: a row too
                row = {**run.params, "error": _describe(error), "run_id": run.run_id,
                       "worker": None}
            future.release()
            yield row


@contextlib.contextmanager
def _client(args):
    """A client of the scheduler at ``--scheduler``, or of a new local cluster (closed
    with the client). Prints the dashboard's URL, when there is one, to stderr."""
    from distributed import Client, LocalCluster

    cluster = None
    if args.scheduler is not None:
        try:
            client = Client(args.scheduler, timeout="10s", set_as_default=False)
        except (OSError, TimeoutError, ValueError) as error:
            raise InputError(f"cannot reach the scheduler at {args.scheduler!r} ({error})",
                             field="--scheduler") from None
    else:
        # The scheduler's HTTP server (the dashboard, when Bokeh is installed) on a
        # free localhost port: dashboard_address=None would still open :8787 on every
        # interface.
        cluster = LocalCluster(n_workers=args.jobs, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address="127.0.0.1:0",
                               silence_logs=logging.ERROR)
        client = Client(cluster, set_as_default=False)
    try:
        has_dashboard = cluster is None or importlib.util.find_spec("bokeh") is not None
        link = _dashboard_link(client) if has_dashboard else None
        if link:
            print(f"Dask dashboard: {link}", file=sys.stderr)
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _dashboard_link(client) -> str | None:
    try:
        info = client.scheduler_info()
        return client.dashboard_link if "dashboard" in info.get("services", {}) else None
    except Exception:  # noqa: BLE001 - no dashboard
        return None


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return f"{socket.gethostname()}:{os.getpid()}"


def _describe(error: BaseException) -> str:
    text = f"{type(error).__name__}: {error}".splitlines()[0] if str(error) else (
        type(error).__name__)
    return text[:MAX_ERROR]


def _public(row: dict) -> dict:
    """A stored or computed row as a benchmark's JSON row (without the run's id)."""
    return {key: value for key, value in row.items() if key != "run_id"}
