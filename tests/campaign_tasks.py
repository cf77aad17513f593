"""Task functions for the campaign fault tests, importable by Dask worker processes
(tests/test_bench_campaign.py puts this folder on their PYTHONPATH)."""

import os
from pathlib import Path


def square(k: int, marker: str = "") -> dict:
    """A cheap run: {"value": k²}; with a ``marker`` directory, each call leaves a file."""
    if marker:
        (Path(marker) / f"call-{k}-{os.getpid()}-{os.urandom(4).hex()}").touch()
    return {"value": k * k}


def dies_once(k: int, marker: str) -> dict:
    """Run 1 kills its worker process the first time (``marker`` remembers it)."""
    flag = Path(marker) / "killed"
    if k == 1 and not flag.exists():
        flag.touch()
        os._exit(1)
    return square(k)


def always_dies(k: int) -> dict:
    """Run 1 kills every worker that tries it."""
    if k == 1:
        os._exit(1)
    return square(k)


def raises_on(k: int, bad: int, marker: str = "") -> dict:
    """Run ``bad`` raises an error; the others are :func:`square`."""
    if k == bad:
        raise ValueError(f"run {k} is bad")
    return square(k, marker)


def interrupted_at(k: int, stop: int, marker: str) -> dict:
    """Ctrl-C arrives during run ``stop`` (in this process: jobs 1)."""
    if k == stop:
        raise KeyboardInterrupt
    return square(k, marker)


def kills_the_scheduler(k: int, pid_file: str) -> dict:
    """Run 2 kills the scheduler (its pid in ``pid_file``) and waits to be lost. It
    first gives the rows of the runs before it 2 s to reach the client: killed at once,
    run 0's row was sometimes still in flight on a loaded machine."""
    import signal
    import time

    if k == 2:
        time.sleep(2.0)
        os.kill(int(Path(pid_file).read_text()), signal.SIGKILL)
        time.sleep(30)
    return square(k)
